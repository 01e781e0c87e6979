//! One-dimensional estimators of the [`Line1D`] integrals: `Y = f(x)/p(x)`, `x ~ p`.

use super::{Estimator, Tally, ratio};
use crate::case::Line1D;
use crate::case::line::{LineIntegrand, each_integrand};
use crate::error::ParamError;
use crate::math::simd::{self, Width};
use crate::stats::moments::Moments;
use crate::warp::Warp;
use crate::warp::interval::{Linear, Tent, TruncatedExponential};
use crate::warp::tabulated::Tabulated1D;

/// A density on the line and how it is sampled.
///
/// # Density
///
/// Length measure, on (a superset of) the case's support.
///
/// # Mapping
///
/// | variant | density | map |
/// |---|---|---|
/// | `Uniform` | `1/(b − a)` | `x = a + (b − a)u` |
/// | `Linear` | [`Linear`] scaled onto `[0, s]` | `x = s·t`, `p = p_t/s` |
/// | `Tent` | [`Tent`] shifted to centre `c` | `x = c + t` |
/// | `Exponential` | [`TruncatedExponential`] | the warp's |
/// | `Tabulated` | [`Tabulated1D`] | the warp's |
/// | `PowerIdeal` | `(a+1)xᵃ` on `[0,1]` | `x = (1 − u)^{1/(a+1)}` |
/// | `SquareIdeal` | `3x²/8` on `[0,2]` | `x = 2(1 − u)^{1/3}` |
/// | `SineIdeal` | `sin x/2` on `[0,π]` | `x = 2 asin √u` (from `1 − cos x = 2 sin²(x/2)`) |
/// | `BumpIdeal` | `f/∫f`, the normal truncated to `[0,1]` | `x = ½ + σ√2·erf⁻¹(e(2u − 1))`, `e = erf(1/(2√2σ))` |
///
/// # Inverse
///
/// Not used.
///
/// # Example
///
/// ```
/// use mclab::estimator::line::Sampler1D;
/// let (x, pdf) = Sampler1D::SineIdeal.sample(0.5);
/// assert!((x - std::f64::consts::FRAC_PI_2).abs() < 1e-15 && (pdf - 0.5).abs() < 1e-15);
/// ```
#[derive(Debug, Clone)]
pub enum Sampler1D {
    /// Uniform on `[lo, lo + width]`.
    Uniform {
        /// Left end.
        lo: f64,
        /// Length.
        width: f64,
    },
    /// A ramp on `[0, scale]`.
    Linear(Linear, f64),
    /// A tent centred at the second field.
    Tent(Tent, f64),
    /// An exponential on `[0, x_max]`.
    Exponential(TruncatedExponential),
    /// Piecewise constant.
    Tabulated(Tabulated1D),
    /// `(a+1)xᵃ` on `[0, 1]`.
    PowerIdeal(f64),
    /// `3x²/8` on `[0, 2]`.
    SquareIdeal,
    /// `sin x/2` on `[0, π]`.
    SineIdeal,
    /// The Gaussian bump normalised on `[0, 1]`: `σ`, `erf(1/(2√2σ))`, `∫f`.
    BumpIdeal(f64, f64, f64),
}

/// One variant of [`Sampler1D`] as a `Copy` value: `x` and `p(x)` from `u`. A loop over a
/// batch of points runs it with the variant chosen once; [`Sampler1D::sample`] calls these,
/// so they are the one definition of each map.
pub(crate) trait LineSample: Copy {
    /// The sample `x` for `u ∈ [0, 1)` and its density `p(x)` (length).
    fn sample(&self, u: f64) -> (f64, f64);
}

/// [`Sampler1D::Uniform`]: `x = a + (b − a)u`, `p = 1/(b − a)`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct UniformDraw {
    lo: f64,
    width: f64,
}

