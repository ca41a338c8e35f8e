//! Every CSV the testbench writes or reads, through the `csv` crate with serde: the header is
//! the row type's field names, fields holding a comma, a quote or a newline are quoted, and
//! numbers keep their shortest round-trip text (the `serialize_with` helpers below), so a file
//! read back and written again gives the same bytes. An empty field is a missing value (`None`).

use crate::error::{SimError, output_error};
use serde::de::DeserializeOwned;
use serde::{Serialize, Serializer};
use std::path::Path;

/// The header of row type `T`: its serialized field names, in order (from a default row).
pub fn header<T: Serialize + Default>() -> Vec<String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    // A default row of plain fields always serializes; the header is its first record.
    let _ = w.serialize(T::default());
    let bytes = w.into_inner().unwrap_or_default();
    let mut r = csv::ReaderBuilder::new()
        .has_headers(false)
        .from_reader(bytes.as_slice());
    r.records()
        .next()
        .and_then(Result::ok)
        .map(|h| h.iter().map(str::to_string).collect())
        .unwrap_or_default()
}

/// A CSV writer of `T` rows on `out`, the header already written (so an empty table still has
/// one); `path` names the file in errors.
pub struct Table<T, W: std::io::Write> {
    w: csv::Writer<W>,
    path: String,
    _row: std::marker::PhantomData<fn(T)>,
}

impl<T: Serialize + Default, W: std::io::Write> Table<T, W> {
    pub fn new(out: W, path: &Path) -> Result<Self, SimError> {
        let mut w = csv::WriterBuilder::new()
            .has_headers(false)
            .from_writer(out);
        w.write_record(header::<T>())
            .map_err(|e| output_error(path, e))?;
        Ok(Table {
            w,
            path: path.display().to_string(),
            _row: std::marker::PhantomData,
        })
    }

    /// Writes one row: a `T`, or a type with `T`'s fields that borrows (e.g. `T<'a>`).
    pub fn row(&mut self, row: &impl Serialize) -> Result<(), SimError> {
        self.w.serialize(row).map_err(|e| SimError::Output {
            path: self.path.clone(),
            message: e.to_string(),
        })
    }

    /// Flushes and returns the underlying writer.
    pub fn finish(self) -> Result<W, SimError> {
        let path = self.path;
        self.w.into_inner().map_err(|e| SimError::Output {
            path,
            message: e.error().to_string(),
        })
    }
}

/// The whole table as text (header, then `rows`).
pub fn to_text<T: Serialize + Default>(rows: &[T]) -> Result<String, SimError> {
    let mut t = Table::<T, _>::new(Vec::new(), Path::new("(memory)"))?;
    for r in rows {
        t.row(r)?;
    }
    Ok(String::from_utf8_lossy(&t.finish()?).into_owned())
}

/// Writes the table to `path`.
pub fn write_file<T: Serialize + Default>(path: &Path, rows: &[T]) -> Result<(), SimError> {
    std::fs::write(path, to_text(rows)?).map_err(|e| output_error(path, e))
}

/// Reads CSV text whose header must be `T`'s; returns each row with its line number. Errors
/// name `file`, the line, the column and the value.
pub fn from_text<T: Serialize + Default + DeserializeOwned>(
    text: &str,
    file: &str,
) -> Result<Vec<(u64, T)>, SimError> {
    let invalid = |key: String, value: String, reason: String| SimError::Invalid {
        file: file.to_string(),
        key,
        value,
        reason,
    };
    let expected = header::<T>();
    let mut r = csv::ReaderBuilder::new()
        .has_headers(false)
        .from_reader(text.as_bytes());
    let mut records = r.records();
    let head = match records.next() {
        Some(Ok(h)) => h,
        Some(Err(e)) => return Err(invalid("line 1".into(), String::new(), e.to_string())),
        None => csv::StringRecord::new(),
    };
    if head.iter().ne(expected.iter().map(String::as_str)) {
        return Err(invalid(
            "line 1".into(),
            format!("\"{}\"", head.iter().collect::<Vec<_>>().join(",")),
            format!("expected the header {}", expected.join(",")),
        ));
    }
    let head = csv::StringRecord::from(expected.clone());
    let mut rows = Vec::new();
    for rec in records {
        let rec = rec.map_err(|e| {
            let line = e.position().map_or(0, |p| p.line());
            invalid(format!("line {line}"), String::new(), e.to_string())
        })?;
        let line = rec.position().map_or(0, |p| p.line());
        let row = rec.deserialize::<T>(Some(&head)).map_err(|e| {
            let at = format!("line {line}");
            match e.kind() {
                csv::ErrorKind::Deserialize { err, .. } => {
                    let i = err.field().map_or(0, |i| i as usize);
                    invalid(
                        format!("{at}, column {}", expected.get(i).map_or("?", |s| s)),
                        format!("\"{}\"", rec.get(i).unwrap_or("")),
                        err.kind().to_string(),
                    )
                }
                csv::ErrorKind::UnequalLengths { len, .. } => invalid(
                    at,
                    format!("{len} fields"),
                    format!("expected {} fields", expected.len()),
                ),
                _ => invalid(at, String::new(), e.to_string()),
            }
        })?;
        rows.push((line, row));
    }
    Ok(rows)
}

/// Rust's shortest round-trip form (`{:?}`: `1.0`, `1e-7`), the sweep files' number format.
pub fn debug<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
    s.collect_str(&format_args!("{v:?}"))
}

/// [`debug`], or an empty field for `None`.
pub fn debug_opt<S: Serializer>(v: &Option<f64>, s: S) -> Result<S::Ok, S::Error> {
    match v {
        Some(v) => debug(v, s),
        None => s.serialize_none(),
    }
}

/// The trajectory's number format: plain for 1e-4 <= |v| < 1e15 (and 0), scientific otherwise,
/// each the shortest text that reads back to the same f64.
pub fn short<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
    let a = v.abs();
    if *v == 0.0 || !v.is_finite() || (1e-4..1e15).contains(&a) {
        s.collect_str(v)
    } else {
        s.collect_str(&format_args!("{v:e}"))
    }
}

/// A `bool` as `1` / `0`.
pub fn bit<S: Serializer>(v: &bool, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_u8(*v as u8)
}
