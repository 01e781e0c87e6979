//! A sampler behind a pipe (`mclab warp-test --external CMD`): the external sampler
//! protocol (ARCHITECTURE.md, contract), the parser of the child's answers, and the
//! chi-square family run on it.
//!
//! # Protocol
//! `sample D N` then `N` lines of `D` numbers in `[0, 1)` → `N` lines, each the sample's
//! coordinates then its pdf; `pdf N` then `N` lines of coordinates → `N` lines of one density
//! each. `N ≤` [`MAX_REQUEST`]. mclab writes numbers so that they round-trip (Rust's
//! shortest round-trip form, `{:?}`: `0.25`, `1e-7`), and reads any decimal float the
//! child prints (`nan` and `inf` parse, and fail the test as a built-in warp's would).
//!
//! # Expected counts over a pipe
//! The chi-square runner integrates the pdf over every cell by adaptive cubature, one point
//! at a time. Over a pipe that is one round trip per point, so the cubature runs in rounds
//! against a table of the child's densities: a round runs the whole cubature, looking every
//! point up in the table and recording the points it lacks (taken as 0 for the round); the
//! child then answers them all in batched `pdf` requests, and the next round begins. The
//! adaptive algorithm is deterministic given the densities, so once a round finds every
//! point in the table it has computed exactly what the in-process cubature computes on the
//! child's pdf — typically after a few rounds.

use super::child::{ChildError, ChildProcess};
use super::domain::{Domain, Precision};
use super::float_text::push_debug;
use super::sampler::Sampler;
use super::user_sampler::{SamplerCheck, check_sampler};
use super::warp_test::expected_probabilities;
use crate::stats::chart::Chi2Chart;
use glam::{DVec2, DVec3};
use std::collections::{BTreeMap, HashMap};
use std::sync::{Mutex, RwLock};
use std::time::Duration;

/// The most points in one request (contract).
pub const MAX_REQUEST: usize = 65_536;

/// The default `--timeout` per request, seconds.
pub const DEFAULT_TIMEOUT: f64 = 60.0;

/// The most cubature rounds before giving up (a pdf the cubature keeps refining).
pub const MAX_ROUNDS: usize = 64;

/// The most pdf points the cubature may ask the child for.
pub const MAX_PDF_POINTS: usize = 50_000_000;

/// Why an external sampler could not be tested (exit 2): a problem with the child, never a
/// verdict on its samples.
#[derive(Debug, Clone, PartialEq)]
pub struct ExternalError {
    /// What went wrong.
    pub problem: ExternalProblem,
    /// The child's last line of stderr (empty if none).
    pub stderr: String,
}

/// What went wrong with the child.
#[derive(Debug, Clone, PartialEq)]
pub enum ExternalProblem {
    /// Starting it, its exit, a timeout, an overlong line.
    Child(ChildError),
    /// An answer line with the wrong number of fields.
    WrongFields {
        /// The request (`sample` or `pdf`).
        request: &'static str,
        /// Line of the answer (1-based).
        line: usize,
        /// Fields expected.
        expected: usize,
        /// Fields given.
        got: usize,
    },
    /// A field that is not a number.
    NotANumber {
        /// The request.
        request: &'static str,
        /// Line of the answer (1-based).
        line: usize,
        /// The field, shortened.
        text: String,
    },
    /// The cubature did not settle within [`MAX_ROUNDS`] rounds or [`MAX_PDF_POINTS`].
    Cubature {
        /// Points asked for.
        points: usize,
    },
}

impl std::fmt::Display for ExternalError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match &self.problem {
            ExternalProblem::Child(e) => write!(f, "--external: {e}")?,
            ExternalProblem::WrongFields {
                request,
                line,
                expected,
                got,
            } => write!(
                f,
                "--external: answer line {line} to a {request} request has {got} fields, expected {expected}"
            )?,
            ExternalProblem::NotANumber {
                request,
                line,
                text,
            } => write!(
                f,
                "--external: answer line {line} to a {request} request has '{text}', not a number"
            )?,
            ExternalProblem::Cubature { points } => write!(
                f,
                "--external: the pdf's cubature did not settle after {points} points"
            )?,
        }
        if self.stderr.is_empty() {
            write!(f, " (the child wrote nothing to stderr)")
        } else {
            write!(f, " (child's last stderr line: {})", shorten(&self.stderr))
        }
    }
}

