//! Plots of measured results, as SVG through `plotters`.

use crate::error::{Error, Result};
use plotters::prelude::*;
use std::path::Path;

/// Error against time, both on log scales: every point in blue, the Pareto front in red and
/// joined by a line.
pub fn error_against_time(
    path: &Path,
    title: &str,
    points: &[(f64, f64)],
    front: &[bool],
) -> Result<()> {
    let fail = |e: String| Error::Image {
        path: path.to_path_buf(),
        message: e,
    };
    let finite: Vec<(f64, f64)> = points
        .iter()
        .copied()
        .filter(|(t, e)| t.is_finite() && *t > 0.0 && e.is_finite() && *e > 0.0)
        .collect();
    let span = |f: fn(&(f64, f64)) -> f64| {
        let lo = finite.iter().map(f).fold(f64::INFINITY, f64::min);
        let hi = finite.iter().map(f).fold(f64::NEG_INFINITY, f64::max);
        if lo.is_finite() && hi.is_finite() {
            (lo / 1.5)..(hi * 1.5)
        } else {
            1e-3..1.0
        }
    };
    let (xs, ys) = (span(|p| p.0), span(|p| p.1));
    let root = SVGBackend::new(path, (720, 480)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| fail(e.to_string()))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(xs.log_scale(), ys.log_scale())
        .map_err(|e| fail(e.to_string()))?;
    chart
        .configure_mesh()
        .x_desc("render time (s)")
        .y_desc("RMSE against the reference")
        .draw()
        .map_err(|e| fail(e.to_string()))?;
    let all = points.iter().copied().filter(|p| finite.contains(p));
    chart
        .draw_series(all.map(|p| Circle::new(p, 4, BLUE.filled())))
        .map_err(|e| fail(e.to_string()))?;
    let mut best: Vec<(f64, f64)> = points
        .iter()
        .zip(front)
        .filter(|(p, on)| **on && finite.contains(p))
        .map(|(p, _)| *p)
        .collect();
    best.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    chart
        .draw_series(LineSeries::new(best.iter().copied(), RED.stroke_width(2)))
        .map_err(|e| fail(e.to_string()))?
        .label("Pareto front")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], RED));
    chart
        .draw_series(best.iter().map(|&p| Circle::new(p, 6, RED.stroke_width(2))))
        .map_err(|e| fail(e.to_string()))?;
    chart
        .configure_series_labels()
        .border_style(BLACK)
        .draw()
        .map_err(|e| fail(e.to_string()))?;
    root.present().map_err(|e| fail(e.to_string()))
}
