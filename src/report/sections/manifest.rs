//! Section 10, the manifest: what produced the report (commit, working tree, machine,
//! seeds, sample counts, wall times), the same as `manifest.json`
//! ([`crate::report::manifest`]).

use crate::experiment::runner::Size;
use crate::report::Runs;
use crate::report::equal_time::EQUAL_TIME_SEED;
use crate::report::manifest::{ExperimentSummary, RunState, experiments};
use crate::report::page::{Section, num};

/// The working tree's state when the report ran.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Tree {
    /// git could not tell.
    Unknown,
    /// No changes outside the report's folder.
    Clean,
    /// These paths differed from the commit.
    Dirty(Vec<String>),
}

/// What the section shows.
#[derive(Debug, Clone)]
pub struct Findings<'a> {
    /// Everything the report ran.
    pub runs: &'a Runs,
    /// The command-line flag of the report's size (`" --quick"`, `""`, `" --full"`).
    pub size_flag: &'static str,
    /// The working tree.
    pub tree: Tree,
    /// One entry per experiment.
    pub experiments: Vec<ExperimentSummary>,
}

/// The findings of `runs`.
pub fn findings(runs: &Runs) -> Findings<'_> {
    Findings {
        runs,
        size_flag: match runs.size {
            Size::Quick => " --quick",
            Size::Default => "",
            Size::Full => " --full",
        },
        tree: match &runs.provenance.dirty {
            None => Tree::Unknown,
            Some(d) if d.is_empty() => Tree::Clean,
            Some(d) => Tree::Dirty(d.clone()),
        },
        experiments: experiments(runs),
    }
}

/// The section.
pub fn section(runs: &Runs) -> Section {
    render(&findings(runs))
}

/// How many changed paths the page lists before `…`.
const LISTED_PATHS: usize = 8;

/// The section's HTML from its findings.
pub fn render(f: &Findings<'_>) -> Section {
    let mut sec = Section::new(
        "manifest",
        "Manifest",
        "What produced this report: commit, machine, seeds, sample counts, wall times.",
    );
    let runs = f.runs;
    let m = &runs.machine;
    let p = &runs.provenance;
    let tree = match &f.tree {
        Tree::Unknown => {
            "unknown: git could not tell whether the working tree had changes".to_string()
        }
        Tree::Clean => {
            "clean: no changes outside the report's folder, so the commit reproduces it".into()
        }
        Tree::Dirty(d) => format!(
            "dirty: {} path(s) differed from the commit ({}{}), so the commit alone does not \
             reproduce this report",
            d.len(),
            d.iter()
                .take(LISTED_PATHS)
                .cloned()
                .collect::<Vec<_>>()
                .join(", "),
            if d.len() > LISTED_PATHS { ", …" } else { "" }
        ),
    };
    sec.para(
        "The code commit is the one checked out when the report ran (the generated report \
         is committed after it). Re-running the command at that commit reproduces every \
         number up to timings (render and sample times, and the equal-time spp chosen from \
         them), which depend on the machine and its load.",
    );
    sec.table(
        &["item".into(), "value".into()],
        &[
            vec![
                "code commit (git HEAD when the report ran)".into(),
                p.commit.clone(),
            ],
            vec!["working tree".into(), tree],
            vec![
                "to reproduce".into(),
                format!(
                    "git checkout {} && cargo run --release -- report{}",
                    p.commit, f.size_flag
                ),
            ],
            vec!["mclab version".into(), env!("CARGO_PKG_VERSION").into()],
            vec!["started".into(), runs.started.clone()],
            vec!["size".into(), runs.size.name().into()],
            vec!["cpu".into(), m.cpu.clone()],
            vec!["logical cores".into(), m.cores.to_string()],
            vec!["rayon threads".into(), m.threads.to_string()],
            vec!["os".into(), m.os.clone()],
            vec!["total wall time (s)".into(), format!("{:.2}", runs.seconds)],
            vec![
                "seed of the hemisphere warp speeds".into(),
                format!("{:#x}", runs.warp_speed_seed),
            ],
            vec![
                "equal-time renders (spp chosen from measured speeds)".into(),
                runs.equal_time.as_ref().map_or("—".to_string(), |e| {
                    format!(
                        "target {} s ({}), seed {:#x}: {}",
                        num(Some(e.target_seconds)),
                        e.reference,
                        EQUAL_TIME_SEED,
                        e.entries
                            .iter()
                            .map(|x| format!("{} {} spp", x.integrator, x.spp))
                            .collect::<Vec<_>>()
                            .join(", ")
                    )
                }),
            ],
            vec![
                "seed of the sampler-health tests".into(),
                runs.health
                    .as_ref()
                    .map_or("—".to_string(), |h| format!("{:#x}", h.seed)),
            ],
        ],
    );
    let rows: Vec<Vec<String>> = f
        .experiments
        .iter()
        .map(|e| {
            let (cells, samples) = match (&e.status, e.cells) {
                (RunState::Ran, Some(c)) => (c.to_string(), e.sample_counts.join(" ")),
                (RunState::NotMeasured(_), _) => ("0".into(), "—".into()),
                _ => ("—".into(), "—".into()),
            };
            vec![
                e.name.clone(),
                format!("{:#x}", e.seed),
                e.repetitions.to_string(),
                cells,
                samples,
                format!("{:.2}", e.seconds),
                e.status.text(),
            ]
        })
        .collect();
    sec.table(
        &[
            "experiment".into(),
            "seed".into(),
            "repetitions (spec)".into(),
            "cells".into(),
            "sample counts".into(),
            "wall time (s)".into(),
            "status".into(),
        ],
        &rows,
    );
    sec.html("<p>The same, for programs: <a href=\"manifest.json\">manifest.json</a>.</p>\n");
    sec
}
