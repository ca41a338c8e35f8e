"""Independent cvxpy + Clarabel reference for the designer's LMI formulations.

Written from the formulations in docs/paper.md (the paper's Theorem 1, Theorem 2, (14), (15), (16), (28),
(29), (38) with the normalisations described there), not from the Rust code. It reads the
same TOML specs as `designer` and returns plain dicts of floats and numpy arrays.

Notation: n = rows of A, m = cols of B, p = n - m position states first, then m velocity states.
A strict inequality "M < 0" is imposed as M <= -margin * sigma * I with sigma the problem's scale
(1, or 1/eps0_cap for the Theorem 2 design).
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import cvxpy as cp
import numpy as np

DEFAULT_MARGIN = 1e-7
PAPER_OMEGA = (-1.0, -1.0, 5.0, -5.0)
SOLVER = "CLARABEL"
# Clarabel's termination tests are not invariant to the scale of the objective, and its default
# tolerances (1e-8) are loose for these problems: the squared bound of (38) is of order 1e-5, and
# with default settings the K2 certificate stops at e_p_bar = 9.127e-3 instead of 9.108e-3 (0.2 %
# off, status 'optimal'; tight Clarabel and SCS agree on 9.1079e-3). The reference therefore
# re-solves with tight tolerances, on the objective as written and rescaled to order 1, and takes
# the first attempt that reports 'optimal' (the last rung, default settings, only as a fallback).
REFINE_LADDER = (
    ("tight", False, dict(tol_gap_abs=1e-12, tol_gap_rel=1e-10, tol_feas=1e-10, max_iter=400)),
    ("tight-scaled", True, dict(tol_gap_abs=1e-12, tol_gap_rel=1e-10, tol_feas=1e-10, max_iter=400)),
    ("1e-9", False, dict(tol_gap_abs=1e-11, tol_gap_rel=1e-9, tol_feas=1e-9, max_iter=400)),
    ("1e-9-scaled", True, dict(tol_gap_abs=1e-11, tol_gap_rel=1e-9, tol_feas=1e-9, max_iter=400)),
    ("3e-9", False, dict(tol_gap_abs=1e-11, tol_gap_rel=3e-9, tol_feas=3e-9, max_iter=400)),
    ("3e-9-scaled", True, dict(tol_gap_abs=1e-11, tol_gap_rel=3e-9, tol_feas=3e-9, max_iter=400)),
    ("default", False, dict()),
)


class ReferenceError(RuntimeError):
    """The reference problem did not solve to 'optimal' (or a spec is unusable)."""


@dataclass
class RefSpec:
    method: str
    alpha: float
    rho: float
    eps0: float
    eps0_cap: float
    margin: float
    lam: float | None
    A: np.ndarray
    B: np.ndarray
    s_max: float | None = None
    u_max: float | None = None
    b: float | None = None
    omega: tuple = PAPER_OMEGA
    delta_ep: float | None = None
    delta_ev: float | None = None
    certified: bool = True
    min_bound_s_max: float | None = None
    raw: dict = field(default_factory=dict)

    @property
    def n(self) -> int:
        return self.A.shape[0]

    @property
    def m(self) -> int:
        return self.B.shape[1]

    @property
    def p(self) -> int:
        return self.n - self.m

    @property
    def xi(self) -> float:
        if self.lam is None:
            return self.alpha - self.eps0
        return min(self.alpha, 2.0 * self.lam) - self.eps0


def double_integrator(axes: int = 2) -> tuple[np.ndarray, np.ndarray]:
    A1 = np.array([[0.0, 1.0], [0.0, 0.0]])
    B1 = np.array([[0.0], [1.0]])
    I = np.eye(axes)
    return np.kron(A1, I), np.kron(B1, I)


def spec_from_dict(d: dict) -> RefSpec:
    if "A" in d:
        A = np.array(d["A"], dtype=float)
        B = np.array(d["B"], dtype=float)
    else:
        A, B = double_integrator()
    eps0 = float(d["eps0"])
    s = RefSpec(
        method=d["method"],
        alpha=float(d["alpha"]),
        rho=float(d["rho"]),
        eps0=eps0,
        eps0_cap=float(d.get("eps0_cap", eps0)),
        margin=float(d.get("margin", DEFAULT_MARGIN)),
        lam=float(d["lambda"]) if "lambda" in d else None,
        A=A,
        B=B,
        raw=d,
    )
    t1 = d.get("theorem1", {})
    s.s_max = t1.get("s_max")
    s.u_max = t1.get("u_max")
    t2 = d.get("theorem2", {})
    s.b = t2.get("b")
    if "omega" in t2:
        s.omega = tuple(float(w) for w in t2["omega"])
    noise = d.get("noise")
    if noise is not None:
        if "delta_ep" in noise:
            s.delta_ep = float(noise["delta_ep"])
            s.delta_ev = float(noise["delta_ev"])
        else:
            a = float(noise["pos_bound"])
            c = float(noise["vel_bound"])
            conv = noise["convention"]
            if conv == "norm2":
                # Delta = max ||delta||_2^2 with two components per channel.
                s.delta_ep, s.delta_ev = 2 * a * a, 2 * c * c
            elif conv == "per-component":
                s.delta_ep, s.delta_ev = a * a, c * c
                s.certified = False
            else:
                raise ReferenceError(f"unknown noise convention {conv!r}")
    s.min_bound_s_max = d.get("min_bound", {}).get("s_max")
    return s


def load_spec(path: str | Path) -> RefSpec:
    with open(path, "rb") as f:
        return spec_from_dict(tomllib.load(f))


# ----------------------------------------------------------------------------------------------
# helpers


def _sym(M):
    """Symmetric part of a cvxpy expression that is symmetric by construction (exact)."""
    return (M + M.T) / 2


def _solve(prob: cp.Problem, what: str, refine: bool = True) -> str:
    """Solves `prob` to status 'optimal' (see REFINE_LADDER); returns which attempt succeeded.

    The variables hold the accepted solution; evaluate objectives as `prob.objective.value`.
    """
    if not refine:
        prob.solve(solver=SOLVER)
        if prob.status != cp.OPTIMAL:
            raise ReferenceError(f"{what}: cvxpy/Clarabel status {prob.status!r}, not 'optimal'")
        return "default"
    prob.solve(solver=SOLVER, **REFINE_LADDER[0][2])
    if prob.status == cp.OPTIMAL:
        return REFINE_LADDER[0][0]
    prob.solve(solver=SOLVER)
    if prob.status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE):
        raise ReferenceError(f"{what}: cvxpy/Clarabel status {prob.status!r}, not 'optimal'")
    scale = abs(float(prob.value))
    if not scale > 1e-300:
        scale = 1.0
    sense = cp.Minimize if isinstance(prob.objective, cp.Minimize) else cp.Maximize
    scaled = cp.Problem(sense(prob.objective.expr / scale), prob.constraints)
    for name, use_scaled, opts in REFINE_LADDER[1:]:
        q = scaled if use_scaled else prob
        q.solve(solver=SOLVER, **opts)
        if q.status == cp.OPTIMAL:
            return name
    raise ReferenceError(f"{what}: no solve reached status 'optimal' (last {q.status!r})")


def _epigraph_inv(t, x):
    """t >= 1/x, x > 0, as [[t, 1], [1, x]] >= 0."""
    return cp.bmat([[cp.reshape(t, (1, 1), order="F"), np.ones((1, 1))],
                    [np.ones((1, 1)), cp.reshape(x, (1, 1), order="F")]]) >> 0


def _gain_budget(S, s_max, m, n):
    """||S||_2 <= s_max as [[s_max I_m, S], [S', s_max I_n]] >= 0."""
    return _sym(cp.bmat([[s_max * np.eye(m), S], [S.T, s_max * np.eye(n)]])) >> 0


def _eig_cl(A, B, K):
    return np.linalg.eigvals(A + B @ K)


# ----------------------------------------------------------------------------------------------
# Theorem 1


def theorem1_design(s: RefSpec, tie_break: float = 0.0) -> dict:
    """max delta s.t. (14) << -margin I, R >= I, ||S|| <= s_max (and the optional u_max bound).

    `tie_break` adds -tie_break * tr(R) to the objective (only for probing the flatness of K).
    """
    if s.s_max is None and s.u_max is None:
        raise ReferenceError("theorem1 without s_max/u_max is unbounded")
    n, m, A, B = s.n, s.m, s.A, s.B
    R = cp.Variable((n, n), symmetric=True)
    S = cp.Variable((m, n))
    delta = cp.Variable()
    L14 = R @ A.T + A @ R + S.T @ B.T + B @ S + s.alpha * R + delta * (B @ B.T)
    cons = [_sym(L14) << -s.margin * np.eye(n), R >> np.eye(n)]
    if s.s_max is not None:
        cons.append(_gain_budget(S, s.s_max, m, n))
    if s.u_max is not None:
        cons.append(_sym(cp.bmat([[R, S.T], [S, s.u_max ** 2 * np.eye(m)]])) >> 0)
    prob = cp.Problem(cp.Maximize(delta - tie_break * cp.trace(R)), cons)
    solved = _solve(prob, "theorem1 design")
    Rv, Sv, dv = R.value, S.value, float(delta.value)
    K = Sv @ np.linalg.inv(Rv)
    r = math.sqrt(s.rho ** 2 * np.linalg.eigvalsh(Rv).max() / (dv * s.xi))
    return dict(K=K, R=Rv, S=Sv, delta=dv, xi=s.xi, objective=dv, r=r,
                eig=_eig_cl(A, B, K), status=solved)


def theorem1_certify(s: RefSpec, K: np.ndarray) -> dict:
    """delta = 1; min t s.t. (A+BK)R + R(A+BK)' + alpha R + BB' << -margin I, R <= t I."""
    n, A, B = s.n, s.A, s.B
    K = np.asarray(K, dtype=float)
    Acl = A + B @ K
    R = cp.Variable((n, n), symmetric=True)
    t = cp.Variable()
    L = Acl @ R + R @ Acl.T + s.alpha * R + B @ B.T
    cons = [_sym(L) << -s.margin * np.eye(n), R << t * np.eye(n)]
    prob = cp.Problem(cp.Minimize(t), cons)
    solved = _solve(prob, "theorem1 certify")
    tv = float(t.value)
    r = math.sqrt(s.rho ** 2 * tv / s.xi)
    return dict(K=K, R=R.value, delta=1.0, xi=s.xi, objective=tv, t=tv, r=r,
                eig=_eig_cl(A, B, K), status=solved)


def theorem1_gramian_radius(s: RefSpec, K: np.ndarray) -> float:
    """Closed form of the certify infimum: W solves (Acl + a/2 I) W + W (.)' + BB' = 0."""
    from scipy.linalg import solve_continuous_lyapunov

    n = s.n
    F = s.A + s.B @ np.asarray(K, dtype=float) + 0.5 * s.alpha * np.eye(n)
    W = solve_continuous_lyapunov(F, -s.B @ s.B.T)
    return math.sqrt(s.rho ** 2 * np.linalg.eigvalsh((W + W.T) / 2).max() / s.xi)


# ----------------------------------------------------------------------------------------------
# Theorem 2


def _lmi29(s: RefSpec, R, S, delta, b):
    """The (29) matrix [[R A' + A R + S'B' + BS + alpha R + delta BB', BS], [(BS)', -b R]]."""
    A, B = s.A, s.B
    X = R @ A.T + A @ R + S.T @ B.T + B @ S + s.alpha * R + delta * (B @ B.T)
    BS = B @ S
    return _sym(cp.bmat([[X, BS], [BS.T, -b * R]]))


def _block_diag_scalar(x1, x2, p, m):
    """diag(x1 I_p, x2 I_m) for cvxpy scalars (or floats)."""
    Ip = np.diag(np.r_[np.ones(p), np.zeros(m)])
    Im = np.diag(np.r_[np.zeros(p), np.ones(m)])
    return x1 * Ip + x2 * Im


def _require(s: RefSpec, what: str):
    if s.b is None:
        raise ReferenceError(f"{what} needs [theorem2] b")
    if s.delta_ep is None:
        raise ReferenceError(f"{what} needs [noise]")


class Theorem2Problem:
    """Theorem 2 design with b as a cvxpy Parameter (for re-solves and sweeps)."""

    def __init__(self, s: RefSpec, b_parameter: bool = True):
        n, m, p = s.n, s.m, s.p
        self.s = s
        b0 = float(s.b) if s.b is not None else 1.0
        # b as a Parameter (DPP: re-solves skip most of the compile) or as a plain constant
        self.b = cp.Parameter(pos=True, value=b0) if b_parameter else cp.Constant(b0)
        self.R = cp.Variable((n, n), symmetric=True)
        self.S = cp.Variable((m, n))
        self.beta1, self.beta2 = cp.Variable(), cp.Variable()
        self.gamma1, self.delta = cp.Variable(), cp.Variable()
        sigma = 1.0 / s.eps0_cap
        mg = s.margin * sigma
        R = self.R
        cons = [
            _lmi29(s, R, self.S, self.delta, self.b) << -mg * np.eye(2 * n),
            R - _block_diag_scalar(self.beta1, self.beta2, p, m) >> mg * np.eye(n),
            _block_diag_scalar(self.gamma1, 1.0 / s.eps0_cap, p, m) - R >> mg * np.eye(n),
        ]
        w = s.omega
        obj = w[0] * self.beta1 + w[1] * self.beta2 + w[2] * self.gamma1 + w[3] * self.delta
        self.prob = cp.Problem(cp.Minimize(obj), cons)

    def solve(self, b: float | None = None, refine: bool = True) -> dict:
        s = self.s
        if b is not None:
            if not isinstance(self.b, cp.Parameter):
                raise ReferenceError("this Theorem2Problem has b fixed (b_parameter=False)")
            self.b.value = float(b)
        bv = float(self.b.value)
        solved = _solve(self.prob, f"theorem2 design at b={bv}", refine=refine)
        Rv, Sv = self.R.value, self.S.value
        K = Sv @ np.linalg.inv(Rv)
        b1, b2 = float(self.beta1.value), float(self.beta2.value)
        g1, dl = float(self.gamma1.value), float(self.delta.value)
        xi = s.xi
        e2 = (bv * g1 / (xi * b1) * s.delta_ep + bv * g1 / (xi * b2) * s.delta_ev
              + g1 * s.rho ** 2 / (dl * xi))
        objective = float(self.prob.objective.value)
        # Below b of about 2.45 (paper's problem) the optimum is the trivial point: R at the margin,
        # objective >= 0 (a non-trivial optimum has objective < 0 since Omega_delta delta dominates).
        degenerate = objective >= 0 or min(b1, b2, g1, dl) <= 0
        return dict(K=K, R=Rv, S=Sv, beta1=b1, beta2=b2, gamma1=g1, delta=dl, xi=xi, b=bv,
                    objective=objective, degenerate=degenerate,
                    e_p_bar=math.sqrt(e2) if e2 > 0 and not degenerate else math.nan,
                    certified=s.certified, eig=_eig_cl(s.A, s.B, K), status=solved)


def theorem2_design(s: RefSpec) -> dict:
    _require(s, "theorem2 design")
    return Theorem2Problem(s).solve()


def theorem2_certify(s: RefSpec, K: np.ndarray) -> dict:
    """gamma1 = 1; min (b/xi)(Dp t1 + Dv t2) + (rho^2/xi) t3 with K fixed (S = K R)."""
    _require(s, "theorem2 certify")
    n, m, p = s.n, s.m, s.p
    K = np.asarray(K, dtype=float)
    R = cp.Variable((n, n), symmetric=True)
    beta1, beta2, delta = cp.Variable(), cp.Variable(), cp.Variable()
    t1, t2, t3 = cp.Variable(), cp.Variable(), cp.Variable()
    mg = s.margin
    cons = [
        _lmi29(s, R, K @ R, delta, s.b) << -mg * np.eye(2 * n),
        R - _block_diag_scalar(beta1, beta2, p, m) >> mg * np.eye(n),
        (1.0 - mg) * np.eye(p) - R[:p, :p] >> 0,
        _epigraph_inv(t1, beta1), _epigraph_inv(t2, beta2), _epigraph_inv(t3, delta),
    ]
    xi, b = s.xi, float(s.b)
    obj = (b / xi) * (s.delta_ep * t1 + s.delta_ev * t2) + (s.rho ** 2 / xi) * t3
    prob = cp.Problem(cp.Minimize(obj), cons)
    solved = _solve(prob, "theorem2 certify")
    val = float(prob.objective.value)
    return dict(K=K, R=R.value, beta1=float(beta1.value), beta2=float(beta2.value),
                delta=float(delta.value), xi=xi, b=b, objective=val, e_p_bar=math.sqrt(val),
                certified=s.certified, eig=_eig_cl(s.A, s.B, K), status=solved)


def min_bound_design(s: RefSpec, tie_break: float = 0.0) -> dict:
    """min the (38) bound with gamma1 = 1, S free, ||S|| <= s_max, R <= diag(I_p, I_m/eps0_cap)."""
    _require(s, "min-bound design")
    if s.min_bound_s_max is None:
        raise ReferenceError("min-bound needs [min_bound] s_max")
    n, m, p = s.n, s.m, s.p
    R = cp.Variable((n, n), symmetric=True)
    S = cp.Variable((m, n))
    beta1, beta2, delta = cp.Variable(), cp.Variable(), cp.Variable()
    t1, t2, t3 = cp.Variable(), cp.Variable(), cp.Variable()
    mg = s.margin
    cons = [
        _lmi29(s, R, S, delta, s.b) << -mg * np.eye(2 * n),
        R - _block_diag_scalar(beta1, beta2, p, m) >> mg * np.eye(n),
        _block_diag_scalar(1.0, 1.0 / s.eps0_cap, p, m) - R >> mg * np.eye(n),
        _gain_budget(S, s.min_bound_s_max, m, n),
        _epigraph_inv(t1, beta1), _epigraph_inv(t2, beta2), _epigraph_inv(t3, delta),
    ]
    xi, b = s.xi, float(s.b)
    obj = (b / xi) * (s.delta_ep * t1 + s.delta_ev * t2) + (s.rho ** 2 / xi) * t3
    prob = cp.Problem(cp.Minimize(obj + tie_break * cp.trace(R)), cons)
    solved = _solve(prob, "min-bound design")
    Rv, Sv = R.value, S.value
    K = Sv @ np.linalg.inv(Rv)
    val = float(obj.value)
    return dict(K=K, R=Rv, S=Sv, beta1=float(beta1.value), beta2=float(beta2.value),
                delta=float(delta.value), xi=xi, b=b, objective=val, e_p_bar=math.sqrt(val),
                certified=s.certified, eig=_eig_cl(s.A, s.B, K), status=solved)


# ----------------------------------------------------------------------------------------------
# numpy checks of a returned point (for any solver's output): the largest eigenvalue of every
# matrix that must be <= 0, scaled by the matrix's norm (so that 0 means "holds to rounding").


def _maxeig(M) -> float:
    M = np.asarray(M, dtype=float)
    M = (M + M.T) / 2
    return float(np.linalg.eigvalsh(M).max()) / max(1.0, float(np.abs(M).max()))


def _m29(s: RefSpec, R, S, delta, b):
    A, B = s.A, s.B
    X = R @ A.T + A @ R + S.T @ B.T + B @ S + s.alpha * R + delta * (B @ B.T)
    return np.block([[X, B @ S], [(B @ S).T, -b * R]])


def point_residuals(s: RefSpec, kind: str, R, S=None, K=None, delta=None, beta1=None, beta2=None,
                    gamma1=None) -> dict:
    """Scaled largest eigenvalues of the constraint matrices (each must be <= 0) at a point.

    kind: theorem1, certify-theorem1, theorem2, certify-theorem2, min-bound.
    """
    R = np.asarray(R, dtype=float)
    n, m, p = s.n, s.m, s.p
    A, B = s.A, s.B
    if S is None:
        S = np.asarray(K, dtype=float) @ R
    S = np.asarray(S, dtype=float)
    out = {"R > 0": _maxeig(-R)}
    if kind in ("theorem1", "certify-theorem1"):
        out["(14)"] = _maxeig(R @ A.T + A @ R + S.T @ B.T + B @ S + s.alpha * R
                              + delta * (B @ B.T))
        if kind == "theorem1":
            out["R >= I"] = _maxeig(np.eye(n) - R)
            if s.s_max is not None:
                out["||S|| <= s_max"] = float(np.linalg.norm(S, 2) / s.s_max - 1.0)
            if s.u_max is not None:
                out["u_max"] = _maxeig(-np.block([[R, S.T], [S, s.u_max ** 2 * np.eye(m)]]))
        return out
    Rl = np.diag(np.r_[np.full(p, beta1), np.full(m, beta2)])
    out["(29)"] = _maxeig(_m29(s, R, S, delta, float(s.b)))
    out["R > R_l"] = _maxeig(Rl - R)
    if kind == "theorem2":
        out["R < R_r"] = _maxeig(R - np.diag(np.r_[np.full(p, gamma1), np.full(m, 1 / s.eps0_cap)]))
    elif kind == "certify-theorem2":
        out["R_pp <= I"] = _maxeig(R[:p, :p] - np.eye(p))
    elif kind == "min-bound":
        out["R < R_r"] = _maxeig(R - np.diag(np.r_[np.ones(p), np.full(m, 1 / s.eps0_cap)]))
        out["||S|| <= s_max"] = float(np.linalg.norm(S, 2) / s.min_bound_s_max - 1.0)
    return out


def bound38(s: RefSpec, beta1, beta2, delta, gamma1=1.0) -> float:
    """e_p_bar of (38) from the scalars of a point."""
    xi, b = s.xi, float(s.b)
    return math.sqrt(b * gamma1 / (xi * beta1) * s.delta_ep + b * gamma1 / (xi * beta2) * s.delta_ev
                     + gamma1 * s.rho ** 2 / (delta * xi))


def radius15(s: RefSpec, R, delta) -> float:
    """r of (15) from a point."""
    return math.sqrt(s.rho ** 2 * float(np.linalg.eigvalsh(np.asarray(R, dtype=float)).max())
                     / (delta * s.xi))


def theorem1_min_radius_at(s: RefSpec, delta_lo: float) -> float:
    """The smallest r of (15) over the Theorem 1 design set with delta >= delta_lo.

    Every design point with delta = delta_lo has at least this r (R >= I, ||S|| <= s_max, ...).
    """
    n, m, A, B = s.n, s.m, s.A, s.B
    R = cp.Variable((n, n), symmetric=True)
    S = cp.Variable((m, n))
    delta, t = cp.Variable(), cp.Variable()
    L14 = R @ A.T + A @ R + S.T @ B.T + B @ S + s.alpha * R + delta * (B @ B.T)
    cons = [_sym(L14) << 0, R >> np.eye(n), delta >= delta_lo, R << t * np.eye(n)]
    if s.s_max is not None:
        cons.append(_gain_budget(S, s.s_max, m, n))
    if s.u_max is not None:
        cons.append(_sym(cp.bmat([[R, S.T], [S, s.u_max ** 2 * np.eye(m)]])) >> 0)
    prob = cp.Problem(cp.Minimize(t), cons)
    _solve(prob, "theorem1 min radius")
    return math.sqrt(s.rho ** 2 * float(t.value) / (delta_lo * s.xi))


def zoh_spectral_radius(s: RefSpec, K, h: float) -> float:
    """Spectral radius of the zero-order-hold discretised closed loop Ad + Bd K at period h."""
    from scipy.linalg import expm

    n, m = s.n, s.m
    M = np.zeros((n + m, n + m))
    M[:n, :n] = s.A
    M[:n, n:] = s.B
    E = expm(M * h)
    Ad, Bd = E[:n, :n], E[:n, n:]
    return float(np.abs(np.linalg.eigvals(Ad + Bd @ np.asarray(K, dtype=float))).max())


def design(s: RefSpec) -> dict:
    if s.method == "theorem1":
        return theorem1_design(s)
    if s.method == "theorem2":
        return theorem2_design(s)
    if s.method == "min-bound":
        return min_bound_design(s)
    raise ReferenceError(f"unknown method {s.method!r}")


def certify(s: RefSpec, K: np.ndarray) -> dict:
    if s.method == "theorem1":
        return theorem1_certify(s, K)
    if s.method == "theorem2":
        return theorem2_certify(s, K)
    raise ReferenceError(f"certify: method {s.method!r} (theorem1 or theorem2)")


def per_axis_gain(K: np.ndarray) -> tuple[float, float]:
    """(kp, kv) of a lifted 2 x 4 gain [[kp, 0, kv, 0], [0, kp, 0, kv]] (first row)."""
    return float(K[0, 0]), float(K[0, 2])


if __name__ == "__main__":
    # Reproduce the numbers of docs/paper.md (a self-check of this reference).
    A, B = double_integrator()
    base = dict(alpha=0.8, rho=0.04, A=A.tolist(), B=B.tolist())
    s = spec_from_dict(dict(base, method="theorem2", eps0=1e-2, theorem2=dict(b=20.0),
                            noise=dict(pos_bound=8e-4, vel_bound=1e-3, convention="norm2")))
    r = theorem2_design(s)
    print("T2 b=20 eps0=1e-2: K", per_axis_gain(r["K"]), "delta*eps0", r["delta"] * 1e-2,
          "gamma1*eps0", r["gamma1"] * 1e-2, "e_p_bar", r["e_p_bar"])
    s = spec_from_dict(dict(base, method="theorem1", eps0=1e-6, theorem1=dict(s_max=63.0)))
    r = theorem1_design(s)
    print("T1 s_max=63: delta", r["delta"], "r", r["r"], "K", per_axis_gain(r["K"]))
    K1 = np.kron(np.array([[-19.7203, -47.1743]]), np.eye(2))
    r = theorem1_certify(s, K1)
    print("certify K1: r", r["r"], "gramian r*", theorem1_gramian_radius(s, K1))
    K2 = np.kron(np.array([[-8.6539, -6.1034]]), np.eye(2))
    s = spec_from_dict(dict(base, method="theorem2", eps0=1e-3, theorem2=dict(b=20.0),
                            noise=dict(delta_ep=2 * 8e-4 ** 2, delta_ev=2 * 1e-3 ** 2)))
    r = theorem2_certify(s, K2)
    print("certify K2: e_p_bar", r["e_p_bar"])
