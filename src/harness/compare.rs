//! Is a render the same as a reference? Block by block, a z test of the difference of the
//! two images' expected values, Šidák-corrected over the blocks at family-wise level `α`:
//! [`compare`].
//!
//! # Model
//!
//! Each side is an image of pixel estimates with a variance per pixel (the variance of the
//! pixel's *mean*, as mclab's `FILE.variance.exr` holds: sample variance / spp), from a
//! variance image, from the spread of several independent renders ([`Side::from_replicates`]),
//! or none (an exact image, [`Side::exact`]). Pixels are independent estimates (mclab
//! renders each pixel from its own stream; a denoised image, or one whose pixels share
//! samples, breaks this and makes the test reject too often). Storage rounding of a float
//! image is counted as independent uniform noise of one spacing (`(spacing·|v|)²/12`), so
//! an exact reference stored in half floats is not "different" from its own rounding.
//!
//! For a block `B` of `n` pixels, the block means `t̄_B`, `r̄_B` have variances
//! `Σ_B vᵢ / n²` (independent pixels), and
//! `z_B = (t̄_B − r̄_B) / √(Var t̄_B + Var r̄_B)`.
//! Under `H₀` (equal expected values in the block) `z_B` is standard normal when both
//! variances come from variance images (taken as estimated from many samples per pixel),
//! and Student-t when a side's variance comes from `k` replicates (`k − 1` degrees of freedom
//! per pixel, combined over the block by Welch–Satterthwaite[^welch]). Each block has a
//! two-sided p-value `p_B`; the images are `same` iff no block has `p_B` below Šidák's
//! per-block level `1 − (1 − α)^(1/blocks)`[^sidak], and the family-wise p-value is
//! `1 − (1 − min_B p_B)^blocks`.
//!
//! [^welch]: B. L. Welch (1947), "The generalization of 'Student's' problem when several
//!     different population variances are involved", Biometrika 34(1/2), 28–35.
//! [^sidak]: Z. Šidák (1967), "Rectangular confidence regions for the means of multivariate
//!     normal distributions", J. Amer. Statist. Assoc. 62(318).

use super::images::Plane;
use crate::error::ParamError;
use crate::stats::mean_test::two_sided_p;
use crate::stats::sidak::sidak_alpha;
use serde::Serialize;
use statrs::distribution::{ContinuousCDF, StudentsT};

/// The default family-wise level: `α = 0.01`.
pub const ALPHA: f64 = 0.01;

/// The default block edge: 8 pixels (blocks of 8 × 8).
pub const BLOCK: usize = 8;

/// The `ε` of the relative MSE, `mean((t − r)²/(r² + ε))` (Rousselle, Knaus and Zwicker
/// 2011, "Adaptive sampling and reconstruction using greedy error minimization", ACM TOG
/// 30(6)): keeps dark pixels from dominating.
pub const REL_MSE_EPSILON: f64 = 0.01;

/// The relative MSE `mean((t − r)²/(r² + ε))` of pixel estimates `test` against
/// `reference` (equal lengths; [`REL_MSE_EPSILON`]); `0` for empty images.
pub fn rel_mse(test: &[f64], reference: &[f64]) -> f64 {
    debug_assert_eq!(test.len(), reference.len());
    test.iter()
        .zip(reference)
        .map(|(t, r)| (t - r).powi(2) / (r * r + REL_MSE_EPSILON))
        .sum::<f64>()
        / test.len().max(1) as f64
}

/// Degrees of freedom above which Student's t is taken as normal.
const NORMAL_DOF: f64 = 1e6;

/// One side of a comparison: pixel estimates and the variance of each.
#[derive(Debug, Clone, PartialEq)]
pub struct Side {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// Pixel estimates, row-major, top row first.
    pub mean: Vec<f64>,
    /// The variance of each pixel estimate (storage rounding included).
    pub variance: Vec<f64>,
    /// Degrees of freedom of each pixel's variance estimate: `k − 1` for `k` replicates,
    /// infinite for a variance image or an exact image.
    pub dof: f64,
}

