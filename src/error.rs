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
    /// A new error for parameter `name`: `allowed` in words (its numbers written by
    /// [`fmt_number`]), `got` shown by its type ([`Shown`]: a number as `1e300`, not the
    /// 301 digits of `f64`'s `Display`; text as it was given).
    pub fn new(name: impl Into<String>, allowed: impl Into<String>, got: impl Shown) -> Self {
        Self {
            name: name.into(),
            allowed: allowed.into(),
            got: got.shown(),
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

/// A value as an error message shows what was given: numbers by [`fmt_number`], vectors by
/// [`fmt_vec3`], integers and text as they are.
pub trait Shown {
    /// The text of the value in a message.
    fn shown(&self) -> String;
}

impl Shown for f64 {
    fn shown(&self) -> String {
        fmt_number(*self)
    }
}

impl Shown for glam::DVec3 {
    fn shown(&self) -> String {
        fmt_vec3(*self)
    }
}

impl Shown for str {
    fn shown(&self) -> String {
        self.to_owned()
    }
}

impl Shown for String {
    fn shown(&self) -> String {
        self.clone()
    }
}

impl<T: Shown + ?Sized> Shown for &T {
    fn shown(&self) -> String {
        (**self).shown()
    }
}

/// Integers are short whatever their size: shown by `Display`.
macro_rules! shown_by_display {
    ($($t:ty),*) => {$(
        impl Shown for $t {
            fn shown(&self) -> String {
                self.to_string()
            }
        }
    )*};
}
shown_by_display!(
    u8, u16, u32, u64, u128, usize, i8, i16, i32, i64, isize, char, bool
);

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
        Err(ParamError::new(
            name,
            format!("in [{}, {}]", fmt_number(lo), fmt_number(hi)),
            value,
        ))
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
        assert_eq!(ParamError::new("v", "x", 1e300).got, "1e300");
        let e = ParamError::new("v", "x", glam::DVec3::new(1e300, 0.0, -1e-300));
        assert_eq!(e.got, "1e300,0,-1e-300");
        let e = in_range("c", 1e300, -1e200, 1e200).unwrap_err();
        assert_eq!(e.to_string(), "c: must be in [-1e200, 1e200], got 1e300");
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
