//! The studies' figures (plotters PNG): the histogram of the steady-state errors of a sweep
//! against the certified bound, and labelled curves over a parameter (the gains sweep's bound
//! and worst error against b, s_max or alpha; the platoon's error against the position in the
//! chain). The per-run figures of one seed are `crate::plots::write_all`'s, not redrawn here.

use formation_sim::error::{SimError, output_error};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

const W: u32 = 900;
const H: u32 = 520;

type Area<'a> = DrawingArea<BitMapBackend<'a>, Shift>;
type Drawn = Result<(), Box<dyn std::error::Error>>;

/// What the public drawing functions return: an output error names the PNG.
pub type Written = Result<(), SimError>;

/// A plotting failure as the output error of `path`.
fn failed(path: &Path, e: impl std::fmt::Display) -> SimError {
    output_error(path, format!("plot: {e}"))
}

/// The colour of series `i` (plotters' 99-colour palette, as `crate::plots` uses).
fn colour(i: usize) -> RGBColor {
    let c = Palette99::pick(i).to_rgba();
    RGBColor(c.0, c.1, c.2)
}

/// Tick labels: scientific, four significant digits (the zoomed panel spans ~5 %).
fn sci(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else {
        format!("{v:.3e}")
    }
}

/// One named sample of e_p_ss values (one follower across the runs).
pub struct Sample<'a> {
    pub name: &'a str,
    pub values: Vec<f64>,
}

/// Counts of `values` in `bins` equal bins over [lo, hi] (the last bin closed).
pub fn bin_counts(values: &[f64], lo: f64, hi: f64, bins: usize) -> Vec<usize> {
    let mut counts = vec![0; bins];
    let width = (hi - lo) / bins as f64;
    for v in values.iter().filter(|v| (lo..=hi).contains(*v)) {
        let i = if width > 0.0 {
            (((v - lo) / width) as usize).min(bins - 1)
        } else {
            0
        };
        counts[i] += 1;
    }
    counts
}

/// Bins per panel: Sturges' rule, 1 + log2(n), at least 5.
fn sturges(n: usize) -> usize {
    (1.0 + (n.max(1) as f64).log2()).ceil().max(5.0) as usize
}

/// One histogram panel over [lo, hi]: a translucent bar set per sample, a vertical red line per
/// bound that falls inside the range.
fn histogram_panel(
    area: &Area,
    title: &str,
    (lo, hi): (f64, f64),
    samples: &[Sample],
    bounds: &[(String, f64)],
) -> Drawn {
    let bins = sturges(samples.iter().map(|s| s.values.len()).max().unwrap_or(1));
    let counts: Vec<Vec<usize>> = samples
        .iter()
        .map(|s| bin_counts(&s.values, lo, hi, bins))
        .collect();
    let top = counts.iter().flatten().copied().max().unwrap_or(1).max(1) as f64 * 1.1;
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 18))
        .margin(8)
        .x_label_area_size(36)
        .y_label_area_size(50)
        .build_cartesian_2d(lo..hi, 0.0..top)?;
    chart
        .configure_mesh()
        .x_desc("steady-state ||e_p|| [m]")
        .y_desc("runs")
        .x_label_formatter(&|v| sci(*v))
        .y_label_formatter(&|v| {
            // Counts: label whole numbers only (fractional ticks would round to repeats).
            if v.fract() == 0.0 {
                format!("{v:.0}")
            } else {
                String::new()
            }
        })
        .draw()?;
    let width = (hi - lo) / bins as f64;
    for (i, (s, c)) in samples.iter().zip(&counts).enumerate() {
        let col = colour(i);
        chart
            .draw_series(c.iter().enumerate().filter(|(_, n)| **n > 0).map(|(b, n)| {
                let x0 = lo + b as f64 * width;
                Rectangle::new([(x0, 0.0), (x0 + width, *n as f64)], col.mix(0.5).filled())
            }))?
            .label(format!("{} ({} runs)", s.name, s.values.len()))
            .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 16, y + 5)], col.filled()));
    }
    for (label, b) in bounds.iter().filter(|(_, b)| (lo..=hi).contains(b)) {
        chart
            .draw_series(LineSeries::new(
                vec![(*b, 0.0), (*b, top)],
                RED.stroke_width(2),
            ))?
            .label(label.clone())
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()?;
    Ok(())
}

