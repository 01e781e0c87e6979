//! Analytic cases: integrals with exact answers.
//!
//! Cases know nothing of warps, estimators or statistics: each is geometry, an exact value
//! and its integrand.
//!
//! - Light cases ([`DiskLight`], [`SphereLight`], [`PolygonLight`], [`Sky`]): the irradiance
//!   `E = ∫ L(ω)·max(0, n·ω) dω` at the origin on a receiver of unit normal `n`, from a
//!   one-sided, uniformly emitting Lambertian light of radiance `L`; `E = π·L·F` with `F`
//!   the view factor. All implement [`LightCase`].
//! - [`CosinePower`]: `∫_{H²} cosⁿθ dω = 2π/(n+1)`.
//! - [`Line1D`]: one-dimensional integrals (`power`, `sine`, `bump`, `exp`, `step`, `square`).

pub mod disk;
mod disk_segment;
pub mod line;
pub mod lobe;
pub mod polygon;
pub mod sky;
pub mod sphere;

pub use disk::DiskLight;
pub use line::Line1D;
pub use lobe::CosinePower;
pub use polygon::PolygonLight;
pub use sky::Sky;
pub use sphere::SphereLight;

use crate::error::ParamError;
use glam::DVec3;

/// The largest radiance a light case accepts.
///
/// Every accepted input gives finite answers: the exact irradiance is at most `2π·L`, and an
/// estimator's second moment is `L²` times a factor of the geometry alone, so `L ≤ 10³⁰`
/// leaves about `10²⁴⁸` of the `f64` range to that factor (a light-area estimate of a
/// light `10⁻⁷` of its distance away has one near `10²⁸`). Radiances near `f64::MAX` would
/// overflow the exact value itself (`π·L`) and the sums of squares.
pub const MAX_RADIANCE: f64 = 1e30;

/// Checks a light case's radiance: finite, `≥ 0` and `≤` [`MAX_RADIANCE`].
pub(crate) fn checked_radiance(value: f64) -> Result<f64, ParamError> {
    if value.is_finite() && (0.0..=MAX_RADIANCE).contains(&value) {
        Ok(value)
    } else {
        Err(ParamError::new(
            "radiance",
            "finite, >= 0 and <= 1e30 (larger radiances overflow the estimators' sums of squares)",
            format!("{value:e}"),
        ))
    }
}

/// Where a ray from the origin meets a light's surface.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LightHit {
    /// Distance from the origin along the (unit) direction.
    pub distance: f64,
    /// The point hit.
    pub point: DVec3,
    /// Cosine between the light's emitting normal and the direction back to the origin:
    /// `> 0` on the emitting side.
    pub cos_light: f64,
}

/// The common interface of the light cases: irradiance at the origin on a receiver of unit
/// normal `n` from a one-sided Lambertian emitter of radiance `L`.
pub trait LightCase {
    /// The exact irradiance `E = ∫ L(ω)·max(0, n·ω) dω` (not the view factor).
    fn exact_irradiance(&self) -> f64;
    /// The radiance arriving at the origin from unit direction `wi`: `L` if the ray hits the
    /// emitting side, else `0`.
    fn radiance(&self, wi: DVec3) -> f64;
    /// The first intersection of the ray from the origin along unit direction `wi`.
    fn intersect(&self, wi: DVec3) -> Option<LightHit>;
    /// The solid angle the light subtends at the origin (geometric: unclipped by the
    /// horizon, whichever side faces the origin).
    fn solid_angle(&self) -> f64;
    /// The receiver's unit normal `n`.
    fn receiver_normal(&self) -> DVec3;
    /// The emitted radiance `L`.
    fn radiance_value(&self) -> f64;
    /// The integrand `L(ω)·max(0, n·ω)` at unit direction `wi`.
    fn integrand(&self, wi: DVec3) -> f64 {
        self.radiance(wi) * self.receiver_normal().dot(wi).max(0.0)
    }
    /// The case's integrand and ray test as a [`Kernel`]: a `Copy` value whose methods give
    /// the same bits as [`LightCase::integrand`] and [`LightCase::intersect`], for loops over
    /// a batch of directions (branch-free where [`LightKernel::SELECTS`]; a polygon of more
    /// than [`polygon::KERNEL_MAX_VERTICES`] vertices walks its edges). `None` where the case
    /// has none; such cases run point by point.
    fn kernel(&self) -> Option<Kernel<'_>> {
        None
    }
}

