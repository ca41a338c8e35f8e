//! What the command-line tests share: running the binary, the models, a scratch folder and the
//! JSON on stdout.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub fn designer(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_designer"))
        .args(args)
        .output()
        .expect("run designer")
}

pub fn model(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../models")
        .join(name)
        .display()
        .to_string()
}

/// A path `NAME` in this test binary's scratch folder, `target/tmp/<test binary>/cli`
/// (formation-testkit's).
pub fn scratch(name: &str) -> PathBuf {
    let base = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join(env!("CARGO_CRATE_NAME"));
    formation_testkit::scratch(&base, "cli").join(name)
}

pub fn json(out: &Output) -> Value {
    assert!(
        out.status.success(),
        "designer failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("stdout is JSON")
}
