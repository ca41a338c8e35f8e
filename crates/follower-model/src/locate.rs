//! Where the commands find what `make` builds when no path is given: the one lookup of the
//! packed follower FMU (the designer's `export-fmu --base`, the testbench's `--fmu`) and of the
//! other artifacts under `target/fmu/` (the testbench's world library).

use std::path::{Path, PathBuf};

/// The folder `make fmu` and `make world` write, relative to the repository.
pub const ARTIFACTS: &str = "target/fmu";

/// The packed follower FMU's file name (FMI 2.0).
pub const FMU_FILE: &str = "FormationFollower.fmu";

/// `target/fmu/NAME` under the working directory if it is a file, else beside the running
/// executable's target folder (`target/release/designer` finds `target/fmu/NAME` from anywhere);
/// None when neither is a file.
pub fn artifact(name: &str) -> Option<PathBuf> {
    let here = Path::new(ARTIFACTS).join(name);
    if here.is_file() {
        return Some(here);
    }
    std::env::current_exe()
        .ok()
        .and_then(|exe| {
            exe.parent()
                .and_then(Path::parent)
                .map(|target| target.join("fmu").join(name))
        })
        .filter(|p| p.is_file())
}

/// The packed follower FMU ([`artifact`] of [`FMU_FILE`]); when there is none, its path under
/// the working directory, which the caller's "no such file" message then names.
pub fn default_fmu() -> PathBuf {
    artifact(FMU_FILE).unwrap_or_else(|| Path::new(ARTIFACTS).join(FMU_FILE))
}
