//! The design spec: a TOML file (serde) read into a validated [`Spec`].
//!
//! Every key is checked here, once, so the solvers can trust what they get; a bad value is an
//! error that names the file, the key and the value.

use crate::error::DesignError;
pub use crate::lmi::{DEFAULT_MARGIN, DEFAULT_MAX_ITER, SolverSettings};
use crate::ranges;
use crate::worst_case::NoiseBox;
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Which design the spec asks for (serialised as the spec writes it: "theorem1", "min-bound").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// Theorem 1: max delta subject to LMI (14) with a normalisation and gain budget.
    Theorem1,
    /// Theorem 2: the Omega-weighted objective subject to (29) and R_l < R < R_r (28).
    Theorem2,
    /// Beyond the paper: minimise the bound (38) itself (gamma1 = 1) with a gain budget.
    MinBound,
}

impl Method {
    pub fn as_str(self) -> &'static str {
        match self {
            Method::Theorem1 => "theorem1",
            Method::Theorem2 => "theorem2",
            Method::MinBound => "min-bound",
        }
    }

    /// The method a spec's `method` key names, None for any other text.
    pub fn from_key(key: &str) -> Option<Method> {
        match key {
            "theorem1" => Some(Method::Theorem1),
            "theorem2" => Some(Method::Theorem2),
            "min-bound" => Some(Method::MinBound),
            _ => None,
        }
    }
}

/// How the per-channel noise bounds turn into Delta_ep, Delta_ev.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Convention {
    /// The paper's definition Delta = max ||delta||_2^2: noise within (-a, a) or (0, a) in each of
    /// the two components gives Delta = 2 a^2. A certificate.
    Norm2,
    /// Delta = a^2 (reproduces the paper's 8.1e-3 reading). NOT a certificate for box noise.
    PerComponent,
    /// Delta_ep, Delta_ev given directly (taken as the paper's definition: a certificate).
    Direct,
}

/// The measurement-error bounds of Theorem 2, already as Delta_ep = max ||delta_ep||^2 and
/// Delta_ev = max ||delta_ev||^2.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Noise {
    pub delta_ep: f64,
    pub delta_ev: f64,
    pub convention: Convention,
}

/// Relative slack of the coverage rules below, for the rounding of Delta = 2 a^2 and of rho.
const COVER_SLACK: f64 = 1e-12;

impl Noise {
    /// Whether a bound computed with these Deltas certifies the noise the spec describes.
    pub fn certifies(&self) -> bool {
        match self.convention {
            Convention::Norm2 | Convention::Direct => true,
            Convention::PerComponent => false,
        }
    }

    /// The box the norm bounds enclose per component: |delta_i| <= sqrt(Delta / 2) on the two
    /// components of each channel (e_px, e_py, e_vx, e_vy), the largest box centred at 0 whose
    /// corners satisfy ||delta_ep||^2 <= Delta_ep and ||delta_ev||^2 <= Delta_ev.
    pub fn enclosed_box(&self) -> NoiseBox {
        let (p, v) = ((self.delta_ep / 2.0).sqrt(), (self.delta_ev / 2.0).sqrt());
        NoiseBox {
            lo: [-p, -p, -v, -v],
            hi: [p, p, v, v],
        }
    }

    /// Whether every delta in the box lies inside the Deltas of Theorem 2:
    /// `||delta_ep||^2 <= Delta_ep` and `||delta_ev||^2 <= Delta_ev` (Delta = max ||delta||^2).
    /// The farthest corner decides: `sum_i max(lo_i^2, hi_i^2)` over the channel's two components
    /// (a box is not symmetric in general, nor the same on both axes). Relative slack 1e-12.
    pub fn covers_box(&self, b: &NoiseBox) -> bool {
        let far = |ch: usize| b.lo[ch].abs().max(b.hi[ch].abs()).powi(2);
        let (p2, v2) = (far(0) + far(1), far(2) + far(3));
        p2 <= self.delta_ep * (1.0 + COVER_SLACK) && v2 <= self.delta_ev * (1.0 + COVER_SLACK)
    }
}

/// Which steady-state error Theorem 2's gamma1 bounds: ||e_p|| by (28b) and (38), or ||e_v||
/// with Remark 5's R_r = diag(1/eps0, 1/eps0, gamma1, gamma1) (key `theorem2.target`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Target {
    Position,
    Velocity,
}

