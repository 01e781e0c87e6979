//! `check-samples`: a dump of samples and their claimed pdf values tested by what the pairs
//! alone determine, with the domain taken as the sampler's support.
//!
//! # The statistic
//! Let the samples `Xᵢ` be i.i.d. from the sampler's true density `q` and `p(Xᵢ)` the pdf it
//! reported. For a cell `A` of the domain's chart let `Yᵢ,A = 1_A(Xᵢ)/p(Xᵢ)`. If `p = q` and
//! `q > 0` on the whole domain `D`, then `E[Y_A] = ∫_A q/p dμ = μ(A ∩ D)` — the
//! Horvitz–Thompson identity (Horvitz and Thompson 1952, "A generalization of sampling
//! without replacement from a finite universe"). With cells `A₁ … A_K`, the vector
//! `Ȳ = (Ȳ_A₁, …, Ȳ_A_K)` has mean `m = (μ(A_k ∩ D))_k` and covariance `Σ/N`, and since each
//! sample lies in one cell, `Σ = diag(E[Y_k²]) − m mᵀ`. With the sample version
//! `Σ̂ = diag(d) − Ȳ Ȳᵀ`, `d_k = mean of Y_k²`, Hotelling's statistic (Hotelling 1931, "The
//! generalization of Student's ratio")
//!
//! `T² = N (Ȳ − m)ᵀ Σ̂⁻¹ (Ȳ − m) = N [δᵀD⁻¹δ + (δᵀD⁻¹Ȳ)²/(1 − Ȳᵀ D⁻¹ Ȳ)]`, `δ = Ȳ − m`
//!
//! (Sherman–Morrison for the inverse) is referred to `K(N − 1)/(N − K)·F(K, N − K)`, its
//! exact law for normal `Y` and asymptotically `χ²_K` for any `Y` of finite variance.
//! `Ȳᵀ D⁻¹ Ȳ ≤ 1` by Cauchy–Schwarz, with equality exactly when `p` is constant on each cell
//! (a uniform sampler): then `Σ̂` is singular, `D⁻¹` is a generalised inverse of it, the
//! statistic is `N δᵀD⁻¹δ` on `K − 1` degrees of freedom, and the null direction
//! `δᵀD⁻¹Ȳ = 1 − ∫p` is deterministic — a constant pdf that does not integrate to 1 fails
//! outright at any `N`.
//!
//! # Cells
//! The chart's fine layout for `N/4` samples (about 2 000 samples per cell; categories for
//! `discrete`). Cells with fewer than [`MIN_CELL_COUNT`] samples are pooled into one group,
//! tested as one more cell when it reaches that count; otherwise its measure is untested, and
//! when that untested measure exceeds [`MAX_UNTESTED_FRACTION`] of the domain the check fails
//! outright (the samples do not reach that part of the domain). The half-line's last cell
//! (infinite measure) is left out of the test.
//!
//! # Outright failures
//! A sample outside the domain (or not finite), a pdf that is not finite and `> 0`.

use super::domain::{Domain, Precision};
use crate::stats::chi2::Layout;
use glam::{DVec2, DVec3};
use serde::Serialize;
use statrs::distribution::{ContinuousCDF, FisherSnedecor};
use std::collections::BTreeMap;
use std::fmt;
use std::io::BufRead;

/// Level of the test.
pub const CHECK_ALPHA: f64 = 0.01;

/// Fewest samples in a cell tested on its own: below it the estimated variance of the
/// cell's mean (`d_k`) is too noisy for the statistic's law (a disk's rim slivers of 10 to
/// 50 samples gave `p = 3·10⁻⁴` for a correct uniform disk at `N = 10⁵`).
pub const MIN_CELL_COUNT: u64 = 100;

/// The largest fraction of the domain's measure that may go untested (in cells that together
/// hold fewer than [`MIN_CELL_COUNT`] samples) before the check fails.
pub const MAX_UNTESTED_FRACTION: f64 = 0.05;

/// Fewest samples a dump must have.
pub const MIN_SAMPLES: usize = 100;

/// The longest line of a dump read.
pub const MAX_LINE: usize = 1 << 16;

/// A malformed dump: where and what.
#[derive(Debug, Clone, PartialEq)]
pub struct CsvError {
    /// Line number (1-based; 0 for the file as a whole).
    pub line: usize,
    /// What is wrong.
    pub message: String,
}

