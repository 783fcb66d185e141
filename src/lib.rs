//! whitted: a Whitted ray tracer with one WGSL compute kernel (the GPU back end) and an
//! independent f64 CPU reference, which render the same [`Scene`] into the same linear
//! [`Film`]; and the comparator the project's own parity tests hold the GPU to.
//!
//! The API is small: load a scene ([`load_file`], [`load_str`]) or build one in code
//! ([`Scene::new`]), render a [`Request`] for it on a [`Backend`] (a GPU [`Renderer`] or the CPU
//! reference) into a [`Frame`] in memory or row by row into a sink (`Backend::render_into`), and
//! compare two films ([`compare()`] under [`Criteria`], or [`parity::check`] for the whole
//! parity check with its sensitivity mask and ray counts). The modules below them (the kernel's
//! buffers and sources, the CPU reference's intersection tests, the bail-out, the camera, the
//! samplers, the test fixtures) are public for the test suite and the command line, and
//! documented as the rest is; the command line itself, `whitted bench` and `whitted accuracy`
//! are the binary's (the `cli` feature), not the library's.
//!
//! A scene from TOML text, rendered by the CPU reference, and compared with the project's
//! comparator, as a golden-image test would (`examples/golden.rs` does it with the GPU kernel and
//! a stored EXR):
//!
//! ```
//! use std::path::Path;
//! use whitted::{Backend, Criteria, Request, compare};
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
//! let scene = whitted::load_str(text, Path::new("red.toml")).unwrap();
//! let frame = Backend::Cpu.render(&Request::new(&scene)).unwrap();
//! assert_eq!(frame.stats.counts.eye, 16 * 16);
//! // The sphere covers the centre: red there, background black at the corner.
//! let film = frame.film;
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
//!
//! The same scene built in code, rendered on the GPU where wgpu finds an adapter (the CPU
//! reference otherwise), and held to the CPU reference as the parity tests hold every scene:
//!
//! ```
//! use whitted::glam::DVec3;
//! use whitted::scene::{Camera, Material, MaterialKind, Projection, RenderSettings, Sphere};
//! use whitted::{Backend, Criteria, Renderer, Request, Scene, compare};
//!
//! let camera = Camera::new(Projection::Pinhole { view_distance: 40.0 }, DVec3::new(0.0, 0.0, 5.0), DVec3::ZERO, DVec3::Y, 1.0)
//!     .unwrap();
//! let mut scene = Scene::new(RenderSettings { width: 16, height: 16, ..Default::default() }, camera);
//! scene.ambient = DVec3::ONE;
//! let red = scene.add_material(Material { ka: 1.0, cd: DVec3::new(1.0, 0.0, 0.0), ..Material::unlit(MaterialKind::Matte) });
//! scene.spheres.push(Sphere { center: DVec3::ZERO, radius: 1.0, material: red, casts_shadows: true });
//! assert_eq!(scene, whitted::load_str(&scene_as_toml(), std::path::Path::new("red.toml")).unwrap());
//!
//! let gpu = Renderer::new();
//! let backend = match &gpu {
//!     Ok(r) => Backend::Gpu(r),
//!     Err(_) => Backend::Cpu,
//! };
//! let image = backend.render(&Request::new(&scene)).unwrap().film;
//! let reference = Backend::Cpu.render(&Request::new(&scene)).unwrap().film;
//! let criteria = Criteria::default();
//! let c = compare(&reference, &image, None, scene.render.tonemap, &criteria.tolerance);
//! assert!(c.passes(&criteria), "{} against the CPU reference: {c}", backend.name());
//! # fn scene_as_toml() -> String {
//! #     "[render]\nwidth = 16\nheight = 16\n[camera]\neye = [0, 0, 5]\nlook_at = [0, 0, 0]\nview_distance = 40\n\
//! #      [ambient]\nls = 1.0\n[materials.red]\ntype = \"matte\"\nka = 1\nkd = 0\ncd = [1, 0, 0]\n\
//! #      [[objects]]\ntype = \"sphere\"\ncenter = [0, 0, 0]\nradius = 1\nmaterial = \"red\"\n".into()
//! # }
//! ```

#![warn(missing_docs)]

