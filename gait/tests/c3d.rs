//! The C3D reader on real files: the c3d.org Sample01 trial in Intel integer, DEC float and
//! SGI float storage gives the same numbers; walk.c3d's AMTI plates carry about one body
//! weight with the CoP inside their corners; damaged files are refused with the byte offset
//! and the parameter named; a file over the size limit is refused before it is read; a TYPE 1
//! plate made from the TYPE 2 one reads the same.

use gait_data::c3d::{
    plates, AnalogChannels, C3d, PlateType, Processor, ReadOptions, Storage, Values,
};
use nalgebra::Vector3;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// The bytes of `name` from one of the data/ archives.
fn file(name: &str) -> &'static [u8] {
    static FILES: OnceLock<Vec<(String, Vec<u8>)>> = OnceLock::new();
    let files = FILES.get_or_init(hostile_c3d::real_files);
    &files
        .iter()
        .find(|(n, _)| n == name)
        .unwrap_or_else(|| panic!("{name}"))
        .1
}

fn read(name: &str) -> C3d {
    C3d::parse(file(name), Path::new(name), ReadOptions::default())
        .unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn sample01_is_the_same_in_every_processor_format() {
    let intel = read("Eb015pi.c3d");
    let dec = read("Eb015vr.c3d");
    let sgi = read("Eb015sr.c3d");
    assert_eq!(
        (intel.processor, intel.storage),
        (Processor::Intel, Storage::Integer)
    );
    assert_eq!(
        (dec.processor, dec.storage),
        (Processor::Dec, Storage::Float)
    );
    assert_eq!(
        (sgi.processor, sgi.storage),
        (Processor::Mips, Storage::Float)
    );
    for other in [&dec, &sgi] {
        assert_eq!(other.points.labels, intel.points.labels);
        assert_eq!(other.points.frames, intel.points.frames);
        assert_eq!(other.analogs.labels, intel.analogs.labels);
        // the float files hold the integer file's values times POINT:SCALE (0.0833 mm):
        // equal to within float rounding
        for (a, b) in other.points.xyz.iter().zip(&intel.points.xyz) {
            for k in 0..3 {
                assert!(a[k].is_nan() == b[k].is_nan());
                if a[k].is_finite() {
                    assert!((a[k] - b[k]).abs() < 1e-3, "{} vs {}", a[k], b[k]);
                }
            }
        }
        for (a, b) in other.points.residual.iter().zip(&intel.points.residual) {
            assert!(a.is_nan() == b.is_nan() && (a.is_nan() || (a - b).abs() < 1e-6));
        }
        assert_eq!(other.points.cameras, intel.points.cameras);
        for (a, b) in other.analogs.values.iter().zip(&intel.analogs.values) {
            assert!((a - b).abs() < 1e-6 * b.abs().max(1.0), "{a} vs {b}");
        }
    }
    // the DEC and SGI float files are bit for bit the same numbers
    assert_eq!(
        format!("{:?}", dec.points.xyz),
        format!("{:?}", sgi.points.xyz)
    );
    // c3d.org's residual example: word 0x3E10 is cameras 2-6 and residual 16 x 0.0833
    assert_eq!(intel.points.cameras[0], 0x3e);
    assert!((intel.points.residual[0] - 16.0 * 0.083_333_34).abs() < 1e-6);
    assert_eq!(intel.points.units, "mm");
    assert_eq!(intel.points.rate_hz, 50.0);
    assert_eq!(intel.analogs.rate_hz, 200.0);
    let (mass, from) = intel.mass.clone().unwrap();
    assert!((mass - 82.7).abs() < 1e-5 && from == "SUBJECT:WEIGHT");
}

#[test]
fn walk_plates_carry_the_body_with_the_cop_inside_the_corners() {
    let walk = read("walk.c3d");
    assert_eq!(
        (walk.processor, walk.storage),
        (Processor::Intel, Storage::Float)
    );
    assert_eq!(walk.points.labels.len(), 96);
    assert_eq!(walk.points.frames, 221);
    assert_eq!(walk.first_frame, 153);
    assert_eq!(walk.analogs.rate_hz, 2000.0);
    let (mass, from) = walk.mass.clone().unwrap();
    assert!((mass - 73.4).abs() < 1e-5 && from == "PROCESSING:Bodymass");
    assert_eq!(walk.events.len(), 8);
    assert!(walk.events.iter().all(|e| (1.6..3.6).contains(&e.time_s)));
    let weight = mass * 9.81;
    let mut loaded = Vec::new();
    for (i, plate) in walk.plates.iter().enumerate() {
        assert_eq!(plate.kind, PlateType::Type2);
        // AMTI, z down: the plate z axis points down in the lab
        assert!(plate.rotation[(2, 2)] < -0.99);
        let peak = plate
            .force
            .iter()
            .map(|f| f.z)
            .fold(f64::NEG_INFINITY, f64::max);
        if peak < 100.0 {
            continue;
        }
        loaded.push(i + 1);
        assert!(
            (0.9 * weight..1.5 * weight).contains(&peak),
            "plate {}: {peak} N",
            i + 1
        );
        let (lo, hi) = plate.corners.iter().fold(
            ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]),
            |(lo, hi), c| {
                (
                    [lo[0].min(c.x), lo[1].min(c.y)],
                    [hi[0].max(c.x), hi[1].max(c.y)],
                )
            },
        );
        for (f, p) in plate.force.iter().zip(&plate.cop) {
            if f.z > 50.0 {
                assert!(
                    p.x >= lo[0] && p.x <= hi[0] && p.y >= lo[1] && p.y <= hi[1],
                    "{p:?}"
                );
                assert!(p.z.abs() < 1e-9);
            }
            if f.z.abs() <= 20.0 {
                assert!(p.x.is_nan());
            }
        }
    }
    assert_eq!(loaded, [1, 2, 4]);
}

