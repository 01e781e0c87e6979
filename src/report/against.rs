//! A render against its reference ([`super::references`]): the per-block z test of
//! `mclab compare` ([`crate::harness::compare::compare`], 8 × 8 blocks, Šidák over the
//! blocks at family-wise `α = 0.01`, chosen before the run; a block holding a pixel whose
//! variance the render could not estimate — zero where the reference's is not, a rare-hit
//! pixel with no hit yet — is not tested, since its z would divide by a variance that is
//! missing, not small), the relative MSE, the image
//! means with their standard errors, named regions' means with theirs, the error map, and
//! the efficiency `1/(relMSE × time)`, and the render's checkpoints (the film after its
//! first timed passes, [`crate::tracer::passes`]) each against the same reference: the
//! measured ladder of relative MSE against time ([`Rung`]).
//!
//! The relative MSE `mean((t − r)²/(r² + 0.01))` counts the reference's own noise too
//! (its expectation is the test's variance plus the reference's plus the squared bias,
//! each divided by `r² + 0.01`); [`Against::reference_share`] is the reference's part, so a
//! reader sees how much of the number is the reference's.

use crate::experiment::evaluate::{Image, read_pfm, region_sums};
use crate::harness::compare::{Comparison, Options, Side, compare, rel_mse};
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
    /// The render's checkpoints against the reference, in order; the last is the render
    /// itself (its `rel_mse` the comparison's). Only the last for a render without
    /// checkpoints (one batch of samples, or a merged render).
    pub ladder: Vec<Rung>,
}

/// One checkpoint of a render against its reference: the film after its first passes,
/// a render at `spp` ([`crate::tracer::passes`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rung {
    /// Samples per pixel at the checkpoint.
    pub spp: u64,
    /// Seconds of the passes up to it.
    pub seconds: f64,
    /// The relative MSE against the reference there.
    pub rel_mse: f64,
    /// Its own part, `rel_mse − mean(v_r/(r² + 0.01))` (the reference's expected share
    /// taken off).
    pub own_rel_mse: f64,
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
        crate::output::interrupt::write(&folder.join(&rel), png)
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
    let ladder = ladder(&folder, stem, r, &rf.mean, exposure, ref_part, c.rel_mse)?;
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
        ladder,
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

/// The checkpoints of render `r` (files `folder/STEM.*`) against the reference means
/// `reference` (at `exposure`): the mean images of `STEM.checkpoints.pfm` (the checkpoints
/// before the last, stacked top to bottom) each with its `(spp, seconds)` from the row,
/// then the render itself with `final_rel_mse`. A render whose row lists one checkpoint
/// (or none) has only the last rung; a stack that does not match the row's checkpoints is
/// an error naming the file.
fn ladder(
    folder: &Path,
    stem: &str,
    r: &RenderRow,
    reference: &[f64],
    exposure: f64,
    ref_part: f64,
    final_rel_mse: f64,
) -> Result<Vec<Rung>, String> {
    let rung = |spp: u64, seconds: f64, rel_mse: f64| Rung {
        spp,
        seconds,
        rel_mse,
        own_rel_mse: rel_mse - ref_part,
    };
    let mut out = Vec::new();
    let before = r.checkpoints.len().saturating_sub(1);
    if before > 0 {
        let path = folder.join(format!("{stem}.checkpoints.pfm"));
        let stack = read_pfm(&path).map_err(|e| e.to_string())?;
        let n = reference.len();
        if stack.data.len() != before * n {
            return Err(format!(
                "{}: {} values, the row's {before} checkpoints need {}",
                path.display(),
                stack.data.len(),
                before * n
            ));
        }
        for (k, &(spp, seconds)) in r.checkpoints[..before].iter().enumerate() {
            // The scaling of `against`'s test side: in f32, then widened.
            let test: Vec<f64> = stack.data[k * n..(k + 1) * n]
                .iter()
                .map(|v| (v * exposure as f32) as f64)
                .collect();
            out.push(rung(spp, seconds, rel_mse(&test, reference)));
        }
    }
    let seconds = r
        .checkpoints
        .last()
        .map(|c| c.1)
        .or(r.seconds)
        .unwrap_or(f64::NAN);
    out.push(rung(r.spp, seconds, final_rel_mse));
    Ok(out)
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

    /// The ladder of a render with two checkpoints, by hand: reference 1 everywhere
    /// (pixel variance 0.001), the 16-spp checkpoint 1.5 and the 32-spp render 1.2, at
    /// exposure 2: relMSE `(2·0.5)²/(2² + 0.01)` and `(2·0.2)²/(2² + 0.01)`, the
    /// reference's part `4·0.001/(2² + 0.01)` off each. A stack that does not hold the
    /// row's checkpoints (one image short) is an error, not a shorter ladder.
    #[test]
    fn the_ladder_compares_each_checkpoint_with_the_reference() {
        use crate::report::references::Wanted;
        use crate::tracer::image_io::pfm_bytes;
        let dir = std::env::temp_dir().join(format!("mclab-ladder-{}", std::process::id()));
        let renders = dir.join("exp/renders");
        std::fs::create_dir_all(&renders).unwrap();
        let img = |v: f64, h: u32| pfm_bytes(4, h, &vec![v; 16 * h as usize / 4]);
        std::fs::write(renders.join("c.pfm"), img(1.2, 4)).unwrap();
        std::fs::write(renders.join("c.variance.pfm"), img(0.01, 4)).unwrap();
        std::fs::write(renders.join("c.checkpoints.pfm"), img(1.5, 4)).unwrap();
        let image = |v: f32| Image {
            width: 4,
            height: 4,
            data: vec![v; 16],
        };
        let reference = Reference {
            wanted: Wanted {
                scene: "s".into(),
                params: Vec::new(),
                integrator: "mis".into(),
                spp: 512,
                seed: 1,
            },
            key: "k".into(),
            image: "k.png".into(),
            mean: image(1.0),
            variance: image(0.001),
            seconds: None,
            cached: false,
        };
        let row = RenderRow {
            integrator: "bsdf".into(),
            spp: 32,
            image: "renders/c.png".into(),
            seconds: Some(0.25),
            checkpoints: vec![(16, 0.1), (32, 0.2)],
            ..RenderRow::default()
        };
        let a = against(&dir, "exp", &row, &reference, &[], 2.0).unwrap();
        let d = 4.0 + crate::harness::compare::REL_MSE_EPSILON;
        let part = 4.0 * (0.001f32 as f64) / d;
        let at = |t: f32| {
            let e = (t * 2.0) as f64 - 2.0;
            e * e / d
        };
        assert_eq!(a.ladder.len(), 2);
        assert_eq!((a.ladder[0].spp, a.ladder[0].seconds), (16, 0.1));
        assert_eq!((a.ladder[1].spp, a.ladder[1].seconds), (32, 0.2));
        assert!((a.ladder[0].rel_mse - at(1.5)).abs() < 1e-12 * at(1.5));
        assert_eq!(a.ladder[1].rel_mse, a.comparison.rel_mse);
        assert!((a.ladder[1].rel_mse - at(1.2)).abs() < 1e-12 * at(1.2));
        for k in &a.ladder {
            assert!((k.rel_mse - k.own_rel_mse - part).abs() < 1e-12);
        }
        let three = RenderRow {
            checkpoints: vec![(8, 0.05), (16, 0.1), (32, 0.2)],
            ..row.clone()
        };
        let e = against(&dir, "exp", &three, &reference, &[], 2.0).unwrap_err();
        assert!(e.contains("c.checkpoints.pfm"), "{e}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
