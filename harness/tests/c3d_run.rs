//! A gait lab's C3D trial through the FMU, both feet, against the lab's own result:
//! `data/kineticstoolkit-c3d/walk.c3d.zip` (Vicon Nexus 2.12 + pyCGM2 CGM2.1, 4 AMTI TYPE 2
//! plates, 73.4 kg). With no mapping the Plug-in Gait / CGM profile is chosen, the ankle is
//! the file's LAJC/RAJC, plate 4 carries the right foot and plate 2 the left, and plate 1,
//! which both feet share at the end of the trial, is skipped with a message. On the two
//! clean stances the sagittal ankle moment (−ankle.moment / body mass) agrees with
//! pyCGM2's RAnkleMoment/LAnkleMoment (X, N·mm/kg, plantarflexion positive).
//!
//! The aims: peak within 0.08 N·m/kg, peak time within 0.02 s, RMS ≤ 0.05 N·m/kg,
//! r ≥ 0.995. Measured (walk.c3d, 6 Hz marker filter, plates as recorded):
//!
//! | stance | peak FMU / lab, N·m/kg | Δ peak | Δ time | RMS, N·m/kg | r |
//! |---|---|---|---|---|---|
//! | right 1.661–2.364 s (plate 4) | 1.351 / 1.344 | +0.006 | 0.00 s | 0.010 | 0.9999 |
//! | left 2.224–2.892 s (plate 2) | 1.322 / 1.354 | −0.032 | 0.00 s | 0.021 | 0.9999 |
//!
//! The bounds below are those figures with a margin (tighter than the aims).

use harness::c3d::C3d;
use harness::kinematics::lab::{lab_trial, LabOptions};
use harness::kinematics::profile::{MarkerProfile, Side};
use harness::run::lab::{run_c3d, run_c3d_read, LabRunConfig, LabRunResult};
use std::path::{Path, PathBuf};
mod common;
use common::{walk, walk_zip};

/// The compared stances as (side, strike, comparison), printed.
fn compared(result: &LabRunResult) -> Vec<(Side, f64, harness::run::lab::StanceComparison)> {
    let mut out = Vec::new();
    for s in &result.stances {
        if let Some(c) = s.comparison {
            println!(
                "{}: peak {:.4} at {:.3} s, lab {:.4} at {:.3} s, RMS {:.4} N.m/kg, r {:.5}",
                s.stance.name(),
                c.peak,
                c.peak_time,
                c.lab_peak,
                c.lab_peak_time,
                c.rms,
                c.r
            );
            out.push((s.stance.side, s.stance.strike_s, c));
        }
    }
    out
}

/// walk.c3d through the FMU with the default options, into a temporary folder (returned
/// with the result, to keep it).
fn run_walk() -> (tempfile::TempDir, LabRunResult) {
    let fmu = common::fmu_dir();
    let out = tempfile::tempdir().unwrap();
    let config = LabRunConfig {
        out: Some(out.path().to_path_buf()),
        ..LabRunConfig::new(fmu.path().to_path_buf(), walk_zip())
    };
    let result = run_c3d(&config).unwrap_or_else(|e| panic!("{e}"));
    (out, result)
}

