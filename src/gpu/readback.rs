//! Turning what the kernel wrote back into host values: film rows padded to 256 bytes, per-tile
//! 64-bit ray counters, timestamp pairs. Plain functions over bytes, tested without a GPU.

use super::tiles::COUNTER_STRIDE;
use crate::stats::RayCounts;

/// Film rows from the kernel's RGBA f32 texels in rows of `row_bytes` (padded to 256 bytes, as a
/// buffer copy of a texture has them), keeping the first `width` texels of each of `rows` rows:
/// RGB goes to `pixels`, alpha (each pixel's census, `stats::pixel_census`) to `census`.
pub fn unpad_rows(
    bytes: &[u8],
    row_bytes: usize,
    width: u32,
    rows: u32,
    pixels: &mut Vec<[f32; 3]>,
    census: &mut Vec<u32>,
) {
    for row in bytes.chunks_exact(row_bytes).take(rows as usize) {
        // Copied rather than cast: a mapped range need not be aligned for f32.
        let texels: Vec<[f32; 4]> = bytemuck::pod_collect_to_vec(&row[..width as usize * 16]);
        pixels.extend(texels.iter().map(|t| [t[0], t[1], t[2]]));
        census.extend(texels.iter().map(|t| t[3] as u32));
    }
}

/// The ray counts summed over every tile's slot of `COUNTER_STRIDE` words: eight 64-bit counters
/// (eye, eye hits, reflected, shadow, non-finite, bail-outs, bounces saved, cut), each its low word
/// then its high word, the deepest bounce (word 16), whose maximum over the tiles is taken, and
/// two more 64-bit counters (refracted, dropped) from word 18 (`C_*` in shaders/pack.wgsl).
pub fn sum_counters(words: &[u32]) -> RayCounts {
    let mut counts = RayCounts::default();
    for slot in words.chunks_exact(COUNTER_STRIDE as usize) {
        let c = |k: usize| slot[2 * k] as u64 | (slot[2 * k + 1] as u64) << 32;
        counts.add(&RayCounts {
            eye: c(0),
            eye_hits: c(1),
            reflected: c(2),
            shadow: c(3),
            nonfinite: c(4),
            bailouts: c(5),
            bounces_saved: c(6),
            cut: c(7),
            deepest: slot[16] as u64,
            refracted: c(9),
            dropped: c(10),
        });
    }
    counts
}

/// Milliseconds between each (begin, end) timestamp pair, one pair at the start of each
/// `stride`-byte slot, summed, with ticks of `period_ns`.
pub fn sum_timestamps(bytes: &[u8], stride: usize, period_ns: f64) -> f64 {
    let mut ticks = 0u64;
    for slot in bytes.chunks_exact(stride) {
        let t: &[u64] = bytemuck::cast_slice(&slot[..16]);
        ticks += t[1].saturating_sub(t[0]);
    }
    ticks as f64 * period_ns * 1e-6
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::film::Film;

    #[test]
    fn counters_join_their_high_words_and_add_across_tiles() {
        let mut words = vec![0u32; 2 * COUNTER_STRIDE as usize];
        // Tile 0: 5 eye rays, 2^32 + 7 shadow rays. Tile 1: 3 eye rays, 2^33 - 1 shadow rays.
        words[0] = 5;
        words[6] = 7;
        words[7] = 1;
        let t1 = COUNTER_STRIDE as usize;
        words[t1] = 3;
        words[t1 + 6] = u32::MAX;
        words[t1 + 7] = 1;
        let c = sum_counters(&words);
        assert_eq!(c.eye, 8);
        assert_eq!(c.shadow, (1u64 << 32) + 7 + (1u64 << 33) - 1);
        assert_eq!((c.eye_hits, c.reflected, c.nonfinite), (0, 0, 0));
        // The deepest bounce is the largest over the tiles, not their sum; cut paths add.
        words[16] = 9;
        words[t1 + 16] = 4;
        words[t1 + 12] = 6;
        words[14] = 2;
        words[t1 + 14] = 3;
        let c = sum_counters(&words);
        assert_eq!((c.deepest, c.bounces_saved, c.bailouts, c.cut), (9, 6, 0, 5));
        // Negative control: dropping the high words loses 2^32 per tile.
        let low_only: Vec<u32> = words.iter().enumerate().map(|(i, &w)| if i % 2 == 1 { 0 } else { w }).collect();
        assert_ne!(sum_counters(&low_only).shadow, c.shadow);
    }

    #[test]
    fn padded_rows_lose_their_padding_and_alpha() {
        let (width, height, row_bytes) = (3u32, 2u32, 256usize);
        let mut bytes = vec![0u8; row_bytes * height as usize];
        for y in 0..height as usize {
            for x in 0..width as usize {
                let texel = [x as f32, y as f32, 10.0 * y as f32 + x as f32, 99.0];
                bytes[y * row_bytes + 16 * x..][..16].copy_from_slice(bytemuck::cast_slice(&texel));
            }
            // Padding that must not leak into the film.
            bytes[y * row_bytes + 16 * width as usize] = 0xff;
        }
        let (mut pixels, mut census) = (Vec::new(), Vec::new());
        unpad_rows(&bytes, row_bytes, width, height, &mut pixels, &mut census);
        let f = Film { width, height, pixels };
        assert_eq!(census, vec![99; 6]);
        assert_eq!(f.pixels.len(), 6);
        assert_eq!(f.get(2, 1), [2.0, 1.0, 12.0]);
        assert_eq!(f.get(0, 1), [0.0, 1.0, 10.0]);
    }
}
