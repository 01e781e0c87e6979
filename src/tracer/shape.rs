//! Shapes — sphere, disk, rectangle (parallelogram), triangle — and robust ray intersection.
//!
//! Every intersection routine returns the hit point re-projected onto the surface and a
//! bound on its error ([`crate::tracer::ray::P_ERROR_REL`]), so that rays spawned with
//! [`crate::tracer::ray::offset_ray_origin`] never hit their own surface again.

use super::ray::{P_ERROR_REL, Ray};
use crate::error::{ParamError, direction, finite_vec3, positive};
use crate::math::{FOUR_PI, PI, difference_of_products, safe_sqrt};
use glam::DVec3;

/// A ray–surface intersection.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hit {
    /// Ray parameter of the hit.
    pub t: f64,
    /// Hit point, on the surface.
    pub p: DVec3,
    /// Unit geometric normal, oriented as the shape is (outward for spheres, along
    /// `edge_u × edge_v` for rectangles, flipped by `reverse_orientation`).
    pub n: DVec3,
    /// Absolute error bound of `p`, per component.
    pub p_error: DVec3,
}

/// A geometric shape: sphere, disk, parallelogram or triangle, with robust intersection.
///
/// # Mapping
///
/// Spheres are intersected by the stable quadratic with the Hearn–Baker discriminant (Haines
/// et al. 2019); planar shapes by the plane parameter and an inside test, computed only for
/// rays that cross the plane in `(0, t_max)`. Hit points are re-projected onto the surface
/// and carry an error bound for [`crate::tracer::ray::offset_ray_origin`] (pbrt-v4 §6.8).
///
/// # Example
///
/// ```
/// use glam::DVec3;
/// use mclab::tracer::ray::Ray;
/// use mclab::tracer::shape::Shape;
/// let r = Shape::rectangle(DVec3::ZERO, DVec3::X, DVec3::Y, false).unwrap();
/// let h = r.intersect(&Ray::new(DVec3::new(0.1, 0.2, 2.0), -DVec3::Z), f64::INFINITY).unwrap();
/// assert_eq!((h.t, h.n), (2.0, DVec3::Z));
/// assert!(Shape::disk(DVec3::ZERO, DVec3::ZERO, 1.0, false).is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shape {
    /// Sphere; `sign` is `+1` for outward normals, `−1` when orientation is reversed.
    Sphere {
        /// Center.
        center: DVec3,
        /// Radius.
        radius: f64,
        /// `±1`: the orientation of the normal.
        sign: f64,
    },
    /// Disk of `radius` about `center` in the plane with unit normal `n`.
    Disk {
        /// Center.
        center: DVec3,
        /// Unit normal.
        n: DVec3,
        /// Radius.
        radius: f64,
    },
    /// Parallelogram `center + a·edge_u + b·edge_v`, `a, b ∈ [−½, ½]`.
    Rectangle {
        /// Center.
        center: DVec3,
        /// First edge.
        edge_u: DVec3,
        /// Second edge.
        edge_v: DVec3,
        /// Unit normal (`normalize(edge_u × edge_v)`, or its opposite when reversed).
        n: DVec3,
        /// Dual basis vectors: `a = (p − center)·dual_u`, `b = (p − center)·dual_v`.
        dual_u: DVec3,
        /// See `dual_u`.
        dual_v: DVec3,
    },
    /// Triangle `p0 p1 p2`, normal `normalize((p1 − p0) × (p2 − p0))` (or its opposite).
    Triangle {
        /// Vertices.
        p: [DVec3; 3],
        /// Unit normal.
        n: DVec3,
        /// Unit normal of the winding `p0 p1 p2` (for the inside test).
        n_winding: DVec3,
    },
}

fn vec_str(v: DVec3) -> String {
    format!("{},{},{}", v.x, v.y, v.z)
}

