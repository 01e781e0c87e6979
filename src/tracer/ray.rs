//! Rays, and spawning new rays from surface points without self-intersection.

use glam::DVec3;

/// A ray `o + t·d`, `t > 0`; `d` is of unit length.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ray {
    /// Origin.
    pub o: DVec3,
    /// Unit direction.
    pub d: DVec3,
}

impl Ray {
    /// The ray from `o` along the unit vector `d`.
    #[inline]
    pub fn new(o: DVec3, d: DVec3) -> Ray {
        debug_assert!((d.length() - 1.0).abs() < 1e-9, "ray directions are unit");
        Ray { o, d }
    }

    /// The point at parameter `t`.
    #[inline]
    pub fn at(&self, t: f64) -> DVec3 {
        self.o + self.d * t
    }
}

/// Relative error bound of a hit point: every shape computes its hit point with an absolute
/// error below `P_ERROR_REL · max(|p|∞, |c|∞)` per component (`c` a reference point of the
/// shape: its center or a vertex). Intersection routines re-project the hit point onto the
/// surface, so a handful of roundings remain; 32 ε leaves a wide margin, and
/// `tests::spawned_rays_never_rehit_their_surface` checks it at magnitudes up to 10⁴.
pub const P_ERROR_REL: f64 = 32.0 * f64::EPSILON;

/// The origin for a ray leaving the surface point `p` (geometric normal `n`, absolute error
/// bound `p_error` per component) in direction `w`: `p` moved along `±n` by
/// `|n|·p_error`, to the side `w` points to, each component rounded away from `p`
/// (pbrt-v4 §6.8.6, "Robust spawned ray origins").
#[inline(always)]
pub fn offset_ray_origin(p: DVec3, p_error: DVec3, n: DVec3, w: DVec3) -> DVec3 {
    let d = n.abs().dot(p_error);
    let mut offset = n * d;
    if w.dot(n) < 0.0 {
        offset = -offset;
    }
    let po = p + offset;
    DVec3::new(
        round_away(po.x, offset.x),
        round_away(po.y, offset.y),
        round_away(po.z, offset.z),
    )
}

/// `x` moved one ulp in the direction of `offset` (unchanged where `offset = 0`).
#[inline]
fn round_away(x: f64, offset: f64) -> f64 {
    if offset > 0.0 {
        x.next_up()
    } else if offset < 0.0 {
        x.next_down()
    } else {
        x
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn offset_moves_to_the_side_of_w() {
        let p = DVec3::new(1.0, 2.0, 0.0);
        let e = DVec3::splat(1e-15);
        let up = offset_ray_origin(p, e, DVec3::Z, DVec3::new(0.0, 0.3, 1.0).normalize());
        let down = offset_ray_origin(p, e, DVec3::Z, DVec3::new(0.0, 0.3, -1.0).normalize());
        assert!(up.z > 0.0 && down.z < 0.0);
        assert_eq!((up.x, up.y), (p.x, p.y));
    }
}
