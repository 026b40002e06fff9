//! The `max_isometric_force` of named muscles of an OpenSim model (`.osim`), for the a priori
//! `muscle.maxForce` of a lumped unit that stands for several muscles.
//!
//! Any muscle type counts (`Millard2012EquilibriumMuscle`, `Thelen2003Muscle`,
//! `DeGrooteFregly2016Muscle`, …): an element with `name="…"` whose direct child is a
//! `max_isometric_force`. The file is read as a stream (the Rajagopal model is 0.9 MB).

use crate::input_file::Limit;
use quick_xml::events::Event;
use quick_xml::Reader;
use std::path::Path;

/// One muscle's maximum isometric force as the model writes it.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct MuscleForce {
    /// The muscle's `name` attribute, e.g. `gasmed_r`.
    pub name: String,
    /// Its `max_isometric_force`, N.
    pub max_isometric_force: f64,
    /// Its element, e.g. `Millard2012EquilibriumMuscle`.
    pub kind: String,
}

/// The most bytes of an OpenSim model: 64 MiB (full-body models are a few MB).
pub const OSIM_LIMIT: Limit = Limit::new("an OpenSim model (.osim)", 64 << 20);

/// The `max_isometric_force` of each of `muscles` in the model `path`, in the order asked;
/// an error names the file and the muscle missing (or its value, when it is not a positive
/// number).
pub fn max_isometric_forces(path: &Path, muscles: &[String]) -> Result<Vec<MuscleForce>, String> {
    let text = crate::input_file::read_text(path, OSIM_LIMIT)
        .map_err(|e| format!("cannot read the OpenSim model {e}"))?;
    let found = parse(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    muscles
        .iter()
        .map(|name| {
            let muscle = found.iter().find(|m| &m.name == name).ok_or_else(|| {
                format!(
                    "{}: no muscle named '{name}' with a max_isometric_force (the model has {} \
                     such muscles{})",
                    path.display(),
                    found.len(),
                    close_names(name, &found)
                )
            })?;
            if !(muscle.max_isometric_force.is_finite() && muscle.max_isometric_force > 0.0) {
                return Err(format!(
                    "{}: {name}'s max_isometric_force is {}, not a positive number of N",
                    path.display(),
                    muscle.max_isometric_force
                ));
            }
            Ok(muscle.clone())
        })
        .collect()
}

/// `, e.g. gasmed_r, gaslat_r` when some muscle names resemble `name`.
fn close_names(name: &str, found: &[MuscleForce]) -> String {
    let names: Vec<&str> = found.iter().map(|m| m.name.as_str()).collect();
    let close = crate::names::close_names(name, names.iter().copied());
    if close.is_empty() {
        String::new()
    } else {
        format!("; did you mean {}?", close.join(", "))
    }
}

/// Every element with a `name` attribute and a `max_isometric_force` child, in file order.
fn parse(text: &str) -> Result<Vec<MuscleForce>, String> {
    let mut reader = Reader::from_str(text);
    // (element, its name attribute) per open element
    let mut stack: Vec<(String, Option<String>)> = Vec::new();
    let mut found = Vec::new();
    let mut reading: Option<(String, String)> = None;
    let mut value = String::new();
    loop {
        let at = reader.buffer_position();
        let line = || {
            1 + text.as_bytes()[..(at as usize).min(text.len())]
                .iter()
                .filter(|&&b| b == b'\n')
                .count()
        };
        match reader.read_event() {
            Err(e) => return Err(format!("line {}: not well-formed XML: {e}", line())),
            Ok(Event::Eof) => break,
            Ok(Event::Start(start)) => {
                let element = String::from_utf8_lossy(start.local_name().as_ref()).into_owned();
                if element == "max_isometric_force" {
                    if let Some((parent, Some(name))) = stack.last() {
                        reading = Some((name.clone(), parent.clone()));
                        value.clear();
                    }
                }
                let name = start
                    .try_get_attribute("name")
                    .ok()
                    .flatten()
                    .and_then(|a| a.unescape_value().ok().map(|v| v.into_owned()));
                stack.push((element, name));
            }
            Ok(Event::Text(t)) if reading.is_some() => {
                value.push_str(&String::from_utf8_lossy(t.as_ref()));
            }
            Ok(Event::End(_)) => {
                let closed = stack.pop();
                if let (Some((element, _)), Some((name, kind))) = (&closed, &reading) {
                    if element == "max_isometric_force" {
                        let number = value.trim().parse::<f64>().map_err(|_| {
                            format!(
                                "line {}: {name}'s max_isometric_force '{}' is not a number",
                                line(),
                                value.trim()
                            )
                        })?;
                        found.push(MuscleForce {
                            name: name.clone(),
                            max_isometric_force: number,
                            kind: kind.clone(),
                        });
                        reading = None;
                    }
                }
            }
            Ok(_) => {}
        }
    }
    Ok(found)
}

#[cfg(test)]
mod tests {
    use super::*;

    const MODEL: &str = r#"<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000">
  <Model name="m">
    <ForceSet name="forceset"><objects>
      <Millard2012EquilibriumMuscle name="gasmed_r">
        <GeometryPath name="path"><PathPointSet><objects/></PathPointSet></GeometryPath>
        <!--Maximum isometric force that the fibers can generate-->
        <max_isometric_force>3115.5147540983598</max_isometric_force>
      </Millard2012EquilibriumMuscle>
      <Thelen2003Muscle name="soleus_r">
        <max_isometric_force> 6194.8426229508204 </max_isometric_force>
      </Thelen2003Muscle>
      <Thelen2003Muscle name="bad_r"><max_isometric_force>-1</max_isometric_force></Thelen2003Muscle>
    </objects></ForceSet>
  </Model>
</OpenSimDocument>"#;

    fn names(list: &[&str]) -> Vec<String> {
        list.iter().map(|s| s.to_string()).collect()
    }

    fn model() -> tempfile::NamedTempFile {
        let file = tempfile::NamedTempFile::new().unwrap();
        std::fs::write(file.path(), MODEL).unwrap();
        file
    }

    #[test]
    fn reads_the_forces_of_any_muscle_type_in_the_order_asked() {
        let file = model();
        let forces = max_isometric_forces(file.path(), &names(&["soleus_r", "gasmed_r"])).unwrap();
        assert_eq!(
            forces[0].max_isometric_force,
            "6194.8426229508204".parse::<f64>().unwrap()
        );
        assert_eq!(forces[0].kind, "Thelen2003Muscle");
        assert_eq!(
            forces[1].max_isometric_force,
            "3115.5147540983598".parse::<f64>().unwrap()
        );
        assert_eq!(forces[1].kind, "Millard2012EquilibriumMuscle");
    }

    #[test]
    fn a_missing_muscle_or_a_bad_force_is_named_with_the_file() {
        let file = model();
        let error = max_isometric_forces(file.path(), &names(&["gasmed_l"])).unwrap_err();
        assert!(
            error.contains(&file.path().display().to_string()),
            "{error}"
        );
        assert!(error.contains("'gasmed_l'"), "{error}");
        assert!(error.contains("did you mean gasmed_r"), "{error}");
        let error = max_isometric_forces(file.path(), &names(&["bad_r"])).unwrap_err();
        assert!(
            error.contains("bad_r's max_isometric_force is -1"),
            "{error}"
        );
    }
}
