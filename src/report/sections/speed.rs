//! Section 5, speed against accuracy (`speed-vs-accuracy`): the estimators ranked by
//! efficiency at their largest sample count, with intervals from the repeated runs, the
//! efficiency of the first against each, and the time each needs for 1 % relative error
//! where it lies within 2× of the measured times.

use super::experiment::Experiment;
use crate::report::Runs;
use crate::report::page::{Section, num};
use crate::report::rows::{EstimateRow, Rows};
use crate::stats::efficiency::{efficiency, efficiency_ci_timed, mean_ci, ratio_ci, sidak_level};
use crate::stats::variance_ci::Interval;
use std::cmp::Ordering;

/// The experiment.
pub const NAME: &str = "speed-vs-accuracy";

/// Joint confidence level of every interval in the section.
pub const LEVEL: f64 = 0.95;

/// The target relative standard error of the time column.
pub const TARGET_REL: f64 = 0.01;

/// The widest extrapolation of a measured time: a time to the target is given within
/// `[shortest/2, 2·longest]` of the estimator's measured times.
pub const MAX_EXTRAPOLATION: f64 = 2.0;

/// The time to the target relative error, against the measured range of times.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TimeToTarget {
    /// Within `MAX_EXTRAPOLATION`× of the measured times: `rel_variance/r²` samples at the
    /// measured cost per sample, seconds.
    Within(f64),
    /// Below half the shortest measured time: the target was already met by the shortest
    /// run, whose relative standard error and time are given.
    Below {
        /// The shortest run's relative standard error `√(rel_variance/N)`.
        rel_std_error: f64,
        /// Its mean seconds.
        seconds: f64,
    },
    /// Beyond twice the longest measured time: the longest run's relative standard error
    /// and time.
    Above {
        /// The longest run's relative standard error.
        rel_std_error: f64,
        /// Its mean seconds.
        seconds: f64,
    },
    /// No relative variance or cost was measured.
    Unknown,
}

/// One estimator at its largest sample count.
#[derive(Debug, Clone, PartialEq)]
pub struct Ranked {
    /// The last estimate at that count.
    pub estimate: EstimateRow,
    /// Repeated runs at that count (the timing and variance replicates).
    pub replicates: usize,
    /// `1/(V̄·t̄)` over the replicates: mean per-sample variance, mean time per sample.
    pub efficiency: Option<f64>,
    /// Its interval at [`LEVEL`] ([`replicate_work`]).
    pub efficiency_ci: Option<Interval>,
    /// The first-ranked estimator's efficiency over this one's, with its interval at
    /// [`LEVEL`] (`None` for the first).
    pub ratio_to_first: Option<(f64, Option<Interval>)>,
    /// Seconds to a relative standard error of [`TARGET_REL`].
    pub time_to_1pct: TimeToTarget,
}

/// What the section shows: the estimators, most efficient first.
#[derive(Debug, Clone, PartialEq)]
pub struct Findings {
    /// Most efficient first.
    pub ranked: Vec<Ranked>,
}

/// The work `V·t` (per-sample variance × seconds per sample) of repeated runs, as the
/// product of the replicates' means, and its interval at `level`: each mean's Student t
/// interval at the Šidák level `√level` ([`mean_ci`]; the variances depend on the seeds,
/// the times on the machine), multiplied end by end. `None` with fewer than 5 replicates
/// or a non-positive lower end.
pub fn replicate_work(
    variances: &[f64],
    seconds_per_sample: &[f64],
    level: f64,
) -> Option<(f64, Interval)> {
    let part = sidak_level(level, 2);
    let (v, vci) = mean_ci(variances, part)?;
    let (t, tci) = mean_ci(seconds_per_sample, part)?;
    (vci.lo > 0.0 && tci.lo > 0.0).then_some((
        v * t,
        Interval {
            lo: vci.lo * tci.lo,
            hi: vci.hi * tci.hi,
        },
    ))
}

/// The time to [`TARGET_REL`] of an estimator with mean relative variance `rel_variance`
/// and mean seconds per sample `t`, against its runs `(samples, seconds, rel_variance)`.
pub fn time_to_target(rel_variance: f64, t: f64, runs: &[(u64, f64, f64)]) -> TimeToTarget {
    let total = rel_variance / (TARGET_REL * TARGET_REL) * t;
    let shortest = runs.iter().min_by(|a, b| a.1.total_cmp(&b.1));
    let longest = runs.iter().max_by(|a, b| a.1.total_cmp(&b.1));
    let (Some(&lo), Some(&hi)) = (shortest, longest) else {
        return TimeToTarget::Unknown;
    };
    if !(total.is_finite() && total > 0.0) {
        return TimeToTarget::Unknown;
    }
    let rse = |(n, _, rv): (u64, f64, f64)| (rv / n.max(1) as f64).sqrt();
    if total * MAX_EXTRAPOLATION < lo.1 {
        TimeToTarget::Below {
            rel_std_error: rse(lo),
            seconds: lo.1,
        }
    } else if total > MAX_EXTRAPOLATION * hi.1 {
        TimeToTarget::Above {
            rel_std_error: rse(hi),
            seconds: hi.1,
        }
    } else {
        TimeToTarget::Within(total)
    }
}

