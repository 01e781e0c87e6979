//! One-dimensional warps on intervals: linear ramp, tent, truncated exponential.
//!
//! All three take `u: f64` in `[0, 1)`, return `x: f64` and state densities in
//! [`Measure::Length`]. Each is monotone in `u`, so `invert` is its CDF.

use super::{Measure, Sampled, Warp};
use crate::error::{ParamError, non_negative, positive};
use crate::math::{ONE_MINUS_EPSILON, safe_sqrt};

/// Half the spacing of the uniform input grid, `2⁻⁵⁴`: where a density vanishes at the end
/// `u = 0` maps to, `u = 0` is read as this value so that the sample has a positive density.
const HALF_STEP: f64 = f64::EPSILON / 4.0;

/// `x` for `u` under the normalised linear density `2((1 − x)·a + x·b)`, `a + b = 1`.
///
/// `x = u / (a + √((1 − u)·a² + u·b²))` is the root of `a(2x − x²) + b x² = u` written
/// without the cancellation of the quadratic formula in `b − a` (pbrt-v4 §A.4 SampleLinear).
#[inline]
fn sample_linear(u: f64, a: f64, b: f64) -> f64 {
    let u = if a == 0.0 { u.max(HALF_STEP) } else { u };
    let x = u / (a + safe_sqrt((1.0 - u) * a * a + u * b * b));
    x.clamp(0.0, ONE_MINUS_EPSILON)
}

/// The CDF of the normalised linear density: `x·(a(2 − x) + b x)`.
#[inline]
fn invert_linear(x: f64, a: f64, b: f64) -> f64 {
    (x * (a * (2.0 - x) + b * x)).clamp(0.0, ONE_MINUS_EPSILON)
}

/// A linear ramp on `[0, 1]`: density proportional to `(1 − x)·a + x·b`.
///
/// # Density
/// `p(x) = 2((1 − x)·a + x·b)/(a + b)` on `[0, 1]` (length measure), `0` elsewhere.
///
/// # Mapping
/// `x = u (a + b) / (a + √((1 − u) a² + u b²))`, the inverse CDF in a form without
/// cancellation for `a ≈ 0`, `b ≈ 0` or `a ≈ b` (pbrt-v4 §A.4, SampleLinear[^pbrt]).
/// `a` and `b` are normalised to `a + b = 1` at construction. When `a = 0` the density
/// vanishes at `x = 0`, so `u = 0` is read as `u = 2⁻⁵⁴` (`x ≈ 7.5·10⁻⁹`).
///
/// # Inverse
/// The CDF `u = x (a (2 − x) + b x)/(a + b)`.
///
/// # Example
/// ```
/// use mclab::warp::{Warp, interval::Linear};
/// let ramp = Linear::new(0.0, 1.0).unwrap(); // p(x) = 2x
/// let s = ramp.sample(0.25);
/// assert!((s.x - 0.5).abs() < 1e-15);
/// assert!((s.pdf - 1.0).abs() < 1e-15);
/// assert!((ramp.invert(s.x).unwrap() - 0.25).abs() < 1e-15);
/// ```
///
/// [^pbrt]: Pharr, Jakob, Humphreys 2023, *Physically Based Rendering*, 4th ed., §A.4.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Linear {
    a: f64,
    b: f64,
}

impl Linear {
    /// A ramp from `a` at `x = 0` to `b` at `x = 1`; `a, b` finite, `≥ 0`, not both `0`.
    pub fn new(a: f64, b: f64) -> Result<Self, ParamError> {
        let a = non_negative("a", a)?;
        let b = non_negative("b", b)?;
        let m = a.max(b);
        if m == 0.0 {
            return Err(ParamError::new("b", "> 0 when a = 0", b));
        }
        let (a, b) = (a / m, b / m);
        let s = a + b;
        Ok(Self { a: a / s, b: b / s })
    }

    /// The support `[0, 1]`.
    pub fn support(&self) -> (f64, f64) {
        (0.0, 1.0)
    }

    /// The normalised end values `(a, b)`, `a + b = 1`.
    pub fn ends(&self) -> (f64, f64) {
        (self.a, self.b)
    }
}

impl Warp for Linear {
    type U = f64;
    type X = f64;
    const MEASURE: Measure = Measure::Length;

