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
//! A layer holds one [`Registry`] in a static, shared by every model compiled
//! into the library with it; each version's layer has its own, so that an
//! instance of one version is never taken for one of the other.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Mutex, MutexGuard};

/// Instances alive at once that the lock-free table holds (a power of two).
pub const SLOTS: usize = 1024;

/// A slot never used. (No instance lives at address 0 or 1.)
const EMPTY: usize = 0;
/// A slot whose instance was freed: lookups go on past it, inserts reuse it.
const FREED: usize = 1;

/// A set of live instances' addresses (a layer's is a `static`).
pub struct Registry {
    table: [AtomicUsize; SLOTS],
    /// Live instances beyond the table's [`SLOTS`].
    overflow: Mutex<Vec<usize>>,
    /// `overflow` may be non-empty (so that a miss looks there).
    overflowed: AtomicBool,
}

impl Default for Registry {
    fn default() -> Self {
        Self::new()
    }
}

/// The home slot of `address`: Fibonacci hashing of the address without its
/// alignment bits, which are the same for every instance.
#[inline(always)]
fn home(address: usize) -> usize {
    const BITS: u32 = SLOTS.trailing_zeros();
    ((address >> 4).wrapping_mul(0x9E37_79B9_7F4A_7C15_u64 as usize) >> (usize::BITS - BITS))
        & (SLOTS - 1)
}

impl Registry {
    /// An empty set.
    pub const fn new() -> Self {
        Self {
            table: [const { AtomicUsize::new(EMPTY) }; SLOTS],
            overflow: Mutex::new(Vec::new()),
            overflowed: AtomicBool::new(false),
        }
    }

    /// The slots a search for `address` visits, in order.
    #[inline(always)]
    fn probe(&self, address: usize) -> impl Iterator<Item = &AtomicUsize> {
        let start = home(address);
        (0..SLOTS).map(move |k| &self.table[(start + k) & (SLOTS - 1)])
    }

    fn overflow(&self) -> MutexGuard<'_, Vec<usize>> {
        // (a panic while it was held cannot leave the list inconsistent)
        self.overflow.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Records the instance at `address` as alive (at `fmi2Instantiate`, once it
    /// is fully built).
    pub fn insert(&self, address: usize) {
        debug_assert!(address > FREED);
        for slot in self.probe(address) {
            let mut seen = slot.load(Ordering::Relaxed);
            while seen == EMPTY || seen == FREED {
                match slot.compare_exchange(seen, address, Ordering::Release, Ordering::Relaxed) {
                    Ok(_) => return,
                    Err(now) => seen = now,
                }
            }
        }
        self.overflow().push(address);
        self.overflowed.store(true, Ordering::Release);
    }

    /// Whether an instance lives at `address`.
    #[inline(always)]
    pub fn contains(&self, address: usize) -> bool {
        // Usually in its home slot: the rest of the search is out of line.
        (address > FREED && self.table[home(address)].load(Ordering::Acquire) == address)
            || self.contains_beyond_home(address)
    }

    #[cold]
    #[inline(never)]
    fn contains_beyond_home(&self, address: usize) -> bool {
        if address <= FREED {
            return false;
        }
        for slot in self.probe(address) {
            match slot.load(Ordering::Acquire) {
                seen if seen == address => return true,
                EMPTY => return false,
                _ => {}
            }
        }
        self.overflowed.load(Ordering::Acquire) && self.overflow().contains(&address)
    }

    /// Records the instance at `address` as freed; `false` if it was not alive
    /// (then nobody may free it). Of two threads freeing one instance, one wins.
    pub fn remove(&self, address: usize) -> bool {
        if address <= FREED {
            return false;
        }
        for slot in self.probe(address) {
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
        if !self.overflowed.load(Ordering::Acquire) {
            return false;
        }
        let mut list = self.overflow();
        match list.iter().position(|a| *a == address) {
            Some(i) => {
                list.swap_remove(i);
                true
            }
            None => false,
        }
    }
}

// ---- the last freed instances, for messages --------------------------------

#[cfg(test)]
mod tests {
    use super::*;

    // The tests share one static table with each other: each uses its own
    // addresses, and none asserts on the table as a whole.
    static REGISTRY: Registry = Registry::new();

    fn insert(a: usize) {
        REGISTRY.insert(a)
    }
    fn contains(a: usize) -> bool {
        REGISTRY.contains(a)
    }
    fn remove(a: usize) -> bool {
        REGISTRY.remove(a)
    }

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
