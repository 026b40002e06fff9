//! A small XML element tree with resolved namespaces and line numbers, so that an error in
//! an SSP file can name the file, the line, the element and the attribute at fault.
//!
//! The SSP files are small (kilobytes; at most `ssp::SSD_LIMIT`), so reading them whole
//! into a tree costs little and lets the readers in the SSD reader (`ssp::ssd`) look elements
//! up by name in any order. Line numbers come from a table of line ends, so parsing stays linear.

use super::SspError;
use quick_xml::events::{BytesStart, Event};
use quick_xml::name::ResolveResult;
use quick_xml::NsReader;

/// One element: its namespace and local name, its attributes and its child elements.
#[derive(Debug, Clone)]
pub struct Element {
    /// The resolved namespace URI ("" when none).
    pub namespace: String,
    /// The local name, without the prefix.
    pub name: String,
    /// The name as written (`ssd:Connection`), for messages.
    pub written: String,
    /// Attributes by local name, in document order (SSP attributes have no prefix).
    pub attributes: Vec<(String, String)>,
    /// Child elements in document order (text and comments are dropped).
    pub children: Vec<Element>,
    /// 1-based line of the start tag.
    pub line: usize,
}

impl Element {
    /// The value of the attribute `name`.
    pub fn attribute(&self, name: &str) -> Option<&str> {
        self.attributes
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_str())
    }

    /// The children in `namespace` called `name`.
    pub fn children<'a>(
        &'a self,
        namespace: &'a str,
        name: &'a str,
    ) -> impl Iterator<Item = &'a Element> + 'a {
        self.children
            .iter()
            .filter(move |c| c.namespace == namespace && c.name == name)
    }

    /// The first child in `namespace` called `name`.
    pub fn child(&self, namespace: &str, name: &str) -> Option<&Element> {
        self.children
            .iter()
            .find(|c| c.namespace == namespace && c.name == name)
    }
}

/// The deepest nesting read: the tree is dropped recursively, so 100,000 nested elements
/// (300 KB) overflowed the stack; a system of systems nests a handful.
const MAX_DEPTH: usize = 256;

/// The offsets of a text's line ends, searched for each element: counting from the start
/// of the file for every element made 40,000 siblings take 15 s.
struct Lines(Vec<u64>);

impl Lines {
    fn new(text: &str) -> Lines {
        Lines(
            (0u64..)
                .zip(text.bytes())
                .filter(|&(_, b)| b == b'\n')
                .map(|(i, _)| i)
                .collect(),
        )
    }

    /// The 1-based line of byte `offset`.
    fn of(&self, offset: u64) -> usize {
        1 + self.0.partition_point(|&n| n < offset)
    }
}

/// Parses `text` (the contents of `file`) into its root element.
pub fn parse(text: &str, file: &str) -> Result<Element, SspError> {
    let mut reader = NsReader::from_str(text);
    let lines = Lines::new(text);
    let mut stack: Vec<Element> = Vec::new();
    let mut root = None;
    loop {
        let (namespace, event, line) = next_event(&mut reader, &lines, file)?;
        match event {
            Event::Start(_) | Event::Empty(_) if root.is_some() => {
                return Err(SspError::at(
                    file,
                    line,
                    "content after the root element".into(),
                ));
            }
            Event::Start(start) => {
                if stack.len() == MAX_DEPTH {
                    return Err(SspError::at(
                        file,
                        line,
                        format!("elements nested more than {MAX_DEPTH} deep (an SSD nests a few)"),
                    ));
                }
                stack.push(element(&reader, &start, namespace, line, file)?);
            }
            Event::Empty(start) => {
                let element = element(&reader, &start, namespace, line, file)?;
                close(&mut stack, &mut root, element);
            }
            Event::End(_) => {
                // quick-xml checks that end tags match their start tags.
                if let Some(done) = stack.pop() {
                    close(&mut stack, &mut root, done);
                }
            }
            Event::Eof => break,
            _ => {}
        }
    }
    root.ok_or_else(|| SspError::file(file, "no root element".into()))
}

/// Puts the finished `element` into its parent, the top of `stack`, or else makes it the
/// root.
fn close(stack: &mut [Element], root: &mut Option<Element>, element: Element) {
    match stack.last_mut() {
        Some(parent) => parent.children.push(element),
        None => *root = Some(element),
    }
}

