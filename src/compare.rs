//! Comparing two films on linear radiance, the way the parity and stability tests judge the GPU
//! against the CPU reference. Every criterion here has a negative control in the tests (a
//! shifted or recoloured reference must fail), so a comparator that passes everything is caught.

use std::path::Path;

use crate::film::{Film, FilmError, tone_map};
use crate::scene::{Gamma, RenderSettings, Tonemap};

/// What two films' differences add up to. Pixels under the mask are left out of everything
/// except `nonfinite`, which counts every pixel of `actual`.
#[derive(Clone, Debug, PartialEq)]
pub struct Comparison {
    pub pixels: usize,
    pub masked: usize,
    pub nonfinite: usize,
    /// Unmasked pixels whose every tone-mapped channel is within `display_tolerance` of the
    /// reference.
    pub within: usize,
    /// Mean over unmasked pixels and channels of |actual - expected| in linear radiance.
    pub mean_abs: f64,
    pub max_abs: f64,
    /// The unmasked pixel with the largest difference.
    pub worst: (u32, u32),
}

/// The parity criteria of the GPU back end: all pixels finite, at least `min_within` of the
/// unmasked pixels within `display_tolerance` after tone mapping, and a mean absolute linear
/// difference below `max_mean_abs`.
#[derive(Clone, Copy, Debug)]
pub struct Criteria {
    pub display_tolerance: f32,
    pub min_within: f64,
    pub max_mean_abs: f64,
}

impl Default for Criteria {
    fn default() -> Self {
        Criteria { display_tolerance: 1.0 / 255.0, min_within: 0.995, max_mean_abs: 1e-3 }
    }
}

impl Comparison {
    pub fn fraction_within(&self) -> f64 {
        let n = self.pixels - self.masked;
        if n == 0 { 1.0 } else { self.within as f64 / n as f64 }
    }

    pub fn passes(&self, c: &Criteria) -> bool {
        self.nonfinite == 0 && self.fraction_within() >= c.min_within && self.mean_abs < c.max_mean_abs
    }
}

impl std::fmt::Display for Comparison {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{:.3}% of {} unmasked pixels within tolerance ({} masked), mean |diff| {:.3e}, max {:.3e} at {:?}, {} non-finite",
            100.0 * self.fraction_within(),
            self.pixels - self.masked,
            self.masked,
            self.mean_abs,
            self.max_abs,
            self.worst,
            self.nonfinite
        )
    }
}

/// Compares `actual` with `expected`, both linear; `tonemap` is the scene's, applied to both for
/// the display-tolerance test. `mask[i] = true` leaves pixel `i` out.
pub fn compare(
    expected: &Film,
    actual: &Film,
    mask: Option<&[bool]>,
    tonemap: Tonemap,
    display_tolerance: f32,
) -> Comparison {
    assert_eq!((expected.width, expected.height), (actual.width, actual.height), "films of different sizes");
    let mut c = Comparison {
        pixels: expected.pixels.len(),
        masked: 0,
        nonfinite: 0,
        within: 0,
        mean_abs: 0.0,
        max_abs: 0.0,
        worst: (0, 0),
    };
    let mut sum = 0.0f64;
    for (i, (e, a)) in expected.pixels.iter().zip(&actual.pixels).enumerate() {
        if a.iter().any(|x| !x.is_finite()) {
            c.nonfinite += 1;
            continue;
        }
        if mask.is_some_and(|m| m[i]) {
            c.masked += 1;
            continue;
        }
        let (te, ta) = (tone_map(*e, tonemap), tone_map(*a, tonemap));
        if (0..3).all(|k| (te[k] - ta[k]).abs() <= display_tolerance) {
            c.within += 1;
        }
        for k in 0..3 {
            let d = (e[k] as f64 - a[k] as f64).abs();
            sum += d;
            if d > c.max_abs {
                c.max_abs = d;
                c.worst = ((i as u32) % expected.width, (i as u32) / expected.width);
            }
        }
    }
    let n = (c.pixels - c.masked - c.nonfinite).max(1);
    c.mean_abs = sum / (3 * n) as f64;
    c
}

