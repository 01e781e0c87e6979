//! A uniform sky: constant radiance over the whole sphere of directions.

use super::{LightHit, delegate_light_case};
use crate::error::{ParamError, direction};
use crate::math::{FOUR_PI, PI};
use glam::DVec3;

/// A uniform sky of radiance `L` over the whole sphere, lighting a receiver at the origin
/// with unit normal `n`.
///
/// # Integrand
///
/// The integrand is `L·max(0, n·ω)` in the solid-angle measure; only the upper hemisphere
/// about `n` counts, so `E = ∫_{H²} L cos θ dω = πL`.
///
/// # Closed form
///
/// `E = πL` (the cosine-weighted hemisphere has projected solid angle `π`).
///
/// # Inverse
///
/// Not applicable (a case, not a warp).
///
/// # Example
///
/// ```
/// use glam::DVec3;
/// use mclab::case::Sky;
/// let sky = Sky::new(2.0, DVec3::Z).unwrap();
/// assert_eq!(sky.exact_irradiance(), 2.0 * std::f64::consts::PI);
/// assert_eq!(sky.radiance(-DVec3::Z), 2.0);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Sky {
    radiance: f64,
    receiver_normal: DVec3,
}

impl Sky {
    /// A sky of radiance `radiance ≥ 0` over a receiver of normal `receiver_normal`.
    pub fn new(radiance: f64, receiver_normal: DVec3) -> Result<Sky, ParamError> {
        Ok(Sky {
            radiance: super::checked_radiance(radiance)?,
            receiver_normal: direction("receiver_normal", receiver_normal)?,
        })
    }

    /// The receiver's unit normal `n`.
    pub fn receiver_normal(&self) -> DVec3 {
        self.receiver_normal
    }

    /// The emitted radiance `L`.
    pub fn radiance_value(&self) -> f64 {
        self.radiance
    }

    /// The exact irradiance `E = πL`.
    pub fn exact_irradiance(&self) -> f64 {
        PI * self.radiance
    }

    /// The radiance from any direction: `L`.
    pub fn radiance(&self, _wi: DVec3) -> f64 {
        self.radiance
    }

    /// The sky is at infinity and has no surface: always `None`.
    pub fn intersect(&self, _wi: DVec3) -> Option<LightHit> {
        None
    }

    /// The sky's [`SkyKernel`], as a [`super::Kernel`].
    pub fn kernel(&self) -> Option<super::Kernel<'_>> {
        Some(super::Kernel::Sky(SkyKernel {
            radiance: self.radiance,
            receiver_normal: self.receiver_normal,
        }))
    }

    /// The whole sphere: `4π`.
    pub fn solid_angle(&self) -> f64 {
        FOUR_PI
    }

    /// Exact second moment of the uniform-hemisphere estimator `Y = L cos θ·2π`:
    /// `E[Y²] = 4π²L²·E[cos²θ] = 4π²L²/3` (`cos θ` is uniform on `[0, 1]`).
    pub fn uniform_hemisphere_second_moment(&self) -> f64 {
        4.0 * PI * PI * self.radiance * self.radiance / 3.0
    }

    /// Exact variance of the uniform-hemisphere estimator: `4π²L²/3 − π²L² = π²L²/3`.
    pub fn uniform_hemisphere_variance(&self) -> f64 {
        PI * PI * self.radiance * self.radiance / 3.0
    }
}

delegate_light_case!(Sky);

/// A [`Sky`]'s integrand `L·max(0, n·ω)` ([`super::LightKernel`]); no ray meets it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SkyKernel {
    radiance: f64,
    receiver_normal: DVec3,
}

impl super::LightKernel for SkyKernel {
    #[inline(always)]
    fn integrand(&self, wi: DVec3) -> f64 {
        self.radiance * self.receiver_normal.dot(wi).max(0.0)
    }

    #[inline(always)]
    fn hit(&self, _wi: DVec3) -> super::KernelHit {
        super::KernelHit::MISS
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_and_errors() {
        let s = Sky::new(1.0, DVec3::X).unwrap();
        assert_eq!(s.exact_irradiance(), PI);
        assert!(
            (s.uniform_hemisphere_second_moment() - PI * PI - s.uniform_hemisphere_variance())
                .abs()
                < 1e-14
        );
        assert!(Sky::new(-1.0, DVec3::Z).is_err());
        assert!(Sky::new(f64::INFINITY, DVec3::Z).is_err());
        assert!(Sky::new(1.0, DVec3::ZERO).is_err());
    }
}
