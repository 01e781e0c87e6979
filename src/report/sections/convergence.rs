//! Section 6, convergence (`convergence`): the fitted rate of the RMSE in N for independent
//! points and for one stratified grid or one scrambled Sobol net spanning the whole run,
//! beside the rate theory gives.
//!
//! The spanning point sets (`stratified-run`, `sobol-run`; [`crate::points::spanning`])
//! make a run of `N` samples one point set of `N` points, however many batches of
//! [`ESTIMATOR_BATCH`] the loop cuts it into, so each curve is one regime, fitted from the
//! smallest `N` to the largest. The per-batch point sets (`stratified`, `sobol`), in which
//! every batch is its own set, fall back to `N^(−1/2)` past one batch; their rate there is
//! also given ([`theory_rate`] with a window starting at one batch or more).
//!
//! The theoretical rates of the RMSE of one point set of `N` points on `[0,1)^d` (Owen
//! 2013, *Monte Carlo theory, methods and examples*, §10.4 for jittered sampling; Owen 1997,
//! "Scrambled net variance for integrals of smooth functions", Ann. Statist. 25(4), for
//! scrambled nets):
//!
//! - independent points: `N^(−1/2)` for any square-integrable integrand;
//! - jittered (stratified) points, one per cell of side `N^(−1/d)`: `N^(−1/2−1/d)` for a
//!   Lipschitz integrand (`Var ≤ L² diam²/N` summed over `N` cells), so `−3/2` in 1D (the
//!   smooth `sin x`) and `−1` in 2D (the disk light, whose concentric map has kinks but
//!   is Lipschitz);
//! - scrambled Sobol nets: `N^(−3/2)` (up to `log N` factors) for smooth integrands, the
//!   1D `sin x` among them; for the disk's kinked integrand smoothness fails, and the
//!   Koksma–Hlawka bound with bounded variation gives only about `N^(−1)` (an upper bound,
//!   up to `log N`).

use super::experiment::Experiment;
use crate::estimator::run::ESTIMATOR_BATCH;
use crate::experiment::figure::{CurveFit, fit_text};
use crate::experiment::results::PowerFit;
use crate::report::Runs;
use crate::report::page::Section;

/// The experiment.
pub const NAME: &str = "convergence";

/// The Monte Carlo rate's exponent: RMSE ∝ N^(−1/2).
pub const MONTE_CARLO_RATE: f64 = -0.5;

/// The theory's rate for one curve in one regime.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TheoryRate {
    /// The exponent of `N`.
    pub rate: f64,
    /// `true` when it is the asymptotic rate, `false` when only a bound (the measured
    /// slope may be steeper).
    pub exact: bool,
    /// Where it comes from, in a few words.
    pub why: &'static str,
}

/// The rate theory gives for point set `points` on the figure `figure` (`sine` or `disk`)
/// in the regime whose window starts at `x_min` (`None`: from the smallest `N`).
pub fn theory_rate(figure: &str, points: &str, x_min: Option<f64>) -> Option<TheoryRate> {
    let per_batch = matches!(points, "stratified" | "sobol");
    let batched = per_batch && x_min.is_some_and(|lo| lo >= ESTIMATOR_BATCH as f64);
    let set = points.strip_suffix("-run").unwrap_or(points);
    let rate = |rate, exact, why| Some(TheoryRate { rate, exact, why });
    match (set, batched, figure) {
        ("independent", _, _) => rate(-0.5, true, "independent points"),
        (_, true, _) => rate(
            -0.5,
            true,
            "the mean of N/4096 independent point sets of 4096",
        ),
        ("stratified", false, "sine") => rate(-1.5, true, "jittered 1D, Lipschitz integrand"),
        ("stratified", false, "disk") => rate(-1.0, true, "jittered 2D, Lipschitz integrand"),
        ("sobol", false, "sine") => rate(-1.5, true, "scrambled net, smooth integrand"),
        ("sobol", false, "disk") => rate(
            -1.0,
            false,
            "scrambled net, kinked integrand: bounded variation only",
        ),
        _ => None,
    }
}

/// A fitted rate against its theory.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rate {
    /// The interval holds the theory's rate.
    AsTheory,
    /// The interval lies below it (steeper).
    Steeper,
    /// The interval lies above it (shallower).
    Shallower,
    /// No interval (two points), or no theory.
    Unknown,
}

impl Rate {
    /// The rate of a fit against `theory`.
    pub fn of(fit: &PowerFit, theory: Option<f64>) -> Rate {
        match (fit.slope_ci, theory) {
            (Some((lo, hi)), Some(t)) if lo <= t && t <= hi => Rate::AsTheory,
            (Some((_, hi)), Some(t)) if hi < t => Rate::Steeper,
            (Some(_), Some(_)) => Rate::Shallower,
            _ => Rate::Unknown,
        }
    }
}

/// One fitted curve in one regime.
#[derive(Debug, Clone, PartialEq)]
pub struct Fitted {
    /// The figure's name.
    pub figure: String,
    /// The curve's label (the point set).
    pub group: String,
    /// The regime's name and window.
    pub regime: String,
    /// The fit (`None`: fewer than two usable points in the regime).
    pub fit: Option<PowerFit>,
    /// Points fitted.
    pub points: usize,
    /// The theory's rate.
    pub theory: Option<TheoryRate>,
    /// The fit against it.
    pub rate: Rate,
}

/// What the section shows: every curve of every figure in every regime.
#[derive(Debug, Clone, PartialEq)]
pub struct Findings {
    /// In figure order.
    pub fits: Vec<Fitted>,
}