#[test]
fn type2_and_type4_plates_agree_and_type3_reads() {
    let two = read("TYPE-2.C3D");
    let four = read("TYPE-4.C3D");
    assert_eq!(two.plates[0].kind, PlateType::Type2);
    assert_eq!(four.plates[0].kind, PlateType::Type4);
    // the same recording: the full calibration matrix changes the force by a few percent
    let peak = |c: &C3d| {
        c.plates[0]
            .force
            .iter()
            .map(|f| f.z)
            .fold(f64::NEG_INFINITY, f64::max)
    };
    assert!((peak(&two) - peak(&four)).abs() < 0.05 * peak(&two));
    let three = read("TYPE-3.c3d");
    let kinds: Vec<_> = three.plates.iter().map(|p| p.kind).collect();
    assert_eq!(
        kinds,
        [
            PlateType::Type3,
            PlateType::Type3,
            PlateType::Type2,
            PlateType::Type2
        ]
    );
}

/// A TYPE 1 plate (channels Fx Fy Fz Px Py Tz: the CoP and the free moment given by the
/// plate's own electronics) reads as the TYPE 2 plate it was made from. No sample file has
/// TYPE 1, so TYPE-2.C3D's plate is turned into one: its moment channels replaced by the
/// C3D specification's CoP (from the surface centre, plate frame) and free moment of the
/// same load, FORCE_PLATFORM:TYPE set to 1. The TYPE 2 reading is checked against ezc3d in
/// tests/python/test_c3d.py; here the TYPE 1 reading must give the same force, CoP, free
/// moment and moment about the centre.
#[test]
fn a_type1_plate_reads_as_the_type2_plate_it_was_made_from() {
    let two = read("TYPE-2.C3D");
    let plate = &two.plates[0];
    let (mut analogs, mut parameters) = (two.analogs.clone(), two.parameters.clone());
    let width = analogs.labels.len();
    for s in 0..analogs.samples() {
        let ch = |k: usize| analogs.values[s * width + plate.channels[k]];
        let f = Vector3::new(ch(0), ch(1), ch(2));
        // the moment about the surface centre, plate frame (ORIGIN: from the measurement
        // origin to the centre)
        let m = Vector3::new(ch(3), ch(4), ch(5)) + f.cross(&plate.origin);
        let (px, py) = if f.z != 0.0 {
            (-m.y / f.z, m.x / f.z)
        } else {
            (0.0, 0.0)
        };
        let tz = m.z + f.x * py - f.y * px;
        for (k, v) in [(3, px), (4, py), (5, tz)] {
            analogs.values[s * width + plate.channels[k]] = v;
        }
    }
    for group in &mut parameters.groups {
        for p in &mut group.parameters {
            if p.full_name.eq_ignore_ascii_case("FORCE_PLATFORM:TYPE") {
                p.values = Values::Integers(vec![1; two.plates.len()]);
            }
        }
    }
    let one = plates::read(&parameters, &analogs, 20.0, Path::new("type1"))
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(one[0].kind, PlateType::Type1);
    let scale = |v: &[Vector3<f64>]| {
        v.iter()
            .filter(|x| x.x.is_finite())
            .map(|x| x.amax())
            .fold(0.0, f64::max)
    };
    let differ = |a: &[Vector3<f64>], b: &[Vector3<f64>], both: &dyn Fn(usize) -> bool| {
        (0..a.len())
            .filter(|&i| both(i))
            .map(|i| (a[i] - b[i]).amax())
            .fold(0.0, f64::max)
    };
    let loaded = |i: usize| plate.cop[i].x.is_finite();
    assert!((0..plate.cop.len()).filter(|&i| loaded(i)).count() > 100);
    // the CoP and free moment are given at the same samples
    for i in 0..plate.cop.len() {
        assert_eq!(one[0].cop[i].x.is_finite(), loaded(i), "sample {i}");
    }
    let cases = [
        ("force", &one[0].force, &plate.force),
        ("CoP", &one[0].cop, &plate.cop),
        ("free moment", &one[0].free_moment, &plate.free_moment),
        ("moment", &one[0].moment, &plate.moment),
    ];
    for (quantity, ones, twos) in cases {
        let (d, s) = (differ(ones, twos, &loaded), scale(twos));
        println!("TYPE 1 against TYPE 2: {quantity}: largest difference {d:.3e} of {s:.3e}");
        assert!(d <= 1e-9 * s, "{quantity}: {d} of {s}");
    }
}

