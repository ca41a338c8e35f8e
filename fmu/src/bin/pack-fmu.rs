//! `pack-fmu --lib target/release/libformation_follower.so -o target/fmu/FormationFollower.fmu`:
//! packs the FMU with the default start values (K1, Example 1's d(t)).

use std::path::PathBuf;
use std::process::ExitCode;

const USAGE: &str = "usage: pack-fmu --lib PATH/libformation_follower.so -o OUT.fmu";

fn parse(args: &[String]) -> Result<(PathBuf, PathBuf), String> {
    let (mut lib, mut out) = (None, None);
    let mut it = args.iter();
    while let Some(a) = it.next() {
        let slot = match a.as_str() {
            "--lib" => &mut lib,
            "-o" | "--output" => &mut out,
            "-h" | "--help" => return Err(USAGE.to_string()),
            other => return Err(format!("unknown argument `{other}`\n{USAGE}")),
        };
        let value = it
            .next()
            .ok_or_else(|| format!("`{a}` needs a value\n{USAGE}"))?;
        *slot = Some(PathBuf::from(value));
    }
    match (lib, out) {
        (Some(l), Some(o)) => Ok((l, o)),
        _ => Err(format!("both --lib and -o are required\n{USAGE}")),
    }
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (lib, out) = match parse(&args) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("pack-fmu: {e}");
            return ExitCode::from(2);
        }
    };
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
