//! A spec's figure drawn from its results: filtering, grouping into curves, aggregation over
//! repetitions (`y = "rmse"`), error bars, theory curves and fitted slopes.
//!
//! The verdicts drive the figure: a point whose `verdict` is `unreliable` is drawn hollow,
//! without an error bar, and never enters a fit; so does a point that is not positive and
//! finite (which a power law cannot fit). Each curve is fitted separately in each of the
//! figure's regimes ([`Figure::regimes`]), the window compared with a relative tolerance;
//! a fit whose points all have intervals is weighted by them
//! ([`super::results::fit_power_law_weighted`]), else it is ordinary least squares;
//! the fit is drawn as a dotted line over the points it used, stated in the figure's notes
//! and returned as a [`CurveFit`] with the points left out and why, and with the same fit
//! of the theory curve at the same `x` where every used point has one. The rows that
//! entered a fit are returned too, for the `in_fit` column of `results.csv`.
//!
//! Colours follow the curve's name across every figure ([`palette_index`]).
//!
//! # Example
//!
//! ```
//! use mclab::experiment::figure::draw;
//! use mclab::experiment::results::{Row, Table, Value};
//! use mclab::experiment::spec::Spec;
//! let spec = Spec::from_toml_str(r#"
//!     name = "f"
//!     title = "F"
//!     question = "?"
//!     seed = 1
//!     [[sweep]]
//!     case = "power"
//!     estimators = "uniform"
//!     samples = [10, 100]
//!     [[figure]]
//!     name = "rmse"
//!     x = "samples"
//!     y = "variance"
//!     x_log = true
//!     y_log = true
//!     fit = true
//! "#).unwrap();
//! let mut t = Table::default();
//! for n in [10.0, 100.0] {
//!     let mut r = Row::default();
//!     r.set("estimator", Value::Text("uniform".into()));
//!     r.set("samples", Value::Num(n));
//!     r.set("variance", Value::Num(1.0 / n));
//!     t.push(r);
//! }
//! let out = draw(&spec, &spec.figures[0], &t);
//! assert!((out.fits[0].fit.unwrap().slope + 1.0).abs() < 1e-12);
//! assert_eq!(out.fitted.len(), 2);
//! ```

use super::results::{PowerFit, Row, Table, aggregate_rmse, fit_power_law, fit_power_law_weighted};
use super::spec::{Figure, Regime, Spec};
use super::theory::{Theory, slope_minus_half};
use crate::plot::{Chart, Mark, PALETTE_LEN, Series, Style, short_number};

/// One curve's fit in one regime.
#[derive(Debug, Clone, PartialEq)]
pub struct CurveFit {
    /// The curve's label.
    pub group: String,
    /// The regime (its name is empty for a figure's single window).
    pub regime: Regime,
    /// The fit of the measured points, with two or more usable points in the window.
    pub fit: Option<PowerFit>,
    /// The same fit, with the same weights, of the theory curve at the `x` of the points
    /// used, where every one has a positive finite theory value.
    pub theory: Option<PowerFit>,
    /// The `x` of the points used.
    pub used: Vec<f64>,
    /// The points in the window left out, with why.
    pub left_out: Vec<LeftOut>,
}

/// A point in a fit's window that the fit left out.
#[derive(Debug, Clone, PartialEq)]
pub struct LeftOut {
    /// Its `x`.
    pub x: f64,
    /// Its `y`.
    pub y: f64,
    /// Why: the verdict's reasons, or that `y` is not positive and finite.
    pub why: String,
}

impl CurveFit {
    /// `curve` or `curve, regime`.
    pub fn label(&self) -> String {
        if self.regime.name.is_empty() {
            self.group.clone()
        } else {
            format!("{}, {}", self.group, self.regime.name)
        }
    }

    /// Whether the theory's slope lies in the measured slope's 95 % interval (`None`
    /// without both).
    pub fn agrees_with_theory(&self) -> Option<bool> {
        let (lo, hi) = self.fit?.slope_ci?;
        let t = self.theory?.slope;
        Some(lo <= t && t <= hi)
    }
}

