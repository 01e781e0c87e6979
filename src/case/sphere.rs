//! A Lambertian sphere light: irradiance at the origin, clipped by the receiver's horizon.

use super::{
    Kernel, KernelHit, LightHit, LightKernel, cap_cosine_integral, cos_sin_between,
    delegate_light_case,
};
use crate::error::{ParamError, direction, finite_vec3, positive};
use crate::math::{PI, TWO_PI, safe_sqrt, sqr};
use glam::DVec3;

/// A uniformly emitting sphere (centre `c`, radius `R`, radiance `L`) anywhere outside the
/// origin, lighting a receiver at the origin with unit normal `n`.
///
/// # Integrand
///
/// The integrand is `L(ω)·max(0, n·ω)` in the solid-angle measure; `L(ω) = L` on the cone
/// of half-angle `α` (`sin α = R/d`, `d = |c|`) about `c/d`, else `0`.
///
/// # Closed form
///
/// With `θ` the angle between `n` and `c/d`:
/// - wholly above the horizon (`cos θ ≥ sin α`): `E = πL (R/d)² cos θ` — Howell B-39¹;
/// - straddling the horizon: Howell B-43¹ (sphere partly below the horizon), in the
///   `atan2` form of the shared cone integral (continuous at both transitions);
/// - wholly below (`cos θ ≤ −sin α`): `E = 0`.
///
/// `cos α = √((d − R)(d + R))/d` and `1 − cos α = sin²α/(1 + cos α)` avoid cancellation for
/// small and for nearly touching spheres.
///
/// # Inverse
///
/// Not applicable (a case, not a warp).
///
/// # Example
///
/// ```
/// use glam::DVec3;
/// use mclab::case::SphereLight;
/// // Howell B-39: F = cos β (r/d)².
/// let s = SphereLight::new(DVec3::new(0.0, 0.0, 2.0), 1.0, 1.0, DVec3::Z).unwrap();
/// assert!((s.exact_irradiance() - std::f64::consts::PI * 0.25).abs() < 1e-15);
/// ```
///
/// ¹ J. R. Howell, *A Catalog of Radiation Heat Transfer Configuration Factors*, cases B-39
/// and B-43.
#[derive(Debug, Clone, PartialEq)]
pub struct SphereLight {
    center: DVec3,
    radius: f64,
    radiance: f64,
    receiver_normal: DVec3,
}

impl SphereLight {
    /// A sphere light of centre `center`, radius `radius > 0` and radiance
    /// `0 ≤ radiance ≤` [`super::MAX_RADIANCE`]; the origin must lie outside the sphere
    /// (`|center| > radius`), and the radius be at least
    /// [`crate::warp::MIN_RELATIVE_WIDTH`] of `|center|`.
    pub fn new(
        center: DVec3,
        radius: f64,
        radiance: f64,
        receiver_normal: DVec3,
    ) -> Result<SphereLight, ParamError> {
        let center = finite_vec3("center", center)?;
        let radius = positive("radius", radius)?;
        let radiance = super::checked_radiance(radiance)?;
        let receiver_normal = direction("receiver_normal", receiver_normal)?;
        if center.length().is_nan() || center.length() <= radius {
            return Err(ParamError::new(
                "center",
                format!(
                    "outside the sphere (|center| > radius = {}): the origin is inside or on it",
                    crate::error::fmt_number(radius)
                ),
                crate::error::fmt_vec3(center),
            ));
        }
        // A sphere narrower than 5e-10 of its distance: points on it (the light-area
        // technique's samples) are not representable to a useful fraction of its radius.
        crate::warp::resolvable("radius", radius, center.length())?;
        Ok(SphereLight {
            center,
            radius,
            radiance,
            receiver_normal,
        })
    }

    /// The centre `c`.
    pub fn center(&self) -> DVec3 {
        self.center
    }

    /// The radius `R`.
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// The receiver's unit normal `n`.
    pub fn receiver_normal(&self) -> DVec3 {
        self.receiver_normal
    }

    /// The emitted radiance `L`.
    pub fn radiance_value(&self) -> f64 {
        self.radiance
    }

    /// `(sin²α, cos α)` of the cone the sphere subtends.
    pub fn sin2_cos_alpha(&self) -> (f64, f64) {
        let d = self.center.length();
        let r = self.radius;
        (sqr(r / d), safe_sqrt((d - r) * (d + r)) / d)
    }

    /// `cos θ_max = cos α` of the subtended cone (pbrt's name).
    pub fn cos_theta_max(&self) -> f64 {
        self.sin2_cos_alpha().1
    }

    /// `(cos θ, sin θ)` of the angle between `n` and the direction to the centre.
    fn cos_sin_theta(&self) -> (f64, f64) {
        cos_sin_between(self.receiver_normal, self.center / self.center.length())
    }

    /// The exact irradiance `E` at the origin.
    pub fn exact_irradiance(&self) -> f64 {
        let (s2, ca) = self.sin2_cos_alpha();
        let (ct, st) = self.cos_sin_theta();
        self.radiance * cap_cosine_integral(s2, ca, ct, st)
    }

    /// The nearest intersection of the ray from the origin along unit `wi` with the sphere.
    pub fn intersect(&self, wi: DVec3) -> Option<LightHit> {
        let h = self.kernel_value().hit(wi);
        h.hit.then(|| LightHit {
            distance: h.distance,
            point: h.distance * wi,
            cos_light: h.cos_light,
        })
    }

    /// The radiance arriving at the origin from unit direction `wi`.
    pub fn radiance(&self, wi: DVec3) -> f64 {
        self.kernel_value().radiance(wi)
    }

