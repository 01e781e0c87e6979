//! The harness: mclab's test machinery and verdicts pointed at any code, mclab's own or a
//! user's.
//!
//! - [`sampler`]: the [`Sampler`] interface a sampler under test presents — a batch of
//!   uniform inputs in, samples and their densities out; the density of a point; its
//!   domain as a chi-square chart;
//! - [`warp_test`]: the chi-square family run on a [`Sampler`] (sample, chart, integrate the
//!   density over every cell independently of the sampler, test each binning);
//! - [`values`]: a stream of a user's estimates → the verdict of `mclab estimate`;
//! - [`images`]: users' renders (OpenEXR, PFM) read into one channel or their luminance;
//! - [`compare`]: is a render the same as a reference, block by block, at family-wise `α`?
//! - [`compare_map`]: the picture of a comparison (per-block z beside the two images);
//! - [`domain`]: the supports a user's sampler may have ([`Domain`]) and the precision of the
//!   support test ([`Precision`]);
//! - [`user_sampler`]: a user's sampler as closures ([`UserSampler`]) and its verdict
//!   ([`SamplerCheck`], [`assert_sampler!`](crate::assert_sampler));
//! - [`user_estimator`]: a user's estimator as a closure ([`UserEstimator`]), judged by
//!   `mclab estimate`'s verdict ([`EstimatorCheck`]);
//! - [`properties`]: pointwise and integral properties for a user's own proptest;
//! - [`child`] and [`external`]: a sampler in another program, behind a pipe
//!   (`mclab warp-test --external`), with [`float_text`], the bytes of the numbers written
//!   to it;
//! - [`check_samples`]: a dump of samples and their pdf values tested by Horvitz–Thompson
//!   (`mclab check-samples`);
//! - [`plot`]: the chi-square histograms as SVG, beside [`views`] (the warped point cloud
//!   and the warped grid).

pub mod check_samples;
pub mod child;
pub mod compare;
pub mod compare_map;
pub mod domain;
pub mod external;
pub mod float_text;
pub mod images;
pub mod plot;
pub mod properties;
pub mod sampler;
pub mod user_estimator;
pub mod user_sampler;
pub mod values;
pub mod views;
pub mod warp_test;

pub use domain::{Domain, Precision};
pub use sampler::Sampler;
pub use user_estimator::{EstimatorCheck, UserEstimator};
pub use user_sampler::{SamplerCheck, UserSampler, check_sampler};
