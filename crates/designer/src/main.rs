//! The `designer` command line (clap): design, certify, design-chain, sweep-b, worst-case,
//! export-fmu.
//! `designer --help` and `designer COMMAND --help` print the usage; the manual is docs/designer.md.

use clap::{Args, CommandFactory, Parser, Subcommand};
use designer::DesignError;
use formation_spec::Spec;
use formation_spec::noise::NoiseBox;
use formation_spec::ranges::{self, Range, number};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// A failed job (exit 1); usage errors are clap's (exit 2): the exit codes of docs/designer.md.
struct Failed(String);

/// A flag's value inside its documented range ([`formation_spec::ranges`]): outside it is a usage
/// error that clap reports naming the flag (exit 2), never an error of the spec file.
fn in_range(range: Range) -> impl Fn(&str) -> Result<f64, String> + Clone + Send + Sync {
    move |text| {
        let v: f64 = text
            .trim()
            .parse()
            .map_err(|_| format!("`{text}` is not a number"))?;
        if v.is_finite() && range.contains(v) {
            Ok(v)
        } else {
            Err(format!("{} {}", number(v), range.rule()))
        }
    }
}

/// A count flag (`--points`, `--robots`) inside its documented range, as [`in_range`].
fn count_in(range: Range) -> impl Fn(&str) -> Result<usize, String> + Clone + Send + Sync {
    move |text| {
        let n: usize = text
            .trim()
            .parse()
            .map_err(|_| format!("`{text}`: a whole number that {}", range.rule()))?;
        if range.contains(n as f64) {
            Ok(n)
        } else {
            Err(format!("{n} {}", range.rule()))
        }
    }
}

/// A usage error found after parsing (flags that contradict each other or the spec): clap's
/// format and exit code 2, naming the flags.
fn usage_error(subcommand: &str, msg: String) -> ! {
    let mut cli = Cli::command();
    let mut cmd = cli
        .find_subcommand_mut(subcommand)
        .map(|c| c.clone().bin_name(format!("designer {subcommand}")))
        .unwrap_or(cli);
    cmd.error(clap::error::ErrorKind::ValueValidation, msg)
        .exit()
}

impl From<DesignError> for Failed {
    fn from(e: DesignError) -> Self {
        Failed(e.to_string())
    }
}

impl From<formation_spec::SpecError> for Failed {
    fn from(e: formation_spec::SpecError) -> Self {
        DesignError::from(e).into()
    }
}

/// LMI gain design and certification for leader-follower formation control (Clarabel).
///
/// Results are JSON on stdout, or in FILE with -o. The manual is docs/designer.md.
#[derive(Parser)]
#[command(name = "designer", version, about, long_about = None, propagate_version = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// Where a result goes.
#[derive(Args)]
struct Output {
    /// Write the JSON result to FILE (parent folders are created) instead of stdout. FILE must
    /// be a regular file or not exist (a folder, device, FIFO or symbolic link is refused).
    #[arg(short, long, value_name = "FILE")]
    output: Option<PathBuf>,
}

/// The solver's settings the command line can override.
#[derive(Args)]
struct SolverArgs {
    /// Clarabel's iteration limit (default: the spec's `[solver] max_iter`, else 400).
    #[arg(long, value_name = "N", allow_negative_numbers = true,
          value_parser = clap::value_parser!(u32).range(1..=1_000_000))]
    max_iter: Option<u32>,
}

