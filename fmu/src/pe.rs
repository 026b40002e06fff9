//! Just enough of PE/COFF (the format of Windows DLLs; PE32+ for 64 bits) to
//! read what a DLL exports and imports: the names of its export directory and
//! the DLLs its import directory names.
//!
//! The layout is Microsoft's "PE Format" specification: the MS-DOS stub's
//! `e_lfanew` (at 0x3c) points to `PE\0\0`, then the COFF file header (20
//! bytes), the optional header (its data directories give the export and
//! import tables as addresses in memory, RVAs) and the section table, which
//! maps RVAs to offsets in the file.

use crate::bytes::{u16_at, u32_at};

/// IMAGE_FILE_MACHINE_AMD64 (x86_64).
pub const MACHINE_AMD64: u16 = 0x8664;
/// IMAGE_FILE_DLL of the COFF characteristics.
const FILE_DLL: u16 = 0x2000;
/// The optional header's magic of PE32 and of PE32+.
const PE32: u16 = 0x10b;
const PE32_PLUS: u16 = 0x20b;
/// Data directory indices (IMAGE_DIRECTORY_ENTRY_*).
const EXPORT_DIRECTORY: usize = 0;
const IMPORT_DIRECTORY: usize = 1;

/// What a PE file exports and imports.
#[derive(Debug)]
pub struct Dll {
    /// The COFF machine type (`MACHINE_AMD64` for win64).
    pub machine: u16,
    /// The file is a DLL (IMAGE_FILE_DLL), not an executable.
    pub is_dll: bool,
    /// The COFF TimeDateStamp: the link time unless the linker was told to write 0.
    pub timestamp: u32,
    /// The exported names, in the order of the export name table (sorted, for
    /// the loader's binary search).
    pub exports: Vec<String>,
    /// How many exports have no name (exported by ordinal only).
    pub unnamed_exports: usize,
    /// The DLLs of the import directory, in order (`KERNEL32.dll`).
    pub imports: Vec<String>,
}

struct Section {
    virtual_address: usize,
    virtual_size: usize,
    raw_offset: usize,
    raw_size: usize,
}

/// The sections, to turn an RVA into a file offset.
struct Image<'a> {
    data: &'a [u8],
    sections: Vec<Section>,
}

impl Image<'_> {
    /// The file offset of `rva`.
    fn offset(&self, rva: usize) -> Result<usize, String> {
        self.sections
            .iter()
            .find(|s| {
                rva >= s.virtual_address && rva - s.virtual_address < s.virtual_size.max(s.raw_size)
            })
            .and_then(|s| {
                let within = rva - s.virtual_address;
                (within < s.raw_size).then_some(s.raw_offset + within)
            })
            .ok_or_else(|| format!("address {rva:#x} is in no section's data"))
    }
    fn u32_at_rva(&self, rva: usize) -> Result<usize, String> {
        u32_at(self.data, self.offset(rva)?)
    }
    fn u16_at_rva(&self, rva: usize) -> Result<usize, String> {
        u16_at(self.data, self.offset(rva)?)
    }
    /// The NUL-terminated string at `rva`.
    fn string(&self, rva: usize) -> Result<String, String> {
        let tail = self
            .data
            .get(self.offset(rva)?..)
            .ok_or_else(|| format!("the string at {rva:#x} is outside the file"))?;
        let end = tail
            .iter()
            .position(|&b| b == 0)
            .ok_or_else(|| format!("the string at {rva:#x} is not terminated"))?;
        Ok(String::from_utf8_lossy(&tail[..end]).into_owned())
    }
}

impl Dll {
    pub fn parse(data: &[u8]) -> Result<Dll, String> {
        let headers = Headers::read(data)?;
        let image = headers.image(data)?;
        let (exports, unnamed_exports) = match headers.directory(data, EXPORT_DIRECTORY)? {
            Some((rva, _)) => exports(&image, rva)?,
            None => (Vec::new(), 0),
        };
        let imports = match headers.directory(data, IMPORT_DIRECTORY)? {
            Some((rva, _)) => imports(&image, rva)?,
            None => Vec::new(),
        };
        Ok(Dll {
            machine: headers.machine,
            is_dll: headers.characteristics & FILE_DLL != 0,
            timestamp: headers.timestamp,
            exports,
            unnamed_exports,
            imports,
        })
    }
}

/// What the COFF and optional headers say: the machine, the characteristics, where
/// the data directories and the section table are.
struct Headers {
    machine: u16,
    timestamp: u32,
    characteristics: u16,
    section_count: usize,
    /// The section table's offset.
    table: usize,
    /// NumberOfRvaAndSizes' offset; the directories follow it.
    directories: usize,
    directory_count: usize,
}

