//! Several Xoshiro256++ streams stepped together, one in each lane of a vector register.
//!
//! One Xoshiro256++ stream is a serial chain: each output needs the state the previous step
//! left, so a single stream gives about one `u64` every few cycles however wide the CPU is.
//! The batches of a run have independent streams ([`super::stream::batch_rng`]), so
//! [`StreamLanes`] steps [`LANES`] of them: lane `j` holds stream `j`'s state, and the lanes
//! are stepped [`QUAD`] at a time, every operation of a step done on four lanes by one
//! vector instruction. Four lanes keep a step in registers: one AVX2 register per state
//! word, with room left for the step's temporaries and for the four steps
//! [`StreamLanes::fill_each`] transposes before it stores them. The sample loop's fill
//! ([`StreamLanes::fill_each`]) has an AVX2 copy written in AVX2 instructions (`avx2`), as
//! LLVM leaves the portable one scalar; the portable code is the baseline's and the other
//! fills'. Lane `j`'s outputs are exactly the outputs of its stream, in order, so a batch
//! filled from a lane holds the same bits as one filled from its own generator: the lanes
//! change how fast the numbers come, not which.
//!
//! # Mapping
//!
//! Xoshiro256++ (Blackman, Vigna 2021, "Scrambled linear pseudorandom number generators",
//! ACM TOMS 47(4)): output `rotl(s₀ + s₃, 23) + s₀`; step `t = s₁ ≪ 17`, `s₂ ^= s₀`,
//! `s₃ ^= s₁`, `s₁ ^= s₂`, `s₀ ^= s₃`, `s₂ ^= t`, `s₃ = rotl(s₃, 45)`. Lanes start from
//! the state `rand_xoshiro::Xoshiro256PlusPlus::state` reports, so seeding is rand_xoshiro's.
//! Each output becomes a uniform number by [`unit_f64`], the value of
//! [`super::stream::uniform`].

#[cfg(target_arch = "x86_64")]
mod avx2;

use super::stream::{batch_rng, state_words, unit_f64};
use crate::math::simd::{self, Width};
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

/// Streams held by [`StreamLanes`] (the batches a group of the sample loop fills at once).
pub const LANES: usize = 8;

/// Lanes stepped by one vector step: four `u64`, one AVX2 register.
pub const QUAD: usize = 4;

const _: () = assert!(LANES.is_multiple_of(QUAD));

/// [`QUAD`] Xoshiro256++ states in struct-of-arrays form, `s[i][j]` word `i` of lane `j`: a
/// value LLVM keeps in four vector registers while it steps them.
#[derive(Debug, Clone, Copy)]
struct Quad {
    s: [[u64; QUAD]; 4],
}

