//! Point sets that span a whole run: one jittered grid or one scrambled Sobol net of `N`
//! points, however many batches the run is cut into.
//!
//! The per-batch point sets ([`PointSet::Stratified`], [`PointSet::Sobol`]) make every batch
//! of 4096 its own point set, so past one batch a run is the mean of independent sets and
//! its error falls as `N^(−1/2)` again. Here point `i` of a run of `N` (`i = offset + t`
//! for point `t` of a batch starting at `offset`) is point `i` of one set of `N` points, so
//! the run converges at the set's own rate up to `N`. The points of a batch depend on
//! `(seed, batch, offset, N)` alone: the shared part (grid, scrambling seeds) on the run's
//! seed and `N`, the rest (jitter) on the batch's own stream, so the result does not depend
//! on the thread count.
//!
//! # Points
//!
//! - [`PointSet::StratifiedRun`]: in 1D, `x_i = (i + u_i)/N`; in 2D, cell `i` of an
//!   `n_x × n_y` grid (`n_x·n_y = N`, `n_x` the largest divisor of `N` not above `√N`, so a
//!   `k × k` grid when `N = k²`), `(c_x + u, c_y + v)/(n_x, n_y)` with
//!   `(c_x, c_y) = (i mod n_x, ⌊i/n_x⌋)`; `u, v` from the batch's stream (jittered
//!   sampling, pbrt-v4 §8.5).
//! - [`PointSet::SobolRun`]: the first two dimensions of Sobol's sequence (Sobol 1967): `x₀`
//!   the base-2 radical inverse of `i`, `x₁ = ⊕_j i_j·v_j` with the direction numbers of
//!   the primitive polynomial `x + 1` (`m_1 = 1`, `m_k = 2m_{k−1} ⊕ m_{k−1}`,
//!   `v_k = m_k/2^k`; Joe, Kuo 2008, "Constructing Sobol sequences with better
//!   two-dimensional projections", SIAM J. Sci. Comput. 30(5), dimension 2). Its first
//!   `2^m` points form a `(0, m, 2)`-net in base 2. Each dimension is Owen-scrambled by the
//!   hash-based nested uniform scramble of Burley 2020 ("Practical hash-based Owen
//!   scrambling", JCGT 9(4)), seeded from the run's seed: a bijection of 32-bit digits in
//!   which digit `k` is flipped by a hash of digits `1..k−1`, so every elementary interval
//!   of the net keeps exactly its one point. The 32 scrambled digits are followed by
//!   uniform ones from the batch's stream (`(x + u)/2³²`), as full nested scrambling
//!   makes every digit past the net's uniform, so each point is uniform on `[0, 1)`.
//!
//! Dimensions past the second are independent uniform numbers from the batch's stream
//! (the estimators that use spanning sets, in the convergence experiment, have one or two);
//! the verdict then gives no variance bound ([`variance_factor`]).

use super::PointSet;
use super::stream::{splitmix64, stream_seed, uniform};
use rand_xoshiro::Xoshiro256PlusPlus;

/// The most points a spanning Sobol set indexes: its points are 32-bit, `2³²` of them.
pub const SOBOL_RUN_MAX: u64 = 1 << 32;

/// The direction numbers `v_k·2³²` (`k = 1..32`) of Sobol's second dimension.
const DIRECTIONS_1: [u32; 32] = {
    let mut v = [0u32; 32];
    let mut m: u64 = 1;
    let mut k = 0;
    while k < 32 {
        v[k] = (m << (31 - k)) as u32;
        m ^= m << 1;
        k += 1;
    }
    v
};

/// Sobol's second dimension of index `i` as a 32-bit fraction.
#[inline]
fn sobol_1(i: u32) -> u32 {
    let mut x = 0u32;
    let mut bits = i;
    let mut k = 0;
    while bits != 0 {
        if bits & 1 == 1 {
            x ^= DIRECTIONS_1[k];
        }
        bits >>= 1;
        k += 1;
    }
    x
}

/// Burley's hash-based Owen scramble of a 32-bit fraction `x` (digits from the most
/// significant bit): each multiplier is even, so bit `j` of the permuted value depends on
/// bits `0..=j` of its input alone; applied to the bit-reversed `x`, digit `k` of `x`
/// depends on digits `1..=k`, which is nested uniform scrambling's structure.
#[inline]
pub fn owen_scramble(x: u32, seed: u32) -> u32 {
    let mut v = x.reverse_bits();
    v = v.wrapping_add(seed);
    v ^= v.wrapping_mul(0x6c50_b47c);
    v ^= v.wrapping_mul(0xb82f_1e52);
    v ^= v.wrapping_mul(0xc7af_e638);
    v ^= v.wrapping_mul(0x8d22_f6e6);
    v.reverse_bits()
}

/// The scrambling seed of dimension `d` of a run seeded `seed` (a stream of its own,
/// separate from the batches' streams by the mix of the seed).
fn scramble_seed(seed: u64, d: u64) -> u32 {
    (stream_seed(splitmix64(seed ^ 0x0c1a_55ed_5eed_0000), d) >> 32) as u32
}

