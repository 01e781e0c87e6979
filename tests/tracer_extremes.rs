//! Extremes: lights down to 1e-6 of their distance, grazing camera rays (89.99°), point
//! lights, and uniform input at `0` and `1 − 2⁻⁵³`: no NaN or Inf anywhere, and estimates
//! consistent (with the exact point-light limit, and with each other at α = 0.01,
//! Šidák-corrected within each test).

use glam::{DVec2, DVec3};
use mclab::math::ONE_MINUS_EPSILON;
use mclab::stats::mean_test::two_sided_p;
use mclab::stats::sidak::sidak_alpha;
use mclab::tracer::integrator::{Integrator, IntegratorKind, Mutant};
use mclab::tracer::material::{Bsdf, Material};
use mclab::tracer::render::{Rendered, render};
use mclab::tracer::scene::Scene;
use std::path::Path;

const SEED: u64 = 0x5eed_e7e0;
const FAMILY_ALPHA: f64 = 0.01;

fn scene(lights: &str, camera: &str) -> Scene {
    scene_with(
        lights,
        camera,
        "{ type = \"phong\", exponent = 50.0, albedo = 0.8, two_sided = true }",
    )
}

fn scene_with(lights: &str, camera: &str, blocker: &str) -> Scene {
    let text = format!(
        r#"
[camera]
{camera}
fov_deg = 45.0
width = 16
height = 16

[[shape]]
name = "ground"
type = "rectangle"
center = [0.0, 0.0, 0.0]
edge_u = [40.0, 0.0, 0.0]
edge_v = [0.0, 40.0, 0.0]
material = {{ type = "diffuse", albedo = 0.5 }}

[[shape]]
name = "blocker"
type = "rectangle"
center = [0.0, 0.0, 1.0]
edge_u = [1.0, 0.0, 0.0]
edge_v = [0.0, 1.0, 0.0]
material = {blocker}

{lights}
"#
    );
    Scene::from_toml(&text, &[], Path::new(".")).unwrap()
}

const CAMERA: &str = "eye = [0.0, -4.0, 2.6]\nlook_at = [0.0, 0.0, 0.0]";

fn run(scene: &Scene, kind: IntegratorKind, spp: u64) -> Rendered {
    let it = Integrator {
        kind,
        settings: scene.settings,
        mutant: Mutant::None,
    };
    let r = render(scene, &it, spp, SEED, &|| {});
    for p in &r.film.pixels {
        assert!(
            p.mean().is_finite() && p.mean() >= 0.0 && p.m2().is_finite() && p.m2() >= 0.0,
            "{}: pixel {p:?}",
            kind.name()
        );
    }
    r
}

/// A sphere light of radius `r = 3e-6` (1e-6 of its distance 3) and emission `I/(πr²)` has
/// exactly the irradiance of a point light of intensity `I` wherever it is wholly above the
/// horizon: `E = πL sin²α cos θ = I cos θ/d²`. With the same streams the `light` images
/// of a diffuse scene agree pixel by pixel to 1e-6 relative (a glossy lobe would vary by
/// about `exponent·tan α·r/d` over the light's cone, so the blocker is diffuse here).
#[test]
fn tiny_sphere_light_matches_the_point_light() {
    let (i, r) = (5.0, 3e-6);
    let le = i / (std::f64::consts::PI * r * r);
    let diffuse = "{ type = \"diffuse\", albedo = 0.5, two_sided = true }";
    let sphere = scene_with(
        &format!(
            "[[shape]]\nname = \"light\"\ntype = \"sphere\"\ncenter = [0.3, 0.2, 3.0]\nradius = {r:e}\nemission = {le:e}"
        ),
        CAMERA,
        diffuse,
    );
    let point = scene_with(
        &format!(
            "[[light]]\nname = \"lamp\"\ntype = \"point\"\nposition = [0.3, 0.2, 3.0]\nintensity = {i}"
        ),
        CAMERA,
        diffuse,
    );
    for kind in [
        IntegratorKind::Light,
        IntegratorKind::Nee,
        IntegratorKind::Mis,
    ] {
        let a = run(&sphere, kind, 4);
        let b = run(&point, kind, 4);
        let mut lit = 0;
        for (pa, pb) in a.film.pixels.iter().zip(&b.film.pixels) {
            if kind == IntegratorKind::Light {
                assert!(
                    (pa.mean() - pb.mean()).abs() <= 1e-6 * pb.mean().max(1e-300),
                    "{}: {} vs {}",
                    kind.name(),
                    pa.mean(),
                    pb.mean()
                );
            }
            lit += (pb.mean() > 0.0) as u32;
        }
        assert!(lit > 100, "too few lit pixels to be a test: {lit}");
        // nee and mis (with indirect light through the glossy blocker): the two images agree
        // as a whole within their error bars.
        let (sa, sb) = (a.film.stats(), b.film.stats());
        let z = (sa.mean - sb.mean)
            / (sa.variance_of_mean + sb.variance_of_mean)
                .sqrt()
                .max(1e-300);
        let alpha = sidak_alpha(FAMILY_ALPHA, 3);
        assert!(
            two_sided_p(z) >= alpha,
            "{}: {} vs {}",
            kind.name(),
            sa.mean,
            sb.mean
        );
    }
}

