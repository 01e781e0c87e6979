//! A planar polygonal Lambertian light: Lambert's formula after clipping to the horizon.

use super::{Kernel, KernelHit, LightHit, LightKernel, delegate_light_case};
use crate::error::{ParamError, direction, finite_vec3};
use crate::math::{Frame, NeumaierSum};
use glam::{DVec2, DVec3};

/// The most vertices a polygon light may have.
///
/// The simplicity check compares every pair of edges (`k(k − 1)/2` segment tests: `0.1 s`
/// at this cap) and every sample's inside test and Lambert's formula are `O(k)`, so an
/// estimate of `N` samples costs `O(N·k)`: `4096` keeps both within seconds, and far more
/// vertices than a light case needs to approximate a curved outline.
pub const MAX_POLYGON_VERTICES: usize = 4096;

/// The most vertices a polygon light may have for its ray test to run as a
/// [`PolygonKernel`]: the kernel's inside test walks this many edges for every direction (a
/// fixed count, so a loop over a batch of directions vectorises), padding shorter polygons
/// with edges that never cross. Larger polygons' kernel is a [`PolygonEdges`], the scalar
/// walk over their edges.
pub const KERNEL_MAX_VERTICES: usize = 8;

/// Relative planarity tolerance: `|m·(vᵢ − v₀)| ≤ 10⁻⁹·diameter`.
const PLANARITY_TOLERANCE: f64 = 1e-9;

/// A uniformly emitting one-sided planar simple polygon lighting a receiver at the origin
/// with unit normal `n`.
///
/// # Integrand
///
/// The integrand is `L(ω)·max(0, n·ω)` in the solid-angle measure; `L(ω) = L` on the
/// directions whose ray meets the polygon's emitting side, the side its counter-clockwise
/// winding faces (normal `m` by Newell's method), else `0`. A polygon whose emitting side
/// faces away from the origin gives `E = 0`.
///
/// # Closed form
///
/// The polygon is clipped to the receiver's upper half-space `n·x ≥ 0` (Sutherland–Hodgman
/// against one plane), then Lambert's formula¹ gives
/// `E = (L/2)·Σᵢ Θᵢ (n·Γᵢ)` over the clipped edges `(vᵢ, vᵢ₊₁)`, with
/// `Θᵢ = atan2(|vᵢ × vᵢ₊₁|, vᵢ·vᵢ₊₁)` (not `acos`, which loses half the digits of short
/// edges) and `Γᵢ = (vᵢ₊₁ × vᵢ)/|vᵢ₊₁ × vᵢ|` (formed as `(vᵢ₊₁ − vᵢ) × vᵢ`), oriented so that a polygon whose emitting side
/// faces the origin has `E > 0`; summed with compensation. For polygons much smaller
/// than their distance the sum cancels (terms `O(s/d)`, result `O((s/d)²)`): the relative
/// accuracy is about `ε·perimeter·d/area` (`10⁻⁹` at `s/d = 10⁻⁷`).
///
/// # Inverse
///
/// Not applicable (a case, not a warp).
///
/// # Example
///
/// ```
/// use glam::DVec3;
/// use mclab::case::PolygonLight;
/// // A unit square at height 1, wound counter-clockwise about −z (facing the origin).
/// let v = vec![
///     DVec3::new(0.0, 0.0, 1.0),
///     DVec3::new(0.0, 1.0, 1.0),
///     DVec3::new(1.0, 1.0, 1.0),
///     DVec3::new(1.0, 0.0, 1.0),
/// ];
/// let p = PolygonLight::new(v, 1.0, DVec3::Z).unwrap();
/// // Howell B-3 with A = B = 1: F = (1/2π)·2·(1/√2)·atan(1/√2).
/// let f = std::f64::consts::FRAC_1_SQRT_2 * std::f64::consts::FRAC_1_SQRT_2.atan()
///     / std::f64::consts::PI;
/// assert!((p.exact_irradiance() / std::f64::consts::PI - f).abs() < 1e-15);
/// ```
///
/// ¹ J. H. Lambert 1760, *Photometria*, via J. Arvo 1995, "Applications of irradiance
/// tensors to the simulation of non-Lambertian phenomena" (SIGGRAPH). Newell's method:
/// M. E. Newell, R. G. Newell, T. L. Sancha 1972. Solid angle: A. van Oosterom,
/// J. Strackee 1983, "The solid angle of a plane triangle", IEEE Trans. Biomed. Eng. 30(2).
#[derive(Debug, Clone, PartialEq)]
pub struct PolygonLight {
    vertices: Vec<DVec3>,
    normal: DVec3,
    radiance: f64,
    receiver_normal: DVec3,
    /// Vertices in the polygon's plane frame (x, y about `normal`), for inside tests.
    local: Vec<DVec2>,
    frame: Frame,
}