#[test]
fn walk_c3d_both_feet_agree_with_pycgm2s_ankle_moment() {
    let (out, result) = run_walk();
    let trial = &result.trial;
    assert_eq!(trial.profile, "Plug-in Gait / CGM");
    assert_eq!(result.body_mass.0, 73.4);
    let ankles: Vec<&str> = trial.feet.iter().map(|f| f.ankle.as_str()).collect();
    assert_eq!(ankles, ["LAJC", "RAJC"]);
    // the subject walks along the lab's +y, z up
    assert!(trial.plane.forward.y > 0.999, "{:?}", trial.plane);
    assert_eq!(trial.plane.up.z, 1.0);
    assert_eq!(trial.stances_from, "events");

    let plates: Vec<(usize, Option<Side>)> =
        trial.plates.iter().map(|l| (l.plate, l.side)).collect();
    assert_eq!(
        plates,
        [(4, Some(Side::Right)), (2, Some(Side::Left)), (1, None)]
    );
    let shared = trial.plates[2].skipped.as_deref().unwrap();
    assert!(shared.contains("both feet"), "{shared}");
    assert!(
        trial.notes.iter().any(|n| n.contains("plate 1")),
        "{:?}",
        trial.notes
    );

    // five stances in the events; two measured, three skipped with the reason
    let summary: Vec<(Side, Option<&str>)> = result
        .stances
        .iter()
        .map(|s| (s.stance.side, s.stance.skipped.as_deref()))
        .collect();
    assert_eq!(summary.len(), 5, "{summary:?}");
    assert!(summary[0]
        .1
        .unwrap()
        .contains("starts after its foot strike"));
    assert!(summary[1].1.is_none() && summary[2].1.is_none());
    assert!(summary[3].1.unwrap().contains("plate 1"), "{summary:?}");
    assert!(summary[4].1.unwrap().contains("ends before its foot off"));

    let compared = compared(&result);
    assert_eq!(compared.len(), 2);
    let (right, left) = (compared[0].2, compared[1].2);
    assert_eq!((compared[0].0, compared[1].0), (Side::Right, Side::Left));
    // measured: right +0.007, left -0.032 N.m/kg; both peaks at the lab's frame
    assert!((right.peak - right.lab_peak).abs() <= 0.02, "{right:?}");
    assert!((left.peak - left.lab_peak).abs() <= 0.05, "{left:?}");
    for c in [right, left] {
        assert!((c.peak_time - c.lab_peak_time).abs() <= 0.0101, "{c:?}");
        assert!((1.2..1.5).contains(&c.peak), "{c:?}");
        assert!(c.r >= 0.999, "{c:?}");
        assert!(c.frames >= 60, "{c:?}");
    }
    // measured: 0.011 and 0.021 N.m/kg
    assert!(right.rms <= 0.02, "{right:?}");
    assert!(left.rms <= 0.035, "{left:?}");

    for file in [
        "summary.txt",
        "stances.csv",
        "left/results.csv",
        "left/marker_inputs.csv",
        "right/results.csv",
    ] {
        assert!(out.path().join(file).exists(), "{file}");
    }
    let text = std::fs::read_to_string(out.path().join("summary.txt")).unwrap();
    assert!(
        text.contains("right stance 1.661–2.364 s (plate 4)"),
        "{text}"
    );
    assert!(
        text.contains("skipped, on plate 1, struck by both feet"),
        "{text}"
    );
    let table = std::fs::read_to_string(out.path().join("stances.csv")).unwrap();
    assert_eq!(table.lines().count(), 6, "{table}");
}

/// The check has teeth: the antero-posterior ground reaction reversed (as a wrong plate frame
/// would) still gives a plausible curve (peaks 1.21 and 1.20 N·m/kg) but misses the lab's by
/// RMS 0.217 (right) and 0.195 N·m/kg (left), r 0.90: far outside the bounds above.
/// `--plate-cutoff 25` (the force-plate cutoff of pyCGM2's settings): the plates filtered at
/// the analog rate before they are taken at the frames still meet the aims on both clean
/// stances and change the moment (the filter is applied), but by little: walk.c3d's AMTI
/// channels carry little above 25 Hz. Measured: right peak 1.3519 (as recorded 1.3512),
/// RMS 0.0137 (0.0114); left peak 1.3225 (1.3217), RMS 0.0207 (0.0206). The lab's own moment
/// agrees no better with the filtered plates, so they stay as recorded by default.
#[test]
fn plates_low_passed_at_25_hz_still_agree_with_pycgm2() {
    use harness::kinematics::Filter;
    let fmu = common::fmu_dir();
    let run = |plate_filter: Filter| {
        let config = LabRunConfig {
            options: LabOptions {
                plate_filter,
                ..LabOptions::default()
            },
            ..LabRunConfig::new(fmu.path().to_path_buf(), walk_zip())
        };
        run_c3d(&config).unwrap_or_else(|e| panic!("{e}"))
    };
    let raw = run(Filter::None);
    let filtered = run(Filter::Butterworth { cutoff_hz: 25.0 });
    let (raw, filtered) = (compared(&raw), compared(&filtered));
    assert_eq!(filtered.len(), 2);
    for ((side, _, r), (_, _, f)) in raw.iter().zip(&filtered) {
        assert!((f.peak - f.lab_peak).abs() < 0.08, "{side}: {f:?}");
        assert!(
            (f.peak_time - f.lab_peak_time).abs() <= 0.02,
            "{side}: {f:?}"
        );
        assert!(f.rms <= 0.05 && f.r >= 0.995, "{side}: {f:?}");
        // applied, and by little
        assert!(f.peak != r.peak, "{side}: the filter changed nothing");
        assert!(
            (f.peak - r.peak).abs() < 0.01 && (f.rms - r.rms).abs() < 0.01,
            "{side}"
        );
    }
}

#[test]
fn a_reversed_antero_posterior_force_is_caught() {
    let mut c3d = walk();
    for plate in &mut c3d.plates {
        for f in &mut plate.force {
            f.y = -f.y;
        }
    }
    let fmu = common::fmu_dir();
    let config = LabRunConfig::new(fmu.path().to_path_buf(), walk_zip());
    let result = run_c3d_read(&config, &c3d).unwrap_or_else(|e| panic!("{e}"));
    let compared = compared(&result);
    assert_eq!(compared.len(), 2);
    for (_, _, c) in compared {
        assert!(c.rms > 0.15 && c.r < 0.95, "{c:?}");
    }
}

