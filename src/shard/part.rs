//! The part file: one shard's units of one run, versioned and self-describing, with every
//! `f64` of every [`Moments`] kept to the bit, written and read one unit at a time.
//!
//! A part is JSON lines (`docs/distributed.md` documents every key): a header line, one
//! line per unit in unit order, and an end line.
//!
//! ```text
//! {"format":"mclab-part","version":2,"kind":"run"|"render","identity":"<16 hex>",
//!  "name":"<spec name or scene path>","seed":S,"shard":[i,n],"units_total":U,
//!  "moments_fields":["n","mean",…],"run":{…what the merge needs to rebuild the run…}}
//! {"unit":u,…,"moments":[n,"3ff0000000000000",…]}
//! …
//! {"end":"mclab-part","units":K,"fnv":"<16 hex>"}
//! ```
//!
//! `identity` is [`identity`] of the run's description: a 64-bit FNV-1a hash of its
//! [canonical text](super::canonical) (the parsed spec or scene with its overrides and
//! defaults, the size, integrator, spp and seed, and this format's version), so two parts
//! merge only if they are of the same run, whatever the formatting of the files and
//! whatever build wrote them. Moments are arrays in the order `moments_fields` lists:
//! counts as JSON integers, every `f64` as the 16 hex digits of its IEEE-754 bits
//! (`f64::to_bits`), which round-trips exactly, `-0.0` and subnormals included.
//!
//! The end line carries the part's unit count and the FNV-1a hash of every byte before
//! it, so a part cut short (a copy interrupted, a disk that filled) or changed after it
//! was written is detected, never trusted because it exists. Parts are also written
//! atomically ([`crate::output::write_atomic_with`]: a temporary sibling renamed into
//! place), so a shard killed while it writes leaves no part at all.
//!
//! A reader ([`PartReader`]) holds one line at a time, each at most [`MAX_LINE_BYTES`]
//! long (a unit line is a tile's pixel moments, about 40 kB), so reading a part needs
//! memory independent of its size.

use super::Shard;
use crate::ParamError;
use crate::stats::moments::Moments;
use serde_json::{Map, Value, json};
use std::io::{self, BufRead, Read, Seek, SeekFrom, Write};
use std::path::Path;

/// The `format` key of every part.
pub const FORMAT: &str = "mclab-part";

/// The part format version this build writes and reads.
pub const VERSION: u64 = 2;

/// The longest line a part may have: the header holds the spec's text, a unit line a
/// tile's moments; anything longer is not a part this build wrote, and is refused before
/// it is held in memory.
pub const MAX_LINE_BYTES: usize = 16 << 20;

/// A 64-bit FNV-1a hash (Fowler, Noll, Vo), streaming.
#[derive(Debug, Clone, Copy)]
pub struct Fnv(u64);