/// Disk and rectangle lights 1e-6 of their distance across, and a point light: finite
/// everywhere, and light, nee and mis agree on the image mean.
#[test]
fn tiny_area_lights_and_point_lights_are_finite_and_consistent() {
    let lights = [
        "[[shape]]\nname = \"light\"\ntype = \"disk\"\ncenter = [0.0, 0.0, 3.0]\nnormal = [0.0, 0.0, -1.0]\nradius = 3e-6\nemission = 1e11",
        "[[shape]]\nname = \"light\"\ntype = \"rectangle\"\ncenter = [0.0, 0.0, 3.0]\nedge_u = [3e-6, 0.0, 0.0]\nedge_v = [0.0, -3e-6, 0.0]\nemission = 1e11",
        "[[shape]]\nname = \"light\"\ntype = \"triangle\"\nvertices = [[0.0, 0.0, 3.0], [0.0, 3e-6, 3.0], [3e-6, 0.0, 3.0]]\nemission = 1e11",
        "[[light]]\ntype = \"point\"\nposition = [0.0, 0.0, 3.0]\nintensity = 3.0",
    ];
    let alpha = sidak_alpha(FAMILY_ALPHA, 2 * lights.len());
    for l in lights {
        let s = scene(l, CAMERA);
        let light = run(&s, IntegratorKind::Light, 8).film.stats();
        assert!(light.mean > 0.0, "{l}: black image");
        for kind in [IntegratorKind::Nee, IntegratorKind::Mis] {
            // Full depth: finite (checked in `run`); nee/mis add indirect light, so compare
            // their direct part (max_depth = 1) with `light`.
            run(&s, kind, 8);
            let mut s1 = s.clone();
            s1.settings.max_depth = 1;
            let d = run(&s1, kind, 8).film.stats();
            let z = (d.mean - light.mean)
                / (d.variance_of_mean + light.variance_of_mean)
                    .sqrt()
                    .max(1e-300);
            assert!(
                two_sided_p(z) >= alpha,
                "{l} {}: {} vs {}",
                kind.name(),
                d.mean,
                light.mean
            );
        }
        for kind in [IntegratorKind::Hemisphere, IntegratorKind::Bsdf] {
            run(&s, kind, 2);
        }
    }
}

/// A camera 3 mm above the ground looking 20 m away: rays at 89.99° to the normal.
#[test]
fn grazing_camera_rays_stay_finite() {
    let s = scene(
        "[[shape]]\nname = \"light\"\ntype = \"disk\"\ncenter = [0.0, 0.0, 3.0]\nnormal = [0.0, 0.0, -1.0]\nradius = 0.5\nemission = 10.0",
        "eye = [0.0, -20.0, 0.003]\nlook_at = [0.0, 0.0, 0.0]",
    );
    let grazing = (0.003f64 / 20.0).atan().to_degrees();
    assert!(90.0 - grazing > 89.99);
    for kind in IntegratorKind::ALL {
        let r = run(&s, kind, 4);
        // Hemisphere and BSDF sampling rarely hit a light this far away at 4 spp.
        if matches!(
            kind,
            IntegratorKind::Light | IntegratorKind::Nee | IntegratorKind::Mis
        ) {
            assert!(r.film.stats().mean > 0.0, "{}", kind.name());
        }
    }
}

