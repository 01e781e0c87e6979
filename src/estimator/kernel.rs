//! The techniques and light cases as `Copy` values with branch-free methods, and the batch
//! loops over them.
//!
//! A [`Technique`] is an enum and a case is reached through a reference, so a loop that
//! calls them point by point branches on the variant and reloads the case's fields at every
//! sample. Here the variant is chosen once per batch: each technique becomes a [`DirKernel`]
//! (a `Copy` struct holding its warp, its frame or surface and the case's
//! [`LightKernel`]), and the loop over the batch is one generic function of that kernel,
//! compiled for the widest vector unit the CPU has ([`crate::math::simd`]). Every method is
//! written with selects instead of early returns, so lane `i` of a vector register carries
//! sample `i`.
//!
//! Each kernel calls the same leaf functions as [`Technique::sample`], [`Technique::pdf`] and
//! [`Technique::estimate`] (the warps' `sample`, the frame, `area_estimate`,
//! `toward_surface_point`, `area_pdf`, [`super::ratio`], `mis::Heuristic::weight`) in the same
//! order, and the case kernels are the definitions the cases' own `radiance` and
//! `intersect` use: a batch gives the bits of the scalar path, point for point
//! (this file's and `mis.rs`'s unit tests, value by value on every vector width for
//! independent, stratified and Sobol points; `tests/estimator_batch.rs` through the catalog). No fused multiply-add is enabled, so every width rounds alike.
//!
//! Three techniques keep their warps' scalar code inside the batch loop: triangles chosen
//! by an alias table (area sampling of a polygon that is not a parallelogram), spherical
//! triangles chosen the same way, and the spherical rectangle. The alias table's column is
//! a load at a per-sample index (a gather, behind a bounds check) and the spherical warps
//! branch, so LLVM leaves those loops scalar; they run the same calls as the scalar path,
//! so the bits are its bits, and they still choose the technique and load the case once
//! per batch. The polygon's ray test ([`crate::case::polygon::PolygonKernel`]) is
//! branch-free up to [`crate::case::polygon::KERNEL_MAX_VERTICES`] vertices, over that
//! many edges (the polygon's, then padding that never straddles); larger polygons' case
//! kernel is the walk over their edges ([`crate::case::polygon::PolygonEdges`], the
//! definition `PolygonLight::intersect` calls, [`LightKernel::SELECTS`] `false`), so the
//! hemisphere techniques and MIS pairs on them run the same batch loops, scalar. The
//! spherical rectangle's kernels are made once per batch ([`DirKernel::BUILT_ONCE`]: made
//! in the loop's body, the rectangle would be copied at every sample for its warp's
//! out-of-line call); in its one-sample loop, scalar, the polygon's ray test walks the
//! polygon's own edges only ([`crate::case::polygon::PolygonKernel::real_edges`]): the same
//! decision and numbers without the padding's divisions.
//!
//! The 1D estimators have their own batch loop over the same kind of `Copy` values, one
//! per sampler and integrand variant (`line::line_batch`).

use super::ratio;
use super::technique::{
    DirSample, Surface, Technique, area_estimate, area_pdf, cone_sample,
    cosine_hemisphere_direction, cosine_hemisphere_pdf, spherical_rectangle_sample,
    spherical_triangles_pdf, spherical_triangles_sample, toward_surface_point, triangles_draw,
    triangles_pdf, uniform_hemisphere_direction, uniform_hemisphere_pdf,
};
use crate::case::{Kernel, KernelHit, LightCase, LightKernel};
use crate::math::Frame;
use crate::math::simd::{self, Width};
use crate::warp::Warp;
use crate::warp::alias::AliasTable;
use crate::warp::disk::DiskArea;
use crate::warp::lobe::CosinePowerLobe;
use crate::warp::rectangle::UniformParallelogram;
use crate::warp::sphere::{SphereArea, SphereSolidAngle};
use crate::warp::spherical_rectangle::SphericalRectangle;
use crate::warp::spherical_triangle::SphericalTriangle;
use crate::warp::triangle::UniformTriangle;
use glam::{DVec2, DVec3};

/// A technique as a `Copy` value with branch-free methods: the draw, the single-technique
/// estimate and the density, with the bits of [`Technique::sample`], [`Technique::estimate`]
/// and [`Technique::pdf`].
pub(crate) trait DirKernel: Copy {
    /// Whether the methods are branch-free, so that a loop over them vectorises: `false`
    /// for the kernels that run their warps' scalar code, where a one-sample loop draws
    /// only the technique `u₀` picks instead of both.
    const SELECTS: bool = true;
    /// Whether a pair's loops make this kernel once per batch instead of in the loop's
    /// body: `true` for a kernel that holds its warp by value and calls it out of line (the
    /// spherical rectangle), which, made in the body, is copied whole at every sample.
    const BUILT_ONCE: bool = false;
    /// [`Technique::sample`].
    fn sample(&self, u: DVec2) -> DirSample;
    /// [`Technique::estimate`].
    #[inline(always)]
    fn estimate(&self, u: DVec2) -> f64 {
        let s = self.sample(u);
        ratio(s.value, s.pdf)
    }
    /// [`Technique::pdf`] (solid angle).
    fn pdf(&self, wi: DVec3) -> f64;
}

/// A case without a ray test, for the single-technique loops of light techniques (whose
/// estimate never asks the case).
#[derive(Debug, Clone, Copy)]
struct NoLight;

impl LightKernel for NoLight {
    #[inline(always)]
    fn integrand(&self, _wi: DVec3) -> f64 {
        0.0
    }
    #[inline(always)]
    fn hit(&self, _wi: DVec3) -> KernelHit {
        KernelHit::MISS
    }
}

/// [`Technique::UniformHemisphere`] on a case `L`.
#[derive(Debug, Clone, Copy)]
struct Uniform<L> {
    frame: Frame,
    light: L,
}

impl<L: LightKernel> DirKernel for Uniform<L> {
    const SELECTS: bool = L::SELECTS;
    #[inline(always)]
    fn sample(&self, u: DVec2) -> DirSample {
        let (wi, pdf) = uniform_hemisphere_direction(&self.frame, u);
        DirSample {
            wi,
            pdf,
            value: self.light.integrand(wi),
        }
    }
    #[inline(always)]
    fn pdf(&self, wi: DVec3) -> f64 {
        uniform_hemisphere_pdf(&self.frame, wi)
    }
}

/// [`Technique::CosineHemisphere`] on a case `L`.
#[derive(Debug, Clone, Copy)]
struct Cosine<L> {
    frame: Frame,
    light: L,
}

