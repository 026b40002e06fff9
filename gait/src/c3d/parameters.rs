//! The parameter section: groups and parameters with their types, dimensions and the byte
//! offset of each record (named in errors).
//!
//! Layout (C3D user guide, "The parameter section"): a 4-byte header (reserved, 0x50, the
//! number of 512-byte blocks, the processor code), then records. Each record: the name length
//! (signed byte; negative = locked; 0 ends the section), the id (negative = group, positive =
//! a parameter of group -id), the name, a signed 16-bit offset from that word to the next
//! record (0 = last); a group then has its description; a parameter has its type (-1 char,
//! 1 byte, 2 signed 16-bit integer, 4 float), the number of dimensions (0 = scalar), the
//! dimensions (one byte each, first varies fastest), the data, then its description.

use super::bytes::Processor;
use super::error::C3dError;
use std::path::Path;

/// The values of one parameter.
#[derive(Debug, Clone, PartialEq)]
pub enum Values {
    /// Type -1: characters; the first dimension is the string length, each string trimmed.
    Chars(Vec<String>),
    /// Type 1 (unsigned bytes) and 2 (signed 16-bit integers), as read.
    Integers(Vec<i32>),
    /// Type 4: floats.
    Floats(Vec<f64>),
}

/// One parameter of a group.
#[derive(Debug, Clone, PartialEq)]
pub struct Parameter {
    /// `GROUP:NAME` as in the file.
    pub full_name: String,
    /// Byte offset of its record in the file.
    pub offset: usize,
    /// Its dimensions (first varies fastest); empty for a scalar.
    pub dimensions: Vec<usize>,
    /// Its values.
    pub values: Values,
    /// Its description.
    pub description: String,
}

/// One group and its parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct Group {
    /// Name as in the file.
    pub name: String,
    /// Id (positive; stored negated in the file).
    pub id: i8,
    /// Byte offset of its record.
    pub offset: usize,
    /// Its parameters, in file order.
    pub parameters: Vec<Parameter>,
}

/// All groups of a file.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Parameters {
    /// Groups in file order.
    pub groups: Vec<Group>,
}

impl Parameters {
    /// The parameter `group:name` (names compared ignoring ASCII case).
    pub fn get(&self, group: &str, name: &str) -> Option<&Parameter> {
        self.groups
            .iter()
            .filter(|g| g.name.eq_ignore_ascii_case(group))
            .flat_map(|g| g.parameters.iter())
            .find(|p| {
                p.full_name
                    .split_once(':')
                    .is_some_and(|(_, n)| n.eq_ignore_ascii_case(name))
            })
    }

    /// Whether the group exists.
    pub fn has_group(&self, group: &str) -> bool {
        self.groups
            .iter()
            .any(|g| g.name.eq_ignore_ascii_case(group))
    }
}

impl Parameter {
    /// An error about this parameter.
    pub fn error(&self, path: &Path, message: impl Into<String>) -> C3dError {
        C3dError::new(path, message)
            .at(self.offset)
            .in_parameter(&self.full_name)
    }

    /// The values as numbers (integers or floats); an error for characters.
    pub fn numbers(&self, path: &Path) -> Result<Vec<f64>, C3dError> {
        match &self.values {
            Values::Integers(v) => Ok(v.iter().map(|&x| f64::from(x)).collect()),
            Values::Floats(v) => Ok(v.clone()),
            Values::Chars(_) => Err(self.error(path, "must be numbers, not characters")),
        }
    }

    /// The first value as a number.
    pub fn number(&self, path: &Path) -> Result<f64, C3dError> {
        self.numbers(path)?
            .first()
            .copied()
            .ok_or_else(|| self.error(path, "has no value"))
    }

    /// The first value as a count: a whole number 0..=65535 (a 16-bit integer stored
    /// negative is read as unsigned, as counts above 32767 are).
    pub fn count(&self, path: &Path) -> Result<usize, C3dError> {
        let value = match &self.values {
            Values::Integers(v) => v.first().map(|&x| f64::from(x as u16)),
            _ => self.numbers(path)?.first().copied(),
        }
        .ok_or_else(|| self.error(path, "has no value"))?;
        if !(value.is_finite() && value >= 0.0 && value.fract() == 0.0 && value <= 65535.0) {
            return Err(self.error(path, format!("must be a count, not {value}")));
        }
        Ok(value as usize)
    }