/// Every material samples finitely at `u = 0` and `u = 1 − 2⁻⁵³`, at normal and grazing
/// incidence.
#[test]
fn materials_at_the_ends_of_the_unit_square() {
    let e = ONE_MINUS_EPSILON;
    let materials = [
        Bsdf::Diffuse { albedo: 0.5 },
        Bsdf::Phong {
            albedo: 0.9,
            exponent: 0.0,
        },
        Bsdf::Phong {
            albedo: 0.9,
            exponent: 1e4,
        },
        Bsdf::Mirror { albedo: 1.0 },
        Bsdf::Dielectric { ior: 1.5 },
        Bsdf::Dielectric { ior: 1.0 / 1.5 },
    ];
    let grazing = DVec3::new(
        (89.99f64).to_radians().sin(),
        0.0,
        (89.99f64).to_radians().cos(),
    );
    for bsdf in materials {
        let m = Material {
            bsdf,
            two_sided: false,
        };
        for wo in [DVec3::Z, grazing] {
            for u in [
                DVec2::ZERO,
                DVec2::new(e, e),
                DVec2::new(0.0, e),
                DVec2::new(e, 0.0),
            ] {
                for uc in [0.0, e] {
                    if let Some(s) = m.sample(wo, DVec3::Z, u, uc) {
                        assert!(
                            s.wi.is_finite() && (s.wi.length() - 1.0).abs() < 1e-12,
                            "{bsdf:?} {u:?}"
                        );
                        assert!(
                            s.weight.is_finite() && s.weight >= 0.0,
                            "{bsdf:?} {u:?}: {}",
                            s.weight
                        );
                        assert!(
                            s.pdf.is_finite() && s.pdf > 0.0,
                            "{bsdf:?} {u:?}: {}",
                            s.pdf
                        );
                        let f = m.f(wo, s.wi, DVec3::Z);
                        let pdf = m.pdf(wo, s.wi, DVec3::Z);
                        assert!(f.is_finite() && pdf.is_finite(), "{bsdf:?} {u:?}");
                    }
                }
            }
        }
    }
}

/// At the largest emission and environment radiance accepted, every pixel's variance of
/// the mean fits the float32 variance image (at the former maximum, 1e30, 61 of 64 pixels
/// of a lit scene were `inf`), for every integrator; one past the maximum is refused.
#[test]
fn the_largest_emission_fits_the_float32_images() {
    use mclab::tracer::scene::MAX_EMITTED;
    let le = format!("{MAX_EMITTED:e}");
    let area = format!(
        "[[shape]]\nname = \"light\"\ntype = \"disk\"\ncenter = [0.0, 0.0, 3.0]\nnormal = [0.0, 0.0, -1.0]\nradius = 0.5\nemission = {le}"
    );
    let env = format!("[environment]\nradiance = {le}\nscale = 1.0");
    for lights in [area, env] {
        let s = scene(&lights, CAMERA);
        for kind in IntegratorKind::ALL {
            let r = run(&s, kind, 4);
            let v = r.film.variance_image();
            assert!(
                v.iter().all(|&x| (x as f32).is_finite()),
                "{lights} {}: {:?}",
                kind.name(),
                v.iter().fold(0.0f64, |a, &b| a.max(b))
            );
            assert!(r.film.pixels.iter().all(|p| (p.mean() as f32).is_finite()));
        }
    }
    let past = "[[shape]]\nname = \"light\"\ntype = \"disk\"\ncenter = [0.0, 0.0, 3.0]\nnormal = [0.0, 0.0, -1.0]\nradius = 0.5\nemission = 1e13";
    let text = format!("[camera]\n{CAMERA}\nfov_deg = 45.0\nwidth = 4\nheight = 4\n{past}\n");
    let e = Scene::from_toml(&text, &[], Path::new("."))
        .unwrap_err()
        .to_string();
    assert!(e.contains("emission") && e.contains("1e12"), "{e}");
    let env = "[environment]\nradiance = 1e12\nscale = 10.0";
    let text = format!("[camera]\n{CAMERA}\nfov_deg = 45.0\nwidth = 4\nheight = 4\n{env}\n");
    let e = Scene::from_toml(&text, &[], Path::new("."))
        .unwrap_err()
        .to_string();
    assert!(e.contains("environment.radiance·scale"), "{e}");
}