impl<L: LightKernel> DirKernel for Cosine<L> {
    const SELECTS: bool = L::SELECTS;
    #[inline(always)]
    fn sample(&self, u: DVec2) -> DirSample {
        let (wi, pdf) = cosine_hemisphere_direction(&self.frame, u);
        DirSample {
            wi,
            pdf,
            value: self.light.integrand(wi),
        }
    }
    #[inline(always)]
    fn pdf(&self, wi: DVec3) -> f64 {
        cosine_hemisphere_pdf(&self.frame, wi)
    }
}

/// [`Technique::Lobe`] on a case `L`.
#[derive(Debug, Clone, Copy)]
struct Lobe<L> {
    lobe: CosinePowerLobe,
    light: L,
}

impl<L: LightKernel> DirKernel for Lobe<L> {
    const SELECTS: bool = L::SELECTS;
    #[inline(always)]
    fn sample(&self, u: DVec2) -> DirSample {
        let s = self.lobe.sample(u);
        DirSample {
            wi: s.x,
            pdf: s.pdf,
            value: self.light.integrand(s.x),
        }
    }
    #[inline(always)]
    fn pdf(&self, wi: DVec3) -> f64 {
        self.lobe.pdf(wi)
    }
}

/// A surface an area technique draws from: a point with its area density, and the light's
/// normal there.
trait AreaSurface: Copy {
    /// A point of the surface from `u`, with its density in area.
    fn draw(&self, u: DVec2) -> (DVec3, f64);
    /// The normal at `p` as [`area_estimate`] takes it, and its length.
    fn normal(&self, p: DVec3) -> (DVec3, f64);
    /// The unit normal at `p`.
    fn unit_normal(&self, p: DVec3) -> DVec3;
    /// `1/area`, the density [`Technique::pdf`] converts.
    fn inv_area(&self) -> f64;
}

/// A planar surface (disk, parallelogram): one normal everywhere.
#[derive(Debug, Clone, Copy)]
struct Plane<W> {
    warp: W,
    normal: DVec3,
    inv_area: f64,
}

impl<W: Warp<U = DVec2, X = DVec3> + Copy> AreaSurface for Plane<W> {
    #[inline(always)]
    fn draw(&self, u: DVec2) -> (DVec3, f64) {
        let s = self.warp.sample(u);
        (s.x, s.pdf)
    }
    #[inline(always)]
    fn normal(&self, _p: DVec3) -> (DVec3, f64) {
        (self.normal, 1.0)
    }
    #[inline(always)]
    fn unit_normal(&self, _p: DVec3) -> DVec3 {
        self.normal
    }
    #[inline(always)]
    fn inv_area(&self) -> f64 {
        self.inv_area
    }
}

/// A sphere's surface: the normal `p − c`, of length `R`.
#[derive(Debug, Clone, Copy)]
struct Ball {
    warp: SphereArea,
    inv_area: f64,
}

impl AreaSurface for Ball {
    #[inline(always)]
    fn draw(&self, u: DVec2) -> (DVec3, f64) {
        let s = self.warp.sample(u);
        (s.x, s.pdf)
    }
    #[inline(always)]
    fn normal(&self, p: DVec3) -> (DVec3, f64) {
        (p - self.warp.center(), self.warp.radius())
    }
    #[inline(always)]
    fn unit_normal(&self, p: DVec3) -> DVec3 {
        (p - self.warp.center()) / self.warp.radius()
    }
    #[inline(always)]
    fn inv_area(&self) -> f64 {
        self.inv_area
    }
}

/// [`Technique::Area`] on a surface `S` of a case `L` (the case answers the density's ray
/// test).
#[derive(Debug, Clone, Copy)]
struct Area<S, L> {
    surface: S,
    radiance: f64,
    receiver_normal: DVec3,
    light: L,
}

impl<S: AreaSurface, L: LightKernel> DirKernel for Area<S, L> {
    const SELECTS: bool = L::SELECTS;
    #[inline(always)]
    fn sample(&self, u: DVec2) -> DirSample {
        let (p, pdf_a) = self.surface.draw(u);
        toward_surface_point(
            p,
            pdf_a,
            self.surface.unit_normal(p),
            self.radiance,
            self.receiver_normal,
        )
    }
    #[inline(always)]
    fn estimate(&self, u: DVec2) -> f64 {
        let (p, pdf_a) = self.surface.draw(u);
        let (normal, normal_len) = self.surface.normal(p);
        area_estimate(
            p,
            pdf_a,
            normal,
            normal_len,
            self.radiance,
            self.receiver_normal,
        )
    }
    #[inline(always)]
    fn pdf(&self, wi: DVec3) -> f64 {
        let h = self.light.hit(wi);
        let p = area_pdf(self.surface.inv_area(), h.distance, h.cos_light);
        if h.hit { p } else { 0.0 }
    }
}

/// [`Technique::Cone`]: the cone a sphere subtends.
#[derive(Debug, Clone, Copy)]
struct Cone {
    cone: SphereSolidAngle,
    radiance: f64,
    receiver_normal: DVec3,
}

impl DirKernel for Cone {
    #[inline(always)]
    fn sample(&self, u: DVec2) -> DirSample {
        cone_sample(&self.cone, self.radiance, self.receiver_normal, u)
    }
    #[inline(always)]
    fn pdf(&self, wi: DVec3) -> f64 {
        self.cone.pdf(wi)
    }
}

/// [`Technique::Area`] on [`Surface::Triangles`]: [`triangles_draw`] (the alias table's
/// pick, then the chosen triangle's warp) on a case `L`.
#[derive(Debug, Clone, Copy)]
struct TriangleArea<'a, L> {
    tris: &'a [UniformTriangle],
    alias: &'a AliasTable,
    radiance: f64,
    receiver_normal: DVec3,
    light: L,
}

impl<L: LightKernel> DirKernel for TriangleArea<'_, L> {
    const SELECTS: bool = false;
    #[inline(always)]
    fn sample(&self, u: DVec2) -> DirSample {
        let (p, pdf_a, normal) = triangles_draw(self.tris, self.alias, u);
        toward_surface_point(p, pdf_a, normal, self.radiance, self.receiver_normal)
    }
    #[inline(always)]
    fn estimate(&self, u: DVec2) -> f64 {
        let (p, pdf_a, normal) = triangles_draw(self.tris, self.alias, u);
        area_estimate(p, pdf_a, normal, 1.0, self.radiance, self.receiver_normal)
    }
    #[inline(always)]
    fn pdf(&self, wi: DVec3) -> f64 {
        let h = self.light.hit(wi);
        let p = area_pdf(
            triangles_pdf(self.tris, self.alias),
            h.distance,
            h.cos_light,
        );
        if h.hit { p } else { 0.0 }
    }
}

