//! The chi-square engine on hand-made samplers (not the project's warps): correct samplers
//! pass, wrong ones are rejected, the two classic Mitsuba failures done right, pooling,
//! outright failures, and calibration over many seeds.
//!
//! Every seed is fixed and named; every α is fixed here, before any run.

use glam::DVec2;
use mclab::points::stream::{batch_rng, uniform};
use mclab::stats::chi2::{
    Chi2Failure, Chi2Options, Layout, cell_probabilities, chi2_test, chi2_test_with_sum_tolerance,
    pool_cells,
};
use mclab::stats::ks::ks_uniform;
use mclab::stats::quadrature::{Tolerance, integrate_2d};
use mclab::stats::sidak::binomial_band;
use rand_xoshiro::Xoshiro256PlusPlus;
use statrs::distribution::{ChiSquared, ContinuousCDF};
use std::f64::consts::PI;

const SEED_SQUARE: u64 = 0x5eed_0001;
const SEED_SQRT: u64 = 0x5eed_0002;
const SEED_DISK: u64 = 0x5eed_0003;
const SEED_LOBE: u64 = 0x5eed_0004;
const SEED_POOL: u64 = 0x5eed_0005;
const SEED_CALIBRATION: u64 = 0x5eed_0006;

/// α for single tests, fixed before the run.
const ALPHA: f64 = 0.01;

/// Per-cell tolerance for cell probabilities.
const TOL: Tolerance = Tolerance {
    abs: 1e-13,
    rel: 1e-10,
    max_evals: 100_000,
};

fn options(alpha: f64) -> Chi2Options {
    Chi2Options {
        alpha,
        min_expected: 5.0,
    }
}

/// `n` samples of `draw`, from batch 0 of `seed`.
fn samples(
    seed: u64,
    n: usize,
    mut draw: impl FnMut(&mut Xoshiro256PlusPlus) -> DVec2,
) -> Vec<DVec2> {
    let mut rng = batch_rng(seed, 0);
    (0..n).map(|_| draw(&mut rng)).collect()
}

fn uniform_disk_by_rejection(rng: &mut Xoshiro256PlusPlus) -> DVec2 {
    loop {
        let p = DVec2::new(2.0 * uniform(rng) - 1.0, 2.0 * uniform(rng) - 1.0);
        if p.length_squared() < 1.0 {
            return p;
        }
    }
}

fn disk_density(p: DVec2) -> f64 {
    if p.length_squared() < 1.0 {
        1.0 / PI
    } else {
        0.0
    }
}

fn sqrt_u(rng: &mut Xoshiro256PlusPlus) -> DVec2 {
    DVec2::new(uniform(rng).sqrt(), 0.0)
}

#[test]
fn uniform_square_passes() {
    let layout = Layout::uniform_2d(DVec2::ZERO, DVec2::ONE, 16, 16);
    let cp = cell_probabilities(&layout, &|_| 1.0, TOL);
    assert!(cp.all_converged);
    let x = samples(SEED_SQUARE, 100_000, |r| DVec2::new(uniform(r), uniform(r)));
    let report = chi2_test(&layout, &x, &cp.p, &options(ALPHA));
    eprintln!("uniform square: {}", report.summary_line());
    assert!(report.passed && report.dof == 255);
}

#[test]
fn sqrt_u_passes_against_2x() {
    let layout = Layout::uniform_1d(0.0, 1.0, 32);
    let cp = cell_probabilities(&layout, &|x: DVec2| 2.0 * x.x, TOL);
    let x = samples(SEED_SQRT, 100_000, sqrt_u);
    let report = chi2_test(&layout, &x, &cp.p, &options(ALPHA));
    eprintln!("sqrt(u) vs 2x: {}", report.summary_line());
    assert!(report.passed);
}

