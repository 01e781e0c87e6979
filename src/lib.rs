#![deny(missing_docs)]
// `unsafe` is allowed only where a loop dispatches to a copy compiled for a wider vector
// unit (`math::simd`, the tracer's wavefront kernels); each such call has a SAFETY note.
#![deny(unsafe_code)]

//! # mclab — a Monte Carlo estimator test harness and variance lab
//!
//! mclab answers three questions about Monte Carlo code: does a sampler draw what its pdf
//! claims (the chi-square family of [`harness::warp_test`]), is an estimator unbiased (the
//! verdict of [`estimate()`]), and what does its variance cost per second (efficiency). The
//! modules follow the layers of the project's ARCHITECTURE.md, lowest first; each may use
//! the lines above it, never those below (`tests/layers.rs` checks it):
//!
//! | layer | modules |
//! |---|---|
//! | base | [`error`], [`params`], [`output`], [`plot`], [`math`] |
//! | primitives | [`warp`], [`points`], [`case`], [`stats`] |
//! | models | [`estimator`], [`tracer`] |
//! | harness | [`harness`] (the test machinery pointed at any sampler, mclab's or a user's) |
//! | names | [`catalog`] |
//! | experiments, shards, report | [`experiment`], [`shard`], [`report`] |
//! | front | [`cli`] (and the `mclab` binary) |
//!
//! ## Public surface
//!
//! The items re-exported at the crate root are the stable surface for users: the warps and
//! the [`Warp`] trait, the point sets ([`PointSet`]), the analytic cases, the estimator
//! interface and its verdict ([`EstimateReport`], [`Verdict`]), name lookup ([`estimate()`],
//! [`estimate_all`]) and the parameter bag ([`Params`], [`ParamError`]). The modules are
//! public so that the binary, the tests and the benches can reach every layer; their other
//! items are the lab's internals and carry no stability promise.
//!
//! ## Conventions (fixed; tests pin them)
//!
//! - **Numbers.** `f64` everywhere ([`glam::DVec2`], [`glam::DVec3`]); counts are `u64`.
//! - **Uniform input.** `u ∈ [0,1)^d`. Every warp is valid at `u = 0` and at
//!   `u = 1 − 2⁻⁵³` ([`math::ONE_MINUS_EPSILON`]).
//! - **Axis convention.** For warps onto directions, disks and cones, `u.x` (`u[0]`) drives
//!   the radial or polar coordinate (`r`, `cos θ`, `1 − cos θ`) and `u.y` (`u[1]`) drives the
//!   azimuth `φ = 2π u.y`, measured counter-clockwise from +x about the local +z axis
//!   (pbrt-v4's convention). Warps that do not follow it (concentric disk, triangle,
//!   tabulated) say so in their doc comments and pin it with fixed-point tests.
//! - **Frames.** Local frames are z-up: a receiver's normal is local +z. [`math::Frame`]
//!   carries a unit normal to an orthonormal basis.
//! - **Measures.** Every density states its measure: solid angle (sr⁻¹) for directions,
//!   area (m⁻²) for points on surfaces and in the plane, length for the line, counting
//!   for discrete distributions. See [`warp::Measure`].
//! - **Randomness.** [`points::stream`]: a run has a `seed: u64`; batch `k` draws from its
//!   own Xoshiro256++ stream seeded from `(seed, k)` by SplitMix64, so a result depends on
//!   the seed alone, never on the thread count.
//! - **Errors.** Constructors validate and return `Result<_, ParamError>`; `sample`, `pdf`
//!   and `invert` never fail (preconditions are `debug_assert!`s).

pub mod case;
pub mod catalog;
pub mod cli;
pub mod error;
pub mod estimator;
pub mod experiment;
pub mod harness;
pub mod math;
pub mod output;
pub mod params;
pub mod plot;
pub mod points;
pub mod report;
pub mod shard;
pub mod stats;
pub mod tracer;
pub mod warp;

// The stable surface: what a user of the library needs, by its book name.
pub use case::{CosinePower, DiskLight, LightCase, Line1D, PolygonLight, Sky, SphereLight};
pub use catalog::{estimate, estimate_all};
pub use error::ParamError;
pub use estimator::{EstimateReport, Estimator};
pub use params::Params;
pub use points::PointSet;
pub use stats::mean_test::Verdict;
pub use warp::alias::AliasTable;
pub use warp::cone::UniformCone;
pub use warp::disk::{DiskArea, UniformDiskConcentric, UniformDiskPolar};
pub use warp::hemisphere::{CosineHemisphere, CosineHemisphereInversion, UniformHemisphere};
pub use warp::interval::{Linear, Tent, TruncatedExponential};
pub use warp::lobe::CosinePowerLobe;
pub use warp::rectangle::UniformParallelogram;
pub use warp::sphere::{SphereArea, SphereSolidAngle, UniformSphere};
pub use warp::spherical_rectangle::SphericalRectangle;
pub use warp::spherical_triangle::SphericalTriangle;
pub use warp::tabulated::{Tabulated1D, Tabulated2D};
pub use warp::triangle::UniformTriangle;
pub use warp::{Measure, Sampled, Warp};

// The stable surface for testing users' own code (the harness): samplers as closures on a
// domain, their verdict, the property checks, and samplers behind a pipe.
pub use harness::check_samples::{CheckSamplesReport, check_samples, parse_dump};
pub use harness::external::{ExternalError, ExternalOptions, external_warp_test};
pub use harness::properties::PropertyFailure;
pub use harness::{
    Domain, EstimatorCheck, Precision, Sampler, SamplerCheck, UserEstimator, UserSampler,
    check_sampler,
};
