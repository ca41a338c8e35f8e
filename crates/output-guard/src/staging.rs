//! An output folder written all or nothing. A new folder is staged as `.NAME.partial-PID-N` in
//! its parent and renamed into place at the end. An existing folder is staged inside itself
//! (so a folder that is a mount point, such as a container volume, is never renamed across file
//! systems) and each staged file is renamed over its old version; the files the command owns
//! (an exact name or `*.ext`) that this run did not write are removed, so a re-run with fewer
//! outputs leaves no stale one. Nothing else in the folder is touched.

use crate::stale::{clean_stale, partial_name};
use crate::{GuardError, check_folder, live, rule::parent_of};
use std::path::{Path, PathBuf};

/// The staging folder of one output folder.
#[derive(Debug)]
pub struct Staging {
    target: PathBuf,
    tmp: PathBuf,
    owned: Vec<String>,
    id: u64,
}

/// Whether `name` is one of the files a command owns: an exact name, or `*.ext`.
fn owned_by(owned: &[String], name: &str) -> bool {
    owned.iter().any(|p| match p.strip_prefix('*') {
        Some(ext) => name.ends_with(ext),
        None => name == p,
    })
}

impl Staging {
    /// Checks `target` by the output-path rule ([`check_folder`]), removes the stale staging
    /// folders of it, and creates a new one. `owned` lists the names the command writes there
    /// (`"*.png"`: every PNG), the ones a re-run replaces or removes.
    pub fn new(target: impl AsRef<Path>, owned: &[&str]) -> Result<Staging, GuardError> {
        let target = target.as_ref();
        check_folder(target)?;
        // `--out .` or `--out x/..` has no file name of its own: use the folder it names.
        let target = if target.file_name().is_none() || target.ends_with("..") {
            std::fs::canonicalize(target).map_err(|e| GuardError::io(target, "resolve", e))?
        } else {
            target.to_path_buf()
        };
        let name = target.file_name().unwrap_or_default().to_os_string();
        let parent = parent_of(&target);
        let home = if target.is_dir() {
            clean_stale(&target, &name);
            target.clone()
        } else {
            std::fs::create_dir_all(&parent)
                .map_err(|e| GuardError::io(&parent, "create the folder", e))?;
            parent
        };
        clean_stale(&parent_of(&target), &name);
        let tmp = home.join(partial_name(&name));
        let (id, ()) = live::register(tmp.clone(), |p| std::fs::create_dir(p))
            .map_err(|e| GuardError::io(&tmp, "create the staging folder", e))?;
        Ok(Staging {
            target,
            tmp,
            owned: owned.iter().map(|s| s.to_string()).collect(),
            id,
        })
    }

    /// Where the command writes (the staging folder).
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

    /// Moves the staged files into place (see the [module docs](self)); returns the folder.
    pub fn commit(mut self) -> Result<PathBuf, GuardError> {
        let mut live = live::lock();
        if self.tmp.parent() != Some(self.target.as_path()) {
            check_folder(&self.target)?;
            if std::fs::symlink_metadata(&self.target).is_ok() {
                // Made by someone else while this run worked: merge into it after all.
                self.merge_into_target()?;
            } else {
                std::fs::rename(&self.tmp, &self.target)
                    .map_err(|e| GuardError::io(&self.target, "rename the staging folder", e))?;
            }
        } else {
            self.merge_into_target()?;
        }
        live::unregister(&mut live, self.id);
        self.id = u64::MAX;
        Ok(self.target.clone())
    }

    /// Renames each staged entry over its namesake in the target, removes the owned files not
    /// written, then the (empty) staging folder.
    fn merge_into_target(&self) -> Result<(), GuardError> {
        let read = |d: &Path| std::fs::read_dir(d).map_err(|e| GuardError::io(d, "list", e));
        let mut written = Vec::new();
        for entry in read(&self.tmp)? {
            let entry = entry.map_err(|e| GuardError::io(&self.tmp, "list", e))?;
            let to = self.target.join(entry.file_name());
            if std::fs::symlink_metadata(&to).is_ok_and(|m| m.is_dir()) {
                std::fs::remove_dir_all(&to)
                    .map_err(|e| GuardError::io(&to, "replace the folder", e))?;
            }
            std::fs::rename(entry.path(), &to)
                .map_err(|e| GuardError::io(&to, "rename into place", e))?;
            written.push(entry.file_name());
        }
        let tmp_name = self.tmp.file_name().unwrap_or_default();
        for entry in read(&self.target)? {
            let entry = entry.map_err(|e| GuardError::io(&self.target, "list", e))?;
            let name = entry.file_name();
            if name == tmp_name
                || written.contains(&name)
                || !owned_by(&self.owned, &name.to_string_lossy())
            {
                continue;
            }
            let p = entry.path();
            let gone = if std::fs::symlink_metadata(&p).is_ok_and(|m| m.is_dir()) {
                std::fs::remove_dir_all(&p)
            } else {
                std::fs::remove_file(&p)
            };
            gone.map_err(|e| GuardError::io(&p, "remove the stale output", e))?;
        }
        std::fs::remove_dir_all(&self.tmp)
            .map_err(|e| GuardError::io(&self.tmp, "remove the staging folder", e))
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        if self.id != u64::MAX {
            let mut live = live::lock();
            live::remove(&self.tmp);
            live::unregister(&mut live, self.id);
        }
    }
}

/// A scratch folder beside an output (`.NAME.partial-PID-N` in `beside`'s folder, NAME its file
/// name), for files a command builds on the way and does not keep; removed when dropped and by
/// SIGINT / SIGTERM, and as a stale partial by a later run.
#[derive(Debug)]
pub struct Scratch {
    dir: PathBuf,
    id: u64,
}

impl Scratch {
    /// Creates the scratch folder beside the output `beside` (whose folder must exist or be
    /// creatable).
    pub fn beside(beside: impl AsRef<Path>) -> Result<Scratch, GuardError> {
        let beside = beside.as_ref();
        let parent = parent_of(beside);
        std::fs::create_dir_all(&parent)
            .map_err(|e| GuardError::io(&parent, "create the folder", e))?;
        let name = beside.file_name().unwrap_or(std::ffi::OsStr::new("out"));
        clean_stale(&parent, name);
        let dir = parent.join(partial_name(name));
        let (id, ()) = live::register(dir.clone(), |p| std::fs::create_dir(p))
            .map_err(|e| GuardError::io(&dir, "create the scratch folder", e))?;
        Ok(Scratch { dir, id })
    }

    /// The folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let mut live = live::lock();
        live::remove(&self.dir);
        live::unregister(&mut live, self.id);
    }
}