impl Shape {
    /// A sphere; `reverse_orientation` makes its normal point inward.
    pub fn sphere(
        center: DVec3,
        radius: f64,
        reverse_orientation: bool,
    ) -> Result<Shape, ParamError> {
        Ok(Shape::Sphere {
            center: finite_vec3("center", center)?,
            radius: positive("radius", radius)?,
            sign: if reverse_orientation { -1.0 } else { 1.0 },
        })
    }

    /// A disk facing `normal` (the opposite with `reverse_orientation`).
    pub fn disk(
        center: DVec3,
        normal: DVec3,
        radius: f64,
        reverse_orientation: bool,
    ) -> Result<Shape, ParamError> {
        let n = direction("normal", normal)?;
        Ok(Shape::Disk {
            center: finite_vec3("center", center)?,
            n: if reverse_orientation { -n } else { n },
            radius: positive("radius", radius)?,
        })
    }

    /// A parallelogram with normal `normalize(edge_u × edge_v)` (the opposite with
    /// `reverse_orientation`); the edges must be finite and not parallel.
    pub fn rectangle(
        center: DVec3,
        edge_u: DVec3,
        edge_v: DVec3,
        reverse_orientation: bool,
    ) -> Result<Shape, ParamError> {
        let center = finite_vec3("center", center)?;
        let edge_u = finite_vec3("edge_u", edge_u)?;
        let edge_v = finite_vec3("edge_v", edge_v)?;
        let c = edge_u.cross(edge_v);
        let n = direction("edge_v", c).map_err(|_| {
            ParamError::new(
                "edge_v",
                "non-zero and not parallel to edge_u",
                vec_str(edge_v),
            )
        })?;
        // Dual basis: dual_u·edge_u = 1, dual_u·edge_v = 0, and likewise for dual_v.
        let c2 = c.length_squared();
        let dual_u = edge_v.cross(c) / c2;
        let dual_v = c.cross(edge_u) / c2;
        if !(dual_u.is_finite() && dual_v.is_finite()) {
            return Err(ParamError::new(
                "edge_u",
                "a well-conditioned pair of edges",
                vec_str(edge_u),
            ));
        }
        Ok(Shape::Rectangle {
            center,
            edge_u,
            edge_v,
            n: if reverse_orientation { -n } else { n },
            dual_u,
            dual_v,
        })
    }

    /// A triangle with normal `normalize((p1 − p0) × (p2 − p0))` (the opposite with
    /// `reverse_orientation`); the vertices must not be collinear.
    pub fn triangle(p: [DVec3; 3], reverse_orientation: bool) -> Result<Shape, ParamError> {
        for v in p {
            finite_vec3("vertices", v)?;
        }
        let c = (p[1] - p[0]).cross(p[2] - p[0]);
        let n = direction("vertices", c)
            .map_err(|_| ParamError::new("vertices", "three non-collinear points", vec_str(c)))?;
        Ok(Shape::Triangle {
            p,
            n: if reverse_orientation { -n } else { n },
            n_winding: n,
        })
    }

    /// Surface area.
    pub fn area(&self) -> f64 {
        match *self {
            Shape::Sphere { radius, .. } => FOUR_PI * radius * radius,
            Shape::Disk { radius, .. } => PI * radius * radius,
            Shape::Rectangle { edge_u, edge_v, .. } => edge_u.cross(edge_v).length(),
            Shape::Triangle { p, .. } => 0.5 * (p[1] - p[0]).cross(p[2] - p[0]).length(),
        }
    }

    /// A point of reference for error bounds and bounding (center or first vertex).
    pub fn reference_point(&self) -> DVec3 {
        match *self {
            Shape::Sphere { center, .. }
            | Shape::Disk { center, .. }
            | Shape::Rectangle { center, .. } => center,
            Shape::Triangle { p, .. } => p[0],
        }
    }

    /// Center and radius of a sphere bounding the shape.
    pub fn bounding_sphere(&self) -> (DVec3, f64) {
        match *self {
            Shape::Sphere { center, radius, .. } | Shape::Disk { center, radius, .. } => {
                (center, radius)
            }
            Shape::Rectangle {
                center,
                edge_u,
                edge_v,
                ..
            } => (
                center,
                0.5 * ((edge_u + edge_v).length().max((edge_u - edge_v).length())),
            ),
            Shape::Triangle { p, .. } => {
                let c = (p[0] + p[1] + p[2]) / 3.0;
                (c, p.iter().map(|v| (*v - c).length()).fold(0.0, f64::max))
            }
        }
    }

