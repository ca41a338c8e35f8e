//! The start-value resource `resources/start-values.txt`: the start values of every parameter and
//! input, exactly as in `modelDescription.xml` (both are written from one [`Model`]). The binary
//! reads it at `fmi2Instantiate` and `fmi2Reset`, so an FMU re-exported with designed gains
//! starts with those gains whether or not the importer sets the start values itself.
//!
//! Format: one `name = value` line per parameter and input; `#` starts a comment line.

use crate::model::{InvalidValue, Model};
use crate::vars::{Causality, VARIABLES};
use std::path::Path;

/// The file name inside `resources/`.
pub const FILE_NAME: &str = "start-values.txt";

/// Why a start-value file was rejected; names the file and line.
#[derive(Debug, thiserror::Error)]
#[error("{file}{}: {message}", at_line(*.line))]
pub struct StartFileError {
    pub file: String,
    /// 1-based line, 0 for the whole file.
    pub line: usize,
    pub message: String,
    /// The error underneath, if any (reading the file, parsing a number, a rejected value).
    #[source]
    pub source: Option<StartFileCause>,
}

/// What a [`StartFileError`] wraps.
#[derive(Debug, thiserror::Error)]
pub enum StartFileCause {
    #[error(transparent)]
    Io(#[from] std::io::Error),
    #[error(transparent)]
    Number(#[from] std::num::ParseFloatError),
    #[error(transparent)]
    Value(#[from] InvalidValue),
}

/// `:LINE` after the file name, nothing for the whole file (line 0).
fn at_line(line: usize) -> String {
    if line == 0 {
        String::new()
    } else {
        format!(":{line}")
    }
}

/// The file's text for the start values of `m`.
pub fn format(m: &Model) -> String {
    let mut s = String::from(
        "# Start values of the FormationFollower FMU (the same as in modelDescription.xml).\n",
    );
    for v in VARIABLES {
        if let Some(value) = m.get(v.vr) {
            s.push_str(&format!(
                "{} = {}\n",
                v.name,
                crate::description::number(value)
            ));
        }
    }
    s
}

/// Parses `text` (from `file`, for messages) into a [`Model`] at time 0. Every parameter and input
/// must appear exactly once, with a value its rule accepts.
pub fn parse(text: &str, file: &str) -> Result<Model, StartFileError> {
    let err = |line: usize, message: String| StartFileError {
        file: file.to_string(),
        line,
        message,
        source: None,
    };
    let caused = |line: usize, message: String, cause: StartFileCause| StartFileError {
        source: Some(cause),
        ..err(line, message)
    };
    let mut m = Model::default();
    let mut seen = [false; VARIABLES.len()];
    for (i, raw) in text.lines().enumerate() {
        let line = raw.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let (name, value) = line
            .split_once('=')
            .ok_or_else(|| err(i + 1, format!("expected `name = value`, found `{line}`")))?;
        let (name, value) = (name.trim(), value.trim());
        let var = crate::vars::by_name(name)
            .ok_or_else(|| err(i + 1, format!("unknown variable `{name}`")))?;
        if var.causality == Causality::Output {
            return Err(err(
                i + 1,
                format!("`{name}` is an output and has no start value"),
            ));
        }
        if std::mem::replace(&mut seen[var.vr as usize], true) {
            return Err(err(i + 1, format!("`{name}` is given twice")));
        }
        let x: f64 = value.parse().map_err(|e: std::num::ParseFloatError| {
            caused(
                i + 1,
                format!("`{name}`: `{value}` is not a number"),
                e.into(),
            )
        })?;
        m.set(var.vr, x)
            .map_err(|e| caused(i + 1, e.to_string(), e.into()))?;
    }
    let missing: Vec<&str> = VARIABLES
        .iter()
        .filter(|v| v.causality != Causality::Output && !seen[v.vr as usize])
        .map(|v| v.name)
        .collect();
    if !missing.is_empty() {
        return Err(err(
            0,
            format!("missing start values for {}", missing.join(", ")),
        ));
    }
    Ok(m)
}

/// Reads and parses the start-value file in the resource directory `dir`.
pub fn read(dir: &Path) -> Result<Model, StartFileError> {
    let path = dir.join(FILE_NAME);
    let shown = path.display().to_string();
    let text = std::fs::read_to_string(&path).map_err(|e| StartFileError {
        file: shown.clone(),
        line: 0,
        message: format!("cannot read: {e}"),
        source: Some(e.into()),
    })?;
    parse(&text, &shown)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vars::Vr;

    #[test]
    fn round_trips_every_value_exactly() {
        let mut m = Model::default();
        m.set(Vr::K12, 0.1 + 0.2).unwrap();
        m.set(Vr::VMin, 1e-7).unwrap();
        m.set(Vr::Theta, -std::f64::consts::PI).unwrap();
        assert_eq!(parse(&format(&m), "x").unwrap(), m);
    }

    #[test]
    fn errors_name_file_line_and_problem() {
        let good = format(&Model::default());
        let bad = good.replace("v_min = 0.01", "v_min = -0.5");
        let e = parse(&bad, "res/start-values.txt").unwrap_err();
        assert!(e.line > 0);
        assert!(e.to_string().starts_with("res/start-values.txt:"));
        assert!(
            e.message.contains("v_min = -0.5 rejected: must be > 0"),
            "{e}"
        );

        let e = parse(&good.replace("lambda_d = 1.0\n", ""), "f").unwrap_err();
        assert_eq!(e.message, "missing start values for lambda_d");
        let e = parse(&format!("{good}omega = 1\n"), "f").unwrap_err();
        assert!(e.message.contains("is an output"));
        let e = parse(&format!("{good}K[1,1] = 1\n"), "f").unwrap_err();
        assert!(e.message.contains("given twice"));
        let e = parse("K[9,9] = 1", "f").unwrap_err();
        assert_eq!(
            (e.line, e.message.as_str()),
            (1, "unknown variable `K[9,9]`")
        );
        let e = parse(&good.replace("rel_x = 0.0", "rel_x = abc"), "f").unwrap_err();
        assert!(e.message.contains("`abc` is not a number"));
        assert!(matches!(e.source, Some(StartFileCause::Number(_))), "{e:?}");
        let e = parse(&bad, "f").unwrap_err();
        assert!(
            matches!(e.source, Some(StartFileCause::Value(ref v)) if v.name == "v_min"),
            "{e:?}"
        );
        // The whole-file form has no line; a missing file keeps its io error.
        let empty = tempfile::tempdir().unwrap();
        let e = read(empty.path()).unwrap_err();
        assert!(
            e.to_string()
                .ends_with(&format!("{FILE_NAME}: {}", e.message)),
            "{e}"
        );
        assert!(e.message.starts_with("cannot read: "), "{e}");
        assert!(matches!(e.source, Some(StartFileCause::Io(_))), "{e:?}");
    }
}
