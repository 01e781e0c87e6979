//! The verdict on a rarely hit MIS branch (`estimator::rare_branch`): `unreliable` only when
//! what the branch can still move exceeds a tenth of the stated precision.
//!
//! - The headline facts on the disk sweep of `experiments/variance-vs-light-size.toml` at
//!   radius `10⁻³` (its own cell, seed and `10⁷` samples): `mis-power` is not `unreliable`
//!   and its variance interval holds the exact variance; `mis-balance` is `unreliable` with
//!   the rare-branch reason. Four wrong rules applied to the same two runs must break them,
//!   and do at that sample count: flagging never, flagging every branch with fewer than 1000
//!   hits (no bound), a power-heuristic bound that ignores the squared weight (the balance
//!   bound), and a balance bound that squares it (the power bound).
//! - The bounds themselves hold on samples: every technique's density lies in its
//!   `pdf_bounds`, every MIS term below its `max_term` and every branch's hit frequency
//!   below its `hit_probability`, on disks, spheres and polygons in several placements; a
//!   lower density bound doubled is caught on each light (`2·10⁴` draws a technique).

use glam::{DVec2, DVec3};
use mclab::case::{DiskLight, LightCase, PolygonLight, SphereLight};
use mclab::catalog::{cases, estimators};
use mclab::estimator::Estimator;
use mclab::estimator::mis::{Heuristic, MultiSample, OneSample};
use mclab::estimator::rare_branch::{BranchBound, Coupling};
use mclab::estimator::run::{RunResult, run};
use mclab::estimator::technique::Technique;
use mclab::estimator::verdict::{EstimateReport, report_from_run};
use mclab::experiment::runner::{Size, cells};
use mclab::experiment::spec::Spec;
use mclab::experiment::theory::rel_variance;
use mclab::params::Params;
use mclab::points::PointSet;
use mclab::stats::mean_test::Verdict;

/// An estimator's bounds on its two branches.
type Bounds = [Option<BranchBound>; 2];

/// The disk sweep's cell at radius `10⁻³`: its parameters, samples and seed.
fn disk_cell_at_1e_3() -> mclab::experiment::runner::Cell {
    let text = std::fs::read_to_string("experiments/variance-vs-light-size.toml").unwrap();
    let spec = Spec::from_toml_str(&text).unwrap();
    cells(&spec, Size::Default)
        .into_iter()
        .find(|c| {
            c.case == "disk"
                && c.params.iter().any(|(k, v)| {
                    k == "radius" && v.as_f64().is_some_and(|r| (r / 1e-3 - 1.0).abs() < 1e-9)
                })
        })
        .expect("the disk sweep has a cell at radius 1e-3")
}

/// What the two headline facts need: `mis-power` not unreliable with the exact variance in
/// its interval, `mis-balance` unreliable for its rare cosine branch.
fn headline_holds(power: &EstimateReport, power_theory: f64, balance: &EstimateReport) -> bool {
    let in_ci = power.variance_ci[0].is_some_and(|lo| lo <= power_theory)
        && power.variance_ci[1].is_some_and(|hi| power_theory <= hi);
    power.verdict == Verdict::Consistent
        && in_ci
        && balance.verdict == Verdict::Unreliable
        && balance
            .reasons
            .iter()
            .any(|r| r.starts_with("MIS branch first technique (cosine)"))
}

