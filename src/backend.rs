//! Choosing where a scene is rendered: the GPU kernel on an adapter, or the f64 CPU reference.
//! Both take the same `Scene` and give the same kind of `Film`, so a test can render on either
//! and compare the two (`crate::compare`).

use std::time::Instant;

use crate::film::Film;
use crate::gpu::{GpuError, Renderer};
use crate::scene::{Precision, Scene};
use crate::stats::RayCounts;

/// Where a scene is rendered.
#[derive(Clone, Copy)]
pub enum Backend<'a> {
    /// The WGSL kernel on this renderer's adapter.
    Gpu(&'a Renderer),
    /// The independent f64 CPU reference tracer (`crate::cpu`).
    Cpu,
}

/// One render on a back end.
#[derive(Clone, Debug)]
pub struct Render {
    /// Linear radiance per pixel.
    pub film: Film,
    /// Every ray the render traced, by kind.
    pub counts: RayCounts,
    /// Milliseconds the render took: GPU time from timestamp queries where the adapter has
    /// them (`gpu_timed`), else the wall clock around the call.
    pub ms: f64,
    /// Whether `ms` is GPU time from timestamp queries rather than the wall clock.
    pub gpu_timed: bool,
}

impl Backend<'_> {
    /// The adapter's name, or `cpu reference (f64)`.
    pub fn name(&self) -> String {
        match self {
            Backend::Gpu(r) => r.context().adapter.name.clone(),
            Backend::Cpu => "cpu reference (f64)".into(),
        }
    }

    /// The kernel precisions this back end can render (`RenderSettings::precision`): f64 too
    /// on an adapter with f64 shaders; none to choose on the CPU reference, f64 throughout.
    pub fn precisions(&self) -> Vec<Precision> {
        match self {
            Backend::Gpu(r) if r.context().shader_f64 => vec![Precision::F32, Precision::F64],
            Backend::Gpu(_) => vec![Precision::F32],
            Backend::Cpu => Vec::new(),
        }
    }

    /// Renders `scene` with its own settings. Only the GPU can fail: no adapter limit fits the
    /// scene, f64 on an adapter without it, or a device error.
    ///
    /// ```
    /// use std::path::Path;
    /// use whitted::Backend;
    ///
    /// let text = "[render]\nwidth = 8\nheight = 8\n[camera]\neye = [0, 0, 5]\nlook_at = [0, 0, 0]\nfov = 40\n";
    /// let scene = whitted::load_str(text, Path::new("empty.toml")).unwrap();
    /// let r = Backend::Cpu.render(&scene).unwrap();
    /// assert_eq!((r.film.width, r.counts.eye, r.counts.eye_hits), (8, 64, 0));
    /// ```
    pub fn render(&self, scene: &Scene) -> Result<Render, GpuError> {
        let start = Instant::now();
        let (film, counts, gpu_ms) = match self {
            Backend::Gpu(r) => {
                let g = r.render(scene, &mut |_, _| {})?;
                (g.film, g.counts, g.gpu_ms)
            }
            Backend::Cpu => {
                let (f, c) = crate::cpu::render(scene);
                (f, c, None)
            }
        };
        let ms = gpu_ms.unwrap_or(start.elapsed().as_secs_f64() * 1e3);
        Ok(Render { film, counts, ms, gpu_timed: gpu_ms.is_some() })
    }
}
