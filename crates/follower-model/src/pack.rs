//! Writes the `.fmu` archive (with the packer `fmi_pack`) of FMI 2.0 or FMI 3.0:
//! `modelDescription.xml`, one binary per platform (`binaries/linux64/FormationFollower.so` for
//! FMI 2.0 on the host, `binaries/x86_64-linux/FormationFollower.so` for FMI 3.0, ...),
//! `resources/start-values.txt` and `documentation/index.html`, all but the binaries generated
//! from the variable table and one [`Model`] of start values.
//!
//! [`pack_fmu`] (the binary `pack-fmu`) applies the output-path rule of `output-guard` to its
//! output: an existing folder, device, FIFO, socket or symbolic link at `out` is refused before
//! anything is read, and the archive is written into a partial file beside `out` (mode
//! `0666 & !umask`) that is renamed over it when whole and removed on an error or SIGINT /
//! SIGTERM. [`export_with_gains`] and [`export_design`] write `out` with
//! `fmi_pack::write_archive`: their caller (`designer export-fmu`) checks `out` by the same rule
//! and passes its partial file.

use crate::description::MODEL_IDENTIFIER;
use crate::model::Model;
pub use fmi_pack::ArchiveError;
use std::path::{Path, PathBuf};

pub use crate::fmi_version::FmiVersion;

impl FmiVersion {
    /// The version of `--fmi 2|3`.
    pub fn from_arg(s: &str) -> Result<FmiVersion, PackError> {
        match s {
            "2" | "2.0" => Ok(FmiVersion::V2),
            "3" | "3.0" => Ok(FmiVersion::V3),
            other => Err(PackError::BadVersion(other.to_string())),
        }
    }
}

/// A platform an FMU can carry a binary for, named by its FMI 3.0 platform tuple
/// (`<arch>-<os>`, FMI 3.0 section 2.5.1.4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Platform {
    X86_64Linux,
    Aarch64Linux,
    X86_64Windows,
    X86_64Darwin,
    Aarch64Darwin,
}

impl Platform {
    pub const ALL: [Platform; 5] = [
        Platform::X86_64Linux,
        Platform::Aarch64Linux,
        Platform::X86_64Windows,
        Platform::X86_64Darwin,
        Platform::Aarch64Darwin,
    ];

    /// The FMI 3.0 platform tuple (the folder under `binaries/` of an FMI 3.0 FMU).
    pub const fn tuple(self) -> &'static str {
        match self {
            Platform::X86_64Linux => "x86_64-linux",
            Platform::Aarch64Linux => "aarch64-linux",
            Platform::X86_64Windows => "x86_64-windows",
            Platform::X86_64Darwin => "x86_64-darwin",
            Platform::Aarch64Darwin => "aarch64-darwin",
        }
    }

    /// The FMI 2.0 platform folder; `None` where FMI 2.0 names none (aarch64 Linux; FMI 2.0
    /// section 2.3 knows win32/win64, linux32/linux64, darwin32/darwin64 only). FMI 2.0's
    /// `darwin64` holds one binary, x86_64 or arm64 (a universal binary would hold both).
    pub const fn fmi2_folder(self) -> Option<&'static str> {
        match self {
            Platform::X86_64Linux => Some("linux64"),
            Platform::X86_64Windows => Some("win64"),
            Platform::X86_64Darwin | Platform::Aarch64Darwin => Some("darwin64"),
            Platform::Aarch64Linux => None,
        }
    }

    /// The shared library's file extension on the platform.
    pub const fn extension(self) -> &'static str {
        match self {
            Platform::X86_64Linux | Platform::Aarch64Linux => "so",
            Platform::X86_64Windows => "dll",
            Platform::X86_64Darwin | Platform::Aarch64Darwin => "dylib",
        }
    }

    /// The platform of tuple `s`.
    pub fn from_tuple(s: &str) -> Result<Platform, PackError> {
        Platform::ALL
            .into_iter()
            .find(|p| p.tuple() == s)
            .ok_or_else(|| PackError::BadPlatform(s.to_string()))
    }

    /// The binary's entry in an FMU of `version`; an error for a platform the version names
    /// no folder for.
    pub fn binary_entry(self, version: FmiVersion) -> Result<String, PackError> {
        let folder = match version {
            FmiVersion::V3 => self.tuple(),
            FmiVersion::V2 => self.fmi2_folder().ok_or(PackError::NoFmi2Platform(self))?,
        };
        Ok(format!(
            "binaries/{folder}/{MODEL_IDENTIFIER}.{}",
            self.extension()
        ))
    }
}

