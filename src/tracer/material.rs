//! Materials: Lambertian, normalised Phong, perfect mirror, smooth dielectric.
//!
//! All functions work in world space with `n`, the unit normal turned to the side of `wo`
//! ([`Material::shading_normal`]); `wo` and `wi` point away from the surface.

use super::sampling;
use crate::math::{INV_PI, INV_TWO_PI, safe_sqrt, sqr};
use crate::warp::Warp;
use glam::{DVec2, DVec3};

/// A scattering model (one channel).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Bsdf {
    /// Lambertian: `f = albedo/π`.
    Diffuse {
        /// Reflectance in `[0, 1]`.
        albedo: f64,
    },
    /// Normalised (energy-conserving) Phong: `f = albedo·(e+2)/(2π)·cosᵉα`, `α` the angle
    /// between `wi` and the mirror direction of `wo` (Lafortune and Willems 1994, "Using
    /// the modified Phong reflectance model for physically based rendering").
    Phong {
        /// Reflectance scale in `[0, 1]`: the directional albedo never exceeds it.
        albedo: f64,
        /// Exponent `e ≥ 0`.
        exponent: f64,
    },
    /// A perfect mirror: `wi` is the reflection of `wo`, weight `albedo`.
    Mirror {
        /// Reflectance in `[0, 1]`.
        albedo: f64,
    },
    /// A smooth dielectric interface, index `ior` inside (against the normal) over outside:
    /// reflection or refraction chosen with the unpolarised Fresnel reflectance.
    Dielectric {
        /// Relative index of refraction.
        ior: f64,
    },
}

/// A BSDF and whether it reflects on both sides.
///
/// # Density
///
/// [`Material::pdf`] is per unit solid angle about the shading normal: `cos θ/π` (diffuse),
/// `(e+1)/(2π)·cosᵉα` about the mirror direction (Phong); delta lobes (mirror,
/// dielectric) have no density and [`Material::sample`] marks them `specular`.
///
/// # Mapping
///
/// Diffuse: [`crate::warp::hemisphere::CosineHemisphereInversion`] (the cosine density by
/// inversion of its CDF); Phong:
/// [`crate::warp::lobe::CosinePowerLobe`] about the mirror direction; dielectric: reflection
/// with probability `F` (exact unpolarised Fresnel), refraction otherwise (pbrt-v4 §9.3–9.5).
///
/// # Example
///
/// ```
/// use glam::{DVec2, DVec3};
/// use mclab::tracer::material::{Bsdf, Material};
/// let m = Material { bsdf: Bsdf::Diffuse { albedo: 0.5 }, two_sided: false };
/// let s = m.sample(DVec3::Z, DVec3::Z, DVec2::new(0.3, 0.7), 0.0).unwrap();
/// assert_eq!(s.weight, 0.5); // f·cos/pdf = albedo
/// assert!((m.pdf(DVec3::Z, s.wi, DVec3::Z) - s.pdf).abs() < 1e-15);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Material {
    /// The scattering model.
    pub bsdf: Bsdf,
    /// Whether the back side (against the geometric normal) reflects too. Dielectrics
    /// always scatter on both sides.
    pub two_sided: bool,
}

/// A direction sampled from a BSDF.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BsdfSample {
    /// The sampled incident direction (unit, away from the surface).
    pub wi: DVec3,
    /// `f·|cos θi| / pdf` (for delta BSDFs, the lobe's weight over its choice probability).
    pub weight: f64,
    /// Solid-angle density; for delta lobes the discrete probability of the lobe chosen
    /// (and `specular` is set).
    pub pdf: f64,
    /// Whether `wi` came from a delta lobe.
    pub specular: bool,
}

/// The mirror reflection of `wo` about `n`.
#[inline]
pub fn reflect(wo: DVec3, n: DVec3) -> DVec3 {
    2.0 * wo.dot(n) * n - wo
}

/// Unpolarised Fresnel reflectance of a smooth dielectric interface (pbrt-v4 §9.3.3,
/// `FrDielectric`), for `cos_theta_i ≥ 0` on the side of relative index `eta = ηt/ηi`.
/// Returns `(F, cos θt)`; total internal reflection gives `F = 1`.
#[inline]
pub fn fresnel_dielectric(cos_theta_i: f64, eta: f64) -> (f64, f64) {
    let cos_i = cos_theta_i.clamp(0.0, 1.0);
    let sin2_i = (1.0 - cos_i * cos_i).max(0.0);
    let sin2_t = sin2_i / (eta * eta);
    if sin2_t >= 1.0 {
        return (1.0, 0.0);
    }
    let cos_t = safe_sqrt(1.0 - sin2_t);
    let r_parl = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
    let r_perp = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
    (0.5 * (r_parl * r_parl + r_perp * r_perp), cos_t)
}

