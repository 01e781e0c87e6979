//! Section 7, sampler health (measured in process, [`crate::report::sampler_health`]): the
//! chi-square verdict of every catalog warp, and the sample counts at which deliberately
//! wrong warps are caught.

use crate::report::Runs;
use crate::report::page::Section;
use crate::report::sampler_health::SamplerHealth;

/// What the section shows.
#[derive(Debug, Clone, PartialEq)]
pub struct Findings<'a> {
    /// The verdicts and mutants.
    pub health: &'a SamplerHealth,
    /// Warps that failed.
    pub failed: usize,
    /// The sample counts the mutants were tried at (the first mutant's).
    pub mutant_counts: Vec<u64>,
}

/// The findings of a sampler-health measurement.
pub fn findings(health: &SamplerHealth) -> Findings<'_> {
    Findings {
        health,
        failed: health.verdicts.iter().filter(|v| !v.passed).count(),
        mutant_counts: health
            .mutants
            .first()
            .map(|m| m.trials.iter().map(|t| t.samples).collect())
            .unwrap_or_default(),
    }
}

/// The section.
pub fn section(runs: &Runs) -> Section {
    render(
        runs.health
            .as_ref()
            .map(findings)
            .as_ref()
            .map_err(|e| e.as_str()),
    )
}

/// The section's HTML from its findings, or why the measurement could not run.
pub fn render(f: Result<&Findings<'_>, &str>) -> Section {
    let mut sec = Section::new(
        "sampler-health",
        "Sampler health",
        "Does every warp produce its claimed density (chi-square), and at what sample counts \
         are deliberately wrong warps caught?",
    );
    let f = match f {
        Ok(f) => f,
        Err(e) => {
            sec.not_measured("the chi-square verdicts of the warps", e);
            return sec;
        }
    };
    let h = f.health;
    let rows: Vec<Vec<String>> = h
        .verdicts
        .iter()
        .map(|v| {
            vec![
                v.warp.clone(),
                v.samples.to_string(),
                format!("{:#018x}", v.stream_seed),
                format!("{:.4}", v.p_value),
                format!("{:.2e}", v.alpha),
                if v.passed { "pass" } else { "FAIL" }.to_string(),
            ]
        })
        .collect();
    sec.answer(&format!(
        "{} of {} warps pass the chi-square test at their default parameters (family α = {}, \
         Šidák-corrected per test; seed {:#x}, each warp on its own stream derived from it \
         and its name: `mclab warp-test WARP --seed STREAM` reproduces its p-values).",
        h.verdicts.len() - f.failed,
        h.verdicts.len(),
        h.family_alpha,
        h.seed
    ));
    sec.table(
        &[
            "warp".into(),
            "samples".into(),
            "stream seed".into(),
            "smallest p over binnings".into(),
            "α per test".into(),
            "verdict".into(),
        ],
        &rows,
    );
    let mut header = vec!["mutant".to_string(), "what is wrong".to_string()];
    header.extend(f.mutant_counts.iter().map(|n| format!("p at N = {n}")));
    header.push("caught at N".into());
    let rows: Vec<Vec<String>> = h
        .mutants
        .iter()
        .map(|m| {
            let mut r = vec![m.name.clone(), m.what.clone()];
            r.extend(m.trials.iter().map(|t| {
                let mut c = format!("{:.2e}", t.p_value);
                if t.rejected {
                    c.push_str(" rejected");
                }
                if let Some(f) = &t.failure {
                    c.push_str(&format!(" ({f})"));
                }
                if !t.parent_passed {
                    c.push_str(" — the correct warp failed too");
                }
                c
            }));
            r.push(
                m.caught_at()
                    .map_or("not caught".to_string(), |n| n.to_string()),
            );
            r
        })
        .collect();
    sec.table(&header, &rows);
    sec.html("<div class=\"histograms\">\n");
    for v in &h.verdicts {
        if let Some(fig) = &v.figure {
            sec.figure(
                fig,
                &format!(
                    "{}: observed, expected, (O − E)/√E on the binning drawn; the warped \
                     point cloud and the warped grid",
                    v.warp
                ),
            );
        }
    }
    sec.html("</div>\n");
    sec
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::sampler_health::{MutantResult, Trial, WarpVerdict};

    #[test]
    fn failures_are_counted_and_mutant_columns_follow_the_trials() {
        let verdict = |warp: &str, passed| WarpVerdict {
            warp: warp.into(),
            samples: 1000,
            stream_seed: 7,
            p_value: 0.5,
            alpha: 0.001,
            passed,
            figure: None,
        };
        let trial = |samples, rejected| Trial {
            samples,
            p_value: 0.01,
            rejected,
            failure: None,
            parent_passed: true,
        };
        let h = SamplerHealth {
            verdicts: vec![verdict("a", true), verdict("b", false), verdict("c", true)],
            mutants: vec![MutantResult {
                name: "m".into(),
                what: "wrong".into(),
                trials: vec![trial(10, false), trial(100, true)],
            }],
            seed: 1,
            family_alpha: 0.01,
        };
        let f = findings(&h);
        assert_eq!((f.failed, f.mutant_counts.as_slice()), (1, &[10, 100][..]));
        let html = render(Ok(&f)).body;
        assert!(html.contains("2 of 3 warps pass"), "{html}");
        assert!(html.contains("<td>100</td></tr>"), "caught at 100: {html}");
    }
}