#[test]
fn mis_power_at_radius_1e_3_is_trusted_and_mis_balance_is_not() {
    let cell = disk_cell_at_1e_3();
    assert_eq!(cell.samples, 10_000_000);
    let pairs: Vec<String> = cell
        .params
        .iter()
        .map(|(k, v)| format!("{k}={v}"))
        .collect();
    let params = Params::parse(&pairs).unwrap();
    let case = cases::build("disk", &params).unwrap();
    let exact = case.exact();
    let report = |name: &str, r: &RunResult| {
        report_from_run(
            "disk",
            &params,
            name,
            PointSet::Independent,
            cell.seed,
            exact,
            r,
        )
    };
    let runs: Vec<RunResult> = ["mis-power", "mis-balance"]
        .iter()
        .map(|name| {
            let e = estimators::build(&case, name, &params).unwrap();
            run(&e, PointSet::Independent, cell.samples, cell.seed)
        })
        .collect();
    let theory = rel_variance("disk", &cell.params, "mis-power").unwrap() * exact * exact;
    let (power, balance) = (
        report("mis-power", &runs[0]),
        report("mis-balance", &runs[1]),
    );
    assert!(
        headline_holds(&power, theory, &balance),
        "power {power:?} (theory {theory:e}), balance {balance:?}"
    );
    // The cosine branch of both was hit a few times (about 10 expected): the old count rule
    // would flag both.
    assert!(runs[0].branch_hits[0] < 1000 && runs[1].branch_hits[0] < 1000);

    // The wrong rules, each on the same two runs.
    let Some(pb) = runs[0].branch_bounds[0] else {
        panic!("mis-power bounds its cosine branch")
    };
    let Some(bb) = runs[1].branch_bounds[0] else {
        panic!("mis-balance bounds its cosine branch")
    };
    let DiskLightOf(disk) = DiskLightOf::from(&case);
    let cos = Technique::cosine_hemisphere(disk.receiver_normal());
    let area = Technique::disk_area(&disk).unwrap();
    let (pa, pl) = (cos.pdf_bounds(&disk), area.pdf_bounds(&disk));
    let l = disk.radiance_value();
    let balance_m = Heuristic::Balance.term_bound(l, pa, pl).unwrap();
    let power_m = Heuristic::Power.term_bound(l, pa, pl).unwrap();
    assert_eq!((pb.max_term, bb.max_term), (power_m, balance_m));
    let with = |r: &RunResult, b: Bounds| RunResult {
        branch_bounds: b,
        ..*r
    };
    let zero = BranchBound {
        max_term: 0.0,
        hit_probability: 0.0,
        coupling: Coupling::Independent,
    };
    let mutants: [(&str, Bounds, Bounds); 4] = [
        ("never flags", [Some(zero); 2], [Some(zero); 2]),
        ("flags every rare branch", [None; 2], [None; 2]),
        (
            "ignores the squared weight of the power heuristic",
            [
                Some(BranchBound {
                    max_term: balance_m,
                    ..pb
                }),
                runs[0].branch_bounds[1],
            ],
            runs[1].branch_bounds,
        ),
        (
            "squares the weight of the balance heuristic",
            runs[0].branch_bounds,
            [
                Some(BranchBound {
                    max_term: power_m,
                    ..bb
                }),
                runs[1].branch_bounds[1],
            ],
        ),
    ];
    for (what, p, b) in mutants {
        let power = report("mis-power", &with(&runs[0], p));
        let balance = report("mis-balance", &with(&runs[1], b));
        assert!(
            !headline_holds(&power, theory, &balance),
            "a rule that {what} passed: power {:?}, balance {:?}",
            power.verdict,
            balance.verdict
        );
    }
}

/// The disk of a built case.
struct DiskLightOf(DiskLight);

impl From<&cases::Case> for DiskLightOf {
    fn from(c: &cases::Case) -> Self {
        match c {
            cases::Case::Disk(d) => DiskLightOf(d.clone()),
            _ => panic!("a disk case"),
        }
    }
}

const SEED: u64 = 0x5eed_b0b0;
const DRAWS: u64 = 20_000;

/// `DRAWS` points of `[0,1)²` from the SplitMix64 stream seeded `SEED ^ salt` (53-bit
/// uniforms).
fn points(salt: u64) -> Vec<DVec2> {
    let mut state = SEED ^ salt;
    let mut next = || {
        state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    };
    (0..DRAWS).map(|_| DVec2::new(next(), next())).collect()
}

