//! Directions uniform in solid angle over a rectangle seen from a point.

use super::spherical_triangle::{angle_between, pull_inside};
use super::{Measure, Sampled, Warp};
use crate::error::{ParamError, finite_vec3};
use crate::math::{ONE_MINUS_EPSILON, TWO_PI, safe_sqrt, sin_cos_2pi};
use glam::{DVec2, DVec3};

/// Directions uniform in solid angle over the rectangle `center ± edge_u/2 ± edge_v/2`
/// seen from `reference`.
///
/// # Density
/// `p(w) = 1/Ω` (solid angle) if the ray from `reference` along `w` hits the rectangle
/// (edges widened by a few rounding errors), `0` elsewhere. `Ω` is the sum of the two
/// triangles' solid angles by Van Oosterom & Strackee 1983[^vos] (their half-angles added
/// as the argument of one complex product, one `atan2`), accurate to a few ulps.
///
/// # Mapping
/// Ureña, Fajardo & King 2013[^urena]: in the rectangle's frame (`x` along `edge_u`, `y`
/// along `edge_v`, the reference at the origin, the plane at `z = z₀ < 0`), `u.x` fixes the
/// abscissa `x_u` such that the strip `[x₀, x_u] × [y₀, y₁]` holds solid angle `u.x·Ω`, and
/// `u.y` is linear in `h = y/√(x_u² + y² + z₀²)` along the chosen line. `u = (0, 0)` is the
/// corner `center − edge_u/2 − edge_v/2`, `u.x` runs along `edge_u`, `u.y` along `edge_v`.
/// The closed form for `x_u` (one square root and one division from Ureña et al.'s angle
/// `u.x·Ω + k`) loses about `log₁₀(1/s²)` digits for rectangles of angular size `s` (its
/// offset `k` is `O(1)` while `Ω = O(s²)`), so it is refined by Newton steps on the
/// strip's solid angle from two Van Oosterom–Strackee triangles, their residual against
/// the target taken as a tangent (no `atan2`), which stop when the step, or the next step
/// by Newton's quadratic convergence, is below rounding (one strip evaluation for a start
/// within about `10⁻⁸` of the rectangle's distance); results are clamped to the
/// rectangle. The direction is `(x_u/|p|, h, z₀/|p|)` for the point `p` of the line,
/// `1/|p|` one square root of a sum of positive terms (see `sample`), so no normalisation
/// follows and `u.y = 0` is the normalised edge point; a direction that rounding
/// puts a hair outside (edge-on views) is pulled towards the centre direction until the
/// ray test passes. Measured round trip `max|u − invert(sample(u))|`
/// (`tests::accuracy_against_size`, 41² points): `6.8·10⁻¹⁵` at `s = 10⁻¹`, `8.3·10⁻¹³`
/// at `10⁻³`, `8.2·10⁻¹¹` at `10⁻⁵`, `7.1·10⁻⁹` at `10⁻⁷`.
///
/// # Inverse
/// Intersect the ray with the plane, then `u.x = Ω([x₀, x_u] × [y₀, y₁])/Ω` (two triangles)
/// and `u.y = (h − h₀)/(h₁ − h₀)`.
///
/// # Example
/// ```
/// use glam::{DVec2, DVec3};
/// use mclab::warp::{Warp, spherical_rectangle::SphericalRectangle};
/// let r = SphericalRectangle::new(DVec3::ZERO, DVec3::new(0.0, 0.0, 1.0),
///                                 DVec3::new(2.0, 0.0, 0.0), DVec3::new(0.0, 2.0, 0.0)).unwrap();
/// // A 2×2 square at distance 1: Ω = 4·asin(½) = 2π/3.
/// assert!((r.solid_angle() - 2.0 * std::f64::consts::PI / 3.0).abs() < 1e-14);
/// let s = r.sample(DVec2::new(0.5, 0.5));
/// assert!((s.x - DVec3::Z).length() < 1e-15);
/// ```
///
/// [^urena]: Ureña, Fajardo, King 2013, "An area-preserving parametrization for spherical
///   rectangles", Computer Graphics Forum 32(4) (EGSR 2013).
/// [^vos]: Van Oosterom, Strackee 1983, "The solid angle of a plane triangle", IEEE Trans.
///   Biomed. Eng. BME-30(2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SphericalRectangle {
    /// The local frame: `ex` along `edge_u`, `ey` along `edge_v`, `ez` away from the plane.
    ex: DVec3,
    ey: DVec3,
    ez: DVec3,
    /// The direction to the centre, a safe interior point.
    centre: DVec3,
    x0: f64,
    x1: f64,
    y0: f64,
    y1: f64,
    z0: f64,
    b0: f64,
    b1: f64,
    /// `Ω/(2π)` and `k/(2π)`: Ureña et al.'s angle `u.x·Ω + k` in turns.
    solid_angle_turns: f64,
    k_turns: f64,
    /// `Ω/(4π)`: `u.x` times this is the half target angle `u.x·Ω/2` in turns.
    half_turns: f64,
    /// `z₀²/(y₀² + z₀²)`, which is `1 − b₀²` without its cancellation when `|y₀| ≫ |z₀|`.
    q: f64,
    /// `y₀² + z₀²`, `y₁² + z₀²`, `y₀y₁ + z₀²`: the parts of the corners' lengths and dot
    /// products that do not depend on the strip's moving edge `x`.
    c0: f64,
    c1: f64,
    c01: f64,
    /// `|(x₀, y₀, z₀)|` and `|(x₀, y₁, z₀)|`, the strip's fixed corners.
    l0: f64,
    l1: f64,
    /// `1/(|(x₀, y₀, z₀)|²·|(x₀, y₁, z₀)|)`: brings the triangles' Van Oosterom–Strackee
    /// numerators and denominators to `O(1)` before their product is taken.
    vos_scale: f64,
    /// The Newton step that ends [`Self::refine_x`]: `max(tol, √(tol·|z₀|/4))` with the
    /// rounding tolerance `tol = 2ε·max(|x₀|, |x₁|)`; one comparison in place of two
    /// (which of them holds varies from call to call, a branch mispredicted often).
    newton_stop: f64,
    /// `|edge_v|`, the strip's height, exact (`y₁ − y₀` rounds `y₀` and `y₁`' errors into it).
    height: f64,
    /// How far outside the rectangle (in `x` and `y`) a hit still counts as on it.
    edge_tol: f64,
    solid_angle: f64,
    /// `1/Ω`.
    density: f64,
}

