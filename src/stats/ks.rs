//! Kolmogorov–Smirnov tests: one sample against `U(0, 1)` (for p-values of a family of tests)
//! and two samples against each other.

/// A Kolmogorov–Smirnov statistic `D` and its upper-tail p-value `P(Dₙ ≥ D)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KsResult {
    /// `D = supₓ |Fₙ(x) − F(x)|`.
    pub statistic: f64,
    /// `P(Dₙ ≥ D)` under the null.
    pub p_value: f64,
}

/// Largest `n` for which the p-value is exact (Marsaglia, Tsang, Wang 2003).
pub const KS_EXACT_MAX_N: usize = 1000;

/// One-sample Kolmogorov–Smirnov test of `p_values` against `U(0, 1)`.
///
/// # Formula
/// `D = maxᵢ max(i/n − x₍ᵢ₎, x₍ᵢ₎ − (i−1)/n)` over the sorted sample. The p-value is
/// `1 − P(Dₙ < D)` with `P(Dₙ < D)` exact by Marsaglia, Tsang and Wang's matrix power[^mtw]
/// when `n ≤ 1000` and `n·D² < 7.24`; otherwise (large `n`, or far in the tail where
/// `p < 10⁻⁶`) by Kolmogorov's limit series `P(√n·D > t) = 2 Σₖ (−1)^(k−1) e^(−2k²t²)` at
/// Stephens' corrected `t = D·(√n + 0.12 + 0.11/√n)`[^stephens].
///
/// Values outside `[0, 1]` are clamped; a NaN counts as the value `1` seen too early
/// (it gives a large `D`). An empty input gives `D = 0`, `p = 1`.
///
/// # Example
/// ```
/// use mclab::stats::ks::ks_uniform;
/// let evenly: Vec<f64> = (0..100).map(|i| (i as f64 + 0.5) / 100.0).collect();
/// assert!(ks_uniform(&evenly).p_value > 0.999);
/// let bunched: Vec<f64> = (0..100).map(|i| i as f64 / 1000.0).collect();
/// assert!(ks_uniform(&bunched).p_value < 1e-10);
/// ```
///
/// [^mtw]: Marsaglia, Tsang, Wang 2003, "Evaluating Kolmogorov's distribution", J. Stat.
///     Softw. 8(18).
/// [^stephens]: Stephens 1970, "Use of the Kolmogorov–Smirnov, Cramér–von Mises and related
///     statistics without extensive tables", J. R. Statist. Soc. B 32(1).
pub fn ks_uniform(p_values: &[f64]) -> KsResult {
    let n = p_values.len();
    if n == 0 {
        return KsResult {
            statistic: 0.0,
            p_value: 1.0,
        };
    }
    let mut x: Vec<f64> = p_values
        .iter()
        .map(|&p| if p.is_nan() { 1.0 } else { p.clamp(0.0, 1.0) })
        .collect();
    x.sort_by(f64::total_cmp);
    let nf = n as f64;
    let d = x
        .iter()
        .enumerate()
        .map(|(i, &xi)| ((i + 1) as f64 / nf - xi).max(xi - i as f64 / nf))
        .fold(0.0, f64::max);
    KsResult {
        statistic: d,
        p_value: ks_p_value(n, d),
    }
}

/// Two-sample Kolmogorov–Smirnov test: `D = supₓ |Fₙ(x) − Gₘ(x)|`, p-value from Kolmogorov's
/// limit series at the effective size `nₑ = n·m/(n + m)` with Stephens' correction (accurate
/// for `nₑ ≳ 30`; conservative ties are not corrected). NaNs sort last.
///
/// # Example
/// ```
/// use mclab::stats::ks::ks_two_sample;
/// let a: Vec<f64> = (0..500).map(|i| i as f64 / 500.0).collect();
/// let b: Vec<f64> = (0..400).map(|i| (i as f64 + 0.3) / 400.0).collect();
/// assert!(ks_two_sample(&a, &b).p_value > 0.9);
/// ```
pub fn ks_two_sample(a: &[f64], b: &[f64]) -> KsResult {
    if a.is_empty() || b.is_empty() {
        return KsResult {
            statistic: 0.0,
            p_value: 1.0,
        };
    }
    let mut a = a.to_vec();
    let mut b = b.to_vec();
    a.sort_by(f64::total_cmp);
    b.sort_by(f64::total_cmp);
    let (na, nb) = (a.len() as f64, b.len() as f64);
    let (mut i, mut j, mut d) = (0usize, 0usize, 0.0f64);
    while i < a.len() && j < b.len() {
        let x = if a[i].total_cmp(&b[j]).is_le() {
            a[i]
        } else {
            b[j]
        };
        while i < a.len() && a[i].total_cmp(&x).is_le() {
            i += 1;
        }
        while j < b.len() && b[j].total_cmp(&x).is_le() {
            j += 1;
        }
        d = d.max((i as f64 / na - j as f64 / nb).abs());
    }
    let ne = na * nb / (na + nb);
    KsResult {
        statistic: d,
        p_value: kolmogorov_sf(d * (ne.sqrt() + 0.12 + 0.11 / ne.sqrt())),
    }
}