/// Without events, stances are the loaded runs of the plates given to each foot (the 20 N
/// threshold), and a foot is in stance while its slower marker moves at most 0.8 m/s: the same
/// plates go to the same feet and plate 1 is still found shared.
#[test]
fn without_events_the_stances_come_from_the_force_threshold() {
    let mut c3d = walk();
    c3d.events.clear();
    let profile = MarkerProfile::choose(&c3d.points.labels).unwrap();
    let trial = lab_trial(&c3d, &profile, &LabOptions::default()).unwrap();
    assert_eq!(trial.stances_from, "force threshold");
    let plates: Vec<(usize, Option<Side>)> =
        trial.plates.iter().map(|l| (l.plate, l.side)).collect();
    assert_eq!(
        plates,
        [(4, Some(Side::Right)), (2, Some(Side::Left)), (1, None)]
    );
    let stances: Vec<(Side, f64)> = trial.stances.iter().map(|s| (s.side, s.strike_s)).collect();
    assert_eq!(stances.len(), 2, "{stances:?}");
    // the 20 N threshold crosses within a frame of the events (1.6605 s, 2.2235 s)
    assert_eq!(stances[0].0, Side::Right);
    assert!((stances[0].1 - 1.6605).abs() < 0.01, "{stances:?}");
    assert!((stances[1].1 - 2.2235).abs() < 0.01, "{stances:?}");
}

/// A TOML profile naming the malleolus markers (no joint centre): the run names them, and the
/// agreement shows what the ankle point costs. Measured with LANK/RANK (lateral malleoli)
/// instead of LAJC/RAJC: right peak 1.450 vs 1.344 N·m/kg, RMS 0.105, r 0.9989; left peak
/// 1.354 vs 1.354, RMS 0.017, r 0.9996 — the right malleolus marker sits about 1 cm from
/// pyCGM2's joint centre in the sagittal plane.
#[test]
fn a_toml_profile_runs_and_a_missing_marker_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let profile = dir.path().join("malleoli.toml");
    std::fs::write(
        &profile,
        "name = \"malleoli\"\n[left]\nheel = \"LHEE\"\nankle = \"LANK\"\ntoe = \"LTOE\"\n\
         [right]\nheel = \"RHEE\"\nankle = \"RANK\"\ntoe = \"RTOE\"\n",
    )
    .unwrap();
    let fmu = common::fmu_dir();
    let config = LabRunConfig {
        profile: Some(profile.clone()),
        ..LabRunConfig::new(fmu.path().to_path_buf(), walk_zip())
    };
    let result = run_c3d(&config).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(result.trial.profile, "malleoli");
    assert_eq!(result.trial.feet[0].ankle, "LANK");
    let compared = compared(&result);
    assert_eq!(compared.len(), 2);
    for (_, _, c) in compared {
        assert!(c.r >= 0.998 && c.rms <= 0.13, "{c:?}");
    }

    std::fs::write(
        &profile,
        "[right]\nheel = \"RHEE\"\nankle = \"RLAT\"\ntoe = \"RTOE\"\n",
    )
    .unwrap();
    let e = run_c3d(&config).unwrap_err().to_string();
    assert!(
        e.contains("walk.c3d") && e.contains("custom") && e.contains("right foot: no marker RLAT"),
        "{e}"
    );
}

/// `harness run --input walk.c3d.zip` in one command; options that mean nothing for a C3D
/// are refused by name.
#[test]
fn harness_run_takes_a_c3d_with_no_mapping() {
    let fmu = common::fmu_dir();
    let out = tempfile::tempdir().unwrap();
    let (code, stdout, stderr) =
        common::run_trial(fmu.path(), &walk_zip(), &[&"--out", &out.path()]);
    assert_eq!(code, Some(0), "{stdout}\n{stderr}");
    assert!(stdout.contains("Plug-in Gait / CGM"), "{stdout}");
    assert!(
        stdout.contains("left stance 2.224–2.892 s (plate 2)"),
        "{stdout}"
    );
    assert!(
        stderr.contains("plate 1") && stderr.contains("both feet"),
        "{stderr}"
    );

    let (code, _, stderr) = common::run_trial(fmu.path(), &walk_zip(), &[&"--step", &"0.02"]);
    assert_ne!(code, Some(0));
    assert!(
        stderr.contains("--step is not used with a .c3d input"),
        "{stderr}"
    );
}

