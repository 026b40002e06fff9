//! The demonstration: the thesis' closed-form responses (MODEL.md §4) of one
//! volunteer, stepped through an FMU's C ABI and compared with the formulas.

use crate::importer::{Fmu, Instance};
use crate::output::write_csv;
use crate::plot::{Chart, Plots, Series};
use model_description::{SimpleTypeKind, VariableKind};
use std::path::Path;

/// The preset the demonstration uses.
pub const PRESET: &str = "V1_right_plantarflexion";
const STOP_S: f64 = 1.0;
const STEP_S: f64 = 1e-3;

/// Result of one response: the largest error relative to the signal's range.
pub struct Check {
    pub name: &'static str,
    pub max_relative_error: f64,
}

fn enumeration_item(fmu: &Fmu, variable: &str, item: &str) -> Result<i32, String> {
    let md = fmu.description();
    let declared = match md.variable(variable).map(|v| &v.kind) {
        Some(VariableKind::Enumeration(e)) => e.declared_type.clone(),
        _ => return Err(format!("the FMU has no Enumeration variable {variable}")),
    };
    md.type_definitions
        .iter()
        .flat_map(|t| &t.simple_types)
        .filter(|t| t.name == declared)
        .find_map(|t| match &t.kind {
            SimpleTypeKind::Enumeration(e) => {
                e.items.iter().find(|i| i.name == item).map(|i| i.value)
            }
            _ => None,
        })
        .ok_or_else(|| format!("{variable} has no item {item}"))
}

struct Run<'a> {
    fmu: &'a Fmu,
    instance: Instance<'a>,
}

impl<'a> Run<'a> {
    fn new(fmu: &'a Fmu, drive: &str) -> Result<Self, String> {
        let mut instance = fmu.instantiate("demo", false).map_err(|e| e.to_string())?;
        instance
            .setup_experiment(None, 0.0, Some(STOP_S))
            .map_err(|e| e.to_string())?;
        instance
            .enter_initialization_mode()
            .map_err(|e| e.to_string())?;
        let mut run = Run { fmu, instance };
        let drive = enumeration_item(fmu, achilles_model::names::DRIVE, drive)?;
        let preset = enumeration_item(fmu, achilles_model::names::PRESET, PRESET)?;
        run.set_integer(achilles_model::names::DRIVE, drive)?;
        run.set_integer(achilles_model::names::PRESET, preset)?;
        Ok(run)
    }

    fn vr(&self, name: &str) -> Result<u32, String> {
        self.fmu
            .value_reference(name)
            .map(|(vr, _)| vr)
            .map_err(|e| e.to_string())
    }

    fn set_integer(&mut self, name: &str, value: i32) -> Result<(), String> {
        let vr = self.vr(name)?;
        self.instance
            .set_integer(&[vr], &[value])
            .map(|_| ())
            .map_err(|e| e.to_string())
    }

    fn set_real(&mut self, name: &str, value: f64) -> Result<(), String> {
        let vr = self.vr(name)?;
        self.instance
            .set_real(&[vr], &[value])
            .map(|_| ())
            .map_err(|e| e.to_string())
    }

    fn get_real(&mut self, name: &str) -> Result<f64, String> {
        let vr = self.vr(name)?;
        let mut v = [0.0];
        self.instance
            .get_real(&[vr], &mut v)
            .map_err(|e| e.to_string())?;
        Ok(v[0])
    }

    /// Steps to STOP_S recording `outputs`; returns (time, one Vec per output).
    fn record(&mut self, outputs: &[&str]) -> Result<(Vec<f64>, Vec<Vec<f64>>), String> {
        self.instance
            .exit_initialization_mode()
            .map_err(|e| e.to_string())?;
        let vrs: Vec<u32> = outputs
            .iter()
            .map(|n| self.vr(n))
            .collect::<Result<_, _>>()?;
        let steps = (STOP_S / STEP_S).round() as usize;
        let mut time = Vec::with_capacity(steps + 1);
        let mut columns = vec![Vec::with_capacity(steps + 1); outputs.len()];
        let mut values = vec![0.0; outputs.len()];
        for i in 0..=steps {
            if i > 0 {
                self.instance
                    .do_step((i - 1) as f64 * STEP_S, STEP_S)
                    .map_err(|e| e.to_string())?;
            }
            self.instance
                .get_real(&vrs, &mut values)
                .map_err(|e| e.to_string())?;
            time.push(i as f64 * STEP_S);
            columns
                .iter_mut()
                .zip(&values)
                .for_each(|(c, v)| c.push(*v));
        }
        Ok((time, columns))
    }
}

fn max_relative_error(actual: &[f64], expected: &[f64]) -> f64 {
    let (lo, hi) = expected
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
            (l.min(*v), h.max(*v))
        });
    let scale = if hi > lo { hi - lo } else { hi.abs().max(1.0) };
    actual
        .iter()
        .zip(expected)
        .map(|(a, e)| (a - e).abs())
        .fold(0.0, f64::max)
        / scale
}

