//! The steps of [`super::C3d::parse`]: the file's first bytes, the header words, the point
//! and analog set-ups (parameters over header words), the data section's bounds and its
//! frames.

use super::bytes::Processor;
use super::error::C3dError;
use super::parameters::{Parameter, Parameters, Values};
use super::{AnalogChannels, Analogs, Points, ReadOptions, Storage};
use std::path::Path;

impl Storage {
    /// Bytes per stored value.
    fn word(self) -> usize {
        match self {
            Storage::Integer => 2,
            Storage::Float => 4,
        }
    }
}

/// Checks the size and the header key of `bytes`; the 0-based byte of the parameter section.
pub(super) fn parameter_start(
    bytes: &[u8],
    path: &Path,
    options: ReadOptions,
) -> Result<usize, C3dError> {
    if bytes.len() as u64 > options.max_file_bytes {
        return Err(C3dError::new(
            path,
            format!(
                "{} bytes is more than the {} bytes a C3D file may have here",
                bytes.len(),
                options.max_file_bytes
            ),
        ));
    }
    if bytes.len() < 512 {
        return Err(C3dError::new(
            path,
            format!(
                "{} bytes is too short for a C3D header (512 bytes)",
                bytes.len()
            ),
        )
        .at(0));
    }
    if bytes[1] != 0x50 {
        return Err(C3dError::new(
            path,
            format!(
                "not a C3D file: header byte 2 is 0x{:02x}, not 0x50",
                bytes[1]
            ),
        )
        .at(1));
    }
    let parameter_block = usize::from(bytes[0]);
    if parameter_block == 0 {
        return Err(
            C3dError::new(path, "header word 1: the parameter section is at block 0").at(0),
        );
    }
    Ok((parameter_block - 1) * 512)
}

/// The header words the reader uses (1-based word n at byte 2(n − 1)).
pub(super) struct Header {
    points: u16,
    analog_total: u16,
    first_frame: u16,
    last_frame: u16,
    scale: f64,
    data_start: u16,
    analog_per_frame: u16,
    rate: f64,
}

impl Header {
    pub(super) fn read(b: &[u8], p: Processor) -> Header {
        let word = |n: usize| p.u16([b[2 * (n - 1)], b[2 * (n - 1) + 1]]);
        let float = |n: usize| {
            let at = 2 * (n - 1);
            p.f32([b[at], b[at + 1], b[at + 2], b[at + 3]])
        };
        Header {
            points: word(2),
            analog_total: word(3),
            first_frame: word(4),
            last_frame: word(5),
            scale: float(7),
            data_start: word(9),
            analog_per_frame: word(10),
            rate: float(11),
        }
    }
}

/// How the points are stored and named: the parameters, else the header words.
pub(super) struct PointSetup {
    pub(super) count: usize,
    /// POINT:SCALE (negative: float storage).
    pub(super) scale: f64,
    pub(super) storage: Storage,
    pub(super) rate_hz: f64,
    /// The 1-based block of the data section.
    pub(super) data_start: usize,
    pub(super) first_frame: usize,
    pub(super) frames: usize,
    pub(super) labels: Vec<String>,
    pub(super) units: String,
}

impl PointSetup {
    pub(super) fn read(
        parameters: &Parameters,
        header: &Header,
        path: &Path,
    ) -> Result<PointSetup, C3dError> {
        let find = |name: &str| parameters.get("POINT", name);
        let count = match find("USED") {
            Some(p) => p.count(path)?,
            None => usize::from(header.points),
        };
        let scale = point_scale(parameters, header, path)?;
        let rate_hz = point_rate(parameters, header, path)?;
        let data_start = data_start(parameters, header, path)?;
        if usize::from(header.last_frame) + 1 < usize::from(header.first_frame) {
            return Err(C3dError::new(
                path,
                format!(
                    "the last frame ({}) is before the first ({})",
                    header.last_frame, header.first_frame
                ),
            )
            .at(6));
        }
        let (first_frame, frames) = frame_range(parameters, header, path)?;
        let labels = labels(parameters, "POINT", "LABELS", count, "", path)?;
        let units = match find("UNITS") {
            Some(p) => p.strings(path)?.into_iter().next().unwrap_or_default(),
            None => String::new(),
        };
        Ok(PointSetup {
            count,
            scale,
            storage: if scale < 0.0 {
                Storage::Float
            } else {
                Storage::Integer
            },
            rate_hz,
            data_start,
            first_frame,
            frames,
            labels,
            units,
        })
    }
}

