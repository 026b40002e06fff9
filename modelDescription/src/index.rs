//! The variables of a description by name, indexed once when the description is read.

use std::collections::HashMap;
use std::fmt;

/// What the index keys on (a scalar variable's name), so the index needs no type of the
/// description.
pub(crate) trait Named {
    fn name(&self) -> &str;
}

/// The position (0-based, document order) of the first variable of each name, as read.
///
/// A cache, not content: two descriptions compare equal whatever their indexes. A lookup
/// trusts a position only if the variable there still has the name asked for; any other
/// answer (no index, a name not in it, a variable renamed or moved since) is a scan, so
/// that changing `model_variables` after reading never gives a wrong variable.
#[derive(Clone, Default)]
pub struct VariableIndex {
    first: HashMap<String, usize>,
}

impl VariableIndex {
    /// The index of `variables`.
    pub(crate) fn of<T: Named>(variables: &[T]) -> Self {
        let mut first = HashMap::with_capacity(variables.len());
        for (i, v) in variables.iter().enumerate() {
            first.entry(v.name().to_owned()).or_insert(i);
        }
        VariableIndex { first }
    }

    /// The position of the first of `variables` named `name`.
    pub(crate) fn position<T: Named>(&self, variables: &[T], name: &str) -> Option<usize> {
        match self.first.get(name) {
            Some(&i) if variables.get(i).is_some_and(|v| v.name() == name) => Some(i),
            _ => variables.iter().position(|v| v.name() == name),
        }
    }
}

impl PartialEq for VariableIndex {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl fmt::Debug for VariableIndex {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "VariableIndex({} names)", self.first.len())
    }
}
