//! Adaptive quadrature: Gauss–Kronrod (7–15) on an interval and Genz–Malik (degree 7 with an
//! embedded degree 5 rule) on a rectangle, both with global error-driven subdivision.
//!
//! Both integrators keep every piece of the domain in a priority queue ordered by its error
//! estimate and split the worst piece until the total estimated error is below
//! `max(tol.abs, tol.rel·|value|)` or the next split would exceed `tol.max_evals`. A jump
//! inside the domain (a support edge, a point or a curve) is handled by refinement: only
//! the pieces that straddle it keep a large error estimate, so the queue refines toward it.
//! In 1D a support edge (a node where `f` is zero beside one where it is not, the interval's
//! ends included) is not left to the rule's error estimate: it is bounded by the step times
//! the length, located by bisection on point values, and the interval split there, so the
//! edge costs about 50 evaluations instead of a refinement. In 2D a curve of jumps is what
//! [`integrate_2d_edges`] is for: iterated 1D integrals, each locating the edge on its line.
//!
//! # Example
//! ```
//! use glam::DVec2;
//! use mclab::stats::quadrature::{integrate_1d, integrate_2d, Tolerance};
//! let q = integrate_1d(|x| x.exp(), 0.0, 1.0, Tolerance::default());
//! assert!((q.value - (1f64.exp() - 1.0)).abs() < 1e-13 && q.converged);
//! let q = integrate_2d(|p| p.x * p.y, DVec2::ZERO, DVec2::ONE, Tolerance::default());
//! assert!((q.value - 0.25).abs() < 1e-15);
//! ```
//!
//! [^kronrod]: Kronrod 1965, "Nodes and weights of quadrature formulas"; the error
//!     estimate's scaling is QUADPACK's (Piessens, de Doncker-Kapenga, Überhuber, Kahaner 1983,
//!     "QUADPACK: a subroutine package for automatic integration", §2.2.2, routine QK15).
//! [^genz]: Genz, Malik 1980, "An adaptive algorithm for numerical integration over an
//!     n-dimensional rectangular region", J. Comput. Appl. Math. 6(4); the axis choice by
//!     fourth divided differences is theirs.

use crate::math::NeumaierSum;
use glam::DVec2;
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// When to stop refining: the estimated error is at most `max(abs, rel·|value|)`, or the
/// next subdivision would use more than `max_evals` evaluations of the integrand.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerance {
    /// Absolute error goal.
    pub abs: f64,
    /// Relative error goal.
    pub rel: f64,
    /// Cap on integrand evaluations (the first rule is always applied).
    pub max_evals: usize,
}

impl Default for Tolerance {
    /// `abs = 1e-14`, `rel = 1e-12`, `max_evals = 200 000`.
    fn default() -> Self {
        Self {
            abs: 1e-14,
            rel: 1e-12,
            max_evals: 200_000,
        }
    }
}

impl Tolerance {
    /// The error goal for an integral of size `value`.
    #[inline]
    fn goal(&self, value: f64) -> f64 {
        self.abs.max(self.rel * value.abs())
    }

    /// Whether `error` meets the goal (a NaN error never does).
    #[inline]
    fn met(&self, error: f64, value: f64) -> bool {
        error <= self.goal(value)
    }
}

/// The result of an adaptive integration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Quadrature {
    /// The estimate of the integral.
    pub value: f64,
    /// The estimated absolute error (a sum of per-piece estimates: an upper estimate).
    pub error: f64,
    /// Evaluations of the integrand used.
    pub evals: usize,
    /// Whether `error ≤ max(tol.abs, tol.rel·|value|)` was reached within the cap.
    pub converged: bool,
    /// Whether some piece showed a jump: a support edge (some of its interior points zero,
    /// others not) or a rim value far outside the range of its interior values. Cells with a
    /// jump are what [`integrate_2d_edges`] is for.
    pub jump: bool,
}

impl Quadrature {
    /// The integral over an empty domain: exactly zero, converged, no evaluations.
    pub const ZERO: Quadrature = Quadrature {
        value: 0.0,
        error: 0.0,
        evals: 0,
        converged: true,
        jump: false,
    };
}

// Gauss–Kronrod 15-point nodes on [−1, 1] (non-negative half, descending) and weights, with the
// weights of the embedded 7-point Gauss rule at the odd-indexed nodes (and the centre).
const XGK: [f64; 8] = [
    0.991_455_371_120_812_6,
    0.949_107_912_342_758_5,
    0.864_864_423_359_769_1,
    0.741_531_185_599_394_4,
    0.586_087_235_467_691_1,
    0.405_845_151_377_397_2,
    0.207_784_955_007_898_5,
    0.0,
];
const WGK: [f64; 8] = [
    0.022_935_322_010_529_22,
    0.063_092_092_629_978_55,
    0.104_790_010_322_250_2,
    0.140_653_259_715_525_9,
    0.169_004_726_639_267_9,
    0.190_350_578_064_785_4,
    0.204_432_940_075_298_9,
    0.209_482_141_084_727_8,
];
const WG: [f64; 4] = [
    0.129_484_966_168_869_7,
    0.279_705_391_489_276_7,
    0.381_830_050_505_118_9,
    0.417_959_183_673_469_4,
];

/// One interval of the 1D queue.
#[derive(Debug, Clone, Copy)]
struct Piece1 {
    a: f64,
    b: f64,
    value: f64,
    error: f64,
    jump: bool,
    /// Two adjacent nodes, the first where `f` is zero and the second where it is not,
    /// when the piece holds a support edge between them.
    bracket: Option<(f64, f64)>,
    /// What is known of `f` on each end.
    ends: (End, End),
    /// Evaluations the rule used.
    evals: usize,
}

