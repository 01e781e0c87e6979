//! # mclab — a Monte Carlo estimator test harness and variance lab
//!
//! Data flows one way: [`warp`] → [`estimator`] → [`stats`] → [`experiment`] → [`report`];
//! the [`tracer`] sits beside the estimators and uses warps and stats. [`catalog`] names
//! the warps, cases and estimators for the command line ([`cli`]) and for tests.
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

pub use error::ParamError;

// The stable surface for testing users' own code (the harness): samplers as closures on a
// domain, their verdict, the property checks, and samplers behind a pipe.
pub use harness::check_samples::{CheckSamplesReport, check_samples, parse_dump};
pub use harness::external::{ExternalError, ExternalOptions, external_warp_test};
pub use harness::properties::PropertyFailure;
pub use harness::{
    Domain, EstimatorCheck, Precision, Sampler, SamplerCheck, UserEstimator, UserSampler,
    check_sampler,
};
