//! Equal-time renders: each integrator's samples per pixel chosen from its measured speed so
//! that every render takes about the same wall time, with intervals from the timing.
//!
//! The speeds come from the equal-samples renders of `shadow-images`: each render is timed
//! pass by pass ([`crate::tracer::passes`]), and its seconds per spp `sᵢ` is the passes'
//! ratio estimate `pixels·Σs/Σn` (the render's time over its spp where it has no passes),
//! at the largest spp each integrator was rendered with. The reference integrator is
//! hemisphere (uniform hemisphere sampling, the first estimator of the Path tracing
//! lecture), or the first render's where there is none; the target time is its passes'
//! time `T = s_ref·spp_ref`, and integrator `i` gets `sppᵢ = max(1, round(T/sᵢ))`.
//!
//! # Intervals
//!
//! Each `sᵢ` has the Student t interval of a ratio estimate from its render's passes as
//! timing replicates (Cochran 1977, ch. 6; [`crate::stats::efficiency::TimePieces`]), at
//! the Šidák level `√0.95` ([`timing_level`]). The spp ratio `ρᵢ = sppᵢ/spp_ref =
//! s_ref/sᵢ` is a ratio of two independent timings (two renders, timed separately), so
//! `[s_ref,lo/sᵢ,hi, s_ref,hi/sᵢ,lo]` covers it with probability at least `√0.95² = 0.95`
//! (Šidák 1967: a rectangle of independent intervals covers with the product of their
//! levels; [`crate::stats::efficiency::ratio_ci`]), and the equal-time spp
//! `spp_ref·ρᵢ` carries `spp_ref` times that interval. The reference's own ratio is
//! exactly one. A render with fewer than five passes has no interval (shown as such).
//! Because the spp are computed from timings, they differ from run to run and machine to
//! machine: the plan is written beside the renders (`plan.csv`) and shown on the page and
//! in the manifest.
//!
//! # Example
//!
//! ```
//! use mclab::report::equal_time::plan;
//! use mclab::report::rows::RenderRow;
//! let renders: Vec<RenderRow> = [("hemisphere", 1.0), ("mis", 2.0)]
//!     .iter()
//!     .map(|&(name, secs)| RenderRow {
//!         integrator: name.into(),
//!         spp: 100,
//!         seconds: Some(secs),
//!         ..RenderRow::default()
//!     })
//!     .collect();
//! let p = plan(&renders).unwrap();
//! assert_eq!(p.target_seconds, 1.0);
//! assert_eq!(p.entries[1].spp, 50); // mis is twice as slow per sample
//! assert_eq!(p.entries[1].ratio, 0.5);
//! assert_eq!(p.entries[1].ratio_ci, None); // no timed passes: no interval
//! ```

use crate::experiment::spec::{CellKind, Spec, Sweep};
use crate::report::rows::RenderRow;
use crate::stats::efficiency::{ratio_ci, sidak_level};
use crate::stats::variance_ci::Interval;

/// The seed of the equal-time renders (distinct from the equal-samples renders').
pub const EQUAL_TIME_SEED: u64 = 0x5eed_000b;

/// The folder (experiment name) of the equal-time renders.
pub const NAME: &str = "shadow-images-equal-time";

/// The joint level of an integrator's spp ratio and spp interval.
pub const LEVEL: f64 = 0.95;

/// The level of each seconds-per-spp interval: Šidák's `√LEVEL` ([`sidak_level`]), two
/// independent timings per ratio.
pub fn timing_level() -> f64 {
    sidak_level(LEVEL, 2)
}

/// The render each integrator's speed was measured on, and the spp it gets.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanEntry {
    /// The integrator.
    pub integrator: String,
    /// Samples per pixel of the render its speed was measured on.
    pub pilot_spp: u64,
    /// That render's measured time, seconds.
    pub pilot_seconds: f64,
    /// Seconds per spp `sᵢ` of that render (its passes' ratio estimate).
    pub per_spp: f64,
    /// The interval of `sᵢ` at [`timing_level`], where the render has five passes or more.
    pub per_spp_ci: Option<Interval>,
    /// The spp it gets for the target time.
    pub spp: u64,
    /// `s_ref/sᵢ`: its spp over the reference integrator's, unrounded.
    pub ratio: f64,
    /// The interval of `ratio` at [`LEVEL`].
    pub ratio_ci: Option<Interval>,
    /// The interval of the equal-time spp, `spp_ref·ratio_ci`, at [`LEVEL`].
    pub spp_ci: Option<Interval>,
}