/// The b of Theorem 2: one value or a sweep over (0, b_f).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BChoice {
    One(f64),
    Range { from: f64, to: f64, points: usize },
}

/// A validated design spec.
#[derive(Debug, Clone, PartialEq)]
pub struct Spec {
    /// Where the spec came from (a file name), for error messages.
    pub origin: String,
    pub method: Method,
    /// The decay-rate parameter alpha > 0 of (14) and (29).
    pub alpha: f64,
    /// The bound rho on the leader's Cartesian acceleration (Assumption 2), m/s^2.
    pub rho: f64,
    /// The decay rate lambda of phi (Assumption 1); None when d is constant.
    pub lambda: Option<f64>,
    /// The margin eps0 of (16).
    pub eps0: f64,
    /// The velocity cap 1/eps0_cap of R_r in (28b).
    pub eps0_cap: f64,
    /// The solver's settings: the relative margin imposed on every strict inequality (key
    /// `margin`, scaled by the problem's size) and Clarabel's iteration limit (`[solver] max_iter`).
    pub solver: SolverSettings,
    /// The FMU's control period (s), for the zero-order-hold check.
    pub control_period: Option<f64>,
    /// The error dynamics' A (n x n) and B (n x m) of (8).
    pub a: DMatrix<f64>,
    pub b: DMatrix<f64>,
    /// Theorem 1's gain budget ||S||_2 <= s_max (with R >= I).
    pub s_max: Option<f64>,
    /// Theorem 1's optional input bound on the invariant ellipsoid, [[R, S^T], [S, u_max^2 I]] >= 0.
    pub u_max: Option<f64>,
    /// Theorem 2's b.
    pub b_choice: Option<BChoice>,
    /// Theorem 2's weights (Omega_beta1, Omega_beta2, Omega_gamma1, Omega_delta).
    pub omega: [f64; 4],
    /// Theorem 2's noise bounds.
    pub noise: Option<Noise>,
    /// Which error Theorem 2's design bounds (position by default; velocity is Remark 5).
    pub target: Target,
    /// Theorem 2's optional input bound (key `theorem2.u_max`): sup ||K e|| <= u_max on the
    /// certified set {e^T R^-1 e <= c}, imposed by the designs and certification of Theorem 2
    /// ([`crate::theorem2::with_input_bound`]).
    pub theorem2_u_max: Option<f64>,
    /// The minimum-bound design's gain budget ||S||_2 <= s_max.
    pub min_bound_s_max: Option<f64>,
    /// Solve per axis when A = A1 (x) I and B = B1 (x) I (key `reduce_axes`, default true).
    pub reduce_axes: bool,
    /// The robot (`[body]`, the scenarios' keys): with it, design and certify check the
    /// actuators ([`crate::actuators`]) and refuse gains whose commands the wheels cannot follow.
    pub body: Option<crate::actuators::Body>,
    /// The bound on ||u|| the follower must respect (key `u_max`): its own followers' rho.
    pub u_limit: Option<f64>,
}

