//! Shadow regions from the scene's geometry: which ground pixels of the shadow scene are
//! fully lit, in the penumbra or in the umbra, by exact occlusion tests of the light's disk
//! against the blocker.
//!
//! # Classifying a ground point
//!
//! Let the light be the disk `D` (center `c`, unit normal `n_l`, radius `r`) and the blocker
//! the parallelogram `B` (center `c_b`, edges `e_u`, `e_v`, unit normal `n_b`). When the
//! plane of `B` separates the receiver point `p` from the whole disk, the segment from `p` to
//! a light point `l` crosses that plane once, at `x(l) = p + s(l − p)` with
//! `s = d_p/(d_p − d_l)` (`d` the signed distance to the plane). Each of the four edge
//! conditions of `B` (`(x − c_b)·g ≤ ½` for `g = ±e_u*, ±e_v*`, the dual basis) becomes,
//! after multiplying by `|d_p − d_l| > 0`, a *linear* inequality in `l`. So the occluded
//! part of the light is `D ∩ P`, with `P` a convex polygon (possibly unbounded) in the
//! light's plane given by four half-planes `n_k·x ≤ h_k` (unit `n_k`, disk center at 0):
//!
//! - **umbra** (no light point visible): `D ⊂ P` ⇔ `h_k ≥ r` for all `k`;
//! - **fully lit** (the whole light visible): `D ∩ P = ∅` ⇔ `dist(0, P) ≥ r`, the distance
//!   taken over the candidate nearest points (projections on each line, pairwise vertices);
//! - **penumbra**: otherwise.
//!
//! When `p` and the whole disk are on the same side of the blocker's plane nothing is
//! occluded (lit). Points the light does not wholly face (behind its plane, or the disk
//! partly below `p`'s horizon) and disks straddling the blocker's plane are not classified.
//!
//! # Pixels
//!
//! The tracer's camera has a box filter: a pixel's samples cover its whole footprint. A
//! pixel gets a class only when every point of a `(k+1) × (k+1)` lattice over its
//! footprint (corners included; [`LATTICE`]) sees the ground first and has that class;
//! pixels that straddle a boundary, see the blocker, or miss the ground are left out. The
//! umbra is an intersection of convex sets (the blocker's shadow from each light point),
//! so a footprint whose corners are in the umbra is wholly in it; for the other classes the
//! lattice is a test at 25 points, not a proof.
//!
//! # Example
//!
//! ```
//! use glam::DVec3;
//! use mclab::report::regions::{Class, ShadowGeometry};
//! // The shadow scene: light of radius 0.5 at height 3, unit blocker at height 1.
//! let g = ShadowGeometry::new(DVec3::new(0.0, 0.0, 3.0), -DVec3::Z, 0.5,
//!     DVec3::new(0.0, 0.0, 1.0), DVec3::X, DVec3::Y).unwrap();
//! let at = |x: f64| g.classify(DVec3::new(x, 0.0, 0.0), DVec3::Z);
//! // On the ground along x the penumbra is [0.75 − r/2, 0.75 + r/2] = [0.5, 1].
//! assert_eq!(at(0.3), Some(Class::Umbra));
//! assert_eq!(at(0.8), Some(Class::Penumbra));
//! assert_eq!(at(1.2), Some(Class::Lit));
//! ```

use crate::error::{ParamError, direction, finite_vec3, positive};
use crate::experiment::evaluate::{Image, read_pfm, resolve_scene};
use crate::experiment::results::{Row, Value};
use crate::experiment::runner::Cell;
use crate::experiment::spec::CellKind;
use crate::math::Frame;
use crate::report::rows::{RegionColumn, region_column, render_image};
use crate::tracer::scene::Scene;
use crate::tracer::shape::Shape;
use glam::{DVec2, DVec3};
use std::path::Path;

/// The column of the `light` integrator's exact relative variance over the lit pixels
/// ([`super::traced_theory`]).
pub const THEORY_LIT: &str = "theory_lit_rel_variance";