/// POINT:SCALE, else header word 7: finite and non-zero.
fn point_scale(parameters: &Parameters, header: &Header, path: &Path) -> Result<f64, C3dError> {
    let valid = |scale: f64| scale.is_finite() && scale != 0.0;
    let message =
        |scale: f64| format!("the point scale must be a finite non-zero number, not {scale}");
    point_number(
        parameters,
        "SCALE",
        (header.scale, 12),
        valid,
        message,
        path,
    )
}

/// POINT:RATE, else header word 11: positive, Hz.
fn point_rate(parameters: &Parameters, header: &Header, path: &Path) -> Result<f64, C3dError> {
    let valid = |rate: f64| rate.is_finite() && rate > 0.0;
    let message = |rate: f64| format!("the frame rate must be a positive number, not {rate}");
    point_number(parameters, "RATE", (header.rate, 20), valid, message, path)
}

/// POINT:`name`'s number, else the header's (`header`: its value and byte); refused with
/// `message` naming the parameter, or the header's byte, unless `valid`.
fn point_number(
    parameters: &Parameters,
    name: &str,
    header: (f64, usize),
    valid: impl Fn(f64) -> bool,
    message: impl Fn(f64) -> String,
    path: &Path,
) -> Result<f64, C3dError> {
    let parameter = parameters.get("POINT", name);
    let value = match parameter {
        Some(p) => p.number(path)?,
        None => header.0,
    };
    if !valid(value) {
        return Err(match parameter {
            Some(p) => p.error(path, message(value)),
            None => C3dError::new(path, message(value)).at(header.1),
        });
    }
    Ok(value)
}

/// POINT:DATA_START, else header word 9: a block, not 0.
fn data_start(parameters: &Parameters, header: &Header, path: &Path) -> Result<usize, C3dError> {
    let data_start = match parameters.get("POINT", "DATA_START") {
        Some(p) => p.count(path)?,
        None => usize::from(header.data_start),
    };
    if data_start == 0 {
        return Err(C3dError::new(path, "the data section is at block 0")
            .at(16)
            .in_parameter("POINT:DATA_START"));
    }
    Ok(data_start)
}

/// The first frame (1-based) and the number of frames. The header's 16-bit words stop at
/// 65535: a longer recording (Vicon Nexus, C3D user guide "TRIAL") keeps its header's last
/// frame at 65535 and gives the true range in TRIAL:ACTUAL_START_FIELD / ACTUAL_END_FIELD,
/// two 16-bit words each (low, high). Those are used when the header's last frame is 65535
/// and they give more frames; otherwise the header's range is the file's.
fn frame_range(
    parameters: &Parameters,
    header: &Header,
    path: &Path,
) -> Result<(usize, usize), C3dError> {
    let first = usize::from(header.first_frame);
    let frames = (usize::from(header.last_frame) + 1).saturating_sub(first);
    let (Some(start), Some(end)) = (
        parameters.get("TRIAL", "ACTUAL_START_FIELD"),
        parameters.get("TRIAL", "ACTUAL_END_FIELD"),
    ) else {
        return Ok((first, frames));
    };
    if header.last_frame != u16::MAX {
        return Ok((first, frames));
    }
    let field = |p: &Parameter| -> Result<usize, C3dError> {
        let words: Vec<usize> = match &p.values {
            // stored as signed 16-bit: the words are unsigned
            Values::Integers(v) => v.iter().map(|&w| usize::from(w as u16)).collect(),
            _ => return Err(p.error(path, "must be two 16-bit integers (low word, high word)")),
        };
        match words.as_slice() {
            [low, high, ..] => Ok(low + (high << 16)),
            [low] => Ok(*low),
            [] => Err(p.error(path, "has no value")),
        }
    };
    let (start_frame, end_frame) = (field(start)?, field(end)?);
    if end_frame < start_frame || start_frame == 0 {
        return Err(end.error(
            path,
            format!("the last frame ({end_frame}) is before the first ({start_frame})"),
        ));
    }
    let long = end_frame - start_frame + 1;
    Ok(if long > frames {
        (start_frame, long)
    } else {
        (first, frames)
    })
}