impl Quad {
    /// The next output of each of the four lanes ([`xoshiro_step`] lane by lane).
    #[inline(always)]
    fn next_u64s(&mut self) -> [u64; QUAD] {
        let [s0, s1, s2, s3] = &mut self.s;
        let mut out = [0u64; QUAD];
        for j in 0..QUAD {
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

    /// [`unit_f64`] of [`Quad::next_u64s`].
    #[inline(always)]
    fn next_uniforms(&mut self) -> [f64; QUAD] {
        self.next_u64s().map(unit_f64)
    }

    /// Fills `outs[j]` with lane `j`'s next `outs[j].len()` uniform numbers, in order, all
    /// lanes stepped to the longest buffer. Four steps at a time while every buffer has
    /// room: the `4 × 4` block (a lane per column) is transposed and each lane's four
    /// numbers stored together. The portable code; [`avx2`] is the AVX2 copy.
    #[inline(always)]
    fn fill_each(&mut self, outs: &mut [&mut [f64]]) {
        let [o0, o1, o2, o3] = outs else {
            unreachable!("a quad fills four buffers")
        };
        let n = o0.len().max(o1.len()).max(o2.len()).max(o3.len());
        let full = o0.len().min(o1.len()).min(o2.len()).min(o3.len()) / QUAD;
        let mut q = *self;
        let c0 = o0.as_chunks_mut::<QUAD>().0[..full].iter_mut();
        let c1 = o1.as_chunks_mut::<QUAD>().0[..full].iter_mut();
        let c2 = o2.as_chunks_mut::<QUAD>().0[..full].iter_mut();
        let c3 = o3.as_chunks_mut::<QUAD>().0[..full].iter_mut();
        for (((d0, d1), d2), d3) in c0.zip(c1).zip(c2).zip(c3) {
            let r = [
                q.next_uniforms(),
                q.next_uniforms(),
                q.next_uniforms(),
                q.next_uniforms(),
            ];
            *d0 = [r[0][0], r[1][0], r[2][0], r[3][0]];
            *d1 = [r[0][1], r[1][1], r[2][1], r[3][1]];
            *d2 = [r[0][2], r[1][2], r[2][2], r[3][2]];
            *d3 = [r[0][3], r[1][3], r[2][3], r[3][3]];
        }
        for t in full * QUAD..n {
            let u = q.next_uniforms();
            for (o, x) in [&mut **o0, &mut **o1, &mut **o2, &mut **o3]
                .into_iter()
                .zip(u)
            {
                if let Some(d) = o.get_mut(t) {
                    *d = x;
                }
            }
        }
        *self = q;
    }
}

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

    /// Lanes `QUAD·h .. QUAD·h + QUAD` as a [`Quad`].
    #[inline(always)]
    fn quad(&self, h: usize) -> Quad {
        Quad {
            s: std::array::from_fn(|i| std::array::from_fn(|j| self.s[i][QUAD * h + j])),
        }
    }

    /// The quads of all lanes, in lane order.
    #[inline(always)]
    fn quads(&self) -> [Quad; LANES / QUAD] {
        std::array::from_fn(|h| self.quad(h))
    }

    /// Lanes continuing `quads` (the inverse of [`StreamLanes::quads`]).
    #[inline(always)]
    fn set_quads(&mut self, quads: &[Quad; LANES / QUAD]) {
        for (h, q) in quads.iter().enumerate() {
            for i in 0..4 {
                self.s[i][QUAD * h..QUAD * h + QUAD].copy_from_slice(&q.s[i]);
            }
        }
    }

    /// The next output of every lane.
    #[inline(always)]
    pub fn next_u64s(&mut self) -> [u64; LANES] {
        let mut qs = self.quads();
        let mut out = [0u64; LANES];
        for (o, q) in out.as_chunks_mut::<QUAD>().0.iter_mut().zip(qs.iter_mut()) {
            *o = q.next_u64s();
        }
        self.set_quads(&qs);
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

    /// One step of every lane from the quads `qs`, in lane order.
    #[inline(always)]
    fn step_quads(qs: &mut [Quad; LANES / QUAD]) -> [f64; LANES] {
        let mut x = [0.0; LANES];
        for (o, q) in x.as_chunks_mut::<QUAD>().0.iter_mut().zip(qs.iter_mut()) {
            *o = q.next_uniforms();
        }
        x
    }

    #[inline(always)]
    fn fill_interleaved_plain(&mut self, out: &mut [f64]) {
        // The state is stepped in local quads, which LLVM keeps in registers (through
        // `self` it would be stored and reloaded at every step, as `out` might alias it).
        let mut qs = self.quads();
        let (groups, tail) = out.as_chunks_mut::<LANES>();
        for g in groups {
            *g = Self::step_quads(&mut qs);
        }
        if !tail.is_empty() {
            let u = Self::step_quads(&mut qs);
            tail.copy_from_slice(&u[..tail.len()]);
        }
        self.set_quads(&qs);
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
        let mut qs = self.quads();
        let (groups, tail) = u.as_chunks_mut::<P>();
        for g in groups {
            let x = Self::step_quads(&mut qs);
            for (i, p) in g.iter_mut().enumerate() {
                *p = DVec2::new(x[2 * i], x[2 * i + 1]);
            }
        }
        if !tail.is_empty() {
            let x = Self::step_quads(&mut qs);
            for (i, p) in tail.iter_mut().enumerate() {
                *p = DVec2::new(x[2 * i], x[2 * i + 1]);
            }
        }
        self.set_quads(&qs);
    }

    /// Fills `outs[j]` with lane `j`'s next `outs[j].len()` uniform numbers, in order: the
    /// buffers a batch per lane would fill from its own stream, bit for bit. All lanes are
    /// stepped to the longest buffer (a shorter lane's extra numbers are dropped).
    pub fn fill_each(&mut self, outs: &mut [&mut [f64]; LANES]) {
        let done = self.fill_each_with(Width::widest(), outs);
        debug_assert!(done, "the widest width is available");
    }

    /// [`StreamLanes::fill_each`] in the copy for `width`: the AVX2 quads ([`avx2`]) for
    /// AVX2 and wider, the portable quads ([`StreamLanes::fill_each_plain`]) on the
    /// baseline; `false` (nothing done) when this CPU cannot run that width. One quad of
    /// lanes after the other, so that each pass keeps its four states and its block of four
    /// steps in registers.
    #[allow(unsafe_code)] // The call of the AVX2 copy has its SAFETY note.
    fn fill_each_with(&mut self, width: Width, outs: &mut [&mut [f64]; LANES]) -> bool {
        if !width.available() {
            return false;
        }
        #[cfg(target_arch = "x86_64")]
        if width >= Width::Avx2 && Width::Avx2.available() {
            let mut qs = self.quads();
            for (q, o) in qs.iter_mut().zip(outs.chunks_exact_mut(QUAD)) {
                // SAFETY: `avx2::fill_each` requires only AVX2, which `available` just found.
                unsafe { avx2::fill_each(&mut q.s, o) };
            }
            self.set_quads(&qs);
            return true;
        }
        self.fill_each_plain(outs);
        true
    }

    /// The portable [`StreamLanes::fill_each`]: [`Quad::fill_each`] per quad.
    #[inline(always)]
    fn fill_each_plain(&mut self, outs: &mut [&mut [f64]; LANES]) {
        let mut qs = self.quads();
        for (q, o) in qs.iter_mut().zip(outs.chunks_exact_mut(QUAD)) {
            q.fill_each(o);
        }
        self.set_quads(&qs);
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
    /// and for ragged lengths (whole blocks of four steps, tails of one to three, an empty
    /// lane), on every vector width. Planted fault: the buffers read as their neighbour
    /// lane's stream (a transpose off by one lane) are rejected by the same comparison.
    #[test]
    fn fill_each_matches_one_stream_per_buffer() {
        for lens in [
            [64usize; LANES],
            [8195, 8195, 13, 0, 7, 8, 9, 8195],
            [8192, 8193, 8194, 8195, 4096, 4097, 4098, 4099],
        ] {
            for width in Width::ALL {
                let mut bufs: Vec<Vec<f64>> = lens.iter().map(|&n| vec![f64::NAN; n]).collect();
                let mut lanes = StreamLanes::batches(SEED, 3);
                let mut it = bufs.iter_mut();
                let mut outs: [&mut [f64]; LANES] =
                    std::array::from_fn(|_| it.next().unwrap().as_mut_slice());
                let ran = lanes.fill_each_with(width, &mut outs);
                if !ran {
                    continue;
                }
                for (j, b) in bufs.iter().enumerate() {
                    let mut g = batch_rng(SEED, 3 + j as u64);
                    let mut neighbour = batch_rng(SEED, 3 + ((j + 1) % LANES) as u64);
                    let mut as_neighbour = 0;
                    for (t, &x) in b.iter().enumerate() {
                        assert_eq!(
                            x.to_bits(),
                            uniform(&mut g).to_bits(),
                            "{width:?} lane {j} #{t}"
                        );
                        as_neighbour +=
                            usize::from(x.to_bits() == uniform(&mut neighbour).to_bits());
                    }
                    assert!(as_neighbour == 0 || b.is_empty(), "{width:?} lane {j}");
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
