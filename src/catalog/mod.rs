//! Names for the command line and for tests: every warp, case and estimator by its
//! kebab-case name, with its parameters and their valid ranges.

pub mod cases;
pub mod chart;
pub mod estimate;
pub mod estimators;
pub mod warp_test;
pub mod warps;
pub use estimate::{build, estimate, estimate_all};
