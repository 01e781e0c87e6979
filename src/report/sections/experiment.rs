//! What every experiment-backed section shows first: the experiment's state (not yet
//! measured, failed, or done), then for a done run its question, its figures with their
//! fitted power laws, and a link to its `results.csv`.

use crate::experiment::Outcome;
use crate::experiment::figure::{CurveFit, fit_text};
use crate::experiment::spec::CellKind;
use crate::plot::escape;
use crate::report::page::{Section, table};
use crate::report::rows::{Rows, RowsError};
use crate::report::{Runs, Status};

/// The state of one experiment, as its section shows it.
#[derive(Debug, Clone)]
pub enum Experiment<'a> {
    /// No experiment of that name is shipped.
    Unknown {
        /// The name asked for.
        name: &'a str,
    },
    /// Nothing of it could run in this build.
    NotMeasured {
        /// Its name.
        name: &'a str,
        /// Why.
        why: &'a str,
    },
    /// A cell failed.
    Failed {
        /// Its name.
        name: &'a str,
        /// The failing cell and error.
        message: &'a str,
    },
    /// It ran.
    Done(Done<'a>),
}

/// A run that completed.
#[derive(Debug, Clone)]
pub struct Done<'a> {
    /// The experiment's name (its folder).
    pub name: &'a str,
    /// Sweep kinds left out because their subcommand does not exist in this build.
    pub missing: &'a [CellKind],
    /// The run (spec, figures with fits, counts).
    pub outcome: &'a Outcome,
    /// Its rows, typed, or why they could not be read.
    pub rows: Result<&'a Rows, &'a RowsError>,
}

impl<'a> Experiment<'a> {
    /// The experiment `name` of `runs`.
    pub fn of(runs: &'a Runs, name: &'a str) -> Experiment<'a> {
        let Some(run) = runs.get(name) else {
            return Experiment::Unknown { name };
        };
        match &run.status {
            Status::NotMeasured(why) => Experiment::NotMeasured { name, why },
            Status::Failed(message) => Experiment::Failed { name, message },
            Status::Done {
                outcome,
                missing,
                rows,
            } => Experiment::Done(Done {
                name,
                missing,
                outcome,
                rows: rows.as_ref(),
            }),
        }
    }

    /// The completed run, if it ran.
    pub fn done(&self) -> Option<&Done<'a>> {
        match self {
            Experiment::Done(d) => Some(d),
            _ => None,
        }
    }

    /// The typed rows of a completed run whose rows could be read.
    pub fn rows(&self) -> Option<&'a Rows> {
        self.done().and_then(|d| d.rows.ok())
    }

    /// Appends the experiment's state to `sec`; `true` when the section's own findings
    /// follow (the run completed and its rows were read).
    pub fn render(&self, sec: &mut Section) -> bool {
        let d = match self {
            Experiment::Unknown { name } => {
                sec.not_measured(name, "no such experiment is shipped");
                return false;
            }
            Experiment::NotMeasured { name, why } => {
                sec.not_measured(&format!("experiment {name}"), why);
                return false;
            }
            Experiment::Failed { name, message } => {
                failed(sec, &format!("Experiment {name} failed:"), message);
                return false;
            }
            Experiment::Done(d) => d,
        };
        let name = d.name;
        for k in d.missing {
            sec.not_measured(
                &format!("the {} sweeps of {name}", k.name()),
                &format!("`mclab {}` does not exist in this build yet", k.name()),
            );
        }
        sec.para(&d.outcome.spec.question);
        for f in &d.outcome.figures {
            if f.table.rows.is_empty() {
                continue; // its sweeps did not run (said above)
            }
            sec.figure(&format!("{name}/{}", f.file), &f.title);
            let spec_fig = d.outcome.spec.figures.iter().find(|g| g.name == f.name);
            let x_name = spec_fig.map(|g| g.x.as_str()).unwrap_or("x");
            if !f.hidden.is_empty() {
                let items: Vec<String> = f
                    .hidden
                    .iter()
                    .map(|h| match h.x {
                        Some(x) => format!(
                            "{} at {x_name} = {}: {}",
                            h.group,
                            crate::plot::short_number(x),
                            h.why
                        ),
                        None => format!("{}: {}", h.group, h.why),
                    })
                    .collect();
                sec.para(&format!(
                    "Not drawn in this figure: {} point(s): {}.",
                    f.hidden.len(),
                    items.join("; ")
                ));
            }
            if !f.fits.is_empty() {
                let (header, rows) = fits_cells(&f.title, x_name, &f.fits);
                sec.table(&header, &rows);
            }
        }
        sec.html(&format!(
            "<p>Data: <a href=\"{n}/results.csv\">{n}/results.csv</a> ({} cells, {} rows, \
             {:.1} s).</p>\n",
            d.outcome.cells,
            d.outcome.table.rows.len(),
            d.outcome.seconds,
            n = escape(name)
        ));
        match d.rows {
            Ok(_) => true,
            Err(e) => {
                failed(
                    sec,
                    &format!("The results of {name} could not be read:"),
                    &e.to_string(),
                );
                false
            }
        }
    }
}

