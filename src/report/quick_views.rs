//! The report's `--quick` views: every render sweep whose camera is at least
//! [`QUICK_MIN_WIDTH`] pixels wide is rendered at half its width and height, its pixel
//! regions halved with it, so the quick report keeps the default report's scenes, sample
//! counts ÷ 8 and sections at a quarter of the pixels (the default renders the images it
//! shows at 256 × 256; `--quick` at 128 × 128).
//!
//! Halving is exact for a region whose corners are all even: pixel `k` of the half-size
//! view covers pixels `2k` and `2k + 1` of the full one, so the region covers the same part
//! of the image. A sweep with a region of an odd corner, or with an odd or non-numeric
//! camera size, is left at its size.

use crate::experiment::param_value::ParamValue;
use crate::experiment::spec::{CellKind, Spec, Sweep};

/// The smallest camera width halved at `--quick`.
pub const QUICK_MIN_WIDTH: f64 = 256.0;

/// `spec` with its large render sweeps at half width and height.
pub fn halve_views(spec: &Spec) -> Spec {
    let mut out = spec.clone();
    for s in &mut out.sweeps {
        if let Some(h) = halved(s) {
            *s = h;
        }
    }
    out
}

/// The sweep at half size, if it is a render sweep that can be halved exactly.
fn halved(s: &Sweep) -> Option<Sweep> {
    if s.kind != CellKind::Render {
        return None;
    }
    let even = |v: f64| v >= QUICK_MIN_WIDTH && v % 2.0 == 0.0;
    let mut out = s.clone();
    let mut found = false;
    for p in &mut out.params {
        if p.name == "camera.width" || p.name == "camera.height" {
            for v in &mut p.values {
                match v {
                    ParamValue::Num(x) if even(*x) => *x /= 2.0,
                    _ => return None,
                }
            }
            found = true;
        }
    }
    if !found {
        return None;
    }
    for r in &mut out.regions {
        if r.rect.iter().any(|c| c % 2 != 0) {
            return None;
        }
        r.rect = r.rect.map(|c| c / 2);
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(size: u32, region: &str) -> Spec {
        Spec::from_toml_str(&format!(
            r#"
            name = "q"
            title = "Q"
            question = "?"
            seed = 1
            [[sweep]]
            kind = "render"
            scene = "experiments/scenes/caustic.toml"
            integrators = "mis"
            spp = 16
            params = {{ "camera.width" = {size}, "camera.height" = {size} }}
            regions = {{ caustic = {region} }}
            [[sweep]]
            case = "disk"
            estimators = "light-area"
            samples = 100
            "#
        ))
        .unwrap()
    }

    #[test]
    fn large_views_are_halved_with_their_regions_and_others_kept() {
        let h = halve_views(&spec(256, "[110, 150, 134, 166]"));
        let w = &h.sweeps[0].params;
        assert!(
            w.iter().all(|p| p.values == [ParamValue::Num(128.0)]),
            "{w:?}"
        );
        assert_eq!(h.sweeps[0].regions[0].rect, [55, 75, 67, 83]);
        assert_eq!(h.sweeps[1], spec(256, "[0, 0, 2, 2]").sweeps[1]);
        // Below the threshold, or a region of an odd corner: left as written.
        let small = spec(128, "[0, 0, 2, 2]");
        assert_eq!(halve_views(&small), small);
        let odd = spec(256, "[1, 0, 2, 2]");
        assert_eq!(halve_views(&odd), odd);
    }
}