    /// The plane of a planar shape (disk, parallelogram, triangle): a point on it and its
    /// unit normal; `None` for spheres.
    pub fn plane(&self) -> Option<(DVec3, DVec3)> {
        match *self {
            Shape::Sphere { .. } => None,
            Shape::Disk { center, n, .. } | Shape::Rectangle { center, n, .. } => Some((center, n)),
            Shape::Triangle { p, n, .. } => Some((p[0], n)),
        }
    }

    /// The unit normal at surface point `p` (for spheres, the radial direction times `sign`).
    #[inline]
    pub fn normal_at(&self, p: DVec3) -> DVec3 {
        match *self {
            Shape::Sphere { center, sign, .. } => (p - center).normalize() * sign,
            Shape::Disk { n, .. } | Shape::Rectangle { n, .. } | Shape::Triangle { n, .. } => n,
        }
    }

    /// The error bound of a surface point `p` of this shape (see [`P_ERROR_REL`]).
    #[inline]
    pub fn p_error(&self, p: DVec3) -> DVec3 {
        let c = self.reference_point();
        let m = p.abs().max_element().max(c.abs().max_element());
        let extent = match *self {
            Shape::Sphere { radius, .. } | Shape::Disk { radius, .. } => radius,
            _ => 0.0,
        };
        DVec3::splat(P_ERROR_REL * (m + extent))
    }

    /// The nearest intersection with `0 < t < t_max`, if any.
    #[inline]
    pub fn intersect(&self, ray: &Ray, t_max: f64) -> Option<Hit> {
        let t = self.intersect_t(ray, t_max)?;
        Some(self.hit_at(ray, t))
    }

    /// The hit record of `ray` at parameter `t`, where [`Shape::intersect_t`] found it.
    ///
    /// The point is re-projected onto the surface; its error bound is [`Shape::p_error`]'s,
    /// computed in each shape's own branch.
    #[inline]
    pub fn hit_at(&self, ray: &Ray, t: f64) -> Hit {
        let p = ray.at(t);
        // p moved onto the plane through c with unit normal n.
        let planar = |c: DVec3, n: DVec3, extent: f64| {
            let (p, e) = planar_hit_point(p, c, n, c.abs().max_element(), extent);
            Hit {
                t,
                p,
                n,
                p_error: DVec3::splat(e),
            }
        };
        match *self {
            Shape::Sphere {
                center,
                radius,
                sign,
            } => {
                // Re-project onto the sphere (pbrt-v4 §6.2.2 refinement).
                let r = p - center;
                let len = r.length();
                let dir = if len > 0.0 { r / len } else { DVec3::Z };
                let p = center + dir * radius;
                Hit {
                    t,
                    p,
                    n: dir * sign,
                    p_error: self.p_error(p),
                }
            }
            Shape::Disk { center, n, radius } => planar(center, n, radius),
            Shape::Rectangle { center, n, .. } => planar(center, n, 0.0),
            Shape::Triangle { p: v, n, .. } => planar(v[0], n, 0.0),
        }
    }

    /// The ray parameter of the nearest intersection with `0 < t < t_max`, if any.
    #[inline(always)]
    pub fn intersect_t(&self, ray: &Ray, t_max: f64) -> Option<f64> {
        match *self {
            Shape::Sphere { center, radius, .. } => sphere_t(ray, center, radius, t_max),
            Shape::Disk { center, n, radius } => {
                let t = plane_t(ray, center, n, t_max)?;
                inside_disk(ray.at(t) - center, n, radius).then_some(t)
            }
            Shape::Rectangle {
                center,
                n,
                dual_u,
                dual_v,
                ..
            } => {
                let t = plane_t(ray, center, n, t_max)?;
                inside_parallelogram(ray.at(t) - center, dual_u, dual_v).then_some(t)
            }
            Shape::Triangle {
                p: v, n_winding, ..
            } => {
                let t = plane_t(ray, v[0], n_winding, t_max)?;
                let p = ray.at(t);
                let e0 = (v[1] - v[0]).cross(p - v[0]).dot(n_winding);
                let e1 = (v[2] - v[1]).cross(p - v[1]).dot(n_winding);
                let e2 = (v[0] - v[2]).cross(p - v[2]).dot(n_winding);
                (e0 >= 0.0 && e1 >= 0.0 && e2 >= 0.0).then_some(t)
            }
        }
    }
}

