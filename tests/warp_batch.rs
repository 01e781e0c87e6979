//! Every vectorised `sample_batch` gives the bits of `sample`, point by point and for
//! every vector width this CPU runs (`math::simd::map_with_width`), pdf included.

use glam::DVec2;
use mclab::math::ONE_MINUS_EPSILON;
use mclab::math::simd::{self, Width};
use mclab::points::stream::{batch_rng, uniform};
use mclab::warp::Warp;
use mclab::warp::cone::UniformCone;
use mclab::warp::disk::{UniformDiskConcentric, UniformDiskPolar};
use mclab::warp::hemisphere::{CosineHemisphere, CosineHemisphereInversion, UniformHemisphere};
use mclab::warp::sphere::UniformSphere;

const SEED: u64 = 0x5eed_ba7c;

/// Points: the corners and centre of `[0,1)²`, then random ones (an odd count, so the
/// vector loop's tail runs too).
fn points() -> Vec<DVec2> {
    let e = ONE_MINUS_EPSILON;
    let mut u = vec![
        DVec2::new(0.0, 0.0),
        DVec2::new(e, e),
        DVec2::new(0.0, e),
        DVec2::new(e, 0.0),
        DVec2::new(0.5, 0.5),
        DVec2::new(0.5, 0.0),
    ];
    let mut rng = batch_rng(SEED, 0);
    u.extend((0..4093).map(|_| DVec2::new(uniform(&mut rng), uniform(&mut rng))));
    u
}

/// `sample_batch` and the loop compiled for each vector width this CPU has all give
/// `sample`'s bits at every point (pdf included).
fn same_bits<W: Warp<U = DVec2>>(w: &W, name: &str)
where
    W::X: PartialEq + std::fmt::Debug,
{
    let u = points();
    let one = |u: DVec2| w.sample(u);
    let mut a = vec![w.sample(u[0]); u.len()];
    w.sample_batch(&u, &mut a);
    let mut by_width = Vec::new();
    for width in Width::ALL {
        let mut b = a.clone();
        if simd::map_with_width(width, &u, &mut b, &one) {
            by_width.push((width, b));
        }
    }
    assert!(by_width.len() >= 2 || !cfg!(target_arch = "x86_64") || !Width::Avx2.available());
    for (i, &ui) in u.iter().enumerate() {
        let s = w.sample(ui);
        assert_eq!(a[i], s, "{name}: sample_batch differs at u = {ui}");
        assert_eq!(
            a[i].pdf.to_bits(),
            s.pdf.to_bits(),
            "{name} pdf bits at {ui}"
        );
        for (width, b) in &by_width {
            assert_eq!(b[i], s, "{name}: the {width:?} loop differs at u = {ui}");
            assert_eq!(
                b[i].pdf.to_bits(),
                s.pdf.to_bits(),
                "{name} {width:?} pdf at {ui}"
            );
        }
    }
}

#[test]
fn batches_are_bit_identical_to_single_samples() {
    same_bits(&UniformDiskPolar::new(0.7).unwrap(), "polar disk");
    same_bits(&UniformDiskConcentric::new(0.7).unwrap(), "concentric disk");
    same_bits(&UniformHemisphere, "uniform hemisphere");
    same_bits(&CosineHemisphere, "Malley");
    same_bits(&CosineHemisphereInversion, "inversion");
    same_bits(&UniformCone::new(0.9).unwrap(), "cone");
    same_bits(&UniformCone::new(1.0 - 1e-14).unwrap(), "tiny cone");
    same_bits(&UniformSphere, "sphere");
}
