//! `mclab warp-test (WARP | --all) [--param k=v]... [--samples N] [--seed S] [--json]
//! [--plot FILE.svg]`: the chi-square verdict of a warp (or of every warp, Šidák-corrected
//! over the whole suite).

use super::CliError;
use crate::catalog::warps::{self, DynWarp, WARPS};
use crate::harness::warp_test::{FAMILY_ALPHA, WarpTestReport, tests_per_warp, warp_test};
use crate::params::Params;
use crate::stats::sidak::sidak_alpha;
use std::path::PathBuf;

/// The largest `--samples` accepted: `10⁸`. The test keeps every sample's point in memory
/// for its several binnings (about 16 bytes a sample with the bins: 1.6 GB at `10⁸`,
/// 16 GB at `10⁹`), so the limit is what fits in a few GB of memory.
pub const MAX_SAMPLES: u64 = 100_000_000;

/// Arguments of `mclab warp-test`.
#[derive(Debug, clap::Args)]
pub struct WarpTestArgs {
    /// The warp (see `mclab list`); omit with `--all`.
    #[arg(required_unless_present = "all", conflicts_with = "all")]
    pub warp: Option<String>,
    /// Test every warp at its default parameters.
    #[arg(long)]
    pub all: bool,
    /// A warp parameter `key=value` (repeatable).
    #[arg(long = "param", value_name = "KEY=VALUE", conflicts_with = "all")]
    pub params: Vec<String>,
    /// Number of samples, in [100, 10^8] (every sample is kept for the binnings: about
    /// 1.6 GB at 10^8).
    #[arg(long, default_value_t = 1_000_000)]
    pub samples: u64,
    /// Seed of the run.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Print JSON (an object; an array with `--all`).
    #[arg(long)]
    pub json: bool,
    /// Draw observed and expected histograms and their difference to this SVG.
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
    let reports: Vec<WarpTestReport> = targets
        .iter()
        .map(|w| {
            let p = if args.all {
                Default::default()
            } else {
                params.pairs().clone()
            };
            warp_test(w.as_ref(), p, args.samples, args.seed, alpha)
        })
        .collect();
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
            "{:<28} {:>12} {:>6} {:>10}  {:<10} verdict",
            "warp",
            "statistic",
            "dof",
            "p-value",
            "decided by"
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
                "{:<28} {:>12.2} {:>6} {:>10.4}  {:<10} {verdict}",
                r.warp,
                r.statistic,
                r.dof,
                r.p_value,
                decider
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
