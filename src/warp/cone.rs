//! Uniform directions inside a cone about +z, stable down to caps of `1 − cos θmax ≈ 1e-300`.

use crate::error::{ParamError, in_range};
use crate::math::{
    INV_TWO_PI, ONE_MINUS_EPSILON, TWO_PI, one_minus_cos_theta, safe_sqrt,
    spherical_direction_turns, spherical_phi,
};
use crate::warp::{Measure, Sampled, Warp};
use glam::{DVec2, DVec3};

/// Relative slack of the membership test `1 − cos θ ≤ v`: a sample drawn at `u.x = 1 − 2⁻⁵³`
/// has `1 − cos θ` recomputed from its coordinates within a few ulps of `v`.
const MEMBERSHIP_SLACK: f64 = 64.0 * f64::EPSILON;

/// The largest `cos θmax` [`UniformCone::new`] accepts; tighter cones need
/// [`UniformCone::from_one_minus_cos`].
pub const COS_THETA_MAX_LIMIT: f64 = 1.0 - 1e-14;

/// `u.y ∈ [0, 1)` of the azimuth of `w` about +z: the inverse of `φ = 2π u.y`.
#[inline]
pub(crate) fn azimuth_u(w: DVec3) -> f64 {
    (spherical_phi(w) * INV_TWO_PI).min(ONE_MINUS_EPSILON)
}

/// Uniform directions in the cone `θ ≤ θmax` about +z.
///
/// # Density
///
/// `pdf(ω) = 1/(2π v)` in solid angle inside the cone, `0` outside, where
/// `v = 1 − cos θmax` (the cone's solid angle is `2π v`). Membership is decided on
/// `1 − cos θ` computed from `x² + y²` ([`one_minus_cos_theta`]), never on
/// `cos θ ≥ cos θmax`, so a sample and its density agree for caps far below one ulp of 1.
///
/// # Mapping
///
/// The cone stores `v`, not `cos θmax`. Then `1 − cos θ = u.x · v` (exact up to one
/// rounding), `sin θ = √(w(2 − w))` with `w = 1 − cos θ`, and `φ = 2π u.y` (pbrt-v4 §A.5.4[^pbrt],
/// rewritten in `1 − cos θ`). No quantity is the difference of nearly equal numbers, so
/// both `w` and `sin θ` carry full relative precision for any cap size. pbrt-v4
/// (`Sphere::Sample`, §6.2.4) instead computes `cos θ = (1 − u) + u cos θmax` and must switch
/// to a Taylor expansion below `sin²θmax ≈ 6.85e-4` (`sin² 1.5°`), where that form loses
/// every digit in single precision; the expansion itself carries a relative error
/// `≈ sin²θmax/4` in `1 − cos θmax`. Storing `v` removes both the cancellation and the switch.
///
/// # Inverse
///
/// `u.x = (1 − cos θ)/v`, `u.y = φ/(2π)`; continuous (up to the seam `φ = 0 ≡ 2π`).
///
/// # Example
///
/// ```
/// use mclab::warp::{Warp, cone::UniformCone};
/// use glam::DVec2;
/// let cone = UniformCone::new(0.5).unwrap();
/// let s = cone.sample(DVec2::new(0.3, 0.7));
/// assert!(s.x.z >= 0.5);
/// assert!((s.pdf - 1.0 / std::f64::consts::PI).abs() < 1e-15);
/// ```
///
/// [^pbrt]: Pharr, Jakob, Humphreys 2023, *Physically Based Rendering*, 4th ed., §6.2.4, §A.5.4.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UniformCone {
    /// `v = 1 − cos θmax ∈ (0, 2]`.
    one_minus_cos_theta_max: f64,
    /// `1/(2π v)`.
    pdf: f64,
}

