//! Just enough of ELF64 (little-endian, as on x86_64) to read a shared library's
//! dynamic linkage from its section headers: `DT_NEEDED`, and the undefined
//! dynamic symbols with their `.gnu.version_r` requirements.

use crate::bytes::{int, u16_at, u32_at, u64_at};
use std::collections::HashMap;

const SHT_DYNAMIC: u32 = 6;
const SHT_DYNSYM: u32 = 11;
const SHT_GNU_VERNEED: u32 = 0x6fff_fffe;
const SHT_GNU_VERSYM: u32 = 0x6fff_ffff;
const DT_NEEDED: u64 = 1;

/// A symbol the library imports at a version (`memcpy`, `GLIBC_2.14`, `libc.so.6`).
pub struct Import {
    pub symbol: String,
    pub version: String,
    pub file: String,
}

pub struct Dynamic {
    /// `DT_NEEDED`: the shared libraries it needs, in order.
    pub needed: Vec<String>,
    /// Its undefined dynamic symbols that carry a version requirement.
    pub imports: Vec<Import>,
}

struct Section {
    kind: u32,
    offset: usize,
    size: usize,
    link: usize,
    info: usize,
}

/// The NUL-terminated string at `at` in a string table.
fn string(table: &[u8], at: usize) -> Result<String, String> {
    let tail = table
        .get(at..)
        .ok_or_else(|| format!("string {at} is outside its table"))?;
    let end = tail
        .iter()
        .position(|&b| b == 0)
        .ok_or_else(|| format!("string {at} is not terminated"))?;
    Ok(String::from_utf8_lossy(&tail[..end]).into_owned())
}

impl Dynamic {
    pub fn parse(data: &[u8]) -> Result<Dynamic, String> {
        let sections = Sections::read(data)?;
        let needed = needed(&sections)?;
        let versions = match sections.find(SHT_GNU_VERNEED) {
            Some(verneed) => version_needs(&sections, verneed)?,
            None => HashMap::new(),
        };
        let imports = imports(&sections, &versions)?;
        Ok(Dynamic { needed, imports })
    }
}

/// The section headers of an ELF64 little-endian file, and the file.
struct Sections<'a> {
    data: &'a [u8],
    headers: Vec<Section>,
}

impl<'a> Sections<'a> {
    fn read(data: &'a [u8]) -> Result<Self, String> {
        if data.get(..4) != Some(b"\x7fELF") {
            return Err("not an ELF file".into());
        }
        if data.get(4..6) != Some(&[2, 1]) {
            return Err("not a little-endian 64-bit ELF file".into());
        }
        let shoff = u64_at(data, 0x28)?;
        let shentsize = u16_at(data, 0x3a)?;
        let shnum = u16_at(data, 0x3c)?;
        if shentsize < 64 || shnum == 0 {
            return Err("no section headers".into());
        }
        let headers = (0..shnum)
            .map(|i| {
                let at = shoff + i * shentsize;
                Ok(Section {
                    kind: u32_at(data, at + 4)? as u32,
                    offset: u64_at(data, at + 24)?,
                    size: u64_at(data, at + 32)?,
                    link: u32_at(data, at + 40)?,
                    info: u32_at(data, at + 44)?,
                })
            })
            .collect::<Result<Vec<_>, String>>()?;
        Ok(Sections { data, headers })
    }

    fn bytes(&self, s: &Section) -> Result<&'a [u8], String> {
        s.offset
            .checked_add(s.size)
            .and_then(|end| self.data.get(s.offset..end))
            .ok_or_else(|| "a section lies outside the file".to_string())
    }

    fn find(&self, kind: u32) -> Option<&Section> {
        self.headers.iter().find(|s| s.kind == kind)
    }

    /// The bytes of the section `s` links to (its string table).
    fn linked(&self, s: &Section) -> Result<&'a [u8], String> {
        self.headers
            .get(s.link)
            .ok_or_else(|| "a section links to no section".to_string())
            .and_then(|linked| self.bytes(linked))
    }
}

/// `DT_NEEDED` of the dynamic section, in order.
fn needed(sections: &Sections) -> Result<Vec<String>, String> {
    let mut needed = Vec::new();
    if let Some(dynamic) = sections.find(SHT_DYNAMIC) {
        let (entries, strings) = (sections.bytes(dynamic)?, sections.linked(dynamic)?);
        for at in (0..entries.len() / 16).map(|i| i * 16) {
            match int(entries, at, 8)? {
                0 => break,
                DT_NEEDED => needed.push(string(strings, u64_at(entries, at + 8)?)?),
                _ => {}
            }
        }
    }
    Ok(needed)
}

/// Version index (vna_other) -> (version name, library), from `.gnu.version_r`.
fn version_needs(
    sections: &Sections,
    verneed: &Section,
) -> Result<HashMap<usize, (String, String)>, String> {
    let mut versions = HashMap::new();
    let (entries, strings) = (sections.bytes(verneed)?, sections.linked(verneed)?);
    let mut at = 0;
    for _ in 0..verneed.info {
        let file = string(strings, u32_at(entries, at + 4)?)?;
        let mut aux = at + u32_at(entries, at + 8)?;
        for _ in 0..u16_at(entries, at + 2)? {
            let index = u16_at(entries, aux + 6)?;
            let name = string(strings, u32_at(entries, aux + 8)?)?;
            versions.insert(index, (name, file.clone()));
            match u32_at(entries, aux + 12)? {
                0 => break,
                next => aux += next,
            }
        }
        match u32_at(entries, at + 12)? {
            0 => break,
            next => at += next,
        }
    }
    Ok(versions)
}

/// The undefined dynamic symbols (section index 0) that carry a version of `versions`.
fn imports(
    sections: &Sections,
    versions: &HashMap<usize, (String, String)>,
) -> Result<Vec<Import>, String> {
    let mut imports = Vec::new();
    let Some(dynsym) = sections.find(SHT_DYNSYM) else {
        return Ok(imports);
    };
    let (symbols, strings) = (sections.bytes(dynsym)?, sections.linked(dynsym)?);
    let versym = sections
        .find(SHT_GNU_VERSYM)
        .map(|s| sections.bytes(s))
        .transpose()?;
    // Entry 0 is the reserved null symbol.
    for i in 1..symbols.len() / 24 {
        let at = i * 24;
        let name = string(strings, u32_at(symbols, at)?)?;
        // Only undefined symbols (section index 0) are imports.
        if name.is_empty() || u16_at(symbols, at + 6)? != 0 {
            continue;
        }
        let index = match versym {
            Some(versym) => u16_at(versym, i * 2)? & 0x7fff,
            None => 0,
        };
        if let Some((version, file)) = versions.get(&index) {
            imports.push(Import {
                symbol: name,
                version: version.clone(),
                file: file.clone(),
            });
        }
    }
    Ok(imports)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// This test executable is an ELF linked against this machine's glibc: its
    /// imports carry GLIBC_ versions from libc.so.6, which it needs.
    #[test]
    fn reads_the_dynamic_linkage_of_an_elf_file() {
        let exe = std::fs::read(std::env::current_exe().unwrap()).unwrap();
        let dynamic = Dynamic::parse(&exe).unwrap();
        assert!(
            dynamic.needed.iter().any(|n| n == "libc.so.6"),
            "{:?}",
            dynamic.needed
        );
        assert!(dynamic
            .imports
            .iter()
            .any(|i| i.version.starts_with("GLIBC_2.") && i.file == "libc.so.6"));
        assert!(Dynamic::parse(b"not an ELF file").is_err());
        assert!(Dynamic::parse(&exe[..100]).is_err());
    }
}
