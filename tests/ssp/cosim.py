"""The co-simulation harness: run an SSP package (as written by the `ssp-pack` crate) or the same
FMUs in each importer, and return the runs in one shape so they can be compared.

Every run function returns a dict of NumPy arrays with one entry per communication step k = 1..n:
`"time"` (t_k = k h) and one column per observed variable, holding its value *after* step k
(at t_k). Columns of the SSP runners are named `COMPONENT.VARIABLE` (`world.r1.x`, `r1.a`);
the master loop's are the world's variable names (`r1.x`).

The importers and their exchange schemes (docs/ssp.md, docs/cosim-research.md sections 3-5):
- `run_master_loop(..., scheme="gauss-seidel")`: the testbench's: measure at t_k, evaluate the law
  on it, hold (a, omega) over [t_k, t_k + h]; exact.
- `run_master_loop(..., scheme="jacobi")` and `run_libcosim`: every component steps, then outputs
  are copied to inputs: the command over [t_k, t_k + h] is law(t_k, y(t_{k-1})) for k >= 1, a
  one-step measurement delay (k = 0 uses y(0): libcosim's initialization iterations).
- `run_fmpy_ssp` (`simulate_ssp`): Jacobi too, but every connector starts at 0 (a zero-input
  transient over the first two steps) and the SSD's ParameterBindings are ignored by fmpy, so they
  are passed as its `parameter_set` here.
- `build_container` / `run_container`: fmu-manipulation-toolbox's container FMU, run by fmpy.
"""

import pathlib
import shutil
import subprocess
import sys
import zipfile

import numpy as np

# The controller FMU's inputs, in the order the world exposes them per robot as `ROBOT.NAME`.
CONTROLLER_INPUTS = ["rel_x", "rel_y", "rel_vx", "rel_vy", "theta", "v"]
COMMANDS = ["a", "omega"]


def _ns(h):
    """h in integer nanoseconds (libcosim's time unit); refuses an h that is not one."""
    h_ns = int(round(h * 1e9))
    if h_ns <= 0 or abs(h_ns * 1e-9 - h) > 1e-15 * max(1.0, h):
        raise ValueError(f"step {h!r} s is not a whole number of nanoseconds")
    return h_ns


# --- validation --------------------------------------------------------------------------------

def _ssv_values(parameter_set):
    out = {}
    for p in parameter_set.parameters:
        out[p.name] = int(p.value) if p.type == "Integer" else float(p.value)
    return out


def validate(ssp_or_folder):
    """Validates the SSD against fmpy's SSP 1.0 XSD and every bound SSV against the SSV XSD.
    Takes a `.ssp` zip or an unpacked folder (or its `SystemStructure.ssd`). Returns the bound
    parameters, {component: {name: value}}; raises with fmpy's line/column message if invalid."""
    from lxml import etree
    from fmpy.ssp.ssd import read_ssv, validate_tree

    path = pathlib.Path(ssp_or_folder)
    ns = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription"}
    if path.is_file() and zipfile.is_zipfile(path):
        with zipfile.ZipFile(path) as zf:
            root = etree.parse(zf.open("SystemStructure.ssd")).getroot()
            read = lambda src: read_ssv(str(path), resource=src)  # noqa: E731
            return _bindings(root, ns, read, validate_tree)
    ssd = path / "SystemStructure.ssd" if path.is_dir() else path
    root = etree.parse(str(ssd)).getroot()
    return _bindings(root, ns, lambda src: read_ssv(str(ssd.parent / src)), validate_tree)


def _bindings(root, ns, read, validate_tree):
    validate_tree(root, "SystemStructureDescription.xsd")
    out = {}
    for comp in root.iterfind(".//ssd:Component", ns):
        binds = comp.findall("ssd:ParameterBindings/ssd:ParameterBinding", ns)
        if len(binds) > 1:
            # libcosim applies only the first binding of a component.
            raise ValueError(f"component {comp.get('name')}: {len(binds)} ParameterBindings, libcosim applies only the first")
        for b in binds:
            if b.get("source") is None:
                raise ValueError(f"component {comp.get('name')}: inline parameter values; expected a source= SSV file")
            out[comp.get("name")] = _ssv_values(read(b.get("source")))
    return out


