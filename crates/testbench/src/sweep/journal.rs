//! The sweep's journal: what survives a killed `testbench sweep`.
//!
//! The final `sweep.csv` / `sweep.json` are staged and moved into place all or nothing
//! ([`crate::staging`]); the journal is the one file written as the sweep goes. It lives beside
//! the output folder, where the staging folder does, as `.NAME.journal` (`--out sweep/x`:
//! `sweep/.x.journal`), so a shard has its own. Line 1 is a header with the sweep's
//! [`SweepMeta`] (a resumed sweep must be the same sweep: scenario, its content hash, FMU hash,
//! plant, controller, plan); every further line is one finished run, appended with a single
//! write as soon as the run finishes. Numbers are written as text in Rust's shortest round-trip
//! form, so a record read back is bit for bit the run that wrote it.
//!
//! A line counts only when it ends with a newline and parses: a kill mid-write leaves a torn
//! tail without one, which [`Journal::resume`] cuts off (the run is redone, never merged). A
//! complete line that does not parse is not a kill's doing: it is refused, naming the line.
//! The journal is removed once the sweep's folder is committed.

use super::error::{SweepError, invalid};
use super::exact;
use super::output::SweepMeta;
use super::record::{FollowerRecord, RunRecord};
use formation_sim::error::output_error;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// The header's tag: which program and format wrote the journal.
const FORMAT: &str = "testbench sweep journal 1";

/// The journal of the sweep whose output folder is `out`.
pub fn path_for(out: &Path) -> PathBuf {
    // `--out .` has no file name: the journal of the folder it names.
    let out = if out.file_name().is_none() {
        std::fs::canonicalize(out).unwrap_or_else(|_| out.to_path_buf())
    } else {
        out.to_path_buf()
    };
    let name = out
        .file_name()
        .map_or("out".into(), |n| n.to_string_lossy().into_owned());
    let parent = out
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    parent.join(format!(".{name}.journal"))
}

#[derive(Debug, Serialize, Deserialize)]
struct Header {
    journal: String,
    meta: SweepMeta,
}

/// One run as a journal line: [`RunRecord`] with its numbers as exact text.
#[derive(Debug, Serialize, Deserialize)]
struct Line {
    index: usize,
    seed: u64,
    collisions: usize,
    #[serde(with = "exact::opt")]
    min_distance: Option<f64>,
    followers: Vec<FollowerRecord>,
}

impl From<&RunRecord> for Line {
    fn from(r: &RunRecord) -> Line {
        Line {
            index: r.index,
            seed: r.seed,
            collisions: r.collisions,
            min_distance: r.min_distance,
            followers: r.followers.clone(),
        }
    }
}

impl From<Line> for RunRecord {
    fn from(l: Line) -> RunRecord {
        RunRecord {
            index: l.index,
            seed: l.seed,
            collisions: l.collisions,
            min_distance: l.min_distance,
            followers: l.followers,
        }
    }
}

/// An open journal, appended to by the sweep's worker threads.
#[derive(Debug)]
pub struct Journal {
    path: PathBuf,
    file: Mutex<std::fs::File>,
}

/// What [`Journal::resume`] found.
#[derive(Debug)]
pub struct Resumed {
    pub journal: Journal,
    /// The runs already recorded, by index.
    pub done: BTreeMap<usize, RunRecord>,
    /// Bytes of a torn last line that were cut off (0: none).
    pub torn_bytes: usize,
}