impl PolygonLight {
    /// A polygon light from at least three and at most [`MAX_POLYGON_VERTICES`] vertices of a
    /// planar, simple, non-degenerate polygon (planar to `10⁻⁹` of its diameter), with
    /// radiance `0 ≤ radiance ≤` [`super::MAX_RADIANCE`].
    pub fn new(
        vertices: Vec<DVec3>,
        radiance: f64,
        receiver_normal: DVec3,
    ) -> Result<PolygonLight, ParamError> {
        let radiance = super::checked_radiance(radiance)?;
        let receiver_normal = direction("receiver_normal", receiver_normal)?;
        if vertices.len() < 3 {
            return Err(ParamError::new(
                "vertices",
                "at least 3 vertices",
                format!("{} vertices", vertices.len()),
            ));
        }
        if vertices.len() > MAX_POLYGON_VERTICES {
            return Err(ParamError::new(
                "vertices",
                "at most 4096 vertices (the simplicity check is quadratic in the count)",
                format!("{} vertices", vertices.len()),
            ));
        }
        for v in &vertices {
            finite_vec3("vertices", *v)?;
        }
        let k = vertices.len();
        let mut newell = DVec3::ZERO;
        let mut diameter: f64 = 0.0;
        for i in 0..k {
            let a = vertices[i];
            let b = vertices[(i + 1) % k];
            if a == b {
                return Err(ParamError::new(
                    "vertices",
                    "distinct consecutive vertices",
                    format!("vertex {} repeated: {}", i, crate::error::fmt_vec3(a)),
                ));
            }
            newell += (a - vertices[0]).cross(b - vertices[0]);
            diameter = diameter.max((a - vertices[0]).length());
        }
        let len = newell.length();
        if !len.is_finite() || len <= 1e-12 * diameter * diameter {
            return Err(ParamError::new(
                "vertices",
                "a non-degenerate polygon (non-zero area)",
                format!("area {}", crate::error::fmt_number(0.5 * len)),
            ));
        }
        let normal = newell / len;
        let worst = vertices
            .iter()
            .map(|v| normal.dot(*v - vertices[0]).abs())
            .fold(0.0, f64::max);
        if worst > PLANARITY_TOLERANCE * diameter {
            return Err(ParamError::new(
                "vertices",
                "a planar polygon (within 1e-9 of its diameter)",
                format!("off-plane by {}", crate::error::fmt_number(worst)),
            ));
        }
        let frame = Frame::from_z(normal);
        let local: Vec<DVec2> = vertices
            .iter()
            .map(|v| {
                let l = frame.to_local(*v - vertices[0]);
                DVec2::new(l.x, l.y)
            })
            .collect();
        if let Some((i, j)) = first_crossing(&local) {
            return Err(ParamError::new(
                "vertices",
                "a simple polygon (no two edges meet except neighbours at their vertex)",
                format!("edges {i} and {j} intersect"),
            ));
        }
        Ok(PolygonLight {
            vertices,
            normal,
            radiance,
            receiver_normal,
            local,
            frame,
        })
    }

    /// The vertices, as given.
    pub fn vertices(&self) -> &[DVec3] {
        &self.vertices
    }

    /// The unit normal `m` of the emitting side (Newell's method).
    pub fn normal(&self) -> DVec3 {
        self.normal
    }

    /// The polygon's area.
    pub fn area(&self) -> f64 {
        let k = self.local.len();
        let mut s = NeumaierSum::new();
        for i in 0..k {
            let a = self.local[i];
            let b = self.local[(i + 1) % k];
            s.add(a.perp_dot(b));
        }
        0.5 * s.value().abs()
    }

