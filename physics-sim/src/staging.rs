//! An output folder written all or nothing: a command writes into a temporary folder beside its
//! target and [`Staged::commit`] moves the files into place at the end, removing the files of
//! the same command that the new run did not write (a `--no-plots` re-run leaves no old PNG or
//! report). A command that fails drops its [`Staged`], which removes the temporary folder: the
//! target is left as it was (and is not created).

use crate::error::{SimError, output_error};
use std::path::{Path, PathBuf};

/// The temporary folder of one output folder.
#[derive(Debug)]
pub struct Staged {
    target: PathBuf,
    tmp: PathBuf,
    owned: &'static [&'static str],
    done: bool,
}

/// Whether `name` is one of the files a command owns: an exact name, or `*.ext`.
fn matches(owned: &[&str], name: &str) -> bool {
    owned.iter().any(|p| match p.strip_prefix('*') {
        Some(ext) => name.ends_with(ext),
        None => name == *p,
    })
}

impl Staged {
    /// Stages `target`; `owned` lists the names the command writes there (`"*.png"`: every
    /// PNG), the files a re-run replaces or removes. Nothing else in `target` is touched.
    pub fn new(target: &Path, owned: &'static [&'static str]) -> Result<Staged, SimError> {
        // `--out .` has no file name: stage beside the folder it names.
        let target = if target.file_name().is_none() {
            std::fs::canonicalize(target).map_err(|e| output_error(target, e))?
        } else {
            target.to_path_buf()
        };
        let name = target
            .file_name()
            .map_or("out".into(), |n| n.to_os_string());
        let parent = target
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        std::fs::create_dir_all(parent).map_err(|e| output_error(parent, e))?;
        let mut tmp_name = std::ffi::OsString::from(".");
        tmp_name.push(&name);
        tmp_name.push(format!(".partial-{}", std::process::id()));
        let tmp = parent.join(tmp_name);
        if tmp.exists() {
            std::fs::remove_dir_all(&tmp).map_err(|e| output_error(&tmp, e))?;
        }
        std::fs::create_dir(&tmp).map_err(|e| output_error(&tmp, e))?;
        Ok(Staged {
            target,
            tmp,
            owned,
            done: false,
        })
    }

    /// Where the command writes (the temporary folder).
    pub fn dir(&self) -> &Path {
        &self.tmp
    }

    /// The folder the files end up in.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// `p` (under [`Self::dir`]) as it will be named after the commit.
    pub fn shown(&self, p: &Path) -> PathBuf {
        p.strip_prefix(&self.tmp)
            .map_or_else(|_| p.to_path_buf(), |rel| self.target.join(rel))
    }

    /// Moves the staged files into the target: a new target is the temporary folder renamed;
    /// into an existing one each file is renamed over its old version and the owned files the
    /// run did not write are removed.
    pub fn commit(mut self) -> Result<PathBuf, SimError> {
        let err = |p: &Path, e: std::io::Error| output_error(p, e);
        if !self.target.exists() {
            std::fs::rename(&self.tmp, &self.target).map_err(|e| err(&self.target, e))?;
        } else {
            let mut written = Vec::new();
            for entry in std::fs::read_dir(&self.tmp).map_err(|e| err(&self.tmp, e))? {
                let entry = entry.map_err(|e| err(&self.tmp, e))?;
                let to = self.target.join(entry.file_name());
                if to.is_dir() {
                    std::fs::remove_dir_all(&to).map_err(|e| err(&to, e))?;
                }
                std::fs::rename(entry.path(), &to).map_err(|e| err(&to, e))?;
                written.push(entry.file_name());
            }
            for entry in std::fs::read_dir(&self.target).map_err(|e| err(&self.target, e))? {
                let entry = entry.map_err(|e| err(&self.target, e))?;
                let name = entry.file_name();
                if written.contains(&name) || !matches(self.owned, &name.to_string_lossy()) {
                    continue;
                }
                let p = entry.path();
                let gone = if p.is_dir() {
                    std::fs::remove_dir_all(&p)
                } else {
                    std::fs::remove_file(&p)
                };
                gone.map_err(|e| err(&p, e))?;
            }
            std::fs::remove_dir_all(&self.tmp).map_err(|e| err(&self.tmp, e))?;
        }
        self.done = true;
        Ok(self.target.clone())
    }
}

impl Drop for Staged {
    fn drop(&mut self) {
        if !self.done {
            let _ = std::fs::remove_dir_all(&self.tmp);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_dropped_stage_leaves_nothing_and_a_commit_removes_stale_owned_files() {
        let base = std::env::temp_dir().join(format!("staging-{}", std::process::id()));
        let target = base.join("out");
        let s = Staged::new(&target, &["summary.json", "*.png"]).unwrap();
        std::fs::write(s.dir().join("summary.json"), "{}").unwrap();
        drop(s);
        assert!(!target.exists(), "a failed command creates no folder");
        assert_eq!(std::fs::read_dir(&base).unwrap().count(), 0, "no temp left");

        std::fs::create_dir_all(&target).unwrap();
        for f in ["old.png", "summary.json", "notes.txt"] {
            std::fs::write(target.join(f), "old").unwrap();
        }
        let s = Staged::new(&target, &["summary.json", "*.png"]).unwrap();
        std::fs::write(s.dir().join("summary.json"), "new").unwrap();
        assert_eq!(
            s.shown(&s.dir().join("summary.json")),
            target.join("summary.json")
        );
        s.commit().unwrap();
        let mut left: Vec<String> = std::fs::read_dir(&target)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        left.sort();
        assert_eq!(
            left,
            ["notes.txt", "summary.json"],
            "stale PNG gone, others kept"
        );
        assert_eq!(
            std::fs::read_to_string(target.join("summary.json")).unwrap(),
            "new"
        );
        assert_eq!(std::fs::read_dir(&base).unwrap().count(), 1, "no temp left");
        std::fs::remove_dir_all(&base).unwrap();
    }
}
