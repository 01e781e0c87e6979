//! The wavefront renderer: one tile's pixels traced together, stage by stage, for the scenes
//! and integrators where that pays (planar shapes, diffuse materials, one disk light —
//! `shadow.toml`), with the same estimator and the same bits as the per-pixel path.
//!
//! # Mapping
//!
//! Lane `i` of a wave is pixel `i` of the tile (row-major). Sample `j` of every pixel of
//! the tile is one wave: the camera rays of all lanes are generated, then every shape is
//! intersected by one loop over the lanes (plane test, inside test and the nearest-hit
//! update as selects, no branches), then the light samples and shadow rays likewise, then
//! (`nee`) the BSDF samples, roulette and the continuation rays, bounce after bounce, the
//! lanes whose paths ended removed in between (stable compaction). Each lane draws its
//! uniform numbers from its own pixel's stream ([`crate::tracer::render::pixel_batch_rng`])
//! in exactly the order the per-pixel integrator does, and every lane performs the same
//! IEEE-754 operations in the same order as [`crate::tracer::integrator`]'s scalar code (the
//! same `glam` and `math` functions, called per lane), so a tile's moments are the same
//! bits either way (tested in `tests/tracer_wavefront.rs`). The arithmetic loops are
//! compiled twice, for the x86-64 baseline and with AVX2 enabled (4 lanes per register),
//! picked at run time by `is_x86_feature_detected!` as in [`crate::warp::batch`]; no fused
//! multiply-add is enabled, so both copies give the same bits on every machine.
//!
//! Which scenes: every shape a rectangle or a disk, every material diffuse, exactly one
//! light, an emitting disk (area-sampled by the polar map, as [`Scene::sample_light`] does
//! for disks), no environment, at most 64 shapes; integrators `light` and `nee` without a
//! mutant. [`Wavefront::new`] returns `None` for anything else, and the render falls back
//! to the per-pixel path.

// Lane loops index several arrays by the lane on purpose (structure of arrays).
#![allow(clippy::needless_range_loop)]

use super::integrator::{Integrator, IntegratorKind, Mutant};
use super::light::Light;
use super::material::Bsdf;
#[cfg(doc)]
use super::ray::offset_ray_origin;
use super::ray::{P_ERROR_REL, Ray};
use super::render::{SPP_BATCH, TILE};
use super::sampling::{AreaSampler, cosine_hemisphere};
use super::scene::Scene;
use super::shape::Shape;
use crate::math::{INV_PI, sin_cos_2pi};
use crate::points::stream::{splitmix64, stream_seed};
use crate::stats::moments::Moments;
use glam::{DVec2, DVec3};

/// Lanes of a wave: the pixels of a full tile.
const L: usize = (TILE * TILE) as usize;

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

/// One shape as the wavefront sees it.
#[derive(Debug, Clone, Copy)]
struct Object {
    kind: Planar,
    center: DVec3,
    n: DVec3,
    /// The `extent` of [`Shape::hit_at`]'s error bound (radius for disks, 0 otherwise).
    extent: f64,
    /// `|center|∞`.
    center_max: f64,
    emission: f64,
    albedo: f64,
    two_sided: bool,
    /// Bit `k` set when object `k` can block a shadow ray from this object to the light.
    occluders: u64,
}

/// The scene's one light: an emitting disk sampled uniformly by area (polar map).
#[derive(Debug, Clone, Copy)]
struct DiskLight {
    center: DVec3,
    x: DVec3,
    y: DVec3,
    n: DVec3,
    radius: f64,
    pdf_area: f64,
    emission: f64,
}

/// A scene and integrator in the form the wavefront renderer traces.
#[derive(Debug, Clone)]
pub struct Wavefront {
    objects: Vec<Object>,
    light: DiskLight,
    kind: IntegratorKind,
    max_depth: u32,
    rr_start: u32,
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
}

