//! Tables whose columns are fields of typed rows, each shown only when some row has it
//! (as `results.csv` leaves a column empty where a row has no value).

use crate::experiment::results::Value;
use crate::report::page::{Section, num, table};

/// One column: its header (the `results.csv` column it shows) and its value in a row.
pub type Column<R> = (&'static str, fn(&R) -> Option<Value>);

/// A table of `rows` with the `columns` some row has a value for; a number is shown by
/// [`num`], a missing value as `—`.
pub fn columns_table<R>(rows: &[&R], columns: &[Column<R>]) -> String {
    let (header, body) = columns_cells(rows, columns);
    table(&header, &body)
}

/// [`columns_table`] appended to `sec` with its CSV ([`Section::table`]).
pub fn add_columns_table<R>(sec: &mut Section, rows: &[&R], columns: &[Column<R>]) {
    let (header, body) = columns_cells(rows, columns);
    sec.table(&header, &body);
}

/// The header and cells of [`columns_table`].
pub fn columns_cells<R>(rows: &[&R], columns: &[Column<R>]) -> (Vec<String>, Vec<Vec<String>>) {
    let header: Vec<String> = columns.iter().map(|(h, _)| h.to_string()).collect();
    let cells: Vec<Vec<Option<Value>>> = rows
        .iter()
        .map(|r| columns.iter().map(|(_, value)| value(r)).collect())
        .collect();
    values_cells(&header, &cells)
}

/// A table of `cells` (a row each, a value per `header` column) with the columns some row
/// has a value for; a number is shown by [`num`], a missing value as `—`.
pub fn values_table(header: &[String], cells: &[Vec<Option<Value>>]) -> String {
    let (header, body) = values_cells(header, cells);
    table(&header, &body)
}

/// The header and cells of [`values_table`].
pub fn values_cells(
    header: &[String],
    cells: &[Vec<Option<Value>>],
) -> (Vec<String>, Vec<Vec<String>>) {
    let present: Vec<usize> = (0..header.len())
        .filter(|&k| cells.iter().any(|r| r.get(k).is_some_and(Option::is_some)))
        .collect();
    let body: Vec<Vec<String>> = cells
        .iter()
        .map(|r| {
            present
                .iter()
                .map(|&k| match r.get(k).cloned().flatten() {
                    Some(Value::Num(x)) => num(Some(x)),
                    Some(v) => v.text(),
                    None => "—".into(),
                })
                .collect()
        })
        .collect();
    (present.iter().map(|&k| header[k].clone()).collect(), body)
}

/// A number as a table value.
pub fn number(x: Option<f64>) -> Option<Value> {
    x.map(Value::Num)
}

/// A text as a table value.
pub fn text(s: &str) -> Option<Value> {
    Some(Value::Text(s.to_string()))
}

/// A count as a table value.
pub fn count(n: u64) -> Option<Value> {
    Some(Value::Num(n as f64))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_no_row_has_are_left_out_and_gaps_are_dashes() {
        let rows = [(1.5, None), (2.0, Some(3.0))];
        let refs: Vec<&(f64, Option<f64>)> = rows.iter().collect();
        let t = columns_table(
            &refs,
            &[
                ("x", |r| number(Some(r.0))),
                ("y", |r| number(r.1)),
                ("z", |_| None),
            ],
        );
        assert!(t.contains("<th>x</th><th>y</th></tr>"), "{t}");
        assert!(t.contains("<td>1.5</td><td>—</td>"), "{t}");
        assert!(!t.contains("<th>z</th>"), "{t}");
    }
}
