//! A second model on the layer, unchanged: the integrator y' = u with an inner fixed step dt
//! (a parameter), exported with `export_fmi2!` into this test binary and driven through the
//! `fmi2*` functions. It has nothing of the FormationFollower, so what passes here is the
//! layer's own behaviour: the call sequence, get/set by value reference with the causality
//! rules, step validation (a communication step that is not a whole multiple of dt is refused
//! and the instance stays usable, as the world FMU of the co-simulation issue needs), FMU states
//! and the registry (freed pointers and instances of another model rejected).

use fmi2cs::exports as generic;
use fmi2cs::types::{CallbackFunctions, Component, ERROR, FmuState, OK};
use fmi2cs::{Causality, Log, Model, VarType, Variability, Variable, registry};
use std::ffi::{CString, c_int};
use std::path::Path;
use std::sync::Mutex;

const U: u32 = 0;
const Y: u32 = 1;
const DT: u32 = 2;
const STEPS: u32 = 3;

static VARIABLES: [Variable; 4] = [
    Variable {
        vr: U,
        name: "u",
        causality: Causality::Input,
        variability: Variability::Continuous,
        ty: VarType::Real,
        unit: "",
        min: None,
        description: "the rate y' = u, held over a step",
    },
    Variable {
        vr: Y,
        name: "y",
        causality: Causality::Output,
        variability: Variability::Continuous,
        ty: VarType::Real,
        unit: "",
        min: None,
        description: "the integral of u",
    },
    Variable {
        vr: DT,
        name: "dt",
        causality: Causality::Parameter,
        variability: Variability::Fixed,
        ty: VarType::Real,
        unit: "s",
        min: Some(0.0),
        description: "the inner step",
    },
    Variable {
        vr: STEPS,
        name: "steps",
        causality: Causality::Output,
        variability: Variability::Discrete,
        ty: VarType::Integer,
        unit: "",
        min: None,
        description: "inner steps taken",
    },
];

#[derive(Debug, Clone, Copy, PartialEq)]
struct Integrator {
    t: f64,
    u: f64,
    y: f64,
    dt: f64,
    steps: i32,
}

impl Integrator {
    /// The number of inner steps in `h`, if `h` is a whole multiple of dt (to 1e-9 relative:
    /// far above the rounding of h / dt, far below one step).
    fn inner_steps(&self, h: f64) -> Option<i32> {
        let n = (h / self.dt).round();
        ((h / self.dt - n).abs() <= 1e-9 * n.max(1.0) && n >= 1.0).then_some(n as i32)
    }
}

/// The integrator's GUID.
const GUID: &str = "{8c4e810f-3df3-4a00-8276-176fa3c9f000}";

impl Model for Integrator {
    type State = Integrator;

    type Name = &'static str;

    fn guid(&self) -> String {
        GUID.into()
    }

    fn variables(&self) -> &[Variable] {
        &VARIABLES
    }

    fn instantiate(_resources: &Path, log: &Log) -> Result<Self, String> {
        log.event("integrator instantiated");
        Ok(Integrator {
            t: 0.0,
            u: 0.0,
            y: 0.0,
            dt: 0.1,
            steps: 0,
        })
    }

    fn time(&self) -> f64 {
        self.t
    }

    fn set_start_time(&mut self, t: f64) {
        self.t = t;
    }

    fn get_real(&mut self, vr: u32, _log: &Log) -> Result<f64, String> {
        Ok(match vr {
            U => self.u,
            Y => self.y,
            DT => self.dt,
            _ => return Err(format!("{vr} is not Real")),
        })
    }

    fn check_real(&self, vr: u32, value: f64) -> Result<(), String> {
        match vr {
            DT if !(value > 0.0 && value.is_finite()) => Err(format!("dt = {value}: must be > 0")),
            _ if !value.is_finite() => Err(format!("{value} is not finite")),
            _ => Ok(()),
        }
    }

    fn set_real(&mut self, vr: u32, value: f64) {
        match vr {
            U => self.u = value,
            DT => self.dt = value,
            _ => {}
        }
    }