/// The Xoshiro256++ state of `Xoshiro256PlusPlus::seed_from_u64(z)`: four SplitMix64
/// outputs (Blackman and Vigna 2018, "Scrambled linear pseudorandom number generators").
#[inline]
fn xoshiro_state(z: u64) -> [u64; 4] {
    const PHI: u64 = 0x9e37_79b9_7f4a_7c15;
    [0, 1, 2, 3].map(|k: u64| splitmix64(z.wrapping_add(k.wrapping_mul(PHI))))
}

/// One Xoshiro256++ step of lane `i`: the output and the next state.
#[inline(always)]
fn step(s: &[[u64; L]; 4], i: usize) -> (u64, [u64; 4]) {
    let (s0, s1, s2, s3) = (s[0][i], s[1][i], s[2][i], s[3][i]);
    let x = s0.wrapping_add(s3).rotate_left(23).wrapping_add(s0);
    let t = s1 << 17;
    let s2 = s2 ^ s0;
    let s3 = s3 ^ s1;
    let s1 = s1 ^ s2;
    let s0 = s0 ^ s3;
    let s2 = s2 ^ t;
    let s3 = s3.rotate_left(45);
    (x, [s0, s1, s2, s3])
}

/// [`crate::points::stream::uniform`]'s value of the output `x`, `⌊x/2¹¹⌋·2⁻⁵³`, by integer
/// operations and exact float additions (no 64-bit integer conversion, which AVX2 lacks):
/// the top 21 and low 32 bits of `v = ⌊x/2¹¹⌋` become exact floats by the `2⁸⁴`/`2⁵²`
/// exponent trick, and their sum is `v` exactly (`v < 2⁵³`).
#[inline(always)]
fn to_unit(x: u64) -> f64 {
    const TWO52: f64 = 4503599627370496.0;
    const TWO84: f64 = 19342813113834066795298816.0;
    let v = x >> 11;
    let hi = f64::from_bits(0x4530_0000_0000_0000 | (v >> 32)) - TWO84;
    let lo = f64::from_bits(0x4330_0000_0000_0000 | (v & 0xffff_ffff)) - TWO52;
    (hi + lo) * (1.0 / (1u64 << 53) as f64)
}

