//! The recording readers against the real data in `data/` and against broken
//! input: every error names file, line and column; nothing panics.

use std::path::{Path, PathBuf};

use gait_data::recordings::{Format, Jump, Mapping, Recording, RecordingError};

fn data(relative: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../data")
        .join(relative)
}

fn read(relative: &str) -> Recording {
    let path = data(relative);
    match Recording::read(&path) {
        Ok(recording) => recording,
        Err(error) => panic!("{error}"),
    }
}

const GRF: &str = "opensim-gait2354/gait10dof18musc/subject01_walk_grf.mot";
const IK: &str = "opensim-gait2354/gait10dof18musc/subject01_walk_IK.mot";
const ID: &str = "opensim-gait2354/gait10dof18musc/subject01_walk_ID.sto";
const TRC: &str = "opensim-gait2354/gait2354/subject01_walk1.trc";
const RAW: &str = "csu-hmc-leg2d/rawdata.txt";

fn parse_err(text: &str, format: Format) -> RecordingError {
    match Recording::parse(text, format, Path::new("test.file")) {
        Ok(recording) => panic!("expected an error, read {} rows", recording.len()),
        Err(error) => error,
    }
}

// ---------------------------------------------------------------- real data

#[test]
fn grf_mot_reads_1501_rows_of_19_columns_at_600_hz() {
    let grf = read(GRF);
    assert_eq!(grf.len(), 1501);
    assert_eq!(grf.columns.len() + 1, 19, "time + 18 value columns");
    assert_eq!(grf.in_degrees, Some(true));
    assert!(grf
        .metadata
        .contains(&("nRows".to_string(), "1501".to_string())));
    let rate = grf
        .sample_rate()
        .expect("uniform within the 4-decimal rounding");
    assert!((rate - 600.0).abs() < 1e-9, "rate {rate}");
    assert_eq!(grf.time_resolution(), Some(1e-4));
    assert_eq!(grf.time[1], 0.0017);
    assert_eq!(
        grf.column("ground_force_vy").map(|c| c[0]),
        Some(745.4661142)
    );
    assert_eq!(
        grf.column("1_ground_force_vx").map(|c| c[0]),
        Some(17.26938127)
    );
    assert_eq!(
        grf.column("1_ground_torque_z").map(|c| c[0]),
        Some(6.88030347)
    );
    assert_eq!(grf.nan_counts().iter().map(|(_, n)| n).sum::<usize>(), 0);
    assert_eq!((grf.time[0], grf.time[1500]), (0.0, 2.5));
}

#[test]
fn ik_and_id_read_151_rows_at_60_hz() {
    let ik = read(IK);
    assert_eq!((ik.len(), ik.columns.len()), (151, 10));
    assert_eq!(ik.in_degrees, Some(true));
    assert_eq!(ik.column("ankle_angle_r").map(|c| c[0]), Some(12.81530059));
    assert!((ik.sample_rate().expect("uniform") - 60.0).abs() < 1e-6);

    let id = read(ID);
    assert_eq!((id.len(), id.columns.len()), (151, 10));
    assert_eq!(id.in_degrees, Some(false));
    assert!((id.sample_rate().expect("uniform") - 60.0).abs() < 1e-3);
    // SOURCE.md: right-foot peak −130.3 N·m at t = 1.233 s.
    let moment = id.column("ankle_angle_r_moment").expect("column");
    let (at, &peak) = moment
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(b.1))
        .expect("rows");
    assert!((peak + 130.3).abs() < 0.05, "peak {peak}");
    assert!((id.time[at] - 1.233).abs() < 0.001, "at {}", id.time[at]);
}

