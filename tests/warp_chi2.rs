//! The chi-square verdict of every catalog warp, at its defaults and across its parameter
//! range including the extremes, as one family (Šidák over every test in it); Mitsuba's two
//! weaknesses done right (support edges inside cells; the marginal's power, recomputed);
//! and the catalog-level checks beside the chi-square: `∫pdf = 1` over each chart, the pdf
//! returned with a sample equals `pdf(sample)`, `invert(sample(u)) = u`, `E[1/pdf]` = the
//! measure of the support.
//!
//! Every seed is fixed and named; every α and tolerance is fixed here, before any run.

use glam::{DVec2, DVec3};
use mclab::catalog::warps::{self, DynWarp, WARPS};
use mclab::harness::warp_test::{FAMILY_ALPHA, expected_probabilities, tests_per_warp, warp_test};
use mclab::math::{Frame, ONE_MINUS_EPSILON};
use mclab::params::Params;
use mclab::points::stream::{batch_rng, uniform};
use mclab::stats::chart::{Chi2Chart, MARGINAL_CELLS};
use mclab::stats::chi2::Layout;
use mclab::stats::sidak::sidak_alpha;
use mclab::warp::cone::UniformCone;
use mclab::warp::disk::{UniformDiskConcentric, UniformDiskPolar};
use rayon::prelude::*;
use statrs::distribution::{ChiSquared, ContinuousCDF};
use std::collections::BTreeMap;
use std::f64::consts::PI;

/// Seed of the family; case `i` runs with seed `SEED + i`, so that cases sharing a chart
/// do not share their uniform stream (the Šidák correction assumes independent tests).
const SEED: u64 = 0x5eed_c412;

/// Samples per case of the family: 10⁶, the count at which the family must tell cos^1.01
/// from cos^1 (`trend_test_power_against_cos_1_01`).
const SAMPLES: u64 = 1_000_000;

/// Tests in the family: per 2D chart 3 chi-square binnings and 2 trend tests (one per axis
/// of more than two fine cells), per 1D chart 2 binnings and 1 trend, per discrete chart the
/// categories and, with more than two, a trend. Fixed before the run;
/// `family_of_every_warp` checks the count and derives α from it.
const FAMILY_TESTS: usize = 308;

/// One case: a label, the warp, and its `--param` values.
struct Case {
    label: String,
    params: BTreeMap<String, String>,
    warp: Box<dyn DynWarp>,
}

