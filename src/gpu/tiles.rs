//! Cutting the image into tiles, one dispatch each, and checking that a render fits the
//! adapter's limits before anything is allocated.
//!
//! Tiles keep every dispatch short (a real GPU's watchdog resets a device whose dispatch runs for
//! seconds) and let the caller show progress. A tile is square, and its side is a multiple of the
//! pixels a workgroup covers in x and in y alike, so every workgroup of an interior tile lies
//! inside it: only the image's right and bottom edges cut workgroups short, and there the kernel
//! skips pixels outside the image.

use super::error::GpuError;
use super::pack::{Packed, padded_row_bytes, texel_rows};
use super::tuning::Tuning;
use crate::output::Window;

/// One tile: its slot in the counters and timestamps, its origin and size in pixels.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Tile {
    /// Its slot.
    pub index: u32,
    /// Its first column in the frame.
    pub x0: u32,
    /// Its first row in the frame.
    pub y0: u32,
    /// Its width in pixels.
    pub width: u32,
    /// Its height in pixels.
    pub height: u32,
}

/// The tiles of one render of a window of the frame, from its top-left corner.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TilePlan {
    /// The window's first column in the frame.
    pub x0: u32,
    /// The window's first row in the frame.
    pub y0: u32,
    /// The window's width.
    pub width: u32,
    /// The window's height.
    pub height: u32,
    /// The side of a full tile, in pixels.
    pub side: u32,
    /// Tiles across.
    pub tiles_x: u32,
    /// Tiles down.
    pub tiles_y: u32,
}

fn gcd(a: u32, b: u32) -> u32 {
    if b == 0 { a } else { gcd(b, a % b) }
}

/// The least common multiple of two positive integers.
pub fn lcm(a: u32, b: u32) -> u32 {
    a / gcd(a, b) * b
}

impl TilePlan {
    /// Square tiles of about `tuning.samples_per_tile` primary samples at `samples` per pixel,
    /// with a side that is a multiple of the workgroup's pixels in both directions, no larger
    /// than the dispatch limit allows and small enough that a band of that many film rows fits
    /// one storage binding and `BAND_BYTES` (when a band of the smallest tile does:
    /// `check_limits` says so otherwise).
    pub fn new(limits: &wgpu::Limits, tuning: &Tuning, window: &Window, samples: u32) -> TilePlan {
        let (px, py) = tuning.workgroup_pixels();
        let step = lcm(px, py);
        let side = ((tuning.samples_per_tile / samples.max(1) as u64) as f64).sqrt() as u32;
        let max_side = limits.max_compute_workgroups_per_dimension.saturating_mul(px.min(py));
        let band_bytes = limits.max_storage_buffer_binding_size.min(BAND_BYTES);
        let band_rows = (band_bytes / padded_row_bytes(window.width)).min(u32::MAX as u64) as u32;
        let side = (side / step * step).min(band_rows / step * step).clamp(step, (max_side / step * step).max(step));
        let (width, height) = (window.width, window.height);
        TilePlan {
            x0: window.x0,
            y0: window.y0,
            width,
            height,
            side,
            tiles_x: width.div_ceil(side),
            tiles_y: height.div_ceil(side),
        }
    }

    /// Tiles in all.
    pub fn count(&self) -> u32 {
        self.tiles_x * self.tiles_y
    }

    /// The rows of the band that tile row `ty` covers: its first frame row and how many.
    pub fn band(&self, ty: u32) -> (u32, u32) {
        let dy = ty * self.side;
        (self.y0 + dy, self.side.min(self.height - dy))
    }

    /// The most rows a band has: the film buffer's height.
    pub fn band_rows(&self) -> u32 {
        self.side.min(self.height)
    }

    /// The tiles of tile row `ty`, left to right, in frame pixels.
    pub fn row(&self, ty: u32) -> impl Iterator<Item = Tile> + '_ {
        let (y0, height) = self.band(ty);
        (0..self.tiles_x).map(move |tx| {
            let dx = tx * self.side;
            Tile { index: ty * self.tiles_x + tx, x0: self.x0 + dx, y0, width: self.side.min(self.width - dx), height }
        })
    }
}