#[test]
fn grf_resampled_onto_ik_times_matches_the_grf_rows_at_those_times() {
    let grf = read(GRF);
    let ik = read(IK);
    let resampled = grf
        .resample(&ik.time)
        .expect("IK times lie inside the GRF span");
    assert_eq!(resampled.len(), 151);
    assert_eq!(resampled.time, ik.time);
    for (j, &t) in ik.time.iter().enumerate() {
        // Every 10th 600 Hz row is a 60 Hz time, up to the 4-decimal rounding
        // of the GRF time column (0.0167 for 0.01666667).
        let k = 10 * j;
        let offset = t - grf.time[k];
        assert!(
            offset.abs() <= 0.5e-4 + 1e-12,
            "row {k}: {t} vs {}",
            grf.time[k]
        );
        for column in &grf.columns {
            let got = resampled.column(&column.name).expect("same names")[j];
            let row = column.values[k];
            // Linear interpolation moves off the row value by at most the
            // rounding offset times the local slope.
            let slope = [k.checked_sub(1), Some(k + 1).filter(|&i| i < grf.len())]
                .into_iter()
                .flatten()
                .map(|i| ((column.values[i] - row) / (grf.time[i] - grf.time[k])).abs())
                .fold(0.0, f64::max);
            let bound = slope * offset.abs() + 1e-9 * row.abs().max(1.0);
            assert!(
                (got - row).abs() <= bound,
                "{} at {t}: {got} vs row {row} (bound {bound})",
                column.name
            );
        }
    }
    // At the GRF's own times the resampled values are the rows, exactly.
    let own: Vec<f64> = (0..151).map(|j| grf.time[10 * j]).collect();
    let exact = grf.resample(&own).expect("inside");
    for column in &grf.columns {
        let got = exact.column(&column.name).expect("same names");
        for (j, &value) in got.iter().enumerate() {
            assert_eq!(value, column.values[10 * j], "{}", column.name);
        }
    }
}

#[test]
fn resampling_outside_the_span_names_the_file_and_span() {
    let grf = read(GRF);
    let error = grf
        .resample(&[1.0, 2.6])
        .expect_err("2.6 s is past the end");
    let text = error.to_string();
    assert!(text.contains("subject01_walk_grf.mot"), "{text}");
    assert!(text.contains("0 s to 2.5 s"), "{text}");
    // OpenSim's ID times start at −0.0000005, within the GRF's 4-decimal rounding.
    let id = read(ID);
    let on_id = grf.resample(&id.time).expect("within the rounding");
    assert_eq!(
        on_id.column("ground_force_vy").map(|c| c[0]),
        grf.column("ground_force_vy").map(|c| c[0])
    );
}

#[test]
fn trc_reads_41_markers_in_metres() {
    let trc = read(TRC);
    assert_eq!(trc.len(), 151);
    assert_eq!(trc.columns.len(), 41 * 3);
    assert_eq!(trc.columns[0].name, "R.ASIS.X");
    assert_eq!(trc.columns[2].name, "R.ASIS.Z");
    assert_eq!(trc.columns[122].name, "Top.Head.Z");
    let x = trc.column("R.ASIS.X").expect("marker");
    assert!((x[0] - 0.617_247_62).abs() < 1e-12, "{} m", x[0]);
    let heel_y = trc.column("R.Heel.Y").expect("foot marker");
    assert!(
        heel_y.iter().all(|&y| (0.05..0.35).contains(&y)),
        "heel height in m"
    );
    assert!((trc.sample_rate().expect("uniform") - 60.0).abs() < 1e-6);
    assert!(trc
        .metadata
        .contains(&("Units".to_string(), "mm".to_string())));
    for marker in ["R.Heel", "R.Midfoot.Sup", "R.Midfoot.Lat", "R.Toe.Tip"] {
        assert!(trc.column(&format!("{marker}.X")).is_some(), "{marker}");
    }
}

/// OpenSim's example3DWalking markers (the Rajagopal walk): its DataRate/NumFrames
/// value line is padded with double tabs, and an empty line follows X1 Y1 Z1.
#[test]
fn trc_with_double_tabs_in_its_header_reads_238_frames_of_41_markers() {
    let trc = read("opensim-rajagopal-emg/markers_walk.trc");
    assert_eq!(trc.len(), 238);
    assert_eq!(trc.columns.len(), 41 * 3);
    assert!((trc.sample_rate().expect("uniform") - 100.0).abs() < 1e-9);
    // frame 1: R.Shoulder at (-652.630, 1529.542, -94.520) mm; frame 238 at t = 2.37 s
    let x = trc.column("R.Shoulder.X").expect("marker");
    let y = trc.column("R.Shoulder.Y").expect("marker");
    assert_eq!((x[0], y[0]), (-0.652630, 1.529542));
    assert!((trc.time[237] - 2.37).abs() < 1e-12);
    for marker in ["R.Ankle", "R.Heel", "R.MT5", "R.Toe"] {
        assert!(trc.column(&format!("{marker}.X")).is_some(), "{marker}");
    }
}

