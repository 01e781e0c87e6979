//! `sin` and `cos` of a whole turn fraction, for azimuths `φ = 2π·t`.
//!
//! Warps draw azimuths as `φ = 2π·u`; computing `sin φ` and `cos φ` from the turn fraction
//! `t = u` itself lets the argument reduction be exact (multiplications by 4 and
//! subtractions of nearby integers), so no `2π` rounding enters, and a fixed polynomial on
//! an octant replaces libm's general-purpose `sin_cos`.

/// Taylor coefficients of `sin(π/2·f)` in odd powers of `f` (`(−1)^k (π/2)^(2k+1)/(2k+1)!`).
const SIN: [f64; 9] = [
    std::f64::consts::FRAC_PI_2,
    -0.6459640975062463,
    0.07969262624616705,
    -0.004681754135318688,
    0.00016044118478735983,
    -3.598843235212085e-06,
    5.692172921967927e-08,
    -6.688035109811468e-10,
    6.0669357311061955e-12,
];

/// Taylor coefficients of `cos(π/2·f)` in even powers of `f` (`(−1)^k (π/2)^(2k)/(2k)!`).
const COS: [f64; 9] = [
    1.0,
    -1.2337005501361697,
    0.25366950790104803,
    -0.02086348076335296,
    0.0009192602748394266,
    -2.5202042373060607e-05,
    4.710874778818172e-07,
    -6.386603083791852e-09,
    6.565963114979473e-11,
];

/// `(sin 2πt, cos 2πt)` for finite `t`.
///
/// # Formula
/// `t` is reduced exactly to `r = t − round(t) ∈ [−½, ½]`, then `4|r| = q + f` with
/// `q = round(4|r|) ∈ {0, 1, 2}` and `f ∈ [−½, ½]` (both steps exact in binary floating
/// point), and `sin(π/2·f)`, `cos(π/2·f)` come from their Taylor series on `|π/2·f| ≤ π/4`,
/// truncated where the next term is below 10⁻¹⁷ relative; quarter turns `q` and the sign
/// of `r` are applied by symmetry. Error: a few units in the last place (tested against
/// libm and against exact values at multiples of 1/8 turn).
///
/// # Example
/// ```
/// let (s, c) = mclab::math::sin_cos_2pi(0.125);
/// let h = 0.5f64.sqrt();
/// assert!((s - h).abs() <= 2.0 * f64::EPSILON && (c - h).abs() <= 2.0 * f64::EPSILON);
/// ```
#[inline]
pub fn sin_cos_2pi(t: f64) -> (f64, f64) {
    let r = t - round_half_even(t);
    let a = r.abs();
    let q4 = 4.0 * a;
    let q = round_unsigned(q4);
    let (s, c) = sin_cos_quarter_turn(q4 - q);
    // Quarter turns q ∈ {0, 1, 2} by arithmetic, not by selects: q is as random as u, and
    // LLVM lowers a scalar select of two floats on the x86 baseline (no `blendv`) to a
    // branch, mispredicted half the time. With `(sin, cos)(qπ/2) = (q(2 − q), 1 − q)`,
    // exact, every product below is by 0 or ±1 and every sum has a zero term, so all are
    // exact: `sin = s·cos_q + c·sin_q`, and `cos = −(s·sin_q − c·cos_q)`, written so that
    // `cos(π/2) = −s = −0` keeps its sign (the sine's sign is set by `r` below).
    let (sin_q, cos_q) = (q * (2.0 - q), 1.0 - q);
    let sin = s * cos_q + c * sin_q;
    let cos = -(s * sin_q - c * cos_q);
    let sin = if r == 0.0 { 0.0 } else { sin.copysign(r) };
    (sin, cos)
}