/// Catalog cases: `(warp, params)`, with `params` as `--param` strings.
const CATALOG_CASES: &[(&str, &[&str])] = &[
    ("uniform-disk-polar", &[]),
    ("uniform-disk-polar", &["radius=1e-6"]),
    ("uniform-disk-polar", &["radius=1e6"]),
    ("uniform-disk-concentric", &[]),
    ("uniform-disk-concentric", &["radius=1e-6"]),
    ("uniform-disk-concentric", &["radius=1e6"]),
    ("uniform-disk-area", &[]),
    (
        "uniform-disk-area",
        &["center=1000,-500,3", "normal=1,2,0.1", "radius=1e-6"],
    ),
    ("uniform-disk-area", &["normal=0,-1,1e-4", "radius=1e6"]),
    ("uniform-sphere", &[]),
    ("uniform-sphere-area", &[]),
    ("uniform-sphere-area", &["center=3,-2,1", "radius=1e-6"]),
    ("uniform-sphere-area", &["radius=1e6"]),
    ("uniform-hemisphere", &[]),
    ("cosine-hemisphere", &[]),
    ("cosine-hemisphere-inversion", &[]),
    ("cosine-power-lobe", &["exponent=0"]),
    ("cosine-power-lobe", &["exponent=1"]),
    ("cosine-power-lobe", &[]),
    ("cosine-power-lobe", &["exponent=100"]),
    ("cosine-power-lobe", &["exponent=10000"]),
    ("cosine-power-lobe", &["exponent=100", "axis=1,-2,0.3"]),
    ("uniform-cone", &["cos_theta_max=-1"]),
    ("uniform-cone", &["cos_theta_max=0"]),
    ("uniform-cone", &[]),
    ("uniform-cone", &["cos_theta_max=0.999999"]),
    ("uniform-cone", &["cos_theta_max=0.999999999999"]),
    ("uniform-triangle", &[]),
    (
        "uniform-triangle",
        &["vertices=1,2,3;1.000001,2,3;1,2.0000005,3.000001"],
    ),
    ("uniform-triangle", &["vertices=0,0,0;1e6,0,0;-3e5,1e6,1e3"]),
    ("uniform-rectangle", &[]),
    (
        "uniform-rectangle",
        &["center=1,2,3", "edge_u=1e-6,0,1e-6", "edge_v=0,3e-6,0"],
    ),
    (
        "uniform-rectangle",
        &["edge_u=1e6,1e6,0", "edge_v=0,1,1e-3"],
    ),
    ("sphere-solid-angle", &[]),
    ("sphere-solid-angle", &["center=0,0,1", "radius=1e-3"]),
    ("sphere-solid-angle", &["center=0,0,1", "radius=1e-6"]),
    ("sphere-solid-angle", &["center=3e5,-4e5,1e6", "radius=0.5"]),
    ("sphere-solid-angle", &["center=0,1,0", "radius=0.999"]),
    ("spherical-triangle", &[]),
    (
        "spherical-triangle",
        &["vertices=1,0,0.01;-0.5,0.866,0.01;-0.5,-0.866,0.01"],
    ),
    ("spherical-rectangle", &[]),
    (
        "spherical-rectangle",
        &["center=0,0,1", "edge_u=1e-3,0,0", "edge_v=0,1e-3,0"],
    ),
    (
        "spherical-rectangle",
        &["center=0,0,0.01", "edge_u=10,0,0", "edge_v=0,10,0"],
    ),
    (
        "spherical-rectangle",
        &["center=5,0,0.6", "edge_u=1,0,0", "edge_v=0,1,0"],
    ),
    ("linear", &[]),
    ("linear", &["a=0", "b=1"]),
    ("linear", &["a=1", "b=0"]),
    ("linear", &["a=1", "b=1"]),
    ("tent", &[]),
    ("tent", &["radius=1e-6"]),
    ("tent", &["radius=1e6"]),
    ("exponential", &[]),
    ("exponential", &["rate=100", "x_max=1"]),
    ("exponential", &["rate=1e-3", "x_max=1"]),
    ("exponential", &["rate=1e6"]),
    ("tabulated-1d", &[]),
    (
        "tabulated-1d",
        &["values=0,0,5,0,0,0,1,0", "min=-1e-6", "max=1e-6"],
    ),
    ("tabulated-1d", &["values=0,1", "min=1e6", "max=2e6"]),
    ("tabulated-2d", &[]),
    (
        "tabulated-2d",
        &["values=0,0,0,1,0,0,0,0,2", "nu=3", "nv=3"],
    ),
    ("alias", &[]),
    ("alias", &["weights=0,0,1,0,0,1e-3,0"]),
    ("alias", &["weights=0,5,0,0,2"]),
];

/// Small and grazing spherical triangles whose far vertex's tip lies inside a cell of the
/// chart's last row, where none of the first cubature pass's points lands: about 10⁻⁴ of the samples fall
/// in such a cell, so its probability must come out right, not 0. A neighbouring cell has a
/// jump, so this one is integrated edge by edge too (`stats::quadrature::integrate_2d_edges`),
/// which locates the tip from the pdf alone. Members of the family, after the edge cases.
const SPHERICAL_TRIANGLE_TIPS: &[(&str, &[&str])] = &[
    ("spherical-triangle", &["vertices=0,0,1;1e-3,0,1;0,1e-3,1"]),
    (
        "spherical-triangle",
        &["vertices=10,0,0.1;10,1,0.1;10,0,1.1"],
    ),
];

fn params_of(kv: &[&str]) -> Params {
    Params::parse(kv).expect("well-formed test parameters")
}

/// Builds a catalog case.
fn catalog_case(name: &str, kv: &[&str]) -> Case {
    let params = params_of(kv);
    let warp =
        warps::build(name, &params).unwrap_or_else(|e| panic!("{name} {kv:?} must build: {e}"));
    let label = if kv.is_empty() {
        name.to_string()
    } else {
        format!("{name} {}", kv.join(" "))
    };
    Case {
        label,
        params: params.pairs().clone(),
        warp,
    }
}