/// A row of a curve that is not drawn as a point, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct Hidden {
    /// The curve's label.
    pub group: String,
    /// Its `x`, where it has one.
    pub x: Option<f64>,
    /// Why it is not drawn.
    pub why: String,
}

/// A drawn figure: the chart, each curve's fits, and the rows that entered a fit.
#[derive(Debug, Clone)]
pub struct DrawnFigure {
    /// The chart (render with [`Chart::to_svg`]).
    pub chart: Chart,
    /// Every curve's fit in every regime (figures with `fit = true`).
    pub fits: Vec<CurveFit>,
    /// The rows plotted (after filtering and aggregation).
    pub table: Table,
    /// The plotted rows whose point entered a fit.
    pub fitted: Vec<Row>,
    /// The rows of the curves that are not drawn as points, with why.
    pub hidden: Vec<Hidden>,
}

/// The columns identifying a cell up to its repetition: the aggregation keys for `rmse`.
pub fn cell_keys(spec: &Spec) -> Vec<String> {
    let mut keys = vec!["sweep".to_string(), "case".to_string()];
    for s in &spec.sweeps {
        for p in &s.params {
            if !keys.contains(&p.name) {
                keys.push(p.name.clone());
            }
        }
    }
    keys.extend(["estimator", "points", "samples"].map(String::from));
    keys
}

/// Formats a fit as `slope −0.50 [−0.52, −0.48]`.
pub fn fit_text(f: &PowerFit) -> String {
    match f.slope_ci {
        Some((lo, hi)) => format!("slope {:.3} [{:.3}, {:.3}]", f.slope, lo, hi),
        None => format!("slope {:.3} (2 points, no interval)", f.slope),
    }
}

/// The names that keep one colour in every figure: estimators, the integrators that
/// sample as they do (hemisphere with uniform-hemisphere, bsdf with cosine-hemisphere,
/// light with light-area, …), and point sets.
const NAMED_COLOURS: &[(&str, usize)] = &[
    ("uniform-hemisphere", 0),
    ("hemisphere", 0),
    ("independent", 0),
    ("uniform", 0),
    ("cosine-hemisphere", 1),
    ("bsdf", 1),
    ("stratified", 1),
    ("cosine-hemisphere-inversion", 5),
    ("light-area", 2),
    ("light", 2),
    ("sobol", 2),
    ("light-solid-angle", 3),
    ("nee", 3),
    ("mis-balance", 4),
    ("mis", 4),
    ("mis-power", 7),
    ("mis-one-sample", 5),
    ("cosine-power-lobe", 8),
    ("ideal", 8),
    ("linear", 3),
    ("tent", 4),
    ("exponential", 5),
    ("tabulated", 6),
];

/// The palette colour of a curve named `label`: fixed for the names of
/// [`NAMED_COLOURS`] (the first word of a label `name · …`), else `fallback`.
pub fn palette_index(label: &str, fallback: usize) -> usize {
    let head = label.split(" · ").next().unwrap_or(label);
    NAMED_COLOURS
        .iter()
        .find(|(n, _)| *n == head)
        .map(|(_, c)| *c)
        .unwrap_or(fallback % PALETTE_LEN)
}

/// Whether a row's verdict is `unreliable`.
fn unreliable(r: &Row) -> bool {
    r.text("verdict") == "unreliable"
}