#[derive(Subcommand)]
enum Command {
    /// Design gains with the spec's `method` (theorem1, theorem2, min-bound).
    Design {
        /// The design spec (TOML; keys in docs/designer.md).
        spec: PathBuf,
        #[command(flatten)]
        out: Output,
        #[command(flatten)]
        solver: SolverArgs,
    },
    /// Certify the K of a JSON file (a designer result or {"K": [[...], ...]}) under the spec.
    Certify {
        /// The design spec (TOML) whose assumptions the certificate is for.
        spec: PathBuf,
        /// The gains: a designer result or any JSON with "K" as rows.
        #[arg(long, value_name = "FILE")]
        gains: PathBuf,
        #[command(flatten)]
        out: Output,
        #[command(flatten)]
        solver: SolverArgs,
    },
    /// Design a platoon of N robots as a whole (Remark 3): per link the gains, the rho it
    /// assumes, the u_max and wheel torque it needs for its follower, the certified bounds.
    DesignChain {
        /// The design spec (TOML) with a `[body]` and `control_period`; its rho is the head's.
        spec: PathBuf,
        /// Number of robots in the chain (the head and N - 1 followers), 2 to 1000.
        #[arg(long, value_name = "N", allow_negative_numbers = true,
              value_parser = count_in(ranges::ROBOTS))]
        robots: usize,
        #[command(flatten)]
        out: Output,
        #[command(flatten)]
        solver: SolverArgs,
    },
    /// Theorem 2 over a range of b (defaults: the spec's b range, else 0.5 to 2 b, 200 points).
    SweepB {
        /// The design spec (TOML), method theorem2 or min-bound.
        spec: PathBuf,
        /// The first b of the sweep, in (0, 10000].
        #[arg(long, value_name = "X", allow_negative_numbers = true,
              value_parser = in_range(ranges::B))]
        from: Option<f64>,
        /// The last b of the sweep, in (0, 10000] and above the first.
        #[arg(long, value_name = "Y", allow_negative_numbers = true,
              value_parser = in_range(ranges::B))]
        to: Option<f64>,
        /// Number of b values, evenly spread, 2 to 100000.
        #[arg(long, value_name = "N", allow_negative_numbers = true,
              value_parser = count_in(ranges::B_POINTS))]
        points: Option<usize>,
        #[command(flatten)]
        out: Output,
        #[command(flatten)]
        solver: SolverArgs,
    },
    /// The exact worst steady-state ||e_p|| of the sampled loop beside the certified bound.
    WorstCase {
        /// The design spec (TOML); it needs `control_period`.
        spec: PathBuf,
        /// The gains: a designer result or any JSON with "K" as rows.
        #[arg(long, value_name = "FILE")]
        gains: PathBuf,
        /// The noise box per channel, the same on both axes (default: |delta_i| <= sqrt(Delta / 2)).
        #[arg(long = "box", value_name = "LO_P,HI_P,LO_V,HI_V", allow_hyphen_values = true,
              value_parser = tightness::parse_box)]
        noise_box: Option<NoiseBox>,
        #[command(flatten)]
        out: Output,
        #[command(flatten)]
        solver: SolverArgs,
    },
    /// Write an FMU with the whole design: K, the limits and the envelope its certificate holds
    /// under (refused when K does not certify under the spec, unless --uncertified).
    ExportFmu {
        /// The gains: a designer result or any JSON with "K" as 2 rows of 4.
        gains: PathBuf,
        /// The design spec the gains certify under (its `control_period`, `[body]`, `u_max`,
        /// `rho` and noise become the FMU's limits and envelope).
        #[arg(long, value_name = "SPEC")]
        spec: Option<PathBuf>,
        /// Export K even if it does not certify (labelled NOT CERTIFIED in the FMU's
        /// description and documentation, without an envelope).
        #[arg(long)]
        uncertified: bool,
        /// The FMU to write.
        #[arg(short, long, value_name = "OUT.fmu")]
        output: PathBuf,
        /// The packed FMU to copy [default: target/fmu/FormationFollower.fmu, under the working
        /// directory or beside the designer's target folder: `make fmu` builds it]
        #[arg(long, value_name = "FMU")]
        base: Option<PathBuf>,
    },
}

impl From<output_guard::GuardError> for Failed {
    fn from(e: output_guard::GuardError) -> Self {
        Failed(e.to_string())
    }
}

/// The output-path rule (output-guard), checked before any work: an existing folder, device,
/// FIFO, socket or symbolic link where the file goes is refused, naming the path and what it is.
fn check_output(path: Option<&Path>) -> Result<(), Failed> {
    Ok(path.map(output_guard::check_file).transpose().map(|_| ())?)
}

