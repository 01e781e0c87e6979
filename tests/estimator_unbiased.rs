//! Unbiasedness of every estimator on every applicable case, over several placements, as one
//! Šidák-corrected family: each run must be reliable (no `unreliable` reasons) and its
//! two-sided p-value at least the per-test level.

use mclab::catalog::cases;
use mclab::catalog::estimate;
use mclab::catalog::estimators::applicable_names;
use mclab::params::Params;
use mclab::points::PointSet;
use mclab::stats::mean_test::Verdict;
use mclab::stats::sidak::sidak_alpha;

const SEED: u64 = 0x5eed_e571;
/// Family-wise level, fixed before the run.
const FAMILY_ALPHA: f64 = 0.01;
const SAMPLES: u64 = 200_000;

fn placements() -> Vec<(&'static str, Vec<(&'static str, &'static str)>)> {
    vec![
        ("disk", vec![]),
        ("disk", vec![("center", "0.7,0.2,2")]),
        (
            "disk",
            vec![
                ("center", "0.3,0,1.5"),
                ("normal", "-0.3,0.2,-1"),
                ("radius", "0.6"),
            ],
        ),
        ("disk", vec![("receiver_normal", "0.5,0,1")]),
        // Coaxial disk crossing the tilted receiver's horizon (Howell B-13).
        (
            "disk",
            vec![
                ("center", "0,0,1"),
                ("radius", "1"),
                ("receiver_normal", "0.985,0,0.174"),
            ],
        ),
        // Disks cut by the receiver's horizon, not coaxial (Lambert's contour over the
        // visible arc and the chord): a vertical disk with its centre above the horizon, a
        // tilted one with its centre below it and a tilted receiver.
        (
            "disk",
            vec![
                ("center", "1,0,0.1"),
                ("normal", "-1,0,0"),
                ("radius", "0.5"),
            ],
        ),
        (
            "disk",
            vec![
                ("center", "0.8,0.3,-0.15"),
                ("normal", "-1,-0.2,0.4"),
                ("radius", "0.6"),
                ("receiver_normal", "0.1,-0.2,1"),
            ],
        ),
        ("sphere", vec![]),
        ("sphere", vec![("center", "1,0.5,2"), ("radius", "0.7")]),
        // Partly below the horizon.
        ("sphere", vec![("center", "2,0,0.3"), ("radius", "0.8")]),
        ("sphere", vec![("receiver_normal", "1,1,1")]),
        ("polygon", vec![]),
        (
            "polygon",
            vec![("vertices", "0,0,1;0.2,0.9,1.1;0.8,0.1,1.2")],
        ),
        // Non-convex (an L), tilted receiver.
        (
            "polygon",
            vec![
                ("vertices", "0,0,1;0,1,1;0.5,1,1;0.5,0.5,1;1,0.5,1;1,0,1"),
                ("receiver_normal", "0.2,-0.1,1"),
            ],
        ),
        // A rectangle clipped by the horizon.
        (
            "polygon",
            vec![("vertices", "1,-0.5,-0.3;1,-0.5,0.7;1,0.5,0.7;1,0.5,-0.3")],
        ),
        // A triangle clipped by the horizon.
        (
            "polygon",
            vec![("vertices", "1,-0.5,-0.3;1,0,0.8;1,0.5,-0.3")],
        ),
        ("sky", vec![]),
        ("sky", vec![("receiver_normal", "0,1,0.2")]),
        ("cosine-power", vec![("exponent", "3")]),
        ("power", vec![("a", "0.5")]),
        ("power", vec![("a", "-0.25")]),
        ("power", vec![("a", "3")]),
        ("sine", vec![]),
        ("bump", vec![]),
        ("bump", vec![("sigma", "0.3")]),
        ("exp", vec![]),
        ("step", vec![]),
        ("square", vec![]),
    ]
}

#[test]
fn every_estimator_is_unbiased_on_every_applicable_case() {
    let mut runs = Vec::new();
    for (case, pairs) in placements() {
        let params = Params::from_pairs(pairs.clone());
        let c = cases::build(case, &params).unwrap();
        // Every placement must see light: a zero exact value would test nothing.
        assert!(c.exact() > 0.0, "{case} {pairs:?}");
        for name in applicable_names(&c) {
            runs.push((case, pairs.clone(), name, PointSet::Independent));
        }
    }
    // The other point sets on a few estimators (their variance estimate is conservative).
    for points in [PointSet::Stratified, PointSet::Sobol] {
        for name in ["light-area", "mis-power"] {
            runs.push(("disk", vec![("center", "0.7,0.2,2")], name, points));
        }
        runs.push(("square", vec![], "uniform", points));
    }
    let alpha = sidak_alpha(FAMILY_ALPHA, runs.len());
    assert!(runs.len() > 100, "family of {} runs", runs.len());
    let mut failures = Vec::new();
    for (i, (case, pairs, name, points)) in runs.iter().enumerate() {
        let params = Params::from_pairs(pairs.clone());
        let r = estimate(case, &params, name, *points, SAMPLES, SEED + i as u64).unwrap();
        let zero_variance = r.reasons.iter().any(|s| s.starts_with("zero variance"));
        let ok = if zero_variance {
            r.verdict == Verdict::Consistent
        } else {
            // Stratified and Sobol points are judged by a t test on their batch means; the
            // one reason line says so. Nothing else may qualify the verdict.
            let replicate_note = |s: &String| s.contains("points: t test on the mean of");
            r.reasons.iter().all(replicate_note) && r.p_value >= alpha
        };
        if !ok {
            failures.push(format!(
                "{case} {pairs:?} {name} {}: mean {} exact {} p {} {:?}",
                points.name(),
                r.mean,
                r.exact,
                r.p_value,
                r.reasons
            ));
        }
    }
    assert!(
        failures.is_empty(),
        "α_sidak = {alpha:e}:\n{}",
        failures.join("\n")
    );
}

/// The same z test rejects a wrong exact value for a disk cut by the horizon: the light
/// vector's `n·Φ`, the wholly-above formula that counts the part below the horizon with a
/// negative cosine. On the vertical disk of [`placements`] it is more than 10 % off; every
/// estimator's run of `SAMPLES` samples (the seeds of the family above) rejects it at the
/// family's Šidák level for 6 tests, while the run is consistent with the exact value.
#[test]
fn a_disk_cut_by_the_horizon_rejects_the_light_vector_value() {
    let pairs = vec![
        ("center", "1,0,0.1"),
        ("normal", "-1,0,0"),
        ("radius", "0.5"),
    ];
    let params = Params::from_pairs(pairs);
    let c = cases::build("disk", &params).unwrap();
    let cases::Case::Disk(d) = &c else {
        unreachable!()
    };
    let wrong = d.receiver_normal().dot(d.vector_irradiance());
    assert!(
        (wrong / d.exact_irradiance() - 1.0).abs() > 0.1,
        "{wrong} vs {}",
        d.exact_irradiance()
    );
    let names = applicable_names(&c);
    let alpha = sidak_alpha(FAMILY_ALPHA, names.len());
    for (i, name) in names.iter().enumerate() {
        let r = estimate(
            "disk",
            &params,
            name,
            PointSet::Independent,
            SAMPLES,
            SEED + i as u64,
        )
        .unwrap();
        assert!(
            r.p_value >= alpha,
            "{name}: p {} against the exact",
            r.p_value
        );
        let z = (r.mean - wrong) / r.std_error;
        let p = mclab::stats::mean_test::two_sided_p(z);
        assert!(p < alpha, "{name}: p {p} against n·Φ = {wrong}");
    }
}
