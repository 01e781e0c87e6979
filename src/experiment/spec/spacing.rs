//! Sweeps spread over a range: equally spaced in `x` or in `ln x`, both ends exact.

/// `points` values from `from` to `to` (both included), equally spaced in `ln x`; the ends
/// are exact.
pub fn log_space(from: f64, to: f64, points: usize) -> Vec<f64> {
    if points == 1 {
        return vec![from];
    }
    let (a, b) = (from.ln(), to.ln());
    (0..points)
        .map(|i| match i {
            0 => from,
            i if i + 1 == points => to,
            i => (a + (b - a) * i as f64 / (points - 1) as f64).exp(),
        })
        .collect()
}

/// `points` values from `from` to `to` (both included), equally spaced; the ends are exact.
pub fn lin_space(from: f64, to: f64, points: usize) -> Vec<f64> {
    if points == 1 {
        return vec![from];
    }
    (0..points)
        .map(|i| match i {
            0 => from,
            i if i + 1 == points => to,
            i => crate::math::lerp(i as f64 / (points - 1) as f64, from, to),
        })
        .collect()
}
