"""Misuse of the C API: every case returns fmi2Error or fmi2Discard (or a null instance) with a
readable message naming the function and the offending argument, never crashes, and leaves the
instance's values unchanged."""

import ctypes as C
import math

import pytest

from fmu_ctypes import CS, DISCARD, ERROR, ME, OK, Harness, expect, reals, vrs

OUT = ["a", "omega", "e_px", "u1"]


@pytest.fixture
def h(fmu_path):
    harness = Harness(fmu_path)
    yield harness
    harness.close()


@pytest.fixture
def live(h):
    """An initialized instance with some inputs set; returns (harness, instance, outputs)."""
    c = h.initialized()
    for n, v in dict(rel_x=1.1, rel_y=0.2, rel_vx=0.01, rel_vy=0.0, theta=0.4, v=0.3).items():
        assert h.set(c, n, v) == OK
    return h, c, h.get(c, *OUT)


# -- calls in the wrong state -------------------------------------------------------------------

def test_do_step_before_initialization(h):
    c = h.instantiate()
    expect(h, ERROR, h.fmi2DoStep(c, 0.0, 0.01, 1), "fmi2DoStep", "illegal call sequence",
           "Instantiated")


def test_get_real_before_initialization(h):
    c = h.instantiate()
    out = (C.c_double * 1)()
    expect(h, ERROR, h.fmi2GetReal(c, vrs(h.vr["a"]), 1, out), "fmi2GetReal",
           "illegal call sequence")


def test_setup_experiment_after_initialization(live):
    h, c, before = live
    expect(h, ERROR, h.fmi2SetupExperiment(c, 0, 0.0, 5.0, 0, 0.0), "fmi2SetupExperiment",
           "StepComplete")
    assert h.get(c, *OUT) == before


def test_exit_initialization_without_enter(h):
    c = h.instantiate()
    expect(h, ERROR, h.fmi2ExitInitializationMode(c), "fmi2ExitInitializationMode")


def test_cancel_step_without_an_asynchronous_step(live):
    h, c, _ = live
    expect(h, ERROR, h.fmi2CancelStep(c), "fmi2CancelStep", "illegal call sequence")


def test_step_after_terminate(live):
    h, c, before = live
    assert h.fmi2Terminate(c) == OK
    expect(h, ERROR, h.fmi2DoStep(c, 0.0, 0.01, 1), "Terminated")
    assert h.get(c, *OUT) == before  # still readable after terminate


def test_fixed_parameter_after_initialization(live):
    h, c, before = live
    expect(h, ERROR, h.set(c, "K[1,1]", -1.0), "`K[1,1]`", "fixed parameter")
    assert h.get(c, "K[1,1]") == [-19.7203] and h.get(c, *OUT) == before


def test_output_cannot_be_set(live):
    h, c, before = live
    expect(h, ERROR, h.set(c, "omega", 1.0), "`omega`", "is an output")
    assert h.get(c, *OUT) == before


# -- null pointers ------------------------------------------------------------------------------

def test_null_instance_is_rejected_everywhere(h):
    out = (C.c_double * 1)()
    assert h.fmi2GetReal(None, vrs(0), 1, out) == ERROR
    assert h.fmi2SetReal(None, vrs(0), 1, reals(1.0)) == ERROR
    assert h.fmi2DoStep(None, 0.0, 0.01, 1) == ERROR
    assert h.fmi2EnterInitializationMode(None) == ERROR
    assert h.fmi2Reset(None) == ERROR
    h.fmi2FreeInstance(None)  # a no-op, no crash


def test_null_callbacks_give_no_instance(h):
    assert not h.instantiate(callbacks=False)


def test_null_guid_and_name(h):
    assert not h.lib.fmi2Instantiate(b"x", CS, None, h.resources.encode(),
                                     C.byref(h.callbacks), 0, 0)
    assert "fmuGUID is a null pointer" in h.last()[2]
    assert not h.lib.fmi2Instantiate(None, CS, h.md.guid.encode(), h.resources.encode(),
                                     C.byref(h.callbacks), 0, 0)
    assert "instanceName is a null pointer" in h.last()[2]


