//! The fill of [`super::Quad::fill_each`] in AVX2 instructions: four Xoshiro256++ lanes in
//! one register per state word, [`super::super::stream::unit_f64`] lane by lane, and the
//! `4 × 4` transpose of four steps (unpack, then swap of 128-bit halves), so that each lane's
//! four numbers are stored as one vector.
//!
//! LLVM's vectoriser leaves the portable quad scalar (it steps the lanes with scalar
//! rotates), so this copy states the vector instructions itself. They are integer operations
//! and one exact subtraction, the operations of the portable code: the same bits
//! (`super::tests::fill_each_matches_one_stream_per_buffer` on every width).
use std::arch::x86_64::*;

/// `rotl(x, L)` lane by lane (`R = 64 − L`): AVX2 has no 64-bit rotate.
#[inline]
#[target_feature(enable = "avx2")]
fn rotl<const L: i32, const R: i32>(x: __m256i) -> __m256i {
    _mm256_or_si256(_mm256_slli_epi64::<L>(x), _mm256_srli_epi64::<R>(x))
}

/// One Xoshiro256++ step of the four lanes `s` ([`super::xoshiro_step`] lane by lane) and
/// the uniform numbers of its outputs ([`super::super::stream::unit_f64`]: `a − c` with
/// `a = (x ≫ 12) | bits(1)`, `c = bits(1) − ((x ≫ 11) & 1)`).
#[inline]
#[target_feature(enable = "avx2")]
fn step(s: &mut [__m256i; 4]) -> __m256d {
    let [s0, s1, s2, s3] = *s;
    let x = _mm256_add_epi64(rotl::<23, 41>(_mm256_add_epi64(s0, s3)), s0);
    let t = _mm256_slli_epi64::<17>(s1);
    let s2 = _mm256_xor_si256(s2, s0);
    let s3 = _mm256_xor_si256(s3, s1);
    let s1 = _mm256_xor_si256(s1, s2);
    let s0 = _mm256_xor_si256(s0, s3);
    let s2 = _mm256_xor_si256(s2, t);
    let s3 = rotl::<45, 19>(s3);
    *s = [s0, s1, s2, s3];
    let one = _mm256_set1_epi64x(0x3ff0_0000_0000_0000);
    let a = _mm256_or_si256(_mm256_srli_epi64::<12>(x), one);
    let b = _mm256_and_si256(_mm256_srli_epi64::<11>(x), _mm256_set1_epi64x(1));
    let c = _mm256_sub_epi64(one, b);
    _mm256_sub_pd(_mm256_castsi256_pd(a), _mm256_castsi256_pd(c))
}

/// The four `f64` of `v`, lane 0 first.
#[inline]
#[target_feature(enable = "avx2")]
fn to_array(v: __m256d) -> [f64; 4] {
    let lo = _mm256_castpd256_pd128(v);
    let hi = _mm256_extractf128_pd::<1>(v);
    [
        _mm_cvtsd_f64(lo),
        _mm_cvtsd_f64(_mm_unpackhi_pd(lo, lo)),
        _mm_cvtsd_f64(hi),
        _mm_cvtsd_f64(_mm_unpackhi_pd(hi, hi)),
    ]
}

/// The four words `w` as one register, `w[0]` in lane 0.
#[inline]
#[target_feature(enable = "avx2")]
fn load(w: [u64; 4]) -> __m256i {
    _mm256_setr_epi64x(w[0] as i64, w[1] as i64, w[2] as i64, w[3] as i64)
}

/// The four words of `v`, lane 0 first.
#[inline]
#[target_feature(enable = "avx2")]
fn store(v: __m256i) -> [u64; 4] {
    let lo = _mm256_castsi256_si128(v);
    let hi = _mm256_extracti128_si256::<1>(v);
    [
        _mm_cvtsi128_si64(lo) as u64,
        _mm_extract_epi64::<1>(lo) as u64,
        _mm_cvtsi128_si64(hi) as u64,
        _mm_extract_epi64::<1>(hi) as u64,
    ]
}

/// [`super::Quad::fill_each`] of the quad whose state is `state` (`state[i][j]` word `i` of
/// lane `j`), which it leaves stepped to the longest of the four buffers `outs`.
#[target_feature(enable = "avx2")]
pub(super) fn fill_each(state: &mut [[u64; 4]; 4], outs: &mut [&mut [f64]]) {
    let [o0, o1, o2, o3] = outs else {
        unreachable!("a quad fills four buffers")
    };
    let n = o0.len().max(o1.len()).max(o2.len()).max(o3.len());
    let full = o0.len().min(o1.len()).min(o2.len()).min(o3.len()) / 4;
    let mut s = [
        load(state[0]),
        load(state[1]),
        load(state[2]),
        load(state[3]),
    ];
    let c0 = o0.as_chunks_mut::<4>().0[..full].iter_mut();
    let c1 = o1.as_chunks_mut::<4>().0[..full].iter_mut();
    let c2 = o2.as_chunks_mut::<4>().0[..full].iter_mut();
    let c3 = o3.as_chunks_mut::<4>().0[..full].iter_mut();
    for (((d0, d1), d2), d3) in c0.zip(c1).zip(c2).zip(c3) {
        let r0 = step(&mut s);
        let r1 = step(&mut s);
        let r2 = step(&mut s);
        let r3 = step(&mut s);
        // Rows `r_t` (step `t`, lanes 0..4) to columns (lane `j`, steps 0..4).
        let t0 = _mm256_unpacklo_pd(r0, r1);
        let t1 = _mm256_unpackhi_pd(r0, r1);
        let t2 = _mm256_unpacklo_pd(r2, r3);
        let t3 = _mm256_unpackhi_pd(r2, r3);
        *d0 = to_array(_mm256_permute2f128_pd::<0x20>(t0, t2));
        *d1 = to_array(_mm256_permute2f128_pd::<0x20>(t1, t3));
        *d2 = to_array(_mm256_permute2f128_pd::<0x31>(t0, t2));
        *d3 = to_array(_mm256_permute2f128_pd::<0x31>(t1, t3));
    }
    for t in full * 4..n {
        let u = to_array(step(&mut s));
        for (o, x) in [&mut **o0, &mut **o1, &mut **o2, &mut **o3]
            .into_iter()
            .zip(u)
        {
            if let Some(d) = o.get_mut(t) {
                *d = x;
            }
        }
    }
    *state = [store(s[0]), store(s[1]), store(s[2]), store(s[3])];
}
