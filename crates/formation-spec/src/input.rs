//! Reading an input file (a design spec, a gains file, a scenario's spec) as text, in one place: a regular file (or
//! a symbolic link to one) of at most [`MAX_INPUT_BYTES`]. A FIFO, a device, a socket or a folder
//! is refused before it is opened, so `--gains /dev/zero` or a FIFO with no writer neither fills
//! the memory nor hangs; each refusal names the file and what it is.

use crate::error::SpecError;
use std::io::Read;
use std::path::Path;

/// The largest input the designer reads (a spec is a few kB, a sweep's result a few MB).
pub const MAX_INPUT_BYTES: u64 = 64 << 20;

/// The text of the input file `path`; `what` ("spec", "gains") names it in errors.
pub fn read_input(path: &Path, what: &'static str) -> Result<String, SpecError> {
    let fail = |source: std::io::Error| SpecError::Read {
        origin: path.display().to_string(),
        what,
        source,
    };
    let meta = std::fs::metadata(path).map_err(fail)?;
    if !meta.is_file() {
        return Err(fail(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            format!(
                "it is {}; an input must be a regular file",
                output_guard::rule::describe(meta.file_type())
            ),
        )));
    }
    let mut text = String::new();
    std::fs::File::open(path)
        .and_then(|f| f.take(MAX_INPUT_BYTES + 1).read_to_string(&mut text))
        .map_err(fail)?;
    if text.len() as u64 > MAX_INPUT_BYTES {
        return Err(fail(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            format!("it is larger than {} MiB", MAX_INPUT_BYTES >> 20),
        )));
    }
    Ok(text)
}