impl std::error::Error for ExternalError {}

fn shorten(s: &str) -> String {
    let t: String = s.chars().filter(|c| !c.is_control()).take(120).collect();
    if s.chars().count() > 120 {
        format!("{t}…")
    } else {
        t
    }
}

/// Parses an answer of `expected` lines of `fields` numbers each (whitespace-separated).
/// Numbers are whatever Rust's `f64` parser reads (`nan`, `inf` included: they are the
/// test's to fail, not the parser's).
pub fn parse_answer(
    lines: &[String],
    fields: usize,
    request: &'static str,
) -> Result<Vec<f64>, ExternalProblem> {
    let mut out = Vec::with_capacity(lines.len() * fields);
    for (i, line) in lines.iter().enumerate() {
        let mut n = 0;
        for tok in fields_of(line) {
            n += 1;
            if n > fields {
                continue;
            }
            match tok.parse::<f64>() {
                Ok(v) => out.push(v),
                Err(_) => {
                    return Err(ExternalProblem::NotANumber {
                        request,
                        line: i + 1,
                        text: shorten(tok),
                    });
                }
            }
        }
        if n != fields {
            return Err(ExternalProblem::WrongFields {
                request,
                line: i + 1,
                expected: fields,
                got: n,
            });
        }
    }
    Ok(out)
}

/// The whitespace-separated fields of `line`, as `str::split_whitespace` cuts them. An ASCII
/// line (what children print) is cut on its bytes: the ASCII characters of Unicode's
/// `White_Space` are 9–13 and 32, so the fields are the same, without decoding characters.
fn fields_of(line: &str) -> impl Iterator<Item = &str> {
    let ascii = line.is_ascii();
    let bytes = ascii.then_some(line.as_bytes());
    let mut at = 0;
    let mut unicode = (!ascii).then(|| line.split_whitespace());
    std::iter::from_fn(move || {
        if let Some(words) = unicode.as_mut() {
            return words.next();
        }
        let b = bytes?;
        let space = |c: u8| matches!(c, 9..=13 | 32);
        while at < b.len() && space(b[at]) {
            at += 1;
        }
        if at == b.len() {
            return None;
        }
        let start = at;
        while at < b.len() && !space(b[at]) {
            at += 1;
        }
        // Byte offsets of an ASCII string are character boundaries.
        Some(&line[start..at])
    })
}

/// Bits of a point, the key of the density table.
fn key(x: DVec3) -> [u64; 3] {
    [x.x.to_bits(), x.y.to_bits(), x.z.to_bits()]
}

/// A sampler behind a pipe presented as a [`Sampler`]. Requests are serialised through one
/// child; the first protocol error is kept (later calls return NaN samples) and reported by
/// [`ExternalSampler::error`].
pub struct ExternalSampler {
    name: String,
    domain: Domain,
    precision: Precision,
    child: Mutex<ChildProcess>,
    table: RwLock<HashMap<[u64; 3], f64>>,
    missing: Mutex<Vec<DVec3>>,
    error: Mutex<Option<ExternalError>>,
}

impl ExternalSampler {
    /// Starts `sh -c cmd` as a sampler on `domain`.
    pub fn spawn(
        cmd: &str,
        domain: Domain,
        precision: Precision,
        timeout: Duration,
    ) -> Result<ExternalSampler, ExternalError> {
        let child = ChildProcess::spawn(cmd, timeout).map_err(|e| ExternalError {
            problem: ExternalProblem::Child(e),
            stderr: String::new(),
        })?;
        let s = ExternalSampler {
            name: cmd.to_string(),
            domain,
            precision,
            child: Mutex::new(child),
            table: RwLock::new(HashMap::new()),
            missing: Mutex::new(Vec::new()),
            error: Mutex::new(None),
        };
        if let Domain::Discrete { n } = s.domain {
            let ks: Vec<DVec3> = (0..n).map(|k| DVec3::new(k as f64, 0.0, 0.0)).collect();
            s.fill_table(&ks)?;
        }
        Ok(s)
    }

