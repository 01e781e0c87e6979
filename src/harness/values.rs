//! A stream of estimates from a user's estimator (one value per line, or a CSV `value`
//! column) → the verdict `mclab estimate` gives mclab's own estimators: [`check_values`].
//!
//! The values are streamed into [`Moments`] in batches (constant memory: one batch buffer
//! and one line buffer, whatever the length of the stream), and the report is built by
//! [`report_from_run`], the function that judges the built-in estimators: the same z test
//! at [`ALPHA`](crate::estimator::ALPHA), the same zero-variance, rare-hit, unstable-variance and infinite-variance
//! rules ([`crate::stats::mean_test::mean_verdict`]), the same Bonett variance interval.
//! Nothing here re-implements a statistic.
//!
//! The values are taken as independent draws of one estimator (as from independent points):
//! stratified or quasi-random estimates are correlated, and their per-value variance
//! misstates the error of the mean. Such a user gives one value per independent
//! randomisation (a replicate mean) instead.

use crate::error::ParamError;
use crate::estimator::run::{ESTIMATOR_BATCH, RunResult};
use crate::estimator::verdict::{CI_LEVEL, report_from_run};
use crate::params::Params;
use crate::points::PointSet;
use crate::stats::mean_test::Verdict;
use crate::stats::moments::Moments;
use serde::Serialize;
use std::io::{BufRead, Read};

/// The longest line accepted, in bytes (1 MiB): longer is malformed input, not an estimate.
pub const MAX_LINE: usize = 1 << 20;

/// The name of the CSV column read when the first line is a header.
pub const VALUE_COLUMN: &str = "value";

/// How the stream is laid out, decided by its first data line.
enum Layout {
    /// One number per line.
    Plain,
    /// A CSV with a header; the values are field `column` of each row of `fields` fields.
    Csv { column: usize, fields: usize },
}

/// Reads a stream of estimates into [`Moments`], in constant memory.
///
/// # Mapping
///
/// Lines are split at `\n` (a trailing `\r` is dropped); blank lines and lines starting with
/// `#` (a comment, as NumPy's `savetxt` writes its header) are skipped; a UTF-8 byte-order
/// mark before the first line is skipped. If the first remaining line is a number, every
/// line is one number. Otherwise it is a CSV header: its comma-separated names (trimmed,
/// surrounding double quotes removed) must include `value`, and each following row must
/// have as many fields as the header (no quoted commas: the rows are numbers). Every value
/// must parse as a finite `f64`.
///
/// # Errors
///
/// One [`ParamError`] naming `source` and the line: a line over [`MAX_LINE`] bytes, not
/// UTF-8, not a finite number (`nan`, `inf`, text), a header without a `value` column, a
/// row with the wrong number of fields, no values at all, or a read error.
///
/// # Example
///
/// ```
/// use mclab::harness::values::read_values;
/// let m = read_values("x,value\n1,0.5\n2,1.5\n".as_bytes(), "stdin").unwrap();
/// assert_eq!((m.count(), m.mean()), (2, 1.0));
/// let m = read_values("# value\n0.25\n0.75\n".as_bytes(), "stdin").unwrap();
/// assert_eq!(m.mean(), 0.5);
/// let e = read_values("1\nnan\n".as_bytes(), "v.txt").unwrap_err();
/// assert_eq!(e.to_string(), "v.txt line 2: must be a finite number, got 'nan'");
/// ```
pub fn read_values<R: BufRead>(mut reader: R, source: &str) -> Result<Moments, ParamError> {
    let mut moments = Moments::new();
    let mut batch: Vec<f64> = Vec::with_capacity(ESTIMATOR_BATCH as usize);
    let mut line: Vec<u8> = Vec::new();
    let mut layout: Option<Layout> = None;
    let mut number = 0u64;
    loop {
        line.clear();
        let read = reader
            .by_ref()
            .take(MAX_LINE as u64 + 1)
            .read_until(b'\n', &mut line)
            .map_err(|e| ParamError::new(source, "a readable file", e.to_string()))?;
        if read == 0 {
            break;
        }
        number += 1;
        let at = || format!("{source} line {number}");
        if line.len() > MAX_LINE && line.last() != Some(&b'\n') {
            return Err(ParamError::new(
                at(),
                format!("at most {MAX_LINE} bytes long"),
                "a longer line",
            ));
        }
        let text = std::str::from_utf8(&line)
            .map_err(|_| ParamError::new(at(), "UTF-8 text", "invalid bytes"))?;
        let text = if number == 1 {
            text.trim_start_matches('\u{feff}')
        } else {
            text
        };
        let text = text.trim();
        if text.is_empty() || text.starts_with('#') {
            continue;
        }
        let layout = match &layout {
            Some(l) => l,
            None => {
                let l = if text.parse::<f64>().is_ok() {
                    Layout::Plain
                } else {
                    header(text).map_err(|got| {
                        ParamError::new(
                            at(),
                            format!("a number, or a CSV header with a '{VALUE_COLUMN}' column"),
                            got,
                        )
                    })?
                };
                let is_header = matches!(l, Layout::Csv { .. });
                layout = Some(l);
                if is_header {
                    continue;
                }
                layout.as_ref().expect("just set")
            }
        };
        let field = match *layout {
            Layout::Plain => text,
            Layout::Csv { column, fields } => {
                let parts: Vec<&str> = text.split(',').collect();
                if parts.len() != fields {
                    return Err(ParamError::new(
                        at(),
                        format!("a row of {fields} comma-separated fields, as the header"),
                        format!("{} fields", parts.len()),
                    ));
                }
                parts[column].trim()
            }
        };
        let value = field
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| ParamError::new(at(), "a finite number", format!("'{field}'")))?;
        batch.push(value);
        if batch.len() == ESTIMATOR_BATCH as usize {
            moments.merge(&Moments::from_batch(&batch));
            batch.clear();
        }
    }
    moments.merge(&Moments::from_batch(&batch));
    if moments.count() == 0 {
        return Err(ParamError::new(
            source,
            "at least one value (one number per line, or a CSV 'value' column)",
            "no values",
        ));
    }
    Ok(moments)
}

