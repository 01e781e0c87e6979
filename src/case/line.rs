//! One-dimensional integrals with exact values: `power`, `sine`, `bump`, `exp`, `step`,
//! `square`.

use crate::error::{ParamError, positive};
use crate::math::PI;

/// A one-dimensional integrand on an interval `[a, b]` (`b` may be `∞`) with its exact
/// integral.
///
/// # Integrand
///
/// The integrand `eval(x)` is integrated in the length measure over `domain()`.
///
/// # Closed form
///
/// | name | integrand | domain | exact |
/// |---|---|---|---|
/// | `power` | `xᵃ`, `a > −1` | `[0, 1]` | `1/(a+1)` |
/// | `sine` | `sin x` | `[0, π]` | `2` |
/// | `bump` | `exp(−(x−½)²/(2σ²))` | `[0, 1]` | `σ√(2π)·erf(1/(2√2 σ))` |
/// | `exp` | `e⁻ˣ` | `[0, ∞)` | `1` |
/// | `step` | `1` on `[0, ½)`, `¼` on `[½, 1]` | `[0, 1]` | `5/8` |
/// | `square` | `x²` | `[0, 2]` | `8/3` |
///
/// # Inverse
///
/// Not applicable (a case, not a warp).
///
/// # Example
///
/// ```
/// use mclab::case::Line1D;
/// let p = Line1D::power(-0.25).unwrap();
/// assert!((p.exact() - 4.0 / 3.0).abs() < 1e-15);
/// assert!(p.uniform_variance_is_finite());
/// assert!(!Line1D::power(-0.5).unwrap().uniform_variance_is_finite());
/// assert_eq!(Line1D::Square.domain(), (0.0, 2.0));
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Line1D {
    /// `∫₀¹ xᵃ dx = 1/(a+1)`, `a > −1`.
    Power {
        /// The exponent `a > −1`.
        a: f64,
    },
    /// `∫₀^π sin x dx = 2`.
    Sine,
    /// A Gaussian bump on `[0, 1]` centred at `½`.
    Bump {
        /// Its width `σ > 0`.
        sigma: f64,
    },
    /// `∫₀^∞ e⁻ˣ dx = 1`.
    Exp,
    /// `1` on `[0, ½)`, `¼` on `[½, 1]`: `5/8`.
    Step,
    /// `∫₀² x² dx = 8/3`.
    Square,
}

impl Line1D {
    /// The command-line names, in order.
    pub const NAMES: [&'static str; 6] = ["power", "sine", "bump", "exp", "step", "square"];

    /// `xᵃ` on `[0, 1]`; `a` must be finite and `> −1` (else the integral diverges).
    pub fn power(a: f64) -> Result<Line1D, ParamError> {
        if a.is_finite() && a > -1.0 {
            Ok(Line1D::Power { a })
        } else {
            Err(ParamError::new(
                "a",
                "finite and > -1 (the integral diverges otherwise)",
                a,
            ))
        }
    }

    /// The Gaussian bump of width `sigma > 0` (the default is `0.1`).
    pub fn bump(sigma: f64) -> Result<Line1D, ParamError> {
        Ok(Line1D::Bump {
            sigma: positive("sigma", sigma)?,
        })
    }

    /// The case of a command-line name with default parameters (`a = 1`, `σ = 0.1`).
    pub fn from_name(name: &str) -> Result<Line1D, ParamError> {
        match name {
            "power" => Line1D::power(1.0),
            "sine" => Ok(Line1D::Sine),
            "bump" => Line1D::bump(0.1),
            "exp" => Ok(Line1D::Exp),
            "step" => Ok(Line1D::Step),
            "square" => Ok(Line1D::Square),
            _ => Err(ParamError::new(
                "case",
                "one of: power, sine, bump, exp, step, square",
                name,
            )),
        }
    }

    /// The command-line name.
    pub fn name(&self) -> &'static str {
        match self {
            Line1D::Power { .. } => "power",
            Line1D::Sine => "sine",
            Line1D::Bump { .. } => "bump",
            Line1D::Exp => "exp",
            Line1D::Step => "step",
            Line1D::Square => "square",
        }
    }

    /// The integrand at `x`; `0` outside the domain. For `power` with `a < 0` the singular
    /// endpoint `x = 0` (a null set) evaluates to `0`, never `∞`. The variant's
    /// [`LineIntegrand`] computes it.
    #[inline]
    pub fn eval(&self, x: f64) -> f64 {
        each_integrand!(*self, f => f.eval(x))
    }

    /// The domain `(a, b)`; `b = ∞` for `exp`.
    pub fn domain(&self) -> (f64, f64) {
        each_integrand!(*self, f => f.domain())
    }

    /// The exact integral over the domain.
    pub fn exact(&self) -> f64 {
        match *self {
            Line1D::Power { a } => 1.0 / (a + 1.0),
            Line1D::Sine => 2.0,
            Line1D::Bump { sigma } => {
                sigma
                    * (2.0 * PI).sqrt()
                    * statrs::function::erf::erf(1.0 / (2.0 * std::f64::consts::SQRT_2 * sigma))
            }
            Line1D::Exp => 1.0,
            Line1D::Step => 0.625,
            Line1D::Square => 8.0 / 3.0,
        }
    }

    /// Whether the uniform estimator `(b − a)·f(U)` has finite variance: `false` for `power`
    /// with `a ≤ −½` (`∫₀¹ x²ᵃ dx` diverges) and for `exp` (no uniform density on `[0, ∞)`).
    pub fn uniform_variance_is_finite(&self) -> bool {
        match *self {
            Line1D::Power { a } => a > -0.5,
            Line1D::Exp => false,
            _ => true,
        }
    }
}

