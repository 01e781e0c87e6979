//! Uniform directions on the sphere, uniform points on a sphere's surface, and uniform
//! directions toward a sphere (the cone it subtends).

use crate::error::{ParamError, finite_vec3, positive};
use crate::math::{
    FOUR_PI, Frame, INV_FOUR_PI, ONE_MINUS_EPSILON, one_minus_cos_from_sin2, one_minus_cos_theta,
    safe_sqrt, spherical_direction_turns,
};
use crate::warp::cone::{UniformCone, azimuth_u};
use crate::warp::{Measure, Sampled, Warp};
use glam::{DVec2, DVec3};

/// Uniform directions on the unit sphere.
///
/// # Density
///
/// `pdf(ω) = 1/(4π)` in solid angle, everywhere on the sphere.
///
/// # Mapping
///
/// Archimedes' hat-box map (pbrt-v4 §A.5.2[^pbrt]): `cos θ = 1 − 2u.x`, `φ = 2π u.y`, with
/// `sin θ = 2√(u.x(1 − u.x))` (no cancellation at either pole).
///
/// # Inverse
///
/// `u.x = (1 − cos θ)/2` (with `1 − cos θ` from `x² + y²` near the north pole),
/// `u.y = φ/(2π)`.
///
/// # Example
///
/// ```
/// use mclab::warp::{Warp, sphere::UniformSphere};
/// use glam::DVec2;
/// let s = UniformSphere.sample(DVec2::new(0.5, 0.25));
/// assert!((s.x - glam::DVec3::Y).length() < 1e-15);
/// assert_eq!(s.pdf, 0.25 / std::f64::consts::PI);
/// ```
///
/// [^pbrt]: Pharr, Jakob, Humphreys 2023, *Physically Based Rendering*, 4th ed., §A.5.2.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct UniformSphere;

impl UniformSphere {
    /// The uniform sphere warp (also available as the unit value `UniformSphere`).
    pub fn new() -> Self {
        UniformSphere
    }
}

impl Warp for UniformSphere {
    type U = DVec2;
    type X = DVec3;
    const MEASURE: Measure = Measure::SolidAngle;

    super::batch::vectorised_sample_batch!();

    #[inline(always)] // into the vector loop of `sample_batch`
    fn sample(&self, u: DVec2) -> Sampled<DVec3> {
        debug_assert!((0.0..1.0).contains(&u.x) && (0.0..1.0).contains(&u.y));
        let z = 1.0 - 2.0 * u.x;
        let sin_theta = 2.0 * safe_sqrt(u.x * (1.0 - u.x));
        Sampled {
            x: spherical_direction_turns(sin_theta, z, u.y),
            pdf: INV_FOUR_PI,
        }
    }

    #[inline]
    fn pdf(&self, _wi: DVec3) -> f64 {
        INV_FOUR_PI
    }

    fn invert(&self, wi: DVec3) -> Option<DVec2> {
        let ux = (0.5 * one_minus_cos_theta(wi)).clamp(0.0, ONE_MINUS_EPSILON);
        Some(DVec2::new(ux, azimuth_u(wi)))
    }
}

/// Uniform points on the surface of a sphere.
///
/// # Density
///
/// `pdf(p) = 1/(4π r²)` in area on the sphere `|p − c| = r`, `0` off it: farther than
/// `1e-9·r + 16ε·|c|` from the surface (relative to the sphere's size, plus the rounding of
/// coordinates of size `|c|`).
///
/// # Mapping
///
/// `p = c + r ω` with `ω` from [`UniformSphere`] (same axis convention).
///
/// # Inverse
///
/// [`UniformSphere`]'s inverse of `(p − c)/r`.
///
/// # Example
///
/// ```
/// use mclab::warp::{Warp, sphere::SphereArea};
/// use glam::{DVec2, DVec3};
/// let s = SphereArea::new(DVec3::new(0.0, 0.0, 5.0), 2.0).unwrap();
/// let p = s.sample(DVec2::new(0.0, 0.0));
/// assert_eq!(p.x, DVec3::new(0.0, 0.0, 7.0));
/// assert!((p.pdf * s.area() - 1.0).abs() < 1e-15);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SphereArea {
    center: DVec3,
    radius: f64,
    pdf: f64,
    tolerance: f64,
}

