//! The value references by group: the gain K of (9) (row by row, flat, and as the FMI 3.0 array
//! [`ARRAYS`]), the inputs, the envelope's parameters and the outputs; and which inputs each
//! output depends on ([`Vr::output_dependencies`], ModelStructure/Outputs).

use super::reference::{Out, Vr};

/// The gain K of (9) row by row: `K[i][j]` is the value reference of `K[i+1,j+1]`.
pub const K: [[Vr; 4]; 2] = [
    [Vr::K11, Vr::K12, Vr::K13, Vr::K14],
    [Vr::K21, Vr::K22, Vr::K23, Vr::K24],
];

/// The gain's value references in row-major order.
pub const K_FLAT: [Vr; 8] = [
    K[0][0], K[0][1], K[0][2], K[0][3], K[1][0], K[1][1], K[1][2], K[1][3],
];

/// The gain's value references in row-major order, as the raw numbers of the ABI: the elements of
/// the FMI 3.0 array variable `K` (FMI 3.0 stores arrays row-major, "the last index varies
/// fastest").
pub const K_ELEMENTS: [u32; 8] = {
    let mut out = [0; 8];
    let mut i = 0;
    while i < 8 {
        out[i] = K_FLAT[i].raw();
        i += 1;
    }
    out
};

/// The FMI 3.0 name of the gain array: the element names `K[i,j]` of `formation_law::names::K`
/// without their index (pinned by a test).
pub const K_ARRAY_NAME: &str = "K";

/// The arrays of the FMI 3.0 variant ([`fmi2cs::Model::arrays`]): the gain K as one 2 x 4
/// `Float64` array (FMI 2.0 declares its eight elements as scalars). Its elements' units
/// differ by column (1/s2 for the position errors, 1/s for the velocity errors), so the array
/// carries none and its description says them.
pub static ARRAYS: [fmi2cs::Array; 1] = [fmi2cs::Array {
    name: K_ARRAY_NAME,
    dimensions: &[2, 4],
    elements: &K_ELEMENTS,
    description: "Gain of u = K e (9), 2 x 4 row-major: K[i,j] is u_i per e_j, e = (e_px, e_py, \
                  e_vx, e_vy); columns 1-2 in 1/s2, columns 3-4 in 1/s (start value = this FMU's \
                  gain; `make fmu` packs K1 of Example 1)",
}];

/// The inputs in the order of [`crate::law::Jacobian`]'s rows.
pub const INPUTS: [Vr; 6] = [Vr::RelX, Vr::RelY, Vr::RelVx, Vr::RelVy, Vr::Theta, Vr::V];

/// The envelope's parameters, in the order of [`crate::law::envelope::Envelope`]'s fields.
pub const ENVELOPE_PARAMETERS: [Vr; 5] =
    [Vr::H, Vr::SpeedMin, Vr::SpeedMax, Vr::EPBound, Vr::NoiseP];

/// Every output (Real, Integer and Boolean) in the order of [`VARIABLES`](super::VARIABLES).
pub const OUTPUTS: [Vr; 11] = [
    Vr::A,
    Vr::Omega,
    Vr::EPx,
    Vr::EPy,
    Vr::EVx,
    Vr::EVy,
    Vr::U1,
    Vr::U2,
    Vr::Limited,
    Vr::InEnvelope,
    Vr::EnvelopeFlags,
];

/// The Real outputs (read with `fmi2GetReal`) in the order of [`VARIABLES`](super::VARIABLES).
pub const REAL_OUTPUTS: [Vr; 8] = [
    Vr::A,
    Vr::Omega,
    Vr::EPx,
    Vr::EPy,
    Vr::EVx,
    Vr::EVy,
    Vr::U1,
    Vr::U2,
];

impl Vr {
    /// The inputs this output depends on (ModelStructure/Outputs), as a structural fact of the law
    /// for any K: e depends on its own measurement only; u on all four measurements (through K and
    /// the u_max bound); a also on theta; omega on theta and v (through v_eff). `None` for a
    /// variable that is not an output.
    pub fn output_dependencies(self) -> Option<&'static [Vr]> {
        const MEAS: [Vr; 4] = [Vr::RelX, Vr::RelY, Vr::RelVx, Vr::RelVy];
        Some(match self.out()? {
            Out::EPx => &[Vr::RelX],
            Out::EPy => &[Vr::RelY],
            Out::EVx => &[Vr::RelVx],
            Out::EVy => &[Vr::RelVy],
            Out::U1 | Out::U2 => &MEAS,
            Out::A => &[Vr::RelX, Vr::RelY, Vr::RelVx, Vr::RelVy, Vr::Theta],
            // u bounded through the measurements, a clipped also through theta, omega clipped
            // and the v guard through theta and v.
            Out::Omega | Out::Limited => &INPUTS,
            // The envelope's verdict reads v (speed), the limits (all inputs) and e_p.
            Out::InEnvelope | Out::EnvelopeFlags => &INPUTS,
        })
    }
}
