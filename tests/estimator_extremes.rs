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

/// The largest radiance a case accepts gives finite, right answers: the exact value is
/// `L·πF` (not overflowed), and every light estimator is consistent with it; one past it
/// is refused with the reason.
#[test]
fn the_largest_radiance_gives_finite_right_answers() {
    let max = format!("{:e}", mclab::case::MAX_RADIANCE);
    let mut runs = Vec::new();
    for case in ["disk", "sphere", "polygon", "sky"] {
        let params = Params::from_pairs(vec![("radiance", max.as_str())]);
        let c = cases::build(case, &params).unwrap();
        let unit = cases::build(case, &Params::from_pairs(Vec::<(&str, &str)>::new())).unwrap();
        let want = unit.exact() * mclab::case::MAX_RADIANCE;
        assert!(
            c.exact().is_finite() && (c.exact() - want).abs() <= 1e-14 * want,
            "{case}: {} vs {want}",
            c.exact()
        );
        for name in applicable_names(&c) {
            runs.push((case, name));
        }
        let past = Params::from_pairs(vec![("radiance", "1e31")]);
        let e = cases::build(case, &past).unwrap_err().to_string();
        assert!(
            e.starts_with("--param radiance") && !e.contains('\n'),
            "{e}"
        );
    }
    // α = 0.01 over the family, fixed before the run.
    let alpha = sidak_alpha(0.01, runs.len());
    for (i, (case, name)) in runs.iter().enumerate() {
        let params = Params::from_pairs(vec![("radiance", max.as_str())]);
        let r = estimate(
            case,
            &params,
            name,
            PointSet::Independent,
            20_000,
            SEED + 100 + i as u64,
        )
        .unwrap();
        assert!(
            r.mean.is_finite() && r.variance.is_finite() && r.std_error.is_finite(),
            "{case} {name}: {r:?}"
        );
        assert!(r.verdict != Verdict::Biased, "{case} {name}: {r:?}");
        if r.verdict == Verdict::Consistent {
            assert!(
                r.p_value >= alpha || r.reasons.iter().any(|x| x.starts_with("zero")),
                "{case} {name}: p {}",
                r.p_value
            );
        }
    }
}

/// A sphere light narrower than 5·10⁻¹⁰ of its distance is refused (points on it are not
/// representable: the light-area estimate was "biased" at z = −54); a polygon of more
/// vertices than the cap is refused at once, not after a quadratic check.
#[test]
fn unresolvable_lights_are_refused() {
    let p = Params::from_pairs(vec![("center", "0,0,1e8"), ("radius", "1e-8")]);
    let e = cases::build("sphere", &p).unwrap_err().to_string();
    assert!(e.starts_with("--param radius") && !e.contains('\n'), "{e}");
    // Twice the smallest radius accepted there: the light-area estimate is right.
    let p = Params::from_pairs(vec![("center", "0,0,1e8"), ("radius", "0.1")]);
    let r = estimate(
        "sphere",
        &p,
        "light-area",
        PointSet::Independent,
        20_000,
        SEED,
    )
    .unwrap();
    assert!(r.verdict != Verdict::Biased, "{r:?}");

    let n = mclab::case::polygon::MAX_POLYGON_VERTICES + 1;
    let vertices: Vec<String> = (0..n)
        .map(|i| {
            let t = -(i as f64) / n as f64 * std::f64::consts::TAU;
            format!("{},{},1", t.cos(), t.sin())
        })
        .collect();
    let v = vertices.join(";");
    let p = Params::from_pairs(vec![("vertices", v.as_str())]);
    let e = cases::build("polygon", &p).unwrap_err().to_string();
    assert!(
        e.starts_with("--param vertices") && e.contains("4096"),
        "{e}"
    );
}
