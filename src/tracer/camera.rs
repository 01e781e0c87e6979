//! A pinhole camera: look-at placement, vertical field of view, box pixel filter.

use super::ray::Ray;
use crate::error::{ParamError, direction, finite_vec3, in_range};
use glam::{DVec2, DVec3};

/// A pinhole camera with a box filter: pixel `(x, y)` (`y` down from the top row) sees the
/// directions through the image-plane square `[x, x+1) × [y, y+1)`, sampled uniformly by a
/// jitter `u ∈ [0,1)²`.
///
/// # Example
///
/// ```
/// use glam::{DVec2, DVec3};
/// use mclab::tracer::camera::Camera;
/// let c = Camera::look_at(DVec3::ZERO, DVec3::Y, DVec3::Z, 90.0, 2, 2).unwrap();
/// // The corner between the four pixels is the view direction.
/// let r = c.generate_ray(1, 1, DVec2::ZERO);
/// assert!((r.d - DVec3::Y).length() < 1e-15);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// Eye (the pinhole).
    pub eye: DVec3,
    /// Unit view direction.
    pub forward: DVec3,
    /// Unit right vector, scaled by `tan(fov/2)·aspect`.
    right: DVec3,
    /// Unit image-up vector, scaled by `tan(fov/2)`.
    up: DVec3,
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// `2/width` and `2/height`: pixel coordinates to `[-1, 1]` by one multiplication.
    inv_size: DVec2,
}

/// The largest image side accepted.
pub const MAX_RESOLUTION: u32 = 16384;

impl Camera {
    /// A camera at `eye` looking at `look_at`, with `up` giving the image's upward direction,
    /// vertical field of view `fov_deg` in `(0, 180)` degrees.
    pub fn look_at(
        eye: DVec3,
        look_at: DVec3,
        up: DVec3,
        fov_deg: f64,
        width: u32,
        height: u32,
    ) -> Result<Camera, ParamError> {
        let eye = finite_vec3("eye", eye)?;
        let look_at = finite_vec3("look_at", look_at)?;
        let forward = direction("look_at", look_at - eye)
            .map_err(|_| ParamError::new("look_at", "a point different from eye", "eye"))?;
        let up = direction("up", up)?;
        let right = direction("up", forward.cross(up))
            .map_err(|_| ParamError::new("up", "not parallel to look_at − eye", "parallel"))?;
        let up = right.cross(forward);
        if !(fov_deg.is_finite() && fov_deg > 0.0 && fov_deg < 180.0) {
            return Err(ParamError::new("fov_deg", "in (0, 180)", fov_deg));
        }
        for (name, v) in [("width", width), ("height", height)] {
            in_range(name, v as f64, 1.0, MAX_RESOLUTION as f64)?;
        }
        let tan_half = (0.5 * fov_deg.to_radians()).tan();
        let aspect = width as f64 / height as f64;
        Ok(Camera {
            eye,
            forward,
            right: right * tan_half * aspect,
            up: up * tan_half,
            width,
            height,
            inv_size: DVec2::new(2.0 / width as f64, 2.0 / height as f64),
        })
    }

    /// The ray through pixel `(x, y)` at jitter `u ∈ [0,1)²` (`u.x` across, `u.y` down).
    #[inline]
    pub fn generate_ray(&self, x: u32, y: u32, u: DVec2) -> Ray {
        self.ray_through(x as f64, y as f64, u)
    }

    /// [`Camera::generate_ray`] with the pixel's column and row given as `f64` (exact
    /// integers): the same ray, bit for bit, for loops over many pixels at once.
    #[inline(always)]
    pub fn ray_through(&self, x: f64, y: f64, u: DVec2) -> Ray {
        let sx = (x + u.x) * self.inv_size.x - 1.0;
        let sy = 1.0 - (y + u.y) * self.inv_size.y;
        let d = self.forward + self.right * sx + self.up * sy;
        Ray::new(self.eye, d.normalize())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn center_and_corners() {
        let c = Camera::look_at(DVec3::ZERO, DVec3::Y, DVec3::Z, 90.0, 4, 2).unwrap();
        let r = c.generate_ray(2, 1, DVec2::ZERO);
        assert!((r.d - DVec3::Y).length() < 1e-15);
        // Top-left corner: left (−x), up (+z); 90° vertical, aspect 2.
        let r = c.generate_ray(0, 0, DVec2::ZERO);
        let expected = DVec3::new(-2.0, 1.0, 1.0).normalize();
        assert!((r.d - expected).length() < 1e-15, "{:?}", r.d);
    }

    #[test]
    fn rejects_bad_parameters() {
        let ok = |fov, w, h, up| Camera::look_at(DVec3::ZERO, DVec3::Y, up, fov, w, h);
        assert!(ok(45.0, 8, 8, DVec3::Z).is_ok());
        assert!(ok(180.0, 8, 8, DVec3::Z).is_err());
        assert!(ok(45.0, 0, 8, DVec3::Z).is_err());
        assert!(ok(45.0, 8, 8, DVec3::Y).is_err());
        assert!(Camera::look_at(DVec3::ZERO, DVec3::ZERO, DVec3::Z, 45.0, 8, 8).is_err());
    }
}
