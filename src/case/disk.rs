//! A one-sided Lambertian disk light: irradiance at the origin in closed form.

use super::{
    Kernel, KernelHit, LightHit, LightKernel, cap_cosine_integral, cos_sin_between,
    delegate_light_case,
};
use crate::error::{ParamError, direction, finite_vec3, in_range, positive};
use crate::math::{Frame, PI, TWO_PI, sqr};
use glam::DVec3;

/// A uniformly emitting one-sided disk (centre `c`, unit emitting normal `m`, radius `r`,
/// radiance `L`) lighting a receiver at the origin with unit normal `n`.
///
/// # Integrand
///
/// The integrand is `L(ω)·max(0, n·ω)` in the solid-angle measure on the unit sphere;
/// `L(ω) = L` on the directions whose ray meets the disk's emitting side, else `0`. A disk
/// whose emitting side faces away from the origin (`m·c ≥ 0`) gives `E = 0`.
///
/// # Closed form
///
/// Exact irradiance from the vector irradiance (light vector) `Φ = ∫ L ω dω` over the
/// disk's solid angle: while the whole disk is above the receiver's horizon, `E = n·Φ` is
/// linear in `n`. With `w = −m` (from the origin toward the disk plane), `h = w·c` (the
/// plane's distance), `c⊥ = c − h w` (offset in the plane, `a = |c⊥|`),
/// `S = √((h² + (a−r)²)(h² + (a+r)²))`, `N = |c|² − r²` and `Z = |c|² + r²`, the contour
/// form of Lambert's formula (`Φ = (L/2)∮ p × dp/|p|²` around the rim) integrates to
///
/// `Φ·w = πL·½(1 − N/S)` — Howell B-14 (parallel disk, offset element)¹, evaluated as
/// `πL·2r²h²/(S(S+N))` when `N > 0` (since `S² − N² = 4r²h²`) so that small and distant
/// disks lose no digits;
///
/// `Φ⊥ = πL·2hr²/(S(Z+S))·c⊥` — the perpendicular component (the element of B-14 turned
/// to face along the offset), from `Z − S = 4a²r²/(Z+S)`.
///
/// A disk in any other placement may cross the receiver's horizon (`|n·c| < r·|n × m|`):
///
/// - coaxial (`c ∥ m`): the tilted element on the axis is Howell B-13¹ (B-12 at tilt 0),
///   computed by the cone integral shared with the sphere (half-angle `tan α = r/h`);
/// - otherwise only the circular segment above the horizon lights the receiver, and `E` is
///   Lambert's contour integral over the rim's visible arc and the horizon chord, the chord
///   by Lambert's edge formula (see `disk_segment::cut_disk_irradiance`);
/// - a disk wholly below the horizon (`n·c + r·|n × m| ≤ 0`) gives `E = 0`.
///
/// # Inverse
///
/// Not applicable (a case, not a warp).
///
/// # Example
///
/// ```
/// use glam::DVec3;
/// use mclab::case::DiskLight;
/// // Howell B-12: coaxial element at h = 2 under a disk of radius 1: F = r²/(h² + r²).
/// let disk = DiskLight::coaxial(2.0, 1.0, 1.0, 0.0).unwrap();
/// let f = disk.exact_irradiance() / std::f64::consts::PI;
/// assert!((f - 0.2).abs() < 1e-15);
/// assert_eq!(disk.radiance(DVec3::Z), 1.0);
/// ```
///
/// ¹ J. R. Howell, *A Catalog of Radiation Heat Transfer Configuration Factors*, cases B-12,
/// B-13, B-14. Lambert 1760, *Photometria*, via J. Arvo 1995, "Applications of irradiance
/// tensors to the simulation of non-Lambertian phenomena" (the contour form).
#[derive(Debug, Clone, PartialEq)]
pub struct DiskLight {
    center: DVec3,
    normal: DVec3,
    radius: f64,
    radiance: f64,
    receiver_normal: DVec3,
    /// Where the disk lies against the receiver's horizon.
    placement: Placement,
}

