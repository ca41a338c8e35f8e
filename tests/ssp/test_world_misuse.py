"""Misuse of the world FMU's C API (Example 2's `FormationWorld`), driven through ctypes as
tests/fmu/test_misuse.py drives the controller: every case returns fmi2Error (or a null
instance) with a message naming the function and what was wrong, never crashes, and leaves the
world's values unchanged. The FMI layer is the controller's (crates/fmi2cs, fuzzed there with 10^4
random call sequences in `make test`); these cases cover what the world adds: its scenario
resources, its Integer parameters, its step rule (H a whole multiple of h) and its table."""

import ctypes as C
import math
import shutil
import subprocess

import pytest

from fmu_ctypes import DISCARD, ERROR, OK, Harness, expect, vrs
from ssp_support import ROOT, TESTBENCH, WORLD_LIB

H = 0.01
OUT = ["follower1.rel_x", "follower1.x", "follower2.e_py", "leader.v"]


@pytest.fixture(scope="module")
def world_fmu(tmp_path_factory):
    out = tmp_path_factory.mktemp("world") / "Example2.world.fmu"
    subprocess.run([str(TESTBENCH), "export-world", str(ROOT / "models" / "example2.toml"), "-o",
                    str(out), "--lib", str(WORLD_LIB)], check=True, capture_output=True, text=True)
    return out


@pytest.fixture
def h(world_fmu):
    harness = Harness(world_fmu)
    yield harness
    harness.close()


@pytest.fixture
def live(h):
    c = h.initialized()
    for n, v in {"follower1.a": 0.1, "follower1.omega": -0.2}.items():
        assert h.set(c, n, v) == OK
    assert h.fmi2DoStep(c, 0.0, H, 1) == OK
    return h, c, h.get(c, *OUT)


def test_do_step_before_initialization(h):
    c = h.instantiate()
    expect(h, ERROR, h.fmi2DoStep(c, 0.0, H, 1), "fmi2DoStep", "illegal call sequence")


@pytest.mark.parametrize("step", [1.5 * H, 0.5 * H, 2.5 * H])
def test_a_step_that_is_not_a_multiple_of_h_is_refused_and_changes_nothing(live, step):
    h, c, before = live
    got = h.fmi2DoStep(c, H, step, 1)
    assert got in (ERROR, DISCARD), (got, h.messages[-3:])
    msg = h.last()[2]
    assert f"communicationStepSize = {step!r}" in msg and "whole multiple" in msg, msg
    assert h.get(c, *OUT) == before
    assert h.fmi2DoStep(c, H, 2 * H, 1) == OK, h.messages[-3:]


@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf])
def test_non_finite_command_is_refused(live, value):
    h, c, before = live
    expect(h, ERROR, h.set(c, "follower2.a", value), "fmi2SetReal")
    assert h.fmi2DoStep(c, H, H, 1) == OK


def test_outputs_cannot_be_set(live):
    h, c, before = live
    expect(h, ERROR, h.set(c, "follower1.x", 3.0), "fmi2SetReal", "follower1.x")
    assert h.get(c, *OUT) == before


def test_unknown_value_reference(live):
    h, c, _ = live
    out = (C.c_double * 1)()
    expect(h, ERROR, h.fmi2GetReal(c, vrs(10 ** 6), 1, out), "fmi2GetReal", "1000000")


def test_the_plant_parameter_takes_only_known_codes_and_only_before_initialization(h):
    c = h.instantiate()
    expect(h, ERROR, h.set_integer(c, "plant", 7), "fmi2SetInteger", "plant")
    assert h.set_integer(c, "seed", 5) == OK
    expect(h, ERROR, h.set_integer(c, "seed", -1), "fmi2SetInteger", "seed")
    c2 = h.initialized()
    expect(h, ERROR, h.set_integer(c2, "plant", 0), "fmi2SetInteger")


def test_wrong_guid_gives_no_instance(h):
    assert not h.instantiate(guid=b"{00000000-0000-0000-0000-000000000000}")
    assert "GUID" in h.last()[2] or "guid" in h.last()[2], h.last()


def test_missing_scenario_resource_gives_no_instance_and_says_so(h):
    shutil.move(h.dir / "resources" / "scenario.toml", h.dir / "elsewhere.toml")
    assert not h.instantiate()
    assert "scenario.toml" in h.last()[2], h.last()


def test_null_instance_is_rejected(h):
    # No instance, so no logger to tell: the status is the whole answer.
    assert h.fmi2DoStep(None, 0.0, H, 1) == ERROR


def test_state_round_trip_through_the_c_api(live):
    h, c, _ = live
    state = C.c_void_p()
    assert h.fmi2GetFMUstate(c, C.byref(state)) == OK
    assert h.fmi2DoStep(c, H, 3 * H, 1) == OK
    after = h.get(c, *OUT)
    assert h.fmi2SetFMUstate(c, state) == OK
    assert h.fmi2DoStep(c, H, 3 * H, 1) == OK
    assert h.get(c, *OUT) == after
    assert h.fmi2FreeFMUstate(c, C.byref(state)) == OK
