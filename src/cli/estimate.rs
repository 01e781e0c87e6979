//! `mclab estimate CASE --estimator (E | all) [--points P] [--param k=v]... [--samples N]
//! [--seed S] [--json]`: an estimator's verdict, variance and cost on an analytic case.

use super::CliError;
use crate::catalog::{estimate, estimate_all};
use crate::estimator::{ALPHA, EstimateReport, MAX_SAMPLES};
use crate::params::Params;
use crate::points::PointSet;
use crate::stats::mean_test::Verdict;

/// Arguments of `mclab estimate`.
#[derive(Debug, clap::Args)]
pub struct EstimateArgs {
    /// The case (see `mclab list`).
    pub case: String,
    /// The estimator, or `all` for every estimator applicable to the case.
    #[arg(long)]
    pub estimator: String,
    /// The point set: independent, stratified or sobol.
    #[arg(long, default_value = "independent")]
    pub points: String,
    /// A case parameter `key=value` (repeatable).
    #[arg(long = "param", value_name = "KEY=VALUE")]
    pub params: Vec<String>,
    /// Number of samples, in [1, 10^10].
    #[arg(long, default_value_t = 1_000_000)]
    pub samples: u64,
    /// Seed of the run.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Print JSON (an object; an array with `--estimator all`).
    #[arg(long)]
    pub json: bool,
}

fn point_set(name: &str) -> Result<PointSet, CliError> {
    PointSet::from_name(name).ok_or_else(|| {
        let names: Vec<&str> = PointSet::ALL.iter().map(|p| p.name()).collect();
        CliError::Input(format!(
            "--points: must be one of: {}, got '{name}'",
            names.join(", ")
        ))
    })
}

fn num(x: Option<f64>) -> String {
    x.map_or("-".to_string(), |v| format!("{v:.4e}"))
}

/// Runs `mclab estimate`.
pub fn run(args: EstimateArgs) -> Result<(), CliError> {
    if args.samples == 0 || args.samples > MAX_SAMPLES {
        return Err(CliError::Input(format!(
            "--samples: must be an integer in [1, {MAX_SAMPLES}], got {}",
            args.samples
        )));
    }
    let points = point_set(&args.points)?;
    let params = Params::parse(&args.params)?;
    let all = args.estimator == "all";
    let reports: Vec<EstimateReport> = if all {
        estimate_all(&args.case, &params, points, args.samples, args.seed)?
    } else {
        vec![estimate(
            &args.case,
            &params,
            &args.estimator,
            points,
            args.samples,
            args.seed,
        )?]
    };
    if args.json {
        let text = if all {
            serde_json::to_string(&reports)
        } else {
            serde_json::to_string(&reports[0])
        };
        outln!("{}", text.map_err(|e| CliError::Runtime(e.to_string()))?);
    } else {
        let r0 = &reports[0];
        outln!(
            "case {} (exact {:.12e}), {} {} samples, seed {}, α = {ALPHA} (two-sided z test)",
            r0.case,
            r0.exact,
            r0.samples,
            r0.points,
            r0.seed
        );
        outln!(
            "{:<20} {:>14} {:>10} {:>8} {:>8} {:<11} {:>11} {:>23} {:>8} {:>11}",
            "estimator",
            "mean",
            "std_error",
            "z",
            "p",
            "verdict",
            "variance",
            "variance 95% CI",
            "ns/smp",
            "efficiency"
        );
        for r in &reports {
            outln!(
                "{:<20} {:>14.8e} {:>10.3e} {:>8.3} {:>8.4} {:<11} {:>11.4e} [{:>10}, {:>10}] {:>8.2} {:>11}",
                r.estimator,
                r.mean,
                r.std_error,
                r.z,
                r.p_value,
                r.verdict.name(),
                r.variance,
                num(r.variance_ci[0]),
                num(r.variance_ci[1]),
                r.ns_per_sample,
                r.efficiency
                    .map_or("inf".to_string(), |e| format!("{e:.4e}")),
            );
            for reason in &r.reasons {
                outln!("    {reason}");
            }
        }
    }
    if reports.iter().any(|r| r.verdict == Verdict::Biased) {
        Err(CliError::Verdict)
    } else {
        Ok(())
    }
}
