//! A C3D reader: header, parameter section, 3D points (with residuals and camera masks),
//! analog channels (scaled), events, the subject's mass, and force plates of TYPE 1–4
//! turned into the ground reaction on the foot, the centre of pressure and the free moment
//! in the lab frame ([`plates`]).
//!
//! # Why our own reader and not the `c3dio` crate
//! `c3dio` 0.8.0 (MIT/Apache-2.0, 2024-04) was looked at first. It reads the three processor
//! formats, but for this harness it falls short where it matters: its errors name neither the
//! byte offset nor always the parameter; it indexes and unwraps on file contents (a damaged
//! file can panic it); it keeps everything as f32; its force-plate code gives the centre of
//! pressure in plate coordinates only (no CORNERS rotation, no free moment, no threshold) and
//! averages the Kistler TYPE 3 forces into a "CoP"; it refuses a FORCE_PLATFORM:TYPE longer
//! than USED, which the C3D specification allows. Wrapping it would have meant replacing
//! most of it, so this module implements the C3D specification (c3d.org, "The C3D File
//! Format User Guide") directly, in about a thousand lines, with no new dependency.
//!
//! # What is read
//! - Header (block 1): the parameter-section block (byte 1), points, analog samples per
//!   frame, first/last frame, scale, data-start block, frame rate. The parameters
//!   POINT:USED/SCALE/RATE/DATA_START and ANALOG:USED/RATE take precedence when present.
//! - Processor (parameter byte 4): 84 Intel, 85 DEC (VAX F-floating floats, converted
//!   exactly), 86 SGI/MIPS (big-endian). Storage: POINT:SCALE < 0 means floats.
//! - Points: POINT:LABELS, LABELS2, … (as many as POINT:USED), POINT:UNITS (as stored; no
//!   conversion), POINT:RATE. Integer storage: x, y, z = word × POINT:SCALE. The fourth word
//!   (integer storage as is; float storage as the float truncated to an integer): negative =
//!   invalid point (x, y, z and the residual NaN); otherwise the low byte × |POINT:SCALE| is
//!   the residual and the high byte the camera mask (c3d.org, "3D Data – Integer Format":
//!   0x3E10 is cameras 2–6, residual 16 × scale). ezc3d 1.7.2 swaps the two bytes.
//! - Analogs: ANALOG:USED channels, LABELS/LABELS2…, UNITS/UNITS2…, RATE; value =
//!   (raw − OFFSET) × SCALE × GEN_SCALE per channel (SCALE2/OFFSET2… continue past 255
//!   channels); raw is a signed word, or unsigned when ANALOG:FORMAT is `UNSIGNED` (then
//!   OFFSET is read unsigned too), or the float.
//! - Events: EVENT:USED, CONTEXTS, LABELS, TIMES (minutes, seconds) → time in s from the
//!   start of the recording (frame 1 at 0 s).
//! - Mass, the first of PROCESSING:Bodymass, PROCESSING:BodyMass, SUBJECTS:MASS,
//!   SUBJECT:MASS, SUBJECT:WEIGHT (kg, as stored) that holds one positive number.
//!
//! # Limits
//! Only a regular file is read (a FIFO, a device or a symlink to one is refused), and one
//! larger than [`ReadOptions::max_file_bytes`] (default 512 MiB) is refused, counting the
//! bytes read ([`crate::input_file`]); the header's frames × frame size must fit in the file after the data start, so
//! what is allocated is bounded by the file size. No input makes the reader panic (see
//! `harness/tests/fuzz_parsers.rs`). Files of more than 65535 frames are read through
//! TRIAL:ACTUAL_START_FIELD/END_FIELD. Not read: rotations (the ROTATION group), the
//! header's event section (the EVENT group is).

mod bytes;
mod error;
pub mod export;
mod parameters;
pub mod plates;

pub use bytes::{vax_f, Processor};
pub use error::C3dError;
pub use parameters::{Group, Parameter, Parameters, Values};
pub use plates::{ForcePlate, PlateType};

use std::path::{Path, PathBuf};