impl fmt::Display for CsvError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let msg: String = self.message.chars().filter(|c| !c.is_control()).collect();
        if self.line == 0 {
            write!(f, "{msg}")
        } else {
            write!(f, "line {}: {msg}", self.line)
        }
    }
}

impl std::error::Error for CsvError {}

/// The coordinate columns a dump on `domain` must have, then `pdf`.
pub fn required_columns(domain: &Domain) -> Vec<&'static str> {
    let mut c: Vec<&'static str> = match domain.coords() {
        3 => vec!["x", "y", "z"],
        2 => vec!["x", "y"],
        _ if matches!(domain, Domain::Discrete { .. }) => vec!["k"],
        _ => vec!["x"],
    };
    c.push("pdf");
    c
}

fn short(s: &str) -> String {
    let t: String = s.chars().take(40).collect();
    if s.chars().count() > 40 {
        format!("{t}…")
    } else {
        t
    }
}

/// Reads a dump: a header naming at least the columns of [`required_columns`] (others are
/// ignored, so `mclab sample`'s CSV reads as it is), then one sample a row. Blank lines are
/// skipped. Numbers are Rust `f64` text (`nan` and `inf` read, and fail the check rather
/// than the parse). Returns the samples embedded in `DVec3` and their pdf values.
pub fn parse_dump<R: BufRead>(input: R, domain: &Domain) -> Result<Vec<(DVec3, f64)>, CsvError> {
    let required = required_columns(domain);
    let mut index: Option<Vec<usize>> = None;
    let mut width = 0;
    let mut out = Vec::new();
    let mut reader = input;
    let mut buf = Vec::new();
    let mut line_no = 0;
    loop {
        buf.clear();
        let n = std::io::Read::take(&mut reader, MAX_LINE as u64 + 1)
            .read_until(b'\n', &mut buf)
            .map_err(|e| CsvError {
                line: line_no + 1,
                message: format!("cannot read ({e})"),
            })?;
        if n == 0 {
            break;
        }
        line_no += 1;
        if buf.len() > MAX_LINE {
            return Err(CsvError {
                line: line_no,
                message: format!("longer than {MAX_LINE} bytes"),
            });
        }
        let text = std::str::from_utf8(&buf).map_err(|_| CsvError {
            line: line_no,
            message: "not UTF-8 text".into(),
        })?;
        let text = text
            .trim_end_matches(['\n', '\r'])
            .trim_start_matches('\u{feff}');
        if text.trim().is_empty() {
            continue;
        }
        let fields: Vec<&str> = text.split(',').map(str::trim).collect();
        let Some(idx) = &index else {
            let mut idx = Vec::new();
            for name in &required {
                match fields.iter().position(|f| f == name) {
                    Some(i) => idx.push(i),
                    None => {
                        return Err(CsvError {
                            line: line_no,
                            message: format!(
                                "the header must name the columns {} (domain {}), got '{}'",
                                required.join(","),
                                domain.name(),
                                short(text)
                            ),
                        });
                    }
                }
            }
            width = fields.len();
            index = Some(idx);
            continue;
        };
        if fields.len() != width {
            return Err(CsvError {
                line: line_no,
                message: format!("{} fields, the header has {width}", fields.len()),
            });
        }
        let mut v = [0.0; 4];
        for (slot, &i) in v.iter_mut().zip(idx) {
            *slot = fields[i].parse::<f64>().map_err(|_| CsvError {
                line: line_no,
                message: format!("'{}' is not a number", short(fields[i])),
            })?;
        }
        let c = required.len() - 1;
        let mut x = [0.0; 3];
        x[..c].copy_from_slice(&v[..c]);
        out.push((DVec3::from_array(x), v[c]));
    }
    if index.is_none() {
        return Err(CsvError {
            line: 0,
            message: format!(
                "empty: a header {} and samples expected",
                required.join(",")
            ),
        });
    }
    if out.len() < MIN_SAMPLES {
        return Err(CsvError {
            line: 0,
            message: format!("{} samples, at least {MIN_SAMPLES} needed", out.len()),
        });
    }
    Ok(out)
}

