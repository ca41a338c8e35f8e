//! Safe outputs for the formation tools, in one place (issue 18): every command that writes
//! goes through this crate.
//!
//! - **File names from user text** ([`slug`], [`Slugs`], [`check_name`], [`name_problem`]): a documented
//!   character set and length cap with a collision rule, never a path; [`join_inside`],
//!   [`relative_inside`] and [`is_inside`] check that a path stays inside an output folder.
//! - **The output-path rule** ([`check_file`], [`check_folder`]), checked before any work
//!   starts: an existing folder, device, FIFO, socket or symbolic link where a file goes is
//!   refused with a message naming the path and what it is (the rule for symbolic links: a link
//!   as the final component is refused; see [`rule`]).
//! - **Atomic writes** ([`PartialFile`], [`write_file`]): a partial file in the destination's
//!   own folder, renamed into place (no cross-device rename), mode `0666 & !umask`.
//! - **Staging folders** ([`Staging`]) for multi-file outputs such as `--out DIR`, and
//!   [`Scratch`] folders for what a command builds on the way.
//! - **SIGINT / SIGTERM** ([`install`]): the live partial files and staging folders are removed
//!   and the process exits 130 / 143 with a one-line message; a partial output left by a
//!   process that no longer exists is removed by the next run into the same place
//!   ([`clean_stale`]).
//!
//! ```
//! # let dir = std::env::temp_dir().join(format!("output-guard-doc-{}", std::process::id()));
//! # std::fs::create_dir_all(&dir).unwrap();
//! use output_guard::{PartialFile, Staging, join_inside, slug, write_file};
//! use std::io::Write;
//!
//! // One file, atomically:
//! write_file(&dir.join("gains.json"), b"{}\n")?;
//!
//! // A folder of files named after user text, all or nothing:
//! let stage = Staging::new(&dir.join("run"), &["summary.json", "*.png"])?;
//! let png = join_inside(stage.dir(), &format!("{}_error_norm.png", slug("../../escape")))?;
//! std::fs::write(&png, b"png")?;
//! let out = stage.commit()?;
//! assert!(out.join("_._.._escape_error_norm.png").is_file());
//!
//! // A file written piecewise:
//! let mut p = PartialFile::create(&dir.join("big.csv"))?;
//! writeln!(p.file(), "t,x")?;
//! p.commit()?;
//! # std::fs::remove_dir_all(&dir).unwrap();
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod error;
pub mod file;
mod live;
pub mod name;
pub mod rule;
pub mod staging;
pub mod stale;

pub use error::GuardError;
pub use file::{PartialFile, write_file};
pub use live::install;
pub use name::{
    SLUG_MAX, Slugs, check_name, is_inside, join_inside, name_problem, relative_inside, slug,
};
pub use rule::{check_file, check_folder};
pub use staging::{Scratch, Staging};
pub use stale::clean_stale;