/// The most bytes one band of film rows takes, on the device and again in the buffer it is read
/// back through: what keeps an 8192x8192 render's memory small (256 rows of 8192 texels). It
/// binds no smaller tiles below 2048 pixels of width, where a band of 1024-pixel tiles fits.
pub const BAND_BYTES: u64 = 32 << 20;

/// u32 words per tile in the counters buffer (GPU twin: `COUNTER_STRIDE` in
/// shaders/pack.wgsl): eight 64-bit counters, low word first, then the deepest bounce (a
/// maximum, one word) and a pad, then two more 64-bit counters (refracted, dropped).
pub const COUNTER_STRIDE: u64 = 22;

/// Checks that the render fits the adapter's limits, naming the first one it exceeds.
pub fn check_limits(adapter: &str, limits: &wgpu::Limits, packed: &Packed, plan: &TilePlan) -> Result<(), GpuError> {
    let too_small = |what: &str, needed: u64, limit: u64| {
        if needed > limit {
            Err(GpuError::TooSmall { adapter: adapter.to_string(), what: what.to_string(), needed, limit })
        } else {
            Ok(())
        }
    };
    let row_bytes = padded_row_bytes(plan.width);
    let binding = limits.max_storage_buffer_binding_size;
    too_small(
        "one tile's band of film rows (max_storage_buffer_binding_size)",
        plan.band_rows() as u64 * row_bytes,
        binding,
    )?;
    for (name, size) in packed.buffers() {
        too_small(&format!("the {name} buffer (max_storage_buffer_binding_size)"), size as u64, binding)?;
    }
    too_small(
        "the counters buffer (max_storage_buffer_binding_size)",
        plan.count() as u64 * COUNTER_STRIDE * 4,
        binding,
    )
}

/// Checks that the BVH walk's textures (`Tuning::bvh_texels`) fit the adapter's 2D textures.
pub fn check_texel_limits(adapter: &str, limits: &wgpu::Limits, packed: &Packed) -> Result<(), GpuError> {
    let limit = limits.max_texture_dimension_2d as u64;
    let textures = [
        ("the rows of the BVH's texture (max_texture_dimension_2d)", packed.bvh_bytes().len()),
        ("the rows of the triangles' texture (max_texture_dimension_2d)", std::mem::size_of_val(&packed.triangles[..])),
    ];
    for (what, bytes) in textures {
        let needed = texel_rows(bytes) as u64;
        if needed > limit {
            return Err(GpuError::TooSmall { adapter: adapter.to_string(), what: what.to_string(), needed, limit });
        }
    }
    Ok(())
}

