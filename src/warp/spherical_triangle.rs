//! Directions uniform in solid angle over the spherical triangle a planar triangle subtends.

use super::{Measure, Sampled, Warp};
use crate::error::{ParamError, finite_vec3};
use crate::math::{ONE_MINUS_EPSILON, PI, safe_sqrt};
use glam::{DVec2, DVec3};

/// How far outside a great-circle plane (as a dot product with its unit normal) a direction
/// still counts as inside: a few rounding errors, so that vertices and edges (`u = 0`) are in.
pub(crate) const INSIDE_TOLERANCE: f64 = 8.0 * f64::EPSILON;

/// The least `2π − Ω` a [`SphericalTriangle`] accepts: a triangle that covers all of a
/// hemisphere but less than this is refused.
///
/// Arvo's map[^arvo] puts the sub-triangle `A B Ĉ` of area `u.x·Ω` on arc `AC`. When the
/// reference point lies just off the plane of a triangle that surrounds its foot, every
/// vertex is nearly antipodal to a point of the opposite arc, and nearly all of `Ω` is
/// gained as `Ĉ` passes within the grazing offset of `−B`: `Ĉ` must then be found to that
/// offset, and `Ĉ`'s rounding (`ε/sin α`, with `α → π`) exceeds it. At an offset of `10⁻⁹`
/// of the triangle's size (`2π − Ω = 10⁻⁸`) 58 % of the samples fall below `z = 0.1`,
/// where the density puts 10 %; at offsets of `10⁻⁸` and above (`2π − Ω ≥ 10⁻⁷`) the
/// samples follow the density. `10⁻⁶` keeps a margin. Grazing *slivers* (the foot outside
/// the triangle, `Ω` small, an angle near `π`) are not affected: their sub-areas are spread
/// along `AC`, and they sample correctly at offsets of `10⁻⁹`.
///
/// [^arvo]: Arvo 1995, "Stratified sampling of spherical triangles", SIGGRAPH '95.
pub const MIN_TWO_PI_MINUS_OMEGA: f64 = 1e-6;

/// `w` if `inside(w)`, else `w` moved towards the interior direction `centre` by the
/// smallest fraction `10⁻¹⁵, 10⁻¹⁴, …, 1` that passes `inside`: keeps a sample that
/// rounding put a hair outside the support as close as possible to where it belongs.
pub(crate) fn pull_inside(w: DVec3, centre: DVec3, inside: impl Fn(DVec3) -> bool) -> DVec3 {
    if w.is_finite() && inside(w) {
        return w;
    }
    let w = if w.is_finite() { w } else { centre };
    let mut lambda = 1e-15;
    while lambda < 1.0 {
        let v = (w + lambda * (centre - w)).normalize();
        if v.is_finite() && inside(v) {
            return v;
        }
        lambda *= 10.0;
    }
    centre
}

/// The signed solid angle of the triangle with vertex `pa` (relative to the viewpoint) and
/// edges `ab = b − a`, `ac = c − a`, by Van Oosterom & Strackee 1983[^vos]:
/// `tan(Ω/2) = [a b c] / (|a||b||c| + (a·b)|c| + (b·c)|a| + (c·a)|b|)`.
///
/// The triple product is taken as `a·(ab × ac)`, from the edges as given, so a small
/// triangle far away keeps its relative accuracy (`a·(b × c)` from the vertex vectors would
/// lose `d/s` digits to cancellation).
///
/// [^vos]: Van Oosterom, Strackee 1983, "The solid angle of a plane triangle", IEEE Trans.
///   Biomed. Eng. BME-30(2).
pub(crate) fn signed_solid_angle(pa: DVec3, ab: DVec3, ac: DVec3) -> f64 {
    let pb = pa + ab;
    let pc = pa + ac;
    let (la, lb, lc) = (pa.length(), pb.length(), pc.length());
    let det = pa.dot(ab.cross(ac));
    let den = la * lb * lc + pa.dot(pb) * lc + pb.dot(pc) * la + pc.dot(pa) * lb;
    2.0 * det.atan2(den)
}

/// The angle between unit vectors `u` and `v`, accurate near `0` and `π`.
#[inline]
pub(crate) fn angle_between(u: DVec3, v: DVec3) -> f64 {
    if u.dot(v) < 0.0 {
        PI - 2.0 * ((u + v).length() / 2.0).clamp(-1.0, 1.0).asin()
    } else {
        2.0 * ((v - u).length() / 2.0).clamp(-1.0, 1.0).asin()
    }
}

