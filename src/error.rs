//! Typed errors for invalid input, each rendering as one line that names the argument or
//! field and what is allowed.

pub mod serde_prose;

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
    /// A new error for parameter `name`.
    pub fn new(
        name: impl Into<String>,
        allowed: impl Into<String>,
        got: impl fmt::Display,
    ) -> Self {
        Self {
            name: name.into(),
            allowed: allowed.into(),
            got: got.to_string(),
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
            format!("{},{},{}", v.x, v.y, v.z),
        ))
    }
}

/// Normalises a finite, non-zero vector (`normal = 0,0,0` is an error, not a NaN).
pub fn direction(name: &str, v: glam::DVec3) -> Result<glam::DVec3, ParamError> {
    let v = finite_vec3(name, v)?;
    let len = v.length();
    if len > 0.0 && len.is_finite() && (v / len).is_finite() {
        Ok(v / len)
    } else {
        Err(ParamError::new(
            name,
            "a non-zero vector",
            format!("{},{},{}", v.x, v.y, v.z),
        ))
    }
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
}