/// One uniform number for each lane below `n` into `out`, from the lane's stream.
#[inline(always)]
fn draw_all(s: &mut [[u64; L]; 4], n: usize, out: &mut [f64; L]) {
    for i in 0..n.min(L) {
        let (x, next) = step(s, i);
        for k in 0..4 {
            s[k][i] = next[k];
        }
        out[i] = to_unit(x);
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
        out[i] = to_unit(x);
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
/// t_max` and inside), by the same operations as the per-pixel test.
#[inline(always)]
fn plane_hit(
    center: DVec3,
    n: DVec3,
    o: DVec3,
    d: DVec3,
    t_max: f64,
    inside: impl Fn(DVec3) -> bool,
) -> (f64, bool) {
    let denom = d.dot(n);
    let num = (center - o).dot(n);
    let reject =
        (denom == 0.0) | ((num > 0.0) != (denom > 0.0)) | (num.abs() >= t_max * denom.abs());
    let t = num / denom;
    let p = (o + d * t) - center;
    (t, !reject & (t > 0.0) & (t < t_max) & inside(p))
}

/// `x` moved one ulp in the direction of `offset` (`f64::next_up`/`next_down` for finite
/// `x`, unchanged where `offset = 0`), by integer selects.
#[inline(always)]
fn round_away(x: f64, offset: f64) -> f64 {
    const SIGN: u64 = 1 << 63;
    let b = x.to_bits();
    let abs = b & !SIGN;
    let positive = b == abs;
    let up = if abs == 0 {
        1
    } else if positive {
        b.wrapping_add(1)
    } else {
        b.wrapping_sub(1)
    };
    let down = if abs == 0 {
        SIGN | 1
    } else if positive {
        b.wrapping_sub(1)
    } else {
        b.wrapping_add(1)
    };
    let r = if offset > 0.0 { up } else { b };
    f64::from_bits(if offset < 0.0 { down } else { r })
}

/// [`offset_ray_origin`] without branches (the same bits for finite input).
#[inline(always)]
fn offset_origin(p: DVec3, p_error: f64, n: DVec3, w: DVec3) -> DVec3 {
    let d = n.abs().dot(DVec3::splat(p_error));
    let offset = n * d;
    let flip = w.dot(n) < 0.0;
    let offset = DVec3::new(
        pick(flip, -offset.x, offset.x),
        pick(flip, -offset.y, offset.y),
        pick(flip, -offset.z, offset.z),
    );
    let po = p + offset;
    DVec3::new(
        round_away(po.x, offset.x),
        round_away(po.y, offset.y),
        round_away(po.z, offset.z),
    )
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
        if !matches!(integrator.kind, IntegratorKind::Light | IntegratorKind::Nee)
            || integrator.mutant != Mutant::None
            || scene.environment.is_some()
            || scene.lights.len() != 1
            || scene.objects.len() > 64
            || scene.selector.sample(0.5) != Some((0, 1.0))
        {
            return None;
        }
        let Light::Area { object: lo } = scene.lights[0] else {
            return None;
        };
        let light = match (scene.objects[lo].shape, scene.area_samplers[lo].as_ref()?) {
            (Shape::Disk { n, radius, .. }, s @ AreaSampler::Disk { axes, .. }) => DiskLight {
                center: axes[0],
                x: axes[1],
                y: axes[2],
                n,
                radius,
                pdf_area: s.sample(DVec2::ZERO).1,
                emission: scene.objects[lo].emission,
            },
            _ => return None,
        };
        if !(light.emission > 0.0 && light.emission.is_finite()) {
            return None;
        }
        let mut objects = Vec::with_capacity(scene.objects.len());
        for (r, o) in scene.objects.iter().enumerate() {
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
            objects.push(Object {
                kind,
                center,
                n,
                extent,
                center_max: center.abs().max_element(),
                emission: o.emission,
                albedo,
                two_sided: o.material.two_sided,
                occluders,
            });
        }
        Some(Wavefront {
            objects,
            light,
            kind: integrator.kind,
            max_depth: integrator.settings.max_depth,
            rr_start: integrator.settings.rr_start,
        })
    }

    /// The per-pixel moments of batch `b` over `tile` (row-major inside the tile) and the
    /// rays traced: [`crate::tracer::render::tile_batch`]'s result, the same bits.
    pub fn tile_batch(
        &self,
        scene: &Scene,
        spp: u64,
        seed: u64,
        tile: (u32, u32, u32, u32),
        b: u64,
    ) -> (Vec<Moments>, u64) {
        #[cfg(target_arch = "x86_64")]
        {
            if std::is_x86_feature_detected!("avx2") {
                // SAFETY: `tile_batch_avx2` only requires AVX2, which the CPU was just found
                // to have.
                return unsafe { self.tile_batch_avx2(scene, spp, seed, tile, b) };
            }
        }
        self.tile_batch_plain(scene, spp, seed, tile, b)
    }

    /// [`Wavefront::tile_batch`] compiled for the x86-64 baseline (for tests: it must give
    /// the same bits as the AVX2 copy).
    #[doc(hidden)]
    #[inline(never)]
    pub fn tile_batch_plain(
        &self,
        scene: &Scene,
        spp: u64,
        seed: u64,
        tile: (u32, u32, u32, u32),
        b: u64,
    ) -> (Vec<Moments>, u64) {
        self.run(scene, spp, seed, tile, b)
    }

    /// [`Wavefront::tile_batch_plain`] compiled with AVX2 enabled.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn tile_batch_avx2(
        &self,
        scene: &Scene,
        spp: u64,
        seed: u64,
        tile: (u32, u32, u32, u32),
        b: u64,
    ) -> (Vec<Moments>, u64) {
        self.run(scene, spp, seed, tile, b)
    }

    #[inline(always)]
    fn run(
        &self,
        scene: &Scene,
        spp: u64,
        seed: u64,
        (x0, y0, x1, y1): (u32, u32, u32, u32),
        b: u64,
    ) -> (Vec<Moments>, u64) {
        let tw = (x1 - x0) as usize;
        let npix = (tw * (y1 - y0) as usize).min(L);
        let ns = ((spp - b * SPP_BATCH).min(SPP_BATCH)) as usize;
        let width = scene.camera.width as u64;
        // The lanes' arrays (~70 kB) are kept per thread between calls: every value a wave
        // reads is written earlier in the same wave, so what is left from the last call
        // never matters.
        let mut st = SCRATCH
            .with(|c| c.borrow_mut().take())
            .unwrap_or_else(lanes);
        // Each pixel's stream: `pixel_batch_rng(seed, y·width + x, b)`.
        let mut rng = [[0u64; L]; 4];
        for i in 0..npix {
            let (x, y) = (x0 + (i % tw) as u32, y0 + (i / tw) as u32);
            st.xf[i] = x as f64;
            st.yf[i] = y as f64;
            let s = xoshiro_state(stream_seed(
                stream_seed(seed, y as u64 * width + x as u64),
                b,
            ));
            for k in 0..4 {
                rng[k][i] = s[k];
            }
        }
        let mut vals = vec![[0.0f64; SPP_BATCH as usize]; npix];
        let mut rays = 0u64;
        for j in 0..ns {
            st.s = rng;
            self.camera_rays(scene, &mut st, npix);
            let mut n = npix;
            let mut depth = 1u32;
            while n > 0 {
                rays += n as u64;
                self.trace(&mut st, n);
                rays += self.vertex(&mut st, n, depth);
                // Paths that end: their result and stream go back to the pixel.
                let mut w = 0;
                for i in 0..n {
                    let p = st.pix[i] as usize;
                    if st.more[i] {
                        move_lane(&mut st, i, w);
                        w += 1;
                    } else {
                        vals[p][j] = st.l[i];
                        for k in 0..4 {
                            rng[k][p] = st.s[k][i];
                        }
                    }
                }
                n = w;
                depth += 1;
            }
        }
        let out = vals.iter().map(|v| Moments::from_batch(&v[..ns])).collect();
        SCRATCH.with(|c| *c.borrow_mut() = Some(st));
        (out, rays)
    }

    /// Every pixel's camera ray (lane `i` = pixel `i` of the tile), by its jitter `u` drawn
    /// first from its stream.
    #[inline(always)]
    fn camera_rays(&self, scene: &Scene, st: &mut Lanes, n: usize) {
        let n = n.min(L);
        let [u0, u1, _] = &mut st.u;
        draw_all(&mut st.s, n, u0);
        draw_all(&mut st.s, n, u1);
        let camera = scene.camera;
        for i in 0..n {
            let r = camera.ray_through(st.xf[i], st.yf[i], DVec2::new(st.u[0][i], st.u[1][i]));
            set3(&mut st.o, i, r.o);
            set3(&mut st.d, i, r.d);
            st.beta[i] = 1.0;
            st.l[i] = 0.0;
            st.pix[i] = i as u32;
        }
    }

    /// The nearest hit of every lane's ray: `t`, `obj` and the object's plane data, then the
    /// hit point re-projected onto the plane and its error bound ([`Shape::hit_at`]).
    #[inline(always)]
    fn trace(&self, st: &mut Lanes, n: usize) {
        let n = n.min(L);
        for i in 0..n {
            st.t[i] = f64::INFINITY;
            st.obj[i] = NONE;
        }
        for (k, obj) in self.objects.iter().enumerate() {
            match obj.kind {
                Planar::Rectangle { dual_u, dual_v } => nearest(st, n, k, obj, |p: DVec3| {
                    let (a, b) = (p.dot(dual_u), p.dot(dual_v));
                    (a.abs() <= 0.5) & (b.abs() <= 0.5)
                }),
                Planar::Disk { radius } => {
                    let nn = obj.n;
                    nearest(st, n, k, obj, |p: DVec3| {
                        let r2 = p.length_squared() - crate::math::sqr(p.dot(nn));
                        r2 <= radius * radius
                    })
                }
            }
        }
        for i in 0..n {
            let (o, d) = (get3(&st.o, i), get3(&st.d, i));
            let (c, nn) = (get3(&st.gc, i), get3(&st.gn, i));
            let p = Ray { o, d }.at(st.t[i]);
            let p = p - nn * (p - c).dot(nn);
            let m = p.abs().max_element();
            let m = if m > st.cmax[i] { m } else { st.cmax[i] };
            set3(&mut st.p, i, p);
            st.perr[i] = P_ERROR_REL * (m + st.extent[i]);
        }
    }

    /// Everything at the vertices the lanes' rays reached (depth `depth`): emission, one
    /// light sample, and for `nee` the BSDF sample, roulette and the continuation ray; sets
    /// `more`. Returns the shadow rays traced.
    #[inline(always)]
    fn vertex(&self, st: &mut Lanes, n: usize, depth: u32) -> u64 {
        let n = n.min(L);
        let light_only = self.kind == IntegratorKind::Light;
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
            let c = wo.dot(ng);
            if depth == 1 {
                // `emitted`: one-sided along the geometric normal.
                let e = if o.emission > 0.0 && c > 0.0 {
                    o.emission
                } else {
                    0.0
                };
                st.l[i] = if light_only {
                    e
                } else {
                    st.l[i] + st.beta[i] * e
                };
            }
            if !light_only && depth > self.max_depth {
                continue;
            }
            let ns = if c > 0.0 {
                ng
            } else if c < 0.0 && o.two_sided {
                -ng
            } else {
                continue;
            };
            if o.albedo == 0.0 {
                continue;
            }
            set3(&mut st.sn, i, ns);
            st.albedo[i] = o.albedo;
            st.occ[i] = o.occluders;
            st.live[i] = true;
        }
        // `ul` (the one light is chosen whatever it is), then the point on the light.
        {
            let [u0, u1, u2] = &mut st.u;
            draw_masked(&mut st.s, &st.live, n, u2);
            draw_masked(&mut st.s, &st.live, n, u0);
            draw_masked(&mut st.s, &st.live, n, u1);
        }
        let shadow = self.direct(st, n);
        if light_only {
            for i in 0..n {
                st.l[i] += st.val[i];
                st.more[i] = false;
            }
            return shadow;
        }
        for i in 0..n {
            st.l[i] = pick(st.live[i], st.l[i] + st.beta[i] * st.val[i], st.l[i]);
        }
        // BSDF sample (`u`, then `uc`): cosine-weighted about the shading normal.
        {
            let [u0, u1, u2] = &mut st.u;
            draw_masked(&mut st.s, &st.live, n, u0);
            draw_masked(&mut st.s, &st.live, n, u1);
            draw_masked(&mut st.s, &st.live, n, u2);
        }
        for i in 0..n {
            let ns = get3(&st.sn, i);
            let (wi, pdf) = cosine_hemisphere(ns, DVec2::new(st.u[0][i], st.u[1][i]));
            set3(&mut st.wi, i, wi);
            st.more[i] = st.live[i] & (pdf > 0.0) & (wi.dot(ns) > 0.0) & (st.albedo[i] > 0.0);
        }
        // Roulette (`Integrator::roulette`): a number is drawn where `pc < 1`.
        if depth >= self.rr_start {
            for i in 0..n {
                let pc = st.albedo[i].clamp(0.05, 0.95);
                st.live[i] = st.more[i] & (pc < 1.0);
            }
            let [u0, _, _] = &mut st.u;
            draw_masked(&mut st.s, &st.live, n, u0);
            for i in 0..n {
                let pc = st.albedo[i].clamp(0.05, 0.95);
                let survive = !st.live[i] | (st.u[0][i] < pc);
                let rr = pick(st.live[i], 1.0 / pc, 1.0);
                st.more[i] &= survive;
                st.beta[i] *= st.albedo[i] * rr;
            }
        } else {
            for i in 0..n {
                st.beta[i] *= st.albedo[i] * 1.0;
            }
        }
        for i in 0..n {
            let wi = get3(&st.wi, i);
            let o = offset_origin(get3(&st.p, i), st.perr[i], get3(&st.gn, i), wi);
            set3(&mut st.o, i, o);
            set3(&mut st.d, i, wi);
        }
        shadow
    }

    /// One light sample at every live lane ([`Scene::sample_light`] for the disk light and
    /// `light::direct`): `val` is `f·cos·Li/pdf`, `0` where the sample misses, faces away
    /// or is occluded. Returns the shadow rays traced.
    #[inline(always)]
    fn direct(&self, st: &mut Lanes, n: usize) -> u64 {
        let n = n.min(L);
        let [u0, u1, _] = &st.u;
        light_kernel(
            n,
            self.light,
            (u0, u1),
            (&st.p, &st.perr, &st.gn, &st.sn, &st.albedo, &st.live),
            (&mut st.wi, &mut st.val, &mut st.more, &mut st.t, &mut st.o),
        );
        let mut shadow = 0u64;
        for i in 0..n {
            shadow += u64::from(st.more[i]);
        }
        // Shadow rays against each object that can block some lane.
        for (k, obj) in self.objects.iter().enumerate() {
            match obj.kind {
                Planar::Rectangle { dual_u, dual_v } => blocked(st, n, k, obj, |p: DVec3| {
                    let (a, b) = (p.dot(dual_u), p.dot(dual_v));
                    (a.abs() <= 0.5) & (b.abs() <= 0.5)
                }),
                Planar::Disk { radius } => {
                    let nn = obj.n;
                    blocked(st, n, k, obj, |p: DVec3| {
                        let r2 = p.length_squared() - crate::math::sqr(p.dot(nn));
                        r2 <= radius * radius
                    })
                }
            }
        }
        shadow
    }
}

