//! A second model on the FMI 3.0 layer, with nothing of the FormationFollower: y = g1 u + g2 with
//! the gain `g` an FMI 3.0 array of two scalars of the shared table, an Int32 output counting the
//! inner steps, and an inner fixed step of 0.1 s (a communication step that is not a whole
//! multiple is refused). Exported with `export_fmi3!` into this test binary and driven through
//! the `fmi3*` functions, so what passes here is the layer's own behaviour: the table derived
//! from the model's (time, the array), get/set of arrays with `nValues`, the settable rules, a
//! refused step that leaves the instance in Step Mode, a failed step that puts it in Error until
//! fmi3Reset, FMU states, and the registry.

use fmi2cs::{Array, Causality, Log, Model, VarType, Variability, Variable};
use fmi3cs::types::{ERROR, Instance, OK};
use std::path::Path;

const G1: u32 = 0;
const G2: u32 = 1;
const U: u32 = 2;
const Y: u32 = 3;
const N: u32 = 4;
const TIME: u32 = 5;

const fn var(vr: u32, name: &'static str, causality: Causality, ty: VarType) -> Variable {
    Variable {
        vr,
        name,
        causality,
        variability: match (causality, ty) {
            (Causality::Parameter, _) => Variability::Fixed,
            (_, VarType::Real) => Variability::Continuous,
            (_, VarType::Integer | VarType::Boolean) => Variability::Discrete,
        },
        ty,
        unit: "",
        min: None,
        description: "",
    }
}

static VARIABLES: [Variable; 5] = [
    var(G1, "g[1]", Causality::Parameter, VarType::Real),
    var(G2, "g[2]", Causality::Parameter, VarType::Real),
    var(U, "u", Causality::Input, VarType::Real),
    var(Y, "y", Causality::Output, VarType::Real),
    var(N, "n", Causality::Output, VarType::Integer),
];

static ARRAYS: [Array; 1] = [Array {
    name: "g",
    dimensions: &[2],
    elements: &[G1, G2],
    description: "the gain and offset",
}];

#[derive(Debug, Clone, Copy, PartialEq)]
struct Gain {
    t: f64,
    g: [f64; 2],
    u: f64,
    n: i32,
}

impl Model for Gain {
    type State = Gain;
    type Name = &'static str;

    fn guid(&self) -> String {
        "{gain-fmi2}".into()
    }

    fn instantiation_token(&self) -> String {
        "{gain-fmi3}".into()
    }

    fn arrays(&self) -> &[Array] {
        &ARRAYS
    }

    fn variables(&self) -> &[Variable] {
        &VARIABLES
    }

    fn instantiate(_resources: &Path, _log: &Log) -> Result<Self, String> {
        Ok(Gain {
            t: 0.0,
            g: [1.0, 0.0],
            u: 0.0,
            n: 0,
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
            G1 => self.g[0],
            G2 => self.g[1],
            U => self.u,
            _ => self.g[0] * self.u + self.g[1],
        })
    }

    fn check_real(&self, _vr: u32, value: f64) -> Result<(), String> {
        if value.is_finite() {
            Ok(())
        } else {
            Err(format!("{value} is not finite"))
        }
    }

    fn set_real(&mut self, vr: u32, value: f64) {
        match vr {
            G1 => self.g[0] = value,
            G2 => self.g[1] = value,
            _ => self.u = value,
        }
    }

    fn get_integer(&mut self, _vr: u32, _log: &Log) -> Result<i32, String> {
        Ok(self.n)
    }

    fn validate_step(&self, h: f64) -> Result<(), String> {
        let k = (h / 0.1).round();
        if k >= 1.0 && (h / 0.1 - k).abs() <= 1e-9 * k {
            Ok(())
        } else {
            Err(format!("{h} is not a whole multiple of the inner step 0.1"))
        }
    }

    fn do_step(&mut self, t: f64, h: f64, _log: &Log) -> Result<(), String> {
        if self.u > 100.0 {
            return Err(format!(
                "u = {} is beyond what the model integrates",
                self.u
            ));
        }
        self.n += (h / 0.1).round() as i32;
        self.t = t + h;
        Ok(())
    }

    fn state(&self) -> Gain {
        *self
    }

    fn restore(&mut self, s: &Gain) {
        *self = *s;
    }

    fn encode(s: &Gain) -> Vec<u8> {
        [s.t, s.g[0], s.g[1], s.u, f64::from(s.n)]
            .iter()
            .flat_map(|x| x.to_le_bytes())
            .collect()
    }

    fn decode(&self, bytes: &[u8]) -> Result<Gain, String> {
        if bytes.len() != 40 {
            return Err(format!("{} bytes, not 40", bytes.len()));
        }
        let x: Vec<f64> = bytes
            .chunks(8)
            .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
            .collect();
        Ok(Gain {
            t: x[0],
            g: [x[1], x[2]],
            u: x[3],
            n: x[4] as i32,
        })
    }
}

#[allow(non_snake_case, dead_code)]
mod exports {
    fmi3cs::export_fmi3!(super::Gain);
}
use exports::*;