/// One `--lib [PLATFORM=]PATH`: the platform's binary (a bare PATH is x86_64-linux, the host).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Lib {
    pub platform: Platform,
    pub path: PathBuf,
}

impl std::str::FromStr for Lib {
    type Err = PackError;

    /// `PLATFORM=PATH` if the text before the first `=` is a platform tuple, else a bare PATH.
    fn from_str(s: &str) -> Result<Lib, PackError> {
        if let Some((head, path)) = s.split_once('=')
            && Platform::ALL.iter().any(|p| p.tuple() == head)
        {
            return Ok(Lib {
                platform: Platform::from_tuple(head)?,
                path: PathBuf::from(path),
            });
        }
        // A `PLATFORM=` that names no platform is a mistake, not a path with a `=`.
        if let Some((head, _)) = s.split_once('=')
            && !head.contains('/')
            && !head.contains('.')
        {
            return Err(PackError::BadPlatform(head.to_string()));
        }
        Ok(Lib {
            platform: Platform::X86_64Linux,
            path: PathBuf::from(s),
        })
    }
}

/// The binary's path inside the FMI 2.0 archive for the host (x86_64 Linux).
pub fn binary_entry() -> String {
    format!("binaries/linux64/{MODEL_IDENTIFIER}.so")
}

/// Why packing failed; names the file, entry, platform or argument.
#[derive(Debug, thiserror::Error)]
pub enum PackError {
    /// Reading or writing the archive or a file failed (names the file and entry).
    #[error(transparent)]
    Archive(#[from] ArchiveError),
    /// The output is refused by the output-path rule (a folder, device, FIFO, socket or symbolic
    /// link: names the path and what it is), or its partial file cannot be made or put in place.
    #[error(transparent)]
    Guard(#[from] output_guard::GuardError),
    /// The base FMU's start-value resource is not one this binary reads.
    #[error("{}: {source}", path.display())]
    StartValues {
        path: PathBuf,
        /// Boxed: the file error is large and packing's Result is passed around.
        #[source]
        source: Box<crate::startfile::StartFileError>,
    },
    /// A gain is not a finite number.
    #[error("K[{},{}] = {value} is not a finite number", row + 1, col + 1)]
    BadGain { row: usize, col: usize, value: f64 },
    /// A start value of an exported design breaks its variable's rule.
    #[error("start value {0}")]
    BadStart(crate::model::InvalidValue),
    /// `--fmi` is neither 2 nor 3.
    #[error("--fmi {0}: the FMI version must be 2 or 3")]
    BadVersion(String),
    /// A `--lib PLATFORM=PATH` names no platform of [`Platform::ALL`].
    #[error(
        "--lib {0}=...: `{0}` is not a platform; use one of x86_64-linux, aarch64-linux, \
         x86_64-windows, x86_64-darwin, aarch64-darwin (or a bare PATH for x86_64-linux)"
    )]
    BadPlatform(String),
    /// FMI 2.0 names no folder for the platform.
    #[error(
        "--lib {}=...: FMI 2.0 names no platform folder for {} (only linux64, win64, \
         darwin64); pack it with --fmi 3",
        .0.tuple(),
        .0.tuple()
    )]
    NoFmi2Platform(Platform),
    /// Two binaries for one platform (or, for FMI 2.0, for one folder: both darwin tuples
    /// are `darwin64`).
    #[error("--lib: two binaries for the entry {0}")]
    DuplicatePlatform(String),
    /// No binary at all.
    #[error("no --lib given: an FMU needs at least one binary")]
    NoBinary,
    /// The base FMU of a re-export has no binary, or a model description of no known version.
    #[error("{}: {message}", path.display())]
    BaseFmu { path: PathBuf, message: String },
    /// The generated model description could not be written (names the array).
    #[error("modelDescription.xml: {0}")]
    Description(String),
}

