//! Mutants: deliberately wrong warps, each a `crate::warp::Warp` behind the catalog's
//! `DynWarp` adapter ([`warps::custom`]), judged by the same `warp_test` family the correct
//! warps pass in `tests/warp_chi2.rs`, at the same per-test level (Šidák over that file's
//! family). Each must be rejected; the power of the family against each is measured as
//! the smallest sample count of a doubling ladder at which the fixed seed rejects it, and
//! asserted against the table in docs/warps.md.
//!
//! Every seed is fixed and named; every α is fixed here, before any run.

use glam::{DVec2, DVec3};
use mclab::catalog::warps::{self, DynWarp};
use mclab::harness::warp_test::{FAMILY_ALPHA, tests_per_warp, warp_test};
use mclab::math::TWO_PI;
use mclab::params::Params;
use mclab::stats::chart::Chi2Chart;
use mclab::stats::sidak::sidak_alpha;
use mclab::warp::cone::UniformCone;
use mclab::warp::hemisphere::{CosineHemisphere, UniformHemisphere};
use mclab::warp::lobe::CosinePowerLobe;
use mclab::warp::tabulated::Tabulated1D;
use mclab::warp::{Measure, Sampled, Warp};
use std::collections::BTreeMap;
use std::f64::consts::PI;

/// Seed of every mutant run (the ladder's runs are nested: `N` samples are a prefix of `2N`).
const SEED: u64 = 0x5eed_0bad;

/// The test count of the family in `tests/warp_chi2.rs` (`FAMILY_TESTS` there): mutants are
/// judged at its per-test level.
const CHI2_FAMILY_TESTS: usize = 308;

/// The top of the ladder: 10⁷ with `--features slow-tests`, else 1 024 000 (every mutant
/// documented as caught is caught by then; only the `n = 100` lobe runs to the top).
const LADDER_TOP: u64 = if cfg!(feature = "slow-tests") {
    10_000_000
} else {
    1_024_000
};

/// The doubling ladder: `10³·2ᵏ` up to 8 192 000, then 10⁷, cut at [`LADDER_TOP`].
fn ladder() -> Vec<u64> {
    let mut v: Vec<u64> = (0..14).map(|k| 1000u64 << k).collect();
    v.push(10_000_000);
    v.retain(|n| *n <= LADDER_TOP);
    v
}

/// Samples with `sampler`, declares `declared`'s density: the generic mutant.
struct Mismatch<S, D> {
    sampler: S,
    declared: D,
}

impl<S, D> Warp for Mismatch<S, D>
where
    S: Warp,
    D: Warp<U = S::U, X = S::X>,
{
    type U = S::U;
    type X = S::X;
    const MEASURE: Measure = S::MEASURE;
    fn sample(&self, u: S::U) -> Sampled<S::X> {
        let x = self.sampler.sample(u).x;
        Sampled {
            x,
            pdf: self.declared.pdf(x),
        }
    }
    fn pdf(&self, x: S::X) -> f64 {
        self.declared.pdf(x)
    }
    fn invert(&self, _: S::X) -> Option<S::U> {
        None
    }
}

/// A disk sampler without the square root: `r = R·u₀` (density `1/(2πRr)`), declared
/// uniform `1/(πR²)`.
struct DiskWithoutSqrt {
    radius: f64,
}

impl Warp for DiskWithoutSqrt {
    type U = DVec2;
    type X = DVec2;
    const MEASURE: Measure = Measure::Area;
    fn sample(&self, u: DVec2) -> Sampled<DVec2> {
        let r = self.radius * u.x;
        let (s, c) = (TWO_PI * u.y).sin_cos();
        let x = DVec2::new(r * c, r * s);
        Sampled {
            x,
            pdf: self.pdf(x),
        }
    }
    fn pdf(&self, x: DVec2) -> f64 {
        if x.length_squared() <= self.radius * self.radius {
            1.0 / (PI * self.radius * self.radius)
        } else {
            0.0
        }
    }
    fn invert(&self, _: DVec2) -> Option<DVec2> {
        None
    }
}

/// A correct cone sampler whose declared pdf is multiplied by `factor(x)`.
struct ConeScaled {
    cone: UniformCone,
    factor: fn(DVec3) -> f64,
}

impl Warp for ConeScaled {
    type U = DVec2;
    type X = DVec3;
    const MEASURE: Measure = Measure::SolidAngle;
    fn sample(&self, u: DVec2) -> Sampled<DVec3> {
        let x = self.cone.sample(u).x;
        Sampled {
            x,
            pdf: self.pdf(x),
        }
    }
    fn pdf(&self, x: DVec3) -> f64 {
        self.cone.pdf(x) * (self.factor)(x)
    }
    fn invert(&self, _: DVec3) -> Option<DVec2> {
        None
    }
}