/// The nearest parameter in `(0, t_max)` where `ray` meets the sphere (`center`, `radius`).
///
/// Out of line: it is the one shape test with calls (`difference_of_products`), which would
/// otherwise make every shape loop spill its registers.
#[inline(never)]
fn sphere_t(ray: &Ray, center: DVec3, radius: f64, t_max: f64) -> Option<f64> {
    // Hearn–Baker form of the discriminant (Haines, Günther, Akenine-Möller 2019,
    // "Precision improvements for ray/sphere intersection", Ray Tracing Gems ch. 7):
    // r² − |f − (f·d)d|² with f = o − c, d unit; roots by the stable quadratic.
    let f = ray.o - center;
    let b = f.dot(ray.d);
    let l = f - ray.d * b;
    let disc = difference_of_products(radius, radius, l.length(), l.length());
    if disc < 0.0 {
        return None;
    }
    let c = difference_of_products(f.length(), f.length(), radius, radius);
    let q = -b - safe_sqrt(disc).copysign(b);
    let (mut t0, mut t1) = if q != 0.0 { (c / q, q) } else { (0.0, 0.0) };
    if t0 > t1 {
        std::mem::swap(&mut t0, &mut t1);
    }
    if t0 > 0.0 && t0 < t_max {
        Some(t0)
    } else if t1 > 0.0 && t1 < t_max {
        Some(t1)
    } else {
        None
    }
}

/// The parameter where `ray` meets the plane through `c` with normal `n`, if in `(0, t_max)`.
#[inline(always)]
fn plane_t(ray: &Ray, c: DVec3, n: DVec3, t_max: f64) -> Option<f64> {
    let (num, denom) = plane_terms(ray.o, ray.d, c, n);
    // Rejected before dividing (most shadow-ray tests end here).
    if plane_rejects(num, denom, t_max) {
        return None;
    }
    let t = num / denom;
    (t > 0.0 && t < t_max).then_some(t)
}

/// The ray `o + t·d` and the plane through `c` with normal `n`: `(num, denom)` with the
/// crossing at `t = num/denom`, `num = (c − o)·n`, `denom = d·n`.
#[inline(always)]
pub(crate) fn plane_terms(o: DVec3, d: DVec3, c: DVec3, n: DVec3) -> (f64, f64) {
    ((c - o).dot(n), d.dot(n))
}

/// Whether the crossing `t = num/denom` of [`plane_terms`] is provably outside `(0, t_max)`
/// without dividing: the ray is parallel (`denom = 0`), the signs differ (`t ≤ 0`), or
/// `|num| ≥ t_max·|denom|` (`t ≥ t_max`). By selects, for the wavefront's kernels and
/// [`Shape::intersect_t`] alike.
#[inline(always)]
pub(crate) fn plane_rejects(num: f64, denom: f64, t_max: f64) -> bool {
    (denom == 0.0) | ((num > 0.0) != (denom > 0.0)) | (num.abs() >= t_max * denom.abs())
}

/// Whether the point `p` (relative to the center) of a parallelogram's plane lies in it:
/// its coordinates in the dual basis of the edges within `[−½, ½]`.
#[inline(always)]
pub(crate) fn inside_parallelogram(p: DVec3, dual_u: DVec3, dual_v: DVec3) -> bool {
    let (a, b) = (p.dot(dual_u), p.dot(dual_v));
    (a.abs() <= 0.5) & (b.abs() <= 0.5)
}