impl SphericalRectangle {
    /// The rectangle `center ± edge_u/2 ± edge_v/2` seen from `reference`; the edges must be
    /// non-zero and orthogonal (`|edge_u·edge_v| ≤ 10⁻⁹ |edge_u||edge_v|`; the component of
    /// `edge_v` along `edge_u` is then dropped), `reference` off the rectangle's plane.
    pub fn new(
        reference: DVec3,
        center: DVec3,
        edge_u: DVec3,
        edge_v: DVec3,
    ) -> Result<Self, ParamError> {
        let reference = finite_vec3("reference", reference)?;
        let center = finite_vec3("center", center)?;
        let edge_u = finite_vec3("edge_u", edge_u)?;
        let edge_v = finite_vec3("edge_v", edge_v)?;
        let (lu, lv) = (edge_u.length(), edge_v.length());
        if !(lu > 0.0 && lu.is_finite()) {
            return Err(ParamError::new("edge_u", "a non-zero vector", edge_u));
        }
        if !(lv > 0.0 && lv.is_finite()) {
            return Err(ParamError::new("edge_v", "a non-zero vector", edge_v));
        }
        if edge_u.dot(edge_v).abs() > 1e-9 * lu * lv {
            return Err(ParamError::new(
                "edge_v",
                "orthogonal to edge_u (relative 1e-9)",
                edge_v,
            ));
        }
        let ex = edge_u / lu;
        let ey = (edge_v - edge_v.dot(ex) * ex).normalize();
        let mut ez = ex.cross(ey);
        let dc = center - reference;
        let (xc, yc) = (dc.dot(ex), dc.dot(ey));
        let mut z0 = dc.dot(ez);
        if z0 > 0.0 {
            z0 = -z0;
            ez = -ez;
        }
        let scale = xc.abs().max(yc.abs()).max(lu).max(lv);
        if z0.is_nan() || -z0 <= 1e-12 * scale {
            return Err(ParamError::new(
                "reference",
                "off the rectangle's plane",
                reference,
            ));
        }
        let (x0, x1, y0, y1) = (xc - 0.5 * lu, xc + 0.5 * lu, yc - 0.5 * lv, yc + 0.5 * lv);
        // Inward normals of the planes through the origin and edges 0, 2, 3 (the angles at
        // edges 2 and 3 fix the offset k; Ω itself comes from the two triangles).
        let n0 = DVec3::new(0.0, z0, -y0).normalize();
        let n2 = DVec3::new(0.0, -z0, y1).normalize();
        let n3 = DVec3::new(z0, 0.0, -x0).normalize();
        let g2 = angle_between(n2, -n3);
        let g3 = angle_between(n3, -n0);
        let k = TWO_PI - g2 - g3;
        let (c0, c1, c01) = (y0 * y0 + z0 * z0, y1 * y1 + z0 * z0, y0 * y1 + z0 * z0);
        let (l0, l1) = ((x0 * x0 + c0).sqrt(), (x0 * x0 + c1).sqrt());
        let mut r = Self {
            ex,
            ey,
            ez,
            centre: dc.normalize(),
            x0,
            x1,
            y0,
            y1,
            z0,
            b0: n0.z,
            b1: n2.z,
            solid_angle_turns: 0.0,
            k_turns: k / TWO_PI,
            half_turns: 0.0,
            q: z0 * z0 / c0,
            c0,
            c1,
            c01,
            l0,
            l1,
            vos_scale: 1.0 / (l0 * l0 * l1),
            newton_stop: {
                let tol = 2.0 * f64::EPSILON * x0.abs().max(x1.abs());
                tol.max((0.25 * tol * -z0).sqrt())
            },
            height: lv,
            edge_tol: 8.0 * f64::EPSILON * (x0.abs() + x1.abs() + y0.abs() + y1.abs() - z0),
            solid_angle: 0.0,
            density: 0.0,
        };
        let solid_angle = r.strip(x1, lu).0;
        r.solid_angle = solid_angle;
        r.density = 1.0 / solid_angle;
        r.solid_angle_turns = solid_angle / TWO_PI;
        r.half_turns = solid_angle / (2.0 * TWO_PI);
        if !(solid_angle > 0.0 && (1.0 / solid_angle).is_finite() && k.is_finite()) {
            return Err(ParamError::new(
                "edge_u, edge_v",
                "a rectangle of positive solid angle from reference",
                solid_angle,
            ));
        }
        Ok(r)
    }