    fn sample(&self, u: f64) -> Sampled<f64> {
        debug_assert!((0.0..1.0).contains(&u));
        let x = sample_linear(u, self.a, self.b);
        Sampled {
            x,
            pdf: self.pdf(x),
        }
    }

    fn pdf(&self, x: f64) -> f64 {
        if (0.0..=1.0).contains(&x) {
            2.0 * ((1.0 - x) * self.a + x * self.b)
        } else {
            0.0
        }
    }

    fn invert(&self, x: f64) -> Option<f64> {
        (0.0..=1.0)
            .contains(&x)
            .then(|| invert_linear(x, self.a, self.b))
    }
}

/// The tent (triangle) density on `[−r, r]`.
///
/// # Density
/// `p(x) = (r − |x|)/r²` on `[−r, r]` (length measure), `0` elsewhere.
///
/// # Mapping
/// `u < ½` maps by the ramp `Linear(0, 1)` of `2u` onto `[−r, 0)`, `u ≥ ½` by
/// `Linear(1, 0)` of `2u − 1` onto `[0, r)` (pbrt-v4 §A.4, SampleTent[^pbrt]); `u = ½`
/// gives `x = 0`, and `u = 0` gives `x ≈ −r(1 − 7.5·10⁻⁹)` (see [`Linear`]).
///
/// # Inverse
/// `u = ½·CDF₀₁((x + r)/r)` for `x < 0`, `u = ½ + ½·CDF₁₀(x/r)` for `x ≥ 0`.
///
/// # Example
/// ```
/// use mclab::warp::{Warp, interval::Tent};
/// let tent = Tent::new(2.0).unwrap();
/// let s = tent.sample(0.5);
/// assert_eq!(s.x, 0.0);
/// assert!((s.pdf - 0.5).abs() < 1e-15);
/// ```
///
/// [^pbrt]: Pharr, Jakob, Humphreys 2023, *Physically Based Rendering*, 4th ed., §A.4.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tent {
    radius: f64,
}

impl Tent {
    /// The tent of half-width `radius` (finite, `> 0`).
    pub fn new(radius: f64) -> Result<Self, ParamError> {
        let radius = positive("radius", radius)?;
        if !(radius * radius).is_finite() || (1.0 / (radius * radius)).is_infinite() {
            return Err(ParamError::new(
                "radius",
                "in [1e-150, 1e150] (its square must be a normal number)",
                radius,
            ));
        }
        Ok(Self { radius })
    }

    /// The support `[−r, r]`.
    pub fn support(&self) -> (f64, f64) {
        (-self.radius, self.radius)
    }
}

impl Warp for Tent {
    type U = f64;
    type X = f64;
    const MEASURE: Measure = Measure::Length;

    fn sample(&self, u: f64) -> Sampled<f64> {
        debug_assert!((0.0..1.0).contains(&u));
        let r = self.radius;
        let x = if u < 0.5 {
            // (t − 1)·r is exact in t − 1 for t ≥ ½ and keeps x < 0.
            (sample_linear(2.0 * u, 0.0, 1.0) - 1.0) * r
        } else {
            sample_linear(2.0 * u - 1.0, 1.0, 0.0) * r
        };
        Sampled {
            x,
            pdf: self.pdf(x),
        }
    }

    fn pdf(&self, x: f64) -> f64 {
        let r = self.radius;
        if (-r..=r).contains(&x) {
            (r - x.abs()) / (r * r)
        } else {
            0.0
        }
    }

    fn invert(&self, x: f64) -> Option<f64> {
        let r = self.radius;
        if !(-r..=r).contains(&x) {
            return None;
        }
        let u = if x < 0.0 {
            0.5 * invert_linear((x + r) / r, 0.0, 1.0)
        } else {
            0.5 + 0.5 * invert_linear(x / r, 1.0, 0.0)
        };
        Some(u.min(ONE_MINUS_EPSILON))
    }
}

