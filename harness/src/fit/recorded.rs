//! The activation fit's [`Problem`] from recordings, a mapping and a parameter file,
//! read as `harness run` reads them: the `--input` files on the first one's time base,
//! the mapping's columns fed to the FMU's inputs (with the FMU's units), and the
//! `--parameters` file in the `harness run --start-values` format over the FMU's start
//! values. The FMU (`--fmu`) is opened for its model description only.
//!
//! The mapping also names the target: its one entry for an output the fit can match
//! (`tendon.force` or `tendon.ankleMoment`), e.g. `"tendon.force" = { column =
//! "ankle_angle_r_moment", scale = -20.0 }` for the ID-derived force −M/0.05 m. A
//! tendon-force target is taken as max(0, value), as the FMU's force drive takes
//! `tendon.forceIn` (a tendon cannot push, `docs/model.md` §2).

use super::activation::{Activation, Kinematics, Parameter, Problem, Target};
use super::FitError;
use crate::importer::Fmu;
use crate::recordings::Mapping;
use crate::run::{enumeration_items, Inputs, ResolvedSetting, RunConfig, Setting, Value};
use achilles_model::drive::{self as drives, Source, Uses};
use achilles_model::joint::Geometry;
use achilles_model::{presets, ActivationForm, Muscle, MuscleTendon, Tendon, TendonExponent};
use model_description::VariableKind;
use std::collections::HashMap;
use std::path::PathBuf;

/// What [`load`] reads.
#[derive(Debug, Clone, PartialEq)]
pub struct Recorded {
    /// The FMU whose model description names the inputs and the start values.
    pub fmu: PathBuf,
    /// The recordings; the first one's times are the time base.
    pub inputs: Vec<PathBuf>,
    /// Column → FMU input assignments, and the target's entry.
    pub mapping: PathBuf,
    /// Fixed parameters (`name = value` lines), over the FMU's start values.
    pub parameters: Option<PathBuf>,
    /// The parameters estimated.
    pub estimate: Vec<Parameter>,
    /// The windows whose samples the misfit sums, s.
    pub windows: Vec<(f64, f64)>,
}