impl Default for Fnv {
    fn default() -> Self {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv {
    /// Adds bytes.
    pub fn bytes(&mut self, b: &[u8]) {
        for &x in b {
            self.0 ^= x as u64;
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }

    /// The hash as 16 hex digits.
    pub fn hex(&self) -> String {
        format!("{:016x}", self.0)
    }
}

/// The identity of a run described by `description`: the FNV-1a hash of its canonical
/// text ([`super::canonical::text`]), as 16 hex digits. `description` carries the part
/// format version itself (see [`super::study`] and [`super::image`]).
pub fn identity<T: serde::Serialize + ?Sized>(description: &T) -> Result<String, String> {
    let text = super::canonical::text(description).map_err(|e| e.to_string())?;
    let mut h = Fnv::default();
    h.bytes(text.as_bytes());
    Ok(h.hex())
}

/// The field names of [`Moments`] in its serde order (the part's `moments_fields`).
pub fn moments_fields() -> Vec<String> {
    match serde_json::to_value(Moments::new()) {
        Ok(Value::Object(m)) => m.keys().cloned().collect(),
        _ => Vec::new(),
    }
}

/// `m` as an array in [`moments_fields`] order: integers as integers, `f64`s as the hex
/// digits of their bits.
pub fn moments_to_json(m: &Moments) -> Value {
    let Ok(Value::Object(obj)) = serde_json::to_value(m) else {
        return Value::Null;
    };
    Value::Array(
        obj.into_iter()
            .map(|(_, v)| match v.as_f64() {
                Some(x) if !v.is_u64() => Value::String(format!("{:016x}", x.to_bits())),
                _ => v,
            })
            .collect(),
    )
}

/// The inverse of [`moments_to_json`]; `None` when `v` is not such an array, or when a
/// field is not finite (serde cannot carry it; a moment sum overflows only for values
/// beyond about `10⁷⁷`, far outside any estimator's range).
pub fn moments_from_json(v: &Value) -> Option<Moments> {
    let items = v.as_array()?;
    let fields = moments_fields();
    if items.len() != fields.len() {
        return None;
    }
    let mut obj = Map::new();
    for (name, item) in fields.into_iter().zip(items) {
        let x = match item {
            Value::String(hex) if hex.len() == 16 => {
                let bits = u64::from_str_radix(hex, 16).ok()?;
                let f = f64::from_bits(bits);
                if !f.is_finite() {
                    return None;
                }
                Value::Number(serde_json::Number::from_f64(f)?)
            }
            Value::Number(n) if n.is_u64() => item.clone(),
            _ => return None,
        };
        obj.insert(name, x);
    }
    serde_json::from_value(Value::Object(obj)).ok()
}

/// The moments at `v` (a part's [`moments_to_json`] array), checked to be what moments of
/// exactly `n` finite values can be — a part is untrusted data (a file from another host):
/// the count is `n`; `nonzero ≤ n`; `max_abs ≥ 0`, `0` when no value is non-zero; `|x̄| ≤
/// max_abs`; `0 ≤ M₂ ≤ n·(2·max_abs)²`, `|M₃| ≤ n·(2·max_abs)³`, `0 ≤ M₄ ≤ n·(2·max_abs)⁴`
/// (every deviation from the mean is at most `2·max_abs`; a relative slack of `10⁻⁹`
/// covers rounding); an empty summary is all zeros. The error names `name` (the unit's
/// field) and the rule that failed: `part unit 3: moments: must be the moments of 5000
/// values (n = 5000), got n = 0`.
pub fn checked_moments(name: &str, v: Option<&Value>, n: u64) -> Result<Moments, ParamError> {
    let fail = |rule: &str, got: String| {
        Err(ParamError::new(
            name,
            format!("the moments of {n} values ({rule})"),
            got,
        ))
    };
    let Some(m) = v.and_then(moments_from_json) else {
        return fail(
            "an array of finite moments in moments_fields order",
            "another value".to_string(),
        );
    };
    if m.count() != n {
        return fail(&format!("n = {n}"), format!("n = {}", m.count()));
    }
    let max = m.max_abs();
    let slack = 1.0 + 1e-9;
    let spread = 2.0 * max;
    let nf = n as f64;
    if m.nonzero() > n {
        return fail("nonzero <= n", format!("nonzero = {}", m.nonzero()));
    }
    if max < 0.0 || (m.nonzero() == 0 && max != 0.0) {
        return fail(
            "max_abs >= 0, and 0 when nothing is non-zero",
            format!("max_abs = {max:e}"),
        );
    }
    if m.mean().abs() > max * slack {
        return fail("|mean| <= max_abs", format!("mean = {:e}", m.mean()));
    }
    if m.m2() < 0.0 || m.m2() > nf * spread * spread * slack {
        return fail("0 <= m2 <= n (2 max_abs)^2", format!("m2 = {:e}", m.m2()));
    }
    if m.m3().abs() > nf * spread.powi(3) * slack {
        return fail("|m3| <= n (2 max_abs)^3", format!("m3 = {:e}", m.m3()));
    }
    if m.m4() < 0.0 || m.m4() > nf * spread.powi(4) * slack {
        return fail("0 <= m4 <= n (2 max_abs)^4", format!("m4 = {:e}", m.m4()));
    }
    Ok(m)
}

/// The name of unit `u`'s field `key` in refusals: `part unit U: KEY`.
pub fn unit_field(u: &Value, key: &str) -> String {
    let id = u
        .get("unit")
        .and_then(Value::as_u64)
        .map_or("?".to_string(), |x| x.to_string());
    format!("part unit {id}: {key}")
}

/// Unit `u`'s moments field `key`, checked by [`checked_moments`] for `n` values.
pub fn unit_moments(u: &Value, key: &str, n: u64) -> Result<Moments, ParamError> {
    checked_moments(&unit_field(u, key), u.get(key), n)
}

/// Unit `u`'s field `key` as a count.
pub fn unit_count_field(u: &Value, key: &str) -> Result<u64, ParamError> {
    u.get(key)
        .and_then(Value::as_u64)
        .ok_or_else(|| unit_error(u, key, "an integer >= 0", u.get(key)))
}

/// Checks that unit `u`'s field `key` is `expected` (the value the run's identity fixes).
pub fn expect_field(u: &Value, key: &str, expected: &Value) -> Result<(), ParamError> {
    if u.get(key) == Some(expected) {
        Ok(())
    } else {
        Err(unit_error(u, key, &expected.to_string(), u.get(key)))
    }
}

/// Unit `u`'s `seconds`: a finite number `>= 0`.
pub fn unit_seconds(u: &Value) -> Result<f64, ParamError> {
    match u.get("seconds").and_then(Value::as_f64) {
        Some(s) if s.is_finite() && s >= 0.0 => Ok(s),
        _ => Err(unit_error(
            u,
            "seconds",
            "a finite number >= 0",
            u.get("seconds"),
        )),
    }
}

/// The one-line refusal of a unit's field: `part unit U: KEY: must be ALLOWED, got GOT`
/// (`GOT` cut to 80 characters).
pub fn unit_error(u: &Value, key: &str, allowed: &str, got: Option<&Value>) -> ParamError {
    let mut got = got.map_or("nothing".to_string(), Value::to_string);
    if got.len() > 80 {
        got = format!("{}…", &got[..got.floor_char_boundary(80)]);
    }
    ParamError::new(unit_field(u, key), allowed, got)
}

/// What a run is, for its parts: kind, identity, and the keys a merge needs.
#[derive(Debug, Clone, PartialEq)]
pub struct Header {
    /// `run` (an experiment spec) or `render`.
    pub kind: String,
    /// The hash of the run's canonical description.
    pub identity: String,
    /// The spec name or scene path (for messages).
    pub name: String,
    /// The run's seed.
    pub seed: u64,
    /// Which shard this part is.
    pub shard: Shard,
    /// How many units the whole run has.
    pub units_total: u64,
    /// What the merge needs to rebuild the run (the spec text, the scene's outputs…).
    pub run: Value,
}

impl Header {
    /// How many units this shard's part holds.
    pub fn unit_count(&self) -> u64 {
        self.shard.unit_count(self.units_total)
    }

    /// The number of the `k`-th unit of this part (`k` from 0): `i − 1 + k·n`.
    pub fn unit_number(&self, k: u64) -> Option<u64> {
        k.checked_mul(self.shard.count)?
            .checked_add(self.shard.index - 1)
    }

    /// The header line as a part starts with it (newline included).
    pub fn line(&self) -> Vec<u8> {
        let mut bytes = serde_json::to_vec(&self.to_json()).unwrap_or_default();
        bytes.push(b'\n');
        bytes
    }

    /// The header line's JSON object.
    fn to_json(&self) -> Value {
        json!({
            "format": FORMAT,
            "version": VERSION,
            "kind": self.kind,
            "identity": self.identity,
            "name": self.name,
            "seed": self.seed,
            "shard": [self.shard.index, self.shard.count],
            "units_total": self.units_total,
            "moments_fields": moments_fields(),
            "run": self.run,
        })
    }
}

/// Writes a part line by line: the header when created, then [`PartWriter::unit`] for each
/// unit in unit order, then [`PartWriter::finish`] for the end line. Every byte written is
/// hashed for the end line.
#[derive(Debug)]
pub struct PartWriter<W: Write> {
    w: W,
    hash: Fnv,
    header: Header,
    written: u64,
}

fn invalid(msg: String) -> io::Error {
    io::Error::new(io::ErrorKind::InvalidInput, msg)
}

impl<W: Write> PartWriter<W> {
    /// Starts a part of `header` on `w` (writes the header line).
    pub fn new(w: W, header: &Header) -> io::Result<PartWriter<W>> {
        let mut pw = PartWriter {
            w,
            hash: Fnv::default(),
            header: header.clone(),
            written: 0,
        };
        pw.write_line(&header.line())?;
        Ok(pw)
    }

    fn line(&mut self, v: &Value) -> io::Result<()> {
        let mut bytes = serde_json::to_vec(v).map_err(io::Error::other)?;
        bytes.push(b'\n');
        self.write_line(&bytes)
    }

    fn write_line(&mut self, bytes: &[u8]) -> io::Result<()> {
        self.hash.bytes(bytes);
        self.w.write_all(bytes)
    }

    /// Writes the next unit, which must be the shard's next unit number (`unit` field).
    pub fn unit(&mut self, unit: &Value) -> io::Result<()> {
        let want = self.header.unit_number(self.written);
        let got = unit.get("unit").and_then(Value::as_u64);
        if self.written >= self.header.unit_count() || got != want {
            return Err(invalid(format!(
                "unit {got:?} written where shard {} expects unit {want:?}",
                self.header.shard
            )));
        }
        self.line(unit)?;
        self.written += 1;
        Ok(())
    }

    /// Writes the end line once every unit of the shard is written; returns the writer.
    pub fn finish(mut self) -> io::Result<W> {
        if self.written != self.header.unit_count() {
            return Err(invalid(format!(
                "{} of shard {}'s {} units written",
                self.written,
                self.header.shard,
                self.header.unit_count()
            )));
        }
        let end = json!({ "end": FORMAT, "units": self.written, "fnv": self.hash.hex() });
        let mut bytes = serde_json::to_vec(&end).map_err(io::Error::other)?;
        bytes.push(b'\n');
        self.w.write_all(&bytes)?;
        self.w.flush()?;
        Ok(self.w)
    }
}

/// Writes the part `header` at `path` atomically: `fill` writes the units (computing them
/// as it goes) into the [`PartWriter`]; the file appears only once the end line is written
/// and flushed to disk. The error is one line naming the file.
pub fn write_part<F>(path: &Path, header: &Header, fill: F) -> Result<(), String>
where
    F: FnOnce(&mut PartWriter<&mut io::BufWriter<std::fs::File>>) -> io::Result<()>,
{
    crate::output::write_atomic_with(path, |w| {
        let mut pw = PartWriter::new(w, header)?;
        fill(&mut pw)?;
        pw.finish().map(|_| ())
    })
    .map_err(|e| format!("--out: must be writable, got {} ({e})", path.display()))
}

/// How one line of a part read: whole (ending in a newline), or the end of the file, or a
/// last line without its newline, or longer than [`MAX_LINE_BYTES`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Line {
    Whole,
    Eof,
    Cut,
    TooLong,
}

/// Reads one line into `buf` (newline included), holding at most `MAX_LINE_BYTES + 1`.
fn read_line<R: BufRead>(r: &mut R, buf: &mut Vec<u8>) -> io::Result<Line> {
    buf.clear();
    let n = r
        .by_ref()
        .take(MAX_LINE_BYTES as u64 + 1)
        .read_until(b'\n', buf)?;
    Ok(if n == 0 {
        Line::Eof
    } else if buf.last() == Some(&b'\n') {
        Line::Whole
    } else if buf.len() > MAX_LINE_BYTES {
        Line::TooLong
    } else {
        Line::Cut
    })
}

/// What the start of a file that is not a readable header says of itself: its `format`
/// and `version`, read as far as the bytes go (a truncated line, or a part of another
/// format version that is one long line).
#[derive(Debug, Default)]
struct Probe {
    format: Option<String>,
    version: Option<u64>,
}

impl<'de> serde::de::DeserializeSeed<'de> for &mut Probe {
    type Value = ();
    fn deserialize<D: serde::Deserializer<'de>>(self, d: D) -> Result<(), D::Error> {
        d.deserialize_map(self)
    }
}

impl<'de> serde::de::Visitor<'de> for &mut Probe {
    type Value = ();
    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("a part's header object")
    }
    fn visit_map<A: serde::de::MapAccess<'de>>(self, mut map: A) -> Result<(), A::Error> {
        while let Some(key) = map.next_key::<std::borrow::Cow<'de, str>>()? {
            match key.as_ref() {
                "format" => self.format = map.next_value::<Option<String>>()?,
                "version" => self.version = map.next_value::<Option<u64>>()?,
                _ => {
                    map.next_value::<serde::de::IgnoredAny>()?;
                }
            }
        }
        Ok(())
    }
}