fn write_output<T: serde::Serialize>(value: &T, out: &Output) -> Result<(), Failed> {
    let json = serde_json::to_string_pretty(value)
        .map_err(|e| Failed(format!("cannot serialise the result: {e}")))?;
    match &out.output {
        // A partial file in the destination's own folder, renamed over it only when whole (a
        // failed or interrupted write leaves neither a partial result nor a touched older one),
        // with the mode the umask gives; missing folders are created.
        Some(path) => {
            output_guard::write_file(path, format!("{json}\n").as_bytes())?;
            Ok(())
        }
        None => {
            use std::io::Write;
            // A closed pipe (e.g. `| head`) is the reader's choice, not an error worth a panic.
            let _ = writeln!(std::io::stdout().lock(), "{json}");
            Ok(())
        }
    }
}

/// Reads a spec and applies the command line's solver settings over its own.
fn read_spec(path: &Path, solver: &SolverArgs) -> Result<Spec, Failed> {
    let mut spec = Spec::from_file(path)?;
    if let Some(n) = solver.max_iter {
        spec.solver.max_iter = n;
    }
    Ok(spec)
}

/// The b range of `sweep-b`: the flags over the defaults (the spec's b range, else 0.5 to 2 b,
/// 200 points). A range that the flags make empty is a usage error naming them.
fn sweep_range(
    spec: &Spec,
    from: Option<f64>,
    to: Option<f64>,
    points: Option<usize>,
) -> (f64, f64, usize) {
    use formation_spec::spec::BChoice;
    let (d_from, d_to, d_points) = match spec.design.b() {
        Some(BChoice::Range { from, to, points }) => (from, to, points),
        Some(BChoice::One(b)) => (0.5, 2.0 * b, 200),
        None => (0.5, 40.0, 200),
    };
    let (f, t) = (from.unwrap_or(d_from), to.unwrap_or(d_to));
    if t <= f {
        let (spec_from, spec_to) = match spec.design.b() {
            Some(BChoice::Range { .. }) => ("the spec's b_from", "the spec's b_to"),
            Some(BChoice::One(_)) => ("the default", "the default 2 b"),
            None => ("the default", "the default"),
        };
        usage_error(
            "sweep-b",
            match (from, to) {
                (Some(_), Some(_)) => {
                    format!("--to {} must be above --from {}", number(t), number(f))
                }
                (Some(_), None) => format!(
                    "--from {} must be below the sweep's last b, {} ({spec_to}): give --to",
                    number(f),
                    number(t)
                ),
                (None, _) => format!(
                    "--to {} must be above the sweep's first b, {} ({spec_from}): give --from",
                    number(t),
                    number(f)
                ),
            },
        );
    }
    (f, t, points.unwrap_or(d_points))
}

/// The file a command writes, if any (checked before the work starts).
fn output_of(command: &Command) -> Option<&Path> {
    match command {
        Command::Design { out, .. }
        | Command::Certify { out, .. }
        | Command::DesignChain { out, .. }
        | Command::SweepB { out, .. }
        | Command::WorstCase { out, .. } => out.output.as_deref(),
        Command::ExportFmu { output, .. } => Some(output),
    }
}

fn run(command: Command) -> Result<(), Failed> {
    check_output(output_of(&command))?;
    match command {
        Command::Design { spec, out, solver } => {
            let spec = read_spec(&spec, &solver)?;
            write_output(&designer::design(&spec)?, &out)
        }
        Command::Certify {
            spec,
            gains,
            out,
            solver,
        } => {
            let spec = read_spec(&spec, &solver)?;
            let k = designer::read_gains(&gains)?;
            write_output(&designer::certify(&spec, &k)?, &out)
        }
        Command::DesignChain {
            spec,
            robots,
            out,
            solver,
        } => {
            let spec = read_spec(&spec, &solver)?;
            write_output(&designer::design_chain(&spec, robots)?, &out)
        }
        Command::SweepB {
            spec,
            from,
            to,
            points,
            out,
            solver,
        } => {
            let spec = read_spec(&spec, &solver)?;
            let (from, to, points) = sweep_range(&spec, from, to, points);
            let res = designer::sweep_b(&spec, from, to, points)?;
            write_output(&res, &out)
        }
        Command::WorstCase {
            spec,
            gains,
            noise_box,
            out,
            solver,
        } => {
            let spec = read_spec(&spec, &solver)?;
            let k = designer::read_gains(&gains)?;
            write_output(&tightness::report(&spec, &k, noise_box)?, &out)
        }
        Command::ExportFmu {
            gains,
            spec,
            uncertified,
            output,
            base,
        } => {
            let base = base.unwrap_or_else(follower_model::locate::default_fmu);
            export::export_fmu(&gains, spec.as_deref(), uncertified, &base, &output)
        }
    }
}

