//! Uniform points on a triangle in 3D.

use crate::error::{ParamError, finite_vec3};
use crate::math::{ONE_MINUS_EPSILON, difference_of_products};
use crate::warp::{Measure, Sampled, Warp};
use glam::{DVec2, DVec3};

/// `a × b` with each component as one [`difference_of_products`] (one rounding each).
#[inline]
pub(crate) fn cross_exact(a: DVec3, b: DVec3) -> DVec3 {
    DVec3::new(
        difference_of_products(a.y, b.z, a.z, b.y),
        difference_of_products(a.z, b.x, a.x, b.z),
        difference_of_products(a.x, b.y, a.y, b.x),
    )
}

/// The smallest `|e1 × e2| / (|e1| |e2|)` (sine of the smallest angle at the first vertex)
/// a triangle or parallelogram may have before it counts as degenerate.
pub const MIN_SINE: f64 = 1e-12;

/// Checks two edges span a plane: finite, non-zero, not (nearly) parallel. Returns
/// `e1 × e2`.
pub(crate) fn spanning_cross(name: &str, e1: DVec3, e2: DVec3) -> Result<DVec3, ParamError> {
    let c = cross_exact(e1, e2);
    let (l1, l2, lc) = (e1.length(), e2.length(), c.length());
    if lc.is_finite() && l1.is_finite() && l2.is_finite() && lc > MIN_SINE * l1 * l2 && lc > 0.0 {
        Ok(c)
    } else {
        Err(ParamError::new(
            name,
            format!("non-degenerate (edges not parallel: |e1×e2| > {MIN_SINE}·|e1|·|e2|, finite)"),
            format!(
                "edges {} and {}",
                crate::error::fmt_vec3(e1),
                crate::error::fmt_vec3(e2)
            ),
        ))
    }
}

/// The barycentric tolerance of a triangle (or parallelogram) of smallest height `height`
/// whose points reach `far`: the plane-distance `tolerance` over the height, but at most
/// `10⁻⁸ + ε·far/height` (a part in 10⁸ plus the rounding of barycentric coordinates
/// computed from points of size `far`). A tolerance that is a fixed fraction of the longest
/// edge would be the whole width of a sliver and double its support; the cap binds only for
/// triangles more than about ten times longer than high, and keeps the density claimed
/// outside any surface [`super::resolvable`] accepts below `10⁻⁶` of its mass.
pub(crate) fn bary_tolerance(tolerance: f64, height: f64, far: f64) -> f64 {
    (tolerance / height).min(1e-8 + f64::EPSILON * far / height)
}

/// Uniform points on the triangle `(p0, p1, p2)`.
///
/// # Density
///
/// `pdf(p) = 1/A` in area on the triangle, `A = |(p1 − p0) × (p2 − p0)|/2`; `0` off it:
/// farther than `δ = 1e-9·(longest edge) + 16ε·max|pᵢ|` from its plane, or outside its
/// barycentric range by more than that distance over its smallest height (at most
/// `10⁻⁸ + ε·max|pᵢ|/height`, [`bary_tolerance`]).
///
/// # Mapping
///
/// The square-root map (Turk 1990[^turk]): `s = √u.x`, barycentrics `b0 = 1 − s`, `b1 = s·u.y`,
/// `b2 = s(1 − u.y)`, `p = p0 + b1 (p1 − p0) + b2 (p2 − p0)`. **Axis convention:** `u.x` is
/// the "radial" coordinate from `p0` (`u.x = 0` is `p0`, `u.x → 1` the opposite edge) and
/// `u.y` runs along the opposite edge from `p2` (`u.y = 0`) to `p1`.
///
/// # Inverse
///
/// From the barycentrics of `p`: `u.x = (b1 + b2)²`, `u.y = b1/(b1 + b2)` (`0` at `p0`, where
/// `u.y` is lost). Continuous away from `p0`.
///
/// # Example
///
/// ```
/// use mclab::warp::{Warp, triangle::UniformTriangle};
/// use glam::{DVec2, DVec3};
/// let t = UniformTriangle::new(DVec3::ZERO, DVec3::X, DVec3::Y).unwrap();
/// assert_eq!(t.area(), 0.5);
/// let s = t.sample(DVec2::new(0.25, 0.5)); // s = ½: halfway to the midpoint of p1p2
/// assert!((s.x - DVec3::new(0.25, 0.25, 0.0)).length() < 1e-15);
/// assert_eq!(s.pdf, 2.0);
/// ```
///
/// [^turk]: Turk 1990, "Generating random points in triangles", *Graphics Gems*, 24–28.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UniformTriangle {
    p: [DVec3; 3],
    e1: DVec3,
    e2: DVec3,
    /// `e1 × e2` (length `2A`).
    cross: DVec3,
    /// `1/|e1 × e2|²`.
    inv_cross2: f64,
    normal: DVec3,
    area: f64,
    pdf: f64,
    /// Plane-distance tolerance.
    tolerance: f64,
    /// Barycentric tolerance (the distance tolerance over the smallest height).
    bary_tolerance: f64,
}