impl Headers {
    fn read(data: &[u8]) -> Result<Headers, String> {
        if data.get(..2) != Some(b"MZ") {
            return Err("not a PE file (no MZ header)".into());
        }
        let pe = u32_at(data, 0x3c)?;
        if data.get(pe..pe + 4) != Some(b"PE\0\0") {
            return Err("not a PE file (no PE signature)".into());
        }
        let coff = pe + 4;
        let machine = u16_at(data, coff)? as u16;
        let section_count = u16_at(data, coff + 2)?;
        let timestamp = u32_at(data, coff + 4)? as u32;
        let optional_size = u16_at(data, coff + 16)?;
        let characteristics = u16_at(data, coff + 18)? as u16;
        let optional = coff + 20;
        // Where NumberOfRvaAndSizes and the data directories are.
        let directories = match u16_at(data, optional)? as u16 {
            PE32_PLUS => optional + 108,
            PE32 => optional + 92,
            magic => return Err(format!("unknown optional header magic {magic:#x}")),
        };
        Ok(Headers {
            machine,
            timestamp,
            characteristics,
            section_count,
            table: optional + optional_size,
            directories,
            directory_count: u32_at(data, directories)?,
        })
    }

    /// Data directory `index`'s (RVA, size), `None` when absent or empty.
    fn directory(&self, data: &[u8], index: usize) -> Result<Option<(usize, usize)>, String> {
        if index >= self.directory_count {
            return Ok(None);
        }
        let at = self.directories + 4 + index * 8;
        let (rva, size) = (u32_at(data, at)?, u32_at(data, at + 4)?);
        Ok((rva != 0).then_some((rva, size)))
    }

    /// The file with its section table, to read at RVAs.
    fn image<'a>(&self, data: &'a [u8]) -> Result<Image<'a>, String> {
        let sections = (0..self.section_count)
            .map(|i| {
                let at = self.table + i * 40;
                Ok(Section {
                    virtual_size: u32_at(data, at + 8)?,
                    virtual_address: u32_at(data, at + 12)?,
                    raw_size: u32_at(data, at + 16)?,
                    raw_offset: u32_at(data, at + 20)?,
                })
            })
            .collect::<Result<Vec<_>, String>>()?;
        Ok(Image { data, sections })
    }
}

/// The names of the export directory at `rva`, and how many functions it exports by
/// ordinal only.
fn exports(image: &Image, rva: usize) -> Result<(Vec<String>, usize), String> {
    // IMAGE_EXPORT_DIRECTORY: NumberOfFunctions at 20, NumberOfNames
    // at 24, AddressOfNames (an array of name RVAs) at 32.
    let functions = image.u32_at_rva(rva + 20)?;
    let names = image.u32_at_rva(rva + 24)?;
    let name_table = image.u32_at_rva(rva + 32)?;
    let mut exports = Vec::new();
    for i in 0..names {
        exports.push(image.string(image.u32_at_rva(name_table + 4 * i)?)?);
    }
    // The export address table may have holes (RVA 0) between ordinals.
    let address_table = image.u32_at_rva(rva + 28)?;
    let mut used = 0;
    for i in 0..functions {
        used += usize::from(image.u32_at_rva(address_table + 4 * i)? != 0);
    }
    // A name's ordinal (AddressOfNameOrdinals, at 36) must be in range.
    let ordinal_table = image.u32_at_rva(rva + 36)?;
    for (i, name) in exports.iter().enumerate() {
        let ordinal = image.u16_at_rva(ordinal_table + 2 * i)?;
        if ordinal >= functions {
            return Err(format!(
                "export {name} has ordinal {ordinal}, beyond the {functions} functions"
            ));
        }
    }
    Ok((exports, used.saturating_sub(names)))
}

/// The DLL names of the import directory at `rva`.
fn imports(image: &Image, rva: usize) -> Result<Vec<String>, String> {
    // IMAGE_IMPORT_DESCRIPTORs of 20 bytes, the Name RVA at 12, up to
    // one of zeros.
    let mut imports = Vec::new();
    for at in (rva..).step_by(20) {
        let name = image.u32_at_rva(at + 12)?;
        if name == 0 && image.u32_at_rva(at + 16)? == 0 {
            break;
        }
        imports.push(image.string(name)?);
    }
    Ok(imports)
}

#[cfg(test)]
pub mod tests {
    use super::*;