/// The variance that storage rounding adds to a stored value `v`: a uniform error over one
/// spacing, `(spacing·|v|)²/12`.
fn rounding(v: f64, spacing: f64) -> f64 {
    let s = spacing * v.abs();
    s * s / 12.0
}

fn check_finite(name: &str, p: &Plane) -> Result<(), ParamError> {
    match p.data.iter().position(|v| !v.is_finite()) {
        Some(i) => Err(ParamError::new(
            name,
            "an image of finite pixel values",
            format!(
                "{} at pixel ({}, {})",
                crate::error::fmt_number(p.data[i]),
                i % p.width,
                i / p.width
            ),
        )),
        None => Ok(()),
    }
}

fn check_size(name: &str, p: &Plane, w: usize, h: usize, of: &str) -> Result<(), ParamError> {
    if (p.width, p.height) == (w, h) {
        Ok(())
    } else {
        Err(ParamError::new(
            name,
            format!("the size of {of}, {w} x {h}"),
            format!("{} x {}", p.width, p.height),
        ))
    }
}

impl Side {
    /// An exact image (no noise but its storage rounding); `name` names it in errors.
    pub fn exact(name: &str, mean: Plane) -> Result<Side, ParamError> {
        check_finite(name, &mean)?;
        let variance = mean
            .data
            .iter()
            .map(|&v| rounding(v, mean.spacing))
            .collect();
        Ok(Side {
            width: mean.width,
            height: mean.height,
            mean: mean.data,
            variance,
            dof: f64::INFINITY,
        })
    }

    /// An image with its variance image (the variance of each pixel's mean).
    ///
    /// # Errors
    ///
    /// Sizes that differ, a non-finite pixel, or a variance that is negative or not finite
    /// (named by `variance_name` and the pixel).
    pub fn with_variance(
        name: &str,
        mean: Plane,
        variance_name: &str,
        variance: Plane,
    ) -> Result<Side, ParamError> {
        check_finite(name, &mean)?;
        check_size(variance_name, &variance, mean.width, mean.height, name)?;
        if let Some(i) = variance
            .data
            .iter()
            .position(|v| !(v.is_finite() && *v >= 0.0))
        {
            return Err(ParamError::new(
                variance_name,
                "a variance image of finite values >= 0",
                format!(
                    "{} at pixel ({}, {})",
                    crate::error::fmt_number(variance.data[i]),
                    i % variance.width,
                    i / variance.width
                ),
            ));
        }
        let v = variance
            .data
            .iter()
            .zip(&mean.data)
            .map(|(&s, &m)| s + rounding(m, mean.spacing))
            .collect();
        Ok(Side {
            width: mean.width,
            height: mean.height,
            mean: mean.data,
            variance: v,
            dof: f64::INFINITY,
        })
    }

    /// `k ≥ 2` independent renders of one image: the pixel mean of the renders, and the
    /// variance of that mean `s²/k` (`s²` the renders' sample variance at the pixel, with
    /// `k − 1` degrees of freedom; storage rounding is part of the spread). `names` name
    /// the renders in errors.
    pub fn from_replicates(names: &[String], planes: Vec<Plane>) -> Result<Side, ParamError> {
        let k = planes.len();
        if k < 2 {
            return Err(ParamError::new(
                "replicates",
                "at least 2 independent renders",
                k,
            ));
        }
        let (w, h) = (planes[0].width, planes[0].height);
        for (i, p) in planes.iter().enumerate() {
            let name = names.get(i).map_or("replicate", String::as_str);
            check_finite(name, p)?;
            check_size(
                name,
                p,
                w,
                h,
                names.first().map_or("the first", String::as_str),
            )?;
        }
        let kf = k as f64;
        let mut mean = vec![0.0; w * h];
        let mut variance = vec![0.0; w * h];
        for i in 0..w * h {
            let m = planes.iter().map(|p| p.data[i]).sum::<f64>() / kf;
            let ss: f64 = planes.iter().map(|p| (p.data[i] - m).powi(2)).sum();
            mean[i] = m;
            variance[i] = ss / (kf - 1.0) / kf;
        }
        Ok(Side {
            width: w,
            height: h,
            mean,
            variance,
            dof: kf - 1.0,
        })
    }