/// The grid `n_x × n_y` of a 2D jittered set of `n` points: `n_x` the largest divisor of `n`
/// not above `√n` (shared by the per-batch [`PointSet::Stratified`] grid).
pub(super) fn grid(n: u64) -> (u64, u64) {
    let nx = (1..=n.isqrt())
        .rev()
        .find(|d| n.is_multiple_of(*d))
        .unwrap_or(1);
    (nx, n / nx)
}

/// Where a batch lies in the run whose spanning set it fills.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Span {
    /// The run's seed (the scrambling seeds come from it).
    pub seed: u64,
    /// The index of the batch's first point in the run.
    pub offset: u64,
    /// The run's number of points `N`.
    pub total: u64,
}

/// Fills `out` with points `offset .. offset + n` (`dims` numbers each) of the spanning set
/// `set` of the run `span`, the jitter and the dimensions past the second from `rng` (the
/// batch's stream). `set` is [`PointSet::StratifiedRun`] or [`PointSet::SobolRun`]; a
/// per-batch set is filled by [`PointSet::fill`].
pub fn fill(
    set: PointSet,
    span: Span,
    rng: &mut Xoshiro256PlusPlus,
    n: usize,
    dims: usize,
    out: &mut Vec<f64>,
) {
    let Span {
        seed,
        offset,
        total,
    } = span;
    out.clear();
    out.resize(n * dims, 0.0);
    if n == 0 || dims == 0 {
        return;
    }
    let total = total.max(offset + n as u64);
    let below_one = |x: f64| x.min(crate::math::ONE_MINUS_EPSILON);
    match set {
        PointSet::StratifiedRun => {
            let (nx, ny) = grid(total);
            for t in 0..n {
                let i = offset + t as u64;
                let p = &mut out[t * dims..(t + 1) * dims];
                if dims == 1 {
                    p[0] = below_one((i as f64 + uniform(rng)) / total as f64);
                } else {
                    let (cx, cy) = (i % nx, i / nx);
                    p[0] = below_one((cx as f64 + uniform(rng)) / nx as f64);
                    p[1] = below_one((cy as f64 + uniform(rng)) / ny as f64);
                }
                p.iter_mut().skip(2).for_each(|x| *x = uniform(rng));
            }
        }
        _ => {
            let s = [scramble_seed(seed, 0), scramble_seed(seed, 1)];
            // The digits past the 32nd are uniform, as full nested scrambling makes them:
            // (x + u)/2³², so each point is uniform on [0, 1) and the net is unchanged.
            let scale = 1.0 / SOBOL_RUN_MAX as f64;
            for t in 0..n {
                // Indices past 2³² wrap: the verdict gives no bound for such runs.
                let i = (offset + t as u64) as u32;
                let p = &mut out[t * dims..(t + 1) * dims];
                let x0 = owen_scramble(i.reverse_bits(), s[0]);
                p[0] = below_one((x0 as f64 + uniform(rng)) * scale);
                if dims > 1 {
                    let x1 = owen_scramble(sobol_1(i), s[1]);
                    p[1] = below_one((x1 as f64 + uniform(rng)) * scale);
                }
                p.iter_mut().skip(2).for_each(|x| *x = uniform(rng));
            }
        }
    }
}