fn probe(bytes: &[u8]) -> Probe {
    let mut p = Probe::default();
    let mut d = serde_json::Deserializer::from_slice(bytes);
    // The fields seen before an error (a truncated line) are kept.
    let _ = serde::de::DeserializeSeed::deserialize(&mut p, &mut d);
    p
}

fn version_refusal(p: &str, version: u64) -> String {
    format!("{p}: part format version {version}, this mclab reads version {VERSION} only")
}

/// Reads one part line by line and checks it as it goes: the header when created, then
/// each unit's number against the shard's units in order ([`PartReader::next_unit`]),
/// then the end line: the unit count and the hash of everything before it.
#[derive(Debug)]
pub struct PartReader<R> {
    r: R,
    name: String,
    header: Header,
    hash: Fnv,
    read: u64,
    done: bool,
}

impl<R: BufRead> PartReader<R> {
    /// Reads and checks the header of the part `r` (`name` names it in messages): the
    /// format and version, the header keys, the order of the moments fields. Errors are
    /// one line naming the part.
    pub fn new(name: &str, mut r: R) -> Result<PartReader<R>, String> {
        let p = name;
        let mut buf = Vec::new();
        let line =
            read_line(&mut r, &mut buf).map_err(|e| format!("{p}: cannot read part: {e}"))?;
        if line == Line::Eof {
            return Err(format!("{p}: not a complete mclab part (an empty file)"));
        }
        let parsed: Result<Value, _> = serde_json::from_slice(&buf);
        let v = match parsed {
            Ok(v @ Value::Object(_)) if line == Line::Whole => v,
            other => {
                let pr = probe(&buf);
                return Err(match (pr.format.as_deref(), pr.version) {
                    (Some(FORMAT), Some(v)) if v != VERSION => version_refusal(p, v),
                    (Some(FORMAT), _) => {
                        let why = match (&other, line) {
                            (Err(e), _) => e.to_string(),
                            (_, Line::TooLong) => {
                                format!("its header line is longer than {MAX_LINE_BYTES} bytes")
                            }
                            _ => "its header line has no end".to_string(),
                        };
                        format!("{p}: not a complete mclab part (unreadable or truncated: {why})")
                    }
                    _ => match other {
                        Err(e) if !buf.starts_with(b"{\"format\"") => {
                            format!("{p}: not an mclab part (unreadable: {e})")
                        }
                        Err(e) => {
                            format!("{p}: not a complete mclab part (unreadable or truncated: {e})")
                        }
                        Ok(_) => format!("{p}: not an mclab part (no \"format\": \"{FORMAT}\")"),
                    },
                });
            }
        };
        let bad = |why: &str| format!("{p}: not an mclab part ({why})");
        if v.get("format").and_then(Value::as_str) != Some(FORMAT) {
            return Err(bad("no \"format\": \"mclab-part\""));
        }
        let version = v.get("version").and_then(Value::as_u64);
        if version != Some(VERSION) {
            return Err(match version {
                Some(x) => version_refusal(p, x),
                None => bad("no integer \"version\""),
            });
        }
        let text = |k: &str| {
            v.get(k)
                .and_then(Value::as_str)
                .map(str::to_string)
                .ok_or_else(|| bad(&format!("no \"{k}\"")))
        };
        let int = |k: &str| {
            v.get(k)
                .and_then(Value::as_u64)
                .ok_or_else(|| bad(&format!("no integer \"{k}\"")))
        };
        let shard = match v
            .get("shard")
            .and_then(Value::as_array)
            .map(|a| a.as_slice())
        {
            Some([i, n]) => match (i.as_u64(), n.as_u64()) {
                (Some(index), Some(count)) if index >= 1 && index <= count => {
                    Shard { index, count }
                }
                _ => return Err(bad("\"shard\" is not [i, n] with 1 <= i <= n")),
            },
            _ => return Err(bad("no \"shard\": [i, n]")),
        };
        let fields: Option<Vec<String>> =
            v.get("moments_fields").and_then(Value::as_array).map(|a| {
                a.iter()
                    .filter_map(|x| x.as_str().map(String::from))
                    .collect()
            });
        if fields != Some(moments_fields()) {
            return Err(format!(
                "{p}: its moments fields {fields:?} are not this mclab's {:?}",
                moments_fields()
            ));
        }
        let header = Header {
            kind: text("kind")?,
            identity: text("identity")?,
            name: text("name")?,
            seed: int("seed")?,
            shard,
            units_total: int("units_total")?,
            run: v.get("run").cloned().ok_or_else(|| bad("no \"run\""))?,
        };
        let mut hash = Fnv::default();
        hash.bytes(&buf);
        Ok(PartReader {
            r,
            name: name.to_string(),
            header,
            hash,
            read: 0,
            done: false,
        })
    }

