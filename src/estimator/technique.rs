//! Sampling techniques for the light cases: directions `wi` at the origin with their density
//! in the solid-angle measure, built only from the warps in [`crate::warp`].

use crate::case::{DiskLight, LightCase, PolygonLight, SphereLight};
use crate::error::ParamError;
use crate::math::{Frame, area_to_solid_angle, sqr};
use crate::warp::Warp;
use crate::warp::alias::AliasTable;
use crate::warp::disk::DiskArea;
use crate::warp::hemisphere::{CosineHemisphere, UniformHemisphere};
use crate::warp::lobe::CosinePowerLobe;
use crate::warp::rectangle::UniformParallelogram;
use crate::warp::sphere::{SphereArea, SphereSolidAngle};
use crate::warp::spherical_rectangle::SphericalRectangle;
use crate::warp::spherical_triangle::SphericalTriangle;
use crate::warp::triangle::UniformTriangle;
use glam::{DVec2, DVec3};

/// A direction drawn by a [`Technique`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DirSample {
    /// The unit direction `wi` from the origin.
    pub wi: DVec3,
    /// Its density in the solid-angle measure (sr⁻¹); `0` when the draw carries no
    /// contribution (a point on the far side of a sphere, a grazing point).
    pub pdf: f64,
    /// The integrand `f(wi) = L(wi)·max(0, n·wi)` of the case at `wi` (`0` when the light
    /// is not hit on its emitting side).
    pub value: f64,
}

/// Where an area technique draws points: the light's surface.
#[derive(Debug, Clone)]
pub enum Surface {
    /// A disk ([`DiskArea`]).
    Disk(DiskArea),
    /// A sphere ([`SphereArea`]); points facing away from the origin are occluded.
    Sphere(SphereArea),
    /// A parallelogram ([`UniformParallelogram`]).
    Parallelogram(UniformParallelogram),
    /// Triangles ([`UniformTriangle`]) chosen by area with an [`AliasTable`].
    Triangles(Vec<UniformTriangle>, AliasTable),
}

/// A technique: a density over directions at the origin, sampled from warps.
///
/// # Density
///
/// Solid angle. Area techniques convert `pdf_A` by `pdf_ω = pdf_A·d²/|cos θ′|` (pbrt-v4
/// §4.2.3, the change of variables `dω = cos θ′ dA/d²`), `θ′` the angle between the light's
/// normal at the point and the direction back to the origin.
///
/// # Mapping
///
/// `u ∈ [0,1)²` goes to the named warp; hemisphere and lobe warps are carried from the local
/// z-up frame to the receiver's normal by [`Frame`].
///
/// # Inverse
///
/// Not provided (the MIS estimators need `pdf`, not `invert`).
///
/// # Example
///
/// ```
/// use glam::{DVec2, DVec3};
/// use mclab::case::{DiskLight, LightCase};
/// use mclab::estimator::technique::Technique;
/// let disk = DiskLight::coaxial(2.0, 1.0, 1.0, 0.0).unwrap();
/// let t = Technique::disk_area(&disk).unwrap();
/// let s = t.sample(&disk, DVec2::new(0.5, 0.5)); // the concentric map's centre
/// assert_eq!(s.wi, DVec3::Z);
/// assert!((s.pdf - 4.0 / std::f64::consts::PI).abs() < 1e-15);
/// assert!((t.pdf(&disk, s.wi) - s.pdf).abs() < 1e-15);
/// ```
#[derive(Debug, Clone)]
pub enum Technique {
    /// [`UniformHemisphere`] about the receiver normal.
    UniformHemisphere(Frame),
    /// [`CosineHemisphere`] (Malley) about the receiver normal.
    CosineHemisphere(Frame),
    /// [`CosinePowerLobe`] about the receiver normal.
    Lobe(CosinePowerLobe),
    /// Uniform by area on the light's surface, converted to solid angle.
    Area {
        /// The surface sampled.
        surface: Surface,
        /// The light's radiance `L`.
        radiance: f64,
    },
    /// The cone a sphere subtends ([`SphereSolidAngle`]), with the radiance every direction
    /// in it carries.
    Cone(SphereSolidAngle, f64),
    /// A spherical rectangle ([`SphericalRectangle`]), with the radiance its directions carry
    /// (`0` when the emitting side faces away).
    SphericalRectangle(SphericalRectangle, f64),
    /// Spherical triangles ([`SphericalTriangle`]) chosen by solid angle ([`AliasTable`]),
    /// with the radiance their directions carry.
    SphericalTriangles(Vec<SphericalTriangle>, AliasTable, f64),
}