/// A square chart `[−h, h]²` in the plane z = 0.
fn square(h: f64) -> Chi2Chart {
    Chi2Chart::Planar {
        origin: DVec3::ZERO,
        frame: Frame::IDENTITY,
        lo: DVec2::splat(-h),
        hi: DVec2::splat(h),
    }
}

/// A spherical chart about +z reaching `w_max`.
fn cap(w_max: f64) -> Chi2Chart {
    Chi2Chart::Spherical {
        frame: Frame::IDENTITY,
        w_max,
        w_split: None,
    }
}

/// Mitsuba weakness (1): correct disks and cones whose support edge falls *inside* cells of
/// the chart (a disk of radius 0.7 on `[−1, 1]²`; cones on charts wider than the cap).
fn edge_cases() -> Vec<Case> {
    let info = |n| warps::info(n).expect("catalog name");
    let case = |label: &str, warp| Case {
        label: label.to_string(),
        params: BTreeMap::new(),
        warp,
    };
    vec![
        case(
            "edge-in-cells: polar disk R = 0.7 on [-1,1]²",
            warps::custom(
                UniformDiskPolar::new(0.7).unwrap(),
                info("uniform-disk-polar"),
                square(1.0),
            ),
        ),
        case(
            "edge-in-cells: concentric disk R = 0.7 on [-1,1]²",
            warps::custom(
                UniformDiskConcentric::new(0.7).unwrap(),
                info("uniform-disk-concentric"),
                square(1.0),
            ),
        ),
        case(
            "edge-in-cells: cone cos θmax = 0.7 on w ∈ [0, 1]",
            warps::custom(
                UniformCone::new(0.7).unwrap(),
                info("uniform-cone"),
                cap(1.0),
            ),
        ),
        case(
            "edge-in-cells: cone 1 − cos θmax = 1e-6 on w ∈ [0, 1.5e-6]",
            warps::custom(
                UniformCone::from_one_minus_cos(1e-6).unwrap(),
                info("uniform-cone"),
                cap(1.5e-6),
            ),
        ),
    ]
}

fn family() -> Vec<Case> {
    let mut cases: Vec<Case> = CATALOG_CASES
        .iter()
        .map(|(n, kv)| catalog_case(n, kv))
        .collect();
    cases.extend(edge_cases());
    cases.extend(
        SPHERICAL_TRIANGLE_TIPS
            .iter()
            .map(|(n, kv)| catalog_case(n, kv)),
    );
    cases
}

/// Every catalog warp appears in the family, at its defaults among others.
#[test]
fn family_covers_the_catalog() {
    for w in WARPS {
        assert!(
            CATALOG_CASES
                .iter()
                .any(|(n, kv)| *n == w.name && kv.is_empty()),
            "{} has no case",
            w.name
        );
    }
}

