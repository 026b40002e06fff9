//! `harness::cosim` on SSP systems of the packaged Achilles.fmu and AnkleSegment.fmu,
//! against independent references:
//!
//! - the monolithic reference: the same equations (docs/model.md §3 for the muscle–tendon unit
//!   with x1 = r·θ; J·θ'' = m·g·d·sin θ − k·θ − c·θ' + τ for the foot, τ = −r·F_AT) as one
//!   system integrated by the model crate's Dormand–Prince 5(4) at rtol 1e-12;
//! - the static equilibrium's closed form: dx2/dt = 0 gives F_AT = k1/(k1+k2)·F_CE +
//!   k1·k2/(k1+k2)·r·θ, and the foot's torque balance m·g·d·sin θ = r·F_AT, so the F_CE
//!   below holds the foot at exactly θ* = −0.2 rad;
//! - the schemes' orders: without input derivatives both are first order in h, with them
//!   the Gauss–Seidel coupling error shrinks as h².
//!
//! And the errors a bad SSP gets: each names the file, the line, the element and the
//! attribute.

mod common;

use achilles_model::integrate::{dormand_prince_system, Tolerance};
use common::packaged;
use harness::cosim::{cosimulate, CosimConfig, CosimError, CosimResult, Scheme};
use std::path::{Path, PathBuf};
use tempfile::TempDir;

// The foot of OpenSim subject01 (data/opensim-gait2354/gait10dof18musc/
// derived_right_foot_parameters.json) hanging below the ankle, and Achilles' defaults.
const MASS: f64 = 1.5131;
const COM: f64 = -0.064145;
const INERTIA: f64 = 0.008449 + MASS * COM * COM;
const GRAVITY: f64 = 9.81;
const DAMPING: f64 = 0.5;
const B: f64 = 13_500.0;
const K2: f64 = 90_000.0;
const K1: f64 = 188_000.0;
const R: f64 = 0.05;
const THETA_STAR: f64 = -0.2;

/// F_CE that holds the foot at θ* (the closed form in the module documentation).
fn active_force(theta: f64, torque_factor: f64) -> f64 {
    let ks = K1 * K2 / (K1 + K2);
    let tendon = MASS * GRAVITY * COM * theta.sin() / (torque_factor * R);
    (K1 + K2) / K1 * (tendon - ks * R * theta)
}

fn fmus() -> Option<(PathBuf, PathBuf)> {
    Some((
        packaged("ACHILLES_FMU", "Achilles")?,
        packaged("ANKLE_SEGMENT_FMU", "AnkleSegment")?,
    ))
}

/// The foot system's SSD: `torque` is the connection's transformation element (if any),
/// `extra` more parameters.
fn foot_ssd(torque: &str, fce: f64, extra: &str) -> String {
    format!(
        r#"<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
    xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues"
    version="1.0" name="FootPulledByCalf">
  <ssd:System name="FootPulledByCalf">
    <ssd:Elements>
      <ssd:Component name="calf" source="resources/Achilles.fmu">
        <ssd:Connectors>
          <ssd:Connector name="ankle.angle" kind="input"/>
          <ssd:Connector name="tendon.ankleMoment" kind="output"/>
          <ssd:Connector name="tendon.force" kind="output"/>
        </ssd:Connectors>
      </ssd:Component>
      <ssd:Component name="foot" source="resources/AnkleSegment.fmu">
        <ssd:Connectors>
          <ssd:Connector name="ankle.torque" kind="input"/>
          <ssd:Connector name="ankle.angle" kind="output"/>
          <ssd:Connector name="ankle.omega" kind="output"/>
        </ssd:Connectors>
      </ssd:Component>
    </ssd:Elements>
    <ssd:Connections>
      <ssd:Connection startElement="foot" startConnector="ankle.angle" endElement="calf" endConnector="ankle.angle"/>
      <ssd:Connection startElement="calf" startConnector="tendon.ankleMoment" endElement="foot" endConnector="ankle.torque">{torque}</ssd:Connection>
    </ssd:Connections>
    <ssd:ParameterBindings>
      <ssd:ParameterBinding source="resources/foot.ssv"/>
      <ssd:ParameterBinding prefix="calf.">
        <ssd:ParameterValues>
          <ssv:ParameterSet version="1.0" name="calf">
            <ssv:Parameters>
              <ssv:Parameter name="drive"><ssv:Enumeration value="joint"/></ssv:Parameter>
              <ssv:Parameter name="mtu.geometry"><ssv:Integer value="1"/></ssv:Parameter>
              <ssv:Parameter name="muscle.activeForce"><ssv:Real value="{fce:?}"/></ssv:Parameter>{extra}
            </ssv:Parameters>
          </ssv:ParameterSet>
        </ssd:ParameterValues>
      </ssd:ParameterBinding>
    </ssd:ParameterBindings>
  </ssd:System>
  <ssd:DefaultExperiment startTime="0" stopTime="2"/>
</ssd:SystemStructureDescription>
"#
    )
}

