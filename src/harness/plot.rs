//! The chi-square histograms of a [`WarpTestReport`] drawn with plotters as SVG, beside
//! the sampler's warped point cloud and warped grid.

use crate::harness::views::{Projection, WarpViews};
use crate::harness::warp_test::{Histogram, WarpTestReport};
use crate::stats::chi2::Layout;
use plotters::prelude::*;
use std::path::Path;

type DrawResult = Result<(), Box<dyn std::error::Error>>;

/// Width and height of the figure, pixels.
const SIZE: (u32, u32) = (1260, 900);

/// Observed and expected histograms side by side with their standardised difference
/// `(O − E)/√E` (as Nori's warptest shows them), each 2D panel with its colour bar and the
/// chart's coordinate names on its axes; below them the warped point cloud and the warped
/// grid ([`crate::harness::views`]) and every binning's p-value. The title gives the
/// p-value of the binning drawn and, when another binning decides the verdict (the smallest
/// p-value), that one too. Written atomically to `path`.
pub fn warp_histograms(report: &WarpTestReport, path: &Path) -> std::io::Result<()> {
    let Some(h) = &report.histogram else {
        return Err(std::io::Error::other("no histogram to draw"));
    };
    let mut svg = String::new();
    draw_figure(report, h, &mut svg).map_err(|e| std::io::Error::other(e.to_string()))?;
    crate::output::write_atomic(path, svg.as_bytes())
}

/// The two title lines: the run, and the p-values of the binning drawn and of the deciding
/// one.
pub fn title_lines(report: &WarpTestReport, h: &Histogram) -> [String; 2] {
    let verdict = if report.passed { "pass" } else { "FAIL" };
    let first = format!(
        "{}: {} samples, stream seed {}, α = {:.3e} per test: {verdict}",
        report.warp, report.samples, report.stream_seed, report.alpha
    );
    let shown = report.binnings.iter().find(|b| b.binning == h.binning);
    let decider = report.binnings.iter().min_by(|a, b| {
        a.p_value
            .partial_cmp(&b.p_value)
            .unwrap_or(std::cmp::Ordering::Less)
    });
    let second = match (shown, decider) {
        (Some(s), Some(d)) if s.binning == d.binning => format!(
            "drawn: the {} binning, p = {:.4} ({} dof); it decides the verdict",
            s.binning, s.p_value, s.dof
        ),
        (Some(s), Some(d)) => format!(
            "drawn: the {} binning, p = {:.4} ({} dof); decided by {}, p = {:.4}",
            s.binning, s.p_value, s.dof, d.binning, d.p_value
        ),
        _ => format!("drawn: the {} binning", h.binning),
    };
    [first, second]
}

fn draw_figure(report: &WarpTestReport, h: &Histogram, svg: &mut String) -> DrawResult {
    let root = SVGBackend::with_string(svg, SIZE).into_drawing_area();
    root.fill(&WHITE)?;
    let (top, body) = root.split_vertically(58);
    let [first, second] = title_lines(report, h);
    top.draw(&Text::new(first, (10, 6), ("sans-serif", 20).into_font()))?;
    top.draw(&Text::new(second, (10, 32), ("sans-serif", 16).into_font()))?;
    let (upper, lower) = body.split_vertically((SIZE.1 - 58) / 2);
    draw_histograms(h, &upper)?;
    let panels = lower.split_evenly((1, 3));
    if let Some(v) = &report.views {
        draw_cloud(v, &panels[0])?;
        draw_grid(v, &panels[1])?;
    }
    draw_binnings(report, &panels[2])?;
    root.present()?;
    Ok(())
}

type Area<'a> = DrawingArea<SVGBackend<'a>, plotters::coord::Shift>;

