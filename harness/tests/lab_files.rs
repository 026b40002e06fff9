//! Gait-lab files as other labs write them, built from `data/kineticstoolkit-c3d/walk.c3d.zip`
//! (Vicon Nexus + pyCGM2 CGM2.1: LAJC/RAJC and LTIO/RTIO, `LAnkleMoment`/`RAnkleMoment`)
//! changed in memory: Plug-in Gait's joint centres only (no LAJC/RAJC), no joint centre at
//! all, plates whose baseline was not zeroed, a plate loaded to its last sample, and a
//! second model's ankle moment beside the first.

use harness::c3d::C3d;
use harness::kinematics::profile::Side;
use harness::plot::Plots;
use harness::run::lab::{
    report_html, run_c3d_read, summary_text, LabRunConfig, LabRunResult, StanceComparison,
    MALLEOLUS_PEAK_COST,
};
use nalgebra::Vector3;
use std::path::Path;
mod common;
use common::{walk, walk_zip};
use test_support::hostile_c3d;

/// A hostile file of `hostile_c3d`, read as walk.c3d.
fn parse(bytes: &[u8]) -> C3d {
    C3d::parse(
        bytes,
        Path::new("walk.c3d"),
        harness::c3d::ReadOptions::default(),
    )
    .unwrap_or_else(|e| panic!("{e}"))
}

fn rename(c3d: &mut C3d, from: &str, to: &str) {
    let i = c3d
        .points
        .index(from)
        .unwrap_or_else(|| panic!("no {from}"));
    c3d.points.labels[i] = to.into();
}

fn run(config: &LabRunConfig, c3d: &C3d) -> LabRunResult {
    run_c3d_read(config, c3d).unwrap_or_else(|e| panic!("{e}"))
}

/// The compared stances, (side, comparison), printed.
fn compared(result: &LabRunResult) -> Vec<(Side, StanceComparison)> {
    result
        .stances
        .iter()
        .filter_map(|s| {
            let c = s.comparison?;
            println!(
                "{}: peak {:.4}, lab {:.4}, RMS {:.4}, r {:.5}",
                s.stance.name(),
                c.peak,
                c.lab_peak,
                c.rms,
                c.r
            );
            Some((s.stance.side, c))
        })
        .collect()
}

/// Plug-in Gait writes no LAJC/RAJC: its ankle joint centre is the tibia origin LTIO/RTIO,
/// which the default profile now takes (on walk.c3d pyCGM2 wrote both, the same points:
/// the peaks agree to 1e-9). With no joint centre at all the malleolus is used and the
/// summary and the report say so and what it costs; measured on walk.c3d: right peak +0.099,
/// left +0.032 N·m/kg against the joint centre's ([`MALLEOLUS_PEAK_COST`]).
#[test]
fn plug_in_gait_files_use_the_tibia_origin_else_say_the_malleolus_costs() {
    let fmu = common::fmu_dir();
    let config = LabRunConfig::new(fmu.path().to_path_buf(), walk_zip());
    let ajc = run(&config, &walk());
    let mut c3d = walk();
    rename(&mut c3d, "LAJC", "LAJC_hidden");
    rename(&mut c3d, "RAJC", "RAJC_hidden");
    let tio = run(&config, &c3d);
    let ankles: Vec<&str> = tio.trial.feet.iter().map(|f| f.ankle.as_str()).collect();
    assert_eq!(ankles, ["LTIO", "RTIO"]);
    assert!(tio.trial.feet.iter().all(|f| f.malleolus.is_none()));
    let (a, t) = (compared(&ajc), compared(&tio));
    assert_eq!(a.len(), 2);
    for ((_, a), (_, t)) in a.iter().zip(&t) {
        assert!((a.peak - t.peak).abs() < 1e-9, "{a:?} {t:?}");
    }

    rename(&mut c3d, "LTIO", "LTIO_hidden");
    rename(&mut c3d, "RTIO", "RTIO_hidden");
    let malleolus = run(&config, &c3d);
    let ankles: Vec<&str> = malleolus
        .trial
        .feet
        .iter()
        .map(|f| f.ankle.as_str())
        .collect();
    assert_eq!(ankles, ["LANK", "RANK"]);
    let why = malleolus.trial.feet[0].malleolus.as_deref().unwrap();
    assert!(why.contains("LAJC, LTIO"), "{why}");
    let m = compared(&malleolus);
    for ((side, a), (_, m)) in a.iter().zip(&m) {
        let cost = match side {
            Side::Left => MALLEOLUS_PEAK_COST.0,
            Side::Right => MALLEOLUS_PEAK_COST.1,
        };
        println!("{side}: malleolus - joint centre = {:+.4}", m.peak - a.peak);
        assert!(
            (m.peak - a.peak - cost).abs() < 0.0015,
            "{side}: {a:?} {m:?}"
        );
    }
    let summary = summary_text(&malleolus);
    assert!(
        summary.contains("the left ankle is the malleolus marker LANK, not the ankle joint centre")
            && summary.contains("+0.03 and +0.10 N.m/kg"),
        "{summary}"
    );
    assert!(report_html(&malleolus, Plots::None).contains("malleolus marker RANK"));
    assert!(!summary_text(&ajc).contains("malleolus marker"));
}