    /// The first error talking to the child, if any.
    pub fn error(&self) -> Option<ExternalError> {
        self.error.lock().unwrap_or_else(|e| e.into_inner()).clone()
    }

    fn fail(&self, problem: ExternalProblem, child: &ChildProcess) -> ExternalError {
        let e = ExternalError {
            problem,
            stderr: child.last_stderr(),
        };
        let mut slot = self.error.lock().unwrap_or_else(|e| e.into_inner());
        if slot.is_none() {
            *slot = Some(e.clone());
        }
        e
    }

    /// One request: writes it, reads `n` lines of `fields` numbers.
    fn exchange(
        &self,
        payload: Vec<u8>,
        n: usize,
        fields: usize,
        request: &'static str,
    ) -> Result<Vec<f64>, ExternalError> {
        if let Some(e) = self.error() {
            return Err(e);
        }
        let mut child = self.child.lock().unwrap_or_else(|e| e.into_inner());
        let lines = match child.request(payload, n) {
            Ok(l) => l,
            Err(e) => return Err(self.fail(ExternalProblem::Child(e), &child)),
        };
        parse_answer(&lines, fields, request).map_err(|p| self.fail(p, &child))
    }

    /// Asks the child for the densities at `points` and stores them.
    fn fill_table(&self, points: &[DVec3]) -> Result<(), ExternalError> {
        let d = self.domain.coords();
        for chunk in points.chunks(MAX_REQUEST) {
            let mut payload = format!("pdf {}\n", chunk.len()).into_bytes();
            for x in chunk {
                write_coords(&mut payload, *x, d);
            }
            let values = self.exchange(payload, chunk.len(), 1, "pdf")?;
            let mut table = self.table.write().unwrap_or_else(|e| e.into_inner());
            for (x, v) in chunk.iter().zip(values) {
                table.insert(key(*x), v);
            }
        }
        Ok(())
    }

    /// Runs the cubature of the fine cells in rounds until every density it needs is in the
    /// table (module docs).
    pub fn tabulate(&self, samples: u64) -> Result<(), ExternalError> {
        let chart = self.chart();
        if matches!(chart, Chi2Chart::Discrete { .. }) {
            return Ok(());
        }
        let layouts = chart.layouts(samples);
        let mut asked = 0usize;
        for _ in 0..MAX_ROUNDS {
            expected_probabilities(self, &chart, &layouts[0].1);
            let mut missing =
                std::mem::take(&mut *self.missing.lock().unwrap_or_else(|e| e.into_inner()));
            if missing.is_empty() {
                return Ok(());
            }
            missing.sort_by_key(|a| key(*a));
            missing.dedup_by(|a, b| key(*a) == key(*b));
            asked += missing.len();
            if asked > MAX_PDF_POINTS {
                break;
            }
            self.fill_table(&missing)?;
        }
        let child = self.child.lock().unwrap_or_else(|e| e.into_inner());
        Err(self.fail(ExternalProblem::Cubature { points: asked }, &child))
    }

    /// Closes the child's stdin and waits for it to close its stdout; lines it prints after
    /// its last answer are an error.
    pub fn finish(&self) -> Result<(), ExternalError> {
        if let Some(e) = self.error() {
            return Err(e);
        }
        let mut child = self.child.lock().unwrap_or_else(|e| e.into_inner());
        match child.finish() {
            Ok(extra) if extra.is_empty() => Ok(()),
            Ok(extra) => Err(self.fail(
                ExternalProblem::Child(ChildError::ExtraLine(extra[0].clone())),
                &child,
            )),
            Err(e) => Err(self.fail(ExternalProblem::Child(e), &child)),
        }
    }
}

/// Appends `x`'s first `d` coordinates as one line (round-trip formatting, the bytes of
/// `{:?}`: [`push_debug`]).
fn write_coords(out: &mut Vec<u8>, x: DVec3, d: usize) {
    let c = [x.x, x.y, x.z];
    for (i, v) in c[..d].iter().enumerate() {
        if i > 0 {
            out.push(b' ');
        }
        push_debug(out, *v);
    }
    out.push(b'\n');
}

