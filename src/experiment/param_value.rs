//! One value of a swept parameter, as the spec writes it.
//!
//! A spec's parameter values are handed on as text (`--param radius=0.5`, a scene's
//! `--set light.center=0,0,2`) and read as numbers by the theory curves; a result row's
//! cells ([`super::results::Value`]) are what a cell reports, written to CSV in their own
//! number format. The two meet where a row's parameter columns are filled from a cell's
//! parameters ([`super::runner`]) and read back for a theory curve ([`super::figure`]).

use std::fmt;

/// A parameter's value: a number or a text (vectors are texts: `"0,0,1"`).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub enum ParamValue {
    /// A number.
    Num(f64),
    /// A text, passed through as written.
    Text(String),
}

impl fmt::Display for ParamValue {
    /// The value as handed to a case or scene: numbers in Rust's shortest round-trip form,
    /// texts as written.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ParamValue::Num(x) => write!(f, "{x}"),
            ParamValue::Text(s) => f.write_str(s),
        }
    }
}

impl ParamValue {
    /// The number: a number, or a text that parses as one.
    pub fn as_f64(&self) -> Option<f64> {
        match self {
            ParamValue::Num(x) => Some(*x),
            ParamValue::Text(s) => s.trim().parse().ok(),
        }
    }
}