    /// The values as strings; an error for numbers.
    pub fn strings(&self, path: &Path) -> Result<Vec<String>, C3dError> {
        match &self.values {
            Values::Chars(v) => Ok(v.clone()),
            _ => Err(self.error(path, "must be characters, not numbers")),
        }
    }
}

/// A reader of bounded fields that turns running off the end into an error at an offset.
struct Cursor<'a> {
    bytes: &'a [u8],
    end: usize,
    path: &'a Path,
}

impl Cursor<'_> {
    fn take(&self, at: usize, n: usize, what: &str) -> Result<&[u8], C3dError> {
        match at.checked_add(n) {
            Some(stop) if stop <= self.end => Ok(&self.bytes[at..stop]),
            _ => Err(C3dError::new(
                self.path,
                format!(
                    "{what} runs past the end of the parameter section (byte {})",
                    self.end
                ),
            )
            .at(at)),
        }
    }

    fn u8(&self, at: usize, what: &str) -> Result<u8, C3dError> {
        Ok(self.take(at, 1, what)?[0])
    }
}

/// Parses the parameter section that starts at byte `start` of `bytes`.
pub fn parse(bytes: &[u8], start: usize, path: &Path) -> Result<(Processor, Parameters), C3dError> {
    let (processor, end) = section(bytes, start, path)?;
    let cursor = Cursor { bytes, end, path };
    let (groups, orphans) = records(&cursor, start + 4, processor)?;
    Ok((
        processor,
        Parameters {
            groups: adopt(groups, orphans),
        },
    ))
}

/// The section's processor (its byte 4) and where it ends: its block count (byte 3), or
/// the end of the file when that is 0 or past it.
fn section(bytes: &[u8], start: usize, path: &Path) -> Result<(Processor, usize), C3dError> {
    if bytes.len() < start.saturating_add(4) {
        return Err(C3dError::new(
            path,
            format!("the header points at a parameter section at byte {start}, past the end of the file ({} bytes)", bytes.len()),
        )
        .at(0));
    }
    let code = bytes[start + 3];
    let processor = Processor::from_code(code).ok_or_else(|| {
        C3dError::new(
            path,
            format!("unknown processor type {code} (expected 84 Intel, 85 DEC or 86 SGI/MIPS)"),
        )
        .at(start + 3)
    })?;
    let blocks = usize::from(bytes[start + 2]);
    // Some writers put a wrong block count; read to the end of the file then, bounded.
    let declared_end = start + blocks.max(1) * 512;
    let end = if blocks == 0 {
        bytes.len()
    } else {
        declared_end.min(bytes.len())
    };
    Ok((processor, end))
}

/// Parameters with the id of their group, in file order.
type Orphans = Vec<(i8, Parameter)>;

/// The chain of records from byte `at`: the groups, and the parameters with their group id
/// (a parameter may come before its group, which the format allows).
fn records(
    cursor: &Cursor,
    mut at: usize,
    processor: Processor,
) -> Result<(Vec<Group>, Orphans), C3dError> {
    let path = cursor.path;
    let mut groups: Vec<Group> = Vec::new();
    let mut orphans: Orphans = Vec::new();
    while at + 2 <= cursor.end {
        let length = cursor.u8(at, "a record")? as i8;
        let id = cursor.u8(at + 1, "a record")? as i8;
        if length == 0 || id == 0 {
            break;
        }
        let length = usize::from(length.unsigned_abs());
        let name_bytes = cursor.take(at + 2, length, "a name")?;
        let name = String::from_utf8_lossy(name_bytes).trim().to_string();
        let offset_at = at + 2 + length;
        let word = cursor.take(offset_at, 2, "the offset to the next record")?;
        let next = processor.i16([word[0], word[1]]);
        if id < 0 {
            groups.push(group(&groups, id.unsigned_abs() as i8, &name, at, path)?);
        } else {
            let group_name = groups
                .iter()
                .find(|g| g.id == id)
                .map(|g| g.name.clone())
                .unwrap_or_else(|| format!("group{id}"));
            let full_name = format!("{group_name}:{name}");
            let parameter = parameter(cursor, at, offset_at + 2, processor, full_name)?;
            orphans.push((id, parameter));
        }
        if next <= 0 {
            // 0 ends the chain; a negative offset would loop back
            if next < 0 {
                return Err(C3dError::new(
                    path,
                    format!("offset to the next record is negative ({next})"),
                )
                .at(offset_at)
                .in_parameter(&name));
            }
            break;
        }
        at = offset_at + next as usize;
    }
    Ok((groups, orphans))
}