/// The findings from the figures' fits (figure name, fits).
pub fn findings<'a>(figures: impl IntoIterator<Item = (&'a str, &'a [CurveFit])>) -> Findings {
    Findings {
        fits: figures
            .into_iter()
            .flat_map(|(figure, fits)| {
                fits.iter().map(move |f| {
                    let theory = theory_rate(figure, &f.group, f.regime.x_min);
                    Fitted {
                        figure: figure.to_string(),
                        group: f.group.clone(),
                        regime: format!("{} ({})", f.regime.name, f.regime.window_text("N")),
                        fit: f.fit,
                        points: f.used.len(),
                        theory,
                        rate: f
                            .fit
                            .map(|fit| Rate::of(&fit, theory.map(|t| t.rate)))
                            .unwrap_or(Rate::Unknown),
                    }
                })
            })
            .collect(),
    }
}

/// The section.
pub fn section(runs: &Runs) -> Section {
    let exp = Experiment::of(runs, NAME);
    let f = exp.done().filter(|d| d.rows.is_ok()).map(|d| {
        findings(
            d.outcome
                .figures
                .iter()
                .map(|f| (f.name.as_str(), f.fits.as_slice())),
        )
    });
    render(&exp, f.as_ref())
}

/// The section's HTML from the experiment's state and, where it ran, its findings.
pub fn render(exp: &Experiment<'_>, f: Option<&Findings>) -> Section {
    let mut sec = Section::new(
        "convergence",
        "Convergence",
        "How fast does the RMSE fall with N for independent, stratified and Sobol points?",
    );
    if !exp.render(&mut sec) {
        return sec;
    }
    let Some(f) = f else { return sec };
    sec.para(&format!(
        "One point set per run: stratified-run is one jittered grid of N cells and \
         sobol-run one Owen-scrambled Sobol net of N points, whichever of the sample loop's \
         batches of {ESTIMATOR_BATCH} a point falls in, so each curve is one regime and is \
         fitted over every N. (With the per-batch point sets, stratified and sobol, every \
         batch of {ESTIMATOR_BATCH} is its own set, and past one batch a run's error falls \
         as N^(−1/2) again.) Each of the repetitions is an independent randomisation of the \
         set; their spread gives the error bars. The independent curve's exact RMSE, \
         √(Var[Y]/N), is drawn dashed."
    ));
    let rows: Vec<Vec<String>> = f
        .fits
        .iter()
        .map(|c| {
            vec![
                c.figure.clone(),
                c.group.clone(),
                c.regime.clone(),
                c.points.to_string(),
                c.fit
                    .as_ref()
                    .map(fit_text)
                    .unwrap_or_else(|| "not fitted: fewer than 2 points".into()),
                match c.theory {
                    Some(t) => format!(
                        "{}{:.2} ({})",
                        if t.exact { "" } else { "at most " },
                        t.rate,
                        t.why
                    ),
                    None => "none".into(),
                },
                match c.rate {
                    Rate::AsTheory => "holds it",
                    Rate::Steeper => "steeper",
                    Rate::Shallower => "shallower",
                    Rate::Unknown => "—",
                }
                .to_string(),
            ]
        })
        .collect();
    sec.table(
        &[
            "figure".into(),
            "points".into(),
            "regime".into(),
            "N fitted".into(),
            "RMSE ∝ N^s (95 % interval)".into(),
            "theory's rate".into(),
            "interval vs theory".into(),
        ],
        &rows,
    );
    let held = f.fits.iter().filter(|c| c.rate == Rate::AsTheory).count();
    let judged = f.fits.iter().filter(|c| c.rate != Rate::Unknown).count();
    if judged > 0 {
        sec.answer(&format!(
            "In {held} of {judged} fits with an interval the measured 95 % interval holds \
             the theory's rate. One point set spanning the run converges faster than \
             N^(−1/2) at every N (N^(−3/2) in 1D for a smooth integrand)."
        ));
    }
    sec
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::spec::Regime;

    fn curve(group: &str, x_min: Option<f64>, ci: Option<(f64, f64)>) -> CurveFit {
        CurveFit {
            group: group.into(),
            regime: Regime {
                name: "r".into(),
                x_min,
                x_max: None,
            },
            fit: Some(PowerFit {
                slope: -0.5,
                slope_ci: ci,
                intercept: 0.0,
                n: 4,
            }),
            theory: None,
            used: vec![1.0; 4],
            left_out: vec![],
        }
    }

    #[test]
    fn rates_are_read_against_the_theory_of_each_regime() {
        let fits = vec![
            curve("independent", None, Some((-0.6, -0.4))),
            curve("sobol", None, Some((-1.1, -0.9))),
            curve("stratified", None, Some((-1.6, -1.4))),
            curve("stratified", Some(4096.0), Some((-0.45, -0.3))),
            curve("two points", None, None),
        ];
        let f = findings([("sine", fits.as_slice())]);
        let rates: Vec<Rate> = f.fits.iter().map(|c| c.rate).collect();
        assert_eq!(
            rates,
            [
                Rate::AsTheory,
                Rate::Shallower,
                Rate::AsTheory,
                Rate::Shallower,
                Rate::Unknown
            ]
        );
        assert_eq!(f.fits[1].theory.unwrap().rate, -1.5);
        assert_eq!(f.fits[3].theory.unwrap().rate, -0.5);
        assert_eq!(theory_rate("disk", "stratified", None).unwrap().rate, -1.0);
        assert!(!theory_rate("disk", "sobol", None).unwrap().exact);
        // A spanning set keeps its rate past one batch; a per-batch set does not.
        assert_eq!(
            theory_rate("sine", "sobol-run", Some(4096.0)).unwrap().rate,
            -1.5
        );
        assert_eq!(
            theory_rate("sine", "sobol", Some(4096.0)).unwrap().rate,
            -0.5
        );
    }
}