/// A disk's placement against the receiver's horizon, which chooses its closed form.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Placement {
    /// Wholly above: `E = n·Φ` (Howell B-14, light vector).
    Above,
    /// Coaxial with the origin and crossing the horizon: the clipped cone (Howell B-13).
    CoaxialCut,
    /// Crossing the horizon, not coaxial: the contour over the visible arc and the chord.
    Cut,
    /// Wholly below (touching at most): `E = 0`.
    Below,
}

/// Relative tolerance for treating a disk as coaxial (`|c × m| ≤ tol·|c|`).
const COAXIAL_TOLERANCE: f64 = 1e-12;

impl DiskLight {
    /// A disk light with centre `center`, emitting-side normal `normal` (any non-zero
    /// vector), radius `radius > 0` (at least [`crate::warp::MIN_RELATIVE_WIDTH`] of
    /// `|center| + radius`) and radiance `0 ≤ radiance ≤` [`super::MAX_RADIANCE`], seen from
    /// a receiver at the origin with normal `receiver_normal` (any non-zero vector).
    ///
    /// Any placement against the receiver's horizon is accepted (wholly above, cut by it, or
    /// wholly below, where `E = 0`); the origin must not lie in the disk's plane
    /// (`m·c ≠ 0`), where the disk has no emitting side toward it.
    pub fn new(
        center: DVec3,
        normal: DVec3,
        radius: f64,
        radiance: f64,
        receiver_normal: DVec3,
    ) -> Result<DiskLight, ParamError> {
        let center = finite_vec3("center", center)?;
        let normal = direction("normal", normal)?;
        let radius = positive("radius", radius)?;
        let radiance = super::checked_radiance(radiance)?;
        let n = direction("receiver_normal", receiver_normal)?;
        // As for the sphere: a disk narrower than 5e-10 of its distance has no resolvable
        // points for the light-area technique to sample.
        crate::warp::resolvable("radius", radius, center.length())?;
        let tilt = radius * n.cross(normal).length();
        let (lowest, highest) = (n.dot(center) - tilt, n.dot(center) + tilt);
        if lowest <= 0.0 && normal.dot(center) == 0.0 {
            return Err(ParamError::new(
                "center",
                "off the disk's plane (the origin lies in it) for a disk reaching the \
                 receiver's horizon (n·c − r·|n×m| <= 0)",
                crate::error::fmt_vec3(center),
            ));
        }
        let coaxial = center.cross(normal).length() <= COAXIAL_TOLERANCE * center.length();
        let placement = if lowest > 0.0 {
            Placement::Above
        } else if coaxial {
            Placement::CoaxialCut
        } else if highest > 0.0 {
            Placement::Cut
        } else {
            Placement::Below
        };
        Ok(DiskLight {
            center,
            normal,
            radius,
            radiance,
            receiver_normal: n,
            placement,
        })
    }

    /// Howell B-12/B-13: a disk of radius `radius` at height `h` on the +z axis, facing the
    /// origin (normal −z), and a receiver tilted by `tilt ∈ [0, π]` from the axis toward +x
    /// (`n = (sin tilt, 0, cos tilt)`); the horizon clips the disk when
    /// `tilt > π/2 − atan(r/h)`.
    pub fn coaxial(h: f64, radius: f64, radiance: f64, tilt: f64) -> Result<DiskLight, ParamError> {
        let h = positive("h", h)?;
        let tilt = in_range("tilt", tilt, 0.0, PI)?;
        let (s, c) = tilt.sin_cos();
        DiskLight::new(
            DVec3::new(0.0, 0.0, h),
            -DVec3::Z,
            radius,
            radiance,
            DVec3::new(s, 0.0, c),
        )
    }

    /// The disk's centre `c`.
    pub fn center(&self) -> DVec3 {
        self.center
    }

    /// The unit normal `m` of the emitting side.
    pub fn normal(&self) -> DVec3 {
        self.normal
    }

    /// The radius `r`.
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// The area `πr²`.
    pub fn area(&self) -> f64 {
        PI * self.radius * self.radius
    }

    /// The receiver's unit normal `n`.
    pub fn receiver_normal(&self) -> DVec3 {
        self.receiver_normal
    }

    /// The emitted radiance `L`.
    pub fn radiance_value(&self) -> f64 {
        self.radiance
    }

