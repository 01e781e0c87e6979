//! The exact relative variance per sample of the direct-only `light` integrator over the
//! fully lit pixels of a shadow scene: the theory beside the traced curve of
//! `variance-vs-light-size` (`theory_lit_rel_variance` on the `light` rows).
//!
//! # Formula
//!
//! In a lit pixel the `light` integrator's sample is `Y = (ρ/π)·Y_D(p)`: a camera ray
//! through a uniform point of the pixel's footprint (the box filter) meets the diffuse
//! ground (albedo `ρ`) at `p`, and one uniform point of the disk light (radius `r`, area
//! `A`, radiance `L`) gives `Y_D = L cos θ cos θ′ A/d²`, the light-area estimator of the
//! irradiance `E(p)` (nothing occludes the disk from a lit point). Over the pixel and the
//! light sample, with `E[Y_D²](p) = A L² ∫_D cos²θ cos²θ′/d⁴ dA`,
//!
//! `m = (ρ/π) E_pixel[E(p)]`,  `s² = (ρ/π)² E_pixel[E[Y_D²](p)] − m²`,
//!
//! the per-sample variance `s²` holding both the footprint's spread of `E` and the light
//! sample's. The region's value is `mean(s²)/mean(m)²` over its pixels, as the region
//! columns are computed from the render. `E(p)` is the disk's exact irradiance (Howell
//! B-14, [`crate::case::DiskLight`]); the pixel average is a 4 × 4 Gauss–Legendre rule over
//! the footprint and `∫_D` a Gauss–Legendre (radius, 12 nodes) × trapezoid (angle, 24
//! nodes) rule, both exponentially accurate for these smooth integrands (the tests check
//! the disk rule's `E[Y_D²]` against the adaptive quadrature of
//! [`crate::experiment::exact_variance`] to `10⁻¹¹` relative). Hemisphere and mis add paths after a bounce (light from the blocker and the
//! ground), which no closed form covers: they get no theory.

use crate::case::DiskLight;
use crate::math::{PI, TWO_PI};
use crate::tracer::scene::Scene;
use crate::tracer::shape::Shape;
use glam::{DVec2, DVec3};

/// A quadrature node and its weight.
pub type Node = (f64, f64);

/// Gauss–Legendre nodes and weights on `[0, 1]`, `n` points: the rule of
/// [`crate::math::legendre::legendre_nodes`] mapped by `t = (1 − x)/2`.
pub fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
    crate::math::legendre::legendre_nodes(n)
        .into_iter()
        .map(|(x, w)| (0.5 * (1.0 - x), 0.5 * w))
        .collect()
}

/// `A L² ∫_D cos²θ cos²θ′/d⁴ dA`: the second moment of the light-area estimator of a disk
/// (centre `c`, unit emitting normal `m`, radius `r`, radiance `l`) at the origin with
/// receiver normal `n`, by the fixed product rule of the module documentation.
pub fn area_second_moment(
    c: DVec3,
    m: DVec3,
    r: f64,
    l: f64,
    n: DVec3,
    radial: &[(f64, f64)],
) -> f64 {
    let frame = crate::math::Frame::from_z(m);
    let h = -m.dot(c);
    let steps = 24;
    let mut sum = 0.0;
    for k in 0..steps {
        let psi = TWO_PI * k as f64 / steps as f64;
        let (sp, cp) = psi.sin_cos();
        for &(t, w) in radial {
            let q = c + frame.from_local(DVec3::new(cp, sp, 0.0) * (r * t));
            let d2 = q.length_squared();
            let d = d2.sqrt();
            let cos = n.dot(q) / d;
            if cos <= 0.0 {
                continue;
            }
            let cos_l = h / d;
            let g = cos * cos_l / d2;
            // dA = r² t dt dψ
            sum += w * g * g * r * r * t;
        }
    }
    let area = PI * r * r;
    area * l * l * sum * TWO_PI / steps as f64
}