/// The whole family at α = 0.01 family-wise, Šidák over its `FAMILY_TESTS` tests; prints a
/// table and fails listing every failing case. Also checks `∫pdf = 1` on every chart
/// ([`check_integral`]) from the same cell probabilities.
#[test]
fn family_of_every_warp() {
    let cases = family();
    let tests: usize = cases
        .iter()
        .map(|c| tests_per_warp(c.warp.as_ref(), SAMPLES))
        .sum();
    assert_eq!(tests, FAMILY_TESTS, "the family's test count changed");
    let alpha = sidak_alpha(FAMILY_ALPHA, FAMILY_TESTS);
    println!(
        "family: {} cases, {tests} tests, N = {SAMPLES}, α = {FAMILY_ALPHA} family-wise, {alpha:.3e} per test",
        cases.len()
    );
    println!(
        "{:<72} {:>10} {:>6} {:>10} {:<11} verdict",
        "case", "statistic", "dof", "p", "decided by"
    );
    let mut failures = Vec::new();
    let mut integral_failures = Vec::new();
    // The cases run in parallel (each also runs its batches and cells in parallel) and are
    // reported in order; each depends on its own seed alone.
    let reports: Vec<_> = cases
        .par_iter()
        .enumerate()
        .map(|(i, c)| {
            let seed = SEED + i as u64;
            warp_test(c.warp.as_ref(), c.params.clone(), SAMPLES, seed, alpha)
        })
        .collect();
    for ((i, c), r) in cases.iter().enumerate().zip(reports) {
        let seed = SEED + i as u64;
        let decider = r
            .binnings
            .iter()
            .find(|b| b.p_value == r.p_value)
            .map_or("-", |b| b.binning.as_str());
        println!(
            "{:<72} {:>10.2} {:>6} {:>10.3e} {:<11} {}",
            c.label,
            r.statistic,
            r.dof,
            r.p_value,
            decider,
            if r.passed { "pass" } else { "FAIL" }
        );
        if let Some(f) = check_integral(&c.label, &r) {
            integral_failures.push(f);
        }
        if !r.passed {
            let why: Vec<String> = r
                .failure
                .iter()
                .map(|f| f.to_string())
                .chain(r.binnings.iter().filter(|b| !b.passed).map(|b| {
                    format!(
                        "{}: p = {:.3e}{}",
                        b.binning,
                        b.p_value,
                        b.failure
                            .as_ref()
                            .map(|f| format!(" ({f})"))
                            .unwrap_or_default()
                    )
                }))
                .collect();
            failures.push(format!("{} [seed {seed}]: {}", c.label, why.join("; ")));
        }
    }
    assert!(
        integral_failures.is_empty(),
        "∫pdf ≠ 1:\n{}",
        integral_failures.join("\n")
    );
    assert!(
        failures.is_empty(),
        "{} of {} cases rejected:\n{}",
        failures.len(),
        cases.len(),
        failures.join("\n")
    );
}

/// `P(X > x)` for a noncentral `χ²(k, λ)`: the Poisson(λ/2) mixture of central `χ²(k + 2j)`
/// survival functions, summed until the Poisson weights are exhausted.
fn noncentral_sf(k: f64, lambda: f64, x: f64) -> f64 {
    let h = 0.5 * lambda;
    let mut total = 0.0;
    let mut log_w = -h;
    for j in 0..2000 {
        if j > 0 {
            log_w += h.ln() - (j as f64).ln();
        }
        total += log_w.exp() * ChiSquared::new(k + 2.0 * j as f64).unwrap().sf(x);
        if j as f64 > h + 10.0 && log_w < -40.0 {
            break;
        }
    }
    total
}

/// Power at level `alpha` of Pearson's test with `cells` cells and noncentrality `lambda`.
fn power(cells: usize, lambda: f64, alpha: f64) -> f64 {
    let k = (cells - 1) as f64;
    let crit = ChiSquared::new(k).unwrap().inverse_cdf(1.0 - alpha);
    noncentral_sf(k, lambda, crit)
}

/// `λ = N·Σ(p₁ − p₀)²/p₀` of cos^1.01 (sampled) against cos^1 (declared) on rows `edges` of
/// `w = 1 − cos θ`, from the exact row probabilities `(1 − a)^(n+1) − (1 − b)^(n+1)`.
fn lobe_noncentrality(edges: &[f64], n: f64) -> f64 {
    let prob = |n1: f64, a: f64, b: f64| {
        let f = |w: f64| ((n1 + 1.0) * (-w).ln_1p()).exp();
        f(a) - f(b)
    };
    edges
        .windows(2)
        .map(|e| {
            let p0 = prob(n, e[0], e[1]);
            let p1 = prob(n + 0.01, e[0], e[1]);
            (p1 - p0) * (p1 - p0) / p0
        })
        .sum::<f64>()
        * SAMPLES as f64
}