impl Journal {
    /// A new journal for `meta` at `path` (an old one there is replaced).
    pub fn create(path: &Path, meta: &SweepMeta) -> Result<Journal, SweepError> {
        let header = Header {
            journal: FORMAT.into(),
            meta: meta.clone(),
        };
        let text = serde_json::to_string(&header).map_err(|e| output_error(path, e))? + "\n";
        // The output folder's parents, which staging would create at the end anyway.
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|e| output_error(dir, e))?;
        }
        std::fs::write(path, text).map_err(|e| output_error(path, e))?;
        Self::open_append(path)
    }

    fn open_append(path: &Path) -> Result<Journal, SweepError> {
        let file = std::fs::OpenOptions::new()
            .append(true)
            .open(path)
            .map_err(|e| output_error(path, e))?;
        Ok(Journal {
            path: path.to_path_buf(),
            file: Mutex::new(file),
        })
    }

    /// Opens the journal at `path` to go on with the sweep `meta`: its complete runs, a torn
    /// last line cut off. No journal (or a torn header) is a fresh start. A journal of another
    /// sweep, a complete line that does not parse, a run twice or a run outside `indices` is
    /// refused with the journal's name, line and key.
    pub fn resume(path: &Path, meta: &SweepMeta, indices: &[usize]) -> Result<Resumed, SweepError> {
        let bytes = match std::fs::read(path) {
            Ok(b) => b,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Vec::new(),
            Err(e) => return Err(output_error(path, e).into()),
        };
        let file = path.display().to_string();
        let complete = bytes.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
        let torn_bytes = bytes.len() - complete;
        let mut lines = bytes[..complete].split(|&b| b == b'\n');
        let Some(head) = lines.next().filter(|h| !h.is_empty()) else {
            return Ok(Resumed {
                journal: Self::create(path, meta)?,
                done: BTreeMap::new(),
                torn_bytes,
            });
        };
        let header: Header = serde_json::from_slice(head)
            .map_err(|e| invalid(&file, "line 1", "(header)", format!("not a journal: {e}")))?;
        if header.journal != FORMAT {
            return Err(invalid(
                &file,
                "journal",
                format!("\"{}\"", header.journal),
                format!("expected \"{FORMAT}\""),
            ));
        }
        check_same_sweep(&file, &header.meta, meta)?;
        let mut done = BTreeMap::new();
        for (n, line) in lines.enumerate().filter(|(_, l)| !l.is_empty()) {
            let at = format!("line {}", n + 2);
            let l: Line = serde_json::from_slice(line)
                .map_err(|e| invalid(&file, &at, "(run)", format!("a corrupt record: {e}")))?;
            if indices.binary_search(&l.index).is_err() {
                return Err(invalid(&file, at, l.index, "not a run of this sweep"));
            }
            if l.seed != meta.plan.seed(l.index) {
                return Err(invalid(
                    &file,
                    at,
                    l.seed,
                    format!("run {} has seed {}", l.index, meta.plan.seed(l.index)),
                ));
            }
            if done.insert(l.index, RunRecord::from(l)).is_some() {
                return Err(invalid(&file, at, "(run)", "a run recorded twice"));
            }
        }
        if torn_bytes > 0 {
            let f = std::fs::OpenOptions::new()
                .write(true)
                .open(path)
                .map_err(|e| output_error(path, e))?;
            f.set_len(complete as u64)
                .map_err(|e| output_error(path, e))?;
        }
        Ok(Resumed {
            journal: Self::open_append(path)?,
            done,
            torn_bytes,
        })
    }

    /// Appends one finished run: one write of the whole line, under the lock, so lines never
    /// interleave and a kill can only tear the last one.
    pub fn append(&self, r: &RunRecord) -> Result<(), SweepError> {
        let text =
            serde_json::to_string(&Line::from(r)).map_err(|e| output_error(&self.path, e))?;
        let mut f = self
            .file
            .lock()
            .map_err(|_| output_error(&self.path, "a journal writer panicked"))?;
        f.write_all((text + "\n").as_bytes())
            .and_then(|()| f.flush())
            .map_err(|e| output_error(&self.path, e).into())
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Removes the journal (once its sweep is committed).
    pub fn remove(self) -> Result<(), SweepError> {
        std::fs::remove_file(&self.path).map_err(|e| output_error(&self.path, e).into())
    }
}

/// The journal's sweep must be this one, key by key (the first differing key is named); the
/// scenario's path as typed (`file`) may differ, a resume from another folder is the same sweep.
fn check_same_sweep(file: &str, was: &SweepMeta, now: &SweepMeta) -> Result<(), SweepError> {
    let as_map = |m: &SweepMeta| match serde_json::to_value(m) {
        Ok(serde_json::Value::Object(o)) => o,
        _ => serde_json::Map::new(),
    };
    let (a, b) = (as_map(was), as_map(now));
    for (key, v) in b.iter().filter(|(k, _)| k.as_str() != "file") {
        let old = a.get(key).unwrap_or(&serde_json::Value::Null);
        if old != v {
            return Err(invalid(
                file,
                key.as_str(),
                old,
                format!(
                    "this sweep has {v}: the journal is of another sweep (remove it or \
                     run without --resume)"
                ),
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn journal_path_is_beside_the_output_folder() {
        assert_eq!(
            path_for(Path::new("sweep/x")),
            Path::new("sweep/.x.journal")
        );
        assert_eq!(path_for(Path::new("x")), Path::new("./.x.journal"));
    }

    #[test]
    fn numbers_come_back_bit_for_bit() {
        let r = RunRecord {
            index: 3,
            seed: 5,
            collisions: 1,
            min_distance: Some(0.1 + 0.2),
            followers: vec![FollowerRecord {
                name: "a,\"b\"\n".into(),
                e_p_ss: Some(1.1215660152820571e-3),
                e_v_ss: Some(f64::MIN_POSITIVE / 3.0),
                bound: None,
                holds: Some(false),
                saturated_fraction: f64::INFINITY,
            }],
        };
        let text = serde_json::to_string(&Line::from(&r)).unwrap();
        let back: RunRecord = serde_json::from_str::<Line>(&text).unwrap().into();
        assert_eq!(back, r);
        let a = r.followers[0].e_v_ss.unwrap().to_bits();
        assert_eq!(back.followers[0].e_v_ss.unwrap().to_bits(), a, "subnormal");
    }
}