/// How the analog channels are stored, named and scaled: the parameters, else the header.
pub(super) struct AnalogSetup {
    pub(super) channels: usize,
    pub(super) per_frame: usize,
    pub(super) rate_hz: f64,
    pub(super) labels: Vec<String>,
    pub(super) units: Vec<String>,
    /// ANALOG:FORMAT is `UNSIGNED`.
    pub(super) unsigned: bool,
    pub(super) gen_scale: f64,
    /// ANALOG:SCALE per channel, finite (a zero one is refused where the channel is used).
    pub(super) scale: Vec<f64>,
    /// ANALOG:OFFSET per channel, as unsigned when `unsigned`.
    pub(super) offset: Vec<f64>,
}

impl AnalogSetup {
    pub(super) fn read(
        parameters: &Parameters,
        header: &Header,
        point_rate_hz: f64,
        path: &Path,
    ) -> Result<AnalogSetup, C3dError> {
        let (channels, per_frame) = analog_counts(parameters, header, path)?;
        let rate_hz = analog_rate(parameters, channels, point_rate_hz * per_frame as f64, path)?;
        let names = labels(parameters, "ANALOG", "LABELS", channels, "A", path)?;
        let units = labels(parameters, "ANALOG", "UNITS", channels, "", path)?;
        let unsigned = match parameters.get("ANALOG", "FORMAT") {
            Some(p) => p
                .strings(path)?
                .first()
                .is_some_and(|s| s.eq_ignore_ascii_case("UNSIGNED")),
            None => false,
        };
        let gen_scale = gen_scale(parameters, path)?;
        let scale = channel_scales(parameters, &names, path)?;
        let mut offset = numbers(parameters, "ANALOG", "OFFSET", channels, 0.0, path)?;
        if unsigned {
            for offset in &mut offset {
                if *offset < 0.0 {
                    *offset += 65536.0;
                }
            }
        }
        Ok(AnalogSetup {
            channels,
            per_frame,
            rate_hz,
            labels: names,
            units,
            unsigned,
            gen_scale,
            scale,
            offset,
        })
    }
}

/// The number of channels (ANALOG:USED, else the header's words 3 and 10) and of samples
/// per frame (header word 3 over the channels).
fn analog_counts(
    parameters: &Parameters,
    header: &Header,
    path: &Path,
) -> Result<(usize, usize), C3dError> {
    let channels = match parameters.get("ANALOG", "USED") {
        Some(p) => p.count(path)?,
        None => usize::from(header.analog_total)
            .checked_div(usize::from(header.analog_per_frame.max(1)))
            .unwrap_or(0),
    };
    if channels == 0 {
        return Ok((0, 0));
    }
    let total = usize::from(header.analog_total);
    if total % channels != 0 {
        return Err(C3dError::new(path, format!("header word 3: {total} analog samples per frame is not a multiple of ANALOG:USED = {channels}")).at(4));
    }
    Ok((channels, total / channels))
}

/// ANALOG:RATE when there are channels, else `derived` (the frame rate × samples per
/// frame); positive when there are channels, Hz.
fn analog_rate(
    parameters: &Parameters,
    channels: usize,
    derived: f64,
    path: &Path,
) -> Result<f64, C3dError> {
    let parameter = parameters.get("ANALOG", "RATE");
    let rate = match parameter {
        Some(p) if channels > 0 => p.number(path)?,
        _ => derived,
    };
    if channels > 0 && !(rate.is_finite() && rate > 0.0) {
        return Err(parameter
            .map(|p| p.error(path, format!("must be a positive number, not {rate}")))
            .unwrap_or_else(|| C3dError::new(path, "no analog rate").at(4)));
    }
    Ok(rate)
}

/// ANALOG:GEN_SCALE (1 when absent): finite and non-zero.
fn gen_scale(parameters: &Parameters, path: &Path) -> Result<f64, C3dError> {
    let Some(p) = parameters.get("ANALOG", "GEN_SCALE") else {
        return Ok(1.0);
    };
    let value = p.number(path)?;
    // it multiplies every channel: NaN or 0 would silently blank them all
    if !value.is_finite() || value == 0.0 {
        return Err(p.error(
            path,
            format!("must be a finite non-zero number, not {value}"),
        ));
    }
    Ok(value)
}

