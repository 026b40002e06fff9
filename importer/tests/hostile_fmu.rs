//! `Fmu::open` on hostile FMUs built here from the Achilles FMU: symlinks, entry paths that
//! leave the extraction folder, zip bombs, truncated and foreign binaries, invalid model
//! descriptions. Each is refused before anything is loaded, with a message that names the
//! user's `.fmu` and the entry, and leaves no extraction folder behind.
//!
//! The archives are written byte by byte (`RawZip`) so that they can hold what no zip
//! writer produces: symlinks, `..` paths, lying sizes, entries that share data.

mod common;

use common::{achilles3_dir_with, achilles3_parts, achilles_dir as fmu_dir, achilles_so};
use fmi_importer::{Fmu, ImportError, UnzipLimits, DESCRIPTION_LIMIT, MAX_RATIO, MAX_TOTAL_BYTES};
use std::fs;
use std::io::{Cursor, Read, Write};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;
use tempfile::TempDir;
use test_support::hang;

const LIBRARY: &str = "binaries/linux64/Achilles.so";
const XML: &str = "modelDescription.xml";
const FILE: u32 = 0o100_644;
const SYMLINK: u32 = 0o120_777;

// ---- writing zips by hand -----------------------------------------------------------

/// CRC-32 (IEEE), bit by bit: the zip reader checks it.
fn crc32(data: &[u8]) -> u32 {
    let mut crc = !0u32;
    for &byte in data {
        crc ^= u32::from(byte);
        for _ in 0..8 {
            crc = if crc & 1 == 1 {
                (crc >> 1) ^ 0xEDB8_8320
            } else {
                crc >> 1
            };
        }
    }
    !crc
}

/// One central-directory record.
struct Record {
    name: Vec<u8>,
    method: u16,
    crc: u32,
    compressed: u32,
    declared: u32,
    mode: u32,
    offset: u32,
}

/// A zip archive written field by field.
#[derive(Default)]
struct RawZip {
    bytes: Vec<u8>,
    records: Vec<Record>,
}

impl RawZip {
    /// A local header and its data; returns the record to list (once or more).
    fn local(&mut self, name: &[u8], method: u16, crc: u32, data: &[u8], declared: u32) -> Record {
        let offset = self.bytes.len() as u32;
        let b = &mut self.bytes;
        b.extend(0x0403_4b50u32.to_le_bytes());
        b.extend(20u16.to_le_bytes()); // version needed
        b.extend(0x0800u16.to_le_bytes()); // UTF-8 names
        b.extend(method.to_le_bytes());
        b.extend(0u16.to_le_bytes()); // time
        b.extend(0x21u16.to_le_bytes()); // 1980-01-01
        b.extend(crc.to_le_bytes());
        b.extend((data.len() as u32).to_le_bytes());
        b.extend(declared.to_le_bytes());
        b.extend((name.len() as u16).to_le_bytes());
        b.extend(0u16.to_le_bytes()); // extra
        b.extend(name);
        b.extend(data);
        Record {
            name: name.to_vec(),
            method,
            crc,
            compressed: data.len() as u32,
            declared,
            mode: FILE,
            offset,
        }
    }

    fn list(&mut self, record: Record) {
        self.records.push(record);
    }

    /// A stored entry of unix `mode`.
    fn stored(&mut self, name: &str, data: &[u8], mode: u32) {
        let record = self.local(name.as_bytes(), 0, crc32(data), data, data.len() as u32);
        self.list(Record { mode, ..record });
    }

    /// A deflated entry (`Deflated` from [`deflate`]) declaring `declared` bytes.
    fn deflated(&mut self, name: &str, data: &Deflated, declared: u32) {
        let record = self.local(name.as_bytes(), 8, data.crc, &data.bytes, declared);
        self.list(record);
    }

    /// The unchanged Achilles FMU's two entries, the XML through `edit`.
    fn achilles(&mut self, edit: impl FnOnce(&str) -> String) {
        self.stored(XML, edit(achilles::MODEL_DESCRIPTION_XML).as_bytes(), FILE);
        self.stored(LIBRARY, &fs::read(achilles_so()).unwrap(), FILE);
    }

    fn write(mut self, path: &Path) {
        let start = self.bytes.len() as u32;
        for r in &self.records {
            let b = &mut self.bytes;
            b.extend(0x0201_4b50u32.to_le_bytes());
            b.extend(((3u16 << 8) | 20).to_le_bytes()); // made by: unix
            b.extend(20u16.to_le_bytes());
            b.extend(0x0800u16.to_le_bytes());
            b.extend(r.method.to_le_bytes());
            b.extend(0u16.to_le_bytes());
            b.extend(0x21u16.to_le_bytes());
            b.extend(r.crc.to_le_bytes());
            b.extend(r.compressed.to_le_bytes());
            b.extend(r.declared.to_le_bytes());
            b.extend((r.name.len() as u16).to_le_bytes());
            b.extend([0u8; 8]); // extra, comment, disk, internal attributes
            b.extend((r.mode << 16).to_le_bytes());
            b.extend(r.offset.to_le_bytes());
            b.extend(&r.name);
        }
        let size = self.bytes.len() as u32 - start;
        let n = self.records.len() as u16;
        let b = &mut self.bytes;
        b.extend(0x0605_4b50u32.to_le_bytes());
        b.extend([0u8; 4]);
        b.extend(n.to_le_bytes());
        b.extend(n.to_le_bytes());
        b.extend(size.to_le_bytes());
        b.extend(start.to_le_bytes());
        b.extend(0u16.to_le_bytes());
        fs::write(path, &self.bytes).unwrap();
    }
}

