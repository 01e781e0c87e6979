//! Single-technique estimators: `Y = f(wi)/pdf(wi)`.

use super::technique::Technique;
use super::{Estimator, Tally};
use crate::case::LightCase;
use crate::stats::moments::Moments;
use glam::DVec2;

/// One technique on a light case: `Y = L(wi)·max(0, n·wi)/pdf(wi)` (solid angle), `0` when
/// the light is not hit.
///
/// # Density
///
/// The technique's, in the solid-angle measure; `E[Y] = ∫ f dω` wherever `pdf > 0` covers
/// the support of `f`.
///
/// # Mapping
///
/// `u[0], u[1]` drive the technique.
///
/// # Example
///
/// ```
/// use mclab::case::{LightCase, Sky};
/// use mclab::estimator::{Estimator, single::Single, technique::Technique};
/// use glam::DVec3;
/// let sky = Sky::new(1.0, DVec3::Z).unwrap();
/// let est = Single::new(sky, Technique::cosine_hemisphere(DVec3::Z));
/// // Cosine sampling of a uniform sky has zero variance: Y = π·L.
/// assert!((est.eval(&[0.3, 0.7]) - std::f64::consts::PI).abs() < 1e-14);
/// ```
#[derive(Debug, Clone)]
pub struct Single<C> {
    /// The case.
    pub light: C,
    /// The technique.
    pub technique: Technique,
}

impl<C> Single<C> {
    /// The estimator of `light` by `technique`.
    pub fn new(light: C, technique: Technique) -> Self {
        Single { light, technique }
    }
}

impl<C: LightCase + Send + Sync> Estimator for Single<C> {
    fn dims(&self) -> usize {
        2
    }

    #[inline]
    fn eval(&self, u: &[f64]) -> f64 {
        self.technique.estimate(&self.light, DVec2::new(u[0], u[1]))
    }

    /// As the default, with the batch's values from one loop over the technique's kernel
    /// ([`super::kernel`], vectorised) where it and the case have one, else point by point:
    /// the same bits as [`Technique::estimate`] point by point.
    fn accumulate(&self, points: &[f64], t: &mut Tally) {
        thread_local! {
            /// The batch's values, kept per thread between batches (every one is overwritten).
            static YS: std::cell::RefCell<Vec<f64>> = const { std::cell::RefCell::new(Vec::new()) };
        }
        YS.with_borrow_mut(|ys| {
            ys.resize(points.len() / 2, 0.0);
            let width = crate::math::simd::Width::widest();
            if !super::kernel::single_batch(width, &self.technique, &self.light, points, ys) {
                for (o, u) in ys.iter_mut().zip(points.chunks_exact(2)) {
                    *o = self.technique.estimate(&self.light, DVec2::new(u[0], u[1]));
                }
            }
            t.moments.merge(&Moments::from_batch(ys));
        });
    }
}
