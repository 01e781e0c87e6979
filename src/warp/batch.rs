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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::ONE_MINUS_EPSILON;
    use crate::points::stream::{batch_rng, uniform};
    use crate::warp::Warp;
    use crate::warp::cone::UniformCone;
    use crate::warp::disk::{UniformDiskConcentric, UniformDiskPolar};
    use crate::warp::hemisphere::{CosineHemisphere, CosineHemisphereInversion, UniformHemisphere};
    use crate::warp::sphere::UniformSphere;
    use glam::DVec2;

    const SEED: u64 = 0x5eed_ba7c;

    /// Points: the corners and centre of `[0,1)²`, then random ones (an odd count, so the
    /// vector loop's tail runs too).
    fn points() -> Vec<DVec2> {
        let e = ONE_MINUS_EPSILON;
        let mut u = vec![
            DVec2::new(0.0, 0.0),
            DVec2::new(e, e),
            DVec2::new(0.0, e),
            DVec2::new(e, 0.0),
            DVec2::new(0.5, 0.5),
            DVec2::new(0.5, 0.0),
        ];
        let mut rng = batch_rng(SEED, 0);
        u.extend((0..4093).map(|_| DVec2::new(uniform(&mut rng), uniform(&mut rng))));
        u
    }

    /// `sample_batch` and the loop compiled for each vector width this CPU has all give
    /// `sample`'s bits at every point (pdf included).
    fn same_bits<W: Warp<U = DVec2>>(w: &W, name: &str)
    where
        W::X: PartialEq + std::fmt::Debug,
    {
        let u = points();
        let one = |u: DVec2| w.sample(u);
        let mut a = vec![w.sample(u[0]); u.len()];
        w.sample_batch(&u, &mut a);
        let mut by_width = Vec::new();
        for width in Width::ALL {
            let mut b = a.clone();
            if simd::map_with_width(width, &u, &mut b, &one) {
                by_width.push((width, b));
            }
        }
        assert!(by_width.len() >= 2 || !cfg!(target_arch = "x86_64") || !Width::Avx2.available());
        for (i, &ui) in u.iter().enumerate() {
            let s = w.sample(ui);
            assert_eq!(a[i], s, "{name}: sample_batch differs at u = {ui}");
            assert_eq!(
                a[i].pdf.to_bits(),
                s.pdf.to_bits(),
                "{name} pdf bits at {ui}"
            );
            for (width, b) in &by_width {
                assert_eq!(b[i], s, "{name}: the {width:?} loop differs at u = {ui}");
                assert_eq!(
                    b[i].pdf.to_bits(),
                    s.pdf.to_bits(),
                    "{name} {width:?} pdf at {ui}"
                );
            }
        }
    }

    #[test]
    fn batches_are_bit_identical_to_single_samples() {
        same_bits(&UniformDiskPolar::new(0.7).unwrap(), "polar disk");
        same_bits(&UniformDiskConcentric::new(0.7).unwrap(), "concentric disk");
        same_bits(&UniformHemisphere, "uniform hemisphere");
        same_bits(&CosineHemisphere, "Malley");
        same_bits(&CosineHemisphereInversion, "inversion");
        same_bits(&UniformCone::new(0.9).unwrap(), "cone");
        same_bits(&UniformCone::new(1.0 - 1e-14).unwrap(), "tiny cone");
        same_bits(&UniformSphere, "sphere");
    }
}