/// Runs both responses with the FMU at `fmu_path`, writing CSV and SVG to `out`.
pub fn run(fmu_path: &Path, out: &Path) -> Result<Vec<Check>, String> {
    std::fs::create_dir_all(out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    let fmu = Fmu::open(fmu_path).map_err(|e| e.to_string())?;
    let (creep, unit) = passive_creep(&fmu, out)?;
    let isometric = isometric(&fmu, out, &unit)?;
    Ok(vec![creep, isometric])
}

/// The preset's damping and stiffnesses, as the FMU has them.
struct Unit {
    /// `muscle.b`, N·s/m.
    b: f64,
    /// `tendon.k1`, N/m.
    k1: f64,
    /// `muscle.k2`, N/m.
    k2: f64,
}

/// Passive creep (Eqn 4.29): F_CE = 0, a 1 kN step in tendon force. Also returns the
/// preset's parameters, read from this run.
fn passive_creep(fmu: &Fmu, out: &Path) -> Result<(Check, Unit), String> {
    let force = 1000.0;
    let mut run = Run::new(fmu, "force")?;
    run.set_real(achilles_model::names::TENDON_FORCE_IN, force)?;
    let unit = Unit {
        b: run.get_real(achilles_model::names::MUSCLE_B)?,
        k1: run.get_real(achilles_model::names::TENDON_K1)?,
        k2: run.get_real(achilles_model::names::MUSCLE_K2)?,
    };
    let Unit { b, k1, k2 } = unit;
    let names = [
        achilles_model::names::MTU_DISPLACEMENT,
        achilles_model::names::MUSCLE_ELONGATION,
        achilles_model::names::TENDON_ELONGATION,
        achilles_model::names::TENDON_STRAIN,
    ];
    let (t, cols) = run.record(&names)?;
    let closed: Vec<f64> = t
        .iter()
        .map(|t| force * (k1 + k2 - k1 * (-k2 * t / b).exp()) / (k1 * k2))
        .collect();
    let closed_name = "closedForm.mtu.displacement";
    write_response(
        &out.join("passive_creep.csv"),
        &t,
        &names,
        &cols,
        (closed_name, &closed),
    )?;
    let mm = |v: &[f64]| v.iter().map(|x| x * 1e3).collect::<Vec<_>>();
    chart_against_closed_form(
        &out.join("passive_creep.svg"),
        &format!("Passive creep, 1 kN tendon force step ({PRESET})"),
        "MTU displacement x1 [mm]",
        &t,
        (&mm(&cols[0]), "closed form, Eqn 4.29", &mm(&closed)),
    )?;
    let check = Check {
        name: "passive creep x1 (Eqn 4.29)",
        max_relative_error: max_relative_error(&cols[0], &closed),
    };
    Ok((check, unit))
}

/// Isometric (Eqn 4.22): x1 = 0, a 1 kN step in the contractile force.
fn isometric(fmu: &Fmu, out: &Path, &Unit { b, k1, k2 }: &Unit) -> Result<Check, String> {
    let active = 1000.0;
    let mut run = Run::new(fmu, "length")?;
    run.set_real(achilles_model::names::MTU_LENGTH_CHANGE, 0.0)?;
    run.set_real(achilles_model::names::MUSCLE_ACTIVE_FORCE, active)?;
    let names = [
        achilles_model::names::TENDON_FORCE,
        achilles_model::names::MUSCLE_ELONGATION,
        achilles_model::names::TENDON_STRAIN,
    ];
    let (t, cols) = run.record(&names)?;
    let closed: Vec<f64> = t
        .iter()
        .map(|t| active * k1 / (k1 + k2) * (1.0 - (-(k1 + k2) * t / b).exp()))
        .collect();
    let closed_name = "closedForm.tendon.force";
    write_response(
        &out.join("isometric.csv"),
        &t,
        &names,
        &cols,
        (closed_name, &closed),
    )?;
    chart_against_closed_form(
        &out.join("isometric.svg"),
        &format!("Isometric contraction, 1 kN contractile force step ({PRESET})"),
        "tendon force F_AT [N]",
        &t,
        (&cols[0], "closed form, Eqn 4.22", &closed),
    )?;
    Ok(Check {
        name: "isometric F_AT (Eqn 4.22)",
        max_relative_error: max_relative_error(&cols[0], &closed),
    })
}

/// The CSV of a response: time, the FMU's `names` (`cols`), then the closed form.
fn write_response(
    path: &Path,
    t: &[f64],
    names: &[&str],
    cols: &[Vec<f64>],
    closed: (&str, &[f64]),
) -> Result<(), String> {
    let mut csv_cols: Vec<(&str, &[f64])> = names
        .iter()
        .copied()
        .zip(cols.iter().map(Vec::as_slice))
        .collect();
    csv_cols.push(closed);
    write_csv(path, t, &csv_cols)
}

/// The chart at `path` of the FMU's curve (solid) against the closed form (dashed):
/// `(fmu, closed form's name, closed form)` over time `t`.
fn chart_against_closed_form(
    path: &Path,
    title: &str,
    y_label: &str,
    t: &[f64],
    (fmu, closed_name, closed): (&[f64], &str, &[f64]),
) -> Result<(), String> {
    Chart::new(
        title,
        "time [s]",
        y_label,
        &[
            Series {
                name: "FMU",
                x: t,
                y: fmu,
                dashed: false,
            },
            Series {
                name: closed_name,
                x: t,
                y: closed,
                dashed: true,
            },
        ],
    )
    // the SVG alone, as `harness demo` says it writes
    .draw(path, Plots::Svg)?;
    Ok(())
}
