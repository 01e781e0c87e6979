//! Reference renders: each scene view the report shows rendered once at high spp, by `mis`
//! (the full-transport reference, the most efficient unbiased integrator of the catalog on
//! these scenes) and by `light` (the direct-only reference, for the direct-only `light`
//! integrator), cached between reports.
//!
//! # Cache
//!
//! A reference is a render cell evaluated like any other ([`Evaluate`]), its files named by
//! a key: the FNV-1a hash of the scene file's text, the overrides, integrator, spp, seed
//! and the evaluator's code identity ([`Evaluate::code_id`]: a hash of the `mclab`
//! executable). The report looks for `KEY.pfm`, `KEY.variance.pfm`, `KEY.png` and
//! `KEY.row.json` in the previous report's `references/` folder and copies them forward;
//! otherwise it renders them. A change of the scene file, the overrides, the counts or the
//! code changes the key, so the reference is rendered again.
//!
//! # Example
//!
//! ```
//! use mclab::report::references::{Wanted, key};
//! let w = Wanted {
//!     scene: "experiments/scenes/shadow.toml".into(),
//!     params: vec![("camera.width".into(), "64".into())],
//!     integrator: "mis".into(),
//!     spp: 1024,
//!     seed: 1,
//! };
//! assert_ne!(key(&w, "a scene", "code"), key(&w, "a changed scene", "code"));
//! assert_ne!(key(&w, "a scene", "code"), key(&w, "a scene", "new code"));
//! ```

use crate::experiment::evaluate::{Evaluate, Image, read_pfm, resolve_scene};
use crate::experiment::param_value::ParamValue;
use crate::experiment::results::{Row, Value};
use crate::experiment::runner::Cell;
use crate::experiment::spec::CellKind;
use crate::points::PointSet;
use std::path::{Path, PathBuf};

/// The folder of the references inside the report.
pub const FOLDER: &str = "references";

/// The seed of every reference render.
pub const REFERENCE_SEED: u64 = 0x5eed_000c;

/// The full-transport reference integrator.
pub const FULL: &str = "mis";

/// The direct-only reference integrator.
pub const DIRECT: &str = "light";

/// A reference to render.
#[derive(Debug, Clone, PartialEq)]
pub struct Wanted {
    /// The scene file, as the specs name it.
    pub scene: String,
    /// Its overrides (`--set`), in name order.
    pub params: Vec<(String, String)>,
    /// The integrator.
    pub integrator: String,
    /// Samples per pixel.
    pub spp: u64,
    /// The seed.
    pub seed: u64,
}

/// A rendered reference.
#[derive(Debug, Clone, PartialEq)]
pub struct Reference {
    /// What it is.
    pub wanted: Wanted,
    /// Its cache key.
    pub key: String,
    /// Its PNG, relative to the report's folder.
    pub image: String,
    /// Its mean image.
    pub mean: Image,
    /// The variance of each pixel's mean.
    pub variance: Image,
    /// Its render time, seconds (of the render that made it, when copied from the cache).
    pub seconds: Option<f64>,
    /// Whether it came from the previous report's cache.
    pub cached: bool,
}

impl Reference {
    /// Whether it is the direct-only reference.
    pub fn direct_only(&self) -> bool {
        self.wanted.integrator == DIRECT
    }
}