/// The generated (non-binary) entries of an FMU of `version` with the start values `start`.
fn generated_entries(
    version: FmiVersion,
    start: &Model,
    note_html: &str,
    label: Option<&str>,
) -> Result<Vec<(String, Vec<u8>)>, PackError> {
    let (xml, html) = match version {
        FmiVersion::V2 => (
            crate::description::model_description_labelled(start, label),
            crate::docs::index_html(start, note_html),
        ),
        FmiVersion::V3 => (
            crate::description::model_description3_labelled(start, label)
                .map_err(PackError::Description)?,
            crate::docs::index_html3(start, note_html).map_err(PackError::Description)?,
        ),
    };
    Ok(vec![
        ("modelDescription.xml".into(), xml.into_bytes()),
        (
            format!("resources/{}", crate::startfile::FILE_NAME),
            crate::startfile::format(start).into_bytes(),
        ),
        ("documentation/index.html".into(), html.into_bytes()),
    ])
}

/// The entries of an FMU (name inside the archive, bytes): the model description, then the
/// binaries (entry, bytes), then the start values and the documentation (the FMI 2.0 order of
/// `make fmu` since issue 1).
fn fmu_entries(
    version: FmiVersion,
    binaries: Vec<(String, Vec<u8>)>,
    start: &Model,
    note_html: &str,
    label: Option<&str>,
) -> Result<Vec<(String, Vec<u8>)>, PackError> {
    let mut generated = generated_entries(version, start, note_html, label)?.into_iter();
    let mut entries: Vec<(String, Vec<u8>)> = generated.next().into_iter().collect();
    entries.extend(binaries);
    entries.extend(generated);
    Ok(entries)
}

/// Writes the archive `out` with `fmi_pack::write_archive` (no output-path rule: the caller's).
fn write_fmu(
    version: FmiVersion,
    binaries: Vec<(String, Vec<u8>)>,
    start: &Model,
    note_html: &str,
    label: Option<&str>,
    out: &Path,
) -> Result<(), PackError> {
    let entries = fmu_entries(version, binaries, start, note_html, label)?;
    Ok(fmi_pack::write_archive(out, &entries)?)
}

/// The binaries' entries for `libs` in an FMU of `version`, read from disk; refuses no binary, a
/// platform FMI 2.0 names no folder for, and two binaries for one entry.
fn binaries(version: FmiVersion, libs: &[Lib]) -> Result<Vec<(String, Vec<u8>)>, PackError> {
    if libs.is_empty() {
        return Err(PackError::NoBinary);
    }
    let mut out: Vec<(String, Vec<u8>)> = Vec::with_capacity(libs.len());
    for lib in libs {
        let entry = lib.platform.binary_entry(version)?;
        if out.iter().any(|(e, _)| *e == entry) {
            return Err(PackError::DuplicatePlatform(entry));
        }
        let bytes = std::fs::read(&lib.path).map_err(|source| ArchiveError::Io {
            path: lib.path.clone(),
            source,
        })?;
        out.push((entry, bytes));
    }
    Ok(out)
}

/// Packs the FMU of `version` with the default start values (K1, Example 1's d(t)) from the
/// cdylibs `libs` (cargo's `libformation_follower.{so,dll,dylib}` of the crate
/// `formation-follower`, renamed to `FormationFollower.*` inside the archive) into `out`, by the
/// output-path rule (see the [module docs](self)): `out` is checked before the binaries are read
/// and written through a partial file beside it.
pub fn pack_fmu(version: FmiVersion, libs: &[Lib], out: &Path) -> Result<(), PackError> {
    output_guard::check_file(out)?;
    let bins = binaries(version, libs)?;
    let entries = fmu_entries(version, bins, &Model::default(), "", None)?;
    let mut partial = output_guard::PartialFile::create(out)?;
    fmi_pack::write_zip(partial.file(), out, &entries)?;
    partial.commit()?;
    Ok(())
}