#[test]
fn trc_empty_cells_are_nan_and_other_units_convert() {
    let text = "PathFileType\t4\t(X/Y/Z)\tx.trc\n\
                DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\n\
                100\t100\t3\t2\tcm\n\
                Frame#\tTime\tA\t\t\tB\t\t\n\
                \t\tX1\tY1\tZ1\tX2\tY2\tZ2\n\
                \n\
                1\t0.00\t1\t2\t3\t4\t5\t6\n\
                2\t0.01\t\t\t\t4\t5\t6\n\
                3\t0.02\t1\t2\t3\t\t\t\t\n";
    let trc = Recording::parse(text, Format::Trc, Path::new("x.trc")).expect("valid");
    assert_eq!(
        trc.column("A.X").map(|c| c.to_vec()).map(|c| c[0]),
        Some(0.01)
    );
    assert!(trc.column("A.Y").expect("column")[1].is_nan());
    assert!(trc.column("B.Z").expect("column")[2].is_nan());
    assert_eq!(trc.column("B.Z").expect("column")[0], 0.06);
    assert_eq!(
        trc.nan_counts(),
        vec![
            ("A.X", 1),
            ("A.Y", 1),
            ("A.Z", 1),
            ("B.X", 1),
            ("B.Y", 1),
            ("B.Z", 1)
        ]
    );
}

#[test]
fn rawdata_txt_reads_301_rows_of_16_columns_with_22_nans() {
    let raw = read(RAW);
    assert_eq!(raw.len(), 301);
    assert_eq!(raw.columns.len() + 1, 16, "TimeStamp + 15 value columns");
    assert_eq!(raw.columns[0].name, "RSHO.PosX");
    assert_eq!(raw.columns[14].name, "FP2.MomZ");
    assert_eq!((raw.time[0], raw.time[300]), (7.0, 10.0));
    assert!((raw.sample_rate().expect("uniform") - 100.0).abs() < 1e-9);
    // The cell " 1.13969" (leading space) on line 3.
    assert_eq!(raw.column("FP2.ForY").map(|c| c[1]), Some(1.13969));
    let counts = raw.nan_counts();
    for (name, missing) in &counts {
        println!("{name}: {missing} NaN");
    }
    let expected = [
        ("RSHO.PosX", 1),
        ("RSHO.PosY", 1),
        ("RGTRO.PosX", 2),
        ("RGTRO.PosY", 2),
        ("RLEK.PosX", 3),
        ("RLEK.PosY", 3),
        ("RLM.PosX", 5),
        ("RLM.PosY", 5),
        ("RHEE.PosX", 0),
        ("RHEE.PosY", 0),
        ("RMT5.PosX", 0),
        ("RMT5.PosY", 0),
        ("FP2.ForX", 0),
        ("FP2.ForY", 0),
        ("FP2.MomZ", 0),
    ];
    assert_eq!(counts, expected);
    assert_eq!(counts.iter().map(|(_, n)| n).sum::<usize>(), 22);
}

#[test]
fn derived_tsv_with_time_s_header_reads() {
    let derived =
        read("opensim-gait2354/gait10dof18musc/derived_right_foot_planar_inputs_and_reference.tsv");
    assert_eq!(derived.len(), 151);
    assert!(derived.column("grf_r_torque_z_Nm").is_some());
}

#[test]
fn headerless_tsv_is_a_missing_header_error_on_line_1() {
    let path = data("csu-hmc-leg2d/hbm-2015/input.tsv");
    let error = Recording::read(&path).expect_err("no header row");
    assert_eq!(error.line, Some(1));
    assert!(error.message.contains("no header row"), "{error}");
}