mod tightness {
    use super::Failed;
    use designer::DesignError;
    use designer::sampled::{SampledBound, sampled_bound};
    use designer::worst_case::{WorstCase, worst_case};
    use formation_spec::Spec;
    use formation_spec::noise::NoiseBox;
    use formation_spec::ranges;
    use nalgebra::DMatrix;
    use serde::Serialize;

    #[derive(Serialize)]
    pub struct Report {
        /// The box the worst case ranges over (lo, hi per channel e_px, e_py, e_vx, e_vy).
        noise_lo: [f64; 4],
        noise_hi: [f64; 4],
        worst_case: WorstCase,
        /// The sampled-loop certificate over the same box, rho and control period: a proven bound
        /// on sup_t ||e_p(t)||, between the samples included (never below worst_case.total).
        sampled: SampledBound,
        /// sampled.e_p_sampled / worst_case.total: how far the sampled-loop bound is above the
        /// worst case (absent when the worst case is zero).
        #[serde(skip_serializing_if = "Option::is_none")]
        sampled_ratio: Option<f64>,
        /// The certified bound for the same gains and assumptions (designer certify); null when
        /// K does not certify under the spec (then `certificate_missing` says why).
        certified_bound: Option<f64>,
        /// worst_case.total / certified_bound: above 1 would be a counterexample to the certificate.
        tightness_ratio: Option<f64>,
        /// Whether the spec's Deltas cover the box (the bound speaks about this box only then);
        /// absent when the spec has no noise bounds.
        #[serde(skip_serializing_if = "Option::is_none")]
        box_covered: Option<bool>,
        /// Why there is no certified bound: K does not certify at the spec's b (and where it does).
        #[serde(skip_serializing_if = "Option::is_none")]
        certificate_missing: Option<String>,
    }

    /// The `--box` value: LO_P,HI_P,LO_V,HI_V (a usage error, exit 2, when malformed).
    pub fn parse_box(text: &str) -> Result<NoiseBox, String> {
        let v: Vec<f64> = text
            .split(',')
            .map(|x| x.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| format!("`{text}`: give four numbers LO_P,HI_P,LO_V,HI_V"))?;
        if v.len() != 4 || v.iter().any(|x| !x.is_finite()) || v[0] > v[1] || v[2] > v[3] {
            return Err(format!("`{text}`: four finite numbers with LO <= HI"));
        }
        // The noise's documented ranges: |position noise| <= 1 m, |velocity noise| <= 10 m/s.
        for (i, (name, range)) in [
            ("LO_P", ranges::POS_BOUND),
            ("HI_P", ranges::POS_BOUND),
            ("LO_V", ranges::VEL_BOUND),
            ("HI_V", ranges::VEL_BOUND),
        ]
        .into_iter()
        .enumerate()
        {
            if !range.contains(v[i].abs()) {
                return Err(format!(
                    "`{text}`: {name} = {}: its magnitude {}",
                    ranges::number(v[i]),
                    range.rule()
                ));
            }
        }
        Ok(NoiseBox {
            lo: [v[0], v[0], v[2], v[2]],
            hi: [v[1], v[1], v[3], v[3]],
        })
    }

    pub fn report(
        spec: &Spec,
        k: &DMatrix<f64>,
        noise_box: Option<NoiseBox>,
    ) -> Result<Report, Failed> {
        let h = spec.control_period.ok_or_else(|| {
            Failed(format!(
                "{}: the worst case is of the sampled loop: give `control_period`",
                spec.origin
            ))
        })?;
        let bx = match (noise_box, spec.noise) {
            (Some(bx), _) => bx,
            (None, Some(n)) => n.enclosed_box(),
            (None, None) => NoiseBox {
                lo: [0.0; 4],
                hi: [0.0; 4],
            },
        };
        let wc = worst_case(&spec.a, &spec.b, k, h, &bx, spec.rho)?;
        let sampled = sampled_bound(&spec.a, &spec.b, k, h, &bx, spec.rho)?;
        // The worst case is a property of the sampled loop alone: it is reported even when K
        // has no certificate under the spec, with the reason in place of the bound.
        let (certified_bound, certificate_missing) = match designer::certify(spec, k) {
            Ok(cert) => (cert.bounds.e_p_bar.or(cert.bounds.r), None),
            Err(e @ DesignError::NotCertified { .. }) => (None, Some(e.to_string())),
            Err(e) => return Err(e.into()),
        };
        Ok(Report {
            noise_lo: bx.lo,
            noise_hi: bx.hi,
            tightness_ratio: certified_bound.map(|c| wc.total / c),
            sampled_ratio: (wc.total > 0.0).then(|| sampled.e_p_sampled / wc.total),
            sampled,
            worst_case: wc,
            certified_bound,
            box_covered: spec.noise.map(|n| n.covers_box(&bx)),
            certificate_missing,
        })
    }
}