/// Lattice subdivisions per pixel side: `(LATTICE + 1)²` test points per pixel.
pub const LATTICE: u32 = 4;

/// What a ground point sees of the light.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Class {
    /// The whole light is visible.
    Lit,
    /// Part of the light is visible.
    Penumbra,
    /// None of the light is visible.
    Umbra,
}

impl Class {
    /// Every class, in the order the results list them.
    pub const ALL: [Class; 3] = [Class::Lit, Class::Penumbra, Class::Umbra];

    /// The column prefix (`lit`, `penumbra`, `umbra`).
    pub fn name(self) -> &'static str {
        match self {
            Class::Lit => "lit",
            Class::Penumbra => "penumbra",
            Class::Umbra => "umbra",
        }
    }
}

/// A disk light and a parallelogram blocker.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShadowGeometry {
    center: DVec3,
    frame: Frame,
    radius: f64,
    blocker: DVec3,
    normal_b: DVec3,
    dual_u: DVec3,
    dual_v: DVec3,
}

impl ShadowGeometry {
    /// The light disk (`center`, unit `normal` it emits along, `radius`) and the blocker
    /// `blocker + a·edge_u + b·edge_v`, `a, b ∈ [−½, ½]`.
    pub fn new(
        center: DVec3,
        normal: DVec3,
        radius: f64,
        blocker: DVec3,
        edge_u: DVec3,
        edge_v: DVec3,
    ) -> Result<ShadowGeometry, ParamError> {
        let center = finite_vec3("light.center", center)?;
        let normal = direction("light.normal", normal)?;
        let radius = positive("light.radius", radius)?;
        let blocker = finite_vec3("blocker.center", blocker)?;
        let edge_u = finite_vec3("blocker.edge_u", edge_u)?;
        let edge_v = finite_vec3("blocker.edge_v", edge_v)?;
        let normal_b = direction("blocker.edge_v", edge_u.cross(edge_v))
            .map_err(|_| ParamError::new("blocker.edge_v", "not parallel to edge_u", "parallel"))?;
        // Dual basis in the blocker's plane: dual_u·edge_u = 1, dual_u·edge_v = 0.
        let dual_u = edge_v.cross(normal_b) / edge_u.dot(edge_v.cross(normal_b));
        let dual_v = normal_b.cross(edge_u) / edge_v.dot(normal_b.cross(edge_u));
        Ok(ShadowGeometry {
            center,
            frame: Frame::from_z(normal),
            radius,
            blocker,
            normal_b,
            dual_u,
            dual_v,
        })
    }

    /// The geometry of a scene with shapes `light` (an emitting disk) and `blocker` (a
    /// rectangle) beside `ground` and nothing else; `Err` says why a scene is not of that
    /// form. Returns the geometry and the ground's object index.
    pub fn from_scene(scene: &Scene) -> Result<(ShadowGeometry, usize), String> {
        let index = |name: &str| {
            scene
                .object_index(name)
                .ok_or_else(|| format!("no shape named {name}"))
        };
        let (ground, blocker, light) = (index("ground")?, index("blocker")?, index("light")?);
        if scene.objects().len() != 3 || scene.lights().len() != 1 {
            return Err("shapes other than ground, blocker and light, or other lights".into());
        }
        let Shape::Disk { center, n, radius } = scene.objects()[light].shape else {
            return Err("the light is not a disk".into());
        };
        if scene.objects()[light].emission <= 0.0 {
            return Err("the light does not emit".into());
        }
        let Shape::Rectangle {
            center: cb,
            edge_u,
            edge_v,
            ..
        } = scene.objects()[blocker].shape
        else {
            return Err("the blocker is not a rectangle".into());
        };
        ShadowGeometry::new(center, n, radius, cb, edge_u, edge_v)
            .map(|g| (g, ground))
            .map_err(|e| e.to_string())
    }

