//! Speeds of the hemisphere warps (uniform, Malley's cosine, cosine by inversion), measured
//! in process for the report, with a check that the two cosine warps have the same density.
//!
//! Timing is for the report only (tests never time anything): each warp maps the same
//! `n` precomputed uniform points, `repeats` times, the warps taking turns within each
//! repeat (so a slow spell of the machine falls on all of them); the median wall time per
//! sample is reported, and every repeat's time is kept as a timing replicate
//! (`ns_replicates`) for the intervals of the speeds and their ratios. The density check: the mean of `cos θ` over the samples against its exact
//! value (`1/2` for uniform, `2/3` for cosine-weighted), as a z score, and the largest
//! relative difference between the warp's `pdf` at its samples and the claimed density.
//!
//! # Example
//!
//! ```
//! let rows = mclab::report::warp_speed::measure(1000, 3, 0x5eed_0009);
//! assert_eq!(rows.len(), 3);
//! assert!(rows.iter().all(|r| r.ns_per_sample > 0.0 && r.max_pdf_error < 1e-12));
//! ```

use crate::math::{INV_PI, INV_TWO_PI};
use crate::points::stream::{batch_rng, uniform};
use crate::stats::moments::Moments;
use crate::warp::Warp;
use crate::warp::hemisphere::{CosineHemisphere, CosineHemisphereInversion, UniformHemisphere};
use glam::{DVec2, DVec3};
use std::hint::black_box;

/// The command-line name of Malley's cosine-weighted hemisphere warp.
pub const MALLEY: &str = "cosine-hemisphere";

/// The command-line name of the cosine-weighted hemisphere warp by inversion.
pub const INVERSION: &str = "cosine-hemisphere-inversion";

/// One warp's measurements.
#[derive(Debug, Clone, PartialEq)]
pub struct WarpSpeed {
    /// The warp's command-line name.
    pub warp: &'static str,
    /// Median wall time per sample, nanoseconds.
    pub ns_per_sample: f64,
    /// Each repeat's wall time per sample, nanoseconds, in the order measured.
    pub ns_replicates: Vec<f64>,
    /// Mean of `cos θ` over the samples.
    pub mean_cos: f64,
    /// Its standard error.
    pub std_error: f64,
    /// The exact mean of `cos θ` under the claimed density.
    pub exact_cos: f64,
    /// `(mean − exact)/std_error`.
    pub z: f64,
    /// Largest `|pdf(x)/claimed(x) − 1|` over the samples.
    pub max_pdf_error: f64,
    /// Samples per repeat.
    pub samples: usize,
}

/// One timed pass of `warp` over `us`: wall seconds.
fn time_once<W: Warp<U = DVec2, X = DVec3>>(warp: &W, us: &[DVec2]) -> f64 {
    let t0 = std::time::Instant::now();
    let mut acc = 0.0;
    for &u in us {
        let s = warp.sample(black_box(u));
        acc += s.x.z + s.pdf;
    }
    black_box(acc);
    t0.elapsed().as_secs_f64()
}

/// The density check of `warp` over `us` and its timings `seconds` (one per repeat).
fn check<W: Warp<U = DVec2, X = DVec3>>(
    warp: &W,
    name: &'static str,
    us: &[DVec2],
    seconds: &[f64],
    claimed: impl Fn(DVec3) -> f64,
    exact_cos: f64,
) -> WarpSpeed {
    let per = |s: f64| s * 1e9 / us.len().max(1) as f64;
    let ns_replicates: Vec<f64> = seconds.iter().map(|&s| per(s)).collect();
    let mut sorted = ns_replicates.clone();
    sorted.sort_by(f64::total_cmp);
    let median = sorted.get(sorted.len() / 2).copied().unwrap_or(0.0);
    let mut m = Moments::default();
    let mut max_err: f64 = 0.0;
    for &u in us {
        let s = warp.sample(u);
        m.push(s.x.z);
        let c = claimed(s.x);
        max_err = max_err.max((s.pdf / c - 1.0).abs());
    }
    WarpSpeed {
        warp: name,
        ns_per_sample: median,
        ns_replicates,
        mean_cos: m.mean(),
        std_error: m.std_error(),
        exact_cos,
        z: (m.mean() - exact_cos) / m.std_error(),
        max_pdf_error: max_err,
        samples: us.len(),
    }
}

/// Measures the three hemisphere warps on `n` points from stream `(seed, 0)`.
pub fn measure(n: usize, repeats: usize, seed: u64) -> Vec<WarpSpeed> {
    let mut rng = batch_rng(seed, 0);
    let us: Vec<DVec2> = (0..n)
        .map(|_| DVec2::new(uniform(&mut rng), uniform(&mut rng)))
        .collect();
    let mut seconds = [const { Vec::new() }; 3];
    for _ in 0..repeats.max(1) {
        seconds[0].push(time_once(&UniformHemisphere, &us));
        seconds[1].push(time_once(&CosineHemisphere, &us));
        seconds[2].push(time_once(&CosineHemisphereInversion, &us));
    }
    vec![
        check(
            &UniformHemisphere,
            "uniform-hemisphere",
            &us,
            &seconds[0],
            |_| INV_TWO_PI,
            0.5,
        ),
        check(
            &CosineHemisphere,
            MALLEY,
            &us,
            &seconds[1],
            |w| w.z * INV_PI,
            2.0 / 3.0,
        ),
        check(
            &CosineHemisphereInversion,
            INVERSION,
            &us,
            &seconds[2],
            |w| w.z * INV_PI,
            2.0 / 3.0,
        ),
    ]
}