/// [`Technique::SphericalRectangle`] on a case `L` (the case answers the density's ray
/// test).
#[derive(Debug, Clone, Copy)]
struct SphRectangle<L> {
    rect: SphericalRectangle,
    radiance: f64,
    receiver_normal: DVec3,
    light: L,
}

impl<L: LightKernel> DirKernel for SphRectangle<L> {
    const SELECTS: bool = false;
    const BUILT_ONCE: bool = true;
    #[inline(always)]
    fn sample(&self, u: DVec2) -> DirSample {
        spherical_rectangle_sample(&self.rect, self.radiance, self.receiver_normal, u)
    }
    #[inline(always)]
    fn pdf(&self, wi: DVec3) -> f64 {
        let p = 1.0 / self.rect.solid_angle();
        if self.light.hit(wi).hit { p } else { 0.0 }
    }
}

/// [`Technique::SphericalTriangles`] on a case `L` (the case answers the density's ray
/// test).
#[derive(Debug, Clone, Copy)]
struct SphTriangles<'a, L> {
    tris: &'a [SphericalTriangle],
    alias: &'a AliasTable,
    radiance: f64,
    receiver_normal: DVec3,
    light: L,
}

impl<L: LightKernel> DirKernel for SphTriangles<'_, L> {
    const SELECTS: bool = false;
    #[inline(always)]
    fn sample(&self, u: DVec2) -> DirSample {
        spherical_triangles_sample(
            self.tris,
            self.alias,
            self.radiance,
            self.receiver_normal,
            u,
        )
    }
    #[inline(always)]
    fn pdf(&self, wi: DVec3) -> f64 {
        let p = spherical_triangles_pdf(self.tris, self.alias);
        if self.light.hit(wi).hit { p } else { 0.0 }
    }
}

/// `out[i] = f(points[D·i .. D·i + D])` for `i` below the shorter length, compiled for
/// `width` ([`simd::map_with_width`]), or for the baseline where this CPU cannot run it.
#[inline(always)]
fn map_points<const D: usize, F: Fn([f64; D]) -> f64>(
    width: Width,
    points: &[f64],
    out: &mut [f64],
    f: F,
) {
    let input = points.as_chunks::<D>().0;
    if !simd::map_with_width(width, input, out, &f) {
        simd::map_with_width(Width::Baseline, input, out, &f);
    }
}

/// The single-technique estimate of every point (pairs) into `out`.
#[inline(never)]
fn single_loop<K: DirKernel>(width: Width, k: K, points: &[f64], out: &mut [f64]) {
    map_points::<2, _>(
        width,
        points,
        out,
        #[inline(always)]
        move |u| k.estimate(DVec2::new(u[0], u[1])),
    );
}

/// Runs `$body` with `$l` bound to the case kernel of every variant of `$k`.
macro_rules! each_light {
    ($k:expr, $l:ident => $body:expr) => {
        match $k {
            Kernel::Disk($l) => $body,
            Kernel::Sphere($l) => $body,
            Kernel::Sky($l) => $body,
            Kernel::CosinePower($l) => $body,
            Kernel::Polygon($l) => $body,
            Kernel::Edges($l) => $body,
        }
    };
}

/// The single-technique batch of `t` on `light` ([`Technique::estimate`] of every point,
/// pairs `u₀, u₁`, into `out`): `true` when `t` on `light` has a kernel and
/// `out` was filled by its loop, `false` (nothing written) otherwise (the hemisphere and
/// lobe techniques on a case without a [`Kernel`]).
pub(crate) fn single_batch<C: LightCase + ?Sized>(
    width: Width,
    t: &Technique,
    light: &C,
    points: &[f64],
    out: &mut [f64],
) -> bool {
    let n = light.receiver_normal();
    match t {
        Technique::UniformHemisphere(frame) => {
            let Some(k) = light.kernel() else {
                return false;
            };
            let frame = *frame;
            each_light!(k, light => single_loop(width, Uniform { frame, light }, points, out));
        }
        Technique::CosineHemisphere(frame) => {
            let Some(k) = light.kernel() else {
                return false;
            };
            let frame = *frame;
            each_light!(k, light => single_loop(width, Cosine { frame, light }, points, out));
        }
        Technique::Lobe(lobe) => {
            let Some(k) = light.kernel() else {
                return false;
            };
            let lobe = *lobe;
            each_light!(k, light => single_loop(width, Lobe { lobe, light }, points, out));
        }
        Technique::Area { surface, radiance } => {
            let radiance = *radiance;
            match surface {
                Surface::Disk(d) => {
                    single_loop(width, disk_area(d, radiance, n, NoLight), points, out);
                }
                Surface::Parallelogram(r) => {
                    let k = parallelogram_area(r, radiance, n, NoLight);
                    single_loop(width, k, points, out);
                }
                Surface::Sphere(sp) => {
                    single_loop(width, sphere_area(sp, radiance, n, NoLight), points, out);
                }
                Surface::Triangles(tris, alias) => {
                    let k = TriangleArea {
                        tris,
                        alias,
                        radiance,
                        receiver_normal: n,
                        light: NoLight,
                    };
                    single_loop(width, k, points, out);
                }
            }
        }
        Technique::Cone(cone, l) => {
            let k = Cone {
                cone: *cone,
                radiance: *l,
                receiver_normal: n,
            };
            single_loop(width, k, points, out);
        }
        Technique::SphericalRectangle(rect, l) => {
            let k = SphRectangle {
                rect: *rect,
                radiance: *l,
                receiver_normal: n,
                light: NoLight,
            };
            single_loop(width, k, points, out);
        }
        Technique::SphericalTriangles(tris, alias, l) => {
            let k = SphTriangles {
                tris,
                alias,
                radiance: *l,
                receiver_normal: n,
                light: NoLight,
            };
            single_loop(width, k, points, out);
        }
    }
    true
}

fn parallelogram_area<L>(
    r: &UniformParallelogram,
    radiance: f64,
    n: DVec3,
    light: L,
) -> Area<Plane<UniformParallelogram>, L> {
    Area {
        surface: Plane {
            warp: *r,
            normal: r.normal(),
            inv_area: 1.0 / r.area(),
        },
        radiance,
        receiver_normal: n,
        light,
    }
}

fn disk_area<L>(d: &DiskArea, radiance: f64, n: DVec3, light: L) -> Area<Plane<DiskArea>, L> {
    Area {
        surface: Plane {
            warp: *d,
            normal: d.normal(),
            inv_area: 1.0 / d.area(),
        },
        radiance,
        receiver_normal: n,
        light,
    }
}

