//! `harness c3d FILE --output DIR`: what the reader found, as CSV tables (for checking it
//! against other readers and for looking at a file).
//!
//! Files: `info.csv` (key, value), `points.csv` (frame, time, then per point `label.x`,
//! `.y`, `.z`, `.residual`, `.cameras`), `analogs.csv` (sample, time, one column per channel
//! label, scaled), `plates.csv` (sample, time, then per plate n `fpN.force.x|y|z`,
//! `fpN.moment.*`, `fpN.cop.*`, `fpN.free_moment.*`: on the foot, lab frame), `events.csv`
//! (context, label, time). Times in s from the start of the recording; numbers written in
//! the shortest form that reads back to the same f64; NaN where missing.

use super::C3d;
use std::path::Path;

/// Writes the tables of `c3d` into `dir` (created if needed).
pub fn write_tables(c3d: &C3d, dir: &Path) -> Result<(), String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let writer = |name: &str| {
        let path = dir.join(name);
        csv::Writer::from_path(&path).map_err(|e| format!("{}: {e}", path.display()))
    };
    let fail =
        |name: &'static str| move |e: csv::Error| format!("{}: {e}", dir.join(name).display());
    let number = |x: f64| format!("{x}");

    let mut info = writer("info.csv")?;
    let mass = c3d.mass.clone();
    let rows: Vec<(&str, String)> = vec![
        ("processor", c3d.processor.name().to_string()),
        ("storage", format!("{:?}", c3d.storage).to_lowercase()),
        ("points", c3d.points.labels.len().to_string()),
        ("frames", c3d.points.frames.to_string()),
        ("first_frame", c3d.first_frame.to_string()),
        ("point_rate_hz", number(c3d.points.rate_hz)),
        ("point_units", c3d.points.units.clone()),
        ("analog_channels", c3d.analogs.labels.len().to_string()),
        ("analog_rate_hz", number(c3d.analogs.rate_hz)),
        ("analog_per_frame", c3d.analogs.per_frame.to_string()),
        (
            "mass_kg",
            mass.as_ref().map(|m| number(m.0)).unwrap_or_default(),
        ),
        ("mass_parameter", mass.map(|m| m.1).unwrap_or_default()),
        ("plates", c3d.plates.len().to_string()),
        ("events", c3d.events.len().to_string()),
    ];
    info.write_record(["key", "value"])
        .map_err(fail("info.csv"))?;
    for (key, value) in rows {
        info.write_record([key, value.as_str()])
            .map_err(fail("info.csv"))?;
    }
    info.flush().map_err(|e| e.to_string())?;

    let mut points = writer("points.csv")?;
    let mut header = vec!["frame".to_string(), "time".to_string()];
    for label in &c3d.points.labels {
        for part in ["x", "y", "z", "residual", "cameras"] {
            header.push(format!("{label}.{part}"));
        }
    }
    points.write_record(&header).map_err(fail("points.csv"))?;
    let n = c3d.points.labels.len();
    for f in 0..c3d.points.frames {
        let mut row = vec![(c3d.first_frame + f).to_string(), number(c3d.frame_time(f))];
        for p in 0..n {
            let i = f * n + p;
            let [x, y, z] = c3d.points.xyz[i];
            row.extend([
                number(x),
                number(y),
                number(z),
                number(c3d.points.residual[i]),
            ]);
            row.push(c3d.points.cameras[i].to_string());
        }
        points.write_record(&row).map_err(fail("points.csv"))?;
    }
    points.flush().map_err(|e| e.to_string())?;

    let mut analogs = writer("analogs.csv")?;
    let mut header = vec!["sample".to_string(), "time".to_string()];
    header.extend(c3d.analogs.labels.iter().cloned());
    analogs.write_record(&header).map_err(fail("analogs.csv"))?;
    let channels = c3d.analogs.labels.len();
    for s in 0..c3d.analogs.samples() {
        let mut row = vec![s.to_string(), number(c3d.analog_time(s))];
        row.extend(
            c3d.analogs.values[s * channels..(s + 1) * channels]
                .iter()
                .map(|&v| number(v)),
        );
        analogs.write_record(&row).map_err(fail("analogs.csv"))?;
    }
    analogs.flush().map_err(|e| e.to_string())?;

    let mut plates = writer("plates.csv")?;
    let mut header = vec!["sample".to_string(), "time".to_string()];
    for k in 1..=c3d.plates.len() {
        for quantity in ["force", "moment", "cop", "free_moment"] {
            for axis in ["x", "y", "z"] {
                header.push(format!("fp{k}.{quantity}.{axis}"));
            }
        }
    }
    plates.write_record(&header).map_err(fail("plates.csv"))?;
    let samples = c3d.plates.first().map_or(0, |p| p.force.len());
    for s in 0..samples {
        let mut row = vec![s.to_string(), number(c3d.analog_time(s))];
        for plate in &c3d.plates {
            for v in [
                plate.force[s],
                plate.moment[s],
                plate.cop[s],
                plate.free_moment[s],
            ] {
                row.extend(v.iter().map(|&x| number(x)));
            }
        }
        plates.write_record(&row).map_err(fail("plates.csv"))?;
    }
    plates.flush().map_err(|e| e.to_string())?;

    let mut events = writer("events.csv")?;
    events
        .write_record(["context", "label", "time"])
        .map_err(fail("events.csv"))?;
    for e in &c3d.events {
        events
            .write_record([
                e.context.as_str(),
                e.label.as_str(),
                number(e.time_s).as_str(),
            ])
            .map_err(fail("events.csv"))?;
    }
    events.flush().map_err(|e| e.to_string())?;
    Ok(())
}
