//! The testbench's error type: every variant says what was wrong and where, and keeps the error
//! it comes from (io, TOML, CSV, JSON, FMI) as its `source()`.

/// The error an input or output failure comes from.
pub type Source = Box<dyn std::error::Error + Send + Sync + 'static>;

/// Why a scenario could not be loaded or run.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// The scenario (or another input file) could not be read or parsed. `file` names it;
    /// the text is `context` then the reader's or TOML parser's message (which names the key and
    /// line), kept as the source.
    #[error("{file}: {context}{}", text(source))]
    Parse {
        file: String,
        context: String,
        #[source]
        source: Option<Source>,
    },
    /// A key has a value outside its domain: `file: key = value: reason`.
    #[error("{file}: `{key}` = {value}: {reason}")]
    Invalid {
        file: String,
        key: String,
        value: String,
        reason: String,
    },
    /// The FMU could not be loaded, lacks a variable of the contract, or an FMI call failed
    /// (`context` then the fmi crate's error, kept as the source).
    #[error("FMU {fmu}: {context}{}", text(source))]
    Fmu {
        fmu: String,
        context: String,
        #[source]
        source: Option<Source>,
    },
    /// A design spec or gains file that could not be read or parsed: formation-spec's message,
    /// which names the file.
    #[error(transparent)]
    Spec(Box<formation_spec::SpecError>),
    /// An output path breaks the output-path rule (a device, a FIFO, a symbolic link, a folder
    /// where a file goes), a name cannot be a file name, or a staged write failed: output-guard's
    /// message, which names the path and what it is.
    #[error(transparent)]
    Guard(#[from] output_guard::GuardError),
    /// Writing an output file failed.
    #[error("cannot write {path}: {context}{}", text(source))]
    Output {
        path: String,
        context: String,
        #[source]
        source: Option<Source>,
    },
}

/// A source's text as the messages show it: trailing whitespace trimmed (TOML's message ends in
/// a newline); nothing without a source.
fn text(source: &Option<Source>) -> String {
    source.as_deref().map_or_else(String::new, |e| trimmed(e))
}

/// An error's text with its trailing whitespace trimmed: how every message shows a source.
pub fn trimmed(e: &dyn std::error::Error) -> String {
    e.to_string().trim_end().to_string()
}

impl SimError {
    /// An input `file` that could not be read or parsed: `file: context` then `source`'s text.
    pub fn parse(
        file: impl Into<String>,
        context: impl Into<String>,
        source: impl Into<Source>,
    ) -> SimError {
        SimError::Parse {
            file: file.into(),
            context: context.into(),
            source: Some(source.into()),
        }
    }

    /// An FMU failure on `fmu`: `context` then `source`'s text.
    pub fn fmu(
        fmu: impl Into<String>,
        context: impl Into<String>,
        source: impl Into<Source>,
    ) -> SimError {
        SimError::Fmu {
            fmu: fmu.into(),
            context: context.into(),
            source: Some(source.into()),
        }
    }

    /// An FMU failure on `fmu` with no underlying error (a missing file or variable).
    pub fn fmu_message(fmu: impl Into<String>, message: impl Into<String>) -> SimError {
        SimError::Fmu {
            fmu: fmu.into(),
            context: message.into(),
            source: None,
        }
    }
}

/// An error shown on one line (its newlines as spaces, trailing whitespace trimmed), its source
/// the error itself: TOML's message for a table read inside a scenario's line.
#[derive(Debug)]
pub struct OneLine<E>(pub E);

impl<E: std::fmt::Display> std::fmt::Display for OneLine<E> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0.to_string().trim_end().replace('\n', " "))
    }
}

impl<E: std::error::Error + 'static> std::error::Error for OneLine<E> {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        Some(&self.0)
    }
}

impl From<formation_spec::check::Invalid> for SimError {
    fn from(e: formation_spec::check::Invalid) -> Self {
        SimError::Invalid {
            file: e.origin,
            key: e.key,
            value: e.value,
            reason: e.reason,
        }
    }
}

/// A validated input of formation-spec refused: its invalid value as [`SimError::Invalid`] (file,
/// key, value, reason), any other failure (a file that cannot be read or parsed) with its text,
/// which names the file.
impl From<formation_spec::SpecError> for SimError {
    fn from(e: formation_spec::SpecError) -> Self {
        match e {
            formation_spec::SpecError::Invalid(i) => i.into(),
            other => SimError::Spec(Box::new(other)),
        }
    }
}

/// Shorthand for an output error on `path` caused by `e` (an io, CSV, JSON or plot error, or a
/// message).
pub fn output_error(path: &std::path::Path, e: impl Into<Source>) -> SimError {
    SimError::Output {
        path: path.display().to_string(),
        context: String::new(),
        source: Some(e.into()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::error::Error as _;

    #[test]
    fn the_source_is_kept_and_the_text_is_unchanged() {
        let io = std::io::Error::new(std::io::ErrorKind::NotFound, "gone");
        let e = SimError::parse("a.toml", "cannot read the scenario: ", io);
        assert_eq!(e.to_string(), "a.toml: cannot read the scenario: gone");
        assert_eq!(e.source().map(|s| s.to_string()).as_deref(), Some("gone"));
        let e = output_error(std::path::Path::new("out/x.csv"), "disk full");
        assert_eq!(e.to_string(), "cannot write out/x.csv: disk full");
        let e = SimError::fmu_message("f.fmu", "modelDescription.xml has no variable `x`");
        assert_eq!(
            e.to_string(),
            "FMU f.fmu: modelDescription.xml has no variable `x`"
        );
        assert!(e.source().is_none());
    }

    #[test]
    fn a_scenario_error_keeps_the_parser_error() {
        // A TOML syntax error: the text names the file, the source is toml's own error.
        let e = crate::Scenario::from_toml_str("name = ", "s.toml", std::path::Path::new("."))
            .unwrap_err();
        assert!(e.to_string().starts_with("s.toml: "), "{e}");
        assert!(!e.to_string().ends_with('\n'), "trimmed: {e:?}");
        let source = e.source().expect("the parser's error");
        assert!(
            source.downcast_ref::<toml::de::Error>().is_some(),
            "{source:?}"
        );
        // A missing file: the source is the io::Error.
        let e =
            crate::Scenario::from_file(std::path::Path::new("no/such/scenario.toml")).unwrap_err();
        let io = e.source().and_then(|s| s.downcast_ref::<std::io::Error>());
        assert_eq!(
            io.map(|e| e.kind()),
            Some(std::io::ErrorKind::NotFound),
            "{e}"
        );
    }
}
