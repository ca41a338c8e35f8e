//! The crate's one error type: a spec, body or gains file that cannot be read or is not valid.
//! Every variant names the file; the designer carries it as it is (`DesignError::Spec`, an
//! invalid value as its `InvalidValue`), so a spec error reads the same whichever crate reports it.

use crate::check::Invalid;

/// Why an input (design spec, `[body]` table, gains file) could not be had.
#[derive(Debug, thiserror::Error)]
pub enum SpecError {
    /// A file (spec or gains) could not be read; `origin` is the file name.
    #[error("{origin}: cannot read the {what}: {source}")]
    Read {
        /// The file.
        origin: String,
        /// "spec" or "gains".
        what: &'static str,
        /// Why it could not be read.
        #[source]
        source: std::io::Error,
    },
    /// The spec is not valid TOML for the spec's keys (unknown key, wrong type, ...).
    #[error("{origin}: {}", .source.to_string().trim_end())]
    Toml {
        /// The file (or table) the spec came from.
        origin: String,
        /// The parser's error (with line and column for a text).
        #[source]
        source: toml::de::Error,
    },
    /// A gains file is not valid JSON.
    #[error("{origin}: not valid JSON: {source}")]
    Json {
        /// The gains file.
        origin: String,
        /// The parser's error.
        #[source]
        source: serde_json::Error,
    },
    /// A table could not be parsed (a `[body]` table given as TOML); `origin` is the file name.
    #[error("{origin}: {message}")]
    Parse {
        /// The file the table came from.
        origin: String,
        /// What is wrong, naming the table.
        message: String,
    },
    /// A key has a value outside its domain: `key = value` and why ([`Invalid`]).
    #[error(transparent)]
    Invalid(#[from] Invalid),
}
