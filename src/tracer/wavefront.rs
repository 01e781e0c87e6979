//! The wavefront renderer: one tile's pixels traced together, stage by stage, for the scenes
//! and integrators where that pays (planar shapes, diffuse materials, one disk light —
//! `shadow.toml`), with the same estimator and the same bits as the per-pixel path.
//!
//! # Mapping
//!
//! Lane `i` of a wave is pixel `i` of the tile (row-major). Sample `j` of every pixel of
//! the tile is one wave: the camera rays of all lanes are generated, then every shape is
//! intersected by one loop over the lanes (plane test, inside test and the nearest-hit
//! update as selects, no branches), then (`light`, `nee`, `mis`) the light samples and shadow
//! rays likewise, then (`bsdf`, `nee`, `mis`) the BSDF samples, roulette and the continuation rays,
//! bounce after bounce, the lanes whose paths ended removed in between (stable compaction).
//! Each lane draws its uniform numbers from its own pixel's stream
//! ([`crate::tracer::tiling::pixel_batch_rng`]) in exactly the order the per-pixel
//! integrator does.
//!
//! The wavefront is a way of running the integrators of [`crate::tracer::integrator`], not a
//! copy of them: every leaf a stage computes is the function the per-pixel integrator calls,
//! called per lane — the plane and inside tests and the planar hit point
//! ([`crate::tracer::shape`]), the disk light's area sample
//! ([`crate::tracer::sampling::disk_point`]) and its solid-angle density
//! (`scene::toward_area_sample`), the light sample's contribution
//! (`integrator::light::unshadowed`), [`Material::f`], [`Material::sample`] and
//! [`Material::shading_normal`], the ray offset ([`offset_ray_origin`]), emission
//! (`integrator::emitted_toward`) and roulette ([`Integrator::continuation_probability`],
//! `Integrator::survival`). Those leaves are written with selects rather than branches and
//! always inlined, so they vectorise inside the kernels. What is the wavefront's own is the
//! order of work: stages over lanes instead of one path after another. Every lane performs
//! the same IEEE-754 operations in the same order as the per-pixel path, so a tile's moments
//! are the same bits either way (tested in `tests/tracer_wavefront.rs`).
//!
//! Each stage's loop is a kernel (`kernel!`) compiled for the x86-64 baseline, AVX2 (4
//! lanes) and AVX-512 (8 lanes), with every array it reads or writes as its own argument, so
//! LLVM knows they do not overlap and vectorises it; the render loop around them runs inside
//! [`crate::math::simd::with_width`] for the widest copy the CPU has. No fused
//! multiply-add is enabled, so every copy gives the same bits on every machine (tested).
//!
//! Which scenes: every shape a rectangle or a disk, every material diffuse, exactly one
//! light, an emitting disk (area-sampled by the polar map, as [`Scene::sample_light`] does
//! for disks), no environment, at most 64 shapes; integrators `light`, `bsdf`, `nee` and
//! `mis` without a mutant. [`Wavefront::new`] returns `None` for anything else, and the render
//! falls back to the per-pixel path.

// Lane loops index several arrays by the lane on purpose (structure of arrays); kernels take
// every array as its own argument (see `kernel!`).
#![allow(clippy::needless_range_loop, clippy::too_many_arguments)]

use super::integrator::light::unshadowed;
use super::integrator::{Integrator, IntegratorKind, Mutant, emitted_toward, power_heuristic};
use super::light::Light;
use super::material::{Bsdf, Material};
use super::ray::{Ray, offset_ray_origin};
use super::sampling::{AreaSampler, disk_point};
use super::scene::{Scene, area_light_pdf, toward_area_sample};
use super::shape::{
    Shape, inside_disk, inside_parallelogram, planar_hit_point, plane_rejects, plane_terms,
};
use super::tiling::{SPP_BATCH, TILE};
use crate::math::simd::{Width, with_width};
use crate::points::lanes::xoshiro_step;
use crate::points::stream::{batch_state, stream_seed, unit_f64};
use crate::stats::moments::Moments;
use crate::warp::disk::UniformDiskPolar;
use glam::{DVec2, DVec3};

/// Lanes of a wave: the pixels of a full tile.
const L: usize = (TILE * TILE) as usize;

/// Samples per pixel per batch.
const SPP: usize = SPP_BATCH as usize;

/// "No object" in a lane's nearest-hit index.
const NONE: u32 = u32::MAX;

/// A planar shape's intersection data.
#[derive(Debug, Clone, Copy)]
enum Planar {
    /// A parallelogram: dual basis of its edges.
    Rectangle { dual_u: DVec3, dual_v: DVec3 },
    /// A disk: its radius.
    Disk { radius: f64 },
}

/// One shape as the wavefront sees it (a [`SceneObject`](crate::tracer::scene::SceneObject) in lane-friendly form).
#[derive(Debug, Clone, Copy)]
struct WaveObject {
    kind: Planar,
    center: DVec3,
    n: DVec3,
    /// The `extent` of [`Shape::hit_at`]'s error bound (radius for disks, 0 otherwise).
    extent: f64,
    /// `|center|∞`.
    center_max: f64,
    emission: f64,
    /// The object's material (diffuse) and its albedo.
    material: Material,
    albedo: f64,
    /// Bit `k` set when object `k` can block a shadow ray from this object to the light.
    occluders: u64,
}

/// The scene's one light: an emitting disk sampled uniformly by area (polar map), as
/// [`AreaSampler`]'s disk arm samples it ([`disk_point`]).
#[derive(Debug, Clone, Copy)]
struct WaveDiskLight {
    polar: UniformDiskPolar,
    /// Center and in-plane axes.
    axes: [DVec3; 3],
    n: DVec3,
    emission: f64,
}

/// A scene and integrator in the form the wavefront renderer traces.
#[derive(Debug, Clone)]
pub struct Wavefront {
    objects: Vec<WaveObject>,
    light: WaveDiskLight,
    integrator: Integrator,
    /// For `mis`: the light's selection probability and area density as
    /// [`Scene::light_pdf`] takes them (`LightSelector::pmf`, `AreaSampler::pdf_area`).
    light_pmf: f64,
    light_pdf_area: f64,
    /// Bit `k` set when object `k` is among some object's occluders: the only objects a
    /// shadow ray is tested against (the others block no lane's ray).
    casters: u64,
    /// Each object's emission by index (`0` past the last object).
    emission: [f64; 64],
}