impl Technique {
    /// Uniform over the hemisphere about `n` (unit).
    pub fn uniform_hemisphere(n: DVec3) -> Technique {
        Technique::UniformHemisphere(Frame::from_z(n))
    }

    /// Cosine-weighted over the hemisphere about `n` (unit).
    pub fn cosine_hemisphere(n: DVec3) -> Technique {
        Technique::CosineHemisphere(Frame::from_z(n))
    }

    /// Uniform by area on a disk light.
    pub fn disk_area(disk: &DiskLight) -> Result<Technique, ParamError> {
        Ok(Technique::Area {
            surface: Surface::Disk(DiskArea::new(disk.center(), disk.normal(), disk.radius())?),
            radiance: disk.radiance_value(),
        })
    }

    /// Uniform by area on a sphere light.
    pub fn sphere_area(sphere: &SphereLight) -> Result<Technique, ParamError> {
        Ok(Technique::Area {
            surface: Surface::Sphere(SphereArea::new(sphere.center(), sphere.radius())?),
            radiance: sphere.radiance_value(),
        })
    }

    /// The cone of directions a sphere light subtends.
    pub fn sphere_cone(sphere: &SphereLight) -> Result<Technique, ParamError> {
        Ok(Technique::Cone(
            SphereSolidAngle::new(DVec3::ZERO, sphere.center(), sphere.radius())?,
            sphere.radiance_value(),
        ))
    }

    /// Uniform by area on a polygon light: a parallelogram directly, any other polygon as
    /// ear-clipped triangles chosen by area.
    pub fn polygon_area(poly: &PolygonLight) -> Result<Technique, ParamError> {
        let surface = if let Some((c, eu, ev)) = parallelogram(poly.vertices(), false) {
            Surface::Parallelogram(UniformParallelogram::new(c, eu, ev)?)
        } else {
            let tris = triangulate(poly)?
                .into_iter()
                .map(|[a, b, c]| UniformTriangle::new(a, b, c))
                .collect::<Result<Vec<_>, _>>()?;
            let areas: Vec<f64> = tris.iter().map(UniformTriangle::area).collect();
            Surface::Triangles(tris, AliasTable::new(&areas)?)
        };
        Ok(Technique::Area {
            surface,
            radiance: poly.radiance_value(),
        })
    }

    /// Uniform by solid angle over a polygon light: a spherical rectangle for rectangles,
    /// otherwise the spherical triangles of an ear-clipped triangulation chosen by solid angle.
    pub fn polygon_solid_angle(poly: &PolygonLight) -> Result<Technique, ParamError> {
        // Every direction drawn meets the polygon; it carries L when the emitting side faces
        // the origin (one-sided emitter), else nothing.
        let l = if poly.faces_origin() {
            poly.radiance_value()
        } else {
            0.0
        };
        if let Some((c, eu, ev)) = parallelogram(poly.vertices(), true) {
            return Ok(Technique::SphericalRectangle(
                SphericalRectangle::new(DVec3::ZERO, c, eu, ev)?,
                l,
            ));
        }
        let tris = triangulate(poly)?
            .into_iter()
            .map(|[a, b, c]| SphericalTriangle::new(DVec3::ZERO, a, b, c))
            .collect::<Result<Vec<_>, _>>()?;
        let omegas: Vec<f64> = tris.iter().map(SphericalTriangle::solid_angle).collect();
        let alias = AliasTable::new(&omegas)?;
        Ok(Technique::SphericalTriangles(tris, alias, l))
    }

