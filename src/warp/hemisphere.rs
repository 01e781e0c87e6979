//! Directions on the upper hemisphere (+z): uniform, and cosine-weighted two ways
//! (Malley's method and direct inversion of the CDF of `θ`).

use crate::math::{INV_PI, INV_TWO_PI, ONE_MINUS_EPSILON, safe_sqrt, spherical_direction_turns};
use crate::warp::cone::azimuth_u;
use crate::warp::disk::{concentric, concentric_inverse, concentric_one_minus_r};
use crate::warp::{Measure, Sampled, Warp};
use glam::{DVec2, DVec3};

/// The smallest `cos θ` [`CosineHemisphere`] returns: `ε² ≈ 4.9e-32`.
///
/// The edges `u.x = 0` and `u.y = 0` of the square go to the rim of the disk, where
/// `cos θ = 0` and the density vanishes; lifting them by `ε²` (an angle below the rounding
/// of the other coordinates) keeps `pdf > 0` and `cos θ / pdf = π` at every sample.
pub const MALLEY_MIN_COS_THETA: f64 = f64::EPSILON * f64::EPSILON;

/// Uniform directions on the upper hemisphere `z ≥ 0`.
///
/// # Density
///
/// `pdf(ω) = 1/(2π)` in solid angle for `z ≥ 0`, `0` below.
///
/// # Mapping
///
/// `cos θ = u.x`, `sin θ = √((1 − u.x)(1 + u.x))`, `φ = 2π u.y` (pbrt-v4 §A.5.2[^pbrt]). So
/// `u.x = 0` is the equator and `u.x → 1` the pole.
///
/// # Inverse
///
/// `u.x = cos θ`, `u.y = φ/(2π)`.
///
/// # Example
///
/// ```
/// use mclab::warp::{Warp, hemisphere::UniformHemisphere};
/// use glam::DVec2;
/// let s = UniformHemisphere.sample(DVec2::new(0.5, 0.0));
/// assert!((s.x - glam::DVec3::new(0.75f64.sqrt(), 0.0, 0.5)).length() < 1e-15);
/// assert_eq!(s.pdf, 0.5 / std::f64::consts::PI);
/// ```
///
/// [^pbrt]: Pharr, Jakob, Humphreys 2023, *Physically Based Rendering*, 4th ed., §A.5.2.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct UniformHemisphere;

impl Warp for UniformHemisphere {
    type U = DVec2;
    type X = DVec3;
    const MEASURE: Measure = Measure::SolidAngle;

    super::batch::vectorised_sample_batch!();

    #[inline(always)] // into the vector loop of `sample_batch`
    fn sample(&self, u: DVec2) -> Sampled<DVec3> {
        debug_assert!((0.0..1.0).contains(&u.x) && (0.0..1.0).contains(&u.y));
        let z = u.x;
        let sin_theta = safe_sqrt((1.0 - z) * (1.0 + z));
        Sampled {
            x: spherical_direction_turns(sin_theta, z, u.y),
            pdf: INV_TWO_PI,
        }
    }

    #[inline]
    fn pdf(&self, wi: DVec3) -> f64 {
        if wi.z >= 0.0 { INV_TWO_PI } else { 0.0 }
    }

    fn invert(&self, wi: DVec3) -> Option<DVec2> {
        (wi.z >= 0.0).then(|| DVec2::new(wi.z.min(ONE_MINUS_EPSILON), azimuth_u(wi)))
    }
}

