//! Dev-only fixtures shared by the workspace's tests and benches (a dev-dependency only; no
//! shipped crate links it): the workspace root, the bundled models, the one lookup of the packed
//! follower FMU (`make fmu`) and of the world FMU's library (`make world`), and scratch folders.
//!
//! Paths are fixed by the build, not searched: `make test` packs the FMU before `cargo test`, so
//! the tests drive what this source builds. A missing artifact is a panic that says which make
//! target builds it (the `try_` forms return that message instead, for benches).

use std::path::{Path, PathBuf};
use std::sync::{Mutex, OnceLock};

/// The environment variable naming the follower FMU the tests drive instead of `make fmu`'s (the
/// Python tests read the same variable).
pub const FMU_ENV: &str = "FORMATION_FMU";

/// Where `make fmu` packs the follower FMU, relative to the workspace root.
pub const PACKED_FMU: &str = "target/fmu/FormationFollower.fmu";

/// The world FMU's cdylib as cargo names it.
pub const WORLD_LIBRARY: &str = "libformation_world.so";

/// The workspace root.
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .canonicalize()
        .expect("the workspace root exists")
}

/// A bundled model (`models/NAME`, e.g. `example2.toml` or `example2.design.toml`).
pub fn model(name: &str) -> PathBuf {
    root().join("models").join(name)
}

/// The follower FMU the tests drive: `$FORMATION_FMU` if set, else `make fmu`'s
/// `target/fmu/FormationFollower.fmu`; the message of what to run when it is not there.
pub fn try_follower_fmu() -> Result<PathBuf, String> {
    let path = std::env::var_os(FMU_ENV)
        .map(PathBuf::from)
        .unwrap_or_else(|| root().join(PACKED_FMU));
    if path.is_file() {
        Ok(path)
    } else {
        Err(format!(
            "no FMU at {}: run `make fmu` (or set {FMU_ENV} to a packed FormationFollower.fmu)",
            path.display()
        ))
    }
}

/// [`try_follower_fmu`], looked up once per test binary; panics with its message.
pub fn follower_fmu() -> &'static Path {
    static FMU: OnceLock<PathBuf> = OnceLock::new();
    FMU.get_or_init(|| try_follower_fmu().unwrap_or_else(|e| panic!("{e}")))
}

/// The world FMU's cdylib of this build's profile: `target/<profile>/libformation_world.so`
/// beside the running test or bench executable's `deps/` (`cargo test` builds the rlibs, not
/// the cdylib: `make world` does); the message of what to run when it is not there.
pub fn try_world_library() -> Result<PathBuf, String> {
    let exe = std::env::current_exe().map_err(|e| format!("the running executable: {e}"))?;
    let profile = exe
        .parent()
        .and_then(Path::parent)
        .ok_or("the executable lies in target/<profile>/deps/")?;
    let lib = profile.join(WORLD_LIBRARY);
    if lib.is_file() {
        Ok(lib)
    } else {
        Err(format!(
            "{} is missing: run `make world` (or `cargo build --release -p formation-world`)",
            lib.display()
        ))
    }
}

/// [`try_world_library`]; panics with its message.
pub fn world_library() -> PathBuf {
    try_world_library().unwrap_or_else(|e| panic!("{e}"))
}

/// A scratch folder `<base>/<name>` for one test (created, and kept after the run so a failure
/// can be inspected).
///
/// `base` is the test binary's own folder, normally
/// `Path::new(env!("CARGO_TARGET_TMPDIR")).join(env!("CARGO_CRATE_NAME"))`: inside `target/`, so
/// `cargo clean` removes it, and one per test binary. The first call for a `base` in a process
/// empties it, so what a run leaves behind is bounded by one run's worth (the folders used to be
/// keyed by process id under the system temp folder, and repeated runs filled the disk).
pub fn scratch(base: &Path, name: &str) -> PathBuf {
    static EMPTIED: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());
    {
        let mut emptied = EMPTIED.lock().unwrap_or_else(|p| p.into_inner());
        if !emptied.iter().any(|b| b == base) {
            match std::fs::remove_dir_all(base) {
                Ok(()) => {}
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
                Err(e) => panic!("cannot empty the scratch folder {}: {e}", base.display()),
            }
            emptied.push(base.to_path_buf());
        }
    }
    let d = base.join(name);
    std::fs::create_dir_all(&d)
        .unwrap_or_else(|e| panic!("cannot create the scratch folder {}: {e}", d.display()));
    d
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_root_holds_the_workspace_and_its_models() {
        assert!(root().join("Cargo.toml").is_file());
        assert!(model("example2.toml").is_file());
    }
}