/// The group of id `gid` defined by the record at byte `at`; refused when `groups` has it.
fn group(groups: &[Group], gid: i8, name: &str, at: usize, path: &Path) -> Result<Group, C3dError> {
    if groups.iter().any(|g| g.id == gid) {
        return Err(
            C3dError::new(path, format!("group id {gid} ('{name}') defined twice"))
                .at(at)
                .in_parameter(name),
        );
    }
    Ok(Group {
        name: name.to_string(),
        id: gid,
        offset: at,
        parameters: Vec::new(),
    })
}

/// The parameters put in their groups (named after them). A parameter of a group the file
/// never defines (seen in c3d.org's TYPE-2 sample) is kept in a group without a name.
fn adopt(mut groups: Vec<Group>, orphans: Orphans) -> Vec<Group> {
    for (id, mut parameter) in orphans {
        match groups.iter_mut().find(|g| g.id == id) {
            Some(group) => {
                if let Some((_, name)) = parameter.full_name.split_once(':') {
                    parameter.full_name = format!("{}:{name}", group.name);
                }
                group.parameters.push(parameter);
            }
            None => groups.push(Group {
                name: String::new(),
                id,
                offset: parameter.offset,
                parameters: vec![parameter],
            }),
        }
    }
    groups
}

fn description(cursor: &Cursor, at: usize, _processor: Processor) -> Result<String, C3dError> {
    // a description running past the section is tolerated (some writers truncate it)
    let Ok(length) = cursor.u8(at, "a description") else {
        return Ok(String::new());
    };
    Ok(cursor
        .take(at + 1, usize::from(length), "a description")
        .map(|b| String::from_utf8_lossy(b).trim().to_string())
        .unwrap_or_default())
}

fn parameter(
    cursor: &Cursor,
    record: usize,
    body: usize,
    processor: Processor,
    full_name: String,
) -> Result<Parameter, C3dError> {
    let path = cursor.path;
    let err =
        |at: usize, message: String| C3dError::new(path, message).at(at).in_parameter(&full_name);
    let kind = cursor
        .u8(body, "a parameter type")
        .map_err(|e| e.in_parameter(&full_name))? as i8;
    let size = match kind {
        -1 | 1 => 1,
        2 => 2,
        4 => 4,
        other => {
            return Err(err(
                body,
                format!("unknown data type {other} (expected -1, 1, 2 or 4)"),
            ))
        }
    };
    let ndims = usize::from(
        cursor
            .u8(body + 1, "a parameter")
            .map_err(|e| e.in_parameter(&full_name))?,
    );
    let dims: Vec<usize> = cursor
        .take(body + 2, ndims, "the dimensions")
        .map_err(|e| e.in_parameter(&full_name))?
        .iter()
        .map(|&d| usize::from(d))
        .collect();
    let count: usize = dims.iter().product();
    let data_at = body + 2 + ndims;
    let data = cursor
        .take(data_at, count * size, "the data")
        .map_err(|e| e.in_parameter(&full_name))?;
    let values = match kind {
        -1 => {
            let (length, n) = match dims.split_first() {
                None => (1, 1),
                Some((&length, rest)) => (length, rest.iter().product()),
            };
            Values::Chars(
                (0..n)
                    .map(|i| {
                        let s = data.get(i * length..(i + 1) * length).unwrap_or(&[]);
                        String::from_utf8_lossy(s)
                            .trim_matches(|c: char| c == '\0' || c.is_whitespace())
                            .to_string()
                    })
                    .collect(),
            )
        }
        1 => Values::Integers(data.iter().map(|&b| i32::from(b)).collect()),
        2 => Values::Integers(
            data.chunks_exact(2)
                .map(|c| i32::from(processor.i16([c[0], c[1]])))
                .collect(),
        ),
        _ => Values::Floats(
            data.chunks_exact(4)
                .map(|c| processor.f32([c[0], c[1], c[2], c[3]]))
                .collect(),
        ),
    };
    let description = description(cursor, data_at + count * size, processor)?;
    Ok(Parameter {
        full_name,
        offset: record,
        dimensions: dims,
        values,
        description,
    })
}
