//! Uniform points on a disk: the polar map, Shirley & Chiu's concentric map, and disks in 3D.

use crate::error::{ParamError, direction, finite_vec3, positive};
use crate::math::{Frame, ONE_MINUS_EPSILON, PI, TWO_PI};
use crate::warp::{Measure, Sampled, Warp};
use glam::{DVec2, DVec3};
use std::f64::consts::FRAC_PI_4;

/// Validates a radius: finite, `> 0`, and with a finite, positive `1/(π r²)`.
fn disk_pdf(radius: f64) -> Result<(f64, f64), ParamError> {
    let radius = positive("radius", radius)?;
    let pdf = 1.0 / (PI * radius * radius);
    if pdf.is_finite() && pdf > 0.0 {
        Ok((radius, pdf))
    } else {
        Err(ParamError::new(
            "radius",
            "such that π·radius² is a finite positive number",
            radius,
        ))
    }
}

/// `u.y ∈ [0, 1)` of the azimuth of the plane point `p`.
#[inline]
fn azimuth_u(p: DVec2) -> f64 {
    let phi = p.y.atan2(p.x);
    let t = if phi < 0.0 {
        phi / TWO_PI + 1.0
    } else {
        phi / TWO_PI
    };
    if t >= 1.0 { 0.0 } else { t }
}

/// Shirley & Chiu's concentric map of `u ∈ [0,1)²` onto the unit disk.
#[inline]
pub(crate) fn concentric(u: DVec2) -> DVec2 {
    let a = 2.0 * u.x - 1.0;
    let b = 2.0 * u.y - 1.0;
    // φ = (π/4)·(b/a) when |a| > |b|, else π/2 − (π/4)·(a/b): with f = ½·(minor/major),
    // (cos φ, sin φ) = (cos(π/2·f), sin(π/2·f)), or swapped in the second wedge. Selects,
    // not a branch: which wedge a random `u` falls in is a coin toss for the predictor.
    let wide = a.abs() > b.abs();
    let (r, minor) = if wide { (a, b) } else { (b, a) };
    // At the centre (a = b = 0) the ratio is 0/0: select 0 instead (then d = r·(…) = 0).
    let ratio = minor / r;
    let ratio = if r == 0.0 { 0.0 } else { ratio };
    let (s, c) = crate::math::sin_cos_quarter_turn(0.5 * ratio);
    let (x, y) = if wide { (c, s) } else { (s, c) };
    DVec2::new(r * x, r * y)
}

/// `1 − |d|` for `d = concentric(u)`, computed from `u` without cancellation: the map sends
/// the square's coordinate `t = 2u − 1` of larger magnitude to the radius, and
/// `1 − |2u − 1| = 2 min(u, 1 − u)` exactly in floating point.
#[inline]
pub(crate) fn concentric_one_minus_r(u: DVec2) -> f64 {
    let a = 2.0 * u.x - 1.0;
    let b = 2.0 * u.y - 1.0;
    let t = if a.abs() > b.abs() { u.x } else { u.y };
    2.0 * t.min(1.0 - t)
}

/// The inverse of [`concentric`] for a point `p` of the closed unit disk.
#[inline]
pub(crate) fn concentric_inverse(p: DVec2) -> DVec2 {
    let r = p.length();
    if r == 0.0 {
        return DVec2::splat(0.5);
    }
    let (a, b) = if p.x.abs() >= p.y.abs() {
        // Wedge |a| ≥ |b|: p = a (cos ψ, sin ψ), ψ = (π/4)(b/a) ∈ [−π/4, π/4].
        let a = r.copysign(p.x);
        (a, a * (p.y / p.x).atan() / FRAC_PI_4)
    } else {
        // Wedge |b| > |a|: p = b (sin ψ, cos ψ), ψ = (π/4)(a/b).
        let b = r.copysign(p.y);
        (b * (p.x / p.y).atan() / FRAC_PI_4, b)
    };
    let clamp = |t: f64| (0.5 * (t + 1.0)).clamp(0.0, ONE_MINUS_EPSILON);
    DVec2::new(clamp(a), clamp(b))
}