/// Why the check failed outright.
#[derive(Debug, Clone, PartialEq)]
pub enum SampleFailure {
    /// Row `row` (0-based sample index) lies outside the domain or is not finite.
    Outside {
        /// Sample index.
        row: usize,
        /// The sample.
        x: DVec3,
    },
    /// Row `row`'s pdf is not finite and `> 0`.
    BadPdf {
        /// Sample index.
        row: usize,
        /// Its pdf.
        pdf: f64,
    },
    /// Cells holding fewer than [`MIN_CELL_COUNT`] samples together cover `fraction` of the
    /// domain.
    Unreached {
        /// How many cells.
        cells: usize,
        /// Their share of the domain's measure.
        fraction: f64,
    },
    /// The pdf is constant on every cell and integrates to `integral`, not 1.
    ConstantPdfNotNormalized {
        /// `∫ p` over the tested cells.
        integral: f64,
    },
}

impl fmt::Display for SampleFailure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SampleFailure::Outside { row, x } => write!(
                f,
                "sample {row} at ({}, {}, {}) is outside the domain",
                x.x, x.y, x.z
            ),
            SampleFailure::BadPdf { row, pdf } => write!(f, "sample {row} has pdf {pdf}"),
            SampleFailure::Unreached { cells, fraction } => write!(
                f,
                "{cells} cells covering {:.1}% of the domain hold fewer than {MIN_CELL_COUNT} samples together: the samples do not reach them",
                100.0 * fraction
            ),
            SampleFailure::ConstantPdfNotNormalized { integral } => write!(
                f,
                "the pdf is constant on every cell and integrates to {integral}, not 1"
            ),
        }
    }
}

/// The verdict of `check-samples` (`passed`, `p_value`, `failure` shared with `warp-test`).
#[derive(Debug, Clone, Serialize)]
pub struct CheckSamplesReport {
    /// The domain's name.
    pub domain: String,
    /// Its parameters as given.
    pub params: BTreeMap<String, String>,
    /// Samples read.
    pub samples: u64,
    /// Cells tested (the pooled group counts as one).
    pub cells: usize,
    /// Hotelling's `T²`.
    pub statistic: f64,
    /// Its degrees of freedom.
    pub dof: u64,
    /// Its p-value (0 on an outright failure).
    pub p_value: f64,
    /// The level.
    pub alpha: f64,
    /// Whether the check passed.
    pub passed: bool,
    /// Why it failed outright (one line), if it did.
    #[serde(serialize_with = "as_message")]
    pub failure: Option<SampleFailure>,
    /// `mean of 1/p` over the samples: the estimate of the domain's measure.
    pub measure_estimate: f64,
    /// The domain's measure (`null` for the half-line).
    pub measure: Option<f64>,
    /// Share of the domain's measure not tested (see the module docs).
    pub untested_fraction: f64,
}

fn as_message<S: serde::Serializer>(v: &Option<SampleFailure>, s: S) -> Result<S::Ok, S::Error> {
    match v {
        Some(f) => s.collect_str(f),
        None => s.serialize_none(),
    }
}

/// The cell of chart point `s`, if any.
fn locate(layout: &Layout, s: DVec2) -> Option<usize> {
    let axis = |edges: &[f64], v: f64| -> Option<usize> {
        let n = edges.len() - 1;
        if !(v >= edges[0] && v <= edges[n]) {
            return None;
        }
        Some((edges.partition_point(|&e| e <= v).max(1) - 1).min(n - 1))
    };
    match layout {
        Layout::OneD { edges } => axis(edges, s.x),
        Layout::TwoD { x_edges, y_edges } => {
            Some(axis(x_edges, s.x)? + (x_edges.len() - 1) * axis(y_edges, s.y)?)
        }
        Layout::Discrete { n } => {
            (s.x >= 0.0 && s.x < *n as f64 && s.x.fract() == 0.0).then_some(s.x as usize)
        }
    }
}

