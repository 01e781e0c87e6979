//! `bsdf`: directions from the material's own sampler, weighted `f·cos/pdf/pc`; light is
//! found only by hitting it.

use super::{Integrator, Mutant, RayCount, Sampler, escaped, trace};
use crate::math::TWO_PI;
use crate::tracer::ray::Ray;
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
        let (u, uc) = (sampler.get_2d(), sampler.get_1d());
        let Some(s) = m.sample(v.wo, n, u, uc) else {
            break;
        };
        let w = if it.mutant == Mutant::BsdfWrongPdf && !s.specular {
            // Mutant: divides f·cos by the uniform-hemisphere density 1/(2π).
            m.f(v.wo, s.wi, n) * s.wi.dot(n) * TWO_PI
        } else {
            s.weight
        };
        if w <= 0.0 {
            break;
        }
        let Some(rr) = it.roulette(depth, w, sampler) else {
            break;
        };
        beta *= w * rr;
        ray = v.spawn(s.wi);
        depth += 1;
    }
    l
}
