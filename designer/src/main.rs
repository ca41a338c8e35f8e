//! The `designer` command line: design, certify, sweep-b, export-fmu (see `designer --help`).

use designer::{DesignError, Spec, linalg};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

const USAGE: &str = "\
designer: LMI gain design and certification for leader-follower formation control

usage:
  designer design SPEC.toml [-o FILE]                 design with the spec's `method`
  designer certify SPEC.toml --gains FILE [-o FILE]   certify the K of a JSON file ({\"K\": [[...], ...]})
  designer sweep-b SPEC.toml [--from X] [--to Y] [--points N] [-o FILE]
                                                      Theorem 2 over b (defaults: the spec's b range, else
                                                      0.5 to 2 b_spec, 200 points)
  designer worst-case SPEC.toml --gains FILE [--box LO_P,HI_P,LO_V,HI_V] [-o FILE]
                                                      the exact worst steady-state ||e_p|| of the sampled
                                                      loop (peak-to-peak gain) beside the certified bound;
                                                      the box defaults to |delta| <= the spec's bounds
  designer export-fmu GAINS.json -o OUT.fmu [--base FMU]
                                                      an FMU whose K start values are the designed gains
                                                      (base: target/fmu/FormationFollower.fmu)

Results are JSON on stdout, or in FILE with -o.";

/// A command-line error: usage (exit 2) or a failed job (exit 1).
enum CliError {
    Usage(String),
    Failed(String),
}

impl From<DesignError> for CliError {
    fn from(e: DesignError) -> Self {
        CliError::Failed(e.to_string())
    }
}

struct Args {
    positional: Vec<String>,
    options: Vec<(String, String)>,
}

impl Args {
    fn parse(raw: &[String]) -> Result<Args, CliError> {
        let mut positional = Vec::new();
        let mut options = Vec::new();
        let mut it = raw.iter();
        while let Some(a) = it.next() {
            if a.starts_with('-') && a.len() > 1 && a.parse::<f64>().is_err() {
                let value = it
                    .next()
                    .ok_or_else(|| CliError::Usage(format!("option {a} needs a value")))?;
                options.push((a.clone(), value.clone()));
            } else {
                positional.push(a.clone());
            }
        }
        Ok(Args {
            positional,
            options,
        })
    }

    fn take(&mut self, names: &[&str]) -> Option<String> {
        let i = self
            .options
            .iter()
            .position(|(k, _)| names.contains(&k.as_str()))?;
        Some(self.options.remove(i).1)
    }

    fn number<T: std::str::FromStr>(&mut self, name: &str) -> Result<Option<T>, CliError> {
        match self.take(&[name]) {
            None => Ok(None),
            Some(v) => v.parse().map(Some).map_err(|_| {
                CliError::Usage(format!("option {name}: `{v}` is not a valid number"))
            }),
        }
    }

    fn finish(self, nargs: usize) -> Result<Vec<String>, CliError> {
        if let Some((k, _)) = self.options.first() {
            return Err(CliError::Usage(format!("unknown option {k}")));
        }
        if self.positional.len() != nargs {
            return Err(CliError::Usage(format!(
                "expected {nargs} argument(s), got {}: {:?}",
                self.positional.len(),
                self.positional
            )));
        }
        Ok(self.positional)
    }
}

fn write_output(json: &str, out: Option<String>) -> Result<(), CliError> {
    match out {
        Some(path) => {
            if let Some(dir) = Path::new(&path)
                .parent()
                .filter(|d| !d.as_os_str().is_empty())
            {
                std::fs::create_dir_all(dir)
                    .map_err(|e| CliError::Failed(format!("{}: {e}", dir.display())))?;
            }
            std::fs::write(&path, format!("{json}\n"))
                .map_err(|e| CliError::Failed(format!("{path}: cannot write: {e}")))
        }
        None => {
            use std::io::Write;
            // A closed pipe (e.g. `| head`) is the reader's choice, not an error worth a panic.
            let _ = writeln!(std::io::stdout().lock(), "{json}");
            Ok(())
        }
    }
}

fn to_json<T: serde::Serialize>(v: &T) -> Result<String, CliError> {
    serde_json::to_string_pretty(v)
        .map_err(|e| CliError::Failed(format!("cannot serialise the result: {e}")))
}

/// Reads `K` (rows) from a gains JSON file (a designer result or `{"K": [[...]]}`).
fn read_gains(path: &str) -> Result<nalgebra::DMatrix<f64>, CliError> {
    let fail = |msg: String| CliError::Failed(format!("{path}: {msg}"));
    let text =
        std::fs::read_to_string(path).map_err(|e| fail(format!("cannot read the gains: {e}")))?;
    let v: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| fail(format!("not valid JSON: {e}")))?;
    let rows = v
        .get("K")
        .ok_or_else(|| fail("no key `K` (the gain matrix as rows)".to_string()))?;
    let rows: Vec<Vec<f64>> = serde_json::from_value(rows.clone())
        .map_err(|e| fail(format!("`K` must be an array of rows of numbers: {e}")))?;
    if rows.is_empty()
        || rows
            .iter()
            .any(|r| r.len() != rows[0].len() || r.is_empty())
    {
        return Err(fail(
            "`K` must have at least one row, all rows of the same non-zero length".to_string(),
        ));
    }
    Ok(linalg::from_rows(&rows))
}

fn run(raw: &[String]) -> Result<(), CliError> {
    let Some((command, rest)) = raw.split_first() else {
        return Err(CliError::Usage("no command given".to_string()));
    };
    let mut args = Args::parse(rest)?;
    match command.as_str() {
        "design" => {
            let out = args.take(&["-o", "--output"]);
            let spec = Spec::from_file(Path::new(&args.finish(1)?[0]))?;
            write_output(&to_json(&designer::design(&spec)?)?, out)
        }
        "certify" => {
            let out = args.take(&["-o", "--output"]);
            let gains = args
                .take(&["--gains"])
                .ok_or_else(|| CliError::Usage("certify needs --gains FILE".to_string()))?;
            let spec = Spec::from_file(Path::new(&args.finish(1)?[0]))?;
            let k = read_gains(&gains)?;
            write_output(&to_json(&designer::certify(&spec, &k)?)?, out)
        }
        "sweep-b" => {
            let out = args.take(&["-o", "--output"]);
            let from = args.number::<f64>("--from")?;
            let to = args.number::<f64>("--to")?;
            let points = args.number::<usize>("--points")?;
            let spec = Spec::from_file(Path::new(&args.finish(1)?[0]))?;
            let (d_from, d_to, d_points) = match spec.b_choice {
                Some(designer::spec::BChoice::Range { from, to, points }) => (from, to, points),
                Some(designer::spec::BChoice::One(b)) => (0.5, 2.0 * b, 200),
                None => (0.5, 40.0, 200),
            };
            let res = designer::sweep_b(
                &spec,
                from.unwrap_or(d_from),
                to.unwrap_or(d_to),
                points.unwrap_or(d_points),
            )?;
            write_output(&to_json(&res)?, out)
        }
        "worst-case" => {
            let out = args.take(&["-o", "--output"]);
            let gains = args
                .take(&["--gains"])
                .ok_or_else(|| CliError::Usage("worst-case needs --gains FILE".to_string()))?;
            let noise_box = args.take(&["--box"]);
            let spec = Spec::from_file(Path::new(&args.finish(1)?[0]))?;
            let k = read_gains(&gains)?;
            write_output(
                &to_json(&tightness::report(&spec, &k, noise_box.as_deref())?)?,
                out,
            )
        }
        "export-fmu" => {
            let out = args
                .take(&["-o", "--output"])
                .ok_or_else(|| CliError::Usage("export-fmu needs -o OUT.fmu".to_string()))?;
            let base = PathBuf::from(
                args.take(&["--base"])
                    .unwrap_or_else(|| "target/fmu/FormationFollower.fmu".to_string()),
            );
            let gains = args.finish(1)?.remove(0);
            export::export_fmu(&gains, &base, Path::new(&out))
        }
        "-h" | "--help" | "help" => {
            println!("{USAGE}");
            Ok(())
        }
        other => Err(CliError::Usage(format!("unknown command `{other}`"))),
    }
}

mod tightness {
    use super::CliError;
    use designer::Spec;
    use designer::worst_case::{NoiseBox, WorstCase, worst_case};
    use nalgebra::DMatrix;
    use serde::Serialize;

    #[derive(Serialize)]
    pub struct Report {
        /// The box the worst case ranges over (lo, hi per channel e_px, e_py, e_vx, e_vy).
        noise_lo: [f64; 4],
        noise_hi: [f64; 4],
        worst_case: WorstCase,
        /// The certified bound for the same gains and assumptions (designer certify).
        certified_bound: f64,
        /// worst_case.total / certified_bound: above 1 would be a counterexample to the certificate.
        tightness_ratio: f64,
    }

    fn parse_box(text: &str) -> Result<NoiseBox, CliError> {
        let v: Vec<f64> = text
            .split(',')
            .map(|x| x.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| {
                CliError::Usage(format!(
                    "--box `{text}`: give four numbers LO_P,HI_P,LO_V,HI_V"
                ))
            })?;
        if v.len() != 4 || v.iter().any(|x| !x.is_finite()) || v[0] > v[1] || v[2] > v[3] {
            return Err(CliError::Usage(format!(
                "--box `{text}`: four finite numbers with LO <= HI"
            )));
        }
        Ok(NoiseBox {
            lo: [v[0], v[0], v[2], v[2]],
            hi: [v[1], v[1], v[3], v[3]],
        })
    }

    pub fn report(
        spec: &Spec,
        k: &DMatrix<f64>,
        noise_box: Option<&str>,
    ) -> Result<Report, CliError> {
        let h = spec.control_period.ok_or_else(|| {
            CliError::Failed(format!(
                "{}: the worst case is of the sampled loop: give `control_period`",
                spec.origin
            ))
        })?;
        let bx = match (noise_box, spec.noise) {
            (Some(text), _) => parse_box(text)?,
            (None, Some(n)) => {
                // The box that the norm bound Delta encloses per component: |delta_i| <= sqrt(Delta / 2).
                let (p, v) = ((n.delta_ep / 2.0).sqrt(), (n.delta_ev / 2.0).sqrt());
                NoiseBox {
                    lo: [-p, -p, -v, -v],
                    hi: [p, p, v, v],
                }
            }
            (None, None) => NoiseBox {
                lo: [0.0; 4],
                hi: [0.0; 4],
            },
        };
        let wc = worst_case(&spec.a, &spec.b, k, h, &bx, spec.rho)?;
        let cert = designer::certify(spec, k)?;
        let certified_bound = cert.bounds.e_p_bar.or(cert.bounds.r).unwrap_or(f64::NAN);
        Ok(Report {
            noise_lo: bx.lo,
            noise_hi: bx.hi,
            tightness_ratio: wc.total / certified_bound,
            worst_case: wc,
            certified_bound,
        })
    }
}

mod export {
    use super::{CliError, read_gains};
    use std::path::Path;

    fn escape(s: &str) -> String {
        s.replace('&', "&amp;")
            .replace('<', "&lt;")
            .replace('>', "&gt;")
    }

    /// The documentation note: the certified bounds and the assumptions behind them.
    fn note(v: &serde_json::Value, gains: &str) -> String {
        let mut rows = String::new();
        let bounds = v.get("bounds").and_then(|b| b.as_object());
        for (key, label) in [
            ("r", "radius r of (15) on ||e|| (m)"),
            ("e_p_bar", "bound e_p_bar of (38) on ||e_p|| (m)"),
            ("e_v_bar", "velocity bound, Remark 5 with xi (m/s)"),
            ("b", "Theorem 2's b"),
        ] {
            if let Some(x) = bounds.and_then(|b| b.get(key)).and_then(|x| x.as_f64()) {
                rows.push_str(&format!("<tr><td>{label}</td><td>{x:.6e}</td></tr>\n"));
            }
        }
        let method = v
            .get("method")
            .and_then(|m| m.as_str())
            .unwrap_or("(not a designer result)");
        let certified = v
            .get("certified")
            .and_then(|c| c.as_bool())
            .unwrap_or(false);
        let assumptions: String = v
            .get("assumptions")
            .and_then(|a| a.as_array())
            .map(|a| {
                a.iter()
                    .filter_map(|x| x.as_str())
                    .map(|x| format!("<li>{}</li>", escape(x)))
                    .collect()
            })
            .unwrap_or_default();
        format!(
            "<h2>Designed gains</h2>\n<p>K from <code>{}</code> (designer method <code>{}</code>); \
             certified: <b>{}</b>.</p>\n<table>\n{rows}</table>\n<ul>{assumptions}</ul>\n",
            escape(gains),
            escape(method),
            if certified {
                "yes"
            } else {
                "no (see the assumptions)"
            }
        )
    }

    /// Writes a copy of the base FMU whose K start values are the gains of `gains` (a designer
    /// result, or any JSON with `K` as 2 rows of 4) and whose documentation records the bounds.
    pub fn export_fmu(gains: &str, base: &Path, out: &Path) -> Result<(), CliError> {
        let k = read_gains(gains)?;
        if k.shape() != (2, 4) {
            return Err(CliError::Failed(format!(
                "{gains}: `K` is {} x {}; the FMU's controller takes a 2 x 4 K (two axes, e = (e_p, e_v))",
                k.nrows(),
                k.ncols()
            )));
        }
        let text = std::fs::read_to_string(gains)
            .map_err(|e| CliError::Failed(format!("{gains}: {e}")))?;
        let v: serde_json::Value =
            serde_json::from_str(&text).map_err(|e| CliError::Failed(format!("{gains}: {e}")))?;
        if !base.exists() {
            return Err(CliError::Failed(format!(
                "base FMU {} does not exist: run `make fmu` first or pass --base",
                base.display()
            )));
        }
        let rows = [
            [k[(0, 0)], k[(0, 1)], k[(0, 2)], k[(0, 3)]],
            [k[(1, 0)], k[(1, 1)], k[(1, 2)], k[(1, 3)]],
        ];
        if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir)
                .map_err(|e| CliError::Failed(format!("{}: {e}", dir.display())))?;
        }
        fmu::pack::export_with_gains(base, rows, &note(&v, gains), out)
            .map_err(|e| CliError::Failed(e.to_string()))
    }
}

fn main() -> ExitCode {
    let raw: Vec<String> = std::env::args().skip(1).collect();
    match run(&raw) {
        Ok(()) => ExitCode::SUCCESS,
        Err(CliError::Usage(msg)) => {
            eprintln!("designer: {msg}\n\n{USAGE}");
            ExitCode::from(2)
        }
        Err(CliError::Failed(msg)) => {
            eprintln!("designer: error: {msg}");
            ExitCode::from(1)
        }
    }
}
