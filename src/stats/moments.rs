//! Streaming, mergeable central moments to fourth order, with the counts the diagnostics need.

use serde::{Deserialize, Serialize};

/// Streaming sample moments to fourth order: count, mean, central sums `M₂, M₃, M₄`, the
/// number of non-zero values and the largest `|x|`, in constant memory.
///
/// # What it keeps
///
/// `Moments` summarises any sequence of finite numbers `x₁ … xₙ`. It keeps
/// `x̄ = Σxᵢ/n` and the central sums `Mₖ = Σ(xᵢ − x̄)ᵏ` for `k = 2, 3, 4`, never the raw
/// power sums `Σxᵢᵏ`, so an offset (`10⁸ + noise`) does not cancel catastrophically.
///
/// # Updates
///
/// One value at a time ([`Moments::push`]) by Terriberry's update of Welford's recurrence
/// to third and fourth moments[^terriberry]; two summaries ([`Moments::merge`]) by
/// Pébay's pairwise formulas[^pebay] (his eqs. 3.1 and 3.2 with `p = 2, 3, 4`), which are
/// Chan, Golub and LeVeque's[^chan] for `M₂`. Both work with the difference of means
/// `δ = x̄_b − x̄_a`, which is small whenever the two parts estimate the same thing.
///
/// **Bit-identity.** The results are a deterministic function of the sequence of
/// operations: the same values pushed in the same order, and the same summaries merged in
/// the same order, give bit-identical fields on every machine (no fused operations, no
/// parallelism inside). Merging in a different order, or pushing a value instead of merging
/// its one-value summary, gives the same moments up to rounding, not bit-identical ones.
/// A parallel sample loop therefore merges batch summaries in batch order.
///
/// **Accuracy.** The mean is kept as a double-word `x̄ + x̄_lo` (TwoSum updates), so
/// millions of small updates onto a large mean (`10⁸ + noise`) do not drift; each merge or
/// push changes the central sums by terms of their own size, so their rounding errors are
/// relative to the sums themselves. Merging 10⁴ batches into `n = 10⁸` keeps the mean and
/// variance to `10⁻¹²` relative (tested; measured ≤ 3·10⁻¹⁴), and `n` up to `10¹⁰` is within
/// the same analysis (counts are `u64`, their `f64` conversions exact below `2⁵³`).
///
/// # Example
///
/// ```
/// use mclab::stats::moments::Moments;
///
/// let mut a = Moments::from_slice(&[1.0, 2.0]);
/// let b = Moments::from_slice(&[3.0, 4.0, 0.0]);
/// a.merge(&b);
/// assert_eq!(a.count(), 5);
/// assert!((a.mean() - 2.0).abs() < 1e-15);
/// assert!((a.variance() - 2.5).abs() < 1e-15);
/// assert_eq!(a.nonzero(), 4);
/// assert_eq!(a.max_abs(), 4.0);
/// ```
///
/// [^terriberry]: T. B. Terriberry (2007), "Computing higher-order moments online"
///     (technical note).
/// [^pebay]: P. Pébay (2008), "Formulas for robust, one-pass parallel computation of
///     covariances and arbitrary-order statistical moments", Sandia report SAND2008-6212.
/// [^chan]: T. F. Chan, G. H. Golub, R. J. LeVeque (1979), "Updating formulae and a pairwise
///     algorithm for computing sample variances", Stanford CS report STAN-CS-79-773.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Moments {
    n: u64,
    mean: f64,
    /// The rounding error of `mean` (a double-word mean `mean + mean_lo`), so that
    /// millions of small updates onto a large mean do not drift.
    mean_lo: f64,
    m2: f64,
    m3: f64,
    m4: f64,
    nonzero: u64,
    max_abs: f64,
}

impl Moments {
    /// An empty summary (`n = 0`).
    pub const fn new() -> Self {
        Self {
            n: 0,
            mean: 0.0,
            mean_lo: 0.0,
            m2: 0.0,
            m3: 0.0,
            m4: 0.0,
            nonzero: 0,
            max_abs: 0.0,
        }
    }

