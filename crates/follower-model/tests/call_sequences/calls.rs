//! The FMI 2.0 calls a sequence is made of ([`Call`], one variant per `fmi2*` function or
//! group, with valid and invalid arguments) and the proptest strategies that draw them.

use proptest::prelude::*;
use std::ffi::c_int;

/// An instance argument: the i-th most recently instantiated component of this sequence (live,
/// or freed and so dangling), null, or a block of the test's own memory.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Inst {
    Recent(usize),
    Null,
    Foreign,
}

/// An FMU state argument: the i-th most recent handle any instance returned in this sequence,
/// that handle plus one byte (a corrupted pointer), null, or the test's own memory.
#[derive(Debug, Clone, Copy)]
pub(crate) enum StateRef {
    Recent(usize),
    Shifted(usize),
    Null,
    Foreign,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Guid {
    Good,
    Wrong,
    Null,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Resource {
    Good,
    Missing,
    NotFile,
    Null,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Functions {
    WithLogger,
    NoLogger,
    Null,
}

#[derive(Debug, Clone)]
pub(crate) struct InstantiateArgs {
    pub(crate) named: bool,
    pub(crate) fmu_type: c_int,
    pub(crate) guid: Guid,
    pub(crate) resource: Resource,
    pub(crate) functions: Functions,
    pub(crate) logging_on: bool,
}

/// `fmi2Get/SetBoolean` (the one Boolean, `in_envelope`, is an output), `fmi2Get/SetString` (no variables).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Absent {
    GetBoolean,
    SetBoolean,
    GetString,
    SetString,
}

/// A corruption of a serialized state (offsets from docs/fmu.md's table).
#[derive(Debug, Clone, Copy)]
pub(crate) enum Corrupt {
    None,
    Magic(usize),
    Version,
    Guid(usize),
    Count,
    Flags(u8),
    /// Slot 0 is the time, slot k >= 1 the k-th stored value.
    Value(usize, f64),
    Truncate(usize),
    Extend(usize),
    /// A null buffer pointer with this size.
    NullPointer(usize),
}

/// The output pointer of `fmi2Get*Status`.
#[derive(Debug, Clone, Copy)]
pub(crate) enum StatusFn {
    Status,
    Real,
    Integer,
    Boolean,
    String,
}

#[derive(Debug, Clone)]
pub(crate) enum Call {
    GetTypesPlatform,
    GetVersion,
    SetDebugLogging {
        c: Inst,
        on: bool,
        /// `None`: a null array with this many categories.
        categories: Result<Vec<Option<&'static str>>, usize>,
    },
    Instantiate(InstantiateArgs),
    FreeInstance(Inst),
    SetupExperiment {
        c: Inst,
        start: f64,
        stop: Option<f64>,
    },
    EnterInitializationMode(Inst),
    ExitInitializationMode(Inst),
    Terminate(Inst),
    Reset(Inst),
    GetReal {
        c: Inst,
        vrs: Vec<u32>,
        null_vr: bool,
        null_value: bool,
    },
    SetReal {
        c: Inst,
        pairs: Vec<(u32, f64)>,
        null_vr: bool,
        null_value: bool,
    },
    GetInteger {
        c: Inst,
        vrs: Vec<u32>,
        null_vr: bool,
        null_value: bool,
    },
    SetInteger {
        c: Inst,
        pairs: Vec<(u32, i32)>,
        null_vr: bool,
        null_value: bool,
    },
    Absent {
        which: Absent,
        c: Inst,
        vrs: Vec<u32>,
        null_vr: bool,
        null_value: bool,
    },
    GetFmuState {
        c: Inst,
        /// `None`: a null `FMUstate*`; else the value the importer's variable holds.
        slot: Option<StateRef>,
    },
    SetFmuState {
        c: Inst,
        s: StateRef,
    },
    FreeFmuState {
        c: Inst,
        slot: Option<StateRef>,
    },
    SerializedSize {
        c: Inst,
        s: StateRef,
        null_size: bool,
    },
    Serialize {
        c: Inst,
        s: StateRef,
        /// Room given relative to the needed size; `None`: a null buffer (with enough room).
        room: Option<isize>,
    },
    Deserialize {
        c: Inst,
        buffer: usize,
        corrupt: Corrupt,
        slot: Option<StateRef>,
    },
    DirectionalDerivative {
        c: Inst,
        unknown: Vec<u32>,
        known: Vec<(u32, f64)>,
        null_unknown: bool,
    },
    SetRealInputDerivatives(Inst),
    GetRealOutputDerivatives(Inst),
    DoStep {
        c: Inst,
        /// Offset of the communication point from the FMU's time, in units of max(|t|, 1).
        offset: f64,
        h: f64,
    },
    CancelStep(Inst),
    GetStatus {
        c: Inst,
        which: StatusFn,
        kind: c_int,
        null_value: bool,
    },
}

pub(crate) fn inst() -> impl Strategy<Value = Inst> {
    prop_oneof![
        10 => Just(Inst::Recent(0)),
        4 => (1..4usize).prop_map(Inst::Recent),
        1 => Just(Inst::Null),
        1 => Just(Inst::Foreign),
    ]
}

pub(crate) fn state_ref() -> impl Strategy<Value = StateRef> {
    prop_oneof![
        8 => (0..4usize).prop_map(StateRef::Recent),
        1 => (0..4usize).prop_map(StateRef::Shifted),
        2 => Just(StateRef::Null),
        1 => Just(StateRef::Foreign),
    ]
}

/// Value references: every variable's, and unknown ones.
pub(crate) fn vr() -> impl Strategy<Value = u32> {
    prop_oneof![
        12 => 0..32u32,
        1 => prop::sample::select(vec![32u32, 33, 1000, u32::MAX]),
    ]
}

/// Reals: ordinary, zero, negative, huge, NaN and Inf.
pub(crate) fn real() -> impl Strategy<Value = f64> {
    prop::sample::select(vec![
        0.5,
        0.5,
        0.2,
        -1.0,
        0.0,
        1e6,
        1e300,
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
    ])
}

pub(crate) fn step_size() -> impl Strategy<Value = f64> {
    prop::sample::select(vec![
        0.01,
        0.01,
        0.01,
        0.5,
        1e-300,
        0.0,
        -0.01,
        1e300,
        f64::MAX,
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
    ])
}

pub(crate) fn offset() -> impl Strategy<Value = f64> {
    prop::sample::select(vec![
        0.0,
        0.0,
        0.0,
        0.0,
        1e-12,
        -1e-12,
        1e-6,
        -1.0,
        f64::NAN,
    ])
}

pub(crate) fn null_flag() -> impl Strategy<Value = bool> {
    prop::bool::weighted(0.05)
}

pub(crate) fn instantiate_args() -> impl Strategy<Value = InstantiateArgs> {
    (
        prop::bool::weighted(0.97),
        prop::sample::select(vec![1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 0, 2]),
        prop::sample::select(
            vec![Guid::Good; 14]
                .into_iter()
                .chain([Guid::Wrong, Guid::Null])
                .collect::<Vec<_>>(),
        ),
        prop::sample::select(
            vec![Resource::Good; 14]
                .into_iter()
                .chain([Resource::Missing, Resource::NotFile, Resource::Null])
                .collect::<Vec<_>>(),
        ),
        prop::sample::select(
            vec![Functions::WithLogger; 10]
                .into_iter()
                .chain([Functions::NoLogger, Functions::Null])
                .collect::<Vec<_>>(),
        ),
        any::<bool>(),
    )
        .prop_map(
            |(named, fmu_type, guid, resource, functions, logging_on)| InstantiateArgs {
                named,
                fmu_type,
                guid,
                resource,
                functions,
                logging_on,
            },
        )
}

pub(crate) fn corrupt() -> impl Strategy<Value = Corrupt> {
    prop_oneof![
        6 => Just(Corrupt::None),
        1 => (0..8usize).prop_map(Corrupt::Magic),
        1 => Just(Corrupt::Version),
        1 => (0..38usize).prop_map(Corrupt::Guid),
        1 => Just(Corrupt::Count),
        1 => any::<u8>().prop_map(Corrupt::Flags),
        3 => ((0..24usize), real()).prop_map(|(k, x)| Corrupt::Value(k, x)),
        1 => (0..300usize).prop_map(Corrupt::Truncate),
        1 => (1..9usize).prop_map(Corrupt::Extend),
        1 => (0..3usize).prop_map(Corrupt::NullPointer),
    ]
}

pub(crate) fn categories() -> impl Strategy<Value = Result<Vec<Option<&'static str>>, usize>> {
    let name = prop_oneof![
        12 => prop::sample::select(vec!["logEvents", "logStatusWarning", "logStatusError", "logEnvelope"]).prop_map(Some),
        1 => Just(Some("logAll")),
        1 => Just(None),
    ];
    prop_oneof![
        12 => prop::collection::vec(name, 0..3).prop_map(Ok),
        1 => (1..3usize).prop_map(Err),
    ]
}

pub(crate) fn call() -> impl Strategy<Value = Call> {
    let vrs = || prop::collection::vec(vr(), 0..4);
    prop_oneof![
        1 => Just(Call::GetTypesPlatform),
        1 => Just(Call::GetVersion),
        2 => (inst(), any::<bool>(), categories())
            .prop_map(|(c, on, categories)| Call::SetDebugLogging { c, on, categories }),
        6 => instantiate_args().prop_map(Call::Instantiate),
        3 => inst().prop_map(Call::FreeInstance),
        2 => (inst(), prop::sample::select(vec![0.0, 0.0, 5.0, -3.0, 1e300, f64::NAN, f64::INFINITY]),
              prop::sample::select(vec![None, None, Some(10.0), Some(0.0), Some(-1.0), Some(f64::NAN)]))
            .prop_map(|(c, start, stop)| Call::SetupExperiment {
                c,
                start,
                stop: stop.map(|d| if start.is_finite() && d.is_finite() { start + d } else { d }),
            }),
        5 => inst().prop_map(Call::EnterInitializationMode),
        5 => inst().prop_map(Call::ExitInitializationMode),
        1 => inst().prop_map(Call::Terminate),
        1 => inst().prop_map(Call::Reset),
        6 => (inst(), vrs(), null_flag(), null_flag())
            .prop_map(|(c, vrs, null_vr, null_value)| Call::GetReal { c, vrs, null_vr, null_value }),
        6 => (inst(), prop::collection::vec((vr(), real()), 0..4), null_flag(), null_flag())
            .prop_map(|(c, pairs, null_vr, null_value)| Call::SetReal { c, pairs, null_vr, null_value }),
        2 => (inst(), vrs(), null_flag(), null_flag())
            .prop_map(|(c, vrs, null_vr, null_value)| Call::GetInteger { c, vrs, null_vr, null_value }),
        1 => (inst(), prop::collection::vec((vr(), any::<i32>()), 0..3), null_flag(), null_flag())
            .prop_map(|(c, pairs, null_vr, null_value)| Call::SetInteger { c, pairs, null_vr, null_value }),
        2 => (prop::sample::select(vec![Absent::GetBoolean, Absent::SetBoolean, Absent::GetString, Absent::SetString]),
              inst(), vrs(), null_flag(), null_flag())
            .prop_map(|(which, c, vrs, null_vr, null_value)| Call::Absent { which, c, vrs, null_vr, null_value }),
        4 => (inst(), prop::option::weighted(0.95, state_ref()))
            .prop_map(|(c, slot)| Call::GetFmuState { c, slot }),
        3 => (inst(), state_ref()).prop_map(|(c, s)| Call::SetFmuState { c, s }),
        3 => (inst(), prop::option::weighted(0.95, state_ref()))
            .prop_map(|(c, slot)| Call::FreeFmuState { c, slot }),
        1 => (inst(), state_ref(), null_flag())
            .prop_map(|(c, s, null_size)| Call::SerializedSize { c, s, null_size }),
        3 => (inst(), state_ref(), prop::option::weighted(0.95, prop::sample::select(vec![0isize, 0, 0, 5, -1, -100])))
            .prop_map(|(c, s, room)| Call::Serialize { c, s, room }),
        3 => (inst(), 0..4usize, corrupt(), prop::option::weighted(0.95, state_ref()))
            .prop_map(|(c, buffer, corrupt, slot)| Call::Deserialize { c, buffer, corrupt, slot }),
        2 => (inst(), vrs(), prop::collection::vec((vr(), real()), 0..4), null_flag())
            .prop_map(|(c, unknown, known, null_unknown)| Call::DirectionalDerivative { c, unknown, known, null_unknown }),
        1 => inst().prop_map(Call::SetRealInputDerivatives),
        1 => inst().prop_map(Call::GetRealOutputDerivatives),
        8 => (inst(), offset(), step_size()).prop_map(|(c, offset, h)| Call::DoStep { c, offset, h }),
        1 => inst().prop_map(Call::CancelStep),
        2 => (inst(),
              prop::sample::select(vec![StatusFn::Status, StatusFn::Real, StatusFn::Integer, StatusFn::Boolean, StatusFn::String]),
              prop::sample::select(vec![0, 1, 2, 3, 99]),
              null_flag())
            .prop_map(|(c, which, kind, null_value)| Call::GetStatus { c, which, kind, null_value }),
    ]
}
