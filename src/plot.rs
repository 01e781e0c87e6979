//! Figures as SVG: line and point plots on linear or logarithmic axes, with error bars,
//! legends, labelled axes and dashed theory lines (plotters' SVG backend, no fonts needed).
//!
//! Logarithmic axes are drawn by plotting `log₁₀` of the values on a linear axis and
//! labelling ticks as powers of ten, so every axis combination shares one code path.
//! A measured value that is exactly zero on a logarithmic y axis is drawn as a ▽ on the
//! bottom edge, and `+∞` as a △ on the top edge (counted in the footnote, never as finite
//! points, never joined by lines); other points a logarithmic axis cannot show (negative)
//! and non-finite coordinates are left out and counted. Measured points are drawn filled,
//! or hollow without error bars ([`Mark::Hollow`]: a value whose verdict is `unreliable`),
//! and the line of a curve joins only its consecutive filled points. Legend entries are
//! drawn only for series with a point on the chart.
//!
//! # Example
//!
//! ```
//! use mclab::plot::{Chart, Series};
//! let mut s = Series::new("1/√N", 0);
//! for n in [10.0, 100.0, 1000.0] {
//!     s.push(n, 1.0 / f64::sqrt(n), None);
//! }
//! let chart = Chart { title: "RMSE".into(), x_label: "N (samples)".into(),
//!     y_label: "RMSE".into(), x_log: true, y_log: true, series: vec![s], notes: vec![] };
//! let svg = chart.to_svg(800, 500);
//! assert!(svg.starts_with("<svg") && svg.contains("RMSE"));
//! ```

use plotters::prelude::*;

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    /// Markers joined by a solid line (measurements).
    Measured,
    /// A dashed line without markers (theory).
    Theory,
    /// A thin dotted line without markers (a fitted power law over its window).
    Fit,
}

/// How a measured point is marked.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mark {
    /// A filled circle with its error bar.
    Filled,
    /// A hollow circle without an error bar, not joined to the curve's line: a value the
    /// statistics do not vouch for (verdict `unreliable`).
    Hollow,
}

/// One curve: labelled points with optional `(lo, hi)` error bars.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// The legend text.
    pub label: String,
    /// `(x, y)` points, drawn in order.
    pub points: Vec<(f64, f64)>,
    /// Error bar `(lo, hi)` of each point, if any.
    pub errors: Vec<Option<(f64, f64)>>,
    /// The mark of each point.
    pub marks: Vec<Mark>,
    /// How it is drawn.
    pub style: Style,
    /// Index into the palette (a theory line shares its measurement's colour).
    pub color: usize,
    /// Whether it has a legend entry (when it has a point on the chart).
    pub legend: bool,
}

impl Series {
    /// An empty measured series.
    pub fn new(label: impl Into<String>, color: usize) -> Series {
        Series {
            label: label.into(),
            points: Vec::new(),
            errors: Vec::new(),
            marks: Vec::new(),
            style: Style::Measured,
            color,
            legend: true,
        }
    }

    /// Appends a filled point.
    pub fn push(&mut self, x: f64, y: f64, error: Option<(f64, f64)>) {
        self.push_marked(x, y, error, Mark::Filled);
    }

    /// Appends a point with its mark (a hollow point keeps no error bar).
    pub fn push_marked(&mut self, x: f64, y: f64, error: Option<(f64, f64)>, mark: Mark) {
        self.points.push((x, y));
        self.errors
            .push(if mark == Mark::Hollow { None } else { error });
        self.marks.push(mark);
    }

    fn mark(&self, i: usize) -> Mark {
        self.marks.get(i).copied().unwrap_or(Mark::Filled)
    }
}

/// A chart: axes, labels and series.
#[derive(Debug, Clone, PartialEq)]
pub struct Chart {
    /// The caption.
    pub title: String,
    /// The x-axis label, with units.
    pub x_label: String,
    /// The y-axis label, with units.
    pub y_label: String,
    /// Logarithmic x axis.
    pub x_log: bool,
    /// Logarithmic y axis.
    pub y_log: bool,
    /// The curves.
    pub series: Vec<Series>,
    /// Lines of text under the legend (fit windows, what the marks mean).
    pub notes: Vec<String>,
}

/// The palette: eight colours distinguishable in print and by most colour-blind readers
/// (Okabe & Ito 2008, "Color universal design"), plus black.
pub const PALETTE_LEN: usize = 9;