    /// The part's header.
    pub fn header(&self) -> &Header {
        &self.header
    }

    /// Drops the header's `run` (the spec text): a merge keeps it from one part only.
    pub fn forget_run(&mut self) {
        self.header.run = Value::Null;
    }

    /// The name the part's messages start with (its path).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The reader, for [`super::set`] to release its file between lines.
    pub fn source(&mut self) -> &mut R {
        &mut self.r
    }

    /// How many units have been read.
    pub fn units_read(&self) -> u64 {
        self.read
    }

    /// The next unit, in unit order, checked to be the shard's next unit number; `None`
    /// once the end line is read and checked (the unit count is the shard's, the hash is
    /// that of the lines before it). A part cut short, holding more or other units than its
    /// shard's, or changed after it was written is an error (one line naming the part).
    pub fn next_unit(&mut self) -> Result<Option<Value>, String> {
        if self.done {
            return Ok(None);
        }
        let p = &self.name;
        let h = &self.header;
        let count = h.unit_count();
        let mut buf = Vec::new();
        let line =
            read_line(&mut self.r, &mut buf).map_err(|e| format!("{p}: cannot read part: {e}"))?;
        let truncated = || {
            format!(
                "{p}: not a complete mclab part (truncated: it ends after {} of shard {}'s {count} \
                 units, without its end line)",
                self.read, h.shard
            )
        };
        match line {
            Line::Eof | Line::Cut => return Err(truncated()),
            Line::TooLong => {
                return Err(format!(
                    "{p}: not an mclab part (a line after unit {} of {count} is longer than \
                     {MAX_LINE_BYTES} bytes)",
                    self.read
                ));
            }
            Line::Whole => {}
        }
        let v: Value = serde_json::from_slice(&buf).map_err(|e| {
            format!(
                "{p}: not an mclab part (line {} is not JSON: {e})",
                self.read + 2
            )
        })?;
        if let Some(end) = v.get("end") {
            let units = v.get("units").and_then(Value::as_u64);
            let fnv = v.get("fnv").and_then(Value::as_str);
            if end.as_str() == Some(FORMAT) && self.read != count {
                return Err(format!(
                    "{p}: units: must be shard {}'s {count} units of {}, got {} (a part that \
                     ends early)",
                    h.shard, h.units_total, self.read
                ));
            }
            if end.as_str() != Some(FORMAT) || units != Some(self.read) {
                return Err(format!(
                    "{p}: not an mclab part (its end line must be {{\"end\":\"{FORMAT}\",\"units\":{},…}}, \
                     got {})",
                    self.read,
                    cut(&v.to_string())
                ));
            }
            if fnv != Some(self.hash.hex().as_str()) {
                return Err(format!(
                    "{p}: fnv: must be the hash of the part's lines ({}), got {}: the part was \
                     changed after it was written",
                    self.hash.hex(),
                    fnv.unwrap_or("nothing")
                ));
            }
            let mut rest = Vec::new();
            if read_line(&mut self.r, &mut rest)
                .map_err(|e| format!("{p}: cannot read part: {e}"))?
                != Line::Eof
            {
                return Err(format!(
                    "{p}: not an mclab part (it goes on after its end line)"
                ));
            }
            self.done = true;
            return Ok(None);
        }
        if self.read >= count {
            return Err(format!(
                "{p}: units: must be shard {}'s {count} units of {} (u mod {} = {}), got more \
                 (a unit line after the last)",
                h.shard,
                h.units_total,
                h.shard.count,
                h.shard.index - 1
            ));
        }
        let want = h.unit_number(self.read);
        let got = v.get("unit").and_then(Value::as_u64);
        if got != want {
            return Err(format!(
                "{p}: unit: must be {} (shard {} holds the units u with u mod {} = {}, in \
                 order), got {}",
                want.map_or("?".to_string(), |w| w.to_string()),
                h.shard,
                h.shard.count,
                h.shard.index - 1,
                cut(&v
                    .get("unit")
                    .map_or("nothing".to_string(), Value::to_string))
            ));
        }
        self.hash.bytes(&buf);
        self.read += 1;
        Ok(Some(v))
    }
}

