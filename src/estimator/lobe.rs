//! The cosine-power case seen as a "light" so the direction techniques apply to it.

use crate::case::{CosinePower, LightCase, LightHit};
use glam::DVec3;

/// [`CosinePower`] through the [`LightCase`] interface: receiver normal `+z`, integrand
/// `cosⁿθ` (overriding `L·max(0, n·ω)`), exact value `2π/(n+1)`.
///
/// # Density
///
/// Integrated in the solid-angle measure over the upper hemisphere.
///
/// # Mapping
///
/// `integrand(wi) = max(0, wi.z)ⁿ` ([`CosinePower::eval`]); `radiance` is `1` above the
/// horizon (it is only used through `integrand`).
///
/// # Example
///
/// ```
/// use mclab::case::{CosinePower, LightCase};
/// use mclab::estimator::lobe::LobeTarget;
/// let t = LobeTarget(CosinePower::new(2.0).unwrap());
/// assert!((t.exact_irradiance() - 2.0 * std::f64::consts::PI / 3.0).abs() < 1e-15);
/// assert_eq!(t.integrand(glam::DVec3::Z), 1.0);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LobeTarget(pub CosinePower);

impl LightCase for LobeTarget {
    fn exact_irradiance(&self) -> f64 {
        self.0.exact()
    }
    fn radiance(&self, wi: DVec3) -> f64 {
        if wi.z > 0.0 { 1.0 } else { 0.0 }
    }
    fn intersect(&self, _wi: DVec3) -> Option<LightHit> {
        None
    }
    fn solid_angle(&self) -> f64 {
        crate::math::TWO_PI
    }
    fn receiver_normal(&self) -> DVec3 {
        DVec3::Z
    }
    fn radiance_value(&self) -> f64 {
        1.0
    }
    #[inline]
    fn integrand(&self, wi: DVec3) -> f64 {
        self.0.eval(wi)
    }
    fn kernel(&self) -> Option<crate::case::Kernel<'_>> {
        Some(crate::case::Kernel::CosinePower(self.0))
    }
}
