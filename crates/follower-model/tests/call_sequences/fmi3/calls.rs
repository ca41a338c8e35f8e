//! The FMI 3.0 calls a sequence is made of ([`Call`]: the `fmi3*` functions with valid and
//! invalid arguments, the unsupported ones by feature) and the proptest strategies that draw
//! them.

use follower_model::vars::{K_FLAT, VARIABLES, Vr};
use proptest::prelude::*;

/// An instance argument: the i-th most recent FMI 3.0 instance of this sequence (live or freed),
/// null, the test's own memory, or a live FMI 2.0 component of the same binary.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Inst {
    Recent(usize),
    Null,
    Foreign,
    Fmi2,
}

/// An FMU state argument: the i-th most recent handle of this sequence, that plus one byte, null,
/// or the test's own memory.
#[derive(Debug, Clone, Copy)]
pub(crate) enum StateRef {
    Recent(usize),
    Shifted(usize),
    Null,
    Foreign,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Token {
    Good,
    Guid,
    Null,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Path {
    Good,
    Missing,
    Null,
}

/// Unsupported functions (one per feature) and a getter of a type without variables.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Other {
    EnterEventMode,
    EnterStepMode,
    EnterConfigurationMode,
    SetTime,
    GetClock,
    GetOutputDerivatives,
    GetNumberOfVariableDependencies,
    GetBoolean { nvr: usize },
    SetString { nvr: usize },
}

#[derive(Debug, Clone)]
pub(crate) enum Call {
    Instantiate {
        token: Token,
        path: Path,
        event_mode: bool,
        logger: bool,
        logging_on: bool,
    },
    Free(Inst),
    SetDebugLogging {
        c: Inst,
        on: bool,
        categories: Vec<Option<&'static str>>,
    },
    EnterInit {
        c: Inst,
        start: f64,
        stop: Option<f64>,
    },
    ExitInit(Inst),
    Terminate(Inst),
    Reset(Inst),
    GetFloat64 {
        c: Inst,
        vrs: Vec<u32>,
        n_delta: isize,
        null_vr: bool,
        null_value: bool,
    },
    SetFloat64 {
        c: Inst,
        vrs: Vec<u32>,
        values: Vec<f64>,
        n_delta: isize,
        null_value: bool,
    },
    GetInt32 {
        c: Inst,
        vrs: Vec<u32>,
        n_delta: isize,
    },
    DoStep {
        c: Inst,
        offset: f64,
        h: f64,
        null_out: bool,
    },
    GetState {
        c: Inst,
        slot: Option<StateRef>,
    },
    SetState {
        c: Inst,
        s: StateRef,
    },
    FreeState {
        c: Inst,
        slot: Option<StateRef>,
    },
    RoundTrip {
        c: Inst,
        s: StateRef,
    },
    Derivative {
        c: Inst,
        adjoint: bool,
        unknowns: Vec<u32>,
        knowns: Vec<u32>,
        n_seed_delta: isize,
    },
    Other {
        c: Inst,
        which: Other,
    },
}

/// The value reference of `time` and of the array K.
pub(crate) const TIME: u32 = VARIABLES.len() as u32;
pub(crate) const K3: u32 = K_FLAT[0].raw();

pub(crate) fn inst() -> impl Strategy<Value = Inst> {
    prop_oneof![
        12 => Just(Inst::Recent(0)),
        4 => (1..4usize).prop_map(Inst::Recent),
        1 => Just(Inst::Null),
        1 => Just(Inst::Foreign),
        1 => Just(Inst::Fmi2),
    ]
}

pub(crate) fn state_ref() -> impl Strategy<Value = StateRef> {
    prop_oneof![
        8 => (0..4usize).prop_map(StateRef::Recent),
        1 => (0..4usize).prop_map(StateRef::Shifted),
        1 => Just(StateRef::Null),
        1 => Just(StateRef::Foreign),
    ]
}

/// Value references: the FMI 3.0 ones (K, the scalars, time), K's later elements (no FMI 3.0
/// value references) and beyond.
pub(crate) fn vr() -> impl Strategy<Value = u32> {
    prop_oneof![
        2 => Just(K3),
        6 => 8..TIME,
        1 => Just(TIME),
        1 => 1..8u32,
        1 => TIME + 1..TIME + 5,
    ]
}

pub(crate) fn real() -> impl Strategy<Value = f64> {
    prop_oneof![
        8 => -3.0..3.0f64,
        1 => Just(0.0),
        1 => Just(-1e-300),
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(1e300),
    ]
}

pub(crate) fn n_delta() -> impl Strategy<Value = isize> {
    prop_oneof![10 => Just(0isize), 1 => Just(-1isize), 1 => Just(1isize)]
}

pub(crate) fn other() -> impl Strategy<Value = Other> {
    prop_oneof![
        Just(Other::EnterEventMode),
        Just(Other::EnterStepMode),
        Just(Other::EnterConfigurationMode),
        Just(Other::SetTime),
        Just(Other::GetClock),
        Just(Other::GetOutputDerivatives),
        Just(Other::GetNumberOfVariableDependencies),
        (0..2usize).prop_map(|nvr| Other::GetBoolean { nvr }),
        (0..2usize).prop_map(|nvr| Other::SetString { nvr }),
    ]
}

pub(crate) fn call() -> impl Strategy<Value = Call> {
    let instantiate = (
        prop_oneof![8 => Just(Token::Good), 1 => Just(Token::Guid), 1 => Just(Token::Null)],
        prop_oneof![8 => Just(Path::Good), 1 => Just(Path::Missing), 1 => Just(Path::Null)],
        prop::bool::weighted(0.1),
        prop::bool::weighted(0.9),
        any::<bool>(),
    )
        .prop_map(
            |(token, path, event_mode, logger, logging_on)| Call::Instantiate {
                token,
                path,
                event_mode,
                logger,
                logging_on,
            },
        );
    let category = prop_oneof![
        4 => Just(Some("logEvents")),
        4 => Just(Some("logStatusError")),
        2 => Just(Some("logStatusWarning")),
        1 => Just(Some("logNothing")),
        1 => Just(None),
    ];
    prop_oneof![
        3 => instantiate,
        1 => inst().prop_map(Call::Free),
        1 => (inst(), any::<bool>(), prop::collection::vec(category, 0..3))
            .prop_map(|(c, on, categories)| Call::SetDebugLogging { c, on, categories }),
        3 => (inst(), prop_oneof![8 => -2.0..2.0f64, 1 => Just(f64::NAN)],
              prop::option::weighted(0.3, prop_oneof![8 => 0.0..5.0f64, 1 => Just(-10.0)]))
            .prop_map(|(c, start, stop)| Call::EnterInit { c, start, stop }),
        3 => inst().prop_map(Call::ExitInit),
        1 => inst().prop_map(Call::Terminate),
        1 => inst().prop_map(Call::Reset),
        6 => (inst(), prop::collection::vec(vr(), 0..4), n_delta(), prop::bool::weighted(0.05),
              prop::bool::weighted(0.05))
            .prop_map(|(c, vrs, n_delta, null_vr, null_value)| Call::GetFloat64 {
                c, vrs, n_delta, null_vr, null_value,
            }),
        6 => (inst(), prop::collection::vec(vr(), 0..3), prop::collection::vec(real(), 12),
              n_delta(), prop::bool::weighted(0.05))
            .prop_map(|(c, vrs, values, n_delta, null_value)| Call::SetFloat64 {
                c, vrs, values, n_delta, null_value,
            }),
        2 => (inst(), prop::collection::vec(prop_oneof![3 => Just(Vr::Limited.raw()), 1 => vr()], 0..3),
              n_delta())
            .prop_map(|(c, vrs, n_delta)| Call::GetInt32 { c, vrs, n_delta }),
        6 => (inst(),
              prop_oneof![8 => Just(0.0), 1 => Just(1e-12), 1 => Just(-1e-6), 1 => Just(f64::NAN)],
              prop_oneof![8 => 0.001..0.2f64, 1 => Just(0.0), 1 => Just(-0.1), 1 => Just(1e308),
                          1 => Just(f64::INFINITY), 1 => Just(3.0)],
              prop::bool::weighted(0.05))
            .prop_map(|(c, offset, h, null_out)| Call::DoStep { c, offset, h, null_out }),
        2 => (inst(), prop::option::weighted(0.9, state_ref()))
            .prop_map(|(c, slot)| Call::GetState { c, slot }),
        2 => (inst(), state_ref()).prop_map(|(c, s)| Call::SetState { c, s }),
        1 => (inst(), prop::option::weighted(0.9, state_ref()))
            .prop_map(|(c, slot)| Call::FreeState { c, slot }),
        1 => (inst(), state_ref()).prop_map(|(c, s)| Call::RoundTrip { c, s }),
        2 => (inst(), any::<bool>(),
              prop::collection::vec(prop_oneof![4 => 23..31u32, 1 => vr()], 0..3),
              prop::collection::vec(prop_oneof![4 => 17..23u32, 1 => vr()], 0..3), n_delta())
            .prop_map(|(c, adjoint, unknowns, knowns, n_seed_delta)| Call::Derivative {
                c, adjoint, unknowns, knowns, n_seed_delta,
            }),
        1 => (inst(), other()).prop_map(|(c, which)| Call::Other { c, which }),
    ]
}
