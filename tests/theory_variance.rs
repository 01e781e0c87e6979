//! The exact per-sample variances of `experiment::exact_variance` against long runs of the
//! estimators themselves: for every light estimator on coaxial and off-axis disks and on a
//! sphere, Bonett's interval for the variance of `2·10⁵` samples (fixed seed) must hold the
//! theory. α = 0.01 for the whole family, Šidák-corrected over its tests, chosen before the
//! run; the configurations have plenty of hits (no rare-hit regime), so the intervals are
//! valid.

use mclab::catalog::cases;
use mclab::catalog::estimators;
use mclab::estimator::run::run;
use mclab::experiment::exact_variance::light_rel_variance;
use mclab::params::Params;
use mclab::points::PointSet;
use mclab::stats::sidak::sidak_alpha;
use mclab::stats::variance_ci::variance_ci;

/// The seed of every run of this file.
const SEED: u64 = 0x5eed_7e01;

/// Samples per run.
const SAMPLES: u64 = 200_000;

/// The family-wise level.
const ALPHA: f64 = 0.01;

const CONFIGS: &[(&str, &[&str])] = &[
    ("disk", &["center=0,0,1", "normal=0,0,-1", "radius=0.3"]),
    ("disk", &["center=0,0,1", "normal=0,0,-1", "radius=1.5"]),
    (
        "disk",
        &["center=0.7,0.2,1", "normal=-0.2,0,-1", "radius=0.4"],
    ),
    // Cut by the receiver's horizon: samples of the light below it score zero.
    ("disk", &["center=1,0,0.1", "normal=-1,0,0", "radius=0.5"]),
    // Cut, its centre below the horizon, tilted.
    (
        "disk",
        &["center=0.8,0.3,-0.15", "normal=-1,-0.2,0.4", "radius=0.6"],
    ),
    ("sphere", &["center=0.5,0,1", "radius=0.5"]),
    (
        "sphere",
        &["center=0,0,2", "radius=1", "receiver_normal=1,0,0.4"],
    ),
];

#[test]
fn measured_variances_hold_the_exact_ones() {
    let mut tests = Vec::new();
    for (case, params) in CONFIGS {
        let p = Params::parse(params).unwrap();
        let c = cases::build(case, &p).unwrap();
        for name in estimators::applicable_names(&c) {
            if let Some(rel) = light_rel_variance(&c, name) {
                tests.push((case, params, name, c.clone(), rel));
            }
        }
    }
    // Every light estimator of both cases has a theory in every configuration.
    assert_eq!(tests.len(), 5 * 6 + 2 * 7, "{}", tests.len());
    let level = 1.0 - sidak_alpha(ALPHA, tests.len());
    let mut failures = Vec::new();
    for (case, params, name, c, rel) in &tests {
        let est = estimators::build(c, name, &Params::parse(params).unwrap()).unwrap();
        let r = run(est.as_ref(), PointSet::Independent, SAMPLES, SEED);
        let e = c.exact();
        let want = rel * e * e;
        let ci = variance_ci(&r.moments, level);
        if !(ci.lo <= want && want <= ci.hi) {
            failures.push(format!(
                "{case} {params:?} {name}: exact {want:e} outside [{:e}, {:e}] (measured {:e})",
                ci.lo,
                ci.hi,
                r.moments.variance()
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
