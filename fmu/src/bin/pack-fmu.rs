//! `pack-fmu [--fmi 2|3] --lib [PLATFORM=]PATH ... -o OUT.fmu`: packs the follower FMU with the
//! default start values (K1, Example 1's d(t)), FMI 2.0 (default) or FMI 3.0, with one binary per
//! `--lib` (PLATFORM an FMI 3.0 platform tuple; a bare PATH is x86_64-linux).

use clap::Parser;
use fmu::pack::{FmiVersion, Lib};
use std::path::PathBuf;
use std::process::ExitCode;

/// Packs the follower FMU with the default start values (K1, Example 1's d(t)).
#[derive(Parser)]
#[command(name = "pack-fmu", version)]
struct Args {
    /// The FMI version of the FMU: 2 (FMI 2.0, binaries/linux64, win64, darwin64) or 3 (FMI 3.0,
    /// binaries/PLATFORM-TUPLE)
    #[arg(long = "fmi", value_name = "2|3", default_value = "2")]
    fmi: String,
    /// A binary of the follower's cdylib (cargo's libformation_follower.so / .dll / .dylib), as
    /// PLATFORM=PATH with PLATFORM one of x86_64-linux, aarch64-linux, x86_64-windows,
    /// x86_64-darwin, aarch64-darwin, or a bare PATH for x86_64-linux; repeat for more
    /// platforms (one binary per platform; FMI 2.0 has no aarch64-linux)
    #[arg(long = "lib", value_name = "[PLATFORM=]PATH", required = true)]
    libs: Vec<String>,
    /// The .fmu to write
    #[arg(short = 'o', long = "output", value_name = "OUT.fmu")]
    out: PathBuf,
}

fn run(args: &Args) -> Result<(), fmu::pack::PackError> {
    let version = FmiVersion::from_arg(&args.fmi)?;
    let libs = args
        .libs
        .iter()
        .map(|s| s.parse::<Lib>())
        .collect::<Result<Vec<_>, _>>()?;
    fmu::pack::pack_fmu(version, &libs, &args.out)
}

fn main() -> ExitCode {
    // clap prints --help / --version (exit 0) and usage errors (exit 2) itself.
    let args = Args::parse();
    match run(&args) {
        Ok(()) => {
            println!("pack-fmu: wrote {}", args.out.display());
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("pack-fmu: {e}");
            ExitCode::FAILURE
        }
    }
}
