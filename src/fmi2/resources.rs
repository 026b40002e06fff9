//! `fmuResourceLocation`: the URI of the unzipped FMU's `resources` folder.

use std::path::PathBuf;

/// The local path named by a `file:` URI, percent-decoded.
///
/// Accepts `file:///abs/path`, `file://localhost/abs/path` and the short form
/// `file:/abs/path` that several tools send.
pub fn path_from_uri(uri: &str) -> Result<PathBuf, String> {
    let rest = uri
        .strip_prefix("file:")
        .ok_or_else(|| format!("'{uri}' is not a file: URI"))?;
    let path = if let Some(authority_and_path) = rest.strip_prefix("//") {
        let slash = authority_and_path
            .find('/')
            .unwrap_or(authority_and_path.len());
        let (host, path) = authority_and_path.split_at(slash);
        if !(host.is_empty() || host.eq_ignore_ascii_case("localhost")) {
            return Err(format!(
                "'{uri}' names host '{host}'; only local files can be read"
            ));
        }
        path
    } else {
        rest
    };
    if !path.starts_with('/') {
        return Err(format!("'{uri}' has no absolute path"));
    }
    percent_decode(path)
        .map(PathBuf::from)
        .ok_or_else(|| format!("'{uri}' has an invalid %-escape or is not UTF-8"))
}

fn percent_decode(text: &str) -> Option<String> {
    let bytes = text.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = text.get(i + 1..i + 3)?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    String::from_utf8(out).ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn accepts_the_forms_tools_send() {
        let expected = PathBuf::from("/tmp/my fmu/resources");
        for uri in [
            "file:///tmp/my%20fmu/resources",
            "file:/tmp/my%20fmu/resources",
            "file://localhost/tmp/my%20fmu/resources",
        ] {
            assert_eq!(path_from_uri(uri).as_ref(), Ok(&expected), "{uri}");
        }
        assert_eq!(
            path_from_uri("file:///t%C3%A9st/"),
            Ok(PathBuf::from("/tést/"))
        );
    }

    #[test]
    fn rejects_what_is_not_a_local_path() {
        assert!(path_from_uri("http://example.org/r").is_err());
        assert!(path_from_uri("file://server/share").is_err());
        assert!(path_from_uri("file:relative/path").is_err());
        assert!(path_from_uri("file:///bad%zz").is_err());
        assert!(path_from_uri("file:///cut%2").is_err());
    }
}
