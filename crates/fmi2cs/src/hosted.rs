//! What the C boundary ([`crate::boundary`]) needs of a layer's instance: the trait [`Hosted`],
//! in a leaf module so that the instance (which implements it) and the boundary (which calls it
//! through the registry) do not import each other.

use crate::log::Log;

/// An instance of a layer's state machine (`fmi2cs`'s [`crate::instance::Instance`], `fmi3cs`'s
/// own): what the boundary needs of it.
pub trait Hosted: 'static {
    /// Whether `function` may be called in the current mode; logs the illegal call if not.
    fn allowed(&self, function: &str, mask: u32) -> bool;
    /// The instance's logger.
    fn log(&self) -> &Log;
    /// Moves to the layer's mode Fatal (after a caught panic).
    fn set_fatal(&mut self);
}