    /// The receiver's unit normal `n`.
    pub fn receiver_normal(&self) -> DVec3 {
        self.receiver_normal
    }

    /// The emitted radiance `L`.
    pub fn radiance_value(&self) -> f64 {
        self.radiance
    }

    /// Whether the emitting side faces the origin.
    pub fn faces_origin(&self) -> bool {
        self.normal.dot(self.vertices[0]) < 0.0
    }

    /// The polygon clipped to the receiver's upper half-space `n·x ≥ 0`
    /// (Sutherland–Hodgman against one plane); may be empty.
    pub fn clipped_vertices(&self) -> Vec<DVec3> {
        let n = self.receiver_normal;
        let v = &self.vertices;
        let k = v.len();
        let mut out = Vec::with_capacity(k + 2);
        for i in 0..k {
            let a = v[i];
            let b = v[(i + 1) % k];
            let da = n.dot(a);
            let db = n.dot(b);
            if da >= 0.0 {
                out.push(a);
            }
            if (da >= 0.0) != (db >= 0.0) {
                let t = da / (da - db);
                let p = a + t * (b - a);
                // Exactly on the horizon, up to rounding of p.
                out.push(p - n * n.dot(p).min(0.0));
            }
        }
        out
    }

    /// The exact irradiance `E` at the origin.
    pub fn exact_irradiance(&self) -> f64 {
        if !self.faces_origin() {
            return 0.0;
        }
        let clipped = self.clipped_vertices();
        if clipped.len() < 3 {
            return 0.0;
        }
        let n = self.receiver_normal;
        let k = clipped.len();
        let mut sum = NeumaierSum::new();
        for i in 0..k {
            let a = clipped[i];
            let b = clipped[(i + 1) % k];
            // b × a = (b − a) × a: the edge vector is formed first (exactly, for short
            // edges), so Γ keeps its direction to rounding even when Θ is tiny.
            let cross = (b - a).cross(a);
            let len = cross.length();
            if len == 0.0 {
                continue;
            }
            let theta = len.atan2(a.dot(b));
            sum.add(theta * n.dot(cross) / len);
        }
        (0.5 * self.radiance * sum.value()).max(0.0)
    }

    /// The ray from the origin along unit `wi` against the polygon (either side): the
    /// ray test of [`PolygonLight::edges`], which [`PolygonKernel::hit`] gives the bits of.
    pub fn intersect(&self, wi: DVec3) -> Option<LightHit> {
        let h = self.edges().hit(wi);
        h.hit.then(|| LightHit {
            distance: h.distance,
            point: h.distance * wi,
            cos_light: h.cos_light,
        })
    }

    /// The radiance arriving at the origin from unit direction `wi`.
    pub fn radiance(&self, wi: DVec3) -> f64 {
        match self.intersect(wi) {
            Some(hit) => emitted(true, hit.cos_light, self.radiance),
            None => 0.0,
        }
    }

