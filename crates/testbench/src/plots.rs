//! The run's figures (PNG, plotters), in the style of the paper's Figures 2-8:
//! per follower the relative position against d(t) per axis (Figs. 2, 3, 6), the velocity
//! error e_v (Figs. 4, 7) and ||e_p|| against the certified bound; the planar paths of all robots
//! with the leader's reference (Figs. 5, 8).

use crate::observers::SeriesPoint;
use crate::run::RunOutput;
use crate::summary::FollowerSummary;
use formation_sim::error::SimError;
use formation_sim::scenario::Scenario;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// One PNG written next to the report.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// File name inside the run's folder.
    pub file: String,
    pub caption: String,
}

const W: u32 = 900;
const H: u32 = 520;

/// plotters' errors come boxed without `Send`: the source is their text.
fn plot_error(path: &Path, e: impl std::fmt::Display) -> SimError {
    SimError::Output {
        path: path.display().to_string(),
        context: "plot: ".into(),
        source: Some(e.to_string().into()),
    }
}

/// Padded [min, max] of the values (never empty).
fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    let pad = ((hi - lo) * 0.05).max(1e-9 * (1.0 + lo.abs().max(hi.abs())));
    (lo - pad, hi + pad)
}

/// Tick labels: plain for ordinary magnitudes, scientific for small ones.
fn tick(v: f64) -> String {
    if v == 0.0 || v.abs() >= 1e-2 {
        format!("{v:.3}")
    } else {
        format!("{v:.2e}")
    }
}

type Area<'a> = DrawingArea<BitMapBackend<'a>, Shift>;

/// A labelled, coloured line of (t, value) points.
type Line<'a> = (&'a str, RGBColor, Vec<(f64, f64)>);

