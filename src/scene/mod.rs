//! Scenes: the resolved model (`types`), the TOML format (`raw`, `load`, and `keys`, which keys
//! each object and material type takes), Eric Haines' NFF (`nff`), meshes from OBJ and PLY
//! files (`mesh`), tessellation (`shapes`) and what a scene needs from a tracer (`features`).

mod build;
mod error;
pub mod explain;
mod features;
pub mod keys;
mod load;
pub mod mesh;
pub mod nff;
mod raw;
pub mod shapes;
mod toml_words;
mod types;
mod words;

pub use build::CameraError;
pub use error::SceneError;
pub use features::Features;
pub use load::{load_file, load_file_with, load_str, load_str_with};
pub use types::*;
// The loader and the command line check a sample count through this name.
pub use crate::sampling::check_samples;

// The limits the loaders (TOML and NFF) and the command line hold a scene to.
/// Largest image side we accept; beyond this a film would not fit common memory anyway.
pub const MAX_IMAGE_SIDE: i64 = 16384;
/// Samples per pixel: at most this many, and a count whose sampling grid is full
/// (`check_samples`). 4096 is 64^2.
pub const MAX_SAMPLES: i64 = 4096;
/// Largest `max_depth` a scene may give, and the depth `max_depth = "auto"` renders to (where the
/// bail-out, not the depth, decides where each path stops).
pub const MAX_DEPTH: i64 = 1000;
/// The bail-out `max_depth = "auto"` uses unless the scene gives one: one step of an 8-bit
/// display for radiance in 0..1.
pub const AUTO_BAILOUT: f64 = 1.0 / 255.0;

/// Changes a scene the loader makes as it loads: what a study of one setting varies.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LoadOptions {
    /// Tessellate every disk and cylinder with this many segments instead of its own `segments`
    /// (which is still checked), and every NFF cone and cylinder instead of the count derived
    /// from the file's view (`nff::cone_segments`; at least 3). `whitted accuracy` varies it.
    pub segments: Option<u32>,
}

impl Scene {
    /// Changes the image size and keeps what the camera sees: the view plane's height stays
    /// the same, so a 64x64 preview of a 600x600 scene is the same picture, smaller.
    pub fn resize(&mut self, width: u32, height: u32) {
        let scale = self.render.height as f64 / height as f64;
        self.camera.pixel_size *= scale;
        self.render.width = width;
        self.render.height = height;
    }

    /// The width that keeps the scene's aspect ratio at `height` rows (rounded, at least one
    /// pixel): with `resize`, the same picture at another height.
    pub fn width_for_height(&self, height: u32) -> u32 {
        let aspect = self.render.width as f64 / self.render.height as f64;
        ((height as f64 * aspect).round() as u32).max(1)
    }
}

/// The `.toml` scene files in `dir`, sorted by name.
pub fn scene_files(dir: &std::path::Path) -> std::io::Result<Vec<std::path::PathBuf>> {
    let mut files = Vec::new();
    for entry in std::fs::read_dir(dir)? {
        let path = entry?.path();
        if path.extension().is_some_and(|e| e == "toml") {
            files.push(path);
        }
    }
    files.sort();
    Ok(files)
}