/// The next event, with its element's namespace resolved (owned: the resolution borrows
/// the reader) and the line where it starts.
fn next_event<'i>(
    reader: &mut NsReader<&'i [u8]>,
    lines: &Lines,
    file: &str,
) -> Result<(String, Event<'i>, usize), SspError> {
    let line = lines.of(reader.buffer_position());
    let resolved = match reader.read_resolved_event() {
        Ok((namespace, event)) => Ok((
            match namespace {
                ResolveResult::Bound(ns) => Ok(String::from_utf8_lossy(ns.as_ref()).into_owned()),
                ResolveResult::Unbound => Ok(String::new()),
                ResolveResult::Unknown(prefix) => {
                    Err(String::from_utf8_lossy(&prefix).into_owned())
                }
            },
            event,
        )),
        Err(e) => Err(e),
    };
    let (namespace, event) = resolved.map_err(|e| {
        SspError::at(
            file,
            lines.of(reader.error_position()),
            format!("not well-formed XML: {e}"),
        )
    })?;
    let namespace = namespace.map_err(|prefix| {
        SspError::at(
            file,
            line,
            format!("the namespace prefix '{prefix}' is not declared"),
        )
    })?;
    Ok((namespace, event, line))
}

fn element(
    reader: &NsReader<&[u8]>,
    start: &BytesStart,
    namespace: String,
    line: usize,
    file: &str,
) -> Result<Element, SspError> {
    let written = String::from_utf8_lossy(start.name().as_ref()).into_owned();
    let name = String::from_utf8_lossy(start.local_name().as_ref()).into_owned();
    let mut attributes = Vec::new();
    for attribute in start.attributes() {
        let attribute = attribute.map_err(|e| {
            SspError::at(file, line, format!("<{written}>: malformed attribute: {e}"))
        })?;
        let key = attribute.key;
        if key.as_ref().starts_with(b"xmlns") {
            continue;
        }
        let value = attribute
            .decode_and_unescape_value(reader.decoder())
            .map_err(|e| {
                SspError::at(
                    file,
                    line,
                    format!(
                        "<{written}>: attribute {}: {e}",
                        String::from_utf8_lossy(key.as_ref())
                    ),
                )
            })?;
        attributes.push((
            String::from_utf8_lossy(key.local_name().as_ref()).into_owned(),
            value.into_owned(),
        ));
    }
    Ok(Element {
        namespace,
        name,
        written,
        attributes,
        children: Vec::new(),
        line,
    })
}

/// The attribute `name` of `element`, which must be there.
pub(super) fn required<'e>(
    element: &'e Element,
    name: &str,
    file: &str,
) -> Result<&'e str, SspError> {
    element.attribute(name).ok_or_else(|| {
        let id = element
            .attribute("name")
            .map(|n| format!(" name=\"{n}\""))
            .unwrap_or_default();
        SspError::at(
            file,
            element.line,
            format!("<{}{id}>: the attribute {name} is missing", element.written),
        )
    })
}

/// The xs:double attribute `name` of `element`, if present.
pub(super) fn optional_real(
    element: &Element,
    name: &str,
    file: &str,
) -> Result<Option<f64>, SspError> {
    element
        .attribute(name)
        .map(|text| {
            parse_double(text).ok_or_else(|| {
                SspError::at(
                    file,
                    element.line,
                    format!("<{}> {name}=\"{text}\": not a number", element.written),
                )
            })
        })
        .transpose()
}

/// An xs:double: a decimal number, `INF`, `-INF` or `NaN` (surrounding blanks allowed).
pub(super) fn parse_double(text: &str) -> Option<f64> {
    match text.trim() {
        "INF" | "+INF" => Some(f64::INFINITY),
        "-INF" => Some(f64::NEG_INFINITY),
        "NaN" => Some(f64::NAN),
        t if t.chars().all(|c| c.is_ascii_digit() || "+-.eE".contains(c)) => t.parse().ok(),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resolves_namespaces_and_counts_lines() {
        let text = "<?xml version=\"1.0\"?>\n<a:Root xmlns:a=\"urn:a\" x=\"1\">\n  <a:Child y=\"&lt;2\"/>\n  <Other/>\n</a:Root>\n";
        let root = parse(text, "f.xml").unwrap();
        assert_eq!(
            (root.namespace.as_str(), root.name.as_str()),
            ("urn:a", "Root")
        );
        assert_eq!(root.line, 2);
        assert_eq!(root.attribute("x"), Some("1"));
        let child = root.child("urn:a", "Child").unwrap();
        assert_eq!((child.line, child.attribute("y")), (3, Some("<2")));
        assert_eq!(root.children("", "Other").count(), 1);
    }

    #[test]
    fn errors_name_the_line() {
        let error = parse("<a>\n<b>\n</a>", "f.xml").unwrap_err().to_string();
        assert!(error.starts_with("f.xml:3: not well-formed XML"), "{error}");
        let error = parse("<a>\n<x:b/></a>", "f.xml").unwrap_err().to_string();
        assert!(
            error.contains("f.xml:2: the namespace prefix 'x'"),
            "{error}"
        );
    }
}
