//! Writing and reading the `.fmu` zip archive.

use std::io::{Read, Seek, Write};
use std::path::{Path, PathBuf};

/// Why writing or reading an archive failed; names the file and entry.
#[derive(Debug, thiserror::Error)]
pub enum ArchiveError {
    /// Reading or writing a file failed.
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    /// The archive could not be read or written.
    #[error("{}: {source}", path.display())]
    Zip {
        path: PathBuf,
        source: zip::result::ZipError,
    },
    /// The archive lacks an entry that was asked for.
    #[error("{}: the FMU has no entry `{entry}`", path.display())]
    MissingEntry { path: PathBuf, entry: String },
}

fn io(path: &Path) -> impl Fn(std::io::Error) -> ArchiveError + '_ {
    move |source| ArchiveError::Io {
        path: path.to_path_buf(),
        source,
    }
}

fn zip_err(path: &Path) -> impl Fn(zip::result::ZipError) -> ArchiveError + '_ {
    move |source| ArchiveError::Zip {
        path: path.to_path_buf(),
        source,
    }
}

/// Writes the archive `out` with `entries` (name inside the archive, bytes), deflated, in this
/// order. The archive is written beside `out` and renamed, so a failed write never leaves a
/// half-written FMU; missing parent folders are created. This does not apply the output-path
/// rule (a folder, device or FIFO at `out` is not refused): a caller that takes `out` from the
/// user writes into a partial file it checked (output-guard's), or calls [`write_zip`] on one.
pub fn write_archive(out: &Path, entries: &[(String, Vec<u8>)]) -> Result<(), ArchiveError> {
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(io(dir))?;
    }
    let ext = out
        .extension()
        .map_or(String::new(), |e| e.to_string_lossy().into_owned());
    let tmp = out.with_extension(format!("{ext}.partial"));
    let file = std::fs::File::create(&tmp).map_err(io(&tmp))?;
    write_zip(file, &tmp, entries)?;
    std::fs::rename(&tmp, out).map_err(io(out))
}

/// Writes the zip archive of `entries` (name inside the archive, bytes), deflated, in this order,
/// into `w` from its current position (an open file: e.g. `&mut File` of a partial output), and
/// gives `w` back. `path` is the file the errors name. The bytes are those of [`write_archive`].
pub fn write_zip<W: Write + Seek>(
    w: W,
    path: &Path,
    entries: &[(String, Vec<u8>)],
) -> Result<W, ArchiveError> {
    let mut zip = zip::ZipWriter::new(w);
    let options = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .unix_permissions(0o644);
    for (name, bytes) in entries {
        zip.start_file(name.as_str(), options)
            .map_err(zip_err(path))?;
        zip.write_all(bytes).map_err(io(path))?;
    }
    zip.finish().map_err(zip_err(path))
}

/// Reads one entry of an FMU archive.
pub fn read_entry(fmu: &Path, entry: &str) -> Result<Vec<u8>, ArchiveError> {
    let file = std::fs::File::open(fmu).map_err(io(fmu))?;
    let mut zip = zip::ZipArchive::new(file).map_err(zip_err(fmu))?;
    let mut f = zip.by_name(entry).map_err(|_| ArchiveError::MissingEntry {
        path: fmu.to_path_buf(),
        entry: entry.to_string(),
    })?;
    let mut bytes = Vec::new();
    f.read_to_end(&mut bytes).map_err(io(fmu))?;
    Ok(bytes)
}

/// Every entry of an FMU archive whose name starts with `prefix` (e.g. `binaries/`), in the
/// archive's order.
pub fn read_entries(fmu: &Path, prefix: &str) -> Result<Vec<(String, Vec<u8>)>, ArchiveError> {
    let file = std::fs::File::open(fmu).map_err(io(fmu))?;
    let mut zip = zip::ZipArchive::new(file).map_err(zip_err(fmu))?;
    let mut out = Vec::new();
    for i in 0..zip.len() {
        let mut f = zip.by_index(i).map_err(zip_err(fmu))?;
        if f.is_dir() || !f.name().starts_with(prefix) {
            continue;
        }
        let name = f.name().to_string();
        let mut bytes = Vec::new();
        f.read_to_end(&mut bytes).map_err(io(fmu))?;
        out.push((name, bytes));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn entries_round_trip_and_a_missing_one_is_named() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("sub/x.fmu");
        let entries = vec![
            ("modelDescription.xml".to_string(), b"<a/>".to_vec()),
            ("resources/r.txt".to_string(), vec![0, 1, 2, 255]),
        ];
        write_archive(&out, &entries).unwrap();
        assert!(!out.with_extension("fmu.partial").exists());
        for (name, bytes) in &entries {
            assert_eq!(&read_entry(&out, name).unwrap(), bytes);
        }
        let e = read_entry(&out, "nope").unwrap_err().to_string();
        assert!(e.contains("x.fmu") && e.contains("`nope`"), "{e}");
        let all = read_entries(&out, "resources/").unwrap();
        assert_eq!(all, entries[1..].to_vec());
        assert!(read_entries(&out, "binaries/").unwrap().is_empty());
        let e = read_entry(&dir.path().join("none.fmu"), "a").unwrap_err();
        assert!(e.to_string().contains("none.fmu"), "{e}");
    }

    #[test]
    fn write_zip_into_an_open_file_writes_the_bytes_of_write_archive() {
        let dir = tempfile::tempdir().unwrap();
        let entries = vec![
            ("modelDescription.xml".to_string(), b"<a/>".to_vec()),
            ("binaries/linux64/m.so".to_string(), vec![7; 3000]),
        ];
        let by_path = dir.path().join("a.fmu");
        write_archive(&by_path, &entries).unwrap();
        let by_file = dir.path().join("b.fmu");
        let mut file = std::fs::File::create(&by_file).unwrap();
        write_zip(&mut file, &by_file, &entries).unwrap();
        drop(file);
        assert_eq!(
            std::fs::read(&by_path).unwrap(),
            std::fs::read(&by_file).unwrap()
        );
    }
}