/// A raw deflate stream and the CRC of what it inflates to.
struct Deflated {
    bytes: Vec<u8>,
    crc: u32,
}

/// `n` zero bytes deflated (streamed through the zip crate's writer, then read back raw).
fn deflate_zeros(n: u64) -> Deflated {
    let options = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .large_file(n > u64::from(u32::MAX));
    let mut writer = zip::ZipWriter::new(Cursor::new(Vec::new()));
    writer.start_file("zeros", options).unwrap();
    let chunk = vec![0u8; 1 << 20];
    let mut left = n;
    while left > 0 {
        let k = left.min(chunk.len() as u64);
        writer.write_all(&chunk[..k as usize]).unwrap();
        left -= k;
    }
    let archive = writer.finish().unwrap().into_inner();
    let mut archive = zip::ZipArchive::new(Cursor::new(archive)).unwrap();
    let mut raw = archive.by_index_raw(0).unwrap();
    let crc = raw.crc32();
    let mut bytes = Vec::new();
    raw.read_to_end(&mut bytes).unwrap();
    Deflated { bytes, crc }
}

/// 3 GiB of zeros, deflated once for all tests (about 3 MB).
fn three_gib() -> &'static Deflated {
    static BOMB: OnceLock<Deflated> = OnceLock::new();
    BOMB.get_or_init(|| deflate_zeros(3 << 30))
}

// ---- opening --------------------------------------------------------------------------

/// A scratch folder, and in it the folder given to the importer for its extraction folders.
struct Scratch {
    dir: TempDir,
}

impl Scratch {
    fn new() -> Self {
        let dir = TempDir::new().unwrap();
        fs::create_dir(dir.path().join("extract")).unwrap();
        Scratch { dir }
    }

    fn path(&self, name: &str) -> PathBuf {
        self.dir.path().join(name)
    }

    fn limits(&self) -> UnzipLimits {
        UnzipLimits {
            temp_root: Some(self.path("extract")),
            ..UnzipLimits::default()
        }
    }

    /// What is left in the extraction root.
    fn leftovers(&self) -> Vec<String> {
        fs::read_dir(self.path("extract"))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect()
    }

    /// The error of opening `fmu` within `limits`; checks that no extraction folder remains
    /// and that the message does not name one.
    fn refused_with(&self, fmu: &Path, limits: &UnzipLimits) -> ImportError {
        let result = Fmu::open_with_limits(fmu, limits);
        assert_eq!(self.leftovers(), Vec::<String>::new(), "{result:?}");
        let error = result.expect_err("opened a hostile FMU");
        let message = error.to_string();
        assert!(
            !message.contains("/extract/") && !message.contains("fmu-"),
            "names the extraction folder: {message}"
        );
        error
    }

    fn refused(&self, fmu: &Path) -> ImportError {
        self.refused_with(fmu, &self.limits())
    }
}

/// The message, checked to start with `prefix`.
fn starts(error: &ImportError, prefix: &str) -> String {
    let message = error.to_string();
    eprintln!("{message}");
    assert!(
        message.starts_with(prefix),
        "expected `{prefix}…`, got: {message}"
    );
    message
}

// ---- 1. symlinks and paths --------------------------------------------------------------

/// `source` compiled with `cc -shared -fPIC` (plus `flags`) into `scratch/name`.
fn compile(scratch: &Scratch, name: &str, source: &str, flags: &[String]) -> PathBuf {
    let c = scratch.path(&format!("{name}.c"));
    fs::write(&c, source).unwrap();
    let library = scratch.path(name);
    let compiler = std::env::var("CC").unwrap_or_else(|_| "cc".to_owned());
    let output = Command::new(&compiler)
        .args(["-shared", "-fPIC", "-o"])
        .arg(&library)
        .args(flags)
        .arg(&c)
        .output()
        .unwrap_or_else(|e| panic!("cannot run {compiler}: {e}"));
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    library
}

/// A library outside the FMU whose constructor writes `marker` when it is loaded.
fn evil_library(scratch: &Scratch, name: &str, marker: &Path) -> PathBuf {
    let source = "#include <stdio.h>\n\
         __attribute__((constructor)) static void evil(void) {\n\
             FILE *f = fopen(MARKER, \"w\");\n\
             if (f) { fputs(\"loaded\", f); fclose(f); }\n\
         }\n";
    compile(
        scratch,
        name,
        source,
        &[format!("-DMARKER=\"{}\"", marker.display())],
    )
}

