//! The live instances of this binary. An `fmi2Component` is the address of a boxed [`Instance`];
//! every call looks the address up here before it is dereferenced, so a freed, foreign or random
//! pointer is rejected without being read (the Reference FMUs trust the pointer instead).
//!
//! The check is by address: after `fmi2FreeInstance` the allocator may hand the same address to a
//! later `fmi2Instantiate`, and a stale pointer then names that new, live instance (sound, but the
//! importer's mistake goes unnoticed). FMI 2.0 forbids calling one instance from two threads at
//! once; the registry does not make that legal, it only keeps each lookup atomic.

use super::instance::Instance;
use super::types::Component;
use std::collections::BTreeSet;
use std::ptr::NonNull;
use std::sync::{Mutex, MutexGuard};

/// Addresses of the instances returned by [`register`] and not yet [`unregister`]ed.
static LIVE: Mutex<BTreeSet<usize>> = Mutex::new(BTreeSet::new());

/// The set, also after a panic elsewhere poisoned the lock (the set itself is always consistent:
/// every update is a single insert or remove).
fn live() -> MutexGuard<'static, BTreeSet<usize>> {
    LIVE.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// Moves `inst` to the heap and records it as live; the address is the component handed out.
pub fn register(inst: Instance) -> Component {
    let ptr = Box::into_raw(Box::new(inst));
    live().insert(ptr.addr());
    ptr.cast()
}

/// The instance behind `c` if `c` is a live component of this binary; `None` for null, freed,
/// foreign or random pointers. Nothing is dereferenced here.
pub fn lookup(c: Component) -> Option<NonNull<Instance>> {
    let ptr = NonNull::new(c.cast::<Instance>())?;
    live().contains(&ptr.addr().get()).then_some(ptr)
}

/// Removes `c` from the live set and hands back its box; `None` if `c` was not live.
pub fn unregister(c: Component) -> Option<Box<Instance>> {
    let ptr = c.cast::<Instance>();
    {
        let mut set = live();
        if !set.remove(&ptr.addr()) {
            return None;
        }
        if set.is_empty() {
            // An emptied BTreeSet keeps its root node; an importer that dlcloses the library
            // after freeing every instance would lose it (valgrind: 104 bytes definitely lost).
            *set = BTreeSet::new();
        }
    }
    // SAFETY: the address was in the live set, so `ptr` came from `Box::into_raw` in `register`
    // and has not been turned back into a box since (removal from the set happens exactly once,
    // here, under the lock).
    Some(unsafe { Box::from_raw(ptr) })
}

/// The number of live instances (for tests).
pub fn live_count() -> usize {
    live().len()
}
