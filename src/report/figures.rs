//! Figures drawn with plotters as SVG: the chi-square histograms live with the runner that
//! produces them ([`crate::harness::plot`]).

pub use crate::harness::plot::warp_histograms;