    /// The class of the receiver point `p` with unit normal `n`, or `None` where it is not
    /// defined (the light not wholly in front of `p`, or straddling the blocker's plane).
    pub fn classify(&self, p: DVec3, n: DVec3) -> Option<Class> {
        let (c, r, nl) = (self.center, self.radius, self.frame.z);
        // The light must face p, and lie wholly above p's horizon.
        if (p - c).dot(nl) <= 0.0 {
            return None;
        }
        let tilt = |m: DVec3| r * (1.0f64 - nl.dot(m).powi(2)).max(0.0).sqrt();
        if (c - p).dot(n) - tilt(n) <= 0.0 {
            return None;
        }
        let nb = self.normal_b;
        let dp = (p - self.blocker).dot(nb);
        let dc = (c - self.blocker).dot(nb);
        let reach = tilt(nb);
        if dp == 0.0 || dc.abs() <= reach {
            return None;
        }
        if dp * dc > 0.0 {
            return Some(Class::Lit); // p and the whole light on one side: nothing between
        }
        let sign = dp.signum();
        let (e1, e2) = (self.frame.x, self.frame.y);
        let mut lines: Vec<(DVec2, f64)> = Vec::with_capacity(4);
        for g in [self.dual_u, -self.dual_u, self.dual_v, -self.dual_v] {
            let a = (p - self.blocker).dot(g) - 0.5;
            let alpha = sign * (-a * e1.dot(nb) + dp * e1.dot(g));
            let beta = sign * (-a * e2.dot(nb) + dp * e2.dot(g));
            let gamma = sign * (a * (dp - dc) + dp * (c - p).dot(g));
            let len = alpha.hypot(beta);
            let scale = a.abs() + dp.abs() * g.length() * (1.0 + (c - p).length());
            if len <= 1e-14 * scale {
                if gamma > 0.0 {
                    return Some(Class::Lit); // this edge excludes every light point
                }
                continue;
            }
            lines.push((DVec2::new(alpha, beta) / len, -gamma / len));
        }
        if lines.iter().all(|&(_, h)| h >= r) {
            return Some(Class::Umbra);
        }
        if distance_to_polygon(&lines) >= r {
            Some(Class::Lit)
        } else {
            Some(Class::Penumbra)
        }
    }
}

/// The distance from the origin to `{x : n_k·x ≤ h_k ∀k}` (unit `n_k`); `∞` when empty.
fn distance_to_polygon(lines: &[(DVec2, f64)]) -> f64 {
    let tol = |x: DVec2, h: f64| 1e-12 * (1.0 + x.length() + h.abs());
    let feasible = |x: DVec2| lines.iter().all(|&(n, h)| n.dot(x) <= h + tol(x, h));
    if feasible(DVec2::ZERO) {
        return 0.0;
    }
    let mut best = f64::INFINITY;
    for (i, &(ni, hi)) in lines.iter().enumerate() {
        let foot = ni * hi;
        if feasible(foot) {
            best = best.min(foot.length());
        }
        for &(nj, hj) in &lines[i + 1..] {
            let det = ni.perp_dot(nj);
            if det.abs() < 1e-14 {
                continue;
            }
            // Solve ni·x = hi, nj·x = hj (Cramer).
            let x = DVec2::new(hi * nj.y - hj * ni.y, ni.x * hj - nj.x * hi) / det;
            if feasible(x) {
                best = best.min(x.length());
            }
        }
    }
    best
}

/// The class of each pixel (row-major from the top row; `None` for unclassified pixels) of
/// `scene`'s camera, by the lattice test of the module documentation.
pub fn pixel_classes(
    scene: &Scene,
    geometry: &ShadowGeometry,
    ground: usize,
) -> Vec<Option<Class>> {
    let cam = &scene.camera;
    let k = LATTICE;
    let mut out = Vec::with_capacity(cam.width as usize * cam.height as usize);
    for y in 0..cam.height {
        for x in 0..cam.width {
            let mut class = None;
            'lattice: for j in 0..=k {
                for i in 0..=k {
                    let u = DVec2::new(i as f64 / k as f64, j as f64 / k as f64);
                    let ray = cam.generate_ray(x, y, u);
                    let here = match scene.intersect(&ray, f64::INFINITY) {
                        Some((hit, o)) if o == ground => geometry.classify(hit.p, hit.n),
                        _ => None,
                    };
                    match (here, class) {
                        (None, _) => {
                            class = None;
                            break 'lattice;
                        }
                        (Some(h), None) if i == 0 && j == 0 => class = Some(h),
                        (Some(h), Some(c)) if h == c => {}
                        _ => {
                            class = None;
                            break 'lattice;
                        }
                    }
                }
            }
            out.push(class);
        }
    }
    out
}