/// Lines over time in one panel.
fn time_panel(
    area: &Area,
    title: &str,
    y_label: &str,
    lines: &[Line],
) -> Result<(), Box<dyn std::error::Error>> {
    let t_max = lines
        .iter()
        .flat_map(|l| l.2.iter().map(|p| p.0))
        .fold(0.0, f64::max);
    let (lo, hi) = range(lines.iter().flat_map(|l| l.2.iter().map(|p| p.1)));
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 18))
        .margin(8)
        .x_label_area_size(36)
        .y_label_area_size(70)
        .build_cartesian_2d(0.0..t_max.max(1e-9), lo..hi)?;
    chart
        .configure_mesh()
        .x_desc("t [s]")
        .y_desc(y_label)
        .y_label_formatter(&|v| tick(*v))
        .draw()?;
    for (label, color, pts) in lines {
        let c = *color;
        chart
            .draw_series(LineSeries::new(pts.iter().copied(), c.stroke_width(2)))?
            .label(*label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()?;
    Ok(())
}

fn relative_position(
    path: &Path,
    name: &str,
    s: &[SeriesPoint],
) -> Result<(), Box<dyn std::error::Error>> {
    let root = BitMapBackend::new(path, (W, H + 200)).into_drawing_area();
    root.fill(&WHITE)?;
    let panels = root.split_evenly((2, 1));
    for (axis, area) in panels.iter().enumerate() {
        let label = ["x", "y"][axis];
        time_panel(
            area,
            &format!("{name}: relative position along {label} against d_{label}(t)"),
            &format!("{label}_f - {label}_l [m]"),
            &[
                (
                    "desired d(t)",
                    RED,
                    s.iter().map(|p| (p.t, p.d[axis])).collect(),
                ),
                (
                    "measured relative position",
                    BLUE,
                    s.iter().map(|p| (p.t, p.rel[axis])).collect(),
                ),
            ],
        )?;
    }
    root.present()?;
    Ok(())
}

fn velocity_error(
    path: &Path,
    name: &str,
    s: &[SeriesPoint],
) -> Result<(), Box<dyn std::error::Error>> {
    let root = BitMapBackend::new(path, (W, H)).into_drawing_area();
    root.fill(&WHITE)?;
    time_panel(
        &root,
        &format!("{name}: velocity error e_v"),
        "e_v [m/s]",
        &[
            ("e_vx", BLUE, s.iter().map(|p| (p.t, p.e_v[0])).collect()),
            ("e_vy", RED, s.iter().map(|p| (p.t, p.e_v[1])).collect()),
        ],
    )?;
    root.present()?;
    Ok(())
}

fn error_norm(
    path: &Path,
    f: &FollowerSummary,
    s: &[SeriesPoint],
) -> Result<(), Box<dyn std::error::Error>> {
    let root = BitMapBackend::new(path, (W, H)).into_drawing_area();
    root.fill(&WHITE)?;
    let raw: Vec<(f64, f64)> = s
        .iter()
        .map(|p| {
            let e = p.e_p();
            (p.t, e[0].hypot(e[1]))
        })
        .collect();
    let t_max = raw.last().map_or(1.0, |p| p.0).max(1e-9);
    let bounds: Vec<f64> = [f.bound, f.sampled_bound].into_iter().flatten().collect();
    let hi = raw
        .iter()
        .map(|p| p.1)
        .chain(bounds.iter().copied())
        .fold(0.0, f64::max)
        .max(1e-12);
    // The axis's floor: the smallest error of the run, but at most three decades below the
    // largest bound (or the largest error): a start exactly on the formation (||e_p|| = 0 at
    // t = 0) no longer stretches the axis down to 1e-12.
    let floor = bounds.iter().copied().fold(0.0, f64::max).max(hi / 100.0) * 1e-3;
    let lo = raw
        .iter()
        .map(|p| p.1)
        .filter(|e| *e > 0.0)
        .fold(f64::INFINITY, f64::min)
        .max(floor)
        .min(hi / 10.0)
        / 2.0;
    let hi = hi * 2.0;
    let pts: Vec<(f64, f64)> = raw.iter().map(|&(t, e)| (t, e.max(lo))).collect();
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!("{}: ||e_p|| against the certified bound", f.name),
            ("sans-serif", 18),
        )
        .margin(8)
        .x_label_area_size(36)
        .y_label_area_size(70)
        .build_cartesian_2d(0.0..t_max, (lo..hi).log_scale())?;
    chart
        .configure_mesh()
        .x_desc("t [s]")
        .y_desc("||e_p|| [m]")
        .y_label_formatter(&|v| format!("{v:.0e}"))
        .draw()?;
    if let Some(w) = f.steady_window {
        chart.draw_series(std::iter::once(Rectangle::new(
            [(w.from, lo), (w.to, hi)],
            RGBColor(220, 240, 220).filled(),
        )))?;
    }
    chart
        .draw_series(LineSeries::new(pts, BLUE.stroke_width(2)))?
        .label("||e_p||")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE.stroke_width(2)));
    if let Some(b) = f.bound {
        chart
            .draw_series(LineSeries::new(
                vec![(0.0, b), (t_max, b)],
                RED.stroke_width(2),
            ))?
            .label(format!("certified bound {b:.3e} m"))
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED.stroke_width(2)));
    }
    let orange = RGBColor(230, 130, 0);
    if let Some(b) = f.sampled_bound {
        chart
            .draw_series(LineSeries::new(
                vec![(0.0, b), (t_max, b)],
                orange.stroke_width(2),
            ))?
            .label(format!("sampled bound {b:.3e} m"))
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], orange.stroke_width(2))
            });
    }
    // Where the transient comes down across the bound for the last time: the bound is a
    // statement about the steady state, not about the transient above it.
    if let Some(b) = f.sampled_bound.or(f.bound) {
        let crossing = raw
            .windows(2)
            .rposition(|w| w[0].1 > b && w[1].1 <= b)
            .map(|k| raw[k + 1].0);
        if let Some(t) = crossing {
            chart.draw_series(std::iter::once(Text::new(
                "<- the bound is for the steady state",
                (t + 0.01 * t_max, b * 1.6),
                ("sans-serif", 14).into_font().color(&RED),
            )))?;
        }
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()?;
    root.present()?;
    Ok(())
}

