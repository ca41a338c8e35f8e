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
            context: String::new(),
            source: Some(e.into()),
        })
    }

    /// Flushes and returns the underlying writer.
    pub fn finish(self) -> Result<W, SimError> {
        let path = self.path;
        self.w.into_inner().map_err(|e| SimError::Output {
            path,
            context: String::new(),
            source: Some(e.into_error().into()),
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

/// Rust's shortest round-trip form (`{:?}`: `1.0`, `1e-7`), the sweep files' number format; to a
/// serializer that is not human-readable (the sweeps' Parquet columns) the number itself.
pub fn debug<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
    if !s.is_human_readable() {
        return s.serialize_f64(*v);
    }
    s.collect_str(&format_args!("{v:?}"))
}

/// [`debug`], or an empty field for `None`; to a serializer that is not human-readable an
/// optional number (so a Parquet column knows the field is optional even where every row has it).
pub fn debug_opt<S: Serializer>(v: &Option<f64>, s: S) -> Result<S::Ok, S::Error> {
    match v {
        Some(v) if !s.is_human_readable() => s.serialize_some(v),
        Some(v) => debug(v, s),
        None => s.serialize_none(),
    }
}

/// The trajectory's number format as a serde field: plain for 1e-4 <= |v| < 1e15 (and 0),
/// scientific otherwise, each the shortest text that reads back to the same f64 ([`push_short`]'s
/// text: one definition for the trajectory's fast path and the other CSVs); to a serializer that
/// is not human-readable the number itself.
pub fn short<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
    if !s.is_human_readable() {
        return s.serialize_f64(*v);
    }
    let mut text = Vec::with_capacity(32);
    push_short(&mut text, *v);
    s.serialize_str(std::str::from_utf8(&text).map_err(serde::ser::Error::custom)?)
}

/// A `bool` as `1` / `0`.
pub fn bit<S: Serializer>(v: &bool, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_u8(*v as u8)
}

/// The trajectory's number format of `v` appended to `out`, without `fmt` and without
/// allocating: the digits are ryu's shortest round-trip digits (the same as the standard
/// library's, which picks the shortest string that reads back to `v` and, among those, the
/// closest), laid out as `{}` (plain, for 1e-4 <= |v| < 1e15 and 0) or `{:e}` (scientific,
/// otherwise) lays them out. `trajectory.csv` writes ~26 numbers per robot and control step: this
/// is most of its cost. Byte-identical to the standard library's `{}` / `{:e}` (tests below).
pub fn push_short(out: &mut Vec<u8>, v: f64) {
    use std::io::Write as _;
    let plain = (1e-4..1e15).contains(&v.abs());
    if v == 0.0 || !v.is_finite() {
        // "0", "-0", "NaN", "inf", "-inf": Display's text (rare in a run; fmt is fine here).
        let _ = write!(out, "{v}");
        return;
    }
    let mut buf = ryu::Buffer::new();
    let (neg, digits, point) = decimal_digits(buf.format_finite(v).as_bytes());
    let digits = &digits.0[..digits.1];
    let n = digits.len() as i32;
    if may_tie(v, point - 1 - n) {
        // v lies exactly halfway between two n-digit decimals: ryu and the standard library
        // break that tie differently (e.g. 1e15 + 0.25), so the standard library decides.
        let _ = if plain {
            write!(out, "{v}")
        } else {
            write!(out, "{v:e}")
        };
        return;
    }
    if neg {
        out.push(b'-');
    }
    if plain {
        // Plain: value = 0.d1 d2 ... dn x 10^point.
        if point <= 0 {
            out.extend_from_slice(b"0.");
            out.extend(std::iter::repeat_n(b'0', (-point) as usize));
            out.extend_from_slice(digits);
        } else if point >= n {
            out.extend_from_slice(digits);
            out.extend(std::iter::repeat_n(b'0', (point - n) as usize));
        } else {
            let (int, frac) = digits.split_at(point as usize);
            out.extend_from_slice(int);
            out.push(b'.');
            out.extend_from_slice(frac);
        }
    } else {
        // Scientific: d1[.d2...dn]e(point - 1), no '+' and no leading zeros in the exponent.
        out.push(digits[0]);
        if n > 1 {
            out.push(b'.');
            out.extend_from_slice(&digits[1..]);
        }
        out.push(b'e');
        let e = point - 1;
        if e < 0 {
            out.push(b'-');
        }
        // |e| <= 324 for an f64: at most three digits.
        let e = e.unsigned_abs();
        if e >= 100 {
            out.push(b'0' + (e / 100) as u8);
        }
        if e >= 10 {
            out.push(b'0' + (e / 10 % 10) as u8);
        }
        out.push(b'0' + (e % 10) as u8);
    }
}

/// Whether the finite, non-zero `v` can lie exactly halfway between two decimals whose last
/// digit has the place value 10^`place`. With v = m 2^e, m odd: for e < 0 the exact decimal
/// expansion of v ends at the place 10^e with the digit 5, so a tie needs e == place; an
/// integer (e >= 0) is left to the standard library whatever its digits (rare in a run).
fn may_tie(v: f64, place: i32) -> bool {
    let bits = v.to_bits();
    let (biased, frac) = ((bits >> 52) & 0x7ff, bits & ((1 << 52) - 1));
    let (m, e) = if biased == 0 {
        (frac, -1074)
    } else {
        (frac | (1 << 52), biased as i32 - 1075)
    };
    let e = e + m.trailing_zeros() as i32;
    e >= 0 || e == place
}

/// A non-zero decimal's sign, significant digits (no leading or trailing zeros) and the
/// position p of the decimal point, value = 0.d1 d2 ... dn x 10^p, read from ryu's text
/// (`1.5e-7`, `0.0001`, `123.0`, `-1e16`: whichever layout ryu picked).
fn decimal_digits(s: &[u8]) -> (bool, ([u8; 32], usize), i32) {
    let (neg, s) = match s.split_first() {
        Some((b'-', rest)) => (true, rest),
        _ => (false, s),
    };
    let (mant, exp) = match s.iter().position(|&c| c == b'e') {
        Some(i) => (&s[..i], &s[i + 1..]),
        None => (s, &b""[..]),
    };
    let (exp_neg, exp) = match exp.split_first() {
        Some((b'-', rest)) => (true, rest),
        _ => (false, exp),
    };
    let e = exp
        .iter()
        .fold(0_i32, |acc, &c| 10 * acc + i32::from(c - b'0'));
    let mut point = if exp_neg { -e } else { e };
    let (mut digits, mut n, mut int_part) = ([0_u8; 32], 0, true);
    for &c in mant {
        if c == b'.' {
            int_part = false;
        } else if n == 0 && c == b'0' {
            // A leading zero: the point moves left past the zeros after it.
            point -= i32::from(!int_part);
        } else {
            point += i32::from(int_part);
            digits[n] = c;
            n += 1;
        }
    }
    while n > 1 && digits[n - 1] == b'0' {
        n -= 1;
    }
    (neg, (digits, n), point)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    #[derive(Serialize)]
    struct One(#[serde(serialize_with = "short")] f64);

    /// The format by the standard library's formatting: `{}` for 1e-4 <= |v| < 1e15 (and 0,
    /// NaN, inf), `{:e}` otherwise.
    fn std_short(v: f64) -> String {
        if v == 0.0 || !v.is_finite() || (1e-4..1e15).contains(&v.abs()) {
            format!("{v}")
        } else {
            format!("{v:e}")
        }
    }

    /// push_short, and `short` through the csv crate, against the standard library's text on
    /// every value of `values`.
    fn check(values: &[f64]) {
        let mut w = csv::Writer::from_writer(Vec::new());
        for &v in values {
            w.serialize(One(v)).unwrap();
        }
        let through_serde = String::from_utf8(w.into_inner().unwrap()).unwrap();
        let mut fast = Vec::new();
        for &v in values {
            push_short(&mut fast, v);
            fast.push(b'\n');
        }
        let fast = String::from_utf8(fast).unwrap();
        assert_eq!(fast.lines().count(), values.len());
        assert_eq!(through_serde.lines().count(), values.len());
        for ((f, s), v) in fast.lines().zip(through_serde.lines()).zip(values) {
            let reference = std_short(*v);
            assert_eq!(f, reference, "push_short {v:e} (bits {:#x})", v.to_bits());
            assert_eq!(s, reference, "short {v:e} (bits {:#x})", v.to_bits());
        }
    }

    #[test]
    fn short_matches_std_on_edge_values() {
        let mut v = vec![
            0.0,
            -0.0,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::MIN_POSITIVE,
            -f64::MIN_POSITIVE,
            5e-324,
            -5e-324,
            f64::MAX,
            f64::MIN,
            f64::EPSILON,
            0.1,
            0.2,
            0.3,
            1.0 / 3.0,
            6.938893903907228e-18,
            0.00015299392910697596,
        ];
        // The two switches between plain and scientific, and their neighbours.
        for b in [1e-4_f64, 1e15] {
            for x in [b, -b] {
                let bits = x.to_bits();
                v.extend((bits - 3..=bits + 3).map(f64::from_bits));
            }
        }
        // Powers of ten and integers (plain text without a point, trailing zeros).
        v.extend((-324..=308).map(|k| format!("1e{k}").parse::<f64>().unwrap()));
        v.extend((-1000..=1000).map(f64::from));
        v.extend((0..60).map(|k| 2f64.powi(k)));
        check(&v);
    }

    #[test]
    fn short_matches_std_on_random_values() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
        // Uniform bit patterns (every exponent, subnormals, NaNs) ...
        let mut v: Vec<f64> = (0..400_000).map(|_| f64::from_bits(rng.random())).collect();
        // ... and a trajectory's magnitudes: random digits times 10^k, k in -25..20.
        v.extend((0..400_000).map(|_| {
            let m: f64 = rng.random_range(-1.0..1.0);
            m * 10f64.powi(rng.random_range(-25..20))
        }));
        // Exact ties between two 17- or 16-digit decimals (m 2^-j with few fraction bits
        // above 1e14, where ryu and the standard library break ties differently).
        v.extend((0..200_000).map(|_| {
            let int: u64 = rng.random_range(100_000_000_000_000..100_000_000_000_000_000);
            let (j, frac) = (rng.random_range(1..5_i32), rng.random_range(0..16_u32));
            (int as f64 + f64::from(frac) / 2f64.powi(j)) * [1.0, -1.0][(frac % 2) as usize]
        }));
        check(&v);
    }
}
