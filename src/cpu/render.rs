//! The reference's render loop, the CPU twin of shaders/render.wgsl: every sample of every
//! pixel of a window traced and averaged, the rows of a band in parallel and the bands in order,
//! with each pixel's ray counts and census (the film and counters of the kernel).

use rayon::prelude::*;

use super::shade;
use crate::bailout::Bailout;
use crate::camera::primary_ray;
use crate::film::{Film, FilmSink};
use crate::output::{RowSink, Window};
use crate::render::{Error, Progress, Request};
use crate::sampling::{sample_unit, sampler_code};
use crate::scene::Scene;
use crate::stats::RayCounts;

/// Renders `request` into `sink`, in bands of whole rows (about `BAND_PIXELS` each, the rows of
/// a band in parallel), top to bottom: only one band is held at a time, however large the
/// image. `request.progress` is told (rows done, rows), from the worker threads in no
/// particular order of rows. Every pixel's census goes to the sink with it. Once
/// `crate::interrupt::request` is called no further band starts, and the render fails with
/// `Error::Interrupted`; otherwise it fails only when the sink does. `Backend::Cpu` is this.
pub(crate) fn render_into(request: &Request, sink: &mut dyn RowSink) -> Result<RayCounts, Error> {
    render_bands(request.scene, &request.bailout, (0.0, 0.0), &request.window, sink, request.progress)
}

/// Pixels per band of `render_into`: enough rows to keep every core busy, few enough that a band
/// is a few MB (12 bytes a pixel).
pub const BAND_PIXELS: u64 = 1 << 18;

/// The render with every sample position moved by `offset` pixels (the sensitivity probe of
/// `sensitivity_masks`), and each pixel's census.
pub(super) fn render_rows(scene: &Scene, bailout: &Bailout, offset: (f64, f64)) -> (Film, Vec<u32>) {
    let window = Window::full(scene.render.width, scene.render.height);
    // The reference's own films are test-sized; a film too large to hold is a caller's mistake.
    let mut sink = FilmSink::new(&window).unwrap_or_else(|e| panic!("{e}"));
    match render_bands(scene, bailout, offset, &window, &mut sink, &|_, _| {}) {
        Ok(_) => (sink.film, sink.census),
        Err(e) => panic!("the sensitivity probe's render: {e}"),
    }
}

type Row = (Vec<[f32; 3]>, RayCounts, Vec<u32>);

/// The rows of `window` with every sample moved by `offset` pixels, band by band into `sink`.
/// GPU twin: `render` and `render_pixel` in shaders/render.wgsl (with the film and counters).
fn render_bands(
    scene: &Scene,
    bailout: &Bailout,
    offset: (f64, f64),
    window: &Window,
    sink: &mut dyn RowSink,
    progress: Progress,
) -> Result<RayCounts, Error> {
    let (w, h) = (scene.render.width, scene.render.height);
    assert_eq!((window.frame_width, window.frame_height), (w, h), "a window of this scene's frame");
    let done = std::sync::atomic::AtomicU32::new(0);
    let spp = scene.render.samples;
    let sampler = sampler_code(scene.render.sampler);
    let tracer = shade::Tracer::with_bailout(scene, bailout.clone());
    let pixel = |px: u32, py: u32, counts: &mut RayCounts, row_census: &mut Vec<u32>| {
        let mut sum = glam::DVec3::ZERO;
        let mut pixel = RayCounts::default();
        for s in 0..spp {
            let (sx, sy) = sample_unit(sampler, spp, s, px, py);
            let ray = primary_ray(&scene.camera, w, h, px, py, sx + offset.0, sy + offset.1);
            pixel.eye += 1;
            let l = tracer.trace(&ray, 0, glam::DVec3::ONE, &mut pixel);
            if l.is_finite() {
                sum += l;
            } else {
                pixel.nonfinite += 1;
            }
        }
        counts.add(&pixel);
        row_census.push(crate::stats::pixel_census(&pixel));
        let mean = sum / spp as f64;
        [mean.x as f32, mean.y as f32, mean.z as f32]
    };
    let band_rows = (BAND_PIXELS / window.width as u64).clamp(1, window.height as u64) as u32;
    let mut counts = RayCounts::default();
    let (mut pixels, mut band_census) = (Vec::new(), Vec::new());
    for y0 in (window.y0..window.y1()).step_by(band_rows as usize) {
        // Asked to stop (`crate::interrupt`): no further band starts.
        if crate::interrupt::requested() {
            return Err(Error::Interrupted);
        }
        let y1 = (y0 + band_rows).min(window.y1());
        let rows: Vec<Row> = (y0..y1)
            .into_par_iter()
            .map(|py| {
                let mut counts = RayCounts::default();
                let mut row_census = Vec::new();
                let row = (window.x0..window.x1()).map(|px| pixel(px, py, &mut counts, &mut row_census)).collect();
                progress(done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1, window.height);
                (row, counts, row_census)
            })
            .collect();
        pixels.clear();
        band_census.clear();
        for (row, c, row_census) in rows {
            pixels.extend(row);
            counts.add(&c);
            band_census.extend(row_census);
        }
        sink.rows(y0, &pixels, &band_census)?;
    }
    Ok(counts)
}
