//! The scene's lights sampled from a receiving point: a light chosen by power, then a
//! direction toward it (solid-angle sampling where the shape allows it, else by area), and
//! the density of that choice for any direction (for multiple importance sampling).

use super::Scene;
use crate::math::PI;
use crate::math::area_to_solid_angle;
use crate::tracer::light::{Light, LightSample};
use crate::tracer::sampling;
use crate::tracer::shape::{Hit, Shape};
use crate::warp::Warp;
use crate::warp::spherical_rectangle::SphericalRectangle;
use glam::{DVec2, DVec3};

impl Scene {
    /// The power of light `i` used to choose lights: `π·Le·A` for shapes, `4π·I` for point
    /// lights, `π r²·∫L dω` for the environment (`r` the scene's bounding radius).
    pub fn light_power(&self, light: &Light) -> f64 {
        match light {
            Light::Area { object } => {
                let o = &self.objects[*object];
                PI * o.emission * o.shape.area()
            }
            Light::Point { intensity, .. } => 4.0 * PI * intensity,
            Light::Environment => self
                .environment
                .as_ref()
                .map_or(0.0, |e| PI * self.bounds.1 * self.bounds.1 * e.integral()),
        }
    }

    /// Samples a light as seen from `p`: the light by `ul` (probability ∝ power), a point
    /// or direction on it by `u`. Sampling per light: spheres seen from outside — uniform in
    /// the subtended cone; seen from inside — uniform area; rectangles with orthogonal
    /// edges — uniform in the subtended solid angle (spherical rectangle); disks,
    /// parallelograms and triangles — uniform area; the environment — importance sampled
    /// by the map (`sin θ`-weighted), constant — uniform sphere. `None` when the sample
    /// cannot reach `p` (the light's back side, an edge-on light).
    #[inline]
    pub fn sample_light(&self, p: DVec3, ul: f64, u: DVec2) -> Option<LightSample> {
        let (i, pmf) = self.selector.sample(ul)?;
        let mut s = match self.lights[i] {
            Light::Area { object } => self.sample_area_light(object, i, p, u)?,
            _ => self.sample_other_light(i, p, u)?,
        };
        s.pdf *= pmf;
        (s.pdf > 0.0 && s.pdf.is_finite() && s.li.is_finite()).then_some(s)
    }

    /// [`Scene::sample_light`] for point lights and the environment (light `i`), before the
    /// selection probability; out of line to keep the area-light path lean.
    #[inline(never)]
    fn sample_other_light(&self, i: usize, p: DVec3, u: DVec2) -> Option<LightSample> {
        Some(match &self.lights[i] {
            Light::Area { .. } => return None,
            Light::Point {
                position,
                intensity,
            } => {
                let d = *position - p;
                let d2 = d.length_squared();
                if d2 == 0.0 {
                    return None;
                }
                let dist = d2.sqrt();
                LightSample {
                    wi: d / dist,
                    li: intensity / d2,
                    pdf: 1.0,
                    t_max: dist * (1.0 - 1e-9),
                    object: None,
                    light: i,
                    delta: true,
                }
            }
            Light::Environment => {
                let env = self.environment.as_ref()?;
                let (wi, pdf) = env.sample(u)?;
                LightSample {
                    wi,
                    li: env.radiance(wi),
                    pdf,
                    t_max: f64::INFINITY,
                    object: None,
                    light: i,
                    delta: false,
                }
            }
        })
    }

    /// Solid-angle sampling of sphere and rectangle lights (`object`, light `light`):
    /// `Some(sample)` when it applies (`Some(None)`: the back of a one-sided rectangle or
    /// an unusable sample), `None` when the light is to be area sampled instead.
    #[inline(never)]
    #[allow(clippy::option_option)]
    fn sample_solid_angle_light(
        &self,
        object: usize,
        light: usize,
        p: DVec3,
        u: DVec2,
    ) -> Option<Option<LightSample>> {
        let o = &self.objects[object];
        if let Shape::Sphere {
            center,
            radius,
            sign,
        } = o.shape
            && sign > 0.0
            && let Some(cone) = sampling::sphere_cone(center, radius, p)
        {
            let s = cone.sample(u);
            // Distance to the near side along wi (the tangent distance if rounding makes
            // the ray graze past).
            let ray = crate::tracer::ray::Ray::new(p, s.x);
            let t = o.shape.intersect_t(&ray, f64::INFINITY).unwrap_or_else(|| {
                crate::math::safe_sqrt((p - center).length_squared() - radius * radius)
            });
            return Some(Some(LightSample {
                wi: s.x,
                li: o.emission,
                pdf: s.pdf,
                t_max: t,
                object: Some(object),
                light,
                delta: false,
            }));
        }
        if let Shape::Rectangle { n, center, .. } = o.shape {
            if n.dot(p - center) <= 0.0 {
                return Some(None); // the back of a one-sided emitter
            }
            if let Some(rect) = self.spherical_rectangle(object, p) {
                let s = rect.sample(u);
                let t = (center - p).dot(n) / s.x.dot(n);
                return Some((t > 0.0 && t.is_finite()).then_some(LightSample {
                    wi: s.x,
                    li: o.emission,
                    pdf: s.pdf,
                    t_max: t,
                    object: Some(object),
                    light,
                    delta: false,
                }));
            }
        }
        None
    }