impl LineSample for UniformDraw {
    #[inline(always)]
    fn sample(&self, u: f64) -> (f64, f64) {
        (self.lo + self.width * u, 1.0 / self.width)
    }
}

/// [`Sampler1D::Linear`]: the ramp's `t` scaled onto `[0, s]`, `p = p_t/s`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct LinearDraw(Linear, f64);

impl LineSample for LinearDraw {
    #[inline(always)]
    fn sample(&self, u: f64) -> (f64, f64) {
        let s = self.0.sample(u);
        (s.x * self.1, s.pdf / self.1)
    }
}

/// [`Sampler1D::Tent`]: the tent's `t` shifted to centre `c`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct TentDraw(Tent, f64);

impl LineSample for TentDraw {
    #[inline(always)]
    fn sample(&self, u: f64) -> (f64, f64) {
        let s = self.0.sample(u);
        (self.1 + s.x, s.pdf)
    }
}

/// [`Sampler1D::Exponential`]: the warp's.
#[derive(Debug, Clone, Copy)]
pub(crate) struct ExponentialDraw(TruncatedExponential);

impl LineSample for ExponentialDraw {
    #[inline(always)]
    fn sample(&self, u: f64) -> (f64, f64) {
        let s = self.0.sample(u);
        (s.x, s.pdf)
    }
}

/// [`Sampler1D::Tabulated`]: the warp's.
#[derive(Debug, Clone, Copy)]
pub(crate) struct TabulatedDraw<'a>(&'a Tabulated1D);

impl LineSample for TabulatedDraw<'_> {
    #[inline(always)]
    fn sample(&self, u: f64) -> (f64, f64) {
        let s = self.0.sample(u);
        (s.x, s.pdf)
    }
}

/// [`Sampler1D::PowerIdeal`]: `x = (1 − u)^{1/(a+1)}`, `p = (a+1)xᵃ`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct PowerIdealDraw(f64);

impl LineSample for PowerIdealDraw {
    #[inline(always)]
    fn sample(&self, u: f64) -> (f64, f64) {
        let a = self.0;
        let x = (1.0 - u).powf(1.0 / (a + 1.0));
        (x, (a + 1.0) * x.powf(a))
    }
}

/// [`Sampler1D::SquareIdeal`]: `x = 2(1 − u)^{1/3}`, `p = 3x²/8`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SquareIdealDraw;

impl LineSample for SquareIdealDraw {
    #[inline(always)]
    fn sample(&self, u: f64) -> (f64, f64) {
        let x = 2.0 * (1.0 - u).cbrt();
        (x, 0.375 * x * x)
    }
}

/// [`Sampler1D::SineIdeal`]: `x = 2 asin √u`, `p = sin x/2`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SineIdealDraw;

impl LineSample for SineIdealDraw {
    #[inline(always)]
    fn sample(&self, u: f64) -> (f64, f64) {
        let x = 2.0 * u.sqrt().asin();
        (x, 0.5 * x.sin())
    }
}

/// [`Sampler1D::BumpIdeal`]: `x = ½ + σ√2·erf⁻¹(e(2u − 1))` clamped to `[0, 1]`,
/// `p = f(x)/∫f`; the fields are `σ`, `e` and `∫f`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct BumpIdealDraw(f64, f64, f64);

impl LineSample for BumpIdealDraw {
    #[inline(always)]
    fn sample(&self, u: f64) -> (f64, f64) {
        let BumpIdealDraw(sigma, e, integral) = *self;
        let t = statrs::function::erf::erf_inv(e * (2.0 * u - 1.0));
        let x = (0.5 + sigma * std::f64::consts::SQRT_2 * t).clamp(0.0, 1.0);
        let d = x - 0.5;
        (x, (-d * d / (2.0 * sigma * sigma)).exp() / integral)
    }
}