    /// The solid angle `Ω` (sr).
    pub fn solid_angle(&self) -> f64 {
        self.solid_angle
    }

    /// The point of the plane hit along `w`, in local `(x, y)`, if `w` heads towards it.
    #[inline]
    fn hit(&self, w: DVec3) -> Option<DVec2> {
        let wz = w.dot(self.ez);
        if wz.is_nan() || wz >= 0.0 {
            return None;
        }
        let t = self.z0 / wz;
        Some(DVec2::new(w.dot(self.ex) * t, w.dot(self.ey) * t))
    }

    #[inline]
    fn on_rectangle(&self, p: DVec2) -> bool {
        let tol = self.edge_tol;
        p.x >= self.x0 - tol && p.x <= self.x1 + tol && p.y >= self.y0 - tol && p.y <= self.y1 + tol
    }

    /// The solid angle of the strip `[x₀, x] × [y₀, y₁]` of width `w` (`x − x₀`, or the
    /// exact `|edge_u|` for the whole rectangle), with `|(x, y₀, z₀)|` and `|(x, y₁, z₀)|`.
    ///
    /// The strip is the triangles `(x₀, y₀) (x, y₀) (x, y₁)` and `(x₀, y₀) (x, y₁) (x₀, y₁)`
    /// (at height `z₀`, seen from the origin), each by Van Oosterom & Strackee 1983[^vos]:
    /// `tan(Ωᵢ/2) = D/Nᵢ` with the triple product `D = z₀·w·|edge_v|` (the same for
    /// both) and `Nᵢ = |a||b||c| + (a·b)|c| + (b·c)|a| + (c·a)|b|`. The half-angles add as
    /// the arguments of `Nᵢ + iD` multiply, so one `atan2` of the product gives
    /// `Ω/2 = |arg((N₁ + iD)(N₂ + iD))|`: both arguments lie in `(−π, 0]` and their sum
    /// in `(−π, 0]` (a plane strip subtends less than `2π`), so no branch is crossed. The
    /// product's parts `D(N₁ + N₂)` and `N₁N₂ − D²` lose no digits when the strip is small
    /// (`Nᵢ > 0`, `D` small), and near `Ω = 2π` their error is a few ulps of the angle, as
    /// for two separate `atan2`s. `x` enters only as `x` and `x²` beside the fixed corners'
    /// terms, and `D` takes the width and height as given, so `Ω` keeps its relative
    /// accuracy for small rectangles far from the origin (`x₁ − x₀` would carry
    /// `ε·|x₀|/|edge_u|` of relative error).
    ///
    /// [^vos]: Van Oosterom, Strackee 1983, "The solid angle of a plane triangle", IEEE
    ///   Trans. Biomed. Eng. BME-30(2).
    #[inline]
    fn strip(&self, x: f64, w: f64) -> (f64, f64, f64) {
        let (re, im, lb, lc) = self.strip_parts(x, w);
        (2.0 * im.atan2(re).abs(), lb, lc)
    }