fn instance(token: &std::ffi::CStr) -> Instance {
    // SAFETY: live strings; no callback.
    unsafe {
        fmi3InstantiateCoSimulation(
            c"gain".as_ptr(),
            token.as_ptr(),
            c"/nonexistent/".as_ptr(),
            false,
            false,
            false,
            false,
            std::ptr::null(),
            0,
            std::ptr::null_mut(),
            None,
            None,
        )
    }
}

fn get(c: Instance, vrs: &[u32], n: usize) -> (i32, Vec<f64>) {
    let mut out = vec![f64::NAN; n];
    // SAFETY: arrays of the stated lengths.
    let s = unsafe { fmi3GetFloat64(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), n) };
    (s, out)
}

fn step(c: Instance, t: f64, h: f64) -> (i32, f64) {
    let (mut a, mut b, mut e, mut last) = (false, false, false, f64::NAN);
    // SAFETY: four writable out-values.
    let s = unsafe { fmi3DoStep(c, t, h, true, &mut a, &mut b, &mut e, &mut last) };
    (s, last)
}

#[test]
fn the_table_has_time_and_the_array() {
    let log = Log::new(c"x".into(), None, std::ptr::null_mut(), false);
    let gain = Gain::instantiate(Path::new("."), &log).unwrap();
    let t = fmi3cs::table::table(&gain).unwrap();
    let names: Vec<&str> = t.iter().map(|v| v.name.as_str()).collect();
    assert_eq!(names, ["time", "g", "u", "y", "n"]);
    assert_eq!((t[0].vr, t[1].vr, t[1].len()), (TIME, G1, 2));
}

#[test]
fn arrays_steps_and_errors_follow_the_layer() {
    assert!(
        instance(c"{gain-fmi2}").is_null(),
        "the FMI 2.0 GUID is not the token"
    );
    let c = instance(c"{gain-fmi3}");
    assert!(!c.is_null());
    assert_eq!(
        fmi2cs::registry::live_count_of_type::<fmi3cs::instance::Instance3<Gain>>(),
        1
    );
    // SAFETY: c is live; arrays of the stated lengths.
    unsafe {
        assert_eq!(
            fmi3SetFloat64(c, [G1].as_ptr(), 1, [2.0, 0.5].as_ptr(), 2),
            OK
        );
        // One value for a two-element array: refused, nothing stored.
        assert_eq!(
            fmi3SetFloat64(c, [G1].as_ptr(), 1, [9.0].as_ptr(), 1),
            ERROR
        );
        // The second element is no FMI 3.0 value reference.
        assert_eq!(
            fmi3SetFloat64(c, [G2].as_ptr(), 1, [9.0].as_ptr(), 1),
            ERROR
        );
        assert_eq!(fmi3SetFloat64(c, [U].as_ptr(), 1, [3.0].as_ptr(), 1), OK);
        assert_eq!(
            fmi3EnterInitializationMode(c, false, 0.0, 1.0, false, 0.0),
            OK
        );
        assert_eq!(fmi3ExitInitializationMode(c), OK);
    }
    assert_eq!(get(c, &[TIME, G1, Y], 4), (OK, vec![1.0, 2.0, 0.5, 6.5]));
    // The fixed array cannot change in Step Mode.
    // SAFETY: as above.
    let s = unsafe { fmi3SetFloat64(c, [G1].as_ptr(), 1, [1.0, 1.0].as_ptr(), 2) };
    assert_eq!(s, ERROR);
    // A step the model refuses: fmi3Error, still in Step Mode, the time unchanged.
    assert_eq!(step(c, 1.0, 0.15), (ERROR, 1.0));
    assert_eq!(step(c, 1.0, 0.3), (OK, 1.3));
    let mut n = [0];
    // SAFETY: as above.
    assert_eq!(
        unsafe { fmi3GetInt32(c, [N].as_ptr(), 1, n.as_mut_ptr(), 1) },
        OK
    );
    assert_eq!(n, [3]);
    // A state, then a step that fails: state Error (no step, getters work) until reset.
    let mut s = std::ptr::null_mut();
    // SAFETY: as above.
    unsafe {
        assert_eq!(fmi3GetFMUState(c, &mut s), OK);
        assert_eq!(fmi3SetFloat64(c, [U].as_ptr(), 1, [500.0].as_ptr(), 1), OK);
    }
    assert_eq!(step(c, 1.3, 0.1), (ERROR, 1.3));
    assert_eq!(step(c, 1.3, 0.1).0, ERROR, "Error: no step");
    assert_eq!(get(c, &[U], 1), (OK, vec![500.0]), "getters work in Error");
    assert_eq!(fmi3Reset(c), OK);
    assert_eq!(
        fmi3EnterInitializationMode(c, false, 0.0, 0.0, false, 0.0),
        OK
    );
    assert_eq!(fmi3ExitInitializationMode(c), OK);
    // Reset freed nothing: the state is still this instance's and restores u = 3, t = 1.3.
    assert_eq!(fmi3SetFMUState(c, s), OK);
    assert_eq!(get(c, &[TIME, U], 2), (OK, vec![1.3, 3.0]));
    assert_eq!(step(c, 1.3, 0.2), (OK, 1.5));
    fmi3FreeInstance(c);
    assert_eq!(
        fmi2cs::registry::live_count_of_type::<fmi3cs::instance::Instance3<Gain>>(),
        0
    );
    assert_eq!(step(c, 1.5, 0.1).0, ERROR, "a freed instance is not read");
}