impl PlanEntry {
    /// Measured seconds per sample per pixel.
    pub fn seconds_per_spp(&self) -> f64 {
        self.per_spp
    }
}

/// The equal-time plan.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// The target wall time per render, seconds: the reference's `s_ref·spp_ref`.
    pub target_seconds: f64,
    /// The integrator whose measured time is the target.
    pub reference: String,
    /// One entry per integrator, in first-seen order.
    pub entries: Vec<PlanEntry>,
}

/// The plan from the equal-samples renders (integrator, spp, measured seconds and passes);
/// `None` without a timed render.
pub fn plan<'a>(renders: impl IntoIterator<Item = &'a RenderRow>) -> Option<Plan> {
    let mut entries: Vec<PlanEntry> = Vec::new();
    for r in renders {
        let (spp, Some(secs), Some(per_spp)) = (r.spp, r.seconds, r.seconds_per_spp()) else {
            continue;
        };
        if !(spp >= 1 && secs.is_finite() && secs > 0.0) {
            continue;
        }
        let e = PlanEntry {
            integrator: r.integrator.clone(),
            pilot_spp: spp,
            pilot_seconds: secs,
            per_spp,
            per_spp_ci: r.seconds_per_spp_ci(timing_level()),
            spp: 0,
            ratio: 1.0,
            ratio_ci: None,
            spp_ci: None,
        };
        match entries.iter_mut().find(|x| x.integrator == e.integrator) {
            Some(x) if x.pilot_spp < e.pilot_spp => *x = e,
            Some(_) => {}
            None => entries.push(e),
        }
    }
    let reference = entries
        .iter()
        .find(|e| e.integrator == "hemisphere")
        .or(entries.first())?
        .clone();
    let target_seconds = reference.per_spp * reference.pilot_spp as f64;
    for e in &mut entries {
        let spp = (target_seconds / e.per_spp).round();
        e.spp = if spp.is_finite() {
            spp.clamp(1.0, u32::MAX as f64) as u64
        } else {
            1
        };
        let own = e.integrator == reference.integrator;
        e.ratio = if own {
            1.0
        } else {
            reference.per_spp / e.per_spp
        };
        e.ratio_ci = if own {
            Some(Interval { lo: 1.0, hi: 1.0 })
        } else {
            reference
                .per_spp_ci
                .zip(e.per_spp_ci)
                .and_then(|(a, b)| ratio_ci(a, b))
        };
        let k = reference.pilot_spp as f64;
        e.spp_ci = e.ratio_ci.map(|c| Interval {
            lo: k * c.lo,
            hi: k * c.hi,
        });
    }
    Some(Plan {
        target_seconds,
        reference: reference.integrator,
        entries,
    })
}

/// The equal-time experiment: `base`'s first render sweep (scene, camera) once per
/// integrator at its planned spp; run it at the default size (the spp are final).
pub fn spec(plan: &Plan, base: &Spec) -> Option<Spec> {
    let sweep = base.sweeps.iter().find(|s| s.kind == CellKind::Render)?;
    Some(Spec {
        name: NAME.to_string(),
        title: format!("{} at equal time", base.title),
        question: format!(
            "Rendered for about the same wall time each ({:.3} s, the {} render's): how noisy \
             is each integrator?",
            plan.target_seconds, plan.reference
        ),
        seed: EQUAL_TIME_SEED,
        repetitions: 1,
        parallel: false,
        sweeps: plan
            .entries
            .iter()
            .map(|e| Sweep {
                estimators: vec![e.integrator.clone()],
                samples: vec![e.spp],
                ..sweep.clone()
            })
            .collect(),
        figures: Vec::new(),
    })
}

