//! Runs that outgrow one machine: shards of the work, part files, and their merge.
//!
//! A run (an experiment spec, or one render) is cut into *units* numbered `0..U`, fixed by
//! the run alone (never by the number of shards): for a spec, one unit per chunk of
//! `2²⁰` samples ([`crate::estimator::run::CHUNK`]) of each estimator of each cell, and one
//! per (tile, sample batch) of each render cell; for a render, one per (tile, batch of
//! [`crate::tracer::tiling::SPP_BATCH`] samples per pixel). Shard `i/n` computes the units
//! `u` with `u mod n = i − 1` and writes them, with their exact moments, to a *part* file.
//! A merge checks that the parts are one complete, consistent set and folds the units of
//! each result in unit order — the order the unsharded run folds them in — so the merged
//! moments are bit-identical to the unsharded run's whatever `n` and whatever the order of
//! the parts. The format, its checks and the workflows are in `docs/distributed.md`.
//!
//! - [`Shard`]: `i/n`, parsed and validated;
//! - [`canonical`]: the canonical text of a run's description, which its identity hashes;
//! - [`part`]: the versioned part format (exact `f64` bits, JSON lines), written and read
//!   one unit at a time;
//! - [`set`]: a complete set of parts, checked and read in unit order;
//! - [`study`]: experiment specs: units, evaluation, parts, merge into `results.csv`;
//! - [`image`]: renders: units, parts, merge into the film.
//!
//! # Example
//!
//! ```
//! use mclab::shard::Shard;
//! let s = Shard::parse("2/3").unwrap();
//! assert_eq!((s.index, s.count), (2, 3));
//! assert!(s.holds(1) && s.holds(4) && !s.holds(0));
//! assert!(Shard::parse("0/3").is_err() && Shard::parse("4/3").is_err());
//! ```

pub mod canonical;
pub mod image;
pub mod part;
pub mod set;
pub mod study;

use crate::ParamError;
use std::fmt;

/// Shard `index` of `count` (`1 ≤ index ≤ count`): the units `u` with
/// `u mod count = index − 1`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Shard {
    /// Which shard, from 1.
    pub index: u64,
    /// How many shards.
    pub count: u64,
}

impl Shard {
    /// The whole run as one shard (`1/1`).
    pub const WHOLE: Shard = Shard { index: 1, count: 1 };

    /// The largest shard count accepted (`2²⁰`; a larger study has more shards than units).
    pub const MAX_COUNT: u64 = 1 << 20;

    /// Parses `i/n` with `1 ≤ i ≤ n ≤ 2²⁰`; the error names `--shard`.
    pub fn parse(text: &str) -> Result<Shard, ParamError> {
        let bad = || {
            ParamError::new(
                "--shard",
                format!("i/n with integers 1 <= i <= n <= {}", Shard::MAX_COUNT),
                format!("'{text}'"),
            )
        };
        let (i, n) = text.split_once('/').ok_or_else(bad)?;
        let i: u64 = i.trim().parse().map_err(|_| bad())?;
        let n: u64 = n.trim().parse().map_err(|_| bad())?;
        if i >= 1 && i <= n && n <= Shard::MAX_COUNT {
            Ok(Shard { index: i, count: n })
        } else {
            Err(bad())
        }
    }

    /// Whether unit `u` belongs to this shard.
    #[inline]
    pub fn holds(&self, u: u64) -> bool {
        u % self.count == self.index - 1
    }

    /// The units of `0..total` this shard holds, in order.
    pub fn units(&self, total: u64) -> impl Iterator<Item = u64> + '_ {
        (self.index - 1..total).step_by(self.count as usize)
    }

    /// How many of the units `0..total` this shard holds.
    pub fn unit_count(&self, total: u64) -> u64 {
        if total < self.index {
            0
        } else {
            (total - self.index) / self.count + 1
        }
    }
}

/// The largest part file a shard writes: 1 TiB. A part is written as its units are
/// computed and read back one unit at a time, so its size costs disk, not memory; the
/// limit refuses, before anything is computed, a shard that no disk would hold (a typo in
/// `--spp` or in the shard count), with the shard count that fits (`--shard i/M` with a
/// larger `M`).
pub const MAX_PART_BYTES: u64 = 1 << 40;

/// Bytes of part JSON per moments array (eight fields, most as 16 hex digits): an upper
/// bound of [`part::moments_to_json`]'s text.
pub const MOMENTS_BYTES: u64 = 200;

/// Refuses a shard whose part would exceed [`MAX_PART_BYTES`] (`bytes`; `None`: beyond
/// `u64`); `what` names the argument that makes it large (`--spp`, the spec).
pub fn check_part_size(what: &str, shard: Shard, bytes: Option<u64>) -> Result<(), ParamError> {
    match bytes {
        Some(b) if b <= MAX_PART_BYTES => Ok(()),
        _ => {
            let need = bytes.map_or(u64::MAX, |b| {
                b.div_ceil(MAX_PART_BYTES).saturating_mul(shard.count)
            });
            let more = if need <= Shard::MAX_COUNT {
                format!("--shard i/M with M >= {need}")
            } else {
                "a smaller run".to_string()
            };
            Err(ParamError::new(
                what,
                format!(
                    "small enough that shard {shard}'s part fits in {} GiB (use {more})",
                    MAX_PART_BYTES >> 30
                ),
                bytes.map_or("more than 2^64 bytes".to_string(), |b| {
                    format!("{} GiB", b.div_ceil(1 << 30))
                }),
            ))
        }
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_partition_the_units() {
        for n in [1, 2, 3, 7] {
            let mut seen = [0u32; 50];
            for i in 1..=n {
                let s = Shard { index: i, count: n };
                let us: Vec<u64> = s.units(50).collect();
                assert_eq!(us.len() as u64, s.unit_count(50));
                for u in us {
                    assert!(s.holds(u));
                    seen[u as usize] += 1;
                }
            }
            assert!(seen.iter().all(|&c| c == 1), "n = {n}");
        }
        assert_eq!(Shard { index: 5, count: 7 }.unit_count(3), 0);
    }

    #[test]
    fn bad_shard_forms_are_refused_with_one_line() {
        for bad in [
            "0/0",
            "3/2",
            "1/0",
            "a/b",
            "1",
            "0/3",
            "-1/2",
            "1/2/3",
            "",
            "1/2097152",
        ] {
            let e = Shard::parse(bad).unwrap_err().to_string();
            assert!(e.starts_with("--shard: must be i/n"), "{bad}: {e}");
            assert!(!e.contains('\n'));
        }
        assert_eq!(
            Shard::parse(" 7 / 7 ").unwrap(),
            Shard { index: 7, count: 7 }
        );
    }
}
