//! Unzipping a `.fmu` that may be hostile.
//!
//! Every entry is checked before anything is written: its path must be relative, free of
//! `..`, NUL, backslashes and drive letters; it must be a regular file or a directory (no
//! symlink, device or FIFO); it must be stored or deflated, not encrypted; no two entries may
//! name the same file (read from the central directory itself:
//! [`refuse_duplicates`](super::directory::refuse_duplicates)) or share bytes of the archive (overlapping entries are how a 64 KB
//! chunk becomes gigabytes). Then each entry is inflated with the bytes it actually produces
//! counted, not the sizes its headers declare, and extraction stops at the first limit of
//! [`UnzipLimits`] crossed. Nothing of the archive's permissions is applied, so the folder
//! can always be removed.

use super::directory::printable;
use super::error::ImportError;
use std::cell::Cell;
use std::fs;
use std::io::{self, BufReader, Read, Seek, SeekFrom, Write};
use std::path::{Component, Path, PathBuf};
use std::rc::Rc;
use tempfile::TempDir;
use zip::result::ZipError;
use zip::CompressionMethod;

/// At most this many bytes in all entries together, inflated: 1 GiB.
pub const MAX_TOTAL_BYTES: u64 = 1 << 30;
/// At most this many entries (files and folders) in the archive.
pub const MAX_ENTRIES: usize = 10_000;
/// An entry that inflated more than [`RATIO_FLOOR`] bytes may not have inflated more than
/// this many times the compressed bytes it consumed so far. Deflate cannot exceed about
/// 1032:1, which only runs of one byte reach; real files stay far below.
pub const MAX_RATIO: u64 = 1_000;
/// Entries are held to [`MAX_RATIO`] once they inflated more than this: 1 MiB.
pub const RATIO_FLOOR: u64 = 1 << 20;

/// The limits of unzipping a `.fmu`, and where its temporary folder goes.
///
/// [`Default`] gives the `MAX_*` constants and the system's temporary directory.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct UnzipLimits {
    /// Bytes inflated by all entries together.
    pub max_total_bytes: u64,
    /// Entries in the archive.
    pub max_entries: usize,
    /// Inflated over compressed bytes of one entry, once it inflated `ratio_floor` bytes.
    pub max_ratio: u64,
    /// See `max_ratio`.
    pub ratio_floor: u64,
    /// The folder in which the `fmu-*` extraction folder is created (`None`: `TMPDIR` when
    /// set, else `/dev/shm` when it is a tmpfs that holds the archive and runs binaries,
    /// else the system's temporary directory).
    pub temp_root: Option<PathBuf>,
}

impl Default for UnzipLimits {
    fn default() -> Self {
        Self {
            max_total_bytes: MAX_TOTAL_BYTES,
            max_entries: MAX_ENTRIES,
            max_ratio: MAX_RATIO,
            ratio_floor: RATIO_FLOOR,
            temp_root: None,
        }
    }
}

/// A reader that publishes its position, so that the compressed bytes an entry consumed are
/// known while the zip crate's decompressor borrows the archive.
struct Tracked<R> {
    inner: R,
    position: Rc<Cell<u64>>,
}

impl<R: Read> Read for Tracked<R> {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        let n = self.inner.read(buf)?;
        self.position.set(self.position.get() + n as u64);
        Ok(n)
    }
}

impl<R: Seek> Seek for Tracked<R> {
    fn seek(&mut self, to: SeekFrom) -> io::Result<u64> {
        let at = self.inner.seek(to)?;
        self.position.set(at);
        Ok(at)
    }
}

/// An entry that passed the checks, to be extracted.
struct Planned {
    index: usize,
    name: String,
    relative: PathBuf,
    is_dir: bool,
    /// Uncompressed size its central directory record declares.
    declared: u64,
    /// Its bytes in the archive: local header to the end of its data.
    range: (u64, u64),
    data_start: u64,
    /// Stored, not deflated: its data are its bytes, `declared` of them from `data_start`.
    stored: bool,
}

/// A stored entry of an archive read where it lies in the archive's file, by positioned
/// reads that leave the file's own offset alone: an SSP's `.fmu` (stored, as zip tools
/// store archives) is unzipped from the SSP without a copy of it in memory, which cost a
/// megabyte of new pages and its CRC for the foot system (perf record, stop 34). Every
/// entry unzipped from it is checked against its own CRC as it inflates.
#[derive(Clone, Copy)]
struct Window<'f> {
    file: &'f fs::File,
    start: u64,
    len: u64,
    at: u64,
}

impl Read for Window<'_> {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        use std::os::unix::fs::FileExt;
        let left = self.len.saturating_sub(self.at);
        let n = buf.len().min(usize::try_from(left).unwrap_or(usize::MAX));
        if n == 0 {
            return Ok(0);
        }
        let read = self.file.read_at(&mut buf[..n], self.start + self.at)?;
        self.at += read as u64;
        Ok(read)
    }
}

