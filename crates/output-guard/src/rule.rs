//! The output-path rule, checked before any work starts (and again just before the rename).
//!
//! An output **file** may be a path that does not exist yet, or an existing regular file (which
//! is replaced). Anything else that exists at that path is refused with a message naming the
//! path and what it is: a folder, a character or block device, a FIFO, a socket, and a
//! **symbolic link as the final component** (even one pointing at a regular file or at nothing:
//! replacing the link would surprise whoever made it, and writing through it would write
//! wherever it points; give the link's target instead). Symbolic links in the folders above the
//! final component are followed as usual.
//!
//! An output **folder** may be a path that does not exist yet, or an existing folder (not a
//! symbolic link to one, for the same reason). In both cases the nearest existing ancestor must
//! be a folder this process may write into.

use crate::GuardError;
use std::os::unix::fs::FileTypeExt;
use std::path::{Path, PathBuf};

/// What a path that exists is, in the words of the messages.
pub fn describe(ft: std::fs::FileType) -> &'static str {
    if ft.is_symlink() {
        "a symbolic link"
    } else if ft.is_dir() {
        "a folder"
    } else if ft.is_file() {
        "a regular file"
    } else if ft.is_char_device() {
        "a character device"
    } else if ft.is_block_device() {
        "a block device"
    } else if ft.is_fifo() {
        "a FIFO (named pipe)"
    } else if ft.is_socket() {
        "a socket"
    } else {
        "not a regular file"
    }
}

/// Whether a lookup failed because the path is not there (missing, or a file where a folder of
/// the path should be: the ancestor check then names that file).
fn absent(e: &std::io::Error) -> bool {
    e.kind() == std::io::ErrorKind::NotFound || e.raw_os_error() == Some(libc::ENOTDIR)
}

fn refused(path: &Path, what: &str, rule: &str) -> GuardError {
    GuardError::Refused {
        path: path.to_path_buf(),
        what: what.to_string(),
        rule: rule.to_string(),
    }
}

/// `path`'s folder (`.` for a bare file name).
pub(crate) fn parent_of(path: &Path) -> PathBuf {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// The nearest existing ancestor of `dir` must be a folder this process may write into (the
/// folders below it are created later).
fn check_ancestor(dir: &Path) -> Result<(), GuardError> {
    let mut at = dir.to_path_buf();
    loop {
        match std::fs::metadata(&at) {
            Ok(m) if m.is_dir() => return writable(&at),
            Ok(m) => {
                return Err(refused(
                    &at,
                    describe(m.file_type()),
                    "the folder of an output must be a folder",
                ));
            }
            Err(e) if absent(&e) => match at.parent() {
                Some(p) if !p.as_os_str().is_empty() => at = p.to_path_buf(),
                _ => return writable(Path::new(".")),
            },
            Err(e) => return Err(GuardError::io(&at, "inspect", e)),
        }
    }
}

/// `access(W_OK | X_OK)`: may this process create entries in the folder `dir`?
fn writable(dir: &Path) -> Result<(), GuardError> {
    use std::os::unix::ffi::OsStrExt;
    let c = std::ffi::CString::new(dir.as_os_str().as_bytes()).map_err(|_| GuardError::Name {
        text: dir.display().to_string(),
        reason: "a path with a NUL byte",
    })?;
    // SAFETY: `c` is a valid NUL-terminated string that outlives the call.
    if unsafe { libc::access(c.as_ptr(), libc::W_OK | libc::X_OK) } == 0 {
        Ok(())
    } else {
        Err(GuardError::io(
            dir,
            "write into the folder",
            std::io::Error::last_os_error(),
        ))
    }
}

/// Checks the rule of the [module docs](self) for an output **file** at `path`.
///
/// ```
/// let e = output_guard::check_file("/dev/null").unwrap_err();
/// assert_eq!(
///     e.to_string(),
///     "/dev/null: is a character device; an output file must be a regular file or not exist yet"
/// );
/// ```
pub fn check_file(path: impl AsRef<Path>) -> Result<(), GuardError> {
    let path = path.as_ref();
    if path.file_name().is_none() {
        return Err(refused(
            path,
            "not a file name",
            "an output file must be a path ending in a file name",
        ));
    }
    match std::fs::symlink_metadata(path) {
        Ok(m) if m.file_type().is_file() => {}
        Ok(m) if m.file_type().is_symlink() => {
            return Err(refused(
                path,
                "a symbolic link",
                "an output file must not be a symbolic link (give the path it points to)",
            ));
        }
        Ok(m) => {
            return Err(refused(
                path,
                describe(m.file_type()),
                "an output file must be a regular file or not exist yet",
            ));
        }
        Err(e) if absent(&e) => {}
        Err(e) => return Err(GuardError::io(path, "inspect", e)),
    }
    check_ancestor(&parent_of(path))
}

/// Checks the rule of the [module docs](self) for an output **folder** at `path`.
pub fn check_folder(path: impl AsRef<Path>) -> Result<(), GuardError> {
    let path = path.as_ref();
    match std::fs::symlink_metadata(path) {
        Ok(m) if m.file_type().is_dir() => writable(path),
        Ok(m) if m.file_type().is_symlink() => Err(refused(
            path,
            "a symbolic link",
            "an output folder must not be a symbolic link (give the path it points to)",
        )),
        Ok(m) => Err(refused(
            path,
            describe(m.file_type()),
            "an output folder must be a folder or not exist yet",
        )),
        Err(e) if absent(&e) => check_ancestor(&parent_of(path)),
        Err(e) => Err(GuardError::io(path, "inspect", e)),
    }
}