/// Options of [`C3d::read_with`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReadOptions {
    /// Files larger than this are refused before they are read, bytes.
    pub max_file_bytes: u64,
    /// The centre of pressure and free moment are given only while the vertical force on the
    /// foot exceeds this, N (NaN otherwise).
    pub cop_threshold_n: f64,
}

/// The default [`ReadOptions::cop_threshold_n`], N.
pub const DEFAULT_COP_THRESHOLD_N: f64 = 20.0;

impl ReadOptions {
    /// `max_file_bytes` as the limit of reading a C3D file.
    pub fn limit(&self) -> crate::input_file::Limit {
        crate::input_file::Limit::new("a C3D file", self.max_file_bytes)
    }
}

impl Default for ReadOptions {
    fn default() -> ReadOptions {
        ReadOptions {
            max_file_bytes: 512 << 20,
            cop_threshold_n: DEFAULT_COP_THRESHOLD_N,
        }
    }
}

/// How the data section stores numbers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Storage {
    /// Signed 16-bit words scaled by POINT:SCALE.
    Integer,
    /// 32-bit floats (POINT:SCALE negative).
    Float,
}

/// 3D points: positions in [`Points::units`], frame-major.
#[derive(Debug, Clone, PartialEq)]
pub struct Points {
    /// POINT:LABELS (then LABELS2, …), one per point.
    pub labels: Vec<String>,
    /// POINT:UNITS (e.g. `mm`), empty when absent.
    pub units: String,
    /// Frame rate, Hz.
    pub rate_hz: f64,
    /// Number of frames.
    pub frames: usize,
    /// Position of point p at frame f: `xyz[f * labels.len() + p]`; NaN when invalid.
    pub xyz: Vec<[f64; 3]>,
    /// Residual in `units`, same indexing; NaN when invalid.
    pub residual: Vec<f64>,
    /// Camera mask (bit 0 = camera 1), same indexing; 0 when invalid.
    pub cameras: Vec<u8>,
}

impl Points {
    /// Index of the point called `label` (exact).
    pub fn index(&self, label: &str) -> Option<usize> {
        self.labels.iter().position(|l| l == label)
    }

    /// Trajectory of point `p` over all frames.
    pub fn trajectory(&self, p: usize) -> Vec<[f64; 3]> {
        let n = self.labels.len();
        (0..self.frames).map(|f| self.xyz[f * n + p]).collect()
    }
}

/// Analog channels, scaled, sample-major.
#[derive(Debug, Clone, PartialEq)]
pub struct Analogs {
    /// ANALOG:LABELS (then LABELS2, …), one per channel; `A<n>` where missing.
    pub labels: Vec<String>,
    /// ANALOG:UNITS, one per channel; empty where missing.
    pub units: Vec<String>,
    /// Sample rate, Hz.
    pub rate_hz: f64,
    /// Samples per 3D frame.
    pub per_frame: usize,
    /// Value of channel c at sample s: `values[s * labels.len() + c]`.
    pub values: Vec<f64>,
}

impl Analogs {
    /// Number of samples per channel.
    pub fn samples(&self) -> usize {
        self.values
            .len()
            .checked_div(self.labels.len())
            .unwrap_or(0)
    }

    /// Channel `c` over all samples.
    pub fn channel(&self, c: usize) -> Vec<f64> {
        let n = self.labels.len();
        (0..self.samples())
            .map(|s| self.values[s * n + c])
            .collect()
    }
}

/// One event of the EVENT group.
#[derive(Debug, Clone, PartialEq)]
pub struct Event {
    /// EVENT:CONTEXTS (e.g. `Left`).
    pub context: String,
    /// EVENT:LABELS (e.g. `Foot Strike`).
    pub label: String,
    /// From EVENT:TIMES (minutes × 60 + seconds), s from the start of the recording.
    pub time_s: f64,
}

/// A C3D file as read.
#[derive(Debug, Clone, PartialEq)]
pub struct C3d {
    /// The file it was read from.
    pub source: PathBuf,
    /// The processor format.
    pub processor: Processor,
    /// The storage of the data section.
    pub storage: Storage,
    /// The header's first frame (1-based frame number of the first stored frame).
    pub first_frame: usize,
    /// The 3D points.
    pub points: Points,
    /// The analog channels.
    pub analogs: Analogs,
    /// The events, in file order.
    pub events: Vec<Event>,
    /// The subject's mass, kg, and the parameter it came from.
    pub mass: Option<(f64, String)>,
    /// The force plates of FORCE_PLATFORM:USED, computed.
    pub plates: Vec<ForcePlate>,
    /// The whole parameter section.
    pub parameters: Parameters,
}

