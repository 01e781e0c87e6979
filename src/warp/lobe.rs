//! The normalised cosine-power (Phong) lobe about an axis.

use crate::error::{ParamError, direction, in_range};
use crate::math::{
    Frame, INV_TWO_PI, ONE_MINUS_EPSILON, one_minus_cos_theta, safe_sqrt, spherical_direction_turns,
};
use crate::warp::cone::azimuth_u;
use crate::warp::{Measure, Sampled, Warp};
use glam::{DVec2, DVec3};

/// `ln cos θ` of a local direction with `z ≥ 0`: `ln z` away from the pole (where `z` itself
/// is accurate), `ln_1p(−(1 − cos θ))` near it (where `1 − cos θ` from `x² + y²` is);
/// `−∞` on the rim.
#[inline]
fn ln_cos_theta(local: DVec3) -> f64 {
    if local.z < 0.5 {
        // A sample on the rim (`u.x → 1` with a small exponent) has `cos θ` near 1e-16;
        // taking it to world coordinates and back moves it by up to `RIM_TOLERANCE`, possibly
        // below 0. Inside that band the density is evaluated at the smallest positive `z`, so
        // it stays positive for every exponent whose samples reach the band (`n < 1`).
        local.z.max(f64::MIN_POSITIVE).ln()
    } else {
        (-one_minus_cos_theta(local)).ln_1p()
    }
}

/// How far below the horizon a direction may fall and still count as on the rim: the
/// rounding of a frame round trip (`to_local(from_local(v))`, three-term dot products of
/// unit vectors) is below `3ε`.
const RIM_TOLERANCE: f64 = 4.0 * f64::EPSILON;

/// The largest exponent [`CosinePowerLobe`] accepts.
pub const MAX_EXPONENT: f64 = 1e4;

/// Directions distributed as `cosⁿθ` about an axis, on the hemisphere the axis points into.
///
/// # Density
///
/// `pdf(ω) = (n + 1)/(2π) · cosⁿθ` in solid angle for `cos θ = ω·axis ≥ 0`, `0` below; the
/// power is evaluated as `exp(n · ln cos θ)`, with `ln cos θ = ln_1p(−w)` and `w = 1 − cos θ`
/// from `x² + y²` in the lobe's frame near the axis (full relative precision for `n` up to
/// `10⁴`), and `ln z` for `z < ½`.
///
/// # Mapping
///
/// The marginal CDF of `θ` is `1 − cosⁿ⁺¹θ`. With `u.x` driving `1 − cos θ` (the axis
/// convention of `lib.rs`), `cos θ = (1 − u.x)^(1/(n+1))`, computed as
/// `1 − cos θ = −expm1(ln(1 − u.x)/(n + 1))` with `ln(1 − u.x) = ln_1p(−u.x)`: no cancellation
/// for large `n` or small `u.x`. `φ = 2π u.y`. (This is Lafortune & Willems'[^lw] map
/// `cos θ = ξ^(1/(n+1))` with `ξ = 1 − u.x`, the same distribution; the reflection keeps
/// `cos θ ≥ 2^(−53/(n+1)) > 0`, so every sample, `u.x = 1 − 2⁻⁵³` included, has `pdf > 0`.)
/// With `n = 1` it is exactly [`crate::warp::hemisphere::CosineHemisphereInversion`].
///
/// # Inverse
///
/// `u.x = 1 − cosⁿ⁺¹θ = −expm1((n + 1)·ln_1p(−w))`, `u.y = φ/(2π)`; continuous.
///
/// # Example
///
/// ```
/// use mclab::warp::{Warp, lobe::CosinePowerLobe};
/// use glam::{DVec2, DVec3};
/// let lobe = CosinePowerLobe::new(20.0, DVec3::new(0.0, 1.0, 1.0)).unwrap();
/// let s = lobe.sample(DVec2::new(0.3, 0.6));
/// let cos_theta = s.x.dot(lobe.axis());
/// assert!((s.pdf - 21.0 / (2.0 * std::f64::consts::PI) * cos_theta.powi(20)).abs() < 1e-12);
/// ```
///
/// [^lw]: Lafortune, Willems 1994, "Using the modified Phong reflectance model for physically
///        based rendering", Report CW 197, KU Leuven.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CosinePowerLobe {
    exponent: f64,
    frame: Frame,
    /// `(n + 1)/(2π)`.
    norm: f64,
}

