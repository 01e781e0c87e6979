//! The HTML page: one self-contained `index.html` (inline style, no network), sections in
//! order, figures referenced by relative paths, and a page-side check that counts images
//! that failed to load (written into `#image-check` for headless tests).
//!
//! # Example
//!
//! ```
//! use mclab::report::page::{Section, page};
//! let s = Section::new("manifest", "Manifest", "What produced this page?");
//! let html = page("mclab report", "subtitle", &[s]);
//! assert!(html.contains("id=\"manifest\"") && html.contains("image-check"));
//! ```

use crate::plot::{escape, short_number};

/// One section of the page.
#[derive(Debug, Clone, PartialEq)]
pub struct Section {
    /// The anchor id.
    pub id: String,
    /// The heading.
    pub title: String,
    /// The question the section answers.
    pub question: String,
    /// The body (HTML).
    pub body: String,
    /// Files the section's HTML links to that the page writes beside it: `(path relative
    /// to the report folder, contents)` — the CSV of each table ([`Section::table`]).
    pub files: Vec<(String, String)>,
}

impl Section {
    /// An empty section.
    pub fn new(id: &str, title: &str, question: &str) -> Section {
        Section {
            id: id.to_string(),
            title: title.to_string(),
            question: question.to_string(),
            body: String::new(),
            files: Vec::new(),
        }
    }

    /// Appends a paragraph of plain text.
    pub fn para(&mut self, text: &str) {
        self.body.push_str(&format!("<p>{}</p>\n", escape(text)));
    }

    /// Appends the answer paragraph (plain text, highlighted).
    pub fn answer(&mut self, text: &str) {
        self.body
            .push_str(&format!("<p class=\"answer\">{}</p>\n", escape(text)));
    }

    /// Appends a "not yet measured" notice with its reason.
    pub fn not_measured(&mut self, what: &str, why: &str) {
        self.body.push_str(&format!(
            "<p class=\"missing\"><b>Not yet measured:</b> {} — {}</p>\n",
            escape(what),
            escape(why)
        ));
    }

    /// Appends raw HTML.
    pub fn html(&mut self, html: &str) {
        self.body.push_str(html);
    }

    /// Appends a table (plain-text cells, escaped) with a link to its CSV,
    /// `tables/ID-K.csv` (`K` counting the section's tables from 1), the same header and
    /// cells as the page shows; the page writes it ([`Section::files`]).
    pub fn table(&mut self, header: &[String], rows: &[Vec<String>]) {
        let k = self
            .files
            .iter()
            .filter(|(p, _)| p.starts_with("tables/"))
            .count()
            + 1;
        let path = format!("tables/{}-{k}.csv", self.id);
        self.body.push_str(&table(header, rows));
        self.body.push_str(&format!(
            "<p class=\"csv\">Table as CSV: <a href=\"{p}\">{p}</a></p>\n",
            p = escape(&path)
        ));
        self.files.push((path, csv(header, rows)));
    }

    /// Appends a figure (`src` relative to the page) with a caption.
    pub fn figure(&mut self, src: &str, caption: &str) {
        self.body.push_str(&figure_html(src, caption));
    }
}

/// A `<figure>` with an image and a caption.
pub fn figure_html(src: &str, caption: &str) -> String {
    format!(
        "<figure><img src=\"{}\" alt=\"{}\"><figcaption>{}</figcaption></figure>\n",
        escape(src),
        escape(caption),
        escape(caption)
    )
}

/// A table: header cells and rows of cells (plain text, escaped).
pub fn table(header: &[String], rows: &[Vec<String>]) -> String {
    let mut s = String::from("<table><thead><tr>");
    for h in header {
        s.push_str(&format!("<th>{}</th>", escape(h)));
    }
    s.push_str("</tr></thead><tbody>\n");
    for r in rows {
        s.push_str("<tr>");
        for c in r {
            s.push_str(&format!("<td>{}</td>", escape(c)));
        }
        s.push_str("</tr>\n");
    }
    s.push_str("</tbody></table>\n");
    s
}

/// A CSV document: the header then one line per row, fields quoted where they hold a
/// comma, a quote or a line break (RFC 4180).
pub fn csv(header: &[String], rows: &[Vec<String>]) -> String {
    let field = |f: &str| {
        if f.contains([',', '"', '\n', '\r']) {
            format!("\"{}\"", f.replace('"', "\"\""))
        } else {
            f.to_string()
        }
    };
    let line = |r: &[String]| r.iter().map(|f| field(f)).collect::<Vec<_>>().join(",") + "\n";
    let mut s = line(header);
    for r in rows {
        s.push_str(&line(r));
    }
    s
}

/// A number for a table cell (`—` when missing or not finite).
pub fn num(v: Option<f64>) -> String {
    match v {
        Some(x) if x.is_finite() => short_number(x),
        Some(x) => format!("{x}"),
        None => "—".to_string(),
    }
}