    /// The parts of [`Self::strip`]'s product `(N₁ + iD)(N₂ + iD)`, real `N₁N₂ − D²` and
    /// imaginary `D(N₁ + N₂)` (`≤ 0`; the strip's `Ω/2` is the argument of
    /// `re − i·im`), with `|(x, y₀, z₀)|` and `|(x, y₁, z₀)|`.
    #[inline]
    fn strip_parts(&self, x: f64, w: f64) -> (f64, f64, f64, f64) {
        let (xx, xx0) = (x * x, x * self.x0);
        let (lb, lc) = self.lengths(x);
        let (la, ld) = (self.l0, self.l1);
        let det = self.z0 * (w * self.height);
        // a = (x₀, y₀, z₀), b = (x, y₀, z₀), c = (x, y₁, z₀), d = (x₀, y₁, z₀).
        let (ab, bc, ca) = (xx0 + self.c0, xx + self.c01, xx0 + self.c01);
        let (cd, da) = (xx0 + self.c1, self.x0 * self.x0 + self.c01);
        let n1 = la * lb * lc + ab * lc + bc * la + ca * lb;
        let n2 = la * lc * ld + ca * ld + cd * la + da * lc;
        let (d, n1, n2) = (
            det * self.vos_scale,
            n1 * self.vos_scale,
            n2 * self.vos_scale,
        );
        (n1 * n2 - d * d, d * (n1 + n2), lb, lc)
    }