    /// Whether the emitting side faces the origin (`m·c < 0`).
    pub fn faces_origin(&self) -> bool {
        self.normal.dot(self.center) < 0.0
    }

    /// Whether the receiver's horizon cuts the disk (`|n·c| < r·|n × m|`, or touches it
    /// from below: `n·c + r·|n × m| ≤ 0` for a disk wholly below is not clipped but unlit).
    pub fn is_clipped(&self) -> bool {
        matches!(self.placement, Placement::CoaxialCut | Placement::Cut)
    }

    /// The vector irradiance `Φ = ∫ L ω dω` over the disk's solid angle (`0` for a disk
    /// facing away); `E = n·Φ` whenever the disk is wholly above the horizon.
    pub fn vector_irradiance(&self) -> DVec3 {
        if !self.faces_origin() {
            return DVec3::ZERO;
        }
        let w = -self.normal;
        let c = self.center;
        let r = self.radius;
        let h = w.dot(c);
        let c_perp = c - h * w;
        let a = c_perp.length();
        let d = c.length();
        let r2 = r * r;
        let s = ((sqr(h) + sqr(a - r)) * (sqr(h) + sqr(a + r))).sqrt();
        let big_n = (d - r) * (d + r);
        let z = d * d + r2;
        let phi_w = if big_n > 0.0 {
            2.0 * r2 * h * h / (s * (s + big_n))
        } else {
            0.5 * (1.0 - big_n / s)
        };
        let phi_perp = 2.0 * h * r2 / (s * (z + s));
        PI * self.radiance * (phi_w * w + phi_perp * c_perp)
    }

    /// The exact irradiance `E` at the origin.
    pub fn exact_irradiance(&self) -> f64 {
        if !self.faces_origin() {
            return 0.0;
        }
        match self.placement {
            Placement::Above => {}
            Placement::Below => return 0.0,
            Placement::Cut => {
                return self.radiance
                    * super::disk_segment::cut_disk_irradiance(
                        self.center,
                        self.normal,
                        self.radius,
                        self.receiver_normal,
                    );
            }
            Placement::CoaxialCut => {
                let h = -self.normal.dot(self.center);
                let r = self.radius;
                let len = (h * h + r * r).sqrt();
                let sin2_alpha = sqr(r / len);
                let cos_alpha = h / len;
                let (cos_theta, sin_theta) = cos_sin_between(self.receiver_normal, -self.normal);
                return self.radiance
                    * cap_cosine_integral(sin2_alpha, cos_alpha, cos_theta, sin_theta);
            }
        }
        self.receiver_normal.dot(self.vector_irradiance()).max(0.0)
    }

    /// The ray from the origin along unit `wi` against the disk (either side).
    pub fn intersect(&self, wi: DVec3) -> Option<LightHit> {
        let h = self.kernel_value().hit(wi);
        h.hit.then(|| LightHit {
            distance: h.distance,
            point: h.distance * wi,
            cos_light: h.cos_light,
        })
    }

    /// The radiance arriving at the origin from unit direction `wi`.
    pub fn radiance(&self, wi: DVec3) -> f64 {
        self.kernel_value().radiance(wi)
    }

