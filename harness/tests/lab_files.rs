//! Gait-lab files as other labs write them, built from `data/kineticstoolkit-c3d/walk.c3d.zip`
//! (Vicon Nexus + pyCGM2 CGM2.1: LAJC/RAJC and LTIO/RTIO, `LAnkleMoment`/`RAnkleMoment`)
//! changed in memory: Plug-in Gait's joint centres only (no LAJC/RAJC), no joint centre at
//! all, plates whose baseline was not zeroed, a plate loaded to its last sample, and a
//! second model's ankle moment beside the first.

use harness::c3d::C3d;
use harness::kinematics::profile::Side;
use harness::run::lab::{
    read_c3d, report_html, run_c3d_read, summary_text, LabRunConfig, LabRunResult,
    StanceComparison, MALLEOLUS_PEAK_COST,
};
use nalgebra::Vector3;
use std::path::{Path, PathBuf};
mod common;

fn walk_zip() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/kineticstoolkit-c3d/walk.c3d.zip")
}

fn walk() -> C3d {
    read_c3d(&walk_zip()).unwrap_or_else(|e| panic!("{e}"))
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
    assert!(report_html(&malleolus, false).contains("malleolus marker RANK"));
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
        plots: false,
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
    let output = std::process::Command::new(env!("CARGO_BIN_EXE_harness"))
        .args(["run", "--fmu"])
        .arg(fmu.path())
        .arg("--input")
        .arg(walk_zip())
        .args([
            "--start-time",
            "1.6",
            "--stop-time",
            "2.5",
            "--fill-gaps",
            "0.05",
        ])
        .arg("--out")
        .arg(out.path())
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&output.stdout);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "{stdout}\n{stderr}");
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
