//! The FMI 3.0 variable table of a model, derived from its one table ([`Model::variables`]) and
//! its arrays ([`Model::arrays`]), so the FMI 2.0 and FMI 3.0 descriptions and dispatch cannot
//! drift: the independent variable `time` first, then the model's variables in their order, each
//! array declared once (at its first element, with that element's value reference) instead of its
//! scalar elements. The packer writes `modelDescription.xml` from this table and the layer
//! dispatches `fmi3Get*` / `fmi3Set*` through it.

use fmi2cs::{Array, Causality, Model, VarType, Variability};
use std::collections::BTreeMap;

/// The causality of an FMI 3.0 variable: the model's, or `independent` for `time`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality3 {
    /// `causality="independent"`: the variable `time`.
    Independent,
    /// A causality of the model's table.
    Model(Causality),
}

impl Causality3 {
    /// The attribute value in the model description.
    pub const fn name(self) -> &'static str {
        match self {
            Causality3::Independent => "independent",
            Causality3::Model(c) => c.name(),
        }
    }
}

/// The FMI 3.0 type name of a table type (its element in `ModelVariables`, its `fmi3Get*`).
pub const fn type_name(ty: VarType) -> &'static str {
    match ty {
        VarType::Real => "Float64",
        VarType::Integer => "Int32",
        VarType::Boolean => "Boolean",
    }
}

/// One FMI 3.0 variable: a scalar of the model's table, an array of scalars of it, or `time`.
#[derive(Debug, Clone, PartialEq)]
pub struct Variable3 {
    pub vr: u32,
    pub name: String,
    pub causality: Causality3,
    pub variability: Variability,
    pub ty: VarType,
    /// The unit; empty for none (an Int32, or an array whose elements have different units).
    pub unit: &'static str,
    pub min: Option<f64>,
    pub description: String,
    /// The extents of an array's dimensions, row-major; empty for a scalar.
    pub dimensions: Vec<usize>,
    /// The model's scalar value references of the values, row-major (one for a scalar, none for
    /// `time`, whose value is the FMU's time).
    pub elements: Vec<u32>,
}

impl Variable3 {
    /// The number of values of the variable in an `fmi3Get*` / `fmi3Set*` call.
    pub fn len(&self) -> usize {
        if self.causality == Causality3::Independent {
            1
        } else {
            self.elements.len()
        }
    }

    /// Whether the variable has no values (never: kept for clippy's `len` rule).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// The description of `time`.
pub const TIME_DESCRIPTION: &str = "Simulation time: the start time plus the communication step sizes of every completed fmi3DoStep";

/// Why a model's arrays cannot be declared (a programming error of the model, reported at
/// instantiation and by the packer, never a panic).
fn check_array<N: AsRef<str>>(array: &Array, vars: &[fmi2cs::Variable<N>]) -> Result<(), String> {
    let size: usize = array.dimensions.iter().product();
    if size != array.elements.len() || size == 0 {
        return Err(format!(
            "array `{}`: dimensions {:?} hold {size} values but {} elements are listed",
            array.name,
            array.dimensions,
            array.elements.len()
        ));
    }
    let first = vars.iter().find(|v| v.vr == array.elements[0]);
    let Some(first) = first else {
        return Err(format!(
            "array `{}`: element vr {} is not a variable of the table",
            array.name, array.elements[0]
        ));
    };
    for &e in array.elements {
        match vars.iter().find(|v| v.vr == e) {
            Some(v)
                if v.ty == first.ty
                    && v.causality == first.causality
                    && v.variability == first.variability
                    && v.min == first.min => {}
            Some(v) => {
                return Err(format!(
                    "array `{}`: element `{}` (vr {e}) differs from `{}` in type, causality, \
                     variability or min",
                    array.name,
                    v.name.as_ref(),
                    first.name.as_ref()
                ));
            }
            None => {
                return Err(format!(
                    "array `{}`: element vr {e} is not a variable of the table",
                    array.name
                ));
            }
        }
    }
    Ok(())
}

/// The value reference of `time`: one past the largest of the model's (FMI 3.0 gives the
/// independent variable a value reference of its own).
pub fn time_vr<N: AsRef<str>>(vars: &[fmi2cs::Variable<N>]) -> u32 {
    vars.iter().map(|v| v.vr + 1).max().unwrap_or(0)
}

/// The FMI 3.0 table of `model` (see the module docs); an `Err` names the array that cannot be
/// declared.
pub fn table<M: Model>(model: &M) -> Result<Vec<Variable3>, String> {
    variables3(model.variables(), model.arrays())
}

/// The FMI 3.0 table of the scalar table `vars` with the arrays `arrays`.
pub fn variables3<N: AsRef<str>>(
    vars: &[fmi2cs::Variable<N>],
    arrays: &[Array],
) -> Result<Vec<Variable3>, String> {
    let mut in_array: BTreeMap<u32, usize> = BTreeMap::new();
    for (i, a) in arrays.iter().enumerate() {
        check_array(a, vars)?;
        for &e in a.elements {
            if in_array.insert(e, i).is_some() {
                return Err(format!(
                    "array `{}`: vr {e} is an element of two arrays",
                    a.name
                ));
            }
        }
    }
    let mut out = vec![Variable3 {
        vr: time_vr(vars),
        name: "time".into(),
        causality: Causality3::Independent,
        variability: Variability::Continuous,
        ty: VarType::Real,
        unit: "s",
        min: None,
        description: TIME_DESCRIPTION.into(),
        dimensions: vec![],
        elements: vec![],
    }];
    for v in vars {
        match in_array.get(&v.vr) {
            Some(&i) => {
                let a = &arrays[i];
                if a.elements[0] != v.vr {
                    // A later element: declared with the array at its first element.
                    continue;
                }
                // FMI 3.0 gives an array one unit: the elements' if they share it, else none
                // (the description says the unit of each element).
                let same_unit = a
                    .elements
                    .iter()
                    .filter_map(|e| vars.iter().find(|w| w.vr == *e))
                    .all(|w| w.unit == v.unit);
                let unit = if same_unit { v.unit } else { "" };
                out.push(Variable3 {
                    vr: v.vr,
                    name: a.name.into(),
                    causality: Causality3::Model(v.causality),
                    variability: v.variability,
                    ty: v.ty,
                    unit,
                    min: v.min,
                    description: a.description.into(),
                    dimensions: a.dimensions.to_vec(),
                    elements: a.elements.to_vec(),
                });
            }
            None => out.push(Variable3 {
                vr: v.vr,
                name: v.name.as_ref().into(),
                causality: Causality3::Model(v.causality),
                variability: v.variability,
                ty: v.ty,
                unit: v.unit,
                min: v.min,
                description: v.description.into(),
                dimensions: vec![],
                elements: vec![v.vr],
            }),
        }
    }
    Ok(out)
}

/// The FMI 3.0 value reference that holds the model's scalar `vr` (itself, or its array's).
pub fn holder(table: &[Variable3], vr: u32) -> Option<u32> {
    table
        .iter()
        .find(|v| v.elements.contains(&vr))
        .map(|v| v.vr)
}

#[cfg(test)]
mod tests {
    use super::*;
    use fmi2cs::Variable;

