//! Exact per-sample variance of the light estimators by deterministic quadrature, for disk
//! and sphere lights in any placement the cases accept: the theory curve beside every
//! estimator where no closed form is known (multiple importance sampling, off-axis lights).
//!
//! The quadrature is independent of the samplers: it integrates the densities as formulas
//! (written out below), never calls a warp, and never draws a random number.
//!
//! # Formula
//!
//! With `f(ω) = L·max(0, n·ω)` on the light's directions `S`, `E = ∫_S f dω` (the case's
//! exact irradiance) and `φ = f/E`, an estimator that draws `ω` with density `p` and scores
//! `Z = w(ω)·φ(ω)/p(ω)` (`w = 1` for one technique) has mean `μ = ∫_S w φ dω` and
//!
//! `Var[Z] = ∫_S (Z − μ)² p dω + μ²(1 − P_S)`,  `P_S = ∫_S p dω`,
//!
//! the second term being the draws that miss the light (`Z = 0`). The relative variance per
//! sample is `Var[Y]/E² = Var[Z]`; the deviation form keeps the digits of nearly perfect
//! techniques (light sampling of a small light, `Var/E² ∝ r⁴`), whose `E[Z²] − μ²` would
//! cancel. The densities, in solid angle (pbrt-v4 §4.2.3 for the area-to-solid-angle
//! change `p_ω = p_A d²/cos θ′`):
//!
//! - `uniform-hemisphere`: `1/(2π)` above the receiver's horizon;
//! - `cosine-hemisphere`: `max(0, n·ω)/π`;
//! - `light-area`: a disk `d²/(A cos θ′)` with `A = πr²`; a sphere `d²/(4πr² cos θ′)` on
//!   its visible cap (`P_S = (1 − r/D)/2`: points drawn on the far side score zero);
//! - `light-solid-angle` (sphere): `1/Ω`, `Ω = 2π(1 − cos α)`;
//! - `mis-balance`, `mis-power` (multi-sample MIS of cosine-hemisphere `a` and the light
//!   technique `b`, the one [`crate::catalog`] builds): `Y = Y_a + Y_b` from independent
//!   draws, so `Var[Y] = Var[Y_a] + Var[Y_b]`, each by the formula above with the weight
//!   `w_a = p_a/(p_a + p_b)` or `p_a²/(p_a² + p_b²)` (Veach 1997, §9.2.2 and §9.2.4);
//! - `mis-one-sample`: one technique with the mixture `½p_a + ½p_b` (Veach 1997, §9.2.4).
//!
//! # Mapping
//!
//! A disk is integrated over its surface in polar coordinates `(t, ψ)`, `ρ = r t`,
//! `dω = h r² t/d³ dt dψ` (`h` the plane's distance, `d` the point's); a sphere over the
//! cone it subtends, `1 − cos β = T(1 − s²)` with `T = 1 − cos α`, `dω = 2T s ds dψ`,
//! which removes the `1/cos θ′` singularity of area sampling at the rim. Both are nested
//! adaptive Gauss–Kronrod integrals ([`crate::stats::quadrature::integrate_1d`], relative
//! goal `10⁻¹¹`, each carrying its error estimate: a value whose estimated relative error
//! exceeds [`MAX_REL_ERROR`] is not given), which also locate the receiver's horizon where it cuts the light. The
//! tests check the result against every closed form of [`super::theory`] to `10⁻¹¹`
//! relative; the rounding of `Z − μ` bounds the accuracy of a nearly perfect technique at
//! about `ε/|Z − μ|` relative (`2·10⁻¹⁰` measured for light-area sampling of a coaxial
//! disk of radius `10⁻³` at distance 1; [`super::theory`] uses the closed form there).
//!
//! # Example
//!
//! ```
//! use mclab::catalog::cases::build;
//! use mclab::experiment::exact_variance::light_rel_variance;
//! use mclab::params::Params;
//! let p = Params::parse(&["center=0,0,1", "normal=0,0,-1", "radius=0.5"]).unwrap();
//! let disk = build("disk", &p).unwrap();
//! // cosine sampling of a coaxial disk: Var/E² = h²/r² = 4
//! let v = light_rel_variance(&disk, "cosine-hemisphere").unwrap();
//! assert!((v - 4.0).abs() < 1e-9);
//! assert!(light_rel_variance(&disk, "mis-balance").unwrap() < v);
//! ```
//!
//! E. Veach 1997, *Robust Monte Carlo Methods for Light Transport Simulation*, PhD thesis,
//! Stanford University, ch. 9. M. Pharr, W. Jakob, G. Humphreys 2023, *Physically Based
//! Rendering*, 4th ed., §4.2.3.