/// Checks every bound of the MIS estimators of `light` by techniques `a`, `b` on samples;
/// returns whether a lower density bound doubled would have been caught (some draw where
/// `f > 0` has a density below twice the bound).
fn bounds_hold<C: LightCase + Clone + Send + Sync>(
    label: &str,
    light: &C,
    a: &Technique,
    b: &Technique,
) -> bool {
    let mut doubled_caught = [false; 2];
    let omega = light.solid_angle();
    for h in [Heuristic::Balance, Heuristic::Power] {
        let est = MultiSample::new(light.clone(), a.clone(), b.clone(), h);
        let bounds = est.branch_bounds();
        for (i, (t, o)) in [(a, b), (b, a)].into_iter().enumerate() {
            let [lo, hi] = t.pdf_bounds(light);
            let lo_o = o.pdf_bounds(light)[0];
            let bound = bounds[i];
            let mut hits = 0u64;
            for u in points(i as u64) {
                let s = t.sample(light, u);
                if s.value == 0.0 || s.pdf <= 0.0 {
                    continue;
                }
                hits += 1;
                let po = o.pdf(light, s.wi);
                assert!(
                    s.pdf >= lo * (1.0 - 1e-12) && s.pdf <= hi * (1.0 + 1e-12),
                    "{label}: technique {i} pdf {} outside [{lo}, {hi}]",
                    s.pdf
                );
                assert!(
                    po == 0.0 || po >= lo_o * (1.0 - 1e-12),
                    "{label}: other pdf {po} < {lo_o}"
                );
                doubled_caught[i] |= s.pdf < 2.0 * lo;
                let term = s.value / s.pdf * h.weight(s.pdf, po);
                if let Some(bb) = bound {
                    assert!(
                        term <= bb.max_term * (1.0 + 1e-12),
                        "{label} {h:?}: term {term} > {}",
                        bb.max_term
                    );
                }
            }
            if let Some(bb) = bound {
                // The frequency of a branch of probability P ≤ bound exceeds it by more
                // than 5 standard deviations with probability below 10⁻⁶.
                let p = bb.hit_probability;
                let slack = 5.0 * (p * (1.0 - p) / DRAWS as f64).sqrt() + 1.0 / DRAWS as f64;
                assert!(
                    hits as f64 / DRAWS as f64 <= p + slack,
                    "{label}: {hits} hits of {DRAWS} against P ≤ {p} (Ω = {omega})"
                );
            }
        }
    }
    let one = OneSample::new(light.clone(), a.clone(), b.clone());
    for bb in one.branch_bounds().into_iter().flatten() {
        assert_eq!(bb.coupling, Coupling::Exclusive);
        for u in points(7) {
            let y = one.eval(&[0.25, u.x, u.y]) + one.eval(&[0.75, u.x, u.y]);
            assert!(
                y <= 2.0 * bb.max_term * (1.0 + 1e-12),
                "{label}: one-sample {y}"
            );
        }
    }
    doubled_caught[0] && doubled_caught[1] || {
        // The cosine technique's lower bound is 0 (a light may reach the horizon): doubling
        // it changes nothing, so only the light technique's can be caught.
        a.pdf_bounds(light)[0] == 0.0 && doubled_caught[1]
    }
}

#[test]
fn bounds_hold_on_samples_and_a_doubled_lower_bound_is_caught() {
    let z = DVec3::Z;
    let cos = Technique::cosine_hemisphere(z);
    for (c, r) in [(1.0, 1e-3), (1.0, 0.5), (2.0, 3.0)] {
        let disk = DiskLight::new(DVec3::new(0.0, 0.0, c), -z, r, 1.0, z).unwrap();
        let area = Technique::disk_area(&disk).unwrap();
        assert!(bounds_hold(
            &format!("disk h={c} r={r}"),
            &disk,
            &cos,
            &area
        ));
    }
    let tilted = DiskLight::new(
        DVec3::new(0.7, 0.2, 2.0),
        DVec3::new(-0.3, 0.1, -1.0),
        0.4,
        1.0,
        z,
    )
    .unwrap();
    let area = Technique::disk_area(&tilted).unwrap();
    assert!(bounds_hold("tilted disk", &tilted, &cos, &area));
    for (c, r) in [
        (DVec3::new(0.0, 0.0, 1.0), 1e-3),
        (DVec3::new(0.5, 0.0, 1.5), 0.8),
    ] {
        let s = SphereLight::new(c, r, 1.0, z).unwrap();
        let cone = Technique::sphere_cone(&s).unwrap();
        assert!(bounds_hold(
            &format!("sphere cone {c} {r}"),
            &s,
            &cos,
            &cone
        ));
        let area = Technique::sphere_area(&s).unwrap();
        assert!(bounds_hold(
            &format!("sphere area {c} {r}"),
            &s,
            &cos,
            &area
        ));
    }
    let rect = PolygonLight::new(
        vec![
            DVec3::new(-0.5, -0.5, 1.0),
            DVec3::new(-0.5, 0.5, 1.0),
            DVec3::new(0.5, 0.5, 1.0),
            DVec3::new(0.5, -0.5, 1.0),
        ],
        1.0,
        z,
    )
    .unwrap();
    let pentagon = PolygonLight::new(
        (0..5)
            .map(|k| {
                let t = -std::f64::consts::TAU * k as f64 / 5.0;
                DVec3::new(0.3 + 0.6 * t.cos(), 0.6 * t.sin(), 1.2)
            })
            .collect(),
        1.0,
        z,
    )
    .unwrap();
    for (label, p) in [("rectangle", &rect), ("pentagon", &pentagon)] {
        let solid = Technique::polygon_solid_angle(p).unwrap();
        assert!(bounds_hold(
            &format!("{label} solid angle"),
            p,
            &cos,
            &solid
        ));
        let area = Technique::polygon_area(p).unwrap();
        assert!(bounds_hold(&format!("{label} area"), p, &cos, &area));
    }
}