/// `x = u` declared as density `2x` on 32 cells: the mismatch is of order one per sample
/// (`λ/N = Σ(p₁ − p₀)²/p₀ = 1.71` on this grid). Measured with this seed: passes at
/// `N = 25` (p = 0.032) and `50` (p = 0.019), rejected at `100` (p = 2e-9) and `200`
/// (p = 3e-25); asserted at 200.
#[test]
fn u_declared_as_2x_is_rejected() {
    let layout = Layout::uniform_1d(0.0, 1.0, 32);
    let cp = cell_probabilities(&layout, &|x: DVec2| 2.0 * x.x, TOL);
    let x = samples(SEED_SQRT, 200, |r| DVec2::new(uniform(r), 0.0));
    let report = chi2_test(&layout, &x, &cp.p, &options(ALPHA));
    eprintln!("u vs 2x at N = 200: {}", report.summary_line());
    assert!(!report.passed && report.failure.is_none());
}

#[test]
fn uniform_disk_by_rejection_passes() {
    let layout = Layout::uniform_2d(DVec2::splat(-1.0), DVec2::ONE, 32, 32);
    let cp = cell_probabilities(&layout, &disk_density, TOL);
    let x = samples(SEED_DISK, 1_000_000, uniform_disk_by_rejection);
    let report =
        chi2_test_with_sum_tolerance(&layout, &x, &cp.p, &options(ALPHA), cp.sum_tolerance());
    eprintln!(
        "uniform disk 32×32: {} (quadrature max error {:.2e}, converged {})",
        report.summary_line(),
        cp.max_error,
        cp.all_converged
    );
    assert!(report.passed, "{}", report.summary_line());
}

/// A disk density off by 1% (`(1 ± 0.01)/π` on the right/left half; still a density) against
/// the correct sampler, on an 8×8 grid (60 cells of non-zero probability): `λ = N·0.01² = 100`
/// at `N = 10⁶`. Measured with this seed: passes at `N = 10⁵` (p = 0.06) and `2.5·10⁵`
/// (p = 0.30), rejected at `5·10⁵` (p = 1.4e-3) and `10⁶` (p = 5e-12); asserted at 10⁶.
#[test]
fn disk_density_off_by_one_percent_is_rejected() {
    let layout = Layout::uniform_2d(DVec2::splat(-1.0), DVec2::ONE, 8, 8);
    let wrong = |p: DVec2| disk_density(p) * if p.x < 0.0 { 0.99 } else { 1.01 };
    let cp = cell_probabilities(&layout, &wrong, TOL);
    let x = samples(SEED_DISK, 1_000_000, uniform_disk_by_rejection);
    let report =
        chi2_test_with_sum_tolerance(&layout, &x, &cp.p, &options(ALPHA), cp.sum_tolerance());
    eprintln!("disk density off by 1%, N = 1e6: {}", report.summary_line());
    assert!(!report.passed && report.failure.is_none());
}

/// Cell probabilities by a fixed 4×4 Gauss–Legendre product rule per cell, renormalised to
/// sum to one: what a harness without adaptive quadrature does.
fn fixed_rule_probabilities(layout: &Layout, density: impl Fn(DVec2) -> f64) -> Vec<f64> {
    let Layout::TwoD { x_edges, y_edges } = layout else {
        unreachable!()
    };
    let a = (3.0 / 7.0 - 2.0 / 7.0 * (6.0f64 / 5.0).sqrt()).sqrt();
    let b = (3.0 / 7.0 + 2.0 / 7.0 * (6.0f64 / 5.0).sqrt()).sqrt();
    let wa = (18.0 + 30f64.sqrt()) / 36.0;
    let wb = (18.0 - 30f64.sqrt()) / 36.0;
    let nodes = [(-b, wb), (-a, wa), (a, wa), (b, wb)];
    let mut p = Vec::new();
    for j in 0..y_edges.len() - 1 {
        for i in 0..x_edges.len() - 1 {
            let (cx, hx) = (
                0.5 * (x_edges[i] + x_edges[i + 1]),
                0.5 * (x_edges[i + 1] - x_edges[i]),
            );
            let (cy, hy) = (
                0.5 * (y_edges[j] + y_edges[j + 1]),
                0.5 * (y_edges[j + 1] - y_edges[j]),
            );
            let mut s = 0.0;
            for &(u, wu) in &nodes {
                for &(v, wv) in &nodes {
                    s += wu * wv * density(DVec2::new(cx + hx * u, cy + hy * v));
                }
            }
            p.push(s * hx * hy);
        }
    }
    let total: f64 = p.iter().sum();
    p.iter().map(|x| x / total).collect()
}