/// The per-lane state of a wave (structure of arrays).
struct Lanes {
    /// Xoshiro256++ states.
    s: [[u64; L]; 4],
    /// Pixel column and row (as `f64`) of tile lane `i`.
    xf: [f64; L],
    yf: [f64; L],
    /// Pixel (lane of the tile) of each path.
    pix: [u32; L],
    o: [[f64; L]; 3],
    d: [[f64; L]; 3],
    beta: [f64; L],
    l: [f64; L],
    /// Nearest hit: parameter and object.
    t: [f64; L],
    obj: [u32; L],
    /// Geometric normal and center, error extent, `|center|∞` of the nearest object.
    gn: [[f64; L]; 3],
    gc: [[f64; L]; 3],
    extent: [f64; L],
    cmax: [f64; L],
    /// Hit point and its error bound.
    p: [[f64; L]; 3],
    perr: [f64; L],
    /// Shading normal.
    sn: [[f64; L]; 3],
    albedo: [f64; L],
    occ: [u64; L],
    /// Whether the lane takes the current stage.
    live: [bool; L],
    /// Uniform numbers of the current stage.
    u: [[f64; L]; 3],
    /// Results: direct light, new direction.
    val: [f64; L],
    wi: [[f64; L]; 3],
    /// Whether a lane's path goes on after this vertex.
    more: [bool; L],
    /// `mis`: the light sample's density; the BSDF sample's density; the previous vertex
    /// and the BSDF density of the ray that left it.
    lpdf: [f64; L],
    bpdf: [f64; L],
    prev: [[f64; L]; 3],
    pb: [f64; L],
    /// Each pixel's sample values of the batch, by sample: `vals[j][p]`.
    vals: [[f64; L]; SPP],
    /// Each pixel's moments of the batch.
    moments: [Moments; L],
}