    /// The summary of `n` copies of `x`, built exactly (zero central sums), without a loop.
    ///
    /// Merging such summaries constructs large samples analytically: `Bernoulli(p)·v` over
    /// `N` draws with `k` hits is `repeated(v, k)` merged with `repeated(0, N − k)`.
    pub fn repeated(x: f64, n: u64) -> Self {
        debug_assert!(x.is_finite(), "Moments::repeated: x must be finite");
        if n == 0 {
            return Self::new();
        }
        Self {
            n,
            mean: x,
            mean_lo: 0.0,
            m2: 0.0,
            m3: 0.0,
            m4: 0.0,
            nonzero: if x != 0.0 { n } else { 0 },
            max_abs: x.abs(),
        }
    }

    /// The summary of the values in `xs`, pushed in order.
    pub fn from_slice(xs: &[f64]) -> Self {
        let mut m = Self::new();
        for &x in xs {
            m.push(x);
        }
        m
    }

    /// The summary of a batch `xs` by two passes, the way the estimator loop accumulates.
    ///
    /// # Algorithm
    ///
    /// Pass one: the provisional mean `x̄₀ = Σxᵢ/n`. Pass two: the sums `S_k = Σ(xᵢ − x̄₀)^k`,
    /// `k = 1..4`; then the mean is `x̄₀ + c` with `c = S₁/n` (kept as a double-word mean)
    /// and the central sums about it follow by the binomial expansion without further
    /// passes: `M₂ = S₂ − c·S₁`, `M₃ = S₃ − 3c·S₂ + 2c²·S₁`, `M₄ = S₄ − 4c·S₃ + 6c²·S₂ − 3c³·S₁`
    /// (the "corrected two-pass" algorithm, Chan, Golub & LeVeque 1983, "Algorithms for
    /// computing the sample variance", extended to the fourth moment). `c` is of the order of
    /// the first pass's rounding, so the corrections are tiny and the result is at least as
    /// accurate as [`Moments::push`] in order; unlike it, no division and no serial
    /// dependency per value: each pass keeps [`ACC`] independent partial sums (value `i` to sum
    /// `i mod ACC`, the tail to its own), added in a fixed pairwise order, so the bits depend on
    /// `xs` alone.
    /// Precondition: every value finite.
    ///
    /// # Example
    ///
    /// ```
    /// use mclab::stats::moments::Moments;
    /// let xs: Vec<f64> = (0..1000).map(|i| 1e8 + (i % 7) as f64).collect();
    /// let (a, b) = (Moments::from_batch(&xs), Moments::from_slice(&xs));
    /// assert_eq!(a.count(), 1000);
    /// assert!((a.mean() - b.mean()).abs() <= 1e-16 * a.mean());
    /// assert!((a.variance() - b.variance()).abs() <= 1e-12 * b.variance());
    /// ```
    pub fn from_batch(xs: &[f64]) -> Self {
        crate::math::simd::widest(
            #[inline(always)]
            || Self::from_batch_plain(xs),
        )
    }

    /// [`Moments::from_batch`] as compiled for whichever vector width calls it: [`ACC`]
    /// accumulators per sum, so every width performs the same operations in the same order.
    #[inline(always)]
    pub(crate) fn from_batch_plain(xs: &[f64]) -> Self {
        if xs.is_empty() {
            return Self::new();
        }
        let nf = xs.len() as f64;
        let mut chunks = xs.chunks_exact(ACC);
        let mut s = [0.0f64; ACC];
        for c in &mut chunks {
            for k in 0..ACC {
                s[k] += c[k];
            }
        }
        let mut tail = 0.0;
        for &x in chunks.remainder() {
            tail += x;
        }
        let mean0 = (tree_sum(s) + tail) / nf;
        let (mut a1, mut a2, mut a3, mut a4) = ([0.0f64; ACC], [0.0; ACC], [0.0; ACC], [0.0; ACC]);
        let mut nonzero = [0u64; ACC];
        let mut max_abs = [0.0f64; ACC];
        let mut chunks = xs.chunks_exact(ACC);
        for c in &mut chunks {
            for k in 0..ACC {
                let d = c[k] - mean0;
                let d2 = d * d;
                a1[k] += d;
                a2[k] += d2;
                a3[k] += d2 * d;
                a4[k] += d2 * d2;
                nonzero[k] += u64::from(c[k] != 0.0);
                max_abs[k] = max_abs[k].max(c[k].abs());
            }
        }
        let (mut t1, mut t2, mut t3, mut t4) = (0.0, 0.0, 0.0, 0.0);
        let mut t_nonzero = 0;
        let mut t_max = 0.0f64;
        for &x in chunks.remainder() {
            let d = x - mean0;
            let d2 = d * d;
            t1 += d;
            t2 += d2;
            t3 += d2 * d;
            t4 += d2 * d2;
            t_nonzero += u64::from(x != 0.0);
            t_max = t_max.max(x.abs());
        }
        let (s1, s2, s3, s4) = (
            tree_sum(a1) + t1,
            tree_sum(a2) + t2,
            tree_sum(a3) + t3,
            tree_sum(a4) + t4,
        );
        let c = s1 / nf;
        let mut m = Self {
            n: xs.len() as u64,
            mean: mean0,
            mean_lo: 0.0,
            m2: clamp_negative(s2 - c * s1),
            m3: s3 - 3.0 * c * s2 + 2.0 * c * c * s1,
            m4: clamp_negative(s4 - 4.0 * c * s3 + 6.0 * c * c * s2 - 3.0 * c * c * c * s1),
            nonzero: nonzero.iter().sum::<u64>() + t_nonzero,
            max_abs: max_abs.iter().fold(t_max, |a, &b| a.max(b)),
        };
        m.add_to_mean(c);
        m
    }