/// Statistics of one class over a render: pixel count, mean radiance and mean per-sample
/// variance (`variance image × spp`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClassStats {
    /// Pixels of the class.
    pub pixels: usize,
    /// Mean of the mean image over them.
    pub mean: f64,
    /// Mean of the per-sample variance over them.
    pub sample_variance: f64,
    /// Standard error of that mean from its spread over the pixels, `sd/√pixels` (a
    /// conservative error: the spread includes true differences between pixels).
    pub sample_variance_se: f64,
}

/// The statistics of `class` over `mean` and `var` (the render's images) at `spp`.
pub fn class_stats(
    classes: &[Option<Class>],
    class: Class,
    mean: &Image,
    var: &Image,
    spp: u64,
) -> ClassStats {
    let (mut m, mut v, mut v2, mut n) = (0.0, 0.0, 0.0, 0usize);
    for (i, c) in classes.iter().enumerate() {
        if *c == Some(class) {
            let s = var.data[i] as f64 * spp as f64;
            m += mean.data[i] as f64;
            v += s;
            v2 += s * s;
            n += 1;
        }
    }
    let k = n.max(1) as f64;
    let spread = if n > 1 {
        ((v2 - v * v / k) / (k - 1.0)).max(0.0)
    } else {
        0.0
    };
    ClassStats {
        pixels: n,
        mean: m / k,
        sample_variance: v / k,
        sample_variance_se: (spread / k).sqrt(),
    }
}