/// Cosine-weighted directions on the upper hemisphere by **Malley's method**[^malley]: uniform points
/// on the disk (concentric map) lifted vertically onto the hemisphere.
///
/// The Path tracing lecture calls it a "very nice geometrical approach": the projection of the solid-angle
/// element onto the disk is `cos θ dω`, so a uniform density on the disk becomes `cos θ/π`
/// on the hemisphere.
///
/// # Density
///
/// `pdf(ω) = cos θ/π` in solid angle for `z > 0`, `0` for `z ≤ 0`.
///
/// # Mapping
///
/// `(x, y) = concentric(u)` (Shirley & Chiu 1997[^sc]), `z = √(1 − x² − y²)` computed as
/// `√((1 − r)(1 + r))` with `1 − r` taken exactly from `u`, and at least
/// [`MALLEY_MIN_COS_THETA`] (pbrt-v4 §A.5.3[^pbrt]). The axis convention is the concentric map's
/// (see [`crate::warp::disk::UniformDiskConcentric`]): `u = (½, ½)` is the pole, the edges of
/// the square are the equator.
///
/// # Inverse
///
/// The concentric inverse of `(x, y)`; continuous.
///
/// # Example
///
/// ```
/// use mclab::warp::{Warp, hemisphere::CosineHemisphere};
/// use glam::DVec2;
/// let s = CosineHemisphere.sample(DVec2::new(0.3, 0.8));
/// assert!((s.x.z / s.pdf - std::f64::consts::PI).abs() < 1e-14);
/// ```
///
/// [^malley]: Malley 1988, "A shading method for computer generated images", MSc thesis,
///            University of Utah.
/// [^sc]: Shirley, Chiu 1997, "A low distortion map between disk and square", JGT 2(3).
/// [^pbrt]: Pharr, Jakob, Humphreys 2023, *Physically Based Rendering*, 4th ed., §A.5.3.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct CosineHemisphere;

impl Warp for CosineHemisphere {
    type U = DVec2;
    type X = DVec3;
    const MEASURE: Measure = Measure::SolidAngle;

    super::batch::vectorised_sample_batch!();

    #[inline(always)] // into the vector loop of `sample_batch`
    fn sample(&self, u: DVec2) -> Sampled<DVec3> {
        debug_assert!((0.0..1.0).contains(&u.x) && (0.0..1.0).contains(&u.y));
        let d = concentric(u);
        let w = concentric_one_minus_r(u);
        let z = safe_sqrt(w * (2.0 - w)).max(MALLEY_MIN_COS_THETA);
        Sampled {
            x: DVec3::new(d.x, d.y, z),
            pdf: z * INV_PI,
        }
    }

    #[inline]
    fn pdf(&self, wi: DVec3) -> f64 {
        if wi.z > 0.0 { wi.z * INV_PI } else { 0.0 }
    }

    fn invert(&self, wi: DVec3) -> Option<DVec2> {
        if wi.z <= 0.0 {
            return None;
        }
        let d = DVec2::new(wi.x, wi.y);
        let len = d.length();
        Some(concentric_inverse(if len > 1.0 { d / len } else { d }))
    }
}

/// Cosine-weighted directions on the upper hemisphere by **direct inversion** of the CDF
/// of `θ` (not Malley's method; see [`CosineHemisphere`] for that).
///
/// # Density
///
/// `pdf(ω) = cos θ/π` in solid angle for `z > 0`, `0` for `z ≤ 0` (the same as
/// [`CosineHemisphere`]).
///
/// # Mapping
///
/// The marginal CDF of `θ` is `sin²θ`, so `sin²θ = u.x`: `sin θ = √u.x`,
/// `cos θ = √(1 − u.x)`, `φ = 2π u.y` (the inversion method; Dutré's *Global Illumination
/// Compendium*[^gic]). `cos θ ≥ 2^-26.5 > 0` for every `u.x ≤ 1 − 2⁻⁵³`.
///
/// # Inverse
///
/// `u.x = x² + y² = sin²θ`, `u.y = φ/(2π)`; continuous.
///
/// # Example
///
/// ```
/// use mclab::warp::{Warp, hemisphere::CosineHemisphereInversion};
/// use glam::DVec2;
/// let s = CosineHemisphereInversion.sample(DVec2::new(0.5, 0.0));
/// assert!((s.x - glam::DVec3::new(0.5f64.sqrt(), 0.0, 0.5f64.sqrt())).length() < 1e-15);
/// ```
///
/// [^gic]: Dutré 2003, *Global Illumination Compendium*, KU Leuven.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct CosineHemisphereInversion;

impl Warp for CosineHemisphereInversion {
    type U = DVec2;
    type X = DVec3;
    const MEASURE: Measure = Measure::SolidAngle;

    super::batch::vectorised_sample_batch!();