/// The histogram of the sweep's steady-state ||e_p|| per follower against the certified
/// bound(s) of (38) / (15): the upper panel from 0 past the bound (how far below it the runs
/// stay), the lower panel zoomed onto the runs (their spread).
pub fn histogram(
    path: &Path,
    title: &str,
    samples: &[Sample],
    bounds: &[(String, f64)],
) -> Written {
    let draw = || -> Drawn {
        let all = samples.iter().flat_map(|s| s.values.iter().copied());
        let (min, max) = all.fold((f64::INFINITY, 0.0_f64), |(a, b), v| (a.min(v), b.max(v)));
        if !min.is_finite() {
            return Err("no run has a steady-state figure to plot".into());
        }
        let bound_max = bounds.iter().map(|b| b.1).fold(0.0, f64::max);
        let root = BitMapBackend::new(path, (W, 2 * H)).into_drawing_area();
        root.fill(&WHITE)?;
        let panels = root.split_evenly((2, 1));
        let full = (0.0, 1.08 * max.max(bound_max).max(f64::MIN_POSITIVE));
        histogram_panel(
            &panels[0],
            &format!("{title}: steady-state ||e_p|| against the certified bound"),
            full,
            samples,
            bounds,
        )?;
        let pad = ((max - min) * 0.05).max(1e-9 * max.max(1e-300));
        histogram_panel(
            &panels[1],
            "zoomed onto the runs",
            (min - pad, max + pad),
            samples,
            bounds,
        )?;
        root.present()?;
        Ok(())
    };
    draw().map_err(|e| failed(path, e))
}

/// A labelled curve: (label, points (x, y)).
pub struct Curve {
    pub label: String,
    pub points: Vec<(f64, f64)>,
}

/// Labelled curves with markers against a parameter, y on a log scale (errors and bounds span
/// decades); non-positive y values are left out (log scale). `x_ticks` names integer x values
/// (e.g. gains files, robots), else the x labels are numbers.
pub fn curves(
    path: &Path,
    title: &str,
    x_desc: &str,
    y_desc: &str,
    curves: &[Curve],
    x_ticks: Option<&[String]>,
) -> Written {
    let draw = || -> Drawn {
        let pts = || {
            curves
                .iter()
                .flat_map(|c| c.points.iter())
                .filter(|p| p.1 > 0.0 && p.0.is_finite() && p.1.is_finite())
        };
        let (x0, x1) = pts().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p.0), b.max(p.0))
        });
        let (y0, y1) = pts().fold((f64::INFINITY, 0.0_f64), |(a, b), p| {
            (a.min(p.1), b.max(p.1))
        });
        if !x0.is_finite() {
            return Err("no positive value to plot".into());
        }
        let xpad = if x1 > x0 { (x1 - x0) * 0.05 } else { 0.5 };
        let root = BitMapBackend::new(path, (W, H)).into_drawing_area();
        root.fill(&WHITE)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(8)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(x0 - xpad..x1 + xpad, (y0 / 1.5..y1 * 1.5).log_scale())?;
        let name = |v: &f64| match x_ticks {
            Some(t) if (v - v.round()).abs() < 1e-9 => {
                t.get(v.round() as usize).cloned().unwrap_or_default()
            }
            Some(_) => String::new(),
            None => format!("{v:.3}"),
        };
        chart
            .configure_mesh()
            .x_desc(x_desc)
            .y_desc(y_desc)
            .x_label_formatter(&name)
            .y_label_formatter(&|v| format!("{v:.1e}"))
            .draw()?;
        for (i, c) in curves.iter().enumerate() {
            let col = colour(i);
            let p: Vec<(f64, f64)> = c.points.iter().copied().filter(|p| p.1 > 0.0).collect();
            chart
                .draw_series(LineSeries::new(p.clone(), col.stroke_width(2)))?
                .label(c.label.clone())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], col.stroke_width(2))
                });
            chart.draw_series(p.into_iter().map(|q| Circle::new(q, 4, col.filled())))?;
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerRight)
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()?;
        root.present()?;
        Ok(())
    };
    draw().map_err(|e| failed(path, e))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bins_count_every_value_in_range_once() {
        let v = [0.0, 0.1, 0.5, 0.99, 1.0, 1.5, -0.1];
        let c = bin_counts(&v, 0.0, 1.0, 4);
        // 1.0 falls in the closed last bin; 1.5 and -0.1 are outside.
        assert_eq!(c, vec![2, 0, 1, 2]);
        assert_eq!(c.iter().sum::<usize>(), 5);
        assert_eq!(bin_counts(&[2.0, 2.0], 2.0, 2.0, 3), vec![2, 0, 0]);
        assert_eq!(sturges(200), 9);
        assert_eq!(sturges(3), 5);
    }
}