    /// The mean over all pixels and its standard error `√(Σ vᵢ)/N`.
    pub fn image_mean(&self) -> (f64, f64) {
        let n = self.mean.len() as f64;
        let sum: f64 = self.mean.iter().sum();
        let var: f64 = self.variance.iter().sum();
        (sum / n, var.sqrt() / n)
    }
}

/// The settings of a comparison.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    /// Family-wise level, in `(0, 1)` (default [`ALPHA`]).
    pub alpha: f64,
    /// Block edge in pixels, `≥ 1` (default [`BLOCK`]); blocks at the right and bottom edges
    /// are smaller when it does not divide the size.
    pub block: usize,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            alpha: ALPHA,
            block: BLOCK,
        }
    }
}

/// The block with the largest `|z|`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WorstBlock {
    /// Left column (inclusive).
    pub x0: usize,
    /// Top row (inclusive).
    pub y0: usize,
    /// Right column (exclusive).
    pub x1: usize,
    /// Bottom row (exclusive).
    pub y1: usize,
    /// Its z (`±f64::MAX` for a difference with zero variance).
    pub z: f64,
    /// Its two-sided p-value.
    pub p_value: f64,
}

/// The verdict of a comparison: the `compare --json` contract keys, then the settings, the
/// per-block level and the worst block. Every number is finite.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Comparison {
    /// Whether no block rejects equal expected values at the per-block Šidák level.
    pub same: bool,
    /// The family-wise p-value `1 − (1 − min_B p_B)^blocks`.
    pub p_value: f64,
    /// The family-wise level.
    pub alpha: f64,
    /// The number of blocks.
    pub blocks: usize,
    /// The blocks whose p-value is below the per-block level.
    pub rejected_blocks: usize,
    /// `mean((t − r)²/(r² + 0.01))` over pixels ([`REL_MSE_EPSILON`]).
    pub rel_mse: f64,
    /// The test image's mean over pixels.
    pub mean_test: f64,
    /// Its standard error.
    pub mean_test_std_error: f64,
    /// The reference image's mean over pixels.
    pub mean_reference: f64,
    /// Its standard error.
    pub mean_reference_std_error: f64,
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// The block edge.
    pub block: usize,
    /// Šidák's per-block level `1 − (1 − α)^(1/blocks)`.
    pub block_alpha: f64,
    /// The block with the largest `|z|`.
    pub worst_block: WorstBlock,
    /// Blocks across.
    #[serde(skip)]
    pub columns: usize,
    /// Blocks down.
    #[serde(skip)]
    pub rows: usize,
    /// Each block's z, row-major (`±f64::MAX` for a difference with zero variance).
    #[serde(skip)]
    pub block_z: Vec<f64>,
    /// Each block's two-sided p-value, row-major.
    #[serde(skip)]
    pub block_p: Vec<f64>,
}

