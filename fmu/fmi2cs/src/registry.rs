//! The live instances of this binary. An `fmi2Component` is the address of a boxed
//! [`Instance<M>`]; every call looks the address up here before it is dereferenced, so a freed,
//! foreign or random pointer is rejected without being read (the Reference FMUs trust the pointer
//! instead). Each address is recorded with its model's `TypeId`, so in a binary that hosts two
//! models an instance of one is never taken for an instance of the other.
//!
//! The check is by address: after `fmi2FreeInstance` the allocator may hand the same address to a
//! later `fmi2Instantiate`, and a stale pointer then names that new, live instance (sound, but the
//! importer's mistake goes unnoticed). FMI 2.0 forbids calling one instance from two threads at
//! once; the registry does not make that legal, it only keeps each lookup atomic.

use crate::instance::Instance;
use crate::model::Model;
use crate::types::Component;
use std::any::TypeId;
use std::collections::BTreeMap;
use std::ptr::NonNull;
use std::sync::{Mutex, MutexGuard};

/// Addresses of the instances returned by [`register`] and not yet [`unregister`]ed, with the
/// model type of each.
static LIVE: Mutex<BTreeMap<usize, TypeId>> = Mutex::new(BTreeMap::new());

/// The set, also after a panic elsewhere poisoned the lock (the set itself is always consistent:
/// every update is a single insert or remove).
fn live() -> MutexGuard<'static, BTreeMap<usize, TypeId>> {
    LIVE.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// Moves `inst` to the heap and records it as live; the address is the component handed out.
pub fn register<M: Model>(inst: Instance<M>) -> Component {
    let ptr = Box::into_raw(Box::new(inst));
    live().insert(ptr.addr(), TypeId::of::<M>());
    ptr.cast()
}

/// The instance behind `c` if `c` is a live component of model `M` in this binary; `None` for
/// null, freed, foreign or random pointers and for instances of another model. Nothing is
/// dereferenced here.
pub fn lookup<M: Model>(c: Component) -> Option<NonNull<Instance<M>>> {
    let ptr = NonNull::new(c.cast::<Instance<M>>())?;
    (live().get(&ptr.addr().get()) == Some(&TypeId::of::<M>())).then_some(ptr)
}

/// Removes `c` from the live set and hands back its box; `None` if `c` was not a live instance
/// of `M`.
pub fn unregister<M: Model>(c: Component) -> Option<Box<Instance<M>>> {
    let ptr = c.cast::<Instance<M>>();
    {
        let mut set = live();
        if set.get(&ptr.addr()) != Some(&TypeId::of::<M>()) {
            return None;
        }
        set.remove(&ptr.addr());
        if set.is_empty() {
            // An emptied BTreeMap keeps its root node; an importer that dlcloses the library
            // after freeing every instance would lose it (valgrind: 104 bytes definitely lost).
            *set = BTreeMap::new();
        }
    }
    // SAFETY: the address was in the live set, so `ptr` came from `Box::into_raw` in `register`
    // and has not been turned back into a box since (removal from the set happens exactly once,
    // here, under the lock).
    Some(unsafe { Box::from_raw(ptr) })
}

/// The number of live instances of every model (for tests).
pub fn live_count() -> usize {
    live().len()
}

/// The number of live instances of model `M` (for tests).
pub fn live_count_of<M: Model>() -> usize {
    live().values().filter(|&&t| t == TypeId::of::<M>()).count()
}