#[test]
fn csv_formats_comma_quoted_whitespace_and_comment_headers() {
    let comma = "\"time\",\"x\",y\n0,1,\n0.5,NaN,3\n";
    let rec = Recording::parse(comma, Format::Delimited, Path::new("a.csv")).expect("valid");
    assert_eq!(rec.names().collect::<Vec<_>>(), ["x", "y"]);
    assert!(rec.column("y").expect("y")[0].is_nan());
    assert!(rec.column("x").expect("x")[1].is_nan());

    let spaces = "Time   a   b\n0  1  2\n1  3  4\n";
    let rec = Recording::parse(spaces, Format::Delimited, Path::new("a.txt")).expect("valid");
    assert_eq!(rec.column("b"), Some(&[2.0, 4.0][..]));

    let comments = "# made by a tool\n# time, a\n0, 1\n1, 2\n";
    let rec = Recording::parse(comments, Format::Delimited, Path::new("a.csv")).expect("valid");
    assert_eq!(rec.column("a"), Some(&[1.0, 2.0][..]));

    let crlf = "time\ta\r\n0\t1\r\n1\t2\r\n";
    let rec = Recording::parse(crlf, Format::Delimited, Path::new("a.tsv")).expect("valid");
    assert_eq!(rec.column("a"), Some(&[1.0, 2.0][..]));
}

// ---------------------------------------------------------------- errors

#[test]
fn errors_in_crlf_tables_name_the_line_of_the_bad_cell() {
    // the csv crate, which read tab tables before, named line 3 here (it counts a row's
    // `\r\n` into the next row)
    let error = parse_err("time\ta\r\n0\t1\r\n1\t2\r\n2\tx\r\n", Format::Delimited);
    assert_eq!(
        error.to_string(),
        "test.file:4: column 'a': 'x' is not a number"
    );
}

#[test]
fn errors_name_file_line_and_column() {
    let error = parse_err("time,a\n0,1\n1,x2\n", Format::Delimited);
    assert_eq!(
        error.to_string(),
        "test.file:3: column 'a': 'x2' is not a number"
    );

    let error = parse_err("time,a\n0,1\n1,2,3\n", Format::Delimited);
    assert_eq!(error.line, Some(3));
    assert!(error.message.contains("3 cells, expected 2"), "{error}");

    // a European spreadsheet's export: refused, not split at its decimal commas
    for text in [
        "time;grf.y\n0,01;745,5\n",
        "# exported\ntime;a;b\n0;1,5;2\n",
    ] {
        let error = parse_err(text, Format::Delimited);
        assert!(error.message.starts_with("semicolon-separated"), "{error}");
        assert!(
            error.message.contains("'.' as the decimal point"),
            "{error}"
        );
        assert_eq!(
            error.line,
            Some(1 + text.starts_with('#') as usize),
            "{error}"
        );
    }

    let error = parse_err("t,a\n0,1\n", Format::Delimited);
    assert_eq!(error.line, Some(1));
    assert!(error.message.contains("missing time column"), "{error}");

    let error = parse_err("", Format::Delimited);
    assert_eq!(error.to_string(), "test.file: file is empty");
    assert_eq!(parse_err("", Format::OpenSim).message, "file is empty");
    assert_eq!(parse_err("", Format::Trc).message, "file is empty");

    let error = parse_err("time,a\n0,1e400\n", Format::Delimited);
    assert_eq!(error.line, Some(2));
    assert!(error.message.contains("not a finite number"), "{error}");

    let error = parse_err("time,a\n", Format::Delimited);
    assert!(error.message.contains("no data rows"), "{error}");
}

#[test]
fn time_going_back_is_reported_with_both_times_and_the_line() {
    let mut text = String::from("time\tx\n");
    for i in 0..40 {
        text.push_str(&format!("{}\t1\n", i as f64 / 100.0));
    }
    text.push_str("0.34\t1\n"); // line 42, after 0.39
    let error = parse_err(&text, Format::Delimited);
    assert_eq!(
        error.to_string(),
        "test.file:42: column 'time': time goes back from 0.39 to 0.34 at line 42"
    );
    let error = parse_err("time\tx\n0\t1\n0\t2\n", Format::Delimited);
    assert_eq!(error.line, Some(3));
    assert!(error.message.contains("repeats"), "{error}");
}

/// `Recording::parse_with_jumps` of `text` (a delimited table), or its error.
fn parse_jumps(text: &str) -> Result<(Recording, Vec<Jump>), RecordingError> {
    Recording::parse_with_jumps(text, Format::Delimited, Path::new("test.file"))
}

