//! The scenario's content hash: what a sweep's shards prove they ran (the TOML and every file it
//! names, length-prefixed).

use super::Checker;
use super::certify::SpecFile;
use super::named::{FileKind, NamedFile};
use crate::error::SimError;
use std::path::Path;

/// SHA-256 (hex) of `bytes`.
pub fn sha256_hex(bytes: &[u8]) -> String {
    use sha2::Digest;
    sha2::Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// [`Scenario::content_sha256`]: the text, then per robot with a gains file its path as written
/// and the file's bytes, then each design spec a `certify` names by path (each length-prefixed,
/// so no two inputs hash alike by concatenation).
pub(super) fn content_hash(
    c: &Checker,
    text: &str,
    spec_files: &[SpecFile],
    named: &[NamedFile],
    dir: &Path,
) -> Result<String, SimError> {
    let mut all = Vec::new();
    let mut part = |bytes: &[u8]| {
        all.extend_from_slice(&(bytes.len() as u64).to_le_bytes());
        all.extend_from_slice(bytes);
    };
    part(text.as_bytes());
    for f in spec_files {
        part(f.given.as_bytes());
        part(f.text.as_bytes());
    }
    for f in named.iter().filter(|f| f.kind == FileKind::Gains) {
        let g = &f.given;
        let bytes = std::fs::read(dir.join(g))
            .map_err(|e| c.err(&f.key, format!("\"{g}\""), &format!("cannot read: {e}")))?;
        part(g.as_bytes());
        part(&bytes);
    }
    Ok(sha256_hex(&all))
}
