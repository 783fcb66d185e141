//! Hard cases for numerical robustness: deep recursion, rays that start inside a mirror, tiny
//! far objects, whole scenes moved and scaled, self-shadowing, spawned rays re-hitting their own
//! surface, cracks in closed meshes, zero-area and sliver triangles, chaotic mirror paths (four
//! orbs), refraction far from the eye. Written over `common::backends()` with each back end's tolerance, so the GPU joins by
//! being listed there. Every render goes through `common::render`, which also requires
//! `counts.nonfinite == 0` and finite pixels.

use crate::common;

use std::f64::consts::PI;

use common::*;
use glam::DVec3;
use whitted::compare::{Tolerance, compare};
use whitted::film::Film;
use whitted::scene::{Light, LightKind, Projection, Scene};

mod acne;
mod chaos;
mod far;
mod grazing;
mod invariance;
mod meshes;
mod mirrors;
mod quadrics;
mod refraction;
mod self_hits;
mod slivers;
