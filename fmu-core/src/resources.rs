//! `fmuResourceLocation`: the URI of the unzipped FMU's `resources` folder.

use std::path::PathBuf;

/// Whose paths a `file:` URI names: they differ in how an absolute path starts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Platform {
    /// `file:///tmp/fmu` is `/tmp/fmu`.
    Unix,
    /// `file:///C:/fmu` is `C:/fmu`: a drive letter's path has no leading `/`.
    Windows,
}

impl Platform {
    /// The platform this library is built for.
    pub const HOST: Platform = if cfg!(windows) {
        Platform::Windows
    } else {
        Platform::Unix
    };
}

/// The local path named by a `file:` URI, percent-decoded, on this platform.
///
/// Accepts `file:///abs/path`, `file://localhost/abs/path` and the short form
/// `file:/abs/path` that several tools send; on Windows the path may start
/// with a drive (`file:///C:/fmu/resources` is `C:/fmu/resources`).
pub fn path_from_uri(uri: &str) -> Result<PathBuf, String> {
    path_from_uri_on(uri, Platform::HOST).map(PathBuf::from)
}

/// [`path_from_uri`] for `platform`, as a string.
pub fn path_from_uri_on(uri: &str, platform: Platform) -> Result<String, String> {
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
    let path = percent_decode(path)
        .ok_or_else(|| format!("'{uri}' has an invalid %-escape or is not UTF-8"))?;
    match platform {
        // `/C:/x` (RFC 8089, appendix E.2): the drive, not a folder `C:` under `/`.
        Platform::Windows if starts_with_drive(&path[1..]) => Ok(path[1..].to_string()),
        _ => Ok(path),
    }
}

/// Whether `path` starts with a drive: `C:` followed by `/`, `\` or nothing.
fn starts_with_drive(path: &str) -> bool {
    let bytes = path.as_bytes();
    bytes.len() >= 2
        && bytes[0].is_ascii_alphabetic()
        && bytes[1] == b':'
        && matches!(bytes.get(2), None | Some(b'/' | b'\\'))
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
        for platform in [Platform::Unix, Platform::Windows] {
            for uri in [
                "http://example.org/r",
                "file://server/share",
                "file:relative/path",
                "file:C:/no/leading/slash",
                "file:///bad%zz",
                "file:///cut%2",
            ] {
                assert!(
                    path_from_uri_on(uri, platform).is_err(),
                    "{uri} {platform:?}"
                );
            }
        }
    }

    /// On Unix, `/C:/x` is a folder `C:` under the root, as the URI says.
    #[test]
    fn unix_paths_keep_their_leading_slash() {
        for (uri, path) in [
            ("file:///tmp/fmu/resources", "/tmp/fmu/resources"),
            ("file:///C:/fmu/resources", "/C:/fmu/resources"),
            ("file:/C:/fmu", "/C:/fmu"),
        ] {
            assert_eq!(
                path_from_uri_on(uri, Platform::Unix).as_deref(),
                Ok(path),
                "{uri}"
            );
        }
    }

    /// On Windows, a drive letter's path has no leading slash (`file:///C:/x`
    /// was `/C:/x`, which Windows cannot open); other paths are as on Unix.
    #[test]
    fn windows_drive_paths_lose_the_leading_slash() {
        for (uri, path) in [
            ("file:///C:/fmu/resources", "C:/fmu/resources"),
            (
                "file:///z:/tmp/my%20fmu/resources",
                "z:/tmp/my fmu/resources",
            ),
            ("file://localhost/D:/fmu", "D:/fmu"),
            ("file:/C:/fmu", "C:/fmu"),
            ("file:///C%3A/fmu", "C:/fmu"),
            ("file:///C:", "C:"),
            ("file:///C:%5Cfmu", "C:\\fmu"),
            // not drives: a one-letter folder, a longer name with a colon
            ("file:///C/fmu", "/C/fmu"),
            ("file:///CD:/fmu", "/CD:/fmu"),
            ("file:///C:fmu", "/C:fmu"),
            ("file:///tmp/fmu", "/tmp/fmu"),
        ] {
            assert_eq!(
                path_from_uri_on(uri, Platform::Windows).as_deref(),
                Ok(path),
                "{uri}"
            );
        }
    }

    #[test]
    fn the_host_platform_is_the_one_built_for() {
        assert_eq!(Platform::HOST == Platform::Windows, cfg!(windows));
        let expected = if cfg!(windows) { "C:/fmu" } else { "/C:/fmu" };
        assert_eq!(path_from_uri("file:///C:/fmu"), Ok(PathBuf::from(expected)));
    }
}