    #[inline(always)] // into the vector loop of `sample_batch`
    fn sample(&self, u: DVec2) -> Sampled<DVec3> {
        debug_assert!((0.0..1.0).contains(&u.x) && (0.0..1.0).contains(&u.y));
        let z = (1.0 - u.x).sqrt();
        Sampled {
            x: spherical_direction_turns(u.x.sqrt(), z, u.y),
            pdf: z * INV_PI,
        }
    }

    #[inline]
    fn pdf(&self, wi: DVec3) -> f64 {
        CosineHemisphere.pdf(wi)
    }

    fn invert(&self, wi: DVec3) -> Option<DVec2> {
        (wi.z > 0.0).then(|| {
            let ux = (wi.x * wi.x + wi.y * wi.y).clamp(0.0, ONE_MINUS_EPSILON);
            DVec2::new(ux, azimuth_u(wi))
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::NeumaierSum;
    use crate::math::PI;
    use crate::math::{TWO_PI, spherical_direction};
    use crate::points::stream::{batch_rng, uniform};

    const SEED: u64 = 0x5eed_4e31;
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
        v.extend([
            DVec2::ZERO,
            DVec2::new(0.5, 0.25),
            DVec2::new(E, E),
            DVec2::new(0.5, 0.5),
            DVec2::new(0.0, E),
            DVec2::new(E, 0.0),
        ]);
        v
    }

    /// Mean and 4σ half-width (α ≈ 6.3e-5, two-sided normal) of the values.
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
        let h = UniformHemisphere;
        assert_eq!(h.sample(DVec2::ZERO).x, DVec3::X);
        let b = h.sample(DVec2::new(0.5, 0.25)).x;
        assert!((b - DVec3::new(0.0, 0.75f64.sqrt(), 0.5)).length() < 1e-15);
        let c = h.sample(DVec2::new(E, E)).x;
        assert!(c.z == E && c.x > 0.0 && c.x < 2e-8 && c.y.abs() < 1e-22);

        let m = CosineHemisphere;
        let a = m.sample(DVec2::ZERO).x;
        let s = 0.5f64.sqrt();
        assert!((a - DVec3::new(-s, -s, 0.0)).length() < 1e-15 && a.z == MALLEY_MIN_COS_THETA);
        let b = m.sample(DVec2::new(0.5, 0.25)).x;
        assert!((b - DVec3::new(0.0, -0.5, 0.75f64.sqrt())).length() < 1e-15);
        let c = m.sample(DVec2::new(E, E)).x;
        assert!((c - DVec3::new(s, s, 0.0)).length() < 3e-8 && c.z > 0.0);
        assert_eq!(m.sample(DVec2::splat(0.5)).x, DVec3::Z);

        let i = CosineHemisphereInversion;
        assert_eq!(i.sample(DVec2::ZERO).x, DVec3::Z);
        let b = i.sample(DVec2::new(0.5, 0.25)).x;
        assert!((b - DVec3::new(0.0, s, s)).length() < 1e-15);
        let c = i.sample(DVec2::new(E, E)).x;
        assert!((c - DVec3::X).length() < 2e-8 && c.z > 1e-8);
    }

    /// Midpoint rule in `(cos θ, φ)` on the upper hemisphere, 2000 × 64 cells: exact for
    /// the constant, `O(h²)` (below 1e-7) for `cos θ/π`.
    #[test]
    fn pdf_integrates_to_one() {
        let (nz, nphi) = (2000, 64);
        let (dz, dphi) = (1.0 / nz as f64, TWO_PI / nphi as f64);
        let mut sums = [NeumaierSum::new(); 3];
        for i in 0..nz {
            let z = (i as f64 + 0.5) * dz;
            for j in 0..nphi {
                let w = spherical_direction(safe_sqrt(1.0 - z * z), z, (j as f64 + 0.5) * dphi);
                sums[0].add(UniformHemisphere.pdf(w) * dz * dphi);
                sums[1].add(CosineHemisphere.pdf(w) * dz * dphi);
                sums[2].add(CosineHemisphereInversion.pdf(w) * dz * dphi);
                let below = DVec3::new(w.x, w.y, -w.z);
                assert_eq!(UniformHemisphere.pdf(below), 0.0);
                assert_eq!(CosineHemisphere.pdf(below), 0.0);
            }
        }
        let sums = sums.map(|s| s.value());
        assert!((sums[0] - 1.0).abs() < 1e-12, "{sums:?}");
        assert!(
            (sums[1] - 1.0).abs() < 1e-7 && (sums[2] - 1.0).abs() < 1e-7,
            "{sums:?}"
        );
    }

    /// `E[1/pdf] = 2π` for the uniform warp (zero variance); for both cosine warps
    /// `cos θ/pdf = π` at every sample (zero variance), and `E[√cos θ/pdf] = 4π/3` in a
    /// 4σ band (`1/pdf` itself has infinite variance under a cosine density).
    #[test]
    fn unbiased_and_zero_variance() {
        let u = us(SEED, 100_000);
        let (m, h) = mean_band(u.iter().map(|&u| {
            let s = UniformHemisphere.sample(u);
            s.x.z / s.pdf
        }));
        assert!((m - PI).abs() <= h, "{m} ± {h}");
        for &u in &u {
            assert_eq!(1.0 / UniformHemisphere.sample(u).pdf, TWO_PI);
        }
        let warps: [&dyn Fn(DVec2) -> Sampled<DVec3>; 2] =
            [&|u| CosineHemisphere.sample(u), &|u| {
                CosineHemisphereInversion.sample(u)
            }];
        for f in warps {
            for &u in &u {
                let s = f(u);
                assert!((s.x.z / s.pdf - PI).abs() <= 2.0 * f64::EPSILON * PI, "{u}");
            }
            let (m, h) = mean_band(u.iter().map(|&u| {
                let s = f(u);
                s.x.z.sqrt() / s.pdf
            }));
            assert!((m - 4.0 * PI / 3.0).abs() <= h, "{m} ± {h}");
        }
    }

    /// Malley's method and the inversion method have the same density everywhere.
    #[test]
    fn malley_and_inversion_have_the_same_pdf() {
        for u in us(SEED + 2, 10_000) {
            for w in [
                CosineHemisphere.sample(u).x,
                CosineHemisphereInversion.sample(u).x,
            ] {
                assert_eq!(CosineHemisphere.pdf(w), CosineHemisphereInversion.pdf(w));
                assert!((CosineHemisphere.pdf(w) - w.z / PI).abs() <= 1e-16);
            }
            let v = UniformHemisphere.sample(u).x;
            assert_eq!(CosineHemisphere.pdf(v), CosineHemisphereInversion.pdf(v));
        }
    }

    #[test]
    fn sample_pdf_and_inverse_agree() {
        for u in us(SEED + 1, 5000) {
            let s = UniformHemisphere.sample(u);
            assert!((s.x.length() - 1.0).abs() < 1e-12);
            assert_eq!(UniformHemisphere.pdf(s.x), s.pdf);
            let back = UniformHemisphere.invert(s.x).unwrap();
            assert!(
                (back.x - u.x).abs() < 1e-9 && circ(back.y, u.y) < 1e-9,
                "{u} {back}"
            );

            let s = CosineHemisphere.sample(u);
            assert!((s.x.length() - 1.0).abs() < 1e-12);
            assert_eq!(CosineHemisphere.pdf(s.x), s.pdf);
            let back = CosineHemisphere.invert(s.x).unwrap();
            assert!(
                (back - u).length() < 1e-9 || u == DVec2::splat(0.5),
                "{u} {back}"
            );

            let s = CosineHemisphereInversion.sample(u);
            assert!((s.x.length() - 1.0).abs() < 1e-12);
            assert_eq!(CosineHemisphereInversion.pdf(s.x), s.pdf);
            let back = CosineHemisphereInversion.invert(s.x).unwrap();
            assert!((back.x - u.x).abs() < 1e-9, "{u} {back}");
            assert!(u.x == 0.0 || circ(back.y, u.y) < 1e-9, "{u} {back}");
        }
        assert!(UniformHemisphere.invert(-DVec3::Z).is_none());
        assert!(CosineHemisphere.invert(DVec3::X).is_none());
        assert!(CosineHemisphereInversion.invert(-DVec3::Z).is_none());
    }
}