/// Plates whose amplifiers were not zeroed (+25 N on plate 4, −71 N on plate 2, with
/// moments): the loaded runs, the stances and the moments are the file's to 1e-9 once the
/// baselines are found and removed, and the summary gives the offsets. Without removal
/// plate 4 (+25 N, above the 20 N threshold) would count as loaded all trial long.
#[test]
fn plate_baselines_are_estimated_and_removed() {
    let fmu = common::fmu_dir();
    let config = LabRunConfig::new(fmu.path().to_path_buf(), walk_zip());
    let original = run(&config, &walk());
    let mut c3d = walk();
    let offsets = [
        (
            4,
            Vector3::new(3.0, -4.0, 25.0),
            Vector3::new(900.0, -1200.0, 50.0),
        ),
        (
            2,
            Vector3::new(-2.0, 5.0, -71.0),
            Vector3::new(-3000.0, 700.0, -20.0),
        ),
    ];
    for (plate, force, moment) in offsets {
        let p = &mut c3d.plates[plate - 1];
        p.force.iter_mut().for_each(|f| *f += force);
        p.moment.iter_mut().for_each(|m| *m += moment);
    }
    let offset = run(&config, &c3d);
    let runs = |r: &LabRunResult| -> Vec<(usize, Option<Side>, f64, f64)> {
        r.trial
            .plates
            .iter()
            .map(|l| (l.plate, l.side, l.start_s, l.end_s))
            .collect()
    };
    assert_eq!(runs(&offset), runs(&original));
    let (a, b) = (compared(&original), compared(&offset));
    assert_eq!(b.len(), 2);
    for ((_, a), (_, b)) in a.iter().zip(&b) {
        assert!(
            (a.peak - b.peak).abs() < 1e-9 && (a.rms - b.rms).abs() < 1e-9,
            "{a:?} {b:?}"
        );
    }
    // the offsets found are the ones added, plus the file's own (small) baseline
    for (plate, force, _) in offsets {
        let found = offset.trial.baselines[plate - 1].force.unwrap();
        let own = original.trial.baselines[plate - 1].force.unwrap();
        assert!(
            (found - own - force).norm() < 1e-9,
            "plate {plate}: {found:?}"
        );
        assert!(own.norm() < 5.0, "plate {plate}: {own:?}");
    }
    let summary = summary_text(&offset);
    assert!(
        summary.contains("plate 2 baseline removed: force (") && summary.contains("-71."),
        "{summary}"
    );
}

/// The recording cut at 2.0 s, in the right foot's stance on plate 4 (1.66-2.36 s), with
/// the analog samples of its last frame (to 2.009 s) as a C3D holds them, and no events: the
/// plate is loaded to its last sample, so the stance has no foot off in the recording and is
/// not measured, said so, where a stance ending at 2.009 s, past the last frame, killed the
/// run.
#[test]
fn a_plate_loaded_to_the_last_sample_gives_a_stance_the_recording_cuts() {
    let fmu = common::fmu_dir();
    let config = LabRunConfig::new(fmu.path().to_path_buf(), walk_zip());
    let mut c3d = walk();
    c3d.events.clear();
    let frames = (0..c3d.points.frames)
        .find(|&f| c3d.frame_time(f) >= 2.0)
        .unwrap()
        + 1;
    let width = c3d.points.labels.len();
    c3d.points.frames = frames;
    c3d.points.xyz.truncate(frames * width);
    c3d.points.residual.truncate(frames * width);
    c3d.points.cameras.truncate(frames * width);
    let samples = frames * c3d.analogs.per_frame;
    c3d.analogs
        .values
        .truncate(samples * c3d.analogs.labels.len());
    for p in &mut c3d.plates {
        for series in [&mut p.force, &mut p.moment, &mut p.cop, &mut p.free_moment] {
            series.truncate(samples);
        }
    }
    // its one stance is cut, so the trial measured nothing: refused, naming the stance and why
    let error = match run_c3d_read(&config, &c3d) {
        Ok(result) => panic!("a trial that measured nothing ran: {:?}", result.stances),
        Err(e) => e.to_string(),
    };
    assert!(
        error.contains("right stance from 1.661 s: the recording ends before its foot off")
            && error.contains("plate 4 is loaded to its last sample")
            && error.contains("nothing was measured"),
        "{error}"
    );
}

/// A file with two models' ankle moments (pyCGM2 writes `<label>_<suffix>`): the
/// unsuffixed one is compared by default, the summary and `stances.csv` name it and its
/// model and list the other; `lab_moment` picks the other by label or by model, and a
/// choice the file lacks is refused naming what it has.
#[test]
fn the_lab_moment_compared_is_named_and_can_be_chosen() {
    let fmu = common::fmu_dir();
    let mut c3d = walk();
    // a second model's moments: the first's scaled by 1.05 (as CGM2.4 against PiG's 1.60/1.69)
    let frames = c3d.points.frames;
    let width = c3d.points.labels.len();
    let mut xyz = Vec::with_capacity(frames * (width + 2));
    for f in 0..frames {
        let row = &c3d.points.xyz[f * width..(f + 1) * width];
        xyz.extend_from_slice(row);
        for label in ["LAnkleMoment", "RAnkleMoment"] {
            let v = row[c3d.points.index(label).unwrap()];
            xyz.push([v[0] * 1.05, v[1], v[2]]);
        }
    }
    c3d.points.xyz = xyz;
    for label in ["LAnkleMoment_cgm2.4", "RAnkleMoment_cgm2.4"] {
        c3d.points.labels.push(label.into());
    }
    let n = c3d.points.labels.len();
    c3d.points.residual = vec![0.0; frames * n];
    c3d.points.cameras = vec![0; frames * n];

    let out = tempfile::tempdir().unwrap();
    let config = LabRunConfig {
        out: Some(out.path().to_path_buf()),
        plots: Plots::None,
        ..LabRunConfig::new(fmu.path().to_path_buf(), walk_zip())
    };
    let default = run(&config, &c3d);
    let labels: Vec<&str> = default
        .lab_moments
        .iter()
        .map(|l| l.label.as_str())
        .collect();
    assert_eq!(labels, ["LAnkleMoment", "RAnkleMoment"]);
    assert_eq!(default.lab_moments[1].others, ["RAnkleMoment_cgm2.4"]);
    // walk.c3d's unsuffixed outputs: pyCGM2's marker set names the model
    assert_eq!(
        default.lab_moments[0].model,
        "SUBJECTS:MARKER_SETS pyCGM2-LowerLimb_CGM21_PATELLA"
    );
    let summary = summary_text(&default);
    assert!(
        summary.contains("RAnkleMoment_cgm2.4, not compared: choose with --lab-moment"),
        "{summary}"
    );
    let table = std::fs::read_to_string(out.path().join("stances.csv")).unwrap();
    assert!(table
        .lines()
        .next()
        .unwrap()
        .contains(",lab_moment,lab_model,"));
    assert!(table.contains(",RAnkleMoment,"), "{table}");

    for choice in ["cgm2.4", "LAnkleMoment_cgm2.4"] {
        let chosen = run(
            &LabRunConfig {
                lab_moment: Some(choice.into()),
                out: None,
                ..config.clone()
            },
            &c3d,
        );
        assert_eq!(chosen.lab_moments[1].label, "RAnkleMoment_cgm2.4");
        assert_eq!(chosen.lab_moments[1].model, "cgm2.4");
        assert!(summary_text(&chosen).contains("RAnkleMoment_cgm2.4 (model: cgm2.4)"));
        for ((_, d), (_, c)) in compared(&default).iter().zip(&compared(&chosen)) {
            assert!((c.lab_peak - 1.05 * d.lab_peak).abs() < 1e-9, "{d:?} {c:?}");
            assert_eq!(c.peak, d.peak);
        }
    }
    let e = run_c3d_read(
        &LabRunConfig {
            lab_moment: Some("cgm1".into()),
            ..config.clone()
        },
        &c3d,
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("--lab-moment cgm1: no point LAnkleMoment_cgm1")
            && e.contains("LAnkleMoment, LAnkleMoment_cgm2.4"),
        "{e}"
    );
}

