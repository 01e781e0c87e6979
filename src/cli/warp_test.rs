//! `mclab warp-test (WARP | --all) [--param k=v]... [--samples N] [--seed S] [--json]
//! [--plot FILE.svg]`: the chi-square verdict of a warp (or of every warp, Šidák-corrected
//! over the whole suite, each warp on its own stream seeded
//! [`suite_seed`]`(S, WARP)`, printed as `stream_seed`); `mclab warp-test --external CMD --domain DOMAIN [--param k=v]...
//! [--timeout SECONDS] [--precision f32]`: the same verdict on a sampler in another program
//! ([`crate::harness::external`]).

use super::CliError;
use crate::catalog::warps::{self, DynWarp, WARPS};
use crate::harness::warp_test::{
    FAMILY_ALPHA, WarpTestReport, suite_seed, tests_per_warp, warp_test,
};
use crate::params::Params;
use crate::stats::sidak::sidak_alpha;
use rayon::prelude::*;
use std::path::PathBuf;

/// The largest `--samples` accepted: `10⁸`. The points are binned batch by batch as they
/// are drawn (a few MB of buffers per worker), so the limit is one of run time, not of
/// memory.
pub const MAX_SAMPLES: u64 = 100_000_000;

/// Arguments of `mclab warp-test`.
#[derive(Debug, clap::Args)]
pub struct WarpTestArgs {
    /// The warp (see `mclab list`); omit with `--all` or `--external`.
    #[arg(required_unless_present_any = ["all", "external"], conflicts_with_all = ["all", "external"])]
    pub warp: Option<String>,
    /// Test every warp at its default parameters.
    #[arg(long, conflicts_with = "external")]
    pub all: bool,
    /// Test the sampler behind a pipe: `sh -c CMD`, spoken to by the external sampler
    /// protocol (docs/testing-your-code.md).
    #[arg(long, value_name = "CMD", requires = "domain")]
    pub external: Option<String>,
    /// The external sampler's domain: sphere, hemisphere, cone, disk, square, triangle,
    /// interval, half-line, discrete (its parameters by --param).
    #[arg(long, value_name = "DOMAIN", requires = "external")]
    pub domain: Option<String>,
    /// Seconds the external child may take to answer one request.
    #[arg(long, value_name = "SECONDS", default_value_t = crate::harness::external::DEFAULT_TIMEOUT, requires = "external")]
    pub timeout: f64,
    /// The external sampler's precision: f64, or f32 to widen the support test to float32
    /// rounding.
    #[arg(
        long,
        value_name = "f64|f32",
        default_value = "f64",
        requires = "external"
    )]
    pub precision: String,
    /// A warp parameter `key=value` (repeatable).
    #[arg(long = "param", value_name = "KEY=VALUE", conflicts_with = "all")]
    pub params: Vec<String>,
    /// Number of samples, in [100, 10^8].
    #[arg(long, default_value_t = 1_000_000)]
    pub samples: u64,
    /// Seed of the run.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Print JSON (an object; an array with `--all`).
    #[arg(long)]
    pub json: bool,
    /// Draw observed and expected histograms, their difference, the warped point cloud and
    /// the warped grid to this SVG.
    #[arg(long, value_name = "FILE.svg", conflicts_with = "all")]
    pub plot: Option<PathBuf>,
}