/// `text` cut to 80 characters for a message.
fn cut(text: &str) -> String {
    if text.len() > 80 {
        format!("{}…", &text[..text.floor_char_boundary(80)])
    } else {
        text.to_string()
    }
}

/// Checks, without reading the whole file, that the part at `file` ends with its end
/// line and that the line counts `units` units: a part cut short is refused before a merge
/// reads anything (its hash is checked when the merge reaches its end).
pub fn check_end<F: Read + Seek>(name: &str, file: &mut F, units: u64) -> Result<(), String> {
    let len = file
        .seek(SeekFrom::End(0))
        .map_err(|e| format!("{name}: cannot read part: {e}"))?;
    let tail_len = len.min(256);
    let mut tail = vec![0u8; tail_len as usize];
    file.seek(SeekFrom::Start(len - tail_len))
        .and_then(|_| file.read_exact(&mut tail))
        .and_then(|_| file.seek(SeekFrom::Start(0)))
        .map_err(|e| format!("{name}: cannot read part: {e}"))?;
    let body = tail.strip_suffix(b"\n");
    let last = body.map(|b| b.rsplit(|&c| c == b'\n').next().unwrap_or(b));
    let end: Option<Value> = last.and_then(|l| serde_json::from_slice(l).ok());
    match end {
        Some(v) if v.get("end").and_then(Value::as_str) == Some(FORMAT) => {
            match v.get("units").and_then(Value::as_u64) {
                Some(k) if k == units => Ok(()),
                k => Err(format!(
                    "{name}: units: must be {units} (its shard's units), got {} in its end line",
                    k.map_or("nothing".to_string(), |k| k.to_string())
                )),
            }
        }
        _ => Err(format!(
            "{name}: not a complete mclab part (truncated: no end line; {len} bytes)"
        )),
    }
}