impl Material {
    /// Whether the BSDF is a delta distribution (mirror or dielectric).
    #[inline]
    pub fn is_specular(&self) -> bool {
        matches!(self.bsdf, Bsdf::Mirror { .. } | Bsdf::Dielectric { .. })
    }

    /// Whether the material scatters nothing (black diffuse), so paths can stop.
    #[inline]
    pub fn is_black(&self) -> bool {
        match self.bsdf {
            Bsdf::Diffuse { albedo } | Bsdf::Phong { albedo, .. } | Bsdf::Mirror { albedo } => {
                albedo == 0.0
            }
            Bsdf::Dielectric { .. } => false,
        }
    }

    /// The geometric normal `ng` turned to the side of `wo`, or `None` when that side does
    /// not scatter (the back of a one-sided surface).
    #[inline]
    pub fn shading_normal(&self, ng: DVec3, wo: DVec3) -> Option<DVec3> {
        let c = wo.dot(ng);
        if c > 0.0 {
            Some(ng)
        } else if c < 0.0 && (self.two_sided || matches!(self.bsdf, Bsdf::Dielectric { .. })) {
            Some(-ng)
        } else {
            None
        }
    }

    /// `f(wo, wi)` for the non-delta BSDFs (`0` for delta BSDFs and for `wi` below `n`).
    /// Always inlined: with a constant `bsdf` (the wavefront's diffuse lanes) only its arm
    /// remains.
    #[inline(always)]
    pub fn f(&self, wo: DVec3, wi: DVec3, n: DVec3) -> f64 {
        if wi.dot(n) <= 0.0 {
            return 0.0;
        }
        match self.bsdf {
            Bsdf::Diffuse { albedo } => albedo * INV_PI,
            Bsdf::Phong { albedo, exponent } => {
                let c = reflect(wo, n).dot(wi);
                if c <= 0.0 {
                    0.0
                } else {
                    albedo * (exponent + 2.0) * INV_TWO_PI * c.powf(exponent)
                }
            }
            Bsdf::Mirror { .. } | Bsdf::Dielectric { .. } => 0.0,
        }
    }

    /// The solid-angle density with which [`Material::sample`] picks `wi` (`0` for delta
    /// BSDFs). Always inlined, as [`Material::f`] is.
    #[inline(always)]
    pub fn pdf(&self, wo: DVec3, wi: DVec3, n: DVec3) -> f64 {
        match self.bsdf {
            Bsdf::Diffuse { .. } => sampling::cosine_hemisphere_pdf(wi.dot(n)),
            Bsdf::Phong { exponent, .. } => {
                sampling::lobe(exponent, reflect(wo, n)).map_or(0.0, |l| l.pdf(wi))
            }
            Bsdf::Mirror { .. } | Bsdf::Dielectric { .. } => 0.0,
        }
    }

    /// Samples `wi` from the BSDF's own distribution: cosine-weighted hemisphere (diffuse),
    /// the cosine-power lobe about the mirror direction (Phong), the mirror direction, or
    /// reflection/refraction chosen with probability `F`/`1 − F` by `uc` (dielectric).
    /// `None` when the sampled direction falls below the surface (weight zero). Always
    /// inlined, as [`Material::f`] is.
    #[inline(always)]
    pub fn sample(&self, wo: DVec3, n: DVec3, u: DVec2, uc: f64) -> Option<BsdfSample> {
        match self.bsdf {
            Bsdf::Diffuse { albedo } => {
                let (wi, pdf) = sampling::cosine_hemisphere(n, u);
                (pdf > 0.0 && wi.dot(n) > 0.0).then_some(BsdfSample {
                    wi,
                    weight: albedo,
                    pdf,
                    specular: false,
                })
            }
            Bsdf::Phong { albedo, exponent } => {
                let s = sampling::lobe(exponent, reflect(wo, n))?.sample(u);
                let (wi, pdf) = (s.x, s.pdf);
                let cos_i = wi.dot(n);
                if cos_i <= 0.0 || pdf <= 0.0 {
                    return None;
                }
                // f·cos/pdf = albedo·(e+2)/(e+1)·cos θi.
                Some(BsdfSample {
                    wi,
                    weight: albedo * (exponent + 2.0) / (exponent + 1.0) * cos_i,
                    pdf,
                    specular: false,
                })
            }
            Bsdf::Mirror { albedo } => Some(BsdfSample {
                wi: reflect(wo, n).normalize(),
                weight: albedo,
                pdf: 1.0,
                specular: true,
            }),
            Bsdf::Dielectric { ior } => Some(sample_dielectric(wo, n, ior, uc)),
        }
    }
}