fn paths(path: &Path, sc: &Scenario, r: &RunOutput) -> Result<(), Box<dyn std::error::Error>> {
    let root = BitMapBackend::new(path, (W, W)).into_drawing_area();
    root.fill(&WHITE)?;
    let xs = r.series.iter().flatten().map(|p| p.x);
    let ys = r.series.iter().flatten().map(|p| p.y);
    let (x0, x1) = range(xs.chain(r.reference_path.iter().map(|p| p[0])));
    let (y0, y1) = range(ys.chain(r.reference_path.iter().map(|p| p[1])));
    // Equal scales on both axes.
    let half = 0.5 * (x1 - x0).max(y1 - y0);
    let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
    let mut chart = ChartBuilder::on(&root)
        .caption(format!("{}: planar paths", sc.name), ("sans-serif", 20))
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(cx - half..cx + half, cy - half..cy + half)?;
    chart
        .configure_mesh()
        .x_desc("x [m]")
        .y_desc("y [m]")
        .draw()?;
    chart
        .draw_series(LineSeries::new(
            r.reference_path.iter().map(|p| (p[0], p[1])),
            BLACK.mix(0.4).stroke_width(1),
        ))?
        .label("leader's reference")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.mix(0.4)));
    for (i, s) in r.series.iter().enumerate() {
        let c = Palette99::pick(i).to_rgba();
        chart
            .draw_series(LineSeries::new(
                s.iter().map(|p| (p.x, p.y)),
                c.stroke_width(2),
            ))?
            .label(sc.robots[i].name.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
        if let Some(p) = s.first() {
            chart.draw_series(std::iter::once(Circle::new((p.x, p.y), 4, c.filled())))?;
        }
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()?;
    root.present()?;
    Ok(())
}

/// Writes every figure of the run into `out` and lists them (paths first, then per follower).
pub fn write_all(sc: &Scenario, r: &RunOutput, out: &Path) -> Result<Vec<Figure>, SimError> {
    let mut figures = Vec::new();
    let p = out.join("paths.png");
    paths(&p, sc, r).map_err(|e| plot_error(&p, e))?;
    figures.push(Figure {
        file: "paths.png".into(),
        caption: "Planar paths of all robots and the leader's reference (cf. Figs. 5, 8); dots \
                  mark the start."
            .into(),
    });
    for f in &r.summary.followers {
        let Some(i) = sc.robots.iter().position(|x| x.name == f.name) else {
            continue;
        };
        let s = &r.series[i];
        // Named after the robot's file stem (a slug, never a path), and checked to stay in `out`.
        let stem = &sc.robots[i].file_stem;
        let inside = |file: &str| output_guard::join_inside(out, file);
        let file = format!("{stem}_relative_position.png");
        let p = inside(&file)?;
        relative_position(&p, &f.name, s).map_err(|e| plot_error(&p, e))?;
        figures.push(Figure {
            file,
            caption: format!(
                "{}: relative position to {} along x and y against d(t) (cf. Figs. 2, 3, 6).",
                f.name, f.leader
            ),
        });
        let file = format!("{stem}_velocity_error.png");
        let p = inside(&file)?;
        velocity_error(&p, &f.name, s).map_err(|e| plot_error(&p, e))?;
        figures.push(Figure {
            file,
            caption: format!("{}: velocity error e_v (cf. Figs. 4, 7).", f.name),
        });
        let file = format!("{stem}_error_norm.png");
        let p = inside(&file)?;
        error_norm(&p, f, s).map_err(|e| plot_error(&p, e))?;
        figures.push(Figure {
            file,
            caption: format!(
                "{}: ||e_p|| (log scale) against the certified bound; the shaded stretch is the \
                 steady-state window.",
                f.name
            ),
        });
    }
    Ok(figures)
}