impl UniformTriangle {
    /// The triangle with finite vertices `p0, p1, p2` (counter-clockwise about
    /// [`UniformTriangle::normal`]); collinear or coincident vertices are an error.
    pub fn new(p0: DVec3, p1: DVec3, p2: DVec3) -> Result<Self, ParamError> {
        let p0 = finite_vec3("p0", p0)?;
        let p1 = finite_vec3("p1", p1)?;
        let p2 = finite_vec3("p2", p2)?;
        let (e1, e2) = (p1 - p0, p2 - p0);
        let cross = spanning_cross("vertices", e1, e2)?;
        let len = cross.length();
        let area = 0.5 * len;
        let pdf = 1.0 / area;
        let inv_cross2 = 1.0 / (len * len);
        if !(pdf.is_finite() && inv_cross2.is_finite() && inv_cross2 > 0.0) {
            return Err(ParamError::new(
                "vertices",
                "a triangle of finite, representable area",
                format!("area {}", crate::error::fmt_number(area)),
            ));
        }
        let longest = e1.length().max(e2.length()).max((p2 - p1).length());
        let far = p0.length().max(p1.length()).max(p2.length());
        // The smallest height, 2A over the longest edge.
        let height = len / longest;
        super::resolvable("vertices", height, far)?;
        // Relative to the triangle's size, plus the rounding of coordinates of size `far`.
        let tolerance = 1e-9 * longest + 16.0 * f64::EPSILON * far;
        Ok(Self {
            p: [p0, p1, p2],
            e1,
            e2,
            cross,
            inv_cross2,
            normal: cross / len,
            area,
            pdf,
            tolerance,
            bary_tolerance: bary_tolerance(tolerance, height, far),
        })
    }

    /// The area `A`.
    pub fn area(&self) -> f64 {
        self.area
    }

    /// The unit normal `(p1 − p0) × (p2 − p0) / 2A`.
    pub fn normal(&self) -> DVec3 {
        self.normal
    }

    /// The vertices `[p0, p1, p2]`.
    pub fn vertices(&self) -> [DVec3; 3] {
        self.p
    }

    /// `(b1, b2)` of `p`, if `p` is on the triangle.
    #[inline]
    fn barycentric(&self, p: DVec3) -> Option<(f64, f64)> {
        let d = p - self.p[0];
        if d.dot(self.normal).abs() > self.tolerance {
            return None;
        }
        let b1 = d.cross(self.e2).dot(self.cross) * self.inv_cross2;
        let b2 = self.e1.cross(d).dot(self.cross) * self.inv_cross2;
        let t = self.bary_tolerance;
        (b1 >= -t && b2 >= -t && b1 + b2 <= 1.0 + t).then_some((b1, b2))
    }
}

impl Warp for UniformTriangle {
    type U = DVec2;
    type X = DVec3;
    const MEASURE: Measure = Measure::Area;

    #[inline]
    fn sample(&self, u: DVec2) -> Sampled<DVec3> {
        debug_assert!((0.0..1.0).contains(&u.x) && (0.0..1.0).contains(&u.y));
        let s = u.x.sqrt();
        let b1 = s * u.y;
        let b2 = s * (1.0 - u.y);
        Sampled {
            x: self.p[0] + b1 * self.e1 + b2 * self.e2,
            pdf: self.pdf,
        }
    }

