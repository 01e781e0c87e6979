//! The sampler library: warps from uniform points `u ∈ [0,1)^d` to samples of a known density.
//!
//! Every warp is one type implementing [`Warp`]: `sample`, `pdf` and `invert` side by side in
//! one `impl`. Constructors validate their parameters and return `Result<_, ParamError>`;
//! `sample`, `pdf` and `invert` never fail. `pdf` is `0` outside the support, and its measure
//! is the type's [`Warp::MEASURE`].
//!
//! Families (one file each): [`disk`], [`sphere`], [`hemisphere`], [`cone`], [`lobe`],
//! [`triangle`], [`rectangle`], [`spherical_triangle`], [`spherical_rectangle`],
//! [`interval`] (1D), [`tabulated`] (1D and 2D), [`alias`] (discrete).

pub mod alias;
pub mod batch;
pub mod cone;
pub mod disk;
pub mod hemisphere;
pub mod interval;
pub mod lobe;
pub mod rectangle;
pub mod sphere;
pub mod spherical_rectangle;
pub mod spherical_triangle;
pub mod tabulated;
pub mod triangle;

/// The smallest width a surface may have relative to its distance from the origin, for the
/// area warps (triangle, parallelogram, disk, sphere) and the disk and sphere lights.
///
/// Coordinates of size `d` are resolved to `ε·d ≈ 1.1·10⁻¹⁶·d`, so a sample on a surface of
/// width `w` is off by up to `ε·d/w` of that width, and its density must tolerate as much
/// to hold at its own samples. That tolerance band is density claimed outside the surface:
/// about `2ε·d/w` of the mass, which the chi-square's cell probabilities must keep below
/// their `10⁻⁶` (rule 3 of [`crate::stats::chi2`]). `w ≥ 5·10⁻¹⁰·d` keeps it below
/// `9·10⁻⁷`. Far past this a surface has no interior at all: a unit square at `10¹⁷` has
/// one representable point per 16 units. Narrower surfaces are refused rather than sampled
/// wrongly.
pub const MIN_RELATIVE_WIDTH: f64 = 5e-10;

/// Checks that a surface of smallest width `width` (a radius, or a triangle's or
/// parallelogram's smallest height) at distance `far` from the origin (a round surface's
/// centre, a polygon's farthest vertex) is at least [`MIN_RELATIVE_WIDTH`]` · far` wide.
pub(crate) fn resolvable(name: &str, width: f64, far: f64) -> Result<(), crate::error::ParamError> {
    // A part in 10¹² of slack, so that the limit itself (`10⁻⁶` at `10³`) passes whichever
    // way the product rounds.
    if width >= MIN_RELATIVE_WIDTH * far * (1.0 - 1e-12) {
        Ok(())
    } else {
        Err(crate::error::ParamError::new(
            name,
            "a surface at least 5e-10 of its distance from the origin wide \
             (coordinates that far out do not resolve a narrower one)",
            format!("width {width:e} at distance {far:e}"),
        ))
    }
}

/// The measure a density is stated in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Measure {
    /// Solid angle on the unit sphere (sr⁻¹); samples are unit directions.
    SolidAngle,
    /// Area on a surface in 3D or in the plane (m⁻²).
    Area,
    /// Length on the real line.
    Length,
    /// Counting measure on `{0, …, n − 1}` (a probability mass function).
    Counting,
}

impl Measure {
    /// The measure's name as reports print it.
    pub fn name(self) -> &'static str {
        match self {
            Measure::SolidAngle => "solid angle",
            Measure::Area => "area",
            Measure::Length => "length",
            Measure::Counting => "counting",
        }
    }
}

/// A sample and the density it was drawn with, in the warp's measure.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sampled<X> {
    /// The sample.
    pub x: X,
    /// Its density, `pdf(x)`, in the warp's measure.
    pub pdf: f64,
}

/// A warp: a map from uniform input `U` (`f64` or `DVec2` in `[0,1)^d`) to samples `X`
/// with a known density in measure [`Warp::MEASURE`].
pub trait Warp {
    /// The uniform input: `f64` for 1D and discrete warps, `glam::DVec2` otherwise.
    type U: Copy;
    /// The sample: `f64`, `DVec2` (plane), `DVec3` (direction or point in 3D), `usize`.
    type X: Copy;
    /// The measure `pdf` is stated in.
    const MEASURE: Measure;

    /// Warps `u` to a sample and returns it with its density.
    fn sample(&self, u: Self::U) -> Sampled<Self::X>;

    /// The density of `x` in [`Warp::MEASURE`]; `0` outside the support.
    fn pdf(&self, x: Self::X) -> f64;

    /// The `u` that [`Warp::sample`] maps to `x`, where a continuous inverse exists
    /// (`None` for warps without one and for `x` outside the support).
    fn invert(&self, x: Self::X) -> Option<Self::U>;

    /// Warps a whole slice of points: `out[i] = self.sample(u[i])`, bit for bit, for `i`
    /// below the shorter length. One loop over a batch instead of a call per point lets the
    /// compiler keep the warp's constants in registers and overlap consecutive samples.
    #[inline]
    fn sample_batch(&self, u: &[Self::U], out: &mut [Sampled<Self::X>]) {
        for (o, &u) in out.iter_mut().zip(u) {
            *o = self.sample(u);
        }
    }
}
