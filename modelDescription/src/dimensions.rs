//! The shapes of FMI 3.0 array variables (FMI 3.0 §2.4.7.4, `<Dimension>`).
//!
//! Each dimension is a fixed `start` or the `valueReference` of a structural parameter,
//! whose `start` it takes (a user changing it would need Configuration Mode, which the
//! importer does not enter: the shapes are the ones the description states).

use serde::Deserialize;
use std::collections::BTreeMap;

use crate::types::{ScalarVariable, VariableKind};

/// The largest number of elements an array may have (as the archive limits bound what an
/// FMU may make the harness hold): 2^20 values, 8 MiB of Float64 per array.
pub const MAX_ARRAY_ELEMENTS: usize = 1 << 20;

/// `<Dimension start=".."/>` or `<Dimension valueReference=".."/>` of an array variable.
#[derive(Deserialize)]
pub(crate) struct RawDimension {
    #[serde(rename = "@start", default)]
    pub(crate) start: Option<String>,
    #[serde(rename = "@valueReference", default)]
    pub(crate) value_reference: Option<u32>,
}

/// An array variable as declared, before its dimensions are resolved.
pub(crate) struct Declared {
    /// `Float64 "A"`, for messages.
    pub(crate) what: String,
    pub(crate) value_reference: u32,
    pub(crate) dimensions: Vec<RawDimension>,
    /// The number of values of its `start` list, if it has one.
    pub(crate) start: Option<usize>,
}

/// The shape of every array of `arrays`, by value reference; `Err` names the array and the
/// dimension that has no size, a zero size, or too many elements in all.
pub(crate) fn shapes(
    arrays: Vec<Declared>,
    variables: &[ScalarVariable],
    structural: &[u32],
) -> Result<BTreeMap<u32, Vec<usize>>, String> {
    let mut shapes = BTreeMap::new();
    for array in arrays {
        let shape = array
            .dimensions
            .iter()
            .enumerate()
            .map(|(i, d)| size(&array.what, i + 1, d, variables, structural))
            .collect::<Result<Vec<usize>, String>>()?;
        let text = shape_text(&shape);
        let elements = shape
            .iter()
            .try_fold(1usize, |n, &d| n.checked_mul(d))
            .filter(|&n| n <= MAX_ARRAY_ELEMENTS)
            .ok_or_else(|| {
                format!(
                    "{} is an array of [{text}] elements, more than the {MAX_ARRAY_ELEMENTS} \
                     an array may have here",
                    array.what
                )
            })?;
        if let Some(n) = array.start.filter(|&n| n != elements) {
            return Err(format!(
                "{} is an array of [{text}] = {elements} elements but its start lists {n} \
                 values (one per element, row-major)",
                array.what
            ));
        }
        shapes.insert(array.value_reference, shape);
    }
    Ok(shapes)
}

/// `3, 2` for a shape.
fn shape_text(shape: &[usize]) -> String {
    shape
        .iter()
        .map(usize::to_string)
        .collect::<Vec<_>>()
        .join(", ")
}

/// The size of dimension `i` (1-based) of `what`: its `start`, or the start of the
/// structural parameter it names.
fn size(
    what: &str,
    i: usize,
    d: &RawDimension,
    variables: &[ScalarVariable],
    structural: &[u32],
) -> Result<usize, String> {
    let at = format!("{what}: <Dimension> {i}");
    let (size, from) = match (&d.start, d.value_reference) {
        (Some(text), None) => {
            let size = text.trim().parse::<usize>().map_err(|_| {
                format!("{at} has start=\"{text}\", which is not a whole number of elements")
            })?;
            (size, format!("start=\"{}\"", text.trim()))
        }
        (None, Some(vr)) => parameter_size(&at, vr, variables, structural)?,
        _ => {
            return Err(format!(
                "{at} must have exactly one of `start` and `valueReference`"
            ))
        }
    };
    if size == 0 {
        return Err(format!(
            "{at} is 0 ({from}): arrays without elements are not supported"
        ));
    }
    Ok(size)
}

/// The start of the structural parameter on `vr`, with the words saying where it is from.
fn parameter_size(
    at: &str,
    vr: u32,
    variables: &[ScalarVariable],
    structural: &[u32],
) -> Result<(usize, String), String> {
    let Some(v) = variables.iter().find(|v| v.value_reference == vr) else {
        return Err(format!(
            "{at} has valueReference=\"{vr}\", the value reference of no variable"
        ));
    };
    let from = format!("valueReference=\"{vr}\", \"{}\"", v.name);
    if !structural.contains(&vr) {
        return Err(format!(
            "{at} has {from}, which is not a structural parameter \
             (causality=\"structuralParameter\")"
        ));
    }
    let start = match &v.kind {
        VariableKind::Integer(i) => i.start,
        _ => {
            return Err(format!(
                "{at} has {from}, which is not an integer (a size is a UInt64)"
            ))
        }
    };
    let start = start.ok_or_else(|| format!("{at} has {from}, which has no start"))?;
    let size = usize::try_from(start)
        .map_err(|_| format!("{at} has {from}, whose start {start} is negative"))?;
    Ok((size, format!("{from} = {start}")))
}

/// The names of the elements of array `name` of `shape`, row-major, 1-based as the
/// standard's structured names are: `y[1]`, `y[2]`; `A[1,1]`, `A[1,2]`, … (a scalar: its
/// name).
pub fn element_names(name: &str, shape: &[usize]) -> Vec<String> {
    if shape.is_empty() {
        return vec![name.to_owned()];
    }
    if shape.contains(&0) {
        return Vec::new();
    }
    let mut names = Vec::with_capacity(shape.iter().product());
    let mut index = vec![1usize; shape.len()];
    loop {
        let text = index
            .iter()
            .map(usize::to_string)
            .collect::<Vec<_>>()
            .join(",");
        names.push(format!("{name}[{text}]"));
        // the last index runs fastest
        let mut d = shape.len();
        loop {
            if d == 0 {
                return names;
            }
            d -= 1;
            if index[d] < shape[d] {
                index[d] += 1;
                break;
            }
            index[d] = 1;
        }
    }
}
