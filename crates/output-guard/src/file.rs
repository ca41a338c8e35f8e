//! Atomic writes of one output file: the bytes go to a partial file in the destination's own
//! folder (so the final rename never crosses a file system: a mount point or a container volume
//! works), which is renamed over the destination at the end. The partial file is created like
//! any new file, so its mode follows the umask (`0666 & !umask`), not `0600`.

use crate::stale::{clean_stale, partial_name};
use crate::{GuardError, check_file, live, rule::parent_of};
use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};

/// An output file being written: [`PartialFile::commit`] puts it in place; dropping it (an
/// error, a panic) or a SIGINT / SIGTERM removes it.
#[derive(Debug)]
pub struct PartialFile {
    target: PathBuf,
    tmp: PathBuf,
    file: Option<File>,
    id: u64,
}

impl PartialFile {
    /// Checks `target` by the output-path rule ([`check_file`]), creates its missing folders,
    /// removes the stale partial files of `target` there, and opens a new partial file beside it.
    pub fn create(target: impl AsRef<Path>) -> Result<PartialFile, GuardError> {
        let target = target.as_ref();
        check_file(target)?;
        let dir = parent_of(target);
        std::fs::create_dir_all(&dir).map_err(|e| GuardError::io(&dir, "create the folder", e))?;
        let name = target.file_name().unwrap_or_default();
        clean_stale(&dir, name);
        let tmp = dir.join(partial_name(name));
        let (id, file) = live::register(tmp.clone(), |p| {
            std::fs::OpenOptions::new()
                .write(true)
                .create_new(true)
                .open(p)
        })
        .map_err(|e| GuardError::io(&tmp, "create the partial file", e))?;
        Ok(PartialFile {
            target: target.to_path_buf(),
            tmp,
            file: Some(file),
            id,
        })
    }

    /// The open partial file, to write into.
    pub fn file(&mut self) -> &mut File {
        self.file.as_mut().expect("open until commit")
    }

    /// The partial file's path, for writers that take a path (closed before they open it: call
    /// [`PartialFile::close`] first if the writer truncates or replaces it).
    pub fn path(&self) -> &Path {
        &self.tmp
    }

    /// Closes the handle (the path stays the partial file's until the commit).
    pub fn close(&mut self) {
        self.file = None;
    }

    /// The destination.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Flushes the file to disk, checks the rule again and renames it over the destination.
    pub fn commit(mut self) -> Result<PathBuf, GuardError> {
        if let Some(f) = self.file.take() {
            f.sync_all()
                .map_err(|e| GuardError::io(&self.tmp, "flush", e))?;
        }
        check_file(&self.target)?;
        let mut live = live::lock();
        std::fs::rename(&self.tmp, &self.target)
            .map_err(|e| GuardError::io(&self.target, "rename the partial file into place", e))?;
        live::unregister(&mut live, self.id);
        self.id = u64::MAX;
        Ok(self.target.clone())
    }
}

impl Drop for PartialFile {
    fn drop(&mut self) {
        if self.id != u64::MAX {
            self.file = None;
            let mut live = live::lock();
            live::remove(&self.tmp);
            live::unregister(&mut live, self.id);
        }
    }
}

/// Writes `bytes` to `target` atomically by the output-path rule: [`PartialFile::create`],
/// write, [`PartialFile::commit`].
pub fn write_file(target: impl AsRef<Path>, bytes: &[u8]) -> Result<PathBuf, GuardError> {
    let mut p = PartialFile::create(target)?;
    p.file()
        .write_all(bytes)
        .map_err(|e| GuardError::io(&p.tmp, "write", e))?;
    p.commit()
}