    /// The polygon's case kernel: its [`PolygonKernel`] (branch-free) for polygons of at
    /// most [`KERNEL_MAX_VERTICES`] vertices, its [`PolygonEdges`] (the scalar walk over its
    /// edges) for larger ones.
    pub fn kernel(&self) -> Option<Kernel<'_>> {
        let k = self.local.len();
        Some(if k <= KERNEL_MAX_VERTICES {
            Kernel::Polygon(self.kernel_of_vertices(k))
        } else {
            Kernel::Edges(self.edges())
        })
    }

    /// The polygon's ray test and integrand walking its edges ([`PolygonEdges`]): the
    /// definition [`PolygonLight::intersect`] calls.
    pub fn edges(&self) -> PolygonEdges<'_> {
        self.edges_walking(self.local.len())
    }

    /// The [`PolygonEdges`] that walks the first `edges` of the polygon's edges (all `k`, as
    /// [`PolygonLight::edges`] builds it; the tests plant a fault that drops the last).
    pub(crate) fn edges_walking(&self, edges: usize) -> PolygonEdges<'_> {
        PolygonEdges {
            normal: self.normal,
            origin: self.vertices[0],
            frame: self.frame,
            radiance: self.radiance,
            receiver_normal: self.receiver_normal,
            v: &self.local,
            edges,
        }
    }

    /// The kernel of the polygon's first `count` vertices (all `k` of them, as
    /// [`PolygonLight::kernel`] builds it; the tests plant a fault with one fewer), padded to
    /// [`KERNEL_MAX_VERTICES`] with copies of the last.
    pub(crate) fn kernel_of_vertices(&self, count: usize) -> PolygonKernel {
        debug_assert!((1..=self.local.len()).contains(&count) && count <= KERNEL_MAX_VERTICES);
        let last = count.clamp(1, self.local.len().min(KERNEL_MAX_VERTICES)) - 1;
        PolygonKernel {
            normal: self.normal,
            origin: self.vertices[0],
            frame: self.frame,
            radiance: self.radiance,
            receiver_normal: self.receiver_normal,
            v: std::array::from_fn(|i| self.local[i.min(last)]),
            count: last + 1,
        }
    }

    /// The solid angle subtended at the origin (geometric, unclipped): the fan of
    /// triangles `(v₀, vᵢ, vᵢ₊₁)`, each by Van Oosterom and Strackee's
    /// `tan(Ω/2) = a·(b×c)/(|a||b||c| + (a·b)|c| + (a·c)|b| + (b·c)|a|)` (signed, via
    /// `atan2`), summed with compensation.
    pub fn solid_angle(&self) -> f64 {
        let v = &self.vertices;
        let a = v[0];
        let la = a.length();
        let mut sum = NeumaierSum::new();
        for i in 1..v.len() - 1 {
            let b = v[i];
            let c = v[i + 1];
            let (lb, lc) = (b.length(), c.length());
            let num = a.dot(b.cross(c));
            let den = la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la;
            sum.add(2.0 * num.atan2(den));
        }
        sum.value().abs()
    }
}

delegate_light_case!(PolygonLight);

/// The ray from the origin along unit `wi` against the plane through `origin` of unit
/// normal `normal`: `m·wi`, the distance `t = (m·v₀)/(m·wi)` and the point `t·wi` in the
/// plane frame about `origin` (its x and y).
#[inline(always)]
fn plane_point(normal: DVec3, origin: DVec3, frame: &Frame, wi: DVec3) -> (f64, f64, DVec2) {
    let denom = normal.dot(wi);
    let t = normal.dot(origin) / denom;
    let l = frame.to_local(t * wi - origin);
    (denom, t, DVec2::new(l.x, l.y))
}

/// Whether the ray meets the plane ahead of the origin: `m·wi ≠ 0` and `t` positive and
/// finite.
#[inline(always)]
fn meets_plane(denom: f64, t: f64) -> bool {
    denom != 0.0 && t > 0.0 && t.is_finite()
}

/// Whether the edge `(a, b)` straddles the horizontal line through `p` (one end strictly
/// above it): the edges the crossing number counts. An edge with `a = b` never does.
#[inline(always)]
fn straddles(a: DVec2, b: DVec2, p: DVec2) -> bool {
    (a.y > p.y) != (b.y > p.y)
}

/// The x where the line through `a` and `b` crosses the horizontal line through `p` (used
/// where `straddles`, so `b.y ≠ a.y`).
#[inline(always)]
fn crossing_x(a: DVec2, b: DVec2, p: DVec2) -> f64 {
    a.x + (p.y - a.y) / (b.y - a.y) * (b.x - a.x)
}

/// `L` where the ray meets the light on its emitting side (`cos_light > 0`), else `0`.
#[inline(always)]
fn emitted(hit: bool, cos_light: f64, radiance: f64) -> f64 {
    if hit && cos_light > 0.0 {
        radiance
    } else {
        0.0
    }
}

/// Whether `p` is inside the polygon `poly` (crossing number; boundary points may go either
/// way): the parity of the edges `(poly[i], poly[i − 1])` (indices cyclic, `i < edges`;
/// `edges = poly.len()` walks them all) that `straddles` finds with `p` left of their
/// `crossing_x`.
#[inline(always)]
fn inside(poly: &[DVec2], edges: usize, p: DVec2) -> bool {
    let k = poly.len();
    let mut inside = false;
    let mut j = k - 1;
    for i in 0..edges.min(k) {
        let (a, b) = (poly[i], poly[j]);
        if straddles(a, b, p) && p.x < crossing_x(a, b, p) {
            inside = !inside;
        }
        j = i;
    }
    inside
}

