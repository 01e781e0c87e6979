//! The harness: mclab's verdicts pointed at code mclab did not write.
//!
//! - [`values`]: a stream of a user's estimates → the verdict of `mclab estimate`.

pub mod values;