/// A recording of more than 65535 frames (Vicon Nexus): the header's last frame stays at
/// 65535 and TRIAL:ACTUAL_START_FIELD/END_FIELD (low word, high word) hold the range. walk.c3d
/// (frames 153–373, TRIAL fields the same) made into one: its range moved to 65435–65655
/// in TRIAL (65655 = 119 + 1·65536), the header left at 65435–65535 (101 frames). All 221
/// frames are read, the same points as the file as it was, timed from frame 65435.
#[test]
fn more_than_65535_frames_come_from_the_trial_fields() {
    let original = read("walk.c3d");
    assert_eq!((original.first_frame, original.points.frames), (153, 221));
    let mut bytes = file("walk.c3d").to_vec();
    bytes[6..8].copy_from_slice(&65435u16.to_le_bytes());
    bytes[8..10].copy_from_slice(&65535u16.to_le_bytes());
    // a parameter record: name length, group id, name, next-record offset (2), type, the
    // number of dimensions, the dimensions, then the data
    let data_at = |name: &str| {
        let p = original.parameters.get("TRIAL", name).expect(name);
        p.offset + 2 + name.len() + 2 + 2 + p.dimensions.len()
    };
    for (name, low, high) in [
        ("ACTUAL_START_FIELD", 65435u16, 0u16),
        ("ACTUAL_END_FIELD", 119, 1),
    ] {
        let at = data_at(name);
        bytes[at..at + 2].copy_from_slice(&low.to_le_bytes());
        bytes[at + 2..at + 4].copy_from_slice(&high.to_le_bytes());
    }
    let long = C3d::parse(&bytes, Path::new("long.c3d"), ReadOptions::default())
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!((long.first_frame, long.points.frames), (65435, 221));
    // bit for bit (NaN where a marker is missing)
    let bits =
        |v: &[[f64; 3]]| -> Vec<[u64; 3]> { v.iter().map(|p| p.map(f64::to_bits)).collect() };
    assert!(
        bits(&long.points.xyz) == bits(&original.points.xyz),
        "the points differ"
    );
    let bits = |v: &[f64]| -> Vec<u64> { v.iter().map(|x| x.to_bits()).collect() };
    assert!(
        bits(&long.analogs.values) == bits(&original.analogs.values),
        "the analogs differ"
    );
    assert!((long.frame_time(0) - 65434.0 / 100.0).abs() < 1e-9);
    // the header alone (no TRIAL fields of more frames) gives its own 101
    let mut short = bytes.clone();
    let at = data_at("ACTUAL_END_FIELD");
    short[at..at + 4].copy_from_slice(&[0xFF, 0xFF, 0, 0]);
    let short = C3d::parse(&short, Path::new("short.c3d"), ReadOptions::default())
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(short.points.frames, 101);
}