/// A lane kernel compiled once per [`Width`], each copy its own non-inlined function taking
/// every array it reads or writes as its own argument: `&mut` arguments are `noalias` to
/// LLVM, so the loop vectorises without run-time overlap checks (inlined into one function
/// over the fields of one `&mut Lanes`, the AVX2 copies of these loops stayed scalar). The
/// generated function takes the width first and calls that copy.
macro_rules! kernel {
    ($(#[$doc:meta])* fn $name:ident($($arg:ident: $ty:ty),* $(,)?) $body:block) => {
        $(#[$doc])*
        #[inline(always)]
        #[allow(unsafe_code)] // Each call of a compiled copy has its SAFETY note.
        fn $name(width: Width, $($arg: $ty),*) {
            #[inline(always)]
            fn body($($arg: $ty),*) $body
            #[inline(never)]
            fn baseline($($arg: $ty),*) {
                body($($arg),*)
            }
            #[cfg(target_arch = "x86_64")]
            #[target_feature(enable = "avx2")]
            #[inline(never)]
            fn avx2($($arg: $ty),*) {
                body($($arg),*)
            }
            #[cfg(target_arch = "x86_64")]
            #[target_feature(enable = "avx512f,avx512dq")]
            #[inline(never)]
            fn avx512($($arg: $ty),*) {
                body($($arg),*)
            }
            debug_assert!(width.available());
            match width {
                // SAFETY: this copy needs only AVX2, which `available` (a cached CPUID
                // test) has just found.
                #[cfg(target_arch = "x86_64")]
                Width::Avx2 if width.available() => unsafe { avx2($($arg),*) },
                // SAFETY: this copy needs only AVX-512 F and DQ, just found likewise.
                #[cfg(target_arch = "x86_64")]
                Width::Avx512 if width.available() => unsafe { avx512($($arg),*) },
                _ => baseline($($arg),*),
            }
        }
    };
}

/// One Xoshiro256++ step of lane `i`: the output and the next state.
#[inline(always)]
fn step(s: &[[u64; L]; 4], i: usize) -> (u64, [u64; 4]) {
    xoshiro_step([s[0][i], s[1][i], s[2][i], s[3][i]])
}

/// One uniform number for each lane below `n` into `out`, from the lane's stream.
#[inline(always)]
fn draw_all(s: &mut [[u64; L]; 4], n: usize, out: &mut [f64; L]) {
    for i in 0..n.min(L) {
        let (x, next) = step(s, i);
        for k in 0..4 {
            s[k][i] = next[k];
        }
        out[i] = unit_f64(x);
    }
}

/// One uniform number for each lane below `n` with `mask` set (the others' streams stay).
#[inline(always)]
fn draw_masked(s: &mut [[u64; L]; 4], mask: &[bool; L], n: usize, out: &mut [f64; L]) {
    for i in 0..n.min(L) {
        let (x, next) = step(s, i);
        let m = mask[i];
        for k in 0..4 {
            s[k][i] = if m { next[k] } else { s[k][i] };
        }
        out[i] = unit_f64(x);
    }
}

#[inline(always)]
fn get3(a: &[[f64; L]; 3], i: usize) -> DVec3 {
    DVec3::new(a[0][i], a[1][i], a[2][i])
}

#[inline(always)]
fn set3(a: &mut [[f64; L]; 3], i: usize, v: DVec3) {
    a[0][i] = v.x;
    a[1][i] = v.y;
    a[2][i] = v.z;
}

/// [`Shape::intersect_t`] of a planar shape (`center`, `n`, inside test `inside` of the hit
/// point relative to `center`) without branches: `t` and whether it counts (`0 < t <
/// t_max` and inside), by the shape's own leaves ([`plane_terms`], [`plane_rejects`]).
#[inline(always)]
fn plane_hit(
    center: DVec3,
    n: DVec3,
    o: DVec3,
    d: DVec3,
    t_max: f64,
    inside: impl Fn(DVec3) -> bool,
) -> (f64, bool) {
    let (num, denom) = plane_terms(o, d, center, n);
    let reject = plane_rejects(num, denom, t_max);
    let t = num / denom;
    let p = Ray { o, d }.at(t) - center;
    (t, !reject & (t > 0.0) & (t < t_max) & inside(p))
}

/// The diffuse material of albedo `albedo` (what every wavefront object is): built per lane,
/// so that [`Material::f`] and [`Material::sample`] reduce to their diffuse arm.
#[inline(always)]
fn diffuse(albedo: f64) -> Material {
    Material {
        bsdf: Bsdf::Diffuse { albedo },
        two_sided: false,
    }
}

#[inline(always)]
fn pick(c: bool, a: f64, b: f64) -> f64 {
    if c { a } else { b }
}

impl Wavefront {
    /// The wavefront form of `scene` and `integrator`, or `None` when they are not of the
    /// kind it handles (see the module documentation).
    ///
    /// # Example
    ///
    /// ```
    /// use mclab::tracer::integrator::{Integrator, IntegratorKind, Mutant};
    /// use mclab::tracer::render::tile_batch_scalar;
    /// use mclab::tracer::scene::Scene;
    /// use mclab::tracer::wavefront::Wavefront;
    /// let sets = ["camera.width=8".to_string(), "camera.height=8".to_string()];
    /// let scene = Scene::load("experiments/scenes/shadow.toml".as_ref(), &sets).unwrap();
    /// let it = Integrator { kind: IntegratorKind::Light, settings: scene.settings, mutant: Mutant::None };
    /// let w = Wavefront::new(&scene, &it).unwrap();
    /// let tile = (0, 0, 8, 8);
    /// assert_eq!(w.tile_batch(&scene, 4, 1, tile, 0), tile_batch_scalar(&scene, &it, 4, 1, tile, 0));
    /// ```
    pub fn new(scene: &Scene, integrator: &Integrator) -> Option<Wavefront> {
        if !matches!(
            integrator.kind,
            IntegratorKind::Light
                | IntegratorKind::Bsdf
                | IntegratorKind::Nee
                | IntegratorKind::Mis
        ) || integrator.mutant != Mutant::None
            || scene.environment().is_some()
            || scene.lights().len() != 1
            || scene.objects().len() > 64
            || scene.selector().sample(0.5) != Some((0, 1.0))
        {
            return None;
        }
        let Light::Area { object: lo } = scene.lights()[0] else {
            return None;
        };
        let light = match (scene.objects()[lo].shape, scene.area_sampler(lo)?) {
            (Shape::Disk { n, .. }, &AreaSampler::Disk { polar, axes, .. }) => WaveDiskLight {
                polar,
                axes,
                n,
                emission: scene.objects()[lo].emission,
            },
            _ => return None,
        };
        if !(light.emission > 0.0 && light.emission.is_finite()) {
            return None;
        }
        let mut objects = Vec::with_capacity(scene.objects().len());
        for (r, o) in scene.objects().iter().enumerate() {
            let Bsdf::Diffuse { albedo } = o.material.bsdf else {
                return None;
            };
            if r != lo && o.emission != 0.0 {
                return None;
            }
            let (kind, center, n, extent) = match o.shape {
                Shape::Rectangle {
                    center,
                    n,
                    dual_u,
                    dual_v,
                    ..
                } => (Planar::Rectangle { dual_u, dual_v }, center, n, 0.0),
                Shape::Disk { center, n, radius } => (Planar::Disk { radius }, center, n, radius),
                _ => return None,
            };
            let occluders = scene
                .occluders(r, 0)
                .iter()
                .fold(0u64, |m, &k| m | (1u64 << k));
            objects.push(WaveObject {
                kind,
                center,
                n,
                extent,
                center_max: center.abs().max_element(),
                emission: o.emission,
                material: o.material,
                albedo,
                occluders,
            });
        }
        let casters = objects.iter().fold(0u64, |m, o| m | o.occluders);
        let mut emission = [0.0; 64];
        for (e, o) in emission.iter_mut().zip(&objects) {
            *e = o.emission;
        }
        Some(Wavefront {
            emission,
            objects,
            casters,
            light,
            integrator: *integrator,
            light_pmf: scene.selector().pmf(0),
            light_pdf_area: scene.area_sampler(lo)?.pdf_area(),
        })
    }

    /// The per-pixel moments of batch `b` over `tile` (row-major inside the tile) and the
    /// rays traced: [`crate::tracer::render::tile_batch`]'s result, the same bits. Runs the
    /// widest copy this CPU has ([`Width::widest`]).
    pub fn tile_batch(
        &self,
        scene: &Scene,
        spp: u64,
        seed: u64,
        tile: (u32, u32, u32, u32),
        b: u64,
    ) -> (Vec<Moments>, u64) {
        self.tile_batch_with(Width::widest(), scene, spp, seed, tile, b)
            .expect("the widest width is available")
    }

    /// [`Wavefront::tile_batch`] compiled for `width` (every copy gives the same bits), or
    /// `None` when this CPU cannot run it.
    pub fn tile_batch_with(
        &self,
        width: Width,
        scene: &Scene,
        spp: u64,
        seed: u64,
        tile: (u32, u32, u32, u32),
        b: u64,
    ) -> Option<(Vec<Moments>, u64)> {
        // The closure is inlined into the copy for `width` (else its body, the whole render
        // loop, is compiled once for the baseline).
        with_width(
            width,
            #[inline(always)]
            move || self.run(width, scene, spp, seed, tile, b),
        )
        .ok()
    }

    #[inline(always)]
    fn run(
        &self,
        width: Width,
        scene: &Scene,
        spp: u64,
        seed: u64,
        (x0, y0, x1, y1): (u32, u32, u32, u32),
        b: u64,
    ) -> (Vec<Moments>, u64) {
        let tw = (x1 - x0) as usize;
        let npix = (tw * (y1 - y0) as usize).min(L);
        let ns = ((spp - b * SPP_BATCH).min(SPP_BATCH)) as usize;
        let image_width = scene.camera.width as u64;
        // The lanes' arrays (~100 kB) are kept per thread between calls: every value a wave
        // reads is written earlier in the same wave, and every sample value of pixel `p`
        // (`p < npix`) and sample `j < ns` when its path ends, before the moments read it;
        // so what is left from the last call never matters.
        let mut st = SCRATCH
            .with(|c| c.borrow_mut().take())
            .unwrap_or_else(lanes);
        // Each pixel's stream: `pixel_batch_rng(seed, y·width + x, b)`.
        let mut rng = [[0u64; L]; 4];
        for i in 0..npix {
            let (x, y) = (x0 + (i % tw) as u32, y0 + (i / tw) as u32);
            st.xf[i] = x as f64;
            st.yf[i] = y as f64;
            let s = batch_state(stream_seed(seed, y as u64 * image_width + x as u64), b);
            for k in 0..4 {
                rng[k][i] = s[k];
            }
        }
        let mut rays = 0u64;
        // Whether `st.s[k][p]` is pixel `p`'s stream for every `p < npix` (then `rng` may
        // be stale): after a wave whose every path ended at its camera vertex, in its own
        // lane.
        let mut in_lanes = false;
        for j in 0..ns {
            if !in_lanes {
                st.s = rng;
            }
            in_lanes = false;
            self.camera_rays(width, scene, &mut st, npix);
            let mut n = npix;
            let mut depth = 1u32;
            while n > 0 {
                rays += n as u64;
                self.trace(width, &mut st, n, self.needs_hit_points(depth));
                rays += self.vertex(width, &mut st, n, depth);
                if depth == 1 && !st.more[..n].iter().any(|&m| m) {
                    // Every path ends at its camera vertex, where lane `i` is pixel `i`
                    // (`camera_kernel`): the results go to the pixels in lane order and the
                    // streams stay in their lanes for the next wave.
                    st.vals[j][..n].copy_from_slice(&st.l[..n]);
                    in_lanes = true;
                    break;
                }
                // Paths that end: their result and stream go back to the pixel (every
                // pixel's path ends in some wave's compaction, so by the end of the wave
                // `rng` holds every pixel's stream).
                let mut w = 0;
                for i in 0..n {
                    let p = st.pix[i] as usize;
                    if st.more[i] {
                        if w != i {
                            move_lane(&mut st, i, w);
                        }
                        w += 1;
                    } else {
                        st.vals[j][p] = st.l[i];
                        for k in 0..4 {
                            rng[k][p] = st.s[k][i];
                        }
                    }
                }
                n = w;
                depth += 1;
            }
        }
        moments_kernel(width, ns, npix, &st.vals, &mut st.moments);
        let out = st.moments[..npix].to_vec();
        SCRATCH.with(|c| *c.borrow_mut() = Some(st));
        (out, rays)
    }

    /// Every pixel's camera ray (lane `i` = pixel `i` of the tile), by its jitter `u` drawn
    /// first from its stream.
    #[inline(always)]
    fn camera_rays(&self, width: Width, scene: &Scene, st: &mut Lanes, n: usize) {
        let n = n.min(L);
        let [u0, u1, _] = &mut st.u;
        draw2(width, &mut st.s, n, u0, u1);
        camera_kernel(
            width,
            n,
            scene.camera,
            &st.xf,
            &st.yf,
            &st.u[0],
            &st.u[1],
            &mut st.o,
            &mut st.d,
            &mut st.beta,
            &mut st.l,
            &mut st.pix,
        );
    }

    /// Whether the vertices at depth `depth` read their hit points: `light` samples the
    /// light at its one vertex, `mis` weights the emission it finds by the light's density
    /// from the previous vertex toward the hit point, and the others read the point only
    /// where they scatter (`depth ≤ max_depth`).
    #[inline(always)]
    fn needs_hit_points(&self, depth: u32) -> bool {
        matches!(
            self.integrator.kind,
            IntegratorKind::Light | IntegratorKind::Mis
        ) || depth <= self.integrator.settings.max_depth
    }

    /// The nearest hit of every lane's ray: `t`, `obj` and the object's plane data, then,
    /// where `points`, the hit point re-projected onto the plane and its error bound
    /// ([`Shape::hit_at`]).
    #[inline(always)]
    fn trace(&self, width: Width, st: &mut Lanes, n: usize, points: bool) {
        let n = n.min(L);
        for i in 0..n {
            st.t[i] = f64::INFINITY;
            st.obj[i] = NONE;
        }
        for (k, obj) in self.objects.iter().enumerate() {
            let obj = *obj;
            let (o, d) = (&st.o, &st.d);
            let (t, hit, gn, gc) = (&mut st.t, &mut st.obj, &mut st.gn, &mut st.gc);
            let (extent, cmax) = (&mut st.extent, &mut st.cmax);
            let k = k as u32;
            match (obj.kind, points) {
                (Planar::Rectangle { dual_u, dual_v }, true) => nearest_rect(
                    width, n, k, obj, dual_u, dual_v, o, d, t, hit, gn, gc, extent, cmax,
                ),
                (Planar::Rectangle { dual_u, dual_v }, false) => nearest_rect_hit(
                    width, n, k, obj, dual_u, dual_v, o, d, t, hit, gn, gc, extent, cmax,
                ),
                (Planar::Disk { radius }, true) => {
                    nearest_disk(width, n, k, obj, radius, o, d, t, hit, gn, gc, extent, cmax)
                }
                (Planar::Disk { radius }, false) => {
                    nearest_disk_hit(width, n, k, obj, radius, o, d, t, hit, gn, gc, extent, cmax)
                }
            }
        }
        if !points {
            return;
        }
        hit_points(
            width,
            n,
            &st.o,
            &st.d,
            &st.t,
            &st.gc,
            &st.gn,
            &st.cmax,
            &st.extent,
            &mut st.p,
            &mut st.perr,
        );
    }

    /// Everything at the vertices the lanes' rays reached (depth `depth`): emission, one
    /// light sample, and for `nee` the BSDF sample, roulette and the continuation ray; sets
    /// `more`. Returns the shadow rays traced.
    #[inline(always)]
    fn vertex(&self, width: Width, st: &mut Lanes, n: usize, depth: u32) -> u64 {
        let n = n.min(L);
        let light_only = self.integrator.kind == IntegratorKind::Light;
        // `bsdf` takes no light sample and counts emission at every vertex; `nee` counts it
        // at the camera vertex only (every vertex here is diffuse, so a light sample was
        // taken before any later one).
        let bsdf_only = self.integrator.kind == IntegratorKind::Bsdf;
        // `mis` counts emission at every vertex, weighted by the power heuristic after the
        // first (every vertex here is diffuse, none is delta).
        let mis = self.integrator.kind == IntegratorKind::Mis;
        if !light_only && !mis && depth > self.integrator.settings.max_depth {
            // Past `max_depth` no lane scatters: `bsdf` counts the emission it found (as at
            // every vertex), `nee` counts emission at the camera vertex only, and every path
            // ends here.
            if depth == 1 || bsdf_only {
                emission_kernel(
                    width,
                    n,
                    &self.emission,
                    &st.obj,
                    &st.d,
                    &st.gn,
                    &st.beta,
                    &mut st.l,
                );
            }
            st.live[..n].fill(false);
            st.more[..n].fill(false);
            return 0;
        }
        // Control: emission, shading normal, which lanes sample the light.
        for i in 0..n {
            st.live[i] = false;
            st.more[i] = false;
            let obj = st.obj[i];
            if obj == NONE {
                continue;
            }
            let o = &self.objects[obj as usize];
            let ng = get3(&st.gn, i);
            let wo = -get3(&st.d, i);
            if mis {
                let e = emitted_toward(o.emission, wo, ng);
                if e > 0.0 {
                    let w = if depth == 1 {
                        1.0
                    } else {
                        let pl = area_light_pdf(
                            self.light_pdf_area,
                            get3(&st.prev, i),
                            get3(&st.p, i),
                            ng,
                        );
                        power_heuristic(st.pb[i], self.light_pmf * pl)
                    };
                    st.l[i] += st.beta[i] * e * w;
                }
            } else if depth == 1 || bsdf_only {
                let e = emitted_toward(o.emission, wo, ng);
                st.l[i] = if light_only {
                    e
                } else {
                    st.l[i] + st.beta[i] * e
                };
            }
            if !light_only && depth > self.integrator.settings.max_depth {
                continue;
            }
            let Some(ns) = o.material.shading_normal(ng, wo) else {
                continue;
            };
            if o.material.is_black() {
                continue;
            }
            set3(&mut st.sn, i, ns);
            st.albedo[i] = o.albedo;
            st.occ[i] = o.occluders;
            st.live[i] = true;
        }
        if !st.live[..n].iter().any(|&l| l) {
            // No lane scatters here (past `max_depth`, a miss, the back of a one-sided
            // surface, a black material): every path ends with what it has, and no stage
            // below would draw a number, trace a ray or change a result.
            return 0;
        }
        let mut shadow = 0;
        if !bsdf_only {
            // `ul` (the one light is chosen whatever it is), then the point on the light.
            {
                let [u0, u1, u2] = &mut st.u;
                draw3_masked(width, &mut st.s, &st.live, n, u2, u0, u1);
            }
            shadow = self.direct(width, st, n);
            if light_only {
                for i in 0..n {
                    st.l[i] += st.val[i];
                    st.more[i] = false;
                }
                return shadow;
            }
            if mis {
                mis_direct_kernel(
                    width, n, &st.d, &st.sn, &st.wi, &st.albedo, &st.val, &st.lpdf, &st.beta,
                    &mut st.l,
                );
            } else {
                for i in 0..n {
                    st.l[i] = pick(st.live[i], st.l[i] + st.beta[i] * st.val[i], st.l[i]);
                }
            }
        }
        // BSDF sample (`u`, then `uc`): cosine-weighted about the shading normal.
        {
            let [u0, u1, u2] = &mut st.u;
            draw3_masked(width, &mut st.s, &st.live, n, u0, u1, u2);
        }
        bsdf_kernel(
            width,
            n,
            &st.d,
            &st.sn,
            &st.u[0],
            &st.u[1],
            &st.u[2],
            &st.live,
            &st.albedo,
            &mut st.wi,
            &mut st.bpdf,
            &mut st.more,
        );
        // Roulette (`Integrator::roulette`): a number is drawn where `pc < 1`; the
        // diffuse weight `f·cos/pdf` is the albedo.
        let it = self.integrator;
        for i in 0..n {
            let pc = it.continuation_probability(depth, st.albedo[i]);
            st.live[i] = st.more[i] & (pc < 1.0);
        }
        if st.live[..n].iter().any(|&l| l) {
            let [u0, _, _] = &mut st.u;
            draw1_masked(width, &mut st.s, &st.live, n, u0);
        }
        roulette_kernel(
            width,
            n,
            it,
            depth,
            &st.albedo,
            &st.live,
            &st.u[0],
            &mut st.more,
            &mut st.beta,
        );
        if mis {
            // The vertex and the BSDF density of the ray leaving it, for the weight of the
            // emission that ray finds.
            st.prev = st.p;
            st.pb = st.bpdf;
        }
        spawn_kernel(
            width, n, &st.p, &st.perr, &st.gn, &st.wi, &mut st.o, &mut st.d,
        );
        shadow
    }

    /// One light sample at every live lane ([`Scene::sample_light`] for the disk light and
    /// `light::direct`): `val` is `f·cos·Li/pdf`, `0` where the sample misses, faces away
    /// or is occluded. Returns the shadow rays traced.
    #[inline(always)]
    fn direct(&self, width: Width, st: &mut Lanes, n: usize) -> u64 {
        let n = n.min(L);
        let [u0, u1, _] = &st.u;
        light_kernel(
            width,
            n,
            self.light,
            u0,
            u1,
            &st.d,
            &st.p,
            &st.perr,
            &st.gn,
            &st.sn,
            &st.albedo,
            &st.live,
            &mut st.wi,
            &mut st.val,
            &mut st.lpdf,
            &mut st.more,
            &mut st.t,
            &mut st.o,
        );
        let mut shadow = 0u64;
        for i in 0..n {
            shadow += u64::from(st.more[i]);
        }
        // Shadow rays against each object that can block some lane's ray.
        for (k, obj) in self.objects.iter().enumerate() {
            if (self.casters >> k) & 1 == 0 {
                continue;
            }
            let (center, normal) = (obj.center, obj.n);
            let (o, d, t, occ, val) = (&st.o, &st.wi, &st.t, &st.occ, &mut st.val);
            match obj.kind {
                Planar::Rectangle { dual_u, dual_v } => blocked_rect(
                    width, n, k, center, normal, dual_u, dual_v, o, d, t, occ, val,
                ),
                Planar::Disk { radius } => {
                    blocked_disk(width, n, k, center, normal, radius, o, d, t, occ, val)
                }
            }
        }
        shadow
    }
}

/// The inputs of [`light_kernel`] at the vertex: the incoming ray's direction, hit point,
/// its error, geometric and shading normals, albedo, and which lanes sample.
type VertexIn<'a> = (
    &'a [[f64; L]; 3],
    &'a [[f64; L]; 3],
    &'a [f64; L],
    &'a [[f64; L]; 3],
    &'a [[f64; L]; 3],
    &'a [f64; L],
    &'a [bool; L],
);

/// The outputs of [`light_kernel`]: direction, value, whether a shadow ray is traced, its
/// length and origin.
type LightOut<'a> = (
    &'a mut [[f64; L]; 3],
    &'a mut [f64; L],
    &'a mut [f64; L],
    &'a mut [bool; L],
    &'a mut [f64; L],
    &'a mut [[f64; L]; 3],
);

