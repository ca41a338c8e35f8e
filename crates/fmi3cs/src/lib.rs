//! A generic FMI 3.0 co-simulation layer beside `fmi2cs` (the Reference FMUs' `fmi3Functions.c`
//! to a model's `model.c`), hosting the same model trait, [`fmi2cs::Model`]: a model written for
//! the FMI 2.0 layer is served through FMI 3.0 unchanged, and what both layers share lives once in
//! `fmi2cs` (the registry of live instances, logging, the FMU-state store, the C boundary with
//! `catch_unwind`, the checks of a communication step, the rule for settable variables).
//!
//! - [`table`]: the FMI 3.0 variable table derived from the model's one table and its arrays
//!   ([`fmi2cs::Model::arrays`]), with the independent variable `time`;
//! - [`instance`]: one instance: the FMI 3.0 co-simulation state machine (without event mode)
//!   with its allowed-call masks;
//! - [`exports`]: the `fmi3*` functions, generic over the model; [`export_fmi3!`] turns them, and
//!   the functions of the features this layer does not provide (Model Exchange, Scheduled
//!   Execution, clocks, event mode, configuration mode, output derivatives, per-element
//!   dependencies: fmi3Error with a message), into the `#[no_mangle] extern "C"` symbols of one
//!   model's cdylib: every function of `fmi3Functions.h`;
//! - [`types`]: the C types of the FMI 3.0 headers.
// Every unsafe block states why it is sound (checked by clippy with -D warnings).
#![warn(clippy::undocumented_unsafe_blocks)]

pub mod exports;
pub mod instance;
pub mod table;
pub mod types;

/// Why the unsupported functions of [`export_fmi3!`] refuse, by feature (each message is
/// `{function}: not supported: {why}`).
pub mod unsupported {
    pub const MODEL_EXCHANGE: &str =
        "Model Exchange: this FMU implements Co-Simulation only (fmi3InstantiateCoSimulation)";
    pub const SCHEDULED_EXECUTION: &str =
        "Scheduled Execution: this FMU implements Co-Simulation only (fmi3InstantiateCoSimulation)";
    pub const EVENT_MODE: &str = "event mode: this FMU declares hasEventMode=\"false\" (it has no \
         events; fmi3ExitInitializationMode enters Step Mode)";
    pub const CLOCKS: &str = "clocks: this FMU has no Clock variables";
    pub const CONFIGURATION: &str = "configuration mode: this FMU has no structural parameters";
    pub const DEPENDENCIES: &str = "per-element dependencies: this FMU declares \
         providesPerElementDependencies=\"false\" (its dependencies are in ModelStructure)";
    pub const OUTPUT_DERIVATIVES: &str =
        "output derivatives: this FMU declares maxOutputDerivativeOrder=\"0\"";
}