mod export {
    use super::Failed;
    use designer::DesignResult;
    use follower_model::vars::Vr;
    use formation_spec::Spec;
    use sha2::{Digest, Sha256};
    use std::path::Path;

    /// The one escaper of every generated XML and HTML file (the packer's).
    use follower_model::description::escape;

    /// What `export-fmu` writes for one design: the start values the design fixed beside K, the
    /// certificate they come with (as JSON, hashed), and whether it certified.
    struct Design {
        values: Vec<(Vr, f64)>,
        certificate: serde_json::Value,
        certified: bool,
    }

    /// The largest ||n_p|| of the spec's noise box: its corner (the envelope's `noise_p`).
    fn noise_corner(spec: &Spec) -> f64 {
        let bx = spec.noise_box();
        let m = |i: usize| bx.lo[i].abs().max(bx.hi[i].abs());
        m(0).hypot(m(1))
    }

    /// The command limits the spec assumed: `u_max` (the spec's key), and from `[body]`
    /// `a_max` = 2 tau_max / (m r_w), `omega_max`, the guard `v_min`.
    fn limits(spec: &Spec) -> Vec<(Vr, f64)> {
        let mut out = Vec::new();
        if let Some(u) = spec.u_limit {
            out.push((Vr::UMax, u));
        }
        if let Some(body) = spec.body {
            if let Some(tau) = body.tau_max {
                let a = formation_spec::body::accel_for_tau_max(tau, body.mass, body.wheel_radius);
                out.push((Vr::AMax, a));
            }
            out.push((Vr::OmegaMax, body.omega_max));
            out.push((Vr::VMin, body.v_min));
        }
        out
    }

    /// The envelope of a certificate `res` of `spec` (docs/fmu.md): h, the speed range of
    /// `[body]` (none without one), the sampled-loop bound where the spec has a period (else the
    /// continuous one), the noise box's corner.
    fn envelope(spec: &Spec, res: &DesignResult) -> Result<[(Vr, f64); 5], Failed> {
        let e_p_bound = match &res.sampled {
            Some(s) => s.e_p_sampled,
            None => res.bounds.e_p_bar.or(res.bounds.r).ok_or_else(|| {
                Failed(format!(
                    "the certificate under {} has no bound on ||e_p|| to watch",
                    spec.origin
                ))
            })?,
        };
        let (speed_min, speed_max) = formation_law::envelope::Envelope::speed_parameters(
            spec.body.map(|b| b.speed_min),
            spec.body.and_then(|b| b.speed_max),
        );
        Ok([
            (Vr::H, spec.control_period.unwrap_or(0.0)),
            (Vr::SpeedMin, speed_min),
            (Vr::SpeedMax, speed_max),
            (Vr::EPBound, e_p_bound),
            (Vr::NoiseP, noise_corner(spec)),
        ])
    }

