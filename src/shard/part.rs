//! The part file: one shard's units of one run, versioned and self-describing, with every
//! `f64` of every [`Moments`] kept to the bit.
//!
//! A part is one JSON object (`docs/distributed.md` documents every key):
//!
//! ```text
//! { "format": "mclab-part", "version": 1, "kind": "run" | "render",
//!   "identity": "<16 hex digits>", "name": "<spec name or scene path>", "seed": S,
//!   "shard": [i, n], "units_total": U, "moments_fields": ["n", "mean", …],
//!   "run": { …what the merge needs to rebuild the run… },
//!   "units": [ { "unit": u, …, "moments": [n, "3ff0000000000000", …] }, … ] }
//! ```
//!
//! `identity` is a 64-bit FNV-1a hash of the canonical description of the run (the parsed
//! spec or scene with its overrides, the size, integrator, spp and seed, and the part
//! format version), so two parts merge only if they are of the same run. Moments are
//! arrays in the order `moments_fields` lists: counts as JSON integers, every `f64` as
//! the 16 hex digits of its IEEE-754 bits (`f64::to_bits`), which round-trips exactly,
//! `-0.0` and subnormals included. Parts are written atomically
//! ([`crate::output::write_atomic`]): a part file that exists is complete.

use super::Shard;
use crate::ParamError;
use crate::stats::moments::Moments;
use serde_json::{Map, Value, json};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The `format` key of every part.
pub const FORMAT: &str = "mclab-part";

/// The part format version this build writes and reads.
pub const VERSION: u64 = 1;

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

impl std::fmt::Write for Fnv {
    fn write_str(&mut self, s: &str) -> std::fmt::Result {
        self.bytes(s.as_bytes());
        Ok(())
    }
}

