//! The design spec: a TOML file (serde) read into a validated [`Spec`], typed by method.
//!
//! Every key is checked here, once, so the solvers can trust what they get; a bad value is an
//! error that names the file, the key and the value (the keys: docs/designer.md, "Spec keys").
//!
//! A spec is the problem the paper poses ([`Problem`]: the error dynamics (8), alpha of (14) and
//! (29), rho of Assumption 2, lambda of Assumption 1, eps0 of (16), the noise of Theorem 2), the
//! design asked for with the options that design reads ([`MethodSpec`]: Theorem 1's gain budget,
//! Theorem 2's b and weights, the minimum-bound design's budget), the solver's settings and the
//! robot. The typed setters ([`Spec::with_alpha`], [`Spec::with_b`], [`Spec::with_s_max`],
//! [`Spec::with_control_period_default`]) change one key and re-validate as parsing would.

mod parse;
mod setters;

pub use crate::body::Body;
use crate::check::Checker as AnyChecker;
use crate::error::SpecError;
use crate::noise::{COVER_SLACK, NoiseBox};
pub use crate::noise::{Convention, Noise};
use nalgebra::DMatrix;
use serde::Serialize;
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
    /// The spec's `method` key for this method.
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

/// Which steady-state error Theorem 2's gamma1 bounds: ||e_p|| by (28b) and (38), or ||e_v||
/// with Remark 5's R_r = diag(1/eps0, 1/eps0, gamma1, gamma1) (key `theorem2.target`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Target {
    /// ||e_p||: R_r = diag(gamma1 I_p, (1/eps0_cap) I_m) of (28b), the bound (38).
    Position,
    /// ||e_v||: Remark 5's R_r = diag((1/eps0_cap) I_p, gamma1 I_m).
    Velocity,
}

/// The b of Theorem 2 (the weight of the noise in (29)): one value or a sweep over (0, b_f).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BChoice {
    /// `theorem2.b`.
    One(f64),
    /// `theorem2.b_from`, `b_to`, `b_points`: the best of `points` values from `from` to `to`.
    Range {
        /// The first b.
        from: f64,
        /// The last b.
        to: f64,
        /// How many b, both ends included.
        points: usize,
    },
}

/// The solver's settings, apart from the problem data (as in Clarabel): plain data, read from
/// the spec (`margin`, `[solver] max_iter`) and handed to the designer's conic solver.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolverSettings {
    /// Clarabel's iteration limit (spec key `[solver] max_iter`, default 400).
    pub max_iter: u32,
    /// Relative margin of every strict inequality (spec key `margin`, default 1e-7).
    pub margin: f64,
}

/// Default iteration limit: Clarabel converges in 20 to 60 iterations on these programs.
pub const DEFAULT_MAX_ITER: u32 = 400;

/// Default relative margin of the strict inequalities.
pub const DEFAULT_MARGIN: f64 = 1e-7;

impl Default for SolverSettings {
    fn default() -> SolverSettings {
        SolverSettings {
            max_iter: DEFAULT_MAX_ITER,
            margin: DEFAULT_MARGIN,
        }
    }
}

/// The paper's Example 2 weights (-1, -1, 5, -5).
pub const PAPER_OMEGA: [f64; 4] = [-1.0, -1.0, 5.0, -5.0];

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

/// The problem every method solves: the error dynamics, the assumptions and the sensing.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    /// The decay-rate parameter alpha > 0 of (14) and (29).
    pub alpha: f64,
    /// The bound rho on the leader's Cartesian acceleration (Assumption 2), m/s^2.
    pub rho: f64,
    /// The decay rate lambda of phi (Assumption 1); None when d is constant.
    pub lambda: Option<f64>,
    /// The margin eps0 of (16).
    pub eps0: f64,
    /// The FMU's control period (s), for the zero-order-hold check.
    pub control_period: Option<f64>,
    /// The error dynamics' A (n x n) of (8).
    pub a: DMatrix<f64>,
    /// The error dynamics' B (n x m) of (8).
    pub b: DMatrix<f64>,
    /// The measurement-error bounds (`[noise]`): Theorem 2's Deltas; with Theorem 1 only the
    /// box of the sampled-loop figure.
    pub noise: Option<Noise>,
    /// Solve per axis when A = A1 (x) I and B = B1 (x) I (key `reduce_axes`, default true).
    pub reduce_axes: bool,
    /// The bound on ||u|| the follower must respect (key `u_max`): its own followers' rho.
    pub u_limit: Option<f64>,
}

