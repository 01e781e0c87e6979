//! Batched sampling: one warp over a slice of points, compiled for the widest vector unit
//! the CPU reports at run time.
//!
//! A warp's `sample` is branch-free arithmetic (selects, square roots, polynomials), so a
//! loop over many points vectorises: lane `i` of a vector register carries point `i`. The
//! x86-64 baseline has 2-wide SSE2 vectors; [`batch`] also compiles the loop for AVX2
//! (4 lanes) and AVX-512 (8 lanes) and runs the widest copy the CPU has
//! ([`crate::math::simd`]). All copies perform the same IEEE-754 operations in the same order on every point
//! (no fused multiply-add is enabled, and Rust never reassociates floating point), so the
//! samples are the same bits on every machine and every path.

use super::Sampled;
use crate::math::simd::{self, Width};
use glam::DVec2;

/// `out[i] = f(u[i])` for `i` below the shorter length, vectorised where the CPU allows.
#[inline]
pub fn batch<U: Copy, X: Copy, F: Fn(U) -> Sampled<X>>(u: &[U], out: &mut [Sampled<X>], f: F) {
    map_into(u, out, f);
}

/// `out[i] = f(u)` with `u = (points[2i], points[2i+1])`, for `i` below the shorter length,
/// vectorised where the CPU allows (as [`batch`]): the estimators' loop over a batch.
#[inline]
pub fn batch_values<F: Fn(DVec2) -> f64>(points: &[f64], out: &mut [f64], f: F) {
    map_into(
        points.as_chunks::<2>().0,
        out,
        #[inline(always)]
        move |u: [f64; 2]| f(DVec2::from(u)),
    );
}

/// `out[i] = f(input[i])`: the one loop behind [`batch`] and [`batch_values`], run as the
/// copy compiled for the widest vector unit the CPU has ([`simd::map_with_width`]).
#[inline]
fn map_into<I: Copy, O, F: Fn(I) -> O>(input: &[I], out: &mut [O], f: F) {
    let ran = Width::ALL
        .into_iter()
        .rev()
        .any(|w| simd::map_with_width(w, input, out, &f));
    debug_assert!(ran, "the baseline copy always runs");
}

/// The [`Warp::sample_batch`](super::Warp::sample_batch) of a warp whose `sample` is
/// branch-free arithmetic: [`batch`] over `sample`. Used inside an `impl Warp for T` block.
macro_rules! vectorised_sample_batch {
    () => {
        #[inline]
        fn sample_batch(&self, u: &[Self::U], out: &mut [$crate::warp::Sampled<Self::X>]) {
            // A copy of the warp in the closure: read through `self` its fields are
            // reloaded (or gathered) in the loop.
            let w = *self;
            $crate::warp::batch::batch(
                u,
                out,
                #[inline(always)]
                move |u| w.sample(u),
            );
        }
    };
}
pub(crate) use vectorised_sample_batch;
