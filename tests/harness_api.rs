//! The Rust API for users' samplers (`mclab::harness`): the example's buggy cosine sampler
//! is caught and the fixed one passes (its printed output asserted); the assertion macro
//! panics with the report's tables; the property checks reject their mutants.
//!
//! Every chi-square run here is at family-wise α = 0.01 (Šidák over the family's tests),
//! fixed before the runs, with the named seeds below.

#[path = "../examples/cosine_sampler.rs"]
mod cosine_sampler;

use glam::{DVec2, DVec3};
use mclab::harness::properties::{
    PropertyFailure, check_inverse_pdf_mean, check_normalization, check_point,
};
use mclab::harness::{Domain, UserSampler};
use std::f64::consts::PI;

const SEED: u64 = 0x05ee_da11;

/// The example's output: the missing-√ sampler fails at 2·10⁵ samples (the marginal along
/// `w` and the fine grid), the fixed one passes, and its properties hold.
#[test]
fn cosine_example_catches_the_missing_square_root() {
    let out = cosine_sampler::run();
    let mut blocks = out.split("\n\n");
    let buggy = blocks.next().unwrap();
    let fixed = blocks.next().unwrap();
    assert!(buggy.starts_with("cosine-missing-sqrt: FAIL"), "{out}");
    assert!(buggy.contains("marginal-y"), "{out}");
    assert!(buggy.contains("farthest from expectation"), "{out}");
    assert!(fixed.starts_with("cosine: pass"), "{out}");
    assert!(out.contains("pointwise properties Ok(\"ok\")"), "{out}");
    assert!(out.contains("∫pdf = Ok(\"1.0000000"), "{out}");
    assert!(out.contains("E[1/pdf] = 2π: Ok(Some(\"p ="), "{out}");
}

/// A pdf scaled by 1.1 integrates to 1.1: the chi-square's expected counts do not sum to N,
/// an outright failure at any sample count (here 10⁴); the macro's panic shows the tables.
#[test]
fn assert_sampler_panics_with_the_tables_on_a_scaled_pdf() {
    let scaled = UserSampler::new(
        "cosine-pdf-times-1.1",
        Domain::Hemisphere,
        |u: DVec2| cosine_sampler::cosine(false).sample(u),
        |w: DVec3| 1.1 * w.z.max(0.0) / PI,
    )
    .unwrap();
    let panic = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        mclab::assert_sampler!(scaled, 10_000, SEED)
    }));
    let msg = *panic.unwrap_err().downcast::<String>().unwrap();
    assert!(msg.contains("FAIL"), "{msg}");
    assert!(msg.contains("sum to"), "{msg}");
    mclab::assert_sampler!(cosine_sampler::cosine(false), 10_000, SEED);
}

/// Domains a sampler's closures do not fit are a typed error, not a panic.
#[test]
fn mismatched_closures_are_an_error() {
    let e = UserSampler::new("x", Domain::Hemisphere, |u: f64| (u, 1.0), |_: f64| 1.0)
        .err()
        .unwrap();
    assert!(e.to_string().starts_with("sample: must be"), "{e}");
}

/// Uniform on the disk of radius 1 with a sampler that misses the √ (samples crowd the
/// centre): caught at 10⁵. A sampler on the half disk with a pdf consistent with its own
/// samples (`1/(π/2)` on `y ≥ 0`) passes the chi-square — its claimed density is exactly
/// its samples' — but fails `E[1/pdf] = π` (the mean is π/2 with zero spread).
#[test]
fn disk_mutants() {
    let disk = |buggy: bool| {
        UserSampler::new(
            "disk",
            Domain::Disk { radius: 1.0 },
            move |u: DVec2| {
                let r = if buggy { u.x } else { u.x.sqrt() };
                let (s, c) = (2.0 * PI * u.y).sin_cos();
                (DVec2::new(r * c, r * s), 1.0 / PI)
            },
            |x: DVec2| {
                if x.length_squared() <= 1.0 {
                    1.0 / PI
                } else {
                    0.0
                }
            },
        )
        .unwrap()
    };
    assert!(disk(false).check_with(100_000, SEED).passed);
    assert!(!disk(true).check_with(100_000, SEED).passed);
    let half = UserSampler::new(
        "half-disk",
        Domain::Disk { radius: 1.0 },
        |u: DVec2| {
            let r = u.x.sqrt();
            let (s, c) = (PI * u.y).sin_cos();
            (DVec2::new(r * c, r * s), 2.0 / PI)
        },
        |x: DVec2| {
            if x.length_squared() <= 1.0 && x.y >= 0.0 {
                2.0 / PI
            } else {
                0.0
            }
        },
    )
    .unwrap();
    assert!(half.check_with(100_000, SEED).passed);
    assert!(matches!(
        check_inverse_pdf_mean(&half, 10_000, SEED),
        Err(PropertyFailure::InversePdfMean { .. })
    ));
    assert!(matches!(
        check_inverse_pdf_mean(&disk(false), 10_000, SEED),
        Ok(Some(_))
    ));
}