const PALETTE: [RGBColor; PALETTE_LEN] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(120, 120, 120),
    RGBColor(180, 40, 40),
    RGBColor(0, 0, 0),
];

fn color(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

impl Chart {
    fn tx(&self, x: f64) -> Option<f64> {
        transform(x, self.x_log)
    }

    fn ty(&self, y: f64) -> Option<f64> {
        transform(y, self.y_log)
    }

    /// The chart as an SVG document of `width × height` pixels.
    pub fn to_svg(&self, width: u32, height: u32) -> String {
        let mut buf = String::new();
        // Drawing into a String cannot fail for I/O reasons; a plotting error leaves a
        // page that says so rather than a panic.
        if let Err(e) = self.draw(&mut buf, width, height) {
            buf = format!(
                "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{width}\" height=\"{height}\">\
                 <text x=\"20\" y=\"40\">figure could not be drawn: {}</text></svg>",
                escape(&e)
            );
        }
        buf
    }

    /// Where a point goes: on the plot, on the bottom or top edge (an exact zero or `+∞`
    /// on a logarithmic y axis), or nowhere.
    fn place(&self, s: &Series, x: f64, y: f64) -> Place {
        let Some(tx) = self.tx(x) else {
            return Place::Hidden;
        };
        if s.style == Style::Measured && self.y_log {
            if y == 0.0 {
                return Place::Bottom(tx);
            }
            if y == f64::INFINITY {
                return Place::Top(tx);
            }
        }
        match self.ty(y) {
            Some(ty) => Place::On(tx, ty),
            None => Place::Hidden,
        }
    }

    fn draw(&self, buf: &mut String, width: u32, height: u32) -> Result<(), String> {
        let err = |e: &dyn std::fmt::Display| e.to_string();
        let (mut skipped, mut zeros, mut infinite, mut hollow) = (0usize, 0usize, 0usize, 0usize);
        let mut xs = Vec::new();
        let mut ys = Vec::new();
        let mut shown = vec![false; self.series.len()];
        for (k, s) in self.series.iter().enumerate() {
            for (i, &(x, y)) in s.points.iter().enumerate() {
                match self.place(s, x, y) {
                    Place::On(x, y) => {
                        shown[k] = true;
                        xs.push(x);
                        ys.push(y);
                        if s.mark(i) == Mark::Hollow {
                            hollow += 1;
                        }
                        if let Some(Some((lo, hi))) = s.errors.get(i) {
                            ys.extend(self.ty(*lo));
                            ys.extend(self.ty(*hi));
                        }
                    }
                    Place::Bottom(x) => {
                        shown[k] = true;
                        xs.push(x);
                        zeros += 1;
                    }
                    Place::Top(x) => {
                        shown[k] = true;
                        xs.push(x);
                        infinite += 1;
                    }
                    Place::Hidden => skipped += 1,
                }
            }
        }
        let (x0, x1) = padded_range(&xs, self.x_log);
        let (y0, y1) = padded_range(&ys, self.y_log);
        let mut notes = self.notes.clone();
        if hollow > 0 {
            notes.push(format!(
                "○ hollow: {hollow} value(s) whose verdict is unreliable (no error bar, not \
                 joined, left out of fits)"
            ));
        }
        if zeros > 0 {
            notes.push(format!(
                "▽ on the bottom edge: {zeros} value(s) exactly zero (not on a log axis)"
            ));
        }
        if infinite > 0 {
            notes.push(format!("△ on the top edge: {infinite} infinite value(s)"));
        }
        if xs.is_empty() {
            notes.push("no data to show".to_string());
        } else if skipped > 0 {
            notes.push(format!(
                "{skipped} point(s) not shown (non-finite, or negative on a log axis)"
            ));
        }
        let notes = wrap_notes(&notes, width);
        let hollow_entry = {
            let mut e = Series::new("verdict unreliable: hollow, no interval, not fitted", 6);
            e.marks.push(Mark::Hollow);
            e
        };
        let mut legend_series: Vec<&Series> = self
            .series
            .iter()
            .zip(&shown)
            .filter(|(s, shown)| **shown && s.legend)
            .map(|(s, _)| s)
            .collect();
        if hollow > 0 {
            legend_series.push(&hollow_entry);
        }
        let root = SVGBackend::with_string(buf, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        // The legend goes below the plot, outside the data area, in as many columns as its
        // longest label allows; the notes below it, one line each.
        let layout = LegendLayout::new(&legend_series, width);
        let foot_height = 8 + NOTE_ROW * notes.len() as u32;
        let (main, rest) =
            root.split_vertically(height.saturating_sub(foot_height + layout.height()));
        let (legend, foot) = rest.split_vertically(layout.height());
        let mut chart = ChartBuilder::on(&main)
            .caption(&self.title, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(44)
            .y_label_area_size(72)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| err(&e))?;
        let (x_log, y_log) = (self.x_log, self.y_log);
        let fx = move |v: &f64| tick_label(*v, x_log);
        let fy = move |v: &f64| tick_label(*v, y_log);
        chart
            .configure_mesh()
            .x_desc(&self.x_label)
            .y_desc(&self.y_label)
            .x_labels(8)
            .y_labels(8)
            .x_label_formatter(&fx)
            .y_label_formatter(&fy)
            .light_line_style(RGBColor(235, 235, 235))
            .label_style(("sans-serif", 13))
            .axis_desc_style(("sans-serif", 15))
            .draw()
            .map_err(|e| err(&e))?;
        for s in &self.series {
            let c = color(s.color);
            let pts: Vec<(f64, f64)> = s
                .points
                .iter()
                .filter_map(|&(x, y)| Some((self.tx(x)?, self.ty(y)?)))
                .collect();
            match s.style {
                Style::Theory => {
                    chart
                        .draw_series(DashedLineSeries::new(pts.clone(), 6, 4, c.stroke_width(2)))
                        .map_err(|e| err(&e))?;
                }
                Style::Fit => {
                    chart
                        .draw_series(DashedLineSeries::new(pts.clone(), 2, 3, c.stroke_width(1)))
                        .map_err(|e| err(&e))?;
                }
                Style::Measured => {
                    // The line joins consecutive filled points on the plot only: it breaks
                    // at a hollow, zero, infinite or hidden point.
                    let mut run: Vec<(f64, f64)> = Vec::new();
                    let mut runs: Vec<Vec<(f64, f64)>> = Vec::new();
                    for (i, &(x, y)) in s.points.iter().enumerate() {
                        match self.place(s, x, y) {
                            Place::On(x, y) if s.mark(i) == Mark::Filled => run.push((x, y)),
                            _ => runs.push(std::mem::take(&mut run)),
                        }
                    }
                    runs.push(run);
                    for r in runs.into_iter().filter(|r| r.len() > 1) {
                        chart
                            .draw_series(LineSeries::new(r, c.stroke_width(2)))
                            .map_err(|e| err(&e))?;
                    }
                    for (i, &(x, y)) in s.points.iter().enumerate() {
                        let hollow = s.mark(i) == Mark::Hollow;
                        let style = if hollow {
                            c.stroke_width(2)
                        } else {
                            c.filled()
                        };
                        match self.place(s, x, y) {
                            Place::On(x, y) => {
                                chart
                                    .draw_series(std::iter::once(Circle::new(
                                        (x, y),
                                        if hollow { 4 } else { 3 },
                                        style,
                                    )))
                                    .map_err(|e| err(&e))?;
                            }
                            Place::Bottom(x) => {
                                chart
                                    .draw_series(std::iter::once(TriangleMarker::new(
                                        (x, y0),
                                        -6,
                                        style,
                                    )))
                                    .map_err(|e| err(&e))?;
                            }
                            Place::Top(x) => {
                                chart
                                    .draw_series(std::iter::once(TriangleMarker::new(
                                        (x, y1),
                                        6,
                                        style,
                                    )))
                                    .map_err(|e| err(&e))?;
                            }
                            Place::Hidden => {}
                        }
                    }
                    let bars: Vec<_> = s
                        .points
                        .iter()
                        .zip(&s.errors)
                        .filter_map(|(&(x, y), e)| {
                            let (lo, hi) = (*e)?;
                            Some(ErrorBar::new_vertical(
                                self.tx(x)?,
                                self.ty(lo).or(self.ty(y))?,
                                self.ty(y)?,
                                self.ty(hi)?,
                                c.stroke_width(1),
                                6,
                            ))
                        })
                        .collect();
                    chart.draw_series(bars).map_err(|e| err(&e))?;
                }
            }
        }
        layout.draw(&legend, &legend_series).map_err(|e| err(&e))?;
        for (i, note) in notes.iter().enumerate() {
            foot.draw(&Text::new(
                note.clone(),
                (80, 4 + (i as u32 * NOTE_ROW) as i32),
                ("sans-serif", 13),
            ))
            .map_err(|e| err(&e))?;
        }
        root.present().map_err(|e| err(&e))?;
        Ok(())
    }
}

/// Where a point is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Place {
    /// At these plot coordinates.
    On(f64, f64),
    /// On the bottom edge at this x (an exact zero on a log axis).
    Bottom(f64),
    /// On the top edge at this x (`+∞` on a log axis).
    Top(f64),
    /// Not drawn.
    Hidden,
}

/// The height of one line of notes under the legend.
const NOTE_ROW: u32 = 17;

/// The notes broken at spaces into lines that fit `width` (at about 6.3 px a character of
/// 13 px sans-serif, from the left margin of 80 px); continuation lines are indented.
fn wrap_notes(notes: &[String], width: u32) -> Vec<String> {
    let max = ((width.saturating_sub(96)) as f64 / 6.3).max(20.0) as usize;
    let mut out = Vec::new();
    for note in notes {
        let mut line = String::new();
        for word in note.split(' ') {
            if !line.is_empty() && line.chars().count() + 1 + word.chars().count() > max {
                out.push(std::mem::take(&mut line));
                line.push_str("    ");
            }
            if !line.is_empty() && !line.ends_with("    ") {
                line.push(' ');
            }
            line.push_str(word);
        }
        out.push(line);
    }
    out
}

/// Where the legend's entries go: a grid below the plot, row-major, columns as wide as the
/// longest label (estimated at 6 px a character at 13 px sans-serif, which measures about
/// 5 px on average, plus the line sample).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct LegendLayout {
    columns: u32,
    rows: u32,
    column_width: u32,
}

