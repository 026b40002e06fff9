//! The `name = value` text of the start-value files (`harness fit` writes them,
//! `harness run --start-values` reads them) and of `harness run --set`: one parser,
//! which `fit::start_values` and `run::settings` both use. The file format is
//! described in `fit::start_values`.

use crate::input_file::{Limit, HAND_WRITTEN_BYTES};
use std::path::Path;

/// One `name = value` line of a start-value file, split but not yet typed.
#[derive(Debug, Clone, PartialEq)]
pub struct Assignment {
    /// The variable's name, double quotes removed.
    pub name: String,
    /// The value as written, trimmed; double quotes kept (`"force"`).
    pub value: String,
    /// The 1-based line.
    pub line: usize,
}

/// Why a start-value file or a `name = value` text was refused.
#[derive(Debug, Clone, PartialEq)]
pub struct AssignmentError {
    /// The file, `file:line` for a bad line.
    pub origin: String,
    pub message: String,
}

/// Splits `name = value` (either side optionally in double quotes) into the
/// name, unquoted, and the value as written, trimmed. Neither may be empty.
/// The one parser of an assignment: the start-value files of `harness fit` and
/// `harness run`, and `harness run --set`.
pub fn split_assignment(text: &str) -> Result<(&str, &str), String> {
    let Some((name, value)) = text.split_once('=') else {
        return Err(format!("expected `name = value`, found '{text}'"));
    };
    let (name, value) = (unquoted(name.trim()), value.trim());
    if name.is_empty() || unquoted(value).is_empty() {
        return Err(format!(
            "expected `name = value` with neither empty, found '{text}'"
        ));
    }
    Ok((name, value))
}

/// `text` without one pair of enclosing double quotes.
pub fn unquoted(text: &str) -> &str {
    text.strip_prefix('"')
        .and_then(|t| t.strip_suffix('"'))
        .unwrap_or(text)
}

/// Reads the assignments of a start-value file (format: see the module
/// documentation). Errors name the file and the 1-based line; a name given
/// twice is an error.
pub fn read_assignments(path: &Path) -> Result<Vec<Assignment>, AssignmentError> {
    let limit = Limit::new("a start-value file", HAND_WRITTEN_BYTES);
    let text = crate::input_file::read_text(path, limit).map_err(|e| AssignmentError {
        origin: match e.line {
            Some(line) => format!("{}:{line}", path.display()),
            None => path.display().to_string(),
        },
        message: e.reason,
    })?;
    let mut assignments: Vec<Assignment> = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        let error = |message: String| AssignmentError {
            origin: format!("{}:{line}", path.display()),
            message,
        };
        let content = without_comment(raw).trim();
        if content.is_empty() {
            continue;
        }
        let (name, value) = split_assignment(content).map_err(error)?;
        if let Some(first) = assignments.iter().find(|a| a.name == name) {
            return Err(error(format!(
                "{name} is given twice (first on line {})",
                first.line
            )));
        }
        assignments.push(Assignment {
            name: name.to_owned(),
            value: value.to_owned(),
            line,
        });
    }
    Ok(assignments)
}

/// `line` up to a `#` outside double quotes.
fn without_comment(line: &str) -> &str {
    let mut quoted = false;
    for (i, c) in line.char_indices() {
        match c {
            '"' => quoted = !quoted,
            '#' if !quoted => return &line[..i],
            _ => {}
        }
    }
    line
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn assignments_split_unquote_and_keep_value_quotes() {
        assert_eq!(split_assignment("foot.mass=1.5"), Ok(("foot.mass", "1.5")));
        assert_eq!(
            split_assignment(r#" "drive" = "inverseDynamics" "#),
            Ok(("drive", r#""inverseDynamics""#))
        );
        for bad in ["foot.mass", "=1", "x =", r#"x = """#] {
            assert!(split_assignment(bad).is_err(), "{bad}");
        }
        assert_eq!(without_comment(r#"a = "x#y" # note"#), r#"a = "x#y" "#);
    }
}