/// Pointwise mutants: a sample outside the support, a returned pdf that is not `pdf(x)`, a
/// wrong inverse, a zero pdf; and a pdf that does not integrate to 1.
#[test]
fn property_mutants() {
    let line = |x_of_u: fn(f64) -> f64, returned: fn(f64) -> f64, inv: fn(f64) -> f64| {
        UserSampler::new(
            "linear",
            Domain::Interval { min: 0.0, max: 1.0 },
            move |u: f64| (x_of_u(u), returned(x_of_u(u))),
            |x: f64| {
                if (0.0..=1.0).contains(&x) {
                    2.0 * x
                } else {
                    0.0
                }
            },
        )
        .unwrap()
        .with_invert(inv)
    };
    let good = line(f64::sqrt, |x| 2.0 * x, |x| x * x);
    for u in [1e-6, 0.25, 0.5, 0.999] {
        check_point(&good, u).unwrap();
    }
    assert_eq!(
        check_normalization(&good).map(|v| (v - 1.0).abs() < 1e-6),
        Ok(true)
    );
    let outside = line(|u| 1.5 * u.sqrt(), |x| 2.0 * x, |x| x * x);
    assert!(matches!(
        check_point(&outside, 0.9),
        Err(PropertyFailure::OutsideSupport { .. })
    ));
    let mismatch = line(f64::sqrt, |x| 2.0 * x + 0.01, |x| x * x);
    assert!(matches!(
        check_point(&mismatch, 0.5),
        Err(PropertyFailure::PdfMismatch { .. })
    ));
    let inverse = line(f64::sqrt, |x| 2.0 * x, |x| x);
    assert!(matches!(
        check_point(&inverse, 0.5),
        Err(PropertyFailure::InverseMismatch { .. })
    ));
    assert!(matches!(
        check_point(&good, 0.0),
        Err(PropertyFailure::BadPdf { .. })
    ));
    let unnormalized = UserSampler::new(
        "half-mass",
        Domain::Interval { min: 0.0, max: 1.0 },
        |u: f64| (u, 0.5),
        |_: f64| 0.5,
    )
    .unwrap();
    assert!(matches!(
        check_normalization(&unnormalized),
        Err(PropertyFailure::NotNormalized { .. })
    ));
}

/// Float32 rounding at a cone's rim: a sampler rounding its directions to `f32` lands a few
/// ulps outside the rim; the support test fails it in `F64` and accepts it in `F32`, where
/// the chi-square family passes at 10⁵.
#[test]
fn float32_cone_rim() {
    use mclab::harness::Precision;
    let cos_max = 0.8;
    let cone = |p: Precision| {
        UserSampler::new(
            "cone-f32",
            Domain::Cone {
                cos_theta_max: cos_max,
                axis: DVec3::Z,
            },
            move |u: DVec2| {
                let z = 1.0 - u.x * (1.0 - cos_max);
                let r = (1.0 - z * z).max(0.0).sqrt();
                let (s, c) = (2.0 * PI * u.y).sin_cos();
                let w = DVec3::new(r * c, r * s, z).as_vec3().as_dvec3();
                (w, 1.0 / (2.0 * PI * (1.0 - cos_max)))
            },
            move |w: DVec3| {
                if w.z >= cos_max - 1e-6 {
                    1.0 / (2.0 * PI * (1.0 - cos_max))
                } else {
                    0.0
                }
            },
        )
        .unwrap()
        .with_precision(p)
    };
    let strict = cone(Precision::F64).check_with(100_000, SEED);
    assert!(!strict.passed, "{strict}");
    assert!(strict.report.failure.is_some(), "{strict}");
    let f32 = cone(Precision::F32).check_with(100_000, SEED);
    assert!(f32.passed, "{f32}");
}

#[path = "../examples/mis_estimator.rs"]
mod mis_estimator;

/// The MIS example: the mixed-heuristics estimator (weights summing to less than 1 where
/// p₂ > p₁) is `biased` at 10⁶ samples on Sobol and on independent points; the balance
/// heuristic is `consistent` on both and agrees with uniform sampling run without an exact
/// value (two-sample z test, p ≥ 0.01).
#[test]
fn mis_example_catches_mixed_heuristics() {
    let out = mis_estimator::run();
    // Reasons are indented lines under their report.
    let lines: Vec<&str> = out.lines().filter(|l| !l.starts_with("  ")).collect();
    assert!(
        lines[0].starts_with("mis-mixed-heuristics on sobol") && lines[0].contains(": biased"),
        "{out}"
    );
    assert!(
        lines[1].starts_with("mis-mixed-heuristics on independent")
            && lines[1].contains(": biased"),
        "{out}"
    );
    assert!(
        lines[2].starts_with("mis-balance on sobol") && lines[2].contains(": consistent"),
        "{out}"
    );
    assert!(
        lines[3].starts_with("mis-balance on independent") && lines[3].contains(": consistent"),
        "{out}"
    );
    assert!(out.contains("(no exact value)"), "{out}");
    let p: f64 = lines[5].rsplit("p = ").next().unwrap().parse().unwrap();
    assert!(p >= 0.01, "{out}");
}

/// A closure estimator's verdict matches the built-in machinery: without an exact value it
/// neither passes nor fails a test.
#[test]
fn estimator_without_exact_is_not_a_verdict() {
    use mclab::harness::UserEstimator;
    use mclab::points::PointSet;
    let c = UserEstimator::new("half", 1, |u: &[f64]| u[0]).check(
        None,
        PointSet::Stratified,
        10_000,
        SEED,
    );
    assert!(!c.passed());
    assert_eq!(c.p_value(), 1.0);
    assert!((c.report.mean - 0.5).abs() < 0.01);
}
