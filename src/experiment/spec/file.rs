//! The TOML format of a spec as serde types: structure only (types, required keys, no
//! unknown keys); [`super::parse`] validates the values.

use super::super::param_value::ParamValue;
use serde::Deserialize;
use std::collections::BTreeMap;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct SpecFile {
    pub(super) name: String,
    pub(super) title: String,
    pub(super) question: String,
    pub(super) seed: u64,
    #[serde(default)]
    pub(super) repetitions: Option<u64>,
    #[serde(default)]
    pub(super) parallel: Option<bool>,
    pub(super) sweep: Vec<SweepFile>,
    #[serde(default)]
    pub(super) figure: Vec<FigureFile>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct SweepFile {
    #[serde(default)]
    pub(super) kind: Option<String>,
    #[serde(default)]
    pub(super) case: Option<String>,
    #[serde(default)]
    pub(super) scene: Option<String>,
    #[serde(default)]
    pub(super) params: BTreeMap<String, ParamFile>,
    #[serde(default)]
    pub(super) estimators: Option<OneOrMany<String>>,
    #[serde(default)]
    pub(super) integrators: Option<OneOrMany<String>>,
    #[serde(default)]
    pub(super) points: Option<OneOrMany<String>>,
    #[serde(default)]
    pub(super) samples: Option<OneOrMany<u64>>,
    #[serde(default)]
    pub(super) spp: Option<OneOrMany<u64>>,
    #[serde(default)]
    pub(super) regions: BTreeMap<String, [u32; 4]>,
}

#[derive(Deserialize)]
#[serde(untagged)]
pub(super) enum OneOrMany<T> {
    One(T),
    Many(Vec<T>),
}

impl<T> OneOrMany<T> {
    pub(super) fn into_vec(self) -> Vec<T> {
        match self {
            OneOrMany::One(x) => vec![x],
            OneOrMany::Many(v) => v,
        }
    }
}

#[derive(Deserialize)]
#[serde(untagged)]
pub(super) enum ScalarFile {
    Int(i64),
    Float(f64),
    Text(String),
}

impl From<ScalarFile> for ParamValue {
    fn from(s: ScalarFile) -> Self {
        match s {
            ScalarFile::Int(i) => ParamValue::Num(i as f64),
            ScalarFile::Float(x) => ParamValue::Num(x),
            ScalarFile::Text(t) => ParamValue::Text(t),
        }
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct LogSweep {
    pub(super) log_from: f64,
    pub(super) log_to: f64,
    pub(super) points: u64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct LinSweep {
    pub(super) from: f64,
    pub(super) to: f64,
    pub(super) points: u64,
}

#[derive(Deserialize)]
#[serde(untagged)]
pub(super) enum ParamFile {
    One(ScalarFile),
    Many(Vec<ScalarFile>),
    Log(LogSweep),
    Lin(LinSweep),
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct FigureFile {
    pub(super) name: String,
    #[serde(default)]
    pub(super) title: Option<String>,
    pub(super) x: String,
    pub(super) y: String,
    #[serde(default)]
    pub(super) x_label: Option<String>,
    #[serde(default)]
    pub(super) y_label: Option<String>,
    #[serde(default)]
    pub(super) x_log: bool,
    #[serde(default)]
    pub(super) y_log: bool,
    #[serde(default)]
    pub(super) group: Option<OneOrMany<String>>,
    #[serde(default)]
    pub(super) error_bars: bool,
    #[serde(default)]
    pub(super) theory: Option<String>,
    #[serde(default)]
    pub(super) fit: bool,
    #[serde(default)]
    pub(super) filter: BTreeMap<String, ScalarFile>,
    #[serde(default)]
    pub(super) fit_x_min: Option<f64>,
    #[serde(default)]
    pub(super) fit_x_max: Option<f64>,
    #[serde(default)]
    pub(super) fit_regimes: Vec<RegimeFile>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RegimeFile {
    pub(super) name: String,
    #[serde(default)]
    pub(super) x_min: Option<f64>,
    #[serde(default)]
    pub(super) x_max: Option<f64>,
}
