//! Properties of the spherical-polygon, 1D, tabulated and alias warps (proptest): finite
//! output inside the support (pdf > 0 at the sample), the returned pdf equal to `pdf(x)`,
//! unit directions, and round trips of the 1D inverses, over the parameters' valid ranges,
//! with `u` strategies that include `0` and `1 − 2⁻⁵³`.

use glam::{DVec2, DVec3};
use mclab::math::{Frame, ONE_MINUS_EPSILON};
use mclab::warp::Warp;
use mclab::warp::alias::AliasTable;
use mclab::warp::interval::{Linear, Tent, TruncatedExponential};
use mclab::warp::spherical_rectangle::SphericalRectangle;
use mclab::warp::spherical_triangle::SphericalTriangle;
use mclab::warp::tabulated::{Tabulated1D, Tabulated2D};
use proptest::prelude::*;
use proptest::test_runner::RngSeed;

/// The fixed seed of every property here.
const SEED: u64 = 0x5eed_7ab1;

fn config() -> ProptestConfig {
    ProptestConfig {
        cases: 512,
        rng_seed: RngSeed::Fixed(SEED),
        failure_persistence: None,
        max_global_rejects: 1 << 20,
        ..ProptestConfig::default()
    }
}

/// `u ∈ [0, 1)` with the ends and the middle as explicit cases.
fn unit() -> impl Strategy<Value = f64> {
    prop_oneof![
        1 => Just(0.0),
        1 => Just(ONE_MINUS_EPSILON),
        1 => Just(0.5),
        6 => 0.0..1.0f64,
    ]
}

fn unit2() -> impl Strategy<Value = DVec2> {
    (unit(), unit()).prop_map(|(a, b)| DVec2::new(a, b))
}

/// `10^e` for `e` uniform in `[lo, hi]`.
fn log_uniform(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    (lo..=hi).prop_map(|e| 10f64.powf(e))
}

fn unit_vector() -> impl Strategy<Value = DVec3> {
    (-1.0..1.0f64, 0.0..std::f64::consts::TAU).prop_map(|(z, phi)| {
        let r = (1.0 - z * z).max(0.0).sqrt();
        DVec3::new(r * phi.cos(), r * phi.sin(), z)
    })
}

/// Table values: non-negative with many exact zeros.
fn table(max_len: usize) -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec(
        prop_oneof![2 => Just(0.0), 3 => 0.0..10.0f64, 1 => 1e-12..1e-6f64],
        1..=max_len,
    )
}

fn check_direction(w: DVec3, pdf: f64, pdf_at: f64) -> Result<(), TestCaseError> {
    prop_assert!(w.is_finite(), "direction {w}");
    prop_assert!(
        (w.length() - 1.0).abs() <= 1e-12,
        "|w| − 1 = {:e}",
        w.length() - 1.0
    );
    prop_assert!(pdf.is_finite() && pdf > 0.0, "pdf {pdf}");
    prop_assert!(
        (pdf_at - pdf).abs() <= 1e-12 * pdf,
        "pdf(x) {pdf_at} vs {pdf}"
    );
    Ok(())
}

