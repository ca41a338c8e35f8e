//! The FMU state (FMI 2.0, section 2.1.8): `fmi2Get/Set/FreeFMUstate`,
//! `fmi2SerializedFMUstateSize`, `fmi2SerializeFMUstate` and `fmi2DeSerializeFMUstate`, on the
//! instance's own store of states ([`crate::states`]): each is the function of
//! [`crate::state_calls`] (shared with FMI 3.0) on the instance, with FMI 2.0's name and word for
//! a state in its messages.

use super::guard::with_instance;
use crate::instance::mask;
use crate::model::Model;
use crate::state_calls::StateCall;
use crate::types::*;

/// FMI 2.0's word for an FMU state, in the messages.
const WORD: &str = "FMUstate";

/// # Safety
/// See the module's safety contract: `state` points to a readable and writable `fmi2FMUstate`
/// (null, or a state this instance returned, which is then overwritten in place).
pub unsafe fn get_fmu_state<M: Model>(c: Component, state: *mut FmuState) -> Status {
    const F: &str = "fmi2GetFMUstate";
    with_instance::<M>(c, F, mask::FMU_STATE, |inst| {
        // SAFETY: forwarded with this function's contract.
        unsafe { StateCall::new(inst, F, WORD).get(state) }
    })
}

/// `c` and `state` may be any values: they are looked up, never trusted.
pub fn set_fmu_state<M: Model>(c: Component, state: FmuState) -> Status {
    const F: &str = "fmi2SetFMUstate";
    with_instance::<M>(c, F, mask::FMU_STATE, |inst| {
        StateCall::new(inst, F, WORD).set(state)
    })
}

/// # Safety
/// See the module's safety contract: `state` points to a readable and writable `fmi2FMUstate`
/// (whose value may be anything; null is a no-op).
pub unsafe fn free_fmu_state<M: Model>(c: Component, state: *mut FmuState) -> Status {
    const F: &str = "fmi2FreeFMUstate";
    with_instance::<M>(c, F, mask::FMU_STATE, |inst| {
        // SAFETY: forwarded with this function's contract.
        unsafe { StateCall::new(inst, F, WORD).free(state) }
    })
}

/// # Safety
/// See the module's safety contract: `size` points to a writable `size_t`.
pub unsafe fn serialized_fmu_state_size<M: Model>(
    c: Component,
    state: FmuState,
    size: *mut usize,
) -> Status {
    const F: &str = "fmi2SerializedFMUstateSize";
    with_instance::<M>(c, F, mask::FMU_STATE, |inst| {
        // SAFETY: forwarded with this function's contract.
        unsafe { StateCall::new(inst, F, WORD).serialized_size(state, size) }
    })
}

/// # Safety
/// See the module's safety contract: `serialized` points to `size` writable bytes.
pub unsafe fn serialize_fmu_state<M: Model>(
    c: Component,
    state: FmuState,
    serialized: *mut u8,
    size: usize,
) -> Status {
    const F: &str = "fmi2SerializeFMUstate";
    with_instance::<M>(c, F, mask::FMU_STATE, |inst| {
        // SAFETY: forwarded with this function's contract.
        unsafe { StateCall::new(inst, F, WORD).serialize(state, serialized, size) }
    })
}

/// # Safety
/// See the module's safety contract: `serialized` points to `size` bytes and `state` to a
/// readable and writable `fmi2FMUstate`.
pub unsafe fn deserialize_fmu_state<M: Model>(
    c: Component,
    serialized: *const u8,
    size: usize,
    state: *mut FmuState,
) -> Status {
    const F: &str = "fmi2DeSerializeFMUstate";
    with_instance::<M>(c, F, mask::FMU_STATE, |inst| {
        // SAFETY: forwarded with this function's contract.
        unsafe { StateCall::new(inst, F, WORD).deserialize(serialized, size, state) }
    })
}
