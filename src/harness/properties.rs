//! Property checks of a [`UserSampler`], for a user's own proptest or unit tests: each
//! returns `Ok` or a [`PropertyFailure`] naming what broke.
//!
//! - [`check_point`] at one `u`: the sample is inside the support, its returned pdf is finite
//!   and `> 0` and equals `pdf(sample)`, and `invert(sample(u)) = u` when an inverse is given;
//! - [`check_normalization`]: `∫ pdf = 1` over the domain (the chi-square cells' cubature);
//! - [`check_inverse_pdf_mean`]: `E[1/pdf(X)] = μ(support)` for `X` drawn by the sampler —
//!   true exactly when the sampler reaches all of its support (`∫_{q>0} q/p = μ` for `p = q`),
//!   so a sampler that misses part of the domain fails it even when its pdf is consistent
//!   with its samples.
//!
//! # Example
//! ```
//! use mclab::harness::{Domain, UserSampler, properties::check_point};
//! let s = UserSampler::new("linear", Domain::Interval { min: 0.0, max: 1.0 },
//!     |u: f64| (u.sqrt(), 2.0 * u.sqrt()), |x: f64| 2.0 * x).unwrap()
//!     .with_invert(|x: f64| x * x);
//! // At u = 0 the pdf 2√u is 0: check_point reports it (BadPdf).
//! for u in [0.01, 0.25, 0.999] {
//!     check_point(&s, u).unwrap();
//! }
//! ```

use super::domain::{Domain, Precision};
use super::sampler::Sampler;
use super::user_sampler::{SamplePoint, UniformInput, UserSampler};
use super::warp_test::expected_probabilities;
use crate::points::stream::{batch_rng, uniform};
use crate::stats::moments::Moments;
use glam::{DVec2, DVec3};
use statrs::distribution::{ContinuousCDF, Normal};
use std::fmt;

/// Level of [`check_inverse_pdf_mean`]'s two-sided z test.
pub const PROPERTY_ALPHA: f64 = 0.01;

/// What a property check found wrong.
#[derive(Debug, Clone, PartialEq)]
pub enum PropertyFailure {
    /// The sample lies outside the domain.
    OutsideSupport {
        /// The input.
        u: DVec2,
        /// The sample, embedded in `DVec3`.
        x: DVec3,
    },
    /// The returned pdf is not finite and `> 0`.
    BadPdf {
        /// The input.
        u: DVec2,
        /// The pdf returned.
        pdf: f64,
    },
    /// The returned pdf differs from `pdf(sample)`.
    PdfMismatch {
        /// The input.
        u: DVec2,
        /// Returned with the sample.
        returned: f64,
        /// `pdf(sample)`.
        evaluated: f64,
    },
    /// `invert(sample(u))` is not `u`.
    InverseMismatch {
        /// The input.
        u: DVec2,
        /// What `invert` gave.
        back: DVec2,
    },
    /// `∫ pdf` over the domain is not 1.
    NotNormalized {
        /// The integral.
        integral: f64,
        /// The tolerance it was held to.
        tolerance: f64,
    },
    /// `E[1/pdf]` differs from the support's measure.
    InversePdfMean {
        /// The sample mean of `1/pdf`.
        mean: f64,
        /// Its standard error.
        std_error: f64,
        /// The measure of the support.
        measure: f64,
        /// The two-sided p-value.
        p_value: f64,
    },
}

impl fmt::Display for PropertyFailure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PropertyFailure::OutsideSupport { u, x } => write!(
                f,
                "sample at u = ({}, {}) is ({}, {}, {}), outside the support",
                u.x, u.y, x.x, x.y, x.z
            ),
            PropertyFailure::BadPdf { u, pdf } => {
                write!(f, "sample at u = ({}, {}) returned pdf {pdf}", u.x, u.y)
            }
            PropertyFailure::PdfMismatch {
                u,
                returned,
                evaluated,
            } => write!(
                f,
                "sample at u = ({}, {}) returned pdf {returned} but pdf(sample) = {evaluated}",
                u.x, u.y
            ),
            PropertyFailure::InverseMismatch { u, back } => write!(
                f,
                "invert(sample(u)) = ({}, {}) for u = ({}, {})",
                back.x, back.y, u.x, u.y
            ),
            PropertyFailure::NotNormalized {
                integral,
                tolerance,
            } => write!(f, "∫ pdf = {integral}, not 1 (to {tolerance:.1e})"),
            PropertyFailure::InversePdfMean {
                mean,
                std_error,
                measure,
                p_value,
            } => write!(
                f,
                "E[1/pdf] = {mean} ± {std_error}, not the support's measure {measure} (p = {p_value:.3e})"
            ),
        }
    }
}

impl std::error::Error for PropertyFailure {}