/// A piece of the queue, ordered by error estimate (largest first); NaN errors come first so
/// that they are looked at, then stay (a NaN never compares below a goal).
#[derive(Debug, Clone, Copy)]
struct ByError<T>(f64, T);

impl<T> PartialEq for ByError<T> {
    fn eq(&self, other: &Self) -> bool {
        self.0.total_cmp(&other.0) == Ordering::Equal
    }
}
impl<T> Eq for ByError<T> {}
impl<T> PartialOrd for ByError<T> {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl<T> Ord for ByError<T> {
    fn cmp(&self, other: &Self) -> Ordering {
        self.0.total_cmp(&other.0)
    }
}

/// What a piece of the 1D queue knows of `f` at one of its ends.
#[derive(Debug, Clone, Copy, PartialEq)]
enum End {
    /// Evaluate `f` there.
    Look,
    /// A located support edge: `f`'s value on this piece's side of it (the value at the
    /// float beside the edge), not evaluated again.
    Edge(f64),
    /// Not looked at (a split point of an integrand without steps: only the interval's
    /// own ends are looked at there).
    Skip,
}

/// The 15-point Kronrod rule on `[a, b]` with QUADPACK's error estimate.
fn gk15(f: &impl Fn(f64) -> f64, a: f64, b: f64, steps: bool, ends: (End, End)) -> Piece1 {
    let center = 0.5 * (a + b);
    let half = 0.5 * (b - a);
    let fc = f(center);
    let mut kronrod = WGK[7] * fc;
    let mut gauss = WG[3] * fc;
    let mut abs_sum = WGK[7] * fc.abs();
    let mut fv = [(0.0, 0.0); 7];
    for (j, slot) in fv.iter_mut().enumerate() {
        let dx = half * XGK[j];
        let (f1, f2) = (f(center - dx), f(center + dx));
        kronrod += WGK[j] * (f1 + f2);
        abs_sum += WGK[j] * (f1.abs() + f2.abs());
        if j % 2 == 1 {
            gauss += WG[j / 2] * (f1 + f2);
        }
        *slot = (f1, f2);
    }
    let mean = 0.5 * kronrod;
    let mut asc = WGK[7] * (fc - mean).abs();
    for (j, &(f1, f2)) in fv.iter().enumerate() {
        asc += WGK[j] * ((f1 - mean).abs() + (f2 - mean).abs());
    }
    let value = kronrod * half;
    let res_abs = abs_sum * half.abs();
    let res_asc = asc * half.abs();
    let mut error = ((kronrod - gauss) * half).abs();
    if res_asc != 0.0 && error != 0.0 {
        error = res_asc * (200.0 * error / res_asc).powf(1.5).min(1.0);
    }
    if res_abs > f64::MIN_POSITIVE / (50.0 * f64::EPSILON) {
        error = error.max(50.0 * f64::EPSILON * res_abs);
    }
    // A support edge inside the interval (a node zero beside one that is not): the
    // Kronrod–Gauss difference of a step can vanish by accident of where the step falls
    // between nodes, so it is not trusted. What the step can move is bounded by the
    // interval's length times the step's height, taken as the non-zero value beside the
    // zero; bisection halves that bound, so the edge is located geometrically. (A function
    // that falls continuously to zero there has a small value beside it, and the bound
    // shrinks faster than the interval.)
    // The ends too (up to two more evaluations, used only here): a step between an end and
    // the outermost node (0.9915 of the half-width out) is otherwise invisible. An end that
    // is an edge already located is not looked at again (its value is either side's).
    let mut nodes = [(center, fc); 17];
    for (j, &(f1, f2)) in fv.iter().enumerate() {
        nodes[j + 1] = (center - half * XGK[j], f1);
        nodes[15 - j] = (center + half * XGK[j], f2);
    }
    let end_value = |end: End, x: f64| match end {
        End::Look => Some(f(x)),
        End::Edge(v) => Some(v),
        End::Skip => None,
    };
    let (va, vb) = (end_value(ends.0, a), end_value(ends.1, b));
    // A located edge is not a step again (its value is the piece's own side's).
    nodes[0] = match (ends.0, va) {
        (End::Look, Some(v)) if steps => (a, v),
        _ => nodes[1],
    };
    nodes[16] = match (ends.1, vb) {
        (End::Look, Some(v)) if steps => (b, v),
        _ => nodes[15],
    };
    // An end value far outside the range of the interior values: `f` changes steeply
    // between the outermost node and the end (an iterated integral that falls to zero over
    // a sliver beside a located edge, where a step test sees no zero). What the rule cannot
    // see is the strip of `(1 − x₇)/2` of the length beyond each outermost node; the bound
    // keeps the piece in line for refinement toward the end. Only where the outermost node
    // does not itself lead toward the end value: an integrand that grows toward the end (an
    // integrable singularity, its edge value the float beside it) shows that growth in its
    // nodes, and the Kronrod–Gauss estimate refines toward it as QUADPACK's does; its end
    // value would bound nothing useful (and may be infinite).
    let (lo, hi) = nodes[1..16]
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &(_, v)| {
            (lo.min(v), hi.max(v))
        });
    let strip = 0.5 * (1.0 - XGK[0]) * (b - a).abs();
    for (v, outer) in [(va, nodes[1].1), (vb, nodes[15].1)] {
        let Some(v) = v.filter(|v| v.is_finite()) else {
            continue;
        };
        let excess = (v - hi).max(lo - v);
        // Growth is seen when the interior values differ and the outermost is their
        // extreme on the end value's side (a flat interior shows no growth).
        let seen = hi > lo && if v > hi { outer == hi } else { outer == lo };
        if excess > 2.0 * (hi - lo) && !seen {
            error = error.max(excess * strip);
        }
    }
    let (mut step, mut bracket) = (f64::NEG_INFINITY, None);
    for w in nodes.windows(2) {
        let ((x0, f0), (x1, f1)) = (w[0], w[1]);
        if (f0 == 0.0) != (f1 == 0.0) && f0.abs().max(f1.abs()) > step {
            step = f0.abs().max(f1.abs());
            bracket = Some(if f0 == 0.0 { (x0, x1) } else { (x1, x0) });
        }
    }
    let jump = step > f64::NEG_INFINITY;
    if jump && steps {
        error = error.max(step * (b - a).abs());
    }
    Piece1 {
        a,
        b,
        value,
        error,
        jump,
        bracket: if steps { bracket } else { None },
        ends,
        evals: 15 + usize::from(ends.0 == End::Look) + usize::from(ends.1 == End::Look),
    }
}