impl Sampler for ExternalSampler {
    fn name(&self) -> &str {
        &self.name
    }
    fn u_dims(&self) -> usize {
        self.domain.u_dims()
    }
    fn sample_batch(&self, u: &[DVec2], points: &mut [DVec3], pdfs: &mut [f64]) {
        let dims = self.domain.u_dims();
        let coords = self.domain.coords();
        let mut done = 0;
        for chunk in u.chunks(MAX_REQUEST) {
            let mut payload = format!("sample {dims} {}\n", chunk.len()).into_bytes();
            for u in chunk {
                push_debug(&mut payload, u.x);
                if dims == 2 {
                    payload.push(b' ');
                    push_debug(&mut payload, u.y);
                }
                payload.push(b'\n');
            }
            let values = self.exchange(payload, chunk.len(), coords + 1, "sample");
            for i in 0..chunk.len() {
                let (x, p) = match &values {
                    Ok(v) => {
                        let r = &v[i * (coords + 1)..(i + 1) * (coords + 1)];
                        let mut c = [0.0; 3];
                        c[..coords].copy_from_slice(&r[..coords]);
                        (DVec3::from_array(c), r[coords])
                    }
                    Err(_) => (DVec3::NAN, f64::NAN),
                };
                points[done + i] = self.domain.snap(x, self.precision).unwrap_or(x);
                pdfs[done + i] = p;
            }
            done += chunk.len();
        }
    }
    fn pdf(&self, x: DVec3) -> f64 {
        if let Some(v) = self
            .table
            .read()
            .unwrap_or_else(|e| e.into_inner())
            .get(&key(x))
        {
            return *v;
        }
        self.missing
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .push(x);
        0.0
    }
    fn chart(&self) -> Chi2Chart {
        self.domain.chart(&|x| self.pdf(x))
    }
    fn outside_support(&self, x: DVec3) -> bool {
        self.domain.snap(x, self.precision).is_none()
    }
}

/// Options of [`external_warp_test`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExternalOptions {
    /// Samples.
    pub samples: u64,
    /// Seed.
    pub seed: u64,
    /// Per-request timeout.
    pub timeout: Duration,
    /// Precision of the support test.
    pub precision: Precision,
}

/// Runs the chi-square family on the sampler `sh -c cmd` on `domain` (`params` are the
/// `--param` pairs the report carries, with `domain` added): the verdict, or the error that
/// prevented one. The child is killed and reaped before this returns.
pub fn external_warp_test(
    cmd: &str,
    domain: Domain,
    mut params: BTreeMap<String, String>,
    options: ExternalOptions,
) -> Result<SamplerCheck, ExternalError> {
    let s = ExternalSampler::spawn(cmd, domain, options.precision, options.timeout)?;
    s.tabulate(options.samples)?;
    let mut check = check_sampler(&s, options.samples, options.seed);
    if let Some(e) = s.error() {
        return Err(e);
    }
    s.finish()?;
    params.insert("domain".to_string(), s.domain.name().to_string());
    check.report.params = params;
    Ok(check)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `fields_of` cuts lines as `split_whitespace` does: every ASCII whitespace character
    /// (vertical tab and form feed included), runs of them, leading and trailing ones, and
    /// lines with non-ASCII whitespace (no-break space, em space). `split_ascii_whitespace`,
    /// which keeps the vertical tab inside a field, is told apart.
    #[test]
    fn fields_are_those_of_split_whitespace() {
        let lines = [
            "0.25 0.5",
            "  1e-7\t-3.5\r",
            "1\u{0b}2\u{0c}3\n",
            "",
            " \t ",
            "nan inf -inf",
            "0.1\u{a0}0.2 0.3",
            "\u{2003}4 5\u{2003}",
            "x\u{85}y",
        ];
        for line in lines {
            let got: Vec<&str> = fields_of(line).collect();
            let want: Vec<&str> = line.split_whitespace().collect();
            assert_eq!(got, want, "{line:?}");
        }
        let vt = "1\u{0b}2";
        let ascii: Vec<&str> = vt.split_ascii_whitespace().collect();
        assert_ne!(fields_of(vt).collect::<Vec<_>>(), ascii);
    }
}
