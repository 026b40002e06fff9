//! Hostile C3D files (issue 21, "silent garbage"), built from the real files of data/ by
//! patching their bytes: the seeds of `gait/tests/fuzz_c3d.rs` and the inputs of the tests
//! (of gait-data and of the harness) that check each is refused or bridged by name.

use gait_data::c3d::{C3d, ReadOptions};
use std::io::Read;
use std::path::Path;

/// The bytes of `name` from `data/<archive>`.
pub fn real(archive: &str, name: &str) -> Vec<u8> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../data")
        .join(archive);
    let mut zip = zip::ZipArchive::new(std::fs::File::open(path).unwrap()).unwrap();
    let mut bytes = Vec::new();
    zip.by_name(name).unwrap().read_to_end(&mut bytes).unwrap();
    bytes
}

/// Every file of the C3D archives of data/ (c3d-samples, then kineticstoolkit's walk), as
/// (name in its archive, bytes).
pub fn real_files() -> Vec<(String, Vec<u8>)> {
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data");
    let mut out = Vec::new();
    for archive in [
        "c3d-samples/c3d-samples.zip",
        "kineticstoolkit-c3d/walk.c3d.zip",
    ] {
        let f = std::fs::File::open(data.join(archive)).unwrap();
        let mut zip = zip::ZipArchive::new(f).unwrap();
        for i in 0..zip.len() {
            let mut entry = zip.by_index(i).unwrap();
            let mut bytes = Vec::new();
            entry.read_to_end(&mut bytes).unwrap();
            out.push((entry.name().to_string(), bytes));
        }
    }
    out
}

pub fn walk_bytes() -> Vec<u8> {
    real("kineticstoolkit-c3d/walk.c3d.zip", "walk.c3d")
}

pub fn type4_bytes() -> Vec<u8> {
    real("c3d-samples/c3d-samples.zip", "TYPE-4.C3D")
}

fn parse(bytes: &[u8]) -> C3d {
    C3d::parse(bytes, Path::new("seed.c3d"), ReadOptions::default()).unwrap()
}

/// Byte offset of a parameter record's dimensions: name length, group id, name, next-record
/// offset (2), type, number of dimensions.
fn dimensions_at(c3d: &C3d, group: &str, name: &str) -> usize {
    let p = c3d.parameters.get(group, name).expect(name);
    p.offset + 2 + name.len() + 2 + 2
}

/// Byte offset of a parameter's data.
pub fn data_at(c3d: &C3d, group: &str, name: &str) -> usize {
    let p = c3d.parameters.get(group, name).expect(name);
    dimensions_at(c3d, group, name) + p.dimensions.len()
}

/// walk.c3d (Intel floats) with the float at `at` replaced.
fn put_f32(bytes: &mut [u8], at: usize, value: f32) {
    bytes[at..at + 4].copy_from_slice(&value.to_le_bytes());
}

/// walk.c3d with ANALOG:GEN_SCALE = `value`.
pub fn gen_scale(value: f32) -> Vec<u8> {
    let mut bytes = walk_bytes();
    let at = data_at(&parse(&bytes), "ANALOG", "GEN_SCALE");
    put_f32(&mut bytes, at, value);
    bytes
}

/// The 0-based analog channel of walk.c3d labelled `label`.
pub fn walk_channel(label: &str) -> usize {
    let c3d = parse(&walk_bytes());
    let found: Vec<usize> = (0..c3d.analogs.labels.len())
        .filter(|&c| c3d.analogs.labels[c] == label)
        .collect();
    assert_eq!(found.len(), 1, "{label}");
    found[0]
}

/// walk.c3d with ANALOG:SCALE of channel `c` (0-based) = `value` (walk.c3d's 248 scales are
/// floats in the one parameter SCALE).
pub fn analog_scale(c: usize, value: f32) -> Vec<u8> {
    let mut bytes = walk_bytes();
    let c3d = parse(&bytes);
    let scale = c3d.parameters.get("ANALOG", "SCALE").unwrap();
    assert!(matches!(&scale.values, gait_data::c3d::Values::Floats(v) if v.len() > c));
    let at = data_at(&c3d, "ANALOG", "SCALE") + 4 * c;
    put_f32(&mut bytes, at, value);
    bytes
}

/// walk.c3d with plate 1's first CORNERS (or ORIGIN) value NaN.
pub fn plate_geometry_nan(name: &str) -> Vec<u8> {
    let mut bytes = walk_bytes();
    let at = data_at(&parse(&bytes), "FORCE_PLATFORM", name);
    put_f32(&mut bytes, at, f32::NAN);
    bytes
}

/// TYPE-4.C3D (one TYPE 4 plate, DEC floats) with its 6 × 6 × 1 CAL_MATRIX declared
/// 4 × 9 × 1: the same 36 values, which a reader taking 6 × 6 blocks reads unchanged.
pub fn cal_matrix_4x9() -> Vec<u8> {
    let mut bytes = type4_bytes();
    let c3d = parse(&bytes);
    assert_eq!(
        c3d.parameters
            .get("FORCE_PLATFORM", "CAL_MATRIX")
            .unwrap()
            .dimensions,
        [6, 6, 1]
    );
    let at = dimensions_at(&c3d, "FORCE_PLATFORM", "CAL_MATRIX");
    bytes[at..at + 2].copy_from_slice(&[4, 9]);
    bytes
}