/// The inputs of [`light_kernel`] at the vertex: hit point, its error, geometric and
/// shading normals, albedo, and which lanes sample.
type VertexIn<'a> = (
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
    &'a mut [bool; L],
    &'a mut [f64; L],
    &'a mut [[f64; L]; 3],
);

/// The light sample of every lane below `n` (the disk light `lt`, uniforms `u`): its
/// direction, `f·cos·Li/pdf` (before the shadow test), whether it needs a shadow ray, the
/// ray's length and origin. Separate borrows, so the loop needs no alias checks.
#[inline(always)]
fn light_kernel(
    n: usize,
    lt: DiskLight,
    (u0, u1): (&[f64; L], &[f64; L]),
    (p, perr, gn, sn, albedo, live): VertexIn<'_>,
    (wi_out, val, more, t, o_out): LightOut<'_>,
) {
    for i in 0..n.min(L) {
        // The polar map of the disk: r = R·√u₀, azimuth 2π·u₁.
        let r = lt.radius * u0[i].sqrt();
        let (s, c) = sin_cos_2pi(u1[i]);
        let (sx, sy) = (r * c, r * s);
        let q = lt.center + sx * lt.x + sy * lt.y;
        let pi = get3(p, i);
        let d = q - pi;
        let cq = -lt.n.dot(d);
        let d2 = d.length_squared();
        let dist = d2.sqrt();
        let wi = d * (1.0 / dist);
        let pdf = lt.pdf_area * d2 * dist / cq;
        let ns = get3(sn, i);
        let cos = wi.dot(ns);
        let f = albedo[i] * INV_PI;
        let ok = live[i]
            & (cq > 0.0)
            & (d2 > 0.0)
            & (pdf > 0.0)
            & pdf.is_finite()
            & (cos > 0.0)
            & (f > 0.0);
        set3(wi_out, i, wi);
        val[i] = pick(ok, f * cos * lt.emission / pdf, 0.0);
        more[i] = ok;
        t[i] = dist;
        set3(o_out, i, offset_origin(pi, perr[i], get3(gn, i), wi));
    }
}

