//! Changes of measure between densities.

/// The solid-angle density of a point sampled with area density `pdf_area`, seen at squared
/// distance `dist2` with `cos = |cos θ′|` between the surface's normal and the direction to
/// the viewer: `pdf_area·d²/|cos θ′|` (pbrt-v4 §4.2.3, the change of variables
/// `dω = |cos θ′| dA / d²`). `0` when the surface is seen edge-on or from distance zero (or
/// `cos` is NaN), where no finite density exists.
///
/// # Example
///
/// ```
/// use mclab::math::area_to_solid_angle;
/// assert_eq!(area_to_solid_angle(0.5, 4.0, 0.5), 4.0);
/// assert_eq!(area_to_solid_angle(0.5, 4.0, 0.0), 0.0);
/// ```
#[inline]
pub fn area_to_solid_angle(pdf_area: f64, dist2: f64, cos: f64) -> f64 {
    if cos > 0.0 && dist2 > 0.0 {
        pdf_area * dist2 / cos
    } else {
        0.0
    }
}
