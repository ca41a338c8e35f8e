//! The FMU state (FMI 2.0, section 2.1.8): `fmi2Get/Set/FreeFMUstate`,
//! `fmi2SerializedFMUstateSize`, `fmi2SerializeFMUstate` and `fmi2DeSerializeFMUstate`, on the
//! instance's own store of states ([`crate::states`]).

use super::guard::{null, with_instance};
use crate::boundary::{slice, slice_mut};
use crate::instance::mask;
use crate::model::Model;
use crate::states::foreign_state;
use crate::types::*;

/// # Safety
/// See the module's safety contract: `state` points to a readable and writable `fmi2FMUstate`
/// (null, or a state this instance returned, which is then overwritten in place).
pub unsafe fn get_fmu_state<M: Model>(c: Component, state: *mut FmuState) -> Status {
    const F: &str = "fmi2GetFMUstate";
    with_instance::<M>(c, F, mask::FMU_STATE, |inst| {
        if state.is_null() {
            return null(inst, F, "FMUstate");
        }
        let snap = inst.model.state();
        // SAFETY: state is non-null and points to the importer's fmi2FMUstate variable (this
        // function's contract); its value is only compared with this instance's handles.
        unsafe { *state = inst.put_state(*state, snap) };
        OK
    })
}

/// `c` and `state` may be any values: they are looked up, never trusted.
pub fn set_fmu_state<M: Model>(c: Component, state: FmuState) -> Status {
    const F: &str = "fmi2SetFMUstate";
    with_instance::<M>(c, F, mask::FMU_STATE, |inst| {
        if state.is_null() {
            return null(inst, F, "FMUstate");
        }
        match inst.state(state).cloned() {
            Some(snap) => {
                inst.model.restore(&snap);
                OK
            }
            None => inst.error(&foreign_state(F, "FMUstate")),
        }
    })
}

/// # Safety
/// See the module's safety contract: `state` points to a readable and writable `fmi2FMUstate`
/// (whose value may be anything; null is a no-op).
pub unsafe fn free_fmu_state<M: Model>(c: Component, state: *mut FmuState) -> Status {
    const F: &str = "fmi2FreeFMUstate";
    with_instance::<M>(c, F, mask::FMU_STATE, |inst| {
        if state.is_null() {
            return null(inst, F, "FMUstate");
        }
        // SAFETY: non-null, points to the importer's fmi2FMUstate variable (this function's
        // contract).
        let handle = unsafe { *state };
        if handle.is_null() {
            return OK;
        }
        if !inst.free_state(handle) {
            return inst.error(&foreign_state(F, "*FMUstate"));
        }
        // SAFETY: as above.
        unsafe { *state = std::ptr::null_mut() };
        OK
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
        if size.is_null() {
            return null(inst, F, "size");
        }
        let Some(snap) = inst.state(state) else {
            return inst.error(&foreign_state(F, "FMUstate"));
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
    c: Component,
    state: FmuState,
    serialized: *mut u8,
    size: usize,
) -> Status {
    const F: &str = "fmi2SerializeFMUstate";
    with_instance::<M>(c, F, mask::FMU_STATE, |inst| {
        let Some(snap) = inst.state(state) else {
            return inst.error(&foreign_state(F, "FMUstate"));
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
/// readable and writable `fmi2FMUstate`.
pub unsafe fn deserialize_fmu_state<M: Model>(
    c: Component,
    serialized: *const u8,
    size: usize,
    state: *mut FmuState,
) -> Status {
    const F: &str = "fmi2DeSerializeFMUstate";
    with_instance::<M>(c, F, mask::FMU_STATE, |inst| {
        if state.is_null() {
            return null(inst, F, "FMUstate");
        }
        // SAFETY: serialized points to size bytes (this function's contract).
        let Some(bytes) = (unsafe { slice(serialized, size) }) else {
            return null(inst, F, "serializedState[]");
        };
        match inst.model.decode(bytes) {
            Ok(snap) => {
                // SAFETY: state is non-null and points to the importer's fmi2FMUstate variable
                // (this function's contract); its value is only compared with our handles.
                unsafe { *state = inst.put_state(*state, snap) };
                OK
            }
            Err(e) => inst.error(&format!("{F}: {e}")),
        }
    })
}