/// The plan's CSV columns: `integrator,pilot_spp,pilot_seconds,seconds_per_spp,
/// target_seconds,spp`, then the intervals: `seconds_per_spp_lo,seconds_per_spp_hi` (at
/// [`timing_level`]), `ratio,ratio_lo,ratio_hi` (the spp over the reference's, at
/// [`LEVEL`]), `spp_lo,spp_hi` (at [`LEVEL`]); an interval's cells are empty where it has
/// none.
pub const PLAN_COLUMNS: &str = "integrator,pilot_spp,pilot_seconds,seconds_per_spp,\
target_seconds,spp,seconds_per_spp_lo,seconds_per_spp_hi,ratio,ratio_lo,ratio_hi,spp_lo,spp_hi";

/// The plan as CSV ([`PLAN_COLUMNS`]).
pub fn plan_csv(plan: &Plan) -> String {
    let ends = |ci: Option<Interval>| match ci {
        Some(c) => format!("{},{}", c.lo, c.hi),
        None => ",".to_string(),
    };
    let mut s = format!("{PLAN_COLUMNS}\n");
    for e in &plan.entries {
        s.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{}\n",
            e.integrator,
            e.pilot_spp,
            e.pilot_seconds,
            e.seconds_per_spp(),
            plan.target_seconds,
            e.spp,
            ends(e.per_spp_ci),
            e.ratio,
            ends(e.ratio_ci),
            ends(e.spp_ci),
        ));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::points::stream::uniform;
    use crate::stats::sidak::{binomial_band, sidak_alpha};
    use rand::SeedableRng;
    use rand_xoshiro::Xoshiro256PlusPlus;

    /// A standard normal deviate by Box–Muller (`u₁ ∈ (0, 1]`).
    fn normal(rng: &mut Xoshiro256PlusPlus) -> f64 {
        let (u1, u2) = (1.0 - uniform(rng), uniform(rng));
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }

    /// A pilot render of a 64 × 64 image at `spp` whose passes (those the tracer cuts:
    /// [`crate::tracer::passes::passes`] over its 16 tiles) take `pixels·spp·s·(1 + σ·z)`
    /// seconds, `z` standard normal: a render of true seconds per spp `s` with timing noise.
    fn pilot(rng: &mut Xoshiro256PlusPlus, name: &str, spp: u64, s: f64, sigma: f64) -> RenderRow {
        use crate::tracer::tiling::{SPP_BATCH, batch_count};
        let px = 64 * 64;
        let tiles = 16;
        let mut pieces = Vec::new();
        for p in crate::tracer::passes::passes(batch_count(spp), tiles) {
            let per_pixel: u64 = p
                .batches
                .clone()
                .map(|b| (spp - b * SPP_BATCH).min(SPP_BATCH))
                .sum();
            let n = per_pixel * px / p.groups as u64;
            let secs = n as f64 / px as f64 * s * (1.0 + sigma * normal(rng));
            pieces.push((n, secs));
        }
        RenderRow {
            integrator: name.into(),
            spp,
            seconds: Some(pieces.iter().map(|p| p.1).sum()),
            pixels: Some(px),
            pieces,
            ..RenderRow::default()
        }
    }

    /// Whether the plan's spp interval, and the rule that takes the timings as exact (the
    /// spp known but for its rounding, `[spp − ½, spp + ½]`), cover the true equal-time
    /// spp `spp_ref·s_ref/s` of `mis` (`s_ref = 2·10⁻³`, `s = 5·10⁻³` s per spp: 40 at
    /// `spp_ref = 100`).
    fn covers(rng: &mut Xoshiro256PlusPlus, spp: u64, sigma: f64) -> (bool, bool) {
        let (s_ref, s) = (2e-3, 5e-3);
        let truth = spp as f64 * s_ref / s;
        let rows = [
            pilot(rng, "hemisphere", spp, s_ref, sigma),
            pilot(rng, "mis", spp, s, sigma),
        ];
        let p = plan(&rows).unwrap();
        let e = &p.entries[1];
        let planned = e.spp_ci.is_some_and(|ci| ci.contains(truth));
        let exact = (truth - e.spp as f64).abs() <= 0.5;
        (planned, exact)
    }

    /// Coverage of the equal-time spp interval against a known answer, α fixed before the
    /// run: over `M = 1000` simulated pilot pairs (seed `0x5eed_e7a1`) the misses must stay
    /// at or under the upper end of the central band of Binomial(M, 0.05) at level
    /// `1 − 2α_c`, a one-sided `α_c = 1 − 0.99^(1/3)` per check (Šidák over the 3 checks:
    /// family α = 0.01).
    /// The rule is tested on 100-spp pilots (7 passes of whole batches, ±5 % per pass) and
    /// 16-spp pilots (one batch, 8 passes over tile groups, ±20 % per pass); it is
    /// conservative by construction (a rectangle of two √0.95 intervals), so only too many
    /// misses fail. The planted wrong rule, timings taken as exact (the interval of the
    /// rounding alone), covers about a third of the time at 100 spp: caught at `M = 100`
    /// already (checked) and at `M = 1000`.
    #[test]
    fn equal_time_spp_interval_covers_and_exact_timings_do_not() {
        const SEED: u64 = 0x5eed_e7a1;
        const M: u64 = 1000;
        let per_check = sidak_alpha(0.01, 3);
        let (_, limit) = binomial_band(M, 0.05, 1.0 - 2.0 * per_check);
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(SEED);
        let mut miss = [[0u64; 2]; 2];
        for (k, &(spp, sigma)) in [(100u64, 0.05), (16, 0.2)].iter().enumerate() {
            for _ in 0..M {
                let (planned, exact) = covers(&mut rng, spp, sigma);
                miss[k][0] += u64::from(!planned);
                miss[k][1] += u64::from(!exact);
            }
        }
        eprintln!(
            "misses of {M} (planned, exact timings) at 100 and 16 spp: {miss:?}, limit {limit}"
        );
        assert!(
            miss[0][0] <= limit && miss[1][0] <= limit,
            "planned interval misses {:?} of {M}, limit {limit}",
            [miss[0][0], miss[1][0]]
        );
        assert!(
            miss[0][1] > limit,
            "exact-timing rule misses {} of {M}, limit {limit}",
            miss[0][1]
        );
        let (_, limit100) = binomial_band(100, 0.05, 1.0 - 2.0 * per_check);
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(SEED);
        let caught = (0..100).filter(|_| !covers(&mut rng, 100, 0.05).1).count() as u64;
        eprintln!("exact-timing rule: {caught} misses of 100, limit {limit100}");
        assert!(
            caught > limit100,
            "{caught} misses of 100, limit {limit100}"
        );
    }

    /// The plan's intervals by hand: the reference's ratio is exactly 1, another's is the
    /// ratio of the two timing intervals end by end, the spp interval `spp_ref` times it;
    /// a pilot with four passes has none.
    #[test]
    fn plan_intervals_by_hand() {
        let timed = |name: &str, per: [f64; 5]| RenderRow {
            integrator: name.into(),
            spp: 100,
            seconds: Some(per.iter().sum()),
            pixels: Some(100),
            pieces: per.iter().map(|&s| (200, s)).collect(),
            ..RenderRow::default()
        };
        let rows = [
            timed("hemisphere", [1.0, 1.1, 0.9, 1.0, 1.0]),
            timed("mis", [2.0, 2.2, 1.8, 2.0, 2.0]),
        ];
        let p = plan(&rows).unwrap();
        let (h, m) = (&p.entries[0], &p.entries[1]);
        assert_eq!(h.ratio_ci, Some(Interval { lo: 1.0, hi: 1.0 }));
        assert_eq!((h.per_spp, m.per_spp), (0.5, 1.0));
        let (a, b) = (h.per_spp_ci.unwrap(), m.per_spp_ci.unwrap());
        assert_eq!(a, rows[0].seconds_per_spp_ci(timing_level()).unwrap());
        let r = m.ratio_ci.unwrap();
        assert_eq!((r.lo, r.hi), (a.lo / b.hi, a.hi / b.lo));
        assert!(r.lo < 0.5 && 0.5 < r.hi && m.ratio == 0.5 && m.spp == 50);
        assert_eq!(
            m.spp_ci.map(|c| (c.lo, c.hi)),
            Some((100.0 * r.lo, 100.0 * r.hi))
        );
        let mut four = rows.clone();
        four[1].pieces.pop();
        let q = plan(&four).unwrap();
        assert_eq!((q.entries[1].ratio_ci, q.entries[1].spp_ci), (None, None));
        let csv = plan_csv(&q);
        assert!(csv.starts_with(PLAN_COLUMNS), "{csv}");
        assert!(csv.lines().nth(2).unwrap().ends_with(",,,,"), "{csv}");
    }

    fn row(name: &str, spp: u64, secs: f64) -> RenderRow {
        RenderRow {
            integrator: name.into(),
            spp,
            seconds: Some(secs),
            ..RenderRow::default()
        }
    }

    #[test]
    fn spp_follow_the_measured_speeds_and_the_largest_render_is_the_pilot() {
        let t = [
            row("light", 100, 0.5),
            row("hemisphere", 100, 0.4),
            row("light", 16, 0.2), // fewer spp: not the pilot
            row("mis", 100, 1.6),
            row("bsdf", 100, 1e-9), // very fast: many spp, finite
        ];
        let p = plan(&t).unwrap();
        assert_eq!(
            (p.reference.as_str(), p.target_seconds),
            ("hemisphere", 0.4)
        );
        let spp: Vec<(String, u64)> = p
            .entries
            .iter()
            .map(|e| (e.integrator.clone(), e.spp))
            .collect();
        assert_eq!(
            spp,
            vec![
                ("light".into(), 80),
                ("hemisphere".into(), 100),
                ("mis".into(), 25),
                ("bsdf".into(), 40_000_000_000u64.min(u32::MAX as u64)),
            ]
        );
        assert_eq!(p.entries[0].pilot_spp, 100);
        let csv = plan_csv(&p);
        assert_eq!(csv.lines().count(), 5);
        assert!(csv.contains("mis,100,1.6,0.016,0.4,25"), "{csv}");
    }

    #[test]
    fn no_timed_render_means_no_plan_and_a_slow_one_gets_one_spp() {
        let mut t: Vec<RenderRow> = Vec::new();
        t.push(row("light", 100, 0.0));
        assert_eq!(plan(&t), None);
        t.push(row("nee", 10, 1.0));
        t.push(row("mis", 10, 1e6));
        let p = plan(&t).unwrap();
        assert_eq!(p.reference, "nee"); // no hemisphere: the first timed render
        assert_eq!(p.entries[1].spp, 1);
    }

    #[test]
    fn the_equal_time_spec_renders_the_base_scene_once_per_integrator_at_its_spp() {
        let base =
            Spec::from_toml_str(include_str!("../../experiments/shadow-images.toml")).unwrap();
        let t = [row("hemisphere", 100, 0.4), row("mis", 100, 1.6)];
        let p = plan(&t).unwrap();
        let s = spec(&p, &base).unwrap();
        assert_eq!(
            (s.name.as_str(), s.seed, s.parallel),
            (NAME, EQUAL_TIME_SEED, false)
        );
        assert_ne!(
            s.seed, base.seed,
            "fresh streams, not the equal-samples renders'"
        );
        let got: Vec<(Vec<String>, Vec<u64>)> = s
            .sweeps
            .iter()
            .map(|w| (w.estimators.clone(), w.samples.clone()))
            .collect();
        assert_eq!(
            got,
            vec![
                (vec!["hemisphere".to_string()], vec![100]),
                (vec!["mis".to_string()], vec![25])
            ]
        );
        for w in &s.sweeps {
            assert_eq!(
                (&w.case, &w.params),
                (&base.sweeps[0].case, &base.sweeps[0].params)
            );
        }
        assert!(s.question.contains("0.400 s"), "{}", s.question);
    }
}
