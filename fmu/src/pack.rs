//! Writes the `.fmu` archive (with the packer `fmi2pack`): `modelDescription.xml`, `binaries/linux64/FormationFollower.so`,
//! `resources/start-values.txt` and `documentation/index.html`, all but the binary generated from
//! the variable table and one [`Model`] of start values.

use crate::description::{MODEL_IDENTIFIER, model_description};
use crate::model::Model;
pub use fmi2pack::ArchiveError;
use std::path::{Path, PathBuf};

/// The binary's path inside the archive.
pub fn binary_entry() -> String {
    format!("binaries/linux64/{MODEL_IDENTIFIER}.so")
}

/// Why packing failed; names the file or entry.
#[derive(Debug, thiserror::Error)]
pub enum PackError {
    /// Reading or writing the archive or a file failed (names the file and entry).
    #[error(transparent)]
    Archive(#[from] ArchiveError),
    /// The base FMU's start-value resource is not one this binary reads.
    #[error("{}: {source}", path.display())]
    StartValues {
        path: PathBuf,
        /// Boxed: the file error is large and packing's Result is passed around.
        #[source]
        source: Box<crate::startfile::StartFileError>,
    },
    /// A gain is not a finite number.
    #[error("K[{},{}] = {value} is not a finite number", row + 1, col + 1)]
    BadGain { row: usize, col: usize, value: f64 },
}

/// Writes the archive `out` from the shared library bytes, the start values and the note.
fn write_fmu(binary: &[u8], start: &Model, note_html: &str, out: &Path) -> Result<(), PackError> {
    let entries = [
        (
            "modelDescription.xml".into(),
            model_description(start).into_bytes(),
        ),
        (binary_entry(), binary.to_vec()),
        (
            format!("resources/{}", crate::startfile::FILE_NAME),
            crate::startfile::format(start).into_bytes(),
        ),
        (
            "documentation/index.html".into(),
            crate::docs::index_html(start, note_html).into_bytes(),
        ),
    ];
    Ok(fmi2pack::write_archive(out, &entries)?)
}

/// Packs the FMU with the default start values (K1, Example 1's d(t)) from the cdylib `lib`
/// (cargo's `libformation_follower.so` of the crate `formation-follower`, renamed to
/// `FormationFollower.so` inside the archive).
pub fn pack(lib: &Path, out: &Path) -> Result<(), PackError> {
    let binary = std::fs::read(lib).map_err(|source| ArchiveError::Io {
        path: lib.to_path_buf(),
        source,
    })?;
    write_fmu(&binary, &Model::default(), "", out)
}

/// Reads one entry of an FMU archive (the packer's).
pub fn read_entry(fmu: &Path, entry: &str) -> Result<Vec<u8>, PackError> {
    Ok(fmi2pack::read_entry(fmu, entry)?)
}

/// Writes a copy of the packed FMU `base_fmu` whose K start values are `k` (in
/// `modelDescription.xml` and in the start-value resource the binary reads), and whose
/// `documentation/index.html` carries `doc_note_html` (e.g. the certified bounds). The other start
/// values are those of `base_fmu`'s resource; the binary is copied unchanged (same GUID).
pub fn export_with_gains(
    base_fmu: &Path,
    k: [[f64; 4]; 2],
    doc_note_html: &str,
    out: &Path,
) -> Result<(), PackError> {
    for (row, r) in k.iter().enumerate() {
        for (col, &value) in r.iter().enumerate() {
            if !value.is_finite() {
                return Err(PackError::BadGain { row, col, value });
            }
        }
    }
    let binary = read_entry(base_fmu, &binary_entry())?;
    let entry = format!("resources/{}", crate::startfile::FILE_NAME);
    let text = read_entry(base_fmu, &entry)?;
    let shown = format!("{}!{entry}", base_fmu.display());
    let text = String::from_utf8_lossy(&text);
    let mut start =
        crate::startfile::parse(&text, &shown).map_err(|source| PackError::StartValues {
            path: base_fmu.to_path_buf(),
            source: Box::new(source),
        })?;
    for (vrs, values) in crate::vars::K.iter().zip(k.iter()) {
        for (&vr, &value) in vrs.iter().zip(values) {
            // Finite was checked above; K has no other rule.
            let _ = start.set(vr, value);
        }
    }
    write_fmu(&binary, &start, doc_note_html, out)
}