/// The exponential density truncated to `[0, x_max]` (`x_max = ∞`: the plain exponential).
///
/// # Density
/// `p(x) = λ e^(−λx) / (1 − e^(−λ x_max))` on `[0, x_max]` (length measure), `0` elsewhere.
///
/// # Mapping
/// The inverse CDF `x = −ln(1 − u·c)/λ` with `c = 1 − e^(−λ x_max) = −expm1(−λ x_max)`,
/// evaluated as `−ln_1p(−u·c)/λ`, accurate for `λ·x_max` from `10⁻¹²` (where `c ≈ λ x_max`
/// and the density is nearly uniform) to `∞` (Devroye 1986[^devroye], §II.2; pbrt-v4 §A.4.2,
/// SampleExponential[^pbrt]). Results are clamped to `[0, x_max]`.
///
/// # Inverse
/// The CDF `u = expm1(−λx)/expm1(−λ x_max)`.
///
/// # Example
/// ```
/// use mclab::warp::{Warp, interval::TruncatedExponential};
/// let e = TruncatedExponential::new(2.0, f64::INFINITY).unwrap();
/// let s = e.sample(0.5);
/// assert!((s.x - std::f64::consts::LN_2 / 2.0).abs() < 1e-15);
/// assert!((s.pdf - 1.0).abs() < 1e-15);
/// ```
///
/// [^devroye]: Devroye 1986, *Non-Uniform Random Variate Generation*, Springer.
/// [^pbrt]: Pharr, Jakob, Humphreys 2023, *Physically Based Rendering*, 4th ed., §A.4.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TruncatedExponential {
    rate: f64,
    x_max: f64,
    /// `c = 1 − e^(−λ x_max)`, the untruncated mass of `[0, x_max]`.
    mass: f64,
}

/// The shortest support of a [`TruncatedExponential`]: below about `10⁻²⁹⁸`, a billionth of
/// the support is a subnormal number, whose lengths lose their relative precision (at
/// `x_max = 10⁻³⁰⁸` the support itself has 16 significant bits, and sub-intervals of it
/// integrate to NaN); `10⁻²⁹⁰` leaves a margin.
pub const MIN_X_MAX: f64 = 1e-290;

impl TruncatedExponential {
    /// Rate `λ > 0` (finite), truncated at `x_max ≥` [`MIN_X_MAX`] (`f64::INFINITY`
    /// allowed).
    pub fn new(rate: f64, x_max: f64) -> Result<Self, ParamError> {
        let rate = positive("rate", rate)?;
        if x_max.is_nan() || x_max < MIN_X_MAX {
            return Err(ParamError::new(
                "x_max",
                ">= 1e-290 (infinity allowed; shorter supports are subnormal)",
                format!("{x_max:e}"),
            ));
        }
        // The largest sample is about min(x_max, 37/λ): it must be finite.
        if x_max.is_infinite() && !(40.0 / rate).is_finite() {
            return Err(ParamError::new(
                "rate",
                ">= 1e-300 when x_max is infinite",
                rate,
            ));
        }
        let mass = -(-rate * x_max).exp_m1();
        if mass.is_nan() || mass <= 0.0 {
            return Err(ParamError::new(
                "x_max",
                "such that rate·x_max >= 1e-300",
                x_max,
            ));
        }
        if !(rate / mass).is_finite() {
            return Err(ParamError::new(
                "x_max",
                "such that the density rate/(1 − e^(−rate·x_max)) is finite",
                x_max,
            ));
        }
        Ok(Self { rate, x_max, mass })
    }

    /// The support `[0, x_max]`.
    pub fn support(&self) -> (f64, f64) {
        (0.0, self.x_max)
    }

    /// The rate `λ`.
    pub fn rate(&self) -> f64 {
        self.rate
    }
}

impl Warp for TruncatedExponential {
    type U = f64;
    type X = f64;
    const MEASURE: Measure = Measure::Length;

    fn sample(&self, u: f64) -> Sampled<f64> {
        debug_assert!((0.0..1.0).contains(&u));
        let x = (-(-u * self.mass).ln_1p() / self.rate).clamp(0.0, self.x_max);
        Sampled {
            x,
            pdf: self.pdf(x),
        }
    }

    fn pdf(&self, x: f64) -> f64 {
        if (0.0..=self.x_max).contains(&x) {
            self.rate * (-self.rate * x).exp() / self.mass
        } else {
            0.0
        }
    }

