//! Gauss–Legendre nodes and weights.

/// The `n`-point Gauss–Legendre rule on `[−1, 1]` as `(node, weight)` pairs: the roots of
/// `Pₙ` by Newton's method on the three-term recurrence `k Pₖ = (2k − 1) x Pₖ₋₁ − (k − 1) Pₖ₋₂`
/// from Tricomi's initial guesses `cos(π(i + ¾)/(n + ½))`, and the weights
/// `2/((1 − x²) Pₙ′(x)²)` (Abramowitz and Stegun 25.4.29). Largest node first.
pub fn legendre_nodes(n: usize) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, x);
            for k in 2..=n {
                let kf = k as f64;
                let p2 = ((2.0 * kf - 1.0) * x * p1 - (kf - 1.0) * p0) / kf;
                p0 = p1;
                p1 = p2;
            }
            dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
            let dx = p1 / dp;
            x -= dx;
            if dx.abs() < 1e-16 {
                break;
            }
        }
        out.push((x, 2.0 / ((1.0 - x * x) * dp * dp)));
    }
    out
}