impl SphereArea {
    /// The sphere of finite `center` and finite `radius > 0`.
    pub fn new(center: DVec3, radius: f64) -> Result<Self, ParamError> {
        let center = finite_vec3("center", center)?;
        let radius = positive("radius", radius)?;
        let pdf = 1.0 / (FOUR_PI * radius * radius);
        if !(pdf.is_finite() && pdf > 0.0) {
            return Err(ParamError::new(
                "radius",
                "such that 4π·radius² is a finite positive number",
                radius,
            ));
        }
        super::resolvable("radius", radius, center.length())?;
        Ok(Self {
            center,
            radius,
            pdf,
            tolerance: 1e-9 * radius + 16.0 * f64::EPSILON * center.length(),
        })
    }

    /// The center.
    pub fn center(&self) -> DVec3 {
        self.center
    }

    /// The radius.
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// The surface area `4π r²`.
    pub fn area(&self) -> f64 {
        FOUR_PI * self.radius * self.radius
    }
}

impl Warp for SphereArea {
    type U = DVec2;
    type X = DVec3;
    const MEASURE: Measure = Measure::Area;

    #[inline]
    fn sample(&self, u: DVec2) -> Sampled<DVec3> {
        let w = UniformSphere.sample(u).x;
        Sampled {
            x: self.center + self.radius * w,
            pdf: self.pdf,
        }
    }

    #[inline]
    fn pdf(&self, p: DVec3) -> f64 {
        if ((p - self.center).length() - self.radius).abs() <= self.tolerance {
            self.pdf
        } else {
            0.0
        }
    }

    fn invert(&self, p: DVec3) -> Option<DVec2> {
        if self.pdf(p) == 0.0 {
            return None;
        }
        let d = p - self.center;
        let len = d.length();
        if len == 0.0 {
            return None;
        }
        UniformSphere.invert(d / len)
    }
}

/// Uniform directions from a reference point into the cone subtended by a sphere.
///
/// # Density
///
/// `pdf(ω) = 1/(2π (1 − cos θmax))` in solid angle inside the cone about the axis from the
/// reference point to the center, `0` outside, with `sin²θmax = r²/d²` (`d` the distance from
/// the reference point to the center). `1 − cos θmax = sin²θmax/(1 + cos θmax)`
/// ([`one_minus_cos_from_sin2`]) keeps full precision for spheres of radius `1e-7·d` and
/// for `d = 1e6`.
///
/// # Mapping
///
/// [`UniformCone`] with `v = 1 − cos θmax`, turned into the frame whose +z is the axis
/// (Shirley & Wang 1996[^sw]; pbrt-v4 §6.2.4[^pbrt], without its small-cap Taylor switch: see
/// [`UniformCone`]). `u.x` drives `1 − cos θ`, `u.y` drives `φ` about the axis, measured
/// from [`SphereSolidAngle::frame`]'s x.
///
/// # Inverse
///
/// The cone's inverse in that frame.
///
/// # Example
///
/// ```
/// use mclab::warp::{Warp, sphere::SphereSolidAngle};
/// use glam::{DVec2, DVec3};
/// let s = SphereSolidAngle::new(DVec3::ZERO, DVec3::new(0.0, 0.0, 2.0), 1.0).unwrap();
/// // sin²θmax = 1/4, 1 − cos θmax = 1 − √3/2
/// assert!((s.one_minus_cos_theta_max() - (1.0 - 0.75f64.sqrt())).abs() < 1e-15);
/// let wi = s.sample(DVec2::new(0.4, 0.9)).x;
/// assert!(s.pdf(wi) > 0.0);
/// ```
///
/// [^sw]: Shirley, Wang 1996, "Monte Carlo techniques for direct lighting calculations",
///        ACM TOG 15(1).
/// [^pbrt]: Pharr, Jakob, Humphreys 2023, *Physically Based Rendering*, 4th ed., §6.2.4.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SphereSolidAngle {
    reference: DVec3,
    center: DVec3,
    radius: f64,
    frame: Frame,
    cone: UniformCone,
    /// Absolute slack on `1 − cos θ` for directions that went through the frame change.
    slack: f64,
}

