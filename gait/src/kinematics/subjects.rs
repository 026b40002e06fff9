//! Subject prefixes: Vicon Nexus writes a subject's labels as `IS070607:LHEE` when the file
//! says so (`SUBJECTS:USES_PREFIXES` = 1, the prefixes in `SUBJECTS:LABEL_PREFIXES`, the
//! names in `SUBJECTS:NAMES`). The marker profiles name bare labels, so the prefix of the
//! subject run is stripped; with two subjects in one file the user names one.

use crate::c3d::C3d;

/// The SUBJECTS parameter `name`'s strings, trimmed (none when the file lacks it).
fn subjects_strings(c3d: &C3d, name: &str) -> Vec<String> {
    c3d.parameters
        .get("SUBJECTS", name)
        .and_then(|p| p.strings(&c3d.source).ok())
        .unwrap_or_default()
        .into_iter()
        .map(|s| s.trim().to_owned())
        .collect()
}

/// The name of the subject a run of `c3d` is about: `pick` (`--subject`) when SUBJECTS:NAMES
/// has it, else the file's only name; `None` when the file names none, or several and
/// none was picked.
pub fn subject_name(c3d: &C3d, pick: Option<&str>) -> Option<String> {
    let names: Vec<String> = subjects_strings(c3d, "NAMES")
        .into_iter()
        .filter(|n| !n.is_empty())
        .collect();
    match (pick, names.as_slice()) {
        (Some(pick), _) => names.iter().find(|n| *n == pick).cloned(),
        (None, [name]) => Some(name.clone()),
        (None, _) => None,
    }
}

/// The point labels with the subject's prefix stripped and the prefix, when the file
/// declares prefixes; `subject` picks one of several (by name or prefix). An error names
/// the subjects when there are several and none was picked, or the pick matches none.
pub fn strip_subject_prefix(
    c3d: &C3d,
    subject: Option<&str>,
) -> Result<Option<(Vec<String>, String)>, String> {
    let strings = |name: &str| subjects_strings(c3d, name);
    let uses = c3d
        .parameters
        .get("SUBJECTS", "USES_PREFIXES")
        .and_then(|p| p.number(&c3d.source).ok())
        .is_some_and(|v| v != 0.0);
    let prefixes: Vec<String> = strings("LABEL_PREFIXES")
        .into_iter()
        .filter(|p| !p.is_empty())
        .collect();
    if !uses || prefixes.is_empty() {
        return Ok(None);
    }
    let names = strings("NAMES");
    let name_of = |i: usize| names.get(i).cloned().unwrap_or_else(|| prefixes[i].clone());
    let index = match (subject, prefixes.len()) {
        (None, 1) => 0,
        (None, _) => {
            return Err(format!(
                "{}: the file holds {} subjects ({}): name the one to run with --subject NAME",
                c3d.source.display(),
                prefixes.len(),
                (0..prefixes.len())
                    .map(name_of)
                    .collect::<Vec<_>>()
                    .join(", ")
            ))
        }
        (Some(pick), _) => (0..prefixes.len())
            .find(|&i| name_of(i) == pick || prefixes[i] == pick)
            .ok_or_else(|| {
                format!(
                    "{}: --subject {pick}: no such subject (the file's: {})",
                    c3d.source.display(),
                    (0..prefixes.len())
                        .map(name_of)
                        .collect::<Vec<_>>()
                        .join(", ")
                )
            })?,
    };
    let prefix = &prefixes[index];
    let labels = c3d
        .points
        .labels
        .iter()
        .map(|l| l.strip_prefix(prefix.as_str()).unwrap_or(l).to_owned())
        .collect();
    Ok(Some((labels, prefix.clone())))
}
