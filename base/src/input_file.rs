//! Opening a file the user named: regular files only, read up to a limit.
//!
//! Every reader of user input opens it here. The path is followed through its symlinks and
//! must name a regular file: a FIFO would block the read until a writer comes (forever), a
//! device such as `/dev/zero` never ends, a directory or socket holds no bytes to read. Each
//! is refused with an error naming the path and what it is. Reading stops one byte past the
//! [`Limit`] of the kind of file, counting the bytes actually read (the length the metadata
//! reports is 0 for a device and may be anything for a file that grows), and fails naming
//! the limit.
//!
//! The type is checked before the file is opened (`metadata`), so nothing but a regular file
//! is ever opened; and again on the opened file (`fstat`), which was opened with
//! `O_NONBLOCK`, so a FIFO swapped in between cannot block and is refused as well.
//!
//! This module knows nothing of the formats read: each reader gives its own [`Limit`].

use std::fmt;
use std::fs::{File, FileType, OpenOptions};
use std::io::Read;
use std::path::{Path, PathBuf};

/// The limit of the files people write by hand (specs, mappings, settings, start values):
/// 4 MiB, a thousand times the largest of data/.
pub const HAND_WRITTEN_BYTES: u64 = 4 << 20;

/// The most bytes a kind of file may have, and what that kind is called in errors.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Limit {
    /// What the file is, with its article: "an SSD file".
    pub what: &'static str,
    /// At most this many bytes.
    pub bytes: u64,
}

impl Limit {
    /// `bytes` for a file called `what` ("a C3D file") in errors.
    pub const fn new(what: &'static str, bytes: u64) -> Limit {
        Limit { what, bytes }
    }

    /// The limit in words: "64 MiB (67108864 bytes)".
    pub fn text(&self) -> String {
        let bytes = self.bytes;
        let unit = [(30, "GiB"), (20, "MiB"), (10, "KiB")]
            .into_iter()
            .find(|&(shift, _)| bytes >= 1 << shift && bytes.is_multiple_of(1 << shift));
        match unit {
            Some((shift, name)) => format!("{} {name} ({bytes} bytes)", bytes >> shift),
            None => format!("{bytes} bytes"),
        }
    }
}

/// Why a file was not read: the path as the user gave it, and the reason.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct InputError {
    /// The path as given.
    pub path: PathBuf,
    /// The 1-based line at fault (invalid UTF-8), if any.
    pub line: Option<usize>,
    /// What is wrong, without the path: "is a FIFO (named pipe), not a regular file".
    pub reason: String,
}

impl InputError {
    fn new(path: &Path, reason: String) -> InputError {
        InputError {
            path: path.to_path_buf(),
            line: None,
            reason,
        }
    }
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line {
            Some(line) => write!(f, "{}:{line}: {}", self.path.display(), self.reason),
            None => write!(f, "{}: {}", self.path.display(), self.reason),
        }
    }
}

impl std::error::Error for InputError {}

/// Opens `path` for reading if it is (or a symlink leads to) a regular file.
pub fn open(path: &Path) -> Result<File, InputError> {
    let metadata =
        std::fs::metadata(path).map_err(|e| InputError::new(path, format!("cannot read: {e}")))?;
    refuse_irregular(path, metadata.file_type())?;
    let mut options = OpenOptions::new();
    options.read(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        options.custom_flags(libc::O_NONBLOCK | libc::O_NOCTTY);
    }
    let file = options
        .open(path)
        .map_err(|e| InputError::new(path, format!("cannot read: {e}")))?;
    // The path may have been replaced since `metadata`: check what was opened.
    let opened = file
        .metadata()
        .map_err(|e| InputError::new(path, format!("cannot read: {e}")))?;
    refuse_irregular(path, opened.file_type())?;
    Ok(file)
}

/// The bytes of the regular file `path`, at most `limit`.
pub fn read(path: &Path, limit: Limit) -> Result<Vec<u8>, InputError> {
    let mut bytes = Vec::new();
    read_into(path, limit, &mut bytes)?;
    Ok(bytes)
}

/// [`read`] into `bytes` (cleared first): a caller reading many files reuses one buffer.
pub fn read_into(path: &Path, limit: Limit, bytes: &mut Vec<u8>) -> Result<(), InputError> {
    let (file, size) = open_within(path, limit)?;
    bytes.clear();
    // one allocation, not a doubling per read
    bytes.reserve(size.saturating_add(1));
    read_bounded_into(file, path, limit, bytes)
}