/// Each measured stance over 0–100 % stance (`harness::stance`): 101 points from foot
/// strike to foot off, the moment's peak (from the samples) the same value and time as the
/// comparison's, at its % stance; the tendon force in body weights; the mean of a side with
/// one stance that stance, its SD NaN; `stance_curves.csv`, the peaks in `stances.csv`, and
/// the charts of both feet over stance as SVG and PNG.
#[test]
fn each_measured_stance_is_normalised_to_percent_stance() {
    let (out, result) = run_walk();
    let measured: Vec<_> = result
        .stances
        .iter()
        .filter_map(|s| Some((s, s.curves.as_ref()?, s.comparison?)))
        .collect();
    assert_eq!(measured.len(), 2, "the two clean stances");
    let mass = result.body_mass.0;
    for (s, k, c) in &measured {
        let off = s.stance.off_s.expect("measured");
        assert_eq!(k.moment.len(), 101);
        assert_eq!(k.moment_peak.value, c.peak);
        assert_eq!(k.moment_peak.time, c.peak_time);
        let percent = 100.0 * (c.peak_time - s.stance.strike_s) / (off - s.stance.strike_s);
        assert!((k.moment_peak.percent - percent).abs() < 1e-9);
        // walking: the plantarflexion peak in late stance, 60-85 %
        assert!((60.0..85.0).contains(&percent), "{percent}");
        // the normalised curve at 0 % and 100 % is the run at strike and off
        let run = result.run(s.stance.side).expect("run");
        let (time, moment) = (run.time(), run.output("ankle.moment").expect("moment"));
        let at = |t: f64| {
            let i = time.partition_point(|&x| x <= t).clamp(1, time.len() - 1);
            let w = (t - time[i - 1]) / (time[i] - time[i - 1]);
            -(moment[i - 1] + w * (moment[i] - moment[i - 1])) / mass
        };
        assert!((k.moment[0] - at(s.stance.strike_s)).abs() < 1e-12);
        assert!((k.moment[100] - at(off)).abs() < 1e-12);
        for (n, bw) in k.force.iter().zip(&k.force_bw) {
            assert!((bw - n / (mass * 9.80665)).abs() < 1e-12);
        }
        // the strain peak in % and the tendon force peak coincide with the moment's
        // (the fixed lever: F = -M/r; the linear tendon: strain follows F)
        assert_eq!(k.force_peak.time, k.moment_peak.time);
        assert_eq!(k.strain_peak.time, k.moment_peak.time);
    }

    let curves = std::fs::read_to_string(out.path().join("stance_curves.csv")).unwrap();
    let mut lines = curves.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header[0], "pct_stance");
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 101);
    let column = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (one, mean, sd) = (
        column("right1.ankle_moment_Nm_per_kg"),
        column("right_mean.ankle_moment_Nm_per_kg"),
        column("right_sd.ankle_moment_Nm_per_kg"),
    );
    for row in &rows {
        assert_eq!(row[one], row[mean], "one right stance: its mean is itself");
        assert_eq!(row[sd], "NaN");
    }
    for column in [
        "right1.ankle_moment_Nm_per_kg",
        "left1.tendon_strain_pct",
        "right_mean.tendon_force_BW",
        "right_sd.tendon_force_BW",
    ] {
        assert!(header.contains(&column), "{column} in {header:?}");
    }
    let table = std::fs::read_to_string(out.path().join("stances.csv")).unwrap();
    assert!(table
        .lines()
        .next()
        .unwrap()
        .contains("peak_tendon_force_BW"));
    for chart in [
        "stance_ankle_moment",
        "stance_tendon_force",
        "stance_tendon_strain",
    ] {
        // SVG alone unless --plots png asks for the PNG too
        assert!(out.path().join(format!("{chart}.svg")).is_file(), "{chart}");
        assert!(!out.path().join(format!("{chart}.png")).exists(), "{chart}");
    }
}

