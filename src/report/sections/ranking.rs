//! Renders ordered by a measured value, lowest first (`light (16 spp) 1.2e-3 < …`).

use crate::report::page::num;
use crate::report::rows::RenderRow;

/// One render's place in a ranking.
#[derive(Debug, Clone, PartialEq)]
pub struct Ranked {
    /// The integrator.
    pub integrator: String,
    /// Its samples per pixel.
    pub spp: u64,
    /// The value ranked by.
    pub value: f64,
}

/// The renders that have a `value`, sorted by it (lowest first; ties keep their order).
pub fn rank<'a>(
    renders: impl IntoIterator<Item = &'a RenderRow>,
    value: impl Fn(&RenderRow) -> Option<f64>,
) -> Vec<Ranked> {
    let mut v: Vec<Ranked> = renders
        .into_iter()
        .filter_map(|r| {
            Some(Ranked {
                integrator: r.integrator.clone(),
                spp: r.spp,
                value: value(r)?,
            })
        })
        .collect();
    v.sort_by(|a, b| a.value.total_cmp(&b.value));
    v
}

/// `a (N spp) x < b (M spp) y`.
pub fn ranking_text(ranked: &[Ranked]) -> String {
    ranked
        .iter()
        .map(|r| format!("{} ({} spp) {}", r.integrator, r.spp, num(Some(r.value))))
        .collect::<Vec<_>>()
        .join(" < ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lowest_first_and_renders_without_a_value_left_out() {
        let r = |name: &str, v: Option<f64>| RenderRow {
            integrator: name.into(),
            spp: 4,
            mean_sample_variance: v,
            ..RenderRow::default()
        };
        let rows = [r("a", Some(2.0)), r("b", None), r("c", Some(0.5))];
        let ranked = rank(&rows, |r| r.mean_sample_variance);
        assert_eq!(ranking_text(&ranked), "c (4 spp) 0.5 < a (4 spp) 2");
    }
}