/// Whether the point `p` (relative to the center) of a disk's plane (unit normal `n`) lies
/// in the disk of `radius`: `|p|² − (p·n)² ≤ r²` (the in-plane part, robust to `p` a little
/// off the plane).
#[inline(always)]
pub(crate) fn inside_disk(p: DVec3, n: DVec3, radius: f64) -> bool {
    let r2 = p.length_squared() - crate::math::sqr(p.dot(n));
    r2 <= radius * radius
}

/// A planar hit: the point `p` re-projected onto the plane through `c` (unit normal `n`,
/// `c_max = |c|∞`) and its error bound `P_ERROR_REL·(max(|p|∞, |c|∞) + extent)` per
/// component ([`Shape::p_error`]; `extent` is a disk's radius, else `0`).
#[inline(always)]
pub(crate) fn planar_hit_point(
    p: DVec3,
    c: DVec3,
    n: DVec3,
    c_max: f64,
    extent: f64,
) -> (DVec3, f64) {
    let p = p - n * (p - c).dot(n);
    let m = p.abs().max_element();
    // `max` by a select: the same value for these non-negative, non-NaN numbers.
    let m = if m > c_max { m } else { c_max };
    (p, P_ERROR_REL * (m + extent))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Frame;
    use crate::points::stream::{batch_rng, uniform};
    use crate::tracer::ray::offset_ray_origin;

    const SEED: u64 = 0x5eed_5a9e;

    fn shapes(scale: f64, offset: DVec3) -> Vec<Shape> {
        vec![
            Shape::sphere(offset, 1.3 * scale, false).unwrap(),
            Shape::sphere(offset, 1.3 * scale, true).unwrap(),
            Shape::disk(offset, DVec3::new(0.2, -0.5, 1.0), 0.7 * scale, false).unwrap(),
            Shape::rectangle(
                offset,
                DVec3::new(2.0, 0.1, 0.3) * scale,
                DVec3::new(-0.2, 1.5, 0.4) * scale,
                false,
            )
            .unwrap(),
            Shape::triangle(
                [
                    offset,
                    offset + DVec3::new(1.0, 0.2, 0.0) * scale,
                    offset + DVec3::new(0.1, 1.0, 0.7) * scale,
                ],
                true,
            )
            .unwrap(),
        ]
    }

    fn random_dir(rng: &mut rand_xoshiro::Xoshiro256PlusPlus) -> DVec3 {
        let z = 1.0 - 2.0 * uniform(rng);
        let r = safe_sqrt(1.0 - z * z);
        let phi = crate::math::TWO_PI * uniform(rng);
        DVec3::new(r * phi.cos(), r * phi.sin(), z)
    }

    /// Rays from random points hitting each shape, re-spawned in random directions from the
    /// offset origin, never hit the same surface at the same point again — at scales from
    /// 1e-3 to 1e4 and at positions far from the origin. Grazing outgoing directions
    /// (within 1e-4 rad of the surface) are included.
    #[test]
    fn spawned_rays_never_rehit_their_surface() {
        let mut rng = batch_rng(SEED, 0);
        let mut hits = 0;
        for (scale, off) in [
            (1.0, DVec3::ZERO),
            (1e-3, DVec3::new(0.3, 0.1, -0.2)),
            (1e4, DVec3::new(1e4, -3e4, 2e4)),
            (1.0, DVec3::new(1e3, 1e3, -1e3)),
        ] {
            for shape in shapes(scale, off) {
                for i in 0..4000 {
                    let (c, rad) = shape.bounding_sphere();
                    let o = c + random_dir(&mut rng) * rad * 3.0;
                    let target = c + random_dir(&mut rng) * rad * 0.5;
                    let ray = Ray::new(o, (target - o).normalize());
                    let Some(h) = shape.intersect(&ray, f64::INFINITY) else {
                        continue;
                    };
                    hits += 1;
                    let w = if i % 4 == 0 {
                        // Grazing: 1e-4 rad above or below the tangent plane.
                        let f = Frame::from_z(h.n);
                        let s = if i % 8 == 0 { 1.0 } else { -1.0 };
                        f.from_local(DVec3::new(1.0, 0.0, s * 1e-4).normalize())
                    } else {
                        random_dir(&mut rng)
                    };
                    let po = offset_ray_origin(h.p, h.p_error, h.n, w);
                    let r2 = Ray::new(po, w);
                    if let Some(h2) = shape.intersect(&r2, f64::INFINITY) {
                        // Only a genuine second intersection is allowed (spheres, far side).
                        assert!(
                            h2.t > 1e-6 * scale,
                            "self-hit on {shape:?}: t = {} at scale {scale}",
                            h2.t
                        );
                    }
                }
            }
        }
        assert!(hits > 20_000, "too few hits to be a test: {hits}");
    }

    #[test]
    fn sphere_hits_are_exact_where_known() {
        let s = Shape::sphere(DVec3::new(0.0, 0.0, 5.0), 1.0, false).unwrap();
        let h = s
            .intersect(&Ray::new(DVec3::ZERO, DVec3::Z), f64::INFINITY)
            .unwrap();
        assert_eq!(h.t, 4.0);
        assert_eq!(h.n, -DVec3::Z);
        // From inside: the far side.
        let h = s
            .intersect(
                &Ray::new(DVec3::new(0.0, 0.0, 5.0), DVec3::Z),
                f64::INFINITY,
            )
            .unwrap();
        assert_eq!(h.t, 1.0);
        // A tiny sphere far away (1e-7 of its distance) is still hit, finitely.
        let s = Shape::sphere(DVec3::new(0.0, 0.0, 1e3), 1e-4, false).unwrap();
        let h = s
            .intersect(&Ray::new(DVec3::ZERO, DVec3::Z), f64::INFINITY)
            .unwrap();
        assert!((h.t - (1e3 - 1e-4)).abs() < 1e-12 * 1e3);
    }

    #[test]
    fn planar_shapes_inside_tests() {
        let r = Shape::rectangle(DVec3::ZERO, DVec3::X * 2.0, DVec3::Y, false).unwrap();
        let down = |x: f64, y: f64| Ray::new(DVec3::new(x, y, 1.0), -DVec3::Z);
        assert!(r.intersect(&down(0.99, 0.49), 10.0).is_some());
        assert!(r.intersect(&down(1.01, 0.0), 10.0).is_none());
        assert!(r.intersect(&down(0.0, 0.51), 10.0).is_none());
        assert!(
            r.intersect(&down(0.0, 0.0), 0.5).is_none(),
            "t_max respected"
        );
        assert_eq!(r.area(), 2.0);
        let d = Shape::disk(DVec3::ZERO, DVec3::Z, 0.5, false).unwrap();
        assert!(d.intersect(&down(0.35, 0.35), 10.0).is_some());
        assert!(d.intersect(&down(0.36, 0.36), 10.0).is_none());
        let t = Shape::triangle([DVec3::ZERO, DVec3::X, DVec3::Y], false).unwrap();
        assert!(t.intersect(&down(0.4, 0.4), 10.0).is_some());
        assert!(t.intersect(&down(0.6, 0.6), 10.0).is_none());
        assert_eq!(t.intersect(&down(0.2, 0.2), 10.0).unwrap().n, DVec3::Z);
        assert_eq!(t.area(), 0.5);
    }

    #[test]
    fn constructors_reject_degenerate_input() {
        assert!(Shape::sphere(DVec3::ZERO, 0.0, false).is_err());
        assert!(Shape::sphere(DVec3::new(f64::NAN, 0.0, 0.0), 1.0, false).is_err());
        assert!(Shape::disk(DVec3::ZERO, DVec3::ZERO, 1.0, false).is_err());
        assert!(Shape::rectangle(DVec3::ZERO, DVec3::X, DVec3::X * 2.0, false).is_err());
        assert!(Shape::triangle([DVec3::ZERO, DVec3::X, DVec3::X * 2.0], false).is_err());
    }
}