/// An enum that a scene file, the command line, `accuracy.csv` or JSON spells, in its one
/// spelling: the variant's name in snake_case (`MaxToOne` is `max_to_one`), the same for strum's
/// `FromStr`, `Display`, `&'static str` and `VARIANTS` (what the loader, the CSV and the command
/// line read and list) and for serde (JSON). `EnumMessage` gives a variant's `message`, where it
/// has one, to the command line's help.
macro_rules! spelled {
    ($(#[$meta:meta])* pub enum $name:ident $body:tt) => {
        $(#[$meta])*
        #[derive(strum::EnumString, strum::Display, strum::IntoStaticStr, strum::VariantNames, strum::VariantArray)]
        #[derive(strum::EnumMessage, serde::Serialize, serde::Deserialize)]
        #[strum(serialize_all = "snake_case")]
        #[serde(rename_all = "snake_case")]
        pub enum $name $body
    };
}

// The API: what a user loads, renders, compares and reads, re-exported here, and the modules
// that define it.
mod bytes;
pub mod compare;
pub mod cpu;
pub mod diff;
pub mod film;
pub mod gpu;
pub mod interrupt;
pub mod output;
pub mod parity;
pub mod render;
pub mod scene;
pub mod stats;

pub use compare::{Comparison, Criteria, Tolerance, compare};
pub use film::Film;
pub use glam;
pub use gpu::{GpuError, Renderer};
pub use render::{Backend, Error, Frame, FrameStats, Kernel, Request, Timer};
pub use scene::{Scene, SceneError, load_file, load_str};

// What the test suite and the binary reach below the API.
pub mod bailout;
pub mod camera;
pub mod fixtures;
pub mod sampling;

// README's Rust code compiles (rustdoc builds it as a doctest).
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeExample;

// The test that no file of src/ imports from a file that imports it back.
#[cfg(test)]
mod import_graph;

#[cfg(test)]
mod tests {
    use std::fmt::{Debug, Display};
    use std::str::FromStr;

    use strum::{VariantArray, VariantNames};

    /// Each variant's `Display` is its name in `VARIANTS` and its `&'static str`, and reads back
    /// through `FromStr` and through serde (JSON) alike; no two variants share a name.
    fn one_spelling<T>()
    where
        T: Copy + PartialEq + Debug + Display + FromStr + Into<&'static str> + VariantNames + VariantArray,
        T: serde::Serialize + serde::de::DeserializeOwned,
    {
        let names = <T as VariantNames>::VARIANTS;
        assert_eq!(names.len(), <T as VariantArray>::VARIANTS.len());
        for (i, &v) in <T as VariantArray>::VARIANTS.iter().enumerate() {
            let name = v.to_string();
            assert_eq!((name.as_str(), v.into()), (names[i], names[i]), "{v:?}");
            assert!(name.parse::<T>().is_ok_and(|p| p == v), "{name} does not parse back to {v:?}");
            assert_eq!(serde_json::to_string(&v).unwrap(), format!("\"{name}\""), "{v:?}");
            assert_eq!(serde_json::from_str::<T>(&format!("\"{name}\"")).unwrap(), v, "{name}");
            assert!(!names[..i].contains(&names[i]), "{name} names two variants");
        }
        assert!("No_Such_Value".parse::<T>().is_err());
    }

    #[test]
    fn every_enum_a_user_spells_has_one_spelling() {
        use crate::Kernel;
        use crate::gpu::{Accel, AccelChoice};
        use crate::scene::keys::ObjectKind;
        use crate::scene::{LightType, MaterialKind, Precision, ProjectionType, RayOffset, SamplerKind, Tonemap};
        one_spelling::<SamplerKind>();
        one_spelling::<Tonemap>();
        one_spelling::<RayOffset>();
        one_spelling::<Precision>();
        one_spelling::<ProjectionType>();
        one_spelling::<LightType>();
        one_spelling::<MaterialKind>();
        one_spelling::<ObjectKind>();
        one_spelling::<Kernel>();
        one_spelling::<AccelChoice>();
        one_spelling::<Accel>();
        // The scene file's spellings, as docs/scene-format.md gives them.
        assert_eq!(<SamplerKind as VariantNames>::VARIANTS, ["regular", "jittered", "multi_jittered"]);
        assert_eq!(<Tonemap as VariantNames>::VARIANTS, ["max_to_one", "clamp"]);
        assert_eq!(<RayOffset as VariantNames>::VARIANTS, ["error_bound", "book_epsilon"]);
    }
}
