"""Cross-check of `target/release/designer` against an independent cvxpy + Clarabel reference.

For every spec in specs/ (design specs, and certify cases = a spec with a sibling `.gains.json`)
the designer is run as a process and the same problem is solved with reference.py. Asserted:

- the designer's returned point satisfies the constraints, re-assembled here in numpy, and its
  bounds follow from that point (r of (15), e_p_bar of (38));
- objective and bounds agree with the reference optimum to 1e-3 relative; K too where the optimum
  is unique (Theorem 2 on Kronecker-lifted specs: 1e-3; min-bound, whose gain budget is active,
  and Theorem 1: 1e-2, see below);
- Theorem 2 near the degenerate b: the designer refuses where the reference's optimum is trivial;
- the certify radius lies on the closed form of the controllability Gramian (Theorem 1);
- the closed-loop eigenvalues, `certified` and, with `control_period`, the zero-order-hold radius.

The reference itself is first checked against the numbers of docs/paper.md.
"""

from __future__ import annotations

import functools
import json
import math
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
BIN = ROOT / "target" / "release" / "designer"
SPECS = HERE / "specs"
sys.path.insert(0, str(HERE))

import reference as ref  # noqa: E402

RTOL = 1e-3

# Which outputs are unique was probed with cvxpy (minimising and maximising entries over the set of
# points within 1e-8 relative of the optimal objective):
# - Theorem 1 on the Kronecker-lifted specs: r moves by <= 8e-4 on that face (as sqrt of the
#   objective's gap: a solve must be converged to ~1e-9 for r to 1e-3), K by up to ~0.5 % at 1e-5:
#   K is compared to 1 % (docs/paper.md: the optimum is flat in K). On the coupled A, B spec the
#   max-delta optimum does not pin down R (r ranges over several percent), so there only delta is
#   compared; r must follow from the designer's own point and be no smaller than the least r any
#   point with the designer's delta can have.
# - Theorem 2 on the Kronecker-lifted specs: K moves by <= 5e-4. On the coupled spec K ranges over
#   more than 100 % (the Omega objective does not determine it): only the scalars are compared.
# - Min-bound: the bound is sharp, delta moves by <= 4e-4, but beta1, beta2 (up to 0.6 %) and K are
#   only loosely determined: compared to 1e-2.
R_NOT_UNIQUE = {"t1_coupled_general"}
K_NOT_UNIQUE = {"t1_coupled_general", "t2_coupled_general"}
LOOSE = 1e-2


def _all_specs():
    return sorted(SPECS.glob("*.toml"))


DESIGN_SPECS = [p for p in _all_specs() if not p.with_suffix(".gains.json").exists()]
CERTIFY_SPECS = [p for p in _all_specs() if p.with_suffix(".gains.json").exists()]


@functools.lru_cache(maxsize=None)
def reference_spec(path: Path) -> ref.RefSpec:
    return ref.load_spec(path)


@functools.lru_cache(maxsize=None)
def reference_result(path: Path) -> dict:
    s = reference_spec(path)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        gains = path.with_suffix(".gains.json")
        if gains.exists():
            return ref.certify(s, load_gains(gains))
        return ref.design(s)


def load_gains(path: Path) -> np.ndarray:
    return np.array(json.loads(path.read_text())["K"], dtype=float)


@pytest.fixture(scope="module")
def designer():
    # The binary of the release build, by its path: a missing one is a failure, not a skip.
    if not BIN.exists():
        pytest.fail(f"{BIN.relative_to(ROOT)} is missing: build it with "
                    "`cargo build --release -p designer` (make test does)")
    return BIN


def run_designer(binary: Path, args: list[str], out: Path) -> dict:
    proc = subprocess.run([str(binary), *args, "-o", str(out)], cwd=ROOT, capture_output=True,
                          text=True, timeout=60)
    assert proc.returncode == 0, (
        f"designer {' '.join(args)} exited {proc.returncode}\nstdout: {proc.stdout}\n"
        f"stderr: {proc.stderr}")
    return json.loads(out.read_text())


def rel(a: float, b: float) -> float:
    return abs(a - b) / max(abs(b), 1e-300)


def assert_close(name: str, got: float, want: float, rtol: float = RTOL):
    assert math.isfinite(got), f"{name}: designer gave {got}"
    assert rel(got, want) <= rtol, (
        f"{name}: designer {got:.9g}, reference {want:.9g}, relative difference "
        f"{rel(got, want):.2e} > {rtol:g}")