/// Tests `samples` (sample, claimed pdf) on `domain` (module docs).
pub fn check_samples(
    samples: &[(DVec3, f64)],
    domain: &Domain,
    params: BTreeMap<String, String>,
    precision: Precision,
) -> CheckSamplesReport {
    let n = samples.len();
    let chart = domain.chart(&|_| 0.0);
    let layout = match domain {
        Domain::Discrete { n } => Layout::Discrete { n: *n },
        _ => chart.layouts((n as u64 / 4).max(100))[0].1.clone(),
    };
    let measures = domain.cell_measures(&layout);
    let k = measures.len();
    let mut count = vec![0u64; k];
    let mut s1 = vec![0.0; k];
    let mut s2 = vec![0.0; k];
    let mut failure = None;
    let mut inv_sum = 0.0;
    for (row, &(x, pdf)) in samples.iter().enumerate() {
        if !(pdf.is_finite() && pdf > 0.0) {
            failure.get_or_insert(SampleFailure::BadPdf { row, pdf });
            continue;
        }
        let cell = domain
            .snap(x, precision)
            .and_then(|x| locate(&layout, chart.to_chart(x)));
        let Some(c) = cell else {
            failure.get_or_insert(SampleFailure::Outside { row, x });
            continue;
        };
        let y = 1.0 / pdf;
        inv_sum += y;
        count[c] += 1;
        s1[c] += y;
        s2[c] += y * y;
    }
    // Tested cells: (mean of Y, mean of Y², measure), with the pooled group last.
    let nf = n as f64;
    let finite_total: f64 = measures.iter().filter(|m| m.is_finite()).sum();
    let mut tested: Vec<(f64, f64, f64)> = Vec::new();
    let (mut pool_count, mut pool, mut pool_cells) = (0u64, (0.0, 0.0, 0.0), 0usize);
    for c in 0..k {
        if !measures[c].is_finite() || measures[c] <= 0.0 && count[c] == 0 {
            continue;
        }
        if count[c] >= MIN_CELL_COUNT {
            tested.push((s1[c] / nf, s2[c] / nf, measures[c]));
        } else {
            pool_count += count[c];
            pool_cells += 1;
            pool = (
                pool.0 + s1[c] / nf,
                pool.1 + s2[c] / nf,
                pool.2 + measures[c],
            );
        }
    }
    let mut untested = 0.0;
    if pool_count >= MIN_CELL_COUNT {
        tested.push(pool);
    } else if pool_cells > 0 {
        untested = pool.2 / finite_total;
        if untested > MAX_UNTESTED_FRACTION {
            failure.get_or_insert(SampleFailure::Unreached {
                cells: pool_cells,
                fraction: untested,
            });
        }
    }
    let cells = tested.len();
    let (statistic, dof, p_value) = hotelling(&tested, nf, &mut failure);
    let measure = domain.measure();
    CheckSamplesReport {
        domain: domain.name().to_string(),
        params,
        samples: n as u64,
        cells,
        statistic,
        dof,
        p_value: if failure.is_some() { 0.0 } else { p_value },
        alpha: CHECK_ALPHA,
        passed: failure.is_none() && p_value >= CHECK_ALPHA,
        failure,
        measure_estimate: inv_sum / nf,
        measure: measure.is_finite().then_some(measure),
        untested_fraction: untested,
    }
}

/// Hotelling's `T²` of the tested cells `(Ȳ_k, d_k, m_k)` over `n` samples, with its
/// degrees of freedom and p-value (module docs).
fn hotelling(
    tested: &[(f64, f64, f64)],
    n: f64,
    failure: &mut Option<SampleFailure>,
) -> (f64, u64, f64) {
    let k = tested.len();
    if k == 0 {
        return (0.0, 0, 1.0);
    }
    let (mut q, mut v, mut s, mut integral) = (0.0, 0.0, 0.0, 0.0);
    for &(y, d, m) in tested {
        let delta = y - m;
        q += delta * delta / d;
        v += delta * y / d;
        s += y * y / d;
        // A cell's pdf, were it constant there: E[Y²]/E[Y] = 1/p.
        integral += m * y / d;
    }
    let gap = 1.0 - s;
    let (t2, dof) = if gap > 1e-9 {
        (n * (q + v * v / gap), k)
    } else {
        if (integral - 1.0).abs() > 1e-6 {
            failure.get_or_insert(SampleFailure::ConstantPdfNotNormalized { integral });
        }
        (n * q, k - 1)
    };
    if dof == 0 {
        return (t2, 0, 1.0);
    }
    let (kf, nf) = (dof as f64, n);
    let p = if nf > kf + 1.0 {
        match FisherSnedecor::new(kf, nf - kf) {
            Ok(f) => f.sf(t2 * (nf - kf) / (kf * (nf - 1.0))),
            Err(_) => f64::NAN,
        }
    } else {
        f64::NAN
    };
    let p = if p.is_nan() { 0.0 } else { p };
    (t2, dof as u64, p)
}