/// Directions uniform in solid angle over the spherical triangle that triangle `abc`
/// subtends from `reference`.
///
/// # Density
/// `p(w) = 1/Ω` (solid angle) for `w` inside the spherical triangle (on the inner side of
/// its three great-circle planes, up to a few rounding errors), `0` elsewhere. `Ω` is
/// computed by Van Oosterom & Strackee's formula[^vos] from the edge vectors, to a few
/// ulps relative even for triangles `10⁻⁷` of their distance across.
///
/// # Mapping
/// Arvo's area-preserving map[^arvo]: `u.x` fixes the area `u.x·Ω` of the sub-triangle
/// `A B Ĉ` and so the point `Ĉ` on arc `AC`; `u.y` places `w` on arc `BĈ` with
/// `1 − cos θ = u.y (1 − B·Ĉ)`. `u = (·, 0)` is vertex `B`, `u = (0, ·)` is on arc `AB`.
/// The vertices are reordered `(a, c, b)` at construction when `(a, b, c)` is clockwise
/// seen from `reference`, so `A, B, C` is always counter-clockwise. One-minus-cosines are
/// taken as `|Ĉ − B|²/2`, tangents from the edge vectors.
///
/// *Accuracy.* Arvo's expression for `q = cos|AĈ|` cancels catastrophically for small
/// triangles (`1 − q` and `Â = u.x·Ω` are `O(s²)` for angular size `s`; with `α + β + γ − π`
/// for `Ω` as well, about `10⁻¹⁶/s²` of the triangle's size survives). Here `Ω` comes from
/// Van Oosterom & Strackee, `1 − q` from the half-angle form in the code, one-minus-cosines
/// from chords (`1 − B·Ĉ = |Ĉ − B|²/2`) and tangents from edge vectors, so only the chord
/// `|B − A|` of unit vectors is left inexact: errors grow as `ε/s`. Measured round-trip
/// error `max|u − invert(sample(u))|` (`tests::accuracy_against_size`, 41² points,
/// `u.y ≥ 0.05`): `1.7·10⁻¹⁵` at `s = 10⁻¹`, `2.2·10⁻¹³` at `10⁻³`, `1.7·10⁻¹¹` at `10⁻⁵`,
/// `1.8·10⁻⁹` at `10⁻⁷`. A sample that rounding would put outside the triangle (beyond
/// the inside test's few-ulp tolerance) is moved towards the centroid direction by the
/// smallest power-of-ten fraction that brings it inside, so output is always finite, unit
/// (to a few ulps) and inside.
///
/// # Inverse
/// As pbrt-v4 §6.5.4 (InvertSphericalTriangleSample)[^pbrt]: `Ĉ` is where the great circle
/// through `B` and `w` meets arc `AC`; `u.x` is the area of `A B Ĉ` over `Ω`,
/// `u.y = |w − B|²/|Ĉ − B|²`. Ill-conditioned near `u.y = 0` (every `u.x` maps to `B`).
///
/// # Example
/// ```
/// use glam::{DVec2, DVec3};
/// use mclab::warp::{Warp, spherical_triangle::SphericalTriangle};
/// let octant = SphericalTriangle::new(DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z).unwrap();
/// assert!((octant.solid_angle() - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
/// let s = octant.sample(DVec2::new(0.3, 0.6));
/// assert!(s.x.min_element() >= 0.0 && (s.pdf - 2.0 / std::f64::consts::PI).abs() < 1e-15);
/// let u = octant.invert(s.x).unwrap();
/// assert!((u - DVec2::new(0.3, 0.6)).abs().max_element() < 1e-12);
/// ```
///
/// [^arvo]: Arvo 1995, "Stratified sampling of spherical triangles", SIGGRAPH '95.
/// [^vos]: Van Oosterom, Strackee 1983, "The solid angle of a plane triangle", IEEE Trans.
///   Biomed. Eng. BME-30(2).
/// [^pbrt]: Pharr, Jakob, Humphreys 2023, *Physically Based Rendering*, 4th ed., §6.5.4.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SphericalTriangle {
    /// Unit directions to the vertices, counter-clockwise.
    a: DVec3,
    b: DVec3,
    c: DVec3,
    /// Unit inward normals of the great circles `AB`, `BC`, `CA`.
    n_ab: DVec3,
    n_bc: DVec3,
    n_ca: DVec3,
    /// Unit tangent at `A` towards `C`.
    t_ac: DVec3,
    /// The angle at `A`, `cos |AB|` and `1 − cos |AB| = |B − A|²/2`.
    alpha: f64,
    /// `sin α` and `cos α` of the angle at `A`.
    sin_alpha: f64,
    cos_alpha: f64,
    /// `Ω/(4π)`: `u.x` times this is the sampled area's half-angle `Â/2` in turns.
    half_area_turns: f64,
    cos_c: f64,
    one_minus_cos_c: f64,
    /// `sin α·(1 − cos c)`, the constant factor of two of Arvo's terms.
    sin_alpha_omcc: f64,
    solid_angle: f64,
    /// `1/Ω`.
    density: f64,
    /// The centroid direction, a safe interior point.
    centroid: DVec3,
}

