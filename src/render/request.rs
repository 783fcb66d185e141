//! What a render is asked to do: the scene, the part of its frame, the bail-out rule, the GPU
//! kernel, and whom to tell how far it has got. One request serves every kind of render: a whole
//! frame, a crop or tile of it (`window`), a deliberately wrong bail-out (a test's negative
//! control), the general kernel against the specialised one.

use crate::bailout::Bailout;
use crate::output::Window;
use crate::scene::Scene;

spelled! {
    /// Which kernel the GPU back end runs: the one specialised to the scene's `Features` or the
    /// general one (every feature compiled in, no counts baked in). Both must render the same
    /// image bit for bit. The CPU reference has one tracer and ignores it.
    #[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
    pub enum Kernel {
        /// Override constants leave out the features the scene lacks and bake in its small counts;
        /// what a request asks for unless told otherwise.
        #[default]
        Specialised,
        /// Every feature compiled in and every count read at run time, so it fits any scene.
        General,
    }
}

/// How far a render has got: called with (units done, units in all) as each unit finishes (an
/// image row on the CPU, a tile on the GPU), possibly from several threads.
pub type Progress<'a> = &'a (dyn Fn(u32, u32) + Sync);

/// A render of `scene`, as `Backend::render` and `Backend::render_into` take it. `Request::new`
/// gives the whole frame under the scene's own bail-out with the specialised kernel; the
/// builder methods change one thing each.
///
/// ```
/// use std::path::Path;
/// use whitted::output::Window;
/// use whitted::{Backend, Request};
///
/// let text = "[render]\nwidth = 8\nheight = 8\n[camera]\neye = [0, 0, 5]\nlook_at = [0, 0, 0]\nfov = 40\n";
/// let scene = whitted::load_str(text, Path::new("empty.toml")).unwrap();
/// // The top-left quarter of the frame: the pixels a whole-frame render gives there.
/// let corner = Window::crop(0, 0, 4, 4, 8, 8).unwrap();
/// let frame = Backend::Cpu.render(&Request::new(&scene).window(corner)).unwrap();
/// assert_eq!((frame.film.width, frame.stats.counts.eye), (4, 16));
/// ```
#[derive(Clone)]
pub struct Request<'a> {
    /// The scene, with its own render settings (size, samples, depth, precision).
    pub scene: &'a Scene,
    /// The part of the frame to render (`Window::full` by default). The camera sees the whole
    /// frame whatever the window, so each pixel is the one a whole-frame render gives.
    pub window: Window,
    /// The bail-out rule (`Bailout::of(scene)` by default).
    pub bailout: Bailout,
    /// The GPU kernel (`Kernel::Specialised` by default).
    pub kernel: Kernel,
    /// Told how far the render has got (nothing by default).
    pub progress: Progress<'a>,
}

impl<'a> Request<'a> {
    /// The whole frame of `scene`, under its own bail-out, with the specialised kernel.
    pub fn new(scene: &'a Scene) -> Request<'a> {
        Request {
            scene,
            window: Window::full(scene.render.width, scene.render.height),
            bailout: Bailout::of(scene),
            kernel: Kernel::Specialised,
            progress: &|_, _| {},
        }
    }

    /// This request for `window` of the frame only. Panics if `window` is not of this scene's
    /// frame (its `frame_width` and `frame_height` are not the scene's size).
    pub fn window(mut self, window: Window) -> Request<'a> {
        let r = &self.scene.render;
        assert_eq!((window.frame_width, window.frame_height), (r.width, r.height), "a window of this scene's frame");
        self.window = window;
        self
    }

    /// This request under `bailout` instead of the scene's own rule.
    pub fn bailout(mut self, bailout: Bailout) -> Request<'a> {
        self.bailout = bailout;
        self
    }

    /// This request with `kernel` on the GPU.
    pub fn kernel(mut self, kernel: Kernel) -> Request<'a> {
        self.kernel = kernel;
        self
    }

    /// This request, telling `progress` how far it has got.
    pub fn progress(mut self, progress: Progress<'a>) -> Request<'a> {
        self.progress = progress;
        self
    }
}
