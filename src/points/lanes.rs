//! Several Xoshiro256++ streams stepped together, one in each lane of a vector register.
//!
//! One Xoshiro256++ stream is a serial chain: each output needs the state the previous step
//! left, so a single stream gives about one `u64` every few cycles however wide the CPU is.
//! The batches of a run have independent streams ([`super::stream::batch_rng`]), so
//! [`StreamLanes`] steps [`LANES`] of them at once: lane `j` holds stream `j`'s state and
//! every operation of the step is done on all lanes by one vector instruction (compiled for
//! the widest unit the CPU has, [`crate::math::simd`]). Lane `j`'s outputs are exactly the
//! outputs of its stream, in order, so a batch filled from a lane holds the same bits as one
//! filled from its own generator: the lanes change how fast the numbers come, not which.
//!
//! # Mapping
//!
//! Xoshiro256++ (Blackman, Vigna 2021, "Scrambled linear pseudorandom number generators",
//! ACM TOMS 47(4)): output `rotl(s₀ + s₃, 23) + s₀`; step `t = s₁ ≪ 17`, `s₂ ^= s₀`,
//! `s₃ ^= s₁`, `s₁ ^= s₂`, `s₀ ^= s₃`, `s₂ ^= t`, `s₃ = rotl(s₃, 45)`. Lanes start from
//! the state `rand_xoshiro::Xoshiro256PlusPlus::state` reports, so seeding is rand_xoshiro's.

use super::stream::{batch_rng, state_words, unit_f64};
use crate::math::simd;
use glam::DVec2;
use rand_xoshiro::Xoshiro256PlusPlus;

/// One Xoshiro256++ step of the state `[s₀, s₁, s₂, s₃]`: its output and the next state.
#[inline(always)]
pub fn xoshiro_step([s0, s1, s2, s3]: [u64; 4]) -> (u64, [u64; 4]) {
    let x = s0.wrapping_add(s3).rotate_left(23).wrapping_add(s0);
    let t = s1 << 17;
    let s2 = s2 ^ s0;
    let s3 = s3 ^ s1;
    let s1 = s1 ^ s2;
    let s0 = s0 ^ s3;
    let s2 = s2 ^ t;
    let s3 = s3.rotate_left(45);
    (x, [s0, s1, s2, s3])
}

/// Streams stepped together by [`StreamLanes`]: one AVX-512 register of `u64`, two AVX2 ones.
pub const LANES: usize = 8;

/// [`LANES`] Xoshiro256++ streams in struct-of-arrays form: `s[i][j]` is word `i` of lane
/// `j`'s state.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct StreamLanes {
    s: [[u64; LANES]; 4],
}

impl StreamLanes {
    /// Lanes continuing the given generators (lane `j` from `streams[j]`).
    pub fn new(streams: &[Xoshiro256PlusPlus; LANES]) -> StreamLanes {
        let mut s = [[0u64; LANES]; 4];
        for (j, g) in streams.iter().enumerate() {
            for (i, w) in state_words(g).into_iter().enumerate() {
                s[i][j] = w;
            }
        }
        StreamLanes { s }
    }

    /// The streams of batches `first, first + 1, …, first + LANES − 1` of a run seeded
    /// `seed` (lane `j` is [`batch_rng`]`(seed, first + j)`).
    pub fn batches(seed: u64, first: u64) -> StreamLanes {
        StreamLanes::new(&std::array::from_fn(|j| batch_rng(seed, first + j as u64)))
    }

    /// The next output of every lane.
    #[inline(always)]
    pub fn next_u64s(&mut self) -> [u64; LANES] {
        let [s0, s1, s2, s3] = &mut self.s;
        let mut out = [0u64; LANES];
        for j in 0..LANES {
            out[j] = s0[j]
                .wrapping_add(s3[j])
                .rotate_left(23)
                .wrapping_add(s0[j]);
            let t = s1[j] << 17;
            s2[j] ^= s0[j];
            s3[j] ^= s1[j];
            s1[j] ^= s2[j];
            s0[j] ^= s3[j];
            s2[j] ^= t;
            s3[j] = s3[j].rotate_left(45);
        }
        out
    }

