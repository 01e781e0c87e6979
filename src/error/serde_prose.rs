//! serde's error prose, read: what a TOML deserialisation error complains about and where
//! (the field path), so that the scene and experiment loaders can each say it in one line.
//!
//! serde reports a missing or unknown field, or an untagged enum none of whose variants
//! matched, as English text (`missing field `x``, `unknown field `x`, expected one of …`,
//! `data did not match any variant of untagged enum T`); the position is either a span into
//! the parsed text (`toml::from_str`) or a `in `a.b`` line of the error's display (when a
//! `toml::Value` is deserialised). This module reads both; the callers choose the wording.
//!
//! # Example
//!
//! ```
//! use mclab::error::serde_prose::{Complaint, complaint};
//! assert_eq!(
//!     complaint("missing field `radius`"),
//!     Complaint::Missing("radius".into())
//! );
//! ```

/// What a serde error message complains about.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Complaint {
    /// `missing field `NAME``: the field.
    Missing(String),
    /// `unknown field `NAME`, expected …`: the field, and serde's list of what is allowed
    /// (`expected one of `a`, `b``).
    Unknown {
        /// The field given.
        field: String,
        /// serde's words for what is allowed.
        expected: String,
    },
    /// `data did not match any variant of untagged enum NAME`: the Rust type's name.
    NoVariant(String),
    /// Any other message.
    Other,
}

/// Reads a serde message (one line: callers replace line breaks first).
pub fn complaint(message: &str) -> Complaint {
    if let Some(field) = message
        .strip_prefix("missing field `")
        .and_then(|r| r.strip_suffix('`'))
    {
        return Complaint::Missing(field.to_string());
    }
    if let Some(rest) = message.strip_prefix("unknown field `")
        && let Some((field, tail)) = rest.split_once('`')
    {
        return Complaint::Unknown {
            field: field.to_string(),
            expected: tail.trim_start_matches(',').trim().to_string(),
        };
    }
    if let Some((_, rest)) = message.split_once("untagged enum ") {
        let end = rest
            .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
            .unwrap_or(rest.len());
        return Complaint::NoVariant(rest[..end].to_string());
    }
    Complaint::Other
}

/// `prefix.field`, or whichever of the two is not empty.
pub fn join(prefix: &str, field: &str) -> String {
    match (prefix.is_empty(), field.is_empty()) {
        (true, _) => field.to_string(),
        (false, true) => prefix.to_string(),
        (false, false) => format!("{prefix}.{field}"),
    }
}

/// The field path serde names for an error from deserialising a `toml::Value` (the
/// `in `a.b`` line of its display), if it names one.
pub fn value_path(e: &toml::de::Error) -> Option<String> {
    e.to_string()
        .lines()
        .find_map(|l| l.strip_prefix("in `").and_then(|l| l.strip_suffix('`')))
        .map(str::to_string)
}

/// Where in a TOML text an error points.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TextPlace {
    /// The enclosing table header, an array of tables counted (`sweep[1]`, `camera`), or
    /// empty at the top level. A missing field is reported at its table, whose header may
    /// be the error's own line; that header counts.
    pub header: String,
    /// The key on the error's line (`samples` of `samples = [1, 2]`), or empty.
    pub key: String,
    /// The line, counted from 1.
    pub line: usize,
}

/// The place in `text` that `e`'s span points to, if it has a span.
pub fn text_place(text: &str, e: &toml::de::Error) -> Option<TextPlace> {
    let span = e.span()?;
    let upto = &text[..span.start.min(text.len())];
    let line = upto.matches('\n').count() + 1;
    let line_start = upto.rfind('\n').map_or(0, |i| i + 1);
    let line_end = text[line_start..]
        .find('\n')
        .map_or(text.len(), |i| line_start + i);
    let missing = matches!(
        complaint(&e.message().replace('\n', " ")),
        Complaint::Missing(_)
    );
    let scanned = if missing { line_end } else { line_start };
    let mut header = String::new();
    let mut counts: std::collections::BTreeMap<String, usize> = Default::default();
    for l in text[..scanned].lines() {
        let t = l.trim();
        if let Some(h) = t.strip_prefix("[[").and_then(|r| r.split("]]").next()) {
            let h = h.trim().to_string();
            let c = counts.entry(h.clone()).or_insert(0);
            header = format!("{h}[{c}]");
            *c += 1;
        } else if let Some(h) = t.strip_prefix('[').and_then(|r| r.split(']').next()) {
            header = h.trim().to_string();
        }
    }
    let key = text[line_start..line_end]
        .split_once('=')
        .map(|(k, _)| k.trim().to_string())
        .filter(|k| !k.starts_with('['))
        .unwrap_or_default();
    Some(TextPlace { header, key, line })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn complaints_are_read() {
        assert_eq!(
            complaint("unknown field `fov`, expected one of `eye`, `up`"),
            Complaint::Unknown {
                field: "fov".into(),
                expected: "expected one of `eye`, `up`".into()
            }
        );
        assert_eq!(
            complaint("data did not match any variant of untagged enum OneOrMany"),
            Complaint::NoVariant("OneOrMany".into())
        );
        assert_eq!(complaint("invalid type: string"), Complaint::Other);
    }

    #[test]
    fn places_count_arrays_of_tables() {
        #[derive(serde::Deserialize, Debug)]
        #[serde(deny_unknown_fields)]
        #[allow(dead_code)]
        struct S {
            a: Vec<T>,
        }
        #[derive(serde::Deserialize, Debug)]
        #[serde(deny_unknown_fields)]
        #[allow(dead_code)]
        struct T {
            x: u32,
        }
        let text = "[[a]]\nx = 1\n[[a]]\ny = 2\n";
        let e = toml::from_str::<S>(text).unwrap_err();
        let p = text_place(text, &e).unwrap();
        assert_eq!(
            (p.header.as_str(), p.key.as_str(), p.line),
            ("a[1]", "y", 4)
        );
        assert_eq!(join("", "x"), "x");
        assert_eq!(join("a", ""), "a");
    }
}
