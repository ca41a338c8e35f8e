//! The misuse rules through FMI 3.0: a wrong token, a call in the wrong state, null pointers,
//! the unsupported functions, an `fmi2Component` passed to `fmi3*` (and back), each returning
//! fmi3Error with a message naming the function.

use super::*;

#[test]
fn misuse_returns_fmi3_error_with_a_message() {
    let _s = serial();
    let res = resources();
    let before = registry::live_count();
    // Wrong token: null, and the message says why.
    assert!(instantiate3(&res, c"{not-the-token}", false).is_null());
    let m = logged_error("fmi3InstantiateCoSimulation");
    assert!(
        m.contains("instantiationToken `{not-the-token}` does not match"),
        "{m}"
    );
    // The FMI 2.0 GUID is not the FMI 3.0 token.
    let guid = CString::new(follower_model::description::guid()).unwrap();
    assert!(instantiate3(&res, &guid, false).is_null());
    take_log();
    // Event mode asked for but not declared.
    assert!(instantiate3(&res, &token(), true).is_null());
    assert!(logged_error("fmi3InstantiateCoSimulation").contains("hasEventMode=\"false\""));
    // A null resource path.
    // SAFETY: the strings are live or null.
    let c = unsafe {
        fmi3InstantiateCoSimulation(
            c"x".as_ptr(),
            token().as_ptr(),
            std::ptr::null(),
            false,
            false,
            false,
            false,
            std::ptr::null(),
            0,
            std::ptr::null_mut(),
            Some(capture),
            None,
        )
    };
    assert!(c.is_null());
    assert!(logged_error("fmi3InstantiateCoSimulation").contains("resourcePath is a null"));
    // Model Exchange and Scheduled Execution: null with a message.
    // SAFETY: unsupported; only the callback and environment are used.
    unsafe {
        let me = fmi3InstantiateModelExchange(
            c"x".as_ptr(),
            token().as_ptr(),
            res.path.as_ptr(),
            false,
            false,
            std::ptr::null_mut(),
            Some(capture),
        );
        assert!(me.is_null());
        assert!(logged_error("fmi3InstantiateModelExchange").contains("Co-Simulation only"));
        let se = fmi3InstantiateScheduledExecution(
            c"x".as_ptr(),
            token().as_ptr(),
            res.path.as_ptr(),
            false,
            false,
            std::ptr::null_mut(),
            Some(capture),
            None,
            None,
            None,
        );
        assert!(se.is_null());
        assert!(logged_error("fmi3InstantiateScheduledExecution").contains("Co-Simulation only"));
    }
    assert_eq!(registry::live_count(), before);

    let c = instantiate3(&res, &token(), false);
    assert!(!c.is_null());
    take_log();
    let (mut ev, mut term, mut early, mut last) = (false, false, false, 0.0);
    let mut buf = [0.0; 8];
    // SAFETY: c is live; the pointers are live, null (rejected) or unused by the callee.
    unsafe {
        // Wrong state: no step, no get before initialization; no init twice.
        assert_eq!(
            fmi3DoStep(c, 0.0, 0.1, true, &mut ev, &mut term, &mut early, &mut last),
            ERROR
        );
        assert!(logged_error("fmi3DoStep").contains("illegal call sequence"));
        let a = [Vr::A.raw()];
        assert_eq!(fmi3GetFloat64(c, a.as_ptr(), 1, buf.as_mut_ptr(), 1), ERROR);
        assert!(logged_error("fmi3GetFloat64").contains("not allowed in state Instantiated"));
        assert_eq!(fmi3ExitInitializationMode(c), ERROR);
        logged_error("fmi3ExitInitializationMode");
        assert_eq!(fmi3Terminate(c), ERROR);
        logged_error("fmi3Terminate");
        assert_eq!(
            fmi3EnterInitializationMode(c, false, 0.0, f64::NAN, false, 0.0),
            ERROR
        );
        assert!(logged_error("fmi3EnterInitializationMode").contains("startTime = NaN"));
        assert_eq!(
            fmi3EnterInitializationMode(c, false, 0.0, 0.0, true, 1.0),
            OK
        );
        assert_eq!(
            fmi3EnterInitializationMode(c, false, 0.0, 0.0, false, 0.0),
            ERROR
        );
        logged_error("fmi3EnterInitializationMode");
        assert_eq!(fmi3ExitInitializationMode(c), OK);
        take_log();
        // Null pointers, each named.
        assert_eq!(
            fmi3GetFloat64(c, std::ptr::null(), 1, buf.as_mut_ptr(), 1),
            ERROR
        );
        assert!(logged_error("fmi3GetFloat64").contains("valueReferences[] is a null"));
        assert_eq!(
            fmi3GetFloat64(c, a.as_ptr(), 1, std::ptr::null_mut(), 1),
            ERROR
        );
        assert!(logged_error("fmi3GetFloat64").contains("values[] is a null"));
        let s = fmi3DoStep(
            c,
            0.0,
            0.1,
            true,
            std::ptr::null_mut(),
            &mut term,
            &mut early,
            &mut last,
        );
        assert_eq!(s, ERROR);
        assert!(logged_error("fmi3DoStep").contains("eventHandlingNeeded is a null"));
        assert_eq!(fmi3GetFMUState(c, std::ptr::null_mut()), ERROR);
        assert!(logged_error("fmi3GetFMUState").contains("FMUState is a null"));
        let s = fmi3GetDirectionalDerivative(
            c,
            a.as_ptr(),
            1,
            std::ptr::null(),
            1,
            buf.as_ptr(),
            1,
            buf.as_mut_ptr(),
            1,
        );
        assert_eq!(s, ERROR);
        assert!(logged_error("fmi3GetDirectionalDerivative").contains("knowns[] is a null"));
        // Wrong types and roles.
        let mut i = [0];
        assert_eq!(fmi3GetInt32(c, a.as_ptr(), 1, i.as_mut_ptr(), 1), ERROR);
        assert!(logged_error("fmi3GetInt32").contains("is the Float64 variable `a`"));
        assert_eq!(fmi3SetFloat64(c, a.as_ptr(), 1, buf.as_ptr(), 1), ERROR);
        assert!(logged_error("fmi3SetFloat64").contains("is an output"));
        let mut b = [false];
        assert_eq!(fmi3GetBoolean(c, a.as_ptr(), 1, b.as_mut_ptr(), 1), ERROR);
        assert!(logged_error("fmi3GetBoolean").contains("is the Float64 variable `a`"));
        assert_eq!(
            fmi3GetBoolean(c, std::ptr::null(), 0, b.as_mut_ptr(), 0),
            OK
        );
        // A step past the stop time is an error and the instance is then in state Error.
        assert_eq!(
            fmi3DoStep(c, 0.0, 2.0, true, &mut ev, &mut term, &mut early, &mut last),
            ERROR
        );
        assert!(logged_error("fmi3DoStep").contains("passes stopTime = 1"));
        assert_eq!(last, 0.0);
        assert_eq!(
            fmi3DoStep(c, 0.0, 0.5, true, &mut ev, &mut term, &mut early, &mut last),
            ERROR
        );
        assert!(logged_error("fmi3DoStep").contains("not allowed in state Error"));
        // Reset recovers.
        assert_eq!(fmi3Reset(c), OK);
        assert_eq!(
            fmi3EnterInitializationMode(c, false, 0.0, 0.0, false, 0.0),
            OK
        );
        assert_eq!(fmi3ExitInitializationMode(c), OK);
        assert_eq!(
            fmi3DoStep(c, 0.0, 0.5, true, &mut ev, &mut term, &mut early, &mut last),
            OK
        );
        assert_eq!(last, 0.5);
        take_log();
    }
    // Every unsupported function: fmi3Error and a message naming it and the feature.
    type Call = fn(Component) -> Status;
    let unsupported: [(&str, Call, &str); 12] = [
        (
            "fmi3EnterEventMode",
            |c| fmi3EnterEventMode(c),
            "hasEventMode",
        ),
        (
            "fmi3EnterStepMode",
            |c| fmi3EnterStepMode(c),
            "hasEventMode",
        ),
        (
            "fmi3EvaluateDiscreteStates",
            |c| fmi3EvaluateDiscreteStates(c),
            "hasEventMode",
        ),
        (
            "fmi3EnterConfigurationMode",
            |c| fmi3EnterConfigurationMode(c),
            "structural parameters",
        ),
        (
            "fmi3ExitConfigurationMode",
            |c| fmi3ExitConfigurationMode(c),
            "structural parameters",
        ),
        (
            "fmi3EnterContinuousTimeMode",
            |c| fmi3EnterContinuousTimeMode(c),
            "Model Exchange",
        ),
        ("fmi3SetTime", |c| fmi3SetTime(c, 1.0), "Model Exchange"),
        (
            "fmi3GetNumberOfContinuousStates",
            |c| fmi3GetNumberOfContinuousStates(c, std::ptr::null_mut()),
            "Model Exchange",
        ),
        (
            "fmi3GetClock",
            |c| fmi3GetClock(c, std::ptr::null(), 3, std::ptr::null_mut()),
            "no Clock variables",
        ),
        (
            "fmi3SetIntervalDecimal",
            |c| fmi3SetIntervalDecimal(c, std::ptr::null(), 1, std::ptr::null()),
            "no Clock variables",
        ),
        (
            "fmi3ActivateModelPartition",
            |c| fmi3ActivateModelPartition(c, 0, 0.0),
            "Scheduled Execution",
        ),
        (
            "fmi3GetOutputDerivatives",
            |c| {
                fmi3GetOutputDerivatives(
                    c,
                    std::ptr::null(),
                    1,
                    std::ptr::null(),
                    std::ptr::null_mut(),
                    1,
                )
            },
            "maxOutputDerivativeOrder",
        ),
    ];
    for (name, f, why) in unsupported {
        assert_eq!(f(c), ERROR, "{name}");
        let m = logged_error(name);
        assert!(m.contains("not supported") && m.contains(why), "{m}");
        // ... and on no live instance: fmi3Error without a message (no logger to reach).
        assert_eq!(f(std::ptr::null_mut()), ERROR, "{name}");
        assert!(take_log().is_empty());
    }
    // The instance still works after all of them.
    // SAFETY: c is live.
    unsafe {
        assert_eq!(
            fmi3DoStep(c, 0.5, 0.5, true, &mut ev, &mut term, &mut early, &mut last),
            OK
        );
    }
    fmi3FreeInstance(c);
    assert_eq!(registry::live_count(), before);
}

#[test]
fn an_instance_of_one_version_is_not_one_of_the_other() {
    let _s = serial();
    let res = resources();
    let p = Params::default();
    let c2 = Fmi2::new(&res, &p, 0.0);
    let c3 = Fmi3::new(&res, &p, 0.0);
    let mut buf = [0.0];
    let a = [Vr::A.raw()];
    // SAFETY: the handles are looked up, never trusted; the arrays have the stated lengths.
    unsafe {
        assert_eq!(
            fmi3GetFloat64(c2.0, a.as_ptr(), 1, buf.as_mut_ptr(), 1),
            ERROR
        );
        assert_eq!(fmi2GetReal(c3.0, a.as_ptr(), 1, buf.as_mut_ptr()), ERROR);
        // Freeing through the other version's function frees nothing.
        fmi3FreeInstance(c2.0);
        fmi2FreeInstance(c3.0);
        assert_eq!(fmi2GetReal(c2.0, a.as_ptr(), 1, buf.as_mut_ptr()), OK);
        assert_eq!(fmi3GetFloat64(c3.0, a.as_ptr(), 1, buf.as_mut_ptr(), 1), OK);
    }
    assert!(take_log().is_empty());
}