use crate::case::{DiskLight, SphereLight};
use crate::catalog::cases::Case;
use crate::math::{Frame, PI, TWO_PI, safe_sqrt, sqr};
use crate::stats::quadrature::{Tolerance, integrate_1d};
use glam::DVec3;

/// The relative goal of each nested integral.
const REL_GOAL: f64 = 1e-11;

/// A direction on the light with what the densities need there.
#[derive(Debug, Clone, Copy)]
struct Point {
    /// `n·ω`.
    cos: f64,
    /// The light technique's density (solid angle) at `ω`.
    light_pdf: f64,
    /// `dω` per unit of the two integration variables.
    jacobian: f64,
}

/// The light's directions as a map from `[0, 1] × [0, 2π]`.
enum Light {
    Disk {
        center: DVec3,
        frame: Frame,
        radius: f64,
        h: f64,
        area: f64,
        n: DVec3,
    },
    Sphere {
        frame: Frame,
        dist: f64,
        radius: f64,
        one_minus_cos_alpha: f64,
        n: DVec3,
        /// Area sampling (else the cone).
        area: bool,
    },
}

impl Light {
    fn disk(d: &DiskLight) -> Option<Light> {
        let h = -d.normal().dot(d.center());
        (h > 0.0).then(|| Light::Disk {
            center: d.center(),
            frame: Frame::from_z(d.normal()),
            radius: d.radius(),
            h,
            area: d.area(),
            n: d.receiver_normal(),
        })
    }

    fn sphere(s: &SphereLight, area: bool) -> Light {
        let (s2, ca) = s.sin2_cos_alpha();
        Light::Sphere {
            frame: Frame::from_z(s.center() / s.center().length()),
            dist: s.center().length(),
            radius: s.radius(),
            one_minus_cos_alpha: s2 / (1.0 + ca),
            n: s.receiver_normal(),
            area,
        }
    }

    /// The point at `(x, ψ)`.
    fn at(&self, x: f64, psi: f64) -> Point {
        let (sp, cp) = psi.sin_cos();
        match *self {
            Light::Disk {
                center,
                frame,
                radius,
                h,
                area,
                n,
            } => {
                let p = center + frame.from_local(DVec3::new(cp, sp, 0.0) * (radius * x));
                let d = p.length();
                let w = p / d;
                Point {
                    cos: n.dot(w),
                    light_pdf: d * d * d / (area * h),
                    jacobian: h * radius * radius * x / (d * d * d),
                }
            }
            Light::Sphere {
                frame,
                dist,
                radius,
                one_minus_cos_alpha: t_max,
                n,
                area,
            } => {
                // 1 − cos β = T(1 − x²): x = 1 is the cone's axis, x = 0 its rim.
                let t = t_max * (1.0 - x * x);
                let sin_b = safe_sqrt(t * (2.0 - t));
                let w = frame.from_local(DVec3::new(sin_b * cp, sin_b * sp, 1.0 - t));
                let jacobian = 2.0 * t_max * x;
                let light_pdf = if area {
                    // r² − D² sin²β = D²(T − t)(2 − T − t), with T − t = T x².
                    let q = safe_sqrt(t_max * x * x * (2.0 - t_max - t)) * dist;
                    let d = dist * (1.0 - t) - q;
                    // p_ω = d²/(4πr² cos θ′), cos θ′ = q/r.
                    d * d / (4.0 * PI * radius * q)
                } else {
                    1.0 / (TWO_PI * t_max)
                };
                Point {
                    cos: n.dot(w),
                    light_pdf,
                    jacobian,
                }
            }
        }
    }