    fn get_integer(&mut self, _vr: u32, _log: &Log) -> Result<i32, String> {
        Ok(self.steps)
    }

    fn validate_step(&self, h: f64) -> Result<(), String> {
        match self.inner_steps(h) {
            Some(_) => Ok(()),
            None => Err(format!(
                "not a whole multiple of the inner step dt = {}",
                self.dt
            )),
        }
    }

    fn do_step(&mut self, t: f64, h: f64, _log: &Log) -> Result<(), String> {
        let n = self.inner_steps(h).ok_or("validated before")?;
        for _ in 0..n {
            self.y += self.u * self.dt;
        }
        self.steps += n;
        self.t = t + h;
        Ok(())
    }

    fn state(&self) -> Integrator {
        *self
    }

    fn restore(&mut self, s: &Integrator) {
        *self = *s;
    }

    fn encode(s: &Integrator) -> Vec<u8> {
        [s.t, s.u, s.y, s.dt, f64::from(s.steps)]
            .iter()
            .flat_map(|x| x.to_le_bytes())
            .collect()
    }

    fn decode(&self, bytes: &[u8]) -> Result<Integrator, String> {
        if bytes.len() != 40 {
            return Err(format!("{} bytes, a state has 40", bytes.len()));
        }
        let f = |i: usize| f64::from_le_bytes(bytes[8 * i..8 * i + 8].try_into().unwrap_or([0; 8]));
        Ok(Integrator {
            t: f(0),
            u: f(1),
            y: f(2),
            dt: f(3),
            steps: f(4) as i32,
        })
    }
}

/// Another model type in the same binary, never instantiated: its functions must reject the
/// integrator's components.
#[derive(Clone)]
struct Other;

impl Model for Other {
    type State = ();
    type Name = &'static str;
    fn guid(&self) -> String {
        "{other}".into()
    }
    fn variables(&self) -> &[Variable] {
        &[]
    }
    fn instantiate(_: &Path, _: &Log) -> Result<Self, String> {
        Ok(Other)
    }
    fn time(&self) -> f64 {
        0.0
    }
    fn set_start_time(&mut self, _: f64) {}
    fn get_real(&mut self, _: u32, _: &Log) -> Result<f64, String> {
        Err("none".into())
    }
    fn check_real(&self, _: u32, _: f64) -> Result<(), String> {
        Err("none".into())
    }
    fn set_real(&mut self, _: u32, _: f64) {}
    fn do_step(&mut self, _: f64, _: f64, _: &Log) -> Result<(), String> {
        Ok(())
    }
    fn state(&self) {}
    fn restore(&mut self, _: &()) {}
    fn encode(_: &()) -> Vec<u8> {
        Vec::new()
    }
    fn decode(&self, _: &[u8]) -> Result<(), String> {
        Ok(())
    }
}

#[allow(non_snake_case)]
mod exports {
    fmi2cs::export_fmi2!(super::Integrator);
}
use exports::*;

/// The tests run one at a time: a freed address must not be reused by another test's instance
/// between the free and the check (the registry checks by address).
static SERIAL: Mutex<()> = Mutex::new(());

fn serial() -> std::sync::MutexGuard<'static, ()> {
    SERIAL.lock().unwrap_or_else(|p| p.into_inner())
}

fn callbacks() -> CallbackFunctions {
    CallbackFunctions::silent()
}

/// An instance in mode Instantiated (None if fmi2Instantiate refused).
fn instantiate(guid: &str) -> Option<Component> {
    let dir = tempfile::tempdir().expect("temp dir");
    let uri = CString::new(format!("file://{}", dir.path().display())).unwrap();
    let (name, guid) = (CString::new("int").unwrap(), CString::new(guid).unwrap());
    let cb = callbacks();
    // SAFETY: live NUL-terminated strings and a callback struct.
    let c = unsafe { fmi2Instantiate(name.as_ptr(), 1, guid.as_ptr(), uri.as_ptr(), &cb, 0, 0) };
    (!c.is_null()).then_some(c)
}