fn foot_ssv() -> String {
    format!(
        r#"<?xml version="1.0" encoding="UTF-8"?>
<ssv:ParameterSet xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" version="1.0" name="foot">
  <ssv:Parameters>
    <ssv:Parameter name="foot.segment.mass"><ssv:Real value="{MASS:?}"/></ssv:Parameter>
    <ssv:Parameter name="foot.segment.comDistance"><ssv:Real value="{COM:?}"/></ssv:Parameter>
    <ssv:Parameter name="foot.segment.inertia"><ssv:Real value="{INERTIA:?}"/></ssv:Parameter>
    <ssv:Parameter name="foot.gravity"><ssv:Real value="{GRAVITY:?}"/></ssv:Parameter>
    <ssv:Parameter name="foot.joint.damping"><ssv:Real value="{DAMPING:?}"/></ssv:Parameter>
  </ssv:Parameters>
</ssv:ParameterSet>
"#
    )
}

/// An unpacked SSP folder with `ssd`, the foot's `.ssv` and copies of the two FMUs.
fn ssp_folder(ssd: &str, (achilles, segment): &(PathBuf, PathBuf)) -> TempDir {
    let dir = TempDir::new().expect("a temporary folder");
    let resources = dir.path().join("resources");
    std::fs::create_dir_all(&resources).expect("resources/");
    std::fs::copy(achilles, resources.join("Achilles.fmu")).expect("Achilles.fmu");
    std::fs::copy(segment, resources.join("AnkleSegment.fmu")).expect("AnkleSegment.fmu");
    std::fs::write(resources.join("foot.ssv"), foot_ssv()).expect("foot.ssv");
    std::fs::write(dir.path().join("SystemStructure.ssd"), ssd).expect("the SSD");
    dir
}

fn run(system: &Path, scheme: Scheme, derivatives: bool, h: f64, stop: f64) -> CosimResult {
    let config = CosimConfig {
        step: Some(h),
        stop_time: Some(stop),
        scheme,
        input_derivatives: derivatives,
        ..CosimConfig::new(system.to_path_buf())
    };
    cosimulate(&config).unwrap_or_else(|e| panic!("{e}"))
}

/// The monolithic reference at `times`: states θ, ω, x2, integrated from one point to
/// the next with rtol 1e-12; `torque_factor` scales the tendon's moment on the foot.
fn reference(times: &[f64], fce: f64, torque_factor: f64) -> Vec<f64> {
    let rhs = |_: f64, x: &[f64; 3]| {
        let [theta, omega, x2] = *x;
        // Eqn 4.11 (α = 1, no compression) and Eqn 4.10.
        let force = K1 * (R * theta - x2).max(0.0);
        let x2_dot = (force - fce - K2 * x2) / B;
        let torque = -torque_factor * R * force;
        let alpha = (MASS * GRAVITY * COM * theta.sin() - DAMPING * omega + torque) / INERTIA;
        [omega, alpha, x2_dot]
    };
    let tol = Tolerance {
        rtol: 1e-12,
        atol: 1e-15,
    };
    let mut x = [0.0; 3];
    let mut angles = vec![0.0];
    let mut trial = 1e-5;
    for w in times.windows(2) {
        let step = dormand_prince_system(rhs, x, w[1] - w[0], trial, tol, 1_000_000)
            .expect("the reference integrates");
        x = step.x;
        trial = step.next_step;
        angles.push(x[0]);
    }
    angles
}

/// max |a − b| over the range of b.
fn relative_error(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    let (lo, hi) = b
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
            (l.min(*v), h.max(*v))
        });
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
        / (hi - lo)
}

fn angles(result: &CosimResult) -> &[f64] {
    &result
        .column("foot.ankle.angle")
        .expect("foot.ankle.angle")
        .values
}