/// ANALOG:SCALE (then SCALE2, …) of each channel, 1 where they run out. A non-finite
/// scale is refused naming the channel (and one past the channels as before, naming the
/// parameter); a zero one is kept, and refused where the channel is used ([`check_scale`]):
/// a file may zero the channels nobody recorded.
fn channel_scales(
    parameters: &Parameters,
    labels: &[String],
    path: &Path,
) -> Result<Vec<f64>, C3dError> {
    let scales = continued(parameters, "ANALOG", "SCALE", labels.len(), |p| {
        p.numbers(path)
    })?;
    for (c, (value, p)) in scales.iter().enumerate() {
        if !value.is_finite() {
            return Err(p.error(
                path,
                format!(
                    "channel {} '{}': the scale {value} is not a finite number",
                    c + 1,
                    labels[c]
                ),
            ));
        }
    }
    numbers(parameters, "ANALOG", "SCALE", labels.len(), 1.0, path)
}

/// Refuses analog channel `c` (0-based) when its ANALOG:SCALE is 0: every value of it would
/// read 0 (a plate's force 0 N) whatever was recorded. `user` says what reads the channel.
pub(super) fn check_scale(
    parameters: &Parameters,
    analogs: &Analogs,
    c: usize,
    user: &str,
    path: &Path,
) -> Result<(), C3dError> {
    if analogs.scales.get(c) != Some(&0.0) {
        return Ok(());
    }
    let scales = continued(parameters, "ANALOG", "SCALE", c + 1, |p| p.numbers(path))?;
    let label = analogs.labels.get(c).map_or("", String::as_str);
    let message = format!(
        "channel {} '{label}' ({user}): the scale is 0, which reads every value of the \
         channel as 0; give the channel's scale (units per count or volt)",
        c + 1
    );
    Err(match scales.get(c) {
        Some((_, p)) => p.error(path, message),
        None => C3dError::new(path, message).in_parameter("ANALOG:SCALE"),
    })
}

/// Up to `count` values of `group:name`, then of `name2`, `name3`, … (how C3D continues
/// an array past 255 entries), each with the parameter it came from. Stops at the first
/// missing or empty continuation.
fn continued<'p, T>(
    parameters: &'p Parameters,
    group: &str,
    name: &str,
    count: usize,
    read: impl Fn(&'p Parameter) -> Result<Vec<T>, C3dError>,
) -> Result<Vec<(T, &'p Parameter)>, C3dError> {
    let mut out = Vec::with_capacity(count);
    let mut suffix = 1;
    while out.len() < count {
        let full = if suffix == 1 {
            name.to_string()
        } else {
            format!("{name}{suffix}")
        };
        let Some(p) = parameters.get(group, &full) else {
            break;
        };
        let values = read(p)?;
        let before = out.len();
        out.extend(values.into_iter().take(count - before).map(|v| (v, p)));
        suffix += 1;
        if out.len() == before {
            break;
        }
    }
    Ok(out)
}

/// `count` strings from `group:name`, then `name2`, `name3`, …; `default<n>` (1-based) where
/// they run out (an empty default leaves them empty).
fn labels(
    parameters: &Parameters,
    group: &str,
    name: &str,
    count: usize,
    default: &str,
    path: &Path,
) -> Result<Vec<String>, C3dError> {
    let mut out: Vec<String> = continued(parameters, group, name, count, |p| p.strings(path))?
        .into_iter()
        .map(|(label, _)| label)
        .collect();
    while out.len() < count {
        out.push(if default.is_empty() {
            String::new()
        } else {
            format!("{default}{}", out.len() + 1)
        });
    }
    Ok(out)
}

/// `count` numbers from `group:name`, `name2`, …, `default` where they run out; each finite.
fn numbers(
    parameters: &Parameters,
    group: &str,
    name: &str,
    count: usize,
    default: f64,
    path: &Path,
) -> Result<Vec<f64>, C3dError> {
    let finite = |p: &Parameter| {
        let values = p.numbers(path)?;
        if let Some(bad) = values.iter().find(|v| !v.is_finite()) {
            return Err(p.error(path, format!("must be finite numbers, not {bad}")));
        }
        Ok(values)
    };
    let mut out: Vec<f64> = continued(parameters, group, name, count, finite)?
        .into_iter()
        .map(|(value, _)| value)
        .collect();
    out.resize(count, default);
    Ok(out)
}