/// The hash of `what`'s `Debug` form (streamed; never built as one string).
pub fn debug_hash(what: &dyn std::fmt::Debug) -> String {
    let mut h = Fnv::default();
    let _ = write!(h, "{what:?}");
    h.hex()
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

/// A part read from a file.
#[derive(Debug, Clone)]
pub struct Part {
    /// Where it was read from.
    pub path: PathBuf,
    /// Its header.
    pub header: Header,
    /// Its units, in unit order; each an object with at least `unit`.
    pub units: Vec<Value>,
}

/// Writes a part atomically; the error is one line naming the file.
pub fn write_part(path: &Path, header: &Header, units: Vec<Value>) -> Result<(), String> {
    let v = json!({
        "format": FORMAT,
        "version": VERSION,
        "kind": header.kind,
        "identity": header.identity,
        "name": header.name,
        "seed": header.seed,
        "shard": [header.shard.index, header.shard.count],
        "units_total": header.units_total,
        "moments_fields": moments_fields(),
        "run": header.run,
        "units": units,
    });
    let bytes = serde_json::to_vec(&v).map_err(|e| format!("{}: {e}", path.display()))?;
    crate::output::write_atomic(path, &bytes)
        .map_err(|e| format!("--out: must be writable, got {} ({e})", path.display()))
}

/// Reads and checks one part: format, version, header keys, the field order of its
/// moments, and that it holds exactly shard `i/n`'s units in order. The error is one
/// line naming the file.
pub fn read_part(path: &Path) -> Result<Part, String> {
    let bytes =
        std::fs::read(path).map_err(|e| format!("{}: cannot read part: {e}", path.display()))?;
    parse_part(path, &bytes)
}

/// [`read_part`] of bytes already read (`path` names them in messages and in the part).
pub fn parse_part(path: &Path, bytes: &[u8]) -> Result<Part, String> {
    let p = path.display();
    let v: Value = serde_json::from_slice(bytes)
        .map_err(|e| format!("{p}: not a complete mclab part (unreadable or truncated: {e})"))?;
    let bad = |why: &str| format!("{p}: not an mclab part ({why})");
    if v.get("format").and_then(Value::as_str) != Some(FORMAT) {
        return Err(bad("no \"format\": \"mclab-part\""));
    }
    let version = v.get("version").and_then(Value::as_u64);
    if version != Some(VERSION) {
        return Err(format!(
            "{p}: part format version {}, this mclab reads version {VERSION} only",
            version.map_or("?".to_string(), |x| x.to_string())
        ));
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
            (Some(index), Some(count)) if index >= 1 && index <= count => Shard { index, count },
            _ => return Err(bad("\"shard\" is not [i, n] with 1 <= i <= n")),
        },
        _ => return Err(bad("no \"shard\": [i, n]")),
    };
    let fields: Option<Vec<String>> = v.get("moments_fields").and_then(Value::as_array).map(|a| {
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
    let Some(Value::Array(units)) = v.get("units").cloned() else {
        return Err(bad("no \"units\" array"));
    };
    // Compared lazily: `units_total` is untrusted, and a part claiming 2⁶⁴ units must be
    // refused, not allocated.
    let expected = shard.unit_count(header.units_total);
    let in_order = units.len() as u64 == expected
        && units
            .iter()
            .zip(shard.units(header.units_total))
            .all(|(u, e)| u.get("unit").and_then(Value::as_u64) == Some(e));
    if !in_order {
        return Err(format!(
            "{p}: holds {} units that are not shard {shard}'s {expected} units of {} in order",
            units.len(),
            header.units_total
        ));
    }
    Ok(Part {
        path: path.to_path_buf(),
        header,
        units,
    })
}

/// Reads `paths` and checks that they are one complete set: the same kind, seed, run and
/// shard count, every shard `1..=n` exactly once. Returns the parts sorted by shard index.
/// Refusals are one line: `part 3/4 missing`, `shard 2/4 given twice (A, B)`, `B: seed 8,
/// but A has seed 7`, `B: another spec than A …`.
pub fn read_set(paths: &[PathBuf]) -> Result<Vec<Part>, String> {
    if paths.is_empty() {
        return Err("PARTS: must name at least one part file, got none".to_string());
    }
    let mut parts = Vec::with_capacity(paths.len());
    for p in paths {
        parts.push(read_part(p)?);
    }
    let first = parts[0].header.clone();
    let p0 = parts[0].path.display().to_string();
    for part in &parts[1..] {
        let h = &part.header;
        let p = part.path.display();
        if h.kind != first.kind {
            return Err(format!(
                "{p}: a {} part, but {p0} is a {} part",
                h.kind, first.kind
            ));
        }
        if h.seed != first.seed {
            return Err(format!(
                "{p}: seed {}, but {p0} has seed {}: parts of different runs",
                h.seed, first.seed
            ));
        }
        if h.identity != first.identity || h.units_total != first.units_total {
            let what = if h.kind == "run" { "spec" } else { "scene" };
            return Err(format!(
                "{p}: another {what} than {p0} ({} {} vs {} {}): parts of different runs",
                h.name, h.identity, first.name, first.identity
            ));
        }
        if h.run != first.run {
            return Err(format!(
                "{p}: its run header (spec text, size, scene outputs) differs from {p0}'s: \
                 parts of different runs, or a part edited by hand"
            ));
        }
        if h.shard.count != first.shard.count {
            return Err(format!(
                "{p}: shard {}, but {p0} is shard {}: parts of different shard counts",
                h.shard, first.shard
            ));
        }
    }
    parts.sort_by_key(|p| p.header.shard.index);
    for w in parts.windows(2) {
        if w[0].header.shard.index == w[1].header.shard.index {
            return Err(format!(
                "shard {} given twice ({}, {})",
                w[0].header.shard,
                w[0].path.display(),
                w[1].path.display()
            ));
        }
    }
    let n = first.shard.count;
    let missing: Vec<String> = (1..=n)
        .filter(|i| !parts.iter().any(|p| p.header.shard.index == *i))
        .map(|i| format!("{i}/{n}"))
        .collect();
    match missing.len() {
        0 => Ok(parts),
        1 => Err(format!("part {} missing", missing[0])),
        k if k <= 8 => Err(format!("parts {} missing", missing.join(", "))),
        k => Err(format!(
            "{k} of {n} parts missing ({}, …)",
            missing[..8].join(", ")
        )),
    }
}

/// The units of a checked, complete set sorted by shard index, in unit order (part `i`
/// holds the units `u ≡ i − 1 mod n`).
pub fn units_in_order<'a>(parts: &[&'a Part]) -> Vec<&'a Value> {
    let total: usize = parts.iter().map(|p| p.units.len()).sum();
    let n = parts.len();
    let mut out = Vec::with_capacity(total);
    for u in 0..total {
        out.push(&parts[u % n].units[u / n]);
    }
    out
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

    #[test]
    fn units_interleave_back_into_order() {
        let mk = |i: u64, n: u64, total: u64| Part {
            path: PathBuf::from(format!("p{i}")),
            header: Header {
                kind: "run".into(),
                identity: "x".into(),
                name: "x".into(),
                seed: 1,
                shard: Shard { index: i, count: n },
                units_total: total,
                run: Value::Null,
            },
            units: Shard { index: i, count: n }
                .units(total)
                .map(|u| json!({ "unit": u }))
                .collect(),
        };
        let parts: Vec<Part> = (1..=3).map(|i| mk(i, 3, 8)).collect();
        let refs: Vec<&Part> = parts.iter().collect();
        let us: Vec<u64> = units_in_order(&refs)
            .iter()
            .map(|u| u["unit"].as_u64().unwrap())
            .collect();
        assert_eq!(us, (0..8).collect::<Vec<_>>());
    }
}