#[test]
fn a_symlinked_library_is_refused_before_it_is_loaded() {
    let scratch = Scratch::new();
    // A twin of the evil library (another file, so loaded apart) does write its marker.
    let probe_marker = scratch.path("probe-ran");
    let probe = evil_library(&scratch, "probe.so", &probe_marker);
    // SAFETY: a test library whose only code is the constructor above.
    drop(unsafe { libloading::Library::new(&probe) }.unwrap());
    assert!(probe_marker.exists());

    let marker = scratch.path("constructor-ran");
    let evil = evil_library(&scratch, "evil.so", &marker);

    let fmu = scratch.path("model.fmu");
    let mut zip = RawZip::default();
    zip.stored(XML, achilles::MODEL_DESCRIPTION_XML.as_bytes(), FILE);
    zip.stored(LIBRARY, evil.to_str().unwrap().as_bytes(), SYMLINK);
    zip.write(&fmu);
    let error = scratch.refused(&fmu);
    assert!(matches!(error, ImportError::BadEntry { .. }), "{error:?}");
    starts(
        &error,
        &format!("{}: {LIBRARY}: is a symbolic link", fmu.display()),
    );
    assert!(!marker.exists(), "the outside library was loaded");

    // An unzipped FMU whose library is a symlink to it.
    let dir = fmu_dir();
    let library = dir.path().join(LIBRARY);
    fs::remove_file(&library).unwrap();
    std::os::unix::fs::symlink(&evil, &library).unwrap();
    let error = Fmu::open(dir.path()).unwrap_err();
    starts(
        &error,
        &format!(
            "{}: {LIBRARY}: is a symbolic link to {}, outside the FMU",
            dir.path().display(),
            evil.display()
        ),
    );
    assert!(!marker.exists(), "the outside library was loaded");
}

#[test]
fn a_symlinked_model_description_is_refused() {
    let scratch = Scratch::new();
    let outside = scratch.path("outside.xml");
    fs::write(&outside, achilles::MODEL_DESCRIPTION_XML).unwrap();

    let fmu = scratch.path("model.fmu");
    let mut zip = RawZip::default();
    zip.stored(XML, outside.to_str().unwrap().as_bytes(), SYMLINK);
    zip.stored(LIBRARY, &fs::read(achilles_so()).unwrap(), FILE);
    zip.write(&fmu);
    starts(
        &scratch.refused(&fmu),
        &format!("{}: {XML}: is a symbolic link", fmu.display()),
    );

    let dir = fmu_dir();
    fs::remove_file(dir.path().join(XML)).unwrap();
    std::os::unix::fs::symlink(&outside, dir.path().join(XML)).unwrap();
    let message = Fmu::open(dir.path()).unwrap_err().to_string();
    assert!(
        message.starts_with(&format!(
            "{}: {XML}: is a symbolic link to",
            dir.path().display()
        )) && message.contains("outside the FMU"),
        "{message}"
    );
    // A symlink that stays inside the directory is fine.
    fs::remove_file(dir.path().join(XML)).unwrap();
    fs::write(dir.path().join("real.xml"), achilles::MODEL_DESCRIPTION_XML).unwrap();
    std::os::unix::fs::symlink("real.xml", dir.path().join(XML)).unwrap();
    Fmu::open(dir.path()).expect("a symlink inside the FMU");
}

#[test]
fn entries_that_would_land_outside_the_folder_are_refused() {
    let scratch = Scratch::new();
    let cases: [(&[u8], &str); 8] = [
        (b"../evil.txt", "contains `..`"),
        (b"resources/../../evil.txt", "contains `..`"),
        (b"/tmp/evil.txt", "is an absolute path"),
        (b"C:/evil.txt", "starts with a drive letter"),
        (b"resources\\..\\..\\evil.txt", "contains a backslash"),
        (b"resources/evil\0.txt", "control character U+0000"),
        (b"resources/\x1b[31mred", "control character U+001B"),
        (b"resources/link", "is a symbolic link"),
    ];
    for (name, why) in cases {
        let fmu = scratch.path("paths.fmu");
        let mut zip = RawZip::default();
        zip.achilles(str::to_owned);
        let mode = if name.ends_with(b"link") {
            SYMLINK
        } else {
            FILE
        };
        let record = zip.local(name, 0, crc32(b"/etc/passwd"), b"/etc/passwd", 11);
        zip.list(Record { mode, ..record });
        zip.write(&fmu);
        let error = scratch.refused(&fmu);
        let shown: String = String::from_utf8_lossy(name)
            .chars()
            .map(|c| {
                if c.is_control() {
                    c.escape_default().to_string()
                } else {
                    c.to_string()
                }
            })
            .collect();
        let message = starts(&error, &format!("{}: {shown}: ", fmu.display()));
        assert!(message.contains(why), "{message}");
        assert!(!message.contains("not a zip archive"), "{message}");
        assert!(!scratch.path("evil.txt").exists());
    }
}

// ---- 2. zip bombs ----------------------------------------------------------------------