    /// Draws a direction from `u ∈ [0,1)²`; `light` supplies `L(wi)` for the hemisphere
    /// techniques.
    #[inline(always)]
    pub fn sample<C: LightCase + ?Sized>(&self, light: &C, u: DVec2) -> DirSample {
        match self {
            Technique::UniformHemisphere(frame) => {
                let (wi, pdf) = uniform_hemisphere_direction(frame, u);
                DirSample {
                    wi,
                    pdf,
                    value: light.integrand(wi),
                }
            }
            Technique::CosineHemisphere(frame) => {
                let (wi, pdf) = cosine_hemisphere_direction(frame, u);
                DirSample {
                    wi,
                    pdf,
                    value: light.integrand(wi),
                }
            }
            Technique::Lobe(lobe) => {
                let s = lobe.sample(u);
                DirSample {
                    wi: s.x,
                    pdf: s.pdf,
                    value: light.integrand(s.x),
                }
            }
            Technique::Area { surface, radiance } => {
                let (p, pdf_a, normal) = match surface {
                    Surface::Disk(d) => {
                        let s = d.sample(u);
                        (s.x, s.pdf, d.normal())
                    }
                    Surface::Sphere(sp) => {
                        let s = sp.sample(u);
                        (s.x, s.pdf, (s.x - sp.center()) / sp.radius())
                    }
                    Surface::Parallelogram(r) => {
                        let s = r.sample(u);
                        (s.x, s.pdf, r.normal())
                    }
                    Surface::Triangles(tris, alias) => triangles_draw(tris, alias, u),
                };
                toward_surface_point(p, pdf_a, normal, *radiance, light.receiver_normal())
            }
            Technique::Cone(cone, l) => cone_sample(cone, *l, light.receiver_normal(), u),
            Technique::SphericalRectangle(rect, l) => {
                spherical_rectangle_sample(rect, *l, light.receiver_normal(), u)
            }
            Technique::SphericalTriangles(tris, alias, l) => {
                spherical_triangles_sample(tris, alias, *l, light.receiver_normal(), u)
            }
        }
    }

    /// The single-technique estimate `f(wi)/pdf(wi)` of a sample drawn from `u`, `0` when it
    /// carries nothing.
    ///
    /// Equal in distribution to `ratio(s.value, s.pdf)` of [`Technique::sample`]; for area
    /// techniques it is evaluated as `Y = L·(n·p)·(−m·p)/(pdf_A·|p|⁴)` (the direction's
    /// `n·wi = n·p/d`, `cos θ′ = −m·p/d` and `pdf_ω = pdf_A·d²/cos θ′` multiplied out), one
    /// division and no square root.
    #[inline(always)]
    pub fn estimate<C: LightCase + ?Sized>(&self, light: &C, u: DVec2) -> f64 {
        if let Technique::Area { surface, radiance } = self {
            let (p, pdf_a, normal) = match surface {
                Surface::Disk(d) => {
                    let s = d.sample(u);
                    (s.x, s.pdf, d.normal())
                }
                Surface::Sphere(sp) => {
                    let s = sp.sample(u);
                    (s.x, s.pdf, s.x - sp.center())
                }
                Surface::Parallelogram(r) => {
                    let s = r.sample(u);
                    (s.x, s.pdf, r.normal())
                }
                Surface::Triangles(tris, alias) => triangles_draw(tris, alias, u),
            };
            // The sphere's normal is left unnormalised (p − c): its length R divides.
            let normal_len = match surface {
                Surface::Sphere(sp) => sp.radius(),
                _ => 1.0,
            };
            return area_estimate(
                p,
                pdf_a,
                normal,
                normal_len,
                *radiance,
                light.receiver_normal(),
            );
        }
        let s = self.sample(light, u);
        super::ratio(s.value, s.pdf)
    }