/// The ray test of a [`LightKernel`]: [`LightCase::intersect`] without the `Option`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KernelHit {
    /// Whether the ray meets the light's surface (`intersect` is `Some`).
    pub hit: bool,
    /// The distance to the surface along the direction (meaningful where `hit`).
    pub distance: f64,
    /// [`LightHit::cos_light`] (meaningful where `hit`).
    pub cos_light: f64,
}

impl KernelHit {
    /// No surface is met: the test of a case without one (a sky, a lobe).
    pub const MISS: KernelHit = KernelHit {
        hit: false,
        distance: 0.0,
        cos_light: 0.0,
    };
}

/// A light case's geometry as a `Copy` value with branch-free methods (selects, no early
/// returns), so that a loop over a batch of directions vectorises, or, where
/// [`LightKernel::SELECTS`] is `false`, the case's scalar code; each is the one definition
/// its case's scalar methods call too.
pub trait LightKernel: Copy + Send + Sync {
    /// Whether the methods are branch-free, so that a loop over them vectorises: `false` for
    /// a kernel that walks a variable number of edges ([`polygon::PolygonEdges`]).
    const SELECTS: bool = true;
    /// The integrand `L(ω)·max(0, n·ω)` at unit direction `wi`, the bits of
    /// [`LightCase::integrand`].
    fn integrand(&self, wi: DVec3) -> f64;
    /// The ray from the origin along unit `wi` against the light, the decision and numbers
    /// of [`LightCase::intersect`].
    fn hit(&self, wi: DVec3) -> KernelHit;
}

/// The [`LightKernel`] of a case, one variant per kind of case that has one.
///
/// A kernel is made once per batch and matched once, outside the batch's loop; the
/// polygon's, its vertices inline, is the largest by far; boxing it would make `Kernel`
/// (and every batch loop's case value) non-`Copy`.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Kernel<'a> {
    /// A disk light.
    Disk(disk::DiskKernel),
    /// A sphere light.
    Sphere(sphere::SphereKernel),
    /// A uniform sky.
    Sky(sky::SkyKernel),
    /// The cosine-power integrand `cosⁿθ` about +z ([`CosinePower`]).
    CosinePower(CosinePower),
    /// A polygon light of at most [`polygon::KERNEL_MAX_VERTICES`] vertices.
    Polygon(polygon::PolygonKernel),
    /// A polygon light of more vertices: the walk over its edges.
    Edges(polygon::PolygonEdges<'a>),
}

/// Implements [`LightCase`] by delegating to the type's inherent methods of the same names.
macro_rules! delegate_light_case {
    ($t:ty) => {
        impl $crate::case::LightCase for $t {
            fn exact_irradiance(&self) -> f64 {
                <$t>::exact_irradiance(self)
            }
            fn radiance(&self, wi: glam::DVec3) -> f64 {
                <$t>::radiance(self, wi)
            }
            fn intersect(&self, wi: glam::DVec3) -> Option<$crate::case::LightHit> {
                <$t>::intersect(self, wi)
            }
            fn solid_angle(&self) -> f64 {
                <$t>::solid_angle(self)
            }
            fn receiver_normal(&self) -> glam::DVec3 {
                <$t>::receiver_normal(self)
            }
            fn radiance_value(&self) -> f64 {
                <$t>::radiance_value(self)
            }
            fn kernel(&self) -> Option<$crate::case::Kernel<'_>> {
                <$t>::kernel(self)
            }
        }
    };
}
pub(crate) use delegate_light_case;