/// Mitsuba failure (1): a correct uniform disk on a square grid whose support edge falls
/// inside cells. With exact (adaptive) cell probabilities it passes; with a fixed 16-point
/// rule per cell the edge cells' probabilities are wrong by a fraction of a cell and the same
/// samples are rejected (or hit a cell the rule thinks empty).
#[test]
fn disk_edge_inside_cells_needs_adaptive_quadrature() {
    let layout = Layout::uniform_2d(DVec2::splat(-1.0), DVec2::ONE, 32, 32);
    let x = samples(SEED_DISK, 1_000_000, uniform_disk_by_rejection);
    let adaptive = cell_probabilities(&layout, &disk_density, TOL);
    let fixed = fixed_rule_probabilities(&layout, disk_density);
    let good = chi2_test_with_sum_tolerance(
        &layout,
        &x,
        &adaptive.p,
        &options(ALPHA),
        adaptive.sum_tolerance(),
    );
    let bad = chi2_test(&layout, &x, &fixed, &options(ALPHA));
    eprintln!("disk, adaptive: {}", good.summary_line());
    eprintln!("disk, fixed 4×4 Gauss: {}", bad.summary_line());
    assert!(good.passed);
    assert!(!bad.passed);
}

/// `P(X > x)` for a noncentral `χ²(k, λ)`: the Poisson(λ/2) mixture of central `χ²(k + 2j)`.
fn noncentral_chi2_sf(k: u64, lambda: f64, x: f64) -> f64 {
    let mut weight = (-0.5 * lambda).exp();
    let mut s = 0.0;
    for j in 0..400u64 {
        if j > 0 {
            weight *= 0.5 * lambda / j as f64;
        }
        s += weight * ChiSquared::new((k + 2 * j) as f64).unwrap().sf(x);
    }
    s
}

/// Power of a `dof`-degree test at level α against noncentrality `λ`.
fn power(dof: u64, lambda: f64, alpha: f64) -> f64 {
    let critical = ChiSquared::new(dof as f64)
        .unwrap()
        .inverse_cdf(1.0 - alpha);
    noncentral_chi2_sf(dof, lambda, critical)
}

