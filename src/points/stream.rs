//! Splittable seeded streams: batch `k` of a run with seed `s` draws from its own
//! Xoshiro256++ generator, seeded from `(s, k)` through SplitMix64.

use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

/// SplitMix64's output function (Steele, Lea, Flood 2014, "Fast splittable pseudorandom
/// number generators"): a bijective mix of 64 bits.
#[inline]
pub fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The 64-bit seed of stream `k` of a run seeded `seed`.
#[inline]
pub fn stream_seed(seed: u64, k: u64) -> u64 {
    splitmix64(splitmix64(seed) ^ k.wrapping_mul(0xd1b5_4a32_d192_ed03))
}

/// The state words of [`batch_rng`]`(seed, k)`, computed directly: rand_xoshiro's
/// `seed_from_u64(z)` takes four SplitMix64 outputs from `z`, i.e. `splitmix64(z + i·γ)` for
/// `i = 0..4` ([`splitmix64`] adds `γ` first). For code that steps the generator itself on a
/// hot path (the tracer's wavefront seeds one stream per pixel batch); tested equal to
/// [`state_words`] of [`batch_rng`].
#[inline]
pub fn batch_state(seed: u64, k: u64) -> [u64; 4] {
    const GAMMA: u64 = 0x9e37_79b9_7f4a_7c15;
    let z = stream_seed(seed, k);
    [0u64, 1, 2, 3].map(|i| splitmix64(z.wrapping_add(i.wrapping_mul(GAMMA))))
}

/// The generator of batch `k` of a run seeded `seed`.
pub fn batch_rng(seed: u64, k: u64) -> Xoshiro256PlusPlus {
    Xoshiro256PlusPlus::seed_from_u64(stream_seed(seed, k))
}

/// The four state words `[s₀, s₁, s₂, s₃]` of `rng` (rand_xoshiro's little-endian `state()`):
/// where code that steps the generator itself ([`super::lanes`], the tracer's wavefront)
/// starts a stream.
pub fn state_words(rng: &Xoshiro256PlusPlus) -> [u64; 4] {
    let bytes = rng.state();
    let w = bytes.as_chunks::<8>().0;
    [0, 1, 2, 3].map(|i| u64::from_le_bytes(w[i]))
}

/// A uniform `f64` in `[0, 1)` from the top 53 bits of one `u64`: multiples of `2⁻⁵³`,
/// `0` and `1 − 2⁻⁵³` included.
#[inline]
pub fn uniform<R: Rng + ?Sized>(rng: &mut R) -> f64 {
    // Through i64: the value is below 2⁵³, and the signed conversion is one instruction.
    ((rng.next_u64() >> 11) as i64) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// The uniform `f64` of one `u64` that [`uniform`] gives, `(x ≫ 11)·2⁻⁵³`, by bit operations
/// that vectorise (no integer-to-float conversion, which x86 vector units lack below
/// AVX-512).
///
/// # Formula
///
/// With `h = x ≫ 12` (the top 52 bits) and `b` bit 11 of `x`, `a = 1 + h·2⁻⁵²` is `h` placed
/// in the significand of `1`, and `c = 1 − b·2⁻⁵³` is the bits of `1` minus `b` (`1 − 2⁻⁵³`
/// is the float just below `1`). `a ∈ [1, 2)` and `c ∈ [1 − 2⁻⁵³, 1]`, so `c/2 ≤ a ≤ 2c` and
/// `a − c` is exact (Sterbenz's lemma): `h·2⁻⁵² + b·2⁻⁵³ = (x ≫ 11)·2⁻⁵³`. Five integer
/// operations and one subtraction.
#[inline(always)]
pub fn unit_f64(x: u64) -> f64 {
    const ONE: u64 = 0x3ff0_0000_0000_0000;
    let a = f64::from_bits((x >> 12) | ONE);
    let c = f64::from_bits(ONE - ((x >> 11) & 1));
    a - c
}

/// A uniform integer in `[0, n)` by Lemire's multiply-shift with rejection (unbiased), `n > 0`.
#[inline]
pub fn below<R: Rng + ?Sized>(rng: &mut R, n: u64) -> u64 {
    debug_assert!(n > 0);
    let threshold = n.wrapping_neg() % n;
    loop {
        let m = (rng.next_u64() as u128) * (n as u128);
        if (m as u64) >= threshold {
            return (m >> 64) as u64;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streams_are_fixed_by_seed_and_batch() {
        let a: Vec<u64> = (0..4).map(|k| batch_rng(42, k).next_u64()).collect();
        let b: Vec<u64> = (0..4).map(|k| batch_rng(42, k).next_u64()).collect();
        assert_eq!(a, b);
        assert_ne!(a[0], a[1]);
        assert_ne!(batch_rng(43, 0).next_u64(), a[0]);
    }

    #[test]
    fn uniform_endpoints() {
        struct Const(u64);
        impl rand::TryRng for Const {
            type Error = std::convert::Infallible;
            fn try_next_u32(&mut self) -> Result<u32, Self::Error> {
                Ok(self.0 as u32)
            }
            fn try_next_u64(&mut self) -> Result<u64, Self::Error> {
                Ok(self.0)
            }
            fn try_fill_bytes(&mut self, _: &mut [u8]) -> Result<(), Self::Error> {
                Ok(())
            }
        }
        assert_eq!(uniform(&mut Const(0)), 0.0);
        assert_eq!(
            uniform(&mut Const(u64::MAX)),
            crate::math::ONE_MINUS_EPSILON
        );
    }

    /// `unit_f64` is `uniform`'s value for every bit pattern tried: the ends, each single bit,
    /// and random words.
    #[test]
    fn unit_f64_is_uniforms_value() {
        let via_i64 = |x: u64| ((x >> 11) as i64) as f64 * (1.0 / (1u64 << 53) as f64);
        let mut r = batch_rng(5, 6);
        let words = [0, u64::MAX, 1 << 11, 1 << 12, (1 << 11) - 1]
            .into_iter()
            .chain((0..64).map(|b| 1u64 << b))
            .chain((0..100_000).map(|_| r.next_u64()));
        let mut dropped_bit = 0;
        for x in words {
            assert_eq!(unit_f64(x).to_bits(), via_i64(x).to_bits(), "{x:#x}");
            // Planted fault: the significand trick without bit 11 (`(x ≫ 12)·2⁻⁵²`).
            let without = f64::from_bits((x >> 12) | 0x3ff0_0000_0000_0000) - 1.0;
            dropped_bit += u64::from(without.to_bits() != via_i64(x).to_bits());
        }
        assert!(
            dropped_bit > 40_000,
            "the dropped bit is seen: {dropped_bit}"
        );
    }

    /// `batch_state` is the state rand_xoshiro's seeding gives `batch_rng` (would catch a
    /// different seed expansion).
    #[test]
    fn batch_state_is_batch_rngs_state() {
        for (seed, k) in [(0u64, 0u64), (42, 1), (0x5eed_0001, 7), (u64::MAX, 123_456)] {
            assert_eq!(
                batch_state(seed, k),
                state_words(&batch_rng(seed, k)),
                "{seed} {k}"
            );
        }
    }

    #[test]
    fn below_is_in_range() {
        let mut r = batch_rng(1, 2);
        assert!((0..1000).all(|_| below(&mut r, 7) < 7));
    }
}