#[test]
fn two_rows_at_one_time_are_a_jump_with_the_values_before_and_after() {
    let text = "time,u,v\n0,0,10\n0.5,1,11\n0.5,3,13\n1,4,14\n";
    let (recording, jumps) = parse_jumps(text).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(recording.time, [0.0, 0.5, 1.0]);
    assert_eq!(recording.column("u"), Some(&[0.0, 3.0, 4.0][..]));
    assert_eq!(recording.column("v"), Some(&[10.0, 13.0, 14.0][..]));
    assert_eq!(
        jumps,
        [Jump {
            index: 1,
            before: vec![1.0, 11.0],
            lines: (3, 4)
        }]
    );
    // Resampled: towards the value before the jump up to it, from the value after it on.
    let on = recording
        .resample_with_jumps(&jumps, &[0.25, 0.5, 0.75])
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(on.column("u"), Some(&[0.5, 3.0, 3.5][..]));
    // read (and parse) still refuse it, naming the second row's line.
    let error = parse_err(text, Format::Delimited);
    assert_eq!(
        error.to_string(),
        "test.file:4: column 'time': time 0.5 repeats (lines 3 and 4)"
    );
}

#[test]
fn three_rows_at_one_time_or_a_time_going_back_are_refused_with_the_line() {
    let error = parse_jumps("time,u\n0,0\n0.5,1\n0.5,2\n0.5,3\n1,4\n").unwrap_err();
    assert_eq!(
        error.to_string(),
        "test.file:5: column 'time': time 0.5 is on three rows (lines 3, 4 and 5): two rows at \
         one time are a jump (the values just before it, then those from it on), a third has \
         no meaning"
    );
    let error = parse_jumps("time,u\n0,0\n0.5,1\n0.5,2\n0.4,3\n").unwrap_err();
    assert_eq!(
        error.to_string(),
        "test.file:5: column 'time': time goes back from 0.5 to 0.4 at line 5"
    );
    // Two jumps in a row at different times are two jumps.
    let (_, jumps) = parse_jumps("time,u\n0,0\n0.5,1\n0.5,2\n0.7,3\n0.7,4\n1,5\n")
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(jumps.len(), 2);
    assert_eq!((jumps[1].index, jumps[1].lines), (2, (5, 6)));
}

#[test]
fn opensim_header_problems() {
    let error = parse_err("name\nversion=1\nnRows=2\n", Format::OpenSim);
    assert_eq!(error.line, Some(3));
    assert!(error.message.contains("no 'endheader'"), "{error}");

    let text = "name\nnRows=3\nnColumns=2\ninDegrees=no\nendheader\ntime\ta\n0\t1\n1\t2\n";
    let error = parse_err(text, Format::OpenSim);
    assert_eq!(error.line, Some(2));
    assert!(
        error.message.contains("nRows=3 but the file has 2"),
        "{error}"
    );

    // A stale nColumns (OpenSim's coordinates.sto of example3DWalking says 40 over 32
    // columns) is read by the column-name row; a row of the wrong width is still refused.
    let text = "name\nnRows=2\nnColumns=3\nendheader\ntime\ta\n0\t1\n1\t2\n";
    let recording = Recording::parse(text, Format::OpenSim, Path::new("stale.sto")).unwrap();
    assert_eq!(recording.columns.len(), 1);
    assert_eq!(recording.columns[0].values, [1.0, 2.0]);
    let text = "name\nnRows=2\nnColumns=3\nendheader\ntime\ta\n0\t1\n1\t2\t3\n";
    let error = parse_err(text, Format::OpenSim);
    assert_eq!(error.line, Some(7), "{error}");
    let error = parse_err(
        "name\nnColumns=x\nendheader\ntime\ta\n0\t1\n",
        Format::OpenSim,
    );
    assert_eq!(error.line, Some(2), "{error}");

    let error = parse_err(
        "n\ninDegrees=maybe\nendheader\ntime a\n0 1\n",
        Format::OpenSim,
    );
    assert_eq!(error.line, Some(2));

    let error = parse_err("n\nendheader\nangle\ta\n0\t1\n", Format::OpenSim);
    assert_eq!(error.line, Some(3));
    assert!(error.message.contains("missing time column"), "{error}");

    // Space-separated OpenSim data with the old header keys.
    let text = "old\ndatacolumns 2\ndatarows 2\nendheader\ntime a\n0 1\n0.1 2\n";
    let rec = Recording::parse(text, Format::OpenSim, Path::new("x.mot")).expect("valid");
    assert_eq!(rec.column("a"), Some(&[1.0, 2.0][..]));
    assert_eq!(rec.in_degrees, None);
}

