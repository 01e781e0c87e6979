//! What a rarely seen estimator branch can contribute: the bound that decides whether a MIS
//! branch with fewer than [`MIN_HITS`] hits makes the verdict `unreliable`.
//!
//! # Formula
//!
//! Write one sample as `Y = Y_R + Y_A`, `Y_A` the term of branch `A` (a MIS technique's
//! weighted `w·f/p`), non-zero only on the event `H` that the branch contributes, of
//! probability `P`, and `|Y_A| ≤ M` there ([`BranchBound::max_term`], from the estimator's
//! own weights and the techniques' density bounds). The rest `Y_R` has its own checks (hit
//! count, kurtosis, largest share) and the central limit theorem; what the z test and the
//! variance interval cannot see is how far the branch's part of the sample, seen in `k` of
//! `n` samples, lies from its expectation. With `γ` = [`HIT_BOUND_LEVEL`]:
//!
//! - `P ≤ P⁺`, the smaller of the one-sided Clopper–Pearson upper limit from `k` and `n`
//!   at level `γ` (`P(Bin(n, P⁺) ≤ k) = γ`; for `k = 0` it is `1 − γ^{1/n} ≈ −ln γ/n`, the
//!   "rule of three" at `γ = 0.05`) and the estimator's own bound known before the run
//!   ([`BranchBound::hit_probability`]: a branch drawn with density `p_A ≤ sup p_A` hits a
//!   light of solid angle `Ω` with probability `≤ sup p_A·Ω`); then `|E[Y_A]| ≤ P⁺M`, `Var[Y_A] ≤ E[Y_A²] ≤ P⁺M²` and
//!   `E[Y_A⁴] ≤ P⁺M⁴`.
//! - The mean: `Ȳ_A = Σ Y_A,i/n` has `|Ȳ_A| ≤ (k/n)·M` whatever the hits were, so
//!   `|Ȳ_A − E[Y_A]| ≤ (k/n + P⁺)·M` surely; and by Bernstein's inequality (`|Y_A − E Y_A|
//!   ≤ 2M`, variance `≤ P⁺M²`), with probability `≥ 1 − γ`,
//!   `|Ȳ_A − E[Y_A]| ≤ (2M·λ/3 + √((2M·λ/3)² + 2n·P⁺M²·λ))/n`, `λ = ln(2/γ)`.
//!   `B_μ` is the smaller of the two.
//! - The variance: the branch's part of the raw second moment, `Σ Y_A,i²/n ∈ [0, (k/n)M²]`,
//!   lies from `E[Y_A²] ∈ [0, P⁺M²]` by at most `B₂`, the smaller of `max(k/n, P⁺)·M²`
//!   (both are non-negative) and Bernstein's bound for `Y_A² ∈ [0, M²]` (variance
//!   `≤ P⁺M⁴`). The cross term depends on how the branch enters `Y`:
//!   [`Coupling::Independent`] (multi-sample MIS: `Y_A` from its own uniform numbers,
//!   `Cov[Y_R, Y_A] = 0`): the sample covariance `Σ (Y_R,i − Ȳ_R)·Y_A,i/n` has only `k`
//!   non-zero terms, independent given the hits, of size `≤ M·|Y_R,i − Ȳ_R|`, so its
//!   standard deviation given the hits is at most `√k·M·s/n` (`s` the sample standard
//!   deviation); it adds `2·z_γ·√k·M·s/n` with the two-sided normal quantile `z_γ`.
//!   [`Coupling::Exclusive`] (one-sample MIS: `Y_R·Y_A = 0`, `Cov = −E[Y_R]·E[Y_A]`): the
//!   sample's `−2Ȳ_RȲ_A` lies from `−2E[Y_R]E[Y_A]` by at most `2(|E| + B_μ)·B_μ`, `E` the
//!   exact value. `B_σ²` is `B₂` plus that term.
//!
//! The branch is negligible, and the verdict stays the z test, when `B_μ ≤ 0.1·SE` and
//! `B_σ² ≤ 0.1·h`, `h` the half-width of the variance interval the report gives
//! ([`MAX_RARE_SHIFT`]). An estimator that gives no bound keeps the conservative rule: too
//! few hits make the verdict `unreliable`, and the reason says no bound is known.
//!
//! For multi-sample MIS of cosine sampling (`p_a ≤ 1/π`) and area sampling of a disk of
//! radius `r` at distance 1 (`p_b ≥ 1/(πr²)`), the power heuristic gives
//! `M = L·p_a/(p_a² + p_b²) ≤ πr⁴L`, while `E ≈ πr²L` and `P ≈ r²`: the cosine branch holds
//! about `r⁴` of the mean and `r⁶` of the relative variance; the balance heuristic gives
//! `M ≤ L/p_b = πr²L`, about `r²` of both, which at `r = 10⁻³` and `10⁷` samples (about
//! 10 hits) exceeds the precision.
//!
//! C. J. Clopper, E. S. Pearson 1934, "The use of confidence or fiducial limits illustrated
//! in the case of the binomial", *Biometrika* 26(4). S. Boucheron, G. Lugosi, P. Massart
//! 2013, *Concentration Inequalities*, Oxford University Press, §2.8 (Bernstein's
//! inequality). E. Veach 1997, *Robust Monte Carlo Methods for Light Transport Simulation*,
//! PhD thesis, Stanford University, §9.2.