# --- libcosim ----------------------------------------------------------------------------------

def run_libcosim(folder, h, n_steps, observe, check_parameters=True):
    """Runs the SSP folder (or .ssd/.ssp) in libcosim with the fixed step h for n_steps steps and
    records `observe` = {component: [variable, ...]} after every step (last-value observer).
    With check_parameters, every SSV value of the package is read back from its slave after the
    run and must equal the file's (libcosim only warns about names it cannot apply)."""
    from libcosimpy._internal import get_last_error_message
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    if not sys.flags.optimize == 0:
        raise RuntimeError("libcosimpy reports load failures by assert: do not run with python -O")
    log_output_level(CosimLogLevel.ERROR)
    try:
        ex = CosimExecution.from_ssp_file(str(folder), step_size=_ns(h))
    except AssertionError:
        raise RuntimeError(f"libcosim could not load {folder}: {get_last_error_message()}") from None
    idx = {s.name.decode(): s.index for s in ex.slave_infos()}  # not in SSD order: map by name
    var = {n: {v.name.decode(): v for v in ex.slave_variables(i)} for n, i in idx.items()}
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)

    def read(comp, names):
        vs = [var[comp][n] for n in names]
        real = [v.reference for v in vs if v.type == CosimVariableType.REAL.value]
        ints = [v.reference for v in vs if v.type == CosimVariableType.INTEGER.value]
        if len(real) + len(ints) != len(vs):
            raise TypeError(f"{comp}: only Real and Integer variables can be observed: {names}")
        got = dict(zip(real, obs.last_real_values(idx[comp], real) if real else []))
        got.update(zip(ints, obs.last_integer_values(idx[comp], ints) if ints else []))
        return [got[v.reference] for v in vs]

    for comp, names in observe.items():
        missing = [n for n in names if n not in var.get(comp, {})]
        if comp not in idx or missing:
            raise KeyError(f"libcosim: no slave {comp!r} or no variables {missing} in it (slaves: {sorted(idx)})")
    cols = {f"{c}.{n}": np.empty(n_steps) for c, names in observe.items() for n in names}
    times = np.empty(n_steps)
    for k in range(n_steps):
        if not ex.step(1):
            raise RuntimeError(f"libcosim step {k + 1} failed: {get_last_error_message()}")
        times[k] = ex.status().current_time * 1e-9
        for comp, names in observe.items():
            for n, x in zip(names, read(comp, names)):
                cols[f"{comp}.{n}"][k] = x
    if check_parameters:
        for comp, values in validate(folder).items():
            got = dict(zip(values, read(comp, list(values))))
            wrong = {n: (got[n], v) for n, v in values.items() if got[n] != v}
            if wrong:
                raise AssertionError(f"libcosim did not apply {comp}'s SSV values (read, file): {wrong}")
    return {"time": times, **cols}


# --- fmpy simulate_ssp -------------------------------------------------------------------------

def ssd_parameter_set(ssp):
    """The SSD's ParameterBindings as the `parameter_set` simulate_ssp applies (FMPy issue #234:
    it ignores the bindings themselves), names prefixed `COMPONENT.`."""
    from fmpy.ssp.ssd import Parameter, ParameterSet, find_components, read_ssd

    ps = ParameterSet(name="bindings")
    for c in find_components(read_ssd(str(ssp)).system):
        for b in c.parameterBindings:
            for s in b.parameterValues:
                ps.parameters += [Parameter(name=f"{c.name}.{p.name}", type=p.type, value=p.value)
                                  for p in s.parameters]
    return ps


def run_fmpy_ssp(ssp, h, n_steps):
    """Runs the .ssp zip in fmpy's simulate_ssp for exactly n_steps steps of h, with the SSD's
    parameter bindings applied. Its loop `while time < stop: time += h` accumulates floats (60 s
    at 0.01 gives 6001 steps), so stop = n h - h/2. Its rows are stamped with the step's start
    time but hold the values after the step: they are re-stamped t_k = k h here."""
    from fmpy.ssp.simulation import simulate_ssp

    res = simulate_ssp(str(ssp), start_time=0.0, stop_time=n_steps * h - 0.5 * h, step_size=h,
                       parameter_set=ssd_parameter_set(ssp))
    if len(res) != n_steps:
        raise RuntimeError(f"simulate_ssp made {len(res)} steps, expected {n_steps}")
    out = {"time": h * np.arange(1, n_steps + 1)}
    out.update({name: np.asarray(res[name]) for name in res.dtype.names if name != "time"})
    return out