#[test]
fn foot_pulled_by_the_calf_against_the_monolithic_reference() {
    let Some(fmus) = fmus() else { return };
    let fce = active_force(THETA_STAR, 1.0);
    let dir = ssp_folder(&foot_ssd("", fce, ""), &fmus);
    let stop = 1.0;
    let mut table = Vec::new();
    for (scheme, derivatives) in [
        (Scheme::GaussSeidel, true),
        (Scheme::GaussSeidel, false),
        (Scheme::Jacobi, true),
        (Scheme::Jacobi, false),
    ] {
        let errors: Vec<f64> = [4e-4, 2e-4, 1e-4]
            .iter()
            .map(|&h| {
                let result = run(dir.path(), scheme, derivatives, h, stop);
                assert_eq!(result.time.len(), (stop / h).round() as usize + 1);
                relative_error(angles(&result), &reference(&result.time, fce, 1.0))
            })
            .collect();
        let orders: Vec<f64> = errors.windows(2).map(|e| (e[0] / e[1]).log2()).collect();
        println!(
            "{} {}: error/range {:.3e} {:.3e} {:.3e} at h = 4e-4 2e-4 1e-4, orders {:.2} {:.2}",
            scheme.as_str(),
            if derivatives {
                "with input derivatives"
            } else {
                "held"
            },
            errors[0],
            errors[1],
            errors[2],
            orders[0],
            orders[1]
        );
        table.push((scheme, derivatives, errors, orders));
    }
    for (scheme, derivatives, errors, orders) in &table {
        // The issue's bound: within 1 % of the angle's range at h = 1e-4 s.
        assert!(
            errors[2] < 0.01,
            "{scheme:?} {derivatives}: {:.3e}",
            errors[2]
        );
        // Held inputs: first order (the splitting error). With input derivatives the
        // inputs are linear in time over each step — Gauss–Seidel's ramps exact at both
        // ends, Jacobi's extrapolated along the last secant — and both are second order.
        let expected = if *derivatives { 2.0 } else { 1.0 };
        for order in orders {
            assert!(
                (order - expected).abs() < 0.25,
                "{scheme:?}, derivatives {derivatives}: order {order:.2}, expected {expected}"
            );
        }
    }
    // Input derivatives make the Gauss–Seidel coupling far more accurate at equal h.
    assert!(table[0].2[2] < table[1].2[2] / 10.0);
}

#[test]
fn the_foot_settles_at_the_static_equilibrium() {
    let Some(fmus) = fmus() else { return };
    let fce = active_force(THETA_STAR, 1.0);
    let dir = ssp_folder(&foot_ssd("", fce, ""), &fmus);
    // The SSD's DefaultExperiment: 2 s.
    let config = CosimConfig {
        step: Some(1e-4),
        ..CosimConfig::new(dir.path().to_path_buf())
    };
    let result = cosimulate(&config).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(*result.time.last().unwrap(), 2.0);
    let theta = *angles(&result).last().unwrap();
    assert!((theta - THETA_STAR).abs() < 1e-6, "θ(2 s) = {theta}");
    // The tendon holds the foot's weight: r·F_AT = m·g·d·sin θ*.
    let force = *result
        .column("calf.tendon.force")
        .unwrap()
        .values
        .last()
        .unwrap();
    let expected = MASS * GRAVITY * COM * THETA_STAR.sin() / R;
    assert!(
        (force - expected).abs() < 1e-4 * expected,
        "F_AT = {force}, {expected}"
    );
    // A connected input is recorded as its source's value.
    assert_eq!(
        result.column("calf.ankle.angle").unwrap().values,
        angles(&result)
    );
}

#[test]
fn a_linear_transformation_scales_the_torque() {
    let Some(fmus) = fmus() else { return };
    // Both legs' worth of torque from one calf (factor 2), offset by 0.01 N.m: the
    // equilibrium is where m·g·d·sin θ = 2·r·F_AT − 0.01.
    let fce = active_force(THETA_STAR, 2.0);
    let transformation = r#"<ssc:LinearTransformation factor="2" offset="0.0"/>"#;
    let dir = ssp_folder(&foot_ssd(transformation, fce, ""), &fmus);
    let result = run(dir.path(), Scheme::GaussSeidel, true, 1e-4, 3.0);
    let reference = reference(&result.time, fce, 2.0);
    let error = relative_error(angles(&result), &reference);
    assert!(error < 1e-4, "{error:.3e}");
    let theta = *angles(&result).last().unwrap();
    assert!((theta - THETA_STAR).abs() < 1e-6, "θ(3 s) = {theta}");
    let torque = &result.column("foot.ankle.torque").unwrap().values;
    let moment = &result.column("calf.tendon.ankleMoment").unwrap().values;
    for (t, m) in torque.iter().zip(moment) {
        assert_eq!(*t, 2.0 * m);
    }
}