fn sphere_area<L>(sp: &SphereArea, radiance: f64, n: DVec3, light: L) -> Area<Ball, L> {
    Area {
        surface: Ball {
            warp: *sp,
            inv_area: 1.0 / sp.area(),
        },
        radiance,
        receiver_normal: n,
        light,
    }
}

/// One MIS branch of every point: `out[i]` is `term(s, p_b)` of the draw `s` of `a` from
/// coordinates `O, O + 1` of point `i` and `b`'s density there (the weighted term of
/// `mis::mis_term`), for points of four coordinates.
///
/// Both kernels are made inside the loop's body from the one case kernel `light`, so the
/// ray test of the draw's integrand and the one of the other technique's density are the
/// same expression of the same values, computed once; where the drawing kernel is
/// [`DirKernel::BUILT_ONCE`] they are made once per batch instead.
#[inline(never)]
fn mis_loop<const O: usize, L: Copy, P: MakePair<L>, T: Fn(DirSample, f64) -> f64 + Copy>(
    width: Width,
    light: L,
    pair: P,
    term: T,
    points: &[f64],
    out: &mut [f64],
) {
    // Kernels of `BUILT_ONCE` drawing are made once, outside the loop.
    let (ka, kb) = (pair.first(light), pair.second(light));
    map_points::<4, _>(
        width,
        points,
        out,
        #[inline(always)]
        move |u| {
            let v = DVec2::new(u[O], u[O + 1]);
            if P::First::BUILT_ONCE {
                let s = ka.sample(v);
                return term(s, kb.pdf(s.wi));
            }
            let (a, b) = (pair.first(light), pair.second(light));
            let s = a.sample(v);
            term(s, b.pdf(s.wi))
        },
    );
}

/// A pair of technique kernels made from one case kernel `L`: a hemisphere technique first,
/// the light's technique second. The loops make both from the same `L` value, so what the
/// two ask of the case is computed once.
trait MakePair<L>: Copy {
    /// The first technique's kernel.
    type First: DirKernel;
    /// The second technique's kernel.
    type Second: DirKernel;
    /// The first kernel on `light`.
    fn first(&self, light: L) -> Self::First;
    /// The second kernel on `light`.
    fn second(&self, light: L) -> Self::Second;
}

/// A [`MakePair`] of two functions of the case kernel.
#[derive(Clone, Copy)]
struct Pair<FA, FB>(FA, FB);

impl<L, A: DirKernel, B: DirKernel, FA: Fn(L) -> A + Copy, FB: Fn(L) -> B + Copy> MakePair<L>
    for Pair<FA, FB>
{
    type First = A;
    type Second = B;
    #[inline(always)]
    fn first(&self, light: L) -> A {
        (self.0)(light)
    }
    #[inline(always)]
    fn second(&self, light: L) -> B {
        (self.1)(light)
    }
}

/// The pair with its techniques swapped.
#[derive(Clone, Copy)]
struct Swapped<P>(P);

impl<L, P: MakePair<L>> MakePair<L> for Swapped<P> {
    type First = P::Second;
    type Second = P::First;
    #[inline(always)]
    fn first(&self, light: L) -> P::Second {
        self.0.second(light)
    }
    #[inline(always)]
    fn second(&self, light: L) -> P::First {
        self.0.first(light)
    }
}

/// What runs on a pair of technique kernels (a hemisphere technique, the light's
/// technique) of one case kernel: a loop generic in them, which [`with_pair`] monomorphises
/// for the pair it finds.
trait PairLoop {
    /// Whether the loop draws only the technique each sample picks when a kernel runs scalar
    /// code ([`DirKernel::SELECTS`] `false`), so that its loop is scalar and, with kernels
    /// made once per batch ([`DirKernel::BUILT_ONCE`]), a polygon's ray test is best walked
    /// over the polygon's own edges ([`crate::case::polygon::PolygonKernel::real_edges`]).
    const PICKS: bool = false;
    /// The loop over the batch with the kernels `pair` makes from `light`.
    fn run<L: Copy, P: MakePair<L>>(self, light: L, pair: P);
}

/// Runs `body` on the kernels of `a` and `b` on `light`: `true` when the pair has kernels —
/// a hemisphere technique first and the light's own technique second: area (disk, sphere,
/// a polygon's parallelogram or triangles), cone, spherical rectangle or spherical triangles
/// (the first two on polygons of at most [`crate::case::polygon::KERNEL_MAX_VERTICES`]
/// vertices, the last on any) — and
/// `false` (nothing run) otherwise.
#[inline(always)]
fn with_pair<C: LightCase + ?Sized, P: PairLoop>(
    techniques: (&Technique, &Technique),
    light: &C,
    body: P,
) -> bool {
    with_pair_on(techniques, light.kernel(), light.receiver_normal(), body)
}

