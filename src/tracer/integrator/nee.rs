//! `nee`: next-event estimation — emission at the camera vertex, 1-bounce radiance by light
//! sampling at every non-delta vertex, ≥ 1-bounce radiance by BSDF sampling. Emission
//! found by a BSDF-sampled ray is counted only after the camera or a delta vertex (where no
//! light sample was taken), so no path is counted twice.

use super::light::direct;
use super::{Integrator, Mutant, RayCount, Sampler, escaped, trace};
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
    let mut count_emission = true;
    let twice = it.mutant == Mutant::NeeCountsLightTwice;
    loop {
        let Some(v) = trace(scene, &ray, rays) else {
            if count_emission || twice {
                l += beta * escaped(scene, &ray);
            }
            break;
        };
        if count_emission || twice {
            l += beta * v.emitted(scene);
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
            l += beta * direct(scene, &v, &m, n, sampler, rays, false).0;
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
        count_emission = s.specular;
        ray = v.spawn(s.wi);
        depth += 1;
    }
    l
}