/// `(sin(π/2·f), cos(π/2·f))` for `|f| ≤ ½` (an eighth of a turn either way).
///
/// Taylor series of both on `|π/2·f| ≤ π/4`, truncated where the next term is below 10⁻¹⁷
/// relative, by Horner's rule. No argument reduction: callers whose angle is already
/// within an octant (the concentric disk's `π/4 · b/a`) skip [`sin_cos_2pi`]'s.
#[inline]
pub fn sin_cos_quarter_turn(f: f64) -> (f64, f64) {
    debug_assert!(f.abs() <= 0.5);
    let f2 = f * f;
    let mut s = SIN[8];
    let mut c = COS[8];
    for k in (0..8).rev() {
        // Plain multiply-add, not `f64::mul_add`: without a target FMA unit the latter is a
        // libm call costing tens of ns; Horner's rule is accurate to an ulp or two either way.
        s = s * f2 + SIN[k];
        c = c * f2 + COS[k];
    }
    (s * f, c)
}

/// `x` rounded to the nearest integer, ties to even, for finite `x`: the value and sign of
/// `f64::round_ties_even(x)`, without its libm call.
///
/// # Formula
/// For `|x| < 2⁵²`, `|x| + 2⁵²` lies in `[2⁵², 2⁵³)`, where consecutive `f64` are 1 apart,
/// so the addition rounds `|x|` to an integer, ties to even (`2⁵²` is even), and subtracting
/// `2⁵²` again is exact; the sign of `x` is put back with `copysign` (so `−0.3` gives `−0`).
/// Every `f64` of magnitude `≥ 2⁵²` is an integer and is returned as it is. `f64::round` and
/// `round_ties_even` are libm calls on the x86-64 baseline (SSE4.1's `roundsd` is not
/// assumed); a call on any path makes the caller spill and reload its registers around it.
#[inline]
pub fn round_half_even(x: f64) -> f64 {
    let a = x.abs();
    let r = round_unsigned(a).copysign(x);
    if a < TWO_52 { r } else { x }
}

/// `2⁵²`: from it up, consecutive `f64` are at least 1 apart.
const TWO_52: f64 = 4503599627370496.0;