/// Exports the FMI 3.0 functions for the model type `$model` (a type implementing
/// [`fmi2cs::Model`]): one `#[no_mangle] extern "C" fn fmi3*` per function of
/// `fmi3Functions.h`, each forwarding to [`exports`]. Invoke it once per cdylib, beside
/// `fmi2cs::export_fmi2!` if the binary serves both versions (the symbol names differ; the
/// instances of the two layers are told apart by the registry):
///
/// ```ignore
/// fmi3cs::export_fmi3!(crate::FollowerModel);
/// ```
///
/// The exported functions' safety contract is the one of [`exports`].
#[macro_export]
macro_rules! export_fmi3 {
    (@unsupported $model:ty, $why:expr, $name:ident ( $($arg:ident : $ty:ty),* ) ) => {
        /// Not supported: returns fmi3Error with a log message; no argument is read.
        #[unsafe(no_mangle)]
        pub extern "C" fn $name(instance: __Instance $(, $arg: $ty)*) -> __Status {
            $(let _ = $arg;)*
            $crate::exports::unsupported::<$model>(instance, stringify!($name), $why)
        }
    };
    (@none $model:ty, $name:ident, $mask:ident, $tyname:literal, $vty:ty) => {
        /// # Safety
        /// See the safety contract of `fmi3cs::exports`.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name(
            instance: __Instance,
            value_references: *const __Vr,
            n_value_references: usize,
            values: $vty,
            n_values: usize,
        ) -> __Status {
            let _ = values;
            // SAFETY: forwarded with this function's contract.
            unsafe {
                $crate::exports::no_variables_of_type::<$model>(
                    instance,
                    stringify!($name),
                    $crate::instance::mask::$mask,
                    $tyname,
                    value_references,
                    n_value_references,
                    n_values,
                )
            }
        }
    };
    ($model:ty) => {
        use ::std::ffi::c_char as __c_char;
        use $crate::types::{
            Binary as __Binary, Boolean as __Boolean, CEnum as __CEnum,
            ClockUpdateCallback as __ClockUpdate, FmiString as __String, FmuState as __FmuState,
            Instance as __Instance, InstanceEnvironment as __Env,
            IntermediateUpdateCallback as __IntermediateUpdate,
            LogMessageCallback as __LogMessage, PreemptionCallback as __Preemption,
            Status as __Status, ValueReference as __Vr,
        };

        #[unsafe(no_mangle)]
        pub extern "C" fn fmi3GetVersion() -> *const __c_char {
            $crate::exports::get_version()
        }

        /// # Safety
        /// See the safety contract of `fmi3cs::exports`.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi3SetDebugLogging(
            instance: __Instance,
            logging_on: __Boolean,
            n_categories: usize,
            categories: *const __String,
        ) -> __Status {
            // SAFETY: forwarded with this function's contract.
            unsafe {
                $crate::exports::set_debug_logging::<$model>(
                    instance,
                    logging_on,
                    n_categories,
                    categories,
                )
            }
        }

        /// Not supported: logs why through `log_message` and returns null.
        ///
        /// # Safety
        /// `log_message`, if any, is an `fmi3LogMessageCallback` for `instance_environment`.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi3InstantiateModelExchange(
            _instance_name: __String,
            _instantiation_token: __String,
            _resource_path: __String,
            _visible: __Boolean,
            _logging_on: __Boolean,
            instance_environment: __Env,
            log_message: __LogMessage,
        ) -> __Instance {
            // SAFETY: forwarded with this function's contract.
            unsafe {
                $crate::exports::instantiate_unsupported(
                    "fmi3InstantiateModelExchange",
                    instance_environment,
                    log_message,
                )
            }
        }

        /// # Safety
        /// See the safety contract of `fmi3cs::exports`.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
            instance_name: __String,
            instantiation_token: __String,
            resource_path: __String,
            visible: __Boolean,
            logging_on: __Boolean,
            event_mode_used: __Boolean,
            early_return_allowed: __Boolean,
            required_intermediate_variables: *const __Vr,
            n_required_intermediate_variables: usize,
            instance_environment: __Env,
            log_message: __LogMessage,
            intermediate_update: __IntermediateUpdate,
        ) -> __Instance {
            // SAFETY: forwarded with this function's contract.
            unsafe {
                $crate::exports::instantiate_co_simulation::<$model>(
                    $crate::exports::InstantiateCoSimulationArgs {
                        instance_name,
                        instantiation_token,
                        resource_path,
                        visible,
                        logging_on,
                        event_mode_used,
                        early_return_allowed,
                        required_intermediate_variables,
                        n_required_intermediate_variables,
                        instance_environment,
                        log_message,
                        intermediate_update,
                    },
                )
            }
        }

        /// Not supported: logs why through `log_message` and returns null.
        ///
        /// # Safety
        /// `log_message`, if any, is an `fmi3LogMessageCallback` for `instance_environment`.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
            _instance_name: __String,
            _instantiation_token: __String,
            _resource_path: __String,
            _visible: __Boolean,
            _logging_on: __Boolean,
            instance_environment: __Env,
            log_message: __LogMessage,
            _clock_update: __ClockUpdate,
            _lock_preemption: __Preemption,
            _unlock_preemption: __Preemption,
        ) -> __Instance {
            // SAFETY: forwarded with this function's contract.
            unsafe {
                $crate::exports::instantiate_unsupported(
                    "fmi3InstantiateScheduledExecution",
                    instance_environment,
                    log_message,
                )
            }
        }

        #[unsafe(no_mangle)]
        pub extern "C" fn fmi3FreeInstance(instance: __Instance) {
            $crate::exports::free_instance::<$model>(instance)
        }

        #[unsafe(no_mangle)]
        pub extern "C" fn fmi3EnterInitializationMode(
            instance: __Instance,
            tolerance_defined: __Boolean,
            tolerance: f64,
            start_time: f64,
            stop_time_defined: __Boolean,
            stop_time: f64,
        ) -> __Status {
            $crate::exports::enter_initialization_mode::<$model>(
                instance,
                tolerance_defined,
                tolerance,
                start_time,
                stop_time_defined,
                stop_time,
            )
        }

        #[unsafe(no_mangle)]
        pub extern "C" fn fmi3ExitInitializationMode(instance: __Instance) -> __Status {
            $crate::exports::exit_initialization_mode::<$model>(instance)
        }

        #[unsafe(no_mangle)]
        pub extern "C" fn fmi3Terminate(instance: __Instance) -> __Status {
            $crate::exports::terminate::<$model>(instance)
        }

        #[unsafe(no_mangle)]
        pub extern "C" fn fmi3Reset(instance: __Instance) -> __Status {
            $crate::exports::reset::<$model>(instance)
        }

        /// # Safety
        /// See the safety contract of `fmi3cs::exports`.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi3GetFloat64(
            instance: __Instance,
            value_references: *const __Vr,
            n_value_references: usize,
            values: *mut f64,
            n_values: usize,
        ) -> __Status {
            // SAFETY: forwarded with this function's contract.
            unsafe {
                $crate::exports::get_float64::<$model>(
                    instance,
                    value_references,
                    n_value_references,
                    values,
                    n_values,
                )
            }
        }

        /// # Safety
        /// See the safety contract of `fmi3cs::exports`.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi3SetFloat64(
            instance: __Instance,
            value_references: *const __Vr,
            n_value_references: usize,
            values: *const f64,
            n_values: usize,
        ) -> __Status {
            // SAFETY: forwarded with this function's contract.
            unsafe {
                $crate::exports::set_float64::<$model>(
                    instance,
                    value_references,
                    n_value_references,
                    values,
                    n_values,
                )
            }
        }

        /// # Safety
        /// See the safety contract of `fmi3cs::exports`.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi3GetInt32(
            instance: __Instance,
            value_references: *const __Vr,
            n_value_references: usize,
            values: *mut i32,
            n_values: usize,
        ) -> __Status {
            // SAFETY: forwarded with this function's contract.
            unsafe {
                $crate::exports::get_int32::<$model>(
                    instance,
                    value_references,
                    n_value_references,
                    values,
                    n_values,
                )
            }
        }

        /// # Safety
        /// See the safety contract of `fmi3cs::exports`.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi3SetInt32(
            instance: __Instance,
            value_references: *const __Vr,
            n_value_references: usize,
            values: *const i32,
            n_values: usize,
        ) -> __Status {
            // SAFETY: forwarded with this function's contract.
            unsafe {
                $crate::exports::set_int32::<$model>(
                    instance,
                    value_references,
                    n_value_references,
                    values,
                    n_values,
                )
            }
        }

        /// # Safety
        /// See the safety contract of `fmi3cs::exports`.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi3GetBoolean(
            instance: __Instance,
            value_references: *const __Vr,
            n_value_references: usize,
            values: *mut __Boolean,
            n_values: usize,
        ) -> __Status {
            // SAFETY: forwarded with this function's contract.
            unsafe {
                $crate::exports::get_boolean::<$model>(
                    instance,
                    value_references,
                    n_value_references,
                    values,
                    n_values,
                )
            }
        }

        /// # Safety
        /// See the safety contract of `fmi3cs::exports`.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi3SetBoolean(
            instance: __Instance,
            value_references: *const __Vr,
            n_value_references: usize,
            values: *const __Boolean,
            n_values: usize,
        ) -> __Status {
            // SAFETY: forwarded with this function's contract.
            unsafe {
                $crate::exports::set_boolean::<$model>(
                    instance,
                    value_references,
                    n_value_references,
                    values,
                    n_values,
                )
            }
        }

        $crate::export_fmi3!(@none $model, fmi3GetFloat32, GET, "Float32", *mut f32);
        $crate::export_fmi3!(@none $model, fmi3GetInt8, GET, "Int8", *mut i8);
        $crate::export_fmi3!(@none $model, fmi3GetUInt8, GET, "UInt8", *mut u8);
        $crate::export_fmi3!(@none $model, fmi3GetInt16, GET, "Int16", *mut i16);
        $crate::export_fmi3!(@none $model, fmi3GetUInt16, GET, "UInt16", *mut u16);
        $crate::export_fmi3!(@none $model, fmi3GetUInt32, GET, "UInt32", *mut u32);
        $crate::export_fmi3!(@none $model, fmi3GetInt64, GET, "Int64", *mut i64);
        $crate::export_fmi3!(@none $model, fmi3GetUInt64, GET, "UInt64", *mut u64);
        $crate::export_fmi3!(@none $model, fmi3GetString, GET, "String", *mut __String);
        $crate::export_fmi3!(@none $model, fmi3SetFloat32, SET, "Float32", *const f32);
        $crate::export_fmi3!(@none $model, fmi3SetInt8, SET, "Int8", *const i8);
        $crate::export_fmi3!(@none $model, fmi3SetUInt8, SET, "UInt8", *const u8);
        $crate::export_fmi3!(@none $model, fmi3SetInt16, SET, "Int16", *const i16);
        $crate::export_fmi3!(@none $model, fmi3SetUInt16, SET, "UInt16", *const u16);
        $crate::export_fmi3!(@none $model, fmi3SetUInt32, SET, "UInt32", *const u32);
        $crate::export_fmi3!(@none $model, fmi3SetInt64, SET, "Int64", *const i64);
        $crate::export_fmi3!(@none $model, fmi3SetUInt64, SET, "UInt64", *const u64);
        $crate::export_fmi3!(@none $model, fmi3SetString, SET, "String", *const __String);

        /// # Safety
        /// See the safety contract of `fmi3cs::exports`.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi3GetBinary(
            instance: __Instance,
            value_references: *const __Vr,
            n_value_references: usize,
            _value_sizes: *mut usize,
            _values: *mut __Binary,
            n_values: usize,
        ) -> __Status {
            // SAFETY: forwarded with this function's contract.
            unsafe {
                $crate::exports::no_variables_of_type::<$model>(
                    instance,
                    "fmi3GetBinary",
                    $crate::instance::mask::GET,
                    "Binary",
                    value_references,
                    n_value_references,
                    n_values,
                )
            }
        }

        /// # Safety
        /// See the safety contract of `fmi3cs::exports`.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi3SetBinary(
            instance: __Instance,
            value_references: *const __Vr,
            n_value_references: usize,
            _value_sizes: *const usize,
            _values: *const __Binary,
            n_values: usize,
        ) -> __Status {
            // SAFETY: forwarded with this function's contract.
            unsafe {
                $crate::exports::no_variables_of_type::<$model>(
                    instance,
                    "fmi3SetBinary",
                    $crate::instance::mask::SET,
                    "Binary",
                    value_references,
                    n_value_references,
                    n_values,
                )
            }
        }

        /// # Safety
        /// See the safety contract of `fmi3cs::exports`.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi3GetFMUState(
            instance: __Instance,
            state: *mut __FmuState,
        ) -> __Status {
            // SAFETY: forwarded with this function's contract.
            unsafe { $crate::exports::get_fmu_state::<$model>(instance, state) }
        }

        #[unsafe(no_mangle)]
        pub extern "C" fn fmi3SetFMUState(instance: __Instance, state: __FmuState) -> __Status {
            $crate::exports::set_fmu_state::<$model>(instance, state)
        }

        /// # Safety
        /// See the safety contract of `fmi3cs::exports`.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi3FreeFMUState(
            instance: __Instance,
            state: *mut __FmuState,
        ) -> __Status {
            // SAFETY: forwarded with this function's contract.
            unsafe { $crate::exports::free_fmu_state::<$model>(instance, state) }
        }

        /// # Safety
        /// See the safety contract of `fmi3cs::exports`.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi3SerializedFMUStateSize(
            instance: __Instance,
            state: __FmuState,
            size: *mut usize,
        ) -> __Status {
            // SAFETY: forwarded with this function's contract.
            unsafe { $crate::exports::serialized_fmu_state_size::<$model>(instance, state, size) }
        }

        /// # Safety
        /// See the safety contract of `fmi3cs::exports`.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi3SerializeFMUState(
            instance: __Instance,
            state: __FmuState,
            serialized: *mut u8,
            size: usize,
        ) -> __Status {
            // SAFETY: forwarded with this function's contract.
            unsafe {
                $crate::exports::serialize_fmu_state::<$model>(instance, state, serialized, size)
            }
        }

        /// # Safety
        /// See the safety contract of `fmi3cs::exports`.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi3DeserializeFMUState(
            instance: __Instance,
            serialized: *const u8,
            size: usize,
            state: *mut __FmuState,
        ) -> __Status {
            // SAFETY: forwarded with this function's contract.
            unsafe {
                $crate::exports::deserialize_fmu_state::<$model>(instance, serialized, size, state)
            }
        }

        /// # Safety
        /// See the safety contract of `fmi3cs::exports`.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi3GetDirectionalDerivative(
            instance: __Instance,
            unknowns: *const __Vr,
            n_unknowns: usize,
            knowns: *const __Vr,
            n_knowns: usize,
            seed: *const f64,
            n_seed: usize,
            sensitivity: *mut f64,
            n_sensitivity: usize,
        ) -> __Status {
            // SAFETY: forwarded with this function's contract.
            unsafe {
                $crate::exports::get_directional_derivative::<$model>(
                    instance,
                    $crate::exports::DerivativeArrays {
                        unknowns,
                        n_unknowns,
                        knowns,
                        n_knowns,
                        seed,
                        n_seed,
                        sensitivity,
                        n_sensitivity,
                    },
                )
            }
        }

        /// # Safety
        /// See the safety contract of `fmi3cs::exports`.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi3GetAdjointDerivative(
            instance: __Instance,
            unknowns: *const __Vr,
            n_unknowns: usize,
            knowns: *const __Vr,
            n_knowns: usize,
            seed: *const f64,
            n_seed: usize,
            sensitivity: *mut f64,
            n_sensitivity: usize,
        ) -> __Status {
            // SAFETY: forwarded with this function's contract.
            unsafe {
                $crate::exports::get_adjoint_derivative::<$model>(
                    instance,
                    $crate::exports::DerivativeArrays {
                        unknowns,
                        n_unknowns,
                        knowns,
                        n_knowns,
                        seed,
                        n_seed,
                        sensitivity,
                        n_sensitivity,
                    },
                )
            }
        }

        /// # Safety
        /// See the safety contract of `fmi3cs::exports`.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi3DoStep(
            instance: __Instance,
            current_communication_point: f64,
            communication_step_size: f64,
            no_set_fmu_state_prior_to_current_point: __Boolean,
            event_handling_needed: *mut __Boolean,
            terminate_simulation: *mut __Boolean,
            early_return: *mut __Boolean,
            last_successful_time: *mut f64,
        ) -> __Status {
            // SAFETY: forwarded with this function's contract.
            unsafe {
                $crate::exports::do_step::<$model>(
                    instance,
                    $crate::exports::DoStepArgs {
                        current_communication_point,
                        communication_step_size,
                        no_set_fmu_state_prior_to_current_point,
                        event_handling_needed,
                        terminate_simulation,
                        early_return,
                        last_successful_time,
                    },
                )
            }
        }

        // Event mode (hasEventMode="false").
        $crate::export_fmi3!(@unsupported $model, $crate::unsupported::EVENT_MODE,
            fmi3EnterEventMode());
        $crate::export_fmi3!(@unsupported $model, $crate::unsupported::EVENT_MODE,
            fmi3EnterStepMode());
        $crate::export_fmi3!(@unsupported $model, $crate::unsupported::EVENT_MODE,
            fmi3EvaluateDiscreteStates());
        $crate::export_fmi3!(@unsupported $model, $crate::unsupported::EVENT_MODE,
            fmi3UpdateDiscreteStates(
                discrete_states_need_update: *mut __Boolean,
                terminate_simulation: *mut __Boolean,
                nominals_changed: *mut __Boolean,
                values_changed: *mut __Boolean,
                next_event_time_defined: *mut __Boolean,
                next_event_time: *mut f64
            ));
        // Configuration mode (no structural parameters).
        $crate::export_fmi3!(@unsupported $model, $crate::unsupported::CONFIGURATION,
            fmi3EnterConfigurationMode());
        $crate::export_fmi3!(@unsupported $model, $crate::unsupported::CONFIGURATION,
            fmi3ExitConfigurationMode());
        // Per-element dependencies.
        $crate::export_fmi3!(@unsupported $model, $crate::unsupported::DEPENDENCIES,
            fmi3GetNumberOfVariableDependencies(value_reference: __Vr, n_dependencies: *mut usize));
        $crate::export_fmi3!(@unsupported $model, $crate::unsupported::DEPENDENCIES,
            fmi3GetVariableDependencies(
                dependent: __Vr,
                element_indices_of_dependent: *mut usize,
                independents: *mut __Vr,
                element_indices_of_independents: *mut usize,
                dependency_kinds: *mut __CEnum,
                n_dependencies: usize
            ));
        // Output derivatives.
        $crate::export_fmi3!(@unsupported $model, $crate::unsupported::OUTPUT_DERIVATIVES,
            fmi3GetOutputDerivatives(
                value_references: *const __Vr,
                n_value_references: usize,
                orders: *const i32,
                values: *mut f64,
                n_values: usize
            ));
        // Clocks.
        $crate::export_fmi3!(@unsupported $model, $crate::unsupported::CLOCKS,
            fmi3GetClock(value_references: *const __Vr, n_value_references: usize, values: *mut bool));
        $crate::export_fmi3!(@unsupported $model, $crate::unsupported::CLOCKS,
            fmi3SetClock(value_references: *const __Vr, n_value_references: usize, values: *const bool));
        $crate::export_fmi3!(@unsupported $model, $crate::unsupported::CLOCKS,
            fmi3GetIntervalDecimal(
                value_references: *const __Vr,
                n_value_references: usize,
                intervals: *mut f64,
                qualifiers: *mut __CEnum
            ));
        $crate::export_fmi3!(@unsupported $model, $crate::unsupported::CLOCKS,
            fmi3GetIntervalFraction(
                value_references: *const __Vr,
                n_value_references: usize,
                counters: *mut u64,
                resolutions: *mut u64,
                qualifiers: *mut __CEnum
            ));
        $crate::export_fmi3!(@unsupported $model, $crate::unsupported::CLOCKS,
            fmi3GetShiftDecimal(value_references: *const __Vr, n_value_references: usize, shifts: *mut f64));
        $crate::export_fmi3!(@unsupported $model, $crate::unsupported::CLOCKS,
            fmi3GetShiftFraction(
                value_references: *const __Vr,
                n_value_references: usize,
                counters: *mut u64,
                resolutions: *mut u64
            ));
        $crate::export_fmi3!(@unsupported $model, $crate::unsupported::CLOCKS,
            fmi3SetIntervalDecimal(value_references: *const __Vr, n_value_references: usize, intervals: *const f64));
        $crate::export_fmi3!(@unsupported $model, $crate::unsupported::CLOCKS,
            fmi3SetIntervalFraction(
                value_references: *const __Vr,
                n_value_references: usize,
                counters: *const u64,
                resolutions: *const u64
            ));
        $crate::export_fmi3!(@unsupported $model, $crate::unsupported::CLOCKS,
            fmi3SetShiftDecimal(value_references: *const __Vr, n_value_references: usize, shifts: *const f64));
        $crate::export_fmi3!(@unsupported $model, $crate::unsupported::CLOCKS,
            fmi3SetShiftFraction(
                value_references: *const __Vr,
                n_value_references: usize,
                counters: *const u64,
                resolutions: *const u64
            ));
        // Model Exchange.
        $crate::export_fmi3!(@unsupported $model, $crate::unsupported::MODEL_EXCHANGE,
            fmi3EnterContinuousTimeMode());
        $crate::export_fmi3!(@unsupported $model, $crate::unsupported::MODEL_EXCHANGE,
            fmi3CompletedIntegratorStep(
                no_set_fmu_state_prior_to_current_point: __Boolean,
                enter_event_mode: *mut __Boolean,
                terminate_simulation: *mut __Boolean
            ));
        $crate::export_fmi3!(@unsupported $model, $crate::unsupported::MODEL_EXCHANGE,
            fmi3SetTime(time: f64));
        $crate::export_fmi3!(@unsupported $model, $crate::unsupported::MODEL_EXCHANGE,
            fmi3SetContinuousStates(continuous_states: *const f64, n_continuous_states: usize));
        $crate::export_fmi3!(@unsupported $model, $crate::unsupported::MODEL_EXCHANGE,
            fmi3GetContinuousStateDerivatives(derivatives: *mut f64, n_continuous_states: usize));
        $crate::export_fmi3!(@unsupported $model, $crate::unsupported::MODEL_EXCHANGE,
            fmi3GetEventIndicators(event_indicators: *mut f64, n_event_indicators: usize));
        $crate::export_fmi3!(@unsupported $model, $crate::unsupported::MODEL_EXCHANGE,
            fmi3GetContinuousStates(continuous_states: *mut f64, n_continuous_states: usize));
        $crate::export_fmi3!(@unsupported $model, $crate::unsupported::MODEL_EXCHANGE,
            fmi3GetNominalsOfContinuousStates(nominals: *mut f64, n_continuous_states: usize));
        $crate::export_fmi3!(@unsupported $model, $crate::unsupported::MODEL_EXCHANGE,
            fmi3GetNumberOfEventIndicators(n_event_indicators: *mut usize));
        $crate::export_fmi3!(@unsupported $model, $crate::unsupported::MODEL_EXCHANGE,
            fmi3GetNumberOfContinuousStates(n_continuous_states: *mut usize));
        // Scheduled Execution.
        $crate::export_fmi3!(@unsupported $model, $crate::unsupported::SCHEDULED_EXECUTION,
            fmi3ActivateModelPartition(clock_reference: __Vr, activation_time: f64));
    };
}