impl UniformCone {
    /// The cone with `cos θmax ∈ [−1, 1 − 1e-14]` (`θmax` from about `1.4e-7` to `π`).
    pub fn new(cos_theta_max: f64) -> Result<Self, ParamError> {
        let c = in_range("cos_theta_max", cos_theta_max, -1.0, COS_THETA_MAX_LIMIT)?;
        Self::from_one_minus_cos(1.0 - c).map_err(|_| {
            ParamError::new(
                "cos_theta_max",
                format!("in [-1, {COS_THETA_MAX_LIMIT}]"),
                cos_theta_max,
            )
        })
    }

    /// The cone with `v = 1 − cos θmax ∈ [2⁻¹⁰²² ≈ 2.2e-308, 2]`, for callers that computed
    /// `v` without cancellation (e.g. from `sin²θmax` by [`crate::math::one_minus_cos_from_sin2`]).
    pub fn from_one_minus_cos(v: f64) -> Result<Self, ParamError> {
        let v = in_range("one_minus_cos_theta_max", v, f64::MIN_POSITIVE, 2.0)?;
        Ok(Self {
            one_minus_cos_theta_max: v,
            pdf: 1.0 / (TWO_PI * v),
        })
    }

    /// `v = 1 − cos θmax`.
    pub fn one_minus_cos_theta_max(&self) -> f64 {
        self.one_minus_cos_theta_max
    }

    /// `cos θmax = 1 − v` (rounded; prefer [`UniformCone::one_minus_cos_theta_max`]).
    pub fn cos_theta_max(&self) -> f64 {
        1.0 - self.one_minus_cos_theta_max
    }

    /// The solid angle `2π v` of the cone.
    pub fn solid_angle(&self) -> f64 {
        TWO_PI * self.one_minus_cos_theta_max
    }

    /// Whether a direction with `1 − cos θ = w` lies in the cone, with an extra absolute
    /// slack `abs_slack` on `w` for directions that went through a frame change.
    #[inline]
    pub(crate) fn contains_one_minus_cos(&self, w: f64, abs_slack: f64) -> bool {
        w <= self.one_minus_cos_theta_max * (1.0 + MEMBERSHIP_SLACK) + abs_slack
    }
}

impl Warp for UniformCone {
    type U = DVec2;
    type X = DVec3;
    const MEASURE: Measure = Measure::SolidAngle;

    super::batch::vectorised_sample_batch!();

    #[inline(always)] // into the vector loop of `sample_batch`
    fn sample(&self, u: DVec2) -> Sampled<DVec3> {
        debug_assert!((0.0..1.0).contains(&u.x) && (0.0..1.0).contains(&u.y));
        let w = u.x * self.one_minus_cos_theta_max;
        let sin_theta = safe_sqrt(w * (2.0 - w));
        let x = spherical_direction_turns(sin_theta, 1.0 - w, u.y);
        Sampled { x, pdf: self.pdf }
    }

    #[inline]
    fn pdf(&self, wi: DVec3) -> f64 {
        if self.contains_one_minus_cos(one_minus_cos_theta(wi), 0.0) {
            self.pdf
        } else {
            0.0
        }
    }