/// Adds to the rows of a render cell of a shadow scene (see
/// [`ShadowGeometry::from_scene`]), for each class `R` of [`Class::ALL`]: `R_pixels`
/// and, where there are pixels, `R_mean`, `R_sample_variance` and `R_rel_variance =
/// R_sample_variance / R_mean²`, read from the render's images (`image` with `.pfm` and
/// `.variance.pfm` for `.png`, inside `dir`). Other cells, other scenes and renders without
/// images are left as they are. `R_rel_variance_lo`/`_hi` are ± 1.96 standard errors of
/// the mean per-sample variance over the region's pixels ([`ClassStats`]).
pub fn annotate(cell: &Cell, dir: &Path, rows: &mut [Row]) -> Result<(), ParamError> {
    if cell.kind != CellKind::Render {
        return Ok(());
    }
    let overrides: Vec<String> = cell
        .params
        .iter()
        .map(|(k, v)| format!("{k}={v}"))
        .collect();
    let Ok(scene) = Scene::load(&resolve_scene(&cell.case), &overrides) else {
        return Ok(()); // the render itself reported the scene's error
    };
    let Ok((geometry, ground)) = ShadowGeometry::from_scene(&scene) else {
        return Ok(());
    };
    let mut classes: Option<Vec<Option<Class>>> = None;
    for row in rows.iter_mut() {
        let Some(png) = render_image(row) else {
            continue;
        };
        let Some(stem) = png.strip_suffix(".png") else {
            continue;
        };
        let (mean_path, var_path) = (
            dir.join(format!("{stem}.pfm")),
            dir.join(format!("{stem}.variance.pfm")),
        );
        if !(mean_path.exists() && var_path.exists()) {
            continue;
        }
        let (mean, var) = (read_pfm(&mean_path)?, read_pfm(&var_path)?);
        let (w, h) = (scene.camera.width as usize, scene.camera.height as usize);
        if (mean.width, mean.height, var.width, var.height) != (w, h, w, h) {
            return Err(ParamError::new(
                mean_path.display().to_string(),
                format!("a {w} × {h} render (the scene's camera)"),
                format!("{} × {}", mean.width, mean.height),
            ));
        }
        let classes = classes.get_or_insert_with(|| pixel_classes(&scene, &geometry, ground));
        if cell.estimator == "light" {
            let lit: Vec<bool> = classes.iter().map(|c| *c == Some(Class::Lit)).collect();
            if let Some(t) = super::traced_theory::lit_rel_variance(&scene, ground, &lit) {
                row.set(THEORY_LIT, Value::Num(t));
            }
        }
        for class in Class::ALL {
            let s = class_stats(classes, class, &mean, &var, cell.samples);
            let mut set = |q: RegionColumn, x: f64| {
                row.set(&region_column(class.name(), q), Value::Num(x));
            };
            set(RegionColumn::Pixels, s.pixels as f64);
            if s.pixels == 0 {
                continue;
            }
            set(RegionColumn::Mean, s.mean);
            set(RegionColumn::SampleVariance, s.sample_variance);
            if s.mean != 0.0 {
                let m2 = s.mean * s.mean;
                set(RegionColumn::RelVariance, s.sample_variance / m2);
                // ± 1.96 standard errors of the mean per-sample variance (the region's
                // mean radiance, over many pixels, is taken as known).
                let half = 1.96 * s.sample_variance_se;
                set(
                    RegionColumn::RelVarianceLo,
                    (s.sample_variance - half).max(0.0) / m2,
                );
                set(RegionColumn::RelVarianceHi, (s.sample_variance + half) / m2);
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tracer::ray::Ray;

    /// The light (height 3, facing down, radius `r`) and unit blocker (height 1) of
    /// `experiments/scenes/shadow.toml`, the light-and-blocker scene of the Path tracing
    /// lecture's shadow images.
    fn shadow_toml_geometry(r: f64) -> ShadowGeometry {
        ShadowGeometry::new(
            DVec3::new(0.0, 0.0, 3.0),
            -DVec3::Z,
            r,
            DVec3::new(0.0, 0.0, 1.0),
            DVec3::X,
            DVec3::Y,
        )
        .unwrap()
    }

    /// By hand, for that geometry: seen from the ground point `(x, y, 0)` the
    /// blocker projects onto the light's plane as the square of half-side 3/2 about
    /// `(−2x, −2y)` (the blocker is a third of the way up). Lit when the disk misses it,
    /// umbra when the square holds the disk.
    fn by_hand(x: f64, y: f64, r: f64) -> Class {
        let (dx, dy) = (
            (2.0 * x.abs() - 1.5).max(0.0),
            (2.0 * y.abs() - 1.5).max(0.0),
        );
        if dx.hypot(dy) >= r {
            Class::Lit
        } else if 1.5 - 2.0 * x.abs() >= r && 1.5 - 2.0 * y.abs() >= r {
            Class::Umbra
        } else {
            Class::Penumbra
        }
    }

    #[test]
    fn boundaries_on_the_ground_are_where_the_hand_derivation_puts_them() {
        let at = |g: &ShadowGeometry, x: f64, y: f64| g.classify(DVec3::new(x, y, 0.0), DVec3::Z);
        let e = 1e-9;
        for r in [0.01, 0.5, 1.0] {
            let g = shadow_toml_geometry(r);
            // Along ±x and ±y: umbra below 3/4 − r/2, lit above 3/4 + r/2.
            for s in [1.0, -1.0] {
                let (inner, outer) = (0.75 - 0.5 * r, 0.75 + 0.5 * r);
                assert_eq!(at(&g, s * (inner - e), 0.0), Some(Class::Umbra), "r {r}");
                assert_eq!(at(&g, s * (inner + e), 0.0), Some(Class::Penumbra), "r {r}");
                assert_eq!(at(&g, 0.0, s * (outer - e)), Some(Class::Penumbra), "r {r}");
                assert_eq!(at(&g, 0.0, s * (outer + e)), Some(Class::Lit), "r {r}");
            }
            // Along the diagonal the lit boundary is a corner of the projected square:
            // √2·(2x − 3/2) = r.
            let corner = 0.75 + r / (2.0 * std::f64::consts::SQRT_2);
            assert_eq!(
                at(&g, corner - e, corner - e),
                Some(Class::Penumbra),
                "r {r}"
            );
            assert_eq!(at(&g, corner + e, -(corner + e)), Some(Class::Lit), "r {r}");
        }
        // A light wider than the blocker's projection has no umbra.
        assert_eq!(
            at(&shadow_toml_geometry(2.0), 0.0, 0.0),
            Some(Class::Penumbra)
        );
        // On a grid, everything agrees with the closed form.
        for r in [0.03, 0.5, 1.2] {
            let g = shadow_toml_geometry(r);
            for i in 0..=60 {
                for j in 0..=60 {
                    let (x, y) = (-1.5 + 0.05 * i as f64 + 1e-3, -1.5 + 0.05 * j as f64 + 2e-3);
                    assert_eq!(at(&g, x, y), Some(by_hand(x, y, r)), "({x}, {y}) r {r}");
                }
            }
        }
    }

    #[test]
    fn points_the_light_does_not_wholly_face_are_not_classified() {
        let g = shadow_toml_geometry(0.5);
        // Above the light (behind its emitting side).
        assert_eq!(g.classify(DVec3::new(0.0, 0.0, 4.0), DVec3::Z), None);
        // The disk partly below the receiver's horizon (receiver at height 3).
        // A receiver at the origin facing +x, tilted up by 0.1: the disk's center is
        // 0.3/√1.01 above its horizon, the disk reaches 0.5·√(1 − 0.01/1.01) below it.
        let tilted = DVec3::new(1.0, 0.0, 0.1).normalize();
        assert_eq!(g.classify(DVec3::ZERO, tilted), None);
        let steeper = DVec3::new(1.0, 0.0, 1.0).normalize();
        assert_eq!(g.classify(DVec3::ZERO, steeper), Some(Class::Umbra));
        // A disk straddling the blocker's plane.
        let straddle = ShadowGeometry::new(
            DVec3::new(0.0, 0.0, 1.0),
            DVec3::new(1.0, 0.0, -1.0).normalize(),
            0.5,
            DVec3::new(0.0, 0.0, 1.0),
            DVec3::X,
            DVec3::Y,
        )
        .unwrap();
        assert_eq!(straddle.classify(DVec3::new(3.0, 0.0, 0.0), DVec3::Z), None);
        // Receiver and light on the same side of the blocker's plane: nothing between.
        assert_eq!(
            g.classify(DVec3::new(3.0, 0.0, 1.5), DVec3::Z),
            Some(Class::Lit)
        );
        assert!(
            ShadowGeometry::new(DVec3::ZERO, DVec3::Z, 0.0, DVec3::Z, DVec3::X, DVec3::Y).is_err()
        );
        assert!(
            ShadowGeometry::new(DVec3::ZERO, DVec3::Z, 1.0, DVec3::Z, DVec3::X, DVec3::X).is_err()
        );
    }

    /// A random unit quaternion's rotation, and a translation.
    fn motion(rng: &mut rand_xoshiro::Xoshiro256PlusPlus) -> (glam::DQuat, DVec3) {
        use crate::points::stream::uniform;
        let q = glam::DQuat::from_xyzw(
            uniform(rng) - 0.5,
            uniform(rng) - 0.5,
            uniform(rng) - 0.5,
            uniform(rng) - 0.5,
        )
        .normalize();
        let t = DVec3::new(uniform(rng), uniform(rng), uniform(rng)) * 20.0 - 10.0;
        (q, t)
    }

    #[test]
    fn a_rigid_motion_changes_no_class() {
        const SEED: u64 = 0x5eed_0c1a;
        let mut rng = crate::points::stream::batch_rng(SEED, 0);
        for trial in 0..20 {
            let (q, t) = motion(&mut rng);
            let r = 0.05 + 0.1 * trial as f64;
            let g0 = shadow_toml_geometry(r);
            let g1 = ShadowGeometry::new(
                q * DVec3::new(0.0, 0.0, 3.0) + t,
                q * -DVec3::Z,
                r,
                q * DVec3::Z + t,
                q * DVec3::X,
                q * DVec3::Y,
            )
            .unwrap();
            for i in 0..=30 {
                for j in 0..=30 {
                    // Offsets keep the grid off the class boundaries (at 3/4 ± r/2).
                    let p = DVec3::new(
                        -1.6 + 0.107 * i as f64 + 1.37e-3,
                        -1.6 + 0.107 * j as f64 + 2.9e-3,
                        0.0,
                    );
                    let c0 = g0.classify(p, DVec3::Z);
                    let c1 = g1.classify(q * p + t, q * DVec3::Z);
                    assert_eq!(c0, c1, "trial {trial}: {p} r {r}");
                }
            }
        }
    }

    #[test]
    fn no_light_sample_contradicts_a_class_in_a_tilted_scene() {
        // A tilted blocker and a tilted light; visibility checked by the tracer's own
        // ray–rectangle test against 4096 uniform points of the disk per receiver point.
        const SEED: u64 = 0x5eed_0c1b;
        let (c, n, r) = (
            DVec3::new(0.2, -0.1, 3.0),
            DVec3::new(0.3, -0.2, -1.0).normalize(),
            0.6,
        );
        let (cb, eu, ev) = (
            DVec3::new(0.0, 0.1, 1.2),
            DVec3::new(1.0, 0.0, 0.35),
            DVec3::new(0.1, 0.8, -0.2),
        );
        let g = ShadowGeometry::new(c, n, r, cb, eu, ev).unwrap();
        let blocker = Shape::rectangle(cb, eu, ev, false).unwrap();
        let frame = Frame::from_z(n);
        let mut rng = crate::points::stream::batch_rng(SEED, 0);
        let lights: Vec<DVec3> = (0..4096)
            .map(|_| {
                let (u0, u1) = (
                    crate::points::stream::uniform(&mut rng),
                    crate::points::stream::uniform(&mut rng),
                );
                let (rho, phi) = (r * u0.sqrt(), std::f64::consts::TAU * u1);
                c + frame.x * rho * phi.cos() + frame.y * rho * phi.sin()
            })
            .collect();
        let mut seen = [0usize; 3];
        for i in 0..=24 {
            for j in 0..=24 {
                let p = DVec3::new(-1.8 + 0.15 * i as f64, -1.8 + 0.15 * j as f64, 0.0);
                let Some(class) = g.classify(p, DVec3::Z) else {
                    panic!("{p} not classified");
                };
                let hidden = lights
                    .iter()
                    .filter(|&&l| {
                        let d = l - p;
                        let ray = Ray::new(p, d.normalize());
                        blocker.intersect_t(&ray, d.length()).is_some()
                    })
                    .count();
                match class {
                    Class::Lit => assert_eq!(hidden, 0, "{p} lit"),
                    Class::Umbra => assert_eq!(hidden, lights.len(), "{p} umbra"),
                    Class::Penumbra => {}
                }
                if hidden > 0 && hidden < lights.len() {
                    assert_eq!(class, Class::Penumbra, "{p}: {hidden} hidden");
                }
                seen[Class::ALL.iter().position(|&k| k == class).unwrap()] += 1;
            }
        }
        assert!(seen.iter().all(|&k| k > 0), "every class occurs: {seen:?}");
    }

    fn shadow_scene(overrides: &[&str]) -> Scene {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments/scenes/shadow.toml");
        let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
        Scene::load(&path, &o).unwrap()
    }

    #[test]
    fn pixels_of_the_shadow_scene_agree_with_the_closed_form_at_any_size_and_radius() {
        for (size, r) in [(32, 0.5), (64, 0.05), (64, 1.0), (96, 0.3)] {
            let scene = shadow_scene(&[
                &format!("camera.width={size}"),
                &format!("camera.height={size}"),
                &format!("light.radius={r}"),
            ]);
            let (g, ground) = ShadowGeometry::from_scene(&scene).unwrap();
            // The closed form assumes shadow.toml's placement; say so if it moved.
            assert_eq!(
                g,
                shadow_toml_geometry(r),
                "shadow.toml's light or blocker moved"
            );
            let classes = pixel_classes(&scene, &g, ground);
            assert_eq!(classes.len(), size * size);
            let mut counts = [0usize; 3];
            for (i, c) in classes.iter().enumerate() {
                let Some(c) = c else { continue };
                let (x, y) = ((i % size) as u32, (i / size) as u32);
                for u in [DVec2::ZERO, DVec2::splat(0.5), DVec2::ONE] {
                    let ray = scene.camera.generate_ray(x, y, u);
                    let (hit, o) = scene.intersect(&ray, f64::INFINITY).unwrap();
                    assert_eq!(o, ground);
                    assert_eq!(*c, by_hand(hit.p.x, hit.p.y, r), "pixel ({x}, {y}) r {r}");
                }
                counts[Class::ALL.iter().position(|k| k == c).unwrap()] += 1;
            }
            assert!(counts[0] > 0 && counts[2] > 0, "{size} r {r}: {counts:?}");
            if r >= 0.3 {
                assert!(counts[1] > 0, "{size} r {r}: no penumbra pixels");
            }
        }
    }

    #[test]
    fn class_stats_average_over_the_class_and_give_the_spread() {
        let img = |data: Vec<f32>| Image {
            width: 2,
            height: 2,
            data,
        };
        let classes = [Some(Class::Lit), None, Some(Class::Lit), Some(Class::Umbra)];
        let mean = img(vec![1.0, 9.0, 3.0, 0.0]);
        let var = img(vec![0.1, 9.0, 0.3, 0.0]);
        let s = class_stats(&classes, Class::Lit, &mean, &var, 10);
        assert_eq!((s.pixels, s.mean), (2, 2.0));
        assert!((s.sample_variance - 2.0).abs() < 1e-6, "{s:?}");
        // Per-sample variances 1 and 3: sd √2, standard error √2/√2 = 1.
        assert!((s.sample_variance_se - 1.0).abs() < 1e-6, "{s:?}");
        let none = class_stats(&classes, Class::Penumbra, &mean, &var, 10);
        assert_eq!(none.pixels, 0);
        assert!(none.mean.is_finite() && none.sample_variance_se == 0.0);
    }

    #[test]
    fn other_scenes_are_not_shadow_scenes() {
        let text = |light: &str| {
            format!(
                "[camera]\neye = [0.0, -4.0, 2.6]\nlook_at = [0.0, 0.0, 0.0]\nfov_deg = 45.0\n\
                 width = 8\nheight = 8\n\
                 [[shape]]\nname = \"ground\"\ntype = \"rectangle\"\ncenter = [0.0, 0.0, 0.0]\n\
                 edge_u = [40.0, 0.0, 0.0]\nedge_v = [0.0, 40.0, 0.0]\n\
                 [[shape]]\nname = \"blocker\"\ntype = \"rectangle\"\ncenter = [0.0, 0.0, 1.0]\n\
                 edge_u = [1.0, 0.0, 0.0]\nedge_v = [0.0, 1.0, 0.0]\n\
                 [[shape]]\nname = \"light\"\n{light}\nemission = 10.0\n"
            )
        };
        let disk =
            "type = \"disk\"\ncenter = [0.0, 0.0, 3.0]\nnormal = [0.0, 0.0, -1.0]\nradius = 0.5";
        let sphere = "type = \"sphere\"\ncenter = [0.0, 0.0, 3.0]\nradius = 0.5";
        let load = |t: String| Scene::from_toml(&t, &[], Path::new(".")).unwrap();
        assert!(ShadowGeometry::from_scene(&load(text(disk))).is_ok());
        let e = ShadowGeometry::from_scene(&load(text(sphere))).unwrap_err();
        assert!(e.contains("not a disk"), "{e}");
        let e = ShadowGeometry::from_scene(&shadow_scene(&["blocker.name=\"box\""]));
        assert!(e.is_err());
    }
}
