//! Typed errors for invalid input, each rendering as one line that names the argument or
//! field and what is allowed.

use std::fmt;

/// An invalid parameter: which one, what is allowed, and what was given.
///
/// Renders as one line: ``radius: must be finite and > 0, got -1``.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ParamError {
    /// The parameter or field, as the user spells it (`radius`, `--samples`, `light.radius`).
    pub name: String,
    /// What is allowed, in words (`finite and > 0`, `one of: a, b, c`).
    pub allowed: String,
    /// What was given, as text.
    pub got: String,
}

impl ParamError {
    /// A new error for parameter `name`. Numbers in `allowed` and `got` are shown as
    /// [`compact_numbers`] makes them: `1e300`, not the 301 digits of `f64`'s `Display`.
    pub fn new(
        name: impl Into<String>,
        allowed: impl Into<String>,
        got: impl fmt::Display,
    ) -> Self {
        Self {
            name: name.into(),
            allowed: compact_numbers(&allowed.into()),
            got: compact_numbers(&got.to_string()),
        }
    }

    /// The same error with its name prefixed (`light.` + `radius`).
    pub fn within(mut self, prefix: &str) -> Self {
        self.name = format!("{prefix}{}", self.name);
        self
    }
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}: must be {}, got {}",
            OneLine(&self.name),
            OneLine(&self.allowed),
            OneLine(&self.got)
        )
    }
}

/// Text with control characters and line separators escaped (`\n`, `\r`, `\u{0}`), so that
/// an error echoing what was given (a `--param` pair, a name from a file) stays one line.
struct OneLine<'a>(&'a str);

impl fmt::Display for OneLine<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        use fmt::Write;
        for c in self.0.chars() {
            if c.is_control() || c == '\u{2028}' || c == '\u{2029}' {
                write!(f, "{}", c.escape_debug())?;
            } else {
                f.write_char(c)?;
            }
        }
        Ok(())
    }
}

impl std::error::Error for ParamError {}

/// A number as an error message shows it: the shortest text that reads back to the same
/// `f64` — positional (`{}`) for magnitudes in `[1e-5, 1e16)` and zero, scientific (`{:e}`)
/// otherwise, so that `1e300` is `1e300`, not 301 digits.
pub fn fmt_number(x: f64) -> String {
    if x == 0.0 || (1e-5..1e16).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// `text` with every number written positionally in more than 21 characters (what `f64`'s
/// `Display` makes of magnitudes from `1e21` up and below about `1e-19`) rewritten by
/// [`fmt_number`]. Shorter runs (every `u64`) and text in single quotes (what the user
/// typed, echoed) are left as they are.
pub fn compact_numbers(text: &str) -> String {
    let is_num = |c: char| c.is_ascii_digit() || c == '.' || c == '-';
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(start) = rest.find(is_num) {
        out.push_str(&rest[..start]);
        let run = &rest[start..];
        let end = run.find(|c: char| !is_num(c)).unwrap_or(run.len());
        let token = &run[..end];
        // Text in single quotes is what the user typed: echoed as it is.
        let quoted = out.matches('\'').count() % 2 == 1;
        match token.parse::<f64>() {
            Ok(x) if token.len() > 21 && !quoted => out.push_str(&fmt_number(x)),
            _ => out.push_str(token),
        }
        rest = &run[end..];
    }
    out.push_str(rest);
    out
}

/// A vector as `x,y,z` (the `--param` syntax), its numbers by [`fmt_number`].
pub fn fmt_vec3(v: glam::DVec3) -> String {
    format!(
        "{},{},{}",
        fmt_number(v.x),
        fmt_number(v.y),
        fmt_number(v.z)
    )
}

/// Checks that `value` is finite.
pub fn finite(name: &str, value: f64) -> Result<f64, ParamError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(ParamError::new(name, "a finite number", value))
    }
}

/// Checks that `value` is finite and `> 0`.
pub fn positive(name: &str, value: f64) -> Result<f64, ParamError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(ParamError::new(name, "finite and > 0", value))
    }
}

