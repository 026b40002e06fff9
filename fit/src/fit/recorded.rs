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
use crate::recordings::{Mapping, MappingEntry};
use crate::run::{enumeration_items, Inputs, ResolvedSetting, RunConfig, Setting, Value};
use achilles_model::drive::{self as drives, Source, Uses};
use achilles_model::joint::Geometry;
use achilles_model::names;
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
    let fmu = crate::run::open(&recorded.fmu).map_err(run_error)?;
    let mapping = Mapping::read(&recorded.mapping)?;
    let (target_entry, inputs_mapping) = split_target(&mapping)?;
    let mut config = RunConfig::new(recorded.fmu.clone());
    config.inputs = recorded.inputs.clone();
    let inputs = Inputs::load_mapped(&fmu, &config, Some(&inputs_mapping)).map_err(run_error)?;
    if let Some(s) = inputs.signals.iter().find(|s| !s.jumps.is_empty()) {
        // the fit integrates its inputs as lines between the points: a jump has no place
        return Err(FitError::Config(format!(
            "{}: two rows at t = {} s, a jump of input '{}': the fit takes its inputs as \
             continuous between the samples; give one row at that time",
            s.source, inputs.time[s.jumps[0].0], s.name
        )));
    }
    let target = Target::parse(&target_entry.variable).unwrap_or(Target::TendonForce);
    let reference = reference(&inputs, &target_entry, target, &mapping)?;
    let settings = read_settings(recorded, &fmu)?;
    let values = Values {
        fmu: &fmu,
        settings: &settings,
    };
    let unit = values.unit()?;
    let drive = values.drive(&inputs)?;
    let fed = Fed {
        inputs: &inputs,
        mapping: &mapping,
        values: &values,
    };
    let kinematics = fed.kinematics(&drive)?;
    values.require_excitation()?;
    values.refuse_unused(&inputs, &drive, mapping.source.display())?;
    Ok(Problem {
        time: inputs.time.clone(),
        kinematics,
        excitation: fed.signal(
            names::MUSCLE_EXCITATION,
            "the excitation that drives the activation",
        )?,
        unit,
        start: Activation {
            max_force: values.real(names::MUSCLE_MAX_FORCE)?,
            activation_time: values.real(names::MUSCLE_ACTIVATION_TIME)?,
            deactivation_time: values.real(names::MUSCLE_DEACTIVATION_TIME)?,
        },
        form: values.activation_form()?,
        estimate: recorded.estimate.clone(),
        target,
        reference,
        windows: recorded.windows.clone(),
    })
}

fn run_error(e: crate::run::RunError) -> FitError {
    FitError::Config(e.to_string())
}

/// The mapping's one target entry (`tendon.force` or `tendon.ankleMoment`), and the
/// mapping of the inputs without it.
fn split_target(mapping: &Mapping) -> Result<(MappingEntry, Mapping), FitError> {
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
    Ok((target_entry.clone(), inputs_mapping))
}

/// The recorded target at the samples, converted by its entry (a tendon force
/// clamped at 0, as the FMU's output is); an error names the first non-finite one.
fn reference(
    inputs: &Inputs,
    target_entry: &MappingEntry,
    target: Target,
    mapping: &Mapping,
) -> Result<Vec<f64>, FitError> {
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
    Ok(reference)
}

/// The parameters file's settings, by name (none without a file).
fn read_settings(
    recorded: &Recorded,
    fmu: &Fmu,
) -> Result<HashMap<String, ResolvedSetting>, FitError> {
    let mut settings = HashMap::new();
    if let Some(path) = &recorded.parameters {
        for s in Setting::read_file(path).map_err(|e| run_error(e.into()))? {
            let resolved = s.resolve(fmu).map_err(|e| run_error(e.into()))?;
            settings.insert(resolved.name.clone(), resolved);
        }
    }
    Ok(settings)
}

/// The inputs the mapping feeds, with the parameters for the ones it does not.
struct Fed<'a> {
    inputs: &'a Inputs,
    mapping: &'a Mapping,
    values: &'a Values<'a>,
}

