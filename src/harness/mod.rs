//! The harness: mclab's verdicts pointed at code mclab did not write.
//!
//! - [`values`]: a stream of a user's estimates → the verdict of `mclab estimate`.
//! - [`images`]: users' renders (OpenEXR, PFM) read into one channel or their luminance.
//! - [`compare`]: is a render the same as a reference, block by block, at family-wise `α`?
//! - [`compare_map`]: the picture of a comparison (per-block z beside the two images).

#![deny(missing_docs)]

pub mod compare;
pub mod compare_map;
pub mod images;
pub mod values;