/// [`with_pair`] on the case kernel `kernel` of a case whose receiver normal is `n`.
#[inline(always)]
fn with_pair_on<P: PairLoop>(
    (a, b): (&Technique, &Technique),
    kernel: Option<Kernel<'_>>,
    n: DVec3,
    body: P,
) -> bool {
    macro_rules! with_first {
        ($l:expr, $kb:expr) => {
            match a {
                Technique::UniformHemisphere(frame) => {
                    let frame = *frame;
                    body.run($l, Pair(move |light| Uniform { frame, light }, $kb))
                }
                Technique::CosineHemisphere(frame) => {
                    let frame = *frame;
                    body.run($l, Pair(move |light| Cosine { frame, light }, $kb))
                }
                _ => return false,
            }
        };
    }
    // The spherical rectangle on a polygon's kernel `$l`: where the loop draws only the
    // picked technique (one-sample MIS, a scalar loop whose kernels are made once per
    // batch, `BUILT_ONCE`, so the draw's integrand and the other density each run their
    // own ray test), both walk the polygon's own edges; elsewhere the hemisphere
    // technique's draw keeps the branch-free test over the padded edges, which the two
    // share. Kernels made in the loop's body (triangles, spherical triangles) share the
    // padded test too, computed once, and keep it.
    macro_rules! scalar_polygon {
        ($l:expr, $kb:expr) => {
            if P::PICKS {
                let edges = $l.real_edges();
                with_first!(edges, $kb)
            } else {
                with_first!($l, $kb)
            }
        };
    }
    match (kernel, b) {
        (
            Some(Kernel::Disk(l)),
            Technique::Area {
                surface: Surface::Disk(d),
                radiance,
            },
        ) => {
            let (d, radiance) = (*d, *radiance);
            with_first!(l, move |l| disk_area(&d, radiance, n, l))
        }
        (
            Some(Kernel::Sphere(l)),
            Technique::Area {
                surface: Surface::Sphere(sp),
                radiance,
            },
        ) => {
            let (sp, radiance) = (*sp, *radiance);
            with_first!(l, move |l| sphere_area(&sp, radiance, n, l))
        }
        (Some(Kernel::Sphere(l)), Technique::Cone(cone, radiance)) => {
            let k = Cone {
                cone: *cone,
                radiance: *radiance,
                receiver_normal: n,
            };
            with_first!(l, move |_| k)
        }
        (
            Some(Kernel::Polygon(l)),
            Technique::Area {
                surface: Surface::Parallelogram(r),
                radiance,
            },
        ) => {
            let (r, radiance) = (*r, *radiance);
            with_first!(l, move |l| parallelogram_area(&r, radiance, n, l))
        }
        (
            Some(Kernel::Polygon(l)),
            Technique::Area {
                surface: Surface::Triangles(tris, alias),
                radiance,
            },
        ) => {
            let radiance = *radiance;
            with_first!(l, move |light| TriangleArea {
                tris,
                alias,
                radiance,
                receiver_normal: n,
                light,
            })
        }
        (
            Some(Kernel::Edges(l)),
            Technique::Area {
                surface: Surface::Triangles(tris, alias),
                radiance,
            },
        ) => {
            let radiance = *radiance;
            with_first!(l, move |light| TriangleArea {
                tris,
                alias,
                radiance,
                receiver_normal: n,
                light,
            })
        }
        (Some(Kernel::Polygon(l)), Technique::SphericalRectangle(rect, radiance)) => {
            let (rect, radiance) = (*rect, *radiance);
            scalar_polygon!(l, move |light| SphRectangle {
                rect,
                radiance,
                receiver_normal: n,
                light,
            })
        }
        (Some(Kernel::Polygon(l)), Technique::SphericalTriangles(tris, alias, radiance)) => {
            let radiance = *radiance;
            with_first!(l, move |light| SphTriangles {
                tris,
                alias,
                radiance,
                receiver_normal: n,
                light,
            })
        }
        (Some(Kernel::Edges(l)), Technique::SphericalTriangles(tris, alias, radiance)) => {
            let radiance = *radiance;
            with_first!(l, move |light| SphTriangles {
                tris,
                alias,
                radiance,
                receiver_normal: n,
                light,
            })
        }
        _ => return false,
    }
    true
}

/// Both branches of multi-sample MIS with `a` drawing from `u₀, u₁` and `b` from `u₂, u₃`.
struct MisPair<'a, T> {
    width: Width,
    term: T,
    points: &'a [f64],
    out: (&'a mut [f64], &'a mut [f64]),
}

impl<T: Fn(DirSample, f64) -> f64 + Copy> PairLoop for MisPair<'_, T> {
    #[inline(always)]
    fn run<L: Copy, P: MakePair<L>>(self, light: L, pair: P) {
        let MisPair {
            width,
            term,
            points,
            out: (ya, yb),
        } = self;
        mis_loop::<0, _, _, _>(width, light, pair, term, points, ya);
        mis_loop::<2, _, _, _>(width, light, Swapped(pair), term, points, yb);
    }
}

/// The batch of multi-sample MIS of `a` and `b` (`mis::MultiSample`): `out.0[i]`, `out.1[i]`
/// the two branches' terms `term(s, p_other)` of point `i` (four coordinates), `true` when
/// the pair has kernels (a hemisphere technique first and the light's own technique second,
/// as [`with_pair`] lists them) and `false` (nothing written) otherwise.
pub(crate) fn mis_batch<C: LightCase + ?Sized, T: Fn(DirSample, f64) -> f64 + Copy>(
    width: Width,
    techniques: (&Technique, &Technique),
    light: &C,
    term: T,
    points: &[f64],
    out: (&mut [f64], &mut [f64]),
) -> bool {
    let body = MisPair {
        width,
        term,
        points,
        out,
    };
    with_pair(techniques, light, body)
}

/// One-sample MIS with the balance heuristic of every point (three coordinates): `out[i]`
/// is `mis::OneSample::eval_counting`'s value at point `i`. Both techniques draw from
/// `u₁, u₂` and each draw's density under the other technique is formed; `u₀ < ½` selects
/// `a`'s (where a kernel runs scalar warp code, [`DirKernel::SELECTS`], only the picked
/// technique draws, as on the scalar path), and `Y = f/(½(p_s + p_o))` (`p_o` taken as `0` where `f = 0`, `Y = 0` where
/// `p_s ≤ 0`) of the selected draw, by the same operations as the scalar path.
#[inline(never)]
fn one_sample_loop<L: Copy, P: MakePair<L>>(
    width: Width,
    light: L,
    pair: P,
    points: &[f64],
    out: &mut [f64],
) {
    let (ka, kb) = (pair.first(light), pair.second(light));
    map_points::<3, _>(
        width,
        points,
        out,
        #[inline(always)]
        move |u| {
            let v = DVec2::new(u[1], u[2]);
            if !(P::First::SELECTS && P::Second::SELECTS) {
                // The picked technique's draw alone, as the scalar path, with the kernels
                // made once outside the loop where one is `BUILT_ONCE` (as in `mis_loop`).
                return if P::First::BUILT_ONCE || P::Second::BUILT_ONCE {
                    one_sample_picked(&ka, &kb, u[0], v)
                } else {
                    one_sample_picked(&pair.first(light), &pair.second(light), u[0], v)
                };
            }
            let (a, b) = (pair.first(light), pair.second(light));
            let sa = a.sample(v);
            let pa_other = b.pdf(sa.wi);
            let sb = b.sample(v);
            let pb_other = a.pdf(sb.wi);
            let (s, other) = if u[0] < 0.5 {
                (sa, pa_other)
            } else {
                (sb, pb_other)
            };
            let other = if s.value == 0.0 { 0.0 } else { other };
            let y = ratio(s.value, 0.5 * (s.pdf + other));
            if s.pdf <= 0.0 { 0.0 } else { y }
        },
    );
}

/// One-sample MIS of `a` and `b` at one point drawing only the technique `u₀` picks (`a`
/// where `u₀ < ½`), by the operations of the scalar path.
#[inline(always)]
fn one_sample_picked<A: DirKernel, B: DirKernel>(a: &A, b: &B, u0: f64, v: DVec2) -> f64 {
    let (s, other) = if u0 < 0.5 {
        let s = a.sample(v);
        (s, b.pdf(s.wi))
    } else {
        let s = b.sample(v);
        (s, a.pdf(s.wi))
    };
    let other = if s.value == 0.0 { 0.0 } else { other };
    let y = ratio(s.value, 0.5 * (s.pdf + other));
    if s.pdf <= 0.0 { 0.0 } else { y }
}