impl CosinePowerLobe {
    /// The lobe `cosⁿθ` with `exponent = n ∈ [0, 10⁴]` about the non-zero `axis`
    /// (normalised here).
    pub fn new(exponent: f64, axis: DVec3) -> Result<Self, ParamError> {
        let exponent = in_range("exponent", exponent, 0.0, MAX_EXPONENT)?;
        let axis = direction("axis", axis)?;
        Ok(Self {
            exponent,
            frame: Frame::from_z(axis),
            norm: (exponent + 1.0) * INV_TWO_PI,
        })
    }

    /// The lobe `cosⁿθ` about local +z.
    pub fn local(exponent: f64) -> Result<Self, ParamError> {
        Self::new(exponent, DVec3::Z)
    }

    /// The exponent `n`.
    pub fn exponent(&self) -> f64 {
        self.exponent
    }

    /// The unit axis.
    pub fn axis(&self) -> DVec3 {
        self.frame.z
    }

    /// The lobe's frame (its `z` is the axis; `φ` is measured from its `x`).
    pub fn frame(&self) -> Frame {
        self.frame
    }

    /// `(n + 1)/(2π) · (1 − w)ⁿ` from `ln(1 − w)`.
    #[inline]
    fn density_from_ln_cos(&self, ln_cos: f64) -> f64 {
        if self.exponent == 0.0 {
            self.norm
        } else {
            self.norm * (self.exponent * ln_cos).exp()
        }
    }
}

impl Warp for CosinePowerLobe {
    type U = DVec2;
    type X = DVec3;
    const MEASURE: Measure = Measure::SolidAngle;

    #[inline]
    fn sample(&self, u: DVec2) -> Sampled<DVec3> {
        debug_assert!((0.0..1.0).contains(&u.x) && (0.0..1.0).contains(&u.y));
        let ln_cos = (-u.x).ln_1p() / (self.exponent + 1.0);
        // Both `cos θ` and `1 − cos θ` from `ln cos θ`, each to full relative precision.
        let w = -ln_cos.exp_m1();
        let local = spherical_direction_turns(safe_sqrt(w * (2.0 - w)), ln_cos.exp(), u.y);
        let x = self.frame.from_local(local);
        // Re-derive the density from the returned direction, so `pdf(x)` agrees bit for bit.
        Sampled {
            x,
            pdf: self.pdf(x),
        }
    }

    #[inline]
    fn pdf(&self, wi: DVec3) -> f64 {
        let local = self.frame.to_local(wi);
        if local.z < -RIM_TOLERANCE {
            return 0.0;
        }
        self.density_from_ln_cos(ln_cos_theta(local))
    }

