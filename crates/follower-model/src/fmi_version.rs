//! The FMI version of an FMU, [`FmiVersion`]: what the packer ([`crate::pack`]) writes and the
//! documentation ([`crate::docs`]) describes, in a leaf module so that the two do not import
//! each other.

/// The FMI version of an FMU.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FmiVersion {
    /// FMI 2.0 co-simulation.
    V2,
    /// FMI 3.0 co-simulation.
    V3,
}

impl FmiVersion {
    /// `fmiVersion` in the model description.
    pub const fn name(self) -> &'static str {
        match self {
            FmiVersion::V2 => "2.0",
            FmiVersion::V3 => "3.0",
        }
    }
}