def test_null_value_arrays(live):
    h, c, before = live
    out = (C.c_double * 1)()
    expect(h, ERROR, h.fmi2GetReal(c, None, 1, out), "fmi2GetReal", "vr[] is a null pointer")
    expect(h, ERROR, h.fmi2GetReal(c, vrs(0), 1, None), "value[] is a null pointer")
    expect(h, ERROR, h.fmi2SetReal(c, vrs(h.vr["rel_x"]), 1, None), "fmi2SetReal", "value[]")
    assert h.fmi2GetReal(c, None, 0, None) == OK  # nvr = 0 needs no arrays
    assert h.get(c, *OUT) == before


def test_null_state_and_status_pointers(live):
    h, c, _ = live
    expect(h, ERROR, h.fmi2GetFMUstate(c, None), "fmi2GetFMUstate", "FMUstate")
    expect(h, ERROR, h.fmi2SetFMUstate(c, None), "fmi2SetFMUstate", "FMUstate")
    expect(h, ERROR, h.fmi2GetRealStatus(c, 2, None), "fmi2GetRealStatus", "value")
    size = C.c_size_t()
    expect(h, ERROR, h.fmi2SerializedFMUstateSize(c, None, C.byref(size)),
           "FMUstate is not a live FMU state of this instance")
    expect(h, ERROR, h.fmi2SetDebugLogging(c, 1, 2, None), "categories[]")


def test_null_directional_derivative_arrays(live):
    h, c, _ = live
    out = (C.c_double * 1)()
    expect(h, ERROR, h.fmi2GetDirectionalDerivative(c, vrs(h.vr["a"]), 1, None, 1, reals(1.0),
                                                    out), "vKnown_ref[]")
    expect(h, ERROR, h.fmi2GetDirectionalDerivative(c, vrs(h.vr["a"]), 1, vrs(h.vr["v"]), 1,
                                                    reals(1.0), None), "dvUnknown[]")


# -- unknown value references -------------------------------------------------------------------

def test_unknown_value_reference(live):
    h, c, before = live
    out = (C.c_double * 2)()
    expect(h, ERROR, h.fmi2GetReal(c, vrs(0, 999), 2, out), "vr[1] = 999",
           "not a value reference")
    expect(h, ERROR, h.fmi2SetReal(c, vrs(h.vr["rel_x"], 999), 2, reals(5.0, 1.0)),
           "vr[1] = 999")
    assert h.get(c, "rel_x") == [1.1] and h.get(c, *OUT) == before  # nothing stored


def test_value_reference_of_a_type_it_does_not_have(live):
    h, c, _ = live
    ints = (C.c_int * 1)()
    expect(h, ERROR, h.fmi2GetInteger(c, vrs(0), 1, ints), "vr[0] = 0",
           "is the Real variable `K[1,1]`, not of type Integer")
    lim = h.vr["limited"]
    out = (C.c_double * 1)()
    expect(h, ERROR, h.fmi2GetReal(c, vrs(lim), 1, out), f"vr[0] = {lim}",
           "is the Integer variable `limited`, not of type Real")
    expect(h, ERROR, h.fmi2SetReal(c, vrs(h.vr["rel_x"], lim), 2, reals(5.0, 1.0)),
           f"vr[1] = {lim}", "Integer variable `limited`")
    expect(h, ERROR, h.fmi2SetInteger(c, vrs(lim), 1, ints), "`limited`",
           "is an output and cannot be set")
    assert h.get(c, "rel_x") == [1.1]  # nothing stored
    expect(h, ERROR, h.fmi2SetBoolean(c, vrs(3), 1, ints),
           "is the Real variable `K[1,4]`, not of type Boolean")
    # The one Boolean, in_envelope, is an output.
    expect(h, ERROR, h.fmi2SetBoolean(c, vrs(h.vr["in_envelope"]), 1, ints), "`in_envelope`",
           "is an output and cannot be set")
    strs = (C.c_char_p * 1)()
    expect(h, ERROR, h.fmi2GetString(c, vrs(3), 1, strs), "no String variables")
    assert h.fmi2GetInteger(c, None, 0, None) == OK