/// TYPE-4.C3D with its CAL_MATRIX's row 2, column 3 a DEC reserved operand (NaN).
pub fn cal_matrix_nan() -> Vec<u8> {
    let mut bytes = type4_bytes();
    let at = data_at(&parse(&bytes), "FORCE_PLATFORM", "CAL_MATRIX") + 4 * (1 + 6 * 2);
    bytes[at..at + 4].copy_from_slice(&[0x00, 0x80, 0, 0]);
    bytes
}

/// walk.c3d with POINT:LABELS entry `from` renamed `to` (padded to the label width).
pub fn relabel(from: &str, to: &str) -> Vec<u8> {
    let mut bytes = walk_bytes();
    let c3d = parse(&bytes);
    let width = c3d.parameters.get("POINT", "LABELS").unwrap().dimensions[0];
    let k = c3d.points.index(from).expect(from);
    let at = data_at(&c3d, "POINT", "LABELS") + k * width;
    let mut label = to.as_bytes().to_vec();
    label.resize(width, b' ');
    bytes[at..at + width].copy_from_slice(&label);
    bytes
}

/// The byte offset of frame `f` (0-based) of walk.c3d's data section, the frame size, the
/// number of points and of analog channels.
fn frame_layout(c3d: &C3d, f: usize) -> (usize, usize, usize) {
    let start = c3d
        .parameters
        .get("POINT", "DATA_START")
        .unwrap()
        .count(Path::new("seed"))
        .unwrap();
    let (points, channels) = (c3d.points.labels.len(), c3d.analogs.labels.len());
    let frame_bytes = (points * 4 + channels * c3d.analogs.per_frame) * 4;
    ((start - 1) * 512 + f * frame_bytes, points, channels)
}

/// The first frame of walk.c3d at or after `time_s`.
pub fn frame_at(c3d: &C3d, time_s: f64) -> usize {
    (0..c3d.points.frames)
        .find(|&f| c3d.frame_time(f) >= time_s - 1e-9)
        .unwrap()
}

/// walk.c3d with every analog sample of plate `plate`'s channels NaN for `frames` frames
/// from `from_s` (the right stance on plate 4 is 1.661–2.364 s).
pub fn plate_samples_nan(plate: usize, from_s: f64, frames: usize) -> Vec<u8> {
    let mut bytes = walk_bytes();
    let c3d = parse(&bytes);
    let channels = c3d.plates[plate - 1].channels.clone();
    let first = frame_at(&c3d, from_s);
    for f in first..first + frames {
        let (at, points, width) = frame_layout(&c3d, f);
        for s in 0..c3d.analogs.per_frame {
            for &c in &channels {
                put_f32(&mut bytes, at + (points * 4 + s * width + c) * 4, f32::NAN);
            }
        }
    }
    bytes
}

/// walk.c3d with marker `marker`'s x at the frame at `time_s` moved by `delta` mm (a flipped
/// exponent byte puts it near 2·10¹¹).
pub fn marker_shift(marker: &str, time_s: f64, delta: f32) -> Vec<u8> {
    let mut bytes = walk_bytes();
    let c3d = parse(&bytes);
    let p = c3d.points.index(marker).expect(marker);
    let (at, _, _) = frame_layout(&c3d, frame_at(&c3d, time_s));
    let at = at + p * 16;
    let x = f32::from_le_bytes(bytes[at..at + 4].try_into().unwrap());
    put_f32(&mut bytes, at, x + delta);
    bytes
}

/// Every hostile file, named, for the fuzzer's corpus.
pub fn all() -> Vec<(String, Vec<u8>)> {
    vec![
        ("gen_scale_nan.c3d".into(), gen_scale(f32::NAN)),
        ("gen_scale_zero.c3d".into(), gen_scale(0.0)),
        ("corners_nan.c3d".into(), plate_geometry_nan("CORNERS")),
        ("origin_nan.c3d".into(), plate_geometry_nan("ORIGIN")),
        ("cal_matrix_4x9.c3d".into(), cal_matrix_4x9()),
        ("cal_matrix_nan.c3d".into(), cal_matrix_nan()),
        ("duplicate_rhee.c3d".into(), relabel("LTHI", "RHEE")),
        (
            "plate4_nan_5_frames.c3d".into(),
            plate_samples_nan(4, 2.0, 5),
        ),
        ("rajc_far.c3d".into(), marker_shift("RAJC", 2.0, 2e11)),
        (
            "scale_zero_fz1.c3d".into(),
            analog_scale(walk_channel("Force.Fz1"), 0.0),
        ),
        (
            "scale_zero_emg7.c3d".into(),
            analog_scale(walk_channel("Sensor 7.IM EMG7"), 0.0),
        ),
    ]
}
