//! A complete set of parts, opened together and read in unit order, one unit at a time.
//!
//! A merge folds the units of a run in unit order `0, 1, …, U − 1`, and unit `u` is the
//! `⌊u/n⌋`-th unit of part `u mod n + 1`; so the set keeps one reader per part, each at its
//! next unit, and hands out the units round-robin ([`PartSet::next_unit`]). The memory of a
//! merge is then one unit line and, per part, a reader's state — not the parts: up to
//! [`MAX_OPEN`] parts keep their file open with a [`READ_BUFFER`]-byte buffer; a larger
//! set reopens each file at its offset for each unit, so it needs no more file descriptors
//! than a small one and a few dozen bytes per part.
//!
//! [`open_set`] checks, before anything is merged, that the files are one complete set:
//! each a readable part of this format version ending with its end line, all of the same
//! kind, seed, identity, unit count and shard count, every shard `1..=n` once. Each unit is
//! checked as it is read (its number), and each part's end line (unit count, hash of its
//! lines) when the merge reaches it ([`PartSet::finish`]).

use super::part::{Header, PartReader, check_end};
use serde_json::Value;
use std::fs::File;
use std::io::{self, BufRead, BufReader, Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};

/// The most parts whose files a set keeps open between units.
pub const MAX_OPEN: usize = 256;

/// The read buffer of each open part (a render unit line, about 35 kB, takes a few reads).
pub const READ_BUFFER: usize = 16 << 10;

/// A part's file, read from where the last read stopped: open, or (in a large set) closed
/// between lines and reopened at its offset.
#[derive(Debug)]
pub struct Source {
    path: PathBuf,
    offset: u64,
    keep_open: bool,
    file: Option<BufReader<File>>,
}

impl Source {
    fn new(path: &Path, keep_open: bool) -> Source {
        Source {
            path: path.to_path_buf(),
            offset: 0,
            keep_open,
            file: None,
        }
    }

    fn open(&mut self) -> io::Result<&mut BufReader<File>> {
        if self.file.is_none() {
            let mut f = File::open(&self.path)?;
            f.seek(SeekFrom::Start(self.offset))?;
            let cap = if self.keep_open { READ_BUFFER } else { 8 << 10 };
            self.file = Some(BufReader::with_capacity(cap, f));
        }
        self.file
            .as_mut()
            .ok_or_else(|| io::Error::other("part file not open"))
    }

    /// Closes the file unless the set keeps it open (the offset is kept).
    fn release(&mut self) {
        if !self.keep_open {
            self.file = None;
        }
    }
}

impl Read for Source {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        let n = {
            let avail = self.fill_buf()?;
            let n = avail.len().min(buf.len());
            buf[..n].copy_from_slice(&avail[..n]);
            n
        };
        self.consume(n);
        Ok(n)
    }
}

impl BufRead for Source {
    fn fill_buf(&mut self) -> io::Result<&[u8]> {
        self.open()?.fill_buf()
    }

    fn consume(&mut self, amt: usize) {
        if let Some(f) = self.file.as_mut() {
            f.consume(amt);
            self.offset += amt as u64;
        }
    }
}

/// A checked, complete set of parts being read in unit order.
#[derive(Debug)]
pub struct PartSet {
    parts: Vec<PartReader<Source>>,
    header: Header,
    first_path: PathBuf,
    next: u64,
}

/// The run header of `h` without what does not define the run: for a render, the scene's
/// path as given (the same scene may be named from another folder); the identity covers
/// the rest.
fn defining_run(h: &Header) -> Value {
    let mut run = h.run.clone();
    if h.kind == "render"
        && let Some(obj) = run.as_object_mut()
    {
        obj.remove("scene");
    }
    run
}

