//! The FMU's variable names (the contract of docs/fmu.md), in one place: the FMU's variable table,
//! the SSP writer and the testbench's importers all name the controller's variables with these
//! constants. Each array is in value-reference order.

/// `K[i,j]`: entry (i, j) of the gain K of u = K e (9), row by row (`K[0][0]` is `"K[1,1]"`).
pub const K: [[&str; 4]; 2] = [
    ["K[1,1]", "K[1,2]", "K[1,3]", "K[1,4]"],
    ["K[2,1]", "K[2,2]", "K[2,3]", "K[2,4]"],
];
/// d_x(0) of the desired offset d(t) = d_f + (d_0 - d_f) exp(-lambda_d t) (Assumption 1).
pub const D_X0: &str = "d_x0";
/// d_x(inf), the final desired offset in x.
pub const D_XF: &str = "d_xf";
/// d_y(0) of the desired offset.
pub const D_Y0: &str = "d_y0";
/// d_y(inf), the final desired offset in y.
pub const D_YF: &str = "d_yf";
/// lambda_d, the decay rate of the desired offset.
pub const LAMBDA_D: &str = "lambda_d";
/// v_min, the speed guard of the inversion of (6) (Remark 2).
pub const V_MIN: &str = "v_min";
/// u_max, the bound on ||u||_2 (a leader's u_max is the rho its followers assume).
pub const U_MAX: &str = "u_max";
/// a_max, the saturation of the commanded acceleration a.
pub const A_MAX: &str = "a_max";
/// omega_max, the saturation of the commanded turn rate omega.
pub const OMEGA_MAX: &str = "omega_max";
/// Every parameter: the eight gains row by row, then the offset, lambda_d and the limits, in
/// the order of the fields of [`crate::Params`].
pub const PARAMETERS: [&str; 17] = [
    K[0][0], K[0][1], K[0][2], K[0][3], K[1][0], K[1][1], K[1][2], K[1][3], D_X0, D_XF, D_Y0, D_YF,
    LAMBDA_D, V_MIN, U_MAX, A_MAX, OMEGA_MAX,
];

/// Measured x^f - x^l, the relative position of (3), x component.
pub const REL_X: &str = "rel_x";
/// Measured y^f - y^l, the relative position of (3), y component.
pub const REL_Y: &str = "rel_y";
/// Measured relative velocity of (4), x component.
pub const REL_VX: &str = "rel_vx";
/// Measured relative velocity of (4), y component.
pub const REL_VY: &str = "rel_vy";
/// The follower's heading theta of (1).
pub const THETA: &str = "theta";
/// The follower's speed v of (1).
pub const V: &str = "v";
/// The inputs, in the order of the fields of [`crate::Inputs`] and of [`crate::Jacobian`]'s
/// columns.
pub const INPUTS: [&str; crate::N_INPUTS] = [REL_X, REL_Y, REL_VX, REL_VY, THETA, V];

/// The commanded acceleration a of the unicycle (1), from the inversion of (6).
pub const A: &str = "a";
/// The commanded turn rate omega of the unicycle (1), from the inversion of (6).
pub const OMEGA: &str = "omega";
/// The commands the plant takes: a, omega.
pub const COMMANDS: [&str; 2] = [A, OMEGA];

/// The error e of (3)-(4) as the controller sees it: e_px, e_py, e_vx, e_vy.
pub const E: [&str; 4] = ["e_px", "e_py", "e_vx", "e_vy"];
/// The Cartesian command u = K e of (9) after the u_max bound: u1, u2.
pub const U: [&str; 2] = ["u1", "u2"];
/// The Integer output: the bit set [`crate::Active::bits`] of the limits that engaged.
pub const LIMITED: &str = "limited";
/// The Real outputs, in value-reference order: the commands, e, u.
pub const REAL_OUTPUTS: [&str; 8] = [A, OMEGA, E[0], E[1], E[2], E[3], U[0], U[1]];
/// Every output (Real and Integer), in value-reference order.
pub const OUTPUTS: [&str; 9] = [A, OMEGA, E[0], E[1], E[2], E[3], U[0], U[1], LIMITED];

/// h, the control period the sampled-loop certificate holds for (s): [`crate::envelope::Envelope::h`].
pub const H: &str = "h";
/// speed_min, the lowest speed the certificate assumed (m/s); `v_min` stays the law's own floor.
pub const SPEED_MIN: &str = "speed_min";
/// speed_max, the highest speed the certificate assumed (m/s).
pub const SPEED_MAX: &str = "speed_max";
/// e_p_bound, the certified bound on the true steady-state ||e_p|| (m).
pub const E_P_BOUND: &str = "e_p_bound";
/// noise_p, the largest ||n_p|| of the position noise box (m).
pub const NOISE_P: &str = "noise_p";
/// The envelope's parameters, in the order of the fields of [`crate::envelope::Envelope`].
pub const ENVELOPE_PARAMETERS: [&str; 5] = [H, SPEED_MIN, SPEED_MAX, E_P_BOUND, NOISE_P];
/// The Boolean output: every condition of the envelope holds at this step
/// ([`crate::envelope::Verdict::in_envelope`]).
pub const IN_ENVELOPE: &str = "in_envelope";
/// The Integer output: the bits of [`crate::envelope::flag`] of every condition that failed since
/// initialization ([`crate::envelope::Verdict::flags`]).
pub const ENVELOPE_FLAGS: &str = "envelope_flags";
/// The envelope's outputs, in value-reference order (after [`OUTPUTS`] and the envelope's
/// parameters): `in_envelope` (Boolean), `envelope_flags` (Integer).
pub const ENVELOPE_OUTPUTS: [&str; 2] = [IN_ENVELOPE, ENVELOPE_FLAGS];

/// The world FMU's own variable names (docs/world-fmu.md): its scalars and, per robot `R`, the
/// true state and error it outputs beside the controller's inputs (`R.rel_x`, ..., named by
/// [`INPUTS`]) and takes as inputs (`R.a`, `R.omega`, named by [`COMMANDS`]). The world's
/// variable table, its SSP connectors and the testbench's master name them with these.
pub mod world {
    /// The Integer parameter: the noise generators' seed.
    pub const SEED: &str = "seed";
    /// The Integer parameter: the plant's code (0 the unicycle, 1 rapier).
    pub const PLANT: &str = "plant";
    /// The Integer output: contacts so far.
    pub const COLLISIONS: &str = "collisions";
    /// The Real output: the smallest distance between two robots so far (m).
    pub const MIN_DISTANCE: &str = "min_distance";
    /// A robot's true x position (m).
    pub const X: &str = "x";
    /// A robot's true y position (m).
    pub const Y: &str = "y";
    /// A robot's true Cartesian velocity, x (m/s).
    pub const VX: &str = "vx";
    /// A robot's true Cartesian velocity, y (m/s).
    pub const VY: &str = "vy";
    /// A robot's true position error e_p = rel - d(t) of (2), x and y; then the velocity error
    /// of (3): the controller's names of e ([`super::E`]).
    pub const E_P: [&str; 2] = [super::E[0], super::E[1]];
    pub const E_V: [&str; 2] = [super::E[2], super::E[3]];
}