fn initialized() -> Component {
    let c = instantiate(GUID).expect("instantiated");
    // SAFETY: c is live; no pointer arguments.
    unsafe {
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(fmi2EnterInitializationMode(c), OK);
        assert_eq!(fmi2ExitInitializationMode(c), OK);
    }
    c
}

fn set_real(c: Component, vr: u32, x: f64) -> i32 {
    // SAFETY: one value reference and one value.
    unsafe { fmi2SetReal(c, &vr, 1, &x) }
}

fn get_real(c: Component, vr: u32) -> (i32, f64) {
    let mut x = f64::NAN;
    // SAFETY: one value reference and one writable value.
    let s = unsafe { fmi2GetReal(c, &vr, 1, &mut x) };
    (s, x)
}

fn free(c: Component) {
    // SAFETY: c may be any value.
    unsafe { fmi2FreeInstance(c) };
}

#[test]
fn integrates_and_refuses_a_step_that_is_not_a_multiple_of_dt() {
    let _s = serial();
    let c = initialized();
    assert_eq!(set_real(c, U, 2.0), OK);
    // SAFETY: c is live; no pointer arguments.
    assert_eq!(unsafe { fmi2DoStep(c, 0.0, 0.3, 1) }, OK);
    // y = 2 * 3 * 0.1 to the rounding of three additions.
    let (s, y) = get_real(c, Y);
    assert_eq!(s, OK);
    assert!((y - 0.6).abs() < 1e-12, "y = {y}");
    // 0.25 is not a whole multiple of 0.1: refused, nothing changes, and the instance stays in
    // step mode (the next valid step is accepted).
    // SAFETY: as above.
    assert_eq!(unsafe { fmi2DoStep(c, 0.3, 0.25, 1) }, ERROR);
    assert_eq!(get_real(c, Y), (OK, y));
    // SAFETY: as above.
    assert_eq!(unsafe { fmi2DoStep(c, 0.3, 0.2, 1) }, OK);
    let mut steps: c_int = -1;
    // SAFETY: one value reference and one writable integer.
    assert_eq!(unsafe { fmi2GetInteger(c, &STEPS, 1, &mut steps) }, OK);
    assert_eq!(steps, 5);
    let mut t = f64::NAN;
    // SAFETY: a writable real; kind 2 = fmi2LastSuccessfulTime.
    assert_eq!(unsafe { fmi2GetRealStatus(c, 2, &mut t) }, OK);
    assert!((t - 0.5).abs() < 1e-12, "t = {t}");
    free(c);
}

#[test]
fn the_layer_applies_causality_variability_and_types() {
    let _s = serial();
    let c = instantiate(GUID).expect("instantiated");
    // A fixed parameter may be set before initialization, with the model's own check.
    assert_eq!(set_real(c, DT, 0.05), OK);
    assert_eq!(set_real(c, DT, -1.0), ERROR);
    // SAFETY: c is live; no pointer arguments.
    unsafe {
        assert_eq!(fmi2EnterInitializationMode(c), OK);
        assert_eq!(fmi2ExitInitializationMode(c), OK);
    }
    assert_eq!(set_real(c, DT, 0.2), ERROR, "fixed after initialization");
    assert_eq!(get_real(c, DT), (OK, 0.05));
    assert_eq!(set_real(c, Y, 1.0), ERROR, "an output");
    assert_eq!(set_real(c, 99, 1.0), ERROR, "no such value reference");
    assert_eq!(get_real(c, STEPS).0, ERROR, "an Integer read as Real");
    let n: c_int = 3;
    // SAFETY: one value reference and one value.
    assert_eq!(
        unsafe { fmi2SetInteger(c, &STEPS, 1, &n) },
        ERROR,
        "an output"
    );
    let b: c_int = 1;
    // SAFETY: one value reference and one value.
    assert_eq!(
        unsafe { fmi2SetBoolean(c, &U, 1, &b) },
        ERROR,
        "no Booleans"
    );
    let (mut dv, seed) = (0.0, 1.0);
    // SAFETY: one unknown, one known, one seed, one result.
    let s = unsafe { fmi2GetDirectionalDerivative(c, &Y, 1, &U, 1, &seed, &mut dv) };
    assert_eq!(
        s, ERROR,
        "the integrator provides no directional derivatives"
    );
    free(c);
}