/// Where `f` turns from zero (at `zero`) to non-zero (at `nonzero`): bisection to adjacent
/// floats, or 64 halvings; with `f` at the last non-zero point and the evaluations used.
fn locate_edge(f: &impl Fn(f64) -> f64, mut zero: f64, mut nonzero: f64) -> (f64, f64, usize) {
    let mut evals = 1;
    let mut f_nonzero = f(nonzero);
    for _ in 0..64 {
        let mid = 0.5 * (zero + nonzero);
        if mid == zero || mid == nonzero {
            break;
        }
        evals += 1;
        let v = f(mid);
        if v == 0.0 {
            zero = mid;
        } else {
            (nonzero, f_nonzero) = (mid, v);
        }
    }
    (0.5 * (zero + nonzero), f_nonzero, evals)
}

/// `∫ₐᵇ f(x) dx` by adaptive Gauss–Kronrod (7–15) with global subdivision.
///
/// # Method
/// The interval of largest error estimate is bisected until the summed estimate meets
/// `tol` or the cap is reached[^kronrod]. Intervals too short to bisect in `f64` are set
/// aside (their error still counts). `b < a` integrates `−∫_b^a`; `a == b` is `0`.
/// A support edge (a node or an end where `f` is zero, next to one where it is not) makes
/// the error at least the step's height times the interval's length (the Kronrod–Gauss
/// difference of a step can vanish by accident), and the interval is split at the edge,
/// located by bisection on point values to adjacent floats (at most 64 evaluations).
///
/// # Example
/// ```
/// use mclab::stats::quadrature::{integrate_1d, Tolerance};
/// // a jump at 1/√2: the queue refines toward it
/// let q = integrate_1d(|x| if x < 0.5f64.sqrt() { 1.0 } else { 3.0 }, 0.0, 1.0, Tolerance::default());
/// assert!((q.value - (3.0 - 2.0 * 0.5f64.sqrt())).abs() < 1e-12);
/// ```
///
/// [^kronrod]: Piessens et al. 1983, "QUADPACK", routines QK15 and QAG.
pub fn integrate_1d(f: impl Fn(f64) -> f64, a: f64, b: f64, tol: Tolerance) -> Quadrature {
    integrate_1d_from(f, a, b, 1, tol)
}

/// [`integrate_1d`] starting from `pieces ≥ 1` equal intervals instead of one: `17·pieces`
/// first evaluations (15 nodes and the two ends each), so that a piece of support narrower
/// than one interval's node spacing is seen from the start.
///
/// # Example
/// ```
/// use mclab::stats::quadrature::{integrate_1d_from, Tolerance};
/// // support [0.40, 0.41] falls between the 15 nodes of one rule on [0, 1]
/// let f = |x: f64| if (0.40..0.41).contains(&x) { 1.0 } else { 0.0 };
/// let q = integrate_1d_from(f, 0.0, 1.0, 16, Tolerance::default());
/// assert!((q.value - 0.01).abs() < 1e-13 && q.jump);
/// ```
pub fn integrate_1d_from(
    f: impl Fn(f64) -> f64,
    a: f64,
    b: f64,
    pieces: usize,
    tol: Tolerance,
) -> Quadrature {
    adaptive_1d(f, a, b, pieces, tol, true)
}

