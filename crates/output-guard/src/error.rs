//! The one error type of the crate: every variant names the path (or the text) it is about.

use std::path::PathBuf;

/// Why an output could not be written where it was asked for.
#[derive(Debug, thiserror::Error)]
pub enum GuardError {
    /// The output path exists and is something the rule refuses (a folder where a file is
    /// written, a device, a FIFO, a socket, a symbolic link, ...): `path: is WHAT; RULE`.
    #[error("{}: is {what}; {rule}", path.display())]
    Refused {
        /// The output path as given.
        path: PathBuf,
        /// What the path is (`a character device`, `a FIFO`, ...).
        what: String,
        /// What an output must be instead.
        rule: String,
    },
    /// A file-system call failed: `path: cannot ACTION: the system's message`.
    #[error("{}: cannot {action}: {source}", path.display())]
    Io {
        /// The path the call was made on.
        path: PathBuf,
        /// What was being done (`create the folder`, `rename into place`, ...).
        action: &'static str,
        /// The system's error.
        #[source]
        source: std::io::Error,
    },
    /// A path that was meant to stay inside an output folder does not.
    #[error("{}: leaves the output folder {}: {reason}", path.display(), dir.display())]
    Outside {
        /// The path as given.
        path: PathBuf,
        /// The folder it must stay inside.
        dir: PathBuf,
        /// Why it leaves (`is absolute`, `has ..`, ...).
        reason: &'static str,
    },
    /// User text cannot become a file name (it is empty, or has a control character).
    #[error("{text:?}: cannot be a file name: {reason}")]
    Name {
        /// The text as given.
        text: String,
        /// Why not.
        reason: &'static str,
    },
}

impl GuardError {
    /// An io failure on `path` while doing `action`.
    pub fn io(path: impl Into<PathBuf>, action: &'static str, source: std::io::Error) -> Self {
        GuardError::Io {
            path: path.into(),
            action,
            source,
        }
    }
}