/// The light sample of every lane below `n` (the disk light `lt`, uniforms `u`): its
/// direction, `f·cos·Li/pdf` (before the shadow test), whether it needs a shadow ray, the
/// ray's length and origin. Separate borrows, so the loop needs no alias checks.
#[inline(always)]
fn light_body(
    n: usize,
    lt: WaveDiskLight,
    (u0, u1): (&[f64; L], &[f64; L]),
    (d, p, perr, gn, sn, albedo, live): VertexIn<'_>,
    (wi_out, val, lpdf, more, t, o_out): LightOut<'_>,
) {
    for i in 0..n.min(L) {
        // `Scene::sample_light` for the one disk light (selection probability 1), then
        // `light::direct`'s contribution before the shadow test.
        let (q, pdf_area) = disk_point(&lt.polar, &lt.axes, DVec2::new(u0[i], u1[i]));
        let pi = get3(p, i);
        let (wi, pdf, dist, faces) = toward_area_sample(pi, q, lt.n, pdf_area);
        let ns = get3(sn, i);
        let (c, needs_ray) = unshadowed(&diffuse(albedo[i]), -get3(d, i), ns, wi, lt.emission, pdf);
        let ok = live[i] & faces & (pdf > 0.0) & pdf.is_finite() & needs_ray;
        set3(wi_out, i, wi);
        val[i] = pick(ok, c, 0.0);
        lpdf[i] = pdf;
        more[i] = ok;
        t[i] = dist;
        set3(
            o_out,
            i,
            offset_ray_origin(pi, DVec3::splat(perr[i]), get3(gn, i), wi),
        );
    }
}