# --- the master loop ---------------------------------------------------------------------------

class Slave:
    """An FMI 2.0 co-simulation FMU instance driven by variable names through fmpy, with the value
    references of each name list looked up once (a 100-robot world needs one getReal per step, not
    one per variable)."""

    def __init__(self, path, name, unzipdir=None):
        from fmpy import extract, read_model_description
        from fmpy.fmi2 import FMU2Slave

        md = read_model_description(str(path))
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.types = {v.name: v.type for v in md.modelVariables}
        self.outputs = [v.name for v in md.modelVariables if v.causality == "output"]
        self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir or extract(str(path)),
                             modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
        self.fmu.instantiate()
        self._refs = {}

    def _r(self, names):
        key = tuple(names)
        if key not in self._refs:
            missing = [n for n in names if n not in self.vr]
            if missing:
                raise KeyError(f"the FMU has no variables {missing}")
            self._refs[key] = [self.vr[n] for n in names]
        return self._refs[key]

    def init(self, params=None, t0=0.0, stop=None):
        self.fmu.setupExperiment(startTime=t0, stopTime=stop)
        params = params or {}
        ints = {n: v for n, v in params.items() if self.types.get(n) == "Integer"}
        reals = {n: v for n, v in params.items() if n not in ints}
        if reals:
            self.set(list(reals), list(reals.values()))
        if ints:
            self.fmu.setInteger(self._r(list(ints)), [int(v) for v in ints.values()])
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()

    def get(self, names):
        return np.array(self.fmu.getReal(self._r(names)))

    def set(self, names, values):
        self.fmu.setReal(self._r(names), [float(x) for x in values])

    def step(self, t, h):
        self.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)

    def close(self):
        self.fmu.terminate()
        self.fmu.freeInstance()


def run_master_loop(world_fmu, controllers, h, n_steps, scheme="gauss-seidel", world_params=None,
                    outputs=None):
    """Drives the world and one controller per robot in fmpy for n_steps of h.

    world_fmu: a `NAME.world.fmu` path, or an object with the `Slave` interface (`init`, `get`,
    `set`, `step`, `close`, `outputs`); controllers: {robot: (controller fmu path, params dict)},
    robot R being fed the world's `R.rel_x` ... `R.v` and commanding `R.a`, `R.omega`;
    outputs: the world variables to record (default: all its outputs).

    scheme "gauss-seidel" is the testbench's exchange (exact): at t_k set each controller's inputs
    to the world's measurement at t_k, read (a, omega) by direct feedthrough, set them on the
    world, then doStep everything. "jacobi" reproduces libcosim: doStep everything, then copy all
    outputs to inputs, so the world holds law(t_k, y(t_{k-1})) over [t_k, t_k + h].
    Either way the world sees one getReal and one setReal per step."""
    if scheme not in ("gauss-seidel", "jacobi"):
        raise ValueError(f"scheme {scheme!r}: expected 'gauss-seidel' or 'jacobi'")
    robots = list(controllers)
    world = Slave(world_fmu, "world") if isinstance(world_fmu, (str, pathlib.Path)) else world_fmu
    stop = n_steps * h
    world.init(world_params or {}, 0.0, stop)
    unzip = {}
    ctrls = {}
    for r, (fmu, params) in controllers.items():
        if fmu not in unzip:  # one unzipped copy serves every instance of a file
            from fmpy import extract
            unzip[fmu] = extract(str(fmu))
        ctrls[r] = Slave(fmu, r, unzip[fmu])
        ctrls[r].init(params, 0.0, stop)
    record = list(outputs if outputs is not None else world.outputs)
    meas = [f"{r}.{v}" for r in robots for v in CONTROLLER_INPUTS]
    names = list(dict.fromkeys(meas + record))  # one batched read per step
    pos = {n: i for i, n in enumerate(names)}
    meas_ix = np.array([pos[n] for n in meas]).reshape(len(robots), len(CONTROLLER_INPUTS))
    rec_ix = np.array([pos[n] for n in record], dtype=int)
    cmds = [f"{r}.{c}" for r in robots for c in COMMANDS]
    rows = np.empty((n_steps, len(record)))

    def feed(y):
        for i, r in enumerate(robots):
            ctrls[r].set(CONTROLLER_INPUTS, y[meas_ix[i]])

    def commands():
        return np.concatenate([ctrls[r].get(COMMANDS) for r in robots])

    try:
        y = world.get(names)
        if scheme == "jacobi":  # libcosim's initialization: controllers see y(0) before step 0
            feed(y)
            world.set(cmds, commands())
        for k in range(n_steps):
            t = k * h  # no float accumulation; the FMUs accept it within their 1e-9 tolerance
            if scheme == "gauss-seidel":
                feed(y)
                world.set(cmds, commands())
            world.step(t, h)
            for r in robots:
                ctrls[r].step(t, h)
            y = world.get(names)
            rows[k] = y[rec_ix]
            if scheme == "jacobi":
                u = commands()  # law(t_{k+1}, y(t_k)): the inputs are still last step's
                feed(y)
                world.set(cmds, u)
    finally:
        for c in ctrls.values():
            c.close()
        world.close()
    out = {"time": h * np.arange(1, n_steps + 1)}
    out.update({n: rows[:, j] for j, n in enumerate(record)})
    return out


