"""The FMI 3.0 FMU (target/fmu/FormationFollower-fmi3.fmu, `make fmu`) in fmpy: validate_fmu
reports nothing, its model description declares K as one 2 x 4 Float64 array and the
independent variable time, simulate_fmu runs it, and on the same inputs its outputs equal the
FMI 2.0 FMU's bit for bit (through simulate_fmu and through fmpy's FMU3Slave / FMU2Slave with
designed gains, every limit engaged)."""

import os
import pathlib
import zipfile
from xml.etree import ElementTree

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave
from fmpy.validation import validate_fmu

from fmu_support import INPUTS, OUTPUTS, ROOT, input_sequence, law, limited_bits, limited_params

FMU3 = pathlib.Path(os.environ.get("FORMATION_FMU3",
                                   ROOT / "target" / "fmu" / "FormationFollower-fmi3.fmu"))


@pytest.fixture(scope="session")
def fmu3_path():
    if not FMU3.is_file():
        raise FileNotFoundError(f"{FMU3} is missing: run `make fmu` first")
    return str(FMU3)


def test_fmpy_validate_reports_no_problems(fmu3_path):
    assert validate_fmu(fmu3_path) == []


def test_archive_layout(fmu3_path):
    names = set(zipfile.ZipFile(fmu3_path).namelist())
    assert names == {"modelDescription.xml", "binaries/x86_64-linux/FormationFollower.so",
                     "resources/start-values.txt", "documentation/index.html"}


def test_model_description_declares_the_k_array_and_time(fmu3_path, fmu_path):
    md3 = read_model_description(fmu3_path, validate=True)
    md2 = read_model_description(fmu_path)
    assert md3.fmiVersion == "3.0" and md3.modelName == "FormationFollower"
    assert md3.instantiationToken != md2.guid
    cs = md3.coSimulation
    assert cs.canGetAndSetFMUstate and cs.canSerializeFMUstate  # fmpy's FMI 2.0 field names
    assert cs.providesAdjointDerivatives and not cs.hasEventMode
    # fmpy 0.3.32 drops FMI 3.0's providesDirectionalDerivatives: read it from the XML.
    root = ElementTree.fromstring(zipfile.ZipFile(fmu3_path).read("modelDescription.xml"))
    assert root.find("CoSimulation").get("providesDirectionalDerivatives") == "true"
    by = {v.name: v for v in md3.modelVariables}
    k = by["K"]
    assert (k.type, k.causality, k.variability) == ("Float64", "parameter", "fixed")
    assert [d.start for d in k.dimensions] == [2, 4]
    # Row-major: the FMI 2.0 FMU's K[i,j] start values in the order K[1,1], K[1,2], ...
    k2 = [float(by2.start) for by2 in md2.modelVariables if by2.name.startswith("K[")]
    assert [float(s) for s in k.start.split()] == k2
    assert k.valueReference == next(v.valueReference for v in md2.modelVariables
                                    if v.name == "K[1,1]")
    t = by["time"]
    assert (t.type, t.causality, t.variability, t.unit) == ("Float64", "independent",
                                                            "continuous", "s")
    lim = by["limited"]
    assert (lim.type, lim.causality, lim.variability) == ("Int32", "output", "discrete")
    # Every other variable is the FMI 2.0 one under the same name and value reference.
    for v2 in md2.modelVariables:
        if v2.name.startswith("K["):
            continue
        v3 = by[v2.name]
        assert (v3.valueReference, v3.causality, v3.variability, v3.unit, v3.start) == (
            v2.valueReference, v2.causality, v2.variability, v2.unit, v2.start), v2.name
    assert {u.variable.name for u in md3.outputs} == set(OUTPUTS) | {"limited", "in_envelope",
                                                                    "envelope_flags"}


def random_inputs(n, seed):
    """n random points over wide ranges (every branch of the law for limited_params)."""
    rng = np.random.default_rng(seed)
    xs = input_sequence(60)
    for _ in range(n):
        xs.append(dict(rel_x=rng.uniform(-5, 5), rel_y=rng.uniform(-5, 5),
                       rel_vx=rng.uniform(-2, 2), rel_vy=rng.uniform(-2, 2),
                       theta=rng.uniform(-7, 7), v=rng.uniform(-0.05, 1.5)))
    return xs


def test_simulate_fmu_runs_it_and_equals_fmi2_bit_for_bit(fmu3_path, fmu_path):
    h, n = 0.01, 400
    t = np.arange(n + 1) * h
    rng = np.random.default_rng(21)
    signals = np.zeros(len(t), dtype=[("time", np.float64)] + [(x, np.float64) for x in INPUTS])
    signals["time"] = t
    for x in INPUTS:
        signals[x] = rng.normal(scale=2.0, size=len(t))
    outs = OUTPUTS + ["limited"]
    # The limits as start values of the simulation, so saturated branches are compared too.
    starts = dict(a_max=2.0, omega_max=40.0, u_max=5.0)
    r2 = simulate_fmu(fmu_path, stop_time=n * h, step_size=h, output_interval=h, input=signals,
                      output=outs, start_values=starts)
    r3 = simulate_fmu(fmu3_path, stop_time=n * h, step_size=h, output_interval=h, input=signals,
                      output=outs, start_values=starts)
    assert len(r3) == len(r2) == n + 1
    assert np.array_equal(r2["time"], r3["time"])
    for o in outs:
        assert r2[o].tobytes() == r3[o].tobytes(), o
    # The u bound, the a and the omega saturation engaged at some points.
    assert np.bitwise_or.reduce(r3["limited"]) & 7 == 7, np.unique(r3["limited"])


