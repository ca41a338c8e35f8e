"""The FMU's shared library driven directly through ctypes, for calls no importer would make
(null pointers, wrong modes, bad arguments). Log messages are captured per harness."""

import ctypes as C
import pathlib
import tempfile
import zipfile

from fmpy import read_model_description

OK, WARNING, DISCARD, ERROR, FATAL = 0, 1, 2, 3, 4
ME, CS = 0, 1

LOGGER = C.CFUNCTYPE(None, C.c_void_p, C.c_char_p, C.c_int, C.c_char_p, C.c_char_p, C.c_char_p)
ALLOC = C.CFUNCTYPE(C.c_void_p, C.c_size_t, C.c_size_t)
FREE = C.CFUNCTYPE(None, C.c_void_p)
STEP_FINISHED = C.CFUNCTYPE(None, C.c_void_p, C.c_int)


class Callbacks(C.Structure):
    _fields_ = [("logger", LOGGER), ("allocateMemory", ALLOC), ("freeMemory", FREE),
                ("stepFinished", STEP_FINISHED), ("componentEnvironment", C.c_void_p)]


VR_ARR = C.POINTER(C.c_uint32)
REAL_ARR = C.POINTER(C.c_double)

SIGNATURES = {
    "fmi2Instantiate": (C.c_void_p, [C.c_char_p, C.c_int, C.c_char_p, C.c_char_p,
                                     C.POINTER(Callbacks), C.c_int, C.c_int]),
    "fmi2FreeInstance": (None, [C.c_void_p]),
    "fmi2SetDebugLogging": (C.c_int, [C.c_void_p, C.c_int, C.c_size_t, C.POINTER(C.c_char_p)]),
    "fmi2SetupExperiment": (C.c_int, [C.c_void_p, C.c_int, C.c_double, C.c_double, C.c_int,
                                      C.c_double]),
    "fmi2EnterInitializationMode": (C.c_int, [C.c_void_p]),
    "fmi2ExitInitializationMode": (C.c_int, [C.c_void_p]),
    "fmi2Terminate": (C.c_int, [C.c_void_p]),
    "fmi2Reset": (C.c_int, [C.c_void_p]),
    "fmi2GetReal": (C.c_int, [C.c_void_p, VR_ARR, C.c_size_t, REAL_ARR]),
    "fmi2SetReal": (C.c_int, [C.c_void_p, VR_ARR, C.c_size_t, REAL_ARR]),
    "fmi2GetInteger": (C.c_int, [C.c_void_p, VR_ARR, C.c_size_t, C.POINTER(C.c_int)]),
    "fmi2SetInteger": (C.c_int, [C.c_void_p, VR_ARR, C.c_size_t, C.POINTER(C.c_int)]),
    "fmi2SetBoolean": (C.c_int, [C.c_void_p, VR_ARR, C.c_size_t, C.POINTER(C.c_int)]),
    "fmi2GetString": (C.c_int, [C.c_void_p, VR_ARR, C.c_size_t, C.POINTER(C.c_char_p)]),
    "fmi2DoStep": (C.c_int, [C.c_void_p, C.c_double, C.c_double, C.c_int]),
    "fmi2CancelStep": (C.c_int, [C.c_void_p]),
    "fmi2GetFMUstate": (C.c_int, [C.c_void_p, C.POINTER(C.c_void_p)]),
    "fmi2SetFMUstate": (C.c_int, [C.c_void_p, C.c_void_p]),
    "fmi2FreeFMUstate": (C.c_int, [C.c_void_p, C.POINTER(C.c_void_p)]),
    "fmi2SerializedFMUstateSize": (C.c_int, [C.c_void_p, C.c_void_p, C.POINTER(C.c_size_t)]),
    "fmi2SerializeFMUstate": (C.c_int, [C.c_void_p, C.c_void_p, C.c_char_p, C.c_size_t]),
    "fmi2DeSerializeFMUstate": (C.c_int, [C.c_void_p, C.c_char_p, C.c_size_t,
                                          C.POINTER(C.c_void_p)]),
    "fmi2GetDirectionalDerivative": (C.c_int, [C.c_void_p, VR_ARR, C.c_size_t, VR_ARR,
                                               C.c_size_t, REAL_ARR, REAL_ARR]),
    "fmi2GetStatus": (C.c_int, [C.c_void_p, C.c_int, C.POINTER(C.c_int)]),
    "fmi2GetRealStatus": (C.c_int, [C.c_void_p, C.c_int, REAL_ARR]),
    "fmi2GetBooleanStatus": (C.c_int, [C.c_void_p, C.c_int, C.POINTER(C.c_int)]),
    "fmi2SetRealInputDerivatives": (C.c_int, [C.c_void_p, VR_ARR, C.c_size_t,
                                              C.POINTER(C.c_int), REAL_ARR]),
}


