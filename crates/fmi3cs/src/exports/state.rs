//! The FMU state (FMI 3.0, section 2.3.6): `fmi3Get/Set/FreeFMUState`,
//! `fmi3SerializedFMUStateSize`, `fmi3SerializeFMUState` and `fmi3DeserializeFMUState`, on
//! `fmi2cs`'s store of states ([`fmi2cs::states`]).

use super::guard::{null, with_instance};
use crate::instance::mask;
use crate::types::*;
use fmi2cs::Model;
use fmi2cs::boundary::{slice, slice_mut};
use fmi2cs::states::foreign_state;

/// # Safety
/// See the module's safety contract: `state` points to a readable and writable `fmi3FMUState`
/// (null, or a state this instance returned, which is then overwritten in place).
pub unsafe fn get_fmu_state<M: Model>(c: Instance, state: *mut FmuState) -> Status {
    const F: &str = "fmi3GetFMUState";
    with_instance::<M>(c, F, mask::FMU_STATE, |inst| {
        if state.is_null() {
            return null(inst, F, "FMUState");
        }
        let snap = inst.model.state();
        // SAFETY: state is non-null and points to the importer's fmi3FMUState variable (this
        // function's contract); its value is only compared with this instance's handles.
        unsafe { *state = inst.states().put(*state, snap) };
        OK
    })
}

/// `c` and `state` may be any values: they are looked up, never trusted.
pub fn set_fmu_state<M: Model>(c: Instance, state: FmuState) -> Status {
    const F: &str = "fmi3SetFMUState";
    with_instance::<M>(c, F, mask::FMU_STATE, |inst| {
        if state.is_null() {
            return null(inst, F, "FMUState");
        }
        match inst.state(state).cloned() {
            Some(snap) => {
                inst.model.restore(&snap);
                OK
            }
            None => inst.error(&foreign_state(F, "FMUState")),
        }
    })
}

/// # Safety
/// See the module's safety contract: `state` points to a readable and writable `fmi3FMUState`
/// (whose value may be anything; null is a no-op).
pub unsafe fn free_fmu_state<M: Model>(c: Instance, state: *mut FmuState) -> Status {
    const F: &str = "fmi3FreeFMUState";
    with_instance::<M>(c, F, mask::FMU_STATE, |inst| {
        if state.is_null() {
            return null(inst, F, "FMUState");
        }
        // SAFETY: non-null, points to the importer's fmi3FMUState variable (this function's
        // contract).
        let handle = unsafe { *state };
        if handle.is_null() {
            return OK;
        }
        if !inst.states().free(handle) {
            return inst.error(&foreign_state(F, "*FMUState"));
        }
        // SAFETY: as above.
        unsafe { *state = std::ptr::null_mut() };
        OK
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
        if size.is_null() {
            return null(inst, F, "size");
        }
        let Some(snap) = inst.state(state) else {
            return inst.error(&foreign_state(F, "FMUState"));
        };
        let n = M::encode(snap).len();
        // SAFETY: non-null and writable (this function's contract).
        unsafe { *size = n };
        OK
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
        let Some(snap) = inst.state(state) else {
            return inst.error(&foreign_state(F, "FMUState"));
        };
        let bytes = M::encode(snap);
        let need = bytes.len();
        if size < need {
            return inst.error(&format!(
                "{F}: size = {size} is smaller than the {need} bytes of a state"
            ));
        }
        // SAFETY: serialized points to size >= need writable bytes (this function's contract).
        let Some(out) = (unsafe { slice_mut(serialized, need) }) else {
            return null(inst, F, "serializedState[]");
        };
        out.copy_from_slice(&bytes);
        OK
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
        if state.is_null() {
            return null(inst, F, "FMUState");
        }
        // SAFETY: serialized points to size bytes (this function's contract).
        let Some(bytes) = (unsafe { slice(serialized, size) }) else {
            return null(inst, F, "serializedState[]");
        };
        match inst.model.decode(bytes) {
            Ok(snap) => {
                // SAFETY: state is non-null and points to the importer's fmi3FMUState variable
                // (this function's contract); its value is only compared with our handles.
                unsafe { *state = inst.states().put(*state, snap) };
                OK
            }
            Err(e) => inst.error(&format!("{F}: {e}")),
        }
    })
}
