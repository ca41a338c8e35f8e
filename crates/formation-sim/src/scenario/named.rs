//! The files a scenario names beside it, as written, with the key that names each: the one list
//! of them, which the content hash covers and a world FMU embeds.

use super::raw::RawScenario;

/// What a named file holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FileKind {
    /// A design spec (`*.design.toml`) that a `certify` names by path.
    DesignSpec,
    /// A designer result whose `K` a robot's `gains` names.
    Gains,
}

/// One file a scenario names: the key (`certify`, `robots[i].gains`, `robots[i].certify`) and
/// the path as written there, relative to the scenario's folder.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NamedFile {
    pub key: String,
    pub given: String,
    pub kind: FileKind,
}

/// Every file `raw` names, in the order of the scenario: its `certify` when that is a path, then
/// per robot its `gains` and its `certify` when that is a path. Read before the `certify` paths
/// are resolved into tables.
pub(super) fn named_files(raw: &RawScenario) -> Vec<NamedFile> {
    let spec = |key: String, v: &Option<toml::Value>| match v {
        Some(toml::Value::String(p)) => Some(NamedFile {
            key,
            given: p.clone(),
            kind: FileKind::DesignSpec,
        }),
        _ => None,
    };
    let mut out: Vec<NamedFile> = spec("certify".into(), &raw.certify_given)
        .into_iter()
        .collect();
    for (i, r) in raw.robots.iter().enumerate() {
        if let Some(g) = &r.gains {
            out.push(NamedFile {
                key: format!("robots[{i}].gains"),
                given: g.clone(),
                kind: FileKind::Gains,
            });
        }
        out.extend(spec(format!("robots[{i}].certify"), &r.certify_given));
    }
    out
}