#[test]
fn damaged_files_name_the_byte_and_the_parameter() {
    let walk = file("walk.c3d");
    // cut inside the data section
    let cut = &walk[..walk.len() / 2];
    let e = C3d::parse(cut, Path::new("walk.c3d"), ReadOptions::default()).unwrap_err();
    let text = e.to_string();
    assert!(text.starts_with("walk.c3d: byte "), "{text}");
    assert!(text.contains("parameter POINT:DATA_START"), "{text}");
    // cut inside the parameter section
    let e = C3d::parse(&walk[..1000], Path::new("walk.c3d"), ReadOptions::default()).unwrap_err();
    assert!(e.offset.is_some(), "{e}");
    // a processor byte that is none of 84, 85, 86
    let mut bytes = walk.to_vec();
    let start = (usize::from(bytes[0]) - 1) * 512;
    bytes[start + 3] = 99;
    let e = C3d::parse(&bytes, Path::new("walk.c3d"), ReadOptions::default()).unwrap_err();
    assert_eq!(e.offset, Some(start as u64 + 3));
    assert!(e.to_string().contains("unknown processor type 99"), "{e}");
    // not a C3D at all
    let e = C3d::parse(b"hello", Path::new("x.c3d"), ReadOptions::default()).unwrap_err();
    assert!(e.to_string().starts_with("x.c3d: byte 0: "), "{e}");
}

#[test]
fn a_file_over_the_limit_is_refused_before_it_is_read() {
    let dir = tempfile::tempdir().unwrap();
    let path: PathBuf = dir.path().join("walk.c3d");
    std::fs::write(&path, file("walk.c3d")).unwrap();
    let options = ReadOptions {
        max_file_bytes: 1 << 20,
        ..ReadOptions::default()
    };
    let e = C3d::read_with(&path, options).unwrap_err();
    assert!(
        e.to_string().contains(
            "is larger than the 1 MiB (1048576 bytes) limit of a C3D file: it has 4780416 bytes"
        ),
        "{e}"
    );
    assert!(C3d::read(&path).is_ok());
}

use test_support::hostile_c3d;

/// The C3D error for `bytes`, as text (the file must be refused).
fn refusal(bytes: &[u8]) -> String {
    match C3d::parse(bytes, Path::new("hostile.c3d"), ReadOptions::default()) {
        Ok(_) => panic!("a hostile file was read"),
        Err(e) => e.to_string(),
    }
}

