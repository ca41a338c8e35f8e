"""The serialized FMU state is position-independent: written in one process, restored in an
instance of another process, it reproduces the outputs and continues identically."""

import json
import subprocess
import sys
import textwrap

import numpy as np

from fmu_support import OUTPUTS, FmpySlave, input_sequence, limited_params

CHILD = textwrap.dedent("""
    import json, sys
    sys.path.insert(0, {here!r})
    from fmu_support import FmpySlave, OUTPUTS
    data = open(sys.argv[1], 'rb').read()
    s = FmpySlave({fmu!r}, name='child')
    s.start({{}}, t0=7.0)  # other time and defaults: everything must come from the state
    state = s.fmu.deSerializeFMUstate(data)
    s.fmu.setFMUstate(state)
    s.fmu.freeFMUstate(state)
    s.t = float(sys.argv[2])
    out = [list(s.get(OUTPUTS))]
    s.step(0.01)
    out.append(list(s.get(OUTPUTS)))
    print(json.dumps([[repr(float(v)) for v in row] for row in out]))
""")


def test_state_restores_in_another_process(fmu_path, tmp_path):
    import pathlib
    p = limited_params()
    s = FmpySlave(fmu_path, name="parent")
    s.start(p, t0=0.3)
    for x in input_sequence(15):
        s.set(x)
        s.step(0.02)
    state = s.fmu.getFMUstate()
    data = s.fmu.serializeFMUstate(state)
    s.fmu.freeFMUstate(state)
    here = s.get(OUTPUTS)
    t_saved = s.t
    s.step(0.01)
    later = s.get(OUTPUTS)
    s.close()

    blob = tmp_path / "state.bin"
    blob.write_bytes(bytes(data))
    script = CHILD.format(here=str(pathlib.Path(__file__).parent), fmu=fmu_path)
    run = subprocess.run([sys.executable, "-c", script, str(blob), repr(t_saved)],
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr
    rows = [[float(v) for v in row] for row in json.loads(run.stdout.strip().splitlines()[-1])]
    # Bit-for-bit: the same binary on the same values.
    assert rows[0] == list(here)
    assert rows[1] == list(later)
    assert not np.array_equal(here, later)