/// The nearest-hit record a trace keeps per lane: `t`, object, its normal, center, error
/// extent and `|center|∞`.
type NearestOut<'a> = (
    &'a mut [f64; L],
    &'a mut [u32; L],
    &'a mut [[f64; L]; 3],
    &'a mut [[f64; L]; 3],
    &'a mut [f64; L],
    &'a mut [f64; L],
);

/// The nearest-hit update of every lane against object `k` (inside test `inside`): `t`,
/// object and normal where it is hit first, and with `POINTS` the center, error extent and
/// `|center|∞` that [`hit_points`] reads (without, those three are left as they are).
#[inline(always)]
fn nearest_kernel<const POINTS: bool>(
    n: usize,
    k: u32,
    obj: WaveObject,
    (o, d): (&[[f64; L]; 3], &[[f64; L]; 3]),
    (t_out, obj_out, gn, gc, extent, cmax): NearestOut<'_>,
    inside: impl Fn(DVec3) -> bool,
) {
    for i in 0..n.min(L) {
        let (t, hit) = plane_hit(obj.center, obj.n, get3(o, i), get3(d, i), t_out[i], &inside);
        t_out[i] = pick(hit, t, t_out[i]);
        obj_out[i] = if hit { k } else { obj_out[i] };
        for c in 0..3 {
            gn[c][i] = pick(hit, obj.n[c], gn[c][i]);
        }
        if POINTS {
            for c in 0..3 {
                gc[c][i] = pick(hit, obj.center[c], gc[c][i]);
            }
            extent[i] = pick(hit, obj.extent, extent[i]);
            cmax[i] = pick(hit, obj.center_max, cmax[i]);
        }
    }
}