    fn invert(&self, x: f64) -> Option<f64> {
        (0.0..=self.x_max)
            .contains(&x)
            .then(|| ((-(-self.rate * x).exp_m1()) / self.mass).clamp(0.0, ONE_MINUS_EPSILON))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::NeumaierSum;

    const U_EDGES: [f64; 3] = [0.0, 0.5, ONE_MINUS_EPSILON];

    /// `∫ p` over `[lo, hi]` by composite Gauss–Legendre (5 points) on `n` panels.
    fn integrate(f: impl Fn(f64) -> f64, lo: f64, hi: f64, n: usize) -> f64 {
        const X: [f64; 5] = [
            0.0,
            -0.538_469_310_105_683_1,
            0.538_469_310_105_683_1,
            -0.906_179_845_938_664,
            0.906_179_845_938_664,
        ];
        const W: [f64; 5] = [
            0.568_888_888_888_888_9,
            0.478_628_670_499_366_5,
            0.478_628_670_499_366_5,
            0.236_926_885_056_189_1,
            0.236_926_885_056_189_1,
        ];
        let h = (hi - lo) / n as f64;
        let mut s = NeumaierSum::new();
        for i in 0..n {
            let c = lo + (i as f64 + 0.5) * h;
            for k in 0..5 {
                s.add(W[k] * 0.5 * h * f(c + 0.5 * h * X[k]));
            }
        }
        s.value()
    }

    fn check_round_trip<W: Warp<U = f64, X = f64>>(w: &W, name: &str) {
        for i in 0..=1000 {
            let u = (i as f64 / 1000.0).min(ONE_MINUS_EPSILON);
            let s = w.sample(u);
            assert!(
                s.x.is_finite() && s.pdf.is_finite() && s.pdf > 0.0,
                "{name} u={u}"
            );
            assert!(
                (s.pdf - w.pdf(s.x)).abs() <= 1e-12 * s.pdf,
                "{name}: pdf of sample"
            );
            let back = w.invert(s.x).unwrap();
            assert!((back - u).abs() <= 1e-9, "{name}: u={u} back={back}");
        }
    }

    #[test]
    fn linear_fixed_points() {
        let l = Linear::new(1.0, 3.0).unwrap(); // p = (1 + 2x)/2
        assert_eq!(l.sample(0.0).x, 0.0);
        assert!((l.sample(0.0).pdf - 0.5).abs() < 1e-15);
        // CDF (x + x²)/2 = ½ → x = (√5 − 1)/2.
        assert!((l.sample(0.5).x - (5f64.sqrt() - 1.0) / 2.0).abs() < 1e-15);
        let top = l.sample(ONE_MINUS_EPSILON);
        assert!(top.x < 1.0 && top.x > 1.0 - 1e-15);
        // a = 0: u = 0 is read as 2⁻⁵⁴, x = √(2⁻⁵⁴).
        let r = Linear::new(0.0, 5.0).unwrap();
        let s = r.sample(0.0);
        assert_eq!(s.x, 2f64.powi(-27));
        assert!(s.pdf > 0.0);
        // b = 0 at the top: density 2(1 − x) ≈ 2√(2⁻⁵³) > 0.
        let f = Linear::new(5.0, 0.0).unwrap();
        assert!(f.sample(ONE_MINUS_EPSILON).pdf > 1e-8);
    }

    #[test]
    fn linear_is_stable_near_zero_ends() {
        // a = 1e-300, b = 1: x ≈ √u; the naive quadratic formula would divide ~0 by ~1.
        let l = Linear::new(1e-300, 1.0).unwrap();
        for u in [1e-10, 0.25, 0.81] {
            assert!((l.sample(u).x - u.sqrt()).abs() <= 1e-15 * u.sqrt());
        }
        // a ≈ b: nearly uniform.
        let l = Linear::new(1.0, 1.0 + 1e-14).unwrap();
        assert!((l.sample(0.3).x - 0.3).abs() < 1e-14);
        assert!(Linear::new(1e308, 1e308).is_ok());
        assert!(Linear::new(0.0, 0.0).is_err());
        assert!(Linear::new(-1.0, 1.0).is_err());
        assert!(Linear::new(f64::NAN, 1.0).is_err());
        assert!(Linear::new(1.0, f64::INFINITY).is_err());
    }

    #[test]
    fn tent_fixed_points_and_errors() {
        let t = Tent::new(3.0).unwrap();
        assert_eq!(t.sample(0.5).x, 0.0);
        let lo = t.sample(0.0);
        assert!(lo.x > -3.0 && lo.x < -3.0 + 1e-7 && lo.pdf > 0.0);
        let hi = t.sample(ONE_MINUS_EPSILON);
        assert!(hi.x < 3.0 && hi.x > 3.0 - 1e-7 && hi.pdf > 0.0);
        // u = ¼ → x = −r(1 − √½).
        assert!((t.sample(0.25).x + 3.0 * (1.0 - 0.5f64.sqrt())).abs() < 1e-15);
        assert!(Tent::new(0.0).is_err() && Tent::new(f64::INFINITY).is_err());
        assert!(Tent::new(1e-200).is_err());
    }

    #[test]
    fn exponential_fixed_points_and_accuracy() {
        let e = TruncatedExponential::new(1.0, f64::INFINITY).unwrap();
        assert_eq!(e.sample(0.0).x, 0.0);
        assert!((e.sample(0.5).x - std::f64::consts::LN_2).abs() < 1e-15);
        let top = e.sample(ONE_MINUS_EPSILON);
        assert!((top.x - 53.0 * std::f64::consts::LN_2).abs() < 1e-12 && top.pdf > 0.0);
        // λ·x_max = 1e-12: nearly uniform on [0, 1]; x(u) = u(1 − (1 − u)·λ/2 + …).
        let e = TruncatedExponential::new(1e-12, 1.0).unwrap();
        for u in [0.1, 0.5, 0.9] {
            let expected = u * (1.0 - 0.5 * (1.0 - u) * 1e-12);
            assert!((e.sample(u).x - expected).abs() <= 1e-15, "u={u}");
        }
        assert!((e.pdf(0.5) - 1.0).abs() < 1e-12);
        // λ·x_max = 1e6: the truncation is invisible.
        let e = TruncatedExponential::new(1e6, 1.0).unwrap();
        assert!((e.sample(0.5).x - std::f64::consts::LN_2 * 1e-6).abs() < 1e-21);
        assert!((e.pdf(0.0) - 1e6).abs() < 1e-9);
        assert!(TruncatedExponential::new(0.0, 1.0).is_err());
        assert!(TruncatedExponential::new(1.0, 0.0).is_err());
        assert!(TruncatedExponential::new(1.0, f64::NAN).is_err());
        assert!(TruncatedExponential::new(1e-310, f64::INFINITY).is_err());
    }

    #[test]
    fn round_trips_and_pdf_of_sample() {
        check_round_trip(&Linear::new(0.0, 1.0).unwrap(), "linear 0 1");
        check_round_trip(&Linear::new(2.0, 0.0).unwrap(), "linear 2 0");
        check_round_trip(&Linear::new(0.3, 0.7).unwrap(), "linear .3 .7");
        check_round_trip(&Tent::new(0.01).unwrap(), "tent");
        check_round_trip(
            &TruncatedExponential::new(3.0, f64::INFINITY).unwrap(),
            "exp",
        );
        check_round_trip(&TruncatedExponential::new(1e-12, 7.0).unwrap(), "exp 1e-12");
        check_round_trip(&TruncatedExponential::new(1e6, 1.0).unwrap(), "exp 1e6");
        for u in U_EDGES {
            assert!(Linear::new(1.0, 0.0).unwrap().sample(u).pdf > 0.0);
        }
    }

    #[test]
    fn densities_integrate_to_one() {
        let l = Linear::new(0.2, 1.7).unwrap();
        assert!((integrate(|x| l.pdf(x), 0.0, 1.0, 16) - 1.0).abs() < 1e-14);
        let t = Tent::new(2.5).unwrap();
        // The kink at 0 is a panel boundary (even panel count).
        assert!((integrate(|x| t.pdf(x), -2.5, 2.5, 16) - 1.0).abs() < 1e-14);
        let e = TruncatedExponential::new(3.0, 2.0).unwrap();
        assert!((integrate(|x| e.pdf(x), 0.0, 2.0, 400) - 1.0).abs() < 1e-13);
        let e = TruncatedExponential::new(1e-12, 2.0).unwrap();
        assert!((integrate(|x| e.pdf(x), 0.0, 2.0, 4) - 1.0).abs() < 1e-14);
        // The plain exponential: the mass beyond 40/λ is e⁻⁴⁰ ≈ 4e-18.
        let e = TruncatedExponential::new(0.5, f64::INFINITY).unwrap();
        assert!((integrate(|x| e.pdf(x), 0.0, 80.0, 2000) - 1.0).abs() < 1e-13);
    }
}
