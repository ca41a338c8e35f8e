//! plots (filled in below)
use crate::error::SimError;
use crate::run::RunOutput;
use crate::scenario::Scenario;
use std::path::Path;

/// One PNG written next to the report.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    pub file: String,
    pub caption: String,
}

pub fn write_all(_sc: &Scenario, _r: &RunOutput, _out: &Path) -> Result<Vec<Figure>, SimError> {
    Ok(Vec::new())
}
