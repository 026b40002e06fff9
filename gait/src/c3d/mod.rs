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
//! Format User Guide") directly, in this module's files, with no new dependency.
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
//!   OFFSET is read unsigned too), or the float. A non-finite SCALE is refused naming the
//!   channel; a SCALE of 0 (every value 0) is refused where the channel is read: a force
//!   plate's channels when the file is read, any other channel by [`C3d::analog_channel`]
//!   (`harness emg`, and `harness c3d --output`, which writes every channel).
//! - Events: EVENT:USED, CONTEXTS, LABELS, TIMES (minutes, seconds) → time in s from the
//!   start of the recording (frame 1 at 0 s).
//! - Mass, the first of PROCESSING:Bodymass, PROCESSING:BodyMass, SUBJECTS:MASS,
//!   SUBJECT:MASS, SUBJECT:WEIGHT (kg, as stored) that holds one positive number.
//!
//! # Limits
//! Only a regular file is read (a FIFO, a device or a symlink to one is refused), and one
//! larger than [`ReadOptions::max_file_bytes`] (default 512 MiB) is refused, counting the
//! bytes read ([`harness_base::input_file`]); the header's frames × frame size must fit in the file after the data start, so
//! what is allocated is bounded by the file size. No input makes the reader panic (see
//! `gait/tests/fuzz_c3d.rs`). Files of more than 65535 frames are read through
//! TRIAL:ACTUAL_START_FIELD/END_FIELD. Not read: rotations (the ROTATION group), the
//! header's event section (the EVENT group is).

mod bytes;
mod error;
pub mod export;
mod parameters;
pub mod plates;
mod read;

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
    /// The analog channels whose values are read.
    pub analogs: AnalogChannels,
}

/// Which analog channels [`C3d::parse`] decodes (every channel's label, unit and scale
/// is read either way).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AnalogChannels {
    /// Every channel (`harness c3d`, `harness emg`).
    All,
    /// Only the channels FORCE_PLATFORM:CHANNEL names: a gait trial's runs read nothing
    /// else, and most of a file is often other channels (walk.c3d: 24 of its 248). Any
    /// other channel reads as not read ([`C3d::analog_channel`] refuses it by name).
    Plates,
}

/// The default [`ReadOptions::cop_threshold_n`], N.
pub const DEFAULT_COP_THRESHOLD_N: f64 = 20.0;

impl ReadOptions {
    /// `max_file_bytes` as the limit of reading a C3D file.
    pub fn limit(&self) -> harness_base::input_file::Limit {
        harness_base::input_file::Limit::new("a C3D file", self.max_file_bytes)
    }
}

impl Default for ReadOptions {
    fn default() -> ReadOptions {
        ReadOptions {
            max_file_bytes: 512 << 20,
            cop_threshold_n: DEFAULT_COP_THRESHOLD_N,
            analogs: AnalogChannels::All,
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
    /// The channels whose values are held ([`ReadOptions::analogs`]), 0-based, ascending:
    /// every channel unless the file was read for its plates only.
    pub stored: Vec<usize>,
    /// Value of the k-th channel of `stored` at sample s: `values[s * stored.len() + k]`
    /// (with every channel stored, channel c at `values[s * labels.len() + c]`).
    pub values: Vec<f64>,
    /// ANALOG:SCALE (then SCALE2, …) of each channel, 1 where the file gives none. A channel
    /// of scale 0 reads 0 throughout: [`C3d::analog_channel`] and the plates refuse it.
    pub scales: Vec<f64>,
}

impl Analogs {
    /// Number of samples per channel (0 when no channel is held).
    pub fn samples(&self) -> usize {
        self.values
            .len()
            .checked_div(self.stored.len())
            .unwrap_or(0)
    }

    /// Where channel `c`'s values are among the [`Analogs::stored`] ones; `None` when
    /// they were not read.
    pub fn stored_index(&self, c: usize) -> Option<usize> {
        self.stored.binary_search(&c).ok()
    }

    /// Channel `c` over all samples; empty when its values were not read
    /// ([`C3d::analog_channel`] says so by name).
    pub fn channel(&self, c: usize) -> Vec<f64> {
        let (Some(k), n) = (self.stored_index(c), self.stored.len()) else {
            return Vec::new();
        };
        (0..self.samples())
            .map(|s| self.values[s * n + k])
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
    /// ([`harness_base::input_file`]).
    pub fn read_with(path: &Path, options: ReadOptions) -> Result<C3d, C3dError> {
        let bytes = harness_base::input_file::read(path, options.limit())
            .map_err(|e| C3dError::new(path, e.reason))?;
        C3d::parse(&bytes, path, options)
    }

    /// Parses the bytes of a C3D file; `source` is the file named in errors.
    pub fn parse(bytes: &[u8], source: &Path, options: ReadOptions) -> Result<C3d, C3dError> {
        let path = source;
        let start = read::parameter_start(bytes, path, options)?;
        let (processor, parameters) = parameters::parse(bytes, start, path)?;
        let header = read::Header::read(bytes, processor);
        let point_setup = read::PointSetup::read(&parameters, &header, path)?;
        let analog_setup =
            read::AnalogSetup::read(&parameters, &header, point_setup.rate_hz, path)?;
        let (storage, first_frame) = (point_setup.storage, point_setup.first_frame);
        let (points, analogs) = read::frames(
            bytes,
            processor,
            &parameters,
            (point_setup, analog_setup),
            options.analogs,
            path,
        )?;
        let events = events(&parameters, path)?;
        let mass = mass(&parameters, path);
        let plates = plates::read(&parameters, &analogs, options.cop_threshold_n, path)?;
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

    /// Analog channel `c` (0-based) over all samples, refused when its ANALOG:SCALE is 0
    /// (every value would read 0 whatever was recorded) or its values were not read
    /// ([`AnalogChannels::Plates`]); `user` says what reads it, for the error (e.g. `an
    /// EMG channel`).
    pub fn analog_channel(&self, c: usize, user: &str) -> Result<Vec<f64>, C3dError> {
        read::check_scale(&self.parameters, &self.analogs, c, user, &self.source)?;
        if self.analogs.stored_index(c).is_none() {
            let label = self.analogs.labels.get(c).map_or("", String::as_str);
            return Err(C3dError::new(
                &self.source,
                format!(
                    "channel {} '{label}' ({user}): not read (the file was read for its force \
                     plates' channels only)",
                    c + 1
                ),
            ));
        }
        Ok(self.analogs.channel(c))
    }

    /// Time of analog sample `s`, s from the start of the recording.
    pub fn analog_time(&self, s: usize) -> f64 {
        self.frame_time(0) + s as f64 / self.analogs.rate_hz
    }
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
