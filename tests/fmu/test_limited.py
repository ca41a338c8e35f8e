"""The Integer output `limited` read through fmpy equals the law's own limit flags, as a bit set
(1 u bounded, 2 a clipped, 4 omega clipped, 8 v guard), over random gains, limits and inputs that
engage each limit."""

import numpy as np

from fmu_support import FmpySlave, LIMIT_BITS, law, limited_bits, params_dict


def test_limited_is_the_bit_set_of_the_active_limits(fmu_path):
    rng = np.random.default_rng(20261216)
    seen = dict.fromkeys(LIMIT_BITS, 0)
    none = 0
    n_instances, n_points = 20, 100
    for k in range(n_instances):
        # Limits around the size of K e and of the commands for these inputs, so each one lies
        # on either side of its threshold on a good share of the points.
        p = params_dict(rng.uniform(-30.0, 5.0, size=(2, 4)),
                        d_x0=rng.uniform(-1, 1), d_xf=rng.uniform(-1.5, 1.5),
                        d_y0=rng.uniform(-1, 1), d_yf=rng.uniform(-1.5, 1.5),
                        lambda_d=rng.uniform(0, 2), v_min=rng.uniform(0.005, 0.1),
                        u_max=rng.uniform(1, 20), a_max=rng.uniform(0.5, 10),
                        omega_max=rng.uniform(5, 200))
        t0 = float(rng.uniform(0, 3))
        s = FmpySlave(fmu_path, name=f"limited {k}")
        s.start(p, t0=t0)
        for j in range(n_points):
            v = rng.uniform(-0.1, 0.1) if rng.uniform() < 0.3 else rng.uniform(-1, 1)
            x = dict(rel_x=rng.uniform(-2, 2), rel_y=rng.uniform(-2, 2),
                     rel_vx=rng.uniform(-0.5, 0.5), rel_vy=rng.uniform(-0.5, 0.5),
                     theta=rng.uniform(-4, 4), v=v)
            s.set(x)
            _, active = law(p, s.t, x)
            got = s.get_int(["limited"])[0]
            assert got == limited_bits(active), (k, j, s.t, got, active)
            for name, bit in LIMIT_BITS.items():
                seen[name] += bool(got & bit)
            none += got == 0
            s.step(float(rng.uniform(0.001, 0.05)))
        s.close()
    # Each bit (and "none") on at least 5 % of the 2,000 points, or a branch went untested.
    floor = n_instances * n_points // 20
    assert min(seen.values()) >= floor and none >= floor, (seen, none, floor)