/// One variant of [`Line1D`] as a `Copy` value: its integrand on its domain, `0` outside,
/// written with selects (no early return), so that a loop over a batch of points runs it
/// with the variant chosen once. [`Line1D::eval`] and [`Line1D::domain`] call these: they
/// are the one definition of each integrand.
pub trait LineIntegrand: Copy + Send + Sync {
    /// The domain `(a, b)`.
    const DOMAIN: (f64, f64);
    /// The integrand where `x` is in the domain (any value, even NaN, elsewhere: [`eval`]
    /// selects `0` there).
    ///
    /// [`eval`]: LineIntegrand::eval
    fn inside(&self, x: f64) -> f64;
    /// The domain, [`LineIntegrand::DOMAIN`].
    #[inline(always)]
    fn domain(&self) -> (f64, f64) {
        Self::DOMAIN
    }
    /// The integrand at `x`: [`LineIntegrand::inside`] where `a ≤ x ≤ b`, else `0` (NaN
    /// included).
    #[inline(always)]
    fn eval(&self, x: f64) -> f64 {
        let (lo, hi) = Self::DOMAIN;
        let v = self.inside(x);
        if x >= lo && x <= hi { v } else { 0.0 }
    }
}

/// `xᵃ` on `[0, 1]`, `0` at the singular end `x = 0` when `a < 0`.
#[derive(Debug, Clone, Copy)]
pub struct PowerIntegrand {
    /// The exponent `a > −1`.
    pub a: f64,
}

impl LineIntegrand for PowerIntegrand {
    const DOMAIN: (f64, f64) = (0.0, 1.0);
    #[inline(always)]
    fn inside(&self, x: f64) -> f64 {
        let v = x.powf(self.a);
        if x == 0.0 && self.a < 0.0 { 0.0 } else { v }
    }
}

/// `max(0, sin x)` on `[0, π]`.
#[derive(Debug, Clone, Copy)]
pub struct SineIntegrand;

impl LineIntegrand for SineIntegrand {
    const DOMAIN: (f64, f64) = (0.0, PI);
    #[inline(always)]
    fn inside(&self, x: f64) -> f64 {
        x.sin().max(0.0)
    }
}

/// `exp(−(x−½)²/(2σ²))` on `[0, 1]`.
#[derive(Debug, Clone, Copy)]
pub struct BumpIntegrand {
    /// The width `σ > 0`.
    pub sigma: f64,
}

impl LineIntegrand for BumpIntegrand {
    const DOMAIN: (f64, f64) = (0.0, 1.0);
    #[inline(always)]
    fn inside(&self, x: f64) -> f64 {
        let sigma = self.sigma;
        (-(x - 0.5) * (x - 0.5) / (2.0 * sigma * sigma)).exp()
    }
}

/// `e⁻ˣ` on `[0, ∞)`.
#[derive(Debug, Clone, Copy)]
pub struct ExpIntegrand;

impl LineIntegrand for ExpIntegrand {
    const DOMAIN: (f64, f64) = (0.0, f64::INFINITY);
    #[inline(always)]
    fn inside(&self, x: f64) -> f64 {
        (-x).exp()
    }
}

/// `1` on `[0, ½)`, `¼` on `[½, 1]`.
#[derive(Debug, Clone, Copy)]
pub struct StepIntegrand;

impl LineIntegrand for StepIntegrand {
    const DOMAIN: (f64, f64) = (0.0, 1.0);
    #[inline(always)]
    fn inside(&self, x: f64) -> f64 {
        if x < 0.5 { 1.0 } else { 0.25 }
    }
}

/// `x²` on `[0, 2]`.
#[derive(Debug, Clone, Copy)]
pub struct SquareIntegrand;

impl LineIntegrand for SquareIntegrand {
    const DOMAIN: (f64, f64) = (0.0, 2.0);
    #[inline(always)]
    fn inside(&self, x: f64) -> f64 {
        x * x
    }
}

/// Runs `$body` with `$f` bound to the [`LineIntegrand`] of the variant of the [`Line1D`]
/// value `$case`.
macro_rules! each_integrand {
    ($case:expr, $f:ident => $body:expr) => {
        match $case {
            $crate::case::Line1D::Power { a } => {
                let $f = $crate::case::line::PowerIntegrand { a };
                $body
            }
            $crate::case::Line1D::Sine => {
                let $f = $crate::case::line::SineIntegrand;
                $body
            }
            $crate::case::Line1D::Bump { sigma } => {
                let $f = $crate::case::line::BumpIntegrand { sigma };
                $body
            }
            $crate::case::Line1D::Exp => {
                let $f = $crate::case::line::ExpIntegrand;
                $body
            }
            $crate::case::Line1D::Step => {
                let $f = $crate::case::line::StepIntegrand;
                $body
            }
            $crate::case::Line1D::Square => {
                let $f = $crate::case::line::SquareIntegrand;
                $body
            }
        }
    };
}
pub(crate) use each_integrand;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_errors() {
        for name in Line1D::NAMES {
            assert_eq!(Line1D::from_name(name).unwrap().name(), name);
        }
        assert!(Line1D::from_name("cube").is_err());
        assert!(Line1D::power(-1.0).is_err());
        assert!(Line1D::power(f64::NAN).is_err());
        assert!(Line1D::bump(0.0).is_err());
        assert!(Line1D::bump(-0.1).is_err());
        assert_eq!(Line1D::power(-0.5).unwrap().eval(0.0), 0.0);
        assert_eq!(Line1D::Step.eval(0.5), 0.25);
        assert_eq!(Line1D::Exp.eval(1e300), 0.0);
    }
}