/// Writes `NAME.expected.png`, `NAME.actual.png` and `NAME.diff.png` (|difference| scaled so the
/// largest is white) into `dir`, for looking at a failed comparison.
pub fn write_diff_images(
    dir: &Path,
    name: &str,
    expected: &Film,
    actual: &Film,
    settings: &RenderSettings,
) -> Result<(), FilmError> {
    std::fs::create_dir_all(dir).map_err(|source| FilmError::Write { path: dir.to_path_buf(), source })?;
    expected.save(&dir.join(format!("{name}.expected.png")), settings)?;
    actual.save(&dir.join(format!("{name}.actual.png")), settings)?;
    let diff: Vec<[f32; 3]> = expected
        .pixels
        .iter()
        .zip(&actual.pixels)
        .map(|(e, a)| [0, 1, 2].map(|k| if a[k].is_finite() { (e[k] - a[k]).abs() } else { f32::MAX }))
        .collect();
    let max = diff.iter().flatten().fold(0.0f32, |m, &x| m.max(x)).max(1e-30);
    let diff = Film {
        width: expected.width,
        height: expected.height,
        pixels: diff.iter().map(|d| d.map(|x| x / max)).collect(),
    };
    let linear = RenderSettings { tonemap: Tonemap::Clamp, gamma: Gamma::Power(1.0), ..settings.clone() };
    diff.save(&dir.join(format!("{name}.diff.png")), &linear)
}

/// The film moved one pixel right and one down (edge rows and columns repeated): a negative
/// control. Diagonal, so that an image uniform along one axis still changes.
pub fn shifted_by_one_pixel(f: &Film) -> Film {
    let mut out = f.clone();
    for y in 0..f.height {
        for x in 0..f.width {
            out.pixels[(y * f.width + x) as usize] = f.get(x.saturating_sub(1), y.saturating_sub(1));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn film(w: u32, h: u32, f: impl Fn(u32, u32) -> [f32; 3]) -> Film {
        Film { width: w, height: h, pixels: (0..w * h).map(|i| f(i % w, i / w)).collect() }
    }

    #[test]
    fn identical_films_pass_and_perturbed_ones_fail() {
        let a = film(32, 32, |x, y| [x as f32 / 32.0, y as f32 / 32.0, 0.5]);
        let c = compare(&a, &a, None, Tonemap::Clamp, 1.0 / 255.0);
        assert!(c.passes(&Criteria::default()), "{c}");
        assert_eq!(c.within, 32 * 32);

        // Negative controls: a one-pixel shift, one bright pixel, a NaN.
        let shifted = shifted_by_one_pixel(&a);
        assert!(!compare(&a, &shifted, None, Tonemap::Clamp, 1.0 / 255.0).passes(&Criteria::default()));
        let mut spot = a.clone();
        spot.pixels[100] = [1.0, 1.0, 1.0];
        let c = compare(&a, &spot, None, Tonemap::Clamp, 1.0 / 255.0);
        assert_eq!(c.within, 32 * 32 - 1);
        assert_eq!(c.worst, (100 % 32, 100 / 32));
        let mut nan = a.clone();
        nan.pixels[5] = [f32::NAN, 0.0, 0.0];
        assert!(!compare(&a, &nan, None, Tonemap::Clamp, 1.0 / 255.0).passes(&Criteria::default()));
    }

    #[test]
    fn masked_pixels_are_left_out_but_counted() {
        let a = film(8, 8, |_, _| [0.5; 3]);
        let mut b = a.clone();
        b.pixels[3] = [0.0; 3];
        let mut mask = vec![false; 64];
        mask[3] = true;
        let c = compare(&a, &b, Some(&mask), Tonemap::Clamp, 1.0 / 255.0);
        assert_eq!((c.masked, c.within, c.mean_abs), (1, 63, 0.0));
    }
}