    /// The next uniform `f64` in `[0, 1)` of every lane ([`unit_f64`] of
    /// [`StreamLanes::next_u64s`]: the values [`super::stream::uniform`] gives).
    #[inline(always)]
    pub fn next_uniforms(&mut self) -> [f64; LANES] {
        self.next_u64s().map(unit_f64)
    }

    /// Fills `out` lane-interleaved: `out[t·LANES + j]` is lane `j`'s uniform number `t`. A
    /// partial last group takes lanes `0, 1, …` of one more step (the rest of that step is
    /// dropped). A fast source of independent uniform numbers (the warp benches use it).
    pub fn fill_interleaved(&mut self, out: &mut [f64]) {
        simd::widest(
            #[inline(always)]
            || self.fill_interleaved_plain(out),
        )
    }

    #[inline(always)]
    fn fill_interleaved_plain(&mut self, out: &mut [f64]) {
        // The state is stepped in a local copy, which LLVM keeps in registers (through
        // `self` it would be stored and reloaded at every step, as `out` might alias it).
        let mut lanes = self.clone();
        let (groups, tail) = out.as_chunks_mut::<LANES>();
        for g in groups {
            *g = lanes.next_uniforms();
        }
        if !tail.is_empty() {
            let u = lanes.next_uniforms();
            tail.copy_from_slice(&u[..tail.len()]);
        }
        *self = lanes;
    }

    /// Fills `u` with 2D points from the lanes in turn: point `i` is
    /// `(x[2i], x[2i+1])` of the lane-interleaved sequence `x` of
    /// [`StreamLanes::fill_interleaved`]. Independent uniform points on `[0, 1)²`, fast (the
    /// warp benches draw their points this way).
    pub fn fill_points(&mut self, u: &mut [DVec2]) {
        simd::widest(
            #[inline(always)]
            || self.fill_points_plain(u),
        )
    }

    #[inline(always)]
    fn fill_points_plain(&mut self, u: &mut [DVec2]) {
        const P: usize = LANES / 2;
        let mut lanes = self.clone();
        let (groups, tail) = u.as_chunks_mut::<P>();
        for g in groups {
            let x = lanes.next_uniforms();
            for (i, p) in g.iter_mut().enumerate() {
                *p = DVec2::new(x[2 * i], x[2 * i + 1]);
            }
        }
        if !tail.is_empty() {
            let x = lanes.next_uniforms();
            for (i, p) in tail.iter_mut().enumerate() {
                *p = DVec2::new(x[2 * i], x[2 * i + 1]);
            }
        }
        *self = lanes;
    }

    /// Fills `outs[j]` with lane `j`'s next `outs[j].len()` uniform numbers, in order: the
    /// buffers a batch per lane would fill from its own stream, bit for bit. All lanes are
    /// stepped to the longest buffer (a shorter lane's extra numbers are dropped).
    pub fn fill_each(&mut self, outs: &mut [&mut [f64]; LANES]) {
        simd::widest(
            #[inline(always)]
            || self.fill_each_plain(outs),
        )
    }