/// The bytes of a page: the page cache holds files in pages of this size (or larger).
const PAGE: usize = 4096;

/// [`read_into`], the file's bytes from a page-aligned address: they are `bytes[start..]`,
/// `start` returned. The kernel's copy out of the page cache ran four times slower here
/// (AMD EPYC) into a destination 16 bytes past a page boundary, where a large `malloc`
/// block starts, than into one 0, 64, 512 or 2048 bytes past it: walk.c3d's 4.8 MB took
/// 2.1 ms to read, not 0.55 ms.
pub fn read_into_aligned(
    path: &Path,
    limit: Limit,
    bytes: &mut Vec<u8>,
) -> Result<usize, InputError> {
    let (file, size) = open_within(path, limit)?;
    bytes.clear();
    // the whole file and the padding at once: the address must not move once chosen
    bytes.reserve(size.saturating_add(1 + PAGE));
    let start = (PAGE - bytes.as_ptr() as usize % PAGE) % PAGE;
    bytes.resize(start, 0);
    read_bounded_into(file, path, limit, bytes)?;
    Ok(start)
}

/// [`open`]s `path` and refuses it when its length is over `limit`, before reading it (a
/// sparse file costs nothing to make); its length (0 when unknown). The bytes read are
/// counted against the limit all the same ([`read_bounded_into`]): a file may grow.
fn open_within(path: &Path, limit: Limit) -> Result<(File, usize), InputError> {
    let file = open(path)?;
    let size = match file.metadata() {
        Ok(metadata) if metadata.len() > limit.bytes => {
            return Err(too_large(path, limit, Some(metadata.len())));
        }
        // bounded by the limit just checked
        Ok(metadata) => usize::try_from(metadata.len()).unwrap_or(0),
        Err(_) => 0,
    };
    Ok((file, size))
}

/// The UTF-8 text of the regular file `path`, at most `limit` bytes; invalid UTF-8 is an
/// error naming its line.
pub fn read_text(path: &Path, limit: Limit) -> Result<String, InputError> {
    utf8(read(path, limit)?, path)
}

/// Everything `reader` yields (a zip entry, say, named `path` in errors), failing as soon
/// as it yields more than `limit` bytes — whatever size it declared.
pub fn read_bounded(reader: impl Read, path: &Path, limit: Limit) -> Result<Vec<u8>, InputError> {
    let mut bytes = Vec::new();
    read_bounded_into(reader, path, limit, &mut bytes)?;
    Ok(bytes)
}

/// [`read_bounded`] appended to `bytes`, which holds what was read (the limit counts these
/// bytes only).
pub fn read_bounded_into(
    reader: impl Read,
    path: &Path,
    limit: Limit,
    bytes: &mut Vec<u8>,
) -> Result<(), InputError> {
    let before = bytes.len();
    reader
        .take(limit.bytes.saturating_add(1))
        .read_to_end(bytes)
        .map_err(|e| InputError::new(path, format!("cannot read: {e}")))?;
    if (bytes.len() - before) as u64 > limit.bytes {
        return Err(too_large(path, limit, None));
    }
    Ok(())
}

/// `bytes` as text; an error names the line of the first invalid UTF-8 byte.
pub fn utf8(bytes: Vec<u8>, path: &Path) -> Result<String, InputError> {
    String::from_utf8(bytes).map_err(|error| {
        let valid = error.utf8_error().valid_up_to();
        let line = 1 + error.as_bytes()[..valid]
            .iter()
            .filter(|&&b| b == b'\n')
            .count();
        InputError {
            line: Some(line),
            ..InputError::new(path, "not UTF-8 text".to_owned())
        }
    })
}

/// The error of a file over `limit`; `size` when its length is known.
fn too_large(path: &Path, limit: Limit, size: Option<u64>) -> InputError {
    let size = size
        .map(|s| format!(": it has {s} bytes"))
        .unwrap_or_default();
    InputError::new(
        path,
        format!(
            "is larger than the {} limit of {}{size}",
            limit.text(),
            limit.what
        ),
    )
}