    /// The disk's [`DiskKernel`], as a [`Kernel`].
    pub fn kernel(&self) -> Option<Kernel<'_>> {
        Some(Kernel::Disk(self.kernel_value()))
    }

    fn kernel_value(&self) -> DiskKernel {
        DiskKernel {
            center: self.center,
            normal: self.normal,
            plane: self.normal.dot(self.center),
            radius2: self.radius * self.radius,
            radiance: self.radiance,
            receiver_normal: self.receiver_normal,
        }
    }

    /// The solid angle of the disk seen from the origin (geometric, either side facing).
    ///
    /// `Ω = ∫₀^{2π} I(φ) dφ` with the radial integral in closed form,
    /// `I(φ) = h r² / (A (√q A + q + a r cos φ))`, `q = h² + a²`,
    /// `A² = h² + (a + r cos φ)² + (r sin φ)²` (from `∫₀^r h ρ dρ / D^{3/2}`, rationalised so
    /// that small disks lose no digits; the equivalent `(h/s²)(√q − (q + ar cos φ)/A)`,
    /// `s² = h² + a² sin²φ`, where `q + ar cos φ < 0`). `I` is periodic and analytic in a
    /// strip of half-width `δ = min(asinh(h/a), acosh(Z/(2ar)))`, so the trapezoidal rule
    /// with `N ≈ 40/δ` nodes (at most 2²⁰) converges to rounding level² (exact for a coaxial
    /// disk, `2π(1 − h/√(h² + r²))`); only near-grazing or rim-touching placements with
    /// `δ < 4·10⁻⁵` are capped at a lower accuracy.
    ///
    /// ² L. N. Trefethen, J. A. C. Weideman 2014, "The exponentially convergent trapezoidal
    /// rule", SIAM Review 56(3).
    pub fn solid_angle(&self) -> f64 {
        let c = self.center;
        let m = self.normal;
        let r = self.radius;
        let h = m.dot(c).abs();
        if h == 0.0 {
            return 0.0;
        }
        let frame = Frame::from_z(m);
        let local = frame.to_local(c);
        let a = local.x.hypot(local.y);
        let q = h * h + a * a;
        let sq = q.sqrt();
        let integrand = |phi: f64| -> f64 {
            let (sp, cp) = phi.sin_cos();
            let a1 = (h * h + sqr(a + r * cp) + sqr(r * sp)).sqrt();
            let t = q + a * r * cp;
            if t >= 0.0 {
                h * r * r / (a1 * (sq * a1 + t))
            } else {
                let s2 = h * h + sqr(a * sp);
                (h / s2) * (sq - t / a1)
            }
        };
        if a * r == 0.0 {
            return TWO_PI * integrand(0.0);
        }
        let delta_1 = (h / a).asinh();
        let tt = (h * h + sqr(a - r)) / (2.0 * a * r);
        let delta_2 = (tt + (tt * (tt + 2.0)).sqrt()).ln_1p();
        let delta = delta_1.min(delta_2);
        let n = ((40.0 / delta).ceil().clamp(16.0, (1u64 << 20) as f64)) as u64;
        let step = TWO_PI / n as f64;
        let mut sum = crate::math::NeumaierSum::new();
        for k in 0..n {
            sum.add(integrand(k as f64 * step));
        }
        sum.value() * step
    }

    /// Exact second moment of the uniform-area estimator `Y = L·cos θ·cos θ′·A/d²` for a
    /// coaxial disk facing a receiver whose normal is the axis (tilt 0); `None` otherwise.
    ///
    /// With `D = h² + r²`: `E[Y²] = L²Aπh⁴·⅓(1/h⁶ − 1/D³) = π²L²r⁴(D² + Dh² + h⁴)/(3h²D³)`
    /// (from `∫₀^r 2πρ h⁴/(h² + ρ²)⁴ dρ`, the difference of cubes factored so that small
    /// disks lose no digits); the mean is `E = πL r²/D`.
    pub fn area_sampling_second_moment(&self) -> Option<f64> {
        let w = -self.normal;
        let c = self.center;
        let coaxial = c.cross(w).length() <= COAXIAL_TOLERANCE * c.length();
        let (cos_n, sin_n) = cos_sin_between(self.receiver_normal, w);
        if !self.faces_origin() || !coaxial || cos_n <= 0.0 || sin_n > COAXIAL_TOLERANCE {
            return None;
        }
        let h = w.dot(c);
        let r = self.radius;
        let d = h * h + r * r;
        let l = self.radiance;
        Some(
            PI * PI * l * l * r.powi(4) * (d * d + d * h * h + h.powi(4))
                / (3.0 * h * h * d.powi(3)),
        )
    }
}

delegate_light_case!(DiskLight);

/// A [`DiskLight`]'s ray test and integrand, branch-free ([`LightKernel`]).
///
/// # Formula
///
/// The ray `t·wi` meets the disk's plane `m·p = m·c` at `t = (m·c)/(m·wi)`; it hits the disk
/// when `m·wi ≠ 0`, `t` is positive and finite and `|t·wi − c|² ≤ r²`, and the emitting side
/// when also `cos θ′ = −m·wi > 0`. Every quantity is computed for every direction and the
/// decision is a select, so a loop over directions vectorises.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiskKernel {
    center: DVec3,
    normal: DVec3,
    /// `m·c`.
    plane: f64,
    /// `r²`.
    radius2: f64,
    radiance: f64,
    receiver_normal: DVec3,
}