#[test]
fn fmu_states_round_trip_through_serialization() {
    let _s = serial();
    let c = initialized();
    assert_eq!(set_real(c, U, 1.0), OK);
    // SAFETY: c is live; no pointer arguments.
    assert_eq!(unsafe { fmi2DoStep(c, 0.0, 0.1, 1) }, OK);
    let mut state: FmuState = std::ptr::null_mut();
    // SAFETY: a writable fmi2FMUstate.
    assert_eq!(unsafe { fmi2GetFMUstate(c, &mut state) }, OK);
    let mut size = 0usize;
    // SAFETY: a writable size_t.
    assert_eq!(
        unsafe { fmi2SerializedFMUstateSize(c, state, &mut size) },
        OK
    );
    assert_eq!(size, 40);
    let mut bytes = vec![0u8; size];
    // SAFETY: size writable bytes.
    assert_eq!(
        unsafe { fmi2SerializeFMUstate(c, state, bytes.as_mut_ptr(), size) },
        OK
    );
    // SAFETY: c is live; no pointer arguments.
    assert_eq!(unsafe { fmi2DoStep(c, 0.1, 0.4, 1) }, OK);
    let mut restored: FmuState = std::ptr::null_mut();
    // SAFETY: size readable bytes and a writable fmi2FMUstate.
    assert_eq!(
        unsafe { fmi2DeSerializeFMUstate(c, bytes.as_ptr(), size, &mut restored) },
        OK
    );
    // SAFETY: the state may be any value.
    assert_eq!(unsafe { fmi2SetFMUstate(c, restored) }, OK);
    let (s, y) = get_real(c, Y);
    assert_eq!(s, OK);
    assert!((y - 0.1).abs() < 1e-15, "y = {y}");
    // SAFETY: writable fmi2FMUstate variables.
    unsafe {
        assert_eq!(fmi2FreeFMUstate(c, &mut state), OK);
        assert_eq!(fmi2FreeFMUstate(c, &mut restored), OK);
    }
    // A freed state is not one of the instance's any more.
    // SAFETY: the state may be any value.
    assert_eq!(
        unsafe { fmi2SetFMUstate(c, bytes.as_mut_ptr().cast()) },
        ERROR
    );
    free(c);
}

#[test]
fn the_registry_rejects_freed_components_and_those_of_another_model() {
    let _s = serial();
    assert!(
        instantiate("{wrong}").is_none(),
        "a foreign GUID is refused"
    );
    let before = registry::live_count_of::<Integrator>();
    let c = initialized();
    assert_eq!(registry::live_count_of::<Integrator>(), before + 1);
    // The same address seen as another model's component: rejected without a dereference.
    assert_eq!(generic::do_step::<Other>(c, 0.0, 0.1, 1), ERROR);
    assert_eq!(generic::terminate::<Other>(c), ERROR);
    generic::free_instance::<Other>(c);
    assert_eq!(
        registry::live_count_of::<Integrator>(),
        before + 1,
        "not freed as Other"
    );
    // SAFETY: c is live; no pointer arguments.
    assert_eq!(unsafe { fmi2DoStep(c, 0.0, 0.1, 1) }, OK);
    free(c);
    assert_eq!(registry::live_count_of::<Integrator>(), before);
    // A freed component is no longer live: rejected without being read.
    // SAFETY: c may be any value; no pointer arguments.
    assert_eq!(unsafe { fmi2DoStep(c, 0.1, 0.1, 1) }, ERROR);
    free(c);
    let junk = Box::into_raw(Box::new([0u8; 64]));
    // SAFETY: as above; the block is not an instance.
    assert_eq!(unsafe { fmi2Terminate(junk.cast()) }, ERROR);
    // SAFETY: from Box::into_raw above.
    drop(unsafe { Box::from_raw(junk) });
}