def assert_gain_close(got: np.ndarray, want: np.ndarray, rtol: float):
    assert got.shape == want.shape, f"K shape: designer {got.shape}, reference {want.shape}"
    scale = np.abs(want).max()
    err = np.abs(got - want).max() / scale
    assert err <= rtol, (f"K: designer {np.round(got, 6).tolist()}, reference "
                         f"{np.round(want, 6).tolist()}: max difference {err:.2e} of max |K| > {rtol:g}")


def assert_point_feasible(s: ref.RefSpec, kind: str, res: dict, K: np.ndarray):
    R = np.array(res["R"], dtype=float)
    S = np.array(res["S"], dtype=float) if kind in ("theorem1", "theorem2", "min-bound") else None
    resid = ref.point_residuals(
        s, kind, R, S=S, K=K, delta=float(res["delta"]), beta1=res.get("beta1"),
        beta2=res.get("beta2"), gamma1=res.get("gamma1"))
    # 0 means "holds"; allow rounding of a JSON round trip and of the solver's feasibility tolerance
    bad = {k: v for k, v in resid.items() if v > 1e-8}
    assert not bad, f"the designer's point violates (scaled largest eigenvalue > 0): {bad}"
    if S is not None:
        # K = S R^-1
        assert_gain_close(K, S @ np.linalg.inv(R), 1e-6)


def assert_common(s: ref.RefSpec, res: dict, path: Path):
    for key in ("K", "R", "S", "delta", "xi", "bounds", "certified", "certificate",
                "closed_loop_eigenvalues", "solver"):
        assert key in res, f"result of {path.name} has no key {key!r}"
    assert res["certificate"]["ok"] is True, f"certificate not ok: {res['certificate']}"
    K = np.array(res["K"], dtype=float)
    assert K.shape == (s.m, s.n), f"K is {K.shape}, want m x n = {(s.m, s.n)}"
    assert rel(float(res["xi"]), s.xi) <= 1e-12, f"xi: designer {res['xi']}, want {s.xi}"
    assert res["certified"] is s.certified, f"certified: designer {res['certified']}, want {s.certified}"
    # closed-loop eigenvalues of A + BK for the designer's own K
    eig = np.array([complex(re, im) for re, im in res["closed_loop_eigenvalues"]])
    want = np.linalg.eigvals(s.A + s.B @ K)
    assert len(eig) == s.n
    left = list(want)
    for z in eig:  # match each reported eigenvalue with a distinct one of eig(A + BK)
        j = int(np.argmin([abs(z - w) for w in left]))
        assert abs(z - left[j]) <= 1e-6 * max(1.0, abs(left[j])), (
            f"closed_loop_eigenvalues {eig} != eig(A + BK) {want}")
        left.pop(j)
    assert np.all(want.real < 0), f"A + BK not Hurwitz: {want}"
    h = s.raw.get("control_period")
    if h is not None:
        rad = res["certificate"].get("discrete_spectral_radius")
        assert rad is not None, "control_period given but no discrete_spectral_radius"
        want_rad = ref.zoh_spectral_radius(s, K, float(h))
        assert rel(float(rad), want_rad) <= 1e-6, f"ZOH spectral radius {rad} != {want_rad}"
        assert want_rad < 1.0
    return K


# ----------------------------------------------------------------------------------------------
# the reference itself (no designer needed)