/// The layout of a CSV whose header is `text`, or what was wrong with it.
fn header(text: &str) -> Result<Layout, String> {
    let names: Vec<&str> = text
        .split(',')
        .map(|n| n.trim().trim_matches('"').trim())
        .collect();
    match names.iter().position(|n| *n == VALUE_COLUMN) {
        Some(column) => Ok(Layout::Csv {
            column,
            fields: names.len(),
        }),
        None => {
            let shown: String = text.chars().take(80).collect();
            Err(format!("'{shown}'"))
        }
    }
}

/// The verdict on a stream of values: the `estimate --json` keys from `mean` on, with the
/// count and the exact value in front. Every number is finite or `null`.
///
/// With an exact value the keys mean what they mean for `mclab estimate`. Without one there
/// is no test: `exact`, `rel_error`, `z`, `p_value` and `verdict` are `null`, and `reasons`
/// lists only why the intervals cannot be trusted (the rules that make a verdict
/// `unreliable`), empty when they can.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ValuesReport {
    /// The number of values read.
    pub samples: u64,
    /// The exact value tested against (`null` without one).
    pub exact: Option<f64>,
    /// The sample mean.
    pub mean: f64,
    /// Standard error of the mean `s/√N`.
    pub std_error: f64,
    /// The normal 95% interval of the mean, `mean ± 1.96·std_error`.
    pub mean_ci: [f64; 2],
    /// `|mean − exact|/|exact|` (`null` without an exact value or when it is `0`).
    pub rel_error: Option<f64>,
    /// `(mean − exact)/std_error` (`null` without an exact value).
    pub z: Option<f64>,
    /// Two-sided normal p-value of `z` (`null` without an exact value).
    pub p_value: Option<f64>,
    /// The verdict at level [`ALPHA`](crate::estimator::ALPHA) (`null` without an exact value).
    pub verdict: Option<Verdict>,
    /// Why the verdict is not a plain z test (always given for `unreliable`); without an
    /// exact value, why the intervals cannot be trusted.
    pub reasons: Vec<String>,
    /// Sample variance of the values.
    pub variance: f64,
    /// Bonett's 95% interval for the variance `[lo, hi]` (`null` ends when unbounded).
    pub variance_ci: [Option<f64>; 2],
    /// Always `null`: a stream of values carries no timing.
    pub seconds: Option<f64>,
    /// Always `null` (no timing).
    pub ns_per_sample: Option<f64>,
    /// Always `null` (no timing).
    pub efficiency: Option<f64>,
}

impl ValuesReport {
    /// Whether the check passed: an exact value was given and the verdict is `consistent`
    /// (`biased` and `unreliable` do not pass: the first is evidence of a wrong mean, the
    /// second is no evidence either way).
    pub fn passed(&self) -> bool {
        self.verdict == Some(Verdict::Consistent)
    }
}