    /// A minimal PE32+ DLL, laid out as MinGW's ld writes one: the headers,
    /// then one section (RVA 0x1000, file offset 0x200) with the export
    /// directory, its tables and names, and the import directory; `unnamed`
    /// more functions exported by ordinal only.
    pub fn dll(exports: &[&str], imports: &[&str], unnamed: usize) -> Vec<u8> {
        fn put(data: &mut Vec<u8>, at: usize, bytes: &[u8]) {
            if data.len() < at + bytes.len() {
                data.resize(at + bytes.len(), 0);
            }
            data[at..at + bytes.len()].copy_from_slice(bytes);
        }
        fn put32(data: &mut Vec<u8>, at: usize, value: usize) {
            put(data, at, &(value as u32).to_le_bytes());
        }
        const BASE: usize = 0x1000;
        let raw = 0x200;
        let mut data = vec![0; raw];
        put(&mut data, 0, b"MZ");
        put32(&mut data, 0x3c, 0x80);
        put(&mut data, 0x80, b"PE\0\0");
        let coff = 0x84;
        put(&mut data, coff, &MACHINE_AMD64.to_le_bytes());
        put(&mut data, coff + 2, &1u16.to_le_bytes());
        put(&mut data, coff + 16, &240u16.to_le_bytes());
        put(&mut data, coff + 18, &(FILE_DLL | 0x22).to_le_bytes());
        let optional = coff + 20;
        put(&mut data, optional, &PE32_PLUS.to_le_bytes());
        put32(&mut data, optional + 108, 16);

        // the section's contents, at RVA BASE + offset
        let mut section = vec![0u8; 40];
        // appends `bytes`, returns their RVA
        fn push(section: &mut Vec<u8>, bytes: &[u8]) -> usize {
            let rva = BASE + section.len();
            section.extend_from_slice(bytes);
            rva
        }
        let functions = exports.len() + unnamed;
        let addresses = push(&mut section, &vec![0x11; 4 * functions]);
        let names: Vec<usize> = exports
            .iter()
            .map(|name| push(&mut section, format!("{name}\0").as_bytes()))
            .collect();
        let name_table = push(
            &mut section,
            &names
                .iter()
                .flat_map(|&rva| (rva as u32).to_le_bytes())
                .collect::<Vec<u8>>(),
        );
        let ordinals = push(
            &mut section,
            &(0..exports.len() as u16)
                .flat_map(u16::to_le_bytes)
                .collect::<Vec<u8>>(),
        );
        let dll_names: Vec<usize> = imports
            .iter()
            .map(|name| push(&mut section, format!("{name}\0").as_bytes()))
            .collect();
        let descriptors = push(&mut section, &vec![0; 20 * (imports.len() + 1)]);
        for (i, &name) in dll_names.iter().enumerate() {
            let at = descriptors - BASE + 20 * i;
            section[at + 12..at + 16].copy_from_slice(&(name as u32).to_le_bytes());
            section[at + 16..at + 20].copy_from_slice(&0x1234u32.to_le_bytes());
        }
        // IMAGE_EXPORT_DIRECTORY at the section's start
        for (at, value) in [
            (20, functions),
            (24, exports.len()),
            (28, addresses),
            (32, name_table),
            (36, ordinals),
        ] {
            section[at..at + 4].copy_from_slice(&(value as u32).to_le_bytes());
        }

        let directories = optional + 112;
        put32(&mut data, directories, BASE);
        put32(&mut data, directories + 4, 40);
        put32(&mut data, directories + 8, descriptors);
        put32(&mut data, directories + 12, 20 * (imports.len() + 1));
        let table = optional + 240;
        put(&mut data, table, b".rdata\0\0");
        put32(&mut data, table + 8, section.len());
        put32(&mut data, table + 12, BASE);
        put32(&mut data, table + 16, section.len());
        put32(&mut data, table + 20, raw);
        put(&mut data, raw, &section);
        data
    }

    #[test]
    fn reads_the_exports_and_imports_of_a_dll() {
        let bytes = dll(
            &["fmi2DoStep", "fmi2GetVersion"],
            &["KERNEL32.dll", "msvcrt.dll"],
            0,
        );
        let parsed = Dll::parse(&bytes).unwrap();
        assert_eq!(parsed.machine, MACHINE_AMD64);
        assert!(parsed.is_dll);
        assert_eq!(parsed.exports, ["fmi2DoStep", "fmi2GetVersion"]);
        assert_eq!(parsed.unnamed_exports, 0);
        assert_eq!(parsed.imports, ["KERNEL32.dll", "msvcrt.dll"]);
    }

    #[test]
    fn reads_the_coff_timestamp() {
        let mut bytes = dll(&["fmi2DoStep"], &[], 0);
        assert_eq!(Dll::parse(&bytes).unwrap().timestamp, 0);
        // TimeDateStamp: the COFF header's second field, 4 bytes after the machine
        bytes[0x84 + 4..0x84 + 8].copy_from_slice(&0x6b2c_afe2u32.to_le_bytes());
        assert_eq!(Dll::parse(&bytes).unwrap().timestamp, 0x6b2c_afe2);
    }

    #[test]
    fn counts_the_exports_without_a_name() {
        let parsed = Dll::parse(&dll(&["fmi2DoStep"], &[], 3)).unwrap();
        assert_eq!(parsed.exports, ["fmi2DoStep"]);
        assert_eq!(parsed.unnamed_exports, 3);
        assert!(parsed.imports.is_empty());
    }

    #[test]
    fn rejects_what_is_not_a_pe_file() {
        let bytes = dll(&["fmi2DoStep"], &["KERNEL32.dll"], 0);
        assert!(Dll::parse(b"not a PE file").is_err());
        assert!(Dll::parse(&bytes[..0x90]).is_err());
        // the section's data cut off: the export directory is not in the file
        assert!(Dll::parse(&bytes[..0x210]).is_err());
        let exe = std::fs::read(std::env::current_exe().unwrap()).unwrap();
        assert!(Dll::parse(&exe).is_err(), "an ELF file");
    }
}
