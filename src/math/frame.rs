//! Orthonormal frames: local z-up coordinates about a unit normal.

use glam::DVec3;

/// A right-handed orthonormal basis `(x, y, z)`; local coordinates are z-up.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    /// Local +x in world coordinates.
    pub x: DVec3,
    /// Local +y in world coordinates.
    pub y: DVec3,
    /// Local +z (the normal) in world coordinates.
    pub z: DVec3,
}

impl Frame {
    /// The identity frame.
    pub const IDENTITY: Frame = Frame {
        x: DVec3::X,
        y: DVec3::Y,
        z: DVec3::Z,
    };

    /// A frame whose +z is the unit vector `n`, by the branchless construction of
    /// Duff et al. 2017 ("Building an orthonormal basis, revisited", JCGT 6(1)).
    /// `n` must be of unit length. Always inlined: the tracer's vector kernels call it.
    #[inline(always)]
    pub fn from_z(n: DVec3) -> Frame {
        debug_assert!(
            (n.length() - 1.0).abs() < 1e-9,
            "Frame::from_z needs a unit vector"
        );
        let sign = 1.0f64.copysign(n.z);
        let a = -1.0 / (sign + n.z);
        let b = n.x * n.y * a;
        let x = DVec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x);
        let y = DVec3::new(b, sign + n.y * n.y * a, -n.y);
        Frame { x, y, z: n }
    }

    /// World vector `v` in local coordinates.
    #[inline]
    pub fn to_local(&self, v: DVec3) -> DVec3 {
        DVec3::new(v.dot(self.x), v.dot(self.y), v.dot(self.z))
    }

    /// Local vector `v` in world coordinates.
    #[inline(always)]
    pub fn from_local(&self, v: DVec3) -> DVec3 {
        self.x * v.x + self.y * v.y + self.z * v.z
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_are_orthonormal_and_right_handed() {
        for n in [
            DVec3::Z,
            -DVec3::Z,
            DVec3::X,
            DVec3::new(1.0, 2.0, -3.0).normalize(),
            DVec3::new(1e-12, 0.0, -1.0).normalize(),
        ] {
            let f = Frame::from_z(n);
            assert!((f.x.length() - 1.0).abs() < 1e-14);
            assert!((f.y.length() - 1.0).abs() < 1e-14);
            assert!(f.x.dot(f.y).abs() < 1e-14 && f.x.dot(f.z).abs() < 1e-14);
            assert!((f.x.cross(f.y) - f.z).length() < 1e-14);
            let v = DVec3::new(0.3, -0.2, 0.9);
            assert!((f.to_local(f.from_local(v)) - v).length() < 1e-14);
        }
    }
}
