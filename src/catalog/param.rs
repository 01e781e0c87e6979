//! A catalog entry's parameters: each a name, a typed default and a typed range, read from
//! `--param` values by one call that applies both.
//!
//! The range is the single definition of what a parameter accepts: [`Param::get`] enforces
//! it and [`Param::spec`] describes it for `mclab list` from the same value, so the listed
//! range is the enforced one. Constraints that tie parameters together (a radius below the
//! distance to a centre, three points not collinear) are stated as the parameter's `also`
//! words and enforced by the builder of the entry.

use crate::error::{ParamError, fmt_number};
use crate::params::Params;
use glam::DVec3;
use serde::Serialize;

/// One end of a number's range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Bound {
    /// No bound (beyond finiteness).
    None,
    /// `≥ x` (or `≤ x`).
    Closed(f64),
    /// `> x` (or `< x`).
    Open(f64),
}

/// What a parameter accepts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Range {
    /// A finite number between `lo` and `hi`.
    Number {
        /// Lower end.
        lo: Bound,
        /// Upper end.
        hi: Bound,
    },
    /// An integer in `[lo, hi]`.
    Count {
        /// Smallest.
        lo: u64,
        /// Largest.
        hi: u64,
    },
    /// A vector `x,y,z` of finite components.
    Vector,
    /// A vector `x,y,z` of finite components, not all zero.
    Direction,
    /// A finite number `> 0` in `[min, max]` (`max = f64::MAX`: no upper bound); below or at
    /// `0` it is refused as not `> 0`, else as outside `[min, max]`.
    Magnitude {
        /// Smallest.
        min: f64,
        /// Largest.
        max: f64,
    },
    /// Points `x,y,z;...` or numbers `a,b,...`: what they must be is the parameter's `also`
    /// words, checked by the entry's builder.
    List,
}

impl Range {
    /// Finite and `> 0`.
    pub const POSITIVE: Range = Range::Number {
        lo: Bound::Open(0.0),
        hi: Bound::None,
    };
    /// Finite and `≥ 0`.
    pub const NON_NEGATIVE: Range = Range::Number {
        lo: Bound::Closed(0.0),
        hi: Bound::None,
    };
    /// Any finite number.
    pub const FINITE: Range = Range::Number {
        lo: Bound::None,
        hi: Bound::None,
    };

    /// `[lo, hi]`.
    pub const fn closed(lo: f64, hi: f64) -> Range {
        Range::Number {
            lo: Bound::Closed(lo),
            hi: Bound::Closed(hi),
        }
    }

    /// The range in words: `finite and > 0`, `in [1e-150, 1e150]`, `an integer in [1, 16]`.
    pub fn describe(&self) -> String {
        match *self {
            Range::Number {
                lo: Bound::Closed(a),
                hi: Bound::Closed(b),
            } => format!("in [{}, {}]", fmt_number(a), fmt_number(b)),
            Range::Number { lo, hi } => {
                let mut s = String::from("finite");
                for (b, strict, wide) in [(lo, ">", ">="), (hi, "<", "<=")] {
                    match b {
                        Bound::None => {}
                        Bound::Open(x) => s += &format!(" and {strict} {}", fmt_number(x)),
                        Bound::Closed(x) => s += &format!(" and {wide} {}", fmt_number(x)),
                    }
                }
                s
            }
            Range::Count { lo, hi } => format!("an integer in [{lo}, {hi}]"),
            Range::Vector => "finite x,y,z".into(),
            Range::Direction => "non-zero x,y,z".into(),
            Range::Magnitude { min, max } if max == f64::MAX => {
                format!("finite and >= {}", fmt_number(min))
            }
            Range::Magnitude { min, max } => {
                format!("in [{}, {}]", fmt_number(min), fmt_number(max))
            }
            Range::List => String::new(),
        }
    }

    /// Whether the number `x` is in the range (counts: integers in it).
    pub fn contains(&self, x: f64) -> bool {
        let above = |b: Bound| match b {
            Bound::None => true,
            Bound::Closed(a) => x >= a,
            Bound::Open(a) => x > a,
        };
        let below = |b: Bound| match b {
            Bound::None => true,
            Bound::Closed(a) => x <= a,
            Bound::Open(a) => x < a,
        };
        match *self {
            Range::Number { lo, hi } => x.is_finite() && above(lo) && below(hi),
            Range::Count { lo, hi } => x.fract() == 0.0 && x >= lo as f64 && x <= hi as f64,
            Range::Magnitude { min, max } => x.is_finite() && x >= min && x <= max,
            _ => x.is_finite(),
        }
    }
}

/// A parameter: its name, its typed default, its range, and constraints on it that involve
/// other parameters (`also`, in words; empty when there are none).
#[derive(Debug, Clone, Copy)]
pub struct Param<T: 'static> {
    /// The name, as given to `--param`.
    pub name: &'static str,
    /// The value when the parameter is absent.
    pub default: T,
    /// What it accepts.
    pub range: Range,
    /// Constraints that involve other parameters, enforced by the entry's builder.
    pub also: &'static str,
    /// Why the range is what it is, added to the error for a value outside it.
    pub why: &'static str,
}