impl Problem {
    /// xi of (16): min(alpha, 2 lambda) - eps0, or alpha - eps0 when d is constant.
    pub fn xi(&self) -> f64 {
        match self.lambda {
            Some(l) => self.alpha.min(2.0 * l) - self.eps0,
            None => self.alpha - self.eps0,
        }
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

/// Theorem 1's options (table `[theorem1]`): the gain budget of the design with R >= I.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Theorem1Options {
    /// The gain budget ||S||_2 <= s_max (`theorem1.s_max`).
    pub s_max: Option<f64>,
    /// The input bound on the invariant ellipsoid, [[R, S^T], [S, u_max^2 I]] >= 0
    /// (`theorem1.u_max`).
    pub u_max: Option<f64>,
}

/// Theorem 2's options (table `[theorem2]`, and `eps0_cap`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Theorem2Options {
    /// Theorem 2's b of (29).
    pub b: BChoice,
    /// The weights (Omega_beta1, Omega_beta2, Omega_gamma1, Omega_delta) of the objective.
    pub omega: [f64; 4],
    /// Which error the design bounds (position by default; velocity is Remark 5).
    pub target: Target,
    /// The velocity cap 1/eps0_cap of R_r in (28b) (key `eps0_cap`, default eps0).
    pub eps0_cap: f64,
    /// The optional input bound (key `theorem2.u_max`): sup ||K e|| <= u_max on the certified
    /// set {e^T R^-1 e <= c}, imposed by the designs and certification of Theorem 2.
    pub u_max: Option<f64>,
}

/// The minimum-bound design's options (`[min_bound]`, and Theorem 2's b, cap and input bound).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MinBoundOptions {
    /// Theorem 2's b of (29) (`theorem2.b` or its range).
    pub b: BChoice,
    /// The gain budget ||S||_2 <= s_max (`min_bound.s_max`); the design refuses to run without
    /// it (certification does not need it).
    pub s_max: Option<f64>,
    /// The velocity cap R_vv < (1/eps0_cap) I (key `eps0_cap`, default eps0).
    pub eps0_cap: f64,
    /// The optional input bound of Theorem 2 (`theorem2.u_max`).
    pub u_max: Option<f64>,
}

/// The design a spec asks for, with the options that design reads (and no other).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MethodSpec {
    /// Theorem 1 (`method = "theorem1"`).
    Theorem1(Theorem1Options),
    /// Theorem 2 (`method = "theorem2"`).
    Theorem2(Theorem2Options),
    /// The minimum-bound design (`method = "min-bound"`).
    MinBound(MinBoundOptions),
}

impl MethodSpec {
    /// Which method.
    pub fn method(&self) -> Method {
        match self {
            MethodSpec::Theorem1(_) => Method::Theorem1,
            MethodSpec::Theorem2(_) => Method::Theorem2,
            MethodSpec::MinBound(_) => Method::MinBound,
        }
    }

    /// Theorem 2's b (None for Theorem 1).
    pub fn b(&self) -> Option<BChoice> {
        match self {
            MethodSpec::Theorem1(_) => None,
            MethodSpec::Theorem2(o) => Some(o.b),
            MethodSpec::MinBound(o) => Some(o.b),
        }
    }

    /// Theorem 2's b, to change (None for Theorem 1).
    pub fn b_mut(&mut self) -> Option<&mut BChoice> {
        match self {
            MethodSpec::Theorem1(_) => None,
            MethodSpec::Theorem2(o) => Some(&mut o.b),
            MethodSpec::MinBound(o) => Some(&mut o.b),
        }
    }

    /// Theorem 2's input bound `theorem2.u_max` (None for Theorem 1, or when not given).
    pub fn input_bound(&self) -> Option<f64> {
        match self {
            MethodSpec::Theorem1(_) => None,
            MethodSpec::Theorem2(o) => o.u_max,
            MethodSpec::MinBound(o) => o.u_max,
        }
    }

    /// Theorem 2's input bound, to change (None for Theorem 1, which has no such key).
    pub fn input_bound_mut(&mut self) -> Option<&mut Option<f64>> {
        match self {
            MethodSpec::Theorem1(_) => None,
            MethodSpec::Theorem2(o) => Some(&mut o.u_max),
            MethodSpec::MinBound(o) => Some(&mut o.u_max),
        }
    }

    /// The velocity cap eps0_cap of (28b) (None for Theorem 1, which has no cap).
    pub fn eps0_cap(&self) -> Option<f64> {
        match self {
            MethodSpec::Theorem1(_) => None,
            MethodSpec::Theorem2(o) => Some(o.eps0_cap),
            MethodSpec::MinBound(o) => Some(o.eps0_cap),
        }
    }
}

