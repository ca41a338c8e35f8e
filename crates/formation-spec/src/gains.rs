//! The gains file, read in one place for the designer and the testbench: the `K` of a designer
//! result (`designer design SPEC -o gains.json`) or of any JSON object `{"K": [[...], ...]}`, as
//! rows of u = K e (9).

use crate::error::SpecError;
use crate::gain::Gain;
use std::path::Path;

/// Reads `K` from a gains file; errors name the file and the key.
pub fn read_gains(path: &Path) -> Result<Gain, SpecError> {
    read_gains_file(path).map(|(k, _)| k)
}

/// Reads a gains file once: its `K` and the whole JSON document (a designer result's bounds,
/// for the FMU's documentation).
pub fn read_gains_file(path: &Path) -> Result<(Gain, serde_json::Value), SpecError> {
    let text = crate::input::read_input(path, "gains")?;
    gains_and_json(&text, &path.display().to_string())
}

/// `K` from the text of a gains file; `origin` names it in errors. K must have at least one row,
/// all rows of the same non-zero length (its shape against a spec is checked by `certify`).
pub fn gains_from_json(text: &str, origin: &str) -> Result<Gain, SpecError> {
    gains_and_json(text, origin).map(|(k, _)| k)
}

fn gains_and_json(text: &str, origin: &str) -> Result<(Gain, serde_json::Value), SpecError> {
    let v: serde_json::Value = serde_json::from_str(text).map_err(|source| SpecError::Json {
        origin: origin.to_string(),
        source,
    })?;
    let bad = |value: String, reason: String| {
        SpecError::Invalid(crate::check::Invalid {
            origin: origin.to_string(),
            key: "K".to_string(),
            value,
            reason,
        })
    };
    let Some(k) = v.get("K") else {
        return Err(bad(
            "(absent)".to_string(),
            "no key `K` (the gain matrix as rows): a designer result or {\"K\": [[...], ...]}"
                .to_string(),
        ));
    };
    let short = || {
        let t = k.to_string();
        if t.chars().count() > 80 {
            format!("{}...", t.chars().take(77).collect::<String>())
        } else {
            t
        }
    };
    let rows: Vec<Vec<f64>> = serde_json::from_value(k.clone())
        .map_err(|e| bad(short(), format!("must be an array of rows of numbers: {e}")))?;
    if rows.is_empty()
        || rows
            .iter()
            .any(|r| r.len() != rows[0].len() || r.is_empty())
    {
        return Err(bad(
            short(),
            "must have at least one row, all rows of the same non-zero length".to_string(),
        ));
    }
    // Every entry inside the documented range of a gain (crate::ranges::GAIN_ENTRY).
    let k = crate::check::Checker::<SpecError>::new(origin).gain(
        "K",
        &rows,
        &crate::ranges::GAIN_ENTRY,
    )?;
    Ok((k, v))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_k_and_names_the_file_and_key() {
        let k = gains_from_json(
            r#"{"method": "theorem2", "K": [[1, 2], [3, 4.5]]}"#,
            "g.json",
        )
        .unwrap();
        assert_eq!(k.rows(), vec![vec![1.0, 2.0], vec![3.0, 4.5]]);
        for (text, parts) in [
            (
                r#"{"gains": 1}"#,
                &["g.json", "`K` = (absent)", "no key `K`"][..],
            ),
            (
                r#"{"K": [[1, 2], [3]]}"#,
                &["g.json", "`K` = [[1,2],[3]]", "same non-zero length"],
            ),
            (r#"{"K": [["a"]]}"#, &["g.json", "`K`", "rows of numbers"]),
            (r#"{"K": []}"#, &["`K` = []", "at least one row"]),
            ("{", &["g.json", "not valid JSON"]),
            (
                r#"{"K": [[1, 2], [3, 1e300]]}"#,
                &["g.json", "`K[1][1]` = 1e300", "[-1e6, 1e6]"],
            ),
        ] {
            let msg = gains_from_json(text, "g.json").unwrap_err().to_string();
            for p in parts {
                assert!(msg.contains(p), "`{msg}` should contain `{p}`");
            }
        }
    }
}