/// Uniform points on the disk of radius `R` about the origin, by the polar map.
///
/// # Density
///
/// `pdf(p) = 1/(π R²)` in area for `|p| ≤ R`, `0` outside.
///
/// # Mapping
///
/// `r = R √u.x`, `φ = 2π u.y` (pbrt-v4 §A.5.1[^pbrt]): the inverse of the radial CDF `r²/R²`.
/// It distorts area near the center (a strip of `u` becomes a thin wedge).
///
/// # Inverse
///
/// `u.x = |p|²/R²`, `u.y = φ/(2π)`.
///
/// # Example
///
/// ```
/// use mclab::warp::{Warp, disk::UniformDiskPolar};
/// use glam::DVec2;
/// let d = UniformDiskPolar::new(2.0).unwrap();
/// let s = d.sample(DVec2::new(0.25, 0.0));
/// assert!((s.x - DVec2::new(1.0, 0.0)).length() < 1e-15);
/// assert!((s.pdf - 0.25 / std::f64::consts::PI).abs() < 1e-16);
/// ```
///
/// [^pbrt]: Pharr, Jakob, Humphreys 2023, *Physically Based Rendering*, 4th ed., §A.5.1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UniformDiskPolar {
    radius: f64,
    pdf: f64,
}

impl UniformDiskPolar {
    /// The disk of finite `radius > 0`.
    pub fn new(radius: f64) -> Result<Self, ParamError> {
        let (radius, pdf) = disk_pdf(radius)?;
        Ok(Self { radius, pdf })
    }

    /// The radius.
    pub fn radius(&self) -> f64 {
        self.radius
    }
}

impl Warp for UniformDiskPolar {
    type U = DVec2;
    type X = DVec2;
    const MEASURE: Measure = Measure::Area;

    super::batch::vectorised_sample_batch!();

    #[inline(always)] // into the vector loop of `sample_batch`
    fn sample(&self, u: DVec2) -> Sampled<DVec2> {
        debug_assert!((0.0..1.0).contains(&u.x) && (0.0..1.0).contains(&u.y));
        let r = self.radius * u.x.sqrt();
        let (s, c) = crate::math::sin_cos_2pi(u.y);
        Sampled {
            x: DVec2::new(r * c, r * s),
            pdf: self.pdf,
        }
    }

    #[inline]
    fn pdf(&self, p: DVec2) -> f64 {
        if p.length() <= self.radius * (1.0 + 1e-12) {
            self.pdf
        } else {
            0.0
        }
    }

    fn invert(&self, p: DVec2) -> Option<DVec2> {
        if self.pdf(p) == 0.0 {
            return None;
        }
        let q = p / self.radius;
        let ux = q.length_squared().clamp(0.0, ONE_MINUS_EPSILON);
        Some(DVec2::new(ux, azimuth_u(p)))
    }
}

/// Uniform points on the disk of radius `R` about the origin, by the concentric map.
///
/// # Density
///
/// `pdf(p) = 1/(π R²)` in area for `|p| ≤ R`, `0` outside.
///
/// # Mapping
///
/// Shirley & Chiu 1997[^sc]: `(a, b) = 2u − 1` on `[−1,1)²`; concentric squares go to concentric
/// circles: for `|a| > |b|`, `r = a`, `φ = (π/4)(b/a)`; otherwise `r = b`,
/// `φ = π/2 − (π/4)(a/b)`; `p = R r (cos φ, sin φ)`. It preserves area fractions and
/// adjacency with low distortion. **Axis convention deviation:** neither `u.x` nor `u.y`
/// alone is radial; `u = (½, ½)` is the center, `u = (0, 0)` maps to the rim at
/// `φ = 5π/4`, and `u = (1, ½)` to `(R, 0)`.
///
/// # Inverse
///
/// The wedge `|x| ≥ |y|` gives `a = ±|p|/R`, `b = a·atan(y/x)/(π/4)`; the other wedge
/// `b = ±|p|/R`, `a = b·atan(x/y)/(π/4)`; then `u = (a + 1, b + 1)/2`. Continuous.
///
/// # Example
///
/// ```
/// use mclab::warp::{Warp, disk::UniformDiskConcentric};
/// use glam::DVec2;
/// let d = UniformDiskConcentric::new(1.0).unwrap();
/// assert_eq!(d.sample(DVec2::new(0.5, 0.5)).x, DVec2::ZERO);
/// let u = DVec2::new(0.3, 0.8);
/// assert!((d.invert(d.sample(u).x).unwrap() - u).length() < 1e-12);
/// ```
///
/// [^sc]: Shirley, Chiu 1997, "A low distortion map between disk and square", Journal of
///        Graphics Tools 2(3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UniformDiskConcentric {
    radius: f64,
    pdf: f64,
}

