//! One-dimensional estimators of the [`Line1D`] integrals: `Y = f(x)/p(x)`, `x ~ p`.

use super::{Estimator, ratio};
use crate::case::Line1D;
use crate::error::ParamError;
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

impl Sampler1D {
    /// A sample `x` and its density `p(x)`.
    #[inline]
    pub fn sample(&self, u: f64) -> (f64, f64) {
        match self {
            Sampler1D::Uniform { lo, width } => (lo + width * u, 1.0 / width),
            Sampler1D::Linear(w, scale) => {
                let s = w.sample(u);
                (s.x * scale, s.pdf / scale)
            }
            Sampler1D::Tent(w, c) => {
                let s = w.sample(u);
                (c + s.x, s.pdf)
            }
            Sampler1D::Exponential(w) => {
                let s = w.sample(u);
                (s.x, s.pdf)
            }
            Sampler1D::Tabulated(w) => {
                let s = w.sample(u);
                (s.x, s.pdf)
            }
            Sampler1D::PowerIdeal(a) => {
                let x = (1.0 - u).powf(1.0 / (a + 1.0));
                (x, (a + 1.0) * x.powf(*a))
            }
            Sampler1D::SquareIdeal => {
                let x = 2.0 * (1.0 - u).cbrt();
                (x, 0.375 * x * x)
            }
            Sampler1D::SineIdeal => {
                let x = 2.0 * u.sqrt().asin();
                (x, 0.5 * x.sin())
            }
            Sampler1D::BumpIdeal(sigma, e, integral) => {
                let t = statrs::function::erf::erf_inv(e * (2.0 * u - 1.0));
                let x = (0.5 + sigma * std::f64::consts::SQRT_2 * t).clamp(0.0, 1.0);
                let d = x - 0.5;
                (x, (-d * d / (2.0 * sigma * sigma)).exp() / integral)
            }
        }
    }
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
}