    fn scalar(vr: u32, name: &'static str, causality: Causality) -> Variable {
        Variable {
            vr,
            name,
            causality,
            variability: match causality {
                Causality::Parameter => Variability::Fixed,
                _ => Variability::Continuous,
            },
            ty: VarType::Real,
            unit: "m",
            min: None,
            description: "d",
        }
    }

    #[test]
    fn an_array_is_declared_once_at_its_first_element_and_time_comes_first() {
        let vars = [
            scalar(0, "g[1]", Causality::Parameter),
            scalar(1, "g[2]", Causality::Parameter),
            scalar(2, "u", Causality::Input),
            scalar(5, "y", Causality::Output),
        ];
        let g = Array {
            name: "g",
            dimensions: &[1, 2],
            elements: &[0, 1],
            description: "gain",
        };
        let t = variables3(&vars, &[g]).unwrap();
        let names: Vec<&str> = t.iter().map(|v| v.name.as_str()).collect();
        assert_eq!(names, ["time", "g", "u", "y"]);
        assert_eq!(t[0].vr, 6);
        assert_eq!(t[0].causality, Causality3::Independent);
        assert_eq!(
            (t[1].vr, t[1].len(), t[1].dimensions.clone()),
            (0, 2, vec![1, 2])
        );
        assert_eq!(holder(&t, 1), Some(0));
        assert_eq!(holder(&t, 5), Some(5));
    }

    #[test]
    fn inconsistent_arrays_are_refused_with_their_name() {
        let vars = [
            scalar(0, "g[1]", Causality::Parameter),
            scalar(1, "u", Causality::Input),
        ];
        let bad_size = Array {
            name: "g",
            dimensions: &[2],
            elements: &[0],
            description: "",
        };
        let e = variables3(&vars, &[bad_size]).unwrap_err();
        assert!(
            e.contains("array `g`") && e.contains("hold 2 values"),
            "{e}"
        );
        let mixed = Array {
            name: "g",
            dimensions: &[2],
            elements: &[0, 1],
            description: "",
        };
        let e = variables3(&vars, &[mixed]).unwrap_err();
        assert!(e.contains("`u` (vr 1) differs"), "{e}");
        let unknown = Array {
            name: "g",
            dimensions: &[1],
            elements: &[9],
            description: "",
        };
        assert!(variables3(&vars, &[unknown]).unwrap_err().contains("vr 9"));
    }
}