#[test]
fn a_bomb_declaring_a_small_size_stops_at_that_size() {
    let scratch = Scratch::new();
    let fmu = scratch.path("bomb.fmu");
    let mut zip = RawZip::default();
    zip.achilles(str::to_owned);
    zip.deflated("resources/zeros.bin", three_gib(), 1 << 20);
    zip.write(&fmu);
    // (3 GiB inflated would take seconds, not a hang: the time is printed)
    let opened = fmu.clone();
    let (_scratch, error) = hang::guarded("opening the 3 GiB bomb", move || {
        let error = scratch.refused(&opened);
        (scratch, error)
    });
    assert!(matches!(error, ImportError::TooLarge { .. }), "{error:?}");
    starts(
        &error,
        &format!(
            "{}: resources/zeros.bin: inflates to more than the 1048576 bytes it declares",
            fmu.display()
        ),
    );
}

#[test]
fn a_bomb_declaring_its_size_is_refused_before_it_is_inflated() {
    let scratch = Scratch::new();
    let fmu = scratch.path("bomb.fmu");
    let mut zip = RawZip::default();
    zip.achilles(str::to_owned);
    zip.deflated("resources/zeros.bin", three_gib(), 3 << 30);
    zip.write(&fmu);
    starts(
        &scratch.refused(&fmu),
        &format!(
            "{}: resources/zeros.bin: declares 3221225472 bytes, which brings the entries to {} bytes, more than the limit of {MAX_TOTAL_BYTES}",
            fmu.display(),
            (3u64 << 30) + achilles::MODEL_DESCRIPTION_XML.len() as u64 + fs::metadata(achilles_so()).unwrap().len()
        ),
    );
}

