//! Cutting the image into tiles, one dispatch each, and checking that a render fits the
//! adapter's limits before anything is allocated.
//!
//! Tiles keep every dispatch short (a real GPU's watchdog resets a device whose dispatch runs for
//! seconds) and let the caller show progress. A tile is square, and its side is a multiple of the
//! pixels a workgroup covers in x and in y alike, so every workgroup of an interior tile lies
//! inside it: only the image's right and bottom edges cut workgroups short, and there the kernel
//! skips pixels outside the image.

use super::context::GpuError;
use super::pack::{Packed, padded_row_bytes};
use super::tuning::Tuning;

/// One tile: its slot in the counters and timestamps, its origin and size in pixels.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Tile {
    pub index: u32,
    pub x0: u32,
    pub y0: u32,
    pub width: u32,
    pub height: u32,
}

/// The tiles of one `width` x `height` render.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TilePlan {
    pub width: u32,
    pub height: u32,
    /// The side of a full tile, in pixels.
    pub side: u32,
    pub tiles_x: u32,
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
    /// one storage binding (when a band of the smallest tile does: `check_limits` says so
    /// otherwise).
    pub fn new(limits: &wgpu::Limits, tuning: &Tuning, width: u32, height: u32, samples: u32) -> TilePlan {
        let (px, py) = tuning.workgroup_pixels();
        let step = lcm(px, py);
        let side = ((tuning.samples_per_tile / samples.max(1) as u64) as f64).sqrt() as u32;
        let max_side = limits.max_compute_workgroups_per_dimension.saturating_mul(px.min(py));
        let band_rows = (limits.max_storage_buffer_binding_size / padded_row_bytes(width)).min(u32::MAX as u64) as u32;
        let side = (side / step * step).min(band_rows / step * step).clamp(step, (max_side / step * step).max(step));
        TilePlan { width, height, side, tiles_x: width.div_ceil(side), tiles_y: height.div_ceil(side) }
    }

    pub fn count(&self) -> u32 {
        self.tiles_x * self.tiles_y
    }

    /// The rows of the band that tile row `ty` covers: its first row and how many.
    pub fn band(&self, ty: u32) -> (u32, u32) {
        let y0 = ty * self.side;
        (y0, self.side.min(self.height - y0))
    }

    /// The tiles of tile row `ty`, left to right.
    pub fn row(&self, ty: u32) -> impl Iterator<Item = Tile> + '_ {
        let (y0, height) = self.band(ty);
        (0..self.tiles_x).map(move |tx| {
            let x0 = tx * self.side;
            Tile { index: ty * self.tiles_x + tx, x0, y0, width: self.side.min(self.width - x0), height }
        })
    }
}

/// u32 words per tile in the counters buffer (`COUNTER_STRIDE` in shaders/pack.wgsl): seven
/// 64-bit counters, low word first, then the deepest bounce (a maximum, one word) and a pad.
pub const COUNTER_STRIDE: u64 = 16;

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
        plan.side.min(plan.height) as u64 * row_bytes,
        binding,
    )?;
    for (name, size) in packed.buffers() {
        too_small(&format!("the {name} buffer (max_storage_buffer_binding_size)"), size as u64, binding)?;
    }
    too_small(
        "the counters buffer (max_storage_buffer_binding_size)",
        plan.count() as u64 * COUNTER_STRIDE * 4,
        binding,
    )?;
    too_small("the film buffer (max_buffer_size)", row_bytes * plan.height as u64, limits.max_buffer_size)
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
            bvh_spheres_from: super::super::tuning::BVH_SPHERES_FROM,
        }
    }

    /// Every pixel lies in exactly one tile, and every tile but those at the right and bottom
    /// edges is a whole number of workgroups in each direction.
    fn assert_covers(plan: &TilePlan, t: &Tuning) -> Result<(), String> {
        let (px, py) = t.workgroup_pixels();
        let mut seen = vec![0u8; (plan.width * plan.height) as usize];
        for ty in 0..plan.tiles_y {
            for tile in plan.row(ty) {
                let right = tile.x0 + tile.width == plan.width;
                let bottom = tile.y0 + tile.height == plan.height;
                if (!right && tile.width % px != 0) || (!bottom && tile.height % py != 0) {
                    return Err(format!("{tile:?} is not whole workgroups of {px}x{py} pixels"));
                }
                for y in tile.y0..tile.y0 + tile.height {
                    for x in tile.x0..tile.x0 + tile.width {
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
                for (w, h) in [(67, 45), (300, 280), (1, 1), (513, 17)] {
                    let plan = TilePlan::new(&limits, &t, w, h, 2);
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
        let good = TilePlan::new(&wgpu::Limits::default(), &t, 200, 100, 1);
        let bad = TilePlan { side: 32, tiles_x: 200u32.div_ceil(32), tiles_y: 100u32.div_ceil(32), ..good };
        assert!(assert_covers(&bad, &t).is_err());
        assert!(assert_covers(&good, &t).is_ok());
    }

    #[test]
    fn lcm_of_small_numbers() {
        assert_eq!((lcm(12, 32), lcm(8, 32), lcm(5, 7), lcm(1, 1)), (96, 32, 35, 1));
    }
}
