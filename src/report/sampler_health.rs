//! Sampler health for the report: the chi-square verdict of every warp in the catalog (at
//! its default parameters, Šidák-corrected over the whole suite, each warp on its own
//! stream [`suite_seed`]`(seed, warp)`, as `mclab warp-test --all` does) with its figure
//! (histograms, warped point cloud, warped grid), and deliberately wrong warps ("mutants") tested at
//! growing sample counts to show where the test starts to catch each.
//!
//! The mutants wrap real catalog warps and change one thing:
//! - `cosine-claims-uniform-sampler`: samples uniform directions but claims the cosine
//!   density (a wrong sampler behind a right pdf);
//! - `disk-polar-without-sqrt`: the polar disk map with `r = R·u` instead of `R·√u`;
//! - `sphere-pdf-1pct-high`: uniform sphere directions with a pdf 1 % too high (it no longer
//!   integrates to one);
//! - `lobe-exponent-1pct-off`: a cosine-power lobe sampled with exponent 10.1, claiming 10.
//!
//! # Example
//!
//! ```no_run
//! let dir = std::env::temp_dir().join("mclab-health-doc");
//! let h = mclab::report::sampler_health::measure(&dir, 100_000, &[1_000, 10_000], 1).unwrap();
//! assert!(h.verdicts.iter().all(|v| v.passed));
//! ```

use crate::ParamError;
use crate::catalog::warps::{self, DynWarp, WARPS, WarpInfo};
use crate::harness::warp_test::{FAMILY_ALPHA, suite_seed, tests_per_warp, warp_test};
use crate::params::Params;
use crate::stats::chart::Chi2Chart as Chart;
use crate::stats::sidak::sidak_alpha;
use glam::{DVec2, DVec3};
use std::path::Path;

/// One warp's verdict.
#[derive(Debug, Clone, PartialEq)]
pub struct WarpVerdict {
    /// The warp's name.
    pub warp: String,
    /// Samples drawn.
    pub samples: u64,
    /// The seed of its uniform stream, [`suite_seed`]`(seed, warp)`.
    pub stream_seed: u64,
    /// The deciding p-value (the smallest over the warp's binnings).
    pub p_value: f64,
    /// The per-test α (Šidák over the suite).
    pub alpha: f64,
    /// Whether every binning passed.
    pub passed: bool,
    /// The histogram SVG, relative to the report folder (if drawn).
    pub figure: Option<String>,
}

/// A mutant's outcome at each sample count.
#[derive(Debug, Clone, PartialEq)]
pub struct MutantResult {
    /// The mutant's name.
    pub name: String,
    /// What is wrong with it.
    pub what: String,
    /// Each count tried.
    pub trials: Vec<Trial>,
}

/// A mutant and its correct parent at one sample count (same seed).
#[derive(Debug, Clone, PartialEq)]
pub struct Trial {
    /// Samples.
    pub samples: u64,
    /// The mutant's deciding p-value.
    pub p_value: f64,
    /// Whether the mutant was rejected.
    pub rejected: bool,
    /// Why, when the engine failed outright rather than on the statistic.
    pub failure: Option<String>,
    /// Whether the correct parent passed at the same count and seed.
    pub parent_passed: bool,
}

impl MutantResult {
    /// The smallest sample count at which the mutant was rejected while its correct
    /// parent passed (a rejection of both says nothing about the mutant).
    pub fn caught_at(&self) -> Option<u64> {
        self.trials
            .iter()
            .find(|t| t.rejected && t.parent_passed)
            .map(|t| t.samples)
    }
}

/// Everything the section shows.
#[derive(Debug, Clone, PartialEq)]
pub struct SamplerHealth {
    /// One verdict per catalog warp.
    pub verdicts: Vec<WarpVerdict>,
    /// The mutants.
    pub mutants: Vec<MutantResult>,
    /// The seed.
    pub seed: u64,
    /// The family α.
    pub family_alpha: f64,
}

/// How a mutant differs from its parent.
#[derive(Clone, Copy, Debug)]
enum Change {
    /// Sample from `other`, claim the parent's pdf.
    SamplerFrom,
    /// Square the radius of a planar sample (r → r²/R).
    SquareRadius,
    /// Claim the pdf × 1.01.
    PdfHigh,
}

struct Mutant {
    parent: Box<dyn DynWarp>,
    other: Option<Box<dyn DynWarp>>,
    change: Change,
}