    /// Adds one value (Terriberry's update). Precondition: `x` is finite.
    #[inline]
    pub fn push(&mut self, x: f64) {
        debug_assert!(x.is_finite(), "Moments::push: x must be finite, got {x}");
        let n1 = self.n as f64;
        self.n += 1;
        let n = self.n as f64;
        // `x − mean` is exact when the two are within a factor 2 (Sterbenz).
        let delta = (x - self.mean) - self.mean_lo;
        let delta_n = delta / n;
        let delta_n2 = delta_n * delta_n;
        let term1 = delta * delta_n * n1;
        self.add_to_mean(delta_n);
        self.m4 += term1 * delta_n2 * (n * n - 3.0 * n + 3.0) + 6.0 * delta_n2 * self.m2
            - 4.0 * delta_n * self.m3;
        self.m3 += term1 * delta_n * (n - 2.0) - 3.0 * delta_n * self.m2;
        self.m2 += term1;
        if x != 0.0 {
            self.nonzero += 1;
        }
        self.max_abs = self.max_abs.max(x.abs());
    }

    /// Merges `other` into `self` (Pébay's pairwise update); `self` plays the part `a`.
    pub fn merge(&mut self, other: &Moments) {
        if other.n == 0 {
            return;
        }
        if self.n == 0 {
            *self = *other;
            return;
        }
        let na = self.n as f64;
        let nb = other.n as f64;
        let n_total = self.n + other.n;
        let n = n_total as f64;
        let delta = (other.mean - self.mean) + (other.mean_lo - self.mean_lo);
        let delta_n = delta / n;
        let (m2a, m3a, m4a) = (self.m2, self.m3, self.m4);
        let (m2b, m3b, m4b) = (other.m2, other.m3, other.m4);
        // δ²·na·nb/n, written as (δ·na/n)·(δ·nb) to keep the factors near their own scale.
        let cross = delta * delta_n * na * nb;
        self.add_to_mean(delta_n * nb);
        self.m2 = m2a + m2b + cross;
        self.m3 = m3a + m3b + cross * delta_n * (na - nb) + 3.0 * delta_n * (na * m2b - nb * m2a);
        self.m4 = m4a
            + m4b
            + cross * delta_n * delta_n * (na * na - na * nb + nb * nb)
            + 6.0 * delta_n * delta_n * (na * na * m2b + nb * nb * m2a)
            + 4.0 * delta_n * (na * m3b - nb * m3a);
        self.n = n_total;
        self.nonzero += other.nonzero;
        self.max_abs = self.max_abs.max(other.max_abs);
    }

    /// `mean + mean_lo += d` in double-word arithmetic (Knuth's TwoSum, then a renormalising
    /// Fast2Sum; Knuth 1997, "The Art of Computer Programming" vol. 2, §4.2.2).
    #[inline]
    fn add_to_mean(&mut self, d: f64) {
        let s = self.mean + d;
        let bb = s - self.mean;
        let err = (self.mean - (s - bb)) + (d - bb);
        let lo = self.mean_lo + err;
        let hi = s + lo;
        self.mean_lo = lo - (hi - s);
        self.mean = hi;
    }

    /// The number of values `n`.
    #[inline]
    pub fn count(&self) -> u64 {
        self.n
    }

    /// The sample mean `x̄` (`0` when empty).
    #[inline]
    pub fn mean(&self) -> f64 {
        self.mean + self.mean_lo
    }

