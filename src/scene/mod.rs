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
pub use features::{Features, STACK_SIZE};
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
/// The bail-out `max_depth = "auto"` uses unless the scene gives one: the largest threshold in
/// linear radiance that moves no displayed pixel by more than one step of an 8-bit display
/// (1/255) under the scene's tone mapping and `gamma`.
///
/// The rule. The bail-out only removes radiance, at most the threshold from each channel of a
/// pixel. Both tone mappings move a channel by at most what they are given (`clamp` is the
/// identity up to 1; `max_to_one` divides the pixel by its largest channel `m` when `m > 1`, and
/// lowering a channel by `e` and `m` by at most `e` moves `c / m` by at most `e / m < e`, the two
/// changes pulling opposite ways). The gamma encoding `g` is monotone and, for each curve whitted
/// has, either concave (`Power(g)` with `g >= 1`, and sRGB) or convex (`g < 1`), so its largest
/// rise over an interval of length `e` is at one end of [0, 1]: the threshold is the smaller of
/// `g^-1(1/255)` and `1 - g^-1(1 - 1/255)`. sRGB: 1/255 / 12.92 = 3.04e-4 (its linear toe), 13
/// times below the 1/255 that gamma 1 allows; `Power(2.2)`: (1/255)^2.2 = 5.1e-6.
pub fn auto_bailout(gamma: Gamma) -> f64 {
    const STEP: f64 = 1.0 / 255.0;
    match gamma {
        // Convex: steepest at 1, where x^(1/g) falls by STEP over 1 - (1 - STEP)^g.
        Gamma::Power(g) if g < 1.0 => 1.0 - (1.0 - STEP).powf(g),
        // Concave (gamma 1 included): steepest at 0.
        Gamma::Power(g) => STEP.powf(g),
        Gamma::Srgb => STEP / 12.92,
    }
}

/// Changes a scene the loader makes as it loads: what a study of one setting varies.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LoadOptions {
    /// Tessellate every disk and cylinder with this many segments instead of its own `segments`
    /// (which is still checked), and every NFF cone and cylinder instead of the count derived
    /// from the file's view (`nff::cone_segments`; at least 3). `whitted accuracy` varies it.
    pub segments: Option<u32>,
    /// NFF only: a transmitting surface (`T > 0`) whose `Ks` is 0 still spawns its reflected
    /// ray, weighted 2^-40 (nothing any output shows), as the tracer behind the SPD's published
    /// ray counts does at every transmitting hit (`render --spd-rays`; `benches/spd.py`'s
    /// statistics). Off, whitted spawns no ray that carries no light.
    pub spd_rays: bool,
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::encode;

    /// The auto threshold moves the encoded value by at most one step (1/255) anywhere in [0, 1],
    /// and 1.1 times it moves it by more somewhere: the largest such threshold, for each curve.
    #[test]
    fn the_auto_bailout_is_one_display_step_at_the_curves_steepest() {
        let step = 1.0 / 255.0;
        for gamma in [Gamma::Power(1.0), Gamma::Power(2.2), Gamma::Power(0.5), Gamma::Srgb] {
            let eps = auto_bailout(gamma);
            let rise = |e: f64| {
                (0..=1000)
                    .map(|i| (1.0 - e) * i as f64 / 1000.0)
                    .map(|x| encode((x + e) as f32, gamma) as f64 - encode(x as f32, gamma) as f64)
                    .fold(0.0, f64::max)
            };
            assert!(rise(eps) <= step * (1.0 + 1e-4), "{gamma:?}: {eps:e} moves a pixel by {}", rise(eps) * 255.0);
            assert!(rise(1.1 * eps) > step, "{gamma:?}: 1.1 x {eps:e} still moves no pixel a step");
        }
        assert_eq!(auto_bailout(Gamma::Power(1.0)), step);
        assert!((auto_bailout(Gamma::Srgb) - 3.035e-4).abs() < 1e-7);
    }
}
