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
    let (c, needs_ray) = unshadowed(m, v.wo, n, ls.wi, ls.li, ls.pdf);
    if !needs_ray || !unoccluded(scene, v, &ls, rays) {
        return (0.0, ls.pdf, 0.0, ls.delta);
    }
    let pb = if with_bsdf_pdf {
        m.pdf(v.wo, ls.wi, n)
    } else {
        0.0
    };
    (c, ls.pdf, pb, ls.delta)
}

/// The contribution `f·cos θ·Li/pdf` of a light sample (direction `wi`, radiance `li`,
/// density `pdf`) at a vertex of non-delta material `m` (shading normal `n`, outgoing `wo`)
/// before its shadow test, and whether it needs one (`cos θ > 0`, `Li > 0`, `f > 0`; where
/// not, the contribution is `0`). Without branches: [`direct`]'s and the wavefront's.
#[inline(always)]
pub(crate) fn unshadowed(
    m: &Material,
    wo: DVec3,
    n: DVec3,
    wi: DVec3,
    li: f64,
    pdf: f64,
) -> (f64, bool) {
    let cos = wi.dot(n);
    let f = m.f(wo, wi, n);
    (f * cos * li / pdf, (cos > 0.0) & (li > 0.0) & (f > 0.0))
}