def test_directional_derivative_of_non_output_or_w_r_t_non_input(live):
    h, c, _ = live
    out = (C.c_double * 1)()
    expect(h, ERROR, h.fmi2GetDirectionalDerivative(c, vrs(h.vr["a"]), 1, vrs(h.vr["K[1,1]"]),
                                                    1, reals(1.0), out),
           "vKnown_ref[0] = 0 is not an input")
    expect(h, ERROR, h.fmi2GetDirectionalDerivative(c, vrs(h.vr["v"]), 1, vrs(h.vr["v"]), 1,
                                                    reals(1.0), out), "is not an output")
    expect(h, ERROR, h.fmi2GetDirectionalDerivative(c, vrs(h.vr["limited"]), 1, vrs(h.vr["v"]),
                                                    1, reals(1.0), out),
           "Integer output `limited`, which has no derivative")


# -- NaN / Inf and out-of-range values ----------------------------------------------------------

@pytest.mark.parametrize("name,value", [("rel_x", math.nan), ("theta", math.inf),
                                         ("v", -math.inf), ("rel_vy", math.nan)])
def test_non_finite_input(live, name, value):
    h, c, before = live
    old = h.get(c, name)
    expect(h, ERROR, h.set(c, name, value), f"{name} = ", "must be a finite number")
    assert h.get(c, name) == old and h.get(c, *OUT) == before


@pytest.mark.parametrize("name,value", [("K[2,3]", math.nan), ("u_max", math.inf),
                                         ("lambda_d", math.nan)])
def test_non_finite_parameter(h, name, value):
    c = h.instantiate()
    expect(h, ERROR, h.set(c, name, value), name, "must be a finite number")


@pytest.mark.parametrize("value,rule", [(-0.01, "must be > 0"), (0.0, "must be > 0")])
def test_negative_or_zero_v_min(h, value, rule):
    c = h.instantiate()
    expect(h, ERROR, h.set(c, "v_min", value), f"v_min = {value:g}", rule)
    assert h.fmi2EnterInitializationMode(c) == OK
    assert h.get(c, "v_min") == [0.01]


@pytest.mark.parametrize("name", ["u_max", "a_max", "omega_max", "lambda_d"])
def test_negative_bounds(h, name):
    c = h.instantiate()
    expect(h, ERROR, h.set(c, name, -1.0), name, "must be >= 0")


# -- doStep arguments ---------------------------------------------------------------------------

@pytest.mark.parametrize("step", [0.0, -0.01, math.nan])
def test_non_positive_step(live, step):
    h, c, before = live
    got = h.fmi2DoStep(c, 0.0, step, 1)
    expect(h, ERROR, got, "fmi2DoStep", "communicationStepSize")
    # The instance is in mode Error: values readable and unchanged, stepping refused, reset works.
    assert h.get(c, *OUT) == before
    assert h.fmi2DoStep(c, 0.0, 0.01, 1) == ERROR and "illegal call sequence" in h.last()[2]
    assert h.fmi2Reset(c) == OK


def test_communication_point_inconsistent_with_the_fmu_time(live):
    h, c, before = live
    assert h.fmi2DoStep(c, 0.0, 0.01, 1) == OK
    after = h.get(c, *OUT)
    expect(h, ERROR, h.fmi2DoStep(c, 0.5, 0.01, 1), "currentCommunicationPoint = 0.5",
           "differs from the FMU's time 0.01")
    assert h.get(c, *OUT) == after


def test_no_step_past_stop_time(h):
    c = h.initialized(stop=0.02)
    assert h.fmi2DoStep(c, 0.0, 0.01, 1) == OK
    assert h.fmi2DoStep(c, 0.01, 0.01, 1) == OK
    expect(h, ERROR, h.fmi2DoStep(c, 0.02, 0.01, 1), "passes stopTime = 0.02")
    t = C.c_double()
    assert h.fmi2GetRealStatus(c, 2, C.byref(t)) == ERROR  # mode Error: status calls refused
    assert h.get(c, "e_px")  # values still readable


def test_stop_time_before_start_time(h):
    c = h.instantiate()
    expect(h, ERROR, h.fmi2SetupExperiment(c, 0, 0.0, 1.0, 1, 0.5), "stopTime = 0.5")


# -- instantiation ------------------------------------------------------------------------------

def test_wrong_guid(h):
    assert not h.instantiate(guid=b"{00000000-0000-0000-0000-000000000000}")
    assert "does not match this binary's GUID" in h.last()[2]


def test_model_exchange_is_refused(h):
    assert not h.instantiate(kind=ME)
    assert "co-simulation only" in h.last()[2]