/// Mitsuba failure (2): a cosine-power lobe with exponent `n = 1.01` tested against `n = 1`,
/// in the chart `(φ, cos θ)` on `[0, 2π) × [0, 1]` with density `(n+1)/(2π)·cⁿ`.
///
/// The noncentrality of Pearson's statistic is `λ = N·Σ (p₁ − p₀)²/p₀`, which for a fine
/// enough binning of `cos θ` tends to `N·δ²·I(n)` with the Fisher information
/// `I(n) = Var(∂ₙ ln((n+1)cⁿ)) = Var(ln c) = 1/(n+1)²`: `λ ≈ N·δ²/(n+1)² = 25` at
/// `N = 10⁶`, `δ = 0.01`. The azimuth carries no information, so a 64×64 grid spends
/// about 4000 degrees of freedom on the same `λ`: its statistic moves by 25 against a
/// standard deviation of `√(2·4000) ≈ 90`, and the test has almost no power (≈ 2% at
/// `α = 0.01`, computed below). The marginal in `cos θ` on 16 cells keeps `λ = 24.5`
/// with 15 dof: power ≈ 0.78 at `α = 0.01`, `N = 10⁶` — so at `N = 10⁶` the marginal is
/// *likely*, not certain, to reject. Measured with this seed at `N = 10⁶`: the fine grid
/// passes (p = 0.44) and the marginal gives p = 0.017, one of the ≈ 22% misses. The
/// assertion for the marginal is therefore made at `N = 4·10⁶` (`λ ≈ 98`, power > 0.9999),
/// where the fine grid's power is still ≈ 0.11.
#[test]
fn cosine_power_1_01_needs_the_marginal() {
    let n_true = 1.01;
    let density = |p: DVec2| (1.0 + 1.0) / (2.0 * PI) * p.y;
    let x = samples(SEED_LOBE, 4_000_000, |r| {
        let c = (uniform(r).ln() / (n_true + 1.0)).exp();
        DVec2::new(2.0 * PI * uniform(r), c)
    });
    let x_1m = &x[..1_000_000];
    let fine = Layout::uniform_2d(DVec2::ZERO, DVec2::new(2.0 * PI, 1.0), 64, 64);
    let coarse = Layout::uniform_2d(DVec2::ZERO, DVec2::new(2.0 * PI, 1.0), 1, 16);
    let p_fine = cell_probabilities(&fine, &density, TOL);
    let p_coarse = cell_probabilities(&coarse, &density, TOL);
    let r_fine = chi2_test(&fine, x_1m, &p_fine.p, &options(ALPHA));
    let r_coarse = chi2_test(&coarse, x_1m, &p_coarse.p, &options(ALPHA));
    let r_coarse_4m = chi2_test(&coarse, &x, &p_coarse.p, &options(ALPHA));
    // Noncentralities per sample, from exact cell probabilities under n = 1.01.
    let true_coarse: Vec<f64> = (0..16)
        .map(|j| {
            let (a, b) = (j as f64 / 16.0, (j + 1) as f64 / 16.0);
            b.powf(n_true + 1.0) - a.powf(n_true + 1.0)
        })
        .collect();
    let lambda_coarse: f64 = 1e6
        * true_coarse
            .iter()
            .zip(&p_coarse.p)
            .map(|(p1, p0)| (p1 - p0).powi(2) / p0)
            .sum::<f64>();
    let power_coarse = power(15, lambda_coarse, ALPHA);
    let power_coarse_4m = power(15, 4.0 * lambda_coarse, ALPHA);
    let power_fine = power(r_fine.dof, lambda_coarse, ALPHA);
    let power_fine_4m = power(r_fine.dof, 4.0 * lambda_coarse, ALPHA);
    eprintln!(
        "cos^1.01 vs cos^1, 64×64, N = 1e6: {} (power {power_fine:.3})",
        r_fine.summary_line()
    );
    eprintln!(
        "cos^1.01 vs cos^1, 1×16, N = 1e6: {} (λ = {lambda_coarse:.2}, power {power_coarse:.3})",
        r_coarse.summary_line()
    );
    eprintln!(
        "cos^1.01 vs cos^1, 1×16, N = 4e6: {} (power {power_coarse_4m:.6}; fine grid's {power_fine_4m:.3})",
        r_coarse_4m.summary_line()
    );
    // The argument, computed: λ ≈ 25, the fine grid powerless, the marginal likely to reject.
    assert!(
        (20.0..=26.0).contains(&lambda_coarse),
        "λ = {lambda_coarse}"
    );
    assert!(power_fine < 0.05 && power_coarse > 0.6 && power_coarse_4m > 0.9999);
    // The outcomes.
    assert!(r_fine.passed, "the fine grid lacks the power");
    assert!(r_coarse.p_value < r_fine.p_value);
    assert!(
        !r_coarse_4m.passed && r_coarse_4m.failure.is_none(),
        "the marginal rejects"
    );
}