impl UniformDiskConcentric {
    /// The disk of finite `radius > 0`.
    pub fn new(radius: f64) -> Result<Self, ParamError> {
        let (radius, pdf) = disk_pdf(radius)?;
        Ok(Self { radius, pdf })
    }

    /// The radius.
    pub fn radius(&self) -> f64 {
        self.radius
    }
}

impl Warp for UniformDiskConcentric {
    type U = DVec2;
    type X = DVec2;
    const MEASURE: Measure = Measure::Area;

    super::batch::vectorised_sample_batch!();

    #[inline(always)] // into the vector loop of `sample_batch`
    fn sample(&self, u: DVec2) -> Sampled<DVec2> {
        debug_assert!((0.0..1.0).contains(&u.x) && (0.0..1.0).contains(&u.y));
        Sampled {
            x: self.radius * concentric(u),
            pdf: self.pdf,
        }
    }

    #[inline]
    fn pdf(&self, p: DVec2) -> f64 {
        if p.length() <= self.radius * (1.0 + 1e-12) {
            self.pdf
        } else {
            0.0
        }
    }

    fn invert(&self, p: DVec2) -> Option<DVec2> {
        if self.pdf(p) == 0.0 {
            return None;
        }
        Some(concentric_inverse(p / self.radius))
    }
}

/// Uniform points on a disk in 3D (center, unit normal, radius).
///
/// # Density
///
/// `pdf(p) = 1/(π R²)` in area on the disk, `0` off it: off its plane by more than
/// `δ = 1e-9·R + 16ε·|c|` (relative to the disk's size, plus the rounding of coordinates of
/// size `|c|`), or farther than `R + δ` from the center.
///
/// # Mapping
///
/// The concentric map ([`UniformDiskConcentric`]) in the frame [`Frame::from_z`]`(normal)`:
/// `p = c + R (d.x · frame.x + d.y · frame.y)`.
///
/// # Inverse
///
/// The concentric inverse of the point's in-plane frame coordinates over `R`.
///
/// # Example
///
/// ```
/// use mclab::warp::{Warp, disk::DiskArea};
/// use glam::{DVec2, DVec3};
/// let d = DiskArea::new(DVec3::new(0.0, 0.0, 3.0), DVec3::new(0.0, 0.0, -2.0), 0.5).unwrap();
/// assert_eq!(d.normal(), -DVec3::Z);
/// let s = d.sample(DVec2::new(0.2, 0.9));
/// assert!((s.x.z - 3.0).abs() < 1e-15 && d.pdf(s.x) == s.pdf);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiskArea {
    center: DVec3,
    radius: f64,
    frame: Frame,
    pdf: f64,
    tolerance: f64,
    /// How far past `radius` a point still counts as on the disk: the rounding of a
    /// sampled point, `ε·|c|` (two roundings of at most `ε/2·|cᵢ|` per coordinate of
    /// `c + x·e₁ + y·e₂`), plus `1e−9·R`. It widens the support, so `∫pdf = (1 + tol/R)²`:
    /// kept at the rounding bound (not `16ε|c|`, which made `∫pdf − 1 = 7.9e−6` for
    /// `R = 10⁻⁶` at `|c| = 1118`).
    radial_tolerance: f64,
}

impl DiskArea {
    /// The disk of finite `center`, non-zero `normal` (normalised here) and finite
    /// `radius > 0`.
    pub fn new(center: DVec3, normal: DVec3, radius: f64) -> Result<Self, ParamError> {
        let center = finite_vec3("center", center)?;
        let normal = direction("normal", normal)?;
        let (radius, pdf) = disk_pdf(radius)?;
        super::resolvable("radius", radius, center.length())?;
        Ok(Self {
            center,
            radius,
            frame: Frame::from_z(normal),
            pdf,
            tolerance: 1e-9 * radius + 16.0 * f64::EPSILON * center.length(),
            radial_tolerance: 1e-9 * radius + f64::EPSILON * center.length(),
        })
    }