/// The problem `recorded` describes. Errors name the file, line, variable or value at
/// fault.
pub fn load(recorded: &Recorded) -> Result<Problem, FitError> {
    let run_error = |e: crate::run::RunError| FitError::Config(e.to_string());
    let fmu = crate::run::open(&recorded.fmu).map_err(run_error)?;
    let mapping = Mapping::read(&recorded.mapping)?;
    let (targets, fed): (Vec<_>, Vec<_>) = mapping
        .entries
        .iter()
        .cloned()
        .partition(|e| Target::parse(&e.variable).is_some());
    let [target_entry] = targets.as_slice() else {
        return Err(FitError::Config(format!(
            "{}: the mapping must assign exactly one of tendon.force, tendon.ankleMoment (the \
             recorded target the activation fit matches); it assigns {}",
            mapping.source.display(),
            if targets.is_empty() {
                "none".to_owned()
            } else {
                targets
                    .iter()
                    .map(|e| format!("{} (line {})", e.variable, e.line))
                    .collect::<Vec<_>>()
                    .join(", ")
            }
        )));
    };
    let inputs_mapping = Mapping {
        source: mapping.source.clone(),
        entries: fed,
    };
    let mut config = RunConfig::new(recorded.fmu.clone());
    config.inputs = recorded.inputs.clone();
    let inputs = Inputs::load_mapped(&fmu, &config, Some(&inputs_mapping)).map_err(run_error)?;
    let target = Target::parse(&target_entry.variable).unwrap_or(Target::TendonForce);
    let Some((_, column)) = inputs.column(&target_entry.column) else {
        return Err(FitError::Config(format!(
            "{}:{}: no column '{}' in the inputs (for the target {})",
            mapping.source.display(),
            target_entry.line,
            target_entry.column,
            target_entry.variable
        )));
    };
    let reference: Vec<f64> = column
        .iter()
        .map(|&v| {
            let v = target_entry.convert(v);
            match target {
                Target::TendonForce => v.max(0.0),
                Target::AnkleMoment => v,
            }
        })
        .collect();
    if let Some(k) = reference.iter().position(|v| !v.is_finite()) {
        return Err(FitError::Config(format!(
            "{}: column '{}' has no finite value at t = {} s (the target)",
            mapping.source.display(),
            target_entry.column,
            inputs.time[k]
        )));
    }

    let mut settings = HashMap::new();
    if let Some(path) = &recorded.parameters {
        for s in Setting::read_file(path).map_err(run_error)? {
            let resolved = s.resolve(&fmu).map_err(run_error)?;
            settings.insert(resolved.name.clone(), resolved);
        }
    }
    let values = Values {
        fmu: &fmu,
        settings: &settings,
    };
    let unit = values.unit()?;
    let drive = values.drive(&inputs)?;
    let signal = |name: &str, why: &str| -> Result<Vec<f64>, FitError> {
        match inputs.signal(name) {
            Some(s) => Ok(s.values.clone()),
            None => Err(FitError::Config(format!(
                "{}: the mapping feeds no '{name}' ({why})",
                mapping.source.display()
            ))),
        }
    };
    let held = |name: &str| -> Result<Vec<f64>, FitError> {
        match inputs.signal(name) {
            Some(s) => Ok(s.values.clone()),
            None => Ok(vec![values.real(name)?; inputs.time.len()]),
        }
    };
    let kinematics = match drive.as_str() {
        "joint" => Kinematics::Joint {
            geometry: match values.item("mtu.geometry")?.as_str() {
                "gait2354" => Geometry::Gait2354,
                _ => Geometry::MomentArm(values.real("tendon.momentArm")?),
            },
            ankle: signal("ankle.angle", "the joint drive's ankle angle")?,
            knee: held("knee.angle")?,
        },
        "length" => Kinematics::Length {
            x1: signal("mtu.lengthChange", "the length drive's x1")?,
        },
        other => {
            return Err(FitError::Config(format!(
                "drive = {other} ({}): the activation fit needs drive = joint or length, where \
                 the excitation moves the tendon force (with the force drive F_AT is the input)",
                values.origin("drive")
            )))
        }
    };
    let source = values.item("muscle.activeForceSource")?;
    if source != "excitation" {
        return Err(FitError::Config(format!(
            "muscle.activeForceSource = {source} ({}): the activation fit needs \
             muscle.activeForceSource = \"excitation\" (F_CE = F_max·a)",
            values.origin("muscle.activeForceSource")
        )));
    }
    values.refuse_unused(&inputs, &drive, mapping.source.display())?;
    Ok(Problem {
        time: inputs.time.clone(),
        kinematics,
        excitation: signal(
            "muscle.excitation",
            "the excitation that drives the activation",
        )?,
        unit,
        start: Activation {
            max_force: values.real("muscle.maxForce")?,
            activation_time: values.real("muscle.activationTime")?,
            deactivation_time: values.real("muscle.deactivationTime")?,
        },
        form: values.activation_form()?,
        estimate: recorded.estimate.clone(),
        target,
        reference,
        windows: recorded.windows.clone(),
    })
}

/// The parameters' values: the file's, else the FMU's start values.
struct Values<'a> {
    fmu: &'a Fmu,
    settings: &'a HashMap<String, ResolvedSetting>,
}