    /// The sum `Σxᵢ = n·x̄`.
    pub fn sum(&self) -> f64 {
        self.n as f64 * self.mean()
    }

    /// The unbiased sample variance `s² = M₂/(n − 1)` (`0` when `n < 2`).
    pub fn variance(&self) -> f64 {
        if self.n < 2 {
            0.0
        } else {
            self.m2 / (self.n - 1) as f64
        }
    }

    /// The population (maximum-likelihood) variance `M₂/n` (`0` when empty).
    pub fn population_variance(&self) -> f64 {
        if self.n == 0 {
            0.0
        } else {
            self.m2 / self.n as f64
        }
    }

    /// The sample standard deviation `s = √s²`.
    pub fn std_dev(&self) -> f64 {
        crate::math::safe_sqrt(self.variance())
    }

    /// The standard error of the mean `√(s²/n)` (`0` when `n < 2`).
    pub fn std_error(&self) -> f64 {
        if self.n < 2 {
            0.0
        } else {
            crate::math::safe_sqrt(self.variance() / self.n as f64)
        }
    }

    /// The central sum of squares `M₂ = Σ(xᵢ − x̄)²`.
    pub fn m2(&self) -> f64 {
        self.m2
    }

    /// The central sum of cubes `M₃ = Σ(xᵢ − x̄)³`.
    pub fn m3(&self) -> f64 {
        self.m3
    }

    /// The central sum of fourth powers `M₄ = Σ(xᵢ − x̄)⁴`.
    pub fn m4(&self) -> f64 {
        self.m4
    }

    /// The fourth central sample moment `m₄ = M₄/n` (`0` when empty).
    pub fn fourth_central_moment(&self) -> f64 {
        if self.n == 0 {
            0.0
        } else {
            self.m4 / self.n as f64
        }
    }

    /// The raw sum of squares `Σxᵢ² = M₂ + n·x̄²` (both terms non-negative: no cancellation).
    pub fn sum_sq(&self) -> f64 {
        let mean = self.mean();
        self.m2 + self.n as f64 * mean * mean
    }

    /// The moment skewness `g₁ = m₃/m₂^{3/2}` with `mₖ = Mₖ/n` (the plain, biased sample
    /// estimator, not the adjusted `G₁`); `0` when `M₂ = 0`, clamped to `±f64::MAX`.
    pub fn skewness(&self) -> f64 {
        if self.m2 <= 0.0 {
            return 0.0;
        }
        let n = self.n as f64;
        let g1 = n.sqrt() * self.m3 / (self.m2 * self.m2.sqrt());
        if g1.is_nan() {
            0.0
        } else {
            g1.clamp(-f64::MAX, f64::MAX)
        }
    }

    /// The moment kurtosis `b₂ = m₄/m₂² = n·M₄/M₂²` (non-excess: `3` for a normal, `≥ 1`
    /// always); `0` when `M₂ = 0`, `f64::MAX` when the fourth moment overflows.
    pub fn kurtosis(&self) -> f64 {
        if self.m2 <= 0.0 {
            return 0.0;
        }
        let k = self.n as f64 * self.m4 / (self.m2 * self.m2);
        if k.is_nan() {
            f64::MAX
        } else {
            k.min(f64::MAX)
        }
    }

    /// The moment excess kurtosis `g₂ = m₄/m₂² − 3` (plain, biased sample estimator, not
    /// the adjusted `G₂`); `0` when `M₂ = 0`.
    pub fn excess_kurtosis(&self) -> f64 {
        if self.m2 <= 0.0 {
            0.0
        } else {
            self.kurtosis() - 3.0
        }
    }

    /// The number of values `x ≠ 0`: the "hits" of a rare-hit estimator.
    #[inline]
    pub fn nonzero(&self) -> u64 {
        self.nonzero
    }

    /// The largest `|x|` seen (`0` when empty).
    #[inline]
    pub fn max_abs(&self) -> f64 {
        self.max_abs
    }

    /// The share of the largest single value in the raw second moment,
    /// `max|xᵢ|² / Σxᵢ²` in `[0, 1]` (`0` when all values are zero).
    pub fn max_share(&self) -> f64 {
        let s = self.sum_sq();
        if s > 0.0 && s.is_finite() {
            (self.max_abs * self.max_abs / s).min(1.0)
        } else if s == 0.0 {
            0.0
        } else {
            1.0
        }
    }
}

