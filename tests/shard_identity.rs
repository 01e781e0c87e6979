//! The identity of a sharded run (docs/distributed.md): a hash of the canonical text of the
//! parsed spec or scene (`shard::canonical`), so it is the same for the same run however its
//! files are formatted — whitespace, comments, key order, `0.5` or `5e-1`, a default
//! written out or left out — and different for any change of any value, down to the last
//! bit of a float, of the scene files a spec's renders load, or of an environment map's
//! pixels.
//!
//! Each test would catch an identity computed from the text of the files (formatting
//! matters), from a decimal printing of floats (the last ulp lost), from a description that
//! leaves out a field (a value that does not count), or from a `Debug` form (pinned below:
//! the canonical text is fixed by its rules, not by how this build prints its types).

use mclab::experiment::runner::Size;
use mclab::shard::canonical;
use mclab::shard::image::RenderJob;
use mclab::shard::study::Plan;
use mclab::tracer::integrator::{Integrator, IntegratorKind, Mutant};
use mclab::tracer::scene::Scene;
use std::path::Path;

mod common;
use common::temp;

const SHADOW: &str = include_str!("../experiments/scenes/shadow.toml");

/// The shadow scene written otherwise: comments, blank lines, tables inline or not, keys in
/// another order, numbers as `5e-1`, `4e1`, `10.0e0`, the default `up` and integrator
/// settings written out.
const SHADOW_REFORMATTED: &str = r#"
# the same scene, formatted otherwise
[integrator]
rr_start = 3
max_depth = 64

[camera]
height = 256
width = 256
fov_deg = 4.5e1
up = [ 0.0, 0.0, 1.0 ]      # the default, written out
look_at = [0, 0, 0.0]
eye = [0.0, -4.0, 2.6]

[[shape]]
type = "rectangle"
name = "ground"
edge_v = [0.0, 4e1, 0.0]
edge_u = [40.0, 0.0, 0.0]
center = [0.0, 0.0, 0.0]
[shape.material]
albedo = 5e-1
type = "diffuse"

[[shape]]
name = "blocker"
type = "rectangle"
center = [0.0, 0.0, 1.0]
edge_u = [1.0, 0.0, 0.0]
edge_v = [0.0, 1.0, 0.0]
material = { two_sided = true, type = "diffuse", albedo = 0.50 }

[[shape]]
emission = 10.0e0
radius = 0.5
normal = [0.0, 0.0, -1.0]
center = [0.0, 0.0, 3.0]
type = "disk"
name = "light"
material = { albedo = 0.0, type = "diffuse" }
"#;

/// A spec with an estimate sweep (parameters, points, sizes) and a figure.
const SPEC: &str = r#"
name = "ident"
title = "Identity"
question = "Is the identity canonical?"
seed = 77
[[sweep]]
case = "power"
estimators = ["uniform", "linear"]
points = ["independent", "sobol"]
samples = [3000, 70000]
params = { a = 0.5 }
[[figure]]
name = "variance"
x = "samples"
y = "variance"
fit = true
fit_x_min = 100.0
"#;

/// [`SPEC`] formatted otherwise, with the defaults `repetitions = 1` and `parallel = true`
/// written out.
const SPEC_REFORMATTED: &str = r#"
seed = 0x4d                    # 77
question = "Is the identity canonical?"
title = "Identity"
name = "ident"
repetitions = 1
parallel = true

[[sweep]]
params.a = 5e-1
samples = [ 3_000, 70_000 ]
points = [ "independent", "sobol" ]
estimators = [ "uniform", "linear" ]
case = "power"

[[figure]]
fit_x_min = 1e2
fit = true
y = "variance"
x = "samples"
name = "variance"
"#;

fn integrator(kind: IntegratorKind, scene: &Scene) -> Integrator {
    Integrator {
        kind,
        settings: scene.settings,
        mutant: Mutant::None,
    }
}

/// The identity of a render of scene text `text` (files relative to `dir`) with `sets`.
fn render_identity(text: &str, sets: &[&str], dir: &Path, spp: u64, seed: u64) -> String {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let scene = Scene::from_toml(text, &sets, dir).unwrap();
    let it = integrator(IntegratorKind::Mis, &scene);
    RenderJob {
        scene_name: "s",
        scene: &scene,
        integrator: &it,
        spp,
        seed,
    }
    .identity()
}

fn spec_identity(text: &str) -> String {
    Plan::new(text, Size::Default).unwrap().identity
}

