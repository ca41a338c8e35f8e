//! `pack-fmu --lib target/release/libformation_follower.so -o target/fmu/FormationFollower.fmu`:
//! packs the FMU with the default start values (K1, Example 1's d(t)).

use clap::Parser;
use std::path::PathBuf;
use std::process::ExitCode;

/// Packs the follower FMU with the default start values (K1, Example 1's d(t)).
#[derive(Parser)]
#[command(name = "pack-fmu", version)]
struct Args {
    /// The follower's cdylib (cargo's libformation_follower.so), packed as
    /// binaries/linux64/FormationFollower.so
    #[arg(long, value_name = "PATH")]
    lib: PathBuf,
    /// The .fmu to write
    #[arg(short = 'o', long = "output", value_name = "OUT.fmu")]
    out: PathBuf,
}

fn main() -> ExitCode {
    // clap prints --help / --version (exit 0) and usage errors (exit 2) itself.
    let Args { lib, out } = Args::parse();
    match fmu::pack::pack(&lib, &out) {
        Ok(()) => {
            println!("pack-fmu: wrote {}", out.display());
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("pack-fmu: {e}");
            ExitCode::FAILURE
        }
    }
}
