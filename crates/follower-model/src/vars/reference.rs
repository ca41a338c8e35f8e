//! The value references, [`Vr`] (one variant per variable of the table, the discriminant being
//! the value reference), and the outputs, [`Out`], with the map from the one to the other.

/// Value references. The discriminant is the value reference and the index into
/// [`VARIABLES`](super::VARIABLES).
#[repr(u32)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Vr {
    K11,
    K12,
    K13,
    K14,
    K21,
    K22,
    K23,
    K24,
    DX0,
    DXF,
    DY0,
    DYF,
    LambdaD,
    VMin,
    UMax,
    AMax,
    OmegaMax,
    RelX,
    RelY,
    RelVx,
    RelVy,
    Theta,
    V,
    A,
    Omega,
    EPx,
    EPy,
    EVx,
    EVy,
    U1,
    U2,
    /// The Integer output `limited`: the bit set [`crate::law::Active::bits`].
    Limited,
    // The envelope (`formation_law::envelope`), appended so the value references above stay.
    H,
    SpeedMin,
    SpeedMax,
    EPBound,
    NoiseP,
    /// The Boolean output `in_envelope`.
    InEnvelope,
    /// The Integer output `envelope_flags`.
    EnvelopeFlags,
}

/// The outputs, one variant each (the Real outputs in value-reference order, then the Integer
/// `limited`, then the envelope's); [`Vr::out`] maps a value reference to one.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Out {
    A,
    Omega,
    EPx,
    EPy,
    EVx,
    EVy,
    U1,
    U2,
    Limited,
    InEnvelope,
    EnvelopeFlags,
}

impl Vr {
    /// The value reference as it appears in the ABI and the XML.
    pub const fn raw(self) -> u32 {
        self as u32
    }

    /// Which output `self` is; `None` for a parameter or an input. The one place that tells the
    /// outputs from the rest, so the dispatches over outputs match [`Out`] exhaustively: a new
    /// output is a compile error in each of them, a new parameter or input only here.
    pub const fn out(self) -> Option<Out> {
        Some(match self {
            Vr::A => Out::A,
            Vr::Omega => Out::Omega,
            Vr::EPx => Out::EPx,
            Vr::EPy => Out::EPy,
            Vr::EVx => Out::EVx,
            Vr::EVy => Out::EVy,
            Vr::U1 => Out::U1,
            Vr::U2 => Out::U2,
            Vr::Limited => Out::Limited,
            Vr::InEnvelope => Out::InEnvelope,
            Vr::EnvelopeFlags => Out::EnvelopeFlags,
            // Parameters and inputs.
            Vr::K11
            | Vr::K12
            | Vr::K13
            | Vr::K14
            | Vr::K21
            | Vr::K22
            | Vr::K23
            | Vr::K24
            | Vr::DX0
            | Vr::DXF
            | Vr::DY0
            | Vr::DYF
            | Vr::LambdaD
            | Vr::VMin
            | Vr::UMax
            | Vr::AMax
            | Vr::OmegaMax
            | Vr::RelX
            | Vr::RelY
            | Vr::RelVx
            | Vr::RelVy
            | Vr::Theta
            | Vr::V
            | Vr::H
            | Vr::SpeedMin
            | Vr::SpeedMax
            | Vr::EPBound
            | Vr::NoiseP => return None,
        })
    }
}
