//! The FMU state (FMI 3.0, section 2.3.6): `fmi3Get/Set/FreeFMUState`,
//! `fmi3SerializedFMUStateSize`, `fmi3SerializeFMUState` and `fmi3DeserializeFMUState`, on
//! `fmi2cs`'s store of states ([`fmi2cs::states`]): each is the function of
//! [`fmi2cs::state_calls`] (shared with FMI 2.0) on the instance, with FMI 3.0's name and word
//! for a state in its messages.

use super::guard::with_instance;
use crate::instance::mask;
use crate::types::*;
use fmi2cs::Model;
use fmi2cs::state_calls::StateCall;

/// FMI 3.0's word for an FMU state, in the messages.
const WORD: &str = "FMUState";

/// # Safety
/// See the module's safety contract: `state` points to a readable and writable `fmi3FMUState`
/// (null, or a state this instance returned, which is then overwritten in place).
pub unsafe fn get_fmu_state<M: Model>(c: Instance, state: *mut FmuState) -> Status {
    const F: &str = "fmi3GetFMUState";
    with_instance::<M>(c, F, mask::FMU_STATE, |inst| {
        // SAFETY: forwarded with this function's contract.
        unsafe { StateCall::new(inst, F, WORD).get(state) }
    })
}

/// `c` and `state` may be any values: they are looked up, never trusted.
pub fn set_fmu_state<M: Model>(c: Instance, state: FmuState) -> Status {
    const F: &str = "fmi3SetFMUState";
    with_instance::<M>(c, F, mask::FMU_STATE, |inst| {
        StateCall::new(inst, F, WORD).set(state)
    })
}

/// # Safety
/// See the module's safety contract: `state` points to a readable and writable `fmi3FMUState`
/// (whose value may be anything; null is a no-op).
pub unsafe fn free_fmu_state<M: Model>(c: Instance, state: *mut FmuState) -> Status {
    const F: &str = "fmi3FreeFMUState";
    with_instance::<M>(c, F, mask::FMU_STATE, |inst| {
        // SAFETY: forwarded with this function's contract.
        unsafe { StateCall::new(inst, F, WORD).free(state) }
    })
}

/// # Safety
/// See the module's safety contract: `size` points to a writable `size_t`.
pub unsafe fn serialized_fmu_state_size<M: Model>(
    c: Instance,
    state: FmuState,
    size: *mut usize,
) -> Status {
    const F: &str = "fmi3SerializedFMUStateSize";
    with_instance::<M>(c, F, mask::FMU_STATE, |inst| {
        // SAFETY: forwarded with this function's contract.
        unsafe { StateCall::new(inst, F, WORD).serialized_size(state, size) }
    })
}

/// # Safety
/// See the module's safety contract: `serialized` points to `size` writable bytes.
pub unsafe fn serialize_fmu_state<M: Model>(
    c: Instance,
    state: FmuState,
    serialized: *mut Byte,
    size: usize,
) -> Status {
    const F: &str = "fmi3SerializeFMUState";
    with_instance::<M>(c, F, mask::FMU_STATE, |inst| {
        // SAFETY: forwarded with this function's contract.
        unsafe { StateCall::new(inst, F, WORD).serialize(state, serialized, size) }
    })
}

/// # Safety
/// See the module's safety contract: `serialized` points to `size` bytes and `state` to a
/// readable and writable `fmi3FMUState`.
pub unsafe fn deserialize_fmu_state<M: Model>(
    c: Instance,
    serialized: *const Byte,
    size: usize,
    state: *mut FmuState,
) -> Status {
    const F: &str = "fmi3DeserializeFMUState";
    with_instance::<M>(c, F, mask::FMU_STATE, |inst| {
        // SAFETY: forwarded with this function's contract.
        unsafe { StateCall::new(inst, F, WORD).deserialize(serialized, size, state) }
    })
}
