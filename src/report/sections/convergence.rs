//! Section 6, convergence (`convergence`): the fitted rate of the RMSE in N for independent,
//! stratified and Sobol points, against the Monte Carlo rate `N^(−1/2)`.

use super::experiment::Experiment;
use crate::experiment::figure::fit_text;
use crate::experiment::results::PowerFit;
use crate::report::Runs;
use crate::report::page::Section;

/// The experiment.
pub const NAME: &str = "convergence";

/// The Monte Carlo rate's exponent: RMSE ∝ N^(−1/2).
pub const MONTE_CARLO_RATE: f64 = -0.5;

/// A fitted rate against [`MONTE_CARLO_RATE`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rate {
    /// The interval holds −1/2.
    MonteCarlo,
    /// The interval lies below −1/2.
    Steeper,
    /// The interval lies above −1/2.
    Shallower,
    /// No interval (two points).
    Unknown,
}

impl Rate {
    /// The rate of a fit.
    pub fn of(fit: &PowerFit) -> Rate {
        match fit.slope_ci {
            Some((lo, hi)) if lo <= MONTE_CARLO_RATE && MONTE_CARLO_RATE <= hi => Rate::MonteCarlo,
            Some((_, hi)) if hi < MONTE_CARLO_RATE => Rate::Steeper,
            Some(_) => Rate::Shallower,
            None => Rate::Unknown,
        }
    }
}

/// One fitted curve.
#[derive(Debug, Clone, PartialEq)]
pub struct Fitted {
    /// The figure's name.
    pub figure: String,
    /// The curve's label.
    pub group: String,
    /// The fit.
    pub fit: PowerFit,
    /// Its rate.
    pub rate: Rate,
}

/// What the section shows: every fitted curve of every figure.
#[derive(Debug, Clone, PartialEq)]
pub struct Findings {
    /// In figure order.
    pub fits: Vec<Fitted>,
}

/// The findings from the figures' fits (figure name, fits).
pub fn findings<'a>(
    figures: impl IntoIterator<Item = (&'a str, &'a [(String, PowerFit)])>,
) -> Findings {
    Findings {
        fits: figures
            .into_iter()
            .flat_map(|(figure, fits)| {
                fits.iter().map(move |(group, fit)| Fitted {
                    figure: figure.to_string(),
                    group: group.clone(),
                    fit: *fit,
                    rate: Rate::of(fit),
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
    let lines: Vec<String> = f
        .fits
        .iter()
        .map(|c| {
            let rate = match c.rate {
                Rate::MonteCarlo => ", consistent with N^(−1/2)",
                Rate::Steeper => ", steeper than N^(−1/2)",
                Rate::Shallower => ", shallower than N^(−1/2)",
                Rate::Unknown => "",
            };
            format!(
                "{} — {}: RMSE ∝ N^s, {}{rate}",
                c.figure,
                c.group,
                fit_text(&c.fit)
            )
        })
        .collect();
    if !lines.is_empty() {
        sec.answer(&format!("Measured (95 % intervals): {}.", lines.join("; ")));
    }
    sec
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rates_are_read_from_the_slope_intervals() {
        let fit = |ci| PowerFit {
            slope: -0.5,
            slope_ci: ci,
            intercept: 0.0,
            n: 4,
        };
        let fits = vec![
            ("independent".to_string(), fit(Some((-0.6, -0.4)))),
            ("sobol".to_string(), fit(Some((-1.1, -0.9)))),
            ("stratified".to_string(), fit(Some((-0.45, -0.3)))),
            ("two points".to_string(), fit(None)),
        ];
        let f = findings([("rmse", fits.as_slice())]);
        let rates: Vec<Rate> = f.fits.iter().map(|c| c.rate).collect();
        assert_eq!(
            rates,
            [
                Rate::MonteCarlo,
                Rate::Steeper,
                Rate::Shallower,
                Rate::Unknown
            ]
        );
        assert_eq!(f.fits[1].figure, "rmse");
    }
}
