//! Disk lights in any placement against the receiver's horizon: the exact irradiance is
//! finite, non-negative and at most `πL` wherever the case accepts the disk, zero for a disk
//! wholly below the horizon, and positive for one cut by it (properties, proptest).

use glam::DVec3;
use mclab::case::DiskLight;
use proptest::prelude::*;

fn vec3() -> impl Strategy<Value = DVec3> {
    (-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0).prop_map(|(x, y, z)| DVec3::new(x, y, z))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    /// Any accepted placement: `0 ≤ E ≤ πL`, finite; `E = 0` when the disk is wholly below
    /// the horizon; `E > 0` when its emitting side faces the origin and part of it is above.
    #[test]
    fn exact_irradiance_is_bounded(
        c in vec3(),
        m in vec3(),
        n in vec3(),
        log_r in -7.0f64..4.0,
        l in 0.1f64..10.0,
    ) {
        let r = 10f64.powf(log_r) * c.length();
        let Ok(d) = DiskLight::new(c, m, r, l, n) else { return Ok(()); };
        let e = d.exact_irradiance();
        prop_assert!(e.is_finite() && e >= 0.0 && e <= std::f64::consts::PI * l, "{e}");
        let (m, n) = (d.normal(), d.receiver_normal());
        let reach = r * n.cross(m).length();
        if n.dot(c) + reach <= 0.0 {
            prop_assert_eq!(e, 0.0);
        }
        // Comfortably above in part, and facing the origin: lit.
        if d.faces_origin() && n.dot(c) + reach > 1e-3 * c.length() {
            prop_assert!(e > 0.0, "{e}");
        }
    }
}
