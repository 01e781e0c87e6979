//! Direction and point sampling for materials and lights, on the shared warps of
//! [`crate::warp`] (no copies here: every sampler is a warp, moved to world space).

use super::shape::Shape;
use crate::error::ParamError;
use crate::math::Frame;
use crate::warp::Warp;
use crate::warp::disk::{DiskArea, UniformDiskPolar};
use crate::warp::hemisphere::{CosineHemisphere, CosineHemisphereInversion, UniformHemisphere};
use crate::warp::lobe::CosinePowerLobe;
use crate::warp::rectangle::UniformParallelogram;
use crate::warp::sphere::{SphereArea, SphereSolidAngle, UniformSphere};
use crate::warp::triangle::UniformTriangle;
use glam::{DVec2, DVec3};

/// A cosine-weighted direction about the unit normal `n` and its solid-angle density
/// `cos θ/π`, by [`CosineHemisphereInversion`]: the same density as Malley's method
/// ([`CosineHemisphere`]) without its division, wedge branch and second square root.
/// Always inlined (as are the warp and the frame), so that the wavefront's vector kernels
/// call it as the per-pixel integrators do.
#[inline(always)]
pub fn cosine_hemisphere(n: DVec3, u: DVec2) -> (DVec3, f64) {
    let s = CosineHemisphereInversion.sample(u);
    (Frame::from_z(n).from_local(s.x), s.pdf)
}

/// The density of [`cosine_hemisphere`] at a direction with `cos θ = cos_theta`.
#[inline]
pub fn cosine_hemisphere_pdf(cos_theta: f64) -> f64 {
    let c = cos_theta.clamp(-1.0, 1.0);
    CosineHemisphere.pdf(DVec3::new(crate::math::safe_sqrt(1.0 - c * c), 0.0, c))
}

/// A uniform direction on the hemisphere about `n` ([`UniformHemisphere`]) and its
/// density `1/(2π)`.
#[inline]
pub fn uniform_hemisphere(n: DVec3, u: DVec2) -> (DVec3, f64) {
    let s = UniformHemisphere.sample(u);
    (Frame::from_z(n).from_local(s.x), s.pdf)
}

/// The Phong lobe `(e+1)/(2π)·cosᵉα` about the unit `axis` ([`CosinePowerLobe`]).
#[inline]
pub fn lobe(exponent: f64, axis: DVec3) -> Option<CosinePowerLobe> {
    CosinePowerLobe::new(exponent, axis).ok()
}

/// A uniform direction on the unit sphere ([`UniformSphere`]) and its density `1/(4π)`.
#[inline]
pub fn uniform_sphere(u: DVec2) -> (DVec3, f64) {
    let s = UniformSphere.sample(u);
    (s.x, s.pdf)
}

/// The cone of directions from `p` toward a sphere ([`SphereSolidAngle`]); `None` when `p`
/// is inside or the cone is too narrow to represent (the caller falls back to area
/// sampling).
#[inline]
pub fn sphere_cone(center: DVec3, radius: f64, p: DVec3) -> Option<SphereSolidAngle> {
    SphereSolidAngle::new(p, center, radius).ok()
}

/// Uniform area sampling of an emitting shape, built once per light.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AreaSampler {
    /// [`SphereArea`].
    Sphere(SphereArea),
    /// [`DiskArea`] (its plane's frame and density), sampled by the polar map
    /// ([`UniformDiskPolar`]: a square root and an azimuth, no division or wedge branch).
    Disk {
        /// The disk.
        disk: DiskArea,
        /// The polar map of a disk of the same radius.
        polar: UniformDiskPolar,
        /// The disk's center and in-plane axes (`disk.frame().x`, `.y`).
        axes: [DVec3; 3],
    },
    /// [`UniformParallelogram`].
    Parallelogram(UniformParallelogram),
    /// [`UniformTriangle`].
    Triangle(UniformTriangle),
}

impl AreaSampler {
    /// The area sampler of `shape`.
    pub fn new(shape: &Shape) -> Result<AreaSampler, ParamError> {
        Ok(match *shape {
            Shape::Sphere { center, radius, .. } => {
                AreaSampler::Sphere(SphereArea::new(center, radius)?)
            }
            Shape::Disk { center, n, radius } => {
                let disk = DiskArea::new(center, n, radius)?;
                let f = disk.frame();
                AreaSampler::Disk {
                    disk,
                    polar: UniformDiskPolar::new(radius)?,
                    axes: [disk.center(), f.x, f.y],
                }
            }
            Shape::Rectangle {
                center,
                edge_u,
                edge_v,
                ..
            } => AreaSampler::Parallelogram(UniformParallelogram::new(center, edge_u, edge_v)?),
            Shape::Triangle { p, .. } => {
                AreaSampler::Triangle(UniformTriangle::new(p[0], p[1], p[2])?)
            }
        })
    }

    /// A uniform point and its area density `1/A`.
    #[inline]
    pub fn sample(&self, u: DVec2) -> (DVec3, f64) {
        let s = match self {
            AreaSampler::Sphere(w) => w.sample(u),
            AreaSampler::Disk { polar, axes, .. } => return disk_point(polar, axes, u),
            AreaSampler::Parallelogram(w) => w.sample(u),
            AreaSampler::Triangle(w) => w.sample(u),
        };
        (s.x, s.pdf)
    }

    /// The area density `1/A`.
    #[inline]
    pub fn pdf_area(&self) -> f64 {
        match self {
            AreaSampler::Sphere(w) => 1.0 / w.area(),
            AreaSampler::Disk { disk, .. } => 1.0 / disk.area(),
            AreaSampler::Parallelogram(w) => 1.0 / w.area(),
            AreaSampler::Triangle(w) => 1.0 / w.area(),
        }
    }
}

/// A uniform point on a disk and its area density `1/(πr²)`: the polar map `polar`
/// ([`UniformDiskPolar`]: `r·√u₀`, azimuth `2π·u₁`) placed by `axes = [center, x, y]` (the
/// disk's center and in-plane axes). [`AreaSampler::sample`]'s disk arm, and the wavefront's
/// disk-light sample: one definition, always inlined into both.
#[inline(always)]
pub fn disk_point(polar: &UniformDiskPolar, axes: &[DVec3; 3], u: DVec2) -> (DVec3, f64) {
    let s = polar.sample(u);
    let [c, x, y] = *axes;
    (c + s.x.x * x + s.x.y * y, s.pdf)
}
