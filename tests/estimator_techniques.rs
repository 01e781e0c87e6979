//! Techniques: the density a technique reports for a sample equals its `pdf` at the sampled
//! direction (what MIS relies on), and every sampled direction is a unit vector.

use glam::{DVec2, DVec3};
use mclab::case::{DiskLight, LightCase, PolygonLight, SphereLight};
use mclab::estimator::technique::{Technique, triangulate};
use mclab::points::stream::{batch_rng, uniform};

const SEED: u64 = 0x5eed_0006;

fn check<C: LightCase>(light: &C, t: &Technique, label: &str) {
    let mut rng = batch_rng(SEED, 0);
    let mut hits = 0;
    for _ in 0..20_000 {
        let u = DVec2::new(uniform(&mut rng), uniform(&mut rng));
        let s = t.sample(light, u);
        assert!((s.wi.length() - 1.0).abs() < 1e-12, "{label}");
        if s.value > 0.0 {
            hits += 1;
            let p = t.pdf(light, s.wi);
            // An area technique's solid-angle density d²/(A·cos θ′) at a sampled point and at
            // the re-intersected point differ by the rounding of the intersection, whose
            // discriminant ∝ cos²θ′ makes cos θ′ uncertain by ≈ ε/cos²θ′ relative near a
            // sphere's silhouette (measured: 1.5e-9 at cos θ′ = 3.9e-4 = √(ε/1.5e-9)):
            // allow 64ε/cos²θ′ beside 1e-9.
            let cos_light = light.intersect(s.wi).map_or(1.0, |h| h.cos_light.abs());
            let tol = 1e-9 + 64.0 * f64::EPSILON / (cos_light * cos_light).max(1e-300);
            assert!(
                (p - s.pdf).abs() <= tol * s.pdf,
                "{label}: sampled pdf {} vs pdf(wi) {p}, cos θ′ = {cos_light:e}",
                s.pdf
            );
        }
    }
    assert!(hits > 1000, "{label}: {hits} hits");
}

#[test]
fn sampled_densities_agree_with_pdf() {
    let disk = DiskLight::new(
        DVec3::new(0.3, 0.0, 1.5),
        DVec3::new(-0.6, 0.2, -1.0),
        0.6,
        1.0,
        DVec3::Z,
    )
    .unwrap();
    check(&disk, &Technique::disk_area(&disk).unwrap(), "disk area");
    check(&disk, &Technique::cosine_hemisphere(DVec3::Z), "cosine");
    check(&disk, &Technique::uniform_hemisphere(DVec3::Z), "uniform");
    let sphere = SphereLight::new(DVec3::new(1.0, 0.5, 2.0), 0.7, 1.0, DVec3::Z).unwrap();
    check(
        &sphere,
        &Technique::sphere_area(&sphere).unwrap(),
        "sphere area",
    );
    check(
        &sphere,
        &Technique::sphere_cone(&sphere).unwrap(),
        "sphere cone",
    );
    for v in [
        "-0.5,-0.5,2;-0.5,0.5,2;0.5,0.5,2;0.5,-0.5,2",
        "0,0,1;0,1,1;0.5,1,1;0.5,0.5,1;1,0.5,1;1,0,1",
        "0,0,1;0.2,0.9,1.1;0.8,0.1,1.2",
    ] {
        let verts = mclab::params::Params::from_pairs([("vertices", v)])
            .vertices_or("vertices", &[])
            .unwrap();
        let poly = PolygonLight::new(verts, 1.0, DVec3::Z).unwrap();
        check(&poly, &Technique::polygon_area(&poly).unwrap(), v);
        check(&poly, &Technique::polygon_solid_angle(&poly).unwrap(), v);
    }
}