    #[inline(always)]
    fn fill_each_plain(&mut self, outs: &mut [&mut [f64]; LANES]) {
        /// Steps per tile: a `TILE × LANES` block is made in registers, then transposed.
        const TILE: usize = 8;
        let n = outs.iter().map(|o| o.len()).max().unwrap_or(0);
        let full = outs.iter().map(|o| o.len()).min().unwrap_or(0) / TILE * TILE;
        let mut lanes = self.clone();
        let mut t0 = 0;
        while t0 < full {
            let mut tile = [[0.0; LANES]; TILE];
            for row in tile.iter_mut() {
                *row = lanes.next_uniforms();
            }
            for (j, o) in outs.iter_mut().enumerate() {
                // Column `j` of the tile as one array: LLVM builds it with shuffles in
                // registers and stores it whole.
                let column: [f64; TILE] = std::array::from_fn(|t| tile[t][j]);
                o[t0..t0 + TILE].copy_from_slice(&column);
            }
            t0 += TILE;
        }
        for t in full..n {
            let u = lanes.next_uniforms();
            for (j, o) in outs.iter_mut().enumerate() {
                if let Some(d) = o.get_mut(t) {
                    *d = u[j];
                }
            }
        }
        *self = lanes;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::simd::{Width, with_width};
    use crate::points::stream::uniform;
    use rand::Rng;

    const SEED: u64 = 0x5eed_1a2e;

    /// Every lane reproduces its own generator's `u64`s (would catch a wrong rotation, a
    /// swapped update or a lane mix-up).
    #[test]
    fn lanes_are_their_streams() {
        let mut lanes = StreamLanes::batches(SEED, 40);
        let mut own: Vec<_> = (0..LANES as u64).map(|j| batch_rng(SEED, 40 + j)).collect();
        for _ in 0..1000 {
            let v = lanes.next_u64s();
            for (j, g) in own.iter_mut().enumerate() {
                assert_eq!(v[j], g.next_u64());
            }
        }
    }

    /// `fill_each` gives each buffer the values its own stream's `uniform` gives, for equal
    /// and for ragged lengths (a full tile, a tail, an empty lane), on every vector width.
    #[test]
    fn fill_each_matches_one_stream_per_buffer() {
        for lens in [[64usize; LANES], [8195, 8195, 13, 0, 7, 8, 9, 8195]] {
            for width in Width::ALL {
                let mut bufs: Vec<Vec<f64>> = lens.iter().map(|&n| vec![f64::NAN; n]).collect();
                let mut lanes = StreamLanes::batches(SEED, 3);
                let ran = with_width(width, || {
                    let mut it = bufs.iter_mut();
                    let mut outs: [&mut [f64]; LANES] =
                        std::array::from_fn(|_| it.next().unwrap().as_mut_slice());
                    lanes.fill_each_plain(&mut outs);
                })
                .is_ok();
                if !ran {
                    continue;
                }
                for (j, b) in bufs.iter().enumerate() {
                    let mut g = batch_rng(SEED, 3 + j as u64);
                    for (t, &x) in b.iter().enumerate() {
                        assert_eq!(
                            x.to_bits(),
                            uniform(&mut g).to_bits(),
                            "{width:?} lane {j} #{t}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn fill_points_pairs_the_interleaved_sequence() {
        for width in Width::ALL {
            let mut u = vec![DVec2::ZERO; 4 * LANES + 3];
            let mut lanes = StreamLanes::batches(SEED, 9);
            if with_width(width, || lanes.fill_points_plain(&mut u)).is_err() {
                continue;
            }
            let mut x = vec![0.0; 2 * u.len()];
            StreamLanes::batches(SEED, 9).fill_interleaved_plain(&mut x);
            for (i, p) in u.iter().enumerate() {
                assert_eq!(
                    *p,
                    DVec2::new(x[2 * i], x[2 * i + 1]),
                    "{width:?} point {i}"
                );
            }
        }
    }

    #[test]
    fn fill_interleaved_takes_lanes_in_turn() {
        for width in Width::ALL {
            let mut out = vec![0.0; 3 * LANES + 5];
            let mut lanes = StreamLanes::batches(SEED, 0);
            if with_width(width, || lanes.fill_interleaved_plain(&mut out)).is_err() {
                continue;
            }
            let mut own: Vec<_> = (0..LANES as u64).map(|j| batch_rng(SEED, j)).collect();
            for (i, &x) in out.iter().enumerate() {
                let y = uniform(&mut own[i % LANES]);
                assert_eq!(x.to_bits(), y.to_bits(), "{width:?} element {i}");
            }
        }
    }
}
