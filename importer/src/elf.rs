//! Checks that a binary is an ELF shared library of this machine before `dlopen` maps it.
//!
//! The loader maps every segment of the file; a segment that reaches past the end of a
//! truncated file is mapped anyway, and touching it kills the process with SIGBUS. So the
//! header, the program headers and every segment's file range must lie inside the file.

use std::io::{Read, Seek, SeekFrom};
use std::path::Path;

/// `e_machine` of this machine (0: unknown here, not checked).
const HOST_MACHINE: u16 = if cfg!(target_arch = "x86_64") {
    62
} else if cfg!(target_arch = "aarch64") {
    183
} else if cfg!(target_arch = "riscv64") {
    243
} else if cfg!(target_arch = "x86") {
    3
} else if cfg!(target_arch = "arm") {
    40
} else if cfg!(target_arch = "powerpc64") {
    21
} else if cfg!(target_arch = "s390x") {
    22
} else if cfg!(target_arch = "loongarch64") {
    258
} else {
    0
};
const HOST_CLASS: u8 = if cfg!(target_pointer_width = "64") {
    2
} else {
    1
};
const HOST_DATA: u8 = if cfg!(target_endian = "little") { 1 } else { 2 };
const ET_DYN: u16 = 3;
const PT_LOAD: u32 = 1;

/// A machine's name for messages.
fn machine_name(machine: u16) -> &'static str {
    match machine {
        3 => "x86",
        8 => "MIPS",
        20 => "PowerPC",
        21 => "PowerPC 64",
        22 => "s390",
        40 => "ARM",
        62 => "x86-64",
        183 => "AArch64",
        243 => "RISC-V",
        258 => "LoongArch",
        _ => "unknown",
    }
}

/// `Err(reason)` unless `path` is an ELF shared library this process can map safely.
pub(crate) fn check(path: &Path) -> Result<(), String> {
    let mut file = harness_base::input_file::open(path).map_err(|e| e.reason)?;
    let length = file
        .metadata()
        .map_err(|e| format!("cannot read its size: {e}"))?
        .len();
    let mut read = |offset: u64, buffer: &mut [u8]| -> Result<(), String> {
        file.seek(SeekFrom::Start(offset))
            .and_then(|_| file.read_exact(buffer))
            .map_err(|e| format!("cannot read bytes {offset}..: {e}"))
    };
    let wide = check_ident(&mut read, length)?;
    let header_size: u64 = if wide { 64 } else { 52 };
    if length < header_size {
        return Err(format!(
            "truncated: the file has {length} bytes, less than the {header_size} of an ELF header"
        ));
    }
    let mut header = [0u8; 64];
    read(0, &mut header[..header_size as usize])?;
    check_type_and_machine(&header)?;
    let (phoff, phnum, entry_size) = program_headers(&header, wide)?;
    let table_end = phoff.saturating_add(u64::from(phnum) * u64::from(entry_size));
    if table_end > length {
        return Err(format!(
            "truncated: the program headers end at byte {table_end}, the file has {length} bytes"
        ));
    }
    let mut table = vec![0u8; usize::from(phnum) * usize::from(entry_size)];
    read(phoff, &mut table)?;
    check_segments(&table, usize::from(entry_size), wide, length)
}

/// Checks the identification bytes (`e_ident`: magic, class, byte order) read by `read`
/// from a file of `length` bytes; whether it is a 64-bit ELF.
fn check_ident(
    read: &mut impl FnMut(u64, &mut [u8]) -> Result<(), String>,
    length: u64,
) -> Result<bool, String> {
    let mut ident = [0u8; 16];
    let head = usize::try_from(length.min(16)).unwrap_or(16);
    read(0, &mut ident[..head])?;
    if head < 4 || ident[..4] != *b"\x7fELF" {
        let shown: Vec<String> = ident[..head.min(4)]
            .iter()
            .map(|b| format!("{b:02x}"))
            .collect();
        return Err(format!(
            "not an ELF shared library (the file starts with bytes [{}], not 7f 45 4c 46)",
            shown.join(" ")
        ));
    }
    if head < 16 {
        return Err(format!(
            "truncated: the file has {length} bytes, less than an ELF header"
        ));
    }
    let class = ident[4];
    if class != HOST_CLASS {
        let bits = |c: u8| match c {
            1 => "32-bit",
            2 => "64-bit",
            _ => "invalid-class",
        };
        return Err(format!(
            "a {} ELF file; this machine loads {} ones",
            bits(class),
            bits(HOST_CLASS)
        ));
    }
    if ident[5] != HOST_DATA {
        return Err(format!(
            "an ELF file of the other byte order (EI_DATA {}); this machine is {}-endian",
            ident[5],
            if HOST_DATA == 1 { "little" } else { "big" }
        ));
    }
    Ok(class == 2)
}

