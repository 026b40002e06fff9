//! The instances alive in this process, by address. Every call looks its
//! `fmi2Component` up here before dereferencing it, so that a freed, foreign or
//! random pointer is refused without reading the memory it points to (reading
//! freed memory, as a magic number in the instance would need, is undefined
//! behaviour).
//!
//! The set is an open-addressing hash table of atomic words in static memory:
//! a lookup is a multiply, a shift and usually one load, with no lock and no
//! allocation (it runs on every call). A freed slot becomes a tombstone that a
//! later instance may reuse and a lookup walks past, so that a live entry is
//! always reachable from its home slot. Beyond [`SLOTS`] instances alive at
//! once the rest go to a locked list, which only lookups that miss the table
//! consult.
//!
//! For the message of a call with a freed instance, the last few freed
//! instances' names and loggers are kept ([`recently_freed`]); nothing of them
//! is on the heap, so that freeing instances leaves the heap as it was.
//!
//! One library holds one registry, shared by every model compiled into it.

use crate::logger::{Category, Logger};
use crate::types::Fmi2CallbackLogger;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Mutex, MutexGuard};

/// Instances alive at once that the lock-free table holds (a power of two).
pub const SLOTS: usize = 1024;

/// A slot never used. (No instance lives at address 0 or 1.)
const EMPTY: usize = 0;
/// A slot whose instance was freed: lookups go on past it, inserts reuse it.
const FREED: usize = 1;

static TABLE: [AtomicUsize; SLOTS] = [const { AtomicUsize::new(EMPTY) }; SLOTS];
/// Live instances beyond the table's [`SLOTS`].
static OVERFLOW: Mutex<Vec<usize>> = Mutex::new(Vec::new());
/// `OVERFLOW` may be non-empty (so that a miss looks there).
static OVERFLOWED: AtomicBool = AtomicBool::new(false);

/// The home slot of `address`: Fibonacci hashing of the address without its
/// alignment bits, which are the same for every instance.
#[inline(always)]
fn home(address: usize) -> usize {
    const BITS: u32 = SLOTS.trailing_zeros();
    ((address >> 4).wrapping_mul(0x9E37_79B9_7F4A_7C15_u64 as usize) >> (usize::BITS - BITS))
        & (SLOTS - 1)
}

/// The slots a search for `address` visits, in order.
#[inline(always)]
fn probe(address: usize) -> impl Iterator<Item = &'static AtomicUsize> {
    let start = home(address);
    (0..SLOTS).map(move |k| &TABLE[(start + k) & (SLOTS - 1)])
}

fn overflow() -> MutexGuard<'static, Vec<usize>> {
    // (a panic while it was held cannot leave the list inconsistent)
    OVERFLOW.lock().unwrap_or_else(|e| e.into_inner())
}

/// Records the instance at `address` as alive (at `fmi2Instantiate`, once it
/// is fully built).
pub fn insert(address: usize) {
    debug_assert!(address > FREED);
    forget_freed(address);
    for slot in probe(address) {
        let mut seen = slot.load(Ordering::Relaxed);
        while seen == EMPTY || seen == FREED {
            match slot.compare_exchange(seen, address, Ordering::Release, Ordering::Relaxed) {
                Ok(_) => return,
                Err(now) => seen = now,
            }
        }
    }
    overflow().push(address);
    OVERFLOWED.store(true, Ordering::Release);
}

/// Whether an instance lives at `address`.
#[inline(always)]
pub fn contains(address: usize) -> bool {
    // Usually in its home slot: the rest of the search is out of line.
    (address > FREED && TABLE[home(address)].load(Ordering::Acquire) == address)
        || contains_beyond_home(address)
}

#[cold]
#[inline(never)]
fn contains_beyond_home(address: usize) -> bool {
    if address <= FREED {
        return false;
    }
    for slot in probe(address) {
        match slot.load(Ordering::Acquire) {
            seen if seen == address => return true,
            EMPTY => return false,
            _ => {}
        }
    }
    OVERFLOWED.load(Ordering::Acquire) && overflow().contains(&address)
}

/// Records the instance at `address` as freed; `false` if it was not alive
/// (then nobody may free it). Of two threads freeing one instance, one wins.
pub fn remove(address: usize) -> bool {
    if address <= FREED {
        return false;
    }
    for slot in probe(address) {
        match slot.load(Ordering::Acquire) {
            seen if seen == address => {
                return slot
                    .compare_exchange(address, FREED, Ordering::AcqRel, Ordering::Relaxed)
                    .is_ok()
            }
            EMPTY => break,
            _ => {}
        }
    }
    if !OVERFLOWED.load(Ordering::Acquire) {
        return false;
    }
    let mut list = overflow();
    match list.iter().position(|a| *a == address) {
        Some(i) => {
            list.swap_remove(i);
            true
        }
        None => false,
    }
}