/// The mean of the `Some` values of `xs`, and how many there were.
fn mean_of(xs: impl Iterator<Item = Option<f64>>) -> Option<(f64, usize)> {
    let v: Vec<f64> = xs.flatten().collect();
    (!v.is_empty()).then(|| (v.iter().sum::<f64>() / v.len() as f64, v.len()))
}

/// The findings from the run's rows: each estimator's repeated estimates at its largest
/// sample count give its efficiency `1/(V̄·t̄)` with an interval, sorted highest first
/// (estimates without one last); the first's efficiency over each other's carries an
/// interval (each work interval at `√LEVEL`); the time to 1 % is judged against the
/// estimator's measured times at every sample count.
pub fn findings(rows: &Rows) -> Findings {
    let mut names: Vec<&str> = Vec::new();
    for e in rows.estimates() {
        if !names.contains(&e.estimator.as_str()) {
            names.push(&e.estimator);
        }
    }
    let ratio_level = sidak_level(LEVEL, 2);
    let mut ranked: Vec<(Ranked, Option<(f64, Interval)>)> = Vec::new();
    for name in names {
        let mine: Vec<&EstimateRow> = rows.estimates().filter(|e| e.estimator == name).collect();
        let Some(n_max) = mine.iter().map(|e| e.samples).max() else {
            continue;
        };
        let top: Vec<&EstimateRow> = mine
            .iter()
            .copied()
            .filter(|e| e.samples == n_max)
            .collect();
        let variances: Vec<f64> = top.iter().filter_map(|e| e.variance).collect();
        let times: Vec<f64> = top
            .iter()
            .filter_map(|e| e.ns_per_sample.map(|x| x * 1e-9))
            .collect();
        let mean = |xs: &[f64]| (!xs.is_empty()).then(|| xs.iter().sum::<f64>() / xs.len() as f64);
        let eff = match (mean(&variances), mean(&times)) {
            (Some(v), Some(t)) => efficiency(v, t),
            _ => None,
        };
        let part = sidak_level(LEVEL, 2);
        let eff_ci = mean_ci(&variances, part)
            .zip(mean_ci(&times, part))
            .and_then(|((_, v), (_, t))| efficiency_ci_timed(v, t));
        // Runs at each sample count: (samples, mean seconds, mean relative variance).
        let mut counts: Vec<u64> = mine.iter().map(|e| e.samples).collect();
        counts.sort_unstable();
        counts.dedup();
        let runs: Vec<(u64, f64, f64)> = counts
            .iter()
            .filter_map(|&n| {
                let at = || mine.iter().filter(move |e| e.samples == n);
                let (s, _) = mean_of(at().map(|e| e.seconds))?;
                let (rv, _) = mean_of(at().map(|e| e.rel_variance))?;
                Some((n, s, rv))
            })
            .collect();
        let time_to_1pct = match (mean_of(top.iter().map(|e| e.rel_variance)), mean(&times)) {
            (Some((rv, _)), Some(t)) if rv > 0.0 => time_to_target(rv, t, &runs),
            _ => TimeToTarget::Unknown,
        };
        let work = replicate_work(&variances, &times, ratio_level);
        ranked.push((
            Ranked {
                estimate: (*top.last().expect("one row at n_max")).clone(),
                replicates: top.len(),
                efficiency: eff,
                efficiency_ci: eff_ci,
                ratio_to_first: None,
                time_to_1pct,
            },
            work,
        ));
    }
    let key = |r: &Ranked| r.efficiency.unwrap_or(f64::NEG_INFINITY);
    ranked.sort_by(|a, b| key(&b.0).partial_cmp(&key(&a.0)).unwrap_or(Ordering::Equal));
    let first = ranked.first().map(|r| (r.0.efficiency, r.1));
    for (r, work) in ranked.iter_mut().skip(1) {
        if let Some((Some(e0), w0)) = first
            && let Some(e) = r.efficiency
        {
            // ε₀/ε = (V·t)/(V₀·t₀).
            let ci = work.zip(w0).and_then(|((_, w), (_, w0))| ratio_ci(w, w0));
            r.ratio_to_first = Some((e0 / e, ci));
        }
    }
    Findings {
        ranked: ranked.into_iter().map(|(r, _)| r).collect(),
    }
}