/// Uniform hemisphere with `φ = π·u₁` (only `[0, π)`), declared uniform on the hemisphere.
struct HalfAzimuth;

impl Warp for HalfAzimuth {
    type U = DVec2;
    type X = DVec3;
    const MEASURE: Measure = Measure::SolidAngle;
    fn sample(&self, u: DVec2) -> Sampled<DVec3> {
        let full = UniformHemisphere.sample(DVec2::new(u.x, 0.5 * u.y)).x;
        Sampled {
            x: full,
            pdf: UniformHemisphere.pdf(full),
        }
    }
    fn pdf(&self, x: DVec3) -> f64 {
        UniformHemisphere.pdf(x)
    }
    fn invert(&self, _: DVec3) -> Option<DVec2> {
        None
    }
}

/// The catalog chart of `name` at `params` (the chart the correct warp is tested on).
fn chart_of(name: &str, kv: &[&str]) -> Chi2Chart {
    warps::build(name, &Params::parse(kv).unwrap())
        .unwrap()
        .chart()
}

fn info(name: &str) -> &'static warps::WarpInfo {
    warps::info(name).unwrap()
}

/// The lobe `cosⁿ` about +z.
fn lobe(n: f64) -> CosinePowerLobe {
    CosinePowerLobe::local(n).unwrap()
}

/// Every mutant, by label.
fn mutants() -> Vec<(&'static str, Box<dyn DynWarp>)> {
    let table = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0];
    let mut shifted = table;
    shifted.rotate_right(1);
    let lobe_mutant = |n: f64, e: &'static str| {
        warps::custom(
            Mismatch {
                sampler: lobe(n + 0.05),
                declared: lobe(n),
            },
            info("cosine-power-lobe"),
            chart_of("cosine-power-lobe", &[e]),
        )
    };
    vec![
        (
            "uniform hemisphere declared cos θ/π",
            warps::custom(
                Mismatch {
                    sampler: UniformHemisphere,
                    declared: CosineHemisphere,
                },
                info("cosine-hemisphere"),
                chart_of("cosine-hemisphere", &[]),
            ),
        ),
        (
            "disk without the √ (r = R·u)",
            warps::custom(
                DiskWithoutSqrt { radius: 1.0 },
                info("uniform-disk-polar"),
                chart_of("uniform-disk-polar", &[]),
            ),
        ),
        (
            "cone pdf × 1.01 (cos θmax = 0.9)",
            warps::custom(
                ConeScaled {
                    cone: UniformCone::new(0.9).unwrap(),
                    factor: |_| 1.01,
                },
                info("uniform-cone"),
                chart_of("uniform-cone", &[]),
            ),
        ),
        (
            "cone pdf × (1 ± 1%) by side of x = 0 (normalised)",
            warps::custom(
                ConeScaled {
                    cone: UniformCone::new(0.9).unwrap(),
                    factor: |x| if x.x >= 0.0 { 1.01 } else { 0.99 },
                },
                info("uniform-cone"),
                chart_of("uniform-cone", &[]),
            ),
        ),
        (
            "tabulated-1d CDF off by one bin (1..8)",
            warps::custom(
                Mismatch {
                    sampler: Tabulated1D::new(&shifted, 0.0, 1.0).unwrap(),
                    declared: Tabulated1D::new(&table, 0.0, 1.0).unwrap(),
                },
                info("tabulated-1d"),
                Chi2Chart::Interval { a: 0.0, b: 1.0 },
            ),
        ),
        ("cos^1.01 declared cos^1", {
            warps::custom(
                Mismatch {
                    sampler: lobe(1.01),
                    declared: lobe(1.0),
                },
                info("cosine-power-lobe"),
                chart_of("cosine-power-lobe", &["exponent=1"]),
            )
        }),
        ("cos^1.05 declared cos^1", lobe_mutant(1.0, "exponent=1")),
        (
            "cos^10.05 declared cos^10",
            lobe_mutant(10.0, "exponent=10"),
        ),
        (
            "cos^100.05 declared cos^100",
            lobe_mutant(100.0, "exponent=100"),
        ),
        (
            "uniform hemisphere, φ in [0, π)",
            warps::custom(
                HalfAzimuth,
                info("uniform-hemisphere"),
                chart_of("uniform-hemisphere", &[]),
            ),
        ),
    ]
}

/// The smallest ladder count at which each mutant is rejected with `SEED` (read from a run
/// with `--features slow-tests`; `None`: not rejected up to 10⁷). Power scales as the noncentrality
/// `λ ≈ N·δ²/(n + 1)²` for the lobes (Fisher information of `cosⁿ`), so `n = 100` with
/// `δ = 0.05` needs `N ≈ 10⁸`.
const DOCUMENTED: &[(&str, Option<u64>)] = &[
    ("uniform hemisphere declared cos θ/π", Some(1_000)),
    ("disk without the √ (r = R·u)", Some(1_000)),
    ("cone pdf × 1.01 (cos θmax = 0.9)", Some(1_000)),
    (
        "cone pdf × (1 ± 1%) by side of x = 0 (normalised)",
        Some(512_000),
    ),
    ("tabulated-1d CDF off by one bin (1..8)", Some(1_000)),
    ("cos^1.01 declared cos^1", Some(512_000)),
    ("cos^1.05 declared cos^1", Some(32_000)),
    ("cos^10.05 declared cos^10", Some(512_000)),
    ("cos^100.05 declared cos^100", None),
    ("uniform hemisphere, φ in [0, π)", Some(1_000)),
];

