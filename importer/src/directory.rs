//! The names of a zip's central directory, read record by record.
//!
//! The zip crate indexes entries by name, so of two records naming `SystemStructure.ssd`
//! it keeps the last and lists one: which of the two a reader gets depends on the reader.
//! [`refuse_duplicates`] reads the records themselves and refuses an archive two of whose
//! entries name the same file: byte for byte, or once `./`, empty segments and `\` vs `/`
//! are taken as a plain path, or ignoring case (on a case-insensitive file system, Windows'
//! and macOS' default, they unpack to one file; an FMU must unpack alike everywhere).

use super::error::ImportError;
use std::collections::HashMap;
use std::io::{self, BufReader, Read, Seek, SeekFrom};
use std::path::Path;

/// The signature of a central directory record.
const RECORD: u32 = 0x0201_4b50;
/// A record's fixed part, signature included.
const FIXED: usize = 46;

/// Refuses the archive `path` (`file`, a second handle on it: the zip crate seeks before
/// every read, so sharing the offset is safe; its central directory at `start`, as the zip
/// crate found it) if two entries name the same file; the error names the second entry and
/// the first. (Each record takes 46 bytes or more of the archive: the names held are
/// bounded by its size.)
pub fn refuse_duplicates<R: Read + Seek>(
    path: &Path,
    file: R,
    start: u64,
) -> Result<(), ImportError> {
    let io_error = |source: io::Error| ImportError::Io {
        path: path.to_path_buf(),
        action: "cannot read the zip's central directory",
        source,
    };
    let mut reader = BufReader::new(file);
    reader.seek(SeekFrom::Start(start)).map_err(io_error)?;
    let mut seen: HashMap<Vec<u8>, Vec<u8>> = HashMap::new();
    while let Some(name) = next_name(&mut reader).map_err(io_error)? {
        let key = file_key(&name);
        if key.is_empty() {
            continue; // `./` or `/`: the root, refused or skipped by the unzipper
        }
        if let Some(first) = seen.insert(key, name.clone()) {
            let reason = if first == name {
                "is listed twice in the archive: readers differ on which of the two counts"
                    .to_owned()
            } else {
                format!(
                    "names the same file as entry {} (ignoring `./`, `\\` or `/` and case)",
                    shown(&first)
                )
            };
            return Err(ImportError::BadEntry {
                path: path.to_path_buf(),
                entry: shown(&name),
                reason,
            });
        }
    }
    Ok(())
}

/// The name of the record at the reader's position, or `None` where the records end.
fn next_name(reader: &mut impl Read) -> io::Result<Option<Vec<u8>>> {
    let mut fixed = [0u8; FIXED];
    match reader.read_exact(&mut fixed[..4]) {
        Err(e) if e.kind() == io::ErrorKind::UnexpectedEof => return Ok(None),
        other => other?,
    }
    if u32::from_le_bytes([fixed[0], fixed[1], fixed[2], fixed[3]]) != RECORD {
        return Ok(None);
    }
    reader.read_exact(&mut fixed[4..])?;
    let field = |at: usize| usize::from(u16::from_le_bytes([fixed[at], fixed[at + 1]]));
    let mut name = vec![0u8; field(28)];
    reader.read_exact(&mut name)?;
    // The extra field and the comment.
    let skip = (field(30) + field(32)) as u64;
    if io::copy(&mut reader.take(skip), &mut io::sink())? < skip {
        return Err(io::ErrorKind::UnexpectedEof.into());
    }
    Ok(Some(name))
}

/// The file an entry name unpacks to, for comparing: `\` as `/`, without empty and `.`
/// segments, lower case.
fn file_key(name: &[u8]) -> Vec<u8> {
    let slashed: Vec<u8> = name
        .iter()
        .map(|&b| if b == b'\\' { b'/' } else { b })
        .collect();
    let plain: Vec<&[u8]> = slashed
        .split(|&b| b == b'/')
        .filter(|s| !s.is_empty() && *s != b".")
        .collect();
    let joined = plain.join(&b'/');
    match String::from_utf8(joined) {
        Ok(text) => text.to_lowercase().into_bytes(),
        Err(e) => e.into_bytes().to_ascii_lowercase(),
    }
}

/// An entry name for a message: control characters escaped, invalid UTF-8 as U+FFFD.
fn shown(name: &[u8]) -> String {
    printable(&String::from_utf8_lossy(name))
}

/// `name` with its control characters escaped (`\u{1b}`), fit for a terminal.
pub(super) fn printable(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_control() {
                c.escape_default().to_string()
            } else {
                c.to_string()
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::file_key;

    #[test]
    fn names_of_one_file_have_one_key() {
        let key = file_key(b"resources/Achilles.fmu");
        for same in [
            &b"./resources/Achilles.fmu"[..],
            b"resources//Achilles.fmu",
            b"resources\\Achilles.fmu",
            b"Resources/ACHILLES.fmu",
            b"resources/./Achilles.fmu/",
        ] {
            assert_eq!(file_key(same), key, "{}", String::from_utf8_lossy(same));
        }
        assert_ne!(file_key(b"resources/Achilles.fmu2"), key);
        assert_eq!(file_key(b"./"), b"");
    }
}