/// Issue 21: an ANALOG:GEN_SCALE of NaN made every analog value NaN (0 made them all 0),
/// a CAL_MATRIX of the wrong size was read as 6 × 6 blocks, a NaN in it gave NaN forces;
/// all read without a word. Now each is refused naming the parameter, the value or the
/// dimensions, and the plate and entry; CORNERS and ORIGIN that are not finite were and are.
#[test]
fn non_finite_scales_and_misshapen_calibrations_are_refused_by_name() {
    let e = refusal(&hostile_c3d::gen_scale(f32::NAN));
    assert!(
        e.contains("parameter ANALOG:GEN_SCALE: must be a finite non-zero number, not NaN"),
        "{e}"
    );
    let e = refusal(&hostile_c3d::gen_scale(0.0));
    assert!(e.contains("ANALOG:GEN_SCALE") && e.contains("not 0"), "{e}");
    let e = refusal(&hostile_c3d::cal_matrix_4x9());
    assert!(
        e.contains("parameter FORCE_PLATFORM:CAL_MATRIX: dimensions 4 × 9 × 1 (36 values)")
            && e.contains("6 × 6 × 1 for FORCE_PLATFORM:USED = 1"),
        "{e}"
    );
    let e = refusal(&hostile_c3d::cal_matrix_nan());
    assert!(
        e.contains("FORCE_PLATFORM:CAL_MATRIX: plate 1: row 2, column 3 is NaN"),
        "{e}"
    );
    let e = refusal(&hostile_c3d::plate_geometry_nan("CORNERS"));
    assert!(
        e.contains("FORCE_PLATFORM:CORNERS: plate 1: corner 1 is not finite"),
        "{e}"
    );
    let e = refusal(&hostile_c3d::plate_geometry_nan("ORIGIN"));
    assert!(
        e.contains("FORCE_PLATFORM:ORIGIN: plate 1: not finite"),
        "{e}"
    );
    // the calibration as stored still reads: TYPE-4.C3D's plate against TYPE-2.C3D's
    assert_eq!(read("TYPE-4.C3D").plates[0].kind, PlateType::Type4);
}

/// Issue 21: a zero ANALOG:SCALE of a channel read every value of it as 0 without a word
/// (walk.c3d's plate 1 Fz 0 N). A plate's channel of scale 0 is now refused when the file
/// is read, naming the channel's index and label, the plate and the parameter (at its byte);
/// a channel no plate reads (an EMG channel) is kept until it is read, then refused the same
/// way, and `harness c3d --output` (which writes every channel to analogs.csv) refuses it.
/// A non-finite scale is refused, as before, now naming the channel.
#[test]
fn a_zero_or_non_finite_channel_scale_is_refused_by_name() {
    let walk = read("walk.c3d");
    let scale_at = walk.parameters.get("ANALOG", "SCALE").unwrap().offset;
    let fz1 = hostile_c3d::walk_channel("Force.Fz1");
    assert_eq!(fz1, 2);
    assert_eq!(walk.plates[0].channels[2], fz1);
    let e = refusal(&hostile_c3d::analog_scale(fz1, 0.0));
    assert!(
        e.contains(&format!(
            "hostile.c3d: byte {scale_at}: parameter ANALOG:SCALE: channel 3 'Force.Fz1' \
             (force plate 1, FORCE_PLATFORM:CHANNEL): the scale is 0, which reads every \
             value of the channel as 0"
        )),
        "{e}"
    );
    let e = refusal(&hostile_c3d::analog_scale(fz1, f32::NAN));
    assert!(
        e.contains(
            "parameter ANALOG:SCALE: channel 3 'Force.Fz1': the scale NaN is not a finite number"
        ),
        "{e}"
    );
    let emg7 = hostile_c3d::walk_channel("Sensor 7.IM EMG7");
    let e = refusal(&hostile_c3d::analog_scale(emg7, f32::INFINITY));
    assert!(
        e.contains(&format!(
            "channel {} 'Sensor 7.IM EMG7': the scale inf is not a finite number",
            emg7 + 1
        )),
        "{e}"
    );

    // an EMG channel of scale 0: the plates read as before, the channel is refused when read
    let bytes = hostile_c3d::analog_scale(emg7, 0.0);
    let c3d = C3d::parse(&bytes, Path::new("emg.c3d"), ReadOptions::default()).unwrap();
    for (plate, original) in c3d.plates.iter().zip(&walk.plates) {
        assert!(plate.force == original.force && plate.moment == original.moment);
    }
    assert_eq!(c3d.plates.len(), 4);
    assert_eq!(c3d.analogs.scales[emg7], 0.0);
    let e = c3d.analog_channel(emg7, "an EMG channel").unwrap_err();
    assert_eq!(
        e.to_string(),
        format!(
            "emg.c3d: byte {scale_at}: parameter ANALOG:SCALE: channel {} 'Sensor 7.IM EMG7' \
             (an EMG channel): the scale is 0, which reads every value of the channel as 0; \
             give the channel's scale (units per count or volt)",
            emg7 + 1
        )
    );
    let emg5 = hostile_c3d::walk_channel("Sensor 5.IM EMG5");
    assert_eq!(
        c3d.analog_channel(emg5, "an EMG channel").unwrap(),
        walk.analogs.channel(emg5)
    );
    let dir = tempfile::TempDir::new().unwrap();
    let e = gait_data::c3d::export::write_tables(&c3d, dir.path()).unwrap_err();
    assert!(e.contains("(analogs.csv): the scale is 0"), "{e}");
}

