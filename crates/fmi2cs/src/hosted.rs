//! What the C boundary ([`crate::boundary`]) needs of a layer's instance: the trait [`Hosted`],
//! and what the FMU-state functions ([`crate::state_calls`]) need of it: the trait
//! [`StateHost`]; in a leaf module so that the instance (which implements them) and the boundary
//! (which calls it through the registry) do not import each other.

use crate::log::Log;
use crate::model::Model;
use crate::states::States;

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

/// An instance whose FMU states [`crate::state_calls`] works on (`fmi2cs`'s
/// [`crate::instance::Instance`], `fmi3cs`'s own).
pub trait StateHost: Hosted {
    /// The hosted model.
    type Model: Model;

    /// The hosted model and the instance's live FMU states.
    fn parts(&mut self) -> (&mut Self::Model, &mut States<<Self::Model as Model>::State>);
}
