//! The one render interface: a `Request` rendered on a `Backend` (the GPU kernel on an adapter,
//! or the f64 CPU reference) into a `Frame` in memory, or streamed row by row into a
//! `RowSink` with its `FrameStats`. Both back ends take the same request and give the same
//! kind of result, so a caller (the command line, `parity`, `accuracy`, `bench`, a test)
//! renders on either and compares the two (`crate::compare`).

mod error;
mod frame;
mod request;

pub use error::Error;
pub use frame::{Frame, FrameStats, GpuStats, Timer};
pub use request::{Kernel, Progress, Request};

use std::time::Instant;

use crate::film::FilmSink;
use crate::gpu::Renderer;
use crate::output::RowSink;
use crate::scene::Precision;

/// Where a scene is rendered.
#[derive(Clone, Copy)]
pub enum Backend<'a> {
    /// The WGSL kernel on this renderer's adapter.
    Gpu(&'a Renderer),
    /// The independent f64 CPU reference tracer (`crate::cpu`).
    Cpu,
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

    /// Renders `request` into memory. Fails as `render_into` does, and with `Error::Output`
    /// when the film is too large to hold (render to a file instead, which streams).
    ///
    /// ```
    /// use std::path::Path;
    /// use whitted::{Backend, Request, Timer};
    ///
    /// let text = "[render]\nwidth = 8\nheight = 8\n[camera]\neye = [0, 0, 5]\nlook_at = [0, 0, 0]\nfov = 40\n";
    /// let scene = whitted::load_str(text, Path::new("empty.toml")).unwrap();
    /// let frame = Backend::Cpu.render(&Request::new(&scene)).unwrap();
    /// assert_eq!((frame.film.width, frame.stats.counts.eye, frame.stats.counts.eye_hits), (8, 64, 0));
    /// assert_eq!(frame.stats.timer, Timer::Wall);
    /// ```
    pub fn render(&self, request: &Request) -> Result<Frame, Error> {
        let mut sink = FilmSink::new(&request.window)?;
        let stats = self.render_into(request, &mut sink)?;
        Ok(Frame { film: sink.film, census: sink.census, stats })
    }

    /// Renders `request`, handing the window's rows to `sink` top to bottom in bands as they
    /// finish: neither back end holds the whole image, however large. Each pixel is the one a
    /// whole-frame render gives, bit for bit. Fails with `Error::Gpu` where the GPU cannot run
    /// the render (no adapter limit fits the scene, f64 on an adapter without it, a device
    /// error, rays the kernel did not trace), `Error::Output` when the sink fails, and
    /// `Error::Interrupted` once `crate::interrupt::request` is called; after any failure the
    /// rows the sink has are incomplete.
    pub fn render_into(&self, request: &Request, sink: &mut dyn RowSink) -> Result<FrameStats, Error> {
        match self {
            Backend::Gpu(r) => r.render_into(request, sink),
            Backend::Cpu => {
                let start = Instant::now();
                let counts = crate::cpu::render_into(request, sink)?;
                let ms = start.elapsed().as_secs_f64() * 1e3;
                Ok(FrameStats { counts, ms, timer: Timer::Wall, wall_ms: ms, gpu: None })
            }
        }
    }
}