/// Runs `$body` with `$s` bound to the [`LineSample`] of the variant of `$sampler` (a
/// `&Sampler1D`).
macro_rules! each_sampler {
    ($sampler:expr, $s:ident => $body:expr) => {
        match $sampler {
            Sampler1D::Uniform { lo, width } => {
                let $s = UniformDraw {
                    lo: *lo,
                    width: *width,
                };
                $body
            }
            Sampler1D::Linear(w, scale) => {
                let $s = LinearDraw(*w, *scale);
                $body
            }
            Sampler1D::Tent(w, c) => {
                let $s = TentDraw(*w, *c);
                $body
            }
            Sampler1D::Exponential(w) => {
                let $s = ExponentialDraw(*w);
                $body
            }
            Sampler1D::Tabulated(w) => {
                let $s = TabulatedDraw(w);
                $body
            }
            Sampler1D::PowerIdeal(a) => {
                let $s = PowerIdealDraw(*a);
                $body
            }
            Sampler1D::SquareIdeal => {
                let $s = SquareIdealDraw;
                $body
            }
            Sampler1D::SineIdeal => {
                let $s = SineIdealDraw;
                $body
            }
            Sampler1D::BumpIdeal(sigma, e, integral) => {
                let $s = BumpIdealDraw(*sigma, *e, *integral);
                $body
            }
        }
    };
}

impl Sampler1D {
    /// A sample `x` and its density `p(x)`: the variant's [`LineSample`].
    #[inline]
    pub fn sample(&self, u: f64) -> (f64, f64) {
        each_sampler!(self, s => s.sample(u))
    }
}

/// `out[i] = ratio(f(x), p(x))` of the draw `(x, p)` of `s` from `points[i]`, the estimator's
/// value point by point, compiled for `width` ([`simd::map_with_width`]) or for the baseline
/// where this CPU cannot run it.
#[inline(never)]
pub(crate) fn line_loop<S: LineSample, F: LineIntegrand>(
    width: Width,
    s: S,
    f: F,
    points: &[f64],
    out: &mut [f64],
) {
    map_line(
        width,
        points,
        out,
        #[inline(always)]
        move |u| {
            let (x, pdf) = s.sample(u);
            ratio(f.eval(x), pdf)
        },
    );
}

/// `out[i] = y(points[i])` compiled for `width`, or for the baseline where this CPU cannot
/// run it.
#[inline(always)]
fn map_line<Y: Fn(f64) -> f64>(width: Width, points: &[f64], out: &mut [f64], y: Y) {
    if !simd::map_with_width(width, points, out, &y) {
        simd::map_with_width(Width::Baseline, points, out, &y);
    }
}

/// The estimate of `case` by `sampler` at every point of `points` into `out` (the shorter
/// length), with the sampler's and the case's variants chosen once: the bits of
/// [`LineEstimator::eval`] point by point.
pub(crate) fn line_batch(
    width: Width,
    case: &Line1D,
    sampler: &Sampler1D,
    points: &[f64],
    out: &mut [f64],
) {
    each_sampler!(sampler, s => each_integrand!(*case, f => line_loop(width, s, f, points, out)))
}

/// A 1D estimator: `Y = f(x)/p(x)`.
///
/// # Density
///
/// The sampler's, in the length measure.
///
/// # Mapping
///
/// `u[0]` drives the sampler.
///
/// # Example
///
/// ```
/// use mclab::case::Line1D;
/// use mclab::estimator::{Estimator, line::{LineEstimator, Sampler1D}};
/// let est = LineEstimator::new(Line1D::Square, Sampler1D::SquareIdeal);
/// assert!((est.eval(&[0.25]) - 8.0 / 3.0).abs() < 1e-14);
/// ```
#[derive(Debug, Clone)]
pub struct LineEstimator {
    /// The case.
    pub case: Line1D,
    /// The sampler.
    pub sampler: Sampler1D,
}

impl LineEstimator {
    /// The estimator of `case` by `sampler`.
    pub fn new(case: Line1D, sampler: Sampler1D) -> Self {
        LineEstimator { case, sampler }
    }