/// [`integrate_1d_from`], with the step bound of a support edge (`steps`) or without it
/// (for an integrand known to be continuous where it falls to zero).
fn adaptive_1d(
    f: impl Fn(f64) -> f64,
    a: f64,
    b: f64,
    pieces: usize,
    tol: Tolerance,
    steps: bool,
) -> Quadrature {
    debug_assert!(a.is_finite() && b.is_finite(), "finite bounds");
    debug_assert!(pieces >= 1);
    if a == b {
        return Quadrature {
            value: 0.0,
            error: 0.0,
            evals: 0,
            converged: true,
            jump: false,
        };
    }
    if b < a {
        let q = adaptive_1d(f, b, a, pieces, tol, steps);
        return Quadrature {
            value: -q.value,
            ..q
        };
    }
    let pieces = pieces.max(1);
    let rule_evals = if steps { 17 } else { 15 };
    // Without steps a split point is not looked at; the interval's own ends are, where an
    // integrand falling to zero over a sliver beside the end shows only in the end's value.
    let split = if steps { End::Look } else { End::Skip };
    let mut evals = 0;
    let (mut value, mut error) = (0.0, 0.0);
    let mut jump = false;
    let mut queue = BinaryHeap::new();
    for k in 0..pieces {
        let x0 = a + (b - a) * (k as f64 / pieces as f64);
        let x1 = if k + 1 == pieces {
            b
        } else {
            a + (b - a) * ((k + 1) as f64 / pieces as f64)
        };
        let first = if k == 0 { End::Look } else { split };
        let last = if k + 1 == pieces { End::Look } else { split };
        let p = gk15(&f, x0, x1, steps, (first, last));
        evals += p.evals;
        value += p.value;
        error += p.error;
        jump |= p.jump;
        queue.push(ByError(p.error, p));
    }
    let mut done: Vec<Piece1> = Vec::new();
    while !tol.met(error, value) && evals + 2 * rule_evals <= tol.max_evals {
        let Some(ByError(_, worst)) = queue.pop() else {
            break;
        };
        // A piece holding a support edge is split at the edge, located by bisection on
        // point values (one evaluation a halving), rather than at its midpoint.
        let mut mid = 0.5 * (worst.a + worst.b);
        let mut inner = (split, split);
        if let Some((z, nz)) = worst.bracket {
            let (edge, f_nz, n) = locate_edge(&f, z, nz);
            evals += n;
            if edge > worst.a && edge < worst.b {
                mid = edge;
                inner = if nz > z {
                    (End::Edge(0.0), End::Edge(f_nz))
                } else {
                    (End::Edge(f_nz), End::Edge(0.0))
                };
            }
        }
        if !(mid > worst.a && mid < worst.b) {
            done.push(worst);
            continue;
        }
        let left = gk15(&f, worst.a, mid, steps, (worst.ends.0, inner.0));
        let right = gk15(&f, mid, worst.b, steps, (inner.1, worst.ends.1));
        evals += left.evals + right.evals;
        jump |= left.jump || right.jump;
        value += left.value + right.value - worst.value;
        error += left.error + right.error - worst.error;
        queue.push(ByError(left.error, left));
        queue.push(ByError(right.error, right));
    }
    let (mut v, mut e) = (NeumaierSum::new(), NeumaierSum::new());
    for p in queue.iter().map(|q| &q.1).chain(done.iter()) {
        v.add(p.value);
        e.add(p.error);
    }
    let (value, error) = (v.value(), e.value());
    Quadrature {
        value,
        error,
        evals,
        converged: error <= tol.goal(value),
        jump,
    }
}

/// One rectangle of the 2D queue: centre, half-widths, estimate, error and split axis.
#[derive(Debug, Clone, Copy)]
struct Piece2 {
    center: DVec2,
    half: DVec2,
    value: f64,
    error: f64,
    axis: usize,
    jump: bool,
}

/// Evaluations per rectangle: 17 for the rule, 8 on the rim.
const RULE_2D_EVALS: usize = 25;

// Genz–Malik generators (on [−1, 1]²) and weights per unit volume for n = 2.
const GM_L2: f64 = 0.358_568_582_800_318_1; // √(9/70)
const GM_L4: f64 = 0.948_683_298_050_513_8; // √(9/10)
const GM_L5: f64 = 0.688_247_201_611_685_3; // √(9/19)
const GM_W7: [f64; 5] = [
    -3816.0 / 19683.0,
    980.0 / 6561.0,
    1020.0 / 19683.0,
    200.0 / 19683.0,
    6859.0 / 19683.0 / 4.0,
];
const GM_W5: [f64; 4] = [-971.0 / 729.0, 245.0 / 486.0, 65.0 / 1458.0, 25.0 / 729.0];

/// The Genz–Malik degree-7 rule on one rectangle (17 points), its degree-5 error estimate
/// (raised when the rim shows a jump the rule's points miss), and the axis of largest
/// fourth difference.
fn genz_malik(f: &impl Fn(DVec2) -> f64, center: DVec2, half: DVec2) -> Piece2 {
    let at = |dx: f64, dy: f64| f(DVec2::new(center.x + dx * half.x, center.y + dy * half.y));
    let f0 = at(0.0, 0.0);
    let (f2xp, f2xm, f2yp, f2ym) = (
        at(GM_L2, 0.0),
        at(-GM_L2, 0.0),
        at(0.0, GM_L2),
        at(0.0, -GM_L2),
    );
    let (f3xp, f3xm, f3yp, f3ym) = (
        at(GM_L4, 0.0),
        at(-GM_L4, 0.0),
        at(0.0, GM_L4),
        at(0.0, -GM_L4),
    );
    let d4 = [
        at(GM_L4, GM_L4),
        at(-GM_L4, GM_L4),
        at(GM_L4, -GM_L4),
        at(-GM_L4, -GM_L4),
    ];
    let d5 = [
        at(GM_L5, GM_L5),
        at(-GM_L5, GM_L5),
        at(GM_L5, -GM_L5),
        at(-GM_L5, -GM_L5),
    ];
    let s4 = d4.iter().sum::<f64>();
    let s5 = d5.iter().sum::<f64>();
    let s2 = f2xp + f2xm + f2yp + f2ym;
    let s3 = f3xp + f3xm + f3yp + f3ym;
    let volume = 4.0 * half.x * half.y;
    let r7 = GM_W7[0] * f0 + GM_W7[1] * s2 + GM_W7[2] * s3 + GM_W7[3] * s4 + GM_W7[4] * s5;
    let r5 = GM_W5[0] * f0 + GM_W5[1] * s2 + GM_W5[2] * s3 + GM_W5[3] * s4;
    let ratio = (GM_L2 * GM_L2) / (GM_L4 * GM_L4);
    let dx = (f2xp + f2xm - 2.0 * f0 - ratio * (f3xp + f3xm - 2.0 * f0)).abs();
    let dy = (f2yp + f2ym - 2.0 * f0 - ratio * (f3yp + f3ym - 2.0 * f0)).abs();
    // Ties (an indicator often gives dx = dy = 0) go to the longer side.
    let axis = match dx.total_cmp(&dy) {
        Ordering::Greater => 0,
        Ordering::Less => 1,
        Ordering::Equal => usize::from(half.y > half.x),
    };
    let value = volume * r7;
    let mut error = (volume * (r7 - r5))
        .abs()
        .max(50.0 * f64::EPSILON * value.abs());
    // The rule's points stay 5% inside the rectangle, so a support edge clipping its rim is
    // invisible to it. Eight rim points (corners, edge midpoints) look there: a rim value far
    // outside the range of the interior values signals a jump, and keeps the piece in line
    // for refinement. (For smooth f the rim exceeds that range by a small fraction of it.)
    let interior = [f0, f2xp, f2xm, f2yp, f2ym, f3xp, f3xm, f3yp, f3ym];
    let (lo, hi) = interior
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        });
    let rim = [
        at(1.0, 1.0),
        at(-1.0, 1.0),
        at(1.0, -1.0),
        at(-1.0, -1.0),
        at(1.0, 0.0),
        at(-1.0, 0.0),
        at(0.0, 1.0),
        at(0.0, -1.0),
    ];
    let excess = rim
        .iter()
        .map(|&r| (r - hi).max(lo - r))
        .fold(0.0, f64::max);
    // What the rule cannot see is the rim strip outside `[−λ₄, λ₄]²`: a fraction
    // `1 − λ₄² = 1/10` of the rectangle, the bound used for the missed mass.
    let rim_jump = excess > 2.0 * (hi - lo);
    if rim_jump {
        error = error.max((1.0 - GM_L4 * GM_L4) * volume * excess);
    }
    // A support edge through the interior: some rule points zero, others not (a smooth
    // density vanishing on the rectangle's boundary only zeroes rim points).
    let rule = interior.iter().chain(&d4).chain(&d5);
    let edge = rule.clone().any(|&v| v == 0.0) && rule.into_iter().any(|&v| v != 0.0);
    Piece2 {
        center,
        half,
        value,
        error,
        axis,
        jump: rim_jump || edge,
    }
}