impl Seek for Window<'_> {
    fn seek(&mut self, to: SeekFrom) -> io::Result<u64> {
        let at = match to {
            SeekFrom::Start(at) => Some(at),
            SeekFrom::End(by) => self.len.checked_add_signed(by),
            SeekFrom::Current(by) => self.at.checked_add_signed(by),
        };
        self.at =
            at.ok_or_else(|| io::Error::new(io::ErrorKind::InvalidInput, "before the start"))?;
        Ok(self.at)
    }
}

/// Unzips the `.fmu` at `fmu` into a new folder `fmu-*` under `limits.temp_root`; the folder
/// is removed again if anything is refused.
/// Every entry is checked, but those nothing loads on this machine
/// ([`loaded_here`]: `documentation/`, other platforms' `binaries/`) are not written.
pub(crate) fn unzip(fmu: &Path, limits: &UnzipLimits) -> Result<TempDir, ImportError> {
    let target = Target {
        loaded_only: true,
        ..Target::every_entry(false)
    };
    unzip_file(fmu, limits, Some("modelDescription.xml"), target)
}

/// Whether an entry at `relative` may be read when the FMU is opened here: not under
/// `documentation/`, nor under `binaries/` in a folder FMI 2.0 or 3.0 names for another
/// platform (a folder of no platform's name is kept). An FMU that ships a Windows DLL
/// beside its Linux library, as the Achilles FMU does, then unzips half the bytes.
fn loaded_here(relative: &Path) -> bool {
    let mut parts = relative
        .components()
        .map(|c| c.as_os_str().to_string_lossy());
    match (parts.next().as_deref(), parts.next()) {
        (Some("documentation"), _) => false,
        (Some("binaries"), Some(folder)) => {
            folder == super::PLATFORM || folder == fmi3_platform() || !is_platform(&folder)
        }
        _ => true,
    }
}

/// This machine's FMI 3.0 platform tuple (`x86_64-linux`, `aarch64-darwin`).
fn fmi3_platform() -> String {
    let arch = match std::env::consts::ARCH {
        "arm" => "aarch32",
        arch => arch,
    };
    let os = match std::env::consts::OS {
        "macos" => "darwin",
        os => os,
    };
    format!("{arch}-{os}")
}

/// Whether `folder` is a platform's `binaries/` folder in FMI 2.0 (`win64`, `linux32`) or
/// FMI 3.0 (`x86_64-windows`).
fn is_platform(folder: &str) -> bool {
    let fmi2 = [
        "win32", "win64", "linux32", "linux64", "darwin32", "darwin64",
    ];
    let fmi3 = folder.split_once('-').is_some_and(|(arch, os)| {
        ["aarch32", "aarch64", "x86", "x86_64"].contains(&arch)
            && ["darwin", "linux", "windows"].contains(&os)
    });
    fmi2.contains(&folder) || fmi3
}

/// Unzips any archive (an `.ssp` too) as `unzip` does a `.fmu`; `required` names an entry
/// that must be at its root (a missing `modelDescription.xml` is
/// [`ImportError::NoModelDescription`]).
pub fn unzip_archive(
    fmu: &Path,
    limits: &UnzipLimits,
    required: Option<&str>,
) -> Result<TempDir, ImportError> {
    unzip_file(fmu, limits, required, Target::every_entry(false))
}

/// [`unzip_archive`] of an SSP, each `.fmu` entry (a component's FMU) unzipped in place: a
/// folder of the entry's name holding the FMU's files, checked as [`Fmu::open`] checks a
/// `.fmu` (and, as it does, without the files nothing loads here: `loaded_here`), so
/// that opening it unzips nothing again. An entry that does not unzip so is
/// written as the file it is, for [`Fmu::open`] to refuse by name.
///
/// [`Fmu::open`]: crate::Fmu::open
pub fn unzip_system(
    ssp: &Path,
    limits: &UnzipLimits,
    required: Option<&str>,
) -> Result<TempDir, ImportError> {
    unzip_file(ssp, limits, required, Target::every_entry(true))
}

thread_local! {
    /// The temporary folders archives were unzipped into on this thread.
    static FOLDERS: Cell<usize> = const { Cell::new(0) };
}

/// How many temporary folders archives were unzipped into on this thread so far (an FMU
/// unzipped in place in an SSP's takes none): what a test counts to check that nothing is
/// extracted twice.
pub fn unzip_folders() -> usize {
    FOLDERS.with(Cell::get)
}