/// Packs the FMI 2.0 FMU for the host (x86_64 Linux) from the cdylib `lib`.
pub fn pack(lib: &Path, out: &Path) -> Result<(), PackError> {
    let libs = [Lib {
        platform: Platform::X86_64Linux,
        path: lib.to_path_buf(),
    }];
    pack_fmu(FmiVersion::V2, &libs, out)
}

/// Reads one entry of an FMU archive (the packer's).
pub fn read_entry(fmu: &Path, entry: &str) -> Result<Vec<u8>, PackError> {
    Ok(fmi_pack::read_entry(fmu, entry)?)
}

/// The FMI version of the packed FMU `fmu`, read from its model description's `fmiVersion`.
pub fn fmi_version(fmu: &Path) -> Result<FmiVersion, PackError> {
    let xml = read_entry(fmu, "modelDescription.xml")?;
    let xml = String::from_utf8_lossy(&xml);
    let version = xml
        .split_once("fmiVersion=\"")
        .and_then(|(_, rest)| rest.split_once('"'))
        .map(|(v, _)| v.to_string());
    match version.as_deref() {
        Some("2.0") => Ok(FmiVersion::V2),
        Some("3.0") => Ok(FmiVersion::V3),
        other => Err(PackError::BaseFmu {
            path: fmu.to_path_buf(),
            message: format!(
                "modelDescription.xml has fmiVersion {}, not 2.0 or 3.0",
                other.map_or("missing".to_string(), |v| format!("`{v}`"))
            ),
        }),
    }
}

/// Writes a copy of the packed FMU `base_fmu` (FMI 2.0 or FMI 3.0, with every binary it carries)
/// whose K start values are `k` (in `modelDescription.xml` and in the start-value resource the
/// binary reads), and whose `documentation/index.html` carries `doc_note_html` (e.g. the
/// certified bounds). The other start values are those of `base_fmu`'s resource; the binaries
/// are copied unchanged (same GUID and instantiation token).
pub fn export_with_gains(
    base_fmu: &Path,
    k: [[f64; 4]; 2],
    doc_note_html: &str,
    out: &Path,
) -> Result<(), PackError> {
    export_design(base_fmu, k, &[], doc_note_html, None, out)
}