impl SphericalTriangle {
    /// The spherical triangle that `a, b, c` subtend from `reference`; the triangle must be
    /// non-degenerate (edges not collinear to relative `10⁻¹²`), `reference` off its
    /// plane (distance `> 10⁻¹²` of the distance to `a`), and the triangle leave at least
    /// [`MIN_TWO_PI_MINUS_OMEGA`] of the hemisphere uncovered.
    pub fn new(reference: DVec3, a: DVec3, b: DVec3, c: DVec3) -> Result<Self, ParamError> {
        let reference = finite_vec3("reference", reference)?;
        let (a, b, c) = (
            finite_vec3("a", a)?,
            finite_vec3("b", b)?,
            finite_vec3("c", c)?,
        );
        let (pa, mut ab, mut ac) = (a - reference, b - a, c - a);
        let n = ab.cross(ac);
        if !n.is_finite() || n.length() <= 1e-12 * ab.length() * ac.length() {
            return Err(ParamError::new(
                "a, b, c",
                "a non-degenerate triangle (not collinear)",
                format!(
                    "{};{};{}",
                    crate::error::fmt_vec3(a),
                    crate::error::fmt_vec3(b),
                    crate::error::fmt_vec3(c)
                ),
            ));
        }
        let det = pa.dot(n);
        if det.is_nan() || det.abs() <= 1e-12 * pa.length() * n.length() {
            return Err(ParamError::new(
                "reference",
                "off the triangle's plane",
                crate::error::fmt_vec3(reference),
            ));
        }
        if det < 0.0 {
            std::mem::swap(&mut ab, &mut ac);
        }
        let solid_angle = signed_solid_angle(pa, ab, ac);
        if 2.0 * PI - solid_angle < MIN_TWO_PI_MINUS_OMEGA {
            return Err(ParamError::new(
                "a, b, c",
                "a triangle that leaves at least 1e-6 sr of the hemisphere uncovered \
                 (Arvo's map cannot resolve a triangle around the reference point's foot \
                 grazed by less than about 1e-7 of its size)",
                format!("2π − Ω = {:e}", 2.0 * PI - solid_angle),
            ));
        }
        let (pb, pc) = (pa + ab, pa + ac);
        let bc = ac - ab;
        let (ua, ub, uc) = (pa.normalize(), pb.normalize(), pc.normalize());
        let n_ab = pa.cross(ab).normalize();
        let n_bc = pb.cross(bc).normalize();
        let n_ca = (-pc.cross(ac)).normalize();
        let alpha = angle_between(n_ab, -n_ca);
        let t_ac = (ac - ac.dot(ua) * ua).normalize();
        let cos_c = ua.dot(ub);
        let one_minus_cos_c = 0.5 * (ub - ua).length_squared();
        let centroid = (ua + ub + uc).normalize();
        let t = Self {
            a: ua,
            b: ub,
            c: uc,
            n_ab,
            n_bc,
            n_ca,
            t_ac,
            alpha,
            sin_alpha: alpha.sin(),
            cos_alpha: alpha.cos(),
            half_area_turns: solid_angle / (4.0 * PI),
            cos_c,
            one_minus_cos_c,
            sin_alpha_omcc: alpha.sin() * one_minus_cos_c,
            solid_angle,
            density: 1.0 / solid_angle,
            centroid,
        };
        if !solid_angle.is_finite()
            || solid_angle <= 0.0
            || !(1.0 / solid_angle).is_finite()
            || ![n_ab, n_bc, n_ca, t_ac, centroid]
                .iter()
                .all(|v| v.is_finite())
            || !t.inside(centroid)
        {
            return Err(ParamError::new(
                "a, b, c",
                "a triangle of positive solid angle from reference",
                solid_angle,
            ));
        }
        Ok(t)
    }

    /// The solid angle `Ω` (sr).
    pub fn solid_angle(&self) -> f64 {
        self.solid_angle
    }

    /// The unit vertex directions `(A, B, C)`, counter-clockwise (see the mapping).
    pub fn vertices(&self) -> (DVec3, DVec3, DVec3) {
        (self.a, self.b, self.c)
    }

    #[inline]
    fn inside(&self, w: DVec3) -> bool {
        w.dot(self.n_ab) >= -INSIDE_TOLERANCE
            && w.dot(self.n_bc) >= -INSIDE_TOLERANCE
            && w.dot(self.n_ca) >= -INSIDE_TOLERANCE
    }