/// Many near-zero cells: 5 heavy categories and 45 of probability 10⁻⁴ each. At `N = 1000`
/// the 45 light cells expect 0.1 each: they form pools of 5 (50 cells would be needed for
/// the 10th … ) and the leftover is merged, never dropped.
#[test]
fn pooling_merges_the_leftover() {
    let mut p = vec![1e-4; 50];
    for pi in p.iter_mut().take(5) {
        *pi = (1.0 - 45.0 * 1e-4) / 5.0;
    }
    let layout = Layout::Discrete { n: 50 };
    let cdf: Vec<f64> = p
        .iter()
        .scan(0.0, |s, &x| {
            *s += x;
            Some(*s)
        })
        .collect();
    let x = samples(SEED_POOL, 1000, |r| {
        let u = uniform(r);
        DVec2::new(cdf.iter().position(|&c| u < c).unwrap_or(49) as f64, 0.0)
    });
    let report = chi2_test(&layout, &x, &p, &options(ALPHA));
    eprintln!("pooling: {}", report.summary_line());
    // 45 cells × 0.1 = 4.5 < 5: no pool closes; the leftover joins the smallest regular cell.
    assert_eq!(report.pooled_cells, 5);
    assert!(report.passed);
    let pools = pool_cells(&report.observed, &report.expected, 5.0);
    let total: f64 = pools.iter().map(|p| p.1).sum();
    assert!((total - 1000.0).abs() < 1e-9, "{total}");
    assert_eq!(pools.iter().map(|p| p.0).sum::<f64>(), 1000.0);

    // With N = 2000 the light cells expect 0.2: 25 of them close a pool of exactly 5, the
    // other 20 (4.0) are a leftover merged into that pool.
    let expected: Vec<f64> = p.iter().map(|pi| 2000.0 * pi).collect();
    let observed = vec![0.0; 50];
    let pools = pool_cells(&observed, &expected, 5.0);
    assert_eq!(pools.len(), 6);
    assert!((pools[5].1 - 9.0).abs() < 1e-9, "{:?}", pools[5]);
    assert!((pools.iter().map(|p| p.1).sum::<f64>() - 2000.0).abs() < 1e-9);
}

#[test]
fn outright_failures() {
    let layout = Layout::uniform_1d(0.0, 1.0, 4);
    let p = [0.0, 0.25, 0.25, 0.5];
    let ok = [DVec2::new(0.3, 0.0); 100];
    let mut x = ok.to_vec();
    x[7] = DVec2::new(0.1, 0.0);
    let r = chi2_test(&layout, &x, &p, &options(ALPHA));
    assert_eq!(
        r.failure,
        Some(Chi2Failure::ZeroProbability {
            cell: 0,
            observed: 1
        })
    );
    assert!(!r.passed);
    x[7] = DVec2::new(f64::NAN, 0.0);
    let r = chi2_test(&layout, &x, &p, &options(ALPHA));
    assert_eq!(r.failure, Some(Chi2Failure::NonFinite { index: 7 }));
    x[7] = DVec2::new(1.5, 0.0);
    let r = chi2_test(&layout, &x, &p, &options(ALPHA));
    assert!(matches!(
        r.failure,
        Some(Chi2Failure::OutsideDomain { index: 7, .. })
    ));
    let r = chi2_test(&layout, &ok, &[0.0, 0.25, 0.25, 0.6], &options(ALPHA));
    assert!(matches!(
        r.failure,
        Some(Chi2Failure::ProbabilitiesDoNotSumToOne { .. })
    ));
    let r = chi2_test(&layout, &ok[..3], &[0.25; 4], &options(ALPHA));
    assert_eq!(r.failure, Some(Chi2Failure::TooFewCells));
    let r = chi2_test(&layout, &ok, &[0.5; 2], &options(ALPHA));
    assert!(matches!(
        r.failure,
        Some(Chi2Failure::WrongProbabilityCount { .. })
    ));
    // 2D: a sample in y outside the chart; a discrete index that is not an integer.
    let l2 = Layout::uniform_2d(DVec2::ZERO, DVec2::ONE, 2, 2);
    let r = chi2_test(&l2, &[DVec2::new(0.5, -0.1)], &[0.25; 4], &options(ALPHA));
    assert!(matches!(
        r.failure,
        Some(Chi2Failure::OutsideDomain { index: 0, .. })
    ));
    let r = chi2_test(
        &Layout::Discrete { n: 2 },
        &[DVec2::new(0.5, 0.0)],
        &[0.5; 2],
        &options(ALPHA),
    );
    assert!(matches!(r.failure, Some(Chi2Failure::OutsideDomain { .. })));
}