#[test]
fn reformatting_a_scene_or_a_spec_keeps_the_identity() {
    let dot = Path::new(".");
    let a = render_identity(SHADOW, &[], dot, 64, 5);
    assert_eq!(a, render_identity(SHADOW_REFORMATTED, &[], dot, 64, 5));
    assert_eq!(a.len(), 16);
    // An override equal to the file's value is no change; the scene's path is not part
    // of the run.
    assert_eq!(
        a,
        render_identity(SHADOW, &["light.radius=5e-1"], dot, 64, 5)
    );
    assert_eq!(spec_identity(SPEC), spec_identity(SPEC_REFORMATTED));
    assert_eq!(
        Plan::new(SPEC, Size::Quick).unwrap().identity,
        Plan::new(SPEC_REFORMATTED, Size::Quick).unwrap().identity
    );
}

/// Every numeric or boolean leaf of `table`, with its path (`shape[2].material.albedo`).
fn leaves(v: &toml::Value, path: String, out: &mut Vec<String>) {
    match v {
        toml::Value::Table(t) => {
            for (k, x) in t {
                let p = if path.is_empty() {
                    k.clone()
                } else {
                    format!("{path}.{k}")
                };
                leaves(x, p, out);
            }
        }
        toml::Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                leaves(x, format!("{path}[{i}]"), out);
            }
        }
        toml::Value::Integer(_) | toml::Value::Float(_) | toml::Value::Boolean(_) => out.push(path),
        _ => {}
    }
}

/// `v` at `path` changed by the least step: a float to the next float up (`next_up`), an
/// integer by one, a boolean flipped.
fn nudge(v: &mut toml::Value, path: &str) {
    let mut cur = v;
    for part in path.split('.') {
        let (key, idx) = match part.split_once('[') {
            Some((k, rest)) => (k, Some(rest)),
            None => (part, None),
        };
        cur = cur.get_mut(key).unwrap();
        if let Some(rest) = idx {
            for i in rest.split('[') {
                let i: usize = i.trim_end_matches(']').parse().unwrap();
                cur = cur.get_mut(i).unwrap();
            }
        }
    }
    *cur = match &*cur {
        toml::Value::Float(x) => toml::Value::Float(x.next_up()),
        toml::Value::Integer(i) => toml::Value::Integer(i + 1),
        toml::Value::Boolean(b) => toml::Value::Boolean(!b),
        other => other.clone(),
    };
}

/// Changing any one value of the scene by its least step (a float by one ulp), any
/// value of the spec, the spp, the seed or the integrator changes the identity; so does
/// a shape's name.
#[test]
fn changing_any_value_changes_the_identity() {
    let dot = Path::new(".");
    let base = render_identity(SHADOW, &[], dot, 64, 5);
    let table: toml::Value = toml::from_str(SHADOW).unwrap();
    let mut paths = Vec::new();
    leaves(&table, String::new(), &mut paths);
    assert!(paths.len() >= 30, "{paths:?}");
    let mut seen = std::collections::BTreeSet::from([base.clone()]);
    for p in &paths {
        let mut t = table.clone();
        nudge(&mut t, p);
        let text = toml::to_string(&t).unwrap();
        let id = render_identity(&text, &[], dot, 64, 5);
        assert!(
            seen.insert(id),
            "{p}: changed, same identity as another scene"
        );
    }
    for other in [
        render_identity(SHADOW, &[], dot, 65, 5),
        render_identity(SHADOW, &[], dot, 64, 6),
        render_identity(SHADOW, &["ground.name=\"floor\""], dot, 64, 5),
        render_identity(SHADOW, &["integrator.max_depth=5"], dot, 64, 5),
    ] {
        assert!(seen.insert(other));
    }
    let scene = Scene::from_toml(SHADOW, &[], dot).unwrap();
    let job = |it: &Integrator| {
        RenderJob {
            scene_name: "s",
            scene: &scene,
            integrator: it,
            spp: 64,
            seed: 5,
        }
        .identity()
    };
    let mut mutant = integrator(IntegratorKind::Mis, &scene);
    assert_eq!(job(&mutant), base);
    mutant.mutant = Mutant::BsdfWrongPdf;
    assert!(
        seen.insert(job(&mutant)),
        "the mutant is another integrator"
    );
    assert!(seen.insert(job(&integrator(IntegratorKind::Nee, &scene))));

    let base = spec_identity(SPEC);
    let table: toml::Value = toml::from_str(SPEC).unwrap();
    let mut paths = Vec::new();
    leaves(&table, String::new(), &mut paths);
    assert!(paths.len() >= 6, "{paths:?}");
    let mut seen = std::collections::BTreeSet::from([base]);
    for p in &paths {
        let mut t = table.clone();
        nudge(&mut t, p);
        let id = spec_identity(&toml::to_string(&t).unwrap());
        assert!(
            seen.insert(id),
            "{p}: changed, same identity as another spec"
        );
    }
    for (from, to) in [
        ("\"linear\"]", "\"tabulated\"]"),
        ("name = \"ident\"", "name = \"other\""),
        ("y = \"variance\"", "y = \"std_error\""),
    ] {
        assert!(seen.insert(spec_identity(&SPEC.replace(from, to))), "{to}");
    }
    assert!(seen.insert(Plan::new(SPEC, Size::Quick).unwrap().identity));
}