fn check_1d<W: Warp<U = f64, X = f64>>(
    w: &W,
    u: f64,
    support: (f64, f64),
) -> Result<(), TestCaseError> {
    let s = w.sample(u);
    prop_assert!(
        s.x.is_finite() && s.x >= support.0 && s.x <= support.1,
        "x = {}",
        s.x
    );
    prop_assert!(s.pdf.is_finite() && s.pdf > 0.0, "pdf {}", s.pdf);
    prop_assert!((w.pdf(s.x) - s.pdf).abs() <= 1e-12 * s.pdf);
    let back = w.invert(s.x).expect("inverse inside the support");
    prop_assert!((back - u).abs() <= 1e-9, "u {u} back {back}");
    Ok(())
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn spherical_triangle(
        dir in unit_vector(),
        d in log_uniform(-3.0, 3.0),
        s in log_uniform(-5.0, 0.0),
        offsets in prop::array::uniform3((-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64)),
        reference in (-10.0..10.0f64, -10.0..10.0f64, -10.0..10.0f64),
        u in unit2(),
    ) {
        let reference = DVec3::new(reference.0, reference.1, reference.2);
        let centre = reference + d * dir;
        let [a, b, c] = offsets.map(|(x, y, z)| centre + d * s * DVec3::new(x, y, z));
        let Ok(t) = SphericalTriangle::new(reference, a, b, c) else {
            return Err(TestCaseError::reject("degenerate triangle"));
        };
        prop_assert!(t.solid_angle().is_finite() && t.solid_angle() > 0.0);
        let x = t.sample(u);
        check_direction(x.x, x.pdf, t.pdf(x.x))?;
        prop_assert!(t.invert(x.x).is_some_and(|v| v.is_finite()));
    }

    #[test]
    fn spherical_rectangle(
        dir in unit_vector(),
        normal in unit_vector(),
        d in log_uniform(-3.0, 3.0),
        s in log_uniform(-5.0, 0.0),
        aspect in log_uniform(-1.0, 1.0),
        reference in (-10.0..10.0f64, -10.0..10.0f64, -10.0..10.0f64),
        u in unit2(),
    ) {
        let reference = DVec3::new(reference.0, reference.1, reference.2);
        let f = Frame::from_z(normal);
        let (eu, ev) = (f.x * d * s, f.y * d * s * aspect);
        let r = SphericalRectangle::new(reference, reference + d * dir, eu, ev);
        let Ok(r) = r else {
            return Err(TestCaseError::reject("reference in the plane"));
        };
        let x = r.sample(u);
        check_direction(x.x, x.pdf, r.pdf(x.x))?;
        prop_assert!(r.invert(x.x).is_some_and(|v| v.is_finite()));
    }

    #[test]
    fn linear(
        a in prop_oneof![Just(0.0), log_uniform(-300.0, 300.0)],
        b in prop_oneof![Just(0.0), log_uniform(-300.0, 300.0)],
        u in unit(),
    ) {
        prop_assume!(a > 0.0 || b > 0.0);
        let l = Linear::new(a, b).unwrap();
        check_1d(&l, u, l.support())?;
    }

    #[test]
    fn tent(radius in log_uniform(-6.0, 6.0), u in unit()) {
        let t = Tent::new(radius).unwrap();
        check_1d(&t, u, t.support())?;
    }

    #[test]
    fn truncated_exponential(
        rate in log_uniform(-6.0, 6.0),
        product in prop_oneof![Just(f64::INFINITY), log_uniform(-12.0, 6.0)],
        u in unit(),
    ) {
        let e = TruncatedExponential::new(rate, product / rate).unwrap();
        check_1d(&e, u, e.support())?;
    }

    #[test]
    fn tabulated_1d(
        values in table(64),
        min in -10.0..10.0f64,
        width in log_uniform(-3.0, 3.0),
        u in unit(),
    ) {
        let all_zero = values.iter().all(|&v| v == 0.0);
        if all_zero {
            prop_assert!(Tabulated1D::new(&values, min, min + width).is_err());
            return Ok(());
        }
        let t = Tabulated1D::new(&values, min, min + width).unwrap();
        let (lo, hi) = t.support();
        check_1d(&t, u, (lo, hi))?;
        let n = values.len();
        let i = (((t.sample(u).x - lo) / (hi - lo) * n as f64) as usize).min(n - 1);
        prop_assert!(values[i] > 0.0, "zero bin {i} sampled");
    }

    #[test]
    fn tabulated_2d(
        (nu, nv, values) in (1usize..=8, 1usize..=8).prop_flat_map(|(nu, nv)| {
            let value = prop_oneof![2 => Just(0.0), 3 => 0.0..10.0f64];
            (Just(nu), Just(nv), prop::collection::vec(value, nu * nv))
        }),
        u in unit2(),
    ) {
        let t = Tabulated2D::new(&values, nu, nv).unwrap();
        let s = t.sample(u);
        prop_assert!(s.x.is_finite() && s.x.min_element() >= 0.0 && s.x.max_element() < 1.0);
        prop_assert!(s.pdf.is_finite() && s.pdf > 0.0);
        prop_assert!((t.pdf(s.x) - s.pdf).abs() <= 1e-12 * s.pdf);
        let back = t.invert(s.x).unwrap();
        prop_assert!((back - u).abs().max_element() <= 1e-9, "u {u} back {back}");
    }

    #[test]
    fn alias(weights in table(64), u in unit()) {
        prop_assume!(weights.iter().any(|&w| w > 0.0));
        let t = AliasTable::new(&weights).unwrap();
        let (i, pmf, r) = t.sample_remapped(u);
        prop_assert!(i < weights.len() && weights[i] > 0.0);
        prop_assert!(pmf > 0.0 && pmf == t.pdf(i));
        prop_assert!((0.0..1.0).contains(&r));
        let total: f64 = weights.iter().sum();
        prop_assert!((pmf - weights[i] / total).abs() <= 1e-14 * pmf);
    }
}
