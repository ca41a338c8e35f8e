//! The FMU-state functions of both layers, once: get, set and free a state, its serialized size,
//! serialize and deserialize it (FMI 2.0, section 2.1.8; FMI 3.0, section 2.3.6), on an
//! instance's own store of states ([`crate::states`]). Each layer's export (`fmi2GetFMUstate`,
//! `fmi3GetFMUState`, ...) looks its instance up with its allowed-call mask and runs the
//! function here as a [`StateCall`]: on the instance, with the export's name and the standard's
//! word for a state (`"FMUstate"` in FMI 2.0, `"FMUState"` in FMI 3.0), which the messages name.

use crate::boundary::{null_message, slice, slice_mut};
pub use crate::hosted::StateHost;
use crate::model::Model;
use crate::states::foreign_state;
use crate::types::{FmuState, OK, Status};

/// One call of an FMU-state function: the instance it works on, the name of the exported
/// function (`fmi2GetFMUstate`, `fmi3GetFMUState`, ...) and the standard's word for a state
/// (`"FMUstate"`, `"FMUState"`), both as the messages name them.
pub struct StateCall<'a, I> {
    inst: &'a mut I,
    function: &'a str,
    word: &'a str,
}

impl<'a, I: StateHost> StateCall<'a, I> {
    /// The call of `function` on `inst`, whose standard calls an FMU state `word`.
    pub fn new(inst: &'a mut I, function: &'a str, word: &'a str) -> Self {
        StateCall {
            inst,
            function,
            word,
        }
    }

    /// Logs `message` as an error with the instance's logger and returns fmiError (the mode is
    /// left as it is, as by the instances' own `error`).
    fn error(&self, message: &str) -> Status {
        self.inst.log().error(message)
    }

    /// The error for a null pointer argument.
    fn null(&self, argument: &str) -> Status {
        self.error(&null_message(self.function, argument))
    }

    /// The error for an FMU state (`argument`) that is not one of the instance's live states.
    fn foreign(&self, argument: &str) -> Status {
        self.error(&foreign_state(self.function, argument))
    }

    /// Get FMU state: the model's state now, into `*state` if that is one of the instance's
    /// live states, else into a new one whose handle is written to `*state`.
    ///
    /// # Safety
    /// A non-null `state` points to a readable and writable FMU-state variable of the importer
    /// (null, or a state this instance returned, which is then overwritten in place).
    pub unsafe fn get(self, state: *mut FmuState) -> Status {
        if state.is_null() {
            return self.null(self.word);
        }
        let (model, states) = self.inst.parts();
        let snap = model.state();
        // SAFETY: state is non-null and points to the importer's FMU-state variable (this
        // function's contract); its value is only compared with this instance's handles.
        unsafe { *state = states.put(*state, snap) };
        OK
    }

    /// Set FMU state: restores the live state `state` of the instance. `state` may be any
    /// value: it is looked up, never trusted.
    pub fn set(self, state: FmuState) -> Status {
        if state.is_null() {
            return self.null(self.word);
        }
        let (model, states) = self.inst.parts();
        match states.get(state) {
            Some(snap) => {
                model.restore(snap);
                OK
            }
            None => self.foreign(self.word),
        }
    }

    /// Free FMU state: frees the live state `*state` of the instance and sets `*state` to null
    /// (a null `*state` is a no-op).
    ///
    /// # Safety
    /// A non-null `state` points to a readable and writable FMU-state variable of the importer
    /// (whose value may be anything: it is only compared with the instance's handles).
    pub unsafe fn free(self, state: *mut FmuState) -> Status {
        if state.is_null() {
            return self.null(self.word);
        }
        // SAFETY: non-null, points to the importer's FMU-state variable (this function's
        // contract).
        let handle = unsafe { *state };
        if handle.is_null() {
            return OK;
        }
        if !self.inst.parts().1.free(handle) {
            return self.foreign(&format!("*{}", self.word));
        }
        // SAFETY: as above.
        unsafe { *state = std::ptr::null_mut() };
        OK
    }

    /// Serialized FMU state size: the number of bytes of the live state `state` serialized,
    /// written to `*size`. `state` may be any value: it is looked up, never trusted.
    ///
    /// # Safety
    /// A non-null `size` points to a writable `size_t`.
    pub unsafe fn serialized_size(self, state: FmuState, size: *mut usize) -> Status {
        if size.is_null() {
            return self.null("size");
        }
        let Some(snap) = self.inst.parts().1.get(state) else {
            return self.foreign(self.word);
        };
        let n = I::Model::encode(snap).len();
        // SAFETY: non-null and writable (this function's contract).
        unsafe { *size = n };
        OK
    }

    /// Serialize FMU state: the live state `state` serialized into the `size` bytes at
    /// `serialized`. `state` may be any value: it is looked up, never trusted.
    ///
    /// # Safety
    /// A non-null `serialized` points to `size` writable bytes.
    pub unsafe fn serialize(self, state: FmuState, serialized: *mut u8, size: usize) -> Status {
        let Some(snap) = self.inst.parts().1.get(state) else {
            return self.foreign(self.word);
        };
        let bytes = I::Model::encode(snap);
        let need = bytes.len();
        if size < need {
            return self.error(&format!(
                "{}: size = {size} is smaller than the {need} bytes of a state",
                self.function
            ));
        }
        // SAFETY: serialized points to size >= need writable bytes (this function's contract).
        let Some(out) = (unsafe { slice_mut(serialized, need) }) else {
            return self.null("serializedState[]");
        };
        out.copy_from_slice(&bytes);
        OK
    }

    /// Deserialize FMU state: the `size` bytes at `serialized` read as a state of the model,
    /// into `*state` if that is one of the instance's live states, else into a new one whose
    /// handle is written to `*state`.
    ///
    /// # Safety
    /// A non-null `serialized` points to `size` readable bytes, and a non-null `state` to a
    /// readable and writable FMU-state variable of the importer (null, or a state this instance
    /// returned, which is then overwritten in place).
    pub unsafe fn deserialize(
        self,
        serialized: *const u8,
        size: usize,
        state: *mut FmuState,
    ) -> Status {
        if state.is_null() {
            return self.null(self.word);
        }
        // SAFETY: serialized points to size bytes (this function's contract).
        let Some(bytes) = (unsafe { slice(serialized, size) }) else {
            return self.null("serializedState[]");
        };
        let (model, states) = self.inst.parts();
        match model.decode(bytes) {
            Ok(snap) => {
                // SAFETY: state is non-null and points to the importer's FMU-state variable
                // (this function's contract); its value is only compared with our handles.
                unsafe { *state = states.put(*state, snap) };
                OK
            }
            Err(e) => self.error(&format!("{}: {e}", self.function)),
        }
    }
}