def test_reference_reproduces_issue_numbers():
    A, B = ref.double_integrator()
    base = dict(alpha=0.8, rho=0.04, A=A.tolist(), B=B.tolist())
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        s = ref.spec_from_dict(dict(base, method="theorem2", eps0=1e-2, theorem2=dict(b=20.0),
                                    noise=dict(pos_bound=8e-4, vel_bound=1e-3, convention="norm2")))
        r2 = ref.theorem2_design(s)
        s1 = ref.spec_from_dict(dict(base, method="theorem1", eps0=1e-6, theorem1=dict(s_max=63.0)))
        r1 = ref.theorem1_design(s1)
        K1 = np.kron(np.array([[-19.7203, -47.1743]]), np.eye(2))
        c1 = ref.theorem1_certify(s1, K1)
        K2 = np.kron(np.array([[-8.6539, -6.1034]]), np.eye(2))
        sc = ref.spec_from_dict(dict(base, method="theorem2", eps0=1e-3, theorem2=dict(b=20.0),
                                     noise=dict(delta_ep=2 * 8e-4 ** 2, delta_ev=2 * 1e-3 ** 2)))
        c2 = ref.theorem2_certify(sc, K2)
    kp, kv = ref.per_axis_gain(r2["K"])
    # kv = -b is exact (docs/paper.md, "Why kv is minus b"): the objective sees kv only through
    # 2 kv + alpha + kv^2 / b, stationary at kv = -b, so a solve stopped at relative gap 1e-8 leaves
    # kv off by up to sqrt(1e-8) b = 1e-4 b. kp has no closed form: the designer's figure, to the
    # 2e-4 the optimum fixes K to (see the comment above R_NOT_UNIQUE).
    assert abs(kv + 20.0) <= 1e-4 * 20.0, kv
    assert rel(kp, -19.7207) < 2e-4, kp
    assert rel(r2["delta"] * 1e-2, 17.446) < 1e-4
    assert rel(r2["gamma1"] * 1e-2, 0.2200) < 2e-4
    assert rel(r1["delta"], 124.67) < 1e-4
    assert rel(r1["r"], 6.557e-3) < 1e-3
    kp, kv = ref.per_axis_gain(r1["K"])
    assert rel(kp, -19.782) < 1e-3 and rel(kv, -48.246) < 1e-3, (kp, kv)
    r_star = ref.theorem1_gramian_radius(s1, K1)
    assert rel(r_star, 5.647e-3) < 1e-4
    assert r_star <= c1["r"] <= r_star * (1 + 1e-4), (c1["r"], r_star)
    assert rel(c2["e_p_bar"], 9.110e-3) < 1e-3, c2["e_p_bar"]


@pytest.mark.parametrize("path", CERTIFY_SPECS, ids=lambda p: p.stem)
def test_reference_certify_is_consistent(path):
    """The reference's own certify results are feasible; Theorem 1's sits on the Gramian form."""
    s = reference_spec(path)
    r = reference_result(path)
    kind = f"certify-{s.method}"
    resid = ref.point_residuals(s, kind, r["R"], K=r["K"], delta=r["delta"], beta1=r.get("beta1"),
                                beta2=r.get("beta2"))
    assert max(resid.values()) <= 1e-8, resid
    if s.method == "theorem1":
        r_star = ref.theorem1_gramian_radius(s, r["K"])
        assert r_star * (1 - 1e-7) <= r["r"] <= r_star * (1 + 1e-4), (r["r"], r_star)
    else:
        # the epigraphs t >= 1/beta may keep a little slack: (38) at the point is <= the value
        e38 = ref.bound38(s, r["beta1"], r["beta2"], r["delta"])
        assert r["e_p_bar"] * (1 - 1e-4) <= e38 <= r["e_p_bar"] * (1 + 1e-6), (e38, r["e_p_bar"])


def test_specs_cover_every_method():
    methods = [reference_spec(p).method for p in DESIGN_SPECS]
    for m in ("theorem1", "theorem2", "min-bound"):
        assert methods.count(m) >= 3, f"fewer than three {m} design specs"
    certs = [reference_spec(p).method for p in CERTIFY_SPECS]
    for m in ("theorem1", "theorem2"):
        assert certs.count(m) >= 3, f"fewer than three {m} certify cases"
    shapes = {reference_spec(p).A.shape for p in _all_specs()}
    assert (2, 2) in shapes and (4, 4) in shapes


# ----------------------------------------------------------------------------------------------
# the designer against the reference