impl Fed<'_> {
    /// The input `name`, which the mapping must feed (`why` says what for).
    fn signal(&self, name: &str, why: &str) -> Result<Vec<f64>, FitError> {
        match self.inputs.signal(name) {
            Some(s) => Ok(s.values.clone()),
            None => Err(FitError::Config(format!(
                "{}: the mapping feeds no '{name}' ({why})",
                self.mapping.source.display()
            ))),
        }
    }

    /// The input `name`, or its value held at every sample when the mapping does not feed it.
    fn held(&self, name: &str) -> Result<Vec<f64>, FitError> {
        match self.inputs.signal(name) {
            Some(s) => Ok(s.values.clone()),
            None => Ok(vec![self.values.real(name)?; self.inputs.time.len()]),
        }
    }

    /// What moves the unit: the joint angles or x1, by the drive that runs.
    fn kinematics(&self, drive: &str) -> Result<Kinematics, FitError> {
        let values = self.values;
        Ok(match drive {
            "joint" => Kinematics::Joint {
                geometry: match values.item(names::MTU_GEOMETRY)?.as_str() {
                    "gait2354" => Geometry::Gait2354,
                    _ => Geometry::MomentArm(values.real(names::TENDON_MOMENT_ARM)?),
                },
                ankle: self.signal(names::ANKLE_ANGLE, "the joint drive's ankle angle")?,
                knee: self.held(names::KNEE_ANGLE)?,
            },
            "length" => Kinematics::Length {
                x1: self.signal(names::MTU_LENGTH_CHANGE, "the length drive's x1")?,
            },
            other => {
                return Err(FitError::Config(format!(
                    "drive = {other} ({}): the activation fit needs drive = joint or length, \
                     where the excitation moves the tendon force (with the force drive F_AT is \
                     the input)",
                    values.origin(names::DRIVE)
                )))
            }
        })
    }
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
        let drive = self.item(names::DRIVE)?;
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
            auto: self.item(names::DRIVE)? == "auto",
            knee: self.item(names::MTU_GEOMETRY)? == "gait2354",
            excitation: self.item(names::MUSCLE_ACTIVE_FORCE_SOURCE)? == "excitation",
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

    /// Refuses a configuration whose F_CE is not F_max·a: the activation fit
    /// needs `muscle.activeForceSource = excitation`.
    fn require_excitation(&self) -> Result<(), FitError> {
        let source = self.item(names::MUSCLE_ACTIVE_FORCE_SOURCE)?;
        if source != "excitation" {
            return Err(FitError::Config(format!(
                "muscle.activeForceSource = {source} ({}): the activation fit needs \
                 muscle.activeForceSource = \"excitation\" (F_CE = F_max·a)",
                self.origin(names::MUSCLE_ACTIVE_FORCE_SOURCE)
            )));
        }
        Ok(())
    }

    /// The activation dynamics' form, as the FMU chooses it (`muscle.activationDynamics`;
    /// the openSim form's floor `muscle.minimumActivation`).
    fn activation_form(&self) -> Result<ActivationForm, FitError> {
        match self.item(names::MUSCLE_ACTIVATION_DYNAMICS)?.as_str() {
            "constant" => Ok(ActivationForm::Constant),
            "openSim" => Ok(ActivationForm::OpenSim {
                minimum_activation: self.real(names::MUSCLE_MINIMUM_ACTIVATION)?,
            }),
            other => Err(FitError::Config(format!(
                "muscle.activationDynamics = {other} ({}): the fit knows constant and openSim",
                self.origin(names::MUSCLE_ACTIVATION_DYNAMICS)
            ))),
        }
    }

    /// b, k2, k1, α and the rest lengths, as the FMU takes them (a preset's b, k2, k1
    /// and l_AT0 when one is selected).
    fn unit(&self) -> Result<MuscleTendon, FitError> {
        let alpha = self.integer(names::TENDON_ALPHA)?;
        let unit = MuscleTendon {
            muscle: Muscle {
                b: self.real(names::MUSCLE_B)?,
                k2: self.real(names::MUSCLE_K2)?,
                rest_length: self.real(names::MUSCLE_REST_LENGTH)?,
            },
            tendon: Tendon {
                k1: self.real(names::TENDON_K1)?,
                alpha: TendonExponent::from_int(alpha.into()).ok_or_else(|| {
                    FitError::Config(format!(
                        "tendon.alpha = {alpha} ({}): it must be 1, 2 or 3",
                        self.origin(names::TENDON_ALPHA)
                    ))
                })?,
                rest_length: self.real(names::TENDON_REST_LENGTH)?,
            },
        };
        let preset = self.item(names::PRESET)?;
        let unit = if preset == "custom" {
            unit
        } else {
            let Some(p) = presets::by_name(&preset) else {
                return Err(FitError::Config(format!(
                    "preset = {preset} ({}) is no thesis preset",
                    self.origin(names::PRESET)
                )));
            };
            p.apply(unit)
        };
        unit.validate()
            .map_err(|e| FitError::Config(format!("the parameters: {e}")))?;
        Ok(unit)
    }
}