const LEGEND_LEFT: u32 = 84;
const LEGEND_ROW: u32 = 18;
const LEGEND_SAMPLE: u32 = 30;

impl LegendLayout {
    fn new(series: &[&Series], width: u32) -> LegendLayout {
        let longest = series
            .iter()
            .map(|s| s.label.chars().count() as u32)
            .max()
            .unwrap_or(0);
        let column_width = LEGEND_SAMPLE + 6 * longest + 16;
        let room = width.saturating_sub(LEGEND_LEFT + 12).max(1);
        let n = series.len() as u32;
        let columns = (room / column_width.max(1)).clamp(1, n.max(1));
        LegendLayout {
            columns,
            rows: n.div_ceil(columns),
            column_width,
        }
    }

    /// The legend's height in pixels (0 without series).
    fn height(&self) -> u32 {
        if self.rows == 0 {
            0
        } else {
            self.rows * LEGEND_ROW + 10
        }
    }

    fn draw<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, plotters::coord::Shift>,
        series: &[&Series],
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        for (i, s) in series.iter().enumerate() {
            let (col, row) = (i as u32 % self.columns, i as u32 / self.columns);
            let x = (LEGEND_LEFT + col * self.column_width) as i32;
            let y = (6 + row * LEGEND_ROW + LEGEND_ROW / 2) as i32;
            let c = color(s.color);
            match s.style {
                Style::Theory => {
                    for (a, b) in [(0, 8), (12, 20)] {
                        area.draw(&PathElement::new(
                            vec![(x + a, y), (x + b, y)],
                            c.stroke_width(2),
                        ))?;
                    }
                }
                Style::Fit => {
                    for (a, b) in [(0, 3), (6, 9), (12, 15), (18, 21)] {
                        area.draw(&PathElement::new(
                            vec![(x + a, y), (x + b, y)],
                            c.stroke_width(1),
                        ))?;
                    }
                }
                Style::Measured if s.points.is_empty() && s.mark(0) == Mark::Hollow => {
                    area.draw(&Circle::new((x + 10, y), 4, c.stroke_width(2)))?;
                }
                Style::Measured => {
                    area.draw(&PathElement::new(
                        vec![(x, y), (x + 20, y)],
                        c.stroke_width(2),
                    ))?;
                    area.draw(&Circle::new((x + 10, y), 3, c.filled()))?;
                }
            }
            area.draw(&Text::new(
                s.label.clone(),
                (x + LEGEND_SAMPLE as i32 - 4, y - 7),
                ("sans-serif", 13),
            ))?;
        }
        Ok(())
    }
}