/// The shadow test of every lane against object `k` (where `k` is among the lane's
/// occluders): `val = 0` when it blocks.
#[inline(always)]
fn blocked_body(
    n: usize,
    k: usize,
    center: DVec3,
    normal: DVec3,
    (o, d, t, occ): ShadowRays<'_>,
    val: &mut [f64; L],
    inside: impl Fn(DVec3) -> bool,
) {
    for i in 0..n.min(L) {
        let (_, hit) = plane_hit(center, normal, get3(o, i), get3(d, i), t[i], &inside);
        let blocks = hit & ((occ[i] >> k) & 1 == 1);
        val[i] = pick(blocks, 0.0, val[i]);
    }
}

/// The shadow rays of a vertex: origin, direction, length, and each lane's occluder bits.
type ShadowRays<'a> = (
    &'a [[f64; L]; 3],
    &'a [[f64; L]; 3],
    &'a [f64; L],
    &'a [u64; L],
);

kernel! {
    /// The moments of each pixel `p < n` of its batch's `ns` sample values `vals[..ns][p]`:
    /// [`Moments::from_batch`] of them, the same bits. With a full batch (`ns =`
    /// [`SPP_BATCH`]) every loop inside it has a constant trip count, so it unrolls and the
    /// loop over the pixels vectorises (4 or 8 pixels per instruction).
    fn moments_kernel(
        ns: usize,
        n: usize,
        vals: &[[f64; L]; SPP],
        out: &mut [Moments; L],
    ) {
        if ns == SPP {
            for p in 0..n.min(L) {
                let xs: [f64; SPP] = std::array::from_fn(|j| vals[j][p]);
                out[p] = Moments::from_batch_plain(&xs);
            }
        } else {
            for p in 0..n.min(L) {
                let xs: [f64; SPP] = std::array::from_fn(|j| vals[j][p]);
                out[p] = Moments::from_batch_plain(&xs[..ns.min(SPP)]);
            }
        }
    }
}

kernel! {
    /// One uniform number into each of `a` and `b`, in that order, for each lane below `n`.
    fn draw2(s: &mut [[u64; L]; 4], n: usize, a: &mut [f64; L], b: &mut [f64; L]) {
        draw_all(s, n, a);
        draw_all(s, n, b);
    }
}

kernel! {
    /// [`draw_masked`] into `a`.
    fn draw1_masked(s: &mut [[u64; L]; 4], mask: &[bool; L], n: usize, a: &mut [f64; L]) {
        draw_masked(s, mask, n, a);
    }
}

kernel! {
    /// [`draw_masked`] into `a`, `b`, `c`, in that order (each lane's stream is its own, so
    /// lane by lane is the same as array by array); the state stays in registers between
    /// the three draws.
    fn draw3_masked(
        s: &mut [[u64; L]; 4],
        mask: &[bool; L],
        n: usize,
        a: &mut [f64; L],
        b: &mut [f64; L],
        c: &mut [f64; L],
    ) {
        for i in 0..n.min(L) {
            let m = mask[i];
            let mut st = [s[0][i], s[1][i], s[2][i], s[3][i]];
            let mut one = || {
                let (x, next) = xoshiro_step(st);
                for k in 0..4 {
                    st[k] = if m { next[k] } else { st[k] };
                }
                unit_f64(x)
            };
            a[i] = one();
            b[i] = one();
            c[i] = one();
            for k in 0..4 {
                s[k][i] = st[k];
            }
        }
    }
}

kernel! {
    /// Every lane's camera ray through its pixel `(xf, yf)` by the jitter `(u0, u1)`; a new
    /// path (`beta = 1`, `l = 0`, pixel = lane).
    fn camera_kernel(
        n: usize,
        camera: super::camera::Camera,
        xf: &[f64; L],
        yf: &[f64; L],
        u0: &[f64; L],
        u1: &[f64; L],
        o: &mut [[f64; L]; 3],
        d: &mut [[f64; L]; 3],
        beta: &mut [f64; L],
        l: &mut [f64; L],
        pix: &mut [u32; L],
    ) {
        for i in 0..n.min(L) {
            let r = camera.ray_through(xf[i], yf[i], DVec2::new(u0[i], u1[i]));
            set3(o, i, r.o);
            set3(d, i, r.d);
            beta[i] = 1.0;
            l[i] = 0.0;
            pix[i] = i as u32;
        }
    }
}

