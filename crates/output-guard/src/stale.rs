//! Names of partial outputs, and the clean-up of those a process that no longer exists left.
//!
//! A partial output of the output `NAME` is `.NAME.partial-PID-N` (PID the process's id, N a
//! counter within it), in the folder the output ends up in. A later run into the same place
//! removes every `.NAME.partial-PID...` whose process is gone (a process that is still running,
//! or whose id was reused by a running process, keeps its own), and says so on stderr.

use std::ffi::{OsStr, OsString};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

static COUNTER: AtomicU64 = AtomicU64::new(0);

fn prefix(name: &OsStr) -> OsString {
    let mut p = OsString::from(".");
    p.push(name);
    p.push(".partial-");
    p
}

/// A fresh partial name for the output `name`: `.NAME.partial-PID-N`.
pub(crate) fn partial_name(name: &OsStr) -> OsString {
    let mut p = prefix(name);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    p.push(format!("{}-{n}", std::process::id()));
    p
}

/// Whether the process `pid` exists (`kill(pid, 0)`: success, or EPERM for another user's).
fn alive(pid: i32) -> bool {
    // SAFETY: signal 0 only checks that the process exists; nothing is sent.
    let r = unsafe { libc::kill(pid, 0) };
    r == 0 || std::io::Error::last_os_error().raw_os_error() == Some(libc::EPERM)
}

/// The process id in a partial name's tail (`PID` or `PID-N`).
fn pid_of(tail: &str) -> Option<i32> {
    let digits = tail.split('-').next()?;
    digits.parse().ok().filter(|&p: &i32| p > 0)
}

/// Removes the partial outputs of `name` in `dir` whose process no longer exists; returns
/// what it removed (each also named on stderr).
pub fn clean_stale(dir: &Path, name: &OsStr) -> Vec<PathBuf> {
    let prefix = prefix(name);
    let prefix = prefix.to_string_lossy();
    let mut removed = Vec::new();
    let Ok(entries) = std::fs::read_dir(dir) else {
        return removed;
    };
    let me = std::process::id() as i32;
    for entry in entries.flatten() {
        let file = entry.file_name();
        let file = file.to_string_lossy();
        let Some(pid) = file.strip_prefix(prefix.as_ref()).and_then(pid_of) else {
            continue;
        };
        if pid == me || alive(pid) {
            continue;
        }
        let path = entry.path();
        crate::live::remove(&path);
        if std::fs::symlink_metadata(&path).is_err() {
            eprintln!(
                "removed {}, the partial output of process {pid}, which no longer runs",
                path.display()
            );
            removed.push(path);
        }
    }
    removed
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pids_are_read_from_both_name_forms() {
        assert_eq!(pid_of("123-4"), Some(123));
        assert_eq!(pid_of("123"), Some(123));
        assert_eq!(pid_of("x"), None);
        assert_eq!(pid_of("0"), None);
    }
}