    /// The design of K under `spec`: certified (every start value) or, with `uncertified`, the
    /// reason it does not certify (K and the spec's limits, no envelope); else the refusal.
    fn design(
        spec_path: &Path,
        spec: &Spec,
        k: &nalgebra::DMatrix<f64>,
        gains: &Path,
        uncertified: bool,
    ) -> Result<Design, Failed> {
        let mut values = limits(spec);
        let name = |vr: Vr| vr.variable().name;
        let limits_json: serde_json::Map<String, serde_json::Value> = values
            .iter()
            .map(|&(vr, x)| (name(vr).to_string(), x.into()))
            .collect();
        let mut certificate = serde_json::json!({
            "spec": spec_path.display().to_string(),
            "gains": gains.display().to_string(),
            "K": designer::linalg::rows(k),
            "limits": limits_json,
            "rho": spec.rho,
            "noise_box": {
                "lo": spec.noise_box().lo,
                "hi": spec.noise_box().hi,
            },
        });
        match designer::certify(spec, k) {
            Ok(res) => {
                let env = envelope(spec, &res)?;
                values.extend(env);
                let c = certificate.as_object_mut().expect("an object");
                c.insert(
                    "method".into(),
                    serde_json::to_value(res.method).unwrap_or_default(),
                );
                c.insert(
                    "continuous".into(),
                    serde_json::to_value(&res.bounds).unwrap_or_default(),
                );
                c.insert(
                    "sampled".into(),
                    serde_json::to_value(&res.sampled).unwrap_or_default(),
                );
                c.insert(
                    "actuators".into(),
                    serde_json::to_value(&res.actuators).unwrap_or_default(),
                );
                c.insert(
                    "envelope".into(),
                    env.iter()
                        .map(|&(vr, x)| (name(vr).to_string(), x.into()))
                        .collect::<serde_json::Map<_, _>>()
                        .into(),
                );
                c.insert("assumptions".into(), res.assumptions.clone().into());
                Ok(Design {
                    values,
                    certificate,
                    certified: true,
                })
            }
            Err(e) if uncertified => {
                let c = certificate.as_object_mut().expect("an object");
                c.insert("not_certified".into(), e.to_string().into());
                Ok(Design {
                    values,
                    certificate,
                    certified: false,
                })
            }
            Err(e) => Err(Failed(format!(
                "refusing to export {}: K does not certify under {}: {e} (--uncertified exports \
                 it anyway, labelled)",
                gains.display(),
                spec_path.display()
            ))),
        }
    }

    /// The sha256 of the certificate's JSON (compact, keys in order), in hex.
    fn content_hash(certificate: &serde_json::Value) -> String {
        let digest = Sha256::digest(certificate.to_string().as_bytes());
        digest.iter().map(|b| format!("{b:02x}")).collect()
    }

    /// The documentation note: the certificate (or why there is none), the assumptions, the
    /// spec, the content hash.
    fn note(d: &Design, hash: &str) -> String {
        let c = &d.certificate;
        let text = |key: &str| c.get(key).and_then(|v| v.as_str()).unwrap_or("");
        let mut rows = String::new();
        let mut row = |label: &str, value: String| {
            rows.push_str(&format!(
                "<tr><td>{}</td><td>{}</td></tr>\n",
                escape(label),
                escape(&value)
            ));
        };
        let num = |v: Option<&serde_json::Value>| v.and_then(|x| x.as_f64());
        let cont = c.get("continuous");
        for (key, label) in [
            ("r", "continuous: radius r of (15) on ||e|| (m)"),
            (
                "e_p_bar",
                "continuous: bound e_p_bar of (38) on ||e_p|| (m)",
            ),
            (
                "e_v_bar",
                "continuous: velocity bound, Remark 5 with xi (m/s)",
            ),
            ("b", "continuous: Theorem 2's b"),
        ] {
            if let Some(x) = num(cont.and_then(|b| b.get(key))) {
                row(label, format!("{x:.6e}"));
            }
        }
        if let Some(x) = num(c.get("sampled").and_then(|s| s.get("e_p_sampled"))) {
            row(
                "sampled loop at h: bound on sup ||e_p|| (m)",
                format!("{x:.6e}"),
            );
        }
        if let Some(a) = c.get("actuators").filter(|a| !a.is_null()) {
            let holds = a.get("holds").and_then(|h| h.as_bool()) == Some(true);
            row(
                "actuators ([body])",
                if holds {
                    "every limit holds"
                } else {
                    "a limit binds"
                }
                .into(),
            );
        }
        if let Some(env) = c.get("envelope").and_then(|e| e.as_object()) {
            for (k, v) in env {
                row(&format!("envelope: {k}"), v.to_string());
            }
        }
        if let Some(l) = c.get("limits").and_then(|e| e.as_object()) {
            for (k, v) in l {
                row(&format!("limit: {k}"), v.to_string());
            }
        }
        row(
            "rho (m/s2)",
            c.get("rho").map(|v| v.to_string()).unwrap_or_default(),
        );
        row(
            "noise box (lo, hi per e_px, e_py, e_vx, e_vy)",
            c.get("noise_box")
                .map(|v| v.to_string())
                .unwrap_or_default(),
        );
        let assumptions: String = c
            .get("assumptions")
            .and_then(|a| a.as_array())
            .map(|a| {
                a.iter()
                    .filter_map(|x| x.as_str())
                    .map(|x| format!("<li>{}</li>", escape(x)))
                    .collect()
            })
            .unwrap_or_default();
        let verdict = if d.certified {
            "<b>certified</b>: the figures below hold under the assumptions listed (the FMU \
             watches them: <code>in_envelope</code>, <code>envelope_flags</code>)"
                .to_string()
        } else {
            format!(
                "<b>NOT certified</b> (exported with --uncertified): {}",
                escape(text("not_certified"))
            )
        };
        format!(
            "<h2>Certificate</h2>\n<p>K from <code>{}</code> under the spec <code>{}</code>: \
             {verdict}.</p>\n<table>\n{rows}</table>\n<ul>{assumptions}</ul>\n\
             <p>Content hash (sha256 of the certificate's JSON): <code>{hash}</code></p>\n",
            escape(text("gains")),
            escape(text("spec")),
        )
    }