impl Values<'_> {
    /// Where `name`'s value comes from, for messages.
    fn origin(&self, name: &str) -> String {
        match self.settings.get(name) {
            Some(s) => s.origin.clone(),
            None => "the FMU's start value".to_owned(),
        }
    }

    fn missing(&self, name: &str, what: &str) -> FitError {
        FitError::Config(format!(
            "{}: '{name}' has no {what} start value",
            self.fmu.description().model_name
        ))
    }

    fn real(&self, name: &str) -> Result<f64, FitError> {
        if let Some(s) = self.settings.get(name) {
            if let Value::Real(v) = s.value {
                return Ok(v);
            }
        }
        match self.fmu.description().variable(name).map(|v| &v.kind) {
            Some(VariableKind::Real(r)) => r.start.ok_or_else(|| self.missing(name, "Real")),
            _ => Err(self.missing(name, "Real")),
        }
    }

    fn integer(&self, name: &str) -> Result<i32, FitError> {
        if let Some(s) = self.settings.get(name) {
            if let Value::Integer(v) = s.value {
                return Ok(v);
            }
        }
        match self.fmu.description().variable(name).map(|v| &v.kind) {
            Some(VariableKind::Integer(i)) => i.start.ok_or_else(|| self.missing(name, "Integer")),
            Some(VariableKind::Enumeration(e)) => {
                e.start.ok_or_else(|| self.missing(name, "Enumeration"))
            }
            _ => Err(self.missing(name, "Integer")),
        }
    }

    /// The item name of Enumeration `name`.
    fn item(&self, name: &str) -> Result<String, FitError> {
        if let Some(item) = self.settings.get(name).and_then(|s| s.item.clone()) {
            return Ok(item);
        }
        let value = self.integer(name)?;
        let description = self.fmu.description();
        let Some(VariableKind::Enumeration(e)) = description.variable(name).map(|v| &v.kind) else {
            return Err(self.missing(name, "Enumeration"));
        };
        enumeration_items(description, &e.declared_type)
            .into_iter()
            .find(|(_, v)| *v == value)
            .map(|(n, _)| n)
            .ok_or_else(|| {
                FitError::Config(format!(
                    "{name} = {value} is no item of {}",
                    e.declared_type
                ))
            })
    }

    /// The drive as the FMU runs it: `drive`, or with `auto` the one whose
    /// inputs the mapping gives (a first value other than the start value,
    /// which is what the FMU sees before initialization).
    fn drive(&self, inputs: &Inputs) -> Result<String, FitError> {
        let drive = self.item("drive")?;
        if drive != "auto" {
            return Ok(drive);
        }
        let chosen = drives::choose(|name| self.given(inputs, name)).map_err(FitError::Config)?;
        Ok(chosen.source.name().to_owned())
    }

    fn given(&self, inputs: &Inputs, name: &str) -> bool {
        let start = self.real(name).ok();
        inputs
            .signal(name)
            .and_then(|s| s.values.first())
            .is_some_and(|v| Some(*v) != start)
    }

    /// Refuses a mapped input the FMU would refuse: one the configuration does
    /// not read, fed with a value other than its start value.
    fn refuse_unused(
        &self,
        inputs: &Inputs,
        drive: &str,
        mapping: impl std::fmt::Display,
    ) -> Result<(), FitError> {
        let Some(used) = Source::ALL.into_iter().find(|s| s.name() == drive) else {
            return Ok(());
        };
        let uses = Uses {
            drive: used,
            auto: self.item("drive")? == "auto",
            knee: self.item("mtu.geometry")? == "gait2354",
            excitation: self.item("muscle.activeForceSource")? == "excitation",
        };
        for signal in &inputs.signals {
            let start = self.real(&signal.name).ok();
            let fed = signal.values.iter().any(|v| Some(*v) != start);
            if let (true, Some(why)) = (fed, uses.unused(&signal.name)) {
                return Err(FitError::Config(format!(
                    "{mapping}: the mapping feeds {}, which is {why}",
                    signal.name
                )));
            }
        }
        Ok(())
    }

    /// The activation dynamics' form, as the FMU chooses it (`muscle.activationDynamics`;
    /// the openSim form's floor `muscle.minimumActivation`).
    fn activation_form(&self) -> Result<ActivationForm, FitError> {
        match self.item("muscle.activationDynamics")?.as_str() {
            "constant" => Ok(ActivationForm::Constant),
            "openSim" => Ok(ActivationForm::OpenSim {
                minimum_activation: self.real("muscle.minimumActivation")?,
            }),
            other => Err(FitError::Config(format!(
                "muscle.activationDynamics = {other} ({}): the fit knows constant and openSim",
                self.origin("muscle.activationDynamics")
            ))),
        }
    }

    /// b, k2, k1, α and the rest lengths, as the FMU takes them (a preset's b, k2, k1
    /// and l_AT0 when one is selected).
    fn unit(&self) -> Result<MuscleTendon, FitError> {
        let alpha = self.integer("tendon.alpha")?;
        let mut unit = MuscleTendon {
            muscle: Muscle {
                b: self.real("muscle.b")?,
                k2: self.real("muscle.k2")?,
                rest_length: self.real("muscle.restLength")?,
            },
            tendon: Tendon {
                k1: self.real("tendon.k1")?,
                alpha: TendonExponent::from_int(alpha.into()).ok_or_else(|| {
                    FitError::Config(format!(
                        "tendon.alpha = {alpha} ({}): it must be 1, 2 or 3",
                        self.origin("tendon.alpha")
                    ))
                })?,
                rest_length: self.real("tendon.restLength")?,
            },
        };
        let preset = self.item("preset")?;
        if preset != "custom" {
            let Some(p) = presets::by_name(&preset) else {
                return Err(FitError::Config(format!(
                    "preset = {preset} ({}) is no thesis preset",
                    self.origin("preset")
                )));
            };
            unit.muscle.b = p.b;
            unit.muscle.k2 = p.k2;
            unit.tendon.k1 = p.k1;
            unit.tendon.rest_length = p.tendon_rest_length;
        }
        unit.validate()
            .map_err(|e| FitError::Config(format!("the parameters: {e}")))?;
        Ok(unit)
    }
}