/// A [`PolygonLight`] of at most [`KERNEL_MAX_VERTICES`] vertices: its ray test and
/// integrand, branch-free ([`LightKernel`]).
///
/// # Formula
///
/// The ray meets the plane at `t = (m·v₀)/(m·wi)` (`meets_plane`); the point is inside when
/// an odd number of edges cross the ray from it towards +x in the plane frame (the crossing
/// number, over the fixed [`KERNEL_MAX_VERTICES`] edges `(v[i], v[i − 1])`, indices cyclic:
/// the vertices are padded with copies of the last, so the edges are the polygon's `k`
/// and then edges from that vertex to itself, which never straddle). Each edge's
/// crossing is formed always and combined with a select; the parity is an exclusive or,
/// so the order of the edges does not matter. These are the leaves
/// [`PolygonLight::intersect`] calls, so the decision and the numbers are its bits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PolygonKernel {
    normal: DVec3,
    /// `v₀`, the plane frame's origin.
    origin: DVec3,
    frame: Frame,
    radiance: f64,
    receiver_normal: DVec3,
    /// The vertices in the plane frame about `v₀`, padded with copies of the last.
    v: [DVec2; KERNEL_MAX_VERTICES],
    /// How many of `v` are the polygon's (the rest are the padding).
    count: usize,
}

impl PolygonKernel {
    /// The same ray test walking the polygon's own edges only ([`PolygonEdges`]), for
    /// loops that run scalar code: the padded edges never straddle and the parity is an
    /// exclusive or, so the decision and the numbers are [`PolygonKernel::hit`]'s.
    #[inline(always)]
    pub fn real_edges(&self) -> PolygonEdges<'_> {
        PolygonEdges {
            normal: self.normal,
            origin: self.origin,
            frame: self.frame,
            radiance: self.radiance,
            receiver_normal: self.receiver_normal,
            v: &self.v[..self.count],
            edges: self.count,
        }
    }

    /// `L` where the ray along `wi` hits the emitting side, else `0`.
    #[inline(always)]
    pub fn radiance(&self, wi: DVec3) -> f64 {
        let h = self.hit(wi);
        emitted(h.hit, h.cos_light, self.radiance)
    }
}

impl LightKernel for PolygonKernel {
    #[inline(always)]
    fn integrand(&self, wi: DVec3) -> f64 {
        self.radiance(wi) * self.receiver_normal.dot(wi).max(0.0)
    }

    #[inline(always)]
    fn hit(&self, wi: DVec3) -> KernelHit {
        let (denom, t, p) = plane_point(self.normal, self.origin, &self.frame, wi);
        let mut inside = false;
        for i in 0..KERNEL_MAX_VERTICES {
            let (a, b) = (
                self.v[i],
                self.v[(i + KERNEL_MAX_VERTICES - 1) % KERNEL_MAX_VERTICES],
            );
            inside ^= straddles(a, b, p) & (p.x < crossing_x(a, b, p));
        }
        KernelHit {
            hit: meets_plane(denom, t) & inside,
            distance: t,
            cos_light: -denom,
        }
    }
}

/// A [`PolygonLight`]'s ray test and integrand walking its edges, for any number of
/// vertices: the definition [`PolygonLight::intersect`] calls, and the case kernel of
/// polygons of more than [`KERNEL_MAX_VERTICES`] vertices ([`LightKernel::SELECTS`] is
/// `false`: it branches, so loops over it stay scalar).
///
/// # Formula
///
/// The ray meets the plane at `t = (m·v₀)/(m·wi)` (`meets_plane`); the point is inside when
/// an odd number of the edges `(v[i], v[i − 1])` (indices cyclic) cross the ray from it
/// towards +x in the plane frame (the crossing number: `straddles`, then `crossing_x` only
/// for the edges that straddle), the same leaves as [`PolygonKernel::hit`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PolygonEdges<'a> {
    normal: DVec3,
    /// `v₀`, the plane frame's origin.
    origin: DVec3,
    frame: Frame,
    radiance: f64,
    receiver_normal: DVec3,
    /// The vertices in the plane frame about `v₀`.
    v: &'a [DVec2],
    /// How many of the edges `(v[i], v[i − 1])`, `i = 0, 1, …`, the walk visits: all of
    /// them, `v.len()` (a planted fault drops the last).
    edges: usize,
}