#[test]
fn ear_clipping_covers_a_non_convex_polygon_exactly() {
    let verts = mclab::params::Params::from_pairs([(
        "vertices",
        "0,0,1;0,1,1;0.5,1,1;0.5,0.5,1;1,0.5,1;1,0,1",
    )])
    .vertices_or("vertices", &[])
    .unwrap();
    let poly = PolygonLight::new(verts, 1.0, DVec3::Z).unwrap();
    let tris = triangulate(&poly).unwrap();
    assert_eq!(tris.len(), 4);
    let area: f64 = tris
        .iter()
        .map(|[a, b, c]| 0.5 * (*b - *a).cross(*c - *a).length())
        .sum();
    assert!(
        (area - poly.area()).abs() < 1e-14,
        "{area} vs {}",
        poly.area()
    );
    for [a, b, c] in &tris {
        // Wound as the polygon: the triangle normal is the polygon's.
        assert!((*b - *a).cross(*c - *a).normalize().dot(poly.normal()) > 0.999_999);
    }
}

#[test]
fn the_area_fast_path_equals_value_over_pdf() {
    let disk = DiskLight::new(
        DVec3::new(0.3, 0.0, 1.5),
        DVec3::new(-0.6, 0.2, -1.0),
        0.6,
        1.0,
        DVec3::new(0.2, 0.1, 1.0),
    )
    .unwrap();
    let sphere = SphereLight::new(DVec3::new(2.0, 0.0, 0.3), 0.8, 1.0, DVec3::Z).unwrap();
    let verts = mclab::params::Params::from_pairs([("vertices", "1,-0.5,-0.3;1,0,0.8;1,0.5,-0.3")])
        .vertices_or("vertices", &[])
        .unwrap();
    let poly = PolygonLight::new(verts, 1.0, DVec3::Z).unwrap();
    let mut rng = batch_rng(SEED, 1);
    let mut compare = |light: &dyn LightCase, t: &Technique| {
        let mut nonzero = 0;
        for _ in 0..10_000 {
            let u = DVec2::new(uniform(&mut rng), uniform(&mut rng));
            let s = t.sample(light, u);
            let slow = mclab::estimator::ratio(s.value, s.pdf);
            let fast = t.estimate(light, u);
            assert!(
                (fast - slow).abs() <= 1e-12 * slow.abs(),
                "{fast} vs {slow}"
            );
            nonzero += usize::from(fast > 0.0);
        }
        assert!(nonzero > 1000);
    };
    compare(&disk, &Technique::disk_area(&disk).unwrap());
    compare(&sphere, &Technique::sphere_area(&sphere).unwrap());
    compare(&poly, &Technique::polygon_area(&poly).unwrap());
}

/// The batch loop of every estimator (`Estimator::accumulate`, vectorised for area sampling
/// of disks and parallelograms) gives the same bits as `eval` point by point, summarised
/// by `Moments::from_batch`: on the default disk, an oblique disk, a rectangle, a triangle
/// and a sphere, at the corners of `[0,1)²` and 4093 random points.
#[test]
fn batch_accumulate_matches_eval_point_by_point() {
    use mclab::catalog::{cases, estimators};
    use mclab::estimator::Tally;
    use mclab::math::ONE_MINUS_EPSILON;
    use mclab::params::Params;
    use mclab::stats::moments::Moments;
    let configs: [(&str, &[&str]); 5] = [
        ("disk", &[]),
        (
            "disk",
            &["center=0.7,0.2,2", "normal=0.3,-0.2,-1", "radius=0.9"],
        ),
        ("polygon", &[]),
        ("polygon", &["vertices=-1,-1,2;1,-1,2;0,1,2.5"]),
        ("sphere", &[]),
    ];
    let e = ONE_MINUS_EPSILON;
    let mut rng = batch_rng(SEED, 77);
    let mut points = vec![0.0, 0.0, e, e, 0.0, e, e, 0.0, 0.5, 0.5];
    points.extend((0..2 * 4093).map(|_| uniform(&mut rng)));
    for (case, kv) in configs {
        let params = Params::parse(kv).unwrap();
        let c = cases::build(case, &params).unwrap();
        for name in estimators::applicable_names(&c) {
            let est = estimators::build(&c, name, &params).unwrap();
            let d = est.dims();
            let pts = &points[..points.len() / d * d];
            let mut t = Tally::default();
            est.accumulate(pts, &mut t);
            let ys: Vec<f64> = pts.chunks_exact(d).map(|u| est.eval(u)).collect();
            let want = Moments::from_batch(&ys);
            assert_eq!(t.moments, want, "{case} {kv:?} {name}");
        }
    }
}