    /// The solid-angle density of drawing unit direction `wi` (`0` where it cannot, and
    /// where a light technique's draws carry no radiance).
    #[inline]
    pub fn pdf<C: LightCase + ?Sized>(&self, light: &C, wi: DVec3) -> f64 {
        match self {
            Technique::UniformHemisphere(frame) => uniform_hemisphere_pdf(frame, wi),
            Technique::CosineHemisphere(frame) => cosine_hemisphere_pdf(frame, wi),
            Technique::Lobe(lobe) => lobe.pdf(wi),
            Technique::Area { surface, .. } => {
                let Some(hit) = light.intersect(wi) else {
                    return 0.0;
                };
                let pdf_a = match surface {
                    Surface::Disk(d) => 1.0 / d.area(),
                    Surface::Sphere(s) => 1.0 / s.area(),
                    Surface::Parallelogram(r) => 1.0 / r.area(),
                    Surface::Triangles(tris, alias) => triangles_pdf(tris, alias),
                };
                area_pdf(pdf_a, hit.distance, hit.cos_light)
            }
            Technique::Cone(cone, _) => cone.pdf(wi),
            Technique::SphericalRectangle(rect, _) => {
                if light.intersect(wi).is_some() {
                    1.0 / rect.solid_angle()
                } else {
                    0.0
                }
            }
            Technique::SphericalTriangles(tris, alias, _) => {
                if light.intersect(wi).is_some() {
                    spherical_triangles_pdf(tris, alias)
                } else {
                    0.0
                }
            }
        }
    }

    /// Bounds `[lo, hi]` on a technique's solid-angle density over the directions where the
    /// case's integrand is non-zero: `lo ≤ pdf(ω) ≤ hi` for every `ω` with `f(ω) > 0` that the
    /// technique can draw or be evaluated at. `hi` may be `+∞`, `lo` may be `0`; both are
    /// valid bounds, not always the tightest.
    ///
    /// # Formula
    ///
    /// - Uniform hemisphere: `1/(2π)` on its hemisphere; `lo = 1/(2π)` when that hemisphere
    ///   is the receiver's (where `f > 0`), else `0`.
    /// - Cosine hemisphere: `cos θ/π ≤ 1/π`; `lo = 0` (a light may reach the horizon).
    /// - Cosine-power lobe: `(e + 1)cosᵉθ/(2π) ≤ (e + 1)/(2π)`; `lo = 0`.
    /// - Area sampling: `p_ω = p_A·d²/cos θ′` (pbrt-v4 §4.2.3) with `cos θ′ ≤ 1`, so
    ///   `p_ω ≥ p_A·d_min²`: a plane at distance `h` from the origin has `d ≥ h`; a sphere of
    ///   radius `R` centred at distance `D` has `d ≥ D − R` and `p_A = 1/(4πR²)`; triangles
    ///   chosen by area have `p_A = 1/A_total`. `hi = +∞` (`cos θ′ → 0` at a grazing point).
    /// - Cone, spherical rectangle, spherical triangles chosen by solid angle: the constant
    ///   `1/Ω` (Ω the total solid angle sampled).
    pub fn pdf_bounds<C: LightCase + ?Sized>(&self, light: &C) -> [f64; 2] {
        use crate::math::{INV_PI, TWO_PI};
        match self {
            Technique::UniformHemisphere(frame) => {
                let p = 1.0 / TWO_PI;
                [
                    if frame.z == light.receiver_normal() {
                        p
                    } else {
                        0.0
                    },
                    p,
                ]
            }
            Technique::CosineHemisphere(_) => [0.0, INV_PI],
            Technique::Lobe(lobe) => [0.0, (lobe.exponent() + 1.0) / TWO_PI],
            Technique::Area { surface, .. } => {
                let lo = match surface {
                    Surface::Disk(d) => sqr(d.normal().dot(d.center())) / d.area(),
                    Surface::Sphere(s) => {
                        sqr((s.center().length() - s.radius()).max(0.0)) / s.area()
                    }
                    Surface::Parallelogram(r) => sqr(r.normal().dot(r.center())) / r.area(),
                    Surface::Triangles(tris, _) => {
                        let total: f64 = tris.iter().map(UniformTriangle::area).sum();
                        sqr(tris[0].normal().dot(tris[0].vertices()[0])) / total
                    }
                };
                [finite_or_zero(lo), f64::INFINITY]
            }
            Technique::Cone(cone, _) => constant(cone.solid_angle()),
            Technique::SphericalRectangle(rect, _) => constant(rect.solid_angle()),
            Technique::SphericalTriangles(tris, _, _) => {
                constant(tris.iter().map(SphericalTriangle::solid_angle).sum())
            }
        }
    }
}