/// The marginal cell count of [`Chi2Chart::layouts`] is the most powerful of the decimations of
/// the fine rows against cos^1.01 vs cos^1 at `N = 10⁶` and the Šidák α of one `warp-test`
/// (5 tests: 3 binnings, 2 trends); recomputes the table in the doc comment of
/// `Chi2Chart::layouts` (to 1e-3).
/// Would catch a change of the marginals (e.g. back to 16 cells) that loses power.
#[test]
fn marginal_cell_count_maximises_power() {
    let lobe = warps::build("cosine-power-lobe", &params_of(&["exponent=1"])).unwrap();
    let layouts = lobe.chart().layouts(SAMPLES);
    let rows = |name: &str| match &layouts.iter().find(|(n, _)| *n == name).unwrap().1 {
        Layout::TwoD { y_edges, .. } => y_edges.clone(),
        _ => unreachable!(),
    };
    let fine = rows("grid");
    let chosen = rows("marginal-y");
    assert_eq!(chosen.len() - 1, MARGINAL_CELLS);
    let tests = tests_per_warp(lobe.as_ref(), SAMPLES);
    let alpha = sidak_alpha(FAMILY_ALPHA, tests);
    println!("cos^1.01 vs cos^1, N = {SAMPLES}, α = {alpha:.4e} (Šidák over {tests})");
    let mut best = (0.0, 0);
    for step in [16, 8, 4, 2, 1] {
        let edges: Vec<f64> = fine.iter().step_by(step).copied().collect();
        assert_eq!(*edges.last().unwrap(), 1.0);
        let lambda = lobe_noncentrality(&edges, 1.0);
        let pw = power(edges.len() - 1, lambda, alpha);
        println!(
            "  {:>2} cells: λ = {lambda:6.2}, power = {pw:.4}",
            edges.len() - 1
        );
        if pw > best.0 {
            best = (pw, edges.len() - 1);
        }
    }
    let lambda = lobe_noncentrality(&chosen, 1.0);
    let pw = power(chosen.len() - 1, lambda, alpha);
    assert_eq!(best.1, MARGINAL_CELLS, "most powerful decimation");
    assert!(
        (lambda - 21.86).abs() < 0.01 && (pw - 0.857).abs() < 1e-3,
        "{lambda} {pw}"
    );
    // The Fisher-information bound λ ≤ N·δ²/(n + 1)² = 25 caps the power of any binning
    // with 3 or more cells below 0.95.
    assert!(power(4, 25.0, alpha) < 0.95);
}

/// Power of the trend test on the fine rows of `w = 1 − cos θ` (scores: row centres) against
/// cos^1.01 sampled and cos^1 declared, at `N = 10⁶` and the Šidák α of one `warp-test`,
/// from the exact row probabilities: `Z` is normal with mean `√N·Σ(c − c̄₀)p₁/σ₀` and
/// standard deviation `σ₁/σ₀` (`σ²` the score variance under each density). Computed
/// before any sample is drawn; the design asks ≥ 0.94 (the Fisher bound for any 1-dof test
/// at this `N` is `λ = 25`, power 0.97).
#[test]
fn trend_test_power_against_cos_1_01() {
    let lobe = warps::build("cosine-power-lobe", &params_of(&["exponent=1"])).unwrap();
    let layouts = lobe.chart().layouts(SAMPLES);
    let Layout::TwoD { y_edges, .. } = &layouts[0].1 else {
        unreachable!()
    };
    let prob = |n1: f64, a: f64, b: f64| {
        let f = |w: f64| ((n1 + 1.0) * (-w).ln_1p()).exp();
        f(a) - f(b)
    };
    let rows: Vec<(f64, f64, f64)> = y_edges
        .windows(2)
        .map(|e| {
            (
                0.5 * (e[0] + e[1]),
                prob(1.0, e[0], e[1]),
                prob(1.01, e[0], e[1]),
            )
        })
        .collect();
    let mean = |k: usize| rows.iter().map(|r| r.0 * [r.1, r.2][k]).sum::<f64>();
    let (c0, c1) = (mean(0), mean(1));
    let var = |k: usize, c: f64| {
        rows.iter()
            .map(|r| (r.0 - c).powi(2) * [r.1, r.2][k])
            .sum::<f64>()
    };
    let (s0, s1) = (var(0, c0).sqrt(), var(1, c1).sqrt());
    let mu = (SAMPLES as f64).sqrt() * (c1 - c0) / s0;
    let alpha = sidak_alpha(FAMILY_ALPHA, tests_per_warp(lobe.as_ref(), SAMPLES));
    let normal = statrs::distribution::Normal::new(0.0, 1.0).unwrap();
    let z = normal.inverse_cdf(1.0 - alpha / 2.0);
    let sd = s1 / s0;
    let power = normal.cdf((mu - z) / sd) + normal.cdf((-mu - z) / sd);
    println!(
        "trend-y, {} rows: E[Z] = {mu:.3}, sd {sd:.4}, z_crit = {z:.3} (α = {alpha:.3e}), power = {power:.4}",
        rows.len()
    );
    assert!(power >= 0.94, "power {power}");
}

