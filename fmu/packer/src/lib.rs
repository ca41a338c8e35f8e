//! Packs an FMI 2.0 co-simulation FMU from a model's variable table (the layer's
//! [`fmi2cs::Variable`]) and its metadata ([`ModelInfo`]): `modelDescription.xml`
//! ([`model_description`]), the documentation page ([`documentation_html`]), and the archive
//! itself ([`write_archive`], [`read_entry`]). Nothing here knows a particular model.

pub mod archive;
pub mod description;
pub mod docs;
pub mod text;

pub use archive::{ArchiveError, read_entry, write_archive};
pub use description::{CoSimulation, DefaultExperiment, ModelInfo, Unknown, model_description};
pub use docs::documentation_html;
pub use text::{escape, number};
