//! A cosine-power lobe over the hemisphere: `∫_{H²} cosⁿθ dω = 2π/(n+1)`.

use crate::error::{ParamError, non_negative};
use crate::math::{PI, TWO_PI};
use glam::DVec3;

/// The integral of `cosⁿθ` over the upper hemisphere (local +z), `n ≥ 0`.
///
/// # Integrand
///
/// The integrand is `max(0, cos θ)ⁿ` in the solid-angle measure, in the local z-up frame
/// (`cos θ = wi.z`).
///
/// # Closed form
///
/// `∫_{H²} cosⁿθ dω = 2π ∫₀¹ μⁿ dμ = 2π/(n+1)`.
///
/// # Inverse
///
/// Not applicable (a case, not a warp).
///
/// # Example
///
/// ```
/// use glam::DVec3;
/// use mclab::case::CosinePower;
/// let lobe = CosinePower::new(3.0).unwrap();
/// assert!((lobe.exact() - std::f64::consts::PI / 2.0).abs() < 1e-15);
/// assert_eq!(lobe.eval(DVec3::Z), 1.0);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CosinePower {
    exponent: f64,
}

impl CosinePower {
    /// A lobe of exponent `exponent ≥ 0` (finite).
    pub fn new(exponent: f64) -> Result<CosinePower, ParamError> {
        Ok(CosinePower {
            exponent: non_negative("exponent", exponent)?,
        })
    }

    /// The exponent `n`.
    pub fn exponent(&self) -> f64 {
        self.exponent
    }

    /// The integrand `max(0, wi.z)ⁿ` (`0` on and below the horizon); a select, not a
    /// branch (the power is formed for every direction).
    #[inline(always)]
    pub fn eval(&self, wi: DVec3) -> f64 {
        let v = wi.z.min(1.0).powf(self.exponent);
        if wi.z > 0.0 { v } else { 0.0 }
    }

    /// The exact value `2π/(n+1)`.
    pub fn exact(&self) -> f64 {
        TWO_PI / (self.exponent + 1.0)
    }

    /// Exact second moment of the uniform-hemisphere estimator `Y = 2π cosⁿθ`:
    /// `E[Y²] = 2π ∫ cos²ⁿθ dω = 4π²/(2n+1)`.
    pub fn uniform_hemisphere_second_moment(&self) -> f64 {
        4.0 * PI * PI / (2.0 * self.exponent + 1.0)
    }

    /// Exact second moment of the cosine-hemisphere estimator `Y = π cosⁿ⁻¹θ`:
    /// `E[Y²] = π ∫ cos²ⁿ⁻¹θ dω = π²/n`; `None` (infinite) for `n = 0`.
    pub fn cosine_hemisphere_second_moment(&self) -> Option<f64> {
        (self.exponent > 0.0).then(|| PI * PI / self.exponent)
    }
}

/// The cosine-power integrand as a [`super::LightKernel`]: [`CosinePower::eval`]; no ray
/// meets it.
impl super::LightKernel for CosinePower {
    #[inline(always)]
    fn integrand(&self, wi: DVec3) -> f64 {
        self.eval(wi)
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
        assert_eq!(CosinePower::new(0.0).unwrap().exact(), TWO_PI);
        assert_eq!(CosinePower::new(0.0).unwrap().eval(DVec3::Z), 1.0);
        assert_eq!(CosinePower::new(2.0).unwrap().eval(-DVec3::Z), 0.0);
        assert!(CosinePower::new(-0.5).is_err());
        assert!(CosinePower::new(f64::NAN).is_err());
        assert!(CosinePower::new(f64::INFINITY).is_err());
        assert_eq!(
            CosinePower::new(0.0)
                .unwrap()
                .cosine_hemisphere_second_moment(),
            None
        );
    }
}