class Slaves:
    """The FMI 2.0 and FMI 3.0 FMUs side by side in fmpy, set and read by name."""

    def __init__(self, fmu2, fmu3, params, t0):
        self.md2, self.md3 = read_model_description(fmu2), read_model_description(fmu3)
        self.vr2 = {v.name: v.valueReference for v in self.md2.modelVariables}
        self.vr3 = {v.name: v.valueReference for v in self.md3.modelVariables}
        self.s2 = FMU2Slave(guid=self.md2.guid, unzipDirectory=extract(fmu2),
                            modelIdentifier="FormationFollower", instanceName="f2")
        self.s3 = FMU3Slave(guid=self.md3.instantiationToken, unzipDirectory=extract(fmu3),
                            modelIdentifier="FormationFollower", instanceName="f3")
        self.s2.instantiate()
        self.s3.instantiate()
        k = [params[f"K[{i},{j}]"] for i in (1, 2) for j in (1, 2, 3, 4)]
        rest = {n: v for n, v in params.items() if not n.startswith("K[")}
        self.s2.setReal([self.vr2[f"K[{i},{j}]"] for i in (1, 2) for j in (1, 2, 3, 4)], k)
        # FMI 3.0: K is one value reference with eight values, row-major.
        self.s3.setFloat64([self.vr3["K"]], k)
        self.s2.setReal([self.vr2[n] for n in rest], list(rest.values()))
        self.s3.setFloat64([self.vr3[n] for n in rest], list(rest.values()))
        self.s2.setupExperiment(startTime=t0)
        self.s2.enterInitializationMode()
        self.s2.exitInitializationMode()
        self.s3.enterInitializationMode(startTime=t0)
        self.s3.exitInitializationMode()
        self.t = t0

    def set(self, x):
        self.s2.setReal([self.vr2[n] for n in INPUTS], [x[n] for n in INPUTS])
        self.s3.setFloat64([self.vr3[n] for n in INPUTS], [x[n] for n in INPUTS])

    def get(self):
        r2 = self.s2.getReal([self.vr2[n] for n in OUTPUTS])
        r3 = self.s3.getFloat64([self.vr3[n] for n in OUTPUTS])
        l2 = self.s2.getInteger([self.vr2["limited"]])
        l3 = self.s3.getInt32([self.vr3["limited"]])
        return (np.array(r2), l2[0]), (np.array(r3), l3[0])

    def step(self, h):
        self.s2.doStep(currentCommunicationPoint=self.t, communicationStepSize=h)
        self.s3.doStep(currentCommunicationPoint=self.t, communicationStepSize=h)
        self.t += h

    def close(self):
        for s in (self.s2, self.s3):
            s.terminate()
            s.freeInstance()


def test_designed_gains_and_every_limit_agree_bit_for_bit(fmu3_path, fmu_path):
    p = limited_params()
    both = Slaves(fmu_path, fmu3_path, p, t0=0.25)
    bits = 0
    for k, x in enumerate(random_inputs(600, seed=3)):
        both.set(x)
        (o2, l2), (o3, l3) = both.get()
        assert o2.tobytes() == o3.tobytes() and l2 == l3, (k, x, o2, o3)
        want, active = law(p, both.t, x)
        assert np.allclose(o3, want, rtol=1e-12, atol=1e-12), (k, o3, want)
        assert l3 == limited_bits(active)
        bits |= l3
        both.step(0.005 + 0.001 * (k % 7))
    assert bits == 15, bits
    both.close()


def test_adjoint_is_the_transposed_directional_derivative(fmu3_path, fmu_path):
    """fmi3GetAdjointDerivative = seed^T J where J comes column by column from
    fmi3GetDirectionalDerivative (1e-13 relative: two summation orders of eight products)."""
    p = limited_params()
    both = Slaves(fmu_path, fmu3_path, p, t0=0.0)
    vr = both.vr3
    outs = [vr[n] for n in OUTPUTS]
    ins = [vr[n] for n in INPUTS]
    rng = np.random.default_rng(5)
    for x in input_sequence(20):
        both.set(x)
        J = np.array([both.s3.getDirectionalDerivative(outs, [i], [1.0]) for i in ins]).T
        J2 = np.array([both.s2.getDirectionalDerivative(
            [both.vr2[n] for n in OUTPUTS], [both.vr2[n]], [1.0]) for n in INPUTS]).T
        assert J.tobytes() == J2.tobytes()
        seed = rng.uniform(-1, 1, size=len(outs))
        adj = np.array(both.s3.getAdjointDerivative(outs, ins, list(seed), nSensitivity=len(ins)))
        want = seed @ J
        assert np.allclose(adj, want, rtol=1e-13, atol=1e-13 * np.abs(J).sum()), (adj, want)
        both.step(0.01)
    both.close()
