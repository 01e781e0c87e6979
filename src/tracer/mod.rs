//! The path tracer: the lab's estimators on scenes, one estimate per pixel.
//!
//! A scene file ([`scene`]) holds a camera ([`camera`]), shapes ([`shape`]) with materials
//! ([`material`]) and emission, point lights and an environment ([`light`]). An
//! integrator ([`integrator`]) estimates the radiance along each camera ray; [`render`]
//! runs it over the image in parallel tiles ([`tiling`]), in timed passes ([`passes`]),
//! into a [`film`] of per-pixel moments, and [`image_io`] writes the mean and variance
//! images.
//!
//! Determinism: batch `b` of pixel `(x, y)`'s samples draws from its own stream
//! `tiling::pixel_batch_rng(seed, y·width + x, b)`, consumed in sample order, and the
//! batches are merged into the pixel in batch order, so an image depends on the seed
//! alone, not on the thread count or the timed passes.

pub mod camera;
pub mod film;
pub mod image_io;
pub mod integrator;
pub mod light;
pub mod material;
pub mod passes;
pub mod ray;
pub mod render;
pub mod sampling;
pub mod scene;
pub mod shape;
pub mod tiling;
pub mod wavefront;
