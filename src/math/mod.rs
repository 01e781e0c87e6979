//! Float helpers, orthonormal frames, changes of measure, spherical geometry and compensated
//! sums.

mod float;
mod frame;
pub mod legendre;
mod measure;
pub mod simd;
mod spherical;
mod sum;
mod trig;

pub use float::*;
pub use frame::Frame;
pub use measure::area_to_solid_angle;
pub use spherical::*;
pub use sum::NeumaierSum;
pub use trig::{round_half_even, sin_cos_2pi, sin_cos_quarter_turn};