    /// A piecewise-constant fit of `f` with `bins` bins: `f` at each bin's midpoint, on the
    /// case's finite domain.
    pub fn tabulated_fit(case: &Line1D, bins: usize) -> Result<Tabulated1D, ParamError> {
        let (lo, hi) = case.domain();
        let h = (hi - lo) / bins as f64;
        let values: Vec<f64> = (0..bins)
            .map(|i| case.eval(lo + (i as f64 + 0.5) * h))
            .collect();
        Tabulated1D::new(&values, lo, hi)
    }
}

impl Estimator for LineEstimator {
    fn dims(&self) -> usize {
        1
    }

    #[inline]
    fn eval(&self, u: &[f64]) -> f64 {
        let (x, pdf) = self.sampler.sample(u[0]);
        ratio(self.case.eval(x), pdf)
    }

    /// As the default, with the batch's values from one loop over the sampler's and the
    /// case's variants ([`line_batch`]; vectorised where their leaves are, see
    /// docs/performance.md): the same bits as [`LineEstimator::eval`] point by point.
    fn accumulate(&self, points: &[f64], t: &mut Tally) {
        thread_local! {
            /// The batch's values, kept per thread between batches (every one is overwritten).
            static YS: std::cell::RefCell<Vec<f64>> = const { std::cell::RefCell::new(Vec::new()) };
        }
        YS.with_borrow_mut(|ys| {
            ys.resize(points.len(), 0.0);
            line_batch(Width::widest(), &self.case, &self.sampler, points, ys);
            t.moments.merge(&Moments::from_batch(ys));
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::estimator::kernel::tests::point_sets;

    /// A sampler drawing `x` as the first and stating the density the second gives at the
    /// same `u`: a kernel with the pdf of the wrong variant.
    #[derive(Clone, Copy)]
    struct WrongPdf<S, T>(S, T);

    impl<S: LineSample, T: LineSample> LineSample for WrongPdf<S, T> {
        fn sample(&self, u: f64) -> (f64, f64) {
            (self.0.sample(u).0, self.1.sample(u).1)
        }
    }

    /// Every sampler variant the catalog builds, and more parameters (a ramp each way, a
    /// negative exponent).
    fn samplers() -> Vec<Sampler1D> {
        let fit = LineEstimator::tabulated_fit(&Line1D::bump(0.1).unwrap(), 16).unwrap();
        let sigma = 0.1;
        let e = statrs::function::erf::erf(1.0 / (2.0 * std::f64::consts::SQRT_2 * sigma));
        vec![
            Sampler1D::Uniform {
                lo: 0.0,
                width: 1.0,
            },
            Sampler1D::Uniform {
                lo: 0.0,
                width: 2.0,
            },
            Sampler1D::Uniform {
                lo: 0.0,
                width: std::f64::consts::PI,
            },
            Sampler1D::Linear(Linear::new(0.0, 1.0).unwrap(), 2.0),
            Sampler1D::Linear(Linear::new(1.0, 0.25).unwrap(), 1.0),
            Sampler1D::Tent(
                Tent::new(0.5 * std::f64::consts::PI).unwrap(),
                0.5 * std::f64::consts::PI,
            ),
            Sampler1D::Exponential(TruncatedExponential::new(0.5, f64::INFINITY).unwrap()),
            Sampler1D::Exponential(TruncatedExponential::new(1.0, f64::INFINITY).unwrap()),
            Sampler1D::Tabulated(fit),
            Sampler1D::Tabulated(Tabulated1D::new(&[1.0, 0.25], 0.0, 1.0).unwrap()),
            Sampler1D::PowerIdeal(1.0),
            Sampler1D::PowerIdeal(-0.5),
            Sampler1D::SquareIdeal,
            Sampler1D::SineIdeal,
            Sampler1D::BumpIdeal(sigma, e, Line1D::bump(sigma).unwrap().exact()),
        ]
    }

    fn cases() -> Vec<Line1D> {
        vec![
            Line1D::power(1.0).unwrap(),
            Line1D::power(0.5).unwrap(),
            Line1D::power(-0.5).unwrap(),
            Line1D::Sine,
            Line1D::bump(0.1).unwrap(),
            Line1D::Exp,
            Line1D::Step,
            Line1D::Square,
        ]
    }

    /// Points whose batch value differs in any bit from `LineEstimator::eval` at `w`.
    fn mismatches(w: Width, e: &LineEstimator, pts: &[f64]) -> usize {
        let mut out = vec![0.0; pts.len()];
        line_batch(w, &e.case, &e.sampler, pts, &mut out);
        out.iter()
            .zip(pts)
            .filter(|(y, u)| y.to_bits() != e.eval(&[**u]).to_bits())
            .count()
    }

    /// Every sampler variant on every case (the catalog's pairs and the others: the bits
    /// hold whatever the pair) gives `LineEstimator::eval`'s bits at every point, on every
    /// vector width this CPU runs, for independent, stratified and Sobol points with
    /// `u = 0`, `u = 1 − 2⁻⁵³` and `u = ½` first; and `accumulate` gives the moments of the
    /// point-by-point loop. Planted faults the same comparison rejects at these 4099 points:
    /// the ideal sampler of the square with the density of the power ideal `a = 2` (`3x²`,
    /// the wrong variant's; every point), and the uniform sampler's width one ulp high (most
    /// points).
    #[test]
    fn line_kernels_are_the_scalar_bits() {
        let sets = point_sets(1);
        for w in Width::ALL.into_iter().filter(|w| w.available()) {
            for (p, pts) in &sets {
                for case in cases() {
                    for s in samplers() {
                        let e = LineEstimator::new(case, s);
                        assert_eq!(mismatches(w, &e, pts), 0, "{w:?} {p:?} {e:?}");
                    }
                }
                // Mutant: the square's ideal draw with the power ideal's density.
                let e = LineEstimator::new(Line1D::Square, Sampler1D::SquareIdeal);
                let mut out = vec![0.0; pts.len()];
                let wrong = WrongPdf(SquareIdealDraw, PowerIdealDraw(2.0));
                line_loop(w, wrong, crate::case::line::SquareIntegrand, pts, &mut out);
                let off = out
                    .iter()
                    .zip(pts)
                    .filter(|(y, u)| y.to_bits() != e.eval(&[**u]).to_bits())
                    .count();
                assert_eq!(off, pts.len(), "{w:?} {p:?} wrong variant's pdf");
                // Mutant: the uniform width one ulp high.
                let e = LineEstimator::new(
                    Line1D::Square,
                    Sampler1D::Uniform {
                        lo: 0.0,
                        width: 2.0,
                    },
                );
                let ulp = UniformDraw {
                    lo: 0.0,
                    width: f64::from_bits(2f64.to_bits() + 1),
                };
                line_loop(w, ulp, crate::case::line::SquareIntegrand, pts, &mut out);
                let off = out
                    .iter()
                    .zip(pts)
                    .filter(|(y, u)| y.to_bits() != e.eval(&[**u]).to_bits())
                    .count();
                assert!(off > pts.len() / 2, "{w:?} {p:?} one ulp of width: {off}");
            }
        }
        // `accumulate` against the default (point by point) summary.
        for (p, pts) in &sets {
            for case in cases() {
                for s in samplers() {
                    let e = LineEstimator::new(case, s);
                    let mut t = Tally::default();
                    e.accumulate(pts, &mut t);
                    let ys: Vec<f64> = pts.iter().map(|u| e.eval(&[*u])).collect();
                    assert_eq!(t.moments, Moments::from_batch(&ys), "{p:?} {e:?}");
                }
            }
        }
    }
}