#[test]
fn trc_header_problems() {
    let good = std::fs::read_to_string(data(TRC)).expect("TRC");
    let lines: Vec<&str> = good.lines().collect();

    let error = parse_err(&lines[..4].join("\n"), Format::Trc);
    assert!(error.message.contains("truncated header"), "{error}");

    let fewer_frames = lines[..lines.len() - 1].join("\n");
    let error = parse_err(&fewer_frames, Format::Trc);
    assert_eq!(
        (error.line, error.column.as_deref()),
        (Some(3), Some("NumFrames"))
    );

    let wrong_markers = good.replacen("\t41\tmm", "\t40\tmm", 1);
    let error = parse_err(&wrong_markers, Format::Trc);
    assert_eq!(error.line, Some(4));
    assert!(error.message.contains("NumMarkers=40"), "{error}");

    let inches = good.replacen("\t41\tmm", "\t41\tin", 1);
    let error = parse_err(&inches, Format::Trc);
    assert_eq!(error.column.as_deref(), Some("Units"));

    let error = parse_err("time\tx\n0\t1\n", Format::Trc);
    assert!(error.message.contains("PathFileType"), "{error}");
}

#[test]
fn unknown_extension_and_missing_file_name_the_file() {
    let error = Recording::read(Path::new("walk.xlsx")).expect_err("unknown type");
    assert!(error
        .to_string()
        .starts_with("walk.xlsx: unknown recording type"));
    let error = Recording::read(Path::new("/no/such/walk.mot")).expect_err("missing");
    assert!(error
        .to_string()
        .starts_with("/no/such/walk.mot: cannot read"));
}

#[test]
fn invalid_utf8_names_the_line() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("bad.csv");
    std::fs::write(&path, b"time,a\n0,1\n1,\xff\n").expect("write");
    let error = Recording::read(&path).expect_err("not UTF-8");
    assert_eq!(error.line, Some(3));
}

// ---------------------------------------------------------------- mapping

const MAPPING: &str = r#"
[columns]
"grf.x" = "ground_force_vx"            # FMU variable = recording column
"cop.x" = { column = "ground_force_px" }
"foot.angle" = { column = "ankle_angle_r", scale = 0.017453292519943295 }
"shifted" = { column = "ground_force_vy", scale = 2, offset = -1.5 }
"#;

#[test]
fn mapping_reads_entries_in_file_order_with_lines() {
    let mapping = Mapping::parse(MAPPING, Path::new("map.toml")).expect("valid");
    let variables: Vec<&str> = mapping
        .entries
        .iter()
        .map(|e| e.variable.as_str())
        .collect();
    assert_eq!(variables, ["grf.x", "cop.x", "foot.angle", "shifted"]);
    let lines: Vec<usize> = mapping.entries.iter().map(|e| e.line).collect();
    assert_eq!(lines, [3, 4, 5, 6]);
    let angle = mapping.get("foot.angle").expect("entry");
    assert_eq!(
        (angle.column.as_str(), angle.scale),
        ("ankle_angle_r", 0.017453292519943295)
    );
    assert_eq!(mapping.get("shifted").map(|e| e.convert(1.0)), Some(0.5));
}

#[test]
fn mapping_accepts_sub_tables() {
    let text = "[columns.\"foot.angle\"]\ncolumn = \"ankle_angle_r\"\nscale = 2\n\n\
                [columns]\n\"grf.x\" = \"ground_force_vx\"\n";
    let mapping = Mapping::parse(text, Path::new("map.toml")).expect("valid");
    let found: Vec<(&str, f64, usize)> = mapping
        .entries
        .iter()
        .map(|e| (e.variable.as_str(), e.scale, e.line))
        .collect();
    assert_eq!(found, [("foot.angle", 2.0, 1), ("grf.x", 1.0, 6)]);
}

