//! The live instances of this binary, of every layer. An `fmi2Component` (or an FMI 3.0
//! `fmi3Instance`) is the address of a boxed instance ([`Instance<M>`] here, `fmi3cs`'s own
//! instance type there); every call looks the address up here before it is dereferenced, so a
//! freed, foreign or random pointer is rejected without being read (the Reference FMUs trust the
//! pointer instead). Each address is recorded with the `TypeId` of its instance type, so in a
//! binary that hosts two models, or one model through both FMI 2.0 and FMI 3.0, an instance of
//! one is never taken for an instance of the other (an `fmi2Component` passed to an `fmi3*`
//! function is not found).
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

/// Addresses of the instances returned by [`register_any`] and not yet [`unregister_any`]ed,
/// with the instance type of each.
static LIVE: Mutex<BTreeMap<usize, TypeId>> = Mutex::new(BTreeMap::new());

/// The set, also after a panic elsewhere poisoned the lock (the set itself is always consistent:
/// every update is a single insert or remove).
fn live() -> MutexGuard<'static, BTreeMap<usize, TypeId>> {
    LIVE.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// Moves `inst` (an instance of any layer) to the heap and records it as live; the address is
/// the handle handed out.
pub fn register_any<T: 'static>(inst: T) -> Component {
    let ptr = Box::into_raw(Box::new(inst));
    live().insert(ptr.addr(), TypeId::of::<T>());
    ptr.cast()
}

/// The instance behind `c` if `c` is a live instance of type `T` in this binary; `None` for
/// null, freed, foreign or random pointers and for instances of another type. Nothing is
/// dereferenced here.
pub fn lookup_any<T: 'static>(c: Component) -> Option<NonNull<T>> {
    let ptr = NonNull::new(c.cast::<T>())?;
    (live().get(&ptr.addr().get()) == Some(&TypeId::of::<T>())).then_some(ptr)
}

/// Removes `c` from the live set and hands back its box; `None` if `c` was not a live instance
/// of type `T`.
pub fn unregister_any<T: 'static>(c: Component) -> Option<Box<T>> {
    let ptr = c.cast::<T>();
    {
        let mut set = live();
        if set.get(&ptr.addr()) != Some(&TypeId::of::<T>()) {
            return None;
        }
        set.remove(&ptr.addr());
        if set.is_empty() {
            // An emptied BTreeMap keeps its root node; an importer that dlcloses the library
            // after freeing every instance would lose it (valgrind: 104 bytes definitely lost).
            *set = BTreeMap::new();
        }
    }
    // SAFETY: the address was in the live set with type T, so `ptr` came from `Box::into_raw`
    // of a `Box<T>` in `register_any` and has not been turned back into a box since (removal
    // from the set happens exactly once, here, under the lock).
    Some(unsafe { Box::from_raw(ptr) })
}

/// [`register_any`] for an FMI 2.0 instance of model `M`.
pub fn register<M: Model>(inst: Instance<M>) -> Component {
    register_any(inst)
}

/// [`lookup_any`] for an FMI 2.0 instance of model `M`.
pub fn lookup<M: Model>(c: Component) -> Option<NonNull<Instance<M>>> {
    lookup_any::<Instance<M>>(c)
}

/// [`unregister_any`] for an FMI 2.0 instance of model `M`.
pub fn unregister<M: Model>(c: Component) -> Option<Box<Instance<M>>> {
    unregister_any::<Instance<M>>(c)
}

/// The number of live instances of every model and layer (for tests).
pub fn live_count() -> usize {
    live().len()
}

/// The number of live FMI 2.0 instances of model `M` (for tests).
pub fn live_count_of<M: Model>() -> usize {
    live_count_of_type::<Instance<M>>()
}

/// The number of live instances of type `T` (for tests).
pub fn live_count_of_type<T: 'static>() -> usize {
    live().values().filter(|&&t| t == TypeId::of::<T>()).count()
}
