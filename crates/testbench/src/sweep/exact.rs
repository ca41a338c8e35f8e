//! Numbers as exact text: f64 in Rust's shortest round-trip form (`{:?}`, `NaN` and `inf`
//! included), so a record written to the journal or sweep.csv reads back bit for bit. Serde
//! `with` modules for `f64` (this one) and `Option<f64>` ([`opt`]).

use serde::{Deserialize, Deserializer, Serializer, de::Error};

pub fn serialize<S: Serializer>(x: &f64, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(&format!("{x:?}"))
}

pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    let t = String::deserialize(d)?;
    t.parse()
        .map_err(|_| D::Error::custom(format!("`{t}` is not a number")))
}

/// `Option<f64>` the same way (None as null).
pub mod opt {
    use serde::{Deserialize, Deserializer, Serializer, de::Error};

    pub fn serialize<S: Serializer>(x: &Option<f64>, s: S) -> Result<S::Ok, S::Error> {
        match x {
            Some(x) => s.serialize_some(&format!("{x:?}")),
            None => s.serialize_none(),
        }
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<f64>, D::Error> {
        match Option::<String>::deserialize(d)? {
            None => Ok(None),
            Some(t) => t
                .parse()
                .map(Some)
                .map_err(|_| D::Error::custom(format!("`{t}` is not a number"))),
        }
    }
}