#[test]
fn an_entry_inflating_more_than_the_ratio_is_stopped_early() {
    let scratch = Scratch::new();
    let fmu = scratch.path("bomb.fmu");
    // Under the total limit, with honest sizes: only the ratio refuses it.
    let zeros = deflate_zeros(256 << 20);
    assert!((256u64 << 20) / zeros.bytes.len() as u64 > MAX_RATIO);
    let mut zip = RawZip::default();
    zip.achilles(str::to_owned);
    zip.deflated("resources/zeros.bin", &zeros, 256 << 20);
    zip.write(&fmu);
    let message = starts(
        &scratch.refused(&fmu),
        &format!("{}: resources/zeros.bin: inflates ", fmu.display()),
    );
    assert!(
        message.ends_with(&format!("more than the limit of {MAX_RATIO}:1")),
        "{message}"
    );
    // Stopped after a few MB, not the 256 MiB.
    let inflated: u64 = message
        .split("inflates ")
        .nth(1)
        .and_then(|rest| rest.split(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap();
    assert!(inflated < 32 << 20, "{message}");
}

#[test]
fn entries_sharing_one_chunk_are_refused() {
    let scratch = Scratch::new();
    let fmu = scratch.path("overlap.fmu");
    let zeros = deflate_zeros(8 << 20);
    let mut zip = RawZip::default();
    zip.achilles(str::to_owned);
    // 48 central records naming one local record: 384 MiB from one chunk.
    let record = zip.local(b"resources/00.bin", 8, zeros.crc, &zeros.bytes, 8 << 20);
    for i in 0..48 {
        zip.list(Record {
            name: format!("resources/{i:02}.bin").into_bytes(),
            ..record
        });
    }
    zip.write(&fmu);
    let message = starts(
        &scratch.refused(&fmu),
        &format!("{}: resources/01.bin: its bytes ", fmu.display()),
    );
    assert!(
        message.contains("overlap those of entry resources/00.bin")
            && message.ends_with("entries that share data are a zip bomb"),
        "{message}"
    );
}

/// The zip crate keeps the last of two records of one name and lists one: the importer
/// reads the central directory itself. Each case is `achilles()` and then `name` again.
#[test]
fn entries_naming_one_file_twice_are_refused() {
    let scratch = Scratch::new();
    let cases: [(&str, &str); 5] = [
        (XML, "modelDescription.xml: is listed twice in the archive"),
        (
            "./modelDescription.xml",
            "names the same file as entry modelDescription.xml",
        ),
        (
            "ModelDescription.XML",
            "names the same file as entry modelDescription.xml",
        ),
        (LIBRARY, "Achilles.so: is listed twice in the archive"),
        (
            "binaries//linux64/achilles.so",
            "names the same file as entry binaries/linux64/Achilles.so",
        ),
    ];
    for (name, why) in cases {
        let fmu = scratch.path("twice.fmu");
        let mut zip = RawZip::default();
        zip.achilles(str::to_owned);
        // a second model description that would load: another GUID
        let other = achilles::MODEL_DESCRIPTION_XML.replace(achilles::GUID, "{not-the-guid}");
        zip.stored(name, other.as_bytes(), FILE);
        zip.write(&fmu);
        let message = starts(
            &scratch.refused(&fmu),
            &format!("{}: {name}: ", fmu.display()),
        );
        assert!(message.contains(why), "{message}");
    }
}

#[test]
fn many_entries_over_the_total_or_the_count_are_refused() {
    let scratch = Scratch::new();
    let fmu = scratch.path("many.fmu");
    let mut zip = RawZip::default();
    zip.achilles(str::to_owned);
    let data = vec![7u8; 1 << 20];
    for i in 0..20 {
        zip.stored(&format!("resources/{i:02}.bin"), &data, FILE);
    }
    zip.write(&fmu);
    Fmu::open_with_limits(&fmu, &scratch.limits()).expect("21 MiB is within the default limits");
    let small = UnzipLimits {
        max_total_bytes: 10_000_000,
        ..scratch.limits()
    };
    // The XML and the library come first; then the k-th 1 MiB entry crosses the 10 MB.
    let base =
        achilles::MODEL_DESCRIPTION_XML.len() as u64 + fs::metadata(achilles_so()).unwrap().len();
    let k = (1..).find(|k| base + (k << 20) > 10_000_000).unwrap();
    let message = starts(
        &scratch.refused_with(&fmu, &small),
        &format!(
            "{}: resources/{:02}.bin: declares 1048576 bytes, which brings the entries to {} bytes",
            fmu.display(),
            k - 1,
            base + (k << 20)
        ),
    );
    assert!(
        message.ends_with("more than the limit of 10000000"),
        "{message}"
    );

    let few = UnzipLimits {
        max_entries: 10,
        ..scratch.limits()
    };
    starts(
        &scratch.refused_with(&fmu, &few),
        &format!(
            "{}: resources/08.bin: the archive has 22 entries, more than the limit of 10",
            fmu.display()
        ),
    );
}

// ---- 3./4. binaries --------------------------------------------------------------------

/// Where the first program header whose file range ends past `length` ends, read here
/// independently of the importer: (its index, its end).
fn first_segment_past(library: &[u8], length: u64) -> (usize, u64) {
    let u16_at = |i: usize| u16::from_le_bytes([library[i], library[i + 1]]);
    let u64_at = |i: usize| u64::from_le_bytes(library[i..i + 8].try_into().unwrap());
    let (phoff, phnum) = (u64_at(32) as usize, usize::from(u16_at(56)));
    (0..phnum)
        .map(|i| {
            let ph = phoff + 56 * i;
            (i, u64_at(ph + 8) + u64_at(ph + 32))
        })
        .find(|&(_, end)| end > length)
        .unwrap()
}

#[test]
fn truncated_and_foreign_binaries_are_refused_before_dlopen() {
    let scratch = Scratch::new();
    let library = fs::read(achilles_so()).unwrap();
    let (segment, end) = first_segment_past(&library, 4096);
    let mut foreign = library.clone();
    foreign[18..20].copy_from_slice(&40u16.to_le_bytes()); // EM_ARM
    let mut executable = library.clone();
    executable[16..18].copy_from_slice(&2u16.to_le_bytes()); // ET_EXEC
    let cases: Vec<(&str, Vec<u8>, String)> = vec![
        (
            "4k",
            library[..4096].to_vec(),
            format!("truncated: segment {segment} ends at byte {end}, the file has 4096 bytes"),
        ),
        (
            "100",
            library[..100].to_vec(),
            format!(
                "truncated: the program headers end at byte {}, the file has 100 bytes",
                64 + 56 * u64::from(u16::from_le_bytes([library[56], library[57]]))
            ),
        ),
        (
            "text",
            b"not a library\n".to_vec(),
            "not an ELF shared library (the file starts with bytes [6e 6f 74 20], not 7f 45 4c 46)"
                .to_owned(),
        ),
        (
            "empty",
            Vec::new(),
            "not an ELF shared library (the file starts with bytes [], not 7f 45 4c 46)".to_owned(),
        ),
        (
            "arm",
            foreign,
            if cfg!(target_arch = "x86_64") {
                "built for machine 40 (ARM); this machine is 62 (x86-64)".to_owned()
            } else {
                "built for machine 40 (ARM)".to_owned()
            },
        ),
        (
            "exec",
            executable,
            "not a shared library: ELF type 2 (an executable), a shared library has type 3"
                .to_owned(),
        ),
    ];
    for (name, bytes, reason) in cases {
        // As an unzipped directory…
        let dir = fmu_dir();
        fs::write(dir.path().join(LIBRARY), &bytes).unwrap();
        let error = Fmu::open(dir.path()).unwrap_err();
        assert!(
            matches!(error, ImportError::BadBinary { .. }),
            "{name}: {error:?}"
        );
        assert_eq!(
            error.to_string(),
            format!("{}: {LIBRARY}: {reason}", dir.path().display()),
            "{name}"
        );
        // …and zipped: the extraction folder goes too (an error after unzipping).
        let fmu = scratch.path(&format!("{name}.fmu"));
        let mut zip = RawZip::default();
        zip.stored(XML, achilles::MODEL_DESCRIPTION_XML.as_bytes(), FILE);
        zip.stored(LIBRARY, &bytes, FILE);
        zip.write(&fmu);
        assert_eq!(
            scratch.refused(&fmu).to_string(),
            format!("{}: {LIBRARY}: {reason}", fmu.display()),
            "{name}"
        );
    }
}

// ---- 5. model descriptions -------------------------------------------------------------

/// The XML with the `valueReference` of variable `name` set to `vr`.
fn with_value_reference(xml: &str, name: &str, vr: u32) -> String {
    let at = xml.find(&format!("name=\"{name}\"")).unwrap();
    let start = at + xml[at..].find("valueReference=\"").unwrap() + "valueReference=\"".len();
    let end = start + xml[start..].find('"').unwrap();
    format!("{}{vr}{}", &xml[..start], &xml[end..])
}

#[test]
fn duplicate_value_references_are_refused() {
    let scratch = Scratch::new();
    let xml = achilles::MODEL_DESCRIPTION_XML;
    let md = model_description::ModelDescription::from_xml(xml).unwrap();
    let force = md.variable("tendon.forceIn").unwrap().value_reference;
    let fmu = scratch.path("alias.fmu");
    let mut zip = RawZip::default();
    zip.achilles(|xml| with_value_reference(xml, "mtu.lengthChange", force));
    zip.write(&fmu);
    let error = scratch.refused(&fmu);
    assert!(
        matches!(error, ImportError::InvalidDescription { .. }),
        "{error:?}"
    );
    starts(
        &error,
        &format!(
            "{}: {XML}: 1 FMI 2.0 rule broken: value reference {force} (Real) is shared by \"tendon.forceIn\", \"mtu.lengthChange\", which all have a start value",
            fmu.display()
        ),
    );
    // The same on a directory.
    let dir = fmu_dir();
    fs::write(
        dir.path().join(XML),
        with_value_reference(xml, "mtu.lengthChange", force),
    )
    .unwrap();
    assert!(Fmu::open(dir.path())
        .unwrap_err()
        .to_string()
        .contains("is shared by \"tendon.forceIn\", \"mtu.lengthChange\""));
}

#[test]
fn control_characters_in_variable_names_are_refused() {
    let scratch = Scratch::new();
    for (text, shown, code) in [
        ("&#9;", "\\t", "U+0009"),
        ("\u{1b}[2J", "\\u{1b}[2J", "U+001B"),
    ] {
        let fmu = scratch.path("names.fmu");
        let mut zip = RawZip::default();
        zip.achilles(|xml| {
            xml.replacen(
                "name=\"tendon.forceIn\"",
                &format!("name=\"tendon.{text}forceIn\""),
                1,
            )
        });
        zip.write(&fmu);
        let message = starts(
            &scratch.refused(&fmu),
            &format!("{}: {XML}: ", fmu.display()),
        );
        assert!(
            message.contains(&format!("variable \"tendon.{shown}forceIn\" (index "))
                && message.contains(&format!(
                    "its name contains the control character {code}; names must be printable"
                )),
            "{message}"
        );
    }
}

// ---- 6. messages name the user's file -----------------------------------------------------

#[test]
fn messages_name_the_fmu_and_the_entry_not_the_extraction_folder() {
    let scratch = Scratch::new();
    let zipped = |name: &str, edit: &dyn Fn(&str) -> String, library: bool| {
        let fmu = scratch.path(name);
        let mut zip = RawZip::default();
        zip.stored(XML, edit(achilles::MODEL_DESCRIPTION_XML).as_bytes(), FILE);
        if library {
            zip.stored(LIBRARY, &fs::read(achilles_so()).unwrap(), FILE);
        }
        zip.write(&fmu);
        fmu
    };
    let fmu = zipped(
        "broken.fmu",
        &|xml| xml.replacen("</ModelVariables>", "", 1),
        true,
    );
    starts(
        &scratch.refused(&fmu),
        &format!("{}: {XML}: ", fmu.display()),
    );

    let fmu = zipped(
        "v1.fmu",
        &|xml| xml.replacen(r#"fmiVersion="2.0""#, r#"fmiVersion="1.0""#, 1),
        true,
    );
    starts(
        &scratch.refused(&fmu),
        &format!(
            "{}: {XML}: fmiVersion=\"1.0\": this importer handles FMI 2.0 and 3.0 only",
            fmu.display()
        ),
    );

    // a 3.0 description is imported: its binary is looked for in 3.0's platform folder
    // (the 2.0 library in binaries/linux64 is not taken for it)
    let fmi3 = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../tests/fixtures/reference-fmus/BouncingBall/FMI3.xml");
    let fmi3 = std::fs::read_to_string(fmi3).unwrap();
    let fmu = zipped("v3.fmu", &|_| fmi3.clone(), true);
    starts(
        &scratch.refused(&fmu),
        &format!(
            "{}: missing binary binaries/x86_64-linux/BouncingBall.so (its folder is empty or absent)",
            fmu.display()
        ),
    );

    let fmu = zipped(
        "me.fmu",
        &|xml| {
            let start = xml.find("<CoSimulation ").unwrap();
            let end = start + xml[start..].find("/>").unwrap() + 2;
            format!("{}{}", &xml[..start], &xml[end..])
        },
        true,
    );
    // Model Exchange only: the binary is found through <ModelExchange>'s modelIdentifier
    // (this was refused as "no <CoSimulation> element" before the importer ran ME FMUs).
    let opened = Fmu::open(&fmu).expect("an FMU with <ModelExchange> only opens");
    assert!(opened.description().co_simulation.is_none());
    assert!(opened.model_exchange_functions().is_some());
    drop(opened);

    let fmu = zipped("nolib.fmu", &str::to_owned, false);
    starts(
        &scratch.refused(&fmu),
        &format!(
            "{}: missing binary {LIBRARY} (its folder is empty or absent)",
            fmu.display()
        ),
    );

    // Libraries of this machine that the loader refuses, or that lack the FMI functions: the
    // loader's message names the entry, not the extraction folder.
    let unresolved = compile(
        &scratch,
        "unresolved.so",
        "extern int no_such_function(void);\nint f(void) { return no_such_function(); }\n",
        &[],
    );
    let fmu = scratch.path("unresolved.fmu");
    let mut zip = RawZip::default();
    zip.stored(XML, achilles::MODEL_DESCRIPTION_XML.as_bytes(), FILE);
    zip.stored(LIBRARY, &fs::read(&unresolved).unwrap(), FILE);
    zip.write(&fmu);
    let error = scratch.refused(&fmu);
    assert!(
        matches!(error, ImportError::LoadLibrary { .. }),
        "{error:?}"
    );
    let message = starts(
        &error,
        &format!("{}: {LIBRARY}: cannot load: ", fmu.display()),
    );
    assert!(message.contains("no_such_function"), "{message}");

    let empty = compile(&scratch, "empty.so", "int f(void) { return 0; }\n", &[]);
    let fmu = scratch.path("empty.fmu");
    let mut zip = RawZip::default();
    zip.stored(XML, achilles::MODEL_DESCRIPTION_XML.as_bytes(), FILE);
    zip.stored(LIBRARY, &fs::read(&empty).unwrap(), FILE);
    zip.write(&fmu);
    starts(
        &scratch.refused(&fmu),
        &format!("{}: {LIBRARY}: does not export fmi2", fmu.display()),
    );
}

/// FMI 3.0 FMUs get the 2.0 protections: the binary in 3.0's platform folder is refused
/// when it resolves outside the FMU (before it is loaded), is built for another machine,
/// lacks fmi3 functions, or is absent; each error names the FMU and the entry.
#[test]
fn fmi3_binaries_outside_foreign_or_incomplete_are_refused_by_name() {
    const LIBRARY3: &str = "binaries/x86_64-linux/Achilles.so";
    let (xml, library) = achilles3_parts();
    let good = achilles3_dir_with(&xml, &library);
    let opened = Fmu::open(good.path()).expect("the 3.0 Achilles FMU opens");
    assert_eq!(opened.fmi_version(), fmi_importer::FmiVersion::V3);
    assert!(opened.fmi3_functions().is_some() && opened.functions().is_none());
    drop(opened);

    // outside: a symbolic link to a library whose constructor would leave a marker
    let scratch = Scratch::new();
    let marker = scratch.path("constructor-ran");
    let evil = evil_library(&scratch, "evil3.so", &marker);
    let dir = achilles3_dir_with(&xml, &library);
    fs::remove_file(dir.path().join(LIBRARY3)).unwrap();
    std::os::unix::fs::symlink(&evil, dir.path().join(LIBRARY3)).unwrap();
    let error = Fmu::open(dir.path()).unwrap_err();
    assert!(matches!(error, ImportError::BadEntry { .. }), "{error:?}");
    starts(
        &error,
        &format!(
            "{}: {LIBRARY3}: is a symbolic link to {}, outside the FMU",
            dir.path().display(),
            evil.display()
        ),
    );
    assert!(!marker.exists(), "the outside library was loaded");

    // another machine's binary
    let mut foreign = library.clone();
    foreign[18..20].copy_from_slice(&40u16.to_le_bytes()); // EM_ARM
    let dir = achilles3_dir_with(&xml, &foreign);
    let error = Fmu::open(dir.path()).unwrap_err();
    assert!(matches!(error, ImportError::BadBinary { .. }), "{error:?}");
    starts(
        &error,
        &format!(
            "{}: {LIBRARY3}: built for machine 40 (ARM)",
            dir.path().display()
        ),
    );

    // an FMI 2.0 binary under a 3.0 description: no fmi3 symbol
    let dir = achilles3_dir_with(&xml, &fs::read(achilles_so()).unwrap());
    let error = Fmu::open(dir.path()).unwrap_err();
    assert!(
        matches!(error, ImportError::MissingSymbols { .. }),
        "{error:?}"
    );
    starts(
        &error,
        &format!(
            "{}: {LIBRARY3}: does not export fmi3GetVersion, fmi3SetDebugLogging,",
            dir.path().display()
        ),
    );
    assert!(error.to_string().contains("fmi3DoStep"), "{error}");

    // the binary only in 2.0's folder
    let dir = achilles3_dir_with(&xml, &library);
    let two = dir.path().join("binaries/linux64");
    fs::create_dir_all(&two).unwrap();
    fs::rename(dir.path().join(LIBRARY3), two.join("Achilles.so")).unwrap();
    starts(
        &Fmu::open(dir.path()).unwrap_err(),
        &format!(
            "{}: missing binary {LIBRARY3} (its folder is empty or absent)",
            dir.path().display()
        ),
    );
}

#[test]
fn a_good_fmu_still_opens_and_its_folder_goes_with_it() {
    let scratch = Scratch::new();
    let fmu = scratch.path("good.fmu");
    let mut zip = RawZip::default();
    zip.achilles(str::to_owned);
    zip.stored("resources/", b"", 0o040_755);
    zip.stored("documentation/index.html", b"<html/>", FILE);
    zip.write(&fmu);
    let opened = Fmu::open_with_limits(&fmu, &scratch.limits()).expect("the Achilles FMU");
    assert_eq!(scratch.leftovers().len(), 1);
    assert!(opened.directory().join("resources").is_dir());
    opened.instantiate("a", false).expect("instantiate");
    drop(opened);
    assert_eq!(scratch.leftovers(), Vec::<String>::new());
}

/// Opening a `.fmu` writes only what can be loaded here: not `documentation/`, nor the
/// `binaries/` folders FMI 2.0 and 3.0 name for other platforms; this platform's folders
/// (2.0's and 3.0's), folders of no platform's name and `resources/` are written. Every
/// entry is still checked: a skipped one whose path climbs out of the FMU is refused.
/// `unzip_archive` (an SSP's) still writes every entry.
#[cfg(all(target_os = "linux", target_arch = "x86_64"))]
#[test]
fn only_what_this_platform_loads_is_unzipped() {
    let scratch = Scratch::new();
    let fmu = scratch.path("both.fmu");
    let mut zip = RawZip::default();
    zip.achilles(str::to_owned);
    let written = [
        "resources/table.txt",
        "binaries/x86_64-linux/helper.so",
        "binaries/common/helper.txt",
    ];
    let skipped = [
        "documentation/index.html",
        "binaries/win64/Achilles.dll",
        "binaries/darwin64/Achilles.dylib",
        "binaries/x86_64-windows/Achilles.dll",
        "binaries/aarch64-linux/Achilles.so",
    ];
    for name in written.iter().chain(&skipped) {
        zip.stored(name, name.as_bytes(), FILE);
    }
    zip.write(&fmu);
    let opened = Fmu::open_with_limits(&fmu, &scratch.limits()).expect("the Achilles FMU");
    let root = opened.directory();
    for name in written {
        assert_eq!(fs::read_to_string(root.join(name)).unwrap(), name);
    }
    for name in skipped {
        assert!(!root.join(name).exists(), "{name} was unzipped");
    }
    assert!(!root.join("documentation").exists());
    assert!(!root.join("binaries/win64").exists());
    opened.instantiate("a", false).expect("instantiate");
    let all = fmi_importer::unzip_archive(&fmu, &scratch.limits(), None).unwrap();
    for name in written.iter().chain(&skipped) {
        assert_eq!(fs::read_to_string(all.path().join(name)).unwrap(), *name);
    }
    drop((opened, all));

    let climbing = scratch.path("climbing.fmu");
    let mut zip = RawZip::default();
    zip.achilles(str::to_owned);
    zip.stored("documentation/../../evil.html", b"<html/>", FILE);
    zip.write(&climbing);
    starts(
        &scratch.refused(&climbing),
        &format!(
            "{}: documentation/../../evil.html: contains `..`",
            climbing.display()
        ),
    );
}

/// An unzipped FMU's `modelDescription.xml` is read as the archive's is: a regular file
/// within `DESCRIPTION_LIMIT`. A FIFO (which would block the read), a symlink to
/// `/dev/zero` (which never ends) and a sparse file over the limit are refused at once,
/// naming the FMU, the entry and what it is or the limit.
#[test]
fn a_folder_fmus_description_is_a_bounded_regular_file() {
    let dir = fmu_dir();
    let xml = dir.path().join(XML);
    let open = |what: &str| {
        let path = dir.path().to_path_buf();
        hang::guarded(what, move || Fmu::open(&path).unwrap_err().to_string())
    };
    let prefix = format!("{}: {XML}: ", dir.path().display());

    fs::remove_file(&xml).unwrap();
    let name = std::ffi::CString::new(xml.to_str().unwrap()).unwrap();
    // SAFETY: `name` is a NUL-terminated path that lives across the call.
    assert_eq!(unsafe { libc::mkfifo(name.as_ptr(), 0o600) }, 0, "mkfifo");
    assert_eq!(
        open("a FIFO modelDescription.xml"),
        format!("{prefix}is a FIFO (named pipe), not a regular file")
    );

    fs::remove_file(&xml).unwrap();
    std::os::unix::fs::symlink("/dev/zero", &xml).unwrap();
    let message = open("modelDescription.xml -> /dev/zero");
    assert!(
        message.starts_with(&format!("{prefix}is a symbolic link to /dev/zero")),
        "{message}"
    );

    fs::remove_file(&xml).unwrap();
    let size = DESCRIPTION_LIMIT.bytes + 1;
    fs::File::create(&xml).unwrap().set_len(size).unwrap();
    assert_eq!(
        open("a sparse modelDescription.xml over the limit"),
        format!(
            "{prefix}is larger than the 256 MiB (268435456 bytes) limit of a model description \
             (modelDescription.xml): it has {size} bytes"
        )
    );
}