/// Mitsuba weakness (1), measured: the cone of `cos θmax = 0.7` on the chart `w ∈ [0, 1]`
/// has exact cell probabilities (uniform in `(φ, w)` on `w ≤ 0.3`); the quadrature must
/// match them to 1e-9 absolute, in the cell the edge crosses too.
#[test]
fn edge_cell_probabilities_are_exact() {
    let cone = warps::custom(
        UniformCone::new(0.7).unwrap(),
        warps::info("uniform-cone").unwrap(),
        cap(1.0),
    );
    let chart = cone.chart();
    let (_, fine) = &chart.layouts(SAMPLES)[0];
    let (p, _) = expected_probabilities(cone.as_ref(), &chart, fine);
    let Layout::TwoD { x_edges, y_edges } = fine else {
        unreachable!()
    };
    let nx = x_edges.len() - 1;
    let v = 1.0 - 0.7;
    let mut worst: f64 = 0.0;
    for (c, pc) in p.iter().enumerate() {
        let (i, j) = (c % nx, c / nx);
        let dphi = x_edges[i + 1] - x_edges[i];
        let dw = (y_edges[j + 1].min(v) - y_edges[j].min(v)).max(0.0);
        let exact = dphi * dw / (2.0 * PI * v);
        worst = worst.max((pc - exact).abs());
    }
    println!("cone edge inside a row: max |p − exact| = {worst:.2e}");
    assert!(worst <= 1e-9, "{worst}");
}

/// `∫pdf = 1` over each chart, from the family's own fine-grid expected counts: `Σp` within
/// 1e-6 of 1, every case. Catches a pdf not normalised, a chart that misses part of the
/// support, a wrong Jacobian, or cell probabilities that lose slivers along a support edge
/// (a cubature whose error estimate trusts a rule straddling an edge gives Σp − 1 of −3.1e-6
/// on the default spherical rectangle and −1.1e-5 on the grazing one). Returns the failures.
fn check_integral(label: &str, r: &mclab::harness::warp_test::WarpTestReport) -> Option<String> {
    let h = r.histogram.as_ref()?;
    let sum = h.expected.iter().sum::<f64>() / r.samples as f64;
    println!("    Σp − 1 = {:.2e}", sum - 1.0);
    ((sum - 1.0).abs() > 1e-6).then(|| format!("{label}: ∫pdf = Σp = {sum:.12}"))
}

/// Seed of the round-trip and consistency checks.
const SEED_POINTS: u64 = 0x5eed_0c0d;

/// The round-trip tolerance: 1e-9, except where the sample's own coordinates cannot carry
/// `u` that well: a shape of size `r` at distance `d` from the origin holds its points (or
/// directions) to `ε·d` absolutely, hence `u` only to about `κ·ε` with `κ = d/r`. Those
/// cases are checked at `64·κ·ε` (κ from their parameters, listed here).
fn inverse_tolerance(label: &str) -> f64 {
    const CONDITIONED: &[(&str, f64)] = &[
        // |c| = 1118, R = 1e-6.
        ("uniform-disk-area center=1000,-500,3", 1.118e9),
        // |c| = 3.74, R = 1e-6.
        ("uniform-sphere-area center=3,-2,1", 3.74e6),
        // |v| = 3.74, edges 1e-6.
        ("uniform-triangle vertices=1,2,3;", 3.74e6),
        // Directions within θmax = 0.5/1.118e6 of the axis.
        ("sphere-solid-angle center=3e5,-4e5,1e6", 2.24e6),
        // θmax = 1e-6.
        ("sphere-solid-angle center=0,0,1 radius=1e-6", 1e6),
        ("sphere-solid-angle center=0,0,1 radius=1e-3", 1e3),
        // Cones of 1 − cos θmax = 1e-12 and 1e-6: θmax = 1.4e-6 and 1.4e-3.
        ("uniform-cone cos_theta_max=0.999999999999", 7.1e5),
        ("uniform-cone cos_theta_max=0.999999", 7.1e2),
        ("edge-in-cells: cone 1 − cos θmax = 1e-6", 7.1e2),
        // Spherical polygons of size 1e-3.
        ("spherical-rectangle center=0,0,1 edge_u=1e-3", 1e3),
        ("uniform-rectangle center=1,2,3", 3.74e6),
        ("uniform-disk-polar radius=1e-6", 1.0),
    ];
    CONDITIONED
        .iter()
        .find(|(p, _)| label.starts_with(p))
        .map_or(1e-9, |(_, k)| (64.0 * k * f64::EPSILON).max(1e-9))
}