impl LightKernel for PolygonEdges<'_> {
    const SELECTS: bool = false;

    #[inline(always)]
    fn integrand(&self, wi: DVec3) -> f64 {
        let h = self.hit(wi);
        emitted(h.hit, h.cos_light, self.radiance) * self.receiver_normal.dot(wi).max(0.0)
    }

    #[inline(always)]
    fn hit(&self, wi: DVec3) -> KernelHit {
        let (denom, t, p) = plane_point(self.normal, self.origin, &self.frame, wi);
        KernelHit {
            hit: meets_plane(denom, t) && inside(self.v, self.edges, p),
            distance: t,
            cos_light: -denom,
        }
    }
}

/// `(b − a) × (c − a)` in the plane.
fn orient(a: DVec2, b: DVec2, c: DVec2) -> f64 {
    crate::math::difference_of_products(b.x - a.x, c.y - a.y, b.y - a.y, c.x - a.x)
}

/// Whether segments `pq` and `rs` meet (including touching).
fn segments_meet(p: DVec2, q: DVec2, r: DVec2, s: DVec2) -> bool {
    let on = |a: DVec2, b: DVec2, c: DVec2| {
        c.x >= a.x.min(b.x) && c.x <= a.x.max(b.x) && c.y >= a.y.min(b.y) && c.y <= a.y.max(b.y)
    };
    let d1 = orient(r, s, p);
    let d2 = orient(r, s, q);
    let d3 = orient(p, q, r);
    let d4 = orient(p, q, s);
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
    {
        return true;
    }
    (d1 == 0.0 && on(r, s, p))
        || (d2 == 0.0 && on(r, s, q))
        || (d3 == 0.0 && on(p, q, r))
        || (d4 == 0.0 && on(p, q, s))
}