    /// The sphere's [`SphereKernel`], as a [`Kernel`].
    pub fn kernel(&self) -> Option<Kernel<'_>> {
        Some(Kernel::Sphere(self.kernel_value()))
    }

    fn kernel_value(&self) -> SphereKernel {
        let d = self.center.length();
        let r = self.radius;
        SphereKernel {
            center: self.center,
            radius: r,
            near: (d - r) * (d + r),
            radiance: self.radiance,
            receiver_normal: self.receiver_normal,
        }
    }

    /// The solid angle `2π(1 − cos α) = 2π sin²α/(1 + cos α)` (geometric, unclipped).
    pub fn solid_angle(&self) -> f64 {
        let (s2, ca) = self.sin2_cos_alpha();
        TWO_PI * s2 / (1.0 + ca)
    }

    /// Exact second moment of the cone (solid-angle) sampling estimator `Y = L cos θ·Ω`
    /// (`pdf = 1/Ω`) when the sphere is wholly above the horizon; `None` otherwise.
    ///
    /// `E[Y²] = L²Ω ∫_cap (n·ω)² dω`, and for a cap of half-angle `α` whose axis makes the
    /// angle `θ_c` with `n`, `∫(n·ω)² dω = P cos²θ_c + ½(Ω − P) sin²θ_c` with
    /// `P = ∫ cos²ψ dω = ⅔π(1 − cos³α) = ⅔π(1 − cos α)(1 + cos α + cos²α)` (the cap's second
    /// moment tensor is `P ww^T + ½(Ω − P)(I − ww^T)` by symmetry about its axis `w`).
    pub fn cone_sampling_second_moment(&self) -> Option<f64> {
        let (s2, ca) = self.sin2_cos_alpha();
        let (ct, st) = self.cos_sin_theta();
        if ct < s2.sqrt() {
            return None;
        }
        let one_minus_cos = s2 / (1.0 + ca);
        let omega = TWO_PI * one_minus_cos;
        let p = 2.0 * PI / 3.0 * one_minus_cos * (1.0 + ca + ca * ca);
        let second = p * ct * ct + 0.5 * (omega - p) * st * st;
        Some(sqr(self.radiance) * omega * second)
    }
}

delegate_light_case!(SphereLight);

/// A [`SphereLight`]'s ray test and integrand, branch-free ([`LightKernel`]).
///
/// # Formula
///
/// With `b = wi·c` and `ρ = |c × wi|` (the ray's distance from the centre), the ray meets the
/// sphere when `b > 0` and `(R − ρ)(R + ρ) ≥ 0` (the discriminant without cancellation), the
/// nearer root being `t = (d − R)(d + R)/(b + √((R − ρ)(R + ρ)))` (the product of the roots
/// over the larger one: no cancellation for a small or distant sphere); `cos θ′` is
/// `−wi·(t·wi − c)/R` clamped to `[0, 1]`. Every quantity is computed for every direction and
/// the decision is a select.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SphereKernel {
    center: DVec3,
    radius: f64,
    /// `(d − R)(d + R)`, `d = |c|`: the product of the ray's two roots.
    near: f64,
    radiance: f64,
    receiver_normal: DVec3,
}

impl SphereKernel {
    /// `L` where the ray along `wi` meets the sphere, else `0`.
    #[inline(always)]
    pub fn radiance(&self, wi: DVec3) -> f64 {
        if self.hit(wi).hit { self.radiance } else { 0.0 }
    }
}

impl LightKernel for SphereKernel {
    #[inline(always)]
    fn integrand(&self, wi: DVec3) -> f64 {
        self.radiance(wi) * self.receiver_normal.dot(wi).max(0.0)
    }

    #[inline(always)]
    fn hit(&self, wi: DVec3) -> KernelHit {
        let c = self.center;
        let r = self.radius;
        let b = wi.dot(c);
        let rho = c.cross(wi).length();
        let disc = (r - rho) * (r + rho);
        let t = self.near / (b + disc.sqrt());
        let outward = (t * wi - c) / r;
        KernelHit {
            hit: b > 0.0 && disc >= 0.0,
            distance: t,
            cos_light: (-wi.dot(outward)).clamp(0.0, 1.0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn b39_and_below() {
        let s = SphereLight::new(DVec3::new(3.0, 0.0, 4.0), 1.0, 2.0, DVec3::Z).unwrap();
        assert!((s.exact_irradiance() - 2.0 * PI * 0.8 / 25.0).abs() < 1e-15);
        let below = SphereLight::new(DVec3::new(0.0, 0.0, -4.0), 1.0, 1.0, DVec3::Z).unwrap();
        assert_eq!(below.exact_irradiance(), 0.0);
        assert_eq!(s.radiance(DVec3::new(3.0, 0.0, 4.0).normalize()), 2.0);
        assert_eq!(s.radiance(-DVec3::Z), 0.0);
    }

    #[test]
    fn errors() {
        assert!(SphereLight::new(DVec3::Z, 1.0, 1.0, DVec3::Z).is_err());
        assert!(SphereLight::new(DVec3::Z * 0.5, 1.0, 1.0, DVec3::Z).is_err());
        assert!(SphereLight::new(DVec3::Z * 3.0, 0.0, 1.0, DVec3::Z).is_err());
        assert!(SphereLight::new(DVec3::Z * 3.0, f64::NAN, 1.0, DVec3::Z).is_err());
        assert!(SphereLight::new(DVec3::Z * 3.0, 1.0, f64::NAN, DVec3::Z).is_err());
        assert!(SphereLight::new(DVec3::Z * 3.0, 1.0, 1.0, DVec3::ZERO).is_err());
        assert!(SphereLight::new(DVec3::NAN, 1.0, 1.0, DVec3::Z).is_err());
    }
}