/// `harness batch`: two copies of walk.c3d in two folders and a truncated file. The two
/// run, each into its own folder, with the same stances as a single run; the bad one is a
/// row of its own with the reader's error (its byte and parameter) and the exit code is 5;
/// batch.csv holds a row per stance of every trial.
#[test]
fn a_batch_goes_past_a_bad_file_and_tables_every_stance() {
    use harness::run::batch::{expand, run_batch, BatchConfig};
    let fmu = common::fmu_dir();
    let lab = tempfile::tempdir().unwrap();
    for folder in ["s1", "s2"] {
        std::fs::create_dir_all(lab.path().join(folder)).unwrap();
        std::fs::copy(walk_zip(), lab.path().join(folder).join("walk.c3d.zip")).unwrap();
    }
    // walk.c3d cut in its parameter section
    let mut zip = zip::ZipArchive::new(std::fs::File::open(walk_zip()).unwrap()).unwrap();
    let mut bytes = Vec::new();
    std::io::Read::read_to_end(&mut zip.by_name("walk.c3d").unwrap(), &mut bytes).unwrap();
    std::fs::write(lab.path().join("s2/broken.c3d"), &bytes[..3000]).unwrap();
    let pattern = format!("{}/**/*.c3d*", lab.path().display());
    let trials = expand(std::slice::from_ref(&pattern)).unwrap();
    assert_eq!(trials.len(), 3, "{trials:?}");
    let out = tempfile::tempdir().unwrap();
    let config = BatchConfig::new(fmu.path().to_path_buf(), trials, out.path().to_path_buf());
    let result = run_batch(&config).unwrap_or_else(|e| panic!("{e}"));
    let failed: Vec<_> = result.failed().collect();
    assert_eq!(failed.len(), 1);
    assert!(failed[0].file.ends_with("s2/broken.c3d"));
    let error = failed[0].result.as_ref().err().unwrap();
    assert!(
        error.contains("byte") && error.contains("parameter"),
        "{error}"
    );
    for folder in ["s1_walk", "s2_walk"] {
        assert!(
            out.path().join(folder).join("stances.csv").is_file(),
            "{folder}"
        );
        assert!(out.path().join(folder).join("right/results.csv").is_file());
        // no charts unless asked for
        assert!(!out
            .path()
            .join(folder)
            .join("stance_ankle_moment.svg")
            .exists());
    }
    let single = run_c3d(&LabRunConfig::new(fmu.path().to_path_buf(), walk_zip())).unwrap();
    for trial in result.trials.iter().filter(|t| t.result.is_ok()) {
        let ran = trial.result.as_ref().unwrap();
        let peaks: Vec<_> = ran.stances.iter().map(|s| s.peak).collect();
        let alone: Vec<_> = single.stances.iter().map(|s| s.peak).collect();
        assert_eq!(peaks, alone, "{}", trial.file.display());
    }
    let table = std::fs::read_to_string(&result.table).unwrap();
    let rows: Vec<&str> = table.lines().skip(1).collect();
    assert_eq!(rows.len(), 2 * 5 + 1, "{table}");
    assert_eq!(rows.iter().filter(|r| r.contains(",failed: ")).count(), 1);
    assert_eq!(
        rows.iter()
            .filter(|r| r.contains(",right,") && r.contains(",4,"))
            .count(),
        2
    );

    // the command: the same trials, exit code 5 for the failure
    let cli = out.path().join("cli");
    let (code, stdout, _) =
        common::batch(&[pattern.as_ref(), "--output".as_ref(), cli.as_os_str()]);
    assert_eq!(code, Some(5), "{stdout}");
    assert!(
        stdout.contains("2 of 3 trials run, 4 stances measured"),
        "{stdout}"
    );
    assert!(
        stdout.contains("1 failed:") && stdout.contains("broken.c3d"),
        "{stdout}"
    );
}

/// `harness batch` prints where its time went: each trial's phases (reading, filtering, the
/// kinematics, the FMU, writing) are parts of its own time on its thread, so they add up to
/// no more than it, and the summary's line is their sums. The FMU is opened once for all
/// trials; one that does not open fails every trial with its error, as each trial's own
/// opening did.
#[test]
fn a_batch_prints_its_time_per_phase_and_an_fmu_that_does_not_open_fails_each_trial() {
    use harness::run::batch::{run_batch, summary_text, BatchConfig};
    use std::time::Duration;
    let fmu = common::fmu_dir();
    let lab = tempfile::tempdir().unwrap();
    let trials: Vec<PathBuf> = ["a.c3d.zip", "b.c3d.zip"]
        .iter()
        .map(|name| {
            let path = lab.path().join(name);
            std::fs::copy(walk_zip(), &path).unwrap();
            path
        })
        .collect();
    let out = tempfile::tempdir().unwrap();
    let config = BatchConfig::new(fmu.path().to_path_buf(), trials.clone(), out.path().into());
    let result = run_batch(&config).unwrap_or_else(|e| panic!("{e}"));
    let mut sums = [Duration::ZERO; 5];
    for trial in &result.trials {
        let p = trial.result.as_ref().unwrap().phases;
        let phases = [p.read, p.filter, p.kinematics, p.fmu, p.write];
        assert!(phases.iter().all(|d| !d.is_zero()), "{p:?}");
        assert!(
            phases.iter().sum::<Duration>() <= trial.elapsed,
            "{p:?} {:?}",
            trial.elapsed
        );
        for (sum, d) in sums.iter_mut().zip(phases) {
            *sum += d;
        }
    }
    let text = summary_text(&result);
    let line = text
        .lines()
        .find(|l| l.starts_with("time per phase"))
        .expect(&text);
    let printed: Vec<f64> = line
        .split(' ')
        .filter_map(|w| w.trim_end_matches(',').parse().ok())
        .collect();
    assert_eq!(printed.len(), 6, "{line}");
    for (shown, sum) in printed.iter().zip(sums) {
        assert!(
            (shown - sum.as_secs_f64()).abs() <= 0.0005,
            "{line}: {sum:?}"
        );
    }
    for name in ["read", "filter", "kinematics", "FMU", "write", "other"] {
        assert!(line.contains(&format!(" {name} ")), "{line}");
    }

    let missing = lab.path().join("no.fmu");
    let config = BatchConfig::new(missing.clone(), trials, out.path().join("x"));
    let result = run_batch(&config).unwrap_or_else(|e| panic!("{e}"));
    let alone = harness::run::open(&missing).err().unwrap().to_string();
    for trial in &result.trials {
        assert_eq!(trial.result.as_ref().err(), Some(&alone));
    }
}