/// For every case, at the corners of `[0,1)²` and 4000 random `u`: the pdf returned with the
/// sample equals `pdf(sample)` to 1e-12 relative, and where an inverse exists
/// `invert(sample(u)) = u` to 1e-9 (random `u` only; at the corners `φ` is undefined).
/// Catches an adapter or catalog builder that pairs a sampler with another warp's pdf.
#[test]
fn pdf_and_inverse_agree_with_the_sample() {
    let corners = [
        DVec2::ZERO,
        DVec2::new(ONE_MINUS_EPSILON, 0.0),
        DVec2::new(0.0, ONE_MINUS_EPSILON),
        DVec2::splat(ONE_MINUS_EPSILON),
    ];
    let mut bad = Vec::new();
    let mut worst_inverse: f64 = 0.0;
    for c in family() {
        let dims = c.warp.info().output.u_dims();
        let mut rng = batch_rng(SEED_POINTS, 0);
        let random: Vec<DVec2> = (0..4000)
            .map(|_| {
                let u0 = uniform(&mut rng);
                let u1 = uniform(&mut rng);
                if dims == 2 {
                    DVec2::new(u0, u1)
                } else {
                    DVec2::new(u0, 0.0)
                }
            })
            .collect();
        let mut case_worst: f64 = 0.0;
        for (k, u) in corners.iter().chain(&random).enumerate() {
            let u = if dims == 2 { *u } else { DVec2::new(u.x, 0.0) };
            let (x, pdf) = c.warp.sample(u);
            let at = c.warp.pdf(x);
            if !(pdf.is_finite() && pdf > 0.0 && (at - pdf).abs() <= 1e-12 * pdf) {
                bad.push(format!(
                    "{} u = {u}: returned {pdf}, pdf(x) = {at}",
                    c.label
                ));
                continue;
            }
            if k < corners.len() {
                continue;
            }
            if let Some(back) = c.warp.invert(x) {
                let e = (back - u).abs().max_element();
                case_worst = case_worst.max(e);
                if e > inverse_tolerance(&c.label) {
                    bad.push(format!(
                        "{} u = {u}: invert gives {back} (error {e:.1e})",
                        c.label
                    ));
                }
            }
        }
        worst_inverse = worst_inverse.max(case_worst);
    }
    println!("largest |invert(sample(u)) − u| over the family: {worst_inverse:.2e}");
    let mut cases: Vec<&str> = bad
        .iter()
        .map(|b| b.split(" u = ").next().unwrap())
        .collect();
    cases.dedup();
    println!("round-trip failures in: {cases:#?}");
    bad.truncate(20);
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

/// Solid angle of the triangle `a, b, c` seen from the origin (Van Oosterom & Strackee 1983,
/// "The solid angle of a plane triangle", IEEE Trans. Biomed. Eng. 30(2)).
fn triangle_solid_angle(a: DVec3, b: DVec3, c: DVec3) -> f64 {
    let (la, lb, lc) = (a.length(), b.length(), c.length());
    let num = a.dot(b.cross(c)).abs();
    let den = la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la;
    2.0 * num.atan2(den)
}

/// `E[1/pdf]` = the measure of the support, over 2·10⁵ samples of each case where `1/pdf`
/// has finite variance: exactly (1e-12 relative) where the density is constant, otherwise
/// within 5 standard errors (α ≈ 6e-7 each by the normal tail, fixed before the run).
/// The cosine and lobe warps (n ≥ 1) and the tent have infinite variance of `1/pdf` and are
/// left to their in-file tests (`cosθ/pdf` and friends).
#[test]
fn expected_inverse_pdf_is_the_measure() {
    let tri = triangle_solid_angle(
        DVec3::new(-0.5, -0.5, 1.0),
        DVec3::new(0.5, -0.5, 1.0),
        DVec3::new(0.0, 0.5, 1.0),
    );
    let (q0, q1, q2, q3) = (
        DVec3::new(-0.5, -0.5, 1.0),
        DVec3::new(0.5, -0.5, 1.0),
        DVec3::new(0.5, 0.5, 1.0),
        DVec3::new(-0.5, 0.5, 1.0),
    );
    let rect = triangle_solid_angle(q0, q1, q2) + triangle_solid_angle(q0, q2, q3);
    let g = |x: f64, y: f64| DVec3::new(5.0 + x, y, 0.6);
    let grazing = triangle_solid_angle(g(-0.5, -0.5), g(0.5, -0.5), g(0.5, 0.5))
        + triangle_solid_angle(g(-0.5, -0.5), g(0.5, 0.5), g(-0.5, 0.5));
    // sin θmax = 1/4 for the default sphere-solid-angle: 1 − cos θmax = 1 − √15/4.
    let sphere_cap = 2.0 * PI * (1.0 - 15f64.sqrt() / 4.0);
    // 1 − 0.999999 is exact in floating point (Sterbenz); it is not 1e-6.
    let small_cap = 2.0 * PI * (1.0 - 0.999999);
    let checks: &[(&str, &[&str], f64, bool)] = &[
        ("uniform-sphere", &[], 4.0 * PI, true),
        ("uniform-hemisphere", &[], 2.0 * PI, true),
        ("cosine-power-lobe", &["exponent=0"], 2.0 * PI, true),
        ("uniform-cone", &["cos_theta_max=0.999999"], small_cap, true),
        ("sphere-solid-angle", &[], sphere_cap, true),
        ("spherical-triangle", &[], tri, true),
        ("spherical-rectangle", &[], rect, true),
        (
            "spherical-rectangle",
            &["center=5,0,0.6", "edge_u=1,0,0", "edge_v=0,1,0"],
            grazing,
            true,
        ),
        ("uniform-sphere-area", &["radius=1e-6"], 4e-12 * PI, true),
        ("linear", &[], 1.0, false),
        ("linear", &["a=1", "b=1"], 1.0, true),
        ("exponential", &["rate=100", "x_max=0.05"], 0.05, false),
        ("tabulated-1d", &[], 0.8, false),
        (
            "tabulated-1d",
            &["values=0,0,5,0,0,0,1,0", "min=-1e-6", "max=1e-6"],
            0.5e-6,
            false,
        ),
        ("tabulated-2d", &[], 10.0 / 12.0, false),
        ("alias", &[], 4.0, false),
        ("alias", &["weights=0,0,1,0,0,1e-3,0"], 2.0, false),
    ];
    const N: u64 = 200_000;
    const SEED_MEASURE: u64 = 0x5eed_3ea5;
    let mut bad = Vec::new();
    for (name, kv, measure, constant) in checks {
        let c = catalog_case(name, kv);
        let dims = c.warp.info().output.u_dims();
        let mut rng = batch_rng(SEED_MEASURE, 0);
        let (mut s, mut s2) = (0.0, 0.0);
        let mut spread: f64 = 0.0;
        for _ in 0..N {
            let u0 = uniform(&mut rng);
            let u = if dims == 2 {
                DVec2::new(u0, uniform(&mut rng))
            } else {
                DVec2::new(u0, 0.0)
            };
            let v = 1.0 / c.warp.sample(u).1;
            s += v;
            s2 += v * v;
            spread = spread.max((v - measure).abs());
        }
        let mean = s / N as f64;
        let se = ((s2 / N as f64 - mean * mean).max(0.0) / (N - 1) as f64).sqrt();
        let ok = if *constant {
            spread <= 1e-12 * measure
        } else {
            (mean - measure).abs() <= 5.0 * se + 1e-12 * measure
        };
        println!(
            "{:<60} E[1/pdf] = {mean:.10e} (exact {measure:.10e}, se {se:.1e})",
            c.label
        );
        if !ok {
            bad.push(format!(
                "{}: mean {mean} vs {measure} (se {se}, spread {spread})",
                c.label
            ));
        }
    }
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}