# --- the container FMU -------------------------------------------------------------------------

def build_container(json_path, out_dir, fmu_dir=None):
    """Builds the container FMU that fmucontainer makes from the JSON description `json_path`
    (as `ssp_pack::container_json` writes it); the FMU files it names are looked up in fmu_dir
    (default: the JSON's folder). Returns the path of the container FMU, moved into out_dir."""
    import json

    json_path = pathlib.Path(json_path).resolve()
    fmu_dir = pathlib.Path(fmu_dir).resolve() if fmu_dir else json_path.parent
    name = json.loads(json_path.read_text())["name"]
    exe = pathlib.Path(sys.executable).parent / "fmucontainer"
    proc = subprocess.run([str(exe), "-container", str(json_path), "-fmu-directory", str(fmu_dir)],
                          capture_output=True, text=True)
    built = fmu_dir / name
    if proc.returncode != 0 or not built.is_file():
        raise RuntimeError(f"fmucontainer failed (rc {proc.returncode}) on {json_path}:\n{proc.stdout}\n{proc.stderr}")
    out_dir = pathlib.Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    target = out_dir / name
    if built.resolve() != target.resolve():
        shutil.move(str(built), target)
    return str(target)


def run_container(fmu, h, n_steps, outputs):
    """Runs a container FMU in fmpy's simulate_fmu with the communication step h (passed as
    output_interval: for co-simulation that is the step, and left to fmpy it is doubled until a
    run has at most 1000 steps). Returns the outputs after steps 1..n."""
    from fmpy import simulate_fmu

    res = simulate_fmu(str(fmu), start_time=0.0, stop_time=n_steps * h, output_interval=h,
                       output=list(outputs))
    if len(res) != n_steps + 1:
        raise RuntimeError(f"simulate_fmu returned {len(res)} rows, expected {n_steps + 1}")
    times = np.asarray(res["time"])[1:]
    if not np.allclose(times, h * np.arange(1, n_steps + 1), rtol=0, atol=1e-9 * h * n_steps):
        raise RuntimeError(f"simulate_fmu stepped at {times[:3]}..., not every {h}")
    out = {"time": times}
    out.update({n: np.asarray(res[n])[1:] for n in outputs})
    return out


def max_abs_diff(a, b, names):
    """max over steps and names of |a[name] - b[name]|."""
    return max(float(np.max(np.abs(np.asarray(a[n]) - np.asarray(b[n])))) for n in names)


__all__ = ["validate", "run_libcosim", "ssd_parameter_set", "run_fmpy_ssp", "Slave",
           "run_master_loop", "build_container", "run_container", "max_abs_diff"]