/// Draws `fig` from `table` (the experiment's rows).
pub fn draw(spec: &Spec, fig: &Figure, table: &Table) -> DrawnFigure {
    let mut t = table.clone();
    for (col, val) in &fig.filter {
        t = t.filter(col, val);
    }
    if fig.y.starts_with("rmse") || fig.y == "rel_rmse" {
        t = aggregate_rmse(&t, &cell_keys(spec));
    }
    let label_of = |r: &Row| {
        fig.group
            .iter()
            .map(|g| r.text(g))
            .collect::<Vec<_>>()
            .join(" · ")
    };
    let mut groups: Vec<String> = Vec::new();
    for r in &t.rows {
        let l = label_of(r);
        if !groups.contains(&l) {
            groups.push(l);
        }
    }
    let theory_column = fig.theory.and_then(|th| th.column(&fig.y));
    let regimes = fig.regimes();
    let mut series = Vec::new();
    let mut fits = Vec::new();
    let mut fitted = Vec::new();
    let mut hidden = Vec::new();
    let mut theory_drawn = false;
    for (gi, g) in groups.iter().enumerate() {
        let colour = palette_index(g, gi);
        let mut rows: Vec<&Row> = t.rows.iter().filter(|r| label_of(r) == *g).collect();
        rows.sort_by(|a, b| {
            let (x, y) = (a.num(&fig.x), b.num(&fig.x));
            x.partial_cmp(&y).unwrap_or(std::cmp::Ordering::Equal)
        });
        let mut s = Series::new(g.clone(), colour);
        // (x, y, row, mark) of every point drawn.
        let mut points: Vec<(f64, f64, &Row, Mark)> = Vec::new();
        for r in &rows {
            let (Some(x), Some(y)) = (r.num(&fig.x), r.num(&fig.y)) else {
                hidden.push(Hidden {
                    group: g.clone(),
                    x: r.num(&fig.x),
                    why: format!("no value of {}", fig.y),
                });
                continue;
            };
            let on_axis = |v: f64, log: bool| v.is_finite() && (!log || v > 0.0);
            if !on_axis(x, fig.x_log)
                || !(on_axis(y, fig.y_log) || (fig.y_log && (y == 0.0 || y == f64::INFINITY)))
            {
                hidden.push(Hidden {
                    group: g.clone(),
                    x: Some(x),
                    why: format!("{} = {y} cannot be drawn on this axis", fig.y),
                });
            }
            let mark = if unreliable(r) {
                Mark::Hollow
            } else {
                Mark::Filled
            };
            let err = if fig.error_bars {
                match (
                    r.num(&format!("{}_lo", fig.y)),
                    r.num(&format!("{}_hi", fig.y)),
                ) {
                    (Some(lo), Some(hi)) => Some((lo, hi)),
                    _ => None,
                }
            } else {
                None
            };
            s.push_marked(x, y, err, mark);
            points.push((x, y, r, mark));
        }
        let theory_of = |r: &Row| theory_column.as_ref().and_then(|c| r.num(c));
        if fig.fit {
            for regime in &regimes {
                let mut used: Vec<(f64, f64, &Row)> = Vec::new();
                let mut left_out = Vec::new();
                for &(x, y, r, mark) in &points {
                    if !regime.contains(x) {
                        continue;
                    }
                    let why = if mark == Mark::Hollow {
                        let reasons = r.text("reasons");
                        Some(if reasons.is_empty() {
                            "verdict unreliable".to_string()
                        } else {
                            format!("verdict unreliable: {reasons}")
                        })
                    } else if !(y.is_finite() && y > 0.0 && x.is_finite() && x > 0.0) {
                        Some(format!("{} is not positive and finite", fig.y))
                    } else {
                        None
                    };
                    match why {
                        Some(why) => left_out.push(LeftOut { x, y, why }),
                        None => used.push((x, y, r)),
                    }
                }
                let xs: Vec<f64> = used.iter().map(|p| p.0).collect();
                let ys: Vec<f64> = used.iter().map(|p| p.1).collect();
                // With every point's 95 % interval known, the fit is weighted by it and its
                // interval comes from those errors; otherwise ordinary least squares.
                let sigmas: Option<Vec<f64>> = used
                    .iter()
                    .map(|p| {
                        let lo = p.2.num(&format!("{}_lo", fig.y))?;
                        let hi = p.2.num(&format!("{}_hi", fig.y))?;
                        (fig.error_bars && lo > 0.0 && hi > lo)
                            .then(|| (hi.ln() - lo.ln()) / (2.0 * 1.959_963_984_540_054))
                    })
                    .collect();
                let fit_of = |ys: &[f64]| match &sigmas {
                    Some(sg) => fit_power_law_weighted(&xs, ys, sg),
                    None => fit_power_law(&xs, ys),
                };
                let fit = fit_of(&ys);
                let theory_ys: Option<Vec<f64>> =
                    used.iter().map(|p| theory_of(p.2)).collect::<Option<_>>();
                // The theory curve is fitted with the points' own weights: on a curve that is
                // not a power law (MIS, whose relative variance bends), a weighted and an
                // unweighted fit of the same values have different slopes.
                let theory = theory_ys
                    .filter(|ty| ty.iter().all(|v| v.is_finite() && *v > 0.0))
                    .and_then(|ty| fit_of(&ty));
                if let Some(f) = &fit {
                    fitted.extend(used.iter().map(|p| p.2.clone()));
                    series.push(fit_line(f, &xs, colour));
                }
                fits.push(CurveFit {
                    group: g.clone(),
                    regime: regime.clone(),
                    fit,
                    theory,
                    used: xs,
                    left_out,
                });
            }
            let mine: Vec<&CurveFit> = fits.iter().filter(|f| f.group == *g).collect();
            let parts: Vec<String> = mine
                .iter()
                .filter_map(|f| {
                    let text = fit_text(f.fit.as_ref()?);
                    Some(if f.regime.name.is_empty() {
                        text
                    } else {
                        format!("{}: {text}", f.regime.name)
                    })
                })
                .collect();
            if !parts.is_empty() {
                s.label = format!("{g}: {}", parts.join("; "));
            }
        }
        let theory = match fig.theory {
            Some(Theory::SlopeMinusHalf) if gi == 0 => slope_minus_half(&s.points),
            Some(Theory::SlopeMinusHalf) | None => None,
            Some(_) => {
                let pts: Vec<(f64, f64)> = points
                    .iter()
                    .filter_map(|&(x, _, r, _)| Some((x, theory_of(r)?)))
                    .collect();
                Some(pts)
            }
        };
        let has_points = !s.points.is_empty();
        series.push(s);
        if let Some(pts) = theory.filter(|p| has_points && !p.is_empty()) {
            let slope = fig.theory == Some(Theory::SlopeMinusHalf);
            let mut th = Series::new(
                if slope {
                    format!(
                        "∝ {}^(−1/2) through the first point",
                        short_label(&fig.x_label)
                    )
                } else {
                    format!("{g}: exact")
                },
                colour,
            );
            th.style = Style::Theory;
            th.legend = slope;
            for (x, y) in pts {
                th.push(x, y, None);
            }
            theory_drawn |= !slope;
            series.push(th);
        }
    }
    let mut notes = Vec::new();
    if theory_drawn {
        notes.push(
            "dashed: the exact value (theory), in the colour of its curve, for the curves that \
             have one; measured points with 95 % intervals on top"
                .to_string(),
        );
    }
    let missing: Vec<String> = hidden
        .iter()
        .filter(|h| h.why.starts_with("no value"))
        .map(|h| match h.x {
            Some(x) => format!("{} at {} = {}", h.group, fig.x, short_number(x)),
            None => h.group.clone(),
        })
        .collect();
    if !missing.is_empty() {
        notes.push(format!(
            "not drawn, no value of {}: {}",
            fig.y,
            missing.join(", ")
        ));
    }
    if fig.fit {
        let windows: Vec<String> = regimes
            .iter()
            .map(|r| {
                let w = r.window_text(&fig.x);
                if r.name.is_empty() {
                    w
                } else {
                    format!("{} ({w})", r.name)
                }
            })
            .collect();
        notes.push(format!(
            "dotted: least-squares power law fitted over {}{}, weighted by the points' \
             intervals where every fitted point has one; hollow and non-positive points left \
             out",
            windows.join(" and, separately, "),
            if regimes.len() > 1 {
                ", each regime on its own"
            } else {
                ""
            }
        ));
    }
    DrawnFigure {
        chart: Chart {
            title: fig.title.clone(),
            x_label: fig.x_label.clone(),
            y_label: fig.y_label.clone(),
            x_log: fig.x_log,
            y_log: fig.y_log,
            series,
            notes,
        },
        fits,
        table: t,
        fitted,
        hidden,
    }
}

