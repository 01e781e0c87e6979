//! A long run's memory is constant: the sample loop holds `O(GROUP)` batch tallies and one
//! point buffer per worker, whatever the sample count (docs/distributed.md, "Large runs").
//!
//! Measured honestly: a counting global allocator records the peak of live heap bytes
//! while `run` draws `2²²` and then `2²⁵` samples (8 times as many); the peaks must agree
//! within 64 KiB. A loop that kept per-batch results for the whole run (8192 batch tallies
//! of 80 bytes at `2²⁵`, vs 1024 at `2²²`) would exceed that by ~560 KiB and fail. This
//! file holds one test so no other test allocates while it measures.

use mclab::case::Line1D;
use mclab::estimator::line::{LineEstimator, Sampler1D};
use mclab::estimator::run::run;
use mclab::points::PointSet;
use std::sync::atomic::Ordering;

#[path = "common/counting_alloc.rs"]
mod counting_alloc;
use counting_alloc::{LIVE, PEAK};

const SEED: u64 = 0x5eed_3e30;

/// Peak live heap bytes above the live bytes at the start, during `run(samples)`.
fn peak_during(samples: u64) -> usize {
    let est = LineEstimator::new(
        Line1D::Square,
        Sampler1D::Uniform {
            lo: 0.0,
            width: 2.0,
        },
    );
    let base = LIVE.load(Ordering::Relaxed);
    PEAK.store(base, Ordering::Relaxed);
    let r = run(&est, PointSet::Independent, samples, SEED);
    assert_eq!(r.moments.count(), samples);
    PEAK.load(Ordering::Relaxed) - base
}

#[test]
fn a_long_run_holds_constant_memory() {
    peak_during(1 << 20); // warm up rayon's pool and thread-locals
    let small = peak_during(1 << 22);
    let large = peak_during(1 << 25);
    println!("peak live heap: {small} B at 2^22 samples, {large} B at 2^25");
    assert!(
        large <= small + 64 * 1024,
        "peak heap grew from {small} B to {large} B with 8x the samples"
    );
}