/// What is already at a shard's part path (the resume of a sharded run).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Existing {
    /// Nothing: the shard is computed.
    Missing,
    /// This shard of this run, complete and intact: the shard is skipped.
    Complete,
    /// This shard's part, not complete or not intact (why): an empty file, or one that
    /// starts as this shard's part does and is cut short or altered — what a copy or a
    /// filesystem interrupted mid-write leaves. The shard is computed again and replaces it.
    Incomplete(String),
}

/// What the file at `path` is for the part `header` would write there: missing, this
/// shard's complete part, or this shard's part left incomplete ([`Existing`]). Anything
/// else there — another run's part, a part of another format version, a file that is
/// not a part — is an error, never overwritten: one line naming the file.
pub fn existing_part(path: &Path, header: &Header) -> Result<Existing, String> {
    let p = path.display().to_string();
    let meta = match std::fs::metadata(path) {
        Ok(m) => m,
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(Existing::Missing),
        Err(e) => return Err(format!("{p}: cannot read part: {e}")),
    };
    if !meta.is_file() {
        return Err(format!(
            "--out: {p} exists and is not a file; remove it or choose another --out"
        ));
    }
    let other_run = |h: &Header| {
        format!(
            "--out: {p} exists and is shard {} of another run ({} {}); remove it or choose \
             another --out",
            h.shard, h.name, h.identity
        )
    };
    let same = |h: &Header| {
        h.identity == header.identity && h.shard == header.shard && h.seed == header.seed
    };
    let why = match verify_part(path) {
        Ok(h) if same(&h) => return Ok(Existing::Complete),
        Ok(h) => return Err(other_run(&h)),
        Err(e) => e,
    };
    // Incomplete: is it this shard's? Its header line says so, or its bytes are the start
    // of this shard's header line (an empty file included).
    let file = std::fs::File::open(path).map_err(|e| format!("{p}: cannot read part: {e}"))?;
    let mut r = io::BufReader::new(file);
    if let Ok(pr) = PartReader::new(&p, &mut r) {
        return if same(pr.header()) {
            Ok(Existing::Incomplete(why))
        } else {
            Err(other_run(pr.header()))
        };
    }
    let line = header.line();
    let mut start = Vec::new();
    let file = std::fs::File::open(path).map_err(|e| format!("{p}: cannot read part: {e}"))?;
    file.take(line.len() as u64)
        .read_to_end(&mut start)
        .map_err(|e| format!("{p}: cannot read part: {e}"))?;
    if meta.len() <= line.len() as u64 && line.starts_with(&start) {
        Ok(Existing::Incomplete(why))
    } else {
        Err(format!(
            "{why}; it is not this shard's part: remove it to compute shard {}",
            header.shard
        ))
    }
}