fn transform(v: f64, log: bool) -> Option<f64> {
    if !v.is_finite() {
        None
    } else if log {
        (v > 0.0).then(|| v.log10())
    } else {
        Some(v)
    }
}

fn padded_range(v: &[f64], log: bool) -> (f64, f64) {
    let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if !(lo.is_finite() && hi.is_finite()) {
        return (0.0, 1.0);
    }
    let span = hi - lo;
    let pad = if span > 0.0 {
        span * 0.06
    } else if log {
        0.5
    } else {
        lo.abs().max(1.0) * 0.1
    };
    (lo - pad, hi + pad)
}

/// A tick label: on a log axis `v` is `log₁₀` of the value.
fn tick_label(v: f64, log: bool) -> String {
    if !log {
        return short_number(v);
    }
    let k = v.round();
    if (v - k).abs() < 1e-9 {
        format!("10{}", superscript(k as i64))
    } else {
        // Between powers of ten: mantissa × power, in the same style as the powers.
        let e = v.floor();
        let m = 10f64.powf(v - e);
        if e == 0.0 {
            short_number(m)
        } else {
            format!("{}×10{}", short_number(m), superscript(e as i64))
        }
    }
}

/// A compact number: three significant digits, scientific outside [1e-3, 1e4).
pub fn short_number(v: f64) -> String {
    if v == 0.0 {
        return "0".to_string();
    }
    let a = v.abs();
    if (1e-3..1e4).contains(&a) {
        let digits = (2 - a.log10().floor() as i32).max(0) as usize;
        let s = format!("{v:.digits$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    } else {
        format!("{v:.2e}")
    }
}

fn superscript(k: i64) -> String {
    const DIGITS: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let mut s = String::new();
    if k < 0 {
        s.push('⁻');
    }
    for c in k.unsigned_abs().to_string().chars() {
        s.push(DIGITS[c as usize - '0' as usize]);
    }
    s
}

/// Escapes `&`, `<`, `>` and `"` for HTML and SVG text.
pub fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_are_powers_of_ten_on_log_axes() {
        assert_eq!(tick_label(-3.0, true), "10⁻³");
        assert_eq!(tick_label(2.0, true), "10²");
        assert_eq!(tick_label(-3.5, true), "3.16×10⁻⁴");
        assert_eq!(tick_label(0.5, true), "3.16");
        assert_eq!(short_number(0.012345), "0.0123");
        assert_eq!(short_number(123456.0), "1.23e5");
        assert_eq!(short_number(12.0), "12");
    }

    #[test]
    fn svg_has_series_labels_error_bars_and_counts_hidden_points() {
        let mut s = Series::new("hemisphere", 0);
        s.push(1.0, 2.0, Some((1.5, 2.5)));
        s.push(10.0, -1.0, None); // invisible on a log axis
        s.push(20.0, 0.0, None); // an exact zero: on the bottom edge
        s.push(30.0, f64::INFINITY, None); // on the top edge
        s.push_marked(40.0, 3.0, Some((1.0, 9.0)), Mark::Hollow);
        let mut t = Series::new("theory", 0);
        t.style = Style::Theory;
        t.push(1.0, 2.0, None);
        t.push(10.0, 0.2, None);
        let mut empty = Series::new("no data here", 1);
        empty.push(1.0, f64::NAN, None);
        let c = Chart {
            title: "T & <x>".into(),
            x_label: "radius (m)".into(),
            y_label: "Var/E²".into(),
            x_log: true,
            y_log: true,
            series: vec![s.clone(), t, empty],
            notes: vec!["fit window: x ≤ 10".into()],
        };
        let svg = c.to_svg(640, 400);
        assert!(svg.contains("hemisphere") && svg.contains("theory"));
        assert!(svg.contains("T &amp; &lt;x&gt;"));
        assert!(svg.contains("2 point(s) not shown"), "{svg}");
        assert!(svg.contains("1 value(s) exactly zero"));
        assert!(svg.contains("1 infinite value(s)"));
        assert!(svg.contains("1 value(s) whose verdict is unreliable"));
        assert!(
            svg.contains("verdict unreliable: hollow"),
            "the legend explains the mark"
        );
        assert!(svg.contains("fit window: x ≤ 10"));
        assert!(!svg.contains("no data here"), "a legend entry without data");
        assert!(!svg.contains("NaN"));
        // The hollow point keeps no error bar.
        assert_eq!(s.errors[4], None);
        assert_eq!(s.marks[4], Mark::Hollow);
    }

    /// The line of a curve joins consecutive filled points only: a zero, an infinity or a
    /// hollow point breaks it (no line is drawn across an exact zero).
    #[test]
    fn lines_break_at_zeros_and_hollow_points() {
        let polylines = |s: Series| {
            let c = Chart {
                title: "t".into(),
                x_label: "x".into(),
                y_label: "y".into(),
                x_log: true,
                y_log: true,
                series: vec![s],
                notes: vec![],
            };
            // Polylines of the curve's colour and width, less the legend's sample line.
            let svg = c.to_svg(400, 300);
            svg.matches("<polyline")
                .zip(svg.split("<polyline").skip(1))
                .filter(|(_, rest)| {
                    let tag = &rest[..rest.find('>').unwrap()];
                    tag.contains("stroke=\"#0072B2\"") && tag.contains("stroke-width=\"2\"")
                })
                .count()
                - 1
        };
        let mut s = Series::new("a", 0);
        for (x, y) in [(1.0, 1.0), (2.0, 2.0), (3.0, 3.0)] {
            s.push(x, y, None);
        }
        assert_eq!(polylines(s.clone()), 1);
        let mut z = s.clone();
        z.push(4.0, 0.0, None);
        z.push(5.0, 5.0, None);
        z.push(6.0, 6.0, None);
        assert_eq!(polylines(z), 2);
        let mut h = s.clone();
        h.push_marked(4.0, 4.0, None, Mark::Hollow);
        h.push(5.0, 5.0, None);
        assert_eq!(polylines(h), 1, "a run of one point has no line");
    }

    #[test]
    fn the_legend_lies_below_the_plot_area() {
        let mut series = Vec::new();
        for i in 0..9 {
            let mut s = Series::new(format!("estimator-{i}: slope -1.000 [-1.100, -0.900]"), i);
            s.push(1.0, 1.0 + i as f64, None);
            s.push(10.0, 2.0 + i as f64, None);
            series.push(s);
        }
        let layout = LegendLayout::new(&series.iter().collect::<Vec<_>>(), 900);
        assert_eq!((layout.columns, layout.rows), (2, 5), "{layout:?}");
        assert!(layout.columns * layout.column_width + LEGEND_LEFT <= 900);
        let c = Chart {
            title: "t".into(),
            x_label: "x".into(),
            y_label: "y".into(),
            x_log: true,
            y_log: false,
            series,
            notes: vec![],
        };
        let svg = c.to_svg(900, 560);
        // Every legend label is drawn below the x-axis label (the bottom of the plot).
        let y_of = |needle: &str| -> f64 {
            let i = svg
                .find(needle)
                .unwrap_or_else(|| panic!("{needle} not in the SVG"));
            let tag = &svg[svg[..i].rfind("<text").unwrap()..i];
            let j = tag.find(" y=\"").unwrap() + 4;
            tag[j..j + tag[j..].find('"').unwrap()].parse().unwrap()
        };
        let axis = y_of(">\nx\n<");
        for i in 0..9 {
            assert!(
                y_of(&format!(">\nestimator-{i}:")) > axis,
                "legend entry {i} overlaps"
            );
        }
        // A single short label takes one row.
        let one = LegendLayout::new(&[&c.series[0]], 900);
        assert_eq!((one.columns, one.rows), (1, 1));
        assert_eq!(LegendLayout::new(&[], 900).height(), 0);
    }

    #[test]
    fn long_notes_are_wrapped_to_the_width() {
        let long = "word ".repeat(60);
        let lines = wrap_notes(&[long.trim().to_string(), "short".into()], 600);
        assert!(lines.len() > 2);
        assert!(lines.iter().all(|l| l.chars().count() <= 80), "{lines:?}");
        assert_eq!(lines.last().unwrap(), "short");
        assert!(lines[1].starts_with("    word"));
    }

    #[test]
    fn empty_chart_says_so() {
        let c = Chart {
            title: "empty".into(),
            x_label: "x".into(),
            y_label: "y".into(),
            x_log: false,
            y_log: true,
            series: vec![],
            notes: vec![],
        };
        assert!(c.to_svg(300, 200).contains("no data to show"));
    }
}
