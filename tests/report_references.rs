//! The reference renders' cache (`report::references`): a reference found in the previous
//! report's folder is copied, not rendered again; a change of its scene file, its
//! overrides, its spp or the code renders it again. A toy evaluator counts the renders and
//! writes tiny images in the render contract's layout.

use mclab::ParamError;
use mclab::experiment::evaluate::Evaluate;
use mclab::experiment::results::{Row, Value};
use mclab::experiment::runner::Cell;
use mclab::experiment::spec::CellKind;
use mclab::report::references::{Wanted, render_all};
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};

mod common;
use common::temp;

/// Renders 4 × 4 images of the cell's seed; counts its renders; `code` is its identity.
struct Counting {
    renders: AtomicUsize,
    code: String,
}

fn pfm(path: &Path, v: f32) {
    let mut bytes = b"Pf\n4 4\n-1.0\n".to_vec();
    for _ in 0..16 {
        bytes.extend(v.to_le_bytes());
    }
    std::fs::write(path, bytes).unwrap();
}

impl Evaluate for Counting {
    fn available(&self, _: CellKind) -> bool {
        true
    }

    fn evaluate(&self, cell: &Cell, dir: &Path) -> Result<Vec<Row>, ParamError> {
        self.renders.fetch_add(1, Ordering::SeqCst);
        let renders = dir.join("renders");
        std::fs::create_dir_all(&renders).unwrap();
        let stem = format!("cell{:04}-{}", cell.index, cell.estimator);
        pfm(&renders.join(format!("{stem}.pfm")), cell.samples as f32);
        pfm(&renders.join(format!("{stem}.variance.pfm")), 0.01);
        std::fs::write(renders.join(format!("{stem}.png")), b"png").unwrap();
        let mut r = Row::default();
        r.set("image", Value::Text(format!("renders/{stem}.png")));
        r.set("seconds", Value::Num(0.5));
        Ok(vec![r])
    }

    fn code_id(&self) -> String {
        self.code.clone()
    }
}

#[test]
fn references_are_cached_until_the_scene_or_the_code_changes() {
    let root = temp("references-cache");
    let scene = root.join("scene.toml");
    std::fs::write(&scene, "# a scene\n").unwrap();
    let wanted = vec![Wanted {
        scene: scene.to_str().unwrap().to_string(),
        params: vec![("camera.width".into(), "4".into())],
        integrator: "mis".into(),
        spp: 64,
        seed: 1,
    }];
    let ev = Counting {
        renders: AtomicUsize::new(0),
        code: "build-1".into(),
    };
    let (first, second, third) = (root.join("a"), root.join("b"), root.join("c"));
    // No previous report: rendered.
    let r = render_all(&wanted, &ev, &root.join("none"), &first);
    let r0 = r[0].as_ref().unwrap();
    assert!(!r0.cached);
    assert_eq!(r0.mean.data, vec![64.0; 16]);
    assert_eq!(r0.seconds, Some(0.5));
    assert_eq!(ev.renders.load(Ordering::SeqCst), 1);
    // The first report as the previous one: copied, not rendered.
    let r = render_all(&wanted, &ev, &first, &second);
    assert!(r[0].as_ref().unwrap().cached);
    assert_eq!(ev.renders.load(Ordering::SeqCst), 1);
    assert!(second.join(&r[0].as_ref().unwrap().image).exists());
    // A changed scene file: rendered again.
    std::fs::write(&scene, "# a scene, changed\n").unwrap();
    let r = render_all(&wanted, &ev, &second, &third);
    assert!(!r[0].as_ref().unwrap().cached);
    assert_eq!(ev.renders.load(Ordering::SeqCst), 2);
    // Other code: rendered again; other spp: rendered again.
    let other = Counting {
        renders: AtomicUsize::new(0),
        code: "build-2".into(),
    };
    let r = render_all(&wanted, &other, &third, &root.join("d"));
    assert!(!r[0].as_ref().unwrap().cached);
    let more = vec![Wanted {
        spp: 128,
        ..wanted[0].clone()
    }];
    let r = render_all(&more, &ev, &third, &root.join("e"));
    assert!(!r[0].as_ref().unwrap().cached);
    assert_eq!(r[0].as_ref().unwrap().mean.data, vec![128.0; 16]);
    let _ = std::fs::remove_dir_all(&root);
}
