//! `pack-fmu [--fmi 2|3] --lib [PLATFORM=]PATH ... -o OUT.fmu`: packs the follower FMU with the
//! default start values (K1, Example 1's d(t)), FMI 2.0 (default) or FMI 3.0, with one binary per
//! `--lib` (PLATFORM an FMI 3.0 platform tuple; a bare PATH is x86_64-linux).
//!
//! `-o` follows the output-path rule of every command (output-guard, as `designer -o`): an
//! existing folder, device, FIFO, socket or symbolic link is refused before anything is read,
//! naming the path and what it is; the FMU is written into a partial file beside OUT and renamed
//! over it when whole (mode per umask); SIGINT / SIGTERM remove the partial file. Exit 0 done,
//! 1 refused or failed (`pack-fmu: error: ...`, OUT left as it was), 2 usage (clap's), 130 / 143
//! interrupted.

use clap::Parser;
use follower_model::pack::{FmiVersion, Lib};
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
    /// The .fmu to write (a regular file, replaced, or a path that does not exist yet; a
    /// folder, device, FIFO, socket or symbolic link is refused)
    #[arg(short = 'o', long = "output", value_name = "OUT.fmu")]
    out: PathBuf,
}

fn run(args: &Args) -> Result<(), follower_model::pack::PackError> {
    let version = FmiVersion::from_arg(&args.fmi)?;
    let libs = args
        .libs
        .iter()
        .map(|s| s.parse::<Lib>())
        .collect::<Result<Vec<_>, _>>()?;
    follower_model::pack::pack_fmu(version, &libs, &args.out)
}

fn main() -> ExitCode {
    // SIGINT / SIGTERM at any moment: the partial output is removed, one line, exit 130 / 143.
    output_guard::install();
    // clap prints --help / --version (exit 0) and usage errors (exit 2) itself.
    let args = Args::parse();
    // Not println! / eprintln!: a closed stdout or stderr must not turn exit 0 or 1 into a
    // panic's 101.
    use std::io::Write;
    match run(&args) {
        Ok(()) => {
            let _ = writeln!(
                std::io::stdout().lock(),
                "pack-fmu: wrote {}",
                args.out.display()
            );
            ExitCode::SUCCESS
        }
        Err(e) => {
            let _ = writeln!(std::io::stderr().lock(), "pack-fmu: error: {e}");
            ExitCode::from(1)
        }
    }
}