/// `x` rounded to the nearest integer, ties to even, for `0 ≤ x < 2⁵²` (as
/// [`round_half_even`] there, without its sign and range handling).
#[inline]
fn round_unsigned(x: f64) -> f64 {
    (x + TWO_52) - TWO_52
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_libm_to_a_few_ulps() {
        let mut worst: f64 = 0.0;
        let n = 1_000_003;
        for i in 0..=n {
            let t = i as f64 / n as f64;
            let (s, c) = sin_cos_2pi(t);
            let (ls, lc) = (std::f64::consts::TAU * t).sin_cos();
            // libm's argument 2π·t carries up to ½ ulp of 2π·t ≈ 3.5e-16 absolute error.
            worst = worst.max((s - ls).abs()).max((c - lc).abs());
            assert!((s * s + c * c - 1.0).abs() < 4.0 * f64::EPSILON);
        }
        assert!(worst < 1e-15, "worst {worst:e}");
    }

    /// The quarter turns by arithmetic in [`sin_cos_2pi`] are the select form's bits (signs
    /// of zero included) at every multiple of 1/64 turn in `[−2, 2]`, next to each, and on
    /// 10⁵ random `t`; the planted `cos = c·cos_q − s·sin_q`, which gives `cos(π/2) = +0`
    /// instead of `−0`, is told apart on the same values.
    #[test]
    fn quarter_turns_are_the_select_forms_bits() {
        let by_select = |t: f64, planted: bool| {
            let r = t - round_half_even(t);
            let q4 = 4.0 * r.abs();
            let q = round_half_even(q4);
            let (s, c) = sin_cos_quarter_turn(q4 - q);
            let (sin, cos) = if planted {
                let (sq, cq) = (q * (2.0 - q), 1.0 - q);
                (s * cq + c * sq, c * cq - s * sq)
            } else {
                let (sin, cos) = if q == 1.0 { (c, -s) } else { (s, c) };
                if q == 2.0 { (-sin, -cos) } else { (sin, cos) }
            };
            let sin = if r == 0.0 { 0.0 } else { sin.copysign(r) };
            (sin.to_bits(), cos.to_bits())
        };
        let mut ts: Vec<f64> = Vec::new();
        for k in -128..=128 {
            let t = k as f64 / 64.0;
            ts.extend([t, t.next_up(), t.next_down()]);
        }
        ts.extend([
            -0.0,
            crate::math::ONE_MINUS_EPSILON,
            1e-300,
            -1e-300,
            1e15 + 0.25,
        ]);
        // Uniform `t` in `[−2, 2)` from the top 53 bits of a named stream (`math` is below
        // `points`, so the stream is stepped here).
        let mut rng =
            <rand_xoshiro::Xoshiro256PlusPlus as rand::SeedableRng>::seed_from_u64(0x5eed_7219);
        ts.extend((0..100_000).map(|_| {
            let unit = (rand::Rng::next_u64(&mut rng) >> 11) as f64 / (1u64 << 53) as f64;
            4.0 * unit - 2.0
        }));
        let mut planted_differs = false;
        for &t in &ts {
            let (s, c) = sin_cos_2pi(t);
            assert_eq!((s.to_bits(), c.to_bits()), by_select(t, false), "t={t}");
            planted_differs |= (s.to_bits(), c.to_bits()) != by_select(t, true);
        }
        assert!(planted_differs);
    }

    /// The value and the sign bit of `f64::round_ties_even`, at ties, at zeros of either
    /// sign, and on both sides of `2⁵¹` and `2⁵²` (where the spacing of `f64` becomes ½ and
    /// then 1). A planted wrong variant, `(x + 2⁵²) − 2⁵²` without taking `|x|` first (half
    /// the spacing below zero), is told apart on the same values.
    #[test]
    fn round_half_even_matches_std() {
        let b51 = 2251799813685248.0;
        let b52 = 4503599627370496.0;
        let values = [
            0.0,
            -0.0,
            0.5,
            1.5,
            2.5,
            -0.5,
            -0.3,
            -2.5,
            0.49999999999999994,
            1.0 - 1e-16,
            3.7,
            -3.7,
            b51 - 0.5,
            b51,
            b51 + 0.5,
            b51 + 1.5,
            -(b51 + 0.5),
            b52 - 1.5,
            b52 - 0.5,
            -(b52 - 0.5),
            b52,
            b52 + 1.0,
            -(b52 + 1.0),
            1e300,
            -1e300,
            1e-300,
            -1e-300,
        ];
        for x in values {
            assert_eq!(
                round_half_even(x).to_bits(),
                x.round_ties_even().to_bits(),
                "{x}"
            );
        }
        let wrong = |x: f64| if x.abs() < b52 { (x + b52) - b52 } else { x };
        assert!(
            values
                .iter()
                .any(|&x| wrong(x).to_bits() != x.round_ties_even().to_bits())
        );
    }

    #[test]
    fn exact_at_eighths_and_symmetric() {
        let h = 0.5f64.sqrt();
        let expect = [
            (0.0, 1.0),
            (h, h),
            (1.0, 0.0),
            (h, -h),
            (0.0, -1.0),
            (-h, -h),
            (-1.0, 0.0),
            (-h, h),
        ];
        for (k, (es, ec)) in expect.iter().enumerate() {
            let (s, c) = sin_cos_2pi(k as f64 / 8.0);
            assert!(
                (s - es).abs() <= 2.0 * f64::EPSILON && (c - ec).abs() <= 2.0 * f64::EPSILON,
                "{k}"
            );
        }
        for t in [1e-300, 1e-12, 0.1, 0.3, 0.49] {
            let (s, c) = sin_cos_2pi(t);
            let (sn, cn) = sin_cos_2pi(-t);
            assert_eq!((s, c), (-sn, cn));
        }
        // Tiny angles keep their relative accuracy: sin 2πt ≈ 2πt.
        let (s, _) = sin_cos_2pi(1e-300);
        assert!((s / (std::f64::consts::TAU * 1e-300) - 1.0).abs() < 4.0 * f64::EPSILON);
        assert_eq!(sin_cos_2pi(0.0), (0.0, 1.0));
        let (s, c) = sin_cos_2pi(crate::math::ONE_MINUS_EPSILON);
        assert!(s < 0.0 && s > -1e-15 && c == 1.0);
    }
}