    fn invert(&self, wi: DVec3) -> Option<DVec2> {
        let local = self.frame.to_local(wi);
        if local.z < -RIM_TOLERANCE {
            return None;
        }
        let ux = -((self.exponent + 1.0) * ln_cos_theta(local)).exp_m1();
        Some(DVec2::new(
            ux.clamp(0.0, ONE_MINUS_EPSILON),
            azimuth_u(local),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rim samples of a small exponent keep a positive density about any axis: `u.x = 1 − 2⁻⁵³`
    /// gives `cos θ ≈ 1e-16`, which the frame round trip can push below 0.
    #[test]
    fn rim_samples_have_positive_density_about_any_axis() {
        let mut bad = 0;
        for i in 0..2000 {
            let t = i as f64 * 0.618_033_988_749_895;
            let axis = DVec3::new((t * 7.0).sin(), (t * 3.0).cos(), (t * 5.0).sin() + 0.01);
            for n in [0.0, 1e-3, 0.5] {
                let lobe = CosinePowerLobe::new(n, axis).unwrap();
                for uy in [0.0, 0.25, 0.5221307200799671, 0.9] {
                    let s = lobe.sample(DVec2::new(ONE_MINUS_EPSILON, uy));
                    if !(s.pdf > 0.0 && s.pdf.is_finite()) || lobe.invert(s.x).is_none() {
                        bad += 1;
                    }
                }
            }
        }
        assert_eq!(bad, 0);
    }
    use crate::math::NeumaierSum;
    use crate::math::PI;
    use crate::math::{TWO_PI, spherical_direction};
    use crate::points::stream::{batch_rng, uniform};
    use crate::warp::hemisphere::CosineHemisphereInversion;

    const SEED: u64 = 0x5eed_10be;
    const E: f64 = ONE_MINUS_EPSILON;
    const EXPONENTS: [f64; 7] = [0.0, 0.5, 1.0, 3.0, 20.0, 1000.0, MAX_EXPONENT];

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
        let l = CosinePowerLobe::local(3.0).unwrap();
        assert_eq!(l.sample(DVec2::ZERO).x, DVec3::Z);
        // u = (½, ¼): cos θ = ½^(1/4), φ = π/2
        let b = l.sample(DVec2::new(0.5, 0.25)).x;
        let c = 0.5f64.powf(0.25);
        assert!((b - DVec3::new(0.0, (1.0 - c * c).sqrt(), c)).length() < 1e-15);
        // u.x = 1 − 2⁻⁵³: cos θ = 2^(−53/4)
        let e = l.sample(DVec2::new(E, E)).x;
        assert!((e.z - 2f64.powf(-53.0 / 4.0)).abs() < 1e-15 && e.x > 0.99);
        let big = CosinePowerLobe::new(MAX_EXPONENT, -DVec3::X).unwrap();
        assert_eq!(big.sample(DVec2::ZERO).x, -DVec3::X);
    }

    #[test]
    fn constructor_errors() {
        for n in [-1e-12, -1.0, 1e4 + 1e-9, f64::NAN, f64::INFINITY] {
            assert!(CosinePowerLobe::local(n).is_err(), "{n}");
        }
        assert!(CosinePowerLobe::new(1.0, DVec3::ZERO).is_err());
        assert!(CosinePowerLobe::new(1.0, DVec3::new(f64::NAN, 0.0, 1.0)).is_err());
        assert!(CosinePowerLobe::local(0.0).is_ok() && CosinePowerLobe::local(1e4).is_ok());
        let e = CosinePowerLobe::local(-1.0).unwrap_err().to_string();
        assert!(
            e.starts_with("exponent: must be in [0, 10000]") && !e.contains('\n'),
            "{e}"
        );
    }

    /// Midpoint rule in `(1 − cos θ, φ)` on the hemisphere with cells refined near the
    /// pole (`w = t²·… ` substitution): 20 000 cells in `t ∈ [0, 1]` with `w = t^4`, error
    /// `O(h²)`; the tolerance 1e-6 is stated before the run.
    #[test]
    fn pdf_integrates_to_one() {
        for n in EXPONENTS {
            let l = CosinePowerLobe::new(n, DVec3::new(0.2, -0.3, 1.0)).unwrap();
            let nt = 20_000;
            let nphi = 8;
            let mut sum = 0.0;
            for i in 0..nt {
                let t = (i as f64 + 0.5) / nt as f64;
                let w = t.powi(4);
                let dw = 4.0 * t.powi(3) / nt as f64;
                for j in 0..nphi {
                    let phi = (j as f64 + 0.5) * TWO_PI / nphi as f64;
                    let local = spherical_direction(safe_sqrt(w * (2.0 - w)), 1.0 - w, phi);
                    sum += l.pdf(l.frame().from_local(local)) * dw * TWO_PI / nphi as f64;
                }
            }
            assert!((sum - 1.0).abs() < 1e-6, "n={n}: {sum}");
            assert_eq!(l.pdf(-l.axis()), 0.0);
        }
    }

    /// `cosⁿθ/pdf = 2π/(n+1)` at every sample (zero variance); `E[cos^(n/2+1)θ/pdf] =
    /// 2π/(n/2 + 2)` (finite variance) in a 4σ band.
    #[test]
    fn unbiased_and_zero_variance() {
        let u = us(SEED, 100_000);
        for n in EXPONENTS {
            let l = CosinePowerLobe::new(n, DVec3::new(1.0, 1.0, -1.0)).unwrap();
            let exact = TWO_PI / (n + 1.0);
            for &u in &u {
                let s = l.sample(u);
                let c = s.x.dot(l.axis());
                let f = if n == 0.0 {
                    1.0
                } else {
                    (n * ln_cos_theta(l.frame().to_local(s.x))).exp()
                };
                assert!(
                    (f / s.pdf - exact).abs() <= 1e-12 * exact,
                    "n={n} u={u} c={c}"
                );
            }
            let m_exp = n / 2.0 + 1.0;
            let (m, h) = mean_band(u.iter().map(|&u| {
                let s = l.sample(u);
                s.x.dot(l.axis()).max(0.0).powf(m_exp) / s.pdf
            }));
            let exact = TWO_PI / (m_exp + 1.0);
            assert!((m - exact).abs() <= h, "n={n}: {m} vs {exact} ± {h}");
        }
    }

    #[test]
    fn exponent_one_is_cosine_inversion() {
        let l = CosinePowerLobe::local(1.0).unwrap();
        for u in us(SEED + 3, 2000) {
            let a = l.sample(u);
            let b = CosineHemisphereInversion.sample(u);
            assert!(
                (a.x - b.x).length() < 1e-15 && (a.pdf - b.pdf).abs() < 1e-15,
                "{u}"
            );
        }
    }

    #[test]
    fn sample_pdf_and_inverse_agree() {
        for n in EXPONENTS {
            let l = CosinePowerLobe::new(n, DVec3::new(-0.5, 2.0, 0.1)).unwrap();
            let local = CosinePowerLobe::local(n).unwrap();
            for u in us(SEED + 1, 3000) {
                let s = l.sample(u);
                assert!(s.x.is_finite() && (s.x.length() - 1.0).abs() < 1e-12);
                assert!(s.pdf.is_finite() && s.pdf > 0.0, "n={n} u={u}");
                assert_eq!(l.pdf(s.x), s.pdf);
                // The closed form cosⁿθ from the mapping, to 1e-12 relative, about local +z
                // (through a rotated frame `cos θ` carries an absolute error ~ε, which grazing
                // directions amplify to `n·ε/cos θ` relative).
                let ln_cos = (-u.x).ln_1p() / (n + 1.0);
                let expect = (n + 1.0) / TWO_PI * (n * ln_cos).exp();
                let pdf_local = local.pdf(local.sample(u).x);
                assert!((pdf_local - expect).abs() <= 1e-12 * expect, "n={n} u={u}");
                let back = l.invert(s.x).unwrap();
                assert!((back.x - u.x).abs() < 1e-9, "n={n} u={u} back={back}");
                assert!(
                    u.x < 1e-6 || circ(back.y, u.y) < 1e-9,
                    "n={n} u={u} back={back}"
                );
            }
        }
        assert!((CosinePowerLobe::local(0.0).unwrap().pdf(DVec3::X) - 0.5 / PI).abs() < 1e-16);
        assert_eq!(CosinePowerLobe::local(2.0).unwrap().pdf(DVec3::X), 0.0);
    }
}