/// walk.c3d with FORCE_PLATFORM:USED set to 0 (its two bytes, in the parameter section):
/// the same markers, events and mass, and no plate.
fn walk_without_plates(dir: &Path) -> PathBuf {
    let mut zip = zip::ZipArchive::new(std::fs::File::open(walk_zip()).unwrap()).unwrap();
    let mut bytes = Vec::new();
    std::io::Read::read_to_end(&mut zip.by_name("walk.c3d").unwrap(), &mut bytes).unwrap();
    let c3d = C3d::parse(&bytes, Path::new("walk.c3d"), Default::default()).unwrap();
    let used = c3d.parameters.get("FORCE_PLATFORM", "USED").unwrap();
    assert!(used.dimensions.is_empty(), "a scalar");
    // record: name length, group id, name, offset to the next, type, dimensions, data
    let name = usize::from((bytes[used.offset] as i8).unsigned_abs());
    let data = used.offset + 2 + name + 2 + 2;
    assert_eq!(bytes[data - 2], 2, "an integer");
    bytes[data..data + 2].copy_from_slice(&[0, 0]);
    let path = dir.join("no_plates.c3d");
    std::fs::write(&path, &bytes).unwrap();
    assert!(C3d::read(&path).unwrap().plates.is_empty());
    path
}

/// A C3D trial without force plates measured nothing: `harness run` fails with exit code 1
/// naming the file and why (it exited 0 with a "peak tendon force 3.9 N" of the swinging
/// foot), and `harness batch` counts it as failed beside a good trial (exit code 5).
#[test]
fn a_trial_without_plates_is_an_error_and_fails_in_a_batch() {
    let fmu = common::fmu_dir();
    let lab = tempfile::tempdir().unwrap();
    let trial = walk_without_plates(lab.path());
    let out = tempfile::tempdir().unwrap();
    let (code, stdout, stderr) =
        common::run_trial(fmu.path(), &trial, &[&"--out", &out.path().join("run")]);
    assert_eq!(code, Some(1), "{stdout}\n{stderr}");
    assert!(
        stderr.contains(&format!("{}: it has no force plate", trial.display()))
            && stderr.contains("nothing was measured"),
        "{stderr}"
    );
    assert!(!stdout.contains("peak tendon force"), "{stdout}");

    std::fs::copy(walk_zip(), lab.path().join("walk.c3d.zip")).unwrap();
    let pattern = format!("{}/*.c3d*", lab.path().display());
    let batch = out.path().join("batch");
    let (code, stdout, _) =
        common::batch(&[pattern.as_ref(), "--output".as_ref(), batch.as_os_str()]);
    assert_eq!(code, Some(5), "{stdout}");
    assert!(
        stdout.contains("1 of 2 trials run") && stdout.contains("no_plates.c3d"),
        "{stdout}"
    );
}

/// What the report shows (issue 20): the lab's own moment drawn on the chart over stance
/// beside ours and written to `stance_curves.csv`; each foot's plots in the report's units,
/// sign and side colour (the peak read off the right foot's SVG is the stance table's
/// 1.351 N·m/kg, plantarflexion positive), with no line over the stance on plate 1 whose load
/// is unknown; the strain said to come from the FMU's default tendon, the band a reference.
#[test]
fn the_report_draws_the_labs_moment_and_one_convention() {
    let (out, result) = run_walk();
    let chart = std::fs::read_to_string(out.path().join("stance_ankle_moment.svg")).unwrap();
    for name in ["lab (RAnkleMoment)", "lab (LAnkleMoment)"] {
        assert!(chart.lines().any(|l| l.trim() == name), "{name}");
    }
    let curves = std::fs::read_to_string(out.path().join("stance_curves.csv")).unwrap();
    let header: Vec<&str> = curves.lines().next().unwrap().split(',').collect();
    for name in [
        "right1.lab_ankle_moment_Nm_per_kg",
        "left1.lab_ankle_moment_Nm_per_kg",
    ] {
        assert!(header.contains(&name), "{name} in {header:?}");
    }

    // the right foot: green, in N·m/kg, plantarflexion positive
    let path = out.path().join("right/ankle_moment.svg");
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.contains("ankle moment (N.m/kg, plantarflexion +)"));
    assert!(text.contains("Ankle moment of the right foot (plantarflexion positive)"));
    let svg = common::read_svg(&path, "#2CA02C", "#808080");
    let top = svg.top_value();
    let table = result
        .stances
        .iter()
        .find(|s| s.stance.side == Side::Right && s.comparison.is_some())
        .and_then(|s| s.peak)
        .expect("the right stance's peak")
        .0;
    println!("peak read off the right foot's SVG {top:.3} N.m/kg, table {table:.3}");
    assert!((top - table).abs() < 0.01, "{top} vs {table}");
    // the stance on plate 1 (2.740–3.500 s), its load unknown: shaded, and no line over it
    assert!(!svg.rects.is_empty(), "the unknown stance is shaded");
    for (x, width) in &svg.rects {
        let inside: Vec<_> = svg
            .lines
            .iter()
            .flatten()
            .filter(|p| p.0 > x + 1.0 && p.0 < x + width - 1.0)
            .collect();
        assert!(
            inside.is_empty(),
            "line points over the unknown stance: {inside:?}"
        );
    }
    assert!(
        svg.lines.len() >= 2,
        "the line is broken at the unknown stance"
    );
    assert!(text.contains("stance, load unknown (no line)"));

    let summary = std::fs::read_to_string(out.path().join("summary.txt")).unwrap();
    assert!(
        summary.contains(
            "peak tendon strain          6.14 % at t = 2.1800 s, from the FMU's default tendon \
             (tendon.k1 = 188 N/mm, tendon.restLength = 171.7 mm, tendon.alpha = 1), not the \
             subject's"
        ),
        "{summary}"
    );
    assert!(!summary.contains("risk band"), "{summary}");
    assert!(summary.contains("a reference: this is the FMU's default tendon"));
    let html = std::fs::read_to_string(out.path().join("report.html")).unwrap();
    assert!(html.contains("from the FMU's default tendon"), "{html}");
}

