//! A render against its reference ([`super::references`]): the per-block z test of
//! `mclab compare` ([`crate::harness::compare::compare`], 8 × 8 blocks, Šidák over the
//! blocks at family-wise `α = 0.01`, chosen before the run; a block holding a pixel whose
//! variance the render could not estimate — zero where the reference's is not, a rare-hit
//! pixel with no hit yet — is not tested, since its z would divide by a variance that is
//! missing, not small), the relative MSE, the image
//! means with their standard errors, named regions' means with theirs, the error map, and
//! the efficiency `1/(relMSE × time)`.
//!
//! The relative MSE `mean((t − r)²/(r² + 0.01))` counts the reference's own noise too
//! (its expectation is the test's variance plus the reference's plus the squared bias,
//! each divided by `r² + 0.01`); [`Against::reference_share`] is the reference's part, so a
//! reader sees how much of the number is the reference's.

use crate::experiment::evaluate::{Image, read_pfm, region_sums};
use crate::harness::compare::{Comparison, Options, Side, compare};
use crate::harness::compare_map::map_png;
use crate::harness::images::Plane;
use crate::report::references::Reference;
use crate::report::rows::RenderRow;
use std::path::Path;

/// The family-wise level of every comparison with a reference.
pub const ALPHA: f64 = 0.01;

/// A mean with its standard error.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeanSe {
    /// The mean.
    pub mean: f64,
    /// Its standard error.
    pub se: f64,
}

impl MeanSe {
    /// `z` of the difference `self − other` (independent renders).
    pub fn z_against(&self, other: &MeanSe) -> f64 {
        (self.mean - other.mean) / self.se.hypot(other.se)
    }

    /// `m ± s` with three significant digits.
    pub fn text(&self) -> String {
        format!(
            "{} ± {}",
            crate::plot::short_number(self.mean),
            crate::plot::short_number(self.se)
        )
    }
}

/// A named pixel rectangle's mean in the test and in the reference.
#[derive(Debug, Clone, PartialEq)]
pub struct RegionAgainst {
    /// The region's name.
    pub name: String,
    /// The test render's mean over it.
    pub test: MeanSe,
    /// The reference's mean over it.
    pub reference: MeanSe,
}

impl RegionAgainst {
    /// `(test − reference)/reference`.
    pub fn rel_difference(&self) -> f64 {
        self.test.mean / self.reference.mean - 1.0
    }

    /// `z` of the difference (`0` when both are exactly equal with no noise, as two
    /// images without light in the region are).
    pub fn z(&self) -> f64 {
        if self.test == self.reference {
            0.0
        } else {
            self.test.z_against(&self.reference)
        }
    }
}

/// One render against its reference.
#[derive(Debug, Clone, PartialEq)]
pub struct Against {
    /// The comparison (same or different, blocks rejected, relative MSE, means).
    pub comparison: Comparison,
    /// The test image's mean and standard error.
    pub test: MeanSe,
    /// The reference's.
    pub reference: MeanSe,
    /// `1/(relMSE × seconds)`, where both are positive.
    pub efficiency: Option<f64>,
    /// The part of the relative MSE that is the reference's own variance,
    /// `mean(v_r/(r² + 0.01))/relMSE`.
    pub reference_share: f64,
    /// The error map (test | reference | z), relative to the page.
    pub map: Option<String>,
    /// The regions asked for.
    pub regions: Vec<RegionAgainst>,
    /// Whether the reference is the direct-only one.
    pub direct_only: bool,
    /// The share of the pixels where the reference has a non-zero variance but the test
    /// has none: a test image with too few samples for its variance image (no hit in a
    /// pixel yet), on which the block test is not to be trusted. Pixels whose value is
    /// exactly constant (zero variance in both, such as an environment seen directly
    /// within one texel) do not count.
    pub unestimated: f64,
    /// Blocks holding a pixel without a variance estimate (the test's variance zero where
    /// the reference's is not): not tested.
    pub untested_blocks: usize,
    /// The tested blocks whose p-value is below the per-block Šidák level.
    pub rejected_tested: usize,
}

/// The largest [`Against::unestimated`] share at which the block test is trusted.
pub const MAX_UNESTIMATED: f64 = 0.1;

impl Against {
    /// Whether no tested block rejects (the images are the same as far as the block test
    /// can tell).
    pub fn same(&self) -> bool {
        self.rejected_tested == 0
    }

    /// Whether the block test can be trusted: every pixel where the reference varies has a
    /// variance estimate in the test image, but for at most [`MAX_UNESTIMATED`] of them.
    pub fn block_test_trusted(&self) -> bool {
        self.unestimated <= MAX_UNESTIMATED
    }
}

fn side(name: &str, mean: &Image, var: &Image) -> Result<Side, String> {
    let plane = |img: &Image| -> Result<Plane, String> {
        let mut p = Plane::new(
            img.width,
            img.height,
            img.data.iter().map(|&v| v as f64).collect(),
        )
        .map_err(|e| e.to_string())?;
        p.spacing = f32::EPSILON as f64;
        Ok(p)
    };
    Side::with_variance(name, plane(mean)?, &format!("{name}.variance"), plane(var)?)
        .map_err(|e| e.to_string())
}