impl C3d {
    /// Reads a C3D file with the default options.
    pub fn read(path: &Path) -> Result<C3d, C3dError> {
        C3d::read_with(path, ReadOptions::default())
    }

    /// Reads a C3D file: a regular file of at most `options.max_file_bytes`
    /// ([`crate::input_file`]).
    pub fn read_with(path: &Path, options: ReadOptions) -> Result<C3d, C3dError> {
        let bytes = crate::input_file::read(path, options.limit())
            .map_err(|e| C3dError::new(path, e.reason))?;
        C3d::parse(&bytes, path, options)
    }

    /// Parses the bytes of a C3D file; `source` is the file named in errors.
    pub fn parse(bytes: &[u8], source: &Path, options: ReadOptions) -> Result<C3d, C3dError> {
        let path = source;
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
        let (processor, parameters) = parameters::parse(bytes, (parameter_block - 1) * 512, path)?;
        let header = Header::read(bytes, processor);
        let find = |group: &str, name: &str| parameters.get(group, name);
        let header_error = |at: usize, message: String| C3dError::new(path, message).at(at);

        // points
        let point_count = match find("POINT", "USED") {
            Some(p) => p.count(path)?,
            None => usize::from(header.points),
        };
        let scale = match find("POINT", "SCALE") {
            Some(p) => p.number(path)?,
            None => header.scale,
        };
        if !scale.is_finite() || scale == 0.0 {
            let e = header_error(
                12,
                format!("the point scale must be a finite non-zero number, not {scale}"),
            );
            return Err(match find("POINT", "SCALE") {
                Some(p) => p.error(path, e.message),
                None => e,
            });
        }
        let storage = if scale < 0.0 {
            Storage::Float
        } else {
            Storage::Integer
        };
        let rate_hz = match find("POINT", "RATE") {
            Some(p) => p.number(path)?,
            None => header.rate,
        };
        if !(rate_hz.is_finite() && rate_hz > 0.0) {
            let message = format!("the frame rate must be a positive number, not {rate_hz}");
            return Err(match find("POINT", "RATE") {
                Some(p) => p.error(path, message),
                None => header_error(20, message),
            });
        }
        let data_start = match find("POINT", "DATA_START") {
            Some(p) => p.count(path)?,
            None => usize::from(header.data_start),
        };
        if data_start == 0 {
            return Err(header_error(16, "the data section is at block 0".into())
                .in_parameter("POINT:DATA_START"));
        }
        if usize::from(header.last_frame) + 1 < usize::from(header.first_frame) {
            return Err(header_error(
                6,
                format!(
                    "the last frame ({}) is before the first ({})",
                    header.last_frame, header.first_frame
                ),
            ));
        }
        let (first_frame, frames) = frame_range(&parameters, &header, path)?;
        let point_labels = labels(&parameters, "POINT", "LABELS", point_count, "", path)?;
        let units = match find("POINT", "UNITS") {
            Some(p) => p.strings(path)?.into_iter().next().unwrap_or_default(),
            None => String::new(),
        };

        // analogs
        let channels = match find("ANALOG", "USED") {
            Some(p) => p.count(path)?,
            None => usize::from(header.analog_total)
                .checked_div(usize::from(header.analog_per_frame.max(1)))
                .unwrap_or(0),
        };
        let per_frame = if channels == 0 {
            0
        } else {
            let total = usize::from(header.analog_total);
            if total % channels != 0 {
                return Err(header_error(4, format!("header word 3: {total} analog samples per frame is not a multiple of ANALOG:USED = {channels}")));
            }
            total / channels
        };
        let analog_rate = match find("ANALOG", "RATE") {
            Some(p) if channels > 0 => p.number(path)?,
            _ => rate_hz * per_frame as f64,
        };
        if channels > 0 && !(analog_rate.is_finite() && analog_rate > 0.0) {
            return Err(find("ANALOG", "RATE")
                .map(|p| {
                    p.error(
                        path,
                        format!("must be a positive number, not {analog_rate}"),
                    )
                })
                .unwrap_or_else(|| header_error(4, "no analog rate".into())));
        }
        let analog_labels = labels(&parameters, "ANALOG", "LABELS", channels, "A", path)?;
        let analog_units = labels(&parameters, "ANALOG", "UNITS", channels, "", path)?;
        let unsigned = match find("ANALOG", "FORMAT") {
            Some(p) => p
                .strings(path)?
                .first()
                .is_some_and(|s| s.eq_ignore_ascii_case("UNSIGNED")),
            None => false,
        };
        let gen_scale = match find("ANALOG", "GEN_SCALE") {
            Some(p) => {
                let value = p.number(path)?;
                // it multiplies every channel: NaN or 0 would silently blank them all
                if !value.is_finite() || value == 0.0 {
                    return Err(p.error(
                        path,
                        format!("must be a finite non-zero number, not {value}"),
                    ));
                }
                value
            }
            None => 1.0,
        };
        let analog_scale = numbers(&parameters, "ANALOG", "SCALE", channels, 1.0, path)?;
        let mut analog_offset = numbers(&parameters, "ANALOG", "OFFSET", channels, 0.0, path)?;
        if unsigned {
            for offset in &mut analog_offset {
                if *offset < 0.0 {
                    *offset += 65536.0;
                }
            }
        }

        // the data section: bounded by the file before anything is allocated
        let word = match storage {
            Storage::Integer => 2,
            Storage::Float => 4,
        };
        let values_per_frame = point_count * 4 + channels * per_frame;
        let frame_bytes = values_per_frame * word;
        let start = (data_start - 1) * 512;
        let needed = frames
            .checked_mul(frame_bytes)
            .and_then(|n| n.checked_add(start));
        match needed {
            Some(n) if n <= bytes.len() => {}
            _ => {
                let message = format!(
                    "the {frames} frames of {frame_bytes} bytes ({point_count} points, {channels} analog channels × {per_frame}) need {} bytes from byte {start} (block {data_start}), the file has {}",
                    frames.saturating_mul(frame_bytes),
                    bytes.len()
                );
                return Err(match find("POINT", "DATA_START") {
                    Some(p) => p.error(path, message),
                    None => C3dError::new(path, message)
                        .at(16)
                        .in_parameter("header word 9 (data start)"),
                });
            }
        }
        let read_value = |at: usize| -> f64 {
            match storage {
                Storage::Integer => f64::from(processor.i16([bytes[at], bytes[at + 1]])),
                Storage::Float => {
                    processor.f32([bytes[at], bytes[at + 1], bytes[at + 2], bytes[at + 3]])
                }
            }
        };
        let mut xyz = Vec::with_capacity(frames * point_count);
        let mut residual = Vec::with_capacity(frames * point_count);
        let mut cameras = Vec::with_capacity(frames * point_count);
        let mut values = Vec::with_capacity(frames * per_frame * channels);
        let point_scale = if storage == Storage::Integer {
            scale
        } else {
            1.0
        };
        for f in 0..frames {
            let frame_at = start + f * frame_bytes;
            for p in 0..point_count {
                let at = frame_at + p * 4 * word;
                let coordinate = |i: usize| read_value(at + i * word) * point_scale;
                let fourth = match storage {
                    Storage::Integer => read_value(at + 3 * word),
                    Storage::Float => read_value(at + 3 * word).trunc(),
                };
                if fourth < 0.0 || fourth.is_nan() {
                    xyz.push([f64::NAN; 3]);
                    residual.push(f64::NAN);
                    cameras.push(0);
                } else {
                    let w = fourth.min(65535.0) as u16;
                    xyz.push([coordinate(0), coordinate(1), coordinate(2)]);
                    residual.push(f64::from(w & 0xff) * scale.abs());
                    cameras.push(((w >> 8) & 0x7f) as u8);
                }
            }
            for s in 0..per_frame {
                for c in 0..channels {
                    let at = frame_at + (point_count * 4 + s * channels + c) * word;
                    let raw = match storage {
                        Storage::Integer if unsigned => {
                            f64::from(processor.u16([bytes[at], bytes[at + 1]]))
                        }
                        _ => read_value(at),
                    };
                    values.push((raw - analog_offset[c]) * analog_scale[c] * gen_scale);
                }
            }
        }
        let points = Points {
            labels: point_labels,
            units,
            rate_hz,
            frames,
            xyz,
            residual,
            cameras,
        };
        let analogs = Analogs {
            labels: analog_labels,
            units: analog_units,
            rate_hz: analog_rate,
            per_frame,
            values,
        };
        let events = events(&parameters, path)?;
        let mass = mass(&parameters, path);
        let plates = plates::read(
            &parameters,
            &points,
            &analogs,
            options.cop_threshold_n,
            path,
        )?;
        Ok(C3d {
            source: source.to_path_buf(),
            processor,
            storage,
            first_frame,
            points,
            analogs,
            events,
            mass,
            plates,
            parameters,
        })
    }