impl DynWarp for Mutant {
    fn info(&self) -> &'static WarpInfo {
        self.parent.info()
    }
    fn sample(&self, u: DVec2) -> (DVec3, f64) {
        match self.change {
            Change::SamplerFrom => {
                let (x, _) = self.other.as_ref().unwrap_or(&self.parent).sample(u);
                (x, self.parent.pdf(x))
            }
            Change::SquareRadius => {
                let (x, pdf) = self.parent.sample(u);
                (x * x.length(), pdf)
            }
            Change::PdfHigh => {
                let (x, pdf) = self.parent.sample(u);
                (x, pdf * 1.01)
            }
        }
    }
    fn pdf(&self, x: DVec3) -> f64 {
        match self.change {
            Change::PdfHigh => self.parent.pdf(x) * 1.01,
            _ => self.parent.pdf(x),
        }
    }
    fn invert(&self, _: DVec3) -> Option<DVec2> {
        None
    }
    fn chart(&self) -> Chart {
        self.parent.chart()
    }
}

fn build(name: &str, params: &[&str]) -> Result<Box<dyn DynWarp>, ParamError> {
    warps::build(name, &Params::parse(params)?)
}

fn mutants() -> Result<Vec<(String, String, Mutant)>, ParamError> {
    Ok(vec![
        (
            "cosine-claims-uniform-sampler".into(),
            "uniform hemisphere samples behind the cosine pdf".into(),
            Mutant {
                parent: build("cosine-hemisphere", &[])?,
                other: Some(build("uniform-hemisphere", &[])?),
                change: Change::SamplerFrom,
            },
        ),
        (
            "disk-polar-without-sqrt".into(),
            "polar disk map with r = R·u instead of R·√u".into(),
            Mutant {
                parent: build("uniform-disk-polar", &[])?,
                other: None,
                change: Change::SquareRadius,
            },
        ),
        (
            "sphere-pdf-1pct-high".into(),
            "uniform sphere with its pdf 1 % too high".into(),
            Mutant {
                parent: build("uniform-sphere", &[])?,
                other: None,
                change: Change::PdfHigh,
            },
        ),
        (
            "lobe-exponent-1pct-off".into(),
            "cosine-power lobe sampled with exponent 10.1, claiming 10".into(),
            Mutant {
                parent: build("cosine-power-lobe", &["exponent=10"])?,
                other: Some(build("cosine-power-lobe", &["exponent=10.1"])?),
                change: Change::SamplerFrom,
            },
        ),
    ])
}

/// Tests every catalog warp at `samples` (histograms into `dir/sampler-health/`) and each
/// mutant at every count of `mutant_samples`.
pub fn measure(
    dir: &Path,
    samples: u64,
    mutant_samples: &[u64],
    seed: u64,
) -> Result<SamplerHealth, String> {
    let figs = dir.join("sampler-health");
    crate::output::interrupt::create_dir_all(&figs)
        .map_err(|e| format!("{}: {e}", figs.display()))?;
    let targets: Vec<Box<dyn DynWarp>> = WARPS
        .iter()
        .map(|i| warps::build(i.name, &Params::default()))
        .collect::<Result<_, _>>()
        .map_err(|e| e.to_string())?;
    let tests: usize = targets
        .iter()
        .map(|w| tests_per_warp(w.as_ref(), samples))
        .sum();
    let alpha = sidak_alpha(FAMILY_ALPHA, tests);
    let mut verdicts = Vec::new();
    for w in &targets {
        let stream = suite_seed(seed, w.info().name);
        let r = warp_test(w.as_ref(), Default::default(), samples, stream, alpha);
        let file = format!("{}.svg", r.warp);
        let figure = super::figures::warp_histograms(&r, &figs.join(&file))
            .ok()
            .map(|_| format!("sampler-health/{file}"));
        verdicts.push(WarpVerdict {
            warp: r.warp.clone(),
            samples,
            stream_seed: stream,
            p_value: r.p_value,
            alpha,
            passed: r.passed,
            figure,
        });
    }
    let mut results = Vec::new();
    for (name, what, m) in mutants().map_err(|e| e.to_string())? {
        let mut trials = Vec::new();
        for &n in mutant_samples {
            let a = sidak_alpha(FAMILY_ALPHA, tests_per_warp(&m, n));
            let r = warp_test(&m, Default::default(), n, seed, a);
            let a_parent = sidak_alpha(FAMILY_ALPHA, tests_per_warp(m.parent.as_ref(), n));
            let parent = warp_test(m.parent.as_ref(), Default::default(), n, seed, a_parent);
            let failure = r.failure.map(|f| f.to_string()).or_else(|| {
                r.binnings
                    .iter()
                    .find_map(|b| b.failure.as_ref().map(|f| f.to_string()))
            });
            trials.push(Trial {
                samples: n,
                p_value: r.p_value,
                rejected: !r.passed,
                failure,
                parent_passed: parent.passed,
            });
        }
        results.push(MutantResult { name, what, trials });
    }
    Ok(SamplerHealth {
        verdicts,
        mutants: results,
        seed,
        family_alpha: FAMILY_ALPHA,
    })
}