/// The verdict on the values summarised by `m` against `exact` (or, without it, their mean
/// and intervals alone), by [`report_from_run`] on a run of independent points.
///
/// # Example
///
/// ```
/// use mclab::harness::values::check_values;
/// use mclab::stats::mean_test::Verdict;
/// use mclab::stats::moments::Moments;
/// let xs: Vec<f64> = (0..10_000).map(|i| (i as f64 + 0.5) / 10_000.0).collect();
/// let m = Moments::from_slice(&xs);
/// assert_eq!(check_values(&m, Some(0.5)).verdict, Some(Verdict::Consistent));
/// assert_eq!(check_values(&m, Some(0.51)).verdict, Some(Verdict::Biased));
/// assert_eq!(check_values(&m, None).verdict, None);
/// ```
pub fn check_values(m: &Moments, exact: Option<f64>) -> ValuesReport {
    let run = RunResult {
        moments: *m,
        batch_means: Moments::new(),
        branches: &[],
        branch_hits: [0, 0],
        branch_bounds: [None, None],
        dims: 0,
        seconds: 0.0,
        pieces: Default::default(),
    };
    // Without an exact value the test is run against the mean itself (z = 0): what is kept
    // is only whether the error bars can be trusted, i.e. the reasons of an `unreliable`.
    let target = exact.unwrap_or(m.mean());
    let r = report_from_run(
        "values",
        &Params::default(),
        "values",
        PointSet::Independent,
        0,
        target,
        &run,
    );
    let z975 = statrs::distribution::ContinuousCDF::inverse_cdf(
        &statrs::distribution::Normal::standard(),
        0.5 + 0.5 * CI_LEVEL,
    );
    let half = z975 * r.std_error;
    let tested = exact.is_some();
    ValuesReport {
        samples: r.samples,
        exact,
        mean: r.mean,
        std_error: r.std_error,
        mean_ci: [r.mean - half, r.mean + half],
        rel_error: if tested { r.rel_error } else { None },
        z: tested.then_some(r.z),
        p_value: tested.then_some(r.p_value),
        verdict: tested.then_some(r.verdict),
        reasons: if tested || r.verdict == Verdict::Unreliable {
            r.reasons
        } else {
            Vec::new()
        },
        variance: r.variance,
        variance_ci: r.variance_ci,
        seconds: None,
        ns_per_sample: None,
        efficiency: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read(text: &str) -> Result<Moments, String> {
        read_values(text.as_bytes(), "f").map_err(|e| e.to_string())
    }

    #[test]
    fn layouts() {
        assert_eq!(read("1\n2\n\n3\r\n").unwrap().mean(), 2.0);
        assert_eq!(read("\u{feff}value\n4\n").unwrap().mean(), 4.0);
        assert_eq!(read("\"a\", \"value\"\n9,2\n9,4\n").unwrap().mean(), 3.0);
        assert_eq!(read("2").unwrap().count(), 1);
        let long: String = (0..10_000).map(|i| format!("{}\n", i % 2)).collect();
        let m = read(&long).unwrap();
        assert_eq!((m.count(), m.mean()), (10_000, 0.5));
    }

    #[test]
    fn malformed_input_is_one_line_naming_the_line() {
        let cases = [
            ("", "f: must be at least one value"),
            ("# only a comment\n", "f: must be at least one value"),
            ("x,y\n1,2\n", "f line 1: must be a number, or a CSV header"),
            (
                "value\n1\ninf\n",
                "f line 3: must be a finite number, got 'inf'",
            ),
            ("a,value\n1,2\n3\n", "f line 3: must be a row of 2"),
            ("1\n1,2\n", "f line 2: must be a finite number, got '1,2'"),
            ("value\n\u{0}\n", "f line 2: must be a finite number"),
        ];
        for (text, want) in cases {
            let e = read(text).unwrap_err();
            assert!(e.starts_with(want), "{text:?}: {e}");
            assert!(!e.contains('\n'), "{e}");
        }
        let e = read_values(&b"1\n\xff\n"[..], "f").unwrap_err();
        assert_eq!(
            e.to_string(),
            "f line 2: must be UTF-8 text, got invalid bytes"
        );
        let huge = vec![b'1'; MAX_LINE + 5];
        let e = read_values(&huge[..], "f").unwrap_err().to_string();
        assert!(e.starts_with("f line 1: must be at most"), "{e}");
    }

    #[test]
    fn no_exact_means_no_verdict() {
        let xs: Vec<f64> = (0..5000).map(|i| (i % 10) as f64).collect();
        let r = check_values(&Moments::from_slice(&xs), None);
        assert_eq!(
            (r.verdict, r.z, r.p_value, r.exact),
            (None, None, None, None)
        );
        assert!(r.reasons.is_empty());
        assert!(r.mean_ci[0] < 4.5 && 4.5 < r.mean_ci[1]);
        assert!(!r.passed());
    }
}