/// Checks that the kernel's workgroup (`Tuning::workgroup`, which `WHITTED_WORKGROUP` can set)
/// fits the adapter's compute limits, naming the first it exceeds.
pub fn check_workgroup(adapter: &str, limits: &wgpu::Limits, (x, y): (u32, u32)) -> Result<(), GpuError> {
    let checks = [
        ("max_compute_workgroup_size_x", x as u64, limits.max_compute_workgroup_size_x),
        ("max_compute_workgroup_size_y", y as u64, limits.max_compute_workgroup_size_y),
        ("max_compute_invocations_per_workgroup", x as u64 * y as u64, limits.max_compute_invocations_per_workgroup),
    ];
    match checks.into_iter().find(|&(_, needed, limit)| needed > limit as u64) {
        Some((what, needed, limit)) => Err(GpuError::WorkgroupTooLarge {
            adapter: adapter.to_string(),
            workgroup: (x, y),
            what: what.to_string(),
            needed,
            limit: limit as u64,
        }),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tuning(workgroup: (u32, u32), rows: u32, samples_per_tile: u64) -> Tuning {
        Tuning {
            workgroup,
            rows_per_invocation: rows,
            register_copies: false,
            samples_per_tile,
            samples_per_invocation: u32::MAX,
            bvh_spheres_from: super::super::tuning::BVH_SPHERES_FROM,
            bvh_texels: false,
        }
    }

    /// Every pixel lies in exactly one tile, and every tile but those at the right and bottom
    /// edges is a whole number of workgroups in each direction.
    fn assert_covers(plan: &TilePlan, t: &Tuning) -> Result<(), String> {
        let (px, py) = t.workgroup_pixels();
        let mut seen = vec![0u8; (plan.width * plan.height) as usize];
        for ty in 0..plan.tiles_y {
            for tile in plan.row(ty) {
                let (x, y) = (tile.x0 - plan.x0, tile.y0 - plan.y0);
                let right = x + tile.width == plan.width;
                let bottom = y + tile.height == plan.height;
                if (!right && tile.width % px != 0) || (!bottom && tile.height % py != 0) {
                    return Err(format!("{tile:?} is not whole workgroups of {px}x{py} pixels"));
                }
                for y in y..y + tile.height {
                    for x in x..x + tile.width {
                        seen[(y * plan.width + x) as usize] += 1;
                    }
                }
            }
        }
        match seen.iter().position(|&n| n != 1) {
            Some(i) => Err(format!("pixel {i} is in {} tiles", seen[i])),
            None => Ok(()),
        }
    }

    #[test]
    fn tiles_are_whole_workgroups_for_any_workgroup_shape() {
        let limits = wgpu::Limits::default();
        for (wg, rows) in [((8, 8), 1), ((8, 8), 4), ((12, 8), 4), ((12, 8), 1), ((16, 3), 2), ((5, 7), 3)] {
            for spt in [64, 1000, 1 << 20] {
                let t = tuning(wg, rows, spt);
                let windows = [(0, 0, 67, 45), (0, 0, 300, 280), (0, 0, 1, 1), (0, 0, 513, 17), (7, 13, 70, 41)];
                for (x0, y0, w, h) in windows {
                    let window = Window::crop(x0, y0, x0 + w, y0 + h, 600, 400).unwrap();
                    let plan = TilePlan::new(&limits, &t, &window, 2);
                    assert_eq!(plan.side % t.workgroup_pixels().0, 0, "{plan:?} {t:?}");
                    assert_eq!(plan.side % t.workgroup_pixels().1, 0, "{plan:?} {t:?}");
                    assert_covers(&plan, &t).unwrap_or_else(|e| panic!("{plan:?} {t:?}: {e}"));
                }
            }
        }
    }

    /// Negative control: the old rule, a multiple of the larger side only, leaves a 12-wide
    /// workgroup straddling two 32-pixel tiles.
    #[test]
    fn a_side_from_the_larger_dimension_alone_is_caught() {
        let t = tuning((12, 8), 4, 64 * 64);
        let good = TilePlan::new(&wgpu::Limits::default(), &t, &Window::full(200, 100), 1);
        let bad = TilePlan { side: 32, tiles_x: 200u32.div_ceil(32), tiles_y: 100u32.div_ceil(32), ..good };
        assert!(assert_covers(&bad, &t).is_err());
        assert!(assert_covers(&good, &t).is_ok());
    }

    /// A wide image's band of film rows stays within `BAND_BYTES` (and so does the buffer it is
    /// read back through); a narrow one keeps its large tiles. Negative control: without the
    /// cap, an 8192-pixel-wide band of 1024-pixel tiles would take 128 MiB.
    #[test]
    fn a_band_of_a_wide_image_is_capped() {
        let t = tuning((8, 8), 1, 1 << 20);
        let limits = wgpu::Limits { max_storage_buffer_binding_size: 1 << 30, ..wgpu::Limits::default() };
        let wide = TilePlan::new(&limits, &t, &Window::full(8192, 8192), 1);
        assert!(wide.band_rows() as u64 * padded_row_bytes(8192) <= BAND_BYTES, "{wide:?}");
        assert_eq!(wide.side, 256);
        let narrow = TilePlan::new(&limits, &t, &Window::full(512, 512), 1);
        assert_eq!(narrow.side, 1024);
        assert!(1024 * padded_row_bytes(8192) > BAND_BYTES);
    }

    #[test]
    fn lcm_of_small_numbers() {
        assert_eq!((lcm(12, 32), lcm(8, 32), lcm(5, 7), lcm(1, 1)), (96, 32, 35, 1));
    }
}