/// [`unzip_archive`] into a new folder, the entries written as `target` says (its root is
/// that folder's).
fn unzip_file(
    fmu: &Path,
    limits: &UnzipLimits,
    required: Option<&str>,
    target: Target,
) -> Result<TempDir, ImportError> {
    // A regular file only: a FIFO would block, a device never end.
    let file = harness_base::input_file::open(fmu).map_err(|e| ImportError::Io {
        path: fmu.to_path_buf(),
        action: "cannot open",
        source: io::Error::other(e.reason.trim_start_matches("cannot read: ").to_owned()),
    })?;
    let handle = || {
        file.try_clone().map_err(|source| ImportError::Io {
            path: fmu.to_path_buf(),
            action: "cannot open",
            source,
        })
    };
    let (directory, source) = (handle()?, handle()?);
    let (mut archive, position, plan) =
        checked(fmu, BufReader::new(file), directory, limits, required)?;
    let root = limits.temp_root.clone().unwrap_or_else(|| {
        let bytes = plan.iter().map(|e| e.declared).fold(0, u64::saturating_add);
        default_root(bytes)
    });
    let directory = tempfile::Builder::new()
        .prefix("fmu-")
        .tempdir_in(&root)
        .map_err(|source| ImportError::Io {
            path: root,
            action: "cannot create a temporary directory",
            source,
        })?;
    FOLDERS.with(|n| n.set(n.get() + 1));
    let to = Target {
        root: directory.path(),
        file: Some(&source),
        ..target
    };
    for entry in &plan {
        extract(fmu, &mut archive, entry, &position, &to, limits)?;
    }
    Ok(directory)
}

/// Where an archive is unzipped without [`UnzipLimits::temp_root`]: the system's temporary
/// directory when `TMPDIR` names one, else `/dev/shm` when that memory file system may hold
/// `bytes` and run the binary from it ([`FileSystem::holds`]), else the system's temporary
/// directory. Removing a folder from a disk mounted with `discard` waits for the disk: the
/// three folders of an unzipped FMU (`fmu-*`, `binaries`, `linux64`) took 3–13 ms each in
/// `rmdir` on the development machine, several times what a whole `harness run` computes.
fn default_root(bytes: u64) -> PathBuf {
    let memory = Path::new("/dev/shm");
    let set = std::env::var_os("TMPDIR").is_some_and(|t| !t.is_empty());
    if !set && FileSystem::of(memory).is_some_and(|fs| fs.holds(bytes)) {
        return memory.to_path_buf();
    }
    std::env::temp_dir()
}

/// What [`default_root`] asks of a file system.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct FileSystem {
    /// A tmpfs (nothing reaches a disk).
    memory: bool,
    /// Not mounted `noexec` (Docker's `/dev/shm` is: no library would load from it).
    executable: bool,
    /// Not read-only, and this process may create folders in it.
    writable: bool,
    /// Bytes free to this process.
    free: u64,
}

impl FileSystem {
    /// Whether an archive of `bytes` may be unzipped here: a writable tmpfs that runs
    /// binaries, with twice the room (the rest of the machine shares that memory).
    fn holds(&self, bytes: u64) -> bool {
        self.memory && self.executable && self.writable && self.free / 2 >= bytes
    }

    /// The file system holding `path`, `None` if `statfs` fails.
    #[cfg(target_os = "linux")]
    fn of(path: &Path) -> Option<FileSystem> {
        use std::os::unix::ffi::OsStrExt;
        let name = std::ffi::CString::new(path.as_os_str().as_bytes()).ok()?;
        // SAFETY: both are plain data, for which all zeros is a valid value.
        let (mut kind, mut mount): (libc::statfs, libc::statvfs) = unsafe { std::mem::zeroed() };
        // SAFETY: `name` is NUL-terminated, `kind` and `mount` valid places for the results.
        let known = unsafe {
            libc::statfs(name.as_ptr(), &mut kind) == 0
                && libc::statvfs(name.as_ptr(), &mut mount) == 0
        };
        if !known {
            return None;
        }
        // SAFETY: `name` is NUL-terminated.
        let may_write = unsafe { libc::access(name.as_ptr(), libc::W_OK | libc::X_OK) } == 0;
        Some(FileSystem {
            memory: kind.f_type == libc::TMPFS_MAGIC,
            executable: mount.f_flag & libc::ST_NOEXEC == 0,
            writable: may_write && mount.f_flag & libc::ST_RDONLY == 0,
            free: mount.f_bavail.saturating_mul(mount.f_frsize),
        })
    }

    /// Elsewhere no memory file system is looked for.
    #[cfg(not(target_os = "linux"))]
    fn of(_: &Path) -> Option<FileSystem> {
        None
    }
}

/// An archive checked: its reader, the position the reader publishes, its entries planned.
type Checked<R> = (zip::ZipArchive<Tracked<R>>, Rc<Cell<u64>>, Vec<Planned>);