/// Where the data section starts, checked to hold the header's frames: what is allocated
/// is then bounded by the file.
fn data_bounds(
    bytes: &[u8],
    parameters: &Parameters,
    points: &PointSetup,
    analogs: &AnalogSetup,
    path: &Path,
) -> Result<Layout, C3dError> {
    let word = points.storage.word();
    let (frames, channels, per_frame) = (points.frames, analogs.channels, analogs.per_frame);
    let frame_bytes = (points.count * 4 + channels * per_frame) * word;
    let start = (points.data_start - 1) * 512;
    let needed = frames
        .checked_mul(frame_bytes)
        .and_then(|n| n.checked_add(start));
    match needed {
        Some(n) if n <= bytes.len() => Ok(Layout { start, frame_bytes }),
        _ => {
            let message = format!(
                "the {frames} frames of {frame_bytes} bytes ({} points, {channels} analog channels × {per_frame}) need {} bytes from byte {start} (block {}), the file has {}",
                points.count,
                frames.saturating_mul(frame_bytes),
                points.data_start,
                bytes.len()
            );
            Err(match parameters.get("POINT", "DATA_START") {
                Some(p) => p.error(path, message),
                None => C3dError::new(path, message)
                    .at(16)
                    .in_parameter("header word 9 (data start)"),
            })
        }
    }
}

/// Where the frames are in the file.
struct Layout {
    /// Byte of the first frame.
    start: usize,
    frame_bytes: usize,
}

/// The data section's values, of a file whose bounds are checked.
struct Data<'b> {
    bytes: &'b [u8],
    processor: Processor,
    storage: Storage,
}

/// The channels `which` reads, 0-based, ascending: all, or every channel number
/// FORCE_PLATFORM:CHANNEL holds that is one of the file's (the plates check the parameter
/// and refuse a bad entry by name when they are read).
fn stored_channels(parameters: &Parameters, channels: usize, which: AnalogChannels) -> Vec<usize> {
    if which == AnalogChannels::All {
        return (0..channels).collect();
    }
    let listed = parameters
        .get("FORCE_PLATFORM", "CHANNEL")
        .and_then(|p| p.numbers(Path::new("")).ok())
        .unwrap_or_default();
    let mut stored: Vec<usize> = listed
        .into_iter()
        .filter(|v| v.fract() == 0.0 && *v >= 1.0 && *v <= channels as f64)
        .map(|v| v as usize - 1)
        .collect();
    stored.sort_unstable();
    stored.dedup();
    stored
}

/// The points and the scaled analogs (the channels `which` names) of every frame.
pub(super) fn frames(
    bytes: &[u8],
    processor: Processor,
    parameters: &Parameters,
    setup: (PointSetup, AnalogSetup),
    which: AnalogChannels,
    path: &Path,
) -> Result<(Points, Analogs), C3dError> {
    let (points, mut analogs) = setup;
    let layout = data_bounds(bytes, parameters, &points, &analogs, path)?;
    let stored = stored_channels(parameters, analogs.channels, which);
    let data = Data {
        bytes,
        processor,
        storage: points.storage,
    };
    let n = points.frames * points.count;
    let mut out = Points {
        labels: points.labels,
        units: points.units,
        rate_hz: points.rate_hz,
        frames: points.frames,
        xyz: Vec::with_capacity(n),
        residual: Vec::with_capacity(n),
        cameras: Vec::with_capacity(n),
    };
    let mut values = Vec::with_capacity(points.frames * analogs.per_frame * stored.len());
    let word = points.storage.word();
    let all = stored.len() == analogs.channels;
    let (offset, scale) = (analogs.offset.clone(), analogs.scale.clone());
    if !all {
        analogs.offset = stored.iter().map(|&c| offset[c]).collect();
        analogs.scale = stored.iter().map(|&c| scale[c]).collect();
    }
    for f in 0..points.frames {
        let frame_at = layout.start + f * layout.frame_bytes;
        read_points(&data, frame_at, points.count, points.scale, &mut out);
        let analog_at = frame_at + points.count * 4 * word;
        let some = (!all).then_some(stored.as_slice());
        read_analogs(&data, analog_at, &analogs, some, &mut values);
    }
    let analogs = Analogs {
        labels: analogs.labels,
        units: analogs.units,
        rate_hz: analogs.rate_hz,
        per_frame: analogs.per_frame,
        stored,
        values,
        scales: scale,
    };
    Ok((out, analogs))
}