/// Observed, expected and residual panels of the histogram.
fn draw_histograms(h: &Histogram, area: &Area<'_>) -> DrawResult {
    let panels = area.split_evenly((1, 3));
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
    let [x_name, y_name] = h.axes;
    match &h.layout {
        Layout::TwoD { x_edges, y_edges } => {
            let nx = x_edges.len() - 1;
            let cell = |i: usize| (i % nx, i / nx);
            let draw = |area: &Area<'_>, name: &str, values: &[f64], signed: bool| -> DrawResult {
                let (plot, bar) = area.split_horizontally(area.dim_in_pixel().0 as i32 - 64);
                let mut chart = ChartBuilder::on(&plot)
                    .caption(name, ("sans-serif", 16))
                    .margin(8)
                    .x_label_area_size(40)
                    .y_label_area_size(56)
                    .build_cartesian_2d(
                        x_edges[0]..x_edges[nx],
                        y_edges[0]..y_edges[y_edges.len() - 1],
                    )?;
                chart
                    .configure_mesh()
                    .disable_mesh()
                    .x_labels(5)
                    .y_labels(5)
                    .x_desc(x_name)
                    .y_desc(y_name)
                    .draw()?;
                chart.draw_series(values.iter().enumerate().map(|(i, v)| {
                    let (cx, cy) = cell(i);
                    let color = if signed {
                        diverging(*v / RESIDUAL_SCALE)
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
                if signed {
                    colour_bar(&bar, -RESIDUAL_SCALE, RESIDUAL_SCALE, &|t| {
                        diverging(t / RESIDUAL_SCALE)
                    })
                } else {
                    colour_bar(&bar, 0.0, max_count, &|t| sequential(t / max_count))
                }
            };
            draw(&panels[0], "observed count", &h.observed, false)?;
            draw(&panels[1], "expected count", &h.expected, false)?;
            draw(&panels[2], "(O − E)/√E  (saturates at ±4)", &residual, true)?;
        }
        Layout::OneD { .. } | Layout::Discrete { .. } => {
            let n = h.observed.len();
            let (lo_x, hi_x) = match &h.layout {
                Layout::OneD { edges } => (edges[0], edges[n]),
                _ => (0.0, n as f64),
            };
            let edge = |i: usize| lo_x + (hi_x - lo_x) * i as f64 / n as f64;
            let edges: Vec<f64> = match &h.layout {
                Layout::OneD { edges } => edges.clone(),
                _ => (0..=n).map(edge).collect(),
            };
            let bars = |area: &Area<'_>,
                        name: &str,
                        y_desc: &str,
                        values: &[f64],
                        lo: f64,
                        hi: f64|
             -> DrawResult {
                let mut chart = ChartBuilder::on(area)
                    .caption(name, ("sans-serif", 16))
                    .margin(8)
                    .x_label_area_size(40)
                    .y_label_area_size(64)
                    .build_cartesian_2d(lo_x..hi_x, lo..hi)?;
                chart
                    .configure_mesh()
                    .disable_mesh()
                    .x_desc(x_name)
                    .y_desc(y_desc)
                    .draw()?;
                chart.draw_series(values.iter().enumerate().map(|(i, v)| {
                    let v = v.clamp(lo, hi);
                    let w = edges[i + 1] - edges[i];
                    Rectangle::new(
                        [
                            (edges[i] + 0.1 * w, 0.0f64.clamp(lo, hi)),
                            (edges[i + 1] - 0.1 * w, v),
                        ],
                        BLUE.mix(0.6).filled(),
                    )
                }))?;
                Ok(())
            };
            let top = max_count * 1.05;
            bars(&panels[0], "observed", "count", &h.observed, 0.0, top)?;
            bars(&panels[1], "expected", "count", &h.expected, 0.0, top)?;
            bars(&panels[2], "(O − E)/√E", "(O − E)/√E", &residual, -5.0, 5.0)?;
        }
    }
    Ok(())
}

/// The residual colour scale's saturation, in standard deviations.
const RESIDUAL_SCALE: f64 = 4.0;

/// A vertical colour bar of `colour` over `[lo, hi]`, five values written on its right.
fn colour_bar(area: &Area<'_>, lo: f64, hi: f64, colour: &dyn Fn(f64) -> RGBColor) -> DrawResult {
    // The bar spans x ∈ [0, 1] of [0, 3.2]; its values sit at x = 1.2.
    let mut chart = ChartBuilder::on(area)
        .margin_top(30)
        .margin_bottom(48)
        .margin_right(2)
        .build_cartesian_2d(0f64..3.2f64, lo..hi)?;
    let n = 64;
    chart.draw_series((0..n).map(|k| {
        let a = lo + (hi - lo) * k as f64 / n as f64;
        let b = lo + (hi - lo) * (k + 1) as f64 / n as f64;
        Rectangle::new([(0.0, a), (1.0, b)], colour(0.5 * (a + b)).filled())
    }))?;
    chart.draw_series(std::iter::once(Rectangle::new(
        [(0.0, lo), (1.0, hi)],
        BLACK.mix(0.5),
    )))?;
    use plotters::style::text_anchor::{HPos, Pos, VPos};
    let font =
        TextStyle::from(("sans-serif", 11).into_font()).pos(Pos::new(HPos::Left, VPos::Center));
    chart.draw_series((0..5).map(|k| {
        let v = lo + (hi - lo) * k as f64 / 4.0;
        Text::new(crate::plot::short_number(v), (1.2, v), font.clone())
    }))?;
    Ok(())
}

/// A chart over the views' rectangle, padded by 4 %, with the views' axis names.
fn view_chart<'a, 'b>(
    v: &WarpViews,
    area: &'a Area<'b>,
    caption: &str,
) -> Result<
    ChartContext<
        'a,
        SVGBackend<'b>,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    Box<dyn std::error::Error>,
> {
    let (lo, hi) = v.projection.bounds();
    let pad = 0.04 * (hi - lo);
    let mut chart = ChartBuilder::on(area)
        .caption(caption, ("sans-serif", 16))
        .margin(8)
        .x_label_area_size(40)
        .y_label_area_size(56)
        .build_cartesian_2d(lo.x - pad.x..hi.x + pad.x, lo.y - pad.y..hi.y + pad.y)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_labels(5)
        .y_labels(5)
        .x_desc(v.axes[0])
        .y_desc(v.axes[1])
        .draw()?;
    if let Projection::EqualArea { radius } = v.projection {
        let rim = (0..=128).map(|k| {
            let (s, c) = (crate::math::TWO_PI * k as f64 / 128.0).sin_cos();
            (radius * c, radius * s)
        });
        chart.draw_series(LineSeries::new(rim, BLACK.mix(0.4)))?;
    }
    Ok(chart)
}

/// The warped point cloud.
fn draw_cloud(v: &WarpViews, area: &Area<'_>) -> DrawResult {
    let caption = match v.projection {
        Projection::EqualArea { .. } => "samples (equal-area view about the chart's axis)",
        Projection::Plane { .. } => "samples",
        Projection::Graph { .. } => "samples: x against u",
    };
    let mut chart = view_chart(v, area, caption)?;
    let dot = RGBColor(0, 114, 178).mix(0.7);
    chart.draw_series(
        v.cloud
            .iter()
            .map(|p| Circle::new((p.x, p.y), 1, dot.filled())),
    )?;
    Ok(())
}

/// The warped grid: constant `u₀` in blue, constant `u₁` in orange.
fn draw_grid(v: &WarpViews, area: &Area<'_>) -> DrawResult {
    let caption = match v.projection {
        Projection::Graph { .. } => "the map u ↦ x",
        _ => "warped grid: u₀ = k/10 blue, u₁ = k/10 orange",
    };
    let mut chart = view_chart(v, area, caption)?;
    for (family, line) in &v.grid {
        let colour = if *family == 0 {
            RGBColor(0, 114, 178)
        } else {
            RGBColor(213, 94, 0)
        };
        chart.draw_series(LineSeries::new(line.iter().map(|p| (p.x, p.y)), colour))?;
    }
    Ok(())
}

/// Every binning's p-value, as text.
fn draw_binnings(report: &WarpTestReport, area: &Area<'_>) -> DrawResult {
    let font = ("sans-serif", 15).into_font();
    area.draw(&Text::new(
        "every test (Šidák over the family):",
        (12, 16),
        font.clone(),
    ))?;
    for (k, b) in report.binnings.iter().enumerate() {
        let line = format!(
            "{:<11} {:>5} cells {:>5} dof  p = {:.4}  {}",
            b.binning.as_str(),
            b.cells,
            b.dof,
            b.p_value,
            if b.passed { "pass" } else { "FAIL" }
        );
        area.draw(&Text::new(line, (12, 44 + 24 * k as i32), font.clone()))?;
    }
    if let Some(f) = &report.failure {
        let y = 56 + 24 * report.binnings.len() as i32;
        area.draw(&Text::new(format!("{f}"), (12, y), font.clone()))?;
    }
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
