//! A generic FMI 2.0 co-simulation layer: everything of an FMU that does not depend on the model
//! (the Reference FMUs' `fmi2Functions.c`), hosting a model through the [`Model`] trait (their
//! `model.c`). It is also the home of what the FMI 3.0 layer `fmi3cs` shares with it: the
//! [`Model`] trait itself (one model, both layers), the [`registry`] of live instances, logging
//! ([`log`]), the FMU-state store ([`states`]) and the FMU-state functions on it
//! ([`state_calls`]), the C boundary ([`boundary`]: lookup, masks, `catch_unwind`, pointer
//! arguments) and the checks of a communication step ([`step`]).
//!
//! - [`Model`]: what a model has: its variable table ([`Variable`]; static, or built from the
//!   resources at instantiate, with the GUID, for a model such as a scenario's world), get/set by
//!   value reference, `do_step(t, h)`, its serializable FMU state, optional directional derivatives, and the
//!   validation of a communication step size;
//! - [`instance`]: one instance: the FMI 2.0 co-simulation state machine with its allowed-call
//!   masks, logging by category ([`log`]), the instance's FMU states;
//! - [`registry`]: the live instances, so a freed or foreign component is rejected without being
//!   dereferenced;
//! - [`exports`]: the `fmi2*` functions, generic over the model; [`export_fmi2!`] turns them into
//!   the `#[no_mangle] extern "C"` symbols of one model's cdylib (generic functions cannot be
//!   exported, so the model crate invokes the macro once);
//! - [`types`]: the C types of the FMI 2.0 headers; [`uri`]: the `file:` resource location.
// Every unsafe block states why it is sound (checked by clippy with -D warnings).
#![warn(clippy::undocumented_unsafe_blocks)]

pub mod boundary;
pub mod exports;
pub mod hosted;
pub mod instance;
pub mod log;
pub mod model;
pub mod registry;
pub mod state_calls;
pub mod states;
pub mod step;
pub mod types;
pub mod uri;

pub use log::{Log, LogCategory};
pub use model::{Array, Causality, Model, VarType, Variability, Variable};

