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
//! - [`compare_map`]: the picture of a comparison (per-block z beside the two images).

pub mod compare;
pub mod compare_map;
pub mod images;
pub mod sampler;
pub mod values;
pub mod warp_test;

pub use sampler::Sampler;