use crate::stats::mean_test::MIN_HITS;

/// Level `γ` of each probabilistic bound of the [module's formula](self) (the
/// Clopper–Pearson limit, the two Bernstein bounds, the normal bound of the cross term):
/// `0.001`, so together they fail with probability at most `0.003`, a third of the z test's
/// `α = 0.01`.
pub const HIT_BOUND_LEVEL: f64 = 0.001;

/// The largest share of the stated precision a rare branch may hold: `0.1`.
///
/// For the mean, `B_μ ≤ 0.1·SE` moves `z` by at most `0.1`: the two-sided test at
/// `α = 0.01` (`|z| > 2.576`) then rejects a correct estimator with probability at most
/// `Φ(−2.476) + Φ(−2.676) = 0.0104` (`0.0134` with the bounds' own failure probability,
/// [`HIT_BOUND_LEVEL`]). For the variance, a shift of `0.1` of the half-width of a 95%
/// interval (`0.196` of its standard error) keeps its coverage at least
/// `Φ(1.764) − Φ(−2.156) = 0.946`.
pub const MAX_RARE_SHIFT: f64 = 0.1;

/// How a branch's term enters a sample's value.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Coupling {
    /// The term is drawn from its own uniform numbers, independent of the others (multi-sample
    /// MIS): it adds its variance and no covariance.
    Independent,
    /// The term is non-zero only where the other branches' are zero (one-sample MIS): its
    /// covariance with them is `−E[Y_R]·E[Y_A]`.
    Exclusive,
}

/// A bound on the term one branch adds to a sample where it contributes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BranchBound {
    /// `M ≥ |Y_A|` wherever the branch contributes (finite, `≥ 0`).
    pub max_term: f64,
    /// An upper bound on the probability `P` that the branch contributes, known before the
    /// run (`sup p_A · Ω` for a technique of density `p_A` aimed at a light of solid angle
    /// `Ω`), or `1` when none is known.
    pub hit_probability: f64,
    /// How the term enters the sample.
    pub coupling: Coupling,
}

/// What a branch seen `k` times in `n` samples can still contribute.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RareShare {
    /// `P⁺`, the upper bound on the branch's hit probability (Clopper–Pearson, or the
    /// estimator's own where smaller).
    pub hit_upper: f64,
    /// `B_μ`: how far the branch can move the mean.
    pub mean_bound: f64,
    /// `B_σ²`: how far the branch can move the variance.
    pub variance_bound: f64,
}