/// Read for its plates only (`harness run`/`batch` of a trial): every file's plates, points,
/// events and the analogs' labels and scales are the full read's, bit for bit, and only
/// the channels FORCE_PLATFORM:CHANNEL names are held (walk.c3d: 24 of 248); any other
/// channel is refused by name, not read as empty or zero.
#[test]
fn a_read_for_the_plates_holds_their_channels_only_and_the_same_numbers() {
    let plates_only = ReadOptions {
        analogs: AnalogChannels::Plates,
        ..ReadOptions::default()
    };
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    for (name, bytes) in hostile_c3d::real_files() {
        let all = read(&name);
        let some = C3d::parse(&bytes, Path::new(&name), plates_only).unwrap();
        let vectors = |v: &[Vector3<f64>]| {
            v.iter()
                .flat_map(|x| bits(x.as_slice()))
                .collect::<Vec<_>>()
        };
        assert_eq!(some.plates.len(), all.plates.len(), "{name}");
        for (a, b) in some.plates.iter().zip(&all.plates) {
            assert_eq!(a.channels, b.channels, "{name}");
            for (x, y) in [
                (&a.force, &b.force),
                (&a.moment, &b.moment),
                (&a.cop, &b.cop),
            ] {
                assert_eq!(vectors(x), vectors(y), "{name}");
            }
            assert_eq!(vectors(&a.free_moment), vectors(&b.free_moment), "{name}");
        }
        let xyz =
            |p: &gait_data::c3d::Points| p.xyz.iter().flat_map(|x| bits(x)).collect::<Vec<_>>();
        assert_eq!(xyz(&some.points), xyz(&all.points), "{name}");
        assert_eq!(
            bits(&some.points.residual),
            bits(&all.points.residual),
            "{name}"
        );
        assert_eq!(some.points.labels, all.points.labels, "{name}");
        assert_eq!(some.events, all.events, "{name}");
        assert_eq!(some.analogs.labels, all.analogs.labels, "{name}");
        assert_eq!(
            bits(&some.analogs.scales),
            bits(&all.analogs.scales),
            "{name}"
        );
        assert_eq!(some.analogs.samples(), all.analogs.samples(), "{name}");
        let mut named: Vec<usize> = all.plates.iter().flat_map(|p| p.channels.clone()).collect();
        named.sort_unstable();
        named.dedup();
        assert_eq!(some.analogs.stored, named, "{name}");
        for &c in &named {
            assert_eq!(
                bits(&some.analogs.channel(c)),
                bits(&all.analogs.channel(c)),
                "{name}"
            );
        }
        if name == "walk.c3d" {
            assert_eq!((named.len(), all.analogs.labels.len()), (24, 248));
        }
    }
    let walk = C3d::parse(file("walk.c3d"), Path::new("walk.c3d"), plates_only).unwrap();
    let emg5 = hostile_c3d::walk_channel("Sensor 5.IM EMG5");
    let e = walk.analog_channel(emg5, "an EMG channel").unwrap_err();
    assert_eq!(
        e.to_string(),
        format!(
            "walk.c3d: channel {} 'Sensor 5.IM EMG5' (an EMG channel): not read (the file was \
             read for its force plates' channels only)",
            emg5 + 1
        )
    );
    assert!(walk.analogs.channel(emg5).is_empty());
}