/// Unknown is not zero (issue 20): each foot's `results.csv` has empty cells, not the
/// outputs of a 0 N load, over the stances whose load is unknown (the right stance on
/// plate 1, 2.740–3.500 s, which both feet struck; the left ones the recording cuts), and
/// the harness's reader takes them as missing; the per-foot summary says so and its peaks
/// are those of the measured stances (right 1982.6 N at 2.18 s).
#[test]
fn results_csv_holds_no_value_where_the_load_is_unknown() {
    use harness::recordings::Recording;
    let (out, result) = run_walk();
    for (side, unknown) in [
        ("right", vec![(2.74, 3.5)]),
        ("left", vec![(1.52, 1.81), (3.33, f64::INFINITY)]),
    ] {
        let path = out.path().join(side).join("results.csv");
        let text = std::fs::read_to_string(&path).unwrap();
        let inside = |t: f64| unknown.iter().any(|&(a, b)| t >= a - 1e-6 && t <= b + 1e-6);
        let (mut blank, mut known) = (0, 0);
        for line in text.lines().skip(1) {
            let cells: Vec<&str> = line.split(',').collect();
            let t: f64 = cells[0].parse().unwrap();
            if inside(t) {
                assert!(cells[1..].iter().all(|c| c.is_empty()), "{side} {line}");
                blank += 1;
            } else {
                assert!(cells[1..].iter().all(|c| !c.is_empty()), "{side} {line}");
                known += 1;
            }
        }
        println!("{side}: {blank} rows empty, {known} with values");
        assert!(
            blank >= 30 && known >= 60,
            "{side}: {blank} empty, {known} known"
        );
        let read = Recording::read(&path).unwrap_or_else(|e| panic!("{e}"));
        let force = read.column("tendon.force").unwrap();
        assert_eq!(force.iter().filter(|f| f.is_nan()).count(), blank);
        let summary = std::fs::read_to_string(out.path().join(side).join("summary.txt")).unwrap();
        assert!(
            summary.contains("results.csv's cells are empty there"),
            "{summary}"
        );
    }
    let summary = std::fs::read_to_string(out.path().join("right/summary.txt")).unwrap();
    for line in [
        "unknown  load from 2.740 s to 3.500 s (a stance not measured)",
        "peak tendon force           1982.6 N",
    ] {
        assert!(summary.contains(line), "{line} in {summary}");
    }
    let right = result.run(Side::Right).unwrap();
    let peak = right.summary.to_string();
    assert!(peak.contains("at t = 2.1800 s"), "{peak}");
}

/// The peak tendon strain (%) and force (N) of the right stance on plate 4 in a batch's
/// `batch.csv`.
fn right_peaks(batch: &Path) -> (f64, f64) {
    let table = std::fs::read_to_string(batch.join("batch.csv")).unwrap();
    let header: Vec<&str> = table.lines().next().unwrap().split(',').collect();
    let row: Vec<&str> = table
        .lines()
        .find(|r| r.contains(",right,") && r.contains(",4,"))
        .expect(&table)
        .split(',')
        .collect();
    let cell = |name: &str| -> f64 {
        let i = header.iter().position(|h| *h == name).unwrap();
        row[i]
            .parse()
            .unwrap_or_else(|e| panic!("{name} '{}': {e}", row[i]))
    };
    (cell("peak_tendon_strain_pct"), cell("peak_tendon_force_N"))
}