/// The 2 bytes at `i` of `b`, in this machine's byte order (the file's, once checked).
fn u16_at(b: &[u8], i: usize) -> u16 {
    let v = [b[i], b[i + 1]];
    if HOST_DATA == 1 {
        u16::from_le_bytes(v)
    } else {
        u16::from_be_bytes(v)
    }
}

/// The 4 bytes at `i` of `b`, as [`u16_at`].
fn u32_at(b: &[u8], i: usize) -> u32 {
    let v = [b[i], b[i + 1], b[i + 2], b[i + 3]];
    if HOST_DATA == 1 {
        u32::from_le_bytes(v)
    } else {
        u32::from_be_bytes(v)
    }
}

/// The 8 bytes at `i` of `b`, as [`u16_at`].
fn u64_at(b: &[u8], i: usize) -> u64 {
    let mut v = [0u8; 8];
    v.copy_from_slice(&b[i..i + 8]);
    if HOST_DATA == 1 {
        u64::from_le_bytes(v)
    } else {
        u64::from_be_bytes(v)
    }
}

/// Refuses an ELF `header` that is not a shared library (`e_type`) of this machine
/// (`e_machine`).
fn check_type_and_machine(header: &[u8]) -> Result<(), String> {
    let kind = u16_at(header, 16);
    if kind != ET_DYN {
        let what = match kind {
            1 => " (a relocatable object)",
            2 => " (an executable)",
            4 => " (a core dump)",
            _ => "",
        };
        return Err(format!(
            "not a shared library: ELF type {kind}{what}, a shared library has type {ET_DYN}"
        ));
    }
    let machine = u16_at(header, 18);
    if HOST_MACHINE != 0 && machine != HOST_MACHINE {
        return Err(format!(
            "built for machine {machine} ({}); this machine is {HOST_MACHINE} ({})",
            machine_name(machine),
            machine_name(HOST_MACHINE)
        ));
    }
    Ok(())
}

/// The program header table of `header`: its offset, its number of entries and their
/// size, which must be its class's.
fn program_headers(header: &[u8], wide: bool) -> Result<(u64, u16, u16), String> {
    let (phoff, phentsize, phnum) = if wide {
        (u64_at(header, 32), u16_at(header, 54), u16_at(header, 56))
    } else {
        (
            u64::from(u32_at(header, 28)),
            u16_at(header, 42),
            u16_at(header, 44),
        )
    };
    let entry_size: u16 = if wide { 56 } else { 32 };
    if phnum == 0 {
        return Err("has no program headers, so nothing to load".to_owned());
    }
    if phentsize != entry_size {
        return Err(format!(
            "its program headers are {phentsize} bytes each, not the {entry_size} of this ELF class"
        ));
    }
    Ok((phoff, phnum, entry_size))
}

/// Refuses a program header `table` (entries of `entry_size` bytes) with a segment past the
/// file's `length` bytes, or without a loadable segment.
fn check_segments(table: &[u8], entry_size: usize, wide: bool, length: u64) -> Result<(), String> {
    let mut loadable = 0;
    for (i, ph) in table.chunks_exact(entry_size).enumerate() {
        let kind = u32_at(ph, 0);
        let (offset, size) = if wide {
            (u64_at(ph, 8), u64_at(ph, 32))
        } else {
            (u64::from(u32_at(ph, 4)), u64::from(u32_at(ph, 16)))
        };
        let end = offset.saturating_add(size);
        if size > 0 && end > length {
            return Err(format!(
                "truncated: segment {i} ends at byte {end}, the file has {length} bytes"
            ));
        }
        loadable += usize::from(kind == PT_LOAD);
    }
    if loadable == 0 {
        return Err("has no loadable (PT_LOAD) segment".to_owned());
    }
    Ok(())
}