/// The left heel missing for the first 0.4 s (walk.c3d's frames run 1.52-3.72 s), far from
/// any measured stance of that foot, refused the whole trial:
/// now the left foot runs from the first frame after the gap (said so) and every stance is
/// the original's, measured on the same frames. The peaks move a little: the walking
/// direction comes from the heels' first and last valid frames (right peak −4.0e-4
/// N·m/kg), and the left foot's 6 Hz filter starts 0.3 s before its stance (+1.3e-3).
/// The same heel missing inside the left foot's measured stance skips that stance only,
/// naming the gap.
#[test]
fn a_marker_gap_far_from_any_stance_keeps_the_trial() {
    let fmu = common::fmu_dir();
    let config = LabRunConfig::new(fmu.path().to_path_buf(), walk_zip());
    let original = run(&config, &walk());
    let blank = |c3d: &mut C3d, marker: &str, from: f64, to: f64| {
        let p = c3d.points.index(marker).unwrap();
        let width = c3d.points.labels.len();
        for f in 0..c3d.points.frames {
            if (from..to).contains(&c3d.frame_time(f)) {
                c3d.points.xyz[f * width + p] = [f64::NAN; 3];
            }
        }
    };
    let mut c3d = walk();
    let t0 = c3d.frame_time(0);
    blank(&mut c3d, "LHEE", t0, t0 + 0.395);
    let gap = run(&config, &c3d);
    let left = gap.trial.foot(Side::Left).unwrap();
    assert_eq!(left.first_frame, 40);
    let note = left.window.as_deref().unwrap();
    assert!(
        note.contains("left foot run from 1.92 s")
            && note.contains("marker LHEE missing from 1.52 s to 1.91 s"),
        "{note}"
    );
    assert!(summary_text(&gap).contains("left foot run from 1.92 s"));
    let names = |r: &LabRunResult| -> Vec<(String, Option<String>)> {
        r.stances
            .iter()
            .map(|s| (s.stance.name(), s.stance.skipped.clone()))
            .collect()
    };
    assert_eq!(names(&gap), names(&original));
    let (a, b) = (compared(&original), compared(&gap));
    assert_eq!(b.len(), 2);
    for ((side, a), (_, b)) in a.iter().zip(&b) {
        println!("{side}: peak change {:e}", (a.peak - b.peak).abs());
        // measured: right 4.0e-4, left 1.3e-3 N.m/kg
        let bound = match side {
            Side::Right => 1e-3,
            Side::Left => 2e-3,
        };
        assert!(
            (a.peak - b.peak).abs() < bound && (a.rms - b.rms).abs() < bound,
            "{a:?} {b:?}"
        );
        assert_eq!(
            (a.peak_time, a.lab_peak, a.frames),
            (b.peak_time, b.lab_peak, b.frames)
        );
    }

    let mut c3d = walk();
    blank(&mut c3d, "LHEE", 2.5, 2.7);
    let inside = run(&config, &c3d);
    let stance = inside
        .stances
        .iter()
        .find(|s| s.stance.side == Side::Left && (s.stance.strike_s - 2.2235).abs() < 0.01)
        .unwrap();
    let why = stance.stance.skipped.as_deref().unwrap();
    assert!(why.contains("marker LHEE missing from 2.5 s"), "{why}");
    assert!(why.contains("--fill-gaps"), "{why}");
    assert_eq!(compared(&inside).len(), 1);
}