/// Compares `test` with `reference` (see the module's Model).
///
/// # Errors
///
/// Sizes that differ, a level outside `(0, 1)`, a block edge of `0`.
///
/// # Example
///
/// ```
/// use mclab::harness::compare::{compare, Options, Side};
/// use mclab::harness::images::Plane;
/// let flat = |v: f64| Plane::new(16, 16, vec![v; 256]).unwrap();
/// let noisy = |v: f64| Side::with_variance("t", flat(v), "t.var", flat(1e-4)).unwrap();
/// let reference = Side::exact("r", flat(1.0)).unwrap();
/// let c = compare(&noisy(1.0), &reference, Options::default()).unwrap();
/// assert!(c.same && c.blocks == 4 && c.rejected_blocks == 0);
/// // A 2% shift is 0.02 / (0.01 / 8) = 16 standard errors in every block.
/// let c = compare(&noisy(1.02), &reference, Options::default()).unwrap();
/// assert!(!c.same && c.rejected_blocks == 4 && c.p_value < 1e-10);
/// ```
pub fn compare(test: &Side, reference: &Side, options: Options) -> Result<Comparison, ParamError> {
    let alpha = crate::stats::mean_test::check_alpha("--alpha", options.alpha)?;
    let k = options.block;
    if k == 0 {
        return Err(ParamError::new("--block", "an integer >= 1", 0));
    }
    let (w, h) = (test.width, test.height);
    if (reference.width, reference.height) != (w, h) {
        return Err(ParamError::new(
            "REFERENCE",
            format!("the size of TEST, {w} x {h}"),
            format!("{} x {}", reference.width, reference.height),
        ));
    }
    let (columns, rows) = (w.div_ceil(k), h.div_ceil(k));
    let blocks = columns * rows;
    let mut block_z = Vec::with_capacity(blocks);
    let mut block_p = Vec::with_capacity(blocks);
    for by in 0..rows {
        for bx in 0..columns {
            let (x0, y0) = (bx * k, by * k);
            let (x1, y1) = ((x0 + k).min(w), (y0 + k).min(h));
            let n = ((x1 - x0) * (y1 - y0)) as f64;
            let (mut diff, mut var, mut ws) = (0.0, 0.0, 0.0);
            for y in y0..y1 {
                for i in y * w + x0..y * w + x1 {
                    diff += test.mean[i] - reference.mean[i];
                    var += test.variance[i] + reference.variance[i];
                    ws += test.variance[i].powi(2) / test.dof
                        + reference.variance[i].powi(2) / reference.dof;
                }
            }
            let (diff, var) = (diff / n, var / (n * n));
            let (z, p) = if var > 0.0 {
                let z = diff / var.sqrt();
                // Welch–Satterthwaite, with the 1/n² of each term cancelled.
                let dof = (var * n * n).powi(2) / ws;
                let p = if dof.is_finite() && dof < NORMAL_DOF {
                    let t = StudentsT::new(0.0, 1.0, dof.max(1.0)).expect("dof >= 1");
                    (2.0 * t.sf(z.abs())).clamp(0.0, 1.0)
                } else {
                    two_sided_p(z)
                };
                (z, p)
            } else if diff == 0.0 {
                (0.0, 1.0)
            } else {
                (f64::MAX.copysign(diff), 0.0)
            };
            block_z.push(if z.is_finite() {
                z
            } else {
                f64::MAX.copysign(z)
            });
            block_p.push(p);
        }
    }
    let block_alpha = sidak_alpha(alpha, blocks);
    let rejected_blocks = block_p.iter().filter(|&&p| p < block_alpha).count();
    let p_min = block_p.iter().copied().fold(1.0, f64::min);
    let p_value = (-((blocks as f64) * (-p_min).ln_1p()).exp_m1()).clamp(0.0, 1.0);
    let worst = (0..blocks)
        .max_by(|&a, &b| block_z[a].abs().total_cmp(&block_z[b].abs()))
        .unwrap_or(0);
    let (bx, by) = (worst % columns, worst / columns);
    let worst_block = WorstBlock {
        x0: bx * k,
        y0: by * k,
        x1: ((bx + 1) * k).min(w),
        y1: ((by + 1) * k).min(h),
        z: block_z[worst],
        p_value: block_p[worst],
    };
    let rel_mse = rel_mse(&test.mean, &reference.mean);
    let (mean_test, mean_test_std_error) = test.image_mean();
    let (mean_reference, mean_reference_std_error) = reference.image_mean();
    Ok(Comparison {
        same: rejected_blocks == 0,
        p_value,
        alpha,
        blocks,
        rejected_blocks,
        rel_mse: if rel_mse.is_finite() {
            rel_mse
        } else {
            f64::MAX
        },
        mean_test,
        mean_test_std_error,
        mean_reference,
        mean_reference_std_error,
        width: w,
        height: h,
        block: k,
        block_alpha,
        worst_block,
        columns,
        rows,
        block_z,
        block_p,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plane(w: usize, h: usize, f: impl Fn(usize) -> f64) -> Plane {
        Plane::new(w, h, (0..w * h).map(f).collect()).unwrap()
    }

    #[test]
    fn exact_sides_are_same_only_when_equal() {
        let a = Side::exact("a", plane(10, 6, |i| i as f64)).unwrap();
        let c = compare(&a, &a.clone(), Options::default()).unwrap();
        assert!(c.same && c.p_value == 1.0 && c.blocks == 2 && c.rel_mse == 0.0);
        assert_eq!((c.columns, c.rows), (2, 1));
        let b = Side::exact("b", plane(10, 6, |i| if i == 59 { 60.0 } else { i as f64 })).unwrap();
        let c = compare(&a, &b, Options::default()).unwrap();
        assert!(!c.same && c.rejected_blocks == 1 && c.p_value == 0.0);
        assert_eq!(
            (c.worst_block.x0, c.worst_block.x1, c.worst_block.y1),
            (8, 10, 6)
        );
        // Half-float rounding of an exact image is not a difference.
        let value = |i: usize| 1.0 + 0.0137 * i as f64;
        let exact = Side::exact("e", plane(10, 6, value)).unwrap();
        let mut half = plane(10, 6, |i| exr::prelude::f16::from_f64(value(i)).to_f64());
        assert_ne!(half.data, exact.mean);
        half.spacing = 1.0 / 1024.0;
        let c = compare(&Side::exact("h", half).unwrap(), &exact, Options::default()).unwrap();
        assert!(c.same, "{c:?}");
    }

    #[test]
    fn bad_input_is_a_typed_error() {
        let p = |v: f64| plane(4, 4, |_| v);
        assert!(Side::with_variance("t", p(1.0), "v", p(-1e-9)).is_err());
        assert!(Side::with_variance("t", p(1.0), "v", p(f64::NAN)).is_err());
        assert!(Side::with_variance("t", p(1.0), "v", plane(4, 3, |_| 0.0)).is_err());
        assert!(Side::exact("t", p(f64::INFINITY)).is_err());
        assert!(Side::from_replicates(&[], vec![p(1.0)]).is_err());
        let a = Side::exact("a", p(1.0)).unwrap();
        let b = Side::exact("b", plane(4, 5, |_| 1.0)).unwrap();
        let e = compare(&a, &b, Options::default()).unwrap_err();
        assert_eq!(
            e.to_string(),
            "REFERENCE: must be the size of TEST, 4 x 4, got 4 x 5"
        );
        let bad = Options {
            block: 0,
            ..Options::default()
        };
        assert!(compare(&a, &a, bad).is_err());
        let bad = Options {
            alpha: 1.0,
            ..Options::default()
        };
        assert!(compare(&a, &a, bad).is_err());
    }

    #[test]
    fn replicates_give_mean_and_variance_of_the_mean() {
        let reps = vec![
            plane(2, 2, |_| 1.0),
            plane(2, 2, |_| 2.0),
            plane(2, 2, |_| 3.0),
        ];
        let s = Side::from_replicates(&[], reps).unwrap();
        assert_eq!(s.mean, [2.0; 4]);
        assert!((s.variance[0] - 1.0 / 3.0).abs() < 1e-15); // s² = 1, /k = 1/3
        assert_eq!(s.dof, 2.0);
    }
}