/// An error unless `kind` is a regular file; it says what the path is, and where a
/// symlink leads.
fn refuse_irregular(path: &Path, kind: FileType) -> Result<(), InputError> {
    if kind.is_file() {
        return Ok(());
    }
    let what = describe(kind);
    let through = match std::fs::symlink_metadata(path) {
        Ok(m) if m.file_type().is_symlink() => match std::fs::canonicalize(path) {
            Ok(target) => format!("a symlink to {} ({what})", target.display()),
            Err(_) => format!("a symlink to {what}"),
        },
        _ => what.to_owned(),
    };
    Err(InputError::new(
        path,
        format!("is {through}, not a regular file"),
    ))
}

fn describe(kind: FileType) -> &'static str {
    if kind.is_dir() {
        return "a directory";
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if kind.is_fifo() {
            return "a FIFO (named pipe)";
        }
        if kind.is_char_device() {
            return "a character device";
        }
        if kind.is_block_device() {
            return "a block device";
        }
        if kind.is_socket() {
            return "a socket";
        }
    }
    "neither a file nor a directory"
}

#[cfg(test)]
mod tests {
    use super::*;

    const SMALL: Limit = Limit::new("a test file", 8);

    #[test]
    fn limits_in_words() {
        assert_eq!(Limit::new("x", 64 << 20).text(), "64 MiB (67108864 bytes)");
        assert_eq!(Limit::new("x", 2 << 30).text(), "2 GiB (2147483648 bytes)");
        assert_eq!(Limit::new("x", 1000).text(), "1000 bytes");
    }

    #[test]
    fn reads_up_to_the_limit_and_no_further() {
        let dir = tempfile::tempdir().expect("tempdir");
        let path = dir.path().join("f.txt");
        std::fs::write(&path, "12345678").expect("write");
        assert_eq!(read_text(&path, SMALL).as_deref(), Ok("12345678"));
        std::fs::write(&path, "123456789").expect("write");
        let error = read_text(&path, SMALL).expect_err("9 bytes");
        assert!(error
            .reason
            .contains("larger than the 8 bytes limit of a test file"));
        // A reader that declares nothing is counted as it yields.
        let error = read_bounded(&b"123456789"[..], &path, SMALL).expect_err("9 bytes");
        assert!(error
            .to_string()
            .contains("f.txt: is larger than the 8 bytes"));
    }

    /// The file's bytes from a page-aligned address, whatever the buffer held before and
    /// wherever its block starts; the limit and the refusals are [`read_into`]'s.
    #[test]
    fn reads_into_a_page_aligned_address() {
        let dir = tempfile::tempdir().expect("tempdir");
        let path = dir.path().join("trial.c3d");
        let file: Vec<u8> = (0..3 * PAGE + 5).map(|i| (i % 251) as u8).collect();
        std::fs::write(&path, &file).expect("write");
        let limit = Limit::new("a test file", 1 << 20);
        for before in [0, 7, 5000, 3 * PAGE + 5, 1 << 17] {
            let mut bytes = vec![9u8; before];
            let start = read_into_aligned(&path, limit, &mut bytes).expect("read");
            assert_eq!(bytes[start..].as_ptr() as usize % PAGE, 0, "{before}");
            assert_eq!(&bytes[start..], &file[..], "{before}");
        }
        let mut bytes = Vec::new();
        let error = read_into_aligned(&path, SMALL, &mut bytes).expect_err("too large");
        assert!(
            error.reason.contains("larger than the 8 bytes limit"),
            "{error}"
        );
        let error = read_into_aligned(dir.path(), limit, &mut bytes).expect_err("a folder");
        assert!(error.reason.contains("is a directory"), "{error}");
    }

    #[test]
    fn refuses_devices_directories_and_their_symlinks() {
        let dir = tempfile::tempdir().expect("tempdir");
        let error = read(dir.path(), SMALL).expect_err("a directory");
        assert!(error.reason.contains("is a directory, not a regular file"));
        let error = read(Path::new("/dev/zero"), SMALL).expect_err("a device");
        assert_eq!(error.reason, "is a character device, not a regular file");
        #[cfg(unix)]
        {
            let link = dir.path().join("trial.c3d");
            std::os::unix::fs::symlink("/dev/zero", &link).expect("symlink");
            let error = read(&link, SMALL).expect_err("a symlink to a device");
            assert_eq!(
                error.reason,
                "is a symlink to /dev/zero (a character device), not a regular file"
            );
        }
    }

    #[test]
    fn invalid_utf8_names_its_line() {
        let error = utf8(b"a\nb\n\xff".to_vec(), Path::new("f")).expect_err("not UTF-8");
        assert_eq!(error.to_string(), "f:3: not UTF-8 text");
    }
}