impl SphereSolidAngle {
    /// Directions from `reference` toward the sphere of `center` and `radius > 0`;
    /// `reference` must lie strictly outside the sphere.
    pub fn new(reference: DVec3, center: DVec3, radius: f64) -> Result<Self, ParamError> {
        let reference = finite_vec3("reference", reference)?;
        let center = finite_vec3("center", center)?;
        let radius = positive("radius", radius)?;
        let to_center = center - reference;
        let d = to_center.length();
        if !(d.is_finite() && d > radius) {
            return Err(ParamError::new(
                "reference",
                format!(
                    "outside the sphere (distance to center > radius = {})",
                    crate::error::fmt_number(radius)
                ),
                format!(
                    "{} (distance {})",
                    crate::error::fmt_vec3(reference),
                    crate::error::fmt_number(d)
                ),
            ));
        }
        let axis = to_center / d;
        let sin2_theta_max = (radius / d) * (radius / d);
        let v = one_minus_cos_from_sin2(sin2_theta_max);
        let cone = UniformCone::from_one_minus_cos(v).map_err(|_| {
            ParamError::new(
                "radius",
                "large enough that (radius/distance)² is a normal number",
                radius,
            )
        })?;
        Ok(Self {
            reference,
            center,
            radius,
            frame: Frame::from_z(axis),
            cone,
            slack: 64.0 * f64::EPSILON * v.sqrt(),
        })
    }

    /// `1 − cos θmax`, without cancellation.
    pub fn one_minus_cos_theta_max(&self) -> f64 {
        self.cone.one_minus_cos_theta_max()
    }

    /// The solid angle `2π (1 − cos θmax)` the sphere subtends.
    pub fn solid_angle(&self) -> f64 {
        self.cone.solid_angle()
    }

    /// The unit axis from the reference point to the center.
    pub fn axis(&self) -> DVec3 {
        self.frame.z
    }

    /// The frame about the axis in which `φ` is measured.
    pub fn frame(&self) -> Frame {
        self.frame
    }

    /// The reference point.
    pub fn reference(&self) -> DVec3 {
        self.reference
    }

    /// The sphere's center.
    pub fn center(&self) -> DVec3 {
        self.center
    }

    /// The sphere's radius.
    pub fn radius(&self) -> f64 {
        self.radius
    }
}

impl Warp for SphereSolidAngle {
    type U = DVec2;
    type X = DVec3;
    const MEASURE: Measure = Measure::SolidAngle;

    #[inline]
    fn sample(&self, u: DVec2) -> Sampled<DVec3> {
        let s = self.cone.sample(u);
        Sampled {
            x: self.frame.from_local(s.x),
            pdf: s.pdf,
        }
    }

    #[inline]
    fn pdf(&self, wi: DVec3) -> f64 {
        let w = one_minus_cos_theta(self.frame.to_local(wi));
        if self.cone.contains_one_minus_cos(w, self.slack) {
            1.0 / self.cone.solid_angle()
        } else {
            0.0
        }
    }