/// `harness run --input walk.c3d.zip --start-time 1.6 --stop-time 2.5 --fill-gaps 0.05`, all
/// refused for a C3D before (and --start-time ignored): both feet run 1.6-2.5 s (said so),
/// the right stance inside is measured, the left one (2.224-2.892 s) is skipped, naming the
/// window. Cropped to 1.6-3 s, the two stances' peaks agree with the whole trial's within
/// what the filter's new start and end change (measured below 1e-3 N·m/kg).
#[test]
fn start_and_stop_times_and_fill_gaps_crop_a_c3d_run() {
    let fmu = common::fmu_dir();
    let out = tempfile::tempdir().unwrap();
    let (code, stdout, stderr) = common::run_trial(
        fmu.path(),
        &walk_zip(),
        &[
            &"--start-time",
            &"1.6",
            &"--stop-time",
            &"2.5",
            &"--fill-gaps",
            &"0.05",
            &"--out",
            &out.path(),
        ],
    );
    assert_eq!(code, Some(0), "{stdout}\n{stderr}");
    assert!(
        stdout.contains("right foot run from 1.6 s to 2.5 s only: --start-time/--stop-time"),
        "{stdout}"
    );
    assert!(
        stdout.contains("right stance 1.661–2.364 s (plate 4): peak"),
        "{stdout}"
    );
    assert!(
        stdout.contains(
            "left stance 2.224–2.892 s: skipped, outside the time window run (1.6 s to 2.5 s"
        ),
        "{stdout}"
    );

    let config = LabRunConfig::new(fmu.path().to_path_buf(), walk_zip());
    let whole = run(&config, &walk());
    let mut cropped = config.clone();
    cropped.options.start_s = Some(1.6);
    cropped.options.stop_s = Some(3.0);
    let cropped = run(&cropped, &walk());
    for ((side, a), (_, b)) in compared(&whole).iter().zip(&compared(&cropped)) {
        println!("{side}: peak change {:e}", (a.peak - b.peak).abs());
        assert!((a.peak - b.peak).abs() < 1e-3, "{side}: {a:?} {b:?}");
        assert!(
            (a.lab_peak - b.lab_peak).abs() < 1e-12,
            "{side}: {a:?} {b:?}"
        );
    }
    let e = run_c3d_read(
        &LabRunConfig {
            options: harness::kinematics::lab::LabOptions {
                stop_s: Some(99.0),
                ..Default::default()
            },
            ..config
        },
        &walk(),
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("--stop-time 99: not inside the recording"),
        "{e}"
    );
}

/// Subject prefixes (Vicon Nexus: `IS070607:LHEE`, SUBJECTS:USES_PREFIXES 1,
/// LABEL_PREFIXES): matched no profile before; now the declared prefix is stripped (said so)
/// and the run is the original's exactly. Two subjects: refused naming both unless one is
/// picked.
#[test]
fn declared_subject_prefixes_are_stripped() {
    use harness::c3d::{Group, Parameter, Values};
    let fmu = common::fmu_dir();
    let config = LabRunConfig::new(fmu.path().to_path_buf(), walk_zip());
    let original = run(&config, &walk());
    let subjects = |prefixes: &[&str], names: &[&str]| {
        let parameter = |name: &str, values: Values| Parameter {
            full_name: format!("SUBJECTS:{name}"),
            offset: 0,
            dimensions: Vec::new(),
            values,
            description: String::new(),
        };
        let strings = |v: &[&str]| Values::Chars(v.iter().map(|s| s.to_string()).collect());
        Group {
            name: "SUBJECTS".into(),
            id: 99,
            offset: 0,
            parameters: vec![
                parameter("USES_PREFIXES", Values::Integers(vec![1])),
                parameter("LABEL_PREFIXES", strings(prefixes)),
                parameter("NAMES", strings(names)),
            ],
        }
    };
    let mut c3d = walk();
    c3d.parameters
        .groups
        .retain(|g| !g.name.eq_ignore_ascii_case("SUBJECTS"));
    c3d.parameters
        .groups
        .push(subjects(&["IS070607:"], &["IS070607"]));
    for label in &mut c3d.points.labels {
        *label = format!("IS070607:{label}");
    }
    let prefixed = run(&config, &c3d);
    assert_eq!(prefixed.trial.profile, "Plug-in Gait / CGM");
    assert_eq!(prefixed.label_prefix.as_deref(), Some("IS070607:"));
    assert!(summary_text(&prefixed).contains("the subject prefix 'IS070607:' stripped"));
    assert_eq!(compared(&prefixed), compared(&original));

    c3d.parameters.groups.retain(|g| g.name != "SUBJECTS");
    c3d.parameters.groups.push(subjects(
        &["IS070607:", "IS070608:"],
        &["IS070607", "IS070608"],
    ));
    let e = run_c3d_read(&config, &c3d).unwrap_err().to_string();
    assert!(
        e.contains("2 subjects (IS070607, IS070608)") && e.contains("--subject"),
        "{e}"
    );
    let picked = run(
        &LabRunConfig {
            subject: Some("IS070607".into()),
            ..config.clone()
        },
        &c3d,
    );
    assert_eq!(compared(&picked), compared(&original));
}

/// walk.c3d's bytes, unzipped.
fn walk_bytes() -> Vec<u8> {
    let mut zip = zip::ZipArchive::new(std::fs::File::open(walk_zip()).unwrap()).unwrap();
    let mut bytes = Vec::new();
    std::io::Read::read_to_end(&mut zip.by_name("walk.c3d").unwrap(), &mut bytes).unwrap();
    bytes
}

/// Where the data of parameter `group:name` starts in `bytes` (its record: name length,
/// group id, name, offset to the next, type, dimension count, dimensions, data), and its
/// dimensions.
fn parameter_data(bytes: &[u8], group: &str, name: &str) -> (usize, Vec<usize>) {
    let c3d = C3d::parse(bytes, Path::new("walk.c3d"), Default::default()).unwrap();
    let p = c3d.parameters.get(group, name).unwrap();
    let length = usize::from((bytes[p.offset] as i8).unsigned_abs());
    let dimensions = usize::from(bytes[p.offset + 2 + length + 3]);
    (p.offset + 2 + length + 4 + dimensions, p.dimensions.clone())
}

/// `OUT/batch.csv`'s rows as cells by column name.
fn batch_rows(out: &Path) -> Vec<std::collections::HashMap<String, String>> {
    let mut reader = csv::Reader::from_path(out.join("batch.csv")).unwrap();
    let header = reader.headers().unwrap().clone();
    reader
        .records()
        .map(|r| {
            let r = r.unwrap();
            header
                .iter()
                .zip(r.iter())
                .map(|(h, c)| (h.to_owned(), c.to_owned()))
                .collect()
        })
        .collect()
}

/// The measured right stance of a batch's trial `file` (a name ending): its peak moment,
/// N·m/kg, the body mass and where it came from.
fn right_peak(
    rows: &[std::collections::HashMap<String, String>],
    file: &str,
) -> (f64, f64, String) {
    let row = rows
        .iter()
        .find(|r| r["file"].ends_with(file) && r["side"] == "right" && r["plates"] == "4")
        .unwrap_or_else(|| panic!("no right stance of {file} in {rows:?}"));
    (
        row["peak_moment_Nm_per_kg"].parse().unwrap(),
        row["body_mass_kg"].parse().unwrap(),
        row["body_mass_from"].clone(),
    )
}

