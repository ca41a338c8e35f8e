//! bench (filled in below)
use crate::error::SimError;
use std::path::Path;

pub struct BenchRow;

pub fn table(_fmu: &Path, _sizes: &[usize], _duration: f64) -> Result<Vec<BenchRow>, SimError> {
    Ok(Vec::new())
}

pub fn markdown(_rows: &[BenchRow]) -> String {
    String::new()
}