/// A parameter as `mclab list` shows it: name, default and allowed values as text.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct ParamSpec {
    /// Name, as given to `--param`.
    pub name: &'static str,
    /// Default value, as text.
    pub default: String,
    /// Valid range, in words.
    pub allowed: String,
}

/// A default shown as `--param` text.
pub trait DefaultText {
    /// The default as it would be written after `--param name=`.
    fn text(&self) -> String;
}

impl DefaultText for f64 {
    fn text(&self) -> String {
        fmt_number(*self)
    }
}

impl DefaultText for u64 {
    fn text(&self) -> String {
        self.to_string()
    }
}

impl DefaultText for DVec3 {
    fn text(&self) -> String {
        crate::error::fmt_vec3(*self)
    }
}

impl DefaultText for &'static [DVec3] {
    fn text(&self) -> String {
        self.iter()
            .map(DefaultText::text)
            .collect::<Vec<_>>()
            .join(";")
    }
}

impl DefaultText for &'static [f64] {
    fn text(&self) -> String {
        self.iter()
            .map(DefaultText::text)
            .collect::<Vec<_>>()
            .join(",")
    }
}

impl<T: DefaultText> Param<T> {
    /// Its listing: the default as text and the range (and `also`) in words.
    pub fn spec(&self) -> ParamSpec {
        let allowed = [self.range.describe(), self.also.to_string()]
            .into_iter()
            .filter(|s| !s.is_empty())
            .collect::<Vec<_>>()
            .join(", ");
        ParamSpec {
            name: self.name,
            default: self.default.text(),
            allowed,
        }
    }
}

/// A parameter of any type, as a table lists it.
pub trait Listed: std::fmt::Debug + Sync {
    /// Its name.
    fn name(&self) -> &'static str;
    /// Its listing.
    fn spec(&self) -> ParamSpec;
}

impl<T: DefaultText + std::fmt::Debug + Sync> Listed for Param<T> {
    fn name(&self) -> &'static str {
        self.name
    }
    fn spec(&self) -> ParamSpec {
        Param::spec(self)
    }
}

impl<T> Param<T> {
    /// The error for value `got` outside the range: a magnitude at or below zero is refused
    /// as not `> 0`, anything else with the whole range.
    fn error(&self, got: f64) -> ParamError {
        let allowed = match self.range {
            Range::Magnitude { .. } if got.is_nan() || got <= 0.0 => Range::POSITIVE.describe(),
            _ => self.range.describe() + self.why,
        };
        ParamError::new(format!("--param {}", self.name), allowed, got)
    }
}

impl<T: Copy> Param<T> {
    /// A parameter without cross-parameter constraints.
    pub const fn new(name: &'static str, default: T, range: Range) -> Self {
        Param {
            name,
            default,
            range,
            also: "",
            why: "",
        }
    }

    /// The same parameter with the reason for its range, for its error message.
    pub const fn why(mut self, why: &'static str) -> Self {
        self.why = why;
        self
    }

    /// The same parameter with constraints involving others, in words.
    pub const fn also(mut self, also: &'static str) -> Self {
        self.also = also;
        self
    }
}

impl Param<f64> {
    /// The value given, checked against the range, or the default (which may lie outside
    /// it: `x_max` omitted is `∞`).
    pub fn get(&self, params: &Params) -> Result<f64, ParamError> {
        let v = params.f64_or(self.name, self.default)?;
        if params.has(self.name) && !self.range.contains(v) {
            return Err(self.error(v));
        }
        Ok(v)
    }
}

impl Param<u64> {
    /// The integer given (or the default), checked against the range.
    pub fn get(&self, params: &Params) -> Result<u64, ParamError> {
        let v = params.f64_or(self.name, self.default as f64)?;
        if !self.range.contains(v) {
            return Err(self.error(v));
        }
        Ok(v as u64)
    }
}

impl Param<DVec3> {
    /// The vector given (or the default); finite by parsing. That a direction is not zero
    /// is checked where it is normalised (`error::direction`), with the same words.
    pub fn get(&self, params: &Params) -> Result<DVec3, ParamError> {
        params.vec3_or(self.name, self.default)
    }
}

impl Param<&'static [DVec3]> {
    /// The points given (or the default).
    pub fn get(&self, params: &Params) -> Result<Vec<DVec3>, ParamError> {
        params.vertices_or(self.name, self.default)
    }
}

impl Param<&'static [f64]> {
    /// The numbers given (or the default); the builder checks them (each by its index).
    pub fn get(&self, params: &Params) -> Result<Vec<f64>, ParamError> {
        params.list_or(self.name, self.default)
    }
}