/// The mean over the pixel rectangle `[x0, y0, x1, y1)` (clipped) and its standard error
/// `√(Σ vᵢ)/n` from the variance of each pixel's mean.
pub fn region_mean(mean: &Image, var: &Image, rect: [u32; 4]) -> Option<MeanSe> {
    let (m, v, n) = region_sums(mean, var, rect, 1.0);
    (n > 0).then(|| MeanSe {
        mean: m / n as f64,
        se: v.sqrt() / n as f64,
    })
}

/// Compares render `r` (its files in `dir/exp/`) with `reference`, writing the error map
/// beside the render (`renders/STEM.against.png`); `regions` are named pixel rectangles.
/// Both images are first multiplied by `exposure` (their variances by its square): the
/// block test does not change, the relative MSE is then that of the images at that
/// exposure (its `+ 0.01` is in displayed units).
pub fn against(
    dir: &Path,
    exp: &str,
    r: &RenderRow,
    reference: &Reference,
    regions: &[(String, [u32; 4])],
    exposure: f64,
) -> Result<Against, String> {
    let stem = r
        .image
        .strip_suffix(".png")
        .ok_or_else(|| format!("render image {} is not a PNG", r.image))?;
    let folder = dir.join(exp);
    let mean = read_pfm(&folder.join(format!("{stem}.pfm"))).map_err(|e| e.to_string())?;
    let var = read_pfm(&folder.join(format!("{stem}.variance.pfm"))).map_err(|e| e.to_string())?;
    let scaled = |img: &Image, k: f64| Image {
        width: img.width,
        height: img.height,
        data: img.data.iter().map(|v| v * k as f32).collect(),
    };
    let e2 = exposure * exposure;
    let t = side("test", &scaled(&mean, exposure), &scaled(&var, e2))?;
    let rf = side(
        "reference",
        &scaled(&reference.mean, exposure),
        &scaled(&reference.variance, e2),
    )?;
    let c = compare(
        &t,
        &rf,
        Options {
            alpha: ALPHA,
            ..Options::default()
        },
    )
    .map_err(|e| e.to_string())?;
    let map = map_png(&t, &rf, &c).ok().and_then(|png| {
        let rel = format!("{stem}.against.png");
        std::fs::write(folder.join(&rel), png)
            .ok()
            .map(|_| format!("{exp}/{rel}"))
    });
    let (tm, ts) = t.image_mean();
    let (rm, rs) = rf.image_mean();
    let (tm, ts, rm, rs) = (tm / exposure, ts / exposure, rm / exposure, rs / exposure);
    let ref_part: f64 = rf
        .mean
        .iter()
        .zip(&rf.variance)
        .map(|(m, v)| v / (m * m + crate::harness::compare::REL_MSE_EPSILON))
        .sum::<f64>()
        / rf.mean.len() as f64;
    let regions = regions
        .iter()
        .filter_map(|(name, rect)| {
            Some(RegionAgainst {
                name: name.clone(),
                test: region_mean(&mean, &var, *rect)?,
                reference: region_mean(&reference.mean, &reference.variance, *rect)?,
            })
        })
        .collect();
    let unestimated_at = |i: usize| var.data[i] == 0.0 && reference.variance.data[i] > 0.0;
    let k = c.block;
    let (mut untested_blocks, mut rejected_tested) = (0, 0);
    for b in 0..c.blocks {
        let (bx, by) = (b % c.columns, b / c.columns);
        let untested = (by * k..((by + 1) * k).min(c.height)).any(|y| {
            (bx * k..((bx + 1) * k).min(c.width)).any(|x| unestimated_at(y * c.width + x))
        });
        if untested {
            untested_blocks += 1;
        } else if c.block_p[b] < c.block_alpha {
            rejected_tested += 1;
        }
    }
    Ok(Against {
        untested_blocks,
        rejected_tested,
        efficiency: match r.seconds {
            Some(s) if s > 0.0 && c.rel_mse > 0.0 => Some(1.0 / (c.rel_mse * s)),
            _ => None,
        },
        reference_share: if c.rel_mse > 0.0 {
            ref_part / c.rel_mse
        } else {
            0.0
        },
        test: MeanSe { mean: tm, se: ts },
        reference: MeanSe { mean: rm, se: rs },
        unestimated: {
            let noisy: Vec<usize> = (0..rf.mean.len())
                .filter(|&i| reference.variance.data[i] > 0.0)
                .collect();
            let zero = noisy.iter().filter(|&&i| unestimated_at(i)).count();
            zero as f64 / noisy.len().max(1) as f64
        },
        comparison: c,
        map,
        regions,
        direct_only: reference.direct_only(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn region_means_carry_their_standard_errors() {
        let mean = Image {
            width: 2,
            height: 2,
            data: vec![1.0, 2.0, 3.0, 4.0],
        };
        let var = Image {
            width: 2,
            height: 2,
            data: vec![0.25; 4],
        };
        let m = region_mean(&mean, &var, [0, 0, 2, 1]).unwrap();
        assert_eq!(m.mean, 1.5);
        assert_eq!(m.se, 0.5f64.sqrt() / 2.0);
        assert!(region_mean(&mean, &var, [2, 2, 4, 4]).is_none());
        let a = MeanSe { mean: 1.0, se: 0.3 };
        let b = MeanSe { mean: 0.5, se: 0.4 };
        assert!((a.z_against(&b) - 1.0).abs() < 1e-15);
    }
}
