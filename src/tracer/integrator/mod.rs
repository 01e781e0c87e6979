//! Integrators: estimators of the radiance arriving at the camera along a ray.
//!
//! | name (`--integrator`) | estimator |
//! |---|---|
//! | `hemisphere` | [`hemisphere`]: uniform hemisphere directions, emission found by hitting it |
//! | `bsdf` | [`bsdf`]: directions from the material's sampler |
//! | `light` | [`light`]: direct illumination only, by light sampling |
//! | `nee` | [`nee`]: next-event estimation (light sampling) plus BSDF sampling for ≥ 1 bounce |
//! | `mis` | [`mis`]: light and BSDF sampling combined by the power heuristic |
//!
//! **Path length.** A path has at most `max_depth` scattering vertices
//! (`--set integrator.max_depth=…`, default 64): at vertex `d` (the camera ray's hit is
//! `d = 1`) an integrator samples a light or a continuation only while `d ≤ max_depth`, so
//! every integrator estimates the same truncated sum.
//!
//! **Russian roulette:** at vertex
//! `d ≥ rr_start` (`--set integrator.rr_start=…`, default 3) a path that would continue
//! with throughput factor `w = f·|cos θ|/pdf` survives with probability
//! `pc = clamp(w, 0.05, 0.95)` and is weighted by `1/pc`; below `rr_start`, `pc = 1`.
//! With `w ≤ 0.95` the surviving weight `w/pc` is exactly `1`.

pub mod bsdf;
pub mod hemisphere;
pub mod light;
pub mod mis;
pub mod nee;

use super::light::LightSample;
use super::ray::{Ray, offset_ray_origin};
use super::scene::{IntegratorSettings, Scene};
use super::shape::Hit;
use crate::points::stream::uniform;
use glam::{DVec2, DVec3};
use rand_xoshiro::Xoshiro256PlusPlus;

/// The integrators, by command-line name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum IntegratorKind {
    /// Uniform hemisphere sampling.
    Hemisphere,
    /// BSDF sampling.
    Bsdf,
    /// Direct illumination by light sampling.
    Light,
    /// Next-event estimation.
    Nee,
    /// Multiple importance sampling (power heuristic).
    Mis,
}

impl IntegratorKind {
    /// Every integrator, in the order `mclab list` prints them.
    pub const ALL: [IntegratorKind; 5] = [
        IntegratorKind::Hemisphere,
        IntegratorKind::Bsdf,
        IntegratorKind::Light,
        IntegratorKind::Nee,
        IntegratorKind::Mis,
    ];

    /// The command-line name.
    pub fn name(self) -> &'static str {
        match self {
            IntegratorKind::Hemisphere => "hemisphere",
            IntegratorKind::Bsdf => "bsdf",
            IntegratorKind::Light => "light",
            IntegratorKind::Nee => "nee",
            IntegratorKind::Mis => "mis",
        }
    }

    /// The integrator named `name`.
    pub fn from_name(name: &str) -> Option<IntegratorKind> {
        IntegratorKind::ALL.into_iter().find(|k| k.name() == name)
    }
}

/// Deliberately wrong integrators, for tests that must reject them.
#[doc(hidden)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Mutant {
    /// The correct integrator.
    #[default]
    None,
    /// `hemisphere` and `bsdf` forget the `1/pc` roulette weight.
    ForgetContinuationWeight,
    /// `nee` also counts emission found by BSDF sampling after a diffuse vertex.
    NeeCountsLightTwice,
    /// `bsdf` divides by the uniform-hemisphere density instead of the material's own.
    BsdfWrongPdf,
}

/// An integrator with its settings.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Integrator {
    /// Which estimator.
    pub kind: IntegratorKind,
    /// Path length and roulette.
    pub settings: IntegratorSettings,
    /// Test-only deliberate errors.
    #[doc(hidden)]
    pub mutant: Mutant,
}

/// Uniform numbers for one pixel, from the pixel's own stream.
pub struct Sampler {
    rng: Xoshiro256PlusPlus,
}

impl Sampler {
    /// The sampler of a pixel stream.
    #[inline]
    pub fn new(rng: Xoshiro256PlusPlus) -> Sampler {
        Sampler { rng }
    }

    /// One number in `[0, 1)`.
    #[inline]
    pub fn get_1d(&mut self) -> f64 {
        uniform(&mut self.rng)
    }

    /// A point in `[0, 1)²`.
    #[inline]
    pub fn get_2d(&mut self) -> DVec2 {
        let x = uniform(&mut self.rng);
        DVec2::new(x, uniform(&mut self.rng))
    }
}

/// Counts rays traced (camera, continuation and shadow rays).
#[derive(Debug, Default, Clone, Copy)]
pub struct RayCount(pub u64);