    #[inline]
    fn pdf(&self, p: DVec3) -> f64 {
        if self.barycentric(p).is_some() {
            self.pdf
        } else {
            0.0
        }
    }

    fn invert(&self, p: DVec3) -> Option<DVec2> {
        let (b1, b2) = self.barycentric(p)?;
        let (b1, b2) = (b1.max(0.0), b2.max(0.0));
        let s = b1 + b2;
        let uy = if s > 0.0 { b1 / s } else { 0.0 };
        Some(DVec2::new(
            (s * s).clamp(0.0, ONE_MINUS_EPSILON),
            uy.clamp(0.0, ONE_MINUS_EPSILON),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::NeumaierSum;
    use crate::points::stream::{batch_rng, uniform};

    const SEED: u64 = 0x5eed_7e1a;
    const E: f64 = ONE_MINUS_EPSILON;

    fn us(seed: u64, n: usize) -> Vec<DVec2> {
        let mut rng = batch_rng(seed, 0);
        let mut v: Vec<DVec2> = (0..n)
            .map(|_| DVec2::new(uniform(&mut rng), uniform(&mut rng)))
            .collect();
        v.extend([
            DVec2::ZERO,
            DVec2::new(0.5, 0.25),
            DVec2::new(E, E),
            DVec2::new(E, 0.0),
        ]);
        v
    }

    /// Mean and 4σ half-width (α ≈ 6.3e-5, two-sided normal) of the values.
    fn mean_band(xs: impl Iterator<Item = f64>) -> (f64, f64) {
        let (mut n, mut s1, mut s2) = (0.0, NeumaierSum::new(), NeumaierSum::new());
        for x in xs {
            n += 1.0;
            s1.add(x);
            s2.add(x * x);
        }
        let m = s1.value() / n;
        (m, 4.0 * ((s2.value() / n - m * m).max(0.0) / n).sqrt())
    }

    fn triangles() -> Vec<UniformTriangle> {
        vec![
            UniformTriangle::new(DVec3::ZERO, DVec3::X, DVec3::Y).unwrap(),
            UniformTriangle::new(
                DVec3::new(1.0, 2.0, 3.0),
                DVec3::new(-2.0, 0.5, 1.0),
                DVec3::new(0.3, -1.0, 4.0),
            )
            .unwrap(),
            UniformTriangle::new(
                DVec3::new(1e6, 1e6, 0.0),
                DVec3::new(1e6 + 1.0, 1e6, 0.0),
                DVec3::new(1e6, 1e6 + 1.0, 1.0),
            )
            .unwrap(),
            UniformTriangle::new(
                DVec3::ZERO,
                DVec3::new(1e-7, 0.0, 0.0),
                DVec3::new(0.0, 0.0, 1e-7),
            )
            .unwrap(),
        ]
    }

    #[test]
    fn fixed_points_pin_the_axis_convention() {
        let (p0, p1, p2) = (
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(3.0, 0.0, 0.0),
            DVec3::new(1.0, 4.0, 0.0),
        );
        let t = UniformTriangle::new(p0, p1, p2).unwrap();
        assert_eq!(t.sample(DVec2::ZERO).x, p0);
        // s = √½, b1 = s/4, b2 = 3s/4
        let s = 0.5f64.sqrt();
        let b = t.sample(DVec2::new(0.5, 0.25)).x;
        assert!((b - (p0 + 0.25 * s * (p1 - p0) + 0.75 * s * (p2 - p0))).length() < 1e-15);
        assert!((t.sample(DVec2::new(E, E)).x - p1).length() < 1e-15);
        assert!((t.sample(DVec2::new(E, 0.0)).x - p2).length() < 1e-15);
        assert_eq!(t.area(), 4.0);
        assert_eq!(t.normal(), DVec3::Z);
        assert_eq!(t.vertices(), [p0, p1, p2]);
    }

    #[test]
    fn constructor_errors() {
        let (a, b) = (DVec3::ZERO, DVec3::X);
        assert!(UniformTriangle::new(a, b, 2.0 * b).is_err()); // collinear
        assert!(UniformTriangle::new(a, a, b).is_err()); // coincident
        assert!(UniformTriangle::new(a, a, a).is_err());
        assert!(UniformTriangle::new(a, b, DVec3::new(0.5, 1e-14, 0.0)).is_err()); // sliver
        assert!(UniformTriangle::new(a, b, DVec3::new(f64::NAN, 1.0, 0.0)).is_err());
        assert!(
            UniformTriangle::new(a, DVec3::splat(1e300), DVec3::new(-1e300, 1e300, 0.0)).is_err()
        );
        let e = UniformTriangle::new(a, b, 2.0 * b).unwrap_err().to_string();
        assert!(
            e.starts_with("vertices: must be non-degenerate") && !e.contains('\n'),
            "{e}"
        );
    }

    /// Midpoint rule over the bounding parallelogram `p0 + s e1 + t e2`, `(s, t) ∈ [0,1]²`,
    /// with Jacobian `2A`: the diagonal `s + t = 1` cuts `n` of `n²` cells, so the error is
    /// below `1/n` of the mass; stated tolerance `1/n = 5e-4`.
    #[test]
    fn pdf_integrates_to_one() {
        for t in triangles() {
            let [p0, p1, p2] = t.vertices();
            let n = 2000;
            let h = 1.0 / n as f64;
            let mut sum = 0.0;
            for i in 0..n {
                for j in 0..n {
                    let (s, r) = ((i as f64 + 0.5) * h, (j as f64 + 0.5) * h);
                    sum += t.pdf(p0 + s * (p1 - p0) + r * (p2 - p0)) * 2.0 * t.area() * h * h;
                }
            }
            assert!((sum - 1.0).abs() < 1.0 / n as f64, "{sum}");
        }
    }

    /// `E[1/pdf] = A` (zero variance), `E[p/pdf] = A·centroid` in 4σ bands.
    #[test]
    fn unbiased_moments() {
        let u = us(SEED, 100_000);
        for t in triangles() {
            let [p0, p1, p2] = t.vertices();
            let centroid = (p0 + p1 + p2) / 3.0;
            for k in 0..3 {
                let (m, h) = mean_band(u.iter().map(|&u| {
                    let s = t.sample(u);
                    assert!((1.0 / s.pdf - t.area()).abs() <= 1e-15 * t.area());
                    (s.x - p0)[k] / s.pdf
                }));
                let exact = t.area() * (centroid - p0)[k];
                assert!(
                    (m - exact).abs() <= h + 1e-12 * t.area(),
                    "{k}: {m} vs {exact} ± {h}"
                );
            }
        }
    }

    #[test]
    fn sample_pdf_and_inverse_agree() {
        for t in triangles() {
            let [p0, ..] = t.vertices();
            for u in us(SEED + 1, 5000) {
                let s = t.sample(u);
                assert!(s.x.is_finite());
                assert_eq!(t.pdf(s.x), s.pdf, "{u}");
                let back = t.invert(s.x).unwrap();
                assert!((back.x - u.x).abs() < 1e-9, "{u} {back}");
                // u.y is lost at p0 and resolved to ~ε·|p0|/(√u.x · edge) near it.
                if u.x > 1e-6 {
                    let tol =
                        1e-9f64.max(1e3 * f64::EPSILON * (1.0 + p0.length() / t.area().sqrt()));
                    assert!((back.y - u.y).abs() < tol, "{u} {back}");
                }
            }
        }
    }

    #[test]
    fn pdf_is_zero_outside() {
        let t = UniformTriangle::new(DVec3::ZERO, DVec3::X, DVec3::Y).unwrap();
        assert_eq!(t.pdf(DVec3::new(0.6, 0.6, 0.0)), 0.0);
        assert_eq!(t.pdf(DVec3::new(-0.01, 0.5, 0.0)), 0.0);
        assert_eq!(t.pdf(DVec3::new(0.2, 0.2, 1e-6)), 0.0);
        assert!(t.pdf(DVec3::new(0.2, 0.2, 1e-12)) > 0.0);
        assert!(t.invert(DVec3::new(0.6, 0.6, 0.0)).is_none());
    }
}