#[test]
fn mapping_renames_and_scales_columns() {
    let mut ik = read(IK);
    let text = "[columns]\n\"foot.angle\" = { column = \"ankle_angle_r\", scale = 0.017453292519943295 }\n";
    let mapping = Mapping::parse(text, Path::new("map.toml")).expect("valid");
    ik.apply_mapping(&mapping).expect("column exists");
    assert_eq!(ik.columns[0].name, "foot.angle");
    let angle = ik.column("foot.angle").expect("renamed")[0];
    assert!((angle - 12.81530059_f64.to_radians()).abs() < 1e-15);
    assert!(ik.column("ankle_angle_r").is_none(), "renamed, not copied");
    assert!(ik.column("knee_angle_r").is_some(), "others kept");
    assert_eq!(ik.columns.len(), 10);

    let mut grf = read(GRF);
    let mapping = Mapping::parse(MAPPING, Path::new("map.toml")).expect("valid");
    let error = grf
        .apply_mapping(&mapping)
        .expect_err("no ankle_angle_r in the GRF");
    assert_eq!(error.path, Path::new("map.toml"));
    assert_eq!(error.line, Some(5));
    assert_eq!(error.column.as_deref(), Some("ankle_angle_r"));
    assert!(error.message.contains("subject01_walk_grf.mot"), "{error}");
    assert_eq!(grf.columns[0].name, "ground_force_vx", "unchanged on error");
}

#[test]
fn mapping_errors_name_file_and_line() {
    let cases = [
        ("[columns]\n\"a\" = 3\n", 2, "expected a column name"),
        (
            "[columns]\n\"a\" = { col = \"x\" }\n",
            2,
            "unknown key 'col'",
        ),
        ("[columns]\n\"a\" = { scale = 2.0 }\n", 2, "missing 'column"),
        (
            "[columns]\n\"a\" = { column = \"x\", scale = \"big\" }\n",
            2,
            "scale must be",
        ),
        ("[columns]\n\"a\" = \"x\"\n\"a\" = \"y\"\n", 3, "duplicate"),
        ("[columns]\n\"a\" = \n", 2, ""),
        ("[colums]\n\"a\" = \"x\"\n", 1, "unknown field"),
    ];
    for (text, line, words) in cases {
        let error = Mapping::parse(text, Path::new("map.toml")).expect_err(text);
        assert_eq!(error.line, Some(line), "{text:?}: {error}");
        assert!(error.message.contains(words), "{text:?}: {error}");
        assert!(
            error.to_string().starts_with(&format!("map.toml:{line}: ")),
            "{error}"
        );
    }
    let error = Mapping::parse("[columns]\ngrf.x = \"a\"\n", Path::new("m.toml"))
        .expect_err("unquoted dotted key");
    assert!(error.message.contains("\"grf.x\" = ..."), "{error}");
    let error = Mapping::parse("", Path::new("map.toml")).expect_err("empty");
    assert!(error.message.contains("[columns]"), "{error}");
    let error = Mapping::read(Path::new("/no/such/map.toml")).expect_err("missing");
    assert!(error
        .to_string()
        .starts_with("/no/such/map.toml: cannot read"));
}

// ---------------------------------------------------------------- robustness

/// A small deterministic generator for garbage input (xorshift64*).
struct Noise(u64);

impl Noise {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}

/// Runs every reader (and the methods on whatever parses) on `text`.
fn exercise(text: &str) {
    for format in [Format::OpenSim, Format::Trc, Format::Delimited] {
        if let Ok(recording) = Recording::parse(text, format, Path::new("fuzz")) {
            assert!(recording
                .columns
                .iter()
                .all(|c| c.values.len() == recording.len()));
            assert!(recording.time.windows(2).all(|w| w[1] > w[0]));
            let _ = recording.sample_rate();
            let _ = recording.resample(&recording.time);
            let _ = recording.resample(&[f64::NAN, 1e308, -1e308]);
        }
    }
    let _ = Mapping::parse(text, Path::new("fuzz.toml"));
}

/// Cut points: densely through the header, sparsely through the rest.
fn cut_points(text: &str) -> Vec<usize> {
    let header = (0..text.len().min(1500)).step_by(5);
    let body = (0..text.len()).step_by((text.len() / 12).max(1));
    header
        .chain(body)
        .filter(|&i| text.is_char_boundary(i))
        .collect()
}

