//! whitted: a Whitted ray tracer with one WGSL compute kernel (`gpu`) and an independent f64
//! CPU reference (`cpu`) that render the same `scene::Scene` into the same linear `film::Film`.

pub mod accuracy;
pub mod bailout;
pub mod bench;
pub mod camera;
pub mod compare;
pub mod cpu;
pub mod diff;
pub mod film;
#[doc(hidden)]
pub mod fixtures;
pub mod gpu;
pub mod parity;
pub mod sampling;
pub mod scene;
pub mod stats;