    /// Newton steps on `Ω([x₀, x]) = target` from Ureña et al.'s `x`, with the accurate
    /// strip solid angle and `dΩ/dx = |z₀|/(x² + z₀²)·(h₁ − h₀)`: restores the digits the
    /// closed form loses for small rectangles (its offset `k` is `O(1)` while `Ω = O(s²)`).
    /// `target` is given by `(sin τ, cos τ)` of its half `τ = target/2`. Returns `x` and
    /// `|(x, y₀, z₀)|`, `|(x, y₁, z₀)|`.
    ///
    /// The residual is taken without an `atan2`: with the strip's product `re − i·im`
    /// ([`Self::strip_parts`], argument `Ω(x)/2`), `r = Ω(x)/2 − τ` is the argument of
    /// `(re − i·im)(cos τ − i sin τ)`, so `tan r = num/den` with
    /// `num = −(im·cos τ + re·sin τ)`, `den = re·cos τ − im·sin τ`. Where `|r| < π/4`
    /// (`den > |num|`, every call whose start is anywhere near the root) the step is
    /// `2·tan r/Ω'` in place of `2r/Ω'`: Newton's iteration on `tan(Ω(x)/2 − τ)`, which has
    /// the same root and, there, the same first and second derivatives up to the factor
    /// `½` (`tan r = r + r³/3`), so the convergence below is unchanged; elsewhere `r` itself
    /// is taken by `atan2(num, den)`. `num` loses no digits to the product: both of its
    /// terms are `O(τ)` for a small strip, so its error is `ε·O(τ)`, relative to `Ω`.
    ///
    /// Newton's error after a step of size `e` is `|f''/(2f')|·e²` to leading order, and
    /// `|f''/f'| ≤ 4|x|/(x² + z₀²) ≤ 2/|z₀|` (from `d ln f'/dx`, the mean value of
    /// `∂ᵧ(y/r³)/∂ᵧ(y/r)` bounded by `2/(x² + z₀²)`); the tangent's `r³/3` adds at most
    /// `e³/(3z₀²)`, a fraction `2e/(3|z₀|)` of that. So the iteration stops, without
    /// evaluating the strip again, once the step is below the rounding tolerance or the
    /// next one would be (`e²/|z₀| ≤ tol/4`, `e ≤ √(tol·|z₀|/4)`): `e ≤ newton_stop`.
    fn refine_x(&self, mut x: f64, (sin_t, cos_t): (f64, f64)) -> (f64, f64, f64) {
        let z0 = self.z0;
        let (mut re, mut im, mut lb, mut lc) = self.strip_parts(x, x - self.x0);
        for _ in 0..4 {
            let slope = -z0 / (x * x + z0 * z0) * (self.y1 / lc - self.y0 / lb);
            let num = -(im * cos_t + re * sin_t);
            let den = re * cos_t - im * sin_t;
            let newton = if den > num.abs() {
                2.0 * num / (den * slope)
            } else {
                2.0 * num.atan2(den) / slope
            };
            if !(slope > 0.0 && newton.is_finite()) {
                break;
            }
            let next = (x - newton).clamp(self.x0, self.x1);
            let step = (next - x).abs();
            x = next;
            if step <= self.newton_stop {
                break;
            }
            (re, im, lb, lc) = self.strip_parts(x, x - self.x0);
        }
        // Whether or not the last step moved `x` (a zero step and a step of a few ulps are
        // equally likely, so no branch on which), the lengths of the `x` returned.
        let (lb, lc) = self.lengths(x);
        (x, lb, lc)
    }

    /// `|(x, y₀, z₀)|` and `|(x, y₁, z₀)|`, as [`Self::strip`] computes them.
    #[inline]
    fn lengths(&self, x: f64) -> (f64, f64) {
        let xx = x * x;
        ((xx + self.c0).sqrt(), (xx + self.c1).sqrt())
    }

    /// `h = y/√(x² + y² + z₀²)`.
    #[inline]
    fn h(&self, x: f64, y: f64) -> f64 {
        y / (x * x + (y * y + self.z0 * self.z0)).sqrt()
    }
}

impl Warp for SphericalRectangle {
    type U = DVec2;
    type X = DVec3;
    const MEASURE: Measure = Measure::SolidAngle;