/// The rectangle between corners `lo` and `hi` as `(sign, min corner, max corner)`, `sign`
/// the orientation of the integral (`−1` when exactly one axis runs backwards); `None` when
/// it has no area.
fn oriented(lo: DVec2, hi: DVec2) -> Option<(f64, DVec2, DVec2)> {
    if lo.x == hi.x || lo.y == hi.y {
        return None;
    }
    let sign = if (hi.x < lo.x) != (hi.y < lo.y) {
        -1.0
    } else {
        1.0
    };
    Some((sign, lo.min(hi), lo.max(hi)))
}

/// `∬ f` over the rectangle `[lo.x, hi.x] × [lo.y, hi.y]` by adaptive Genz–Malik cubature.
///
/// # Method
/// Degree-7 rule with an embedded degree-5 rule on each rectangle (17 evaluations)[^genz];
/// the rectangle of largest `|R₇ − R₅|` is halved across the axis of larger fourth
/// difference (the longer axis on a tie) until the summed estimate meets `tol` or the cap
/// is reached. A pdf discontinuous along a curve (a disk's edge inside a cell) converges by
/// refinement along the curve: the error then falls roughly like `1/evals`, so state the
/// tolerance you need and a cap that can reach it. Rectangles too thin to split in `f64` are
/// set aside. An empty rectangle (`lo == hi` on an axis) is `0`; reversed bounds are
/// integrated with the sign of the orientation. Precondition: finite bounds
/// (`debug_assert!`). Each rectangle costs 25 evaluations: the 17 of the rule and 8 on its
/// rim (corners and edge midpoints), which detect a jump the rule's points, all 5% inside
/// the rectangle, would miss, and bound the missed mass by `1/10` of the rectangle times the
/// jump.
///
/// # Example
/// ```
/// use glam::DVec2;
/// use mclab::stats::quadrature::{integrate_2d, Tolerance};
/// let q = integrate_2d(|p| (p.x + p.y).exp(), DVec2::ZERO, DVec2::ONE, Tolerance::default());
/// let exact = (1f64.exp() - 1.0).powi(2);
/// assert!((q.value - exact).abs() < 1e-12 * exact);
/// ```
///
/// [^genz]: Genz, Malik 1980, "An adaptive algorithm for numerical integration over an
///     n-dimensional rectangular region", J. Comput. Appl. Math. 6(4).
pub fn integrate_2d(f: impl Fn(DVec2) -> f64, lo: DVec2, hi: DVec2, tol: Tolerance) -> Quadrature {
    cubature_2d(f, lo, hi, tol, false)
}

/// [`integrate_2d`] up to the first piece that shows a jump, where refinement stops:
/// `jump = true` and `value` is that of the pieces so far. For a caller that integrates
/// every cell with a jump again by [`integrate_2d_edges`] and discards its cubature (the
/// first pass of [`crate::stats::chi2::cell_probabilities`]): the refinements of the
/// cubature's queue are the same until the jump is seen, so `jump` is the one
/// [`integrate_2d`] reports (a jump stays seen), and a cell without a jump gets
/// [`integrate_2d`]'s result bit for bit.
pub fn integrate_2d_until_jump(
    f: impl Fn(DVec2) -> f64,
    lo: DVec2,
    hi: DVec2,
    tol: Tolerance,
) -> Quadrature {
    cubature_2d(f, lo, hi, tol, true)
}

