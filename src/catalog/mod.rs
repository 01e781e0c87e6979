//! Names for the command line and for tests: every warp, case and estimator by its
//! kebab-case name, one table entry each, with its parameters (typed defaults and ranges,
//! [`param`]) and its builder.

pub mod cases;
pub mod dyn_warp;
pub mod estimate;
pub mod estimators;
pub mod param;
pub mod warps;
pub use estimate::{build, estimate, estimate_all};