/// The SSP folder `dir` zipped (deflated) next to it as `<dir>.ssp`.
fn ssp_archive(dir: &Path) -> PathBuf {
    use std::io::Write;
    let archive = dir.with_extension("ssp");
    let file = std::fs::File::create(&archive).expect("the .ssp");
    let mut zip = zip::ZipWriter::new(file);
    let options = zip::write::SimpleFileOptions::default();
    for entry in [
        "SystemStructure.ssd",
        "resources/foot.ssv",
        "resources/Achilles.fmu",
        "resources/AnkleSegment.fmu",
    ] {
        zip.start_file(entry, options).expect("an entry");
        zip.write_all(&std::fs::read(dir.join(entry)).expect("the file"))
            .expect("written");
    }
    zip.finish().expect("the archive");
    archive
}

#[test]
fn an_ssp_archive_runs_as_its_folder_does() {
    let Some(fmus) = fmus() else { return };
    let fce = active_force(THETA_STAR, 1.0);
    let dir = ssp_folder(&foot_ssd("", fce, ""), &fmus);
    let archive = ssp_archive(dir.path());
    let a = run(dir.path(), Scheme::Jacobi, false, 1e-3, 0.2);
    let b = run(&archive, Scheme::Jacobi, false, 1e-3, 0.2);
    std::fs::remove_file(&archive).ok();
    assert_eq!(a.columns, b.columns);
}