    /// `∫_S g dω` by nested adaptive quadrature, with its estimated absolute error (the
    /// outer rule's, plus the largest inner rule's times the outer interval's length).
    fn integral(&self, g: impl Fn(&Point) -> f64) -> Estimate {
        let tol = Tolerance {
            abs: 0.0,
            rel: REL_GOAL,
            max_evals: 4_000,
        };
        // The largest absolute error of an inner integral: times the outer interval's
        // length it bounds their contribution (a largest relative error would let an inner
        // integral of almost nothing, beside the horizon's cut, dominate the bound).
        let inner_abs = std::cell::Cell::new(0.0f64);
        let inner = |psi: f64| {
            let q = integrate_1d(
                |x| {
                    let p = self.at(x, psi);
                    if p.jacobian == 0.0 {
                        0.0
                    } else {
                        g(&p) * p.jacobian
                    }
                },
                0.0,
                1.0,
                tol,
            );
            inner_abs.set(inner_abs.get().max(q.error));
            q.value
        };
        let q = integrate_1d(inner, 0.0, TWO_PI, tol);
        Estimate {
            value: q.value,
            error: q.error + inner_abs.get() * TWO_PI,
        }
    }

    /// The light technique's probability of landing where the light is seen (its draws
    /// elsewhere score zero).
    fn light_mass(&self) -> f64 {
        match *self {
            Light::Disk { .. } => 1.0,
            Light::Sphere {
                area, radius, dist, ..
            } => {
                if area {
                    0.5 * (1.0 - radius / dist)
                } else {
                    1.0
                }
            }
        }
    }
}

/// A technique's density at a point of the light.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Density {
    Uniform,
    Cosine,
    Light,
    /// `½ cosine + ½ light`.
    Mixture,
}

impl Density {
    fn at(self, p: &Point) -> f64 {
        match self {
            Density::Uniform => {
                if p.cos > 0.0 {
                    1.0 / TWO_PI
                } else {
                    0.0
                }
            }
            Density::Cosine => p.cos.max(0.0) / PI,
            Density::Light => p.light_pdf,
            Density::Mixture => 0.5 * (p.cos.max(0.0) / PI + p.light_pdf),
        }
    }
}

/// The MIS weight of the cosine technique (`a`) against the light technique (`b`).
fn weight_a(power: bool, pa: f64, pb: f64) -> f64 {
    if pa <= 0.0 {
        return 0.0;
    }
    let r = pb / pa;
    if power {
        1.0 / (1.0 + r * r)
    } else {
        1.0 / (1.0 + r)
    }
}

/// A number with its estimated absolute error.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Estimate {
    value: f64,
    error: f64,
}

