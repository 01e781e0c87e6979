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

use super::integrator::{Integrator, IntegratorKind, Mutant};
use super::light::Light;
use super::material::Bsdf;
use super::ray::{P_ERROR_REL, Ray, offset_ray_origin};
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

/// One Xoshiro256++ output from lane `i`'s state, as a uniform number in `[0, 1)`
/// ([`crate::points::stream::uniform`]'s conversion).
#[inline(always)]
fn draw(s: &mut [[u64; L]; 4], i: usize) -> f64 {
    let (s0, s1, s2, s3) = (s[0][i], s[1][i], s[2][i], s[3][i]);
    let x = s0.wrapping_add(s3).rotate_left(23).wrapping_add(s0);
    let t = s1 << 17;
    let s2 = s2 ^ s0;
    let s3 = s3 ^ s1;
    let s1 = s1 ^ s2;
    let s0 = s0 ^ s3;
    let s2 = s2 ^ t;
    let s3 = s3.rotate_left(45);
    s[0][i] = s0;
    s[1][i] = s1;
    s[2][i] = s2;
    s[3][i] = s3;
    ((x >> 11) as i64) as f64 * (1.0 / (1u64 << 53) as f64)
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

/// [`Shape::intersect_t`] of a planar shape without branches: `t` and whether it counts
/// (`0 < t < t_max` and inside), with the same operations as the per-pixel test.
#[inline(always)]
fn planar_t(obj: &Object, o: DVec3, d: DVec3, t_max: f64) -> (f64, bool) {
    let denom = d.dot(obj.n);
    let num = (obj.center - o).dot(obj.n);
    let reject = (denom == 0.0) | ((num > 0.0) != (denom > 0.0)) | (num.abs() >= t_max * denom.abs());
    let t = num / denom;
    let p = (o + d * t) - obj.center;
    let inside = match obj.kind {
        Planar::Rectangle { dual_u, dual_v } => {
            let (a, b) = (p.dot(dual_u), p.dot(dual_v));
            (a.abs() <= 0.5) & (b.abs() <= 0.5)
        }
        Planar::Disk { radius } => {
            let r2 = p.length_squared() - crate::math::sqr(p.dot(obj.n));
            r2 <= radius * radius
        }
    };
    (t, !reject & (t > 0.0) & (t < t_max) & inside)
}

#[inline(always)]
fn pick(c: bool, a: f64, b: f64) -> f64 {
    if c { a } else { b }
}

impl Wavefront {
    /// The wavefront form of `scene` and `integrator`, or `None` when they are not of the
    /// kind it handles (see the module documentation).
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
                emission: if r == lo { o.emission } else { 0.0 },
                albedo,
                two_sided: o.material.two_sided,
                occluders,
            });
        }
        if scene.objects.iter().enumerate().any(|(r, o)| r != lo && o.emission != 0.0) {
            return None;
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
        let mut st: Box<Lanes> = lanes();
        // Each pixel's stream: `pixel_batch_rng(seed, y·width + x, b)`.
        let mut rng = [[0u64; L]; 4];
        for i in 0..npix {
            let (x, y) = (x0 as u64 + (i % tw) as u64, y0 as u64 + (i / tw) as u64);
            let s = xoshiro_state(stream_seed(stream_seed(seed, y * width + x), b));
            for k in 0..4 {
                rng[k][i] = s[k];
            }
        }
        let mut vals = vec![[0.0f64; SPP_BATCH as usize]; npix];
        let mut rays = 0u64;
        for j in 0..ns {
            st.s = rng;
            // Camera rays.
            for i in 0..npix {
                st.pix[i] = i as u32;
                let u = DVec2::new(draw(&mut st.s, i), 0.0);
                let u = DVec2::new(u.x, draw(&mut st.s, i));
                let (x, y) = (x0 + (i % tw) as u32, y0 + (i / tw) as u32);
                let r = scene.camera.generate_ray(x, y, u);
                set3(&mut st.o, i, r.o);
                set3(&mut st.d, i, r.d);
                st.beta[i] = 1.0;
                st.l[i] = 0.0;
            }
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
                        self.move_lane(&mut st, i, w);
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
        (out, rays)
    }

    /// Copies the state a path carries to the next bounce from lane `i` to lane `w ≤ i`.
    #[inline(always)]
    fn move_lane(&self, st: &mut Lanes, i: usize, w: usize) {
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
            for i in 0..n {
                let (o, d) = (get3(&st.o, i), get3(&st.d, i));
                let (t, hit) = planar_t(obj, o, d, st.t[i]);
                st.t[i] = pick(hit, t, st.t[i]);
                st.obj[i] = if hit { k as u32 } else { st.obj[i] };
                for c in 0..3 {
                    st.gn[c][i] = pick(hit, obj.n[c], st.gn[c][i]);
                    st.gc[c][i] = pick(hit, obj.center[c], st.gc[c][i]);
                }
                st.extent[i] = pick(hit, obj.extent, st.extent[i]);
                st.cmax[i] = pick(hit, obj.center_max, st.cmax[i]);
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
                let e = if o.emission > 0.0 && c > 0.0 { o.emission } else { 0.0 };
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
            // `ul` (the one light is chosen whatever it is), then the point on the light.
            let _ul = draw(&mut st.s, i);
            st.u[0][i] = draw(&mut st.s, i);
            st.u[1][i] = draw(&mut st.s, i);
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
            if st.live[i] {
                st.l[i] += st.beta[i] * st.val[i];
                st.u[0][i] = draw(&mut st.s, i);
                st.u[1][i] = draw(&mut st.s, i);
                st.u[2][i] = draw(&mut st.s, i);
            }
        }
        // BSDF sample: cosine-weighted about the shading normal.
        for i in 0..n {
            let ns = get3(&st.sn, i);
            let (wi, pdf) = cosine_hemisphere(ns, DVec2::new(st.u[0][i], st.u[1][i]));
            set3(&mut st.wi, i, wi);
            st.more[i] = st.live[i] & (pdf > 0.0) & (wi.dot(ns) > 0.0) & (st.albedo[i] > 0.0);
        }
        // Roulette (`Integrator::roulette`), then the continuation ray.
        for i in 0..n {
            if !st.more[i] {
                continue;
            }
            let w = st.albedo[i];
            let pc = if depth < self.rr_start {
                1.0
            } else {
                w.clamp(0.05, 0.95)
            };
            let rr = if pc >= 1.0 {
                1.0
            } else if draw(&mut st.s, i) < pc {
                1.0 / pc
            } else {
                st.more[i] = false;
                continue;
            };
            st.beta[i] *= w * rr;
        }
        for i in 0..n {
            let wi = get3(&st.wi, i);
            let o = offset_ray_origin(
                get3(&st.p, i),
                DVec3::splat(st.perr[i]),
                get3(&st.gn, i),
                wi,
            );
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
        let lt = &self.light;
        let inv_pi_albedo = INV_PI;
        let mut shadow = 0u64;
        for i in 0..n {
            // The polar map of the disk: r = R·√u₀, azimuth 2π·u₁.
            let r = lt.radius * st.u[0][i].sqrt();
            let (s, c) = sin_cos_2pi(st.u[1][i]);
            let (sx, sy) = (r * c, r * s);
            let q = lt.center + sx * lt.x + sy * lt.y;
            let p = get3(&st.p, i);
            let d = q - p;
            let cq = -lt.n.dot(d);
            let d2 = d.length_squared();
            let dist = d2.sqrt();
            let wi = d * (1.0 / dist);
            let pdf = lt.pdf_area * d2 * dist / cq;
            let ns = get3(&st.sn, i);
            let cos = wi.dot(ns);
            let f = st.albedo[i] * inv_pi_albedo;
            let ok = st.live[i]
                & (cq > 0.0)
                & (d2 > 0.0)
                & (pdf > 0.0)
                & pdf.is_finite()
                & (cos > 0.0)
                & (f > 0.0);
            set3(&mut st.wi, i, wi);
            st.val[i] = pick(ok, f * cos * lt.emission / pdf, 0.0);
            st.more[i] = ok;
            st.t[i] = dist;
        }
        // Shadow rays against each object that can block some lane.
        for i in 0..n {
            shadow += u64::from(st.more[i]);
        }
        for i in 0..n {
            let o = offset_ray_origin(
                get3(&st.p, i),
                DVec3::splat(st.perr[i]),
                get3(&st.gn, i),
                get3(&st.wi, i),
            );
            set3(&mut st.o, i, o);
        }
        for (k, obj) in self.objects.iter().enumerate() {
            for i in 0..n {
                let (o, d) = (get3(&st.o, i), get3(&st.wi, i));
                let (_, hit) = planar_t(obj, o, d, st.t[i]);
                let blocks = hit & ((st.occ[i] >> k) & 1 == 1);
                st.val[i] = pick(blocks, 0.0, st.val[i]);
            }
        }
        shadow
    }
}

/// A zeroed [`Lanes`] on the heap.
fn lanes() -> Box<Lanes> {
    // Built field by field on the heap would need unsafe; the struct is ~70 kB, so build
    // it once per tile batch.
    Box::new(Lanes {
        s: [[0; L]; 4],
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
            for _ in 0..100 {
                assert_eq!(draw(&mut s, 3).to_bits(), uniform(&mut rng).to_bits());
            }
        }
    }
}
