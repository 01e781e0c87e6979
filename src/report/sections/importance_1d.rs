//! Section 3, importance sampling in 1D (`importance-1d`): the variance of `f(X)/p(X)` from
//! the uniform pdf to the zero-variance one, and which estimates the verdict flags.

use super::columns::{Column, add_columns_table, count, number, text};
use super::experiment::Experiment;
use crate::experiment::results::Value;
use crate::report::Runs;
use crate::report::page::Section;
use crate::report::rows::{EstimateRow, Rows};
use crate::stats::mean_test::Verdict;

/// The experiment.
pub const NAME: &str = "importance-1d";

/// One estimate named by its case, parameter `a` and estimator.
#[derive(Debug, Clone, PartialEq)]
pub struct Named {
    /// The case.
    pub case: String,
    /// Its parameter `a`, as the spec gave it (empty where the case has none).
    pub a: String,
    /// The estimator.
    pub estimator: String,
}

/// What the section shows.
#[derive(Debug, Clone, PartialEq)]
pub struct Findings {
    /// The estimates (a table row each).
    pub estimates: Vec<EstimateRow>,
    /// Those with zero measured variance.
    pub zero_variance: Vec<Named>,
    /// Those the verdict calls unreliable.
    pub unreliable: Vec<Named>,
}

/// The findings from the run's rows.
pub fn findings(rows: &Rows) -> Findings {
    let named = |e: &EstimateRow| Named {
        case: e.case.clone(),
        a: e.params.a.as_ref().map(Value::text).unwrap_or_default(),
        estimator: e.estimator.clone(),
    };
    Findings {
        estimates: rows.estimates().cloned().collect(),
        zero_variance: rows
            .estimates()
            .filter(|e| e.variance == Some(0.0))
            .map(named)
            .collect(),
        unreliable: rows
            .estimates()
            .filter(|e| e.verdict == Some(Verdict::Unreliable))
            .map(named)
            .collect(),
    }
}

/// The section.
pub fn section(runs: &Runs) -> Section {
    let exp = Experiment::of(runs, NAME);
    let f = exp.rows().map(findings);
    render(&exp, f.as_ref())
}

const COLUMNS: [Column<EstimateRow>; 9] = [
    ("case", |e| text(&e.case)),
    ("a", |e| e.params.a.clone()),
    ("estimator", |e| text(&e.estimator)),
    ("samples", |e| count(e.samples)),
    ("exact", |e| number(e.exact)),
    ("mean", |e| number(e.mean)),
    ("rel_error", |e| number(e.rel_error)),
    ("rel_variance", |e| number(e.rel_variance)),
    ("verdict", |e| {
        e.verdict.map(|v| Value::Text(v.name().into()))
    }),
];

/// The section's HTML from the experiment's state and, where it ran, its findings.
pub fn render(exp: &Experiment<'_>, f: Option<&Findings>) -> Section {
    let mut sec = Section::new(
        "importance-1d",
        "Importance sampling in 1D",
        "How does the choice of pdf change the variance of f(X)/p(X), from uniform to the \
         zero-variance pdf — and where is the variance infinite?",
    );
    if !exp.render(&mut sec) {
        return sec;
    }
    let Some(f) = f else { return sec };
    add_columns_table(&mut sec, &f.estimates.iter().collect::<Vec<_>>(), &COLUMNS);
    let list = |v: Vec<String>| {
        if v.is_empty() {
            "none".to_string()
        } else {
            v.join(", ")
        }
    };
    let zero = f
        .zero_variance
        .iter()
        .map(|n| match n.a.as_str() {
            "" => format!("{} ({})", n.case, n.estimator),
            a => format!("{} a = {a} ({})", n.case, n.estimator),
        })
        .collect();
    let flagged = f
        .unreliable
        .iter()
        .map(|n| format!("{} {} ({})", n.case, n.a, n.estimator))
        .collect();
    sec.answer(&format!(
        "Zero measured variance: {}. Flagged unreliable by the verdict (e.g. suspected \
         infinite variance): {}.",
        list(zero),
        list(flagged)
    ));
    sec
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::rows::{CaseParams, ResultRow};

    fn estimate(a: f64, estimator: &str, variance: f64, verdict: Verdict) -> ResultRow {
        ResultRow::Estimate(EstimateRow {
            case: "power".into(),
            estimator: estimator.into(),
            samples: 100,
            params: CaseParams {
                a: Some(Value::Num(a)),
                ..CaseParams::default()
            },
            variance: Some(variance),
            verdict: Some(verdict),
            ..EstimateRow::default()
        })
    }

    #[test]
    fn zero_variance_and_unreliable_estimates_are_named() {
        let rows = Rows {
            rows: vec![
                estimate(-0.75, "ideal", 0.0, Verdict::Consistent),
                estimate(-0.75, "uniform", 3.0, Verdict::Unreliable),
                estimate(2.0, "uniform", 0.1, Verdict::Consistent),
            ],
            non_finite: 0,
        };
        let f = findings(&rows);
        let names = |v: &[Named]| {
            v.iter()
                .map(|n| format!("{} {} {}", n.case, n.a, n.estimator))
                .collect::<Vec<_>>()
        };
        assert_eq!(names(&f.zero_variance), ["power -0.75 ideal"]);
        assert_eq!(names(&f.unreliable), ["power -0.75 uniform"]);
        assert_eq!(f.estimates.len(), 3);
    }
}
