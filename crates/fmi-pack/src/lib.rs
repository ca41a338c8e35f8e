//! Packs an FMI 2.0 or FMI 3.0 co-simulation FMU from a model's variable table (the layer's
//! [`fmi2cs::Variable`]) and its metadata ([`ModelInfo`]): `modelDescription.xml` (FMI 2.0:
//! [`model_description`]; FMI 3.0: [`model_description3`], from the same table and metadata
//! through `fmi3cs`'s table, so the two cannot drift), the documentation page
//! ([`documentation_html`], [`documentation_html3`]), and the archive itself
//! ([`write_archive`], [`write_zip`], [`read_entry`], [`read_entries`]; the default feature
//! `archive`, without which the crate links no zip). Nothing here knows a particular model.

#[cfg(feature = "archive")]
pub mod archive;
pub mod description;
pub mod description3;
pub mod docs;
pub mod text;

#[cfg(feature = "archive")]
pub use archive::{ArchiveError, read_entries, read_entry, write_archive, write_zip};
pub use description::{CoSimulation, DefaultExperiment, ModelInfo, Unknown, model_description};
pub use description3::{Fmi3Info, model_description3};
pub use docs::{documentation_html, documentation_html3};
pub use text::{escape, number};