    /// Time of 3D frame `f` (0-based among the stored frames), s from the start of the
    /// recording (frame 1 at 0 s).
    pub fn frame_time(&self, f: usize) -> f64 {
        (self.first_frame.saturating_sub(1) + f) as f64 / self.points.rate_hz
    }

    /// Time of analog sample `s`, s from the start of the recording.
    pub fn analog_time(&self, s: usize) -> f64 {
        self.frame_time(0) + s as f64 / self.analogs.rate_hz
    }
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

/// The header words the reader uses (1-based word n at byte 2(n − 1)).
struct Header {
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
    fn read(b: &[u8], p: Processor) -> Header {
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
        let strings = p.strings(path)?;
        let before = out.len();
        out.extend(strings.into_iter().take(count - before));
        suffix += 1;
        if out.len() == before {
            break;
        }
    }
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
        let values = p.numbers(path)?;
        if let Some(bad) = values.iter().find(|v| !v.is_finite()) {
            return Err(p.error(path, format!("must be finite numbers, not {bad}")));
        }
        let before = out.len();
        out.extend(values.into_iter().take(count - before));
        suffix += 1;
        if out.len() == before {
            break;
        }
    }
    out.resize(count, default);
    Ok(out)
}

fn events(parameters: &Parameters, path: &Path) -> Result<Vec<Event>, C3dError> {
    let Some(times) = parameters.get("EVENT", "TIMES") else {
        return Ok(Vec::new());
    };
    let values = times.numbers(path)?;
    let available = values.len() / 2;
    let used = match parameters.get("EVENT", "USED") {
        Some(p) => p.count(path)?,
        None => available,
    };
    if used > available {
        return Err(times.error(
            path,
            format!("holds {available} times, EVENT:USED says {used}"),
        ));
    }
    let contexts = match parameters.get("EVENT", "CONTEXTS") {
        Some(p) => p.strings(path)?,
        None => Vec::new(),
    };
    let labels = match parameters.get("EVENT", "LABELS") {
        Some(p) => p.strings(path)?,
        None => Vec::new(),
    };
    let mut out = Vec::with_capacity(used);
    for i in 0..used {
        let time_s = values[2 * i] * 60.0 + values[2 * i + 1];
        if !time_s.is_finite() {
            return Err(times.error(path, format!("event {}: time is not finite", i + 1)));
        }
        out.push(Event {
            context: contexts.get(i).cloned().unwrap_or_default(),
            label: labels.get(i).cloned().unwrap_or_default(),
            time_s,
        });
    }
    Ok(out)
}

/// The parameters looked at for the subject's mass, in order.
pub const MASS_PARAMETERS: [(&str, &str); 5] = [
    ("PROCESSING", "Bodymass"),
    ("PROCESSING", "BodyMass"),
    ("SUBJECTS", "MASS"),
    ("SUBJECT", "MASS"),
    ("SUBJECT", "WEIGHT"),
];

fn mass(parameters: &Parameters, path: &Path) -> Option<(f64, String)> {
    MASS_PARAMETERS.iter().find_map(|(group, name)| {
        let p = parameters.get(group, name)?;
        let value = p.number(path).ok()?;
        (value.is_finite() && value > 0.0).then(|| (value, p.full_name.clone()))
    })
}
