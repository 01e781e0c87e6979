//! [`UserEstimator`]: a user's estimator as a closure from a uniform point of dimension `d`
//! to a value, run on mclab's point sets by the same sample loop as `mclab estimate`
//! ([`crate::estimator::run::run`]: fixed batches, one stream per batch, results that depend
//! on the seed alone) and judged by the same verdict
//! ([`crate::estimator::verdict::report_from_run`]): `consistent` / `biased` / `unreliable`
//! with reasons, variance interval, cost and efficiency.
//!
//! # Example
//! ```
//! use mclab::harness::UserEstimator;
//! use mclab::points::PointSet;
//! // ∫₀¹ 3x² dx = 1 by uniform sampling.
//! let est = UserEstimator::new("uniform", 1, |u: &[f64]| 3.0 * u[0] * u[0]);
//! let check = est.check(Some(1.0), PointSet::Sobol, 100_000, 3);
//! assert!(check.passed(), "{}", check.report.verdict.name());
//! ```

use crate::estimator::Estimator;
use crate::estimator::run::run;
use crate::estimator::verdict::{EstimateReport, report_from_run};
use crate::params::Params;
use crate::points::PointSet;
use crate::stats::mean_test::Verdict;
use statrs::distribution::{ContinuousCDF, Normal};
use std::fmt;

type EvalFn = Box<dyn Fn(&[f64]) -> f64 + Send + Sync>;

/// A user's estimator: `Y(u)` for `u ∈ [0,1)^dims`, whose expectation is the integral it
/// estimates.
pub struct UserEstimator {
    name: String,
    dims: usize,
    f: EvalFn,
}

impl UserEstimator {
    /// An estimator named `name` of `dims ≥ 1` uniform numbers (`dims` is raised to 1).
    pub fn new(
        name: impl Into<String>,
        dims: usize,
        f: impl Fn(&[f64]) -> f64 + Send + Sync + 'static,
    ) -> Self {
        UserEstimator {
            name: name.into(),
            dims: dims.max(1),
            f: Box::new(f),
        }
    }

    /// Runs `samples` samples (at least 1) on `points` from `seed` and judges the mean
    /// against `exact`; with `None`, the report's mean, standard error and intervals stand
    /// alone (its `z`, `p_value` and `verdict` are then those of the mean against itself:
    /// compare two estimators with [`EstimatorCheck::agrees_with`]).
    pub fn check(
        &self,
        exact: Option<f64>,
        points: PointSet,
        samples: u64,
        seed: u64,
    ) -> EstimatorCheck {
        let r = run(self, points, samples.max(1), seed);
        let target = exact.unwrap_or_else(|| r.moments.mean());
        let report = report_from_run(
            "user",
            &Params::default(),
            &self.name,
            points,
            seed,
            target,
            &r,
        );
        EstimatorCheck { exact, report }
    }
}

impl Estimator for UserEstimator {
    fn dims(&self) -> usize {
        self.dims
    }
    fn eval(&self, u: &[f64]) -> f64 {
        (self.f)(u)
    }
}

/// The verdict on a user's estimator: the `mclab estimate` report, and whether an exact
/// value was given.
#[derive(Debug, Clone)]
pub struct EstimatorCheck {
    /// The exact value tested against, if any.
    pub exact: Option<f64>,
    /// The report (the keys of `mclab estimate --json`).
    pub report: EstimateReport,
}

impl EstimatorCheck {
    /// Whether an exact value was given and the verdict is `consistent`.
    pub fn passed(&self) -> bool {
        self.exact.is_some() && self.report.verdict == Verdict::Consistent
    }

    /// The two-sided p-value of `z = (mean − exact)/std_error` (1 without an exact value).
    pub fn p_value(&self) -> f64 {
        if self.exact.is_some() {
            self.report.p_value
        } else {
            1.0
        }
    }

    /// Panics with the report unless [`passed`](Self::passed).
    #[track_caller]
    pub fn assert_unbiased(&self) {
        if !self.passed() {
            panic!("estimator is not consistent with its exact value\n{self}");
        }
    }

    /// The two-sided p-value that two independent runs have the same expectation:
    /// `z = (m₁ − m₂)/√(se₁² + se₂²)` (their standard errors as the verdict computes them:
    /// replicate-based on stratified and Sobol points).
    pub fn agrees_with(&self, other: &EstimatorCheck) -> f64 {
        let (a, b) = (&self.report, &other.report);
        let se = (a.std_error * a.std_error + b.std_error * b.std_error).sqrt();
        if se > 0.0 {
            2.0 * Normal::standard().sf(((a.mean - b.mean) / se).abs())
        } else if a.mean == b.mean {
            1.0
        } else {
            0.0
        }
    }
}

impl fmt::Display for EstimatorCheck {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let r = &self.report;
        write!(
            f,
            "{} on {} points, {} samples, seed {}: mean {:.6} ± {:.2e}",
            r.estimator, r.points, r.samples, r.seed, r.mean, r.std_error
        )?;
        match self.exact {
            Some(x) => write!(
                f,
                ", exact {x}, z = {:.2}, p = {:.3e}: {}",
                r.z,
                r.p_value,
                r.verdict.name()
            )?,
            None => write!(f, " (no exact value)")?,
        }
        let ci = |v: Option<f64>| v.map_or("∞".to_string(), |v| format!("{v:.4e}"));
        write!(
            f,
            "; variance {:.4e} [{}, {}], {:.1} ns/sample, efficiency {}",
            r.variance,
            ci(r.variance_ci[0]),
            ci(r.variance_ci[1]),
            r.ns_per_sample,
            r.efficiency
                .map_or("unbounded".to_string(), |e| format!("{e:.3e}"))
        )?;
        for reason in &r.reasons {
            write!(f, "\n  {reason}")?;
        }
        Ok(())
    }
}