    fn invert(&self, wi: DVec3) -> Option<DVec2> {
        let w = one_minus_cos_theta(wi);
        if !self.contains_one_minus_cos(w, 0.0) {
            return None;
        }
        let ux = (w / self.one_minus_cos_theta_max).clamp(0.0, ONE_MINUS_EPSILON);
        Some(DVec2::new(ux, azimuth_u(wi)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{TWO_PI, spherical_direction};
    use crate::points::stream::{batch_rng, uniform};

    const SEED: u64 = 0x5eed_c0e1;
    const E: f64 = ONE_MINUS_EPSILON;

    fn circ(a: f64, b: f64) -> f64 {
        let d = (a - b).abs();
        d.min(1.0 - d)
    }

    #[test]
    fn fixed_points_pin_the_axis_convention() {
        let cone = UniformCone::new(0.0).unwrap(); // the upper hemisphere
        let a = cone.sample(DVec2::new(0.0, 0.0)).x;
        assert_eq!(a, DVec3::Z);
        let b = cone.sample(DVec2::new(0.5, 0.25)).x;
        // 1 − cos θ = 0.5, φ = π/2
        let st = (0.75f64).sqrt();
        assert!((b - DVec3::new(0.0, st, 0.5)).length() < 1e-15);
        let c = cone.sample(DVec2::new(E, E)).x;
        assert!(c.z.abs() < 1e-15 && (c.x - 1.0).abs() < 1e-15 && c.y.abs() < 1e-14);
    }

    #[test]
    fn constructor_errors() {
        assert!(UniformCone::new(-1.0 - 1e-12).is_err());
        assert!(UniformCone::new(1.0).is_err());
        assert!(UniformCone::new(1.0 - 1e-15).is_err());
        assert!(UniformCone::new(f64::NAN).is_err());
        assert!(UniformCone::new(-1.0).is_ok());
        assert!(UniformCone::new(COS_THETA_MAX_LIMIT).is_ok());
        assert!(UniformCone::from_one_minus_cos(0.0).is_err());
        assert!(UniformCone::from_one_minus_cos(-1e-20).is_err());
        assert!(UniformCone::from_one_minus_cos(2.0 + 1e-15).is_err());
        assert!(UniformCone::from_one_minus_cos(f64::INFINITY).is_err());
        assert!(UniformCone::from_one_minus_cos(1e-300).is_ok());
        let e = UniformCone::new(2.0).unwrap_err().to_string();
        assert!(e.starts_with("cos_theta_max: ") && !e.contains('\n'));
    }

    /// Midpoint rule in `(1 − cos θ, φ)` over the whole sphere, 4000 × 64 cells: `pdf` is a
    /// step in `1 − cos θ`, so the error is at most one cell's share (`2/4000` of the
    /// cone's mass relative to `v`); the tolerance `2·(2/4000)/v` is stated before the run.
    #[test]
    fn pdf_integrates_to_one() {
        for c in [-1.0, -0.3, 0.0, 0.5, 0.9] {
            let cone = UniformCone::new(c).unwrap();
            let v = cone.one_minus_cos_theta_max();
            let (nw, nphi) = (4000, 64);
            let (dw, dphi) = (2.0 / nw as f64, TWO_PI / nphi as f64);
            let mut sum = 0.0;
            for i in 0..nw {
                let w = (i as f64 + 0.5) * dw;
                let st = safe_sqrt(w * (2.0 - w));
                for j in 0..nphi {
                    let phi = (j as f64 + 0.5) * dphi;
                    sum += cone.pdf(spherical_direction(st, 1.0 - w, phi)) * dw * dphi;
                }
            }
            assert!((sum - 1.0).abs() <= 2.0 * dw / v, "c={c}: {sum}");
        }
        // In the cone's own coordinate `w ∈ [0, v]` the rule is exact for tiny caps too.
        let cone = UniformCone::from_one_minus_cos(1e-14).unwrap();
        let n = 1000;
        let mut sum = 0.0;
        for i in 0..n {
            let w = (i as f64 + 0.5) / n as f64 * 1e-14;
            let st = safe_sqrt(w * (2.0 - w));
            for j in 0..16 {
                let phi = (j as f64 + 0.5) * TWO_PI / 16.0;
                sum += cone.pdf(spherical_direction(st, 1.0 - w, phi))
                    * (1e-14 / n as f64)
                    * (TWO_PI / 16.0);
            }
        }
        assert!((sum - 1.0).abs() < 1e-11, "{sum}");
    }

    /// `E[1/pdf]` is the solid angle with zero variance; `E[(1 − cos θ)/pdf] = π v²`
    /// (variance `4π²v⁴/3 − π²v⁴ = π²v⁴/3`), checked in a 4σ band (α ≈ 6.3e-5).
    #[test]
    fn unbiased_moments() {
        for v in [1e-14, 1e-6, 0.3, 1.0, 2.0] {
            let cone = UniformCone::from_one_minus_cos(v).unwrap();
            let mut rng = batch_rng(SEED, 0);
            let n = 100_000;
            let (mut s1, mut s2) = (0.0, 0.0);
            for _ in 0..n {
                let u = DVec2::new(uniform(&mut rng), uniform(&mut rng));
                let s = cone.sample(u);
                assert!((1.0 / s.pdf - cone.solid_angle()).abs() <= 1e-15 * cone.solid_angle());
                let f = one_minus_cos_theta(s.x) / s.pdf;
                s1 += f;
                s2 += f * f;
            }
            let mean = s1 / n as f64;
            let sd = ((s2 / n as f64 - mean * mean).max(0.0) / n as f64).sqrt();
            let exact = std::f64::consts::PI * v * v;
            assert!(
                (mean - exact).abs() <= 4.0 * sd,
                "v={v}: {mean} vs {exact} ± {sd}"
            );
        }
    }

    #[test]
    fn sample_pdf_and_inverse_agree_for_tiny_caps() {
        let mut rng = batch_rng(SEED, 1);
        for v in [
            f64::MIN_POSITIVE,
            1e-300,
            1e-100,
            1e-14,
            1e-8,
            1e-3,
            0.5,
            1.0,
            1.5,
            2.0,
        ] {
            let cone = UniformCone::from_one_minus_cos(v).unwrap();
            let mut us: Vec<DVec2> = (0..2000)
                .map(|_| DVec2::new(uniform(&mut rng), uniform(&mut rng)))
                .collect();
            us.extend([
                DVec2::ZERO,
                DVec2::new(E, E),
                DVec2::new(E, 0.0),
                DVec2::new(0.5, 0.25),
            ]);
            for u in us {
                let s = cone.sample(u);
                assert!(s.x.is_finite() && s.pdf.is_finite() && s.pdf > 0.0);
                assert!((s.x.length() - 1.0).abs() < 1e-12);
                assert_eq!(cone.pdf(s.x), s.pdf, "v={v} u={u}");
                let back = cone.invert(s.x).unwrap();
                assert!((back.x - u.x).abs() < 1e-9, "v={v} u={u} back={back}");
                if u.x > 0.0 {
                    assert!(circ(back.y, u.y) < 1e-9, "v={v} u={u} back={back}");
                }
            }
        }
    }

    #[test]
    fn pdf_is_zero_outside() {
        let cone = UniformCone::new(0.9).unwrap();
        assert_eq!(cone.pdf(DVec3::new(0.0, 0.5f64.sqrt(), 0.5f64.sqrt())), 0.0);
        assert_eq!(cone.pdf(-DVec3::Z), 0.0);
        assert!(cone.invert(-DVec3::Z).is_none());
        let tiny = UniformCone::from_one_minus_cos(1e-14).unwrap();
        let t: f64 = 2e-7; // 1 − cos θ = 2e-14 > v
        assert_eq!(tiny.pdf(DVec3::new(t.sin(), 0.0, t.cos())), 0.0);
        let t: f64 = 1e-7; // 1 − cos θ = 5e-15 < v
        assert!(tiny.pdf(DVec3::new(t.sin(), 0.0, t.cos())) > 0.0);
        // Below one ulp of 1, `cos θ ≥ cos θmax` cannot tell inside from outside: both
        // directions have cos θ = 1 exactly; `1 − cos θ` from `x² + y²` can.
        let sub_ulp = UniformCone::from_one_minus_cos(1e-20).unwrap();
        let t: f64 = 8e-20f64.sqrt(); // 1 − cos θ = 4e-20 = 4v
        assert_eq!(t.cos(), 1.0);
        assert_eq!(sub_ulp.pdf(DVec3::new(t.sin(), 0.0, t.cos())), 0.0);
        assert!(sub_ulp.invert(DVec3::new(t.sin(), 0.0, t.cos())).is_none());
        let t: f64 = 1e-10; // 1 − cos θ = 5e-21 < v
        assert!(sub_ulp.pdf(DVec3::new(t.sin(), 0.0, t.cos())) > 0.0);
    }
}