/// FNV-1a, 64 bits (Fowler, Noll, Vo): a stable hash of bytes, for cache keys.
pub fn fnv1a(bytes: &[u8], mut h: u64) -> u64 {
    for b in bytes {
        h ^= *b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// The FNV-1a offset basis.
pub const FNV_BASIS: u64 = 0xcbf2_9ce4_8422_2325;

/// The cache key of `w` with scene text `scene_text` and code identity `code`.
pub fn key(w: &Wanted, scene_text: &str, code: &str) -> String {
    let mut h = FNV_BASIS;
    for part in [scene_text, &w.integrator, code] {
        h = fnv1a(part.as_bytes(), h);
        h = fnv1a(&[0], h);
    }
    for (k, v) in &w.params {
        h = fnv1a(format!("{k}={v}").as_bytes(), h);
        h = fnv1a(&[0], h);
    }
    h = fnv1a(&w.spp.to_le_bytes(), h);
    h = fnv1a(&w.seed.to_le_bytes(), h);
    format!("{:016x}", h)
}

/// The reference spp for a view whose largest test render has `test_spp` (at the report's
/// size) and `pixels` pixels: 16 × `test_spp`, at least 64 and at most 2048, and at most
/// 2²⁴ paths in all (at least 64 spp).
pub fn reference_spp(test_spp: u64, pixels: u64) -> u64 {
    (16 * test_spp)
        .clamp(64, 2048)
        .min(((1u64 << 24) / pixels.max(1)).max(64))
}

fn row_to_json(row: &Row) -> serde_json::Value {
    let mut m = serde_json::Map::new();
    for (k, v) in row.columns() {
        m.insert(
            k.clone(),
            match v {
                Value::Num(x) => serde_json::Number::from_f64(*x)
                    .map(serde_json::Value::Number)
                    .unwrap_or(serde_json::Value::Null),
                Value::Text(t) => serde_json::Value::String(t.clone()),
            },
        );
    }
    serde_json::Value::Object(m)
}

/// The files of a reference with key `key` in `folder`: mean, variance, PNG, row.
fn files(folder: &Path, key: &str) -> [PathBuf; 4] {
    [
        folder.join(format!("{key}.pfm")),
        folder.join(format!("{key}.variance.pfm")),
        folder.join(format!("{key}.png")),
        folder.join(format!("{key}.row.json")),
    ]
}

/// Renders (or copies from `previous/references/`) every reference of `wanted` into
/// `dir/references/`; a reference that cannot be made is `Err` with the reason.
pub fn render_all(
    wanted: &[Wanted],
    evaluator: &dyn Evaluate,
    previous: &Path,
    dir: &Path,
) -> Vec<Result<Reference, String>> {
    let folder = dir.join(FOLDER);
    if let Err(e) = std::fs::create_dir_all(&folder) {
        return wanted.iter().map(|_| Err(e.to_string())).collect();
    }
    let code = evaluator.code_id();
    wanted
        .iter()
        .map(|w| one(w, evaluator, &code, &previous.join(FOLDER), &folder))
        .collect()
}

fn one(
    w: &Wanted,
    evaluator: &dyn Evaluate,
    code: &str,
    cache: &Path,
    folder: &Path,
) -> Result<Reference, String> {
    let scene_path = resolve_scene(&w.scene);
    let text = std::fs::read_to_string(&scene_path)
        .map_err(|e| format!("{}: {e}", scene_path.display()))?;
    let k = key(w, &text, code);
    let to = files(folder, &k);
    let from = files(cache, &k);
    let cached = from.iter().all(|p| p.exists());
    if cached {
        for (a, b) in from.iter().zip(&to) {
            crate::output::interrupt::while_running(|| std::fs::copy(a, b))
                .map_err(|e| format!("{}: {e}", a.display()))?;
        }
    } else {
        let tmp = folder.join(format!("{k}.tmp"));
        let cell = Cell {
            index: 0,
            sweep: 0,
            kind: CellKind::Render,
            case: w.scene.clone(),
            params: w
                .params
                .iter()
                .map(|(k, v)| (k.clone(), ParamValue::Text(v.clone())))
                .collect(),
            estimator: w.integrator.clone(),
            points: PointSet::Independent,
            samples: w.spp,
            repetition: 0,
            seed: w.seed,
            regions: Vec::new(),
        };
        let rows = evaluator
            .evaluate(&cell, &tmp)
            .map_err(|e| format!("reference render: {e}"))?;
        let row = rows.first().ok_or("reference render: no row")?;
        let image = row.text("image");
        let stem = image
            .strip_suffix(".png")
            .ok_or("reference render: no PNG")?
            .to_string();
        let made = [
            tmp.join(format!("{stem}.pfm")),
            tmp.join(format!("{stem}.variance.pfm")),
            tmp.join(&image),
        ];
        for (a, b) in made.iter().zip(&to) {
            crate::output::interrupt::while_running(|| std::fs::rename(a, b))
                .map_err(|e| format!("{}: {e}", a.display()))?;
        }
        let json = serde_json::to_string(&row_to_json(row)).map_err(|e| e.to_string())?;
        crate::output::interrupt::write(&to[3], json).map_err(|e| e.to_string())?;
        let _ = std::fs::remove_dir_all(&tmp);
    }
    let row_text = std::fs::read_to_string(&to[3]).map_err(|e| e.to_string())?;
    let row = Row::from_json(
        &serde_json::from_str(&row_text).map_err(|e| e.to_string())?,
        false,
    );
    Ok(Reference {
        wanted: w.clone(),
        key: k.clone(),
        image: format!("{FOLDER}/{k}.png"),
        mean: read_pfm(&to[0]).map_err(|e| e.to_string())?,
        variance: read_pfm(&to[1]).map_err(|e| e.to_string())?,
        seconds: row.num("seconds"),
        cached,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn wanted() -> Wanted {
        Wanted {
            scene: "experiments/scenes/shadow.toml".into(),
            params: vec![("light.radius".into(), "0.1".into())],
            integrator: "mis".into(),
            spp: 512,
            seed: 7,
        }
    }

    /// Any change of what is rendered, or of the code, changes the key; nothing else does.
    #[test]
    fn the_key_follows_the_scene_the_overrides_the_counts_and_the_code() {
        let w = wanted();
        let k = key(&w, "scene", "code");
        assert_eq!(k, key(&w.clone(), "scene", "code"));
        assert_eq!(k.len(), 16);
        let changed = [
            key(&w, "scene ", "code"),
            key(&w, "scene", "code2"),
            key(
                &Wanted {
                    params: vec![("light.radius".into(), "0.2".into())],
                    ..w.clone()
                },
                "scene",
                "code",
            ),
            key(
                &Wanted {
                    spp: 513,
                    ..w.clone()
                },
                "scene",
                "code",
            ),
            key(
                &Wanted {
                    integrator: "light".into(),
                    ..w.clone()
                },
                "scene",
                "code",
            ),
        ];
        for c in changed {
            assert_ne!(c, k);
        }
        // FNV-1a's published test vector: "a" → af63dc4c8601ec8c.
        assert_eq!(fnv1a(b"a", FNV_BASIS), 0xaf63_dc4c_8601_ec8c);
    }

    #[test]
    fn reference_spp_is_bounded() {
        assert_eq!(reference_spp(100, 128 * 128), 1024);
        assert_eq!(reference_spp(32, 128 * 128), 512);
        assert_eq!(reference_spp(2, 64 * 64), 64);
        assert_eq!(reference_spp(200, 64 * 64), 2048);
        assert_eq!(reference_spp(100, 1024 * 1024), 64);
    }
}
