//! SSP 1.0 packages of a co-simulation: typed data ([`System`]), a validation that refuses what
//! the importers would get wrong ([`System::validate`]), writers of `SystemStructure.ssd` and the
//! SSV parameter sets ([`ssd_text`], [`ssv_text`]), of the `.ssp` zip and of the unpacked folder
//! libcosim takes ([`write_ssp`], [`write_folder`]), and of fmu-manipulation-toolbox's
//! `fmucontainer` JSON description of the same system ([`container_json`]); the standard layout
//! of a formation (world + one controller per robot) is [`formation_system`].
//!
//! The text follows what libcosim and fmpy were checked to accept (docs/cosim-research.md,
//! section 2): the literal prefixes `ssd:`, `ssc:`, `ssv:`, `osp:` (libcosim matches prefixed tag
//! names, not namespace URIs), the XSD's element order, one ParameterBinding per component (libcosim
//! applies only the first), and the step as the OSP `FixedStepAlgorithm` annotation (SSP 1.0 has no
//! step attribute; libcosim segfaults without any step). See docs/ssp.md.

mod archive;
mod container;
mod formation;
mod model;
mod validate;
mod xml;

pub use archive::{write_folder, write_ssp};
pub use container::{ContainerOutput, container_json};
pub use formation::{
    COMMANDS, CONTROLLER_INPUTS, FormationSpec, WORLD, WORLD_OBSERVED, controller_name,
    formation_system,
};
pub use model::{
    Component, Connection, Connector, DefaultExperiment, Endpoint, Kind, Parameter, ParameterSet,
    System, Value, VarType,
};
pub use validate::SspError;
pub use xml::{fmt_f64, ssd_text, ssv_path, ssv_text};