    fn sample(&self, u: DVec2) -> Sampled<DVec3> {
        debug_assert!(u.x >= 0.0 && u.x < 1.0 && u.y >= 0.0 && u.y < 1.0);
        let z0 = self.z0;
        // Ureña et al.'s angle `u.x·Ω + k`, in turns (a starting point for Newton's
        // steps, which fix the digits its offset `k` costs), and the target's half angle.
        let (sin_au, cos_au) = sin_cos_2pi(u.x * self.solid_angle_turns + self.k_turns);
        let target = sin_cos_2pi(u.x * self.half_turns);
        // Ureña et al.'s `f = (cos a·b₀ − b₁)/sin a`, `c = sign(f)/√(f² + b₀²)`,
        // `x = −c·z₀/√(1 − c²)`, in one square root and one division: with
        // `n = cos a·b₀ − b₁`, `c²/(1 − c²) = 1/(f² + b₀² − 1) = sin²a/(n² − q·sin²a)`,
        // `q = 1 − b₀²`, and `x` has the sign of `f` (`−z₀ > 0`).
        let n = cos_au * self.b0 - self.b1;
        let r2 = n * n - self.q * (sin_au * sin_au);
        let xu = -z0 * sin_au / safe_sqrt(r2).copysign(n);
        let xu = if xu.is_nan() {
            self.x0
        } else {
            xu.clamp(self.x0, self.x1)
        };
        let (xu, lb, lc) = self.refine_x(xu, target);
        // The point `p = (x_u, y, z₀)` with `y/|p| = h` has `|p|² = d²/(1 − h²)`
        // (`d² = x_u² + z₀²`), so its direction is `(x_u/|p|, h, z₀/|p|)`. With
        // `h = (1 − t)h₀ + t·h₁` (`t = u.y`), `1 − h² = (1 − t)(1 − h₀²) + t(1 − h₁²) +
        // t(1 − t)(h₁ − h₀)²`, and at the ends `1 − h₀² = d²/|(x_u, y₀, z₀)|²`,
        // `1 − h₁² = d²/|(x_u, y₁, z₀)|²`: every term is positive, so `1/|p|` keeps its
        // digits where `|h| → 1` (a reference near the plane), and `t = 0` is exactly the
        // normalised edge point.
        let (inv_lb, inv_lc) = (1.0 / lb, 1.0 / lc);
        let (h0, h1) = (self.y0 / lb, self.y1 / lc);
        let t = u.y;
        let hv = (h0 + t * (h1 - h0)).max(h0).min(h1);
        let inv_d2 = 1.0 / (xu * xu + z0 * z0);
        let dh = h1 - h0;
        let inv_len2 = (1.0 - t) * (inv_lb * inv_lb)
            + t * (inv_lc * inv_lc)
            + (t * (1.0 - t)) * (dh * dh) * inv_d2;
        let inv_len = inv_len2.sqrt();
        let w = (xu * inv_len) * self.ex + hv * self.ey + (z0 * inv_len) * self.ez;
        // Edge-on views (the reference nearly in the plane) can put a corner a hair outside.
        let w = pull_inside(w, self.centre, |v| self.pdf(v) > 0.0);
        Sampled {
            x: w,
            pdf: self.density,
        }
    }

    fn pdf(&self, w: DVec3) -> f64 {
        match self.hit(w) {
            Some(p) if self.on_rectangle(p) => self.density,
            _ => 0.0,
        }
    }

