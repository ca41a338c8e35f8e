//! The FMU states of one instance (`fmi2FMUstate`, `fmi3FMUState`): the store both layers keep
//! per instance. A state is only ever looked up here, by the address handed out as its handle, so
//! a freed state, one of another instance or a random pointer is simply not found (never
//! dereferenced); all are freed with the store.

use crate::types::FmuState;
use std::collections::BTreeMap;

/// The live FMU states of one instance, by handle.
pub struct States<S> {
    slots: BTreeMap<usize, Box<Slot<S>>>,
}

/// A boxed FMU state. The byte makes every box non-zero-sized, so each has its own address
/// (the handle) even for a model whose state is a zero-sized type.
struct Slot<S> {
    state: S,
    _nonzero: u8,
}

impl<S> Default for States<S> {
    fn default() -> Self {
        States {
            slots: BTreeMap::new(),
        }
    }
}

impl<S> States<S> {
    /// Stores `state`: into `reuse` if that is one of the live states (FMI's "*FMUState is not
    /// NULL": overwritten in place), else into a new one; returns the handle.
    pub fn put(&mut self, reuse: FmuState, state: S) -> FmuState {
        if let Some(existing) = self.slots.get_mut(&reuse.addr()) {
            existing.state = state;
            return reuse;
        }
        let mut boxed = Box::new(Slot { state, _nonzero: 0 });
        // The box's address is the handle; moving the box into the map does not move its content.
        let handle: FmuState = (&raw mut *boxed).cast();
        self.slots.insert(handle.addr(), boxed);
        handle
    }

    /// The live state `s`; `None` for null, freed, foreign or random handles.
    pub fn get(&self, s: FmuState) -> Option<&S> {
        self.slots.get(&s.addr()).map(|b| &b.state)
    }

    /// Frees the live state `s`; `false` if `s` is not one.
    pub fn free(&mut self, s: FmuState) -> bool {
        self.slots.remove(&s.addr()).is_some()
    }

    /// The number of live states.
    pub fn len(&self) -> usize {
        self.slots.len()
    }

    /// Whether there is no live state.
    pub fn is_empty(&self) -> bool {
        self.slots.is_empty()
    }
}

/// The message for an FMU state that is not one of this instance's live states.
pub fn foreign_state(function: &str, argument: &str) -> String {
    format!(
        "{function}: {argument} is not a live FMU state of this instance (null, already freed, \
         made by another instance, or not an FMU state at all)"
    )
}