    /// The center.
    pub fn center(&self) -> DVec3 {
        self.center
    }

    /// The unit normal.
    pub fn normal(&self) -> DVec3 {
        self.frame.z
    }

    /// The radius.
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// The area `π R²`.
    pub fn area(&self) -> f64 {
        PI * self.radius * self.radius
    }

    /// The frame whose `x` and `y` span the disk's plane.
    pub fn frame(&self) -> Frame {
        self.frame
    }

    /// In-plane coordinates of `p` over `R`, if `p` is on the disk.
    #[inline]
    fn local(&self, p: DVec3) -> Option<DVec2> {
        let l = self.frame.to_local(p - self.center);
        let inside = l.z.abs() <= self.tolerance
            && hypot_at_most(l.x, l.y, self.radius + self.radial_tolerance);
        inside.then(|| DVec2::new(l.x, l.y) / self.radius)
    }
}

/// `x.hypot(y) <= r`, the same answer without calling `hypot` unless `x² + y²` lies within
/// `10⁻¹⁴` (relative) of `r²`.
///
/// Why it is the same answer: with `S = x² + y²` exact, the computed `s` is `S(1 + δ)`,
/// `|δ| ≤ 2u + u²` (`u = 2⁻⁵³`; two products and a sum, none below `10⁻²⁹⁰` where an
/// underflowed square could matter), and `r²·(1 ∓ 10⁻¹⁴)` carries three more roundings.
/// `s ≤ r²(1 − 10⁻¹⁴)` as computed gives `S ≤ r²(1 − 10⁻¹⁴ + 6u)`, so
/// `√S ≤ r(1 − 4.6·10⁻¹⁵)`; glibc's `hypot` is within one ulp (`≤ 2u` relative) of `√S`,
/// so it returns at most `r` too. The other side is the mirror image. Outside
/// `[10⁻²⁹⁰, 10²⁹⁰]` (overflow, underflow, NaN) `hypot` decides.
#[inline]
fn hypot_at_most(x: f64, y: f64, r: f64) -> bool {
    let (s, t) = (x * x + y * y, r * r);
    let normal = |v: f64| (1e-290..=1e290).contains(&v);
    if normal(s) && normal(t) {
        if s <= t * (1.0 - 1e-14) {
            return true;
        }
        if s >= t * (1.0 + 1e-14) {
            return false;
        }
    }
    x.hypot(y) <= r
}

impl Warp for DiskArea {
    type U = DVec2;
    type X = DVec3;
    const MEASURE: Measure = Measure::Area;

    #[inline]
    fn sample(&self, u: DVec2) -> Sampled<DVec3> {
        let d = self.radius * concentric(u);
        Sampled {
            x: self.center + d.x * self.frame.x + d.y * self.frame.y,
            pdf: self.pdf,
        }
    }

    #[inline]
    fn pdf(&self, p: DVec3) -> f64 {
        if self.local(p).is_some() {
            self.pdf
        } else {
            0.0
        }
    }