/// `P(Dₙ ≥ d)`: exact (Marsaglia–Tsang–Wang) for small `n` away from the far tail, else the
/// limit series with Stephens' correction.
fn ks_p_value(n: usize, d: f64) -> f64 {
    let nf = n as f64;
    if d <= 0.0 {
        return 1.0;
    }
    if d >= 1.0 {
        return 0.0;
    }
    if n <= KS_EXACT_MAX_N && nf * d * d < 7.24 {
        (1.0 - mtw_cdf(n, d)).clamp(0.0, 1.0)
    } else {
        kolmogorov_sf(d * (nf.sqrt() + 0.12 + 0.11 / nf.sqrt()))
    }
}

/// Kolmogorov's limit `P(K > t) = 2 Σₖ (−1)^(k−1) e^(−2k²t²)`, switching for small `t` to the
/// dual (Jacobi theta) form `1 − √(2π)/t Σₖ e^(−(2k−1)²π²/(8t²))`, which converges fast there.
fn kolmogorov_sf(t: f64) -> f64 {
    if t <= 0.0 {
        return 1.0;
    }
    if t < 1.0 {
        let mut s = 0.0;
        for k in 1..=8 {
            let m = (2 * k - 1) as f64;
            s += (-(m * m) * std::f64::consts::PI.powi(2) / (8.0 * t * t)).exp();
        }
        (1.0 - (2.0 * std::f64::consts::PI).sqrt() / t * s).clamp(0.0, 1.0)
    } else {
        let mut s = 0.0;
        for k in 1..=100 {
            let kf = k as f64;
            let term = (-2.0 * kf * kf * t * t).exp();
            s += if k % 2 == 1 { term } else { -term };
            if term < 1e-300 {
                break;
            }
        }
        (2.0 * s).clamp(0.0, 1.0)
    }
}

/// `P(Dₙ < d)` by Marsaglia, Tsang and Wang's `(2k−1)×(2k−1)` matrix power, with a decimal
/// exponent carried beside the matrix so that nothing overflows.
fn mtw_cdf(n: usize, d: f64) -> f64 {
    let nd = n as f64 * d;
    let k = nd.floor() as usize + 1;
    let m = 2 * k - 1;
    let h = k as f64 - nd;
    let mut hm = vec![0.0; m * m];
    for i in 0..m {
        for j in 0..m {
            if i + 1 >= j {
                hm[i * m + j] = 1.0;
            }
        }
    }
    for i in 0..m {
        hm[i * m] -= h.powi(i as i32 + 1);
        hm[(m - 1) * m + i] -= h.powi((m - i) as i32);
    }
    if 2.0 * h - 1.0 > 0.0 {
        hm[(m - 1) * m] += (2.0 * h - 1.0).powi(m as i32);
    }
    for i in 0..m {
        for j in 0..m {
            if i + 1 > j {
                for g in 1..=(i + 1 - j) {
                    hm[i * m + j] /= g as f64;
                }
            }
        }
    }
    let (q, mut e) = matrix_power(&hm, m, n);
    let mut s = q[(k - 1) * m + k - 1];
    for i in 1..=n {
        s = s * i as f64 / n as f64;
        if s < 1e-140 {
            s *= 1e140;
            e -= 140;
        }
    }
    s * 10f64.powi(e)
}

fn matrix_mul(a: &[f64], b: &[f64], m: usize) -> Vec<f64> {
    let mut c = vec![0.0; m * m];
    for i in 0..m {
        for l in 0..m {
            let ail = a[i * m + l];
            if ail == 0.0 {
                continue;
            }
            for j in 0..m {
                c[i * m + j] += ail * b[l * m + j];
            }
        }
    }
    c
}