/// Relative tolerance of `pdf(sample) = returned pdf`: `10⁻⁹` (`F64`), `10⁻⁵` (`F32`).
pub fn pdf_tolerance(p: Precision) -> f64 {
    match p {
        Precision::F64 => 1e-9,
        Precision::F32 => 1e-5,
    }
}

/// Absolute tolerance of `invert(sample(u)) = u` per coordinate: `10⁻⁷` (`F64`; the inverse
/// of a square root near 0 or of an azimuth near a pole loses digits), `10⁻³` (`F32`).
pub fn inverse_tolerance(p: Precision) -> f64 {
    match p {
        Precision::F64 => 1e-7,
        Precision::F32 => 1e-3,
    }
}

/// The pointwise properties at `u`: support, a finite pdf `> 0`, returned pdf `=
/// pdf(sample)` (to [`pdf_tolerance`]), and `invert(sample(u)) = u` (to
/// [`inverse_tolerance`]) when an inverse is given.
pub fn check_point<U: UniformInput, X: SamplePoint>(
    s: &UserSampler<U, X>,
    u: U,
) -> Result<(), PropertyFailure> {
    let (x, pdf) = s.sample(u);
    let uv = u.to_u();
    let e = x.embed();
    if s.domain().snap(e, s.precision()).is_none() {
        return Err(PropertyFailure::OutsideSupport { u: uv, x: e });
    }
    if !(pdf.is_finite() && pdf > 0.0) {
        return Err(PropertyFailure::BadPdf { u: uv, pdf });
    }
    let evaluated = s.pdf_at(x);
    let tol = pdf_tolerance(s.precision());
    // A NaN `evaluated` fails: `close` is false for it.
    let close = (pdf - evaluated).abs() <= tol * pdf.abs().max(evaluated.abs());
    if !close {
        return Err(PropertyFailure::PdfMismatch {
            u: uv,
            returned: pdf,
            evaluated,
        });
    }
    if let Some(back) = s.invert(x) {
        let back = back.to_u();
        let d = (back - uv).abs();
        let tol = inverse_tolerance(s.precision());
        let close = d.x <= tol && d.y <= tol;
        if !close {
            return Err(PropertyFailure::InverseMismatch { u: uv, back });
        }
    }
    Ok(())
}

/// `∫ pdf` over the domain, from the cubature of the chi-square runner's fine cells at
/// `10⁶` samples (or the sum of the pmf): `Ok(integral)` within
/// `max(10⁻⁶, the cubature's error bound)` of 1.
pub fn check_normalization<S: Sampler + ?Sized>(s: &S) -> Result<f64, PropertyFailure> {
    let chart = s.chart();
    let layouts = chart.layouts(1_000_000);
    let (p, tol) = expected_probabilities(s, &chart, &layouts[0].1);
    let integral: f64 = p.iter().sum();
    let tolerance = tol.max(1e-6);
    if (integral - 1.0).abs() <= tolerance {
        Ok(integral)
    } else {
        Err(PropertyFailure::NotNormalized {
            integral,
            tolerance,
        })
    }
}

/// `E[1/pdf(X)] = μ(support)` over `samples` samples of `s` from `seed`, by a two-sided z test
/// at [`PROPERTY_ALPHA`]: `Ok(Some(p_value))`, or `Ok(None)` on the half-line (infinite
/// measure). A constant pdf gives a constant `1/pdf`, held to `10⁻⁹` relative.
pub fn check_inverse_pdf_mean<U: UniformInput, X: SamplePoint>(
    s: &UserSampler<U, X>,
    samples: u64,
    seed: u64,
) -> Result<Option<f64>, PropertyFailure> {
    let measure = s.domain().measure();
    if !measure.is_finite() {
        return Ok(None);
    }
    let mut rng = batch_rng(seed, 0);
    let mut values = Vec::with_capacity(samples as usize);
    for _ in 0..samples {
        let u = DVec2::new(uniform(&mut rng), uniform(&mut rng));
        let (_, pdf) = s.sample(U::from_u(u));
        values.push(1.0 / pdf);
    }
    let m = Moments::from_batch(&values);
    let (mean, std_error) = (m.mean(), m.std_error());
    let p_value = if std_error > 1e-9 * measure {
        2.0 * Normal::standard().sf(((mean - measure) / std_error).abs())
    } else if (mean - measure).abs() <= 1e-9 * measure {
        1.0
    } else {
        0.0
    };
    if p_value >= PROPERTY_ALPHA {
        Ok(Some(p_value))
    } else {
        Err(PropertyFailure::InversePdfMean {
            mean,
            std_error,
            measure,
            p_value,
        })
    }
}

/// Whether `domain` has a finite measure (every domain but the half-line).
pub fn has_finite_measure(domain: &Domain) -> bool {
    domain.measure().is_finite()
}