/// The bounds of the [module's formula](self) for a branch with bound `b`, seen in `hits`
/// of `n` samples of sample standard deviation `std_dev`, on a case of exact value `exact`.
pub fn rare_share(b: BranchBound, hits: u64, n: u64, exact: f64, std_dev: f64) -> RareShare {
    let gamma = HIT_BOUND_LEVEL;
    let hit_upper = hit_probability_upper(hits, n, gamma).min(b.hit_probability);
    let nf = n.max(1) as f64;
    let share = hits as f64 / nf + hit_upper;
    let m = b.max_term;
    let lambda = (2.0 / gamma).ln();
    // Bernstein: |X̄ − EX| ≤ (cλ/3 + √((cλ/3)² + 2n·v·λ))/n for |X − EX| ≤ c, Var X ≤ v.
    let bernstein = |c: f64, v: f64| {
        let a = c * lambda / 3.0;
        (a + (a * a + 2.0 * nf * v * lambda).sqrt()) / nf
    };
    let mean_bound = (share * m).min(bernstein(2.0 * m, hit_upper * m * m));
    let m2 = m * m;
    let second = ((hits as f64 / nf).max(hit_upper) * m2).min(bernstein(m2, hit_upper * m2 * m2));
    let cross = match b.coupling {
        Coupling::Independent => {
            // The two-sided normal quantile: P(|N(0,1)| > z) = γ.
            let z = std::f64::consts::SQRT_2 * statrs::function::erf::erfc_inv(gamma);
            2.0 * z * (hits as f64).sqrt() * m * std_dev / nf
        }
        Coupling::Exclusive => 2.0 * (exact.abs() + mean_bound) * mean_bound,
    };
    RareShare {
        hit_upper,
        mean_bound,
        variance_bound: second + cross,
    }
}

/// The verdict's rule for a branch named `name` with `hits < MIN_HITS` contributions in `n`
/// samples of standard deviation `std_error·√n`: `None` when what it can still move is
/// negligible (`B_μ ≤ 0.1·std_error` and `B_σ² ≤ 0.1·variance_half_width`), otherwise the
/// reason it makes the verdict `unreliable`. `bound` is `None` for an estimator that cannot bound its branch's term: then
/// too few hits always give a reason, which says so. Branches with at least
/// [`MIN_HITS`] hits give `None`.
pub fn rare_branch_reason(
    name: &str,
    hits: u64,
    n: u64,
    bound: Option<BranchBound>,
    exact: f64,
    std_error: f64,
    variance_half_width: f64,
) -> Option<String> {
    if hits >= MIN_HITS {
        return None;
    }
    let head = format!("MIS branch {name} contributed in only {hits} samples (need {MIN_HITS})");
    let Some(b) = bound.filter(|b| b.max_term.is_finite() && b.max_term >= 0.0) else {
        return Some(format!(
            "{head}: its share of the estimate is not yet seen, and this estimator gives no \
             bound on its term"
        ));
    };
    let s = rare_share(b, hits, n, exact, std_error * (n as f64).sqrt());
    let mean_ok = s.mean_bound <= MAX_RARE_SHIFT * std_error;
    let var_ok = s.variance_bound <= MAX_RARE_SHIFT * variance_half_width;
    if mean_ok && var_ok {
        return None;
    }
    let what = match (mean_ok, var_ok) {
        (false, false) => "the mean and the variance",
        (false, true) => "the mean",
        _ => "the variance",
    };
    Some(format!(
        "{head}: its share of the estimate is not yet seen and may matter for {what}: term at \
         most {:.3e}, hit probability at most {:.3e}, so it may move the mean by {:.3e} \
         (limit {MAX_RARE_SHIFT} standard error = {:.3e}) and the variance by {:.3e} (limit \
         {MAX_RARE_SHIFT} of its interval's half-width = {:.3e})",
        b.max_term,
        s.hit_upper,
        s.mean_bound,
        MAX_RARE_SHIFT * std_error,
        s.variance_bound,
        MAX_RARE_SHIFT * variance_half_width,
    ))
}