@pytest.mark.parametrize("path", DESIGN_SPECS, ids=lambda p: p.stem)
def test_design_matches_reference(designer, path, tmp_path):
    s = reference_spec(path)
    want = reference_result(path)
    res = run_designer(designer, ["design", str(path)], tmp_path / "out.json")
    assert res.get("method", s.method) == s.method
    K = assert_common(s, res, path)
    assert_point_feasible(s, s.method, res, K)
    delta = float(res["delta"])
    bounds = res["bounds"]

    if s.method == "theorem1":
        assert_close("delta (the objective)", delta, want["delta"])
        r = float(bounds["r"])
        assert rel(r, ref.radius15(s, res["R"], delta)) < 1e-6, "r is not (15) of the returned R, delta"
        if path.stem in R_NOT_UNIQUE:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                r_min = ref.theorem1_min_radius_at(s, delta * (1 - 1e-7))
            assert r >= r_min * (1 - 1e-4), f"r = {r} below the least r at this delta, {r_min}"
        else:
            assert_close("r", r, want["r"])
        if path.stem not in K_NOT_UNIQUE:
            assert_gain_close(K, want["K"], LOOSE)
        return

    # theorem2 and min-bound
    e = float(bounds["e_p_bar"])
    assert_close("e_p_bar", e, want["e_p_bar"])
    assert rel(float(bounds["b"]), float(s.b)) < 1e-12
    assert float(bounds["e_v_bar"]) > 0
    assert_close("delta", delta, want["delta"])
    loose = LOOSE if s.method == "min-bound" else RTOL
    assert_close("beta1", float(res["beta1"]), want["beta1"], loose)
    assert_close("beta2", float(res["beta2"]), want["beta2"], loose)
    if path.stem not in K_NOT_UNIQUE:
        assert_gain_close(K, want["K"], loose)
    if s.method == "theorem2":
        g1 = float(res["gamma1"])
        assert_close("gamma1", g1, want["gamma1"])
        w = s.omega
        obj = w[0] * float(res["beta1"]) + w[1] * float(res["beta2"]) + w[2] * g1 + w[3] * delta
        assert_close("Omega objective", obj, want["objective"])
        assert rel(e, ref.bound38(s, res["beta1"], res["beta2"], delta, g1)) < 1e-6, \
            "e_p_bar is not (38) of the returned beta1, beta2, gamma1, delta"
    else:
        assert_close("objective e_p_bar^2", e * e, want["objective"], 2 * RTOL)
        # (38) with gamma1 = 1 at the returned point bounds the optimum from above
        assert ref.bound38(s, res["beta1"], res["beta2"], delta) <= e * (1 + 1e-6)


@pytest.mark.parametrize("path", CERTIFY_SPECS, ids=lambda p: p.stem)
def test_certify_matches_reference(designer, path, tmp_path):
    s = reference_spec(path)
    want = reference_result(path)
    gains = path.with_suffix(".gains.json")
    res = run_designer(designer, ["certify", str(path), "--gains", str(gains)], tmp_path / "out.json")
    K = assert_common(s, res, path)
    assert_gain_close(K, load_gains(gains), 1e-12)
    kind = f"certify-{s.method}"
    assert_point_feasible(s, kind, res, K)
    delta = float(res["delta"])
    if s.method == "theorem1":
        r = float(res["bounds"]["r"])
        assert_close("r", r, want["r"])
        assert rel(r, ref.radius15(s, res["R"], delta)) < 1e-6, "r is not (15) of the returned R, delta"
        r_star = ref.theorem1_gramian_radius(s, K)
        assert r_star * (1 - 1e-6) <= r <= r_star * (1 + RTOL), f"r = {r}, Gramian infimum {r_star}"
    else:
        e = float(res["bounds"]["e_p_bar"])
        assert_close("e_p_bar", e, want["e_p_bar"])
        assert rel(float(res["bounds"]["b"]), float(s.b)) < 1e-12
        g1 = float(res.get("gamma1") or 1.0)
        assert ref.bound38(s, res["beta1"], res["beta2"], delta, g1) <= e * (1 + 1e-6), \
            "e_p_bar is below (38) of the returned beta1, beta2, delta"


DEGENERATE_SPEC = """
description = "Theorem 2 on the paper's problem near the degenerate-b threshold (about 2.45)"
method = "theorem2"
alpha = 0.8
rho = 0.04
eps0 = 1e-3

[theorem2]
b = {b}

[noise]
pos_bound = 8e-4
vel_bound = 1e-3
convention = "norm2"
"""


@pytest.mark.parametrize("b", [2.0, 3.0])
def test_degenerate_b_agrees_with_reference(designer, b, tmp_path):
    """Where the reference's optimum is trivial (objective >= 0) the designer refuses; else agrees."""
    spec = tmp_path / "spec.toml"
    spec.write_text(DEGENERATE_SPEC.format(b=b))
    s = ref.load_spec(spec)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        want = ref.Theorem2Problem(s).solve()
    assert want["degenerate"] is (b < 2.45), want["objective"]
    out = tmp_path / "out.json"
    proc = subprocess.run([str(designer), "design", str(spec), "-o", str(out)], cwd=ROOT,
                          capture_output=True, text=True, timeout=60)
    if want["degenerate"]:
        assert proc.returncode != 0, f"designer accepted a degenerate optimum: {proc.stdout}"
        assert "degenerate" in proc.stderr, proc.stderr
    else:
        assert proc.returncode == 0, proc.stderr
        res = json.loads(out.read_text())
        assert_close("e_p_bar", float(res["bounds"]["e_p_bar"]), want["e_p_bar"])
        assert_gain_close(np.array(res["K"], dtype=float), want["K"], RTOL)
