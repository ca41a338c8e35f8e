"""A stand-in for the world FMU with the `cosim.Slave` interface, for testing the master loop
before `NAME.world.fmu` exists: unicycles of model (1) integrated with RK4 over each step with the
commands held, each robot measuring itself relative to a reference point on a circle (radius
`radius`, `w` rad/s; default 10 m at 0.1 rad/s, 1 m/s, fast enough that the inversion's 1/v
stays tame). Outputs per robot R follow the world FMU's contract:
`R.rel_x`, `R.rel_y`, `R.rel_vx`, `R.rel_vy`, `R.theta`, `R.v` (the controller's inputs), `R.x`,
`R.y`, `R.vx`, `R.vy`; inputs `R.a`, `R.omega`. It counts the batched calls the loop makes."""

import math

import numpy as np

from fmu_support import rk4  # model (1), the tests' RK4 plant



def reference(t, radius, w):
    """Position and velocity of the reference point on the circle."""
    c, s = math.cos(w * t), math.sin(w * t)
    return np.array([radius * c, radius * s]), radius * w * np.array([-s, c])


class StandInWorld:
    def __init__(self, init, radius=10.0, w=0.1):
        """init: {robot: (x, y, theta, v)}."""
        self.radius, self.w = radius, w
        self.robots = list(init)
        self.init_state = {r: np.array(s, float) for r, s in init.items()}
        per = ["rel_x", "rel_y", "rel_vx", "rel_vy", "theta", "v", "x", "y", "vx", "vy"]
        self.outputs = [f"{r}.{n}" for r in self.robots for n in per]
        self.calls = dict(get=0, set=0, step=0)

    def init(self, params, t0, stop):
        self.state = {r: s.copy() for r, s in self.init_state.items()}
        self.cmd = {r: (0.0, 0.0) for r in self.robots}
        self.t = t0

    def values(self):
        p_ref, v_ref = reference(self.t, self.radius, self.w)
        out = {}
        for r, (x, y, th, v) in self.state.items():
            vel = v * np.array([math.cos(th), math.sin(th)])
            rel, rel_v = np.array([x, y]) - p_ref, vel - v_ref
            out.update({f"{r}.rel_x": rel[0], f"{r}.rel_y": rel[1], f"{r}.rel_vx": rel_v[0],
                        f"{r}.rel_vy": rel_v[1], f"{r}.theta": th, f"{r}.v": v, f"{r}.x": x,
                        f"{r}.y": y, f"{r}.vx": vel[0], f"{r}.vy": vel[1]})
        return out

    def get(self, names):
        self.calls["get"] += 1
        vals = self.values()
        return np.array([vals[n] for n in names])

    def set(self, names, values):
        self.calls["set"] += 1
        for n, x in zip(names, values):
            r, var = n.rsplit(".", 1)
            a, w = self.cmd[r]
            self.cmd[r] = (float(x), w) if var == "a" else (a, float(x))

    def step(self, t, h):
        self.calls["step"] += 1
        if abs(t - self.t) > 1e-9 * max(1.0, abs(t)):
            raise ValueError(f"doStep at {t}, the world is at {self.t}")
        for r in self.robots:
            self.state[r] = rk4(self.state[r], *self.cmd[r], h)
        self.t = t + h

    def close(self):
        pass