/// A lab's folder where one trial has no mass (walk.c3d with PROCESSING:Bodymass 0, its
/// only mass parameter): `harness batch` took no mass at all, so that trial had no way in.
/// Now it fails by name while the others run; `--masses` gives it one, by trial or by
/// subject (walk.c3d's SUBJECTS:NAMES is `1111111111`), above `--body-mass` and the file's
/// 73.4 kg, and batch.csv and the trial's summary say which mass came from where. A row
/// that names no trial is an error before anything runs. Measured: the right stance peaks
/// at 1.350557 N·m/kg with 73.4 kg and 1.238453 with 80 kg: the N·m moment is nearly the
/// same (99.131 and 99.076 N·m; Winter's foot, whose inertia grows with the mass, makes the
/// 0.055 % between them), so the per-kg figure scales by the mass ratio to 6e-4.
#[test]
fn a_batch_takes_masses_per_trial_or_subject_and_refuses_a_trial_without() {
    let lab = tempfile::tempdir().unwrap();
    let out = tempfile::tempdir().unwrap();
    std::fs::copy(walk_zip(), lab.path().join("walk.c3d.zip")).unwrap();
    let mut bytes = walk_bytes();
    let (data, dimensions) = parameter_data(&bytes, "PROCESSING", "Bodymass");
    assert!(dimensions.iter().product::<usize>() <= 1, "{dimensions:?}");
    bytes[data..data + 4].copy_from_slice(&0f32.to_le_bytes());
    std::fs::write(lab.path().join("nomass.c3d"), &bytes).unwrap();
    assert_eq!(
        C3d::read(&lab.path().join("nomass.c3d")).unwrap().mass,
        None
    );
    let pattern = std::ffi::OsString::from(format!("{}/*.c3d*", lab.path().display()));
    let output = |name: &str| out.path().join(name).into_os_string();

    let (code, stdout, stderr) = common::batch(&[&pattern, "--output".as_ref(), &output("none")]);
    assert_eq!(code, Some(5), "{stdout}\n{stderr}");
    assert!(stdout.contains("1 of 2 trials run"), "{stdout}");
    assert!(
        stdout.contains(&format!(
            "{}: no body mass (the file has no PROCESSING:Bodymass, SUBJECTS:MASS, … above 0): \
             give --body-mass or a row in a --masses table",
            lab.path().join("nomass.c3d").display()
        )),
        "{stdout}"
    );
    let rows = batch_rows(&out.path().join("none"));
    let (alone, kg, from) = right_peak(&rows, "walk.c3d.zip");
    assert_eq!(kg, 73.4);
    assert_eq!(
        from,
        format!(
            "PROCESSING:Bodymass of {}",
            lab.path().join("walk.c3d.zip").display()
        )
    );
    assert!((alone - 1.350557).abs() < 5e-7, "{alone}");

    let masses = lab.path().join("masses.csv");
    std::fs::write(&masses, "name,body_mass_kg\nnomass,80\n1111111111,70\n").unwrap();
    let (code, stdout, stderr) = common::batch(&[
        &pattern,
        "--masses".as_ref(),
        masses.as_ref(),
        "--body-mass".as_ref(),
        "60".as_ref(),
        "--output".as_ref(),
        &output("table"),
    ]);
    assert_eq!(code, Some(0), "{stdout}\n{stderr}");
    let rows = batch_rows(&out.path().join("table"));
    let (by_trial, kg, from) = right_peak(&rows, "nomass.c3d");
    assert_eq!(
        (kg, from),
        (80.0, format!("{} line 2, trial nomass", masses.display()))
    );
    let (by_subject, kg, from) = right_peak(&rows, "walk.c3d.zip");
    assert_eq!(
        (kg, from),
        (
            70.0,
            format!("{} line 3, subject 1111111111", masses.display())
        )
    );
    println!("peaks: {alone} at 73.4 kg, {by_trial} at 80 kg, {by_subject} at 70 kg");
    assert!((by_trial - 1.238453).abs() < 5e-7, "{by_trial}");
    for (peak, kg) in [(by_trial, 80.0), (by_subject, 70.0)] {
        let ratio = peak * kg / (alone * 73.4);
        assert!((ratio - 1.0).abs() < 6e-4, "{kg} kg: {ratio}");
    }
    let summary = std::fs::read_to_string(out.path().join("table/nomass/summary.txt")).unwrap();
    assert!(
        summary.contains(&format!(
            "80 kg ({} line 2, trial nomass)",
            masses.display()
        )),
        "{summary}"
    );
    // the same mass by --body-mass alone, and the same peak to the bit
    let (code, _, _) = common::batch(&[
        &pattern,
        "--body-mass".as_ref(),
        "80".as_ref(),
        "--output".as_ref(),
        &output("given"),
    ]);
    assert_eq!(code, Some(0));
    let rows = batch_rows(&out.path().join("given"));
    assert_eq!(
        right_peak(&rows, "nomass.c3d"),
        (by_trial, 80.0, "--body-mass".into())
    );

    std::fs::write(&masses, "name,body_mass_kg\nnomass,80\nnomas,81\n").unwrap();
    let (code, _, stderr) = common::batch(&[
        &pattern,
        "--masses".as_ref(),
        masses.as_ref(),
        "--output".as_ref(),
        &output("typo"),
    ]);
    assert_eq!(code, Some(1), "{stderr}");
    assert!(
        stderr.contains(&format!(
            "{}: line 3: 'nomas' names no trial",
            masses.display()
        )) && stderr.contains("did you mean nomass"),
        "{stderr}"
    );
    assert!(!out.path().join("typo").exists());
    std::fs::write(&masses, "name,body_mass_kg\nnomass,80 kg\n").unwrap();
    let (code, _, stderr) = common::batch(&[
        &pattern,
        "--masses".as_ref(),
        masses.as_ref(),
        "--output".as_ref(),
        &output("bad"),
    ]);
    assert_eq!(code, Some(1), "{stderr}");
    assert!(stderr.contains("line 2: body_mass_kg '80 kg'"), "{stderr}");
}

