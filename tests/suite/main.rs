//! whitted's integration tests, one binary (as cargo's own suite is laid out): the library and
//! the kernel are compiled and linked once for all of them, and the GPU tests share one device
//! (`common::gpu()`). Each module is one topic; `common` holds the scene builders, the render
//! entry point per back end and the tolerances they share.
//!
//! Nothing here may change process-wide state that another test reads (the environment, the
//! interrupt flag): a case that needs that runs the `whitted` binary in a child process
//! (`cli`).

mod common;

mod bailout;
mod cli;
mod cpu_closed_form;
mod cpu_scenes;
mod device_lost;
mod dielectric;
mod driver_drops;
mod fuzz;
mod gpu_errors;
mod lanes;
mod layout;
mod loader;
mod mesh;
mod nff;
mod parity;
mod parts;
mod precision;
mod quadrics;
mod ray_offset;
mod refraction;
mod shaders;
mod small_adapter;
mod spd;
mod stability;
mod twins;
mod twins_named;