/// The dotted line of a fit over the `x` it used (32 points, evenly in `log x`).
fn fit_line(f: &PowerFit, xs: &[f64], colour: usize) -> Series {
    let lo = xs.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = xs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let mut s = Series::new(
        format!("fit over {}–{}", short_number(lo), short_number(hi)),
        colour,
    );
    s.style = Style::Fit;
    s.legend = false;
    for i in 0..=31 {
        let x = (lo.ln() + (hi.ln() - lo.ln()) * i as f64 / 31.0).exp();
        s.push(x, (f.intercept + f.slope * x.ln()).exp(), None);
    }
    s
}

fn short_label(label: &str) -> String {
    label.split_whitespace().next().unwrap_or("x").to_string()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::results::Value;

    fn spec(figure: &str) -> Spec {
        Spec::from_toml_str(&format!(
            "name = \"f\"\ntitle = \"F\"\nquestion = \"?\"\nseed = 1\n\
             [[sweep]]\ncase = \"disk\"\nestimators = \"all\"\nsamples = 10\n\
             params = {{ radius = [0.001, 0.01, 0.1] }}\n\
             [[figure]]\nname = \"v\"\nx = \"radius\"\ny = \"rel_variance\"\n\
             x_log = true\ny_log = true\nfit = true\ntheory = \"rel-variance\"\n{figure}"
        ))
        .unwrap()
    }

    fn row(e: &str, r: f64, y: f64, verdict: &str) -> Row {
        let mut row = Row::default();
        row.set("estimator", Value::Text(e.into()));
        row.set("radius", Value::Num(r));
        row.set("rel_variance", Value::Num(y));
        row.set("theory_rel_variance", Value::Num(2.0 * r * r));
        row.set("verdict", Value::Text(verdict.into()));
        if verdict == "unreliable" {
            row.set("reasons", Value::Text("only 3 non-zero samples".into()));
        }
        row
    }

    /// An unreliable point is never fitted, whatever its value; a window bound compared
    /// with a relative tolerance keeps `0.10000000000000006` in `x ≤ 0.1`.
    #[test]
    fn unreliable_points_are_left_out_and_windows_are_tolerant() {
        let s = spec("fit_x_max = 0.1\n");
        let mut t = Table::default();
        let xs = [0.001, 0.003, 0.01, 0.03, 0.10000000000000006, 0.3];
        for (i, &r) in xs.iter().enumerate() {
            // The unreliable point lies far off the law: fitting it would change the slope.
            let (y, v) = if i == 0 {
                (1e-20, "unreliable")
            } else {
                (2.0 * r * r, "consistent")
            };
            t.push(row("mis-balance", r, y, v));
        }
        let d = draw(&s, &s.figures[0], &t);
        let f = &d.fits[0];
        assert_eq!(f.used.len(), 4, "{f:?}");
        assert_eq!(f.used.last(), Some(&0.10000000000000006));
        assert_eq!(f.left_out.len(), 1);
        assert!(f.left_out[0].why.contains("only 3 non-zero samples"));
        let fit = f.fit.unwrap();
        assert!((fit.slope - 2.0).abs() < 1e-12, "{fit:?}");
        assert!((f.theory.unwrap().slope - 2.0).abs() < 1e-12);
        assert_eq!(f.agrees_with_theory(), Some(true));
        assert_eq!(d.fitted.len(), 4);
        assert!(d.fitted.iter().all(|r| r.text("verdict") != "unreliable"));
        let svg = d.chart.to_svg(900, 560);
        assert!(svg.contains("radius ≤ 0.1"), "the window is stated");
        assert!(svg.contains("whose verdict is unreliable"));
    }

    /// The theory's slope is fitted with the points' weights: on a bent curve
    /// (`y = 1 − x²`, not a power law) whose measured points are its exact values, with
    /// intervals 100× tighter at the large `x`, the measured and the theory slope are the
    /// same and the interval holds it. The unweighted theory fit, planted beside it, has
    /// another slope, outside the interval.
    #[test]
    fn theory_slope_uses_the_points_weights() {
        let s = spec("error_bars = true\n");
        let mut t = Table::default();
        let xs = [0.01, 0.03, 0.1, 0.3, 0.6];
        let mut ys = Vec::new();
        for &x in &xs {
            let y = 1.0 - x * x;
            ys.push(y);
            let mut r = row("mis-one-sample", x, y, "consistent");
            r.set("theory_rel_variance", Value::Num(y));
            let half = if x > 0.2 { 1e-5 } else { 1e-3 };
            r.set("rel_variance_lo", Value::Num(y * (1.0 - half)));
            r.set("rel_variance_hi", Value::Num(y * (1.0 + half)));
            t.push(r);
        }
        let d = draw(&s, &s.figures[0], &t);
        let f = &d.fits[0];
        let (fit, theory) = (f.fit.unwrap(), f.theory.unwrap());
        assert!(
            (fit.slope - theory.slope).abs() < 1e-12,
            "{fit:?} {theory:?}"
        );
        assert_eq!(f.agrees_with_theory(), Some(true));
        let planted = fit_power_law(&xs, &ys).unwrap();
        let (lo, hi) = fit.slope_ci.unwrap();
        assert!(
            planted.slope < lo || planted.slope > hi,
            "{planted:?} {fit:?}"
        );
    }

    /// Regimes are fitted separately: a kink at x = 0.01 gives the two slopes, not their mix.
    #[test]
    fn regimes_are_fitted_on_their_own() {
        let s = spec(
            "fit_regimes = [{ name = \"small\", x_max = 0.01 }, { name = \"large\", x_min = 0.01 }]\n",
        );
        let mut t = Table::default();
        for r in [0.001, 0.002, 0.005, 0.01, 0.02, 0.05, 0.1] {
            let y = if r <= 0.01 { r * r } else { 0.01 * r };
            t.push(row("light-area", r, y, "consistent"));
        }
        let d = draw(&s, &s.figures[0], &t);
        let slopes: Vec<(String, f64)> = d
            .fits
            .iter()
            .map(|f| (f.regime.name.clone(), f.fit.unwrap().slope))
            .collect();
        assert_eq!(slopes.len(), 2);
        assert!((slopes[0].1 - 2.0).abs() < 1e-9 && (slopes[1].1 - 1.0).abs() < 1e-9);
        assert_eq!(
            d.fits[0].used.len() + d.fits[1].used.len(),
            8,
            "x = 0.01 is in both"
        );
        assert!(Spec::from_toml_str(
            "name = \"f\"\ntitle = \"F\"\nquestion = \"?\"\nseed = 1\n[[sweep]]\ncase = \"sine\"\n\
             estimators = \"uniform\"\nsamples = 10\n[[figure]]\nname = \"v\"\nx = \"samples\"\n\
             y = \"variance\"\nfit = true\nfit_x_max = 3\nfit_regimes = [{ name = \"a\" }]\n"
        )
        .is_err());
    }

    #[test]
    fn colours_follow_the_names() {
        assert_eq!(palette_index("light-area", 5), palette_index("light", 0));
        assert_eq!(
            palette_index("mis · sobol", 0),
            palette_index("mis-balance", 3)
        );
        assert_eq!(palette_index("something", 12), 12 % PALETTE_LEN);
        let names: Vec<&str> = [
            "uniform-hemisphere",
            "cosine-hemisphere",
            "light-area",
            "light-solid-angle",
            "mis-balance",
            "mis-power",
            "mis-one-sample",
        ]
        .to_vec();
        let mut cs: Vec<usize> = names.iter().map(|n| palette_index(n, 0)).collect();
        cs.sort();
        cs.dedup();
        assert_eq!(
            cs.len(),
            names.len(),
            "the light estimators have distinct colours"
        );
    }
}
