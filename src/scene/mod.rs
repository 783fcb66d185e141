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
pub use load::{
    AUTO_BAILOUT, LoadOptions, MAX_DEPTH, MAX_IMAGE_SIDE, MAX_SAMPLES, check_samples, load_file, load_file_with,
    load_str, load_str_with,
};
pub use types::*;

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