/// `∫_cap max(0, n·ω) dω` over a spherical cap of half-angle `α < π/2` whose axis makes the
/// angle `θ` with the unit normal `n`; arguments are `sin²α`, `cos α`, `cos θ`, `sin θ ≥ 0`.
///
/// Shared by the sphere (Howell B-39 and B-43) and the coaxial disk (Howell B-12 and B-13):
/// the irradiance of a uniform Lambertian emitter depends only on the set of directions it
/// covers, and both cover a circular cone.
///
/// - Wholly above the horizon (`cos θ ≥ sin α`): `π sin²α cos θ`.
/// - Wholly below (`cos θ ≤ −sin α`): `0`.
/// - Straddling: with `P = sin α sin θ − cos α cos θ = −cos(θ+α) ≥ 0` and
///   `Q = sin α sin θ + cos α cos θ = cos(θ−α) ≥ 0`, both formed with one rounding
///   ([`crate::math::difference_of_products`]), and `k = √(PQ)`,
///   `G = sin²α cos θ · atan2(k, −cos α cos θ) − cos α · k + atan2(k, cos α)`.
///   This is Howell's B-43 (sphere partly below the horizon) rewritten with `atan2` for the
///   `acos` of the catalogue (`acos y`, `y = −cot α cot θ`, becomes `atan2(k, −cos α cos θ)`),
///   so no argument leaves `[−1, 1]` and both transitions are continuous: at
///   `θ = π/2 − α` (`P = 0`) it equals `π sin²α cos θ`, at `θ = π/2 + α` (`Q = 0`) it is `0`.
///   Near `θ = π/2 + α` the value is `O(ε^{5/2})` in `ε = π/2 + α − θ` while these three
///   terms are `O(ε^{1/2})`; there (`k < 0.1·cos α·|cos θ|`) a series is used instead, its
///   cancelling leading coefficient formed from `PQ` exactly (see the code), so small values
///   keep their relative accuracy.
pub(crate) fn cap_cosine_integral(
    sin2_alpha: f64,
    cos_alpha: f64,
    cos_theta: f64,
    sin_theta: f64,
) -> f64 {
    use crate::math::{PI, difference_of_products, safe_sqrt, sum_of_products};
    let sin_alpha = safe_sqrt(sin2_alpha);
    if cos_theta >= sin_alpha {
        return PI * sin2_alpha * cos_theta;
    }
    if cos_theta <= -sin_alpha {
        return 0.0;
    }
    let p = difference_of_products(sin_alpha, sin_theta, cos_alpha, cos_theta).max(0.0);
    let q = sum_of_products(sin_alpha, sin_theta, cos_alpha, cos_theta).max(0.0);
    let k = (p * q).sqrt();
    let c = -cos_theta;
    if c > 0.0 && k < 0.1 * cos_alpha * c {
        // Near θ = π/2 + α. With u = k/cos α and x = u/c (c = −cos θ), the closed form is
        // `atan u − cos²α·u − sin²α·c·atan(u/c)`; expanding both `atan`s, the linear terms
        // cancel exactly and the rest is `c Σ_{j≥1} (−1)ʲ x^{2j+1} D_j/(2j+1)` with
        // `D_j = c^{2j} − sin²α`, whose first, cancelling `D_1 = cos²θ − sin²α = −PQ` is
        // formed from `P` and `Q` exactly. `x < 0.1`, so 14 terms reach rounding level.
        let x = k / (cos_alpha * c);
        let x2 = x * x;
        let c2 = c * c;
        let mut xp = x * x2; // x^{2j+1}
        let mut cp = c2; // c^{2j}
        let mut sum = x * x2 * p * q / 3.0; // j = 1: −x³ D_1/3
        let mut sign = 1.0;
        for j in 2..16 {
            xp *= x2;
            cp *= c2;
            sum += sign * xp * (cp - sin2_alpha) / (2 * j + 1) as f64;
            sign = -sign;
        }
        return (c * sum).clamp(0.0, PI * sin2_alpha);
    }
    let g = sin2_alpha * cos_theta * k.atan2(-cos_alpha * cos_theta) - cos_alpha * k
        + k.atan2(cos_alpha);
    g.clamp(0.0, PI * sin2_alpha)
}

/// The angle's cosine and sine between unit vectors `a` and `b`, the sine from `|a × b|`
/// (accurate near 0 and π).
#[inline]
pub(crate) fn cos_sin_between(a: DVec3, b: DVec3) -> (f64, f64) {
    (a.dot(b).clamp(-1.0, 1.0), a.cross(b).length().min(1.0))
}