/// Checks that `value` is finite and `≥ 0`.
pub fn non_negative(name: &str, value: f64) -> Result<f64, ParamError> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(ParamError::new(name, "finite and >= 0", value))
    }
}

/// Checks `lo ≤ value ≤ hi` (and finiteness).
pub fn in_range(name: &str, value: f64, lo: f64, hi: f64) -> Result<f64, ParamError> {
    if value.is_finite() && (lo..=hi).contains(&value) {
        Ok(value)
    } else {
        Err(ParamError::new(name, format!("in [{lo}, {hi}]"), value))
    }
}

/// Checks that every component of `v` is finite.
pub fn finite_vec3(name: &str, v: glam::DVec3) -> Result<glam::DVec3, ParamError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(ParamError::new(
            name,
            "a vector of finite numbers",
            fmt_vec3(v),
        ))
    }
}

/// Normalises a finite, non-zero vector (`normal = 0,0,0` is an error, not a NaN).
///
/// `v/|v|` where `|v|` is a normal number; a vector whose length overflows or underflows
/// (`1e300,0,0`, `1e-320,0,0`) is first divided by its largest component, so every finite
/// non-zero vector has its direction.
pub fn direction(name: &str, v: glam::DVec3) -> Result<glam::DVec3, ParamError> {
    let v = finite_vec3(name, v)?;
    let len = v.length();
    if len > 0.0 && len.is_finite() && (v / len).is_finite() {
        return Ok(v / len);
    }
    let largest = v.abs().max_element();
    if largest > 0.0 {
        let s = v / largest;
        let d = s / s.length();
        if d.is_finite() {
            return Ok(d);
        }
    }
    Err(ParamError::new(name, "a non-zero vector", fmt_vec3(v)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_line_messages() {
        let e = positive("radius", -1.0).unwrap_err();
        assert_eq!(e.to_string(), "radius: must be finite and > 0, got -1");
        assert!(!e.to_string().contains('\n'));
        let e = ParamError::new("--param", "key=value", "'a\r\nb'");
        assert_eq!(e.to_string(), "--param: must be key=value, got 'a\\r\\nb'");
        assert!(direction("normal", glam::DVec3::ZERO).is_err());
        assert!(finite("x", f64::NAN).is_err());
        assert_eq!(in_range("c", 0.5, 0.0, 1.0), Ok(0.5));
    }

    #[test]
    fn numbers_are_shown_short() {
        assert_eq!(fmt_number(1e300), "1e300");
        assert_eq!(fmt_number(-2.5e-200), "-2.5e-200");
        assert_eq!(fmt_number(0.5), "0.5");
        assert_eq!(fmt_number(10000.0), "10000");
        assert_eq!(fmt_number(0.0), "0");
        let e = positive("radius", -1e300).unwrap_err();
        assert_eq!(e.to_string(), "radius: must be finite and > 0, got -1e300");
        let e = ParamError::new("v", "x", format!("edges {},0,0 and 1,0,0", 1e300));
        assert_eq!(e.got, "edges 1e300,0,0 and 1,0,0");
        let typed = "'1111111111111111111111111'";
        assert_eq!(ParamError::new("k", "x", typed).got, typed);
        assert_eq!(
            ParamError::new("n", "x", u64::MAX).got,
            "18446744073709551615"
        );
    }

    #[test]
    fn huge_and_tiny_vectors_have_directions() {
        use glam::DVec3;
        assert_eq!(direction("a", DVec3::new(1e300, 0.0, 0.0)), Ok(DVec3::X));
        assert_eq!(
            direction("a", DVec3::new(0.0, -1e-320, 0.0)),
            Ok(DVec3::NEG_Y)
        );
        let d = direction("a", DVec3::splat(1e308)).unwrap();
        assert!((d.length() - 1.0).abs() < 1e-15, "{d}");
        let v = DVec3::new(0.3, -0.2, 0.9);
        assert_eq!(direction("a", v), Ok(v / v.length()));
    }
}