def vrs(*values):
    return (C.c_uint32 * len(values))(*values)


def reals(*values):
    return (C.c_double * len(values))(*values)


class Harness:
    """One extracted FMU (in a directory whose name has a space) and its loaded library."""

    def __init__(self, fmu_path, dirname="ctypes fmu "):
        self.tmp = tempfile.TemporaryDirectory(prefix=dirname)
        self.dir = pathlib.Path(self.tmp.name)
        zipfile.ZipFile(fmu_path).extractall(self.dir)
        self.md = read_model_description(fmu_path)
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        binary = f"{self.md.coSimulation.modelIdentifier}.so"
        self.lib = C.CDLL(str(self.dir / "binaries" / "linux64" / binary))
        for name, (res, args) in SIGNATURES.items():
            f = getattr(self.lib, name)
            f.restype, f.argtypes = res, args
        self.messages = []  # (status, category, message)

        def log(env, name, status, category, fmt, msg):
            self.messages.append((status, category.decode(), msg.decode()))

        self._logger = LOGGER(log)
        self.callbacks = Callbacks(self._logger, ALLOC(), FREE(), STEP_FINISHED(), None)
        self.resources = (self.dir / "resources").as_uri()  # percent-encoded: %20 for the space
        self.instances = []

    def __getattr__(self, name):
        return getattr(self.lib, name)

    def instantiate(self, name=b"inst", kind=CS, guid=None, resources=None, logging_on=False,
                    callbacks=True):
        guid = self.md.guid.encode() if guid is None else guid
        res = self.resources.encode() if resources is None else resources
        cb = C.byref(self.callbacks) if callbacks else None
        c = self.lib.fmi2Instantiate(name, kind, guid, res, cb, 0, int(logging_on))
        if c:
            self.instances.append(c)
        return c

    def initialized(self, params=None, start=0.0, stop=None, logging_on=False):
        c = self.instantiate(logging_on=logging_on)
        assert c
        for n, v in (params or {}).items():
            assert self.set(c, n, v) == OK
        assert self.lib.fmi2SetupExperiment(c, 0, 0.0, start, int(stop is not None),
                                            stop or 0.0) == OK
        assert self.lib.fmi2EnterInitializationMode(c) == OK
        assert self.lib.fmi2ExitInitializationMode(c) == OK
        return c

    def set(self, c, name, value):
        return self.lib.fmi2SetReal(c, vrs(self.vr[name]), 1, reals(value))

    def set_integer(self, c, name, value):
        return self.lib.fmi2SetInteger(c, vrs(self.vr[name]), 1, (C.c_int * 1)(value))

    def get(self, c, *names):
        out = (C.c_double * len(names))()
        status = self.lib.fmi2GetReal(c, vrs(*[self.vr[n] for n in names]), len(names), out)
        assert status == OK, (status, self.messages[-3:])
        return list(out)

    def last(self):
        return self.messages[-1] if self.messages else None

    def close(self):
        for c in self.instances:
            self.lib.fmi2FreeInstance(c)
        self.instances = []
        self.tmp.cleanup()


def expect(h, status, got, *needles):
    """`got` is `status` and the harness' last log message contains every needle."""
    assert got == status, (got, h.messages[-3:])
    msg = h.last()[2]
    for n in needles:
        assert n in msg, msg