/// The per-pixel mean and per-sample second moment of the `light` integrator at pixel
/// `(x, y)` of a shadow scene whose ground (object `ground`, diffuse albedo `albedo`) the
/// whole footprint sees and whose disk light it sees whole; `None` if a footprint point
/// misses the ground.
fn pixel_moments(
    scene: &Scene,
    ground: usize,
    albedo: f64,
    light: (DVec3, DVec3, f64, f64),
    (x, y): (u32, u32),
    (nodes, radial): (&[Node], &[Node]),
) -> Option<(f64, f64)> {
    let (c, m, r, l) = light;
    let (mut m1, mut m2) = (0.0, 0.0);
    for &(u, wu) in nodes {
        for &(v, wv) in nodes {
            let ray = scene.camera.generate_ray(x, y, DVec2::new(u, v));
            let (hit, o) = scene.intersect(&ray, f64::INFINITY)?;
            if o != ground {
                return None;
            }
            let p = hit.p;
            let disk = DiskLight::new(c - p, m, r, l, hit.n).ok()?;
            let e = disk.exact_irradiance();
            let e2 = area_second_moment(c - p, m, r, l, hit.n, radial);
            let f = albedo / PI;
            m1 += wu * wv * f * e;
            m2 += wu * wv * f * f * e2;
        }
    }
    Some((m1, m2))
}

/// `theory_lit_rel_variance` of the `light` integrator on `scene` over the pixels whose
/// class is lit (`lit[i]`, row-major): `mean(s²)/mean(m)²`; `None` when the scene is not a
/// shadow scene with a diffuse ground, or no pixel is lit.
pub fn lit_rel_variance(scene: &Scene, ground: usize, lit: &[bool]) -> Option<f64> {
    let light = scene.object_index("light")?;
    let Shape::Disk { center, n, radius } = scene.objects()[light].shape else {
        return None;
    };
    let emission = scene.objects()[light].emission;
    let crate::tracer::material::Bsdf::Diffuse { albedo } = scene.objects()[ground].material.bsdf
    else {
        return None;
    };
    let nodes = gauss_legendre(4);
    let radial = gauss_legendre(12);
    let w = scene.camera.width;
    // Pixels in parallel, summed in pixel order: the sum does not depend on the threads.
    use rayon::prelude::*;
    let pixels: Vec<usize> = (0..lit.len()).filter(|&i| lit[i]).collect();
    let moments: Vec<Option<(f64, f64)>> = pixels
        .par_iter()
        .map(|&i| {
            let (x, y) = ((i as u32) % w, (i as u32) / w);
            pixel_moments(
                scene,
                ground,
                albedo,
                (center, n, radius, emission),
                (x, y),
                (&nodes, &radial),
            )
        })
        .collect();
    let (mut sm, mut ss, mut k) = (0.0, 0.0, 0usize);
    for m in moments {
        let (m1, m2) = m?;
        sm += m1;
        ss += m2 - m1 * m1;
        k += 1;
    }
    if k == 0 || sm == 0.0 {
        return None;
    }
    let mean = sm / k as f64;
    Some((ss / k as f64) / (mean * mean))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::catalog::cases::Case;
    use crate::experiment::exact_variance::light_rel_variance;

    #[test]
    fn gauss_legendre_integrates_polynomials_exactly() {
        let g = gauss_legendre(6);
        let w: f64 = g.iter().map(|p| p.1).sum();
        assert!((w - 1.0).abs() < 1e-15);
        let x9: f64 = g.iter().map(|&(x, w)| w * x.powi(9)).sum();
        assert!((x9 - 0.1).abs() < 1e-15, "{x9}");
    }

    /// The fixed disk rule against the adaptive quadrature of the light-area variance,
    /// at ground points of the shadow scene (light of radius 0.01 to 1 at height 3).
    #[test]
    fn the_disk_rule_matches_the_adaptive_quadrature() {
        let radial = gauss_legendre(12);
        for (r, p) in [
            (0.01, DVec3::new(2.0, 1.0, 0.0)),
            (1.0, DVec3::new(1.5, -0.5, 0.0)),
        ] {
            let c = DVec3::new(0.0, 0.0, 3.0) - p;
            let disk = DiskLight::new(c, -DVec3::Z, r, 10.0, DVec3::Z).unwrap();
            let e = disk.exact_irradiance();
            let fixed = area_second_moment(c, -DVec3::Z, r, 10.0, DVec3::Z, &radial);
            let adaptive =
                (1.0 + light_rel_variance(&Case::Disk(disk), "light-area").unwrap()) * e * e;
            assert!(
                (fixed / adaptive - 1.0).abs() < 1e-11,
                "{r}: {fixed} vs {adaptive}"
            );
        }
    }
}
