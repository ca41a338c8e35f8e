//! The table's invariants: value references are indices, names unique and from
//! `formation_law::names`, the lists by group agree with the causalities, the rules.

use super::*;
use crate::law::names;

#[test]
fn value_reference_is_the_index() {
    for (i, v) in VARIABLES.iter().enumerate() {
        assert_eq!(v.vr as usize, i, "{} is out of place", v.name);
        assert_eq!(Vr::from_raw(i as u32), Some(v.vr));
    }
    assert_eq!(Vr::from_raw(N_VARIABLES as u32), None);
}

#[test]
fn names_are_unique_and_units_declared() {
    for (i, v) in VARIABLES.iter().enumerate() {
        assert!(
            VARIABLES[..i].iter().all(|w| w.name != v.name),
            "{}",
            v.name
        );
        match v.ty {
            VarType::Real => assert!(
                UNITS.iter().any(|(u, _)| *u == v.unit),
                "{}: {}",
                v.name,
                v.unit
            ),
            VarType::Integer | VarType::Boolean => assert_eq!(v.unit, "", "{}", v.name),
        }
        assert_eq!(by_name(v.name).map(|w| w.vr), Some(v.vr));
    }
}

/// The table's variables of causality `c`, in value-reference order.
fn with_causality(c: Causality) -> impl Iterator<Item = &'static Variable> {
    VARIABLES.iter().filter(move |v| v.causality == c)
}

#[test]
fn inputs_and_outputs_lists_match_causality() {
    let of = |c| with_causality(c).map(|v| v.vr);
    assert!(of(Causality::Input).eq(INPUTS));
    assert!(of(Causality::Output).eq(OUTPUTS));
    assert!(
        OUTPUTS
            .into_iter()
            .filter(|v| v.variable().ty == VarType::Real)
            .eq(REAL_OUTPUTS)
    );
    assert!(of(Causality::Parameter).skip(17).eq(ENVELOPE_PARAMETERS));
    // Inputs and parameters are Real: the model stores them as f64.
    for v in VARIABLES {
        if v.causality != Causality::Output {
            assert_eq!(v.ty, VarType::Real, "{}", v.name);
        }
    }
    for v in VARIABLES {
        assert_eq!(
            v.vr.output_dependencies().is_some(),
            v.causality == Causality::Output
        );
        // Vr::out and the table's causality tell the outputs the same way; the Integer
        // outputs are `limited` and `envelope_flags`, the Boolean one `in_envelope`.
        assert_eq!(
            v.vr.out().is_some(),
            v.causality == Causality::Output,
            "{}",
            v.name
        );
        assert_eq!(
            matches!(v.vr.out(), Some(Out::Limited | Out::EnvelopeFlags)),
            v.ty == VarType::Integer,
            "{}",
            v.name
        );
        assert_eq!(
            v.vr.out() == Some(Out::InEnvelope),
            v.ty == VarType::Boolean,
            "{}",
            v.name
        );
    }
}

#[test]
fn names_are_formation_laws_in_value_reference_order() {
    // The table names each variable with a constant of `formation_law::names`; this pins
    // which constant goes with which causality, so the SSP writer and the testbench, which
    // use the arrays, wire the same variables as the model description declares.
    let of = |c| with_causality(c).map(|v| v.name);
    assert!(
        of(Causality::Parameter).eq(names::PARAMETERS
            .into_iter()
            .chain(names::ENVELOPE_PARAMETERS))
    );
    assert!(of(Causality::Input).eq(names::INPUTS));
    assert!(of(Causality::Output).eq(names::OUTPUTS.into_iter().chain(names::ENVELOPE_OUTPUTS)));
    assert!(
        REAL_OUTPUTS
            .iter()
            .map(|v| v.variable().name)
            .eq(names::REAL_OUTPUTS)
    );
    for (i, row) in K.iter().enumerate() {
        for (j, vr) in row.iter().enumerate() {
            assert_eq!(vr.variable().name, names::K[i][j]);
        }
    }
    let commands = [Vr::A.variable().name, Vr::Omega.variable().name];
    assert_eq!(commands, names::COMMANDS);
    assert_eq!(Vr::Limited.variable().name, names::LIMITED);
}

#[test]
fn the_k_array_is_k_row_major_under_the_element_names_prefix() {
    let [k] = &ARRAYS;
    assert_eq!(k.dimensions, [2, 4]);
    for (i, row) in names::K.iter().enumerate() {
        for (j, name) in row.iter().enumerate() {
            assert_eq!(*name, format!("{K_ARRAY_NAME}[{},{}]", i + 1, j + 1));
            assert_eq!(k.elements[4 * i + j], K[i][j].raw());
        }
    }
}

#[test]
fn log_categories_are_the_layers() {
    let names: Vec<&str> = LOG_CATEGORIES.iter().map(|(n, _)| *n).collect();
    let layer: Vec<&str> = LogCategory::ALL.iter().map(|c| c.name()).collect();
    assert_eq!(names, layer);
    let names3: Vec<&str> = LOG_CATEGORIES3.iter().map(|(n, _)| *n).collect();
    assert_eq!(names3, layer);
    for ((_, d2), (_, d3)) in LOG_CATEGORIES.iter().zip(&LOG_CATEGORIES3) {
        assert_eq!(d2.replace("fmi2", "fmi3"), *d3);
    }
}

#[test]
fn rules_reject_what_they_say() {
    assert!(Rule::Finite.check(f64::NAN).is_err());
    assert!(Rule::Finite.check(f64::INFINITY).is_err());
    assert!(Rule::Finite.check(-3.0).is_ok());
    assert!(Rule::NonNegative.check(0.0).is_ok());
    assert!(Rule::NonNegative.check(-1e-300).is_err());
    assert!(Rule::Positive.check(0.0).is_err());
    assert!(Rule::Positive.check(1e-300).is_ok());
}