/// Exports the FMI 2.0 co-simulation functions for the model type `$model` (a type implementing
/// [`Model`]): one `#[no_mangle] pub unsafe extern "C" fn fmi2*` per function of the standard,
/// each forwarding to [`exports`]. Invoke it once per cdylib, e.g. in a module `exports` (as the
/// follower's cdylib crate `formation-follower` does):
///
/// ```ignore
/// fmi2cs::export_fmi2!(crate::FollowerModel);
/// ```
///
/// The exported functions' safety contract is the one of [`exports`].
#[macro_export]
macro_rules! export_fmi2 {
    ($model:ty) => {
        use ::std::ffi::{c_char as __c_char, c_int as __c_int};
        use $crate::types::{
            Boolean as __Boolean, CallbackFunctions as __CallbackFunctions,
            Component as __Component, FmuState as __FmuState, Status as __Status,
            ValueReference as __Vr,
        };

        #[unsafe(no_mangle)]
        pub extern "C" fn fmi2GetTypesPlatform() -> *const __c_char {
            $crate::exports::get_types_platform()
        }

        #[unsafe(no_mangle)]
        pub extern "C" fn fmi2GetVersion() -> *const __c_char {
            $crate::exports::get_version()
        }

        /// # Safety
        /// See the safety contract of `fmi2cs::exports`.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2SetDebugLogging(
            c: __Component,
            logging_on: __Boolean,
            n_categories: usize,
            categories: *const *const __c_char,
        ) -> __Status {
            // SAFETY: forwarded with this function's contract.
            unsafe {
                $crate::exports::set_debug_logging::<$model>(
                    c,
                    logging_on,
                    n_categories,
                    categories,
                )
            }
        }

        /// # Safety
        /// See the safety contract of `fmi2cs::exports`.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2Instantiate(
            instance_name: *const __c_char,
            fmu_type: __c_int,
            fmu_guid: *const __c_char,
            fmu_resource_location: *const __c_char,
            functions: *const __CallbackFunctions,
            visible: __Boolean,
            logging_on: __Boolean,
        ) -> __Component {
            // SAFETY: forwarded with this function's contract.
            unsafe {
                $crate::exports::instantiate::<$model>(
                    instance_name,
                    fmu_type,
                    fmu_guid,
                    fmu_resource_location,
                    functions,
                    visible,
                    logging_on,
                )
            }
        }

        /// # Safety
        /// See the safety contract of `fmi2cs::exports`.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2FreeInstance(c: __Component) {
            $crate::exports::free_instance::<$model>(c)
        }

        /// # Safety
        /// See the safety contract of `fmi2cs::exports`.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2SetupExperiment(
            c: __Component,
            tolerance_defined: __Boolean,
            tolerance: f64,
            start_time: f64,
            stop_time_defined: __Boolean,
            stop_time: f64,
        ) -> __Status {
            $crate::exports::setup_experiment::<$model>(
                c,
                tolerance_defined,
                tolerance,
                start_time,
                stop_time_defined,
                stop_time,
            )
        }

        /// # Safety
        /// See the safety contract of `fmi2cs::exports`.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2EnterInitializationMode(c: __Component) -> __Status {
            $crate::exports::enter_initialization_mode::<$model>(c)
        }

        /// # Safety
        /// See the safety contract of `fmi2cs::exports`.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2ExitInitializationMode(c: __Component) -> __Status {
            $crate::exports::exit_initialization_mode::<$model>(c)
        }

        /// # Safety
        /// See the safety contract of `fmi2cs::exports`.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2Terminate(c: __Component) -> __Status {
            $crate::exports::terminate::<$model>(c)
        }

        /// # Safety
        /// See the safety contract of `fmi2cs::exports`.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2Reset(c: __Component) -> __Status {
            $crate::exports::reset::<$model>(c)
        }

        /// # Safety
        /// See the safety contract of `fmi2cs::exports`.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2GetReal(
            c: __Component,
            vr: *const __Vr,
            nvr: usize,
            value: *mut f64,
        ) -> __Status {
            // SAFETY: forwarded with this function's contract.
            unsafe { $crate::exports::get_real::<$model>(c, vr, nvr, value) }
        }

        /// # Safety
        /// See the safety contract of `fmi2cs::exports`.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2SetReal(
            c: __Component,
            vr: *const __Vr,
            nvr: usize,
            value: *const f64,
        ) -> __Status {
            // SAFETY: forwarded with this function's contract.
            unsafe { $crate::exports::set_real::<$model>(c, vr, nvr, value) }
        }

        /// # Safety
        /// See the safety contract of `fmi2cs::exports`.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2GetInteger(
            c: __Component,
            vr: *const __Vr,
            nvr: usize,
            value: *mut __c_int,
        ) -> __Status {
            // SAFETY: forwarded with this function's contract.
            unsafe { $crate::exports::get_integer::<$model>(c, vr, nvr, value) }
        }

        /// # Safety
        /// See the safety contract of `fmi2cs::exports`.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2SetInteger(
            c: __Component,
            vr: *const __Vr,
            nvr: usize,
            value: *const __c_int,
        ) -> __Status {
            // SAFETY: forwarded with this function's contract.
            unsafe { $crate::exports::set_integer::<$model>(c, vr, nvr, value) }
        }

        /// # Safety
        /// See the safety contract of `fmi2cs::exports`.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2GetBoolean(
            c: __Component,
            vr: *const __Vr,
            nvr: usize,
            value: *mut __Boolean,
        ) -> __Status {
            // SAFETY: forwarded with this function's contract.
            unsafe { $crate::exports::get_boolean::<$model>(c, vr, nvr, value) }
        }

        /// # Safety
        /// See the safety contract of `fmi2cs::exports`.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2SetBoolean(
            c: __Component,
            vr: *const __Vr,
            nvr: usize,
            value: *const __Boolean,
        ) -> __Status {
            // SAFETY: forwarded with this function's contract.
            unsafe { $crate::exports::set_boolean::<$model>(c, vr, nvr, value) }
        }

        /// # Safety
        /// See the safety contract of `fmi2cs::exports`.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2GetString(
            c: __Component,
            vr: *const __Vr,
            nvr: usize,
            value: *mut *const __c_char,
        ) -> __Status {
            // SAFETY: forwarded with this function's contract.
            unsafe { $crate::exports::get_string::<$model>(c, vr, nvr, value) }
        }

        /// # Safety
        /// See the safety contract of `fmi2cs::exports`.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2SetString(
            c: __Component,
            vr: *const __Vr,
            nvr: usize,
            value: *const *const __c_char,
        ) -> __Status {
            // SAFETY: forwarded with this function's contract.
            unsafe { $crate::exports::set_string::<$model>(c, vr, nvr, value) }
        }

        /// # Safety
        /// See the safety contract of `fmi2cs::exports`.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2GetFMUstate(
            c: __Component,
            state: *mut __FmuState,
        ) -> __Status {
            // SAFETY: forwarded with this function's contract.
            unsafe { $crate::exports::get_fmu_state::<$model>(c, state) }
        }

        /// # Safety
        /// See the safety contract of `fmi2cs::exports`.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2SetFMUstate(c: __Component, state: __FmuState) -> __Status {
            $crate::exports::set_fmu_state::<$model>(c, state)
        }

        /// # Safety
        /// See the safety contract of `fmi2cs::exports`.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2FreeFMUstate(
            c: __Component,
            state: *mut __FmuState,
        ) -> __Status {
            // SAFETY: forwarded with this function's contract.
            unsafe { $crate::exports::free_fmu_state::<$model>(c, state) }
        }

        /// # Safety
        /// See the safety contract of `fmi2cs::exports`.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
            c: __Component,
            state: __FmuState,
            size: *mut usize,
        ) -> __Status {
            // SAFETY: forwarded with this function's contract.
            unsafe { $crate::exports::serialized_fmu_state_size::<$model>(c, state, size) }
        }

        /// # Safety
        /// See the safety contract of `fmi2cs::exports`.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2SerializeFMUstate(
            c: __Component,
            state: __FmuState,
            serialized: *mut u8,
            size: usize,
        ) -> __Status {
            // SAFETY: forwarded with this function's contract.
            unsafe { $crate::exports::serialize_fmu_state::<$model>(c, state, serialized, size) }
        }

        /// # Safety
        /// See the safety contract of `fmi2cs::exports`.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
            c: __Component,
            serialized: *const u8,
            size: usize,
            state: *mut __FmuState,
        ) -> __Status {
            // SAFETY: forwarded with this function's contract.
            unsafe { $crate::exports::deserialize_fmu_state::<$model>(c, serialized, size, state) }
        }

        /// # Safety
        /// See the safety contract of `fmi2cs::exports`.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
            c: __Component,
            v_unknown_ref: *const __Vr,
            n_unknown: usize,
            v_known_ref: *const __Vr,
            n_known: usize,
            dv_known: *const f64,
            dv_unknown: *mut f64,
        ) -> __Status {
            // SAFETY: forwarded with this function's contract.
            unsafe {
                $crate::exports::get_directional_derivative::<$model>(
                    c,
                    v_unknown_ref,
                    n_unknown,
                    v_known_ref,
                    n_known,
                    dv_known,
                    dv_unknown,
                )
            }
        }

        /// # Safety
        /// See the safety contract of `fmi2cs::exports`.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
            c: __Component,
            vr: *const __Vr,
            nvr: usize,
            order: *const __c_int,
            value: *const f64,
        ) -> __Status {
            $crate::exports::set_real_input_derivatives::<$model>(c, vr, nvr, order, value)
        }

        /// # Safety
        /// See the safety contract of `fmi2cs::exports`.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
            c: __Component,
            vr: *const __Vr,
            nvr: usize,
            order: *const __c_int,
            value: *mut f64,
        ) -> __Status {
            $crate::exports::get_real_output_derivatives::<$model>(c, vr, nvr, order, value)
        }

        /// # Safety
        /// See the safety contract of `fmi2cs::exports`.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2DoStep(
            c: __Component,
            current_communication_point: f64,
            communication_step_size: f64,
            no_set_fmu_state_prior: __Boolean,
        ) -> __Status {
            $crate::exports::do_step::<$model>(
                c,
                current_communication_point,
                communication_step_size,
                no_set_fmu_state_prior,
            )
        }

        /// # Safety
        /// See the safety contract of `fmi2cs::exports`.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2CancelStep(c: __Component) -> __Status {
            $crate::exports::cancel_step::<$model>(c)
        }

        /// # Safety
        /// See the safety contract of `fmi2cs::exports`.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2GetStatus(
            c: __Component,
            kind: __c_int,
            value: *mut __Status,
        ) -> __Status {
            // SAFETY: forwarded with this function's contract.
            unsafe { $crate::exports::get_status::<$model>(c, kind, value) }
        }

        /// # Safety
        /// See the safety contract of `fmi2cs::exports`.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2GetRealStatus(
            c: __Component,
            kind: __c_int,
            value: *mut f64,
        ) -> __Status {
            // SAFETY: forwarded with this function's contract.
            unsafe { $crate::exports::get_real_status::<$model>(c, kind, value) }
        }

        /// # Safety
        /// See the safety contract of `fmi2cs::exports`.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2GetIntegerStatus(
            c: __Component,
            kind: __c_int,
            value: *mut __c_int,
        ) -> __Status {
            // SAFETY: forwarded with this function's contract.
            unsafe { $crate::exports::get_integer_status::<$model>(c, kind, value) }
        }

        /// # Safety
        /// See the safety contract of `fmi2cs::exports`.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2GetBooleanStatus(
            c: __Component,
            kind: __c_int,
            value: *mut __Boolean,
        ) -> __Status {
            // SAFETY: forwarded with this function's contract.
            unsafe { $crate::exports::get_boolean_status::<$model>(c, kind, value) }
        }

        /// # Safety
        /// See the safety contract of `fmi2cs::exports`.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2GetStringStatus(
            c: __Component,
            kind: __c_int,
            value: *mut *const __c_char,
        ) -> __Status {
            // SAFETY: forwarded with this function's contract.
            unsafe { $crate::exports::get_string_status::<$model>(c, kind, value) }
        }
    };
}