/// The bounds `[1/Ω, 1/Ω]` of a constant density over a solid angle `Ω` (`[0, ∞]` for a
/// degenerate `Ω`).
fn constant(omega: f64) -> [f64; 2] {
    let p = 1.0 / omega;
    if p.is_finite() && p > 0.0 {
        [p, p]
    } else {
        [0.0, f64::INFINITY]
    }
}

#[inline(always)]
fn finite_or_zero(x: f64) -> f64 {
    if x.is_finite() { x } else { 0.0 }
}

/// A direction uniform on the hemisphere about `frame.z` and its density `1/(2π)`.
#[inline(always)]
pub(crate) fn uniform_hemisphere_direction(frame: &Frame, u: DVec2) -> (DVec3, f64) {
    let s = UniformHemisphere.sample(u);
    (frame.from_local(s.x), s.pdf)
}

/// A cosine-weighted direction about `frame.z` (Malley) and its density `cos θ/π`.
#[inline(always)]
pub(crate) fn cosine_hemisphere_direction(frame: &Frame, u: DVec2) -> (DVec3, f64) {
    let s = CosineHemisphere.sample(u);
    (frame.from_local(s.x), s.pdf)
}

/// The uniform hemisphere's density at `wi`: `1/(2π)` on `frame.z`'s side, else `0`.
#[inline(always)]
pub(crate) fn uniform_hemisphere_pdf(frame: &Frame, wi: DVec3) -> f64 {
    UniformHemisphere.pdf(frame.to_local(wi))
}

/// The cosine hemisphere's density at `wi`: `max(0, cos θ)/π`, at most `1/π`.
#[inline(always)]
pub(crate) fn cosine_hemisphere_pdf(frame: &Frame, wi: DVec3) -> f64 {
    (frame.z.dot(wi).max(0.0) * crate::math::INV_PI).min(crate::math::INV_PI)
}

/// The solid-angle density `pdf_A·t²/|cos θ′|` of area sampling at a surface point at
/// distance `t` whose normal makes `cos θ′` with the direction back (pbrt-v4 §4.2.3); `0`
/// where it is not finite (a grazing point).
#[inline(always)]
pub(crate) fn area_pdf(pdf_a: f64, distance: f64, cos_light: f64) -> f64 {
    finite_or_zero(pdf_a * distance * distance / cos_light.abs())
}

/// A point uniform by area on triangles chosen by an alias table of their areas: the
/// point, its area density `pmf_i/A_i` and the chosen triangle's normal. The alias table
/// picks triangle `i` from `u.x` and remaps `u.x` within its column for the triangle's warp.
#[inline(always)]
pub(crate) fn triangles_draw(
    tris: &[UniformTriangle],
    alias: &AliasTable,
    u: DVec2,
) -> (DVec3, f64, DVec3) {
    let (i, pmf, ux) = alias.sample_remapped(u.x);
    let t = &tris[i];
    let s = t.sample(DVec2::new(ux, u.y));
    (s.x, s.pdf * pmf, t.normal())
}