impl DiskKernel {
    /// `L` where the ray along `wi` hits the emitting side, else `0`.
    #[inline(always)]
    pub fn radiance(&self, wi: DVec3) -> f64 {
        let h = self.hit(wi);
        if h.hit && h.cos_light > 0.0 {
            self.radiance
        } else {
            0.0
        }
    }
}

impl LightKernel for DiskKernel {
    #[inline(always)]
    fn integrand(&self, wi: DVec3) -> f64 {
        self.radiance(wi) * self.receiver_normal.dot(wi).max(0.0)
    }

    #[inline(always)]
    fn hit(&self, wi: DVec3) -> KernelHit {
        let denom = self.normal.dot(wi);
        let t = self.plane / denom;
        let off = t * wi - self.center;
        KernelHit {
            hit: denom != 0.0 && t > 0.0 && t.is_finite() && off.length_squared() <= self.radius2,
            distance: t,
            cos_light: -denom,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coaxial_b12_and_facing() {
        let d = DiskLight::coaxial(3.0, 4.0, 2.0, 0.0).unwrap();
        assert!((d.exact_irradiance() - 2.0 * PI * 16.0 / 25.0).abs() < 1e-14);
        assert!(!d.is_clipped());
        let back = DiskLight::new(DVec3::Z, DVec3::Z, 0.5, 1.0, DVec3::Z).unwrap();
        assert_eq!(back.exact_irradiance(), 0.0);
        assert_eq!(back.radiance(DVec3::Z), 0.0);
        assert!(back.intersect(DVec3::Z).unwrap().cos_light < 0.0);
    }

    #[test]
    fn coaxial_solid_angle() {
        let d = DiskLight::coaxial(3.0, 4.0, 1.0, 0.0).unwrap();
        assert!((d.solid_angle() - TWO_PI * (1.0 - 0.6)).abs() < 1e-14);
    }

    #[test]
    fn errors() {
        let ok = |c, m, r, l, n| DiskLight::new(c, m, r, l, n);
        assert!(ok(DVec3::Z, -DVec3::Z, 0.0, 1.0, DVec3::Z).is_err());
        assert!(ok(DVec3::Z, -DVec3::Z, -1.0, 1.0, DVec3::Z).is_err());
        assert!(ok(DVec3::Z, -DVec3::Z, f64::NAN, 1.0, DVec3::Z).is_err());
        assert!(ok(DVec3::Z, DVec3::ZERO, 1.0, 1.0, DVec3::Z).is_err());
        assert!(ok(DVec3::Z, -DVec3::Z, 1.0, 1.0, DVec3::ZERO).is_err());
        assert!(ok(DVec3::Z, -DVec3::Z, 1.0, -1.0, DVec3::Z).is_err());
        assert!(
            ok(
                DVec3::new(f64::INFINITY, 0.0, 1.0),
                -DVec3::Z,
                1.0,
                1.0,
                DVec3::Z
            )
            .is_err()
        );
        // An offset disk crossing the horizon is accepted; one whose plane holds the origin
        // is not.
        let cut = ok(
            DVec3::new(1.0, 0.0, 0.1),
            DVec3::new(-1.0, 0.0, -1.0),
            0.5,
            1.0,
            DVec3::Z,
        )
        .unwrap();
        assert!(cut.is_clipped() && cut.exact_irradiance() > 0.0);
        let e = ok(DVec3::new(0.0, 0.0, 0.1), DVec3::X, 1.0, 1.0, DVec3::Z).unwrap_err();
        assert!(e.to_string().contains("plane") && !e.to_string().contains('\n'));
        // Coaxial disk with the origin in its plane.
        assert!(ok(DVec3::ZERO, -DVec3::Z, 1.0, 1.0, DVec3::Z).is_err());
        assert!(DiskLight::coaxial(1.0, 1.0, 1.0, 4.0).is_err());
        assert!(DiskLight::coaxial(0.0, 1.0, 1.0, 0.0).is_err());
    }
}