    /// Area light `object` (light `light`) sampled from `p`: by solid angle where
    /// [`Scene::sample_solid_angle_light`] applies, else uniformly by area.
    #[inline]
    fn sample_area_light(
        &self,
        object: usize,
        light: usize,
        p: DVec3,
        u: DVec2,
    ) -> Option<LightSample> {
        let o = &self.objects[object];
        if matches!(o.shape, Shape::Sphere { .. } | Shape::Rectangle { .. })
            && let Some(s) = self.sample_solid_angle_light(object, light, p, u)
        {
            return s;
        }
        let (q, pdf_area) = self.area_samplers[object].as_ref()?.sample(u);
        let (wi, pdf, dist, ok) = toward_area_sample(p, q, o.shape.normal_at(q), pdf_area);
        ok.then_some(LightSample {
            wi,
            li: o.emission,
            pdf,
            t_max: dist,
            object: Some(object),
            light,
            delta: false,
        })
    }

    /// The solid-angle sampler of rectangle light `object` seen from `p`, when its edges are
    /// orthogonal and the rectangle subtends a representable solid angle (else `None`: area
    /// sampling).
    #[inline]
    fn spherical_rectangle(&self, object: usize, p: DVec3) -> Option<SphericalRectangle> {
        match self.objects[object].shape {
            Shape::Rectangle {
                center,
                edge_u,
                edge_v,
                ..
            } => SphericalRectangle::new(p, center, edge_u, edge_v).ok(),
            _ => None,
        }
    }

    /// The density (per unit solid angle, with the selection probability) with which
    /// [`Scene::sample_light`] at `p` produces direction `wi` reaching the emitting hit
    /// `hit` (`None`: the ray escaped to the environment).
    pub fn light_pdf(&self, p: DVec3, wi: DVec3, hit: Option<(&Hit, usize)>) -> f64 {
        match hit {
            None => match (&self.environment, self.environment_light) {
                (Some(env), Some(i)) => self.selector.pmf(i) * env.pdf(wi),
                _ => 0.0,
            },
            Some((h, object)) => {
                let Some(i) = self.light_of_object[object] else {
                    return 0.0;
                };
                let o = &self.objects[object];
                let cone = match o.shape {
                    Shape::Sphere {
                        center,
                        radius,
                        sign,
                    } if sign > 0.0 => sampling::sphere_cone(center, radius, p),
                    _ => None,
                };
                let rect = self.spherical_rectangle(object, p);
                let pdf = match (cone, rect, &self.area_samplers[object]) {
                    (Some(c), _, _) => c.pdf(wi),
                    (None, Some(r), _) => r.pdf(wi),
                    (None, None, Some(a)) => area_light_pdf(a.pdf_area(), p, h.p, h.n),
                    (None, None, None) => 0.0,
                };
                self.selector.pmf(i) * pdf
            }
        }
    }
}

/// The point `q` (unit normal `nq`, sampled with area density `pdf_area`) of a one-sided
/// emitter seen from `p`: the unit direction `wi` from `p` to `q`, its density per unit
/// solid angle `pdf_A·d²/cos θq = pdf_A·d³/(−nq·(q − p))` (the area-to-solid-angle
/// Jacobian, pbrt-v4 §4.2.3, with `cos θq = −nq·(q − p)/d`), the distance `d`, and whether
/// the sample counts (the emitter faces `p`, `d > 0`). Without branches: the light sample
/// of [`Scene::sample_light`] for area-sampled lights and of the wavefront's vector kernels.
#[inline(always)]
pub(crate) fn toward_area_sample(
    p: DVec3,
    q: DVec3,
    nq: DVec3,
    pdf_area: f64,
) -> (DVec3, f64, f64, bool) {
    let d = q - p;
    // One-sided emission: the light must face p.
    let c = -nq.dot(d);
    let d2 = d.length_squared();
    let dist = d2.sqrt();
    let wi = d * (1.0 / dist);
    (wi, pdf_area * d2 * dist / c, dist, (c > 0.0) & (d2 > 0.0))
}

/// The solid-angle density at `p` of area sampling (density `pdf_area`) toward the point `q`
/// of normal `nq`: `pdf_A·d²/|cos θq|` with `d = |q − p|` (pbrt-v4 §4.2.3), `0` where it
/// is degenerate ([`area_to_solid_angle`]). [`Scene::light_pdf`]'s area arm, and the
/// wavefront's `mis` weight of emission found by BSDF sampling.
#[inline(always)]
pub(crate) fn area_light_pdf(pdf_area: f64, p: DVec3, q: DVec3, nq: DVec3) -> f64 {
    let d = q - p;
    let d2 = d.length_squared();
    area_to_solid_angle(pdf_area, d2, nq.dot(d).abs() / d2.sqrt())
}