    /// `w` on arc `BĈ` with `1 − cos θ = u1 (1 − B·Ĉ)`, `1 − B·Ĉ = |Ĉ − B|²/2`.
    ///
    /// `w = cos θ·B + sin θ·e/|e|`, with `e = Ĉ − (Ĉ·B) B` the part of `Ĉ` orthogonal to
    /// `B`. One square root gives the factor `sin θ/|e|`: with `L = |Ĉ − B|²` and
    /// `S = |Ĉ + B|²` (`L + S = 4` for unit vectors), `|e|² = L·S/4` (`|e| = sin∠(B, Ĉ)`
    /// and `|Ĉ ∓ B| = 2 sin`, `2 cos` of half that angle), `sin²θ = (1 − cos θ)(1 + cos θ)
    /// = u1·L·(4 − u1·L)/4` and `4 − u1·L = S + (1 − u1)·L`, so
    /// `sin θ/|e| = √(u1·(S + (1 − u1)·L)/S)`, every term positive: no cancellation
    /// whether `Ĉ` is near `B` (small triangles, `L → 0`) or near `−B` (triangles around
    /// the reference point's foot, `S → 0`). For the same reason `e` is taken as
    /// `v − (v·B) B` from the shorter of `v = Ĉ − B` and `v = Ĉ + B` (both give `e`).
    /// `w` is not normalised again: `B` is unit and `Ĉ` unit to rounding, so `|w| = 1` to a
    /// few ulps, and a normalisation would change only that radial rounding.
    #[inline]
    fn on_arc_from_b(&self, c_hat: DVec3, u1: f64) -> DVec3 {
        let b = self.b;
        let (d, s) = (c_hat - b, c_hat + b);
        let (l, big_s) = (d.length_squared(), s.length_squared());
        if !(l > 0.0 && big_s > 0.0) {
            // Ĉ = ±B (or not finite): no arc to follow.
            return b;
        }
        let one_minus_z = u1 * 0.5 * l;
        let ratio = (u1 * (big_s + (1.0 - u1) * l)) / big_s;
        let v = if l <= big_s { d } else { s };
        let e = v - v.dot(b) * b;
        (1.0 - one_minus_z) * b + ratio.sqrt() * e
    }
}

impl Warp for SphericalTriangle {
    type U = DVec2;
    type X = DVec3;
    const MEASURE: Measure = Measure::SolidAngle;

    fn sample(&self, u: DVec2) -> Sampled<DVec3> {
        debug_assert!(u.x >= 0.0 && u.x < 1.0 && u.y >= 0.0 && u.y < 1.0);
        // Arvo 1995: the point Ĉ on arc AC that cuts off area Â = u.x·Ω, with
        // cos|AĈ| = q = ((v t − u s) cos α − v)/((v s + u t) sin α), s + i t = e^(i(Â − α)),
        // u = t − cos α, v = s + sin α cos c. Rewritten with half-angle identities as
        // 1 − q = (v (1 − cos Â) + u sin Â)/((1 − cos Â + sin α sin(α − Â)(1 − cos c)) sin α),
        // u = 2 sin(Â/2) sin(α − Â/2), v = 2 sin(Â/2) cos(α − Â/2) − sin α (1 − cos c),
        // so that no step cancels when the triangle is small.
        // Every angle from the one pair (sin, cos) of Â/2 by the angle-sum identities:
        // sin Â = 2 sin(Â/2) cos(Â/2), 1 − cos Â = 2 sin²(Â/2),
        // sin(α − Â/2) = sin α cos(Â/2) − cos α sin(Â/2),
        // cos(α − Â/2) = cos α cos(Â/2) + sin α sin(Â/2),
        // sin(α − Â) = sin(α − Â/2) cos(Â/2) − cos(α − Â/2) sin(Â/2).
        // `Â/2 = 2π·t` with `t = u.x·Ω/(4π) ∈ [0, ½)`, and `sin_cos_2pi` is accurate
        // relative to the sine itself near 0, so small triangles keep their digits.
        let (sh, ch) = crate::math::sin_cos_2pi(u.x * self.half_area_turns);
        let (sin_a, cos_a) = (self.sin_alpha, self.cos_alpha);
        let omc_area = 2.0 * sh * sh;
        let sin_area = 2.0 * sh * ch;
        let s_half = sin_a * ch - cos_a * sh;
        let c_half = cos_a * ch + sin_a * sh;
        let sin_alpha_minus_area = s_half * ch - c_half * sh;
        let uu = 2.0 * sh * s_half;
        let v = 2.0 * sh * c_half - self.sin_alpha_omcc;
        // Two plain products: `v` and `uu` carry a rounding each already, so a fused sum
        // (a libm call without a target FMA unit) would not make `num` more accurate.
        let num = v * omc_area + uu * sin_area;
        let den = (omc_area + sin_alpha_minus_area * self.sin_alpha_omcc) * sin_a;
        let delta = num / den;
        let delta = if delta.is_finite() {
            delta.clamp(0.0, 2.0)
        } else {
            0.0
        };
        let q = 1.0 - delta;
        let sin_b = safe_sqrt(delta * (2.0 - delta));
        // Unit to rounding without a normalisation: `A ⊥ t_AC`, both unit, and
        // `q² + sin_b² = 1`. What `on_arc_from_b` takes from `Ĉ` is its direction and its
        // distances to `±B`, which a radial error of a few ulps changes only relatively.
        let c_hat = q * self.a + sin_b * self.t_ac;
        let w = self.on_arc_from_b(c_hat, u.y);
        let x = pull_inside(w, self.centroid, |v| self.inside(v));
        Sampled {
            x,
            pdf: self.density,
        }
    }