#[test]
fn writes_results_plots_and_summary() {
    let Some(fmus) = fmus() else { return };
    let dir = ssp_folder(&foot_ssd("", active_force(THETA_STAR, 1.0), ""), &fmus);
    let out = TempDir::new().unwrap();
    let config = CosimConfig {
        step: Some(1e-3),
        stop_time: Some(0.1),
        out: Some(out.path().to_path_buf()),
        ..CosimConfig::new(dir.path().to_path_buf())
    };
    let result = cosimulate(&config).unwrap_or_else(|e| panic!("{e}"));
    let csv = std::fs::read_to_string(out.path().join("results.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        "time,calf.ankle.angle,calf.tendon.ankleMoment,calf.tendon.force,foot.ankle.torque,\
         foot.ankle.angle,foot.ankle.omega"
    );
    assert_eq!(lines.count(), 101);
    let summary = std::fs::read_to_string(out.path().join("summary.txt")).unwrap();
    assert!(summary.contains("order: foot → calf"), "{summary}");
    assert!(summary.contains("100 steps of 0.001 s"), "{summary}");
    let svgs = result
        .files
        .iter()
        .filter(|f| f.extension().is_some_and(|e| e == "svg"));
    assert!(svgs.count() >= 4);
    assert!(out.path().join("foot_rad.svg").is_file());
}

/// The FMUs of an `.ssp` are extracted once: unzipped in place, as folders, with the SSP
/// (one temporary folder on this thread, where each FMU took one more, its bytes written
/// twice: as the `.fmu` file, then as its files).
#[test]
fn an_ssp_archive_extracts_each_fmu_once() {
    let Some(fmus) = fmus() else { return };
    let dir = ssp_folder(&foot_ssd("", active_force(THETA_STAR, 1.0), ""), &fmus);
    let archive = ssp_archive(dir.path());
    let ssp = harness::ssp::Ssp::open(&archive).unwrap_or_else(|e| panic!("{e}"));
    let fmu = ssp
        .resource("resources/Achilles.fmu", None)
        .expect("the FMU");
    assert!(
        fmu.join("modelDescription.xml").is_file(),
        "{}",
        fmu.display()
    );
    drop(ssp);
    let before = harness::importer::unzip_folders();
    let result = run(&archive, Scheme::Jacobi, false, 1e-3, 0.01);
    assert_eq!(harness::importer::unzip_folders() - before, 1);
    std::fs::remove_file(&archive).ok();
    assert_eq!(result.time.len(), 11);
}

/// results.csv holds every recorded value bit for bit: read back by std's parser (not
/// the writer's formatter), each cell is the f64 the run returned.
#[test]
fn results_csv_reads_back_bit_for_bit() {
    let Some(fmus) = fmus() else { return };
    let dir = ssp_folder(&foot_ssd("", active_force(THETA_STAR, 1.0), ""), &fmus);
    let out = TempDir::new().unwrap();
    let config = CosimConfig {
        step: Some(1e-3),
        stop_time: Some(0.5),
        out: Some(out.path().to_path_buf()),
        ..CosimConfig::new(dir.path().to_path_buf())
    };
    let result = cosimulate(&config).unwrap_or_else(|e| panic!("{e}"));
    let csv = std::fs::read_to_string(out.path().join("results.csv")).unwrap();
    let rows: Vec<Vec<f64>> = csv
        .lines()
        .skip(1)
        .map(|line| line.split(',').map(|c| c.parse().expect(c)).collect())
        .collect();
    assert_eq!(rows.len(), 501);
    let mut distinct = std::collections::HashSet::new();
    for (i, row) in rows.iter().enumerate() {
        assert_eq!(row.len(), 1 + result.columns.len());
        assert_eq!(row[0].to_bits(), result.time[i].to_bits(), "row {i}");
        for (cell, column) in row[1..].iter().zip(&result.columns) {
            assert_eq!(
                cell.to_bits(),
                column.values[i].to_bits(),
                "{} row {i}",
                column.name
            );
            distinct.insert(cell.to_bits());
        }
    }
    // the curves move: thousands of different values, not a few round ones
    assert!(distinct.len() > 1000, "{}", distinct.len());
}

fn error_of(ssd: &str, ssv: Option<&str>) -> String {
    let Some(fmus) = fmus() else {
        return "skipped".into();
    };
    let dir = ssp_folder(ssd, &fmus);
    if let Some(ssv) = ssv {
        std::fs::write(dir.path().join("resources/foot.ssv"), ssv).unwrap();
    }
    let config = CosimConfig {
        step: Some(1e-3),
        stop_time: Some(0.01),
        ..CosimConfig::new(dir.path().to_path_buf())
    };
    let error: CosimError = cosimulate(&config).expect_err("a bad SSP");
    let text = error.to_string();
    // Every message names the SSD (or .ssv) by its place in the SSP.
    assert!(text.contains(&dir.path().display().to_string()), "{text}");
    text
}

#[test]
fn bad_ssps_get_errors_naming_file_line_element_and_attribute() {
    if fmus().is_none() {
        return;
    }
    let good = foot_ssd("", 900.0, "");
    let cases: [(String, Option<&str>, &str); 8] = [
        (
            good.replace(r#"<ssd:Connector name="ankle.angle" kind="input"/>"#, r#"<ssd:Connector name="ankle.angel" kind="input"/>"#),
            None,
            "SystemStructure.ssd:24: <ssd:Connection> endConnector=\"ankle.angle\": component 'calf' declares no such connector; did you mean ankle.angel?",
        ),
        (
            good.replace(r#"name="tendon.force" kind="output""#, r#"name="tendon.forse" kind="output""#),
            None,
            "SystemStructure.ssd:12: <ssd:Connector name=\"tendon.forse\"> of component 'calf': resources/Achilles.fmu has no variable 'tendon.forse'; close names: tendon.force",
        ),
        (
            good.replace(r#"name="ankle.omega" kind="output""#, r#"name="ankle.omega" kind="input""#),
            None,
            "SystemStructure.ssd:19: <ssd:Connector name=\"ankle.omega\"> of component 'foot': kind=\"input\", but the FMU's variable has causality output",
        ),
        (
            good.replace(r#"startConnector="ankle.angle" endElement="calf""#, r#"startConnector="ankle.omega" endElement="calf""#),
            None,
            "SystemStructure.ssd:24: <ssd:Connection> foot.ankle.omega → calf.ankle.angle: rad/s (s=-1 rad=1) and rad (rad=1) are not commensurable (their base-unit exponents differ); give both connectors commensurable units, or an <ssc:LinearTransformation> between them",
        ),
        (
            good.replace(r#"source="resources/foot.ssv""#, r#"source="resources/feet.ssv""#),
            None,
            "SystemStructure.ssd:28: source=\"resources/feet.ssv\": no such file in /",
        ),
        (
            good.clone(),
            Some("<ssv:ParameterSet xmlns:ssv=\"http://ssp-standard.org/SSP1/SystemStructureParameterValues\" version=\"1.0\" name=\"f\">\n<ssv:Parameters>\n<ssv:Parameter name=\"foot.gravity\"><ssv:Real value=\"9,81\"/></ssv:Parameter>\n</ssv:Parameters></ssv:ParameterSet>"),
            "resources/foot.ssv:3: <ssv:Real> of parameter 'foot.gravity': value=\"9,81\" is not a number",
        ),
        (
            good.replace(r#"<ssv:Enumeration value="joint"/>"#, r#"<ssv:Enumeration value="joints"/>"#),
            None,
            "'joints' is not an item of drive (Drive); did you mean joint?",
        ),
        (
            good.replace(r#"<ssd:Component name="foot" source="resources/AnkleSegment.fmu">"#, r#"<ssd:Component name="foot" source="../AnkleSegment.fmu">"#),
            None,
            "SystemStructure.ssd:15: source=\"../AnkleSegment.fmu\": must stay inside the SSP",
        ),
    ];
    for (ssd, ssv, expected) in &cases {
        let error = error_of(ssd, *ssv);
        println!("{error}");
        assert!(
            error.contains(expected),
            "expected «{expected}» in «{error}»"
        );
    }
}

#[test]
fn an_algebraic_loop_is_refused_naming_it() {
    let Some(fmus) = fmus() else { return };
    // Two calves driving each other's angle from their moments (through a transformation,
    // since N.m is not rad): each moment depends directly on its angle.
    let ssd = r#"<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" version="1.0" name="Loop">
  <ssd:System name="Loop">
    <ssd:Elements>
      <ssd:Component name="a" source="resources/Achilles.fmu">
        <ssd:Connectors>
          <ssd:Connector name="ankle.angle" kind="input"/>
          <ssd:Connector name="tendon.ankleMoment" kind="output"/>
        </ssd:Connectors>
      </ssd:Component>
      <ssd:Component name="b" source="resources/Achilles.fmu">
        <ssd:Connectors>
          <ssd:Connector name="ankle.angle" kind="input"/>
          <ssd:Connector name="tendon.ankleMoment" kind="output"/>
        </ssd:Connectors>
      </ssd:Component>
    </ssd:Elements>
    <ssd:Connections>
      <ssd:Connection startElement="a" startConnector="tendon.ankleMoment" endElement="b" endConnector="ankle.angle"><ssc:LinearTransformation factor="1e-3"/></ssd:Connection>
      <ssd:Connection startElement="b" startConnector="tendon.ankleMoment" endElement="a" endConnector="ankle.angle"><ssc:LinearTransformation factor="1e-3"/></ssd:Connection>
    </ssd:Connections>
  </ssd:System>
</ssd:SystemStructureDescription>
"#;
    let dir = ssp_folder(ssd, &fmus);
    let error = cosimulate(&CosimConfig {
        step: Some(1e-3),
        stop_time: Some(0.01),
        ..CosimConfig::new(dir.path().to_path_buf())
    })
    .expect_err("an algebraic loop")
    .to_string();
    assert!(error.contains("algebraic loop: "), "{error}");
    for part in [
        "a.ankle.angle → a.tendon.ankleMoment",
        "b.ankle.angle → b.tendon.ankleMoment",
    ] {
        assert!(error.contains(part), "{error}");
    }
}

/// `foot_ssd` with both angle connectors in degrees (an `ssd:Units` defining deg), and
/// `transformation` on the angle's connection.
fn foot_ssd_in_degrees(fce: f64, transformation: &str) -> String {
    let ssd = foot_ssd("", fce, "")
        .replace(
            r#"<ssd:Connector name="ankle.angle" kind="input"/>"#,
            r#"<ssd:Connector name="ankle.angle" kind="input"><ssc:Real unit="deg"/></ssd:Connector>"#,
        )
        .replace(
            r#"<ssd:Connector name="ankle.angle" kind="output"/>"#,
            r#"<ssd:Connector name="ankle.angle" kind="output"><ssc:Real unit="deg"/></ssd:Connector>"#,
        )
        .replace(
            r#"endElement="calf" endConnector="ankle.angle"/>"#,
            &format!(r#"endElement="calf" endConnector="ankle.angle">{transformation}</ssd:Connection>"#),
        );
    ssd.replace(
        "  <ssd:DefaultExperiment",
        "  <ssd:Units><ssc:Unit name=\"deg\"><ssc:BaseUnit rad=\"1\" factor=\"0.017453292519943295\"/></ssc:Unit></ssd:Units>\n  <ssd:DefaultExperiment",
    )
}

/// The foot's `.ssv` with the calf's moment arm added, `value` in `unit` (defined by the
/// file's own `ssv:Units` as `definition`).
fn ssv_with_moment_arm(value: &str, unit: &str, definition: &str) -> String {
    foot_ssv()
        .replace(
            "<ssv:ParameterSet ",
            "<ssv:ParameterSet xmlns:ssc=\"http://ssp-standard.org/SSP1/SystemStructureCommon\" ",
        )
        .replace(
        "  </ssv:Parameters>\n",
        &format!(
            "    <ssv:Parameter name=\"calf.tendon.momentArm\"><ssv:Real value=\"{value}\" unit=\"{unit}\"/></ssv:Parameter>\n  </ssv:Parameters>\n  <ssv:Units>{definition}</ssv:Units>\n"
        ),
    )
}

/// `ssd` (with `ssv` for the foot's, if given) run for 0.5 s at h = 1 ms.
fn run_ssd(ssd: &str, ssv: Option<&str>, fmus: &(PathBuf, PathBuf)) -> CosimResult {
    let dir = ssp_folder(ssd, fmus);
    if let Some(ssv) = ssv {
        std::fs::write(dir.path().join("resources/foot.ssv"), ssv).unwrap();
    }
    run(dir.path(), Scheme::GaussSeidel, true, 1e-3, 0.5)
}

#[test]
fn a_parameter_in_millimetres_is_converted_into_the_variables_metres() {
    let Some(fmus) = fmus() else { return };
    let fce = active_force(THETA_STAR, 1.0);
    let ssd = foot_ssd("", fce, "");
    let metres = run_ssd(
        &ssd,
        Some(&ssv_with_moment_arm(
            "0.05",
            "m",
            r#"<ssc:Unit name="m"><ssc:BaseUnit m="1"/></ssc:Unit>"#,
        )),
        &fmus,
    );
    let millimetres = run_ssd(
        &ssd,
        Some(&ssv_with_moment_arm(
            "50",
            "mm",
            r#"<ssc:Unit name="mm"><ssc:BaseUnit m="1" factor="0.001"/></ssc:Unit>"#,
        )),
        &fmus,
    );
    // 50 mm is 0.05 m to the last bit: the runs are identical (taken as 50 m, the tendon's
    // moment was 1000 times too large).
    assert_eq!(metres.columns, millimetres.columns);
    assert!(metres.conversions.is_empty(), "{:?}", metres.conversions);
    assert_eq!(
        millimetres.conversions,
        ["parameter calf.tendon.momentArm: 50.0 mm → 0.05 m"]
    );
    let summary = harness::cosim::summary_text(&millimetres);
    assert!(
        summary.contains("unit conversion: parameter calf.tendon.momentArm: 50.0 mm → 0.05 m"),
        "{summary}"
    );
    // An inline value in the SSD, defined by the SSD's ssd:Units: F_CE in kN.
    let kilonewtons = foot_ssd("", fce, "")
        .replace(
            &format!(r#"<ssv:Real value="{fce:?}"/>"#),
            &format!(r#"<ssv:Real value="{:?}" unit="kN"/>"#, fce / 1000.0),
        )
        .replace(
            "  <ssd:DefaultExperiment",
            "  <ssd:Units><ssc:Unit name=\"kN\"><ssc:BaseUnit kg=\"1\" m=\"1\" s=\"-2\" factor=\"1000\"/></ssc:Unit></ssd:Units>\n  <ssd:DefaultExperiment",
        );
    let newtons = run_ssd(&ssd, None, &fmus);
    let kn = run_ssd(&kilonewtons, None, &fmus);
    assert_eq!(kn.conversions.len(), 1, "{:?}", kn.conversions);
    assert!(kn.conversions[0].starts_with("parameter calf.muscle.activeForce: 0.9055"));
    let error = relative_error(angles(&kn), angles(&newtons));
    println!("F_CE in kN against N: max |θ − θ_N| / range {error:.3e}");
    assert!(error < 1e-12, "{error:.3e}");
}

#[test]
fn degree_connectors_on_radian_variables_are_converted() {
    let Some(fmus) = fmus() else { return };
    let fce = active_force(THETA_STAR, 1.0);
    // The calf sees the foot's angle shifted by 0.01 rad, written in the connectors' degrees.
    let offset: f64 = 0.01;
    let radians = foot_ssd("", fce, "").replace(
        r#"endElement="calf" endConnector="ankle.angle"/>"#,
        &format!(r#"endElement="calf" endConnector="ankle.angle"><ssc:LinearTransformation offset="{offset:?}"/></ssd:Connection>"#),
    );
    let degrees = foot_ssd_in_degrees(
        fce,
        &format!(
            r#"<ssc:LinearTransformation offset="{:?}"/>"#,
            offset.to_degrees()
        ),
    );
    let a = run_ssd(&radians, None, &fmus);
    let b = run_ssd(&degrees, None, &fmus);
    // rad → deg → (+ offset in deg) → rad: the radian run to round-off (taken as
    // 0.573 rad, the offset moved the equilibrium by 0.2 rad).
    for name in ["foot.ankle.angle", "calf.ankle.angle", "calf.tendon.force"] {
        let e = relative_error(
            &b.column(name).unwrap().values,
            &a.column(name).unwrap().values,
        );
        println!("degree connectors, {name}: max error / range {e:.3e}");
        assert!(e < 1e-12, "{name}: {e:.3e}");
    }
    let calf = &b.column("calf.ankle.angle").unwrap().values;
    let foot = &b.column("foot.ankle.angle").unwrap().values;
    assert!((calf[10] - foot[10] - offset).abs() < 1e-15);
    assert_eq!(b.conversions.len(), 1, "{:?}", b.conversions);
    assert!(
        b.conversions[0].starts_with(
            "connection foot.ankle.angle → calf.ankle.angle: variable rad → connectors deg \
             → deg by the transformation → variable rad: end = 1.0"
        ),
        "{}",
        b.conversions[0]
    );
    // Without a transformation, degrees on both ends are the radian run itself.
    let plain = run(
        ssp_folder(&foot_ssd_in_degrees(fce, ""), &fmus).path(),
        Scheme::GaussSeidel,
        true,
        1e-3,
        0.5,
    );
    let reference = run(
        ssp_folder(&foot_ssd("", fce, ""), &fmus).path(),
        Scheme::GaussSeidel,
        true,
        1e-3,
        0.5,
    );
    assert_eq!(plain.columns, reference.columns);
}

#[test]
fn incommensurable_and_undefined_units_are_refused_by_name() {
    if fmus().is_none() {
        return;
    }
    let good = foot_ssd("", 900.0, "");
    let metre = r#"<ssc:Unit name="m"><ssc:BaseUnit m="1"/></ssc:Unit>"#;
    let cases: [(String, Option<String>, &str); 5] = [
        (
            foot_ssd_in_degrees(900.0, "").replace(
                r#"kind="input"><ssc:Real unit="deg"/>"#,
                r#"kind="input"><ssc:Real unit="m"/>"#,
            ).replace("<ssd:Units>", &format!("<ssd:Units>{metre}")),
            None,
            "SystemStructure.ssd:10: <ssd:Connector name=\"ankle.angle\"> of component 'calf': its unit, then the FMU variable's: m (m=1) and rad (rad=1) are not commensurable (their base-unit exponents differ)",
        ),
        (
            foot_ssd_in_degrees(900.0, "").replace(r#"kind="input"><ssc:Real unit="deg"/>"#, r#"kind="input"><ssc:Real unit="grad"/>"#),
            None,
            "SystemStructure.ssd:10: <ssd:Connector name=\"ankle.angle\"> of component 'calf': its unit, then the FMU variable's: grad (no definition) and rad (rad=1) differ, and grad has no definition",
        ),
        (
            good.clone(),
            Some(ssv_with_moment_arm("50", "N", r#"<ssc:Unit name="N"><ssc:BaseUnit kg="1" m="1" s="-2"/></ssc:Unit>"#)),
            "resources/foot.ssv:9: parameter 'calf.tendon.momentArm' = 50.0 N: N (kg=1 m=1 s=-2) and m (m=1) are not commensurable (their base-unit exponents differ); the FMU's variable is in m",
        ),
        (
            good.clone(),
            Some(ssv_with_moment_arm("50", "mm", "")),
            "resources/foot.ssv:9: parameter 'calf.tendon.momentArm' = 50.0 mm: mm (no definition) and m (m=1) differ, and mm has no definition",
        ),
        (
            good.clone(),
            Some(ssv_with_moment_arm("5", "cm", r#"<ssc:Unit name="cm"><ssc:BaseUnit m="1" factor="0.01"/></ssc:Unit><ssc:Unit name="cm"><ssc:BaseUnit m="1"/></ssc:Unit>"#)),
            "resources/foot.ssv:11: <ssc:Unit name=\"cm\">: a second unit of that name",
        ),
    ];
    for (ssd, ssv, expected) in &cases {
        let error = error_of(ssd, ssv.as_deref());
        println!("{error}");
        assert!(
            error.contains(expected),
            "expected «{expected}» in «{error}»"
        );
    }
}