@pytest.mark.parametrize("uri,needle", [(b"http://host/res", "not a file: URI"),
                                        (b"file:///nonexistent%20dir/resources",
                                         "/nonexistent dir/resources/start-values.txt"),
                                        (b"file:///a%zz", "malformed percent escape")])
def test_bad_resource_location(h, uri, needle):
    assert not h.instantiate(resources=uri)
    assert needle in h.last()[2], h.last()


def test_malformed_start_value_resource(h):
    path = h.dir / "resources" / "start-values.txt"
    path.write_text(path.read_text().replace("v_min = 0.01", "v_min = -3"))
    assert not h.instantiate()
    msg = h.last()[2]
    assert "start-values.txt:" in msg and "v_min = -3 rejected: must be > 0" in msg, msg


def test_percent_encoded_resource_path_with_spaces_is_decoded(h):
    assert "%20" in h.resources
    c = h.instantiate(logging_on=True)
    assert c
    assert any(str(h.dir / "resources") in m for _, cat, m in h.messages if cat == "logEvents")


# -- logging ------------------------------------------------------------------------------------

def test_unknown_log_category(live):
    h, c, _ = live
    cats = (C.c_char_p * 2)(b"logEvents", b"logNonsense")
    expect(h, ERROR, h.fmi2SetDebugLogging(c, 1, 2, cats), "unknown log category `logNonsense`",
           "logEvents, logStatusWarning, logStatusError")
    ok = (C.c_char_p * 1)(b"logEvents")
    assert h.fmi2SetDebugLogging(c, 1, 1, ok) == OK


def test_errors_are_not_logged_once_the_category_is_off(live):
    h, c, _ = live
    off = (C.c_char_p * 1)(b"logStatusError")
    assert h.fmi2SetDebugLogging(c, 0, 1, off) == OK
    n = len(h.messages)
    assert h.set(c, "rel_x", math.nan) == ERROR
    assert len(h.messages) == n


def test_guard_is_logged_once(h):
    c = h.initialized(logging_on=True)
    for k in range(5):
        assert h.set(c, "v", 0.0 if k % 2 else 0.001) == OK
        h.get(c, "omega")
        assert h.fmi2DoStep(c, 0.01 * k, 0.01, 1) == OK
    guard = [m for s, cat, m in h.messages if "v_min guard engaged" in m]
    assert len(guard) == 1 and "Remark 2" in guard[0], guard


# -- FMU state ----------------------------------------------------------------------------------

def test_foreign_or_corrupt_state(live):
    h, c, before = live
    fake = C.create_string_buffer(64)
    expect(h, ERROR, h.fmi2SetFMUstate(c, C.cast(fake, C.c_void_p)),
           "not a live FMU state of this instance")
    state = C.c_void_p()
    expect(h, ERROR, h.fmi2DeSerializeFMUstate(c, b"garbage!", 8, C.byref(state)),
           "serialized FMU state rejected", "magic")
    assert not state.value
    assert h.get(c, *OUT) == before


def test_freed_state_and_state_of_another_instance_are_rejected(live):
    """States are looked up among the instance's own: a freed one, or one another instance made,
    is rejected with a message (the instance's logger is reachable), never dereferenced."""
    h, c, before = live
    state = C.c_void_p()
    assert h.fmi2GetFMUstate(c, C.byref(state)) == OK and state.value
    stale = C.c_void_p(state.value)
    assert h.fmi2FreeFMUstate(c, C.byref(state)) == OK and not state.value
    size = C.c_size_t()
    for call in (lambda: h.fmi2SetFMUstate(c, stale),
                 lambda: h.fmi2SerializedFMUstateSize(c, stale, C.byref(size)),
                 lambda: h.fmi2FreeFMUstate(c, C.byref(C.c_void_p(stale.value)))):
        expect(h, ERROR, call(), "not a live FMU state of this instance")
    other = h.initialized()
    theirs = C.c_void_p()
    assert h.fmi2GetFMUstate(other, C.byref(theirs)) == OK
    expect(h, ERROR, h.fmi2SetFMUstate(c, theirs), "fmi2SetFMUstate",
           "not a live FMU state of this instance")
    expect(h, ERROR, h.fmi2FreeFMUstate(c, C.byref(theirs)), "fmi2FreeFMUstate")
    assert theirs.value  # not freed by the wrong instance
    assert h.fmi2SetFMUstate(other, theirs) == OK  # and still live in its own
    assert h.get(c, *OUT) == before


