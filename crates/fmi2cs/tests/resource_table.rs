//! A model whose variable table and GUID come from its resources (as the world FMU's come from
//! the embedded scenario): one Real input per line of `resources/names.txt`, named at run time.
//! The layer resolves value references, types and causalities in the instance's own table and
//! checks fmuGUID against the GUID the instance derived from its resources.

use fmi2cs::exports as generic;
use fmi2cs::types::{CallbackFunctions, Component, ERROR, OK};
use fmi2cs::{Causality, Log, Model, VarType, Variability, Variable};
use std::ffi::CString;
use std::path::Path;

/// Inputs named by the resources; their values.
#[derive(Clone)]
struct Named {
    table: Vec<Variable<String>>,
    values: Vec<f64>,
    guid: String,
}

impl Model for Named {
    type State = Vec<f64>;
    type Name = String;
    fn guid(&self) -> String {
        self.guid.clone()
    }
    fn variables(&self) -> &[Variable<String>] {
        &self.table
    }
    fn instantiate(resources: &Path, _: &Log) -> Result<Self, String> {
        let text = std::fs::read_to_string(resources.join("names.txt"))
            .map_err(|e| format!("names.txt: {e}"))?;
        let table: Vec<Variable<String>> = text
            .lines()
            .enumerate()
            .map(|(i, name)| Variable {
                vr: i as u32,
                name: name.to_string(),
                causality: Causality::Input,
                variability: Variability::Continuous,
                ty: VarType::Real,
                unit: "",
                min: None,
                description: "",
            })
            .collect();
        Ok(Named {
            values: vec![0.0; table.len()],
            guid: format!("{{{}}}", text.lines().collect::<Vec<_>>().join("-")),
            table,
        })
    }
    fn time(&self) -> f64 {
        0.0
    }
    fn set_start_time(&mut self, _: f64) {}
    fn get_real(&mut self, vr: u32, _: &Log) -> Result<f64, String> {
        Ok(self.values[vr as usize])
    }
    fn check_real(&self, _: u32, _: f64) -> Result<(), String> {
        Ok(())
    }
    fn set_real(&mut self, vr: u32, x: f64) {
        self.values[vr as usize] = x;
    }
    fn do_step(&mut self, _: f64, _: f64, _: &Log) -> Result<(), String> {
        Ok(())
    }
    fn state(&self) -> Vec<f64> {
        self.values.clone()
    }
    fn restore(&mut self, s: &Vec<f64>) {
        self.values.clone_from(s);
    }
    fn encode(s: &Vec<f64>) -> Vec<u8> {
        s.iter().flat_map(|x| x.to_le_bytes()).collect()
    }
    fn decode(&self, b: &[u8]) -> Result<Vec<f64>, String> {
        if b.len() != 8 * self.table.len() {
            return Err(format!("{} bytes, want {}", b.len(), 8 * self.table.len()));
        }
        Ok(b.chunks(8)
            .map(|c| f64::from_le_bytes(c.try_into().unwrap_or_default()))
            .collect())
    }
}

fn instantiate(dir: &Path, guid: &str) -> Component {
    let uri = CString::new(format!("file://{}", dir.display())).unwrap();
    let (name, guid) = (CString::new("named").unwrap(), CString::new(guid).unwrap());
    let cb = CallbackFunctions::silent();
    // SAFETY: live NUL-terminated strings and a callback struct.
    unsafe {
        generic::instantiate::<Named>(name.as_ptr(), 1, guid.as_ptr(), uri.as_ptr(), &cb, 0, 0)
    }
}

#[test]
fn a_table_and_guid_built_from_the_resources() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("names.txt"), "r1.a\nr1.omega\nr2.a\n").unwrap();
    // The GUID is the instance's (from its resources): another is refused.
    assert!(instantiate(dir.path(), "{r1.a-r1.omega}").is_null());
    let c = instantiate(dir.path(), "{r1.a-r1.omega-r2.a}");
    assert!(!c.is_null());
    let (vr, x) = ([0u32, 2], [1.5, -2.0]);
    // SAFETY: two value references and two values.
    assert_eq!(
        unsafe { generic::set_real::<Named>(c, vr.as_ptr(), 2, x.as_ptr()) },
        OK
    );
    // Values are readable from initialization mode on.
    assert_eq!(generic::enter_initialization_mode::<Named>(c), OK);
    let mut got = [0.0; 2];
    // SAFETY: two value references and two writable values.
    assert_eq!(
        unsafe { generic::get_real::<Named>(c, vr.as_ptr(), 2, got.as_mut_ptr()) },
        OK
    );
    assert_eq!(got, x);
    // vr 3 is not in this instance's table (three names): refused.
    let bad = 3u32;
    // SAFETY: one value reference and one writable value.
    assert_eq!(
        unsafe { generic::get_real::<Named>(c, &bad, 1, got.as_mut_ptr()) },
        ERROR
    );
    generic::free_instance::<Named>(c);
}
