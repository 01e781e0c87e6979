//! The layers of ARCHITECTURE.md, enforced: a module of `src/` may name (`crate::m`) only
//! modules on its own line or the lines above it, modules on one line never in a circle,
//! and inside a module its files never import each other in a circle.
//!
//! The check reads the source as text: every `crate::NAME` and `use crate::{NAME, ...}`
//! outside comments is an edge from the file's top-level module to `NAME`; every
//! `super::NAME` naming a sibling file, and every `crate::m::NAME` naming a file of the
//! same module `m`, is an edge between files of one module. Each rule has a mutant below
//! (a hand-made edge list) that the same check must reject.

use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::{Path, PathBuf};

/// The layers, lowest first: ARCHITECTURE.md's "Layers" block.
const LAYERS: &[&[&str]] = &[
    &["error", "params", "output", "plot", "math"],
    &["warp", "points", "case", "stats"],
    &["estimator", "tracer"],
    &["harness"],
    &["catalog"],
    &["experiment"],
    &["shard"],
    &["report"],
    &["cli"],
];

fn layer_of(module: &str) -> Option<usize> {
    LAYERS.iter().position(|l| l.contains(&module))
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in fs::read_dir(dir).unwrap() {
        let p = entry.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}

/// The code of a file with line comments (and so doc comments and doc tests) removed.
fn code(text: &str) -> String {
    text.lines()
        .map(|l| match l.find("//") {
            // A `//` inside a string literal is rare in this crate's `crate::` lines; a line
            // whose comment starts after code keeps its code.
            Some(i) => &l[..i],
            None => l,
        })
        .collect::<Vec<_>>()
        .join("\n")
}

fn ident_at(s: &str) -> &str {
    let end = s
        .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
        .unwrap_or(s.len());
    &s[..end]
}

/// Names that follow `prefix` in `code`: `prefix NAME` and `prefix {NAME, NAME::x, ...}`.
fn names_after(code: &str, prefix: &str) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    let mut rest = code;
    while let Some(i) = rest.find(prefix) {
        let before = rest[..i].chars().next_back();
        rest = &rest[i + prefix.len()..];
        if before.is_some_and(|c| c.is_ascii_alphanumeric() || c == '_') {
            continue;
        }
        if let Some(group) = rest.strip_prefix('{') {
            let close = group.find('}').unwrap_or(group.len());
            // Only the first segment of each entry names a module.
            let mut depth = 0usize;
            let mut start = 0usize;
            for (k, c) in group[..close].char_indices() {
                match c {
                    '{' => depth += 1,
                    '}' => depth = depth.saturating_sub(1),
                    ',' if depth == 0 => {
                        out.insert(ident_at(group[start..k].trim()).to_string());
                        start = k + 1;
                    }
                    _ => {}
                }
            }
            out.insert(ident_at(group[start..close].trim()).to_string());
        } else {
            out.insert(ident_at(rest).to_string());
        }
    }
    out.remove("");
    out.remove("self");
    out
}

/// `(top-level module, file within it)` of a path under `src/`: `src/tracer/scene/build.rs`
/// is `("tracer", "scene")`; a top-level file `src/params.rs` is `("params", "")`.
fn place(src: &Path, file: &Path) -> (String, String) {
    let rel: Vec<String> = file
        .strip_prefix(src)
        .unwrap()
        .with_extension("")
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    match rel.as_slice() {
        [top] => (top.clone(), String::new()),
        [top, file, ..] if file != "mod" => (top.clone(), file.clone()),
        [top, ..] => (top.clone(), String::new()),
        [] => unreachable!("a path under src/ has a component"),
    }
}

struct Edges {
    /// Module → modules it names.
    modules: BTreeMap<String, BTreeSet<String>>,
    /// (module, file) → sibling files it names.
    files: BTreeMap<(String, String), BTreeSet<String>>,
}

fn edges() -> Edges {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let mut e = Edges {
        modules: BTreeMap::new(),
        files: BTreeMap::new(),
    };
    let mut siblings: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for f in &files {
        let (m, file) = place(&src, f);
        if !file.is_empty() {
            siblings.entry(m).or_default().insert(file);
        }
    }
    for f in &files {
        let (m, file) = place(&src, f);
        if m == "lib" || m == "main" {
            continue;
        }
        let text = code(&fs::read_to_string(f).unwrap());
        let named = names_after(&text, "crate::");
        for n in &named {
            if n != &m && layer_of(n).is_some() {
                e.modules.entry(m.clone()).or_default().insert(n.clone());
            }
        }
        if file.is_empty() {
            continue;
        }
        let sib = siblings.get(&m).cloned().unwrap_or_default();
        // Only a file directly in the module's folder names its siblings by `super::`.
        let direct = f.parent().unwrap().file_name().unwrap() == m.as_str();
        let mut targets: BTreeSet<String> = names_after(&text, &format!("crate::{m}::"));
        if direct {
            targets.extend(names_after(&text, "super::"));
        }
        for t in targets {
            if t != file && sib.contains(&t) {
                e.files
                    .entry((m.clone(), file.clone()))
                    .or_default()
                    .insert(t);
            }
        }
    }
    e
}