/// Reads a whole part and checks every line ([`PartReader`]), holding one line at a time:
/// its header if the part is complete and intact.
pub fn verify_part(path: &Path) -> Result<Header, String> {
    let p = path.display().to_string();
    let file = std::fs::File::open(path).map_err(|e| format!("{p}: cannot read part: {e}"))?;
    let mut r = PartReader::new(&p, io::BufReader::with_capacity(1 << 16, file))?;
    while r.next_unit()?.is_some() {}
    Ok(r.header().clone())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every field of a Moments survives the part encoding to the bit (including `-0.0`,
    /// a subnormal and the double-word mean's low part); would catch a decimal encoding.
    #[test]
    fn moments_round_trip_to_the_bit() {
        let mut m = Moments::from_slice(&[0.1, 1e-310, 1e8 + 0.3, -0.0, 7.0 / 3.0]);
        m.merge(&Moments::from_slice(&[1e60, 1.0]));
        let back = moments_from_json(&moments_to_json(&m)).unwrap();
        assert_eq!(format!("{back:?}"), format!("{m:?}"));
        assert_eq!(back, m);
        let text = serde_json::to_string(&moments_to_json(&m)).unwrap();
        let v: Value = serde_json::from_str(&text).unwrap();
        assert_eq!(moments_from_json(&v).unwrap(), m);
        assert_eq!(moments_from_json(&json!([1, 2])), None);
        assert_eq!(moments_fields().len(), 8);
    }

    fn header(i: u64, n: u64, total: u64) -> Header {
        Header {
            kind: "run".into(),
            identity: "0123456789abcdef".into(),
            name: "x".into(),
            seed: 1,
            shard: Shard { index: i, count: n },
            units_total: total,
            run: json!({ "spec": "name = \"x\"\n", "size": "default" }),
        }
    }

    /// Shard 2/3 of 8 units (units 1, 4, 7) as a writer writes it.
    fn small_part() -> (Header, Vec<Value>, Vec<u8>) {
        let h = header(2, 3, 8);
        let units: Vec<Value> = [1u64, 4, 7]
            .iter()
            .map(|&u| json!({ "unit": u, "moments": moments_to_json(&Moments::from_slice(&[u as f64, 0.5])) }))
            .collect();
        let mut w = PartWriter::new(Vec::new(), &h).unwrap();
        for u in &units {
            w.unit(u).unwrap();
        }
        (h, units, w.finish().unwrap())
    }

    fn read_all(bytes: &[u8]) -> Result<(Header, Vec<Value>), String> {
        let mut r = PartReader::new("p", bytes)?;
        let mut out = Vec::new();
        while let Some(u) = r.next_unit()? {
            out.push(u);
        }
        Ok((r.header().clone(), out))
    }

    /// What a writer writes reads back unit by unit, and the end line checks out.
    #[test]
    fn a_part_reads_back_as_written() {
        let (h, units, bytes) = small_part();
        assert_eq!(bytes.iter().filter(|&&b| b == b'\n').count(), 5);
        let (h2, units2) = read_all(&bytes).unwrap();
        assert_eq!((h2, units2), (h, units));
        let mut w = PartWriter::new(Vec::new(), &header(2, 3, 8)).unwrap();
        assert!(
            w.unit(&json!({ "unit": 2 })).is_err(),
            "unit 2 is not shard 2/3's"
        );
        assert!(w.finish().is_err(), "no units written");
    }

    /// Every prefix of a part (a copy cut at any byte) is refused with one line, and so is
    /// any single byte changed in a unit's moments (the end line's hash): never read as a
    /// complete part.
    #[test]
    fn cut_or_altered_parts_are_refused_with_one_line() {
        let (_, _, bytes) = small_part();
        for len in 0..bytes.len() {
            let e = read_all(&bytes[..len]).unwrap_err();
            assert!(!e.contains('\n'), "{len}: {e}");
            assert!(
                e.contains("not a complete mclab part") || e.contains("not an mclab part"),
                "{len}: {e}"
            );
        }
        let text = String::from_utf8(bytes.clone()).unwrap();
        let at = text.find("3ff0000000000000").unwrap();
        let mut altered = bytes.clone();
        altered[at + 3] = b'1';
        let e = read_all(&altered).unwrap_err();
        assert!(
            e.contains("fnv: must be the hash of the part's lines"),
            "{e}"
        );
        let mut longer = bytes.clone();
        longer.extend_from_slice(b"{\"unit\":10}\n");
        assert!(
            read_all(&longer)
                .unwrap_err()
                .contains("goes on after its end line")
        );
        let mut c = io::Cursor::new(&bytes[..bytes.len() - 3]);
        assert!(
            check_end("p", &mut c, 3)
                .unwrap_err()
                .contains("no end line")
        );
        let mut c = io::Cursor::new(&bytes);
        check_end("p", &mut c, 3).unwrap();
        assert!(
            check_end("p", &mut c, 4)
                .unwrap_err()
                .contains("units: must be 4")
        );
    }

    /// A part holding more units, or other units, than its shard's is refused naming the
    /// unit; a part of another format version (one JSON object on one line, version 1, or
    /// a header of version 3) is refused naming both versions.
    #[test]
    fn foreign_units_and_versions_are_refused() {
        let (_, _, bytes) = small_part();
        let text = String::from_utf8(bytes).unwrap();
        let other = text.replacen("{\"unit\":4", "{\"unit\":5", 1);
        let e = read_all(other.as_bytes()).unwrap_err();
        assert!(
            e.starts_with("p: unit: must be 4 (shard 2/3 holds the units u with u mod 3 = 1"),
            "{e}"
        );
        let lines: Vec<&str> = text.lines().collect();
        let more = format!(
            "{}\n{}\n{}\n{}\n{}\n{}\n",
            lines[0], lines[1], lines[2], lines[3], "{\"unit\":10}", lines[4]
        );
        let e = read_all(more.as_bytes()).unwrap_err();
        assert!(e.contains("got more (a unit line after the last)"), "{e}");
        let v1 =
            "{\"format\":\"mclab-part\",\"version\":1,\"kind\":\"run\",\"units\":[{\"unit\":0}]}";
        assert_eq!(
            read_all(v1.as_bytes()).unwrap_err(),
            "p: part format version 1, this mclab reads version 2 only"
        );
        assert_eq!(
            read_all(&v1.as_bytes()[..40]).unwrap_err(),
            "p: part format version 1, this mclab reads version 2 only"
        );
        let v3 = text.replacen("\"version\":2", "\"version\":3", 1);
        assert_eq!(
            read_all(v3.as_bytes()).unwrap_err(),
            "p: part format version 3, this mclab reads version 2 only"
        );
        assert_eq!(
            read_all(b"").unwrap_err(),
            "p: not a complete mclab part (an empty file)"
        );
    }
}