/// A lab's own marker names in a batch: walk.c3d with its heels renamed (`LHXX`, `RHXX`, in
/// POINT:LABELS) fits no built-in profile and fails; with `--marker-profile` naming them it
/// runs as the original, peak for peak. `lab/walk.c3d` and `lab/walk.c3d.zip` went to one
/// folder, `OUT/walk`; now each has its own (the ending kept, as two would share a name).
/// And the C3D options of `run` reach every trial: `--start-time 1.6 --stop-time 3`
/// skips the stances outside, as `run` does.
#[test]
fn a_batch_takes_a_marker_profile_and_gives_each_trial_its_folder() {
    let lab = tempfile::tempdir().unwrap();
    let out = tempfile::tempdir().unwrap();
    let mut bytes = walk_bytes();
    std::fs::write(lab.path().join("walk.c3d"), &bytes).unwrap();
    std::fs::copy(walk_zip(), lab.path().join("walk.c3d.zip")).unwrap();
    let (data, dimensions) = parameter_data(&bytes, "POINT", "LABELS");
    let labels = walk().points.labels;
    for (from, to) in [("LHEE", "LHXX"), ("RHEE", "RHXX")] {
        let i = labels.iter().position(|l| l == from).unwrap();
        let at = data + i * dimensions[0];
        assert_eq!(&bytes[at..at + 4], from.as_bytes());
        bytes[at..at + 4].copy_from_slice(to.as_bytes());
    }
    let renamed = tempfile::tempdir().unwrap();
    std::fs::write(renamed.path().join("renamed.c3d"), &bytes).unwrap();
    let profile = renamed.path().join("lab.toml");
    let foot = |s: &str| {
        format!("[{}]\nheel = \"{s}HXX\"\nankle = \"{s}ANK\"\ntoe = \"{s}TOE\"\nankle_centre = \"{s}AJC\"\n", if s == "L" { "left" } else { "right" })
    };
    std::fs::write(&profile, foot("L") + &foot("R")).unwrap();
    let pattern = |dir: &Path| std::ffi::OsString::from(format!("{}/*.c3d*", dir.display()));
    let output = |name: &str| out.path().join(name).into_os_string();

    let (code, stdout, stderr) =
        common::batch(&[&pattern(lab.path()), "--output".as_ref(), &output("lab")]);
    assert_eq!(code, Some(0), "{stdout}\n{stderr}");
    let stances = |folder: &str| {
        std::fs::read_to_string(out.path().join(folder).join("stances.csv"))
            .unwrap_or_else(|e| panic!("{folder}: {e}"))
    };
    assert_eq!(stances("lab/walk.c3d"), stances("lab/walk.c3d.zip"));
    assert!(!out.path().join("lab/walk").exists());

    let (code, stdout, _) = common::batch(&[
        &pattern(renamed.path()),
        "--output".as_ref(),
        &output("bare"),
    ]);
    assert_eq!(code, Some(5), "{stdout}");
    assert!(stdout.contains("renamed.c3d"), "{stdout}");
    let (code, stdout, stderr) = common::batch(&[
        &pattern(renamed.path()),
        "--marker-profile".as_ref(),
        profile.as_ref(),
        "--output".as_ref(),
        &output("profile"),
    ]);
    assert_eq!(code, Some(0), "{stdout}\n{stderr}");
    let peaks = |folder: &str| -> Vec<String> {
        stances(folder)
            .lines()
            .map(|l| l.split(',').take(6).collect::<Vec<_>>().join(","))
            .collect()
    };
    assert_eq!(peaks("profile/renamed"), peaks("lab/walk.c3d"));
    // the right stance on plate 4: side, strike, off, plates, peak, its time
    let right = |folder: &str| -> f64 {
        let rows = peaks(folder);
        let row = rows
            .iter()
            .find(|r| r.starts_with("right,") && r.split(',').nth(3) == Some("4"))
            .unwrap_or_else(|| panic!("{folder}: {rows:?}"));
        row.split(',').nth(4).unwrap().parse().unwrap()
    };
    assert!((right("profile/renamed") - 1.350557).abs() < 5e-7);

    let (code, stdout, stderr) = common::batch(&[
        &pattern(renamed.path()),
        "--marker-profile".as_ref(),
        profile.as_ref(),
        "--start-time".as_ref(),
        "1.6".as_ref(),
        "--stop-time".as_ref(),
        "2.5".as_ref(),
        "--output".as_ref(),
        &output("window"),
    ]);
    assert_eq!(code, Some(0), "{stdout}\n{stderr}");
    // cropped, the markers' filter sees fewer frames: the peak moves by less than 1e-3
    assert!((right("window/renamed") - 1.350557).abs() < 1e-3);
    let skipped = stances("window/renamed");
    assert!(
        skipped.contains("outside the time window run (1.6 s to 2.5 s"),
        "{skipped}"
    );
}

/// walk.c3d's first right stance (1.661–2.364 s, on plate 4) and why it was skipped
/// ("measured" when it was not).
/// A run of walk.c3d through `fmu` writing into `out` without plots, and the stances the
/// original file compares (run without an output folder).
fn writing_and_original(fmu: &Path, out: &Path) -> (LabRunConfig, Vec<(Side, StanceComparison)>) {
    let config = LabRunConfig {
        out: Some(out.to_path_buf()),
        plots: Plots::None,
        ..LabRunConfig::new(fmu.to_path_buf(), walk_zip())
    };
    let original = compared(&run(
        &LabRunConfig {
            out: None,
            ..config.clone()
        },
        &walk(),
    ));
    (config, original)
}