/// An archive opened from `reader` (`again`: a second reader of the same bytes, for the
/// central directory's records), its entries checked and planned; nothing is written.
fn checked<R: Read + Seek, D: Read + Seek>(
    fmu: &Path,
    reader: R,
    again: D,
    limits: &UnzipLimits,
    required: Option<&str>,
) -> Result<Checked<R>, ImportError> {
    let position = Rc::new(Cell::new(0));
    let reader = Tracked {
        inner: reader,
        position: Rc::clone(&position),
    };
    let mut archive = zip::ZipArchive::new(reader).map_err(|error| not_a_zip(fmu, error))?;
    let start = archive.central_directory_start();
    super::directory::refuse_duplicates(fmu, again, start)?;
    match required {
        Some(entry) if archive.index_for_name(entry).is_none() => {
            return Err(if entry == "modelDescription.xml" {
                ImportError::NoModelDescription {
                    path: fmu.to_path_buf(),
                }
            } else {
                ImportError::BadEntry {
                    path: fmu.to_path_buf(),
                    entry: entry.to_owned(),
                    reason: "missing from the archive's root".to_owned(),
                }
            });
        }
        _ => {}
    }
    let plan = plan(fmu, &mut archive, limits)?;
    Ok((archive, position, plan))
}

/// Where the entries go: the folder, whether `.fmu` entries are unzipped in place, and
/// whether only those [`loaded_here`] are written.
struct Target<'a> {
    root: &'a Path,
    fmus_in_place: bool,
    loaded_only: bool,
    /// The archive's file, which a stored `.fmu` is unzipped in place from ([`Window`]).
    file: Option<&'a fs::File>,
}

impl Target<'_> {
    /// Every entry written (the root is set by [`unzip_file`]).
    fn every_entry(fmus_in_place: bool) -> Self {
        Target {
            root: Path::new(""),
            fmus_in_place,
            loaded_only: false,
            file: None,
        }
    }
}

/// The FMU `bytes` (the entry `entry` of `archive`) unzipped into the new folder `folder`;
/// if it does not unzip (not a zip, or refused), the folder goes and the bytes are written
/// as the file `folder`, whose error opening it as an FMU gives.
fn unzip_in_place<B: Read + Seek + Clone>(
    archive: &Path,
    entry: &str,
    bytes: B,
    folder: &Path,
    limits: &UnzipLimits,
) -> io::Result<()> {
    if unzip_fmu(&archive.join(entry), bytes.clone(), folder, limits).is_err() {
        if folder.is_dir() {
            fs::remove_dir_all(folder)?;
        }
        let mut out = fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(folder)?;
        let mut bytes = bytes;
        bytes.seek(SeekFrom::Start(0))?;
        io::copy(&mut bytes, &mut out)?;
    }
    Ok(())
}

/// The error of an archive the zip reader cannot read at all.
fn not_a_zip(fmu: &Path, error: ZipError) -> ImportError {
    match error {
        ZipError::Io(source)
            if !matches!(
                source.kind(),
                io::ErrorKind::UnexpectedEof | io::ErrorKind::InvalidData
            ) =>
        {
            ImportError::Io {
                path: fmu.to_path_buf(),
                action: "cannot unzip",
                source,
            }
        }
        other => ImportError::NotAZip {
            path: fmu.to_path_buf(),
            message: other.to_string(),
        },
    }
}

/// Checks every entry's metadata (nothing is inflated or written) and returns them in order.
fn plan<R: Read + Seek>(
    fmu: &Path,
    archive: &mut zip::ZipArchive<R>,
    limits: &UnzipLimits,
) -> Result<Vec<Planned>, ImportError> {
    let count = archive.len();
    if count > limits.max_entries {
        return Err(ImportError::TooLarge {
            path: fmu.to_path_buf(),
            entry: printable(
                archive
                    .name_for_index(limits.max_entries)
                    .unwrap_or_default(),
            ),
            reason: format!(
                "the archive has {count} entries, more than the limit of {}",
                limits.max_entries
            ),
        });
    }
    let mut plan = Vec::with_capacity(count);
    let mut declared = 0u64;
    for index in 0..count {
        if let Some(entry) = plan_entry(fmu, archive, index, limits, &mut declared)? {
            plan.push(entry);
        }
    }
    refuse_overlaps(fmu, &plan)?;
    Ok(plan)
}

/// The error of the entry `entry` of `fmu`, refused for `reason`.
fn bad(fmu: &Path, entry: &str, reason: String) -> ImportError {
    ImportError::BadEntry {
        path: fmu.to_path_buf(),
        entry: entry.to_owned(),
        reason,
    }
}