    fn pdf(&self, w: DVec3) -> f64 {
        if self.inside(w) { self.density } else { 0.0 }
    }

    fn invert(&self, w: DVec3) -> Option<DVec2> {
        if !self.inside(w) {
            return None;
        }
        let bw = self.b.cross(w - self.b);
        if bw.length().is_nan() || bw.length() <= 0.0 {
            return Some(DVec2::ZERO);
        }
        let mut c_hat = bw.cross(self.n_ca).normalize();
        if c_hat.dot(self.a + self.c) < 0.0 {
            c_hat = -c_hat;
        }
        if !c_hat.is_finite() {
            return Some(DVec2::ZERO);
        }
        // Area of A B Ĉ (Van Oosterom & Strackee on unit vectors); [A B Ĉ] = (Ĉ·n_ab) sin c,
        // with the accurate unit normal rather than A × B (which would cancel).
        let sin_c = safe_sqrt(self.one_minus_cos_c * (2.0 - self.one_minus_cos_c));
        let det = c_hat.dot(self.n_ab) * sin_c;
        let den = 1.0 + self.cos_c + self.b.dot(c_hat) + c_hat.dot(self.a);
        let sub = 2.0 * det.abs().atan2(den);
        let u0 = sub / self.solid_angle;
        let u1 = (w - self.b).length_squared() / (c_hat - self.b).length_squared();
        let u = DVec2::new(u0, u1);
        Some(if u.is_finite() {
            u.clamp(DVec2::ZERO, DVec2::splat(ONE_MINUS_EPSILON))
        } else {
            DVec2::ZERO
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{Frame, NeumaierSum, TWO_PI, spherical_direction};
    use std::f64::consts::FRAC_PI_2;

    fn grid(n: usize) -> impl Iterator<Item = DVec2> {
        (0..=n).flat_map(move |i| {
            (0..=n).map(move |j| {
                DVec2::new(i as f64 / n as f64, j as f64 / n as f64)
                    .min(DVec2::splat(ONE_MINUS_EPSILON))
            })
        })
    }

    #[test]
    fn known_solid_angles() {
        let octant = SphericalTriangle::new(DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z).unwrap();
        assert!((octant.solid_angle() - FRAC_PI_2).abs() <= 1e-15 * FRAC_PI_2);
        // Clockwise order gives the same triangle.
        let cw = SphericalTriangle::new(DVec3::ZERO, DVec3::X, DVec3::Z, DVec3::Y).unwrap();
        assert!((cw.solid_angle() - FRAC_PI_2).abs() <= 1e-15 * FRAC_PI_2);
        // Half a cube face seen from the cube's centre: (4π/6)/2.
        let half = SphericalTriangle::new(
            DVec3::ZERO,
            DVec3::new(1.0, 1.0, 1.0),
            DVec3::new(-1.0, 1.0, 1.0),
            DVec3::new(-1.0, -1.0, 1.0),
        )
        .unwrap();
        assert!((half.solid_angle() - PI / 3.0).abs() <= 1e-12 * PI / 3.0);
        // Small triangles: Ω = A cos θ / d² (1 + O(s²)) about the centroid, s = 1e-7.
        for (d, tilt) in [(1.0, 0.0f64), (1e3, 0.7), (1e-3, 1.3)] {
            let s = 1e-7 * d;
            let f = Frame::from_z(DVec3::new(tilt.sin(), 0.0, tilt.cos()));
            let centre = DVec3::new(0.1, -0.2, 1.0).normalize() * d;
            let a = centre + f.from_local(DVec3::new(-s, -s, 0.0));
            let b = centre + f.from_local(DVec3::new(s, -0.5 * s, 0.0));
            let c = centre + f.from_local(DVec3::new(0.2 * s, s, 0.0));
            let t = SphericalTriangle::new(DVec3::ZERO, a, b, c).unwrap();
            let g = (a + b + c) / 3.0;
            // The rounded vertices' own plane: Ω ≈ |n·g|/(2|g|³), n = (b − a) × (c − a).
            let expected = (b - a).cross(c - a).dot(g).abs() / (2.0 * g.length().powi(3));
            let rel = (t.solid_angle() - expected).abs() / expected;
            assert!(rel <= 1e-12, "d={d}: rel {rel:e}");
        }
    }

    #[test]
    fn degenerate_triangles_are_errors() {
        let e = SphericalTriangle::new(DVec3::ZERO, DVec3::X, 2.0 * DVec3::X, 3.0 * DVec3::X);
        assert!(e.is_err());
        let e = SphericalTriangle::new(
            DVec3::new(0.5, 0.5, 0.0),
            DVec3::X,
            DVec3::Y,
            DVec3::new(1.0, 1.0, 0.0),
        )
        .unwrap_err();
        assert_eq!(e.name, "reference");
        assert!(SphericalTriangle::new(DVec3::NAN, DVec3::X, DVec3::Y, DVec3::Z).is_err());
        assert!(SphericalTriangle::new(DVec3::ZERO, DVec3::X, DVec3::X, DVec3::Z).is_err());
    }

    #[test]
    fn fixed_points() {
        let t = SphericalTriangle::new(DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z).unwrap();
        // u.y = 0 is vertex B; u = (0, ·) is on arc AB; u.x → 1 reaches arc BC.
        assert!((t.sample(DVec2::new(0.5, 0.0)).x - DVec3::Y).length() < 1e-15);
        // On arc BA with 1 − cos θ = ½ from B = +y: w = (√3/2, ½, 0).
        let ab = t.sample(DVec2::new(0.0, 0.5)).x;
        assert!((ab - DVec3::new(0.75f64.sqrt(), 0.5, 0.0)).length() < 1e-15);
        let top = t.sample(DVec2::splat(ONE_MINUS_EPSILON)).x;
        assert!((top - DVec3::Z).length() < 1e-7);
        let bc = t.sample(DVec2::new(ONE_MINUS_EPSILON, 0.5)).x;
        assert!(bc.x.abs() < 1e-14);
    }

    #[test]
    fn pdf_round_trip_and_area_preservation() {
        let t = SphericalTriangle::new(
            DVec3::new(0.1, 0.2, -0.3),
            DVec3::new(1.0, 0.2, 0.5),
            DVec3::new(-0.4, 1.1, 0.8),
            DVec3::new(0.3, -0.5, 2.0),
        )
        .unwrap();
        let pdf = 1.0 / t.solid_angle();
        let mut worst = 0.0f64;
        for u in grid(50) {
            let s = t.sample(u);
            assert!((s.x.length() - 1.0).abs() < 1e-12);
            assert_eq!(s.pdf, t.pdf(s.x));
            assert!((s.pdf - pdf).abs() <= 1e-15 * pdf);
            // Round trip away from the degenerate corner u.y = 0.
            if u.y >= 0.02 {
                let back = t.invert(s.x).unwrap();
                worst = worst.max((back - u).abs().max_element());
            }
        }
        assert!(worst <= 1e-9, "round trip {worst:e}");
        // The map preserves area: |∂w/∂u.x × ∂w/∂u.y| = Ω, by central differences.
        let h = 1e-5;
        for u in grid(8).filter(|u| u.min_element() > 0.05 && u.max_element() < 0.95) {
            let dx = (t.sample(u + DVec2::X * h).x - t.sample(u - DVec2::X * h).x) / (2.0 * h);
            let dy = (t.sample(u + DVec2::Y * h).x - t.sample(u - DVec2::Y * h).x) / (2.0 * h);
            let jac = dx.cross(dy).length();
            assert!(
                (jac - t.solid_angle()).abs() <= 1e-6 * t.solid_angle(),
                "u={u}"
            );
        }
    }

    #[test]
    fn pdf_integrates_to_one() {
        // Midpoint quadrature in (φ, cos θ) over the cap about the centroid that holds the
        // triangle; the pdf is an indicator, so the error is the boundary cells' share,
        // ≈ perimeter·h/Ω ≲ 1e-3 at this resolution (chosen before the run).
        let t = SphericalTriangle::new(
            DVec3::ZERO,
            DVec3::new(1.0, 0.1, 1.0),
            DVec3::new(-0.3, 1.0, 1.2),
            DVec3::new(0.2, -0.6, 0.9),
        )
        .unwrap();
        let (a, b, c) = t.vertices();
        let g = (a + b + c).normalize();
        let f = Frame::from_z(g);
        let cos_max = a.dot(g).min(b.dot(g)).min(c.dot(g)) - 1e-3;
        let n = 1500;
        let mut sum = NeumaierSum::new();
        let dz = (1.0 - cos_max) / n as f64;
        let dphi = TWO_PI / n as f64;
        for i in 0..n {
            let z = cos_max + (i as f64 + 0.5) * dz;
            let st = safe_sqrt(1.0 - z * z);
            for j in 0..n {
                let w = f.from_local(spherical_direction(st, z, (j as f64 + 0.5) * dphi));
                sum.add(t.pdf(w) * dz * dphi);
            }
        }
        assert!((sum.value() - 1.0).abs() < 1e-3, "∫pdf = {}", sum.value());
    }

    /// Round-trip error (in `u`) and distance from the triangle's support, against size.
    #[test]
    fn accuracy_against_size() {
        let mut report = Vec::new();
        // Model: |Δu| ≤ 10⁴·ε/s (one-minus-cosines from unit-vector chords lose log₁₀(1/s)).
        for s in [1e-1, 1e-3, 1e-5, 1e-7] {
            let bound = 1e4 * f64::EPSILON / s;
            let centre = DVec3::new(0.2, 0.3, 1.0);
            let d = centre.length();
            let a = centre + d * s * DVec3::new(-1.0, -0.5, 0.1);
            let b = centre + d * s * DVec3::new(1.0, -0.3, 0.0);
            let c = centre + d * s * DVec3::new(0.1, 1.0, -0.2);
            let t = SphericalTriangle::new(DVec3::ZERO, a, b, c).unwrap();
            let mut worst = 0.0f64;
            for u in grid(40) {
                let w = t.sample(u);
                assert!(w.x.is_finite() && t.pdf(w.x) > 0.0, "s={s}: u={u} outside");
                // The pull towards the centroid is for rounding accidents, not for this grid.
                assert!(w.x != t.centroid, "s={s}: u={u} fell back to the centroid");
                assert!((w.x.length() - 1.0).abs() < 1e-12);
                if u.y >= 0.05 {
                    let back = t.invert(w.x).unwrap();
                    let e = (back - u).abs().max_element();
                    worst = worst.max(e);
                }
            }
            // Independent of the inverse: the map preserves area, |∂w/∂u.x × ∂w/∂u.y| = Ω
            // (central differences, step 1e-4: truncation ≈ 1e-8, rounding ≈ ε/(s·1e-4)).
            if s >= 1e-3 {
                let h = 1e-4;
                for u in grid(6).filter(|u| u.min_element() > 0.1 && u.max_element() < 0.9) {
                    let dx =
                        (t.sample(u + DVec2::X * h).x - t.sample(u - DVec2::X * h).x) / (2.0 * h);
                    let dy =
                        (t.sample(u + DVec2::Y * h).x - t.sample(u - DVec2::Y * h).x) / (2.0 * h);
                    let jac = dx.cross(dy).length();
                    let rel = (jac - t.solid_angle()).abs() / t.solid_angle();
                    assert!(rel <= 1e-5, "s={s} u={u}: Jacobian off by {rel:e}");
                }
            }
            report.push((s, worst));
            assert!(worst <= bound, "s={s}: round trip {worst:e} > {bound:e}");
        }
        println!("size, worst round-trip |Δu|: {report:?}");
    }

    /// Near the antipode of `B` (triangles around the reference point's foot put `Ĉ` there)
    /// the point on arc `BĈ` keeps its distance to `−B`: `|w + B|² = S + (1 − u.y)·L`
    /// (`4 − u.y·L` for unit vectors) to `10⁻⁷` relative, for `Ĉ` `10⁻⁶` from `−B`. The
    /// planted two-square-root form `sin θ = √((1 − z)(2 − (1 − z)))`, `e/|e|`, loses
    /// `2 − (1 − z) ≈ S/2` to cancellation and is rejected by the same bound.
    #[test]
    fn arc_from_b_keeps_its_digits_near_the_antipode() {
        let t = SphericalTriangle::new(
            DVec3::ZERO,
            DVec3::new(1.0, 0.0, 1e-6),
            DVec3::new(0.0, 1.0, 1e-6),
            DVec3::new(-1.0, -1.0, 1e-6),
        )
        .unwrap();
        let b = t.b;
        let two_roots = |c: DVec3, u1: f64| {
            let d = c - b;
            let one_minus_z = u1 * 0.5 * d.length_squared();
            let sin_theta = safe_sqrt(one_minus_z * (2.0 - one_minus_z));
            let e = d - d.dot(b) * b;
            ((1.0 - one_minus_z) * b + (sin_theta / e.length()) * e).normalize()
        };
        let f = Frame::from_z(b);
        let bound = 1e-7;
        let (mut worst, mut worst_planted) = (0.0f64, 0.0f64);
        for phi in [0.0f64, 1.0, 2.5, 4.0] {
            let c = (-b + 1e-6 * (phi.cos() * f.x + phi.sin() * f.y)).normalize();
            let (l, s) = ((c - b).length_squared(), (c + b).length_squared());
            for u1 in [
                ONE_MINUS_EPSILON,
                1.0 - 1e-12,
                1.0 - 1e-10,
                0.999_999,
                0.99,
                0.5,
            ] {
                let expected = s + (1.0 - u1) * l;
                let rel = |w: DVec3| ((w + b).length_squared() - expected).abs() / expected;
                worst = worst.max(rel(t.on_arc_from_b(c, u1)));
                worst_planted = worst_planted.max(rel(two_roots(c, u1)));
            }
        }
        assert!(worst <= bound, "{worst:e}");
        assert!(worst_planted > bound, "planted {worst_planted:e}");
    }

    #[test]
    fn grazing_triangle_stays_inside() {
        // The triangle's plane seen at 89.99° from its normal, at distance 10.
        let g = 89.99f64.to_radians();
        let reference = DVec3::new(0.0, -g.sin() * 10.0, g.cos() * 10.0);
        let t = SphericalTriangle::new(
            reference,
            DVec3::new(-1.0, -1.0, 0.0),
            DVec3::new(1.0, -1.0, 0.0),
            DVec3::new(0.0, 1.0, 0.0),
        )
        .unwrap();
        // Ω = ∫ z/r³ dA over the planar triangle, by midpoint quadrature on
        // p = a + σ(b − a) + στ(c − b), dA = σ|(b − a) × (c − b)| dσ dτ (error O(h²) ≈ 1e-6).
        let (a, b, c) = (
            DVec3::new(-1.0, -1.0, 0.0),
            DVec3::new(1.0, -1.0, 0.0),
            DVec3::new(0.0, 1.0, 0.0),
        );
        let jac = (b - a).cross(c - b).length();
        let n = 400;
        let mut quad = NeumaierSum::new();
        for i in 0..n {
            for j in 0..n {
                let (sg, ta) = ((i as f64 + 0.5) / n as f64, (j as f64 + 0.5) / n as f64);
                let r = a + sg * (b - a) + sg * ta * (c - b) - reference;
                quad.add(-r.z / r.length().powi(3) * sg * jac / (n * n) as f64);
            }
        }
        let rel = (t.solid_angle() - quad.value()).abs() / quad.value();
        assert!(
            rel < 1e-4,
            "Ω {} vs quadrature {} ({rel:e})",
            t.solid_angle(),
            quad.value()
        );
        for u in grid(30) {
            let s = t.sample(u);
            assert!(s.x.is_finite() && (s.x.length() - 1.0).abs() < 1e-12);
            assert!(t.pdf(s.x) > 0.0 && s.x != t.centroid, "u={u}");
            assert!(t.invert(s.x).is_some_and(|v| v.is_finite()));
        }
    }

    /// A triangle around the foot of the reference point, grazed by `10⁻⁹`, is refused
    /// (Arvo's map cannot resolve it); at `10⁻⁷` it is accepted. A grazing sliver (foot
    /// outside, an angle within `10⁻⁹` of `π` at the first vertex) is accepted: it samples
    /// correctly.
    #[test]
    fn hemisphere_covering_triangles_are_refused_slivers_are_not() {
        let at = |e: f64| {
            SphericalTriangle::new(
                DVec3::ZERO,
                DVec3::new(1.0, 0.0, e),
                DVec3::new(0.0, 1.0, e),
                DVec3::new(-1.0, -1.0, e),
            )
        };
        let e = at(1e-9).unwrap_err();
        assert!(e.to_string().contains("1e-6 sr"), "{e}");
        assert!(at(1e-7).is_ok());
        let sliver = SphericalTriangle::new(
            DVec3::ZERO,
            DVec3::new(0.5, 0.8660254, 1e-9),
            DVec3::new(-0.5, 0.8660254, 1e-9),
            DVec3::new(1.0, 0.0, 1e-9),
        )
        .unwrap();
        for u in grid(8) {
            let s = sliver.sample(u);
            assert!(sliver.pdf(s.x) > 0.0, "u={u}");
        }
    }
}