// ---- the last freed instances, for messages --------------------------------

/// How many freed instances are remembered.
const REMEMBERED: usize = 8;
/// The longest instance name kept (longer ones are cut).
const NAME: usize = 64;

/// A freed instance: where it was, its name and the master's logger.
#[derive(Clone, Copy)]
struct Freed {
    address: usize,
    callback: Fmi2CallbackLogger,
    /// The master's `componentEnvironment`, as an address.
    environment: usize,
    name: [u8; NAME],
    name_len: usize,
}

const NONE: Freed = Freed {
    address: EMPTY,
    callback: None,
    environment: 0,
    name: [0; NAME],
    name_len: 0,
};

/// The last [`REMEMBERED`] freed instances, and where the next one goes.
static FREED_LIST: Mutex<([Freed; REMEMBERED], usize)> = Mutex::new(([NONE; REMEMBERED], 0));

fn freed_list() -> MutexGuard<'static, ([Freed; REMEMBERED], usize)> {
    FREED_LIST.lock().unwrap_or_else(|e| e.into_inner())
}

/// Remembers that the instance at `address`, logging to `logger`, was freed.
pub fn remember_freed(address: usize, logger: &Logger) {
    let (callback, environment, name) = logger.parts();
    let mut entry = Freed {
        address,
        callback,
        environment: environment as usize,
        ..NONE
    };
    let name = name.to_bytes();
    let cut = name.len().min(NAME);
    entry.name[..cut].copy_from_slice(&name[..cut]);
    entry.name_len = cut;
    let mut list = freed_list();
    let next = list.1;
    list.0[next] = entry;
    list.1 = (next + 1) % REMEMBERED;
}

/// A new instance lives at `address`: it is no longer a freed one.
fn forget_freed(address: usize) {
    for entry in freed_list().0.iter_mut() {
        if entry.address == address {
            *entry = NONE;
        }
    }
}

/// The name and a logger of the freed instance that was at `address`, if it
/// is one of the last ones freed.
///
/// The logger is the master's, with the environment it gave: a master that
/// still calls the instance evidently still holds what it instantiated it with.
fn recently_freed(address: usize) -> Option<(String, Logger)> {
    let list = freed_list();
    let entry = list
        .0
        .iter()
        .find(|e| e.address == address && address > FREED)?;
    let name = String::from_utf8_lossy(&entry.name[..entry.name_len]).into_owned();
    let logger = Logger::new(
        entry.callback,
        entry.environment as *mut std::ffi::c_void,
        &name,
        true,
    );
    Some((name, logger))
}

/// Logs, where the instance is one of the last freed, that `function` was
/// called with it.
#[cold]
pub fn log_stale_call(address: usize, function: &str) {
    if let Some((name, logger)) = recently_freed(address) {
        logger.log(
            Category::Error,
            &format!(
                "{function}: illegal call: instance \"{name}\" ({address:#x}) was freed by fmi2FreeInstance"
            ),
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // The tests share the one static table with each other: each uses its own
    // addresses, and none asserts on the table as a whole.

    #[test]
    fn inserted_addresses_are_found_until_removed() {
        let addresses: Vec<usize> = (0..50).map(|i| 0x7000_0000 + i * 0x40).collect();
        for a in &addresses {
            insert(*a);
        }
        for a in &addresses {
            assert!(contains(*a), "{a:#x}");
        }
        assert!(!contains(0x7000_0010), "an address in between");
        assert!(!contains(0) && !contains(1));
        for a in addresses.iter().step_by(2) {
            assert!(remove(*a));
            assert!(!remove(*a), "{a:#x} removed twice");
        }
        for (i, a) in addresses.iter().enumerate() {
            assert_eq!(contains(*a), i % 2 == 1, "{a:#x}");
        }
        for a in addresses.iter().skip(1).step_by(2) {
            assert!(remove(*a));
        }
    }

    #[test]
    fn more_instances_than_slots_overflow_to_the_list() {
        let addresses: Vec<usize> = (0..SLOTS + 20).map(|i| 0x9000_0000 + i * 0x100).collect();
        for a in &addresses {
            insert(*a);
        }
        assert!(addresses.iter().all(|a| contains(*a)));
        for a in &addresses {
            assert!(remove(*a), "{a:#x}");
        }
        assert!(addresses.iter().all(|a| !contains(*a)));
    }

    #[test]
    fn a_freed_instance_is_remembered_until_its_address_is_reused() {
        let logger = Logger::new(None, std::ptr::null_mut(), "a name", false);
        let a = 0x5000_0000;
        remember_freed(a, &logger);
        assert_eq!(recently_freed(a).map(|(n, _)| n).as_deref(), Some("a name"));
        insert(a);
        assert!(recently_freed(a).is_none());
        assert!(remove(a));
    }
}
