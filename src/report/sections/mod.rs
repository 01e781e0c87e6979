//! The report's sections, one file each, in page order. Each section file computes a typed
//! `Findings` value first — the numbers, verdicts, file names and table rows it will show,
//! from the typed rows of its experiment ([`crate::report::rows`]) or the in-process
//! measurements — and only then renders HTML from it (`render`); `section` does both.
//!
//! A section whose experiment could not run says so ("not yet measured") and shows no
//! numbers; every number on the page comes from the run's results.
//!
//! - [`shadow_images`] 1, [`light_size`] 2, [`importance_1d`] 3, [`hemisphere`] 4,
//!   [`speed`] 5, [`convergence`] 6, [`sampler_health`] 7, [`extremes`] 8,
//!   [`limitations`] 9, [`manifest`] 10;
//! - shared parts: [`experiment`] (an experiment's state, figures, fits and data link),
//!   [`gallery`] (renders beside their variance images), [`columns`] (tables of typed
//!   rows), [`ranking`] (renders ordered by a value), [`versus`] (renders against their
//!   references).

pub mod columns;
pub mod convergence;
pub mod experiment;
pub mod extremes;
pub mod gallery;
pub mod hemisphere;
pub mod importance_1d;
pub mod light_size;
pub mod limitations;
pub mod manifest;
pub mod ranking;
pub mod sampler_health;
pub mod shadow_images;
pub mod speed;
pub mod versus;

use crate::report::Runs;
use crate::report::page::page;
use std::path::Path;

/// The whole page for `runs`; `dir` is the folder being built (to check image files, and
/// where each section's files — the CSV of every table — are written).
pub fn render_page(runs: &Runs, dir: &Path) -> Result<String, String> {
    let sections = vec![
        shadow_images::section(runs, dir),
        light_size::section(runs, dir),
        importance_1d::section(runs),
        hemisphere::section(runs, dir),
        speed::section(runs),
        convergence::section(runs),
        sampler_health::section(runs),
        extremes::section(runs, dir),
        limitations::section(runs, dir),
        manifest::section(runs),
    ];
    for (path, text) in sections.iter().flat_map(|s| &s.files) {
        let file = dir.join(path);
        if let Some(parent) = file.parent() {
            crate::output::interrupt::create_dir_all(parent)
                .map_err(|e| format!("{}: {e}", parent.display()))?;
        }
        crate::output::write_atomic(&file, text.as_bytes())
            .map_err(|e| format!("{}: {e}", file.display()))?;
    }
    Ok(page(
        "mclab — Monte Carlo estimator lab: report",
        &format!(
            "Generated {} at size “{}” in {:.1} s. Every number below was measured by this run; \
             sections whose inputs do not exist yet say so.",
            runs.started,
            runs.size.name(),
            runs.seconds
        ),
        &sections,
    ))
}