impl Integrator {
    /// The radiance estimate along the camera ray `ray`.
    #[inline]
    pub fn li(&self, scene: &Scene, ray: Ray, sampler: &mut Sampler, rays: &mut RayCount) -> f64 {
        let l = match self.kind {
            IntegratorKind::Hemisphere => hemisphere::li(self, scene, ray, sampler, rays),
            IntegratorKind::Bsdf => bsdf::li(self, scene, ray, sampler, rays),
            IntegratorKind::Light => light::li(self, scene, ray, sampler, rays),
            IntegratorKind::Nee => nee::li(self, scene, ray, sampler, rays),
            IntegratorKind::Mis => mis::li(self, scene, ray, sampler, rays),
        };
        debug_assert!(l.is_finite() && l >= 0.0, "radiance estimate {l}");
        l
    }

    /// The roulette survival probability at vertex `depth` for throughput factor `w`.
    #[inline(always)]
    pub fn continuation_probability(&self, depth: u32, w: f64) -> f64 {
        if depth < self.settings.rr_start {
            1.0
        } else {
            w.clamp(0.05, 0.95)
        }
    }

    /// Plays roulette: the factor to multiply the throughput by (`1/pc` on survival, with
    /// the mutant that forgets it), or `None` when the path ends. A number is drawn only
    /// where `pc < 1`.
    #[inline]
    pub(crate) fn roulette(&self, depth: u32, w: f64, sampler: &mut Sampler) -> Option<f64> {
        let pc = self.continuation_probability(depth, w);
        if pc >= 1.0 {
            return Some(1.0);
        }
        let (survives, factor) = self.survival(pc, sampler.get_1d());
        survives.then_some(factor)
    }

    /// Roulette with survival probability `pc < 1` played by the uniform number `u`:
    /// whether the path survives (`u < pc`) and the factor its throughput is multiplied by
    /// on survival (`1/pc`; `1` for the mutant that forgets it). Without branches, for the
    /// wavefront's kernels and [`Integrator::roulette`] alike.
    #[inline(always)]
    pub(crate) fn survival(&self, pc: f64, u: f64) -> (bool, f64) {
        let factor = if self.mutant == Mutant::ForgetContinuationWeight {
            1.0
        } else {
            1.0 / pc
        };
        (u < pc, factor)
    }
}

/// Radiance `e` emitted toward `wo` by a surface of geometric normal `ng`: one-sided, `e`
/// where `wo·ng > 0`, else `0`.
#[inline(always)]
pub(crate) fn emitted_toward(e: f64, wo: DVec3, ng: DVec3) -> f64 {
    if e > 0.0 && wo.dot(ng) > 0.0 { e } else { 0.0 }
}

/// A surface point reached by a ray, seen from direction `wo`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Vertex {
    pub hit: Hit,
    pub object: usize,
    pub wo: DVec3,
}

impl Vertex {
    /// Emitted radiance toward `wo` (one-sided, along the geometric normal).
    #[inline]
    pub fn emitted(&self, scene: &Scene) -> f64 {
        emitted_toward(scene.objects()[self.object].emission, self.wo, self.hit.n)
    }

    /// A ray leaving the vertex along `w`.
    #[inline]
    pub fn spawn(&self, w: DVec3) -> Ray {
        Ray::new(
            offset_ray_origin(self.hit.p, self.hit.p_error, self.hit.n, w),
            w,
        )
    }
}

/// Traces `ray` ([`Scene::intersect`], counted as one ray): the vertex hit, or `None` when
/// it escapes.
#[inline(always)]
pub(crate) fn trace(scene: &Scene, ray: &Ray, rays: &mut RayCount) -> Option<Vertex> {
    rays.0 += 1;
    let (hit, object) = scene.intersect(ray, f64::INFINITY)?;
    Some(Vertex {
        hit,
        object,
        wo: -ray.d,
    })
}

/// Radiance of the environment seen along an escaping ray.
#[inline]
pub(crate) fn escaped(scene: &Scene, ray: &Ray) -> f64 {
    scene.environment().map_or(0.0, |e| e.radiance(ray.d))
}

/// Whether the light sample `ls` taken at `v` is unoccluded (one shadow ray), tested
/// against the objects that can block it ([`Scene::occluders`]).
#[inline(always)]
pub(crate) fn unoccluded(scene: &Scene, v: &Vertex, ls: &LightSample, rays: &mut RayCount) -> bool {
    rays.0 += 1;
    let ray = v.spawn(ls.wi);
    !scene.occluders(v.object, ls.light).iter().any(|&i| {
        scene.objects()[i]
            .shape
            .intersect_t(&ray, ls.t_max)
            .is_some()
    })
}

/// The power heuristic with exponent 2 (Veach and Guibas 1995, "Optimally combining
/// sampling techniques for Monte Carlo rendering"): `a²/(a² + b²)`. Always inlined (the
/// wavefront's `mis` kernel calls it per lane).
#[inline(always)]
pub fn power_heuristic(a: f64, b: f64) -> f64 {
    if a.is_infinite() {
        return 1.0;
    }
    let (a2, b2) = (a * a, b * b);
    if a2 + b2 == 0.0 { 0.0 } else { a2 / (a2 + b2) }
}