kernel! {
    /// The nearest-hit update against parallelogram `k`.
    fn nearest_rect(
        n: usize,
        k: u32,
        obj: WaveObject,
        dual_u: DVec3,
        dual_v: DVec3,
        o: &[[f64; L]; 3],
        d: &[[f64; L]; 3],
        t: &mut [f64; L],
        hit: &mut [u32; L],
        gn: &mut [[f64; L]; 3],
        gc: &mut [[f64; L]; 3],
        extent: &mut [f64; L],
        cmax: &mut [f64; L],
    ) {
        let out = (t, hit, gn, gc, extent, cmax);
        nearest_kernel::<true>(n, k, obj, (o, d), out, move |p| inside_parallelogram(p, dual_u, dual_v));
    }
}

kernel! {
    /// [`nearest_rect`] for a trace whose hit points are not read: `gc`, `extent` and `cmax`
    /// are left as they are.
    fn nearest_rect_hit(
        n: usize,
        k: u32,
        obj: WaveObject,
        dual_u: DVec3,
        dual_v: DVec3,
        o: &[[f64; L]; 3],
        d: &[[f64; L]; 3],
        t: &mut [f64; L],
        hit: &mut [u32; L],
        gn: &mut [[f64; L]; 3],
        gc: &mut [[f64; L]; 3],
        extent: &mut [f64; L],
        cmax: &mut [f64; L],
    ) {
        let out = (t, hit, gn, gc, extent, cmax);
        nearest_kernel::<false>(n, k, obj, (o, d), out, move |p| inside_parallelogram(p, dual_u, dual_v));
    }
}

kernel! {
    /// The nearest-hit update against disk `k`.
    fn nearest_disk(
        n: usize,
        k: u32,
        obj: WaveObject,
        radius: f64,
        o: &[[f64; L]; 3],
        d: &[[f64; L]; 3],
        t: &mut [f64; L],
        hit: &mut [u32; L],
        gn: &mut [[f64; L]; 3],
        gc: &mut [[f64; L]; 3],
        extent: &mut [f64; L],
        cmax: &mut [f64; L],
    ) {
        let out = (t, hit, gn, gc, extent, cmax);
        let nn = obj.n;
        nearest_kernel::<true>(n, k, obj, (o, d), out, move |p| inside_disk(p, nn, radius));
    }
}

kernel! {
    /// [`nearest_disk`] for a trace whose hit points are not read: `gc`, `extent` and `cmax`
    /// are left as they are.
    fn nearest_disk_hit(
        n: usize,
        k: u32,
        obj: WaveObject,
        radius: f64,
        o: &[[f64; L]; 3],
        d: &[[f64; L]; 3],
        t: &mut [f64; L],
        hit: &mut [u32; L],
        gn: &mut [[f64; L]; 3],
        gc: &mut [[f64; L]; 3],
        extent: &mut [f64; L],
        cmax: &mut [f64; L],
    ) {
        let out = (t, hit, gn, gc, extent, cmax);
        let nn = obj.n;
        nearest_kernel::<false>(n, k, obj, (o, d), out, move |p| inside_disk(p, nn, radius));
    }
}

kernel! {
    /// The hit points re-projected onto their planes and their error bounds
    /// ([`Shape::hit_at`]).
    fn hit_points(
        n: usize,
        o: &[[f64; L]; 3],
        d: &[[f64; L]; 3],
        t: &[f64; L],
        gc: &[[f64; L]; 3],
        gn: &[[f64; L]; 3],
        cmax: &[f64; L],
        extent: &[f64; L],
        p_out: &mut [[f64; L]; 3],
        perr: &mut [f64; L],
    ) {
        for i in 0..n.min(L) {
            let (oi, di) = (get3(o, i), get3(d, i));
            let (c, nn) = (get3(gc, i), get3(gn, i));
            let (p, e) = planar_hit_point(Ray { o: oi, d: di }.at(t[i]), c, nn, cmax[i], extent[i]);
            set3(p_out, i, p);
            perr[i] = e;
        }
    }
}

kernel! {
    /// The light sample of every lane ([`light_body`]).
    fn light_kernel(
        n: usize,
        lt: WaveDiskLight,
        u0: &[f64; L],
        u1: &[f64; L],
        d: &[[f64; L]; 3],
        p: &[[f64; L]; 3],
        perr: &[f64; L],
        gn: &[[f64; L]; 3],
        sn: &[[f64; L]; 3],
        albedo: &[f64; L],
        live: &[bool; L],
        wi: &mut [[f64; L]; 3],
        val: &mut [f64; L],
        lpdf: &mut [f64; L],
        more: &mut [bool; L],
        t: &mut [f64; L],
        o: &mut [[f64; L]; 3],
    ) {
        let vertex = (d, p, perr, gn, sn, albedo, live);
        light_body(n, lt, (u0, u1), vertex, (wi, val, lpdf, more, t, o));
    }
}

kernel! {
    /// The shadow test against parallelogram `k`.
    fn blocked_rect(
        n: usize,
        k: usize,
        center: DVec3,
        normal: DVec3,
        dual_u: DVec3,
        dual_v: DVec3,
        o: &[[f64; L]; 3],
        d: &[[f64; L]; 3],
        t: &[f64; L],
        occ: &[u64; L],
        val: &mut [f64; L],
    ) {
        let rays = (o, d, t, occ);
        blocked_body(n, k, center, normal, rays, val, move |p| inside_parallelogram(p, dual_u, dual_v));
    }
}

kernel! {
    /// The shadow test against disk `k`.
    fn blocked_disk(
        n: usize,
        k: usize,
        center: DVec3,
        normal: DVec3,
        radius: f64,
        o: &[[f64; L]; 3],
        d: &[[f64; L]; 3],
        t: &[f64; L],
        occ: &[u64; L],
        val: &mut [f64; L],
    ) {
        let rays = (o, d, t, occ);
        blocked_body(n, k, center, normal, rays, val, move |p| inside_disk(p, normal, radius));
    }
}

kernel! {
    /// The BSDF sample of every lane ([`Material::sample`] of its diffuse material by `u`
    /// and `uc`), and whether its path goes on (a sample of weight `> 0`).
    fn bsdf_kernel(
        n: usize,
        d: &[[f64; L]; 3],
        sn: &[[f64; L]; 3],
        u0: &[f64; L],
        u1: &[f64; L],
        uc: &[f64; L],
        live: &[bool; L],
        albedo: &[f64; L],
        wi_out: &mut [[f64; L]; 3],
        pdf_out: &mut [f64; L],
        more: &mut [bool; L],
    ) {
        for i in 0..n.min(L) {
            let ns = get3(sn, i);
            let s = diffuse(albedo[i]).sample(-get3(d, i), ns, DVec2::new(u0[i], u1[i]), uc[i]);
            let (wi, pdf, ok) = match s {
                Some(s) => (s.wi, s.pdf, s.weight > 0.0),
                None => (DVec3::ZERO, 0.0, false),
            };
            set3(wi_out, i, wi);
            pdf_out[i] = pdf;
            more[i] = live[i] & ok;
        }
    }
}