/// Checks the entry `index` (its name, type, compression and declared size, which adds to
/// `declared`, the entries' so far); `None` for the root folder (`./`).
fn plan_entry<R: Read + Seek>(
    fmu: &Path,
    archive: &mut zip::ZipArchive<R>,
    index: usize,
    limits: &UnzipLimits,
    declared: &mut u64,
) -> Result<Option<Planned>, ImportError> {
    let listed = printable(archive.name_for_index(index).unwrap_or_default());
    let file = archive
        .by_index_raw(index)
        .map_err(|e| bad(fmu, &listed, format!("cannot read its local header: {e}")))?;
    let relative = safe_path(file.name()).map_err(|reason| bad(fmu, &listed, reason))?;
    let name = printable(file.name());
    let is_dir = entry_is_dir(&name, file.unix_mode()).map_err(|reason| bad(fmu, &name, reason))?;
    if file.encrypted() {
        return Err(bad(fmu, &name, "is encrypted".to_owned()));
    }
    if !is_dir
        && !matches!(
            file.compression(),
            CompressionMethod::Stored | CompressionMethod::Deflated
        )
    {
        return Err(bad(
            fmu,
            &name,
            format!(
                "is compressed with {}; only stored and deflated entries are supported",
                file.compression()
            ),
        ));
    }
    // Honest headers are refused here, before anything is inflated; lying ones while
    // inflating.
    *declared = declared.saturating_add(file.size());
    if *declared > limits.max_total_bytes {
        return Err(ImportError::TooLarge {
            path: fmu.to_path_buf(),
            entry: name,
            reason: format!(
                "declares {} bytes, which brings the entries to {} bytes, more than the limit of {}",
                file.size(),
                *declared,
                limits.max_total_bytes
            ),
        });
    }
    if relative.as_os_str().is_empty() {
        if is_dir {
            return Ok(None); // "./": the root itself
        }
        return Err(bad(fmu, &name, "names no file".to_owned()));
    }
    let data_start = file.data_start();
    let end = data_start.saturating_add(file.compressed_size());
    let stored =
        file.compression() == CompressionMethod::Stored && file.compressed_size() == file.size();
    Ok(Some(Planned {
        index,
        name,
        relative,
        is_dir,
        declared: file.size(),
        range: (file.header_start(), end),
        data_start,
        stored,
    }))
}

/// Whether the entry `name` of unix mode `mode` is a directory; `Err` for a symlink or any
/// type but a regular file or directory.
fn entry_is_dir(name: &str, mode: Option<u32>) -> Result<bool, String> {
    match mode.map_or(0, |mode| mode & S_IFMT) {
        S_IFLNK => Err(
            "is a symbolic link; the importer refuses symlinks, which could point outside the FMU"
                .to_owned(),
        ),
        0 | S_IFREG => Ok(name.ends_with('/')),
        S_IFDIR => Ok(true),
        other => Err(format!(
            "is not a regular file or directory (unix file type {other:#o})"
        )),
    }
}

/// Refuses two entries whose bytes in the archive overlap (how a 64 KB chunk becomes
/// gigabytes).
fn refuse_overlaps(fmu: &Path, plan: &[Planned]) -> Result<(), ImportError> {
    let mut by_offset: Vec<&Planned> = plan.iter().collect();
    by_offset.sort_by_key(|p| p.range);
    for pair in by_offset.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        if b.range.0 < a.range.1 {
            return Err(bad(
                fmu,
                &b.name,
                format!(
                    "its bytes {}..{} in the archive overlap those of entry {} ({}..{}): entries that share data are a zip bomb",
                    b.range.0, b.range.1, a.name, a.range.0, a.range.1
                ),
            ));
        }
    }
    Ok(())
}

/// `S_IFMT` and the file types of a unix mode (the zip crate's `unix_mode`).
const S_IFMT: u32 = 0o170_000;
const S_IFLNK: u32 = 0o120_000;
const S_IFREG: u32 = 0o100_000;
const S_IFDIR: u32 = 0o040_000;

/// The entry `name` as a relative path of plain components, or why it is refused.
fn safe_path(name: &str) -> Result<PathBuf, String> {
    if name.is_empty() {
        return Err("has an empty name".to_owned());
    }
    if let Some(c) = name.chars().find(|c| c.is_control()) {
        return Err(format!(
            "its name contains the control character U+{:04X}",
            u32::from(c)
        ));
    }
    if name.contains('\\') {
        return Err("its name contains a backslash (a Windows path separator)".to_owned());
    }
    if name.starts_with('/') {
        return Err("is an absolute path".to_owned());
    }
    let bytes = name.as_bytes();
    if bytes.len() >= 2 && bytes[0].is_ascii_alphabetic() && bytes[1] == b':' {
        return Err("starts with a drive letter".to_owned());
    }
    let mut path = PathBuf::new();
    for component in Path::new(name).components() {
        match component {
            Component::Normal(part) => path.push(part),
            Component::CurDir => {}
            Component::ParentDir => {
                return Err(
                    "contains `..`: it would be written outside the FMU's folder".to_owned(),
                )
            }
            Component::RootDir | Component::Prefix(_) => {
                return Err("is an absolute path".to_owned())
            }
        }
    }
    Ok(path)
}