fn first_right_stance(result: &LabRunResult) -> (&harness::run::lab::StanceResult, &str) {
    let right = result
        .stances
        .iter()
        .find(|s| s.stance.side == Side::Right && (s.stance.strike_s - 1.661).abs() < 0.01)
        .unwrap();
    (right, right.stance.skipped.as_deref().unwrap_or("measured"))
}

/// Issue 21: `LTHI` relabelled `RHEE` made the run take the first RHEE and change the
/// stances, silently. A label the run uses that POINT:LABELS holds twice is refused naming
/// both entries (1-based); a duplicate it does not use (`LTHI` relabelled `RTHI`) is a note
/// and the run is the file's.
#[test]
fn a_duplicated_marker_label_is_refused_when_the_run_uses_it() {
    let fmu = common::fmu_dir();
    let config = LabRunConfig::new(fmu.path().to_path_buf(), walk_zip());
    let e = run_c3d_read(&config, &parse(&hostile_c3d::relabel("LTHI", "RHEE")))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("point RHEE is in POINT:LABELS twice (entries 42 and 53)"),
        "{e}"
    );
    let unused = run(&config, &parse(&hostile_c3d::relabel("LTHI", "RTHI")));
    assert!(
        unused
            .trial
            .notes
            .iter()
            .any(|n| n
                == "point RTHI is in POINT:LABELS 2 times (entries 42, 49), not used by this run"),
        "{:?}",
        unused.trial.notes
    );
    assert_eq!(compared(&unused), compared(&run(&config, &walk())));
}

/// Issue 21: NaN samples on plate 4 for five frames (50 ms) in the right stance became a
/// 0 N ground reaction (RMS against the lab 0.011 → 0.200 N·m/kg). Now the run of missing
/// samples is bridged (cubic, as marker gaps are, up to --fill-gaps' 0.1 s) and the summary
/// says which plate, samples and how: the stance's comparison stays the file's (RMS within
/// 0.002 N·m/kg; measured 0.0106 against 0.0102). Missing for 30 frames (0.3 s), longer than is bridged: that stance is not
/// measured, naming the plate and the times, and the left stance is the file's.
#[test]
fn missing_plate_samples_are_bridged_or_the_stance_is_refused() {
    let fmu = common::fmu_dir();
    let config = LabRunConfig::new(fmu.path().to_path_buf(), walk_zip());
    let original = compared(&run(&config, &walk()));
    let short = run(&config, &parse(&hostile_c3d::plate_samples_nan(4, 2.0, 5)));
    let gaps = &short.trial.plate_gaps;
    assert_eq!(gaps.len(), 1, "{gaps:?}");
    assert!(gaps[0].plate == 4 && gaps[0].bridged && gaps[0].last - gaps[0].first + 1 == 100);
    let summary = summary_text(&short);
    assert!(
        summary.contains("plate 4: analog samples 961–1060 (")
            && summary.contains("s, 100 samples) not finite, bridged by a cubic"),
        "{summary}"
    );
    let bridged = compared(&short);
    assert_eq!(bridged.len(), 2);
    for ((side, a), (_, b)) in original.iter().zip(&bridged) {
        println!(
            "{side}: RMS {:.4} (file {:.4}), peak {:.4} (file {:.4})",
            b.rms, a.rms, b.peak, a.peak
        );
        assert!(
            (a.rms - b.rms).abs() < 0.002 && (a.peak - b.peak).abs() < 0.01,
            "{a:?} {b:?}"
        );
    }
    let long = run(&config, &parse(&hostile_c3d::plate_samples_nan(4, 1.9, 30)));
    let (right, why) = first_right_stance(&long);
    assert!(
        why.starts_with("plate 4 has no data from ")
            && why.contains("(600 analog samples not finite"),
        "{why}"
    );
    assert!(right.peak.is_none() && right.comparison.is_none());
    let left = compared(&long);
    assert_eq!(left.len(), 1);
    assert_eq!(left[0], original[1]);
}

/// Issue 21: one flipped byte putting the right ankle joint centre at 2·10¹¹ mm gave
/// stances.csv rows of 2,049,123 N·m/kg and 9.3·10⁶ % strain with no flag. Now the frame is
/// an impossible trajectory (beyond 100 m of the lab origin, and a jump faster than 50 m/s):
/// the right stance holding it is not measured, naming the marker, frame, time and jump,
/// stances.csv has no number for it, and the left stance is the file's. The same marker
/// 1 m off in one frame (a jump of 100 m/s) is refused the same way.
#[test]
fn an_impossible_marker_jump_refuses_the_stance_holding_it() {
    let fmu = common::fmu_dir();
    let out = tempfile::tempdir().unwrap();
    let (config, original) = writing_and_original(fmu.path(), out.path());
    let far = run(
        &config,
        &parse(&hostile_c3d::marker_shift("RAJC", 2.0, 2e11)),
    );
    let (right, why) = first_right_stance(&far);
    assert!(
        why.starts_with(
            "marker RAJC at frame 201 (2 s) 2.000e8 m from the lab origin, beyond the 100 m"
        ),
        "{why}"
    );
    assert!(right.peak.is_none() && right.curves.is_none());
    assert_eq!(compared(&far), original[1..]);
    let table = std::fs::read_to_string(out.path().join("stances.csv")).unwrap();
    // the right stance's row: side, strike, off, plates, then no number, then the note
    let row = table.lines().find(|l| l.starts_with("right,1.66")).unwrap();
    let cells: Vec<&str> = row.split(',').collect();
    assert!(cells[4..18].iter().all(|c| c.is_empty()), "{row}");
    assert!(cells[18].contains("marker RAJC at frame 201"), "{row}");
    let off = run(
        &config,
        &parse(&hostile_c3d::marker_shift("RAJC", 2.0, 1000.0)),
    );
    let skipped: Vec<&str> = off
        .stances
        .iter()
        .filter_map(|s| s.stance.skipped.as_deref())
        .filter(|w| w.contains("RAJC"))
        .collect();
    assert!(
        skipped.len() == 1 && skipped[0].contains("at frame 201 (2 s) jumps "),
        "{skipped:?}"
    );
}