/// Appends a frame's `count` points from byte `at`, each word decoded by one function
/// chosen per frame, not per value (as [`read_analogs`]).
fn read_points(data: &Data, at: usize, count: usize, scale: f64, out: &mut Points) {
    let bytes = &data.bytes[at..at + count * 4 * data.storage.word()];
    let p = data.processor;
    match data.storage {
        Storage::Integer => scale_points(bytes, scale, false, out, |b| f64::from(p.i16(b))),
        Storage::Float => scale_points(bytes, scale, true, out, |b| p.f32(b)),
    }
}

/// [`read_points`] with words of `W` bytes decoded by `decode`; `float`: float storage.
/// The fourth value (integer storage as is; float storage truncated): negative = invalid
/// (NaN), else its low byte × |scale| is the residual and its high byte the camera mask.
fn scale_points<const W: usize>(
    bytes: &[u8],
    scale: f64,
    float: bool,
    out: &mut Points,
    decode: impl Fn([u8; W]) -> f64,
) {
    // floats are stored scaled already
    let point_scale = if float { 1.0 } else { scale };
    let (words, _) = bytes.as_chunks::<W>();
    for point in words.chunks_exact(4) {
        let fourth = decode(point[3]);
        // a float truncated is negative from -1 down (the cast below truncates it); no
        // `trunc()`: without SSE4.1 that is a libm call per point
        let invalid = if float { fourth <= -1.0 } else { fourth < 0.0 };
        if invalid || fourth.is_nan() {
            out.xyz.push([f64::NAN; 3]);
            out.residual.push(f64::NAN);
            out.cameras.push(0);
        } else {
            let w = fourth.min(65535.0) as u16;
            let coordinate = |i: usize| decode(point[i]) * point_scale;
            out.xyz.push([coordinate(0), coordinate(1), coordinate(2)]);
            out.residual.push(f64::from(w & 0xff) * scale.abs());
            out.cameras.push(((w >> 8) & 0x7f) as u8);
        }
    }
}

/// Appends one frame's analog samples from byte `at`: (raw − OFFSET) × SCALE × GEN_SCALE,
/// of every channel or of the `stored` ones (then `setup`'s offsets and scales are theirs,
/// in the same order). The word is decoded by one function chosen per frame, not per value
/// (most of a file is analogs): the signed word, the unsigned one, or the float.
fn read_analogs(
    data: &Data,
    at: usize,
    setup: &AnalogSetup,
    stored: Option<&[usize]>,
    out: &mut Vec<f64>,
) {
    let bytes = &data.bytes[at..at + setup.per_frame * setup.channels * data.storage.word()];
    let p = data.processor;
    match (data.storage, setup.unsigned) {
        (Storage::Integer, true) => {
            scale_analogs(bytes, setup, stored, out, |b| f64::from(p.u16(b)))
        }
        (Storage::Integer, false) => {
            scale_analogs(bytes, setup, stored, out, |b| f64::from(p.i16(b)))
        }
        (Storage::Float, _) => scale_analogs(bytes, setup, stored, out, |b| p.f32(b)),
    }
}

/// [`read_analogs`] with words of `W` bytes decoded by `decode`.
fn scale_analogs<const W: usize>(
    bytes: &[u8],
    setup: &AnalogSetup,
    stored: Option<&[usize]>,
    out: &mut Vec<f64>,
    decode: impl Fn([u8; W]) -> f64,
) {
    let (words, _) = bytes.as_chunks::<W>();
    let samples = words.chunks_exact(setup.channels.max(1));
    let gen_scale = setup.gen_scale;
    let Some(stored) = stored else {
        // OFFSET and SCALE have a value per channel (defaults filled in)
        debug_assert!(setup.offset.len() == setup.channels && setup.scale.len() == setup.channels);
        for sample in samples {
            for ((word, offset), scale) in sample.iter().zip(&setup.offset).zip(&setup.scale) {
                out.push((decode(*word) - offset) * scale * gen_scale);
            }
        }
        return;
    };
    for sample in samples {
        for ((&c, offset), scale) in stored.iter().zip(&setup.offset).zip(&setup.scale) {
            out.push((decode(sample[c]) - offset) * scale * gen_scale);
        }
    }
}
