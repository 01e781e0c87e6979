//! Equal-time renders: each integrator's samples per pixel chosen from its measured speed so
//! that every render takes about the same wall time.
//!
//! The speeds come from the equal-samples renders of `shadow-images` (seconds per sample
//! per pixel, measured inside `mclab render`, at the largest spp each integrator was
//! rendered with). The target time `T` is the hemisphere render's measured time (uniform
//! hemisphere sampling, the first estimator of the Path tracing lecture), or the first
//! render's where there is none; integrator `i` gets
//! `sppᵢ = max(1, round(T / sᵢ))` with `sᵢ` its seconds per spp. Because the spp are
//! computed from timings, they differ from run to run and machine to machine: the plan is
//! written beside the renders (`plan.csv`) and shown on the page and in the manifest.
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
//! ```

use crate::experiment::spec::{CellKind, Spec, Sweep};
use crate::report::rows::RenderRow;

/// The seed of the equal-time renders (distinct from the equal-samples renders').
pub const EQUAL_TIME_SEED: u64 = 0x5eed_000b;

/// The folder (experiment name) of the equal-time renders.
pub const NAME: &str = "shadow-images-equal-time";

/// The render each integrator's speed was measured on, and the spp it gets.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanEntry {
    /// The integrator.
    pub integrator: String,
    /// Samples per pixel of the render its speed was measured on.
    pub pilot_spp: u64,
    /// That render's measured time, seconds.
    pub pilot_seconds: f64,
    /// The spp it gets for the target time.
    pub spp: u64,
}

impl PlanEntry {
    /// Measured seconds per sample per pixel.
    pub fn seconds_per_spp(&self) -> f64 {
        self.pilot_seconds / self.pilot_spp as f64
    }
}

/// The equal-time plan.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// The target wall time per render, seconds.
    pub target_seconds: f64,
    /// The integrator whose measured time is the target.
    pub reference: String,
    /// One entry per integrator, in first-seen order.
    pub entries: Vec<PlanEntry>,
}

/// The plan from the equal-samples renders (integrator, spp, measured seconds); `None`
/// without a timed render.
pub fn plan<'a>(renders: impl IntoIterator<Item = &'a RenderRow>) -> Option<Plan> {
    let mut entries: Vec<PlanEntry> = Vec::new();
    for r in renders {
        let (spp, Some(secs)) = (r.spp, r.seconds) else {
            continue;
        };
        if !(spp >= 1 && secs.is_finite() && secs > 0.0) {
            continue;
        }
        let e = PlanEntry {
            integrator: r.integrator.clone(),
            pilot_spp: spp,
            pilot_seconds: secs,
            spp: 0,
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
    let target_seconds = reference.pilot_seconds;
    for e in &mut entries {
        let spp = (target_seconds / e.seconds_per_spp()).round();
        e.spp = if spp.is_finite() {
            spp.clamp(1.0, u32::MAX as f64) as u64
        } else {
            1
        };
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

/// The plan as CSV: `integrator,pilot_spp,pilot_seconds,seconds_per_spp,target_seconds,spp`.
pub fn plan_csv(plan: &Plan) -> String {
    let mut s =
        String::from("integrator,pilot_spp,pilot_seconds,seconds_per_spp,target_seconds,spp\n");
    for e in &plan.entries {
        s.push_str(&format!(
            "{},{},{},{},{},{}\n",
            e.integrator,
            e.pilot_spp,
            e.pilot_seconds,
            e.seconds_per_spp(),
            plan.target_seconds,
            e.spp
        ));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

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
