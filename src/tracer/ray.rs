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
///
/// Written with selects, not branches, so that it inlines into the wavefront's vector
/// kernels as well as into the per-pixel integrators: every path spawns rays by this one
/// function. `p` must be finite (hit points are).
#[inline(always)]
pub fn offset_ray_origin(p: DVec3, p_error: DVec3, n: DVec3, w: DVec3) -> DVec3 {
    let d = n.abs().dot(p_error);
    let offset = n * d;
    let flip = w.dot(n) < 0.0;
    let offset = DVec3::new(
        if flip { -offset.x } else { offset.x },
        if flip { -offset.y } else { offset.y },
        if flip { -offset.z } else { offset.z },
    );
    let po = p + offset;
    DVec3::new(
        round_away(po.x, offset.x),
        round_away(po.y, offset.y),
        round_away(po.z, offset.z),
    )
}

/// `x` moved one ulp in the direction of `offset` (unchanged where `offset = 0`): for finite
/// `x` exactly `f64::next_up` / `f64::next_down`, computed on the bits by integer selects
/// (the next float of `±0` is the smallest subnormal of the sign of the move).
#[inline(always)]
fn round_away(x: f64, offset: f64) -> f64 {
    debug_assert!(x.is_finite(), "spawned ray origins are finite");
    const SIGN: u64 = 1 << 63;
    let b = x.to_bits();
    let abs = b & !SIGN;
    let positive = b == abs;
    let up = if abs == 0 {
        1
    } else if positive {
        b.wrapping_add(1)
    } else {
        b.wrapping_sub(1)
    };
    let down = if abs == 0 {
        SIGN | 1
    } else if positive {
        b.wrapping_sub(1)
    } else {
        b.wrapping_add(1)
    };
    let r = if offset > 0.0 { up } else { b };
    f64::from_bits(if offset < 0.0 { down } else { r })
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

    /// `round_away` is `f64::next_up` / `next_down`, bit for bit, at zeros of both signs,
    /// subnormals, ±1, the largest finite values and ordinary numbers; would catch a wrong
    /// step at a sign change or at zero.
    #[test]
    fn round_away_is_next_up_and_next_down() {
        let xs = [
            0.0,
            -0.0,
            f64::from_bits(1),
            -f64::from_bits(1),
            f64::MIN_POSITIVE,
            -f64::MIN_POSITIVE,
            1.0,
            -1.0,
            -7.25,
            3e5,
            f64::MAX,
            f64::MIN,
        ];
        for x in xs {
            assert_eq!(
                round_away(x, 1.0).to_bits(),
                x.next_up().to_bits(),
                "{x} up"
            );
            assert_eq!(
                round_away(x, -1.0).to_bits(),
                x.next_down().to_bits(),
                "{x} down"
            );
            assert_eq!(round_away(x, 0.0).to_bits(), x.to_bits(), "{x} stays");
        }
    }
}
