//! Reading and writing the XML text: well-formedness pre-check, serde, error locations.

use std::borrow::Cow;

use quick_xml::events::Event;
use serde::Serialize;

use crate::error::{Error, ErrorKind};
use crate::index::VariableIndex;
use crate::read3;
use crate::types::ModelDescription;
use crate::validate;

/// The root element's name.
const ROOT: &str = "fmiModelDescription";

/// Serialize `md` as a complete, pretty-printed (2-space) UTF-8 document.
pub(crate) fn write(md: &ModelDescription) -> Result<String, Error> {
    if md.fmi3.is_some() || md.fmi_version != "2.0" {
        return Err(Error::new(
            ErrorKind::Write,
            format!(
                "cannot write modelDescription: fmiVersion=\"{}\", and this writer writes the FMI 2.0 schema only",
                md.fmi_version
            ),
        ));
    }
    let non_finite = validate::non_finite_floats(md);
    if !non_finite.is_empty() {
        return Err(Error::new(
            ErrorKind::Write,
            format!("cannot write modelDescription: {}", non_finite.join("; ")),
        ));
    }
    let mut out = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let mut ser = quick_xml::se::Serializer::new(&mut out);
    ser.indent(' ', 2);
    md.serialize(ser).map_err(|e| {
        Error::new(
            ErrorKind::Write,
            format!("cannot write modelDescription: {e}"),
        )
    })?;
    out.push('\n');
    Ok(out)
}

/// Parse a document (BOM and CRLF tolerated) into a [`ModelDescription`].
pub(crate) fn read(xml: &str) -> Result<ModelDescription, Error> {
    let xml = xml.strip_prefix('\u{feff}').unwrap_or(xml);
    // XML 1.0 §2.11: line ends are normalized to LF before parsing.
    let xml: Cow<str> = if xml.contains('\r') {
        Cow::Owned(xml.replace("\r\n", "\n").replace('\r', "\n"))
    } else {
        Cow::Borrowed(xml)
    };
    let version = precheck(&xml).map_err(|m| Error::new(ErrorKind::Parse, m))?;
    let mut md = if version == Version::Fmi3 {
        let root: read3::Root = deserialize(&xml)?;
        read3::convert(root).map_err(|m| Error::new(ErrorKind::Parse, m))?
    } else {
        deserialize::<ModelDescription>(&xml)?
    };
    md.variable_index = VariableIndex::of(md.variables());
    Ok(md)
}

/// The schema type `T` of a prechecked document; the error says where it stopped.
fn deserialize<T: serde::de::DeserializeOwned>(xml: &str) -> Result<T, Error> {
    let mut de = quick_xml::de::Deserializer::from_str(xml);
    serde::Deserialize::deserialize(&mut de).map_err(|e| {
        let position = de.get_ref().get_ref().buffer_position();
        let position = usize::try_from(position).unwrap_or(usize::MAX);
        Error::new(
            ErrorKind::Parse,
            format!("{} {}", describe_de_error(&e), locate(xml, position)),
        )
    })
}

/// The FMI version a root declares.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Version {
    /// `fmiVersion="2.0"`, or none (serde then reports the missing attribute).
    Fmi2,
    /// `fmiVersion="3.0"`.
    Fmi3,
}

/// Decode file bytes: UTF-8 (with or without BOM), or ISO-8859-1 if the XML declaration says so.
pub(crate) fn decode(bytes: &[u8]) -> Result<Cow<'_, str>, Error> {
    match std::str::from_utf8(bytes) {
        Ok(s) => Ok(Cow::Borrowed(s)),
        Err(e) => {
            let head = String::from_utf8_lossy(&bytes[..bytes.len().min(100)]).to_lowercase();
            let declared = head.split("?>").next().unwrap_or("");
            if declared.contains("iso-8859-1") || declared.contains("latin1") {
                Ok(Cow::Owned(bytes.iter().map(|&b| char::from(b)).collect()))
            } else {
                Err(Error::new(
                    ErrorKind::Parse,
                    format!("not valid UTF-8 (byte offset {})", e.valid_up_to()),
                ))
            }
        }
    }
}

