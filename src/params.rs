//! `--param key=value` parsing: numbers, vectors (`0.7,0.2,2`) and polygons
//! (`x,y,z;x,y,z;...`), with every key accounted for — an unknown key is an error that
//! lists the allowed ones, never silently ignored.

use crate::error::ParamError;
use glam::DVec3;
use std::cell::RefCell;
use std::collections::BTreeMap;

/// The `--param` values of one command, looked up by name and type.
#[derive(Debug, Default)]
pub struct Params {
    values: BTreeMap<String, String>,
    used: RefCell<Vec<String>>,
    /// Prefixed to names in value errors (`--param ` for command-line pairs).
    label: &'static str,
}

impl Params {
    /// Parses `key=value` strings; a repeated key or a malformed pair is an error.
    pub fn parse<S: AsRef<str>>(pairs: &[S]) -> Result<Params, ParamError> {
        let mut values = BTreeMap::new();
        for pair in pairs {
            let pair = pair.as_ref();
            let Some((k, v)) = pair.split_once('=') else {
                return Err(ParamError::new("--param", "key=value", format!("'{pair}'")));
            };
            let k = k.trim();
            if k.is_empty() {
                return Err(ParamError::new(
                    "--param",
                    "key=value with a non-empty key",
                    format!("'{pair}'"),
                ));
            }
            if values.insert(k.to_string(), v.trim().to_string()).is_some() {
                return Err(ParamError::new(
                    format!("--param {k}"),
                    "given once",
                    "it twice",
                ));
            }
        }
        Ok(Params {
            values,
            used: RefCell::new(Vec::new()),
            label: "--param ",
        })
    }

    /// Parameters from `(key, value)` pairs already split (e.g. from a TOML table).
    pub fn from_pairs<K: Into<String>, V: Into<String>>(
        pairs: impl IntoIterator<Item = (K, V)>,
    ) -> Params {
        let values = pairs
            .into_iter()
            .map(|(k, v)| (k.into(), v.into()))
            .collect();
        Params {
            values,
            used: RefCell::new(Vec::new()),
            label: "",
        }
    }

    fn raw(&self, name: &str) -> Option<&str> {
        let v = self.values.get(name)?;
        self.used.borrow_mut().push(name.to_string());
        Some(v.as_str())
    }

    /// Whether `name` was given.
    pub fn has(&self, name: &str) -> bool {
        self.values.contains_key(name)
    }

    /// A number, or `default` when absent. `nan`, `inf` and text that is not a number are errors.
    pub fn f64_or(&self, name: &str, default: f64) -> Result<f64, ParamError> {
        match self.raw(name) {
            None => Ok(default),
            Some(s) => parse_number(name, s).map_err(|e| e.within(self.label)),
        }
    }

    /// A 3-vector `x,y,z`, or `default` when absent.
    pub fn vec3_or(&self, name: &str, default: DVec3) -> Result<DVec3, ParamError> {
        match self.raw(name) {
            None => Ok(default),
            Some(s) => parse_vec3(name, s).map_err(|e| e.within(self.label)),
        }
    }

    /// A list of numbers `a,b,c,...`, or `default` when absent.
    pub fn list_or(&self, name: &str, default: &[f64]) -> Result<Vec<f64>, ParamError> {
        match self.raw(name) {
            None => Ok(default.to_vec()),
            Some(s) => s
                .split(',')
                .map(|x| parse_number(name, x).map_err(|e| e.within(self.label)))
                .collect(),
        }
    }

    /// A polygon `x,y,z;x,y,z;...`, or `default` when absent.
    pub fn vertices_or(&self, name: &str, default: &[DVec3]) -> Result<Vec<DVec3>, ParamError> {
        match self.raw(name) {
            None => Ok(default.to_vec()),
            Some(s) => s
                .split(';')
                .filter(|p| !p.trim().is_empty())
                .map(|p| parse_vec3(name, p).map_err(|e| e.within(self.label)))
                .collect(),
        }
    }

    /// Errors on any given key not among `allowed` (call after reading every parameter).
    pub fn reject_unknown(&self, allowed: &[&str]) -> Result<(), ParamError> {
        for k in self.values.keys() {
            if !allowed.contains(&k.as_str()) {
                let allowed = if allowed.is_empty() {
                    "none (this takes no parameters)".to_string()
                } else {
                    format!("one of: {}", allowed.join(", "))
                };
                return Err(ParamError::new(
                    format!("--param {k}"),
                    allowed,
                    format!("'{k}'"),
                ));
            }
        }
        Ok(())
    }

    /// The given pairs, sorted by key (for JSON output).
    pub fn pairs(&self) -> &BTreeMap<String, String> {
        &self.values
    }
}

/// Parses a finite number; `name` labels the error.
pub fn parse_number(name: &str, s: &str) -> Result<f64, ParamError> {
    let t = s.trim();
    match t.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err(ParamError::new(name, "a finite number", format!("'{t}'"))),
    }
}

/// Parses `x,y,z`.
pub fn parse_vec3(name: &str, s: &str) -> Result<DVec3, ParamError> {
    let parts: Vec<&str> = s.split(',').collect();
    if parts.len() != 3 {
        return Err(ParamError::new(
            name,
            "three comma-separated numbers x,y,z",
            format!("'{}'", s.trim()),
        ));
    }
    let mut v = [0.0; 3];
    for (i, p) in parts.iter().enumerate() {
        v[i] = parse_number(name, p)?;
    }
    Ok(DVec3::from_array(v))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_numbers_vectors_polygons() {
        let p = Params::parse(&[
            "radius=0.5",
            "center=0.7,0.2,2",
            "vertices=0,0,1;1,0,1;0,1,1",
        ])
        .unwrap();
        assert_eq!(p.f64_or("radius", 1.0).unwrap(), 0.5);
        assert_eq!(p.f64_or("absent", 1.0).unwrap(), 1.0);
        assert_eq!(
            p.vec3_or("center", DVec3::ZERO).unwrap(),
            DVec3::new(0.7, 0.2, 2.0)
        );
        assert_eq!(p.vertices_or("vertices", &[]).unwrap().len(), 3);
        assert!(p.reject_unknown(&["radius", "center", "vertices"]).is_ok());
    }

    #[test]
    fn rejects_bad_input_with_one_line() {
        assert!(Params::parse(&["radius"]).is_err());
        assert!(Params::parse(&["=1"]).is_err());
        assert!(Params::parse(&["a=1", "a=2"]).is_err());
        let p = Params::parse(&["radius=nan", "center=1,2", "colour=red"]).unwrap();
        assert_eq!(
            p.f64_or("radius", 1.0).unwrap_err().to_string(),
            "--param radius: must be a finite number, got 'nan'"
        );
        assert!(p.vec3_or("center", DVec3::ZERO).is_err());
        let e = p
            .reject_unknown(&["radius", "center"])
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "--param colour: must be one of: radius, center, got 'colour'"
        );
        assert!(parse_number("x", "inf").is_err());
        assert!(parse_number("x", "1e999").is_err());
    }
}