kernel! {
    /// Roulette ([`Integrator::roulette`]: [`Integrator::continuation_probability`] of the
    /// weight `albedo` at vertex `depth`, played by [`Integrator::survival`] with the number
    /// `u0` where `live`, i.e. where `pc < 1`), and the throughput update `β·(w·factor)`.
    fn roulette_kernel(
        n: usize,
        it: Integrator,
        depth: u32,
        albedo: &[f64; L],
        live: &[bool; L],
        u0: &[f64; L],
        more: &mut [bool; L],
        beta: &mut [f64; L],
    ) {
        for i in 0..n.min(L) {
            let pc = it.continuation_probability(depth, albedo[i]);
            let (survives, factor) = it.survival(pc, u0[i]);
            more[i] &= !live[i] | survives;
            beta[i] *= albedo[i] * pick(live[i], factor, 1.0);
        }
    }
}

kernel! {
    /// `mis`'s light sample at every lane (`mis::li`): the contribution `val` (zero where
    /// the sample missed or was blocked) weighted by the power heuristic of its light density
    /// `lpdf` against the BSDF's density of its direction ([`Material::pdf`]), added where
    /// `val > 0`.
    fn mis_direct_kernel(
        n: usize,
        d: &[[f64; L]; 3],
        sn: &[[f64; L]; 3],
        wi: &[[f64; L]; 3],
        albedo: &[f64; L],
        val: &[f64; L],
        lpdf: &[f64; L],
        beta: &[f64; L],
        l: &mut [f64; L],
    ) {
        for i in 0..n.min(L) {
            let pb = diffuse(albedo[i]).pdf(-get3(d, i), get3(wi, i), get3(sn, i));
            let w = power_heuristic(lpdf[i], pb);
            let c = val[i];
            l[i] = pick(c > 0.0, l[i] + beta[i] * c * w, l[i]);
        }
    }
}

kernel! {
    /// The emission each lane's ray found, added to its path's value: `l + β·e` with `e`
    /// [`emitted_toward`] the ray of the nearest object's `emission`, where the ray hit an
    /// object (`obj ≠ NONE`).
    fn emission_kernel(
        n: usize,
        emission: &[f64; 64],
        obj: &[u32; L],
        d: &[[f64; L]; 3],
        gn: &[[f64; L]; 3],
        beta: &[f64; L],
        l: &mut [f64; L],
    ) {
        for i in 0..n.min(L) {
            let k = obj[i];
            let e = emitted_toward(emission[(k as usize).min(63)], -get3(d, i), get3(gn, i));
            l[i] = pick(k != NONE, l[i] + beta[i] * e, l[i]);
        }
    }
}

kernel! {
    /// The continuation rays: spawned off the hit point along `wi`.
    fn spawn_kernel(
        n: usize,
        p: &[[f64; L]; 3],
        perr: &[f64; L],
        gn: &[[f64; L]; 3],
        wi: &[[f64; L]; 3],
        o: &mut [[f64; L]; 3],
        d: &mut [[f64; L]; 3],
    ) {
        for i in 0..n.min(L) {
            let w = get3(wi, i);
            set3(o, i, offset_ray_origin(get3(p, i), DVec3::splat(perr[i]), get3(gn, i), w));
            set3(d, i, w);
        }
    }
}

/// Copies the state a path carries to the next bounce from lane `i` to lane `w ≤ i`.
#[inline(always)]
fn move_lane(st: &mut Lanes, i: usize, w: usize) {
    for k in 0..4 {
        st.s[k][w] = st.s[k][i];
    }
    st.pix[w] = st.pix[i];
    for k in 0..3 {
        st.o[k][w] = st.o[k][i];
        st.d[k][w] = st.d[k][i];
    }
    st.beta[w] = st.beta[i];
    st.l[w] = st.l[i];
    for k in 0..3 {
        st.prev[k][w] = st.prev[k][i];
    }
    st.pb[w] = st.pb[i];
}

thread_local! {
    /// Each thread's [`Lanes`], reused from one tile batch to the next.
    static SCRATCH: std::cell::RefCell<Option<Box<Lanes>>> = const { std::cell::RefCell::new(None) };
}

/// A zeroed [`Lanes`] on the heap.
fn lanes() -> Box<Lanes> {
    Box::new(Lanes {
        s: [[0; L]; 4],
        xf: [0.0; L],
        yf: [0.0; L],
        pix: [0; L],
        o: [[0.0; L]; 3],
        d: [[0.0; L]; 3],
        beta: [0.0; L],
        l: [0.0; L],
        t: [0.0; L],
        obj: [NONE; L],
        gn: [[0.0; L]; 3],
        gc: [[0.0; L]; 3],
        extent: [0.0; L],
        cmax: [0.0; L],
        p: [[0.0; L]; 3],
        perr: [0.0; L],
        sn: [[0.0; L]; 3],
        albedo: [0.0; L],
        occ: [0; L],
        live: [false; L],
        u: [[0.0; L]; 3],
        val: [0.0; L],
        wi: [[0.0; L]; 3],
        more: [false; L],
        lpdf: [0.0; L],
        bpdf: [0.0; L],
        prev: [[0.0; L]; 3],
        pb: [0.0; L],
        vals: [[0.0; L]; SPP],
        moments: [Moments::new(); L],
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::points::stream::{batch_rng, state_words, uniform};

    /// The lanes' generator is `batch_rng`'s, output for output; would catch a wrong seed
    /// expansion or step.
    #[test]
    fn lane_streams_are_batch_rng_streams() {
        for (seed, k) in [(0u64, 0u64), (0x5eed_0001, 7), (u64::MAX, 123_456)] {
            let mut rng = batch_rng(seed, k);
            let st = state_words(&batch_rng(seed, k));
            let mut s = [[0u64; L]; 4];
            for c in 0..4 {
                s[c][3] = st[c];
            }
            let mut out = [0.0; L];
            for _ in 0..100 {
                draw_all(&mut s, 4, &mut out);
                assert_eq!(out[3].to_bits(), uniform(&mut rng).to_bits());
            }
        }
    }
}