#[test]
fn no_reader_panics_on_truncated_garbage_or_huge_inputs() {
    let mut noise = Noise(0x9e37_79b9_7f4a_7c15);
    let originals: Vec<String> = [GRF, IK, ID, TRC, RAW]
        .iter()
        .map(|f| std::fs::read_to_string(data(f)).expect("data file"))
        .chain([MAPPING.to_string()])
        .collect();
    for original in &originals {
        // Truncated anywhere.
        for end in cut_points(original) {
            exercise(&original[..end]);
        }
        // Lines dropped, duplicated or swapped; cells replaced by garbage.
        let lines: Vec<&str> = original.lines().take(25).collect();
        let garbage = [
            "",
            "nan",
            "NaN",
            "-",
            "+",
            "e5",
            "1e400",
            "-1e400",
            "1e308",
            "inf",
            "1.5.5",
            "\"",
            "\"\"\"",
            "\u{feff}",
            "é",
            "endheader",
            "[columns]",
            "=",
            "\t\t\t",
            ",,,",
            "9999999999999999999999999999999999999999999999999999999999999",
        ];
        for _ in 0..300 {
            let mut mutated: Vec<String> = lines.iter().map(|s| s.to_string()).collect();
            for _ in 0..3 {
                if mutated.is_empty() {
                    break;
                }
                let at = noise.below(mutated.len());
                match noise.below(4) {
                    0 => {
                        mutated.remove(at);
                    }
                    1 => {
                        let copy = mutated[at].clone();
                        mutated.insert(at, copy);
                    }
                    2 => {
                        let other = noise.below(mutated.len());
                        mutated.swap(at, other);
                    }
                    _ => {
                        let mut cells: Vec<String> =
                            mutated[at].split('\t').map(str::to_string).collect();
                        let cell = noise.below(cells.len());
                        cells[cell] = garbage[noise.below(garbage.len())].to_string();
                        mutated[at] = cells.join("\t");
                    }
                }
            }
            exercise(&mutated.join("\n"));
        }
    }
    // Pure noise, and enormous numbers and lines.
    const ALPHABET: &[u8] = b"0123456789.-+eE\t\n, #%=abc\"NaN";
    for _ in 0..200 {
        let length = noise.below(400);
        let bytes: Vec<u8> = (0..length)
            .map(|_| ALPHABET[noise.below(ALPHABET.len())])
            .collect();
        exercise(&String::from_utf8_lossy(&bytes));
    }
    let huge_digits = "9".repeat(100_000);
    exercise(&format!("time,a\n0,{huge_digits}\n1,2\n"));
    exercise(&format!("time,a\n{huge_digits},1\n"));
    exercise(&format!("time\n{}", "0\n".repeat(3)));
    exercise(&format!("time,{}\n0\n", "a,".repeat(10_000)));
    exercise("time,a\n-1e308,1\n1e308,2\n");
    exercise("time,a\n0,1e308\n1,-1e308\n");
}

#[test]
fn uneven_times_have_no_sample_rate() {
    let rec = Recording::parse(
        "time,a\n0,1\n0.1,2\n0.3,3\n",
        Format::Delimited,
        Path::new("x"),
    )
    .expect("valid");
    assert_eq!(rec.sample_rate(), None);
    let resampled = rec.resample(&[0.2, 0.05]).expect("inside");
    assert_eq!(resampled.column("a"), Some(&[2.5, 1.5][..]));
}

#[test]
fn extreme_but_valid_times_do_not_break_sample_rate_or_resample() {
    let rec = Recording::parse(
        "time,a\n-1e308,1\n1e308,2\n",
        Format::Delimited,
        Path::new("x"),
    )
    .expect("finite times");
    assert_eq!(rec.sample_rate(), None, "span overflows");
    let resampled = rec.resample(&[0.0]).expect("inside");
    assert!(resampled.column("a").expect("a")[0].is_finite());
}

#[test]
fn every_time_series_in_data_reads() {
    let files = [
        (GRF, 1501, 18),
        (IK, 151, 10),
        (ID, 151, 10),
        (TRC, 151, 123),
        (RAW, 301, 15),
        (
            "opensim-gait2354/gait2354/subject01_walk1_grf.mot",
            1501,
            18,
        ),
        ("opensim-gait2354/gait2354/subject01_walk1_ik.mot", 73, 23),
        ("opensim-gait2354/gait2354/inverse_dynamics.sto", 73, 23),
        (
            "opensim-gait2354/gait10dof18musc/derived_right_foot_planar_inputs_and_reference.tsv",
            151,
            18,
        ),
    ];
    for (file, rows, columns) in files {
        let recording = read(file);
        assert_eq!(
            (recording.len(), recording.columns.len()),
            (rows, columns),
            "{file}"
        );
        assert!(recording.sample_rate().is_some(), "{file} is uniform");
    }
}