/// A validated design spec. It reads as its [`Problem`] (`spec.rho`, `spec.a`: `Deref`).
#[derive(Debug, Clone, PartialEq)]
pub struct Spec {
    /// Where the spec came from (a file name), for error messages.
    pub origin: String,
    /// The problem the design solves.
    pub problem: Problem,
    /// The design asked for, with its options.
    pub design: MethodSpec,
    /// The solver's settings: the relative margin imposed on every strict inequality (key
    /// `margin`, scaled by the problem's size) and Clarabel's iteration limit (`[solver] max_iter`).
    pub solver: SolverSettings,
    /// The robot (`[body]`, the scenarios' keys): with it, design and certify check the
    /// actuators (`designer::actuators`) and refuse gains whose commands the wheels cannot follow.
    pub body: Option<Body>,
}

impl std::ops::Deref for Spec {
    type Target = Problem;

    fn deref(&self) -> &Problem {
        &self.problem
    }
}

impl std::ops::DerefMut for Spec {
    fn deref_mut(&mut self) -> &mut Problem {
        &mut self.problem
    }
}

/// The spec's value checks (the one home of the rules: [`crate::check`]).
type Checker<'a> = AnyChecker<'a, SpecError>;

impl Spec {
    /// Reads and validates a spec file.
    pub fn from_file(path: &Path) -> Result<Spec, SpecError> {
        let text = crate::input::read_input(path, "spec")?;
        Spec::from_toml_str(&text, &path.display().to_string())
    }

    /// Parses and validates a spec given as TOML text; `origin` names it in errors.
    ///
    /// The keys are read straight from the text (not through [`Spec::from_table`]) so that a
    /// wrong key or type is reported with its line and column; the validation that follows is
    /// the one [`Spec::from_table`] runs, so both give the same spec and the same
    /// `file: key = value: reason` errors.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Spec, SpecError> {
        let raw: parse::RawSpec = toml::from_str(text).map_err(|source| SpecError::Toml {
            origin: origin.to_string(),
            source,
        })?;
        parse::from_raw(raw, origin)
    }

    /// Validates a spec given as an already parsed TOML table (a scenario's `[certify]` table,
    /// a sweep's grid point), without turning it back into text; `origin` names it in errors.
    /// Same keys, same checks and same error texts as [`Spec::from_toml_str`] (a table has no
    /// lines, so a wrong key or type is reported without a position).
    pub fn from_table(table: &toml::Table, origin: &str) -> Result<Spec, SpecError> {
        let raw: parse::RawSpec =
            toml::Value::Table(table.clone())
                .try_into()
                .map_err(|source| SpecError::Toml {
                    origin: origin.to_string(),
                    source,
                })?;
        parse::from_raw(raw, origin)
    }

    /// Which design the spec asks for (key `method`): the variant of [`Spec::design`].
    pub fn method(&self) -> Method {
        self.design.method()
    }

    /// Re-checks what the method needs (Theorem 2's `[noise]`, position states): the
    /// designer's entry points call it, so a spec built or changed in code (its fields are
    /// public) gets the same error as a file, never a panic further in.
    pub fn validate(&self) -> Result<(), SpecError> {
        let c = Checker::new(&self.origin);
        parse::check_method_keys(&c, self.method(), &self.problem)
    }

    /// Whether the spec's noise bounds cover a measurement-noise box (Theorem 2's Deltas, by
    /// [`Noise::covers_box`]); a spec without `[noise]` (Theorem 1: perfect sensing) covers only
    /// the zero box.
    pub fn covers_noise_box(&self, b: &NoiseBox) -> bool {
        match &self.noise {
            Some(n) => n.covers_box(b),
            None => b.is_zero(),
        }
    }

    /// Assumption 2 for a leader that runs the law with input bound u_max: its Cartesian
    /// acceleration satisfies ||s^l|| <= u_max, so the certificate needs u_max <= rho (relative
    /// slack 1e-12 for the rounding of the two figures).
    pub fn covers_leader_input(&self, u_max: f64) -> bool {
        u_max <= self.rho * (1.0 + COVER_SLACK)
    }

    /// The noise box the spec's sampled-loop figure ranges over: the one its Deltas enclose
    /// (|delta_i| <= sqrt(Delta / 2)), or {0}.
    pub fn noise_box(&self) -> NoiseBox {
        self.noise.map_or(NoiseBox::ZERO, |n| n.enclosed_box())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coverage_of_a_spec_without_noise_and_of_the_leader() {
        let s = Spec::from_toml_str(
            "method = \"theorem1\"\nalpha = 0.8\nrho = 0.04\neps0 = 1e-3\n",
            "t.toml",
        )
        .unwrap();
        let zero = NoiseBox::ZERO;
        assert!(s.covers_noise_box(&zero));
        let mut some = zero;
        some.hi[2] = 1e-9;
        assert!(!s.covers_noise_box(&some));
        assert!(s.covers_leader_input(0.04) && s.covers_leader_input(0.04 * (1.0 + 1e-13)));
        assert!(!s.covers_leader_input(0.0401));
    }
}