/// The nearest-hit update of every lane against object `k`.
#[inline(always)]
fn nearest(st: &mut Lanes, n: usize, k: usize, obj: &Object, inside: impl Fn(DVec3) -> bool) {
    nearest_kernel(
        n,
        k as u32,
        *obj,
        (&st.o, &st.d),
        (
            &mut st.t,
            &mut st.obj,
            &mut st.gn,
            &mut st.gc,
            &mut st.extent,
            &mut st.cmax,
        ),
        inside,
    );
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

#[inline(always)]
fn nearest_kernel(
    n: usize,
    k: u32,
    obj: Object,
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
            gc[c][i] = pick(hit, obj.center[c], gc[c][i]);
        }
        extent[i] = pick(hit, obj.extent, extent[i]);
        cmax[i] = pick(hit, obj.center_max, cmax[i]);
    }
}

/// The shadow test of every lane against object `k` (where `k` is among the lane's
/// occluders): `val = 0` when it blocks.
#[inline(always)]
fn blocked(st: &mut Lanes, n: usize, k: usize, obj: &Object, inside: impl Fn(DVec3) -> bool) {
    let (center, normal) = (obj.center, obj.n);
    let (o, d, t, occ, val) = (&st.o, &st.wi, &st.t, &st.occ, &mut st.val);
    for i in 0..n.min(L) {
        let (_, hit) = plane_hit(center, normal, get3(o, i), get3(d, i), t[i], &inside);
        let blocks = hit & ((occ[i] >> k) & 1 == 1);
        val[i] = pick(blocks, 0.0, val[i]);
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
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::points::stream::{batch_rng, uniform};

    /// The lanes' generator is `batch_rng`'s, output for output; would catch a wrong seed
    /// expansion or step.
    #[test]
    fn lane_streams_are_batch_rng_streams() {
        for (seed, k) in [(0u64, 0u64), (0x5eed_0001, 7), (u64::MAX, 123_456)] {
            let mut rng = batch_rng(seed, k);
            let z = stream_seed(seed, k);
            let st = xoshiro_state(z);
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

    /// The integer-trick conversion is `uniform`'s at the ends and in between.
    #[test]
    fn unit_conversion_is_exact() {
        for x in [
            0u64,
            1 << 11,
            u64::MAX,
            u64::MAX >> 1,
            0x8000_0000_0000_0000,
            12345 << 40,
        ] {
            let expected = ((x >> 11) as i64) as f64 * (1.0 / (1u64 << 53) as f64);
            assert_eq!(to_unit(x).to_bits(), expected.to_bits(), "{x:#x}");
        }
        assert_eq!(to_unit(u64::MAX), crate::math::ONE_MINUS_EPSILON);
    }

    /// The branch-free spawn is `offset_ray_origin`, bit for bit, including zero and
    /// negative components, points at zero and tiny errors.
    #[test]
    fn offset_origin_is_offset_ray_origin() {
        use crate::tracer::ray::offset_ray_origin;
        let ps = [
            DVec3::ZERO,
            DVec3::new(1.0, -2.0, 0.0),
            DVec3::new(-1e-300, 3e5, -7.25),
            DVec3::new(0.5, 0.0, -0.0),
        ];
        let ns = [
            DVec3::Z,
            -DVec3::Z,
            DVec3::new(0.6, 0.0, -0.8),
            DVec3::new(1.0, 2.0, 2.0) / 3.0,
        ];
        let ws = [DVec3::Z, -DVec3::Z, DVec3::X, DVec3::new(0.0, 0.6, 0.8)];
        for p in ps {
            for n in ns {
                for w in ws {
                    for e in [0.0, 1e-15, 7e-12] {
                        let a = offset_origin(p, e, n, w);
                        let b = offset_ray_origin(p, DVec3::splat(e), n, w);
                        assert_eq!(
                            a.to_array().map(f64::to_bits),
                            b.to_array().map(f64::to_bits)
                        );
                    }
                }
            }
        }
    }
}
