//! Run-time choice of the widest vector unit: one loop, compiled for each width, run as the
//! copy the CPU can execute.
//!
//! The sample loops of mclab (a warp over a batch of points, the streams of several batches
//! stepped together) are branch-free arithmetic over arrays, so LLVM vectorises them: lane
//! `i` of a vector register carries element `i`. The x86-64 baseline has 2-wide SSE2 vectors
//! of `f64`; [`widest`] also compiles its closure for AVX2 (4 lanes) and AVX-512 (8 lanes)
//! and calls the widest copy `is_x86_feature_detected!` allows. Every copy performs the same
//! IEEE-754 operations in the same order on every element (no fused multiply-add is enabled,
//! and Rust never reassociates floating point), so results are the same bits on every
//! machine and every path ([`with_width`] runs one path, for the tests that prove it).
//!
//! The closure and the loops inside it must be inlined into the copy (`#[inline(always)]`),
//! or they are compiled once, for the baseline.
//!
//! The repository's `.cargo/config.toml` asks LLVM to interleave every vectorised loop by 2:
//! two vectors an iteration, their instructions side by side, so the long dependency chain
//! of one vector of a warp overlaps the next (the same operations on every element).

/// A vector unit [`widest`] can compile for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Width {
    /// The target's baseline (SSE2 on x86-64: 2 lanes of `f64`).
    Baseline,
    /// AVX2 (4 lanes of `f64`).
    Avx2,
    /// AVX-512 F and DQ (8 lanes of `f64`, 64-bit integer conversions and rotates).
    Avx512,
}

impl Width {
    /// Every width, narrowest first.
    pub const ALL: [Width; 3] = [Width::Baseline, Width::Avx2, Width::Avx512];

    /// Whether this CPU can run code compiled for `self`.
    pub fn available(self) -> bool {
        match self {
            Width::Baseline => true,
            #[cfg(target_arch = "x86_64")]
            Width::Avx2 => std::is_x86_feature_detected!("avx2"),
            #[cfg(target_arch = "x86_64")]
            Width::Avx512 => {
                std::is_x86_feature_detected!("avx512f")
                    && std::is_x86_feature_detected!("avx512dq")
            }
            #[cfg(not(target_arch = "x86_64"))]
            _ => false,
        }
    }

    /// The widest width this CPU can run.
    pub fn widest() -> Width {
        if Width::Avx512.available() {
            Width::Avx512
        } else if Width::Avx2.available() {
            Width::Avx2
        } else {
            Width::Baseline
        }
    }
}

/// `f()`, compiled for the widest vector unit this CPU has ([`Width::widest`]).
#[inline(always)]
pub fn widest<R, F: FnOnce() -> R>(f: F) -> R {
    match with_width(Width::widest(), f) {
        Ok(r) => r,
        Err(_) => unreachable!("the widest width is available"),
    }
}

/// `out[i] = f(input[i])` for `i` below the shorter length, compiled for `width`; `false`
/// (and nothing done) when this CPU cannot run that copy.
///
/// The slices are the copy's own arguments, so LLVM knows `out` aliases nothing else (a
/// `&mut` argument) and vectorises the loop without run-time overlap checks; a closure that
/// captured them would hide that, and loops reading the warp's fields through `&self` then
/// stay scalar (LLVM cannot prove that `out` does not overlap those fields).
#[inline(always)]
#[allow(unsafe_code)] // Each call of a compiled copy has its SAFETY note.
pub fn map_with_width<I: Copy, O, F: Fn(I) -> O>(
    width: Width,
    input: &[I],
    out: &mut [O],
    f: &F,
) -> bool {
    if !width.available() {
        return false;
    }
    match width {
        Width::Baseline => map(input, out, f),
        // SAFETY: `map_avx2` requires only AVX2, which `available` just found.
        #[cfg(target_arch = "x86_64")]
        Width::Avx2 => unsafe { map_avx2(input, out, f) },
        // SAFETY: `map_avx512` requires only AVX-512 F and DQ, which `available` just found.
        #[cfg(target_arch = "x86_64")]
        Width::Avx512 => unsafe { map_avx512(input, out, f) },
        #[cfg(not(target_arch = "x86_64"))]
        _ => return false,
    }
    true
}

#[inline(always)]
fn map<I: Copy, O, F: Fn(I) -> O>(input: &[I], out: &mut [O], f: &F) {
    for (o, &x) in out.iter_mut().zip(input) {
        *o = f(x);
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn map_avx2<I: Copy, O, F: Fn(I) -> O>(input: &[I], out: &mut [O], f: &F) {
    map(input, out, f)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512dq")]
fn map_avx512<I: Copy, O, F: Fn(I) -> O>(input: &[I], out: &mut [O], f: &F) {
    map(input, out, f)
}

/// `f()` compiled for `width`, or `Err(f)` when this CPU cannot run that copy.
#[inline(always)]
#[allow(unsafe_code)] // Each call of a compiled copy has its SAFETY note.
pub fn with_width<R, F: FnOnce() -> R>(width: Width, f: F) -> Result<R, F> {
    if !width.available() {
        return Err(f);
    }
    match width {
        Width::Baseline => Ok(f()),
        // SAFETY: `on_avx2` requires only AVX2, which `available` just found.
        #[cfg(target_arch = "x86_64")]
        Width::Avx2 => Ok(unsafe { on_avx2(f) }),
        // SAFETY: `on_avx512` requires only AVX-512 F and DQ, which `available` just found.
        #[cfg(target_arch = "x86_64")]
        Width::Avx512 => Ok(unsafe { on_avx512(f) }),
        #[cfg(not(target_arch = "x86_64"))]
        _ => Err(f),
    }
}

/// `f()` compiled with AVX2 enabled.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn on_avx2<R, F: FnOnce() -> R>(f: F) -> R {
    f()
}

/// `f()` compiled with AVX-512 F and DQ enabled.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512dq")]
fn on_avx512<R, F: FnOnce() -> R>(f: F) -> R {
    f()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn baseline_always_runs_and_widest_is_available() {
        assert!(Width::Baseline.available());
        assert!(Width::widest().available());
        assert_eq!(with_width(Width::Baseline, || 3).ok(), Some(3));
        for w in Width::ALL {
            let r = with_width(w, || 2 + 2);
            assert_eq!(r.is_ok(), w.available(), "{w:?}");
        }
    }
}