/// The adaptive cubature of [`integrate_2d`]; with `until_jump`, that of
/// [`integrate_2d_until_jump`].
fn cubature_2d(
    f: impl Fn(DVec2) -> f64,
    lo: DVec2,
    hi: DVec2,
    tol: Tolerance,
    until_jump: bool,
) -> Quadrature {
    debug_assert!(lo.is_finite() && hi.is_finite(), "finite bounds");
    let Some((sign, lo, hi)) = oriented(lo, hi) else {
        return Quadrature::ZERO;
    };
    let first = genz_malik(&f, 0.5 * (lo + hi), 0.5 * (hi - lo));
    let mut jump = first.jump;
    let mut evals = RULE_2D_EVALS;
    let mut value = first.value;
    let mut error = first.error;
    let mut queue = BinaryHeap::new();
    queue.push(ByError(first.error, first));
    let mut done: Vec<Piece2> = Vec::new();
    while !tol.met(error, value)
        && evals + 2 * RULE_2D_EVALS <= tol.max_evals
        && !(until_jump && jump)
    {
        let Some(ByError(_, worst)) = queue.pop() else {
            break;
        };
        let mut half = worst.half;
        half[worst.axis] *= 0.5;
        let mut offset = DVec2::ZERO;
        offset[worst.axis] = half[worst.axis];
        let (c1, c2) = (worst.center - offset, worst.center + offset);
        let splittable = c1[worst.axis] < worst.center[worst.axis]
            && c2[worst.axis] > worst.center[worst.axis]
            && half[worst.axis] > 0.0;
        if !splittable {
            done.push(worst);
            continue;
        }
        let mut p1 = genz_malik(&f, c1, half);
        let mut p2 = genz_malik(&f, c2, half);
        evals += 2 * RULE_2D_EVALS;
        jump |= p1.jump || p2.jump;
        // What the split changed is evidence of error the parent's rule did not see: a child
        // whose points all agree (a support edge clipping its rim) keeps half of it.
        let change = 0.5 * (p1.value + p2.value - worst.value).abs();
        p1.error = p1.error.max(change);
        p2.error = p2.error.max(change);
        value += p1.value + p2.value - worst.value;
        error += p1.error + p2.error - worst.error;
        queue.push(ByError(p1.error, p1));
        queue.push(ByError(p2.error, p2));
    }
    let (mut v, mut e) = (NeumaierSum::new(), NeumaierSum::new());
    for p in queue.iter().map(|q| &q.1).chain(done.iter()) {
        v.add(p.value);
        e.add(p.error);
    }
    let (value, error) = (v.value(), e.value());
    Quadrature {
        value: sign * value,
        error,
        evals,
        converged: error <= tol.goal(value),
        jump,
    }
}

/// Pieces each axis of [`integrate_2d_edges`] starts from.
pub const EDGE_PIECES: usize = 8;

/// `∬ f` over the rectangle `[lo.x, hi.x] × [lo.y, hi.y]` for an `f` with jumps inside it
/// (a support edge crossing the rectangle), as the iterated integral `∫ g(y) dy` with
/// `g(y) = ∫ f(x, y) dx`, both by [`integrate_1d_from`] from [`EDGE_PIECES`] intervals.
///
/// # Method
/// On each line `y` the edge is a jump in `x`, which [`integrate_1d_from`] locates by
/// bisection on point values and splits at (it does not trust a rule that straddles a
/// support edge), instead of a cubature refining along the whole curve (error `∝ 1/evals`).
/// `g` is continuous where the edge meets the line at an angle, with kinks and square roots
/// where it turns; the outer integral (plain Gauss–Kronrod: `g` falls to zero continuously,
/// and a step bound would only make it crawl there) refines toward those. Where the outer
/// integral along `y` does not converge (an edge nearly along `x`, a square root of `g`
/// inside the rectangle), the other order is computed too and the one of smaller error
/// estimate kept: a choice made from the integrand alone. The inner integrals get
/// `tol.abs / (10·height)` and `tol.rel / 10`, so their errors stay below the outer goal;
/// `tol.max_evals` caps each inner integral, and the outer one at `tol.max_evals / 100`
/// lines (at least the first `15·8`). `converged` is that of the outer integral and every
/// inner one; `error` is the outer estimate plus the height times the largest inner
/// estimate. Starting from `8 × 8` intervals (`15·8` nodes a side) sees a piece of support
/// entering the rectangle through a side over about `1/120` of its length (a polygon's
/// tip); narrower ones may be missed, a limit of any rule that only evaluates the integrand.
/// Reversed bounds integrate with the sign of the orientation.
///
/// # Example
/// ```
/// use glam::DVec2;
/// use mclab::stats::quadrature::{integrate_2d_edges, Tolerance};
/// // the unit disk's quarter in [0, 1]²: area π/4
/// let f = |p: DVec2| if p.length_squared() < 1.0 { 1.0 } else { 0.0 };
/// let q = integrate_2d_edges(f, DVec2::ZERO, DVec2::ONE, Tolerance::default());
/// assert!((q.value - std::f64::consts::FRAC_PI_4).abs() < 1e-11 && q.jump);
/// ```
pub fn integrate_2d_edges(
    f: impl Fn(DVec2) -> f64,
    lo: DVec2,
    hi: DVec2,
    tol: Tolerance,
) -> Quadrature {
    debug_assert!(lo.is_finite() && hi.is_finite(), "finite bounds");
    let Some((sign, lo, hi)) = oriented(lo, hi) else {
        return Quadrature::ZERO;
    };
    // Outer along y first; if that does not converge (the edge runs nearly along x
    // somewhere, so `g(y)` has a square root inside the rectangle), along x instead, where
    // the same edge is a smooth function of the outer coordinate. The better-converged of
    // the two (by error estimate) is kept: a choice made from the integrand alone.
    let by_y = iterated::<false>(&f, lo, hi, tol);
    let q = if by_y.converged {
        by_y
    } else {
        let by_x = iterated::<true>(&f, lo, hi, tol);
        let evals = by_y.evals + by_x.evals;
        let best = if by_x.error < by_y.error { by_x } else { by_y };
        Quadrature { evals, ..best }
    };
    Quadrature {
        value: sign * q.value,
        ..q
    }
}

