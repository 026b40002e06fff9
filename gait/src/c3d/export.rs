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

/// Writes the tables of `c3d` into `dir` (created if needed). Every analog channel is
/// written, so a channel of ANALOG:SCALE 0 is refused ([`C3d::analog_channel`]).
pub fn write_tables(c3d: &C3d, dir: &Path) -> Result<(), String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    for c in 0..c3d.analogs.labels.len() {
        c3d.analog_channel(c, "analogs.csv")
            .map_err(|e| e.to_string())?;
    }
    write_csv(dir, "info.csv", strings(["key", "value"]), info_rows(c3d))?;
    write_csv(dir, "points.csv", points_header(c3d), points_rows(c3d))?;
    let mut header = strings(["sample", "time"]);
    header.extend(c3d.analogs.labels.iter().cloned());
    write_csv(dir, "analogs.csv", header, analogs_rows(c3d))?;
    write_csv(dir, "plates.csv", plates_header(c3d), plates_rows(c3d))?;
    let events = c3d
        .events
        .iter()
        .map(|e| vec![e.context.clone(), e.label.clone(), number(e.time_s)]);
    write_csv(
        dir,
        "events.csv",
        strings(["context", "label", "time"]),
        events,
    )
}

/// Writes `dir/name`: the header, then the rows.
fn write_csv(
    dir: &Path,
    name: &str,
    header: Vec<String>,
    rows: impl IntoIterator<Item = Vec<String>>,
) -> Result<(), String> {
    let path = dir.join(name);
    let fail = |e: csv::Error| format!("{}: {e}", path.display());
    let mut writer = csv::Writer::from_path(&path).map_err(fail)?;
    writer.write_record(&header).map_err(fail)?;
    for row in rows {
        writer.write_record(&row).map_err(fail)?;
    }
    writer.flush().map_err(|e| e.to_string())
}

fn strings<const N: usize>(cells: [&str; N]) -> Vec<String> {
    cells.iter().map(|c| c.to_string()).collect()
}

/// The shortest form that reads back to the same f64.
fn number(x: f64) -> String {
    format!("{x}")
}

fn info_rows(c3d: &C3d) -> Vec<Vec<String>> {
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
    rows.into_iter()
        .map(|(key, value)| vec![key.to_string(), value])
        .collect()
}

fn points_header(c3d: &C3d) -> Vec<String> {
    let mut header = strings(["frame", "time"]);
    for label in &c3d.points.labels {
        for part in ["x", "y", "z", "residual", "cameras"] {
            header.push(format!("{label}.{part}"));
        }
    }
    header
}

fn points_rows(c3d: &C3d) -> impl Iterator<Item = Vec<String>> + '_ {
    let n = c3d.points.labels.len();
    (0..c3d.points.frames).map(move |f| {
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
        row
    })
}

fn analogs_rows(c3d: &C3d) -> impl Iterator<Item = Vec<String>> + '_ {
    let channels = c3d.analogs.labels.len();
    (0..c3d.analogs.samples()).map(move |s| {
        let mut row = vec![s.to_string(), number(c3d.analog_time(s))];
        row.extend(
            c3d.analogs.values[s * channels..(s + 1) * channels]
                .iter()
                .map(|&v| number(v)),
        );
        row
    })
}

fn plates_header(c3d: &C3d) -> Vec<String> {
    let mut header = strings(["sample", "time"]);
    for k in 1..=c3d.plates.len() {
        for quantity in ["force", "moment", "cop", "free_moment"] {
            for axis in ["x", "y", "z"] {
                header.push(format!("fp{k}.{quantity}.{axis}"));
            }
        }
    }
    header
}

fn plates_rows(c3d: &C3d) -> impl Iterator<Item = Vec<String>> + '_ {
    let samples = c3d.plates.first().map_or(0, |p| p.force.len());
    (0..samples).map(move |s| {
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
        row
    })
}