/// Outputs are guarded too: a per-kg moment beyond 10 N·m/kg is never a result. With
/// --body-mass 0.5 kg (walk.c3d's subject is 73.4 kg) every stance's moment is ~240 N·m/kg:
/// each is refused saying so, and the trial, measuring nothing, fails.
#[test]
fn a_moment_beyond_physical_bounds_is_not_a_result() {
    let fmu = common::fmu_dir();
    let config = LabRunConfig {
        body_mass: Some((0.5, "--body-mass".into())),
        ..LabRunConfig::new(fmu.path().to_path_buf(), walk_zip())
    };
    let e = run_c3d_read(&config, &walk()).unwrap_err().to_string();
    assert!(
        e.contains("the FMU's ankle moment reaches")
            && e.contains("beyond the 10 N.m/kg any ankle gives")
            && e.contains("nothing was measured"),
        "{e}"
    );
}

/// Issue 22: a C3D run's inputs went to a `marker_inputs.csv` (in a temporary folder without
/// --out) and were parsed back by the CSV reader. Now each foot's table goes to the run as
/// data: without --out the run's recording is the one in memory (named after the C3D, no file
/// behind it) and nothing is written; with --out, `marker_inputs.csv` is the table the FMU
/// was fed, and both runs' outputs and stances are the same to the last digit.
#[test]
fn a_c3d_run_feeds_its_inputs_from_memory() {
    let fmu = common::fmu_dir();
    let out = tempfile::tempdir().unwrap();
    let config = LabRunConfig {
        plots: Plots::None,
        ..LabRunConfig::new(fmu.path().to_path_buf(), walk_zip())
    };
    let memory = run(&config, &walk());
    let written = run(
        &LabRunConfig {
            out: Some(out.path().to_path_buf()),
            ..config.clone()
        },
        &walk(),
    );
    assert!(memory.files.is_empty(), "{:?}", memory.files);
    assert_eq!(memory.runs.len(), 2);
    for ((side, run_config, a), (_, _, b)) in memory.runs.iter().zip(&written.runs) {
        assert!(run_config.inputs.is_empty(), "{:?}", run_config.inputs);
        let source = &a.inputs.recordings[0].source;
        let named = format!("{} ({side} foot's inputs)", walk_zip().display());
        assert_eq!(source, &std::path::PathBuf::from(named));
        assert!(!source.exists());
        assert_eq!(a.trajectory.time, b.trajectory.time);
        assert_eq!(a.trajectory.outputs.len(), b.trajectory.outputs.len());
        for (x, y) in a.trajectory.outputs.iter().zip(&b.trajectory.outputs) {
            let bits = |v: &[f64]| v.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&x.values), bits(&y.values), "{}", x.name);
        }
        // the report file holds the table fed, to the last digit
        let table = out.path().join(side.name()).join("marker_inputs.csv");
        let fed = harness::recordings::Recording::read(&table).unwrap();
        assert_eq!(a.inputs.signals.len(), 12);
        for signal in &a.inputs.signals {
            let column = fed.column(&signal.name);
            assert_eq!(column, Some(&signal.values[..]), "{}", signal.name);
        }
    }
    // Debug prints each f64 to the last digit, and the lab's missing values as NaN alike
    let text = |r: &LabRunResult| format!("{:?}", r.stances);
    assert_eq!(text(&memory), text(&written));
}

/// Issue 21: a stance the output guard refused was still in its foot's results.csv and
/// plots. Plate 4's six channels scaled 20-fold (ANALOG:SCALE, 1 in walk.c3d) make the
/// right stance on it (1.661–2.364 s) reach tens of N·m/kg, beyond the 10 any ankle gives:
/// it is refused, its rows of right/results.csv are empty, the foot's summary says so, and
/// the left stances are the file's.
#[test]
fn a_stance_refused_by_the_output_guard_is_empty_in_its_foots_files() {
    let mut bytes = hostile_c3d::walk_bytes();
    let c3d = parse(&bytes);
    let at = hostile_c3d::data_at(&c3d, "ANALOG", "SCALE");
    for &c in &c3d.plates[3].channels {
        let k = at + 4 * c;
        let scale = f32::from_le_bytes(bytes[k..k + 4].try_into().unwrap());
        assert_eq!(scale, 1.0);
        bytes[k..k + 4].copy_from_slice(&(20.0 * scale).to_le_bytes());
    }
    let fmu = common::fmu_dir();
    let out = tempfile::tempdir().unwrap();
    let (config, original) = writing_and_original(fmu.path(), out.path());
    let scaled = run(&config, &parse(&bytes));
    let (right, why) = first_right_stance(&scaled);
    println!("{}: {why}", right.stance.name());
    assert!(
        right.refused && why.contains("beyond the 10 N.m/kg any ankle gives"),
        "{why}"
    );
    assert_eq!(compared(&scaled), original[1..]);
    let (strike, off) = (right.stance.strike_s, right.stance.off_s.unwrap());
    let results = std::fs::read_to_string(out.path().join("right/results.csv")).unwrap();
    let rows: Vec<&str> = results
        .lines()
        .skip(1)
        .filter(|l| {
            let t: f64 = l.split(',').next().unwrap().parse().unwrap();
            t >= strike + 1e-6 && t <= off - 1e-6
        })
        .collect();
    assert!(rows.len() > 60, "{} rows", rows.len());
    for row in rows {
        assert!(row.split(',').skip(1).all(str::is_empty), "{row}");
    }
    let summary = std::fs::read_to_string(out.path().join("right/summary.txt")).unwrap();
    let line = format!("refused  results from {strike:.3} s to {off:.3} s (the FMU's ankle moment");
    assert!(summary.contains(&line), "{summary}");
    let trial = std::fs::read_to_string(out.path().join("summary.txt")).unwrap();
    assert!(
        trial.contains(&format!(
            "{}: skipped, the FMU's ankle moment reaches",
            right.stance.name()
        )),
        "{trial}"
    );
}
