//! `mis`: light sampling and BSDF sampling at every non-delta vertex, combined by the power
//! heuristic (Veach and Guibas 1995): the light sample is weighted `p_l²/(p_l² + p_b²)`,
//! emission found by the BSDF sample `p_b²/(p_b² + p_l²)`, both densities per unit solid
//! angle at the same vertex (`p_l` includes the light-selection probability). After the
//! camera or a delta vertex, emission counts fully; delta lights take weight 1.

use super::light::direct;
use super::{Integrator, RayCount, Sampler, power_heuristic, trace};
use crate::tracer::ray::Ray;
use crate::tracer::scene::Scene;
use glam::DVec3;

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
    // The previous vertex's position and the BSDF density of the current ray, or `None`
    // after the camera or a delta vertex.
    let mut prev: Option<(DVec3, f64)> = None;
    loop {
        let Some(v) = trace(scene, &ray, rays) else {
            if let Some(env) = scene.environment() {
                let le = env.radiance(ray.d);
                let w = match prev {
                    None => 1.0,
                    Some((p, pb)) => power_heuristic(pb, scene.light_pdf(p, ray.d, None)),
                };
                l += beta * le * w;
            }
            break;
        };
        let le = v.emitted(scene);
        if le > 0.0 {
            let w = match prev {
                None => 1.0,
                Some((p, pb)) => {
                    power_heuristic(pb, scene.light_pdf(p, ray.d, Some((&v.hit, v.object))))
                }
            };
            l += beta * le * w;
        }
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
        if !m.is_specular() {
            let (c, pl, pb, delta) = direct(scene, &v, &m, n, sampler, rays, true);
            if c > 0.0 {
                let w = if delta { 1.0 } else { power_heuristic(pl, pb) };
                l += beta * c * w;
            }
        }
        let (u, uc) = (sampler.get_2d(), sampler.get_1d());
        let Some(s) = m.sample(v.wo, n, u, uc) else {
            break;
        };
        if s.weight <= 0.0 {
            break;
        }
        let Some(rr) = it.roulette(depth, s.weight, sampler) else {
            break;
        };
        beta *= s.weight * rr;
        prev = (!s.specular).then_some((v.hit.p, s.pdf));
        ray = v.spawn(s.wi);
        depth += 1;
    }
    l
}
