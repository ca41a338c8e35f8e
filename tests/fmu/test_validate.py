"""The packed FMU passes fmpy's validation and fmu-manipulation-toolbox's checks, and its model
description carries the contract of docs/fmu.md."""

import pathlib
import zipfile

from fmpy import read_model_description
from fmpy.validation import validate_fmu

from fmu_support import INPUTS, INTEGER_OUTPUTS, K_NAMES, OUTPUTS, assert_fmutool_clean


def test_fmpy_validate_reports_no_problems(fmu_path):
    assert validate_fmu(fmu_path) == []


def test_fmutool_check_reports_no_problems(fmu_path):
    assert_fmutool_clean(fmu_path)


def test_archive_layout(fmu_path):
    names = set(zipfile.ZipFile(fmu_path).namelist())
    assert names == {"modelDescription.xml", "binaries/linux64/FormationFollower.so",
                     "resources/start-values.txt", "documentation/index.html"}


def test_model_description_contract(fmu_path):
    md = read_model_description(fmu_path, validate=True)
    assert md.fmiVersion == "2.0" and md.modelName == "FormationFollower"
    assert md.variableNamingConvention == "structured"
    cs = md.coSimulation
    assert cs.modelIdentifier == "FormationFollower"
    assert cs.canHandleVariableCommunicationStepSize
    assert cs.providesDirectionalDerivative
    assert cs.canGetAndSetFMUstate and cs.canSerializeFMUstate
    assert md.modelExchange is None
    de = md.defaultExperiment
    assert (float(de.startTime), float(de.stopTime), float(de.stepSize)) == (0.0, 60.0, 0.01)
    assert {c.name for c in md.logCategories} == {"logEvents", "logStatusWarning", "logStatusError",
                                                  "logEnvelope"}
    by = {v.name: v for v in md.modelVariables}
    params = K_NAMES + ["d_x0", "d_xf", "d_y0", "d_yf", "lambda_d", "v_min", "u_max", "a_max",
                        "omega_max"]
    # The envelope (docs/fmu.md), appended after `limited` so no value reference moved.
    envelope = ["h", "speed_min", "speed_max", "e_p_bound", "noise_p"]
    assert [v.name for v in md.modelVariables] == (params + INPUTS + OUTPUTS + INTEGER_OUTPUTS
                                                   + envelope + ["in_envelope", "envelope_flags"])
    for n in envelope:
        assert (by[n].causality, by[n].variability, by[n].initial) == ("parameter", "fixed", "exact")
        assert float(by[n].start) == 0.0, n  # the defaults: no certificate
    assert (by["in_envelope"].type, by["in_envelope"].variability) == ("Boolean", "discrete")
    assert (by["envelope_flags"].type, by["envelope_flags"].variability) == ("Integer", "discrete")
    for n in params:
        assert (by[n].causality, by[n].variability, by[n].initial) == ("parameter", "fixed", "exact")
    for n in INPUTS:
        assert by[n].causality == "input" and by[n].start is not None
    for n in OUTPUTS:
        assert (by[n].causality, by[n].initial) == ("output", "calculated")
        assert (by[n].type, by[n].variability) == ("Real", "continuous"), n
    # The limit flags: an Integer output, discrete as FMI 2.0 requires, after the existing
    # variables so no value reference moved.
    lim = by["limited"]
    assert (lim.type, lim.causality, lim.variability, lim.initial) == (
        "Integer", "output", "discrete", "calculated")
    assert lim.start is None and lim.valueReference == len(params + INPUTS + OUTPUTS)
    for v in md.modelVariables:
        assert v.description, v.name
        assert bool(v.unit) == (v.type == "Real"), v.name
    units = {"K[1,1]": "1/s2", "K[1,3]": "1/s", "d_x0": "m", "lambda_d": "1/s", "v_min": "m/s",
             "u_max": "m/s2", "omega_max": "rad/s", "theta": "rad", "v": "m/s", "a": "m/s2",
             "omega": "rad/s", "e_px": "m", "e_vx": "m/s", "u1": "m/s2"}
    for n, u in units.items():
        assert by[n].unit == u, n
    # Outputs and their input dependencies.
    deps = {u.variable.name: sorted(d.name for d in u.dependencies) for u in md.outputs}
    assert deps["e_px"] == ["rel_x"] and deps["e_vy"] == ["rel_vy"]
    assert deps["u1"] == sorted(["rel_x", "rel_y", "rel_vx", "rel_vy"])
    assert deps["a"] == sorted(INPUTS[:5]) and deps["omega"] == sorted(INPUTS)
    assert deps["limited"] == sorted(INPUTS)
    assert deps["in_envelope"] == deps["envelope_flags"] == sorted(INPUTS)
    assert {u.variable.name for u in md.initialUnknowns} == set(
        OUTPUTS + INTEGER_OUTPUTS + ["in_envelope", "envelope_flags"])
    # Defaults stated: K1 and Example 1's d(t).
    assert float(by["K[1,1]"].start) == -19.7203 and float(by["K[2,4]"].start) == -47.1743
    assert (float(by["d_x0"].start), float(by["d_xf"].start)) == (0.4, 1.4)
    assert (float(by["d_y0"].start), float(by["d_yf"].start)) == (0.5, 0.4)
    assert float(by["v_min"].start) == 0.01


def test_resource_start_values_equal_the_xml(fmu_path):
    md = read_model_description(fmu_path)
    text = zipfile.ZipFile(fmu_path).read("resources/start-values.txt").decode()
    pairs = dict(line.split(" = ") for line in text.splitlines() if line and not line.startswith("#"))
    starts = {v.name: float(v.start) for v in md.modelVariables if v.start is not None}
    assert {k: float(v) for k, v in pairs.items()} == starts


def test_documentation_describes_the_equations_and_variables(fmu_path):
    html = zipfile.ZipFile(fmu_path).read("documentation/index.html").decode()
    for needle in ["u = K e", "v_eff = sign(v) max(|v|, v_min)", "exp(-lambda_d t)",
                   "<code>omega_max</code>", "<code>K[2,4]</code>", "<code>limited</code>",
                   "<code>8</code> = v guard"]:
        assert needle in html, needle
