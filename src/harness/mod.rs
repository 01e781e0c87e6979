//! The harness: the test machinery pointed at any sampler, mclab's own or a user's.
//!
//! - [`sampler`]: the [`Sampler`] interface a sampler under test presents — a batch of
//!   uniform inputs in, samples and their densities out; the density of a point; its
//!   domain as a chi-square chart;
//! - [`warp_test`]: the chi-square family run on a [`Sampler`] (sample, chart, integrate the
//!   density over every cell independently of the sampler, test each binning).

pub mod sampler;
pub mod warp_test;

pub use sampler::Sampler;