/// Calibration: over 200 fixed seeds, `x = √u` against `2x` on 20 cells with 2000 samples
/// each. The p-values must look uniform (KS p > 0.001) and the rejections at α = 0.05 must
/// lie in the 99.9% binomial band.
#[test]
fn calibration_over_200_seeds() {
    const CAL_ALPHA: f64 = 0.05;
    let layout = Layout::uniform_1d(0.0, 1.0, 20);
    let cp = cell_probabilities(&layout, &|x: DVec2| 2.0 * x.x, TOL);
    let p_values: Vec<f64> = (0..200u64)
        .map(|k| {
            let mut rng = batch_rng(SEED_CALIBRATION, k);
            let x: Vec<DVec2> = (0..2000).map(|_| sqrt_u(&mut rng)).collect();
            chi2_test(&layout, &x, &cp.p, &options(CAL_ALPHA)).p_value
        })
        .collect();
    let rejections = p_values.iter().filter(|&&p| p < CAL_ALPHA).count() as u64;
    let ks = ks_uniform(&p_values);
    let (lo, hi) = binomial_band(200, CAL_ALPHA, 0.999);
    eprintln!(
        "calibration: {rejections} rejections in [{lo}, {hi}], KS D = {:.4}, p = {:.4}",
        ks.statistic, ks.p_value
    );
    assert!(ks.p_value > 0.001);
    assert!((lo..=hi).contains(&rejections));
}

/// Half-plane `x + √2·y < 1/√3` in `[0, 1]²` (a line at an irrational offset and slope):
/// area `c²/(2√2)` with `c = 1/√3` (the triangle under the line).
#[test]
fn half_plane_indicator() {
    let c = 1.0 / 3f64.sqrt();
    let s2 = 2f64.sqrt();
    let exact = c * c / (2.0 * s2);
    let tol = Tolerance {
        abs: 1e-12,
        rel: 0.0,
        max_evals: 2_000_000,
    };
    let q = integrate_2d(
        |p| if p.x + s2 * p.y < c { 1.0 } else { 0.0 },
        DVec2::ZERO,
        DVec2::ONE,
        tol,
    );
    let rel = ((q.value - exact) / exact).abs();
    eprintln!(
        "half-plane: rel error {rel:.2e}, estimate {:.2e}, evals {}",
        q.error, q.evals
    );
    assert!(rel < 1e-7, "{rel}");
}

/// A distribution on one category (an alias table with a single non-zero weight): nothing
/// to test, so it passes (`X² = 0`, dof 0, p = 1) — and one sample in a category of
/// probability zero still fails it (rule 4), as does a sampler that puts everything in
/// the wrong category.
#[test]
fn one_live_category_passes_and_its_neighbours_fail() {
    let layout = Layout::Discrete { n: 4 };
    let p = [0.0, 1.0, 0.0, 0.0];
    let at = |i: f64| DVec2::new(i, 0.0);
    let right = vec![at(1.0); 1000];
    let r = chi2_test(&layout, &right, &p, &options(ALPHA));
    assert!(
        r.passed && r.dof == 0 && r.p_value == 1.0,
        "{}",
        r.summary_line()
    );
    let mut one_off = right.clone();
    one_off[500] = at(2.0);
    let r = chi2_test(&layout, &one_off, &p, &options(ALPHA));
    assert!(!r.passed, "{}", r.summary_line());
    let wrong = vec![at(0.0); 1000];
    assert!(!chi2_test(&layout, &wrong, &p, &options(ALPHA)).passed);
}