/// `Var[Z]` of one technique's term, with its error: density `density`, weight `w`, on
/// `light` with `φ = radiance·max(0, n·ω)/e`.
fn term_variance(
    light: &Light,
    density: Density,
    w: &dyn Fn(&Point) -> f64,
    phi: &dyn Fn(&Point) -> f64,
) -> Estimate {
    let mu = light.integral(|p| w(p) * phi(p));
    let exact = |v: f64| Estimate {
        value: v,
        error: 0.0,
    };
    let mass = match density {
        Density::Light => exact(light.light_mass()),
        Density::Mixture => {
            let a = light.integral(|p| Density::Cosine.at(p));
            Estimate {
                value: 0.5 * a.value + 0.5 * light.light_mass(),
                error: 0.5 * a.error,
            }
        }
        _ => light.integral(|p| density.at(p)),
    };
    let m = mu.value;
    let dev = light.integral(|p| {
        let pdf = density.at(p);
        if pdf <= 0.0 {
            return 0.0;
        }
        let z = w(p) * phi(p) / pdf;
        sqr(z - m) * pdf
    });
    let miss = (1.0 - mass.value).max(0.0);
    Estimate {
        value: dev.value + m * m * miss,
        // With `m = μ + δ` in place of `μ` the sum is `E[(Z − m)²] = Var[Z] + δ²` (the
        // mean minimises the expected square): μ's error enters squared.
        error: dev.error + mu.error * mu.error + m * m * mass.error,
    }
}

/// The largest estimated relative error of a theory value; beyond it there is none.
pub const MAX_REL_ERROR: f64 = 1e-6;

/// The exact relative variance per sample `Var[Y]/E²` of `estimator` on a disk or sphere
/// light `case` (see the module documentation); `None` for other cases and estimators, a
/// light that does not light the receiver (`E = 0`), or a value whose estimated relative
/// error exceeds [`MAX_REL_ERROR`] (the rounding floor of a nearly perfect technique on a
/// tiny light).
pub fn light_rel_variance(case: &Case, estimator: &str) -> Option<f64> {
    let (light, e, radiance) = match case {
        Case::Disk(d) => (Light::disk(d)?, d.exact_irradiance(), d.radiance_value()),
        Case::Sphere(s) => {
            let area = estimator == "light-area";
            (
                Light::sphere(s, area),
                s.exact_irradiance(),
                s.radiance_value(),
            )
        }
        _ => return None,
    };
    if !(e.is_finite() && e > 0.0) {
        return None;
    }
    let phi = |p: &Point| radiance * p.cos.max(0.0) / e;
    let one = |_: &Point| 1.0;
    let v = match (case, estimator) {
        (_, "uniform-hemisphere") => term_variance(&light, Density::Uniform, &one, &phi),
        (_, "cosine-hemisphere") => term_variance(&light, Density::Cosine, &one, &phi),
        (_, "light-area") => term_variance(&light, Density::Light, &one, &phi),
        (Case::Sphere(_), "light-solid-angle") => term_variance(&light, Density::Light, &one, &phi),
        (_, "mis-one-sample") => term_variance(&light, Density::Mixture, &one, &phi),
        (_, "mis-balance" | "mis-power") => {
            let power = estimator == "mis-power";
            let wa = |p: &Point| weight_a(power, Density::Cosine.at(p), p.light_pdf);
            let wb = |p: &Point| 1.0 - wa(p);
            let va = term_variance(&light, Density::Cosine, &wa, &phi);
            let vb = term_variance(&light, Density::Light, &wb, &phi);
            Estimate {
                value: va.value + vb.value,
                error: va.error + vb.error,
            }
        }
        _ => return None,
    };
    (v.value.is_finite() && v.error <= MAX_REL_ERROR * v.value.abs()).then_some(v.value.max(0.0))
}