const STYLE: &str = "
body { font-family: system-ui, sans-serif; max-width: 1180px; margin: 2em auto; padding: 0 1em;
       color: #222; line-height: 1.45; }
h1 { margin-bottom: 0.2em; } h2 { border-bottom: 1px solid #ccc; padding-bottom: 0.2em;
       margin-top: 2.2em; }
.sub { color: #555; }
.question { font-style: italic; }
.answer { background: #eef6ee; border-left: 4px solid #3a3; padding: 0.6em 0.9em; }
.missing { background: #fff5e0; border-left: 4px solid #e90; padding: 0.6em 0.9em; }
.failed { background: #fde8e8; border-left: 4px solid #c33; padding: 0.6em 0.9em; }
figure { display: inline-block; margin: 0.5em; vertical-align: top; }
figure img { max-width: 100%; border: 1px solid #ddd; }
figcaption { font-size: 0.9em; color: #444; max-width: 900px; }
.images { display: grid; grid-template-columns: repeat(4, max-content); gap: 0 0.5em; }
.images figure { margin: 0.3em 0; }
.images figure img { width: 256px; image-rendering: pixelated; }
.images figcaption { max-width: 256px; }
.histograms figure img { width: 900px; }
table { border-collapse: collapse; margin: 0.8em 0; font-size: 0.9em; }
th, td { border: 1px solid #ccc; padding: 0.25em 0.6em; text-align: right; }
.csv { font-size: 0.85em; color: #555; margin-top: -0.4em; }
th { background: #f3f3f3; } td:first-child, th:first-child { text-align: left; }
nav ol { columns: 2; }
code { background: #f4f4f4; padding: 0 0.2em; }
";

const CHECK: &str = "
<div id=\"image-check\" data-total=\"-1\" data-broken=\"-1\"></div>
<script>
window.addEventListener('load', function () {
  var imgs = document.getElementsByTagName('img'), broken = 0;
  for (var i = 0; i < imgs.length; i++) {
    if (!imgs[i].complete || imgs[i].naturalWidth === 0) { broken++; }
  }
  var el = document.getElementById('image-check');
  el.setAttribute('data-total', String(imgs.length));
  el.setAttribute('data-broken', String(broken));
});
</script>
";

/// The whole page.
pub fn page(title: &str, subtitle: &str, sections: &[Section]) -> String {
    let mut s = format!(
        "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\
         <title>{}</title><style>{STYLE}</style></head><body>\n<h1>{}</h1>\n\
         <p class=\"sub\">{}</p>\n<nav><ol>\n",
        escape(title),
        escape(title),
        escape(subtitle)
    );
    for sec in sections {
        s.push_str(&format!(
            "<li><a href=\"#{}\">{}</a></li>\n",
            escape(&sec.id),
            escape(&sec.title)
        ));
    }
    s.push_str("</ol></nav>\n");
    for (i, sec) in sections.iter().enumerate() {
        s.push_str(&format!(
            "<section id=\"{}\"><h2>{}. {}</h2>\n<p class=\"question\">{}</p>\n{}</section>\n",
            escape(&sec.id),
            i + 1,
            escape(&sec.title),
            escape(&sec.question),
            sec.body
        ));
    }
    s.push_str(CHECK);
    s.push_str("</body></html>\n");
    s
}

/// The `src`/`href` targets of `html` (for checking that every referenced file exists).
pub fn referenced_files(html: &str) -> Vec<String> {
    let mut out = Vec::new();
    for attr in ["src=\"", "href=\""] {
        let mut rest = html;
        while let Some(i) = rest.find(attr) {
            rest = &rest[i + attr.len()..];
            if let Some(j) = rest.find('"') {
                let target = rest[..j].replace("&amp;", "&");
                if !target.starts_with('#') && !target.contains("://") {
                    out.push(target);
                }
                rest = &rest[j..];
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn references_are_found_and_anchors_skipped() {
        let mut s = Section::new("a", "A", "Q?");
        s.figure("exp/fig.svg", "cap <1>");
        s.html("<a href=\"exp/results.csv\">csv</a><a href=\"#a\">x</a>");
        let html = page("T", "sub", &[s]);
        let refs = referenced_files(&html);
        assert_eq!(refs, vec!["exp/fig.svg", "exp/results.csv"]);
        assert!(html.contains("cap &lt;1&gt;"));
    }

    #[test]
    fn a_table_links_its_csv_with_the_same_cells() {
        let mut s = Section::new("x", "X", "Q?");
        let header = vec!["a".to_string(), "b, c".to_string()];
        s.table(&header, &[vec!["1".into(), "say \"hi\"".into()]]);
        s.table(&header, &[]);
        assert_eq!(
            s.files[0],
            (
                "tables/x-1.csv".to_string(),
                "a,\"b, c\"\n1,\"say \"\"hi\"\"\"\n".to_string()
            )
        );
        assert_eq!(s.files[1].0, "tables/x-2.csv");
        let refs = referenced_files(&page("T", "s", &[s]));
        assert_eq!(refs, vec!["tables/x-1.csv", "tables/x-2.csv"]);
    }
}