/// The one-sided Clopper–Pearson upper limit `P⁺` on a probability from `k` successes in
/// `n` trials at level `gamma ∈ (0, 1)`: the `p` with `P(Bin(n, p) ≤ k) = gamma`.
///
/// # Formula
///
/// `k = 0`: `1 − γ^{1/n} = −expm1(ln γ / n)`; `k ≥ n`: `1`. Otherwise bisection (in
/// `log p`, 80 steps from `[k/n, 1]`, where the distribution function falls from at least
/// `½` to `0`) on the binomial distribution function summed in log space,
/// `ln tⱼ₊₁ = ln tⱼ + ln((n − j)/(j + 1)) + ln p − ln(1 − p)`, `ln t₀ = n·ln(1 − p)`, so
/// no term underflows for any `n ≤ 10¹⁰` and `k < 1000`.
pub fn hit_probability_upper(k: u64, n: u64, gamma: f64) -> f64 {
    if k >= n {
        return 1.0;
    }
    let ln_gamma = gamma.ln();
    if k == 0 {
        return -(ln_gamma / n as f64).exp_m1();
    }
    let (mut lo, mut hi) = (k as f64 / n as f64, 1.0_f64);
    for _ in 0..80 {
        let mid = (lo * hi).sqrt();
        if ln_binomial_cdf(k, n, mid) > ln_gamma {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    hi
}

/// `ln P(Bin(n, p) ≤ k)` for `0 < p < 1`, summed in log space (log-sum-exp).
fn ln_binomial_cdf(k: u64, n: u64, p: f64) -> f64 {
    if p >= 1.0 {
        return f64::NEG_INFINITY;
    }
    let (ln_p, ln_q) = (p.ln(), (-p).ln_1p());
    let nf = n as f64;
    let mut t = nf * ln_q;
    let mut terms = Vec::with_capacity(k as usize + 1);
    terms.push(t);
    for j in 0..k {
        let j = j as f64;
        t += ((nf - j) / (j + 1.0)).ln() + ln_p - ln_q;
        terms.push(t);
    }
    let top = terms.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    top + terms.iter().map(|x| (x - top).exp()).sum::<f64>().ln()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `k = 0` is the closed form `1 − γ^{1/n}` (`≈ 4.6/n` at `γ = 0.01`, `≈ 3/n` at `0.05`,
    /// the rule of three); `k ≥ n` is `1`; for `k = 1, 3` the limit solves
    /// `P(Bin(n, P⁺) ≤ k) = γ` to `10⁻¹²` and lies near the Poisson limits
    /// `½χ²₀.₉₉(2k + 2)/n` (6.638/n, 10.045/n), slightly below them for finite `n`.
    #[test]
    fn clopper_pearson_upper_limit() {
        let n = 4_000_000;
        let p0 = hit_probability_upper(0, n, 0.01);
        assert!(
            (p0 * n as f64 / 0.01f64.ln().abs() - 1.0).abs() < 1e-6,
            "{p0}"
        );
        let p = hit_probability_upper(0, 1000, 0.05);
        assert!((p / (1.0 - 0.05f64.powf(1e-3)) - 1.0).abs() < 1e-12, "{p}");
        assert!((p * 1000.0 - 3.0).abs() < 0.01, "{p}");
        assert_eq!(hit_probability_upper(5, 5, 0.01), 1.0);
        for (k, poisson) in [(1, 6.638_352), (3, 10.045_118)] {
            let p = hit_probability_upper(k, n, 0.01);
            assert!(
                (ln_binomial_cdf(k, n, p) - 0.01f64.ln()).abs() < 1e-10,
                "{k}"
            );
            let ratio = p * n as f64 / poisson;
            assert!(ratio < 1.0 && ratio > 1.0 - 1e-5, "{k}: {ratio}");
        }
        // Small n against a direct sum: n = 10, k = 2, P⁺ solves Σ C(10,j)pʲ(1−p)¹⁰⁻ʲ = γ.
        let p = hit_probability_upper(2, 10, 0.05);
        let q = 1.0 - p;
        let cdf = q.powi(10) + 10.0 * p * q.powi(9) + 45.0 * p * p * q.powi(8);
        assert!((cdf - 0.05).abs() < 1e-12, "{cdf}");
    }

    /// `P⁺` is where the computed distribution function crosses `ln γ`, to the float:
    /// `ln P(Bin(n, P⁺) ≤ k) ≤ ln γ < ln P(Bin(n, P⁺⁻) ≤ k)`, `P⁺⁻` the float below `P⁺`,
    /// so `P⁺` is conservative and no float below it is. Checked at `γ = 10⁻³` and `0.05`
    /// and at exact ties: levels whose logarithm equals the distribution function at the
    /// bisection's first point `√(k/n)`, where the limit must not step past the tie.
    #[test]
    fn clopper_pearson_limit_is_the_crossing_to_the_float() {
        let crossing = |k: u64, n: u64, gamma: f64| {
            let ln_gamma = gamma.ln();
            let p = hit_probability_upper(k, n, gamma);
            let (at, below) = (
                ln_binomial_cdf(k, n, p),
                ln_binomial_cdf(k, n, p.next_down()),
            );
            assert!(
                at <= ln_gamma && below > ln_gamma,
                "k = {k}, n = {n}, γ = {gamma:e}: P⁺ = {p:e}, ln cdf there {at} and below {below}"
            );
        };
        let pairs = [(1, 10), (2, 10), (3, 10), (5, 50), (3, 1000), (3, 100_000)];
        for &(k, n) in &pairs {
            for gamma in [1e-3, 0.05] {
                crossing(k, n, gamma);
            }
            // An exact tie: a level γ (a float) with ln γ = ln P(Bin(n, √(k/n)) ≤ k).
            let tie = ln_binomial_cdf(k, n, (k as f64 / n as f64).sqrt());
            let mut gamma = tie.exp();
            for _ in 0..64 {
                if gamma.ln() == tie {
                    break;
                }
                gamma = if gamma.ln() < tie {
                    gamma.next_up()
                } else {
                    gamma.next_down()
                };
            }
            assert_eq!(gamma.ln(), tie, "no level ties k = {k}, n = {n}");
            crossing(k, n, gamma);
        }
    }

    /// The bounds at small and large hit counts: with no hit the sure bound `(k/n + P⁺)·M`
    /// is the smaller (`6.9M/n` against Bernstein's `16.5M/n`), with 500 hits in
    /// `4·10⁶` Bernstein's is (the branch's fluctuation, not its whole share); the cross
    /// term is `2z√k·M·s/n` for an independent branch (`0` with no hit) and
    /// `2(|E| + B_μ)·B_μ` for an exclusive one.
    #[test]
    fn rare_share_formula() {
        let (n, m, e, sd) = (4_000_000u64, 2.0, 3.0, 5.0);
        let nf = n as f64;
        let ind = BranchBound {
            max_term: m,
            hit_probability: 1.0,
            coupling: Coupling::Independent,
        };
        let p = hit_probability_upper(0, n, HIT_BOUND_LEVEL);
        let s = rare_share(ind, 0, n, e, sd);
        assert_eq!(
            (s.hit_upper, s.mean_bound, s.variance_bound),
            (p, p * m, p * m * m)
        );
        let lambda = (2.0 / HIT_BOUND_LEVEL).ln();
        let bern = |c: f64, v: f64| {
            let a = c * lambda / 3.0;
            (a + (a * a + 2.0 * nf * v * lambda).sqrt()) / nf
        };
        assert!(bern(2.0 * m, p * m * m) > 2.0 * p * m);

        let k = 500;
        let p = hit_probability_upper(k, n, HIT_BOUND_LEVEL);
        let s = rare_share(ind, k, n, e, sd);
        let mean = bern(2.0 * m, p * m * m);
        assert!(mean < (k as f64 / nf + p) * m);
        assert!((s.mean_bound / mean - 1.0).abs() < 1e-15);
        // z for γ = 0.001 is 3.290527.
        let cross = 2.0 * 3.290_526_731_492 * (k as f64).sqrt() * m * sd / nf;
        let want = bern(m * m, p * m.powi(4)) + cross;
        assert!((s.variance_bound / want - 1.0).abs() < 1e-9, "{s:?}");

        let exc = BranchBound {
            coupling: Coupling::Exclusive,
            ..ind
        };
        let s = rare_share(exc, k, n, e, sd);
        let want = bern(m * m, p * m.powi(4)) + 2.0 * (e + mean) * mean;
        assert!((s.variance_bound / want - 1.0).abs() < 1e-12, "{s:?}");

        // A hit probability known beforehand, below Clopper–Pearson's, replaces it.
        let known = BranchBound {
            hit_probability: 1e-8,
            ..ind
        };
        let s = rare_share(known, 3, n, e, sd);
        assert_eq!(s.hit_upper, 1e-8);
        assert_eq!(s.mean_bound, (3.0 / nf + 1e-8) * m);
        let want = 3.0 / nf * m * m + cross * (3.0f64 / 500.0).sqrt();
        assert!((s.variance_bound / want - 1.0).abs() < 1e-9, "{s:?}");
    }

    /// The bounds are homogeneous in the scale of the values: a term bound `c·M`, a spread
    /// `c·s` and an exact value `c·E` give `c·B_μ` and `c²·B_σ²` at the same `P⁺`, for both
    /// couplings, with no hit and with 500. At `c = 2⁻²⁰` and `2²⁰` the scaling is exact in
    /// floating point, so the bounds are compared bit for bit: the term bound enters the
    /// mean's bounds as `M` (the Bernstein range `2M`) and the variance's as `M²`, also far
    /// from `M = 1` and `2`, where `2M`, `2 + M`, `M·M` and `M + M` coincide.
    #[test]
    fn rare_share_scales_with_the_values() {
        let n = 4_000_000u64;
        for coupling in [Coupling::Independent, Coupling::Exclusive] {
            for k in [0, 500] {
                let at = |c: f64| {
                    let b = BranchBound {
                        max_term: c,
                        hit_probability: 1.0,
                        coupling,
                    };
                    rare_share(b, k, n, 3.0 * c, 5.0 * c)
                };
                let one = at(1.0);
                for c in [2f64.powi(-20), 2f64.powi(20)] {
                    let s = at(c);
                    let want = (
                        one.hit_upper,
                        c * one.mean_bound,
                        c * c * one.variance_bound,
                    );
                    assert_eq!(
                        (s.hit_upper, s.mean_bound, s.variance_bound),
                        want,
                        "{coupling:?}, {k} hits, c = {c:e}"
                    );
                }
            }
        }
    }

    /// A branch over both limits names both: `B_μ` above `0.1·SE` and `B_σ²` above `0.1·h`
    /// (each limit 10 % below its bound) give "the mean and the variance"; a branch whose
    /// term is bounded by `0` can move nothing and gives no reason at any hit count below
    /// `MIN_HITS`.
    #[test]
    fn rare_branch_rule_names_both_and_a_zero_term_moves_nothing() {
        let (n, k) = (4_000_000, 3);
        let b = BranchBound {
            max_term: 1.0,
            hit_probability: 1.0,
            coupling: Coupling::Independent,
        };
        let se = rare_share(b, k, n, 1.0, 0.0).mean_bound / MAX_RARE_SHIFT;
        let s = rare_share(b, k, n, 1.0, 0.9 * se * (n as f64).sqrt());
        let hw = s.variance_bound / MAX_RARE_SHIFT;
        let r = rare_branch_reason("a", k, n, Some(b), 1.0, 0.9 * se, 0.9 * hw).unwrap();
        assert!(
            r.contains("may matter for the mean and the variance:"),
            "{r}"
        );
        let zero = BranchBound { max_term: 0.0, ..b };
        for hits in [0, 1, 2, MIN_HITS - 1] {
            assert_eq!(
                rare_branch_reason("a", hits, n, Some(zero), 1.0, 1e-9, 1e-9),
                None,
                "{hits} hits"
            );
        }
    }

    /// The rule: negligible on both counts (limits 0.1% above the bounds) gives no reason; a
    /// mean bound 1% above `0.1·SE`, or a variance bound 1% above `0.1·h`, gives one naming
    /// what it may move;
    /// no bound, or a non-finite one, gives the conservative reason; `MIN_HITS` hits give none.
    #[test]
    fn rare_branch_rule() {
        let (n, k) = (4_000_000, 3);
        let b = BranchBound {
            max_term: 1.0,
            hit_probability: 1.0,
            coupling: Coupling::Independent,
        };
        // The mean bound does not depend on the spread; the variance bound does (the cross
        // term), and falls with it.
        let se = 1.001 * rare_share(b, k, n, 1.0, 0.0).mean_bound / MAX_RARE_SHIFT;
        let s = rare_share(b, k, n, 1.0, se * (n as f64).sqrt());
        let hw = 1.001 * s.variance_bound / MAX_RARE_SHIFT;
        assert_eq!(rare_branch_reason("a", k, n, Some(b), 1.0, se, hw), None);
        let r = rare_branch_reason("a", k, n, Some(b), 1.0, se * 0.99, hw).unwrap();
        assert!(r.starts_with("MIS branch a contributed in only 3 samples (need 1000)"));
        assert!(r.contains("may matter for the mean:"), "{r}");
        let r = rare_branch_reason("a", k, n, Some(b), 1.0, se, hw * 0.99).unwrap();
        assert!(r.contains("may matter for the variance:"), "{r}");
        for none in [
            None,
            Some(BranchBound {
                max_term: f64::INFINITY,
                ..b
            }),
        ] {
            let r = rare_branch_reason("a", k, n, none, 1.0, 1.0, 1.0).unwrap();
            assert!(r.ends_with("gives no bound on its term"), "{r}");
        }
        assert_eq!(
            rare_branch_reason("a", MIN_HITS, n, None, 1.0, 0.0, 0.0),
            None
        );
    }
}