/// Runs `mclab warp-test`.
pub fn run(args: WarpTestArgs) -> Result<(), CliError> {
    if args.samples < 100 || args.samples > MAX_SAMPLES {
        return Err(CliError::Input(format!(
            "--samples: must be an integer in [100, {MAX_SAMPLES}], got {}",
            args.samples
        )));
    }
    let params = Params::parse(&args.params)?;
    if let Some(cmd) = &args.external {
        let report = external(&args, cmd, &params)?;
        let tests = report.binnings.len();
        return finish(&args, vec![report], tests);
    }
    let mut targets: Vec<Box<dyn DynWarp>> = Vec::new();
    if args.all {
        for info in WARPS {
            targets.push(warps::build(info.name, &Params::default())?);
        }
    } else {
        let name = args.warp.as_deref().unwrap_or_default();
        targets.push(warps::build(name, &params)?);
    }
    let tests: usize = targets
        .iter()
        .map(|w| tests_per_warp(w.as_ref(), args.samples))
        .sum();
    let alpha = sidak_alpha(FAMILY_ALPHA, tests);
    // Under --all each warp draws its own stream (`suite_seed`), so the suite's tests are
    // independent as Šidák's correction assumes; `seed` stays the run's, `stream_seed` is
    // the warp's. The warps run in parallel (each also runs its own batches and cells in
    // parallel), collected in catalog order; every report depends on its stream alone, so
    // the output is the same whatever the thread count.
    let pairs = params.pairs().clone();
    let run = |w: &dyn DynWarp| {
        if args.all {
            let s = suite_seed(args.seed, w.info().name);
            let mut r = warp_test(w, Default::default(), args.samples, s, alpha);
            r.seed = args.seed;
            r
        } else {
            warp_test(w, pairs.clone(), args.samples, args.seed, alpha)
        }
    };
    let reports: Vec<WarpTestReport> = targets.par_iter().map(|w| run(w.as_ref())).collect();
    finish(&args, reports, tests)
}

/// The `--external` run: validates its arguments and runs
/// [`crate::harness::external::external_warp_test`].
fn external(args: &WarpTestArgs, cmd: &str, params: &Params) -> Result<WarpTestReport, CliError> {
    use crate::harness::external::{ExternalOptions, external_warp_test};
    use crate::harness::{Domain, Precision};
    let domain = Domain::parse(args.domain.as_deref().unwrap_or_default(), params)?;
    if !(args.timeout > 0.0 && args.timeout <= 86_400.0) {
        return Err(CliError::Input(format!(
            "--timeout: must be a number of seconds in (0, 86400], got {}",
            args.timeout
        )));
    }
    let precision = Precision::parse(&args.precision)?;
    let options = ExternalOptions {
        samples: args.samples,
        seed: args.seed,
        timeout: std::time::Duration::from_secs_f64(args.timeout),
        precision,
    };
    let check = external_warp_test(cmd, domain, params.pairs().clone(), options)
        .map_err(|e| CliError::Input(e.to_string()))?;
    Ok(check.report)
}

/// Plots, prints and maps the verdict to the exit code.
fn finish(args: &WarpTestArgs, reports: Vec<WarpTestReport>, tests: usize) -> Result<(), CliError> {
    let alpha = reports.first().map_or(FAMILY_ALPHA, |r| r.alpha);
    if let Some(path) = &args.plot {
        crate::report::figures::warp_histograms(&reports[0], path).map_err(|e| {
            CliError::Input(format!("--plot {}: cannot write ({e})", path.display()))
        })?;
    }
    if args.json {
        let text = if args.all {
            serde_json::to_string(&reports)
        } else {
            serde_json::to_string(&reports[0])
        };
        outln!("{}", text.map_err(|e| CliError::Runtime(e.to_string()))?);
    } else {
        outln!(
            "chi-square goodness of fit: {} samples, seed {}, α = {FAMILY_ALPHA} over {tests} tests (Šidák: {alpha:.3e} each)",
            args.samples,
            args.seed
        );
        outln!(
            "{:<28} {:>12} {:>6} {:>10}  {:<10} {:<7} stream seed",
            "warp",
            "statistic",
            "dof",
            "p-value",
            "decided by",
            "verdict"
        );
        for r in &reports {
            let decider = r
                .binnings
                .iter()
                .find(|b| b.p_value == r.p_value)
                .map(|b| b.binning.as_str())
                .unwrap_or("-");
            let verdict = if r.passed { "pass" } else { "FAIL" };
            outln!(
                "{:<28} {:>12.2} {:>6} {:>10.4}  {:<10} {verdict:<7} {}",
                r.warp,
                r.statistic,
                r.dof,
                r.p_value,
                decider,
                r.stream_seed
            );
            if let Some(f) = &r.failure {
                outln!("    {f}");
            }
            for b in &r.binnings {
                if let Some(f) = &b.failure {
                    outln!("    {}: {f}", b.binning);
                }
            }
        }
    }
    if reports.iter().all(|r| r.passed) {
        Ok(())
    } else {
        Err(CliError::Verdict)
    }
}