/// Partial sums per pass of [`Moments::from_batch`]: enough independent chains to hide the
/// latency of a floating-point add (4 cycles) behind two or four vector adds per cycle.
pub const ACC: usize = 16;

/// `x`, or `0` when `x < 0` (rounding below an even moment's true value of at least `0`). A
/// NaN stays NaN: a sum that overflowed (`∞ − ∞`) must reach the callers' finiteness checks
/// as non-finite, not as `0` (`f64::max(NaN, 0)` is `0`).
#[inline(always)]
fn clamp_negative(x: f64) -> f64 {
    if x < 0.0 { 0.0 } else { x }
}

/// `((a₀ + a₁) + (a₂ + a₃)) + …`: the pairwise sum of the partial sums, in a fixed order.
#[inline(always)]
fn tree_sum(a: [f64; ACC]) -> f64 {
    let mut w = a;
    let mut n = ACC;
    while n > 1 {
        n /= 2;
        for i in 0..n {
            w[i] = w[2 * i] + w[2 * i + 1];
        }
    }
    w[0]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `from_batch` gives the same bits on every vector width this CPU has (the copies
    /// perform the same operations in the same order).
    #[test]
    fn from_batch_is_the_same_on_every_width() {
        use crate::math::simd::{Width, with_width};
        let mut r = crate::points::stream::batch_rng(0x5eed_3030, 0);
        let xs: Vec<f64> = (0..4099)
            .map(|i| {
                let u = crate::points::stream::uniform(&mut r);
                if i % 7 == 0 { 0.0 } else { (u - 0.3) * 1e3 }
            })
            .collect();
        let base = with_width(Width::Baseline, || Moments::from_batch_plain(&xs)).ok();
        assert_eq!(Some(Moments::from_batch(&xs)), base);
        for w in Width::ALL {
            if let Ok(m) = with_width(w, || Moments::from_batch_plain(&xs)) {
                assert_eq!(Some(m), base, "{w:?}");
            }
        }
    }

    fn close(a: f64, b: f64, rel: f64) -> bool {
        (a - b).abs() <= rel * b.abs().max(f64::MIN_POSITIVE)
    }

    #[test]
    fn small_exact_values() {
        let m = Moments::from_slice(&[2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0]);
        assert_eq!(m.count(), 8);
        assert_eq!(m.mean(), 5.0);
        assert!(close(m.population_variance(), 4.0, 1e-15));
        assert!(close(m.variance(), 32.0 / 7.0, 1e-15));
        // Σ(x−5)³ = −27 −1 −1 −1 +0 +0 +8 +64 = 42; Σ(x−5)⁴ = 81+1+1+1+16+256 = 356.
        assert!(close(m.m3(), 42.0, 1e-14));
        assert!(close(m.m4(), 356.0, 1e-14));
        assert!(close(m.skewness(), (42.0 / 8.0) / 8.0, 1e-14));
        assert!(close(m.kurtosis(), (356.0 / 8.0) / 16.0, 1e-14));
        assert!(close(m.excess_kurtosis(), 356.0 / 128.0 - 3.0, 1e-13));
        assert!(close(m.sum_sq(), 232.0, 1e-15));
        assert!(close(m.sum(), 40.0, 1e-15));
        assert!(close(m.fourth_central_moment(), 356.0 / 8.0, 1e-14));
        assert!(close(m.max_share(), 81.0 / 232.0, 1e-15));
        assert!(close(m.std_error(), (32.0f64 / 7.0 / 8.0).sqrt(), 1e-15));
    }

    #[test]
    fn merge_equals_push_up_to_rounding() {
        let xs: Vec<f64> = (0..1000)
            .map(|i| ((i * 37) % 101) as f64 * 0.1 - 3.0)
            .collect();
        let all = Moments::from_slice(&xs);
        let mut merged = Moments::new();
        for chunk in xs.chunks(77) {
            merged.merge(&Moments::from_slice(chunk));
        }
        assert_eq!(merged.count(), all.count());
        assert_eq!(merged.nonzero(), all.nonzero());
        assert_eq!(merged.max_abs(), all.max_abs());
        assert!(close(merged.mean(), all.mean(), 1e-13));
        assert!(close(merged.m2(), all.m2(), 1e-13));
        assert!(close(merged.m3(), all.m3(), 1e-11));
        assert!(close(merged.m4(), all.m4(), 1e-12));
    }

    /// Merging summaries whose means are far apart (`0` and `100`, spread about `1`) and
    /// whose sizes differ (7 and 13 values): the cross terms in `δ = 100` dominate every
    /// central sum, and the merge equals pushing all 20 values, in either order.
    #[test]
    fn merge_of_summaries_far_apart_equals_push() {
        let a: Vec<f64> = (0..7).map(|i| (i as f64 - 2.0) * 0.5).collect();
        let b: Vec<f64> = (0..13)
            .map(|i| 100.0 + ((i * i) % 5) as f64 * 0.25)
            .collect();
        for (first, second) in [(&a, &b), (&b, &a)] {
            let mut merged = Moments::from_slice(first);
            merged.merge(&Moments::from_slice(second));
            let all: Vec<f64> = first.iter().chain(second.iter()).copied().collect();
            let pushed = Moments::from_slice(&all);
            assert_eq!(merged.count(), 20);
            assert!(close(merged.mean(), pushed.mean(), 1e-15));
            assert!(close(merged.m2(), pushed.m2(), 1e-13));
            assert!(
                close(merged.m3(), pushed.m3(), 1e-12),
                "{} {}",
                merged.m3(),
                pushed.m3()
            );
            assert!(
                close(merged.m4(), pushed.m4(), 1e-12),
                "{} {}",
                merged.m4(),
                pushed.m4()
            );
        }
    }

    /// The largest value's share of `Σx²` is 1 when `Σx²` overflows (here 200 values of
    /// `10¹⁵⁴`, each square finite): nothing can be said of a variance that did not fit.
    #[test]
    fn max_share_is_one_when_the_sum_of_squares_overflows() {
        let m = Moments::repeated(1e154, 200);
        assert!(!m.sum_sq().is_finite() && (m.max_abs() * m.max_abs()).is_finite());
        assert_eq!(m.max_share(), 1.0);
    }

    #[test]
    fn empty_and_single() {
        let e = Moments::new();
        assert_eq!(e, Moments::default());
        assert_eq!(
            (e.mean(), e.variance(), e.std_error(), e.skewness()),
            (0.0, 0.0, 0.0, 0.0)
        );
        assert_eq!((e.kurtosis(), e.max_share()), (0.0, 0.0));
        let mut one = Moments::new();
        one.push(3.0);
        assert_eq!(
            (one.mean(), one.variance(), one.std_error()),
            (3.0, 0.0, 0.0)
        );
        let mut m = one;
        m.merge(&Moments::new());
        assert_eq!(m, one);
        let mut m = Moments::new();
        m.merge(&one);
        assert_eq!(m, one);
        assert_eq!(Moments::repeated(2.5, 0), Moments::new());
    }

    #[test]
    fn repeated_matches_pushes_and_counts_hits() {
        let r = Moments::repeated(-1.5, 10);
        let p = Moments::from_slice(&[-1.5; 10]);
        assert_eq!(r, p, "pushing a constant is exact");
        assert_eq!(Moments::repeated(0.0, 7).nonzero(), 0);
    }

    #[test]
    fn same_sequence_is_bit_identical() {
        let build = || {
            let mut total = Moments::new();
            for k in 0..50 {
                let chunk: Vec<f64> = (0..33).map(|i| ((i * k) as f64).sin()).collect();
                total.merge(&Moments::from_slice(&chunk));
            }
            total
        };
        let (a, b) = (build(), build());
        assert_eq!(a.mean().to_bits(), b.mean().to_bits());
        assert_eq!(a.m4().to_bits(), b.m4().to_bits());
        assert_eq!(a, b);
    }

    /// Batch `k` of the accuracy tests: `nb` values, half `a − d`, half `a + d`, with
    /// `a = c + k·h` (rounded: the reference below uses the rounded values).
    fn two_point_batch(c: f64, h: f64, d: f64, k: u64, nb: u64) -> Moments {
        let a = c + k as f64 * h;
        let mut m = Moments::repeated(a - d, nb / 2);
        m.merge(&Moments::repeated(a + d, nb / 2));
        m
    }

    /// 10⁴ batches of 10⁴ values (`n = 10⁸`) merged in order, against a two-pass
    /// reference over the same (rounded) values with compensated sums. With dyadic `h, d`
    /// the closed forms `x̄ = c + h(K−1)/2`, `M₂ = N·d² + n_b·h²·K(K²−1)/12` hold exactly.
    fn check_merged_1e8(c: f64, h: f64, d: f64) {
        use crate::math::NeumaierSum;
        const K: u64 = 10_000;
        const NB: u64 = 10_000;
        let mut total = Moments::new();
        for k in 0..K {
            total.merge(&two_point_batch(c, h, d, k, NB));
        }
        let n = (K * NB) as f64;
        let half = (NB / 2) as f64;
        let mut sum = NeumaierSum::new();
        for k in 0..K {
            let a = c + k as f64 * h;
            sum.add(half * (a - d));
            sum.add(half * (a + d));
        }
        let ref_mean = sum.value() / n;
        let mut m2 = NeumaierSum::new();
        for k in 0..K {
            let a = c + k as f64 * h;
            m2.add(half * crate::math::sqr((a - d) - ref_mean));
            m2.add(half * crate::math::sqr((a + d) - ref_mean));
        }
        let ref_var = m2.value() / (n - 1.0);
        assert_eq!(total.count(), K * NB);
        println!(
            "c = {c:e}, h = {h}: mean rel err {:e}, variance rel err {:e}",
            total.mean() / ref_mean - 1.0,
            total.variance() / ref_var - 1.0
        );
        assert!(close(total.mean(), ref_mean, 1e-12));
        assert!(close(total.mean() - c, ref_mean - c, 1e-9));
        assert!(close(total.variance(), ref_var, 1e-12));
        if h == 1.0 / 1024.0 && d == 0.25 {
            let kf = K as f64;
            let exact_m2 = n * d * d + NB as f64 * h * h * kf * (kf * kf - 1.0) / 12.0;
            assert!(close(total.mean(), c + h * (kf - 1.0) / 2.0, 1e-15));
            assert!(close(total.variance(), exact_m2 / (n - 1.0), 1e-12));
        }
    }

    #[test]
    fn merging_1e4_batches_to_1e8_is_exact_to_1e12() {
        check_merged_1e8(0.0, 1.0 / 1024.0, 0.25);
        check_merged_1e8(0.3, 1e-3, 0.1);
    }

    #[test]
    fn merging_1e4_batches_with_offset_1e8_is_exact_to_1e12() {
        check_merged_1e8(1e8, 1.0 / 1024.0, 0.25);
        check_merged_1e8(1e8, 1e-3, 0.1);
    }

    #[test]
    fn offset_1e8_plus_uniform_noise_no_cancellation() {
        // Reference: the same data minus the offset (exact by Sterbenz), summarised without
        // an offset. With a plain mean, its rounding drift (a random walk of ½ulp(10⁸) steps)
        // enters M₂ at first order, ≈ 2e-8 relative here; the double-word mean removes the
        // drift, leaving rounding of δ relative to δ itself. Bound: 1e-10.
        const SEED: u64 = 0x5eed_0101;
        const N: usize = 1_000_000;
        let offset = 1e8;
        let mut rng = crate::points::stream::batch_rng(SEED, 0);
        let (mut shifted, mut reference) = (Moments::new(), Moments::new());
        let (mut naive_sum, mut naive_sq) = (0.0f64, 0.0f64);
        for _ in 0..N {
            let x = offset + crate::points::stream::uniform(&mut rng);
            shifted.push(x);
            reference.push(x - offset);
            naive_sum += x;
            naive_sq += x * x;
        }
        let reference_var = reference.variance();
        assert!(close(shifted.variance(), reference_var, 1e-10));
        assert!((shifted.mean() - (offset + reference.mean())).abs() <= 1e-12 * offset);
        let naive_var = (naive_sq - naive_sum * naive_sum / N as f64) / (N - 1) as f64;
        println!(
            "offset 1e8: variance rel err {:e} (naive {:e}), mean abs err {:e}",
            shifted.variance() / reference_var - 1.0,
            naive_var / reference_var - 1.0,
            shifted.mean() - (offset + reference.mean())
        );
        assert!(
            (naive_var - reference_var).abs() > 0.01 * reference_var,
            "the naive formula cancels catastrophically (got {naive_var})"
        );
    }

    /// `from_batch` (two passes, 16 partial sums, the binomial correction by `c = S₁/n`)
    /// gives the moments `push` gives, field by field, on batches of 1, 2, 15, 16, 17 and
    /// 4099 values with zeros among them: offset by `10¹⁵` (ulp `0.125`), where the first
    /// pass's mean is off by a sizeable part of the spread and the corrections carry the
    /// result, against the same values shifted back to `0` exactly (Sterbenz) and pushed.
    #[test]
    fn from_batch_equals_pushing_the_values() {
        use crate::points::stream::{batch_rng, uniform};
        const SEED: u64 = 0x5eed_3131;
        let offset = 1e15;
        let mut rng = batch_rng(SEED, 0);
        for len in [1usize, 2, 15, 16, 17, 4099] {
            // Multiples of 1/8 in [−1, 3), skewed (u² puts more of them low).
            let shifted: Vec<f64> = (0..len)
                .map(|_| {
                    let u = uniform(&mut rng);
                    ((32.0 * u * u).floor() - 8.0) / 8.0
                })
                .collect();
            let xs: Vec<f64> = shifted.iter().map(|d| offset + d).collect();
            assert!(xs.iter().zip(&shifted).all(|(x, d)| x - offset == *d));
            let (batch, reference) = (Moments::from_batch(&xs), Moments::from_slice(&shifted));
            let near_zero = Moments::from_batch(&shifted);
            let largest = shifted.iter().fold(f64::MIN, |a, &b| a.max(b));
            assert_eq!((batch.count(), batch.nonzero()), (len as u64, len as u64));
            assert_eq!(batch.max_abs(), offset + largest);
            assert_eq!(near_zero.nonzero(), reference.nonzero(), "{len}");
            assert_eq!(near_zero.max_abs(), reference.max_abs(), "{len}");
            assert!(
                (batch.mean() - (offset + reference.mean())).abs() <= 0.125,
                "{len}"
            );
            let n = len as f64;
            let (m2, sd) = (reference.m2(), (reference.m2() / n).sqrt());
            for (m, what) in [(batch, "offset"), (near_zero, "near zero")] {
                assert!(
                    (m.m2() - m2).abs() <= 1e-12 * m2,
                    "{len} {what}: M₂ {} vs {m2}",
                    m.m2()
                );
                let m3_scale = n * sd * sd * sd;
                assert!(
                    (m.m3() - reference.m3()).abs() <= 1e-12 * m3_scale,
                    "{len} {what}: M₃ {} vs {}",
                    m.m3(),
                    reference.m3()
                );
                let m4 = reference.m4();
                assert!(
                    (m.m4() - m4).abs() <= 1e-12 * m4,
                    "{len} {what}: M₄ {} vs {m4}",
                    m.m4()
                );
            }
        }
    }

    /// Values whose fourth powers overflow (`±1e103`: `Σ(x − x̄)⁴ = 2e412`) give a
    /// non-finite `M₄` from `from_batch`, as from `push`, never a finite stand-in such as `0`
    /// (which would read as kurtosis `0` and pass every check downstream).
    #[test]
    fn from_batch_keeps_an_overflowed_fourth_moment_non_finite() {
        for xs in [
            vec![-1e103, 1e103],
            vec![0.0, 1e100],
            vec![1e200, -1e200, 3e200],
        ] {
            let (batch, pushed) = (Moments::from_batch(&xs), Moments::from_slice(&xs));
            assert!(!pushed.m4().is_finite(), "{xs:?}: push {:e}", pushed.m4());
            assert!(
                !batch.m4().is_finite(),
                "{xs:?}: from_batch {:e}",
                batch.m4()
            );
            assert_eq!(batch.kurtosis(), f64::MAX, "{xs:?}");
        }
        // Below the overflow both are finite and agree.
        let (batch, pushed) = (
            Moments::from_batch(&[-1e70, 1e70]),
            Moments::from_slice(&[-1e70, 1e70]),
        );
        assert!(close(batch.m4(), 2e280, 1e-15) && close(pushed.m4(), 2e280, 1e-15));
    }

    #[test]
    fn serde_round_trip() {
        let m = Moments::from_slice(&[1.0, 0.0, 2.5]);
        let s = serde_json::to_string(&m).unwrap();
        let back: Moments = serde_json::from_str(&s).unwrap();
        // serde_json parses floats to within one ulp unless its `float_roundtrip` feature
        // is on (it is not): counts exact, floats to 1e-15 relative.
        assert_eq!((back.count(), back.nonzero()), (m.count(), m.nonzero()));
        assert!(close(back.mean(), m.mean(), 1e-15) && close(back.m4(), m.m4(), 1e-15));
        assert_eq!(back.max_abs(), m.max_abs());
    }
}
