//! `hemisphere`: the plain path tracer — uniform hemisphere directions, light found only by
//! hitting it, weight `f·cos θ·2π/pc`.
//!
//! Delta materials (mirror, dielectric) cannot be reached by hemisphere directions; at
//! such vertices this integrator uses the material's own sampler (weight `f·cos/pdf`).

use super::{Integrator, RayCount, Sampler, escaped, trace};
use crate::tracer::ray::Ray;
use crate::tracer::sampling::uniform_hemisphere;
use crate::tracer::scene::Scene;

/// The radiance estimate along `ray`.
pub fn li(
    it: &Integrator,
    scene: &Scene,
    mut ray: Ray,
    sampler: &mut Sampler,
    rays: &mut RayCount,
) -> f64 {
    let mut l = 0.0;
    let mut beta = 1.0;
    let mut depth = 1;
    loop {
        let Some(v) = trace(scene, &ray, rays) else {
            l += beta * escaped(scene, &ray);
            break;
        };
        l += beta * v.emitted(scene);
        if depth > it.settings.max_depth {
            break;
        }
        let m = scene.objects()[v.object].material;
        let Some(n) = m.shading_normal(v.hit.n, v.wo) else {
            break;
        };
        if m.is_black() {
            break;
        }
        let m = m.oriented(v.hit.n, v.wo);
        let (wi, w) = if m.is_specular() {
            let (u, uc) = (sampler.get_2d(), sampler.get_1d());
            match m.sample(v.wo, n, u, uc) {
                Some(s) => (s.wi, s.weight),
                None => break,
            }
        } else {
            let (wi, pdf) = uniform_hemisphere(n, sampler.get_2d());
            (wi, m.f(v.wo, wi, n) * wi.dot(n) / pdf)
        };
        if w <= 0.0 {
            break;
        }
        let Some(rr) = it.roulette(depth, w, sampler) else {
            break;
        };
        beta *= w * rr;
        ray = v.spawn(wi);
        depth += 1;
    }
    l
}
