//! The FMU state of `fmi2GetFMUstate` and its serialized form.
//!
//! The state is the instance's [`Model`] (parameters, inputs, time) plus whether the v_min guard
//! was already reported and the envelope's [`Monitor`]. The serialized form is position-independent (no pointers, fixed
//! little-endian layout) and versioned, so it can be restored in another instance or process:
//!
//! | bytes | content |
//! |---|---|
//! | 8 | magic `FFSTATE\0` |
//! | 4 | format version, u32 ([`VERSION`]) |
//! | 38 | the GUID of the model description (the variable table it was written with) |
//! | 4 | number n of stored values, u32 |
//! | 8 | time, f64 |
//! | 8 n | the parameters and inputs in value-reference order, f64 |
//! | 1 | flags: bit 0 = guard already reported, bit 1 = entry happened (error inside its set, offset settled), bit 2 = the last step had the certified size |
//! | 4 | `envelope_flags` of the committed steps, i32 (bits of `formation_law::envelope::flag`) |
//!
//! Version 2 added the monitor (bits 1-2 and `envelope_flags`); version 1 states are refused.

use crate::law::envelope::{Monitor, flag};
use crate::model::{InvalidValue, Model};
use crate::vars::{Causality, VARIABLES};

/// The serialized format's version.
pub const VERSION: u32 = 2;
const MAGIC: &[u8; 8] = b"FFSTATE\0";
const GUID_LEN: usize = 38;

/// What one FMU state holds.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Snapshot {
    pub model: Model,
    pub guard_reported: bool,
    pub monitor: Monitor,
}

/// Why a byte string is not a state of this FMU.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DecodeError {
    /// The layout is not this FMU's: magic, version, GUID, length or flags.
    #[error("serialized FMU state rejected: {0}")]
    Layout(String),
    /// A stored value (or the time) breaks its variable's rule.
    #[error("serialized FMU state rejected: {0}")]
    Value(#[from] InvalidValue),
}

fn stored() -> impl Iterator<Item = &'static crate::vars::Variable> {
    VARIABLES
        .iter()
        .filter(|v| v.causality != Causality::Output)
}

/// The size of the serialized form.
pub fn serialized_size() -> usize {
    MAGIC.len() + 4 + GUID_LEN + 4 + 8 + 8 * stored().count() + 1 + 4
}

impl Snapshot {
    /// The serialized form (see the module doc).
    pub fn encode(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(serialized_size());
        out.extend_from_slice(MAGIC);
        out.extend_from_slice(&VERSION.to_le_bytes());
        out.extend_from_slice(crate::description::guid().as_bytes());
        out.extend_from_slice(&(stored().count() as u32).to_le_bytes());
        out.extend_from_slice(&self.model.time.to_le_bytes());
        for v in stored() {
            let value = self.model.get(v.vr).unwrap_or(f64::NAN);
            out.extend_from_slice(&value.to_le_bytes());
        }
        let m = self.monitor;
        out.push(
            u8::from(self.guard_reported)
                | (u8::from(m.entered) << 1)
                | (u8::from(m.last_step_held) << 2),
        );
        out.extend_from_slice(&m.flags.to_le_bytes());
        debug_assert_eq!(out.len(), serialized_size());
        out
    }

