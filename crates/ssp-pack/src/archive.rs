//! The package on disk: a `.ssp` zip (fmpy's `simulate_ssp` reads only that) or the unpacked
//! folder (what libcosim is usually given), with the same files: `SystemStructure.ssd`,
//! `resources/NAME.ssv` per component with parameters, and each FMU at its component's source.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::model::System;
use crate::validate::SspError;
use crate::xml::{ssd_text, ssv_path, ssv_text};

fn io(path: &Path) -> impl Fn(std::io::Error) -> SspError + '_ {
    move |source| SspError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Every file of the package, (path inside it, bytes), in a fixed order: the SSD, the SSVs in
/// component order, then each distinct FMU source once. `fmus` maps a component's `source` to the
/// FMU file to copy in.
fn entries(
    sys: &System,
    fmus: &BTreeMap<String, PathBuf>,
) -> Result<Vec<(String, Vec<u8>)>, SspError> {
    let mut out = vec![(
        "SystemStructure.ssd".to_string(),
        ssd_text(sys)?.into_bytes(),
    )];
    for c in &sys.components {
        if let Some(ps) = &c.parameters {
            out.push((ssv_path(&c.name), ssv_text(ps).into_bytes()));
        }
    }
    let mut copied = std::collections::BTreeSet::new();
    for c in &sys.components {
        let file = fmus.get(&c.source).ok_or_else(|| SspError::MissingFmu {
            element: c.name.clone(),
            fmu_source: c.source.clone(),
        })?;
        if copied.insert(c.source.as_str()) {
            out.push((c.source.clone(), std::fs::read(file).map_err(io(file))?));
        }
    }
    Ok(out)
}

/// Writes the `.ssp` zip `out` (deflated). It is written beside `out` and renamed, so a failed
/// write never leaves a half-written package; missing parent folders are created.
pub fn write_ssp(
    sys: &System,
    fmus: &BTreeMap<String, PathBuf>,
    out: &Path,
) -> Result<(), SspError> {
    let files = entries(sys, fmus)?;
    fmi_pack::write_archive(out, &files)?;
    Ok(())
}

/// Writes the package unpacked into the folder `dir` (created if missing; files of the same
/// names are replaced, others left alone). libcosim's `from_ssp_file` takes this folder.
pub fn write_folder(
    sys: &System,
    fmus: &BTreeMap<String, PathBuf>,
    dir: &Path,
) -> Result<(), SspError> {
    for (name, bytes) in entries(sys, fmus)? {
        let path = dir.join(&name);
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent).map_err(io(parent))?;
        }
        std::fs::write(&path, bytes).map_err(io(&path))?;
    }
    Ok(())
}
