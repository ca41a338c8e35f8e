//! Least-squares fits of how a figure grows along an index (the platoon's error against the
//! position in the chain): a straight line y = a + s x, and a geometric growth y = c q^x (the
//! line through (x, ln y)), whose q is the ratio per step.

use serde::Serialize;

/// y = intercept + slope x, with the coefficient of determination R^2 of the fit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Line {
    pub slope: f64,
    pub intercept: f64,
    pub r2: f64,
}

/// The least-squares line; None for fewer than two distinct x.
pub fn line(xs: &[f64], ys: &[f64]) -> Option<Line> {
    let n = xs.len().min(ys.len());
    if n < 2 {
        return None;
    }
    let (mx, my) = (
        xs[..n].iter().sum::<f64>() / n as f64,
        ys[..n].iter().sum::<f64>() / n as f64,
    );
    let sxx: f64 = xs[..n].iter().map(|x| (x - mx).powi(2)).sum();
    if sxx == 0.0 {
        return None;
    }
    let sxy: f64 = xs[..n]
        .iter()
        .zip(ys)
        .map(|(x, y)| (x - mx) * (y - my))
        .sum();
    let syy: f64 = ys[..n].iter().map(|y| (y - my).powi(2)).sum();
    let slope = sxy / sxx;
    let r2 = if syy == 0.0 {
        1.0
    } else {
        sxy * sxy / (sxx * syy)
    };
    Some(Line {
        slope,
        intercept: my - slope * mx,
        r2,
    })
}

/// Growth of positive values y along x.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Growth {
    /// Points fitted (those with y > 0).
    pub n: usize,
    /// Linear: y = a + s x (units of y per step).
    pub linear: Line,
    /// Geometric: q = exp(slope of ln y), the factor per step (> 1: growing).
    pub ratio_per_step: f64,
    /// R^2 of the fit of ln y.
    pub r2_log: f64,
    /// y of the last point over y of the first.
    pub last_over_first: f64,
}

/// Both fits over the points with y > 0 (ln y needs it); None for fewer than two.
pub fn growth(xs: &[f64], ys: &[f64]) -> Option<Growth> {
    let (px, py): (Vec<f64>, Vec<f64>) = xs
        .iter()
        .zip(ys)
        .filter(|(_, y)| **y > 0.0 && y.is_finite())
        .map(|(x, y)| (*x, *y))
        .unzip();
    let linear = line(&px, &py)?;
    let logs: Vec<f64> = py.iter().map(|y| y.ln()).collect();
    let log = line(&px, &logs)?;
    Some(Growth {
        n: px.len(),
        linear,
        ratio_per_step: log.slope.exp(),
        r2_log: log.r2,
        last_over_first: py[py.len() - 1] / py[0],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_lines_and_geometric_growth_are_recovered() {
        let xs: Vec<f64> = (1..=9).map(f64::from).collect();
        let ys: Vec<f64> = xs.iter().map(|x| 2e-3 + 5e-4 * x).collect();
        let l = line(&xs, &ys).unwrap();
        // Sums of 9 terms of size 1e-2: rounding of a few ulps, 1e-15 is ample.
        assert!((l.slope - 5e-4).abs() < 1e-15 && (l.intercept - 2e-3).abs() < 1e-15);
        assert!((l.r2 - 1.0).abs() < 1e-12);
        let geo: Vec<f64> = xs.iter().map(|x| 1e-4 * 1.3f64.powf(*x)).collect();
        let g = growth(&xs, &geo).unwrap();
        assert!((g.ratio_per_step - 1.3).abs() < 1e-12, "{g:?}");
        assert!((g.last_over_first - 1.3f64.powi(8)).abs() < 1e-9);
        // Non-positive values are left out of the fit, one point is not a fit.
        let with_zero = [0.0, 1.0, 2.0];
        assert_eq!(growth(&[0.0, 1.0, 2.0], &with_zero).unwrap().n, 2);
        assert!(growth(&[1.0], &[1.0]).is_none());
        assert!(line(&[1.0, 1.0], &[1.0, 2.0]).is_none());
    }
}