/// Edges that run upward: `from` names `to`, which sits on a line below `from`'s.
fn upward(modules: &BTreeMap<String, BTreeSet<String>>) -> Vec<String> {
    let mut bad = Vec::new();
    for (from, tos) in modules {
        let Some(lf) = layer_of(from) else {
            bad.push(format!("module `{from}` is on no line of the layers"));
            continue;
        };
        for to in tos {
            let lt = layer_of(to).unwrap();
            if lt > lf {
                bad.push(format!("`{from}` (line {lf}) uses `{to}` (line {lt})"));
            }
        }
    }
    bad
}

/// One circle of the graph, if any (depth-first search with colours).
fn circle(graph: &BTreeMap<String, BTreeSet<String>>) -> Option<Vec<String>> {
    fn visit(
        n: &str,
        graph: &BTreeMap<String, BTreeSet<String>>,
        state: &mut BTreeMap<String, u8>,
        stack: &mut Vec<String>,
    ) -> Option<Vec<String>> {
        state.insert(n.to_string(), 1);
        stack.push(n.to_string());
        for m in graph.get(n).into_iter().flatten() {
            match state.get(m.as_str()).copied().unwrap_or(0) {
                1 => {
                    let start = stack.iter().position(|s| s == m).unwrap();
                    let mut c = stack[start..].to_vec();
                    c.push(m.clone());
                    return Some(c);
                }
                0 => {
                    if let Some(c) = visit(m, graph, state, stack) {
                        return Some(c);
                    }
                }
                _ => {}
            }
        }
        stack.pop();
        state.insert(n.to_string(), 2);
        None
    }
    let mut state = BTreeMap::new();
    for n in graph.keys() {
        if state.get(n.as_str()).copied().unwrap_or(0) == 0 {
            let mut stack = Vec::new();
            if let Some(c) = visit(n, graph, &mut state, &mut stack) {
                return Some(c);
            }
        }
    }
    None
}

fn graph(pairs: &[(&str, &str)]) -> BTreeMap<String, BTreeSet<String>> {
    let mut g: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for (a, b) in pairs {
        g.entry(a.to_string()).or_default().insert(b.to_string());
    }
    g
}

#[test]
fn no_module_uses_a_layer_above_it() {
    let e = edges();
    let bad = upward(&e.modules);
    assert!(
        bad.is_empty(),
        "imports running up the layers:\n{}",
        bad.join("\n")
    );
}

#[test]
fn modules_on_one_line_form_no_circle() {
    let e = edges();
    let same: BTreeMap<String, BTreeSet<String>> = e
        .modules
        .iter()
        .map(|(f, ts)| {
            let l = layer_of(f);
            let ts = ts.iter().filter(|t| layer_of(t) == l).cloned().collect();
            (f.clone(), ts)
        })
        .collect();
    assert_eq!(circle(&same), None, "modules in a circle");
}

#[test]
fn files_of_a_module_form_no_circle() {
    let e = edges();
    let mut by_module: BTreeMap<String, BTreeMap<String, BTreeSet<String>>> = BTreeMap::new();
    for ((m, f), ts) in &e.files {
        by_module
            .entry(m.clone())
            .or_default()
            .insert(f.clone(), ts.clone());
    }
    let circles: Vec<String> = by_module
        .iter()
        .filter_map(|(m, g)| circle(g).map(|c| format!("{m}: {}", c.join(" → "))))
        .collect();
    assert!(
        circles.is_empty(),
        "files in a circle:\n{}",
        circles.join("\n")
    );
}

#[test]
fn the_checks_reject_what_they_forbid() {
    // An upward edge, a circle on one line, and the parser's two forms of `use`.
    assert_eq!(
        upward(&graph(&[("warp", "math"), ("stats", "points")])).len(),
        0
    );
    assert_eq!(upward(&graph(&[("estimator", "catalog")])).len(), 1);
    assert_eq!(upward(&graph(&[("nowhere", "math")])).len(), 1);
    assert!(circle(&graph(&[("a", "b"), ("b", "c"), ("c", "a")])).is_some());
    assert!(circle(&graph(&[("a", "b"), ("b", "c"), ("a", "c")])).is_none());
    let names = names_after(
        "use crate::{warp::Disk, stats::{a, b}};\nlet x = crate::math::ONE; my_crate::no",
        "crate::",
    );
    let want: BTreeSet<String> = ["warp", "stats", "math"].map(String::from).into();
    assert_eq!(names, want);
}