/// Opens `paths` as one complete set (see the module doc). Returns the set sorted by
/// shard index, positioned at unit 0, and the run headers (spec texts) of run parts that
/// differ from the first part's, each with a part that has it: a run merge checks that
/// each rebuilds to the set's identity (the same spec, formatted otherwise). Refusals are
/// one line: `part 3/4 missing`, `shard 2/4 given twice (A, B)`, `B: seed 8, but A has
/// seed 7`, `B: another spec than A …`.
pub fn open_set(paths: &[PathBuf]) -> Result<(PartSet, Vec<(PathBuf, Value)>), String> {
    if paths.is_empty() {
        return Err("PARTS: must name at least one part file, got none".to_string());
    }
    let keep_open = paths.len() <= MAX_OPEN;
    let mut parts: Vec<PartReader<Source>> = Vec::with_capacity(paths.len());
    let mut other_runs: Vec<(PathBuf, Value)> = Vec::new();
    let mut first: Option<(Header, PathBuf)> = None;
    for path in paths {
        let p = path.display().to_string();
        let mut file = File::open(path).map_err(|e| format!("{p}: cannot read part: {e}"))?;
        let mut r = PartReader::new(&p, Source::new(path, keep_open))?;
        check_end(&p, &mut file, r.header().unit_count())?;
        drop(file);
        r.source().release();
        let h = r.header();
        match &first {
            None => first = Some((h.clone(), path.clone())),
            Some((f, p0)) => {
                compare(h, &p, f, &p0.display().to_string())?;
                if h.kind == "run" && h.run != f.run && !other_runs.iter().any(|(_, r)| *r == h.run)
                {
                    other_runs.push((path.clone(), h.run.clone()));
                }
                r.forget_run();
            }
        }
        parts.push(r);
    }
    let Some((header, first_path)) = first else {
        return Err("PARTS: must name at least one part file, got none".to_string());
    };
    parts.sort_by_key(|r| r.header().shard.index);
    for w in parts.windows(2) {
        let (a, b) = (w[0].header(), w[1].header());
        if a.shard.index == b.shard.index {
            return Err(format!(
                "shard {} given twice ({}, {})",
                a.shard,
                w[0].name(),
                w[1].name()
            ));
        }
    }
    let n = header.shard.count;
    if parts.len() as u64 != n {
        let missing: Vec<String> = (1..=n)
            .filter(|i| {
                parts
                    .binary_search_by_key(i, |r| r.header().shard.index)
                    .is_err()
            })
            .take(9)
            .map(|i| format!("{i}/{n}"))
            .collect();
        let count = n - parts.len() as u64;
        return Err(match count {
            1 => format!("part {} missing", missing[0]),
            k if k <= 8 => format!("parts {} missing", missing.join(", ")),
            k => format!("{k} of {n} parts missing ({}, …)", missing[..8].join(", ")),
        });
    }
    Ok((
        PartSet {
            parts,
            header,
            first_path,
            next: 0,
        },
        other_runs,
    ))
}

/// Checks that part `h` (at `p`) is of the same run and shard count as the first, `f` (at
/// `p0`).
fn compare(h: &Header, p: &str, f: &Header, p0: &str) -> Result<(), String> {
    if h.kind != f.kind {
        return Err(format!(
            "{p}: a {} part, but {p0} is a {} part",
            h.kind, f.kind
        ));
    }
    if h.seed != f.seed {
        return Err(format!(
            "{p}: seed {}, but {p0} has seed {}: parts of different runs",
            h.seed, f.seed
        ));
    }
    if h.identity != f.identity || h.units_total != f.units_total {
        let what = if h.kind == "run" { "spec" } else { "scene" };
        return Err(format!(
            "{p}: another {what} than {p0} ({} {} vs {} {}): parts of different runs",
            h.name, h.identity, f.name, f.identity
        ));
    }
    if h.kind != "run" && defining_run(h) != defining_run(f) {
        return Err(format!(
            "{p}: its run header (integrator, size, spp) differs from {p0}'s: parts of \
             different runs, or a part edited by hand"
        ));
    }
    if h.shard.count != f.shard.count {
        return Err(format!(
            "{p}: shard {}, but {p0} is shard {}: parts of different shard counts",
            h.shard, f.shard
        ));
    }
    Ok(())
}

impl PartSet {
    /// The first part's header (its `run` is the set's).
    pub fn header(&self) -> &Header {
        &self.header
    }

    /// The file of the part whose header [`PartSet::header`] is.
    pub fn first_path(&self) -> &Path {
        &self.first_path
    }

    /// The number of the unit [`PartSet::next_unit`] returns next.
    pub fn position(&self) -> u64 {
        self.next
    }

    /// How many units the run has.
    pub fn units_total(&self) -> u64 {
        self.header.units_total
    }

    /// The next unit of the run, in unit order, read from its part and checked to be that
    /// unit ([`PartReader::next_unit`]).
    pub fn next_unit(&mut self) -> Result<Value, String> {
        let n = self.parts.len() as u64;
        let u = self.next;
        if u >= self.header.units_total {
            return Err(format!(
                "PARTS: must hold {} units, got a request for unit {u}",
                self.header.units_total
            ));
        }
        let part = &mut self.parts[(u % n) as usize];
        let unit = part.next_unit();
        part.source().release();
        match unit? {
            Some(v) => {
                self.next += 1;
                Ok(v)
            }
            None => Err(format!(
                "{}: units: must hold unit {u}, got its end line",
                part.name()
            )),
        }
    }

    /// Checks, once every unit is read, each part's end line: nothing after its last unit,
    /// its unit count, and the hash of its lines.
    pub fn finish(&mut self) -> Result<(), String> {
        if self.next != self.header.units_total {
            return Err(format!(
                "PARTS: {} of {} units merged",
                self.next, self.header.units_total
            ));
        }
        for part in &mut self.parts {
            let extra = part.next_unit();
            part.source().release();
            if extra?.is_some() {
                return Err(format!(
                    "{}: units: must be its shard's {}, got more",
                    part.name(),
                    part.units_read()
                ));
            }
        }
        Ok(())
    }
}