/// `Aⁿ` as (matrix, decimal exponent), renormalising by `10¹⁴⁰` when the centre grows.
fn matrix_power(a: &[f64], m: usize, n: usize) -> (Vec<f64>, i32) {
    if n == 1 {
        return (a.to_vec(), 0);
    }
    let (v, ev) = matrix_power(a, m, n / 2);
    let mut b = matrix_mul(&v, &v, m);
    let mut e = 2 * ev;
    if n % 2 == 1 {
        b = matrix_mul(a, &b, m);
    }
    if b[(m / 2) * m + m / 2] > 1e140 {
        b.iter_mut().for_each(|x| *x *= 1e-140);
        e += 140;
    }
    (b, e)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_small_cases() {
        // n = 1: P(D₁ < d) = 2d − 1 for d ∈ [1/2, 1].
        assert!((mtw_cdf(1, 0.75) - 0.5).abs() < 1e-14);
        // n = 2: P(D₂ < d) = 2(2d − 1/2)² − … ; at d = 1/2: 1/2 (Birnbaum 1952 table).
        assert!((mtw_cdf(2, 0.5) - 0.5).abs() < 1e-14);
        // Marsaglia–Tsang–Wang 2003, their example: K(10, 0.274) = 0.6284796154565043.
        assert!((mtw_cdf(10, 0.274) - 0.628_479_615_456_504_3).abs() < 1e-12);
    }

    #[test]
    fn exact_agrees_with_the_limit_for_large_n() {
        // Stephens' correction is built for the upper tail (t ≳ 1, p ≲ 0.27), where the
        // switch happens; at t = 0.6 it is off by 4e-3 (measured), which this test does not claim.
        let n = 1000;
        for t in [1.0, 1.36, 1.8, 2.6] {
            let d = t / (n as f64).sqrt();
            let exact = 1.0 - mtw_cdf(n, d);
            let limit = kolmogorov_sf(d * ((n as f64).sqrt() + 0.12 + 0.11 / (n as f64).sqrt()));
            assert!((exact - limit).abs() < 2e-3, "t {t}: {exact} vs {limit}");
        }
        // The two limit forms agree where they meet.
        assert!((kolmogorov_sf(0.999_999) - kolmogorov_sf(1.000_001)).abs() < 1e-5);
        assert!((kolmogorov_sf(1.358_1) - 0.05).abs() < 1e-4);
    }

    #[test]
    fn statistic_of_known_samples() {
        let r = ks_uniform(&[0.5]);
        assert!((r.statistic - 0.5).abs() < 1e-15 && (r.p_value - 1.0).abs() < 1e-14);
        let r = ks_uniform(&[0.1, 0.2, 0.9]);
        assert!((r.statistic - (2.0 / 3.0 - 0.2)).abs() < 1e-15);
        // The reflection x → 1 − x reflects the empirical CDF, so D is unchanged: here the
        // largest gap is above the diagonal, x₍₂₎ − 1/3.
        let r = ks_uniform(&[0.9, 0.8, 0.1]);
        assert!(
            (r.statistic - (0.8 - 1.0 / 3.0)).abs() < 1e-15,
            "{}",
            r.statistic
        );
        let r = ks_uniform(&[f64::NAN; 5]);
        assert!(r.statistic == 1.0 && r.p_value == 0.0);
        let r = ks_two_sample(&[0.0, 0.1, 0.2], &[0.5, 0.6, 0.7]);
        assert_eq!(r.statistic, 1.0);
        // Swapping the samples (so the second one runs out first) changes nothing.
        assert_eq!(ks_two_sample(&[0.5, 0.6, 0.7], &[0.0, 0.1, 0.2]), r);
        let (a, b) = ([0.1, 0.4, 0.45, 0.9], [0.3, 0.35, 0.5]);
        // F − G after each value: ¼, ¼ − ⅓, ¼ − ⅔, ½ − ⅔, ¾ − ⅔, ¾ − 1: D = 5/12.
        let r = ks_two_sample(&a, &b);
        assert!((r.statistic - 5.0 / 12.0).abs() < 1e-15, "{}", r.statistic);
        assert_eq!(ks_two_sample(&b, &a), r);
        // An empty sample: nothing to compare.
        let nothing = KsResult {
            statistic: 0.0,
            p_value: 1.0,
        };
        assert_eq!(ks_two_sample(&[], &[0.5]), nothing);
        assert_eq!(ks_two_sample(&[0.5], &[]), nothing);
    }

    /// The two-sample p-value is Kolmogorov's limit series at the effective size
    /// `nₑ = n·m/(n + m)` with Stephens' correction, `Q(D·(√nₑ + 0.12 + 0.11/√nₑ))`,
    /// `Q(λ) = 2 Σₖ (−1)^(k−1) e^(−2k²λ²)`. Sizes that differ (60 and 40, so `nₑ = 24`, not
    /// `n/2`): the 60 midpoints of `[0, 1]` against the 40 midpoints of `[0, 0.8]`, whose
    /// largest gap of the two distributions is `D = 13/60` (at `x = 0.79`:
    /// `47/60 − 40/40`), so `λ = 1.0923105140007383` and `p = 0.18379843551546857` (the
    /// series by hand to 100 terms; terms beyond the fourth are below `10⁻²⁵`).
    #[test]
    fn two_sample_p_value_is_stephens_at_the_effective_size() {
        let a: Vec<f64> = (0..60).map(|i| (i as f64 + 0.5) / 60.0).collect();
        let b: Vec<f64> = (0..40).map(|j| 0.8 * (j as f64 + 0.5) / 40.0).collect();
        let r = ks_two_sample(&a, &b);
        assert!((r.statistic - 13.0 / 60.0).abs() < 1e-15, "{}", r.statistic);
        let p = 0.18379843551546857;
        assert!(
            (r.p_value / p - 1.0).abs() < 1e-12,
            "{} against {p}",
            r.p_value
        );
    }
}
