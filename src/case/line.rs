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
    /// endpoint `x = 0` (a null set) evaluates to `0`, never `∞`.
    pub fn eval(&self, x: f64) -> f64 {
        let (lo, hi) = self.domain();
        if !(x >= lo && x <= hi) {
            return 0.0;
        }
        match *self {
            Line1D::Power { a } => {
                if x == 0.0 && a < 0.0 {
                    0.0
                } else {
                    x.powf(a)
                }
            }
            Line1D::Sine => x.sin().max(0.0),
            Line1D::Bump { sigma } => (-(x - 0.5) * (x - 0.5) / (2.0 * sigma * sigma)).exp(),
            Line1D::Exp => (-x).exp(),
            Line1D::Step => {
                if x < 0.5 {
                    1.0
                } else {
                    0.25
                }
            }
            Line1D::Square => x * x,
        }
    }

    /// The domain `(a, b)`; `b = ∞` for `exp`.
    pub fn domain(&self) -> (f64, f64) {
        match self {
            Line1D::Sine => (0.0, PI),
            Line1D::Exp => (0.0, f64::INFINITY),
            Line1D::Square => (0.0, 2.0),
            _ => (0.0, 1.0),
        }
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