/// The area density of [`triangles_draw`], `1/A_total`, formed as `1/(A₀/pmf₀)` (triangles
/// chosen in proportion to their areas).
#[inline(always)]
pub(crate) fn triangles_pdf(tris: &[UniformTriangle], alias: &AliasTable) -> f64 {
    1.0 / (tris[0].area() / alias.pmf()[0])
}

/// A draw of a spherical rectangle, with the integrand `L·max(0, n·wi)` there.
#[inline(always)]
pub(crate) fn spherical_rectangle_sample(
    rect: &SphericalRectangle,
    l: f64,
    n: DVec3,
    u: DVec2,
) -> DirSample {
    let s = rect.sample(u);
    lit_direction(s.x, s.pdf, l, n)
}

/// A draw of spherical triangles chosen by an alias table of their solid angles (as
/// [`triangles_draw`]), density `pmf_i/Ω_i`, with the integrand `L·max(0, n·wi)` there.
#[inline(always)]
pub(crate) fn spherical_triangles_sample(
    tris: &[SphericalTriangle],
    alias: &AliasTable,
    l: f64,
    n: DVec3,
    u: DVec2,
) -> DirSample {
    let (i, pmf, ux) = alias.sample_remapped(u.x);
    let s = tris[i].sample(DVec2::new(ux, u.y));
    lit_direction(s.x, s.pdf * pmf, l, n)
}

/// The solid-angle density of [`spherical_triangles_sample`] where a direction meets the
/// polygon, `1/Ω_total`, formed as `1/(Ω₀/pmf₀)`.
#[inline(always)]
pub(crate) fn spherical_triangles_pdf(tris: &[SphericalTriangle], alias: &AliasTable) -> f64 {
    1.0 / (tris[0].solid_angle() / alias.pmf()[0])
}

/// A draw of the cone a sphere subtends, with the integrand `L·max(0, n·wi)` there.
#[inline(always)]
pub(crate) fn cone_sample(cone: &SphereSolidAngle, l: f64, n: DVec3, u: DVec2) -> DirSample {
    let s = cone.sample(u);
    lit_direction(s.x, s.pdf, l, n)
}

/// A solid-angle draw `wi` of density `pdf` toward a light of radiance `l`, with the
/// integrand `L·max(0, n·wi)` of a receiver of normal `n` there.
#[inline(always)]
fn lit_direction(wi: DVec3, pdf: f64, l: f64, n: DVec3) -> DirSample {
    DirSample {
        wi,
        pdf,
        value: l * n.dot(wi).max(0.0),
    }
}

/// `Y = L·cos θ·cos θ′/(pdf_A·d²)` of an area sample at `p` (seen from the origin) with the
/// light's normal `normal` of length `normal_len` there, written without a square root:
/// `cos θ·cos θ′ = (n·p)(−normal·p)/(d²·normal_len)`. `0` unless both cosines are positive
/// (the receiver's hemisphere, the light's emitting side) and `Y` is finite. Branch-free
/// (selects), so a loop over it vectorises.
#[inline(always)]
pub(crate) fn area_estimate(
    p: DVec3,
    pdf_a: f64,
    normal: DVec3,
    normal_len: f64,
    radiance: f64,
    n: DVec3,
) -> f64 {
    let cos_n = n.dot(p);
    let cos_light = -normal.dot(p);
    let d2 = p.length_squared();
    let y = radiance * cos_n * cos_light / (pdf_a * d2 * d2 * normal_len);
    if cos_n > 0.0 && cos_light > 0.0 && y.is_finite() {
        y
    } else {
        0.0
    }
}

