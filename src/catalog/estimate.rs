//! [`estimate`] and [`estimate_all`]: an estimator and a case looked up by name, run, and reported.

use super::{cases, estimators};
use crate::error::ParamError;
use crate::estimator::Estimator;
use crate::estimator::run::run;
use crate::estimator::verdict::{EstimateReport, check_samples, report_from_run};
use crate::params::Params;
use crate::points::PointSet;
use crate::stats::mean_test::ZERO_VARIANCE_REL;

/// Builds case and estimator by name, with every `--param` key accounted for.
pub fn build(
    case: &str,
    case_params: &Params,
    estimator: &str,
) -> Result<(cases::Case, Box<dyn Estimator>), ParamError> {
    let c = cases::build(case, case_params)?;
    estimators::info(estimator)?;
    let mut allowed = cases::param_names(case);
    allowed.extend(estimators::param_names(estimator));
    case_params.reject_unknown(&allowed)?;
    let e = estimators::build(&c, estimator, case_params)?;
    Ok((c, e))
}

/// Runs estimator `estimator` on case `case` with `samples` samples of point set `points`
/// seeded `seed`, and reports the verdict at `α =` [`ALPHA`](crate::estimator::ALPHA), the variance with Bonett's
/// interval, and the cost.
///
/// # Density
///
/// The estimator's `Y`; its mean estimates the case's exact value.
///
/// # Mapping
///
/// [`run`] (batched, parallel, deterministic), then
/// [`mean_verdict`](crate::stats::mean_test::mean_verdict) (z test with the reliability
/// checks), [`variance_ci`](crate::stats::variance_ci::variance_ci) (Bonett 2006),
/// [`efficiency`](crate::stats::efficiency::efficiency) `= 1/(V·t)` (Veach 1997 §2.3).
///
/// # Inverse
///
/// Not applicable.
///
/// # Example
///
/// ```
/// use mclab::params::Params;
/// use mclab::catalog::estimate;
/// use mclab::points::PointSet;
/// let r = estimate("disk", &Params::default(), "light-area", PointSet::Independent, 20_000, 1)
///     .unwrap();
/// assert_eq!(r.verdict.name(), "consistent");
/// assert!(estimate("disk", &Params::default(), "light-solid-angle", PointSet::Sobol, 10, 1)
///     .is_err());
/// ```
pub fn estimate(
    case: &str,
    case_params: &Params,
    estimator: &str,
    points: PointSet,
    samples: u64,
    seed: u64,
) -> Result<EstimateReport, ParamError> {
    let samples = check_samples(samples)?;
    let (c, e) = build(case, case_params, estimator)?;
    let r = run(&e, points, samples, seed);
    Ok(report_from_run(
        case,
        case_params,
        estimator,
        points,
        seed,
        c.exact(),
        &r,
    ))
}

/// Every estimator applicable to `case`, each run as [`estimate`], sorted by efficiency
/// (highest first; zero-variance estimators, of unbounded efficiency, first of all).
pub fn estimate_all(
    case: &str,
    case_params: &Params,
    points: PointSet,
    samples: u64,
    seed: u64,
) -> Result<Vec<EstimateReport>, ParamError> {
    let samples = check_samples(samples)?;
    let c = cases::build(case, case_params)?;
    let names = estimators::applicable_names(&c);
    let mut allowed = cases::param_names(case);
    for n in &names {
        allowed.extend(estimators::param_names(n));
    }
    case_params.reject_unknown(&allowed)?;
    let mut out = Vec::with_capacity(names.len());
    for name in names {
        let e = estimators::build(&c, name, case_params)?;
        let r = run(&e, points, samples, seed);
        out.push(report_from_run(
            case,
            case_params,
            name,
            points,
            seed,
            c.exact(),
            &r,
        ));
    }
    out.sort_by(|a, b| {
        let key = |r: &EstimateReport| match r.efficiency {
            None if r.variance.sqrt() <= ZERO_VARIANCE_REL * r.exact.abs().max(r.mean.abs()) => {
                f64::INFINITY
            }
            None => f64::NEG_INFINITY,
            Some(e) => e,
        };
        key(b).total_cmp(&key(a))
    });
    Ok(out)
}
