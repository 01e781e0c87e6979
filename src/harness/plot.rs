//! The chi-square histograms of a [`WarpTestReport`] drawn with plotters as SVG.

use crate::harness::warp_test::{Histogram, WarpTestReport};
use crate::stats::chi2::Layout;
use plotters::prelude::*;
use std::path::Path;

type DrawResult = Result<(), Box<dyn std::error::Error>>;

/// Observed and expected histograms side by side with their standardised difference
/// `(O − E)/√E` (as Nori's warptest shows them), written atomically to `path`.
pub fn warp_histograms(report: &WarpTestReport, path: &Path) -> std::io::Result<()> {
    let Some(h) = &report.histogram else {
        return Err(std::io::Error::other("no histogram to draw"));
    };
    let title = format!(
        "{}: {} samples, p = {:.4} ({})",
        report.warp,
        report.samples,
        report.p_value,
        if report.passed { "pass" } else { "FAIL" }
    );
    let mut svg = String::new();
    draw_histograms(h, &title, &mut svg).map_err(|e| std::io::Error::other(e.to_string()))?;
    crate::output::write_atomic(path, svg.as_bytes())
}

fn draw_histograms(h: &Histogram, title: &str, svg: &mut String) -> DrawResult {
    let root = SVGBackend::with_string(svg, (1200, 440)).into_drawing_area();
    root.fill(&WHITE)?;
    let (top, body) = root.split_vertically(36);
    top.draw(&Text::new(
        title.to_string(),
        (10, 8),
        ("sans-serif", 20).into_font(),
    ))?;
    let panels = body.split_evenly((1, 3));
    let residual: Vec<f64> = h
        .observed
        .iter()
        .zip(&h.expected)
        .map(|(o, e)| {
            if *e > 0.0 {
                (o - e) / e.sqrt()
            } else if *o > 0.0 {
                f64::INFINITY
            } else {
                0.0
            }
        })
        .collect();
    let max_count = h
        .observed
        .iter()
        .chain(&h.expected)
        .cloned()
        .fold(0.0, f64::max)
        .max(1.0);
    match &h.layout {
        Layout::TwoD { x_edges, y_edges } => {
            let nx = x_edges.len() - 1;
            let cell = |i: usize| (i % nx, i / nx);
            let draw = |area: &DrawingArea<SVGBackend, plotters::coord::Shift>,
                        name: &str,
                        values: &[f64],
                        signed: bool|
             -> DrawResult {
                let mut chart = ChartBuilder::on(area)
                    .caption(name, ("sans-serif", 16))
                    .margin(8)
                    .x_label_area_size(30)
                    .y_label_area_size(50)
                    .build_cartesian_2d(
                        x_edges[0]..x_edges[nx],
                        y_edges[0]..y_edges[y_edges.len() - 1],
                    )?;
                chart
                    .configure_mesh()
                    .disable_mesh()
                    .x_labels(5)
                    .y_labels(5)
                    .draw()?;
                chart.draw_series(values.iter().enumerate().map(|(i, v)| {
                    let (cx, cy) = cell(i);
                    let color = if signed {
                        diverging(*v / 4.0)
                    } else {
                        sequential(*v / max_count)
                    };
                    Rectangle::new(
                        [
                            (x_edges[cx], y_edges[cy]),
                            (x_edges[cx + 1], y_edges[cy + 1]),
                        ],
                        color.filled(),
                    )
                }))?;
                Ok(())
            };
            draw(&panels[0], "observed", &h.observed, false)?;
            draw(&panels[1], "expected", &h.expected, false)?;
            draw(
                &panels[2],
                "(O − E)/√E  (blue < 0 < red, ±4 saturates)",
                &residual,
                true,
            )?;
        }
        Layout::OneD { .. } | Layout::Discrete { .. } => {
            let n = h.observed.len();
            let bars = |area: &DrawingArea<SVGBackend, plotters::coord::Shift>,
                        name: &str,
                        values: &[f64],
                        lo: f64,
                        hi: f64|
             -> DrawResult {
                let mut chart = ChartBuilder::on(area)
                    .caption(name, ("sans-serif", 16))
                    .margin(8)
                    .x_label_area_size(30)
                    .y_label_area_size(60)
                    .build_cartesian_2d(0f64..n as f64, lo..hi)?;
                chart
                    .configure_mesh()
                    .disable_mesh()
                    .x_desc("cell")
                    .draw()?;
                chart.draw_series(values.iter().enumerate().map(|(i, v)| {
                    let v = v.clamp(lo, hi);
                    Rectangle::new(
                        [(i as f64 + 0.1, 0.0f64.clamp(lo, hi)), (i as f64 + 0.9, v)],
                        BLUE.mix(0.6).filled(),
                    )
                }))?;
                Ok(())
            };
            bars(&panels[0], "observed", &h.observed, 0.0, max_count * 1.05)?;
            bars(&panels[1], "expected", &h.expected, 0.0, max_count * 1.05)?;
            bars(&panels[2], "(O − E)/√E", &residual, -5.0, 5.0)?;
        }
    }
    root.present()?;
    Ok(())
}

/// White to dark blue for `t ∈ [0, 1]`.
fn sequential(t: f64) -> RGBColor {
    let t = t.clamp(0.0, 1.0);
    let c = |a: f64, b: f64| (a + (b - a) * t).round() as u8;
    RGBColor(c(255.0, 8.0), c(255.0, 48.0), c(255.0, 107.0))
}

/// Blue (−1) through white (0) to red (+1).
fn diverging(t: f64) -> RGBColor {
    let t = if t.is_finite() {
        t.clamp(-1.0, 1.0)
    } else {
        1.0
    };
    if t < 0.0 {
        let s = -t;
        RGBColor(
            (255.0 * (1.0 - s) + 33.0 * s) as u8,
            (255.0 * (1.0 - s) + 102.0 * s) as u8,
            (255.0 * (1.0 - s) + 172.0 * s) as u8,
        )
    } else {
        RGBColor(
            (255.0 * (1.0 - t) + 178.0 * t) as u8,
            (255.0 * (1.0 - t) + 24.0 * t) as u8,
            (255.0 * (1.0 - t) + 43.0 * t) as u8,
        )
    }
}