/// The FMU `bytes` (`shown` in errors) unzipped into the new folder `folder`.
fn unzip_fmu<B: Read + Seek + Clone>(
    shown: &Path,
    bytes: B,
    folder: &Path,
    limits: &UnzipLimits,
) -> Result<(), ImportError> {
    let (mut fmu, position, plan) = checked(
        shown,
        bytes.clone(),
        bytes,
        limits,
        Some("modelDescription.xml"),
    )?;
    fs::create_dir(folder).map_err(|source| ImportError::Extract {
        path: shown.to_path_buf(),
        entry: String::new(),
        source,
    })?;
    // As `Fmu::open` unzips a `.fmu`: what nothing loads here is checked, not written.
    let to = Target {
        root: folder,
        loaded_only: true,
        ..Target::every_entry(false)
    };
    plan.iter()
        .try_for_each(|e| extract(shown, &mut fmu, e, &position, &to, limits))
}

/// Writes one entry under `to.root`, counting what it inflates against `limits`.
fn extract<R: Read + Seek>(
    fmu: &Path,
    archive: &mut zip::ZipArchive<R>,
    entry: &Planned,
    position: &Cell<u64>,
    to: &Target,
    limits: &UnzipLimits,
) -> Result<(), ImportError> {
    let io_error = |source: io::Error| ImportError::Extract {
        path: fmu.to_path_buf(),
        entry: entry.name.clone(),
        source,
    };
    if to.loaded_only && !loaded_here(&entry.relative) {
        return Ok(());
    }
    let target = to.root.join(&entry.relative);
    if entry.is_dir {
        return fs::create_dir_all(&target).map_err(io_error);
    }
    if let Some(parent) = target.parent() {
        fs::create_dir_all(parent).map_err(io_error)?;
    }
    let in_place = to.fmus_in_place && entry.name.to_ascii_lowercase().ends_with(".fmu");
    if let (true, true, Some(file)) = (in_place, entry.stored, to.file) {
        // read where it lies: no reader of the archive's entry
        let window = Window {
            file,
            start: entry.data_start,
            len: entry.declared,
            at: 0,
        };
        return unzip_in_place(fmu, &entry.name, window, &target, limits).map_err(io_error);
    }
    let mut reader = archive
        .by_index(entry.index)
        .map_err(|e| ImportError::BadEntry {
            path: fmu.to_path_buf(),
            entry: entry.name.clone(),
            reason: format!("cannot inflate: {e}"),
        })?;
    if in_place {
        // Bounded by the declared size (checked against the limits) as it inflates.
        let mut bytes = Vec::with_capacity(entry.declared.min(1 << 26) as usize);
        inflate(fmu, entry, &mut reader, position, limits, &mut bytes)?;
        let bytes = io::Cursor::new(bytes.as_slice());
        return unzip_in_place(fmu, &entry.name, bytes, &target, limits).map_err(io_error);
    }
    // `create_new`: never through anything already there (nor a symlink, which is never made).
    let mut out = fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&target)
        .map_err(io_error)?;
    inflate(fmu, entry, &mut reader, position, limits, &mut out)
}

