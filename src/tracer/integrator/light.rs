//! `light`: direct illumination only, by light sampling — emission seen by the camera, plus
//! one light sample (area or solid-angle sampling, see
//! [`crate::tracer::scene::Scene::sample_light`]) at the first vertex. Delta materials
//! receive no direct light by light sampling, so they show only what they emit.

use super::{Integrator, RayCount, Sampler, Vertex, escaped, trace, unoccluded};
use crate::tracer::material::Material;
use crate::tracer::ray::Ray;
use crate::tracer::scene::Scene;
use glam::DVec3;

/// The radiance estimate along `ray`.
pub fn li(
    it: &Integrator,
    scene: &Scene,
    ray: Ray,
    sampler: &mut Sampler,
    rays: &mut RayCount,
) -> f64 {
    let _ = it;
    let Some(v) = trace(scene, &ray, rays) else {
        return escaped(scene, &ray);
    };
    let mut l = v.emitted(scene);
    let m = scene.objects()[v.object].material;
    if let Some(n) = m.shading_normal(v.hit.n, v.wo)
        && !m.is_black()
        && !m.is_specular()
    {
        l += direct(scene, &v, &m, n, sampler, rays, false).0;
    }
    l
}

/// One light sample at `v` (non-delta material `m`, shading normal `n`):
/// `(f·cos·Li/pdf, light pdf, bsdf pdf of the sampled direction, whether the light is a
/// delta light)`, the bsdf pdf only when `with_bsdf_pdf`; zeros when the sample misses or is occluded.
#[inline]
pub(crate) fn direct(
    scene: &Scene,
    v: &Vertex,
    m: &Material,
    n: DVec3,
    sampler: &mut Sampler,
    rays: &mut RayCount,
    with_bsdf_pdf: bool,
) -> (f64, f64, f64, bool) {
    let (ul, u) = (sampler.get_1d(), sampler.get_2d());
    let Some(ls) = scene.sample_light(v.hit.p, ul, u) else {
        return (0.0, 0.0, 0.0, false);
    };
    let cos = ls.wi.dot(n);
    if cos <= 0.0 || ls.li <= 0.0 {
        return (0.0, ls.pdf, 0.0, ls.delta);
    }
    let f = m.f(v.wo, ls.wi, n);
    if f <= 0.0 || !unoccluded(scene, v, &ls, rays) {
        return (0.0, ls.pdf, 0.0, ls.delta);
    }
    let pb = if with_bsdf_pdf {
        m.pdf(v.wo, ls.wi, n)
    } else {
        0.0
    };
    (f * cos * ls.li / ls.pdf, ls.pdf, pb, ls.delta)
}