/// Smooth dielectric sampling (pbrt-v4 §9.5.2): `n` faces `wo` and `ior` is the relative
/// index across the interface as seen from `wo`'s side ([`Material::oriented`] gives `ior`
/// from outside and `1/ior` from inside).
fn sample_dielectric(wo: DVec3, n: DVec3, ior: f64, uc: f64) -> BsdfSample {
    let cos_o = wo.dot(n).clamp(0.0, 1.0);
    let (fr, cos_t) = fresnel_dielectric(cos_o, ior);
    if uc < fr {
        BsdfSample {
            wi: reflect(wo, n).normalize(),
            weight: 1.0,
            pdf: fr,
            specular: true,
        }
    } else {
        // Refraction: wt = −wo/η + (cos_o/η − cos_t)·n; radiance scales by 1/η².
        let wi = (-wo / ior + (cos_o / ior - cos_t) * n).normalize();
        BsdfSample {
            wi,
            weight: 1.0 / sqr(ior),
            pdf: 1.0 - fr,
            specular: true,
        }
    }
}

impl Material {
    /// The material as seen from `wo` with geometric normal `ng`: dielectrics get the
    /// relative index `ior` from outside (`wo·ng > 0`) and `1/ior` from inside.
    #[inline]
    pub fn oriented(&self, ng: DVec3, wo: DVec3) -> Material {
        match self.bsdf {
            Bsdf::Dielectric { ior } if wo.dot(ng) < 0.0 => Material {
                bsdf: Bsdf::Dielectric { ior: 1.0 / ior },
                two_sided: self.two_sided,
            },
            _ => *self,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fresnel_known_values() {
        // Normal incidence: ((η−1)/(η+1))², exactly 0.04 for η = 1.5.
        let (f, c) = fresnel_dielectric(1.0, 1.5);
        assert!((f - 0.04).abs() < 1e-15 && c == 1.0);
        // Total internal reflection from glass beyond the critical angle.
        assert_eq!(fresnel_dielectric(0.1, 1.0 / 1.5).0, 1.0);
        // Grazing: F → 1.
        assert!(fresnel_dielectric(1e-9, 1.5).0 > 0.999_999);
        // Brewster's angle: the parallel term vanishes, F = r_perp²/2.
        let tb = 1.5f64.atan();
        let (f, ct) = fresnel_dielectric(tb.cos(), 1.5);
        let rs = (tb.cos() - 1.5 * ct) / (tb.cos() + 1.5 * ct);
        assert!((f - 0.5 * rs * rs).abs() < 1e-15);
    }

    #[test]
    fn refraction_obeys_snell() {
        let m = Material {
            bsdf: Bsdf::Dielectric { ior: 1.5 },
            two_sided: false,
        };
        let wo = DVec3::new(0.6, 0.0, 0.8);
        let s = m.sample(wo, DVec3::Z, DVec2::ZERO, 0.999).unwrap();
        assert!(s.wi.z < 0.0);
        let sin_o = 0.6;
        let sin_t = (s.wi.x * s.wi.x + s.wi.y * s.wi.y).sqrt();
        assert!((sin_o - 1.5 * sin_t).abs() < 1e-15);
        assert!(s.wi.x < 0.0, "refracted ray continues through the surface");
        let r = m.sample(wo, DVec3::Z, DVec2::ZERO, 0.0).unwrap();
        assert!((r.wi - DVec3::new(-0.6, 0.0, 0.8)).length() < 1e-15);
    }

    #[test]
    fn one_sided_back_is_black() {
        let m = Material {
            bsdf: Bsdf::Diffuse { albedo: 0.5 },
            two_sided: false,
        };
        assert_eq!(m.shading_normal(DVec3::Z, -DVec3::Z), None);
        let m2 = Material {
            two_sided: true,
            ..m
        };
        assert_eq!(m2.shading_normal(DVec3::Z, -DVec3::Z), Some(-DVec3::Z));
    }

    /// The normalised Phong lobe conserves energy: at normal incidence its directional albedo
    /// is `albedo·(e+2)/(e+1)·E[cos θi]` under the lobe, which stays ≤ albedo; checked by a
    /// midpoint quadrature of `f·cos` over the hemisphere (exact value for the mirror
    /// direction along n: albedo·(e+2)/(e+1)·(e+1)/(e+2) = albedo).
    #[test]
    fn phong_albedo_at_normal_incidence() {
        for e in [0.0, 1.0, 10.0, 100.0] {
            let m = Material {
                bsdf: Bsdf::Phong {
                    albedo: 0.8,
                    exponent: e,
                },
                two_sided: false,
            };
            let n_theta = 20000;
            let mut sum = 0.0;
            for i in 0..n_theta {
                let theta = (i as f64 + 0.5) / n_theta as f64 * std::f64::consts::FRAC_PI_2;
                let wi = DVec3::new(theta.sin(), 0.0, theta.cos());
                let f = m.f(DVec3::Z, wi, DVec3::Z);
                sum += f * theta.cos() * theta.sin() * std::f64::consts::FRAC_PI_2 / n_theta as f64
                    * crate::math::TWO_PI;
            }
            assert!((sum - 0.8).abs() < 1e-6, "e = {e}: {sum}");
        }
    }
}
