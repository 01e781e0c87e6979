//! Statistics that know nothing of warps: they take densities and samples as functions.

pub mod chart;
pub mod chi2;
pub mod efficiency;
pub mod ks;
pub mod mean_test;
pub mod moments;
pub mod quadrature;
pub mod sidak;
pub mod trend;
pub mod variance_ci;