/// Issue 20's leftovers: `harness batch` takes `--start-values`, `--set` and `--strict` as
/// `harness run` does. The tendon law F = k1·dref·(d/dref)^alpha under the same
/// inverse-dynamics force: with alpha = 2 and k1 = 188 N/mm (the start values), then k1
/// four times larger
/// (--set, applied after them), the strain at the same force is half (closed form
/// (1/4)^(1/2)); the force is unchanged. A --set of no variable stops the batch before any
/// trial, naming it; a strain warning under --strict is exit code 3 naming the trial.
#[test]
fn a_batch_takes_set_start_values_and_strict() {
    let lab = tempfile::tempdir().unwrap();
    std::fs::copy(walk_zip(), lab.path().join("walk.c3d.zip")).unwrap();
    let pattern = format!("{}/*.c3d.zip", lab.path().display());
    let start = lab.path().join("start.txt");
    std::fs::write(&start, "tendon.alpha = 2\ntendon.k1 = 188000\n").unwrap();
    let out = tempfile::tempdir().unwrap();
    let run = |name: &str, extra: &[&str]| {
        let folder = out.path().join(name);
        let mut args: Vec<&std::ffi::OsStr> = vec![
            pattern.as_ref(),
            "--output".as_ref(),
            folder.as_os_str(),
            "--start-values".as_ref(),
            start.as_os_str(),
        ];
        args.extend(extra.iter().map(std::ffi::OsStr::new));
        let (code, stdout, stderr) = common::batch(&args);
        (code, stdout, stderr, folder)
    };
    let (code, stdout, stderr, soft) = run("soft", &[]);
    assert_eq!(code, Some(0), "{stdout}\n{stderr}");
    let (code, stdout, stderr, stiff) = run("stiff", &["--set", "tendon.k1=752000"]);
    assert_eq!(code, Some(0), "{stdout}\n{stderr}");
    let (soft, stiff) = (right_peaks(&soft), right_peaks(&stiff));
    assert!((stiff.0 / soft.0 - 0.5).abs() < 1e-9, "{soft:?} {stiff:?}");
    assert!(
        (stiff.1 - soft.1).abs() < 1e-9 * soft.1,
        "{soft:?} {stiff:?}"
    );
    let summary = std::fs::read_to_string(out.path().join("stiff/walk/right/summary.txt")).unwrap();
    assert!(summary.contains("set      tendon.k1 = 752000"), "{summary}");

    let (code, stdout, stderr, folder) = run("typo", &["--set", "tendon.k9=1"]);
    assert_eq!(code, Some(1), "{stdout}\n{stderr}");
    assert!(
        stderr.contains("the FMU has no variable 'tendon.k9'"),
        "{stderr}"
    );
    assert!(!folder.exists(), "no trial ran");

    // the strain passes 1 % in the right stance: a warning, fatal only under --strict
    let warn = ["--set", "tendon.strainWarning=0.01"];
    let (code, stdout, stderr, _) = run("warned", &warn);
    assert_eq!(code, Some(0), "{stdout}\n{stderr}");
    let (code, stdout, stderr, _) = run("strict", &[warn[0], warn[1], "--strict"]);
    assert_eq!(code, Some(3), "{stdout}\n{stderr}");
    assert!(
        stderr.contains("--strict: the FMU sent") && stderr.contains("walk.c3d.zip: "),
        "{stderr}"
    );
    let (code, stdout, stderr, _) = run("clean", &["--strict"]);
    assert_eq!(code, Some(0), "{stdout}\n{stderr}");
}

/// A trial's filtering time is its own, returned by `lab_trial_timed` (it was a running
/// total per thread): the trial is `lab_trial`'s, and with neither the markers nor the
/// plates low-passed no filtering is counted at all.
#[test]
fn a_trials_filter_time_is_returned_with_it() {
    use harness::kinematics::lab::lab_trial_timed;
    use harness::kinematics::{Filter, MarkerOptions};
    let c3d = walk();
    let profile = MarkerProfile::choose(&c3d.points.labels).unwrap();
    let options = LabOptions::default();
    let (trial, _) = lab_trial_timed(&c3d, &profile, &options).unwrap();
    assert_eq!(trial, lab_trial(&c3d, &profile, &options).unwrap());
    let unfiltered = LabOptions {
        markers: MarkerOptions {
            filter: Filter::None,
            ..options.markers
        },
        plate_filter: Filter::None,
        ..options
    };
    let (_, filtered) = lab_trial_timed(&c3d, &profile, &unfiltered).unwrap();
    assert_eq!(filtered, std::time::Duration::ZERO);
}

/// Each foot's `fmpy_input.csv` is its `marker_inputs.csv` (the table the FMU was fed),
/// now written from that file's text rather than formatted twice.
#[test]
fn fmpy_input_csv_is_the_marker_inputs_table() {
    let (out, result) = run_walk();
    assert_eq!(result.runs.len(), 2);
    for side in ["left", "right"] {
        let read = |name: &str| std::fs::read(out.path().join(side).join(name)).unwrap();
        let fed = read("marker_inputs.csv");
        assert!(fed.starts_with(b"time,grf.x,grf.y,"), "{side}");
        assert_eq!(read("fmpy_input.csv"), fed, "{side}");
    }
}