/// `∫_S f dω / E`, which is 1 when the quadrature and the case's closed form agree (a check
/// used by the tests).
pub fn normalisation(case: &Case) -> Option<f64> {
    let (light, e, radiance) = match case {
        Case::Disk(d) => (Light::disk(d)?, d.exact_irradiance(), d.radiance_value()),
        Case::Sphere(s) => (
            Light::sphere(s, false),
            s.exact_irradiance(),
            s.radiance_value(),
        ),
        _ => return None,
    };
    let q = light.integral(|p| radiance * p.cos.max(0.0) / e);
    (q.error <= MAX_REL_ERROR * q.value.abs()).then_some(q.value)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::catalog::cases::build;
    use crate::params::Params;

    fn case(name: &str, pairs: &[&str]) -> Case {
        build(name, &Params::parse(pairs).unwrap()).unwrap()
    }

    /// Off-axis and tilted placements: the quadrature of `f` reproduces the case's exact
    /// irradiance (Howell B-14 for the disk, B-43 for the sphere), and the cone's second
    /// moment its closed form (`SphereLight::cone_sampling_second_moment`).
    #[test]
    fn off_axis_quadrature_matches_the_exact_irradiance() {
        let disks = [
            ["center=0.7,0.2,2", "normal=0,0,-1", "radius=0.5"],
            ["center=1,0,1", "normal=-0.3,0,-1", "radius=0.3"],
            ["center=0,0,1", "normal=0,0,-1", "radius=3"],
            // Cut by the receiver's horizon (the integrand's max(0, n·ω) clips it).
            ["center=1,0,0.1", "normal=-1,0,0", "radius=0.5"],
            ["center=0.8,0.3,-0.15", "normal=-1,-0.2,0.4", "radius=0.6"],
        ];
        for d in disks {
            let c = case("disk", &d);
            let n = normalisation(&c).unwrap();
            assert!((n - 1.0).abs() < 1e-11, "{d:?}: {n}");
        }
        let s = case("sphere", &["center=3,0,4", "radius=1"]);
        assert!((normalisation(&s).unwrap() - 1.0).abs() < 1e-11);
        // Tilted receiver: the cap crosses the horizon.
        let t = case(
            "sphere",
            &["center=0,0,2", "radius=1", "receiver_normal=1,0,0.3"],
        );
        assert!((normalisation(&t).unwrap() - 1.0).abs() < 1e-11);
        let Case::Sphere(sl) = &s else { unreachable!() };
        let e = sl.exact_irradiance();
        let want = sl.cone_sampling_second_moment().unwrap() / (e * e) - 1.0;
        let got = light_rel_variance(&s, "light-solid-angle").unwrap();
        assert!((got / want - 1.0).abs() < 1e-9, "{got} vs {want}");
    }

    /// The MIS limits of a small coaxial disk at distance 1 (Veach 1997, §9.2): the
    /// balance heuristic's rarely hit cosine term adds about `Ω/π ≈ r²` to the relative
    /// variance, the power heuristic's only about `r⁶`; the one-sample mixture tends to 1
    /// (half the draws score about 2, half almost never score).
    #[test]
    fn mis_small_light_limits() {
        for r in [1e-3f64, 1e-2] {
            let rs = format!("radius={r}");
            let disk = case("disk", &["center=0,0,1", "normal=0,0,-1", &rs]);
            let bal = light_rel_variance(&disk, "mis-balance").unwrap();
            assert!((bal / (r * r) - 1.0).abs() < 0.05, "{r}: balance {bal}");
            let pow = light_rel_variance(&disk, "mis-power").unwrap();
            let area = light_rel_variance(&disk, "light-area").unwrap();
            assert!(
                pow < 3.0 * area && pow > 0.5 * area,
                "{r}: power {pow} area {area}"
            );
            let one = light_rel_variance(&disk, "mis-one-sample").unwrap();
            assert!((one - 1.0).abs() < 0.01, "{r}: one-sample {one}");
        }
    }

    #[test]
    fn no_theory_for_other_cases_estimators_or_an_unlit_receiver() {
        let disk = case("disk", &["center=0,0,1", "normal=0,0,-1", "radius=0.5"]);
        assert_eq!(light_rel_variance(&disk, "light-solid-angle"), None);
        assert_eq!(light_rel_variance(&disk, "uniform"), None);
        let back = case("disk", &["center=0,0,1", "normal=0,0,1", "radius=0.5"]);
        assert_eq!(light_rel_variance(&back, "cosine-hemisphere"), None);
        let line = case("sine", &[]);
        assert_eq!(light_rel_variance(&line, "uniform"), None);
    }
}