/// Inflates `entry` from `reader` into `out`, refusing it past its declared size or
/// [`UnzipLimits::max_ratio`].
fn inflate(
    fmu: &Path,
    entry: &Planned,
    reader: &mut impl Read,
    position: &Cell<u64>,
    limits: &UnzipLimits,
    out: &mut impl Write,
) -> Result<(), ImportError> {
    let too_large = |reason: String| ImportError::TooLarge {
        path: fmu.to_path_buf(),
        entry: entry.name.clone(),
        reason,
    };
    let mut buffer = vec![0u8; 64 * 1024];
    let mut inflated = 0u64;
    loop {
        let n = match reader.read(&mut buffer) {
            Ok(0) => break,
            Ok(n) => n,
            Err(e) if e.kind() == io::ErrorKind::Interrupted => continue,
            Err(e) => {
                return Err(ImportError::BadEntry {
                    path: fmu.to_path_buf(),
                    entry: entry.name.clone(),
                    reason: format!("cannot inflate: {e}"),
                })
            }
        };
        inflated += n as u64;
        // With the sum of the declared sizes checked in `plan`, this also bounds the total.
        if inflated > entry.declared {
            return Err(too_large(format!(
                "inflates to more than the {} bytes it declares",
                entry.declared
            )));
        }
        let consumed = position.get().saturating_sub(entry.data_start).max(1);
        if inflated > limits.ratio_floor && inflated > limits.max_ratio.saturating_mul(consumed) {
            return Err(too_large(format!(
                "inflates {inflated} bytes from {consumed} compressed bytes, more than the limit of {}:1",
                limits.max_ratio
            )));
        }
        out.write_all(&buffer[..n])
            .map_err(|source| ImportError::Extract {
                path: fmu.to_path_buf(),
                entry: entry.name.clone(),
                source,
            })?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A zip of `entries` (name, bytes), deflated.
    fn zipped(entries: &[(&str, &[u8])]) -> Vec<u8> {
        zipped_as(entries, CompressionMethod::Deflated)
    }

    /// A zip of `entries` (name, bytes), each compressed with `method`.
    fn zipped_as(entries: &[(&str, &[u8])], method: CompressionMethod) -> Vec<u8> {
        let mut zip = zip::ZipWriter::new(io::Cursor::new(Vec::new()));
        let options = zip::write::SimpleFileOptions::default().compression_method(method);
        for (name, bytes) in entries {
            zip.start_file(*name, options).expect("an entry");
            zip.write_all(bytes).expect("written");
        }
        zip.finish().expect("the zip").into_inner()
    }

    /// An SSP's `.fmu` entry is unzipped in place, as the folder of its files (one
    /// temporary folder in all); one that is not a zip, or that the importer refuses (an
    /// entry outside the FMU), is written as the file it is, for `Fmu::open` to refuse.
    #[test]
    fn an_ssps_fmus_are_unzipped_in_place() {
        let good = zipped(&[
            ("modelDescription.xml", &b"<fmiModelDescription/>"[..]),
            ("binaries/linux64/a.so", &b"\x7fELF"[..]),
        ]);
        let escaping = zipped(&[("modelDescription.xml", &b"<x/>"[..]), ("../x", &b"x"[..])]);
        // deflated `.fmu` entries are inflated into memory; stored ones, as zip tools store
        // archives, are read where they lie in the SSP (`Window`)
        for method in [CompressionMethod::Deflated, CompressionMethod::Stored] {
            let ssp = zipped_as(
                &[
                    ("SystemStructure.ssd", &b"<ssd/>"[..]),
                    ("resources/A.fmu", &good[..]),
                    ("resources/B.fmu", &b"not a zip"[..]),
                    ("resources/C.FMU", &escaping[..]),
                ],
                method,
            );
            let (dir, path, limits) = ssp_in_temp(&ssp);
            let before = unzip_folders();
            let unzipped =
                unzip_system(&path, &limits, Some("SystemStructure.ssd")).expect("unzipped");
            assert_eq!(unzip_folders() - before, 1);
            let resources = unzipped.path().join("resources");
            let read = |name: &str| fs::read(resources.join(name)).expect(name);
            assert_eq!(
                read("A.fmu/modelDescription.xml"),
                b"<fmiModelDescription/>"
            );
            assert_eq!(read("A.fmu/binaries/linux64/a.so"), b"\x7fELF");
            assert_eq!(read("B.fmu"), b"not a zip", "{method}");
            assert_eq!(read("C.FMU"), escaping, "{method}");
            assert!(!dir.path().join("x").exists());
            // as a plain archive, the `.fmu` entries stay files
            let plain = unzip_archive(&path, &limits, None).expect("unzipped");
            assert_eq!(
                fs::read(plain.path().join("resources/A.fmu")).expect("a file"),
                good
            );
        }
    }

    /// A stored `.fmu` read in place is checked entry by entry: a byte changed in its
    /// modelDescription.xml fails that entry's CRC, and the FMU is left the file it is, for
    /// `Fmu::open` to refuse naming it (the SSP's own CRC of the entry is not read).
    #[test]
    fn a_stored_fmu_read_in_place_is_checked_by_its_entries_crcs() {
        let fmu = zipped_as(
            &[("modelDescription.xml", &b"<fmiModelDescription/>"[..])],
            CompressionMethod::Stored,
        );
        let mut ssp = zipped_as(
            &[
                ("SystemStructure.ssd", &b"<ssd/>"[..]),
                ("resources/A.fmu", &fmu[..]),
            ],
            CompressionMethod::Stored,
        );
        let at = ssp
            .windows(4)
            .position(|w| w == b"Mode")
            .expect("the stored text");
        ssp[at] = b'N';
        let (_dir, path, limits) = ssp_in_temp(&ssp);
        let unzipped = unzip_system(&path, &limits, Some("SystemStructure.ssd")).expect("unzipped");
        let a = unzipped.path().join("resources/A.fmu");
        assert!(a.is_file(), "A.fmu left a file, not a folder");
        assert_eq!(fs::read(&a).expect("A.fmu").len(), fmu.len());
    }

    /// A window reads its stretch of the file and no more, and seeks within it.
    #[test]
    fn a_window_reads_its_stretch_of_the_file() {
        let dir = tempfile::tempdir().expect("a folder");
        let path = dir.path().join("bytes");
        fs::write(&path, b"0123456789").expect("written");
        let file = fs::File::open(&path).expect("open");
        let mut window = Window {
            file: &file,
            start: 2,
            len: 5,
            at: 0,
        };
        let mut text = String::new();
        window.read_to_string(&mut text).expect("read");
        assert_eq!(text, "23456");
        assert_eq!(window.seek(SeekFrom::End(-2)).expect("seek"), 3);
        text.clear();
        window.read_to_string(&mut text).expect("read");
        assert_eq!(text, "56");
        assert!(window.seek(SeekFrom::Current(-10)).is_err());
        assert_eq!(window.seek(SeekFrom::Start(9)).expect("past the end"), 9);
        assert_eq!(window.read(&mut [0; 4]).expect("read"), 0);
    }

    /// An SSP's FMU unzipped in place holds what `Fmu::open` would write of it: not
    /// `documentation/` nor other platforms' `binaries/`, whose entries are still checked
    /// (one outside the FMU under `documentation/` leaves the FMU a file, to be refused).
    #[test]
    fn an_ssps_fmus_are_unzipped_without_what_nothing_loads_here() {
        let foreign = if crate::PLATFORM == "win64" {
            "linux64"
        } else {
            "win64"
        };
        let here = format!("binaries/{}/a.so", crate::PLATFORM);
        let there = format!("binaries/{foreign}/a.dll");
        let fmu = zipped(&[
            ("modelDescription.xml", &b"<fmiModelDescription/>"[..]),
            (&here, &b"\x7fELF"[..]),
            (&there, &b"MZ"[..]),
            ("binaries/x86_64-windows/a.dll", &b"MZ"[..]),
            ("documentation/index.html", &b"<html/>"[..]),
            ("resources/table.txt", &b"1 2"[..]),
        ]);
        let escaping = zipped(&[
            ("modelDescription.xml", &b"<x/>"[..]),
            ("documentation/../../x", &b"x"[..]),
        ]);
        let ssp = zipped(&[
            ("SystemStructure.ssd", &b"<ssd/>"[..]),
            ("resources/A.fmu", &fmu[..]),
            ("resources/B.fmu", &escaping[..]),
        ]);
        let (_dir, path, limits) = ssp_in_temp(&ssp);
        let unzipped = unzip_system(&path, &limits, None).expect("unzipped");
        let a = unzipped.path().join("resources/A.fmu");
        assert_eq!(
            fs::read(a.join(&here)).expect("this platform's"),
            b"\x7fELF"
        );
        assert_eq!(
            fs::read(a.join("resources/table.txt")).expect("resources"),
            b"1 2"
        );
        for absent in [&there, "binaries/x86_64-windows", "documentation"] {
            assert!(!a.join(absent).exists(), "{absent} was written");
        }
        let b = unzipped.path().join("resources/B.fmu");
        assert_eq!(fs::read(b).expect("a file"), escaping);
    }

    /// `ssp` written to a new temporary folder (kept alive by the caller), with limits that
    /// unzip into that folder.
    fn ssp_in_temp(ssp: &[u8]) -> (TempDir, PathBuf, UnzipLimits) {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("s.ssp");
        fs::write(&path, ssp).expect("the ssp");
        let limits = UnzipLimits {
            temp_root: Some(dir.path().to_path_buf()),
            ..UnzipLimits::default()
        };
        (dir, path, limits)
    }

    #[test]
    fn only_a_writable_tmpfs_that_runs_binaries_and_has_twice_the_room_holds_an_archive() {
        let memory = FileSystem {
            memory: true,
            executable: true,
            writable: true,
            free: 64 << 20,
        };
        assert!(memory.holds(32 << 20));
        assert!(!memory.holds((32 << 20) + 1), "less than twice the room");
        let noexec = FileSystem {
            executable: false,
            ..memory
        };
        assert!(
            !noexec.holds(1),
            "Docker's /dev/shm: no library loads from it"
        );
        let disk = FileSystem {
            memory: false,
            ..memory
        };
        assert!(!disk.holds(1));
        let read_only = FileSystem {
            writable: false,
            ..memory
        };
        assert!(!read_only.holds(1));
    }

    #[test]
    fn entry_paths() {
        assert_eq!(
            safe_path("binaries/linux64/A.so").as_deref(),
            Ok(Path::new("binaries/linux64/A.so"))
        );
        assert_eq!(safe_path("./a//b/").as_deref(), Ok(Path::new("a/b")));
        for bad in [
            "/etc/passwd",
            "../x",
            "a/../../x",
            "a/..",
            "C:/x",
            "c:x",
            "a\\b",
            "a\0b",
            "a\nb",
            "",
        ] {
            assert!(safe_path(bad).is_err(), "{bad:?}");
        }
    }
}