/// The direction to surface point `p` with the density `pdf_A·d²/|cos θ′|`
/// ([`area_to_solid_angle`]) and the integrand there (`L·max(0, n·wi)` when the emitting side
/// faces the origin and the point is visible).
#[inline(always)]
pub(crate) fn toward_surface_point(
    p: DVec3,
    pdf_a: f64,
    normal: DVec3,
    radiance: f64,
    n: DVec3,
) -> DirSample {
    let d2 = p.length_squared();
    let d = d2.sqrt();
    let wi = p / d;
    let cos_light = -normal.dot(wi);
    let pdf = finite_or_zero(area_to_solid_angle(pdf_a, d2, cos_light.abs()));
    // A sphere's points facing away are hidden behind its front; planar lights are seen
    // from one side only (one-sided emitters).
    let visible = cos_light > 0.0 && pdf > 0.0;
    DirSample {
        wi,
        pdf,
        value: if visible {
            radiance * n.dot(wi).max(0.0)
        } else {
            0.0
        },
    }
}

/// `(center, edge_u, edge_v)` when the four vertices form a parallelogram (a rectangle
/// when `rectangle`), to relative `10⁻¹²` of the edge lengths.
fn parallelogram(v: &[DVec3], rectangle: bool) -> Option<(DVec3, DVec3, DVec3)> {
    if v.len() != 4 {
        return None;
    }
    let eu = v[1] - v[0];
    let ev = v[3] - v[0];
    let scale = eu.length().max(ev.length());
    if (v[2] - (v[0] + eu + ev)).length() > 1e-12 * scale {
        return None;
    }
    if rectangle && eu.dot(ev).abs() > 1e-12 * eu.length() * ev.length() {
        return None;
    }
    Some((v[0] + 0.5 * (eu + ev), eu, ev))
}

/// Ear-clipping triangulation of a simple planar polygon (in its own plane), each triangle
/// wound as the polygon.
pub fn triangulate(poly: &PolygonLight) -> Result<Vec<[DVec3; 3]>, ParamError> {
    let v = poly.vertices();
    let frame = Frame::from_z(poly.normal());
    let p: Vec<DVec2> = v
        .iter()
        .map(|x| {
            let l = frame.to_local(*x - v[0]);
            DVec2::new(l.x, l.y)
        })
        .collect();
    let mut idx: Vec<usize> = (0..v.len()).collect();
    // Counter-clockwise about the normal by construction (Newell's normal).
    let mut out = Vec::with_capacity(v.len() - 2);
    let mut guard = 0;
    while idx.len() > 3 {
        let k = idx.len();
        let mut clipped = false;
        for i in 0..k {
            let (ia, ib, ic) = (idx[(i + k - 1) % k], idx[i], idx[(i + 1) % k]);
            let (a, b, c) = (p[ia], p[ib], p[ic]);
            if (b - a).perp_dot(c - b) <= 0.0 {
                continue;
            }
            let blocked = idx
                .iter()
                .any(|&j| j != ia && j != ib && j != ic && in_triangle(p[j], a, b, c));
            if blocked {
                continue;
            }
            out.push([v[ia], v[ib], v[ic]]);
            idx.remove(i);
            clipped = true;
            break;
        }
        guard += 1;
        if !clipped || guard > 4 * v.len() {
            return Err(ParamError::new(
                "vertices",
                "a simple polygon that can be triangulated",
                format!("{} vertices", v.len()),
            ));
        }
    }
    out.push([v[idx[0]], v[idx[1]], v[idx[2]]]);
    Ok(out)
}

fn in_triangle(q: DVec2, a: DVec2, b: DVec2, c: DVec2) -> bool {
    let d1 = (b - a).perp_dot(q - a);
    let d2 = (c - b).perp_dot(q - b);
    let d3 = (a - c).perp_dot(q - c);
    d1 >= 0.0 && d2 >= 0.0 && d3 >= 0.0
}
