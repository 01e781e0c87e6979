//! Numerical extremes: tiny and distant lights, grazing views, `u = 0` and `u = 1 − 2⁻⁵³`:
//! every estimator stays finite, and the light-sampling estimators stay unbiased.

use mclab::catalog::cases;
use mclab::catalog::estimate;
use mclab::catalog::estimators::{applicable_names, build};
use mclab::math::ONE_MINUS_EPSILON;
use mclab::params::Params;
use mclab::points::PointSet;
use mclab::stats::mean_test::Verdict;
use mclab::stats::sidak::sidak_alpha;

const SEED: u64 = 0x5eed_0005;

fn extremes() -> Vec<(&'static str, Vec<(&'static str, &'static str)>)> {
    vec![
        ("disk", vec![("center", "0,0,1"), ("radius", "1e-7")]),
        ("disk", vec![("center", "0.3,0.2,1e6"), ("radius", "1")]),
        ("disk", vec![("center", "0,0,1"), ("radius", "1e4")]),
        // Seen at 89.99° from its normal.
        (
            "disk",
            vec![
                ("center", "0,0,2"),
                ("normal", "-0.9999999847691291,0,-0.00017453292431333684"),
                ("radius", "0.5"),
            ],
        ),
        // Light at 89.99° from the receiver normal.
        (
            "sphere",
            vec![("center", "1,0,0.00017453292519943295"), ("radius", "1e-7")],
        ),
        ("sphere", vec![("center", "0,0,1e6"), ("radius", "1")]),
        ("sphere", vec![("center", "0,0,1"), ("radius", "0.9999999")]),
        (
            "polygon",
            vec![(
                "vertices",
                "-1e-7,-1e-7,1;-1e-7,1e-7,1;1e-7,1e-7,1;1e-7,-1e-7,1",
            )],
        ),
        ("polygon", vec![("vertices", "0,0,1e6;1,2,1e6;2,0,1e6")]),
        ("power", vec![("a", "-0.9")]),
        ("power", vec![("a", "50")]),
        ("bump", vec![("sigma", "1e-3")]),
        ("cosine-power", vec![("exponent", "1000")]),
    ]
}

#[test]
fn every_estimator_is_finite_at_the_corners_of_the_unit_cube() {
    for (case, pairs) in extremes() {
        let params = Params::from_pairs(pairs.clone());
        let c = cases::build(case, &params).unwrap();
        assert!(c.exact().is_finite() && c.exact() >= 0.0);
        for name in applicable_names(&c) {
            let e = build(&c, name, &params).unwrap();
            let d = e.dims();
            for corner in 0..(1u32 << d) {
                let u: Vec<f64> = (0..d)
                    .map(|j| {
                        if corner >> j & 1 == 1 {
                            ONE_MINUS_EPSILON
                        } else {
                            0.0
                        }
                    })
                    .collect();
                let y = e.eval(&u);
                assert!(
                    y.is_finite() && y >= 0.0,
                    "{case} {pairs:?} {name} u={u:?}: {y}"
                );
            }
        }
    }
}

#[test]
fn light_sampling_stays_unbiased_at_the_extremes() {
    let mut runs = Vec::new();
    for (case, pairs) in extremes() {
        let params = Params::from_pairs(pairs.clone());
        let c = cases::build(case, &params).unwrap();
        for name in applicable_names(&c) {
            // Light sampling and MIS (whose rarely hitting cosine branch must make the run
            // unreliable, not biased), and the 1D fits.
            if name.starts_with("light-")
                || name.starts_with("mis-")
                || name == "ideal"
                || name == "tabulated"
            {
                runs.push((case, pairs.clone(), name));
            }
        }
    }
    // α = 0.01 over the family, fixed before the run.
    let alpha = sidak_alpha(0.01, runs.len());
    for (i, (case, pairs, name)) in runs.iter().enumerate() {
        let params = Params::from_pairs(pairs.clone());
        let r = estimate(
            case,
            &params,
            name,
            PointSet::Independent,
            50_000,
            SEED + i as u64,
        )
        .unwrap();
        assert!(
            r.mean.is_finite() && r.variance.is_finite(),
            "{case} {name}"
        );
        let s = serde_json::to_string(&r).unwrap();
        assert!(!s.contains("NaN") && !s.contains(":inf"), "{s}");
        match r.verdict {
            Verdict::Biased => panic!("{case} {pairs:?} {name}: {r:?}"),
            Verdict::Consistent => assert!(
                r.p_value >= alpha || r.reasons.iter().any(|x| x.starts_with("zero")),
                "{case} {name}: p {}",
                r.p_value
            ),
            // MIS with a cosine branch that rarely hits a tiny light is allowed to say so.
            Verdict::Unreliable => assert!(!r.reasons.is_empty()),
        }
    }
}