    fn invert(&self, p: DVec3) -> Option<DVec2> {
        let q = self.local(p)?;
        let len = q.length();
        Some(concentric_inverse(if len > 1.0 { q / len } else { q }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::NeumaierSum;
    use crate::points::stream::{batch_rng, uniform};

    const SEED: u64 = 0x5eed_d15c;
    const E: f64 = ONE_MINUS_EPSILON;

    fn circ(a: f64, b: f64) -> f64 {
        let d = (a - b).abs();
        d.min(1.0 - d)
    }

    fn us(seed: u64, n: usize) -> Vec<DVec2> {
        let mut rng = batch_rng(seed, 0);
        let mut v: Vec<DVec2> = (0..n)
            .map(|_| DVec2::new(uniform(&mut rng), uniform(&mut rng)))
            .collect();
        v.extend([
            DVec2::ZERO,
            DVec2::new(0.5, 0.25),
            DVec2::new(E, E),
            DVec2::new(0.5, 0.5),
            DVec2::new(E, 0.0),
            DVec2::new(0.0, E),
            DVec2::new(0.75, 0.75),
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

    #[test]
    fn fixed_points_pin_the_axis_convention() {
        let p = UniformDiskPolar::new(2.0).unwrap();
        assert_eq!(p.sample(DVec2::ZERO).x, DVec2::ZERO);
        let b = p.sample(DVec2::new(0.5, 0.25)).x; // r = 2√½, φ = π/2
        assert!((b - DVec2::new(0.0, 2.0f64.sqrt())).length() < 1e-15);
        let c = p.sample(DVec2::new(E, E)).x;
        assert!((c - DVec2::new(2.0, 0.0)).length() < 1e-14);
        let q = UniformDiskConcentric::new(1.0).unwrap();
        let a = q.sample(DVec2::ZERO).x; // corner (−1, −1) → rim at 5π/4
        assert!((a - DVec2::splat(-(0.5f64.sqrt()))).length() < 1e-15);
        let b = q.sample(DVec2::new(0.5, 0.25)).x; // (a, b) = (0, −½) → r = −½, φ = π/2
        assert!((b - DVec2::new(0.0, -0.5)).length() < 1e-15);
        let c = q.sample(DVec2::new(E, E)).x; // → rim at π/4
        assert!((c - DVec2::splat(0.5f64.sqrt())).length() < 1e-15);
        assert_eq!(q.sample(DVec2::new(0.5, 0.5)).x, DVec2::ZERO);
        let d = DiskArea::new(DVec3::new(1.0, 2.0, 3.0), DVec3::Z, 1.0).unwrap();
        assert_eq!(d.sample(DVec2::new(0.5, 0.5)).x, DVec3::new(1.0, 2.0, 3.0));
        let e = d.sample(DVec2::new(E, 0.5)).x; // (a, b) = (1, 0) → frame.x
        assert!((e - DVec3::new(2.0, 2.0, 3.0)).length() < 1e-15);
    }

    #[test]
    fn constructor_errors() {
        for r in [0.0, -1.0, f64::NAN, f64::INFINITY, 1e200, 1e-200] {
            assert!(UniformDiskPolar::new(r).is_err(), "{r}");
            assert!(UniformDiskConcentric::new(r).is_err(), "{r}");
            assert!(DiskArea::new(DVec3::ZERO, DVec3::Z, r).is_err(), "{r}");
        }
        assert!(DiskArea::new(DVec3::ZERO, DVec3::ZERO, 1.0).is_err());
        assert!(DiskArea::new(DVec3::new(0.0, f64::NAN, 0.0), DVec3::Z, 1.0).is_err());
        assert!(DiskArea::new(DVec3::ZERO, DVec3::new(0.0, f64::INFINITY, 0.0), 1.0).is_err());
        let e = UniformDiskPolar::new(-1.0).unwrap_err().to_string();
        assert_eq!(e, "radius: must be finite and > 0, got -1");
        let e = DiskArea::new(DVec3::ZERO, DVec3::ZERO, 1.0)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("normal: ") && !e.contains('\n'));
    }

    /// `hypot_at_most` is `x.hypot(y) <= r` at points on, just inside and just outside the
    /// circle (the band where `hypot` decides, and a few ulps either side of it), at random
    /// points, and at extremes (zero, subnormal, huge, NaN, infinite); a version that
    /// compares `x² + y² <= r²` alone is told apart on the circle's floats.
    #[test]
    fn hypot_at_most_is_hypots_answer() {
        let mut rng = batch_rng(SEED, 7);
        let mut points = vec![
            (0.0, 0.0, 1.0),
            (3.0, 4.0, 5.0),
            (3.0, 4.0, 5.0f64.next_down()),
            (1e-310, 0.0, 1e-310),
            (1e300, 1e300, 1.5e300),
            (f64::NAN, 0.0, 1.0),
            (f64::INFINITY, 0.0, 1e308),
            (0.0, 0.0, 0.0),
        ];
        let mut plain_differs = false;
        for _ in 0..200_000 {
            let (a, r) = (
                std::f64::consts::TAU * uniform(&mut rng),
                0.7 + uniform(&mut rng),
            );
            let scale = [1.0, 1.0 + 3e-15, 1.0 - 3e-15, 1.0 + 2e-14, 1.5, 0.5]
                [(uniform(&mut rng) * 6.0) as usize];
            let (x, y) = (r * scale * a.cos(), r * scale * a.sin());
            points.push((x, y, r));
            for k in 1..4 {
                points.push((x, y, (0..k).fold(r, |v, _| v.next_up())));
                points.push((x, y, (0..k).fold(r, |v, _| v.next_down())));
            }
        }
        for &(x, y, r) in &points {
            assert_eq!(
                hypot_at_most(x, y, r),
                x.hypot(y) <= r,
                "({x:e}, {y:e}) r {r:e}"
            );
            plain_differs |= (x * x + y * y <= r * r) != (x.hypot(y) <= r);
        }
        assert!(
            plain_differs,
            "the squared comparison alone was not told apart"
        );
    }

    /// Midpoint rule on `[−1.1R, 1.1R]²`, 2000² cells of side `h`: only cells the rim cuts
    /// are in error (at most `8R/h` of them, each by at most `h²·pdf`), a strict bound of
    /// `8h/(πR) ≈ 2.8e-3`; their errors have both signs, and the tolerance chosen before the
    /// run is `2.2e-3`. The 3D disk is integrated the same way in its own plane.
    #[test]
    fn pdf_integrates_to_one() {
        let r = 0.7;
        let polar = UniformDiskPolar::new(r).unwrap();
        let conc = UniformDiskConcentric::new(r).unwrap();
        let n = 2000;
        let h = 2.2 * r / n as f64;
        let (mut a, mut b) = (0.0, 0.0);
        for i in 0..n {
            for j in 0..n {
                let p = DVec2::new(
                    -1.1 * r + (i as f64 + 0.5) * h,
                    -1.1 * r + (j as f64 + 0.5) * h,
                );
                a += polar.pdf(p) * h * h;
                b += conc.pdf(p) * h * h;
            }
        }
        assert!(
            (a - 1.0).abs() < 2.2e-3 && (b - 1.0).abs() < 2.2e-3,
            "{a} {b}"
        );
        let d = DiskArea::new(DVec3::new(0.3, -2.0, 1.0), DVec3::new(-1.0, 2.0, 0.5), r).unwrap();
        let f = d.frame();
        let mut c = NeumaierSum::new();
        for i in 0..n {
            for j in 0..n {
                let s = -1.1 * r + (i as f64 + 0.5) * h;
                let t = -1.1 * r + (j as f64 + 0.5) * h;
                c.add(d.pdf(d.center() + s * f.x + t * f.y) * h * h);
            }
        }
        assert!((c.value() - 1.0).abs() < 2.2e-3, "{}", c.value());
    }

    /// `E[1/pdf] = πR²` (zero variance) and `E[|p|²/pdf] = πR⁴/2`, `E[x/pdf] = 0` in 4σ bands.
    #[test]
    fn unbiased_moments() {
        let r = 1.3;
        let u = us(SEED, 100_000);
        let polar = UniformDiskPolar::new(r).unwrap();
        let conc = UniformDiskConcentric::new(r).unwrap();
        let area = PI * r * r;
        let warps: [&dyn Fn(DVec2) -> Sampled<DVec2>; 2] =
            [&|u| polar.sample(u), &|u| conc.sample(u)];
        for f in warps {
            let (m, h) = mean_band(u.iter().map(|&u| {
                let s = f(u);
                assert!((1.0 / s.pdf - area).abs() <= 1e-15 * area);
                s.x.length_squared() / s.pdf
            }));
            assert!((m - PI * r.powi(4) / 2.0).abs() <= h, "{m} ± {h}");
            let (m, h) = mean_band(u.iter().map(|&u| {
                let s = f(u);
                (s.x.x + s.x.y) / s.pdf
            }));
            assert!(m.abs() <= h, "{m} ± {h}");
        }
        let d = DiskArea::new(DVec3::new(0.0, 1.0, -2.0), DVec3::new(1.0, 1.0, 1.0), r).unwrap();
        let (m, h) = mean_band(u.iter().map(|&u| {
            let s = d.sample(u);
            (s.x - d.center()).length_squared() / s.pdf
        }));
        assert!((m - PI * r.powi(4) / 2.0).abs() <= h, "{m} ± {h}");
        assert!((d.area() - area).abs() < 1e-15 * area);
    }

    #[test]
    fn sample_pdf_and_inverse_agree() {
        let polar = UniformDiskPolar::new(0.3).unwrap();
        let conc = UniformDiskConcentric::new(0.3).unwrap();
        let disks = [
            DiskArea::new(DVec3::new(0.0, 1.0, -2.0), DVec3::new(1.0, 1.0, 1.0), 0.3).unwrap(),
            DiskArea::new(DVec3::new(1e6, -1e6, 3.0), DVec3::new(0.0, -1.0, 1e-9), 1e3).unwrap(),
            DiskArea::new(DVec3::new(1.0, 1.0, 1.0), -DVec3::Z, 1e-7).unwrap(),
        ];
        for u in us(SEED + 1, 5000) {
            let s = polar.sample(u);
            assert_eq!(polar.pdf(s.x), s.pdf);
            let back = polar.invert(s.x).unwrap();
            assert!((back.x - u.x).abs() < 1e-9 && (u.x == 0.0 || circ(back.y, u.y) < 1e-9));
            let s = conc.sample(u);
            assert_eq!(conc.pdf(s.x), s.pdf);
            let back = conc.invert(s.x).unwrap();
            assert!(
                (back - u).length() < 1e-9 || s.x == DVec2::ZERO,
                "{u} {back}"
            );
            for d in &disks {
                let s = d.sample(u);
                assert_eq!(d.pdf(s.x), s.pdf, "{u}");
                let back = d.invert(s.x).unwrap();
                // In-plane coordinates are resolved to ~ε·|c|, i.e. ε·|c|/R in u.
                let tol = 1e-9f64.max(8.0 * f64::EPSILON * d.center().length() / d.radius());
                assert!((back - u).length() < tol, "{u} {back}");
            }
        }
    }

    #[test]
    fn pdf_is_zero_outside() {
        let p = UniformDiskPolar::new(1.0).unwrap();
        assert_eq!(p.pdf(DVec2::new(0.8, 0.61)), 0.0);
        assert!(p.invert(DVec2::new(2.0, 0.0)).is_none());
        let d = DiskArea::new(DVec3::ZERO, DVec3::Z, 1.0).unwrap();
        assert_eq!(d.pdf(DVec3::new(0.1, 0.0, 1e-6)), 0.0);
        assert_eq!(d.pdf(DVec3::new(1.0 + 1e-6, 0.0, 0.0)), 0.0);
        assert!(d.pdf(DVec3::new(0.1, 0.0, 1e-12)) > 0.0);
        assert!(d.invert(DVec3::new(0.0, 0.0, 1.0)).is_none());
        // A tiny disk far from the origin: the tolerance scales with the rounding of |c|, not
        // with |c| itself, so a point two radii away is off the disk.
        // (Twice the smallest disk accepted that far out, 5·10⁻¹⁰ of its distance.)
        let far = DiskArea::new(DVec3::new(1e3, 0.0, 0.0), DVec3::Z, 1e-6).unwrap();
        assert_eq!(far.pdf(DVec3::new(1e3 + 2e-6, 0.0, 0.0)), 0.0);
        assert_eq!(far.pdf(DVec3::new(1e3, 0.0, 1e-8)), 0.0);
        assert!(far.pdf(DVec3::new(1e3 + 0.9e-6, 0.0, 0.0)) > 0.0);
        assert!(DiskArea::new(DVec3::new(1e3, 0.0, 0.0), DVec3::Z, 1e-7).is_err());
    }

    #[test]
    fn concentric_inverse_is_continuous_across_wedges() {
        // Along the diagonal |x| = |y| both wedges give the same u.
        for t in [0.1, 0.5, 0.99] {
            for (sx, sy) in [(1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0), (1.0, -1.0)] {
                let p = DVec2::new(sx * t, sy * t) * 0.5f64.sqrt();
                let a = concentric_inverse(p + DVec2::new(1e-13 * sx, 0.0));
                let b = concentric_inverse(p + DVec2::new(0.0, 1e-13 * sy));
                assert!((a - b).length() < 1e-12, "{p}: {a} {b}");
            }
        }
    }
}