/// `∫ (∫ f dx) dy` over `[lo, hi]` (or `∫ (∫ f dy) dx` with `SWAP`), for
/// [`integrate_2d_edges`].
///
/// The order is a type parameter, not a value: the inner integrand is then one closure
/// with `f` inlined into it (a function pointer for the coordinate swap would be a call at
/// every evaluation, and keep `f` out of line).
fn iterated<const SWAP: bool>(
    f: &impl Fn(DVec2) -> f64,
    lo: DVec2,
    hi: DVec2,
    tol: Tolerance,
) -> Quadrature {
    let at = |p: DVec2| if SWAP { DVec2::new(p.y, p.x) } else { p };
    let (lo, hi) = (at(lo), at(hi));
    let inner_tol = Tolerance {
        abs: tol.abs / (10.0 * (hi.y - lo.y)),
        rel: tol.rel / 10.0,
        max_evals: tol.max_evals,
    };
    let outer_tol = Tolerance {
        max_evals: (tol.max_evals / 100).max(15 * EDGE_PIECES),
        ..tol
    };
    let evals = std::cell::Cell::new(0usize);
    let inner_error = std::cell::Cell::new(0.0f64);
    let inner_converged = std::cell::Cell::new(true);
    let inner_jump = std::cell::Cell::new(false);
    let g = |y: f64| {
        let q = integrate_1d_from(
            |x| f(at(DVec2::new(x, y))),
            lo.x,
            hi.x,
            EDGE_PIECES,
            inner_tol,
        );
        evals.set(evals.get() + q.evals);
        inner_error.set(inner_error.get().max(q.error));
        inner_converged.set(inner_converged.get() && q.converged);
        inner_jump.set(inner_jump.get() || q.jump);
        q.value
    };
    // `g` is continuous where the edge meets a line `y` at an angle, and falls to zero
    // continuously (like a square root where the edge turns): the step bound, right for
    // the inner jumps, would only make the outer integral crawl toward those ends.
    let q = adaptive_1d(g, lo.y, hi.y, EDGE_PIECES, outer_tol, false);
    Quadrature {
        value: q.value,
        error: q.error + (hi.y - lo.y) * inner_error.get(),
        evals: evals.get(),
        converged: q.converged && inner_converged.get(),
        jump: q.jump || inner_jump.get(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rel(a: f64, b: f64) -> f64 {
        ((a - b) / b).abs()
    }

    /// An edge that turns away from the outer axis within a sliver beside the rectangle's
    /// end: `y ≤ 1 − δ(1 + x)` on the unit square, δ = 10⁻⁴. The outer integrand `g(y)`
    /// is 1 up to `1 − 2δ` and falls to 0 at `1 − δ`, inside the strip beyond the outermost
    /// Kronrod node of the last piece, where no node sees it: only the end's value does.
    #[test]
    fn a_sliver_beside_the_outer_end_is_integrated_to_1e_9() {
        for delta in [1e-4, 1e-6] {
            let f = |p: DVec2| {
                if p.y <= 1.0 - delta * (1.0 + p.x) {
                    1.0
                } else {
                    0.0
                }
            };
            let exact = 1.0 - 1.5 * delta;
            let q = integrate_2d_edges(f, DVec2::ZERO, DVec2::ONE, Tolerance::default());
            assert!(
                (q.value - exact).abs() < 1e-9,
                "δ {delta}: {} vs {exact}",
                q.value
            );
        }
    }

    /// Integrable singularities at an end, `∫₀¹ x^p dx = 1/(1 + p)`, with the end's value
    /// infinite (`powf`) or set to zero (a support edge at the singular end): finite,
    /// converged and within 1e-11; an end value beside the singularity bounds nothing.
    #[test]
    fn end_singularities_converge() {
        for p in [-0.8f64, -0.5, -0.2] {
            let exact = 1.0 / (1.0 + p);
            let at_zero = |x: f64| if x == 0.0 { 0.0 } else { x.powf(p) };
            for q in [
                integrate_1d(|x: f64| x.powf(p), 0.0, 1.0, Tolerance::default()),
                integrate_1d(at_zero, 0.0, 1.0, Tolerance::default()),
            ] {
                assert!(q.converged, "x^{p}: {q:?}");
                assert!(rel(q.value, exact) < 1e-11, "x^{p}: {q:?} vs {exact}");
            }
        }
    }

    #[test]
    fn polynomials_are_exact_1d() {
        // GK15 integrates degree 22 exactly; a single application suffices.
        for k in 0..=22 {
            let q = integrate_1d(|x| x.powi(k), 0.0, 2.0, Tolerance::default());
            let exact = 2f64.powi(k + 1) / (k + 1) as f64;
            assert!(rel(q.value, exact) < 1e-14, "x^{k}: {} vs {exact}", q.value);
            assert!(q.converged);
        }
    }

    #[test]
    fn polynomials_are_exact_2d() {
        // Genz–Malik degree 7: every monomial x^i y^j with i + j ≤ 7 on one rectangle.
        let (lo, hi) = (DVec2::new(-0.5, 0.25), DVec2::new(1.5, 2.0));
        let m = |k: i32, a: f64, b: f64| (b.powi(k + 1) - a.powi(k + 1)) / (k + 1) as f64;
        for i in 0..=7 {
            for j in 0..=(7 - i) {
                let p = genz_malik(
                    &|p: DVec2| p.x.powi(i) * p.y.powi(j),
                    0.5 * (lo + hi),
                    0.5 * (hi - lo),
                );
                let exact = m(i, lo.x, hi.x) * m(j, lo.y, hi.y);
                assert!(
                    (p.value - exact).abs() < 1e-13 * exact.abs().max(1.0),
                    "x^{i} y^{j}"
                );
            }
        }
        // … and degree 8 is not exact (the rule is honest about its degree).
        let p = genz_malik(&|p: DVec2| p.x.powi(8), DVec2::ZERO, DVec2::ONE);
        assert!((p.value - 2.0 * 2.0 / 9.0).abs() > 1e-6);
    }

    #[test]
    fn smooth_functions_to_1e12() {
        let q = integrate_1d(|x| 1.0 / (1.0 + x * x), 0.0, 1.0, Tolerance::default());
        assert!(rel(q.value, std::f64::consts::FRAC_PI_4) < 1e-14 && q.converged);
        let q = integrate_1d(|x| x.sin(), 0.0, 20.0, Tolerance::default());
        assert!(rel(q.value, 1.0 - 20f64.cos()) < 1e-12 && q.converged);
        let q = integrate_2d(
            |p| (p.x * p.y).cos(),
            DVec2::ZERO,
            DVec2::new(2.0, 1.0),
            Tolerance::default(),
        );
        // ∫₀² ∫₀¹ cos(xy) dy dx = ∫₀² sin(x)/x dx = Si(2)
        let si2 = 1.605_412_976_802_694_8;
        assert!(
            rel(q.value, si2) < 1e-12 && q.converged,
            "{} {}",
            q.value,
            q.evals
        );
        let q = integrate_2d(
            |p| (-p.length_squared()).exp(),
            DVec2::splat(-1.0),
            DVec2::ONE,
            Tolerance::default(),
        );
        // (√π erf(1))²
        let e = 1.493_648_265_624_854_1;
        assert!(rel(q.value, e * e) < 1e-12 && q.converged);
    }

    #[test]
    fn jump_inside_the_interval() {
        let c = std::f64::consts::FRAC_1_SQRT_2;
        let q = integrate_1d(
            |x| if x < c { 1.0 } else { 0.0 },
            0.0,
            1.0,
            Tolerance::default(),
        );
        assert!((q.value - c).abs() < 1e-13, "{}", q.value);
        assert!(q.converged && q.evals < 5000, "{}", q.evals);
    }

    #[test]
    fn reversed_and_empty_bounds() {
        let q = integrate_1d(|x| x, 1.0, 0.0, Tolerance::default());
        assert!((q.value + 0.5).abs() < 1e-15);
        assert_eq!(
            integrate_1d(|x| x, 1.0, 1.0, Tolerance::default()).value,
            0.0
        );
        let q = integrate_2d(
            |_| 1.0,
            DVec2::new(1.0, 0.0),
            DVec2::new(0.0, 1.0),
            Tolerance::default(),
        );
        assert!((q.value + 1.0).abs() < 1e-15);
    }

    #[test]
    fn evaluation_cap_is_respected() {
        let tol = Tolerance {
            abs: 0.0,
            rel: 0.0,
            max_evals: 1000,
        };
        let q = integrate_2d(
            |p| if p.length() < 0.7 { 1.0 } else { 0.0 },
            DVec2::splat(-1.0),
            DVec2::ONE,
            tol,
        );
        assert!(q.evals <= 1000 && !q.converged && q.value.is_finite());
        let q = integrate_1d(|x| if x < 0.3 { 1.0 } else { 0.0 }, 0.0, 1.0, tol);
        assert!(q.evals <= 1000 && q.value.is_finite());
    }
}

#[cfg(test)]
mod discontinuities {
    use super::*;

    /// The indicator of the disk of radius `r = 0.7` centred at an irrational point inside
    /// `[−1, 1]²`: area `π r²`. The disk's edge cuts every refinement level. Measured
    /// relative errors: 3.9e-5 at 10⁵ evaluations, 2.6e-7 at 10⁶, 4.7e-7 at 4·10⁶ (the
    /// actual error is a sum of signed edge-cell errors and is not monotone in the cap; the
    /// estimate falls like `1/evals`: 3.4e-3, 3.2e-4, 7.9e-5). Without the rim check the
    /// error stalled at 3e-4 (slivers clipped by the rim at coarse levels were never
    /// refined); the bound below, 1e-6 at 10⁶, was set from these measurements to catch that.
    #[test]
    fn disk_indicator_area() {
        let (r, c) = (0.7, DVec2::new(0.05 * 2f64.sqrt(), -0.1 / 3f64.sqrt()));
        let exact = std::f64::consts::PI * r * r;
        for cap in [100_000, 1_000_000, 4_000_000] {
            let tol = Tolerance {
                abs: 0.0,
                rel: 1e-9,
                max_evals: cap,
            };
            let q = integrate_2d(
                |p| {
                    if (p - c).length_squared() < r * r {
                        1.0
                    } else {
                        0.0
                    }
                },
                DVec2::splat(-1.0),
                DVec2::ONE,
                tol,
            );
            eprintln!(
                "cap {cap}: rel error {:.3e}, estimate {:.3e}, evals {}",
                rel(q.value, exact),
                q.error / exact,
                q.evals
            );
            assert!(q.evals <= cap && q.error >= (q.value - exact).abs());
            if cap == 1_000_000 {
                assert!(rel(q.value, exact) < 1e-6);
            }
        }
    }

    fn rel(a: f64, b: f64) -> f64 {
        ((a - b) / b).abs()
    }
}