/// Check well-formedness (with line/column), a single `<fmiModelDescription>` root and
/// `fmiVersion` 2.0 or 3.0, so that serde only sees documents it can meaningfully report on.
fn precheck(xml: &str) -> Result<Version, String> {
    let mut reader = quick_xml::Reader::from_str(xml);
    let mut open: Vec<String> = Vec::new();
    let mut root_seen = false;
    let mut version = Version::Fmi2;
    loop {
        let event = reader.read_event().map_err(|e| {
            let position = usize::try_from(reader.error_position()).unwrap_or(usize::MAX);
            format!("malformed XML: {e} {}", at(xml, position))
        })?;
        let here = || usize::try_from(reader.buffer_position()).unwrap_or(usize::MAX);
        match &event {
            Event::Start(e) | Event::Empty(e) => {
                let name = String::from_utf8_lossy(e.name().as_ref()).into_owned();
                if open.is_empty() {
                    if root_seen {
                        return Err(format!(
                            "malformed XML: second root element <{name}> {}",
                            at(xml, here())
                        ));
                    }
                    root_seen = true;
                    if name != ROOT {
                        return Err(format!(
                            "not an FMI model description: root element is <{name}>, expected <{ROOT}>"
                        ));
                    }
                    version = check_version(e)?;
                }
                if matches!(event, Event::Start(_)) {
                    open.push(name);
                }
            }
            Event::End(_) => {
                open.pop();
            }
            Event::Text(t) if open.is_empty() && !t.iter().all(u8::is_ascii_whitespace) => {
                return Err(format!(
                    "malformed XML: text outside the root element {}",
                    at(xml, here())
                ));
            }
            Event::Eof => break,
            _ => {}
        }
    }
    if let Some(name) = open.last() {
        return Err(format!(
            "malformed XML: document ends inside <{name}> (truncated?): {} element(s) not closed",
            open.len()
        ));
    }
    if !root_seen {
        return Err(format!("not an FMI model description: no <{ROOT}> element"));
    }
    Ok(version)
}

/// The root's `fmiVersion`: 2.0 or 3.0 (an FMI 1.0 file, say, is refused).
fn check_version(root: &quick_xml::events::BytesStart) -> Result<Version, String> {
    for attr in root.attributes().flatten() {
        if attr.key.as_ref() == b"fmiVersion" {
            let value = String::from_utf8_lossy(&attr.value);
            return match value.trim() {
                "2.0" => Ok(Version::Fmi2),
                "3.0" => Ok(Version::Fmi3),
                _ => Err(format!(
                    "unsupported fmiVersion=\"{value}\": this reader handles FMI 2.0 and 3.0"
                )),
            };
        }
    }
    Ok(Version::Fmi2)
}

/// The serde error text, with field names translated back to XML terms.
fn describe_de_error(e: &quick_xml::DeError) -> String {
    let text = e.to_string();
    if let Some(field) = text
        .strip_prefix("missing field `")
        .and_then(|r| r.strip_suffix('`'))
    {
        return match field.strip_prefix('@') {
            Some(attr) => format!("missing required attribute `{attr}`"),
            None => format!("missing required element <{field}>"),
        };
    }
    text
}

/// `(at line L, column C, in <tag ...>)`: where byte offset `position` is in `xml`, and the
/// tag just before it (after an end tag: the element that ends there).
fn locate(xml: &str, position: usize) -> String {
    let (before, line, column) = line_column(xml, position);
    match last_tag(before) {
        Some(tag) if tag.starts_with("</") => format!(
            "(in the element {} that ends at line {line}, column {column})",
            tag.replacen("</", "<", 1)
        ),
        Some(tag) => format!("(at line {line}, column {column}, in {tag})"),
        None => format!("(at line {line}, column {column})"),
    }
}

/// `(at line L, column C)` for byte offset `position` in `xml`.
fn at(xml: &str, position: usize) -> String {
    let (_, line, column) = line_column(xml, position);
    format!("(at line {line}, column {column})")
}

/// The text before byte offset `position` and the 1-based line and column there.
fn line_column(xml: &str, position: usize) -> (&str, usize, usize) {
    let mut position = position.min(xml.len());
    while !xml.is_char_boundary(position) {
        position -= 1;
    }
    let before = &xml[..position];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (before, line, column)
}

/// The last complete tag in `text` (start, empty or end), whitespace collapsed, shortened.
fn last_tag(text: &str) -> Option<String> {
    let end = text.rfind('>')?;
    let start = text[..end].rfind('<')?;
    let tag = text[start..=end]
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ");
    const MAX: usize = 120;
    Some(if tag.chars().count() > MAX {
        format!("{} ...>", tag.chars().take(MAX).collect::<String>())
    } else {
        tag
    })
}