/// [`one_sample_loop`] as a [`PairLoop`].
struct OnePair<'a> {
    width: Width,
    points: &'a [f64],
    out: &'a mut [f64],
}

impl PairLoop for OnePair<'_> {
    const PICKS: bool = true;
    #[inline(always)]
    fn run<L: Copy, P: MakePair<L>>(self, light: L, pair: P) {
        one_sample_loop(self.width, light, pair, self.points, self.out);
    }
}

/// The batch of one-sample MIS of `a` and `b` (`mis::OneSample`): `out[i]` the value of
/// point `i` (three coordinates), `true` when the pair has kernels (as [`mis_batch`]) and
/// `false` (nothing written) otherwise.
pub(crate) fn one_sample_batch<C: LightCase + ?Sized>(
    width: Width,
    techniques: (&Technique, &Technique),
    light: &C,
    points: &[f64],
    out: &mut [f64],
) -> bool {
    with_pair(techniques, light, OnePair { width, points, out })
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::case::{CosinePower, DiskLight, PolygonLight, SphereLight};
    use crate::estimator::lobe::LobeTarget;
    use crate::math::ONE_MINUS_EPSILON;
    use crate::points::{PointSet, stream::batch_rng};

    const SEED: u64 = 0x5eed_ba7c;

    /// 4096 points of `dims` numbers from each point set, the corners of the unit cube
    /// (`0` and `1 − 2⁻⁵³`) and the centre first.
    pub(crate) fn point_sets(dims: usize) -> Vec<(PointSet, Vec<f64>)> {
        let e = ONE_MINUS_EPSILON;
        let mut corners = Vec::new();
        for c in 0..(1usize << dims) {
            corners.extend((0..dims).map(|j| if c >> j & 1 == 1 { e } else { 0.0 }));
        }
        corners.extend(std::iter::repeat_n(0.5, dims));
        PointSet::ALL
            .into_iter()
            .map(|p| {
                let mut pts = Vec::new();
                p.fill(&mut batch_rng(SEED, 3), 4096, dims, &mut pts);
                let mut all = corners.clone();
                all.extend(pts);
                (p, all)
            })
            .collect()
    }

    pub(crate) fn disks() -> Vec<DiskLight> {
        let z = DVec3::Z;
        vec![
            // The budget's disk: r = 0.5 at distance 1.
            DiskLight::new(DVec3::Z, -z, 0.5, 1.0, z).unwrap(),
            DiskLight::new(
                DVec3::new(0.7, 0.2, 2.0),
                DVec3::new(0.3, -0.2, -1.0),
                0.9,
                1.0,
                z,
            )
            .unwrap(),
            // Cut by the horizon, tilted receiver.
            DiskLight::new(
                DVec3::new(1.0, 0.0, 0.2),
                DVec3::new(-1.0, 0.0, -0.3),
                0.8,
                2.0,
                DVec3::new(0.1, 0.2, 1.0),
            )
            .unwrap(),
        ]
    }

    pub(crate) fn spheres() -> Vec<SphereLight> {
        vec![
            SphereLight::new(DVec3::new(0.0, 0.0, 2.0), 0.5, 1.0, DVec3::Z).unwrap(),
            SphereLight::new(DVec3::new(2.0, 0.0, 0.3), 0.8, 1.0, DVec3::Z).unwrap(),
        ]
    }

    /// Polygon lights of at most `KERNEL_MAX_VERTICES` vertices: the catalog's square, a
    /// tilted triangle, a concave heptagon (ear-clipped triangles), an octagon straddling
    /// the horizon, a square `10⁻⁷` of its distance, a square whose centre is 89.99° from
    /// the normal, one seen edge-on at 89.99°, and a back-facing square.
    pub(crate) fn polygons() -> Vec<PolygonLight> {
        let z = DVec3::Z;
        let facing = |c: DVec3, m: DVec3, half: f64| {
            let f = Frame::from_z(m);
            let v = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
                .map(|(x, y)| c + half * (x * f.x + y * f.y))
                .to_vec();
            PolygonLight::new(v, 1.5, z).unwrap()
        };
        let c = DVec3::new(0.3, -0.2, 0.4);
        let f = Frame::from_z(-c.normalize());
        let octagon = (0..8)
            .map(|i| {
                let (s, co) = (std::f64::consts::TAU * i as f64 / 8.0).sin_cos();
                c + co * f.x + s * f.y
            })
            .collect();
        let mut heptagon: Vec<DVec3> = [
            (-1.0, -1.0),
            (1.0, -1.0),
            (1.0, 1.0),
            (0.3, 1.0),
            (0.0, -0.2),
            (-0.3, 1.0),
            (-1.0, 1.0),
        ]
        .map(|(x, y)| DVec3::new(x + 0.2, y + 0.1, 1.5))
        .to_vec();
        heptagon.reverse();
        let (e, g) = (0.01f64.to_radians(), 89.99f64.to_radians());
        vec![
            facing(2.0 * z, -z, 0.5),
            PolygonLight::new(
                vec![
                    DVec3::new(0.0, 1.0, 2.5),
                    DVec3::new(1.0, -1.0, 2.0),
                    DVec3::new(-1.0, -1.0, 2.0),
                ],
                1.0,
                DVec3::new(0.1, 0.2, 1.0).normalize(),
            )
            .unwrap(),
            PolygonLight::new(heptagon, 1.0, z).unwrap(),
            PolygonLight::new(octagon, 1.0, z).unwrap(),
            facing(z, -z, 0.5e-7),
            facing(2.0 * DVec3::new(e.cos(), 0.0, e.sin()), -DVec3::X, 0.25),
            facing(2.0 * z, DVec3::new(0.0, g.sin(), -g.cos()), 0.5),
            facing(2.0 * z, z, 0.5),
        ]
    }

    /// Polygon lights of more than `KERNEL_MAX_VERTICES` vertices (their kernel walks the
    /// edges): a regular 9-gon facing the origin, a 12-gon straddling the horizon, a concave
    /// 10-vertex star (ear-clipped triangles), a 12-gon `10⁻⁷` of its distance, a 9-gon
    /// whose centre is 89.99° from the normal, one seen edge-on at 89.99°, and a back-facing
    /// 9-gon.
    pub(crate) fn large_polygons() -> Vec<PolygonLight> {
        let z = DVec3::Z;
        // `k` vertices about `c` in the plane of emitting normal `m`, counter-clockwise
        // about `m`, at radius `r` (odd vertices at `inner·r`).
        let ngon = |k: usize, c: DVec3, m: DVec3, r: f64, inner: f64| {
            let f = Frame::from_z(m);
            let v = (0..k)
                .map(|i| {
                    let (s, co) = (std::f64::consts::TAU * i as f64 / k as f64).sin_cos();
                    let ri = if i % 2 == 1 { inner * r } else { r };
                    c + ri * (co * f.x + s * f.y)
                })
                .collect();
            PolygonLight::new(v, 1.5, z).unwrap()
        };
        let c = DVec3::new(0.3, -0.2, 0.4);
        let (e, g) = (0.01f64.to_radians(), 89.99f64.to_radians());
        vec![
            ngon(9, 2.0 * z, -z, 1.0, 1.0),
            ngon(12, c, -c.normalize(), 1.0, 1.0),
            ngon(10, DVec3::new(0.2, 0.1, 1.5), -z, 1.0, 0.5),
            ngon(12, z, -z, 0.5e-7, 1.0),
            ngon(
                9,
                2.0 * DVec3::new(e.cos(), 0.0, e.sin()),
                -DVec3::X,
                0.25,
                1.0,
            ),
            ngon(9, 2.0 * z, DVec3::new(0.0, g.sin(), -g.cos()), 0.5, 1.0),
            ngon(9, 2.0 * z, z, 0.5, 1.0),
        ]
    }

    /// Both multi-sample MIS branches of `techniques` on `poly` (as [`mis_batch`]) with the
    /// case kernel `light` in place of the polygon's own (a planted fault's).
    pub(crate) fn polygon_mis_with<T: Fn(DirSample, f64) -> f64 + Copy>(
        width: Width,
        techniques: (&Technique, &Technique),
        poly: &PolygonLight,
        light: Kernel<'_>,
        term: T,
        points: &[f64],
        out: (&mut [f64], &mut [f64]),
    ) -> bool {
        let body = MisPair {
            width,
            term,
            points,
            out,
        };
        with_pair_on(techniques, Some(light), poly.receiver_normal(), body)
    }

    /// One-sample MIS of `techniques` on `poly` (as [`one_sample_batch`]) with the case
    /// kernel `light` in place of the polygon's own (a planted fault's).
    pub(crate) fn polygon_one_sample_with(
        width: Width,
        techniques: (&Technique, &Technique),
        poly: &PolygonLight,
        light: Kernel<'_>,
        points: &[f64],
        out: &mut [f64],
    ) -> bool {
        let body = OnePair { width, points, out };
        with_pair_on(techniques, Some(light), poly.receiver_normal(), body)
    }

    /// Points whose batch value differs in any bit from `Technique::estimate` at `width`.
    fn single_mismatches<C: LightCase>(w: Width, t: &Technique, light: &C, pts: &[f64]) -> usize {
        let mut out = vec![0.0; pts.len() / 2];
        assert!(
            single_batch(w, t, light, pts, &mut out),
            "{t:?} has a kernel"
        );
        out.iter()
            .zip(pts.chunks_exact(2))
            .filter(|(y, u)| y.to_bits() != t.estimate(light, DVec2::new(u[0], u[1])).to_bits())
            .count()
    }

    /// Every single-technique kernel gives `Technique::estimate`'s bits at every point, on
    /// every vector width this CPU runs, for independent, stratified and Sobol points; the
    /// same comparison catches a technique swapped for another (cosine for uniform) and a
    /// radiance one ulp off (the last bit of every non-zero value) at these 4096 points.
    #[test]
    fn single_kernels_are_the_scalar_bits() {
        let sets = point_sets(2);
        let sky = crate::case::Sky::new(1.5, DVec3::new(0.2, 0.0, 1.0)).unwrap();
        let lobe = LobeTarget(CosinePower::new(7.5).unwrap());
        for w in Width::ALL.into_iter().filter(|w| w.available()) {
            for (p, pts) in &sets {
                for d in disks() {
                    let n = d.receiver_normal();
                    let area = Technique::disk_area(&d).unwrap();
                    for t in [
                        Technique::uniform_hemisphere(n),
                        Technique::cosine_hemisphere(n),
                        area.clone(),
                    ] {
                        assert_eq!(single_mismatches(w, &t, &d, pts), 0, "{w:?} {p:?} {t:?}");
                    }
                    // Mutants: cosine sampling run where uniform is asked; the radiance
                    // one ulp high.
                    let mut out = vec![0.0; pts.len() / 2];
                    single_batch(w, &Technique::cosine_hemisphere(n), &d, pts, &mut out);
                    let uniform = Technique::uniform_hemisphere(n);
                    let swapped = out
                        .iter()
                        .zip(pts.chunks_exact(2))
                        .filter(|(y, u)| {
                            y.to_bits() != uniform.estimate(&d, DVec2::new(u[0], u[1])).to_bits()
                        })
                        .count();
                    assert!(swapped > 100, "{w:?} {p:?} swapped technique: {swapped}");
                    let Technique::Area { surface, radiance } = area else {
                        unreachable!()
                    };
                    let ulp = Technique::Area {
                        surface,
                        radiance: f64::from_bits(radiance.to_bits() + 1),
                    };
                    let mut bumped = vec![0.0; pts.len() / 2];
                    single_batch(w, &ulp, &d, pts, &mut bumped);
                    let off = bumped
                        .iter()
                        .zip(pts.chunks_exact(2))
                        .filter(|(y, u)| {
                            y.to_bits()
                                != Technique::disk_area(&d)
                                    .unwrap()
                                    .estimate(&d, DVec2::new(u[0], u[1]))
                                    .to_bits()
                        })
                        .count();
                    assert!(off > 100, "{w:?} {p:?} one ulp of radiance: {off}");
                }
                for s in spheres() {
                    let n = s.receiver_normal();
                    for t in [
                        Technique::uniform_hemisphere(n),
                        Technique::cosine_hemisphere(n),
                        Technique::sphere_area(&s).unwrap(),
                        Technique::sphere_cone(&s).unwrap(),
                    ] {
                        assert_eq!(single_mismatches(w, &t, &s, pts), 0, "{w:?} {p:?} {t:?}");
                    }
                }
                for t in [
                    Technique::uniform_hemisphere(sky.receiver_normal()),
                    Technique::cosine_hemisphere(sky.receiver_normal()),
                ] {
                    assert_eq!(single_mismatches(w, &t, &sky, pts), 0, "{w:?} {p:?} sky");
                }
                for t in [
                    Technique::uniform_hemisphere(DVec3::Z),
                    Technique::cosine_hemisphere(DVec3::Z),
                    Technique::Lobe(CosinePowerLobe::local(7.5).unwrap()),
                ] {
                    assert_eq!(single_mismatches(w, &t, &lobe, pts), 0, "{w:?} {p:?} lobe");
                }
            }
        }
    }

    /// Every single-technique kernel on a polygon light — the hemisphere techniques over the
    /// polygon's ray test, area sampling (a parallelogram, or triangles by an alias table),
    /// the spherical rectangle and the spherical triangles — gives `Technique::estimate`'s
    /// bits at every point, on every width and point set, for every placement of
    /// [`polygons`]. Planted faults the same comparison rejects at these 4096 points: the
    /// polygon's kernel of one vertex fewer (an off-by-one count; on the square and the
    /// heptagon, cosine sampling), and the light technique's radiance one ulp high.
    #[test]
    fn polygon_kernels_are_the_scalar_bits() {
        let sets = point_sets(2);
        let mut solid = 0;
        for w in Width::ALL.into_iter().filter(|w| w.available()) {
            for (p, pts) in &sets {
                for (i, poly) in polygons().iter().enumerate() {
                    assert!(poly.kernel().is_some(), "{i}");
                    let n = poly.receiver_normal();
                    let mut ts = vec![
                        Technique::uniform_hemisphere(n),
                        Technique::cosine_hemisphere(n),
                        Technique::polygon_area(poly).unwrap(),
                    ];
                    if let Ok(t) = Technique::polygon_solid_angle(poly) {
                        ts.push(t);
                        solid += 1;
                    }
                    for t in &ts {
                        assert_eq!(
                            single_mismatches(w, t, poly, pts),
                            0,
                            "{w:?} {p:?} {i} {t:?}"
                        );
                    }
                    // Mutant: the light technique's radiance one ulp high.
                    for t in &ts[2..] {
                        let bumped = match t.clone() {
                            Technique::Area { surface, radiance } => Technique::Area {
                                surface,
                                radiance: f64::from_bits(radiance.to_bits() + 1),
                            },
                            Technique::SphericalRectangle(r, l) => {
                                Technique::SphericalRectangle(r, f64::from_bits(l.to_bits() + 1))
                            }
                            Technique::SphericalTriangles(s, a, l) => {
                                Technique::SphericalTriangles(s, a, f64::from_bits(l.to_bits() + 1))
                            }
                            other => unreachable!("{other:?}"),
                        };
                        let mut out = vec![0.0; pts.len() / 2];
                        assert!(single_batch(w, &bumped, poly, pts, &mut out));
                        let off = out
                            .iter()
                            .zip(pts.chunks_exact(2))
                            .filter(|(y, u)| {
                                y.to_bits() != t.estimate(poly, DVec2::new(u[0], u[1])).to_bits()
                            })
                            .count();
                        // The back-facing square carries nothing to any technique.
                        if i != 7 {
                            assert!(off > 100, "{w:?} {p:?} {i} {t:?} one ulp: {off}");
                        }
                    }
                }
                // Mutant: the polygon's kernel of one vertex fewer.
                for i in [0, 2] {
                    let poly = &polygons()[i];
                    let frame = Frame::from_z(poly.receiver_normal());
                    let mut out = vec![0.0; pts.len() / 2];
                    let light = poly.kernel_of_vertices(poly.vertices().len() - 1);
                    single_loop(w, Cosine { frame, light }, pts, &mut out);
                    let t = Technique::cosine_hemisphere(poly.receiver_normal());
                    let off = out
                        .iter()
                        .zip(pts.chunks_exact(2))
                        .filter(|(y, u)| {
                            y.to_bits() != t.estimate(poly, DVec2::new(u[0], u[1])).to_bits()
                        })
                        .count();
                    assert!(off > 10, "{w:?} {p:?} {i} one vertex fewer: {off}");
                }
            }
        }
        assert!(solid >= 6 * 3, "solid-angle techniques built: {solid}");
    }

    /// Every single-technique kernel on a polygon of more than `KERNEL_MAX_VERTICES`
    /// vertices — the hemisphere techniques over the walk of its edges, area sampling of its
    /// triangles, its spherical triangles — gives `Technique::estimate`'s bits at every
    /// point, on every width and point set, for every placement of [`large_polygons`]. The
    /// same comparison rejects the walk that drops the polygon's last edge (cosine
    /// sampling) at these 4101 points on the 9-gon, the 12-gon across the horizon and the
    /// star; not asked of the others, which cosine sampling barely reaches or which carry
    /// nothing (`10⁻⁷` of the distance: none of these points; 89.99° from the normal: none
    /// at one width and point set; edge-on; back-facing).
    #[test]
    fn large_polygon_kernels_are_the_scalar_bits() {
        let sets = point_sets(2);
        let mut solid = 0;
        for w in Width::ALL.into_iter().filter(|w| w.available()) {
            for (p, pts) in &sets {
                for (i, poly) in large_polygons().iter().enumerate() {
                    assert!(
                        matches!(poly.kernel(), Some(Kernel::Edges(_))),
                        "{i} walks its edges"
                    );
                    let n = poly.receiver_normal();
                    let mut ts = vec![
                        Technique::uniform_hemisphere(n),
                        Technique::cosine_hemisphere(n),
                        Technique::polygon_area(poly).unwrap(),
                    ];
                    if let Ok(t) = Technique::polygon_solid_angle(poly) {
                        ts.push(t);
                        solid += 1;
                    }
                    for t in &ts {
                        assert_eq!(
                            single_mismatches(w, t, poly, pts),
                            0,
                            "{w:?} {p:?} {i} {t:?}"
                        );
                    }
                    // Mutant: the walk that drops the last edge.
                    let frame = Frame::from_z(n);
                    let mut out = vec![0.0; pts.len() / 2];
                    let light = poly.edges_walking(poly.vertices().len() - 1);
                    single_loop(w, Cosine { frame, light }, pts, &mut out);
                    let t = Technique::cosine_hemisphere(n);
                    let off = out
                        .iter()
                        .zip(pts.chunks_exact(2))
                        .filter(|(y, u)| {
                            y.to_bits() != t.estimate(poly, DVec2::new(u[0], u[1])).to_bits()
                        })
                        .count();
                    if i <= 2 {
                        assert!(off > 10, "{w:?} {p:?} {i} last edge dropped: {off}");
                    }
                }
            }
        }
        assert!(solid >= 5 * 3, "solid-angle techniques built: {solid}");
    }
}