    fn invert(&self, wi: DVec3) -> Option<DVec2> {
        let local = self.frame.to_local(wi);
        let w = one_minus_cos_theta(local);
        if !self.cone.contains_one_minus_cos(w, self.slack) {
            return None;
        }
        let ux = (w / self.cone.one_minus_cos_theta_max()).clamp(0.0, ONE_MINUS_EPSILON);
        Some(DVec2::new(ux, azimuth_u(local)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::NeumaierSum;
    use crate::math::PI;
    use crate::math::{TWO_PI, spherical_direction};
    use crate::points::stream::{batch_rng, uniform};

    const SEED: u64 = 0x5eed_5e1e;
    const E: f64 = ONE_MINUS_EPSILON;

    fn circ(a: f64, b: f64) -> f64 {
        let d = (a - b).abs();
        d.min(1.0 - d)
    }

    fn us(seed: u64, n: usize) -> Vec<DVec2> {
        let mut rng = batch_rng(seed, 0);
        let mut v: Vec<DVec2> = (0..n)
            .map(|_| DVec2::new(uniform(&mut rng), uniform(&mut rng)))
            .collect();
        v.extend([DVec2::ZERO, DVec2::new(0.5, 0.25), DVec2::new(E, E)]);
        v
    }

    /// Mean and 4σ half-width (α ≈ 6.3e-5, two-sided normal) of `f` over the sample.
    fn mean_band(xs: impl Iterator<Item = f64>) -> (f64, f64) {
        let (mut n, mut s1, mut s2) = (0.0, NeumaierSum::new(), NeumaierSum::new());
        for x in xs {
            n += 1.0;
            s1.add(x);
            s2.add(x * x);
        }
        let m = s1.value() / n;
        (m, 4.0 * ((s2.value() / n - m * m).max(0.0) / n).sqrt())
    }

    #[test]
    fn fixed_points_pin_the_axis_convention() {
        assert_eq!(UniformSphere.sample(DVec2::ZERO).x, DVec3::Z);
        let b = UniformSphere.sample(DVec2::new(0.5, 0.25)).x;
        assert!((b - DVec3::Y).length() < 1e-15);
        let c = UniformSphere.sample(DVec2::new(E, E)).x;
        assert!((c + DVec3::Z).length() < 1e-7 && c.z == -1.0 + f64::EPSILON);
        let s = SphereArea::new(DVec3::new(1.0, 2.0, 3.0), 2.0).unwrap();
        assert_eq!(s.sample(DVec2::ZERO).x, DVec3::new(1.0, 2.0, 5.0));
        let ssa = SphereSolidAngle::new(DVec3::ZERO, DVec3::new(0.0, 0.0, 2.0), 1.0).unwrap();
        assert_eq!(ssa.sample(DVec2::ZERO).x, DVec3::Z);
        // u.x = 1 − 2⁻⁵³ reaches the rim of the cone: cos θ = cos θmax = √3/2.
        let rim = ssa.sample(DVec2::new(E, 0.25)).x;
        assert!((rim.z - 0.75f64.sqrt()).abs() < 1e-15);
    }

    #[test]
    fn constructor_errors() {
        assert!(SphereArea::new(DVec3::ZERO, 0.0).is_err());
        assert!(SphereArea::new(DVec3::ZERO, -1.0).is_err());
        assert!(SphereArea::new(DVec3::ZERO, f64::NAN).is_err());
        assert!(SphereArea::new(DVec3::new(f64::NAN, 0.0, 0.0), 1.0).is_err());
        assert!(SphereArea::new(DVec3::ZERO, 1e300).is_err());
        let c = DVec3::new(0.0, 0.0, 2.0);
        assert!(SphereSolidAngle::new(DVec3::ZERO, c, 0.0).is_err());
        assert!(SphereSolidAngle::new(DVec3::ZERO, c, -1.0).is_err());
        assert!(SphereSolidAngle::new(DVec3::ZERO, c, f64::NAN).is_err());
        assert!(SphereSolidAngle::new(DVec3::ZERO, c, 2.0).is_err()); // on the sphere
        assert!(SphereSolidAngle::new(DVec3::ZERO, c, 3.0).is_err()); // inside
        assert!(SphereSolidAngle::new(c, c, 1.0).is_err()); // at the center
        assert!(SphereSolidAngle::new(DVec3::ZERO, DVec3::splat(f64::INFINITY), 1.0).is_err());
        let e = SphereSolidAngle::new(DVec3::ZERO, c, 3.0)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("reference: must be outside the sphere") && !e.contains('\n'));
    }

    /// Exact `1 − cos θmax` for tiny and distant spheres: `sin²θmax = s`, and
    /// `1 − √(1 − s) = s/2 + s²/8 + s³/16 + …`, summed to beyond double precision.
    #[test]
    fn one_minus_cos_theta_max_is_cancellation_free() {
        for (r, d) in [(1e-7, 1.0), (1.0, 1e6), (1e-3, 1e3), (0.5, 1.0)] {
            let s = SphereSolidAngle::new(DVec3::ZERO, DVec3::new(d, 0.0, 0.0), r).unwrap();
            let s2: f64 = (r / d) * (r / d);
            let series = s2 / 2.0 + s2 * s2 / 8.0 + s2.powi(3) / 16.0 + 5.0 * s2.powi(4) / 128.0;
            let exact = if s2 < 1e-3 {
                series
            } else {
                1.0 - (1.0 - s2).sqrt()
            };
            let rel = (s.one_minus_cos_theta_max() - exact).abs() / exact;
            assert!(rel < 1e-14, "r={r} d={d}: rel {rel}");
            assert!((s.solid_angle() - TWO_PI * exact).abs() <= 1e-14 * TWO_PI * exact);
            assert!((s.axis() - DVec3::X).length() < 1e-15);
        }
    }

    /// Midpoint rule in `(cos θ, φ)` over the sphere (uniform sphere and sphere area: exact
    /// up to rounding;
    /// the solid-angle cone is a step in `cos θ`, error at most two cells of `2/n` out of `v`).
    #[test]
    fn pdf_integrates_to_one() {
        let (nz, nphi) = (2000, 64);
        let (dz, dphi) = (2.0 / nz as f64, TWO_PI / nphi as f64);
        let ssa = SphereSolidAngle::new(DVec3::ZERO, DVec3::new(0.0, 0.0, 1.5), 1.0).unwrap();
        let sa = SphereArea::new(DVec3::new(1.0, -2.0, 0.5), 0.3).unwrap();
        let (mut a, mut b, mut c) = (NeumaierSum::new(), NeumaierSum::new(), NeumaierSum::new());
        for i in 0..nz {
            let z = -1.0 + (i as f64 + 0.5) * dz;
            for j in 0..nphi {
                let w = spherical_direction(safe_sqrt(1.0 - z * z), z, (j as f64 + 0.5) * dphi);
                a.add(UniformSphere.pdf(w) * dz * dphi);
                b.add(ssa.pdf(w) * dz * dphi);
                // area element r² dz dφ on the sphere
                let p = sa.center() + sa.radius() * w;
                c.add(sa.pdf(p) * sa.radius() * sa.radius() * dz * dphi);
            }
        }
        let (a, b, c) = (a.value(), b.value(), c.value());
        assert!(
            (a - 1.0).abs() < 1e-12 && (c - 1.0).abs() < 1e-12,
            "{a} {c}"
        );
        assert!(
            (b - 1.0).abs() < 2.0 * dz / ssa.one_minus_cos_theta_max(),
            "{b}"
        );
    }

    /// `E[1/pdf]` is the measure (zero variance) and `E[f/pdf] = ∫f` in a 4σ band.
    #[test]
    fn unbiased_moments() {
        let u = us(SEED, 100_000);
        // ∫ z² dω = 4π/3
        let (m, h) = mean_band(u.iter().map(|&u| {
            let s = UniformSphere.sample(u);
            s.x.z * s.x.z / s.pdf
        }));
        assert!((m - FOUR_PI / 3.0).abs() <= h, "{m} ± {h}");
        // ∫ (p − c)_x² dA = 4π r⁴/3 on a sphere of radius 2
        let sa = SphereArea::new(DVec3::new(0.3, -1.0, 7.0), 2.0).unwrap();
        let (m, h) = mean_band(u.iter().map(|&u| {
            let s = sa.sample(u);
            assert!((1.0 / s.pdf - sa.area()).abs() <= 1e-14 * sa.area());
            (s.x - sa.center()).x.powi(2) / s.pdf
        }));
        assert!((m - FOUR_PI * 16.0 / 3.0).abs() <= h, "{m} ± {h}");
        // ∫ cos θ dω over the cone about the axis = π sin²θmax
        for (r, d) in [(1.0, 1.5), (1e-7, 1.0), (1.0, 1e6)] {
            let ssa =
                SphereSolidAngle::new(DVec3::ONE, DVec3::ONE + DVec3::new(0.0, d, 0.0), r).unwrap();
            let (m, h) = mean_band(u.iter().map(|&u| {
                let s = ssa.sample(u);
                assert!((1.0 / s.pdf - ssa.solid_angle()).abs() <= 1e-14 * ssa.solid_angle());
                (1.0 - one_minus_cos_theta(ssa.frame().to_local(s.x))) / s.pdf
            }));
            let exact = PI * (r / d) * (r / d);
            assert!(
                (m - exact).abs() <= h + 1e-12 * exact,
                "r={r}: {m} vs {exact} ± {h}"
            );
        }
    }

    #[test]
    fn sample_pdf_and_inverse_agree() {
        let sa = SphereArea::new(DVec3::new(1e3, -2.0, 0.5), 1e-2).unwrap();
        let cases = [(1.0, 1.5), (1e-7, 1.0), (1.0, 1e6), (999.0, 1000.0)];
        for u in us(SEED + 1, 2000) {
            let s = UniformSphere.sample(u);
            assert!((s.x.length() - 1.0).abs() < 1e-12);
            assert_eq!(UniformSphere.pdf(s.x), s.pdf);
            let back = UniformSphere.invert(s.x).unwrap();
            assert!((back.x - u.x).abs() < 1e-9, "{u} {back}");
            if u.x > 0.0 {
                assert!(circ(back.y, u.y) < 1e-9, "{u} {back}");
            }
            let p = sa.sample(u);
            assert_eq!(sa.pdf(p.x), p.pdf);
            let back = sa.invert(p.x).unwrap();
            assert!((back.x - u.x).abs() < 1e-9 && (u.x < 1e-6 || circ(back.y, u.y) < 1e-9));
            for (r, d) in cases {
                let dir = DVec3::new(1.0, 2.0, -3.0).normalize();
                let ssa = SphereSolidAngle::new(DVec3::new(-1.0, 0.5, 2.0), dir * d, r).unwrap();
                let s = ssa.sample(u);
                assert!(s.x.is_finite() && (s.x.length() - 1.0).abs() < 1e-12);
                assert_eq!(ssa.pdf(s.x), s.pdf, "r={r} d={d} u={u}");
                // A world direction resolves angles to ~ε, so `u.x ∝ θ²/θmax²` is resolved to
                // about `2√(2u/v)·4ε ≤ 16ε/sin θmax`: 1e-9 unless the sphere is tiny.
                let tol = 1e-9f64.max(32.0 * f64::EPSILON * d / r);
                let back = ssa.invert(s.x).unwrap();
                assert!((back.x - u.x).abs() < tol, "r={r} d={d} u={u} back={back}");
            }
        }
    }

    #[test]
    fn pdf_is_zero_outside() {
        let sa = SphereArea::new(DVec3::ZERO, 1.0).unwrap();
        assert_eq!(sa.pdf(DVec3::new(0.0, 0.0, 1.0 + 1e-6)), 0.0);
        assert!(sa.invert(DVec3::ZERO).is_none());
        // Twice the smallest sphere accepted that far out (5·10⁻¹⁰ of its distance).
        let far = SphereArea::new(DVec3::new(0.0, 1e3, 0.0), 1e-6).unwrap();
        assert_eq!(far.pdf(DVec3::new(0.0, 1e3, 0.0)), 0.0);
        assert_eq!(far.pdf(DVec3::new(0.0, 1e3, 1.1e-6)), 0.0);
        assert!(far.pdf(DVec3::new(0.0, 1e3, 1e-6)) > 0.0);
        assert!(SphereArea::new(DVec3::new(0.0, 1e3, 0.0), 1e-7).is_err());
        let ssa = SphereSolidAngle::new(DVec3::ZERO, DVec3::new(0.0, 0.0, 2.0), 1.0).unwrap();
        assert_eq!(ssa.pdf(-DVec3::Z), 0.0);
        assert_eq!(ssa.pdf(DVec3::X), 0.0);
        let tiny = SphereSolidAngle::new(DVec3::ZERO, DVec3::new(0.0, 0.0, 1.0), 1e-7).unwrap();
        let t: f64 = 1.5e-7;
        assert_eq!(tiny.pdf(DVec3::new(t.sin(), 0.0, t.cos())), 0.0);
        let t: f64 = 0.9e-7;
        assert!(tiny.pdf(DVec3::new(t.sin(), 0.0, t.cos())) > 0.0);
    }
}