/// `Γ` of the bound `Var[Ȳ] ≤ Γ·σ²/N` on the mean of a run of `total` samples of an
/// estimator of `dims` dimensions over the spanning set `set`, where one is known; `None`
/// otherwise (a per-batch set, more than two dimensions, or a Sobol run that is not a
/// whole net).
///
/// - Jittered sampling with `N` equal-probability cells, one point each: `Var[Ȳ] =
///   Σσ_c²/N²` with `σ_c²` the variance within cell `c`, and `Σσ_c²/N ≤ σ²` by the law of
///   total variance, so `Γ = 1` (Owen 2013, *Monte Carlo theory, methods and examples*,
///   §10.4, "stratification never increases variance" under proportional allocation).
/// - A nested-uniform-scrambled `(0, m, s)`-net in base `b`: `Γ = (b/(b−1))^(s−1)` (Owen
///   1998, "Scrambling Sobol' and Niederreiter–Xing points", J. Complexity 14(4),
///   Theorem 1): `1` in 1D, `2` for the 2D Sobol net, for `N = 2^m ≤ 2³²`.
pub fn variance_factor(set: PointSet, total: u64, dims: usize) -> Option<f64> {
    match set {
        _ if dims == 0 || dims > 2 => None,
        PointSet::StratifiedRun => Some(1.0),
        PointSet::SobolRun if total.is_power_of_two() && total <= SOBOL_RUN_MAX => {
            Some(if dims == 1 { 1.0 } else { 2.0 })
        }
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::points::stream::batch_rng;

    /// The points of a spanning set of `total`, filled in batches of `batch`.
    fn points(set: PointSet, seed: u64, total: u64, batch: u64, dims: usize) -> Vec<f64> {
        let mut all = Vec::new();
        let mut buf = Vec::new();
        let mut k = 0;
        while k * batch < total {
            let n = (total - k * batch).min(batch) as usize;
            let span = Span {
                seed,
                offset: k * batch,
                total,
            };
            fill(set, span, &mut batch_rng(seed, k), n, dims, &mut buf);
            all.extend_from_slice(&buf);
            k += 1;
        }
        all
    }

    /// Whether every elementary interval `[a/2^p, (a+1)/2^p) × [b/2^q, (b+1)/2^q)` with
    /// `p + q = m` holds exactly one of the `2^m` points: the `(0, m, 2)`-net property.
    fn is_net(pts: &[f64], m: u32) -> bool {
        (0..=m).all(|p| {
            let q = m - p;
            let mut seen = vec![false; 1 << m];
            pts.chunks_exact(2).all(|x| {
                let a = (x[0] * (1u64 << p) as f64) as usize;
                let b = (x[1] * (1u64 << q) as f64) as usize;
                let cell = a << q | b;
                !std::mem::replace(&mut seen[cell], true)
            })
        })
    }

    #[test]
    fn sobol_second_dimension_has_the_known_direction_numbers() {
        // m_k = 1, 3, 5, 15, 17, 51, 85, 255 (Joe–Kuo's dimension 2).
        let m: Vec<u32> = (0..8).map(|k| DIRECTIONS_1[k] >> (31 - k)).collect();
        assert_eq!(m, [1, 3, 5, 15, 17, 51, 85, 255]);
    }

    /// The spanning Sobol set of `2^m` points is one `(0, m, 2)`-net, filled in batches of
    /// 4096; batches that are their own nets (the per-batch construction, planted) are not.
    #[test]
    fn a_sobol_run_is_one_net_across_batches() {
        const SEED: u64 = 0x5eed_5a11;
        for m in [4, 10, 14] {
            let pts = points(PointSet::SobolRun, SEED, 1 << m, 4096, 2);
            assert!(is_net(&pts, m), "2^{m} points");
        }
        // Planted: each batch of 4096 its own scrambled net (other seeds per batch).
        let mut planted = Vec::new();
        for k in 0..2u64 {
            planted.extend(points(PointSet::SobolRun, SEED + k, 4096, 4096, 2));
        }
        assert!(
            !is_net(&planted, 13),
            "two nets of 2^12 are not one of 2^13"
        );
        // Planted: no scrambling structure (independent uniforms) is not a net either.
        let indep: Vec<f64> = {
            let mut rng = batch_rng(SEED, 0);
            (0..2 << 10).map(|_| uniform(&mut rng)).collect()
        };
        assert!(!is_net(&indep, 10));
    }

    #[test]
    fn stratified_run_puts_one_point_in_each_cell_of_the_whole_grid() {
        const SEED: u64 = 0x5eed_5a12;
        let total = 128 * 128;
        let pts = points(PointSet::StratifiedRun, SEED, total, 4096, 2);
        let mut seen = vec![false; total as usize];
        for x in pts.chunks_exact(2) {
            let c = (x[0] * 128.0) as usize + 128 * (x[1] * 128.0) as usize;
            assert!(!std::mem::replace(&mut seen[c], true));
        }
        let pts = points(PointSet::StratifiedRun, SEED, 10_000, 4096, 1);
        let mut seen = vec![false; 10_000];
        for &x in &pts {
            assert!(!std::mem::replace(&mut seen[(x * 10_000.0) as usize], true));
        }
    }

    #[test]
    fn scramble_is_a_bijection_that_keeps_prefixes() {
        // On 2^12 values spread over the top 12 bits the scramble permutes the top 12 bits.
        let mut seen = vec![false; 1 << 12];
        for i in 0u32..1 << 12 {
            let y = owen_scramble(i << 20, 0x1234_5678) >> 20;
            assert!(!std::mem::replace(&mut seen[y as usize], true));
        }
    }

    #[test]
    fn points_lie_in_the_unit_cube_and_the_factor_is_stated() {
        for set in [PointSet::StratifiedRun, PointSet::SobolRun] {
            let pts = points(set, 7, 5000, 4096, 3);
            assert!(pts.iter().all(|x| (0.0..1.0).contains(x)));
        }
        assert_eq!(variance_factor(PointSet::SobolRun, 1 << 20, 2), Some(2.0));
        assert_eq!(variance_factor(PointSet::SobolRun, 1 << 20, 1), Some(1.0));
        assert_eq!(variance_factor(PointSet::SobolRun, 3 << 20, 2), None);
        assert_eq!(variance_factor(PointSet::SobolRun, 1 << 20, 3), None);
        assert_eq!(variance_factor(PointSet::StratifiedRun, 1000, 2), Some(1.0));
        assert_eq!(variance_factor(PointSet::Sobol, 1 << 20, 2), None);
    }
}
