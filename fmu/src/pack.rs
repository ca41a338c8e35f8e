//! Writes the `.fmu` archive: `modelDescription.xml`, `binaries/linux64/FormationFollower.so`,
//! `resources/start-values.txt` and `documentation/index.html`, all but the binary generated from
//! the variable table and one [`Model`] of start values.

use crate::description::{MODEL_IDENTIFIER, model_description};
use crate::model::Model;
use std::fmt;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

/// The binary's path inside the archive.
pub fn binary_entry() -> String {
    format!("binaries/linux64/{MODEL_IDENTIFIER}.so")
}

/// Why packing failed; names the file or entry.
#[derive(Debug)]
pub enum PackError {
    /// Reading or writing a file failed.
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    /// The archive could not be read or written.
    Zip { path: PathBuf, message: String },
    /// The base FMU lacks an entry this packer needs.
    MissingEntry { path: PathBuf, entry: String },
    /// A gain is not a finite number.
    BadGain { row: usize, col: usize, value: f64 },
}

impl fmt::Display for PackError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PackError::Io { path, source } => write!(f, "{}: {source}", path.display()),
            PackError::Zip { path, message } => write!(f, "{}: {message}", path.display()),
            PackError::MissingEntry { path, entry } => {
                write!(f, "{}: the FMU has no entry `{entry}`", path.display())
            }
            PackError::BadGain { row, col, value } => {
                write!(
                    f,
                    "K[{},{}] = {value} is not a finite number",
                    row + 1,
                    col + 1
                )
            }
        }
    }
}

impl std::error::Error for PackError {}

fn io(path: &Path) -> impl Fn(std::io::Error) -> PackError + '_ {
    move |source| PackError::Io {
        path: path.to_path_buf(),
        source,
    }
}

fn zip_err(path: &Path) -> impl Fn(zip::result::ZipError) -> PackError + '_ {
    move |e| PackError::Zip {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

/// Writes the archive `out` from the shared library bytes, the start values and the note.
fn write_fmu(binary: &[u8], start: &Model, note_html: &str, out: &Path) -> Result<(), PackError> {
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(io(dir))?;
    }
    let entries: [(String, Vec<u8>); 4] = [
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
    // Write next to the target and rename, so a failed pack never leaves a half-written FMU.
    let tmp = out.with_extension("fmu.partial");
    let file = std::fs::File::create(&tmp).map_err(io(&tmp))?;
    let mut zip = zip::ZipWriter::new(file);
    let options = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .unix_permissions(0o644);
    for (name, bytes) in entries {
        zip.start_file(name, options).map_err(zip_err(&tmp))?;
        zip.write_all(&bytes).map_err(io(&tmp))?;
    }
    zip.finish().map_err(zip_err(&tmp))?;
    std::fs::rename(&tmp, out).map_err(io(out))
}

/// Packs the FMU with the default start values (K1, Example 1's d(t)) from the cdylib `lib`
/// (cargo's `libfmu.so`, renamed to `FormationFollower.so` inside the archive).
pub fn pack(lib: &Path, out: &Path) -> Result<(), PackError> {
    let binary = std::fs::read(lib).map_err(io(lib))?;
    write_fmu(&binary, &Model::default(), "", out)
}

/// Reads one entry of an FMU archive.
pub fn read_entry(fmu: &Path, entry: &str) -> Result<Vec<u8>, PackError> {
    let file = std::fs::File::open(fmu).map_err(io(fmu))?;
    let mut zip = zip::ZipArchive::new(file).map_err(zip_err(fmu))?;
    let mut f = zip.by_name(entry).map_err(|_| PackError::MissingEntry {
        path: fmu.to_path_buf(),
        entry: entry.to_string(),
    })?;
    let mut bytes = Vec::new();
    f.read_to_end(&mut bytes).map_err(io(fmu))?;
    Ok(bytes)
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
    let mut start = crate::startfile::parse(&text, &shown).map_err(|e| PackError::Zip {
        path: base_fmu.to_path_buf(),
        message: e.to_string(),
    })?;
    for (vrs, values) in crate::vars::K.iter().zip(k.iter()) {
        for (&vr, &value) in vrs.iter().zip(values) {
            // Finite was checked above; K has no other rule.
            let _ = start.set(vr, value);
        }
    }
    write_fmu(&binary, &start, doc_note_html, out)
}