fn failed(sec: &mut Section, what: &str, why: &str) {
    sec.html(&format!(
        "<p class=\"failed\"><b>{}</b> {}</p>\n",
        escape(what),
        escape(why)
    ));
}

/// The figure's fits: curve, regime and window, points used and left out (why), the
/// measured slope with its interval, the slope of the drawn theory curve on the same points (where the figure draws one) and whether the
/// interval holds it.
pub fn fits_table(title: &str, x: &str, fits: &[CurveFit]) -> String {
    let (header, rows) = fits_cells(title, x, fits);
    table(&header, &rows)
}

/// The header and cells of [`fits_table`].
pub fn fits_cells(title: &str, x: &str, fits: &[CurveFit]) -> (Vec<String>, Vec<Vec<String>>) {
    let rows: Vec<Vec<String>> = fits
        .iter()
        .map(|f| {
            let window = f.regime.window_text(x);
            let left_out = if f.left_out.is_empty() {
                "none".to_string()
            } else {
                let mut whys: Vec<String> = Vec::new();
                for l in &f.left_out {
                    let w = l.why.split(": ").next().unwrap_or(&l.why).to_string();
                    if !whys.contains(&w) {
                        whys.push(w);
                    }
                }
                format!("{} ({})", f.left_out.len(), whys.join("; "))
            };
            vec![
                f.group.clone(),
                if f.regime.name.is_empty() {
                    window
                } else {
                    format!("{} ({window})", f.regime.name)
                },
                f.used.len().to_string(),
                left_out,
                match &f.fit {
                    Some(fit) => fit_text(fit),
                    None => "not fitted: fewer than 2 usable points".to_string(),
                },
                f.theory
                    .map(|t| format!("{:.3}", t.slope))
                    .unwrap_or_else(|| "no theory curve".to_string()),
                match f.agrees_with_theory() {
                    Some(true) => "yes".to_string(),
                    Some(false) => "no".to_string(),
                    None => "—".to_string(),
                },
            ]
        })
        .collect();
    (
        vec![
            format!("{title}: curve"),
            "fit window".into(),
            "points fitted".into(),
            "left out (why)".into(),
            "fitted power law (95 % interval)".into(),
            "slope of the theory curve on the same points".into(),
            "interval holds it".into(),
        ],
        rows,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::results::Table;
    use crate::experiment::runner::Size;
    use crate::experiment::spec::Spec;

    fn outcome() -> Outcome {
        let spec = Spec::from_toml_str(
            "name = \"toy\"\ntitle = \"Toy\"\nquestion = \"Q?\"\nseed = 1\n\
             [[sweep]]\ncase = \"power\"\nestimators = \"uniform\"\nsamples = [10]\n",
        )
        .unwrap();
        Outcome {
            spec,
            size: Size::Quick,
            table: Table::default(),
            figures: vec![],
            cells: 3,
            seconds: 0.5,
        }
    }

    #[test]
    fn unreadable_rows_are_said_and_stop_the_section() {
        let o = outcome();
        let err = RowsError::MissingColumn {
            row: 2,
            column: "samples".into(),
        };
        let exp = Experiment::Done(Done {
            name: "toy",
            missing: &[CellKind::Render],
            outcome: &o,
            rows: Err(&err),
        });
        let mut sec = Section::new("s", "S", "?");
        assert!(!exp.render(&mut sec));
        assert!(
            sec.body.contains("the render sweeps of toy"),
            "{}",
            sec.body
        );
        assert!(sec.body.contains("<p>Q?</p>"), "{}", sec.body);
        assert!(
            sec.body.contains("(3 cells, 0 rows, 0.5 s)"),
            "{}",
            sec.body
        );
        assert!(
            sec.body
                .contains("could not be read:</b> row 2 has no column `samples`"),
            "{}",
            sec.body
        );
        let rows = Rows::default();
        let ok = Experiment::Done(Done {
            name: "toy",
            missing: &[],
            outcome: &o,
            rows: Ok(&rows),
        });
        assert!(ok.render(&mut Section::new("s", "S", "?")));
        let mut sec = Section::new("s", "S", "?");
        assert!(
            !Experiment::Failed {
                name: "toy",
                message: "cell 3: boom"
            }
            .render(&mut sec)
        );
        assert!(
            sec.body
                .contains("<b>Experiment toy failed:</b> cell 3: boom")
        );
    }
}