/// The first pair of edges `(i, j)` that meet though not neighbours (`O(k²)`).
fn first_crossing(poly: &[DVec2]) -> Option<(usize, usize)> {
    let k = poly.len();
    for i in 0..k {
        let (p, q) = (poly[i], poly[(i + 1) % k]);
        for j in i + 1..k {
            let neighbours = j == i + 1 || (i == 0 && j == k - 1);
            if neighbours {
                // Neighbours share one vertex; they must not fold back onto each other.
                let (r, s) = (poly[j], poly[(j + 1) % k]);
                let (shared, other_a, other_b) = if j == i + 1 { (q, p, s) } else { (p, q, r) };
                if orient(shared, other_a, other_b) == 0.0
                    && (other_a - shared).dot(other_b - shared) > 0.0
                {
                    return Some((i, j));
                }
                continue;
            }
            let (r, s) = (poly[j], poly[(j + 1) % k]);
            if segments_meet(p, q, r, s) {
                return Some((i, j));
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(z: f64) -> Vec<DVec3> {
        vec![
            DVec3::new(0.0, 0.0, z),
            DVec3::new(0.0, 1.0, z),
            DVec3::new(1.0, 1.0, z),
            DVec3::new(1.0, 0.0, z),
        ]
    }

    #[test]
    fn facing_and_back_facing() {
        let p = PolygonLight::new(square(1.0), 1.0, DVec3::Z).unwrap();
        assert!(p.faces_origin() && p.exact_irradiance() > 0.0);
        assert!((p.normal() + DVec3::Z).length() < 1e-15);
        let mut v = square(1.0);
        v.reverse();
        let back = PolygonLight::new(v, 1.0, DVec3::Z).unwrap();
        assert_eq!(back.exact_irradiance(), 0.0);
        assert_eq!(back.radiance(DVec3::new(0.5, 0.5, 1.0).normalize()), 0.0);
        assert_eq!(p.radiance(DVec3::new(0.5, 0.5, 1.0).normalize()), 1.0);
        assert!((p.area() - 1.0).abs() < 1e-15);
    }

    /// Every polygon of at most [`KERNEL_MAX_VERTICES`] vertices has a kernel whose ray test
    /// and integrand are the bits of `intersect` and `integrand` (decision, distance,
    /// `cos_light`) at a grid of directions over the whole sphere and at each vertex's and
    /// edge midpoint's direction (the inside test's boundary), for a square, a triangle, a
    /// concave heptagon, an octagon straddling the horizon, a square `10⁻⁷` of its distance,
    /// one seen at 89.99° from the normal and a back-facing one. The same comparison, at the
    /// directions to 64² points of the polygon's plane around it, rejects the kernel of one
    /// vertex fewer (an off-by-one count), and so it does for the walk of the real edges.
    #[test]
    fn kernel_is_the_scalar_ray_test() {
        let z = DVec3::Z;
        let square_facing = |c: DVec3, m: DVec3, half: f64| {
            let f = Frame::from_z(m);
            let v = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
                .map(|(x, y)| c + half * (x * f.x + y * f.y))
                .to_vec();
            PolygonLight::new(v, 1.5, z).unwrap()
        };
        let regular = |k: usize, c: DVec3, r: f64| {
            let f = Frame::from_z(-c.normalize());
            let v = (0..k)
                .map(|i| {
                    let (s, co) = (std::f64::consts::TAU * i as f64 / k as f64).sin_cos();
                    c + r * (co * f.x + s * f.y)
                })
                .collect();
            PolygonLight::new(v, 1.0, z).unwrap()
        };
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
        let e = 0.01f64.to_radians();
        let g = 89.99f64.to_radians();
        let mut back = square(1.0);
        back.reverse();
        let polygons = [
            PolygonLight::new(square(2.0), 1.0, z).unwrap(),
            PolygonLight::new(
                vec![
                    DVec3::new(-1.0, -1.0, 2.0),
                    DVec3::new(1.0, -1.0, 2.0),
                    DVec3::new(0.0, 1.0, 2.5),
                ],
                1.0,
                DVec3::new(0.1, 0.2, 1.0).normalize(),
            )
            .unwrap(),
            PolygonLight::new(heptagon, 1.0, z).unwrap(),
            regular(8, DVec3::new(0.3, -0.2, 0.4), 1.0),
            square_facing(z, -z, 0.5e-7),
            square_facing(
                2.0 * DVec3::new(e.cos(), 0.0, e.sin()),
                DVec3::new(-1.0, 0.0, 0.0),
                0.25,
            ),
            square_facing(2.0 * z, DVec3::new(0.0, g.sin(), -g.cos()), 0.5),
            PolygonLight::new(back, 1.0, z).unwrap(),
        ];
        let (nz, nphi) = (181, 360);
        let grid = (0..nz * nphi).map(|i| {
            let cz = 1.0 - 2.0 * ((i / nphi) as f64 + 0.5) / nz as f64;
            let phi = std::f64::consts::TAU * ((i % nphi) as f64 + 0.5) / nphi as f64;
            let sz = (1.0 - cz * cz).sqrt();
            DVec3::new(sz * phi.cos(), sz * phi.sin(), cz)
        });
        fn mismatches<K: LightKernel>(p: &PolygonLight, k: &K, dirs: &[DVec3]) -> usize {
            dirs.iter()
                .filter(|&&w| {
                    let h = k.hit(w);
                    let same = match p.intersect(w) {
                        Some(s) => {
                            h.hit
                                && h.distance.to_bits() == s.distance.to_bits()
                                && h.cos_light.to_bits() == s.cos_light.to_bits()
                        }
                        None => !h.hit,
                    };
                    !same
                        || k.integrand(w).to_bits()
                            != crate::case::LightCase::integrand(p, w).to_bits()
                })
                .count()
        }
        for p in &polygons {
            let Some(Kernel::Polygon(k)) = p.kernel() else {
                panic!("{p:?} has a kernel");
            };
            let v = p.vertices();
            // The polygon's own directions: toward its centroid, its vertices and the
            // midpoints of its edges, and the grid.
            let mut dirs: Vec<DVec3> = vec![(v.iter().sum::<DVec3>() / v.len() as f64).normalize()];
            for i in 0..v.len() {
                let j = (i + 1) % v.len();
                dirs.push(v[i].normalize());
                dirs.push((0.5 * (v[i] + v[j])).normalize());
            }
            dirs.extend(grid.clone());
            assert_eq!(mismatches(p, &k, &dirs), 0, "{p:?}");
            assert_eq!(mismatches(p, &k.real_edges(), &dirs), 0, "{p:?} real edges");
            assert!(
                dirs.iter().any(|&w| p.intersect(w).is_some()),
                "{p:?} is met"
            );
            // Mutant: the kernel of one vertex fewer (its padding starts one early).
            let fewer = p.kernel_of_vertices(v.len() - 1);
            // Directions to a 64² grid over the polygon's bounding box in its plane,
            // widened by half on each side.
            let lo = p.local.iter().fold(DVec2::INFINITY, |m, q| m.min(*q));
            let hi = p.local.iter().fold(DVec2::NEG_INFINITY, |m, q| m.max(*q));
            let near: Vec<DVec3> = (0..64 * 64)
                .map(|i| {
                    let t = DVec2::new((i % 64) as f64, (i / 64) as f64) / 63.0 * 2.0 - 0.5;
                    let q = lo + t * (hi - lo);
                    (v[0] + q.x * p.frame.x + q.y * p.frame.y).normalize()
                })
                .collect();
            let off = mismatches(p, &fewer, &near);
            assert!(off > 10, "{p:?} one vertex fewer: {off}");
            let off = mismatches(p, &fewer.real_edges(), &near);
            assert!(off > 10, "{p:?} one vertex fewer, real edges: {off}");
        }
        // Polygons of more vertices walk their edges: a regular 9-gon and a 40-gon, their
        // walk the bits of `intersect` (the same definition), and the walk that drops the
        // last edge rejected at the directions to a 64² grid around each.
        for k in [9, 40] {
            let p = regular(k, DVec3::new(0.1, -0.2, 2.0), 1.0);
            let Some(Kernel::Edges(e)) = p.kernel() else {
                panic!("{k} vertices walk their edges");
            };
            let v = p.vertices();
            let mut dirs: Vec<DVec3> = v.iter().map(|w| w.normalize()).collect();
            dirs.extend(grid.clone());
            assert_eq!(mismatches(&p, &e, &dirs), 0, "{k}");
            let lo = p.local.iter().fold(DVec2::INFINITY, |m, q| m.min(*q));
            let hi = p.local.iter().fold(DVec2::NEG_INFINITY, |m, q| m.max(*q));
            let near: Vec<DVec3> = (0..64 * 64)
                .map(|i| {
                    let t = DVec2::new((i % 64) as f64, (i / 64) as f64) / 63.0 * 2.0 - 0.5;
                    let q = lo + t * (hi - lo);
                    (v[0] + q.x * p.frame.x + q.y * p.frame.y).normalize()
                })
                .collect();
            let off = mismatches(&p, &p.edges_walking(k - 1), &near);
            assert!(off > 10, "{k} last edge dropped: {off}");
        }
    }

    #[test]
    fn errors() {
        let n = DVec3::Z;
        assert!(PolygonLight::new(square(1.0)[..2].to_vec(), 1.0, n).is_err());
        let collinear = vec![
            DVec3::Z,
            DVec3::new(1.0, 0.0, 1.0),
            DVec3::new(2.0, 0.0, 1.0),
        ];
        assert!(PolygonLight::new(collinear, 1.0, n).is_err());
        let mut bent = square(1.0);
        bent[2].z += 1e-6;
        assert!(PolygonLight::new(bent, 1.0, n).is_err());
        let bowtie = vec![
            DVec3::new(0.0, 0.0, 1.0),
            DVec3::new(2.0, 0.0, 1.0),
            DVec3::new(2.0, 2.0, 1.0),
            DVec3::new(1.0, -1.0, 1.0),
            DVec3::new(0.0, 2.0, 1.0),
        ];
        let e = PolygonLight::new(bowtie, 1.0, n).unwrap_err();
        assert!(e.to_string().contains("simple"));
        let mut dup = square(1.0);
        dup[1] = dup[0];
        assert!(PolygonLight::new(dup, 1.0, n).is_err());
        let mut nan = square(1.0);
        nan[1].x = f64::NAN;
        assert!(PolygonLight::new(nan, 1.0, n).is_err());
        assert!(PolygonLight::new(square(1.0), -1.0, n).is_err());
        assert!(PolygonLight::new(square(1.0), 1.0, DVec3::ZERO).is_err());
    }
}
