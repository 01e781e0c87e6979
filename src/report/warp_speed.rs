//! Speeds of the hemisphere warps (uniform, Malley's cosine, cosine by inversion), measured
//! in process for the report, with a check that the two cosine warps have the same density.
//!
//! Timing is for the report only (tests never time anything): each warp maps the same
//! `n` precomputed uniform points, `repeats` times; the median wall time per sample is
//! reported. The density check: the mean of `cos θ` over the samples against its exact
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

fn run<W: Warp<U = DVec2, X = DVec3>>(
    warp: &W,
    name: &'static str,
    us: &[DVec2],
    repeats: usize,
    claimed: impl Fn(DVec3) -> f64,
    exact_cos: f64,
) -> WarpSpeed {
    let mut times = Vec::with_capacity(repeats);
    for _ in 0..repeats.max(1) {
        let t0 = std::time::Instant::now();
        let mut acc = 0.0;
        for &u in us {
            let s = warp.sample(black_box(u));
            acc += s.x.z + s.pdf;
        }
        black_box(acc);
        times.push(t0.elapsed().as_secs_f64());
    }
    times.sort_by(f64::total_cmp);
    let median = times[times.len() / 2];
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
        ns_per_sample: median * 1e9 / us.len().max(1) as f64,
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
    vec![
        run(
            &UniformHemisphere,
            "uniform-hemisphere",
            &us,
            repeats,
            |_| INV_TWO_PI,
            0.5,
        ),
        run(
            &CosineHemisphere,
            MALLEY,
            &us,
            repeats,
            |w| w.z * INV_PI,
            2.0 / 3.0,
        ),
        run(
            &CosineHemisphereInversion,
            INVERSION,
            &us,
            repeats,
            |w| w.z * INV_PI,
            2.0 / 3.0,
        ),
    ]
}