/// The paper's double integrator (8): `A = [[0, I], [0, 0]]`, `B = [[0], [I]]` with 2 axes.
pub fn double_integrator() -> (DMatrix<f64>, DMatrix<f64>) {
    let mut a = DMatrix::zeros(4, 4);
    a[(0, 2)] = 1.0;
    a[(1, 3)] = 1.0;
    let mut b = DMatrix::zeros(4, 2);
    b[(2, 0)] = 1.0;
    b[(3, 1)] = 1.0;
    (a, b)
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSpec {
    // The four required keys are options here so that a missing one is reported by name with
    // where it goes (the top level), not as toml's "missing field" at line 1.
    method: Option<String>,
    alpha: Option<f64>,
    rho: Option<f64>,
    lambda: Option<f64>,
    eps0: Option<f64>,
    eps0_cap: Option<f64>,
    margin: Option<f64>,
    control_period: Option<f64>,
    #[serde(rename = "A")]
    a: Option<Vec<Vec<f64>>>,
    #[serde(rename = "B")]
    b: Option<Vec<Vec<f64>>>,
    theorem1: Option<RawTheorem1>,
    theorem2: Option<RawTheorem2>,
    noise: Option<RawNoise>,
    min_bound: Option<RawMinBound>,
    solver: Option<RawSolver>,
    reduce_axes: Option<bool>,
    body: Option<crate::actuators::RawBody>,
    u_max: Option<f64>,
    /// Free text the user keeps with the spec.
    #[allow(dead_code)]
    description: Option<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTheorem1 {
    s_max: Option<f64>,
    u_max: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTheorem2 {
    b: Option<f64>,
    b_from: Option<f64>,
    b_to: Option<f64>,
    b_points: Option<i64>,
    omega: Option<Vec<f64>>,
    target: Option<String>,
    u_max: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawNoise {
    pos_bound: Option<f64>,
    vel_bound: Option<f64>,
    convention: Option<String>,
    delta_ep: Option<f64>,
    delta_ev: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawMinBound {
    s_max: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSolver {
    max_iter: Option<i64>,
}

/// The paper's Example 2 weights (-1, -1, 5, -5).
pub const PAPER_OMEGA: [f64; 4] = [-1.0, -1.0, 5.0, -5.0];

/// The spec's value checks (the one home of the rules: [`crate::check`]).
type Checker<'a> = crate::check::Checker<'a, DesignError>;

impl Spec {
    /// Reads and validates a spec file.
    pub fn from_file(path: &Path) -> Result<Spec, DesignError> {
        let text = crate::input::read_input(path, "spec")?;
        Spec::from_toml_str(&text, &path.display().to_string())
    }

    /// Parses and validates a spec given as TOML text; `origin` names it in errors.
    ///
    /// The keys are read straight from the text (not through [`Spec::from_table`]) so that a
    /// wrong key or type is reported with its line and column; the validation that follows is
    /// the one [`Spec::from_table`] runs, so both give the same spec and the same
    /// `file: key = value: reason` errors.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Spec, DesignError> {
        let raw: RawSpec = toml::from_str(text).map_err(|source| DesignError::Toml {
            origin: origin.to_string(),
            source,
        })?;
        Spec::from_raw(raw, origin)
    }

    /// Validates a spec given as an already parsed TOML table (a scenario's `[certify]` table,
    /// a sweep's grid point), without turning it back into text; `origin` names it in errors.
    /// Same keys, same checks and same error texts as [`Spec::from_toml_str`] (a table has no
    /// lines, so a wrong key or type is reported without a position).
    pub fn from_table(table: &toml::Table, origin: &str) -> Result<Spec, DesignError> {
        let raw: RawSpec = toml::Value::Table(table.clone())
            .try_into()
            .map_err(|source| DesignError::Toml {
                origin: origin.to_string(),
                source,
            })?;
        Spec::from_raw(raw, origin)
    }

    fn from_raw(raw: RawSpec, origin: &str) -> Result<Spec, DesignError> {
        let c = Checker::new(origin);
        let method = parse_method(&c, &required(&c, "method", raw.method)?)?;
        let alpha = c.in_range("alpha", required(&c, "alpha", raw.alpha)?, &ranges::ALPHA)?;
        let rho = c.in_range("rho", required(&c, "rho", raw.rho)?, &ranges::RHO)?;
        let lambda = optional(&c, "lambda", raw.lambda, &ranges::LAMBDA)?;
        let eps0 = parse_eps0(&c, required(&c, "eps0", raw.eps0)?, alpha, lambda)?;
        let eps0_cap = parse_eps0_cap(&c, raw.eps0_cap, eps0, method)?;
        let solver = parse_settings(&c, raw.margin, raw.solver.as_ref())?;
        let control_period = optional(
            &c,
            "control_period",
            raw.control_period,
            &ranges::CONTROL_PERIOD,
        )?;
        let (a, b) = parse_dynamics(&c, raw.a.as_deref(), raw.b.as_deref())?;
        let (s_max, u_max) = match &raw.theorem1 {
            Some(t) => (
                optional(&c, "theorem1.s_max", t.s_max, &ranges::S_MAX)?,
                optional(&c, "theorem1.u_max", t.u_max, &ranges::U_MAX)?,
            ),
            None => (None, None),
        };
        let (b_choice, omega, target, theorem2_u_max) = match &raw.theorem2 {
            Some(t) => (
                parse_b_choice(&c, t)?,
                parse_omega(&c, t.omega.as_deref())?,
                parse_target(&c, t.target.as_deref())?,
                optional(&c, "theorem2.u_max", t.u_max, &ranges::U_MAX)?,
            ),
            None => (None, PAPER_OMEGA, Target::Position, None),
        };
        let noise = raw.noise.as_ref().map(|n| Spec::noise(&c, n)).transpose()?;
        let min_bound_s_max = match &raw.min_bound {
            Some(m) => optional(&c, "min_bound.s_max", m.s_max, &ranges::S_MAX)?,
            None => None,
        };
        let spec = Spec {
            origin: origin.to_string(),
            method,
            alpha,
            rho,
            lambda,
            eps0,
            eps0_cap,
            solver,
            control_period,
            a,
            b,
            s_max,
            u_max,
            b_choice,
            omega,
            noise,
            target,
            theorem2_u_max,
            min_bound_s_max,
            reduce_axes: raw.reduce_axes.unwrap_or(true),
            body: raw
                .body
                .as_ref()
                .map(|b| crate::actuators::Body::from_raw(b, origin, "body"))
                .transpose()?,
            u_limit: optional(&c, "u_max", raw.u_max, &ranges::U_MAX)?,
        };
        spec.check_method_keys(&c)?;
        Ok(spec)
    }

    /// Re-checks what the method needs (Theorem 2's `[noise]` and b, position states): the
    /// entry points ([`crate::design`], [`crate::certify`], [`crate::sweep_b`],
    /// [`crate::design_chain`]) call it, so a spec built or changed in code (its fields are
    /// public) gets the same error as a file, never a panic further in.
    pub fn validate(&self) -> Result<(), DesignError> {
        self.check_method_keys(&Checker::new(&self.origin))
    }

    fn noise(c: &Checker, n: &RawNoise) -> Result<Noise, DesignError> {
        match (n.pos_bound, n.vel_bound, n.delta_ep, n.delta_ev) {
            (Some(p), Some(v), None, None) => {
                let p = c.in_range("noise.pos_bound", p, &ranges::POS_BOUND)?;
                let v = c.in_range("noise.vel_bound", v, &ranges::VEL_BOUND)?;
                let convention = match n.convention.as_deref() {
                    Some("norm2") => Convention::Norm2,
                    Some("per-component") => Convention::PerComponent,
                    Some(other) => {
                        return Err(c.err(
                            "noise.convention",
                            format!("\"{other}\""),
                            "must be \"norm2\" or \"per-component\"",
                        ));
                    }
                    None => {
                        return Err(c.err(
                            "noise.convention",
                            "(absent)",
                            "per-component bounds need an explicit convention: \"norm2\" (the paper's \
                             Delta = max ||delta||^2, a certificate) or \"per-component\" (not one)",
                        ));
                    }
                };
                // Two components per channel (x and y): ||delta_ep||^2 <= 2 pos_bound^2 (norm2).
                let factor = match convention {
                    Convention::Norm2 => 2.0,
                    Convention::PerComponent | Convention::Direct => 1.0,
                };
                Ok(Noise {
                    delta_ep: factor * p * p,
                    delta_ev: factor * v * v,
                    convention,
                })
            }
            (None, None, Some(dp), Some(dv)) => {
                if n.convention.is_some() {
                    return Err(c.err(
                        "noise.convention",
                        format!("{:?}", n.convention.as_deref().unwrap_or_default()),
                        "applies to pos_bound/vel_bound, not to delta_ep/delta_ev given directly",
                    ));
                }
                Ok(Noise {
                    delta_ep: c.in_range("noise.delta_ep", dp, &ranges::DELTA_EP)?,
                    delta_ev: c.in_range("noise.delta_ev", dv, &ranges::DELTA_EV)?,
                    convention: Convention::Direct,
                })
            }
            _ => Err(c.err(
                "noise",
                "(incomplete)",
                "give pos_bound, vel_bound and convention, or delta_ep and delta_ev",
            )),
        }
    }

    fn check_method_keys(&self, c: &Checker) -> Result<(), DesignError> {
        match self.method {
            Method::Theorem1 => Ok(()),
            Method::Theorem2 | Method::MinBound => {
                if self.n() <= self.m() {
                    return Err(c.err(
                        "B",
                        format!("{} x {}", self.b.nrows(), self.b.ncols()),
                        "Theorem 2 needs position states: the first n - m states are positions, the \
                         last m (driven by B) velocities, so B must have fewer columns than rows",
                    ));
                }
                if self.noise.is_none() {
                    return Err(c.err(
                        "noise",
                        "(absent)",
                        "Theorem 2 needs the noise bounds of table [noise]",
                    ));
                }
                if self.b_choice.is_none() {
                    return Err(c.err(
                        "theorem2.b",
                        "(absent)",
                        "Theorem 2 needs b (or b_from, b_to) in table [theorem2]",
                    ));
                }
                Ok(())
            }
        }
    }

    /// xi of (16): min(alpha, 2 lambda) - eps0, or alpha - eps0 when d is constant.
    pub fn xi(&self) -> f64 {
        match self.lambda {
            Some(l) => self.alpha.min(2.0 * l) - self.eps0,
            None => self.alpha - self.eps0,
        }
    }

    /// Whether the spec's noise bounds cover a measurement-noise box (Theorem 2's Deltas, by
    /// [`Noise::covers_box`]); a spec without `[noise]` (Theorem 1: perfect sensing) covers only
    /// the zero box.
    pub fn covers_noise_box(&self, b: &NoiseBox) -> bool {
        match &self.noise {
            Some(n) => n.covers_box(b),
            None => b.lo.iter().chain(&b.hi).all(|x| *x == 0.0),
        }
    }

    /// Assumption 2 for a leader that runs the law with input bound u_max: its Cartesian
    /// acceleration satisfies ||s^l|| <= u_max, so the certificate needs u_max <= rho (relative
    /// slack 1e-12 for the rounding of the two figures).
    pub fn covers_leader_input(&self, u_max: f64) -> bool {
        u_max <= self.rho * (1.0 + COVER_SLACK)
    }

    /// State dimension n.
    pub fn n(&self) -> usize {
        self.a.nrows()
    }

    /// Input dimension m.
    pub fn m(&self) -> usize {
        self.b.ncols()
    }
}

/// A required top-level key: its value, or an error that names the key and where it goes.
fn required<T>(c: &Checker, key: &str, v: Option<T>) -> Result<T, DesignError> {
    v.ok_or_else(|| {
        c.err(
            key,
            "(absent)",
            "is required: give it at the top level of the spec, before the first [table] \
             (method, alpha, rho and eps0 are required; docs/designer.md, spec keys)",
        )
    })
}

/// An optional numeric key: absent, or inside its range.
fn optional(
    c: &Checker,
    key: &str,
    v: Option<f64>,
    range: &ranges::Range,
) -> Result<Option<f64>, DesignError> {
    v.map(|v| c.in_range(key, v, range)).transpose()
}

fn parse_method(c: &Checker, method: &str) -> Result<Method, DesignError> {
    Method::from_key(method).ok_or_else(|| {
        c.err(
            "method",
            format!("\"{method}\""),
            "must be one of \"theorem1\", \"theorem2\", \"min-bound\"",
        )
    })
}

/// eps0 of (16) must lie in its range below min(alpha, 2 lambda) (or alpha) so that xi > 0.
fn parse_eps0(c: &Checker, eps0: f64, alpha: f64, lambda: Option<f64>) -> Result<f64, DesignError> {
    let eps0 = c.finite("eps0", eps0)?;
    let xi_cap = match lambda {
        Some(l) => alpha.min(2.0 * l),
        None => alpha,
    };
    let range = ranges::EPS0.capped_below(xi_cap);
    if range.contains(eps0) {
        return Ok(eps0);
    }
    let cap = match lambda {
        Some(_) => "min(alpha, 2 lambda)",
        None => "alpha",
    };
    Err(c.err(
        "eps0",
        ranges::number(eps0),
        &format!(
            "must lie in {range}: below {cap} = {} so that xi of (16) is > 0 (the ranges of \
             docs/designer.md)",
            ranges::number(xi_cap)
        ),
    ))
}

/// The velocity cap of (28b): `eps0_cap`, default eps0, inside its range when Theorem 2 or the
/// minimum-bound design uses it (Theorem 1 has no cap: an eps0 below the cap's range is fine).
fn parse_eps0_cap(
    c: &Checker,
    given: Option<f64>,
    eps0: f64,
    method: Method,
) -> Result<f64, DesignError> {
    match given {
        Some(cap) => c.in_range("eps0_cap", cap, &ranges::EPS0_CAP),
        None if method == Method::Theorem1 || ranges::EPS0_CAP.contains(eps0) => Ok(eps0),
        None => Err(c.err(
            "eps0_cap",
            format!("(absent, so eps0 = {})", ranges::number(eps0)),
            &format!(
                "{}: give eps0_cap, the velocity cap 1/eps0_cap of (28b)",
                ranges::EPS0_CAP.rule()
            ),
        )),
    }
}

/// The solver's settings: `margin` (top level) and `[solver] max_iter`.
fn parse_settings(
    c: &Checker,
    margin: Option<f64>,
    solver: Option<&RawSolver>,
) -> Result<SolverSettings, DesignError> {
    let margin = c.in_range("margin", margin.unwrap_or(DEFAULT_MARGIN), &ranges::MARGIN)?;
    let max_iter = match solver.and_then(|s| s.max_iter) {
        None => DEFAULT_MAX_ITER,
        Some(n) => c.count_in_range("solver.max_iter", n, &ranges::MAX_ITER)? as u32,
    };
    Ok(SolverSettings { max_iter, margin })
}

/// A (n x n) and B (n x m) of (8): both given, or the paper's double integrator.
fn parse_dynamics(
    c: &Checker,
    a: Option<&[Vec<f64>]>,
    b: Option<&[Vec<f64>]>,
) -> Result<(DMatrix<f64>, DMatrix<f64>), DesignError> {
    let (a_default, b_default) = double_integrator();
    let a_mat = match a {
        Some(rows) => c.matrix_in("A", rows, Some(&ranges::DYNAMICS_ENTRY))?,
        None => a_default,
    };
    if a_mat.nrows() != a_mat.ncols() {
        return Err(c.err(
            "A",
            format!("{} x {}", a_mat.nrows(), a_mat.ncols()),
            "must be square (n x n)",
        ));
    }
    let b_mat = match (b, a) {
        (Some(rows), _) => c.matrix_in("B", rows, Some(&ranges::DYNAMICS_ENTRY))?,
        (None, Some(_)) => return Err(c.err("B", "(absent)", "must be given when A is given")),
        (None, None) => b_default,
    };
    if b_mat.nrows() != a_mat.nrows() {
        return Err(c.err(
            "B",
            format!("{} x {}", b_mat.nrows(), b_mat.ncols()),
            &format!("must have as many rows as A ({})", a_mat.nrows()),
        ));
    }
    Ok((a_mat, b_mat))
}

/// Theorem 2's b: `b`, or `b_from`, `b_to` (and `b_points`), or none.
fn parse_b_choice(c: &Checker, t: &RawTheorem2) -> Result<Option<BChoice>, DesignError> {
    match (t.b, t.b_from, t.b_to) {
        (Some(b), None, None) => Ok(Some(BChoice::One(c.in_range(
            "theorem2.b",
            b,
            &ranges::B,
        )?))),
        (None, Some(from), Some(to)) => {
            let from = c.in_range("theorem2.b_from", from, &ranges::B)?;
            let to = c.in_range("theorem2.b_to", to, &ranges::B)?;
            if to <= from {
                return Err(c.err(
                    "theorem2.b_to",
                    ranges::number(to),
                    &format!("must be > b_from = {}", ranges::number(from)),
                ));
            }
            let points = c.count_in_range(
                "theorem2.b_points",
                t.b_points.unwrap_or(50),
                &ranges::B_POINTS,
            )?;
            Ok(Some(BChoice::Range { from, to, points }))
        }
        (None, None, None) => Ok(None),
        (Some(_), _, _) => Err(c.err(
            "theorem2.b",
            "given with b_from/b_to",
            "give either b or b_from and b_to",
        )),
        (None, _, _) => Err(c.err(
            "theorem2.b_from",
            "given alone",
            "b_from and b_to go together",
        )),
    }
}

/// Theorem 2's weights: four, with the signs the theorem needs; the paper's by default.
fn parse_omega(c: &Checker, w: Option<&[f64]>) -> Result<[f64; 4], DesignError> {
    let Some(w) = w else {
        return Ok(PAPER_OMEGA);
    };
    if w.len() != 4 {
        return Err(c.err(
            "theorem2.omega",
            format!("{w:?}"),
            "must have four weights (Omega_beta1, Omega_beta2, Omega_gamma1, Omega_delta)",
        ));
    }
    for (i, v) in w.iter().enumerate() {
        let key = format!("theorem2.omega[{i}]");
        if !ranges::OMEGA.contains(c.finite(&key, *v)?.abs()) {
            return Err(c.err(
                &key,
                ranges::number(*v),
                &format!(
                    "its magnitude {} (the sign is Theorem 2's)",
                    ranges::OMEGA.rule()
                ),
            ));
        }
    }
    if !(w[0] < 0.0 && w[1] < 0.0 && w[2] > 0.0 && w[3] < 0.0) {
        return Err(c.err(
            "theorem2.omega",
            format!("{w:?}"),
            "Theorem 2 needs Omega_beta1, Omega_beta2 < 0, Omega_gamma1 > 0, Omega_delta < 0",
        ));
    }
    Ok([w[0], w[1], w[2], w[3]])
}

fn parse_target(c: &Checker, target: Option<&str>) -> Result<Target, DesignError> {
    match target {
        None | Some("position") => Ok(Target::Position),
        Some("velocity") => Ok(Target::Velocity),
        Some(other) => Err(c.err(
            "theorem2.target",
            format!("\"{other}\""),
            "must be \"position\" ((28b), (38)) or \"velocity\" (Remark 5)",
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn noise(delta_ep: f64, delta_ev: f64) -> Noise {
        Noise {
            delta_ep,
            delta_ev,
            convention: Convention::Direct,
        }
    }

    #[test]
    fn the_enclosed_box_has_its_corners_on_the_deltas() {
        // |delta_i| <= sqrt(Delta / 2): the corner (a, a) has ||delta||^2 = 2 a^2 = Delta.
        let n = noise(2.0 * 8e-4f64.powi(2), 2.0 * 1e-3f64.powi(2));
        let b = n.enclosed_box();
        assert!((b.hi[0] - 8e-4).abs() < 1e-18 && (b.hi[3] - 1e-3).abs() < 1e-18);
        assert_eq!(b.lo, [-b.hi[0], -b.hi[1], -b.hi[2], -b.hi[3]]);
        assert!(n.covers_box(&b));
    }

    #[test]
    fn the_farthest_corner_decides_coverage() {
        let n = noise(2.0 * 1e-6, 2.0 * 1e-6);
        let boxed = |lo: [f64; 4], hi: [f64; 4]| NoiseBox { lo, hi };
        // Example 2's one-sided noise (0, a) per component: the corner (a, a) is the farthest.
        assert!(n.covers_box(&boxed([0.0; 4], [1e-3; 4])));
        // A box wider on x than on y is judged by its own corner: (1.2e-3, 0.7e-3) has
        // 1.93e-6 <= 2e-6, inside the Deltas, though 2 max|a|^2 = 2.88e-6 would refuse it.
        assert!(n.covers_box(&boxed([0.0; 4], [1.2e-3, 0.7e-3, 1e-3, 1e-3])));
        // ... and (1.2e-3, 0.9e-3) has 2.25e-6 > 2e-6: outside, though neither component
        // exceeds sqrt(Delta) alone.
        assert!(!n.covers_box(&boxed([0.0; 4], [1.2e-3, 0.9e-3, 1e-3, 1e-3])));
        // The lower side counts too: |lo| can be the far side.
        assert!(!n.covers_box(&boxed([-1.1e-3, -1.1e-3, 0.0, 0.0], [1e-4; 4])));
        // Rounding slack of 1e-12 relative, no more.
        let a = 1e-3 * (1.0 + 1e-13);
        assert!(n.covers_box(&boxed([0.0; 4], [a; 4])));
        let a = 1e-3 * (1.0 + 1e-9);
        assert!(!n.covers_box(&boxed([0.0; 4], [a; 4])));
    }

    #[test]
    fn coverage_of_a_spec_without_noise_and_of_the_leader() {
        let s = Spec::from_toml_str(
            "method = \"theorem1\"\nalpha = 0.8\nrho = 0.04\neps0 = 1e-3\n",
            "t.toml",
        )
        .unwrap();
        let zero = NoiseBox {
            lo: [0.0; 4],
            hi: [0.0; 4],
        };
        assert!(s.covers_noise_box(&zero));
        let mut some = zero;
        some.hi[2] = 1e-9;
        assert!(!s.covers_noise_box(&some));
        assert!(s.covers_leader_input(0.04) && s.covers_leader_input(0.04 * (1.0 + 1e-13)));
        assert!(!s.covers_leader_input(0.0401));
    }
}