    fn invert(&self, w: DVec3) -> Option<DVec2> {
        let p = self.hit(w).filter(|&p| self.on_rectangle(p))?;
        let xu = p.x.clamp(self.x0, self.x1);
        let yv = p.y.clamp(self.y0, self.y1);
        let (omega, lb, lc) = self.strip(xu, xu - self.x0);
        let ux = omega / self.solid_angle;
        let (h0, h1) = (self.y0 / lb, self.y1 / lc);
        let uy = (self.h(xu, yv) - h0) / (h1 - h0);
        let u = DVec2::new(ux, uy);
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
    use crate::math::{Frame, NeumaierSum, spherical_direction};
    use crate::warp::spherical_triangle::SphericalTriangle;

    fn grid(n: usize) -> impl Iterator<Item = DVec2> {
        (0..=n).flat_map(move |i| {
            (0..=n).map(move |j| {
                DVec2::new(i as f64 / n as f64, j as f64 / n as f64)
                    .min(DVec2::splat(ONE_MINUS_EPSILON))
            })
        })
    }

    fn tilted() -> (DVec3, DVec3, DVec3, DVec3) {
        let f = Frame::from_z(DVec3::new(0.3, -0.4, 1.0).normalize());
        (
            DVec3::new(0.1, 0.0, -0.2),
            DVec3::new(0.4, 0.9, 2.0),
            f.x * 1.5,
            f.y * 0.7,
        )
    }

    #[test]
    fn solid_angle_is_two_triangles() {
        let (o, c, eu, ev) = tilted();
        let r = SphericalRectangle::new(o, c, eu, ev).unwrap();
        let p00 = c - 0.5 * eu - 0.5 * ev;
        let t1 = SphericalTriangle::new(o, p00, p00 + eu, p00 + eu + ev).unwrap();
        let t2 = SphericalTriangle::new(o, p00, p00 + eu + ev, p00 + ev).unwrap();
        let sum = t1.solid_angle() + t2.solid_angle();
        assert!((r.solid_angle() - sum).abs() <= 1e-12 * sum);
        // A square of side 2 at distance 1 subtends 2π/3 (a sixth of the sphere, ×2 for
        // the near face of a cube of side 2 seen from its centre: 4π/6).
        let sq =
            SphericalRectangle::new(DVec3::ZERO, DVec3::Z, 2.0 * DVec3::X, 2.0 * DVec3::Y).unwrap();
        let expected = 4.0 * crate::math::PI / 6.0;
        assert!((sq.solid_angle() - expected).abs() <= 1e-12 * expected);
    }

    #[test]
    fn constructor_errors() {
        let o = DVec3::ZERO;
        let c = DVec3::Z;
        assert!(SphericalRectangle::new(o, c, DVec3::X, DVec3::new(1e-6, 1.0, 0.0)).is_err());
        assert!(SphericalRectangle::new(o, c, DVec3::X, DVec3::new(1e-10, 1.0, 0.0)).is_ok());
        assert!(SphericalRectangle::new(o, c, DVec3::ZERO, DVec3::Y).is_err());
        let e =
            SphericalRectangle::new(DVec3::new(5.0, 0.0, 1.0), c, DVec3::X, DVec3::Y).unwrap_err();
        assert_eq!(e.name, "reference");
        assert!(SphericalRectangle::new(o, DVec3::INFINITY, DVec3::X, DVec3::Y).is_err());
    }

    #[test]
    fn fixed_points() {
        let (o, c, eu, ev) = tilted();
        let r = SphericalRectangle::new(o, c, eu, ev).unwrap();
        let corner = |a: f64, b: f64| (c + (a - 0.5) * eu + (b - 0.5) * ev - o).normalize();
        assert!((r.sample(DVec2::ZERO).x - corner(0.0, 0.0)).length() < 1e-14);
        let top = r.sample(DVec2::splat(ONE_MINUS_EPSILON)).x;
        assert!((top - corner(1.0, 1.0)).length() < 1e-7);
        // u.x = 0 runs along edge_v from the corner.
        let w = r.sample(DVec2::new(0.0, 0.5)).x;
        let p = r.hit(w).unwrap();
        assert!((p.x - r.x0).abs() < 1e-14);
        // Symmetric square below the reference: the middle is the centre.
        let sq = SphericalRectangle::new(DVec3::ZERO, -DVec3::Z, DVec3::X, DVec3::Y).unwrap();
        assert!((sq.sample(DVec2::splat(0.5)).x + DVec3::Z).length() < 1e-15);
    }

    #[test]
    fn pdf_round_trip_and_area_preservation() {
        let (o, c, eu, ev) = tilted();
        let r = SphericalRectangle::new(o, c, eu, ev).unwrap();
        let mut worst = 0.0f64;
        for u in grid(50) {
            let s = r.sample(u);
            assert!((s.x.length() - 1.0).abs() < 1e-12);
            assert_eq!(s.pdf, r.pdf(s.x), "u={u}");
            let back = r.invert(s.x).unwrap();
            worst = worst.max((back - u).abs().max_element());
        }
        assert!(worst <= 1e-9, "round trip {worst:e}");
        let h = 1e-5;
        for u in grid(8).filter(|u| u.min_element() > 0.05 && u.max_element() < 0.95) {
            let dx = (r.sample(u + DVec2::X * h).x - r.sample(u - DVec2::X * h).x) / (2.0 * h);
            let dy = (r.sample(u + DVec2::Y * h).x - r.sample(u - DVec2::Y * h).x) / (2.0 * h);
            let jac = dx.cross(dy).length();
            assert!(
                (jac - r.solid_angle()).abs() <= 1e-6 * r.solid_angle(),
                "u={u}"
            );
        }
    }

    #[test]
    fn pdf_integrates_to_one() {
        // Midpoint quadrature in (φ, cos θ) about the centre direction over a cap holding
        // the rectangle; an indicator, so the error is ≈ perimeter·h/Ω ≲ 1e-3 (set before
        // the run).
        let (o, c, eu, ev) = tilted();
        let r = SphericalRectangle::new(o, c, eu, ev).unwrap();
        let g = (c - o).normalize();
        let f = Frame::from_z(g);
        let cos_max = [(-0.5, -0.5), (0.5, -0.5), (0.5, 0.5), (-0.5, 0.5)]
            .iter()
            .map(|&(a, b)| (c + a * eu + b * ev - o).normalize().dot(g))
            .fold(1.0, f64::min)
            - 1e-3;
        let n = 1500;
        let (dz, dphi) = ((1.0 - cos_max) / n as f64, TWO_PI / n as f64);
        let mut sum = NeumaierSum::new();
        for i in 0..n {
            let z = cos_max + (i as f64 + 0.5) * dz;
            let st = safe_sqrt(1.0 - z * z);
            for j in 0..n {
                let w = f.from_local(spherical_direction(st, z, (j as f64 + 0.5) * dphi));
                sum.add(r.pdf(w) * dz * dphi);
            }
        }
        assert!((sum.value() - 1.0).abs() < 1e-3, "∫pdf = {}", sum.value());
    }

    #[test]
    fn grazing_and_tiny_rectangles_stay_inside() {
        // Seen at 89.99° from the normal, and 1e-7 of the distance across.
        let g = 89.99f64.to_radians();
        let grazing = SphericalRectangle::new(
            DVec3::new(0.0, -g.sin() * 10.0, g.cos() * 10.0),
            DVec3::ZERO,
            DVec3::X,
            DVec3::Y,
        )
        .unwrap();
        let tiny = SphericalRectangle::new(
            DVec3::ZERO,
            DVec3::new(0.3, 0.2, 5.0),
            DVec3::X * 5e-7,
            DVec3::Y * 5e-7,
        )
        .unwrap();
        for r in [grazing, tiny] {
            for u in grid(30) {
                let s = r.sample(u);
                assert!(s.x.is_finite() && (s.x.length() - 1.0).abs() < 1e-12);
                assert!(r.pdf(s.x) > 0.0, "u={u}");
            }
        }
    }

    /// Round-trip error against angular size `s`; model `|Δu| ≤ 10⁴·ε/s` (Newton-refined
    /// `x_u`; `h₁ − h₀` keeps `ε/s` of `u.y`). The closed form alone would give `ε/s²`
    /// (`5·10⁻¹⁰` at `s = 10⁻³`, `8·10⁻⁶` at `10⁻⁵`).
    #[test]
    fn accuracy_against_size() {
        let mut report = Vec::new();
        for s in [1e-1, 1e-3, 1e-5, 1e-7] {
            let c = DVec3::new(0.2, 0.3, 1.0);
            let d = c.length();
            let f = Frame::from_z(DVec3::new(0.1, -0.3, 1.0).normalize());
            let r =
                SphericalRectangle::new(DVec3::ZERO, c, f.x * d * s, f.y * d * s * 0.6).unwrap();
            let bound = 1e4 * f64::EPSILON / s;
            let mut worst = 0.0f64;
            for u in grid(40) {
                let w = r.sample(u);
                assert!(r.pdf(w.x) > 0.0, "s={s}: u={u} outside");
                let back = r.invert(w.x).unwrap();
                worst = worst.max((back - u).abs().max_element());
            }
            // Independent of the inverse: the map preserves area, |∂w/∂u.x × ∂w/∂u.y| = Ω
            // (central differences, step 1e-4: truncation ≈ 1e-8, rounding ≈ ε/(s·1e-4)).
            if s >= 1e-3 {
                let h = 1e-4;
                for u in grid(6).filter(|u| u.min_element() > 0.1 && u.max_element() < 0.9) {
                    let dx =
                        (r.sample(u + DVec2::X * h).x - r.sample(u - DVec2::X * h).x) / (2.0 * h);
                    let dy =
                        (r.sample(u + DVec2::Y * h).x - r.sample(u - DVec2::Y * h).x) / (2.0 * h);
                    let jac = dx.cross(dy).length();
                    let rel = (jac - r.solid_angle()).abs() / r.solid_angle();
                    assert!(rel <= 1e-5, "s={s} u={u}: Jacobian off by {rel:e}");
                }
            }
            report.push((s, worst));
            assert!(worst <= bound, "s={s}: round trip {worst:e} > {bound:e}");
        }
        println!("size, worst round-trip |Δu|: {report:?}");
    }
}