def test_freed_or_foreign_instance_pointer_is_rejected(h):
    """A freed instance, a random heap block and a null pointer get fmi2Error (no logger is
    reachable without an instance), without a crash; freeing twice is harmless."""
    c = h.initialized()
    h.instances.remove(c)
    h.fmi2FreeInstance(c)
    n = len(h.messages)
    out = (C.c_double * 1)()
    block = C.create_string_buffer(4096)  # looks like nothing this FMU made
    for comp in (c, C.cast(block, C.c_void_p).value, None):
        assert h.fmi2GetReal(comp, vrs(h.vr["a"]), 1, out) == ERROR
        assert h.fmi2DoStep(comp, 0.0, 0.01, 1) == ERROR
        assert h.fmi2SetReal(comp, vrs(h.vr["v"]), 1, reals(1.0)) == ERROR
        h.fmi2FreeInstance(comp)
    assert len(h.messages) == n
    assert h.initialized()  # the library still works


def test_serialize_into_a_short_buffer(live):
    h, c, _ = live
    state = C.c_void_p()
    assert h.fmi2GetFMUstate(c, C.byref(state)) == OK
    size = C.c_size_t()
    assert h.fmi2SerializedFMUstateSize(c, state, C.byref(size)) == OK
    buf = C.create_string_buffer(size.value)
    expect(h, ERROR, h.fmi2SerializeFMUstate(c, state, buf, size.value - 1), "is smaller than")
    assert h.fmi2SerializeFMUstate(c, state, buf, size.value) == OK
    data = bytearray(buf.raw)
    data[8] = 9  # the format version
    other = C.c_void_p()
    expect(h, ERROR, h.fmi2DeSerializeFMUstate(c, bytes(data), len(data), C.byref(other)),
           "format version 9")
    assert h.fmi2FreeFMUstate(c, C.byref(state)) == OK and not state.value
    assert h.fmi2FreeFMUstate(c, C.byref(state)) == OK  # freeing a null state is a no-op


def test_unsupported_status_kinds_and_interpolation(live):
    h, c, _ = live
    s = C.c_int()
    assert h.fmi2GetStatus(c, 0, C.byref(s)) == DISCARD
    assert h.fmi2GetBooleanStatus(c, 3, C.byref(s)) == OK and s.value == 0
    t = C.c_double()
    assert h.fmi2GetRealStatus(c, 2, C.byref(t)) == OK and t.value == 0.0
    order = (C.c_int * 1)(1)
    expect(h, ERROR, h.fmi2SetRealInputDerivatives(c, vrs(h.vr["v"]), 1, order, reals(1.0)),
           "canInterpolateInputs")


# -- callbacks and reset ------------------------------------------------------------------------

def test_callbacks_are_copied_at_instantiation(h):
    """The importer may reuse its callback struct: the instance keeps the logger it was given."""
    from fmu_ctypes import Callbacks, LOGGER, ALLOC, FREE, STEP_FINISHED
    cb = Callbacks(h._logger, ALLOC(), FREE(), STEP_FINISHED(), None)
    c = h.lib.fmi2Instantiate(b"copied", CS, h.md.guid.encode(), h.resources.encode(),
                              C.byref(cb), 0, 0)
    assert c
    h.instances.append(c)
    C.memset(C.byref(cb), 0, C.sizeof(cb))  # the importer's struct is gone
    n = len(h.messages)
    assert h.set(c, "v_min", -1.0) == ERROR
    assert len(h.messages) == n + 1 and "v_min = -1 rejected" in h.last()[2]


def test_reset_restores_the_start_values(live):
    h, c, _ = live
    assert h.fmi2DoStep(c, 0.0, 0.01, 1) == OK
    assert h.fmi2Reset(c) == OK
    assert h.set(c, "K[1,1]", -2.0) == OK  # Instantiated again: parameters settable
    assert h.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0) == OK
    assert h.fmi2EnterInitializationMode(c) == OK and h.fmi2ExitInitializationMode(c) == OK
    assert h.get(c, "rel_x", "theta", "K[1,1]", "K[2,2]") == [0.0, 0.0, -2.0, -19.7203]
    t = C.c_double()
    assert h.fmi2GetRealStatus(c, 2, C.byref(t)) == OK and t.value == 0.0