    /// Writes a copy of the base FMU with every start value the design fixed under `spec`
    /// (K, the limits, the envelope) and the certificate in its documentation; a K that does
    /// not certify is refused unless `uncertified` (then labelled in the description attribute
    /// and the documentation, without an envelope).
    pub fn export_fmu(
        gains: &Path,
        spec_path: Option<&Path>,
        uncertified: bool,
        base: &Path,
        out: &Path,
    ) -> Result<(), Failed> {
        let (k, _) = designer::gains::read_gains_file(gains)?;
        let origin = gains.display().to_string();
        let rows = formation_spec::check::Checker::<designer::DesignError>::new(&origin)
            .follower_gain("K", &designer::linalg::rows(&k))?;
        let d = match spec_path {
            Some(path) => {
                let spec = Spec::from_file(path)?;
                design(path, &spec, &k, gains, uncertified)?
            }
            None if uncertified => Design {
                values: vec![],
                certificate: serde_json::json!({
                    "gains": origin,
                    "spec": "",
                    "not_certified": "no --spec: no certificate was checked",
                }),
                certified: false,
            },
            None => {
                return Err(Failed(format!(
                    "export-fmu {origin}: give --spec SPEC (the design spec the gains certify \
                     under), or --uncertified to export K without a certificate"
                )));
            }
        };
        if !base.exists() {
            return Err(Failed(format!(
                "base FMU {} does not exist: run `make fmu` first or pass --base",
                base.display()
            )));
        }
        let hash = content_hash(&d.certificate);
        let label = (!d.certified)
            .then_some("NOT CERTIFIED: K was exported with --uncertified (see the documentation)");
        // The packer writes into the partial file's path (its own scratch file beside it is
        // named after it, so a signal removes both); the commit renames it over `out`.
        let mut partial = output_guard::PartialFile::create(out)?;
        partial.close();
        follower_model::pack::export_design(
            base,
            rows,
            &d.values,
            &note(&d, &hash),
            label,
            partial.path(),
        )
        .map_err(|e| Failed(e.to_string()))?;
        partial.commit()?;
        Ok(())
    }
}

fn main() -> ExitCode {
    // SIGINT / SIGTERM at any moment: the partial outputs are removed, one line, exit 130 / 143.
    output_guard::install();
    // clap prints --help / --version (exit 0) and usage errors (exit 2) itself.
    let cli = Cli::parse();
    match run(cli.command) {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failed(msg)) => {
            // Not eprintln!: a closed stderr (`2>&1 | head -c 10`) must not turn exit 1 into a
            // panic's 101.
            use std::io::Write;
            let _ = writeln!(std::io::stderr().lock(), "designer: error: {msg}");
            ExitCode::from(1)
        }
    }
}