/// [`export_with_gains`] that also sets the start values `values` (each checked by its
/// variable's rule: e.g. the limits and the envelope of a certificate) and appends `label` to
/// the model's description attribute (e.g. that K is not certified).
pub fn export_design(
    base_fmu: &Path,
    k: [[f64; 4]; 2],
    values: &[(crate::vars::Vr, f64)],
    doc_note_html: &str,
    label: Option<&str>,
    out: &Path,
) -> Result<(), PackError> {
    for (row, r) in k.iter().enumerate() {
        for (col, &value) in r.iter().enumerate() {
            if !value.is_finite() {
                return Err(PackError::BadGain { row, col, value });
            }
        }
    }
    let version = fmi_version(base_fmu)?;
    let bins = match version {
        // The FMI 2.0 FMU of `make fmu` has its one binary at binary_entry(): a base without it
        // is reported as before (the missing entry).
        FmiVersion::V2 if fmi_pack::read_entries(base_fmu, "binaries/")?.is_empty() => {
            vec![(binary_entry(), read_entry(base_fmu, &binary_entry())?)]
        }
        _ => fmi_pack::read_entries(base_fmu, "binaries/")?,
    };
    if bins.is_empty() {
        return Err(PackError::BaseFmu {
            path: base_fmu.to_path_buf(),
            message: "the FMU has no entry under binaries/".into(),
        });
    }
    let entry = format!("resources/{}", crate::startfile::FILE_NAME);
    let text = read_entry(base_fmu, &entry)?;
    let shown = format!("{}!{entry}", base_fmu.display());
    let text = String::from_utf8_lossy(&text);
    let mut start =
        crate::startfile::parse(&text, &shown).map_err(|source| PackError::StartValues {
            path: base_fmu.to_path_buf(),
            source: Box::new(source),
        })?;
    for (vrs, values) in crate::vars::K.iter().zip(k.iter()) {
        for (&vr, &value) in vrs.iter().zip(values) {
            // Finite was checked above; K has no other rule.
            let _ = start.set(vr, value);
        }
    }
    for &(vr, value) in values {
        start.set(vr, value).map_err(PackError::BadStart)?;
    }
    write_fmu(version, bins, &start, doc_note_html, label, out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn platforms_map_to_fmi3_tuples_and_fmi2_folders() {
        let entries: Vec<(String, Option<String>)> = Platform::ALL
            .iter()
            .map(|p| {
                (
                    p.binary_entry(FmiVersion::V3).unwrap(),
                    p.binary_entry(FmiVersion::V2).ok(),
                )
            })
            .collect();
        let want = [
            (
                "binaries/x86_64-linux/FormationFollower.so",
                Some("binaries/linux64/FormationFollower.so"),
            ),
            ("binaries/aarch64-linux/FormationFollower.so", None),
            (
                "binaries/x86_64-windows/FormationFollower.dll",
                Some("binaries/win64/FormationFollower.dll"),
            ),
            (
                "binaries/x86_64-darwin/FormationFollower.dylib",
                Some("binaries/darwin64/FormationFollower.dylib"),
            ),
            (
                "binaries/aarch64-darwin/FormationFollower.dylib",
                Some("binaries/darwin64/FormationFollower.dylib"),
            ),
        ];
        for ((got3, got2), (want3, want2)) in entries.iter().zip(want) {
            assert_eq!(got3, want3);
            assert_eq!(got2.as_deref(), want2);
        }
        assert_eq!(
            binary_entry(),
            Platform::X86_64Linux.binary_entry(FmiVersion::V2).unwrap()
        );
        let e = Platform::Aarch64Linux
            .binary_entry(FmiVersion::V2)
            .unwrap_err()
            .to_string();
        assert!(e.contains("aarch64-linux") && e.contains("--fmi 3"), "{e}");
    }

    #[test]
    fn lib_arguments_name_a_platform_or_are_a_bare_path() {
        let lib: Lib = "x86_64-windows=target/x/formation_follower.dll"
            .parse()
            .unwrap();
        assert_eq!(lib.platform, Platform::X86_64Windows);
        assert_eq!(lib.path, PathBuf::from("target/x/formation_follower.dll"));
        let lib: Lib = "target/fmu/libformation_follower.so".parse().unwrap();
        assert_eq!(lib.platform, Platform::X86_64Linux);
        // A path with a `=` in a folder name stays a path.
        let lib: Lib = "out/a=b/lib.so".parse().unwrap();
        assert_eq!(lib.path, PathBuf::from("out/a=b/lib.so"));
        let e = "arm64-macos=lib.dylib"
            .parse::<Lib>()
            .unwrap_err()
            .to_string();
        assert!(e.contains("`arm64-macos` is not a platform"), "{e}");
        assert!(
            FmiVersion::from_arg("4")
                .unwrap_err()
                .to_string()
                .contains("--fmi 4")
        );
    }

    #[test]
    fn duplicate_platforms_and_no_binary_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        let so = dir.path().join("lib.so");
        std::fs::write(&so, b"\x7fELF").unwrap();
        let out = dir.path().join("x.fmu");
        let lib = |p| Lib {
            platform: p,
            path: so.clone(),
        };
        let twice = [lib(Platform::X86_64Linux), lib(Platform::X86_64Linux)];
        let e = pack_fmu(FmiVersion::V3, &twice, &out)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("two binaries") && e.contains("x86_64-linux"),
            "{e}"
        );
        // Both darwin tuples are FMI 2.0's one darwin64 folder.
        let darwins = [lib(Platform::X86_64Darwin), lib(Platform::Aarch64Darwin)];
        let e = pack_fmu(FmiVersion::V2, &darwins, &out)
            .unwrap_err()
            .to_string();
        assert!(e.contains("binaries/darwin64/"), "{e}");
        assert!(pack_fmu(FmiVersion::V3, &darwins, &out).is_ok());
        let e = pack_fmu(FmiVersion::V2, &[lib(Platform::Aarch64Linux)], &out).unwrap_err();
        assert!(
            matches!(e, PackError::NoFmi2Platform(Platform::Aarch64Linux)),
            "{e}"
        );
        assert!(matches!(
            pack_fmu(FmiVersion::V3, &[], &out),
            Err(PackError::NoBinary)
        ));
    }
}