/// Every mutant is rejected by the family at or below its documented sample count (and those
/// documented as caught are caught); prints the power table.
#[test]
fn mutants_are_rejected_within_the_documented_count() {
    let alpha = sidak_alpha(FAMILY_ALPHA, CHI2_FAMILY_TESTS);
    println!("mutants: α = {alpha:.3e} per test (Šidák over {CHI2_FAMILY_TESTS}), seed {SEED:#x}");
    println!(
        "{:<52} {:>12} {:>12}  decided by",
        "mutant", "caught at N", "documented"
    );
    let mut bad = Vec::new();
    for (label, w) in mutants() {
        let documented = DOCUMENTED
            .iter()
            .find(|(l, _)| *l == label)
            .map(|(_, n)| *n)
            .expect("every mutant is documented");
        let mut caught = None;
        for n in ladder() {
            let r = warp_test(w.as_ref(), BTreeMap::new(), n, SEED, alpha);
            if !r.passed {
                let by = r
                    .binnings
                    .iter()
                    .filter(|b| !b.passed)
                    .map(|b| b.binning.to_string())
                    .chain(r.failure.iter().map(|_| "pdf".to_string()))
                    .collect::<Vec<_>>()
                    .join("+");
                caught = Some((n, by));
                break;
            }
        }
        let shown = caught
            .as_ref()
            .map_or(format!("not ≤ {LADDER_TOP}"), |(n, _)| n.to_string());
        let doc = documented.map_or("not ≤ 1e7".to_string(), |n| n.to_string());
        let by = caught.as_ref().map_or("-", |(_, b)| b.as_str());
        println!("{label:<52} {shown:>12} {doc:>12}  {by}");
        if let Some(d) = documented
            && caught.as_ref().is_none_or(|(n, _)| *n > d)
        {
            bad.push(format!("{label}: not rejected at or below {d}"));
        }
    }
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

/// Mitsuba weakness (2): a lobe sampled at exponent 1.01 and declared with exponent 1,
/// judged by one `warp-test` (α = 0.01, Šidák over its 5 tests: grid, two 4-cell marginals,
/// two trend tests). Power at `N = 10⁶`, computed before the run from the exact row
/// probabilities: 0.946 for the trend test in `w = 1 − cos θ`
/// (`trend_test_power_against_cos_1_01` in tests/warp_chi2.rs), 0.857 for the best
/// marginal. On this seed the grid and marginals alone miss the mutant at 10⁶ (p = 0.0119
/// against α = 3.3e-3, Šidák over those 3 tests); `trend-y` gives p = 7.7e-4 against
/// α = 2.0e-3: rejected at 10⁶ and at 4·10⁶, and the correct lobe passes on the same seed
/// at both counts.
#[test]
fn cos_1_01_is_told_from_cos_1() {
    const SEED_LOBE: u64 = 0x5eed_1010;
    let chart = chart_of("cosine-power-lobe", &["exponent=1"]);
    let wrong = warps::custom(
        Mismatch {
            sampler: lobe(1.01),
            declared: lobe(1.0),
        },
        info("cosine-power-lobe"),
        chart.clone(),
    );
    let right = warps::custom(lobe(1.0), info("cosine-power-lobe"), chart);
    for n in [1_000_000, 4_000_000] {
        let alpha = sidak_alpha(FAMILY_ALPHA, tests_per_warp(right.as_ref(), n));
        let r = warp_test(wrong.as_ref(), BTreeMap::new(), n, SEED_LOBE, alpha);
        let c = warp_test(right.as_ref(), BTreeMap::new(), n, SEED_LOBE, alpha);
        for (name, rep) in [("cos^1.01", &r), ("cos^1", &c)] {
            for b in &rep.binnings {
                println!(
                    "N = {n:>7} {name:<9} {:<11} χ² = {:>9.2} dof {:>5} p = {:.3e}",
                    b.binning, b.statistic, b.dof, b.p_value
                );
            }
        }
        assert!(c.passed, "the correct lobe is rejected at {n}");
        assert!(!r.passed, "cos^1.01 not rejected at {n}");
        let t = r.binnings.iter().find(|b| b.binning == "trend-y").unwrap();
        assert!(!t.passed, "cos^1.01 not rejected by the trend test at {n}");
    }
}
