//! Properties of the geometric warps over their whole parameter ranges: every sample is
//! finite and inside the support (`pdf(x) > 0`, equal to the density returned with it),
//! directions have unit length to 1e-12, and inverses recover `u` where they exist.
//!
//! Uniform inputs include the edges `0` and `1 − 2⁻⁵³` and tiny values.

use glam::{DVec2, DVec3};
use mclab::math::ONE_MINUS_EPSILON;
use mclab::warp::cone::UniformCone;
use mclab::warp::disk::{DiskArea, UniformDiskConcentric, UniformDiskPolar};
use mclab::warp::hemisphere::{CosineHemisphere, CosineHemisphereInversion, UniformHemisphere};
use mclab::warp::lobe::CosinePowerLobe;
use mclab::warp::rectangle::UniformParallelogram;
use mclab::warp::sphere::{SphereArea, SphereSolidAngle, UniformSphere};
use mclab::warp::triangle::UniformTriangle;
use mclab::warp::{MIN_RELATIVE_WIDTH, Sampled, Warp};
use proptest::prelude::*;
use proptest::test_runner::RngSeed;

/// The fixed seed of every property here: a failure reproduces on every run and machine.
const SEED: u64 = 0x5eed_9e0e;

fn config() -> ProptestConfig {
    ProptestConfig {
        rng_seed: RngSeed::Fixed(SEED),
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

const E: f64 = ONE_MINUS_EPSILON;

/// One coordinate of `u`: the edges, tiny values, and the whole interval.
fn coord() -> impl Strategy<Value = f64> {
    prop_oneof![
        1 => Just(0.0),
        1 => Just(E),
        1 => Just(0.5),
        1 => 0.0..1e-12f64,
        1 => 1.0 - 1e-12..1.0f64,
        5 => 0.0..1.0f64,
    ]
}

fn u2() -> impl Strategy<Value = DVec2> {
    (coord(), coord()).prop_map(|(x, y)| DVec2::new(x, y))
}

/// `10^e` for `e` uniform in `[lo, hi]`.
fn log_spread(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    (lo..=hi).prop_map(|e| 10f64.powf(e))
}

fn vec3(scale: f64) -> impl Strategy<Value = DVec3> {
    (-scale..scale, -scale..scale, -scale..scale).prop_map(|(x, y, z)| DVec3::new(x, y, z))
}

fn unit() -> impl Strategy<Value = DVec3> {
    prop_oneof![
        Just(DVec3::Z),
        Just(-DVec3::Z),
        Just(DVec3::X),
        vec3(1.0).prop_filter("non-zero", |v| v.length() > 1e-3)
    ]
}

/// A point: near the origin or up to 1e3 away.
fn point() -> impl Strategy<Value = DVec3> {
    prop_oneof![vec3(1.0), vec3(1e3)]
}

/// A length from 1e-7 to 1e3.
fn size() -> impl Strategy<Value = f64> {
    prop_oneof![Just(1e-7), Just(1e3), log_spread(-7.0, 3.0)]
}

fn check_direction(s: Sampled<DVec3>, pdf: f64) -> Result<(), TestCaseError> {
    prop_assert!(s.x.is_finite(), "x = {}", s.x);
    prop_assert!(
        (s.x.length() - 1.0).abs() <= 1e-12,
        "|x| − 1 = {}",
        s.x.length() - 1.0
    );
    check_density(s, pdf)
}

fn check_density<X: std::fmt::Debug>(s: Sampled<X>, pdf: f64) -> Result<(), TestCaseError> {
    prop_assert!(
        s.pdf.is_finite() && s.pdf > 0.0,
        "sample pdf {} at {:?}",
        s.pdf,
        s.x
    );
    prop_assert!(pdf.is_finite() && pdf > 0.0, "pdf(x) = {pdf} at {:?}", s.x);
    prop_assert!(
        (pdf - s.pdf).abs() <= 1e-12 * s.pdf,
        "pdf(x) {pdf} vs {}",
        s.pdf
    );
    Ok(())
}

fn circ(a: f64, b: f64) -> f64 {
    let d = (a - b).abs();
    d.min(1.0 - d)
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn uniform_sphere_and_hemispheres(u in u2()) {
        let s = UniformSphere.sample(u);
        check_direction(s, UniformSphere.pdf(s.x))?;
        let s = UniformHemisphere.sample(u);
        check_direction(s, UniformHemisphere.pdf(s.x))?;
        prop_assert!(s.x.z >= 0.0);
        let back = UniformHemisphere.invert(s.x).unwrap();
        prop_assert!((back.x - u.x).abs() < 1e-9);
        let s = CosineHemisphere.sample(u);
        check_direction(s, CosineHemisphere.pdf(s.x))?;
        prop_assert!((s.x.z / s.pdf - std::f64::consts::PI).abs() < 1e-14);
        let back = CosineHemisphere.invert(s.x).unwrap();
        prop_assert!((back - u).length() < 1e-9 || u == DVec2::splat(0.5), "{u} {back}");
        let s = CosineHemisphereInversion.sample(u);
        check_direction(s, CosineHemisphereInversion.pdf(s.x))?;
        prop_assert!((s.x.z / s.pdf - std::f64::consts::PI).abs() < 1e-14);
        let back = CosineHemisphereInversion.invert(s.x).unwrap();
        prop_assert!((back.x - u.x).abs() < 1e-9);
        prop_assert!(u.x < 1e-12 || circ(back.y, u.y) < 1e-9, "{u} {back}");
    }

    #[test]
    fn uniform_cone_by_cos_theta_max(
        u in u2(),
        c in prop_oneof![
            Just(-1.0),
            Just(1.0 - 1e-14),
            -1.0..=(1.0 - 1e-14),
            log_spread(-14.0, 2f64.log10()).prop_map(|v| (1.0 - v).clamp(-1.0, 1.0 - 1e-14)),
        ],
    ) {
        let cone = UniformCone::new(c).unwrap();
        let s = cone.sample(u);
        check_direction(s, cone.pdf(s.x))?;
        let back = cone.invert(s.x).unwrap();
        prop_assert!((back.x - u.x).abs() < 1e-9, "{u} {back}");
    }

    #[test]
    fn uniform_cone_by_one_minus_cos(
        u in u2(),
        v in prop_oneof![Just(f64::MIN_POSITIVE), Just(2.0), log_spread(-300.0, 2f64.log10())],
    ) {
        let cone = UniformCone::from_one_minus_cos(v.min(2.0)).unwrap();
        let s = cone.sample(u);
        check_direction(s, cone.pdf(s.x))?;
        let back = cone.invert(s.x).unwrap();
        prop_assert!((back.x - u.x).abs() < 1e-9, "{u} {back}");
    }

    /// The support's edge is sharp at every cap size: `1 − cos θ = v(1 ± 1e-6)` is
    /// outside / inside, even where `cos θ` itself rounds to 1.
    #[test]
    fn uniform_cone_edge_is_sharp(
        v in prop_oneof![Just(1e-300), Just(1.9), log_spread(-300.0, 1.9f64.log10())],
        phi in 0.0..std::f64::consts::TAU,
    ) {
        let cone = UniformCone::from_one_minus_cos(v.min(1.9)).unwrap();
        let v = cone.one_minus_cos_theta_max();
        for (w, inside) in [(v * (1.0 + 1e-6), false), (v * (1.0 - 1e-6), true)] {
            let st = (w * (2.0 - w)).sqrt();
            let x = DVec3::new(st * phi.cos(), st * phi.sin(), 1.0 - w);
            prop_assert_eq!(cone.pdf(x) > 0.0, inside, "v={} w={}", v, w);
        }
    }

    #[test]
    fn cosine_power_lobe(
        u in u2(),
        n in prop_oneof![Just(0.0), Just(1.0), Just(1e4), 0.0..=1e4, log_spread(-3.0, 4.0)],
        axis in unit(),
    ) {
        let lobe = CosinePowerLobe::new(n.min(1e4), axis).unwrap();
        let s = lobe.sample(u);
        check_direction(s, lobe.pdf(s.x))?;
        prop_assert!(s.x.dot(lobe.axis()) >= 0.0);
        let back = lobe.invert(s.x).unwrap();
        prop_assert!((back.x - u.x).abs() < 1e-9, "{u} {back}");
    }

    #[test]
    fn sphere_solid_angle(
        u in u2(),
        reference in point(),
        dir in unit(),
        d in prop_oneof![Just(1.0), Just(1e6), log_spread(-3.0, 6.0)],
        ratio in prop_oneof![Just(1e-7), Just(0.999_999), log_spread(-7.0, -1e-6)],
    ) {
        let center = reference + dir.normalize() * d;
        let radius = ratio * (center - reference).length();
        let ssa = SphereSolidAngle::new(reference, center, radius).unwrap();
        let s = ssa.sample(u);
        check_direction(s, ssa.pdf(s.x))?;
        // A world direction resolves `u.x ∝ θ²/θmax²` to about `16ε/sin θmax`.
        let back = ssa.invert(s.x).unwrap();
        let tol = 1e-9f64.max(32.0 * f64::EPSILON / ratio);
        prop_assert!((back.x - u.x).abs() < tol, "{u} {back}");
        prop_assert!(s.x.dot(ssa.axis()) > 0.0);
    }

    #[test]
    fn sphere_area(u in u2(), center in point(), radius in size()) {
        let sa = SphereArea::new(center, radius);
        // Narrower than 5·10⁻¹⁰ of its distance: refused (points on it are not resolved).
        if radius < MIN_RELATIVE_WIDTH * center.length() {
            prop_assert!(sa.is_err());
            return Ok(());
        }
        let sa = sa.unwrap();
        let s = sa.sample(u);
        prop_assert!(s.x.is_finite());
        check_density(s, sa.pdf(s.x))?;
        prop_assert!(sa.invert(s.x).is_some());
    }

    #[test]
    fn disks(u in u2(), center in point(), normal in unit(), radius in size()) {
        let polar = UniformDiskPolar::new(radius).unwrap();
        let s = polar.sample(u);
        prop_assert!(s.x.is_finite());
        check_density(s, polar.pdf(s.x))?;
        let conc = UniformDiskConcentric::new(radius).unwrap();
        let s = conc.sample(u);
        prop_assert!(s.x.is_finite());
        check_density(s, conc.pdf(s.x))?;
        let back = conc.invert(s.x).unwrap();
        prop_assert!((back - u).length() < 1e-9 || u == DVec2::splat(0.5), "{u} {back}");
        let disk = DiskArea::new(center, normal, radius);
        if radius < MIN_RELATIVE_WIDTH * center.length() {
            prop_assert!(disk.is_err());
            return Ok(());
        }
        let disk = disk.unwrap();
        let s = disk.sample(u);
        prop_assert!(s.x.is_finite());
        check_density(s, disk.pdf(s.x))?;
        prop_assert!(disk.invert(s.x).is_some());
    }

    #[test]
    fn triangles(
        u in u2(),
        offset in point(),
        scale in size(),
        a in vec3(1.0), b in vec3(1.0), c in vec3(1.0),
    ) {
        let t = UniformTriangle::new(offset + scale * a, offset + scale * b, offset + scale * c);
        prop_assume!(t.is_ok());
        let t = t.unwrap();
        let s = t.sample(u);
        prop_assert!(s.x.is_finite());
        check_density(s, t.pdf(s.x))?;
        prop_assert!(t.invert(s.x).is_some());
    }

    #[test]
    fn parallelograms(
        u in u2(),
        center in point(),
        scale in size(),
        eu in vec3(1.0), ev in vec3(1.0),
    ) {
        let r = UniformParallelogram::new(center, scale * eu, scale * ev);
        prop_assume!(r.is_ok());
        let r = r.unwrap();
        let s = r.sample(u);
        prop_assert!(s.x.is_finite());
        check_density(s, r.pdf(s.x))?;
        prop_assert!(r.invert(s.x).is_some());
    }
}