/// What a run loads from other files counts too: a spec's render cells' scene file (the
/// spec text unchanged), and an environment map's pixels (the scene text unchanged).
#[test]
fn the_files_a_run_loads_are_part_of_its_identity() {
    let dir = temp("files");
    let scene = dir.join("scene.toml");
    let small = SHADOW
        .replace("width = 256", "width = 8")
        .replace("height = 256", "height = 8");
    std::fs::write(&scene, &small).unwrap();
    let spec = format!(
        "name = \"r\"\ntitle = \"R\"\nquestion = \"?\"\nseed = 1\n[[sweep]]\nkind = \"render\"\n\
         scene = \"{}\"\nintegrators = \"nee\"\nspp = 4\n",
        scene.display()
    );
    let a = spec_identity(&spec);
    std::fs::write(&scene, small.replace("radius = 0.5", "radius = 0.25")).unwrap();
    assert_ne!(a, spec_identity(&spec));
    std::fs::write(&scene, &small).unwrap();
    assert_eq!(a, spec_identity(&spec));

    let sky = |top: f64| {
        mclab::tracer::image_io::pfm_bytes(4, 2, &[top, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0])
    };
    std::fs::write(dir.join("sky.pfm"), sky(1.0)).unwrap();
    let text = format!("{small}\n[environment]\nmap = \"sky.pfm\"\n");
    let a = render_identity(&text, &[], &dir, 4, 1);
    std::fs::write(dir.join("sky.pfm"), sky(1.5)).unwrap();
    assert_ne!(a, render_identity(&text, &[], &dir, 4, 1));
    std::fs::write(dir.join("sky.pfm"), sky(1.0)).unwrap();
    assert_eq!(a, render_identity(&text, &[], &dir, 4, 1));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The canonical text of a small scene, pinned: it follows from the rules of
/// `shard::canonical` and the scene format's field names, not from how this build prints
/// its types. Parts written by any build with the same rules and format keep merging; a
/// change here is a change of the canonical version or of the part format version.
#[test]
fn the_canonical_text_is_fixed_by_its_rules() {
    let text = "[camera]\neye = [0.0, -1.0, 0.0]\nlook_at = [0.0, 0.0, 0.0]\nfov_deg = 90.0\n\
                width = 2\nheight = 1\n[[shape]]\nname = \"lamp\"\ntype = \"sphere\"\n\
                center = [0.0, 0.0, 0.0]\nradius = 0.5\nemission = 1.0\n";
    let scene = Scene::from_toml(text, &[], Path::new(".")).unwrap();
    let got = canonical::text(scene.description()).unwrap();
    let f = |x: f64| format!("f64:{:016x}", x.to_bits());
    let (zero, one, half) = (f(0.0), f(1.0), f(0.5));
    let want = format!(
        "mclab-canonical/1 {{\"camera\":{{\"eye\":[{zero},{},{zero}],\"fov_deg\":{},\
         \"height\":1,\"look_at\":[{zero},{zero},{zero}],\"up\":[{zero},{zero},{one}],\
         \"width\":2}},\"environment\":null,\"integrator\":{{\"max_depth\":64,\"rr_start\":3}},\
         \"lights\":[],\"shapes\":[{{\"center\":[{zero},{zero},{zero}],\"edge_u\":null,\
         \"edge_v\":null,\"emission\":{one},\"material\":null,\"name\":\"lamp\",\
         \"normal\":null,\"radius\":{half},\"reverse_orientation\":false,\"type\":\"sphere\",\
         \"vertices\":null}}]}}",
        f(-1.0),
        f(90.0),
    );
    assert_eq!(got, want);
}