    /// Reads a serialized state, checking magic, version, GUID, length and every value's rule.
    pub fn decode(bytes: &[u8]) -> Result<Snapshot, DecodeError> {
        let bad = |m: String| Err(DecodeError::Layout(m));
        if bytes.len() < MAGIC.len() + 4 || &bytes[..MAGIC.len()] != MAGIC {
            return bad("it does not start with the FormationFollower state magic".into());
        }
        let mut r = Reader {
            bytes,
            pos: MAGIC.len(),
        };
        let version = u32::from_le_bytes(r.take::<4>());
        if version != VERSION {
            return bad(format!(
                "format version {version}, this binary reads version {VERSION}"
            ));
        }
        if bytes.len() != serialized_size() {
            return bad(format!(
                "{} bytes, a version {VERSION} state has {}",
                bytes.len(),
                serialized_size()
            ));
        }
        let guid = r.take::<GUID_LEN>();
        if guid != crate::description::guid().as_bytes() {
            return bad(format!(
                "written for GUID {}, this binary is {}",
                String::from_utf8_lossy(&guid),
                crate::description::guid()
            ));
        }
        let n = u32::from_le_bytes(r.take::<4>()) as usize;
        if n != stored().count() {
            return bad(format!("{n} values, expected {}", stored().count()));
        }
        let mut model = Model {
            time: f64::from_le_bytes(r.take::<8>()),
            ..Model::default()
        };
        for v in stored() {
            let value = f64::from_le_bytes(r.take::<8>());
            model.set(v.vr, value)?;
        }
        model.validate()?;
        let flags = r.take::<1>()[0];
        if flags > 7 {
            return bad(format!("unknown flags {flags:#04x}"));
        }
        let envelope_flags = i32::from_le_bytes(r.take::<4>());
        let known = flag::ALL.iter().fold(0, |acc, (b, _)| acc | b);
        if envelope_flags & !known != 0 {
            return bad(format!(
                "envelope_flags {envelope_flags:#x} has bits outside the conditions {known:#x}"
            ));
        }
        Ok(Snapshot {
            model,
            guard_reported: flags & 1 == 1,
            monitor: Monitor {
                flags: envelope_flags,
                entered: flags & 2 == 2,
                last_step_held: flags & 4 == 4,
            },
        })
    }
}

struct Reader<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl Reader<'_> {
    /// The next N bytes; callers check the total length first.
    fn take<const N: usize>(&mut self) -> [u8; N] {
        let mut out = [0u8; N];
        out.copy_from_slice(&self.bytes[self.pos..self.pos + N]);
        self.pos += N;
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vars::Vr;

    fn sample() -> Snapshot {
        let mut model = Model {
            time: 12.34,
            ..Model::default()
        };
        model.set(Vr::K23, 0.125).unwrap();
        model.set(Vr::V, -0.3).unwrap();
        Snapshot {
            model,
            guard_reported: true,
            monitor: Monitor {
                flags: flag::STEP | flag::ERROR,
                entered: true,
                last_step_held: false,
            },
        }
    }

    #[test]
    fn round_trip() {
        let s = sample();
        let bytes = s.encode();
        assert_eq!(bytes.len(), serialized_size());
        assert_eq!(Snapshot::decode(&bytes), Ok(s));
    }

    #[test]
    fn rejects_corruption_with_a_reason() {
        let bytes = sample().encode();
        let reason = |b: &[u8]| Snapshot::decode(b).unwrap_err().to_string();
        assert!(reason(&bytes[..bytes.len() - 1]).contains("bytes"));
        assert!(reason(b"garbage").contains("magic"));
        let mut v1 = bytes.clone();
        v1[8] = 1;
        assert!(reason(&v1).contains("format version 1"));
        let mut unknown_bit = bytes.clone();
        let n = unknown_bit.len();
        unknown_bit[n - 4..].copy_from_slice(&64i32.to_le_bytes());
        assert!(reason(&unknown_bit).contains("envelope_flags 0x40"));
        let mut g = bytes.clone();
        g[13] ^= 1;
        assert!(reason(&g).contains("GUID"));
        // v_min is stored at offset 8+4+38+4+8 + 8*13.
        let mut neg = bytes.clone();
        let at = 8 + 4 + 38 + 4 + 8 + 8 * Vr::VMin as usize;
        neg[at..at + 8].copy_from_slice(&(-1.0f64).to_le_bytes());
        assert!(reason(&neg).contains("v_min = -1 rejected"));
        // A rule violation keeps the InvalidValue as its source, naming the variable.
        match Snapshot::decode(&neg) {
            Err(e @ DecodeError::Value(_)) => {
                let source = std::error::Error::source(&e).expect("the rejected value");
                assert_eq!(source.to_string(), "v_min = -1 rejected: must be > 0");
            }
            other => panic!("expected a rejected value, got {other:?}"),
        }
        let mut nan_t = bytes;
        nan_t[54..62].copy_from_slice(&f64::NAN.to_le_bytes());
        assert!(reason(&nan_t).contains("time"));
    }
}
