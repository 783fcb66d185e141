//! whitted: a Whitted ray tracer with one WGSL compute kernel (`gpu`) and an independent f64
//! CPU reference (`cpu`) that render the same `scene::Scene` into the same linear `film::Film`.
//!
//! A scene from TOML text (or `scene::load_file`), rendered by the CPU reference, and compared
//! with the repository's one comparator, as a golden-image test would (`examples/golden.rs`
//! does it with the GPU kernel and a stored EXR):
//!
//! ```
//! use std::path::Path;
//! use whitted::compare::{Criteria, compare};
//!
//! let text = r#"
//!     [render]
//!     width = 16
//!     height = 16
//!     [camera]
//!     eye = [0, 0, 5]
//!     look_at = [0, 0, 0]
//!     fov = 40
//!     [ambient]
//!     ls = 1.0
//!     [materials.red]
//!     type = "matte"
//!     cd = [1, 0, 0]
//!     [[objects]]
//!     type = "sphere"
//!     center = [0, 0, 0]
//!     radius = 1
//!     material = "red"
//! "#;
//! let scene = whitted::scene::load_str(text, Path::new("red.toml")).unwrap();
//! let (film, counts) = whitted::cpu::render(&scene);
//! assert_eq!(counts.eye, 16 * 16);
//! // The sphere covers the centre: red there, background black at the corner.
//! assert!(film.get(8, 8)[0] > 0.0 && film.get(8, 8)[1] == 0.0);
//! assert_eq!(film.get(0, 0), [0.0; 3]);
//!
//! // A film matches itself under the parity criteria, and a changed one does not.
//! let criteria = Criteria::default();
//! assert!(compare(&film, &film, None, scene.render.tonemap, &criteria.tolerance).passes(&criteria));
//! let mut other = film.clone();
//! other.pixels.iter_mut().for_each(|p| p[1] += 0.5);
//! assert!(!compare(&film, &other, None, scene.render.tonemap, &criteria.tolerance).passes(&criteria));
//! ```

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
