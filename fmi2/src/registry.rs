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
//! A call with a pointer not in the set is refused with fmi2Error and not
//! logged: nothing of a freed instance is kept, and the master's callbacks
//! need not outlive the instance they were given to (FMI 2.0 §2.1.5), so
//! calling its logger then could crash the master.
//!
//! One library holds one registry, shared by every model compiled into it.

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
}