/// The interval `[lo, hi]` as text.
fn interval(ci: Option<Interval>) -> String {
    match ci {
        Some(i) => format!("[{}, {}]", num(Some(i.lo)), num(Some(i.hi))),
        None => "— (needs 5 runs)".to_string(),
    }
}

/// The time-to-target cell.
fn time_text(t: TimeToTarget) -> String {
    match t {
        TimeToTarget::Within(x) => num(Some(x)),
        TimeToTarget::Below {
            rel_std_error,
            seconds,
        } => format!(
            "below the measured range: {} % already at {} s",
            num(Some(100.0 * rel_std_error)),
            num(Some(seconds))
        ),
        TimeToTarget::Above {
            rel_std_error,
            seconds,
        } => format!(
            "beyond 2× the measured range: {} % at {} s",
            num(Some(100.0 * rel_std_error)),
            num(Some(seconds))
        ),
        TimeToTarget::Unknown => "—".to_string(),
    }
}

/// The section.
pub fn section(runs: &Runs) -> Section {
    let exp = Experiment::of(runs, NAME);
    let f = exp.rows().map(findings);
    render(&exp, f.as_ref())
}

/// The section's HTML from the experiment's state and, where it ran, its findings.
pub fn render(exp: &Experiment<'_>, f: Option<&Findings>) -> Section {
    let mut sec = Section::new(
        "speed",
        "Speed versus accuracy",
        "Which estimator reaches a given error soonest: RMSE against wall time, efficiency \
         ranking, and the time to 1 % relative error?",
    );
    if !exp.render(&mut sec) {
        return sec;
    }
    let Some(f) = f else { return sec };
    let rows: Vec<Vec<String>> = f
        .ranked
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let e = &r.estimate;
            vec![
                (i + 1).to_string(),
                e.estimator.clone(),
                r.replicates.to_string(),
                num(r.efficiency),
                interval(r.efficiency_ci),
                match r.ratio_to_first {
                    Some((x, ci)) => format!("{} {}", num(Some(x)), interval(ci)),
                    None => "1".to_string(),
                },
                num(e.ns_per_sample),
                time_text(r.time_to_1pct),
            ]
        })
        .collect();
    sec.table(
        &[
            "rank".into(),
            "estimator".into(),
            "runs".into(),
            "efficiency 1/(V̄·t̄)".into(),
            "95 % interval".into(),
            "first's efficiency ÷ this (95 %)".into(),
            "ns per sample".into(),
            "time to 1 % relative error (s)".into(),
        ],
        &rows,
    );
    sec.para(
        "Efficiency is over the repeated runs at the largest sample count: the mean \
         per-sample variance V̄ and the mean time per sample t̄, each with a Student t \
         interval over the runs at the Šidák level √0.95, multiplied end by end (the \
         timing interval is what run-to-run timing noise adds). The ratio column divides \
         the first's efficiency by each one's, its two work intervals each at √0.95. The \
         time to 1 % is rel_variance/0.01² samples at t̄, given only within 2× of the \
         estimator's measured times; outside, the nearest measured run is shown instead.",
    );
    if let Some(r) = f.ranked.first() {
        sec.answer(&format!(
            "Most efficient at the largest sample count: {} (efficiency {}, 95 % interval {}).",
            r.estimate.estimator,
            num(r.efficiency),
            interval(r.efficiency_ci)
        ));
    }
    sec
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::points::stream::{batch_rng, uniform};
    use crate::report::rows::ResultRow;
    use crate::stats::sidak::binomial_band;

    fn estimate(name: &str, samples: u64, variance: f64, ns: f64) -> ResultRow {
        ResultRow::Estimate(EstimateRow {
            estimator: name.into(),
            samples,
            variance: Some(variance),
            rel_variance: Some(variance / 4.0),
            ns_per_sample: Some(ns),
            seconds: Some(ns * 1e-9 * samples as f64),
            ..EstimateRow::default()
        })
    }

    /// Five runs at the largest count (variances `v·(1 ± 1 %)`, times `ns·(1 ± 10 %)`): the
    /// efficiency is `1/(V̄·t̄)`, ranked highest first, its interval holds it, and the ratio
    /// of the first to the second holds `(2·20)/(1·10) = 4`; an estimator with one run has
    /// an efficiency but no interval.
    #[test]
    fn largest_sample_count_of_each_estimator_ranked_with_intervals() {
        let mut rows = vec![estimate("light-area", 100, 9.0, 10.0)];
        for k in 0..5 {
            let f = [-2.0, -1.0, 0.0, 1.0, 2.0][k];
            rows.push(estimate(
                "light-area",
                1000,
                1.0 + 0.01 * f,
                10.0 * (1.0 + 0.1 * f),
            ));
            rows.push(estimate(
                "uniform-hemisphere",
                1000,
                2.0 * (1.0 - 0.01 * f),
                20.0 * (1.0 - 0.1 * f),
            ));
        }
        rows.push(estimate("mis-balance", 1000, 0.0, 5.0));
        let f = findings(&Rows {
            rows,
            non_finite: 0,
        });
        let got: Vec<&str> = f
            .ranked
            .iter()
            .map(|r| r.estimate.estimator.as_str())
            .collect();
        assert_eq!(got, ["light-area", "uniform-hemisphere", "mis-balance"]);
        let first = &f.ranked[0];
        assert_eq!(first.replicates, 5);
        assert!((first.efficiency.unwrap() - 1e8).abs() < 1e-4);
        assert!(first.efficiency_ci.unwrap().contains(1e8));
        let (ratio, ci) = f.ranked[1].ratio_to_first.unwrap();
        assert!((ratio - 4.0).abs() < 1e-12, "{ratio}");
        let ci = ci.unwrap();
        assert!(ci.contains(4.0) && ci.lo > 1.0, "{ci:?}");
        assert_eq!(
            (f.ranked[2].efficiency, f.ranked[2].efficiency_ci),
            (None, None)
        );
    }

    /// The time to 1 % against measured times 1 ms … 1 s: 0.5 s is given, 2.5 ms and
    /// 1.9 s are within 2×; 0.4 ms is below (the shortest run's relative error shown) and
    /// 2.1 s beyond. A rule that extrapolates without limit would give all of them.
    #[test]
    fn time_to_one_percent_is_not_extrapolated_beyond_twice_the_measured_range() {
        let runs = [(1000u64, 1e-3, 0.04), (1_000_000, 1.0, 0.04)];
        // rel_variance/1e-4·t = total.
        let at = |total: f64| time_to_target(1e-4, total, &runs);
        assert_eq!(at(0.5), TimeToTarget::Within(0.5));
        assert_eq!(at(2.5e-3), TimeToTarget::Within(2.5e-3));
        assert_eq!(at(1.9), TimeToTarget::Within(1.9));
        assert_eq!(
            at(4e-4),
            TimeToTarget::Below {
                rel_std_error: (0.04f64 / 1000.0).sqrt(),
                seconds: 1e-3
            }
        );
        assert!(matches!(at(2.1), TimeToTarget::Above { seconds: 1.0, .. }));
        assert_eq!(time_to_target(1e-4, 1.0, &[]), TimeToTarget::Unknown);
    }

    /// Coverage of the ratio of two efficiencies from 5 repeated runs each, against the
    /// known ratio 4 (seed `0x5eed_5bed`, 1000 simulated pairs): variances with 1 % and
    /// times with 10 % run-to-run noise. The misses must stay at or under the top of the
    /// central 99 % band of Binomial(1000, 0.05) (α = 0.005 one-sided per check, two
    /// checks). The wrong rule, the same ratio with the times taken as exact (variance
    /// intervals only), misses about 60 % and must exceed it.
    #[test]
    fn ratio_interval_covers_and_times_taken_as_exact_do_not() {
        const M: u64 = 1000;
        let (_, limit) = binomial_band(M, 0.05, 0.99);
        let mut rng = batch_rng(0x5eed_5bed, 0);
        let mut normal = || {
            let (u1, u2) = (1.0 - uniform(&mut rng), uniform(&mut rng));
            (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
        };
        let (mut miss, mut miss_wrong) = (0u64, 0u64);
        let part = sidak_level(LEVEL, 2);
        for _ in 0..M {
            let mut reps = |v: f64, t: f64| -> (Vec<f64>, Vec<f64>) {
                (0..5)
                    .map(|_| (v * (1.0 + 0.01 * normal()), t * (1.0 + 0.1 * normal())))
                    .unzip()
            };
            let (va, ta) = reps(2.0, 2e-8);
            let (vb, tb) = reps(1.0, 1e-8);
            let wa = replicate_work(&va, &ta, part).unwrap().1;
            let wb = replicate_work(&vb, &tb, part).unwrap().1;
            miss += u64::from(!ratio_ci(wa, wb).unwrap().contains(4.0));
            let mean = |x: &[f64]| x.iter().sum::<f64>() / x.len() as f64;
            let (_, cva) = mean_ci(&va, part).unwrap();
            let (_, cvb) = mean_ci(&vb, part).unwrap();
            let scale = |c: Interval, t: f64| Interval {
                lo: c.lo * t,
                hi: c.hi * t,
            };
            let wrong = ratio_ci(scale(cva, mean(&ta)), scale(cvb, mean(&tb))).unwrap();
            miss_wrong += u64::from(!wrong.contains(4.0));
        }
        assert!(miss <= limit, "{miss} misses of {M}, limit {limit}");
        assert!(
            miss_wrong > limit,
            "wrong rule: {miss_wrong} misses of {M}, limit {limit}"
        );
    }
}
