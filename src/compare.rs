//! The repository's one image comparator: two films (or a film and an expected value) compared
//! on linear radiance, pixel by pixel, under a `Tolerance`. The parity and stability tests judge
//! the GPU against the CPU reference with it, the closed-form tests judge both back ends against
//! formulas, and the CPU's sensitivity mask probes the reference with it. Every criterion here
//! has a negative control where it is used (a shifted or recoloured reference must fail), so a
//! comparator that passes everything is caught.

use std::path::Path;

use crate::film::Film;
use crate::output::{FilmError, tone_map};
use crate::scene::{Gamma, RenderSettings, Tonemap};

/// Below this radiance a relative tolerance becomes absolute (`rel * REL_FLOOR`), so that zero
/// channels compare.
pub const REL_FLOOR: f64 = 1e-3;

/// When one pixel counts as equal to its expected value: every bound that is set holds for every
/// channel. A bound left `None` is not checked.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Tolerance {
    /// |difference| after tone mapping (the scene's `Tonemap`), in display units of 0..1.
    pub display: Option<f32>,
    /// |difference| of linear radiance.
    pub linear: Option<f64>,
    /// |difference| <= rel * max(|expected|, REL_FLOOR), on linear radiance.
    pub relative: Option<f64>,
}

impl Tolerance {
    /// Only a display bound: each channel within `t` after tone mapping, in display units of 0..1
    /// (1/255 is one 8-bit step).
    pub fn display(t: f32) -> Tolerance {
        Tolerance { display: Some(t), ..Default::default() }
    }

    /// Only a relative bound: each channel's |difference| at most `rel * max(|expected|, REL_FLOOR)`.
    pub fn relative(rel: f64) -> Tolerance {
        Tolerance { relative: Some(rel), ..Default::default() }
    }

    /// `Ok` when `actual` is within every bound of `expected`; otherwise a message naming the
    /// first channel outside and by how much. A non-finite `actual` is always outside.
    pub fn check(&self, expected: [f64; 3], actual: [f32; 3], tonemap: Tonemap) -> Result<(), String> {
        // Tone mapped only for a display bound.
        let displayed =
            self.display.map(|_| (tone_map(expected.map(|x| x as f32), tonemap), tone_map(actual, tonemap)));
        for k in 0..3 {
            let a = actual[k] as f64;
            let err = (a - expected[k]).abs();
            if !err.is_finite() && a != expected[k] {
                return Err(format!("channel {k}: got {a}, expected {}", expected[k]));
            }
            if let (Some(t), Some((te, ta))) = (self.display, displayed) {
                let d = (te[k] - ta[k]).abs();
                if d > t {
                    return Err(format!(
                        "channel {k}: got {a} expected {} (displayed {d:.3e} apart > {t:.3e})",
                        expected[k]
                    ));
                }
            }
            if let Some(t) = self.linear
                && err > t
            {
                return Err(format!("channel {k}: got {a} expected {} (|error| {err:.3e} > {t:.3e})", expected[k]));
            }
            if let Some(rel) = self.relative {
                let scale = expected[k].abs().max(REL_FLOOR);
                if err > rel * scale {
                    return Err(format!(
                        "channel {k}: got {a} expected {} (|error| {err:.3e} > tol {:.3e}, rel {:.3e})",
                        expected[k],
                        rel * scale,
                        err / scale
                    ));
                }
            }
        }
        Ok(())
    }
}

/// What two films' differences add up to. Pixels under the mask are left out of everything
/// except `nonfinite`, which counts every pixel of `actual`.
#[derive(Clone, Debug, PartialEq)]
pub struct Comparison {
    /// Pixels compared: every pixel of `actual`.
    pub pixels: usize,
    /// Finite pixels the mask left out.
    pub masked: usize,
    /// Pixels of `actual` with a non-finite channel, masked or not; never within.
    pub nonfinite: usize,
    /// Unmasked pixels within the tolerance.
    pub within: usize,
    /// Mean over unmasked pixels and channels of |actual - expected| in linear radiance.
    pub mean_abs: f64,
    /// The largest |actual - expected| in linear radiance, over unmasked pixels and channels.
    pub max_abs: f64,
    /// The largest |difference| after tone mapping, over unmasked pixels and channels.
    pub max_display: f32,
    /// The unmasked pixel with the largest linear difference.
    pub worst: (u32, u32),
    /// The first unmasked pixel (in row order) outside the tolerance, and why.
    pub first_outside: Option<((u32, u32), String)>,
}

/// The parity criteria of the GPU back end: all pixels finite, at least `min_within` of the
/// unmasked pixels within `tolerance`, and a mean absolute linear difference below
/// `max_mean_abs`.
#[derive(Clone, Copy, Debug)]
pub struct Criteria {
    /// When one pixel counts as within (default: 1/255 after tone mapping). `compare` applies it and
    /// `passes` does not, so hand `compare` this one.
    pub tolerance: Tolerance,
    /// Smallest fraction of unmasked pixels within `tolerance`, in 0..=1 (default 0.995).
    pub min_within: f64,
    /// Bound the mean absolute linear difference must stay below (default 1e-3).
    pub max_mean_abs: f64,
}

impl Default for Criteria {
    fn default() -> Self {
        Criteria { tolerance: Tolerance::display(1.0 / 255.0), min_within: 0.995, max_mean_abs: 1e-3 }
    }
}

impl Comparison {
    /// Pixels the mask did not leave out, non-finite ones included.
    pub fn unmasked(&self) -> usize {
        self.pixels - self.masked
    }

    /// The fraction of unmasked pixels within the tolerance, in 0..=1; 1 when every pixel is
    /// masked.
    pub fn fraction_within(&self) -> f64 {
        let n = self.unmasked();
        if n == 0 { 1.0 } else { self.within as f64 / n as f64 }
    }

    /// Every unmasked pixel within the tolerance, and none non-finite.
    pub fn all_within(&self) -> bool {
        self.nonfinite == 0 && self.within == self.unmasked()
    }

    /// Whether the comparison meets `c`: no non-finite pixel, at least `c.min_within` of the
    /// unmasked pixels within the tolerance, and `mean_abs` below `c.max_mean_abs`. The tolerance
    /// is the one `compare` was given; `c.tolerance` is not consulted here.
    pub fn passes(&self, c: &Criteria) -> bool {
        self.nonfinite == 0 && self.fraction_within() >= c.min_within && self.mean_abs < c.max_mean_abs
    }

    /// `Ok` when every unmasked pixel is within the tolerance; otherwise the first one outside.
    pub fn require_all_within(&self) -> Result<(), String> {
        if self.all_within() {
            return Ok(());
        }
        match &self.first_outside {
            Some(((x, y), why)) => Err(format!(
                "{} of {} pixels differ; first ({x}, {y}): {why}",
                self.unmasked() - self.within,
                self.unmasked()
            )),
            None => Err(format!("{} non-finite pixels", self.nonfinite)),
        }
    }
}

impl std::fmt::Display for Comparison {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{:.3}% of {} unmasked pixels within tolerance ({} masked), mean |diff| {:.3e}, max {:.3e} at {:?}, {} non-finite",
            100.0 * self.fraction_within(),
            self.unmasked(),
            self.masked,
            self.mean_abs,
            self.max_abs,
            self.worst,
            self.nonfinite
        )
    }
}

/// Compares `actual` with `expected`, both linear, pixel by pixel under `tolerance`; `tonemap` is
/// the scene's, applied to both for the display bound. `mask[i] = true` leaves pixel `i` out.
pub fn compare(
    expected: &Film,
    actual: &Film,
    mask: Option<&[bool]>,
    tonemap: Tonemap,
    tolerance: &Tolerance,
) -> Comparison {
    assert_eq!((expected.width, expected.height), (actual.width, actual.height), "films of different sizes");
    compare_with(|i| expected.pixels[i].map(f64::from), actual, mask, tonemap, tolerance)
}

/// `compare` against one expected value everywhere (a closed form), kept in f64.
pub fn compare_uniform(expected: [f64; 3], actual: &Film, tonemap: Tonemap, tolerance: &Tolerance) -> Comparison {
    compare_with(|_| expected, actual, None, tonemap, tolerance)
}

fn compare_with(
    expected: impl Fn(usize) -> [f64; 3],
    actual: &Film,
    mask: Option<&[bool]>,
    tonemap: Tonemap,
    tolerance: &Tolerance,
) -> Comparison {
    let mut c = Comparison {
        pixels: actual.pixels.len(),
        masked: 0,
        nonfinite: 0,
        within: 0,
        mean_abs: 0.0,
        max_abs: 0.0,
        max_display: 0.0,
        worst: (0, 0),
        first_outside: None,
    };
    let xy = |i: usize| ((i as u32) % actual.width, (i as u32) / actual.width);
    let mut sum = 0.0f64;
    for (i, a) in actual.pixels.iter().enumerate() {
        if a.iter().any(|x| !x.is_finite()) {
            c.nonfinite += 1;
            c.first_outside.get_or_insert_with(|| (xy(i), format!("not finite: {a:?}")));
            continue;
        }
        if mask.is_some_and(|m| m[i]) {
            c.masked += 1;
            continue;
        }
        let e = expected(i);
        match tolerance.check(e, *a, tonemap) {
            Ok(()) => c.within += 1,
            Err(why) => {
                c.first_outside.get_or_insert_with(|| (xy(i), why));
            }
        }
        let (te, ta) = (tone_map(e.map(|x| x as f32), tonemap), tone_map(*a, tonemap));
        for k in 0..3 {
            c.max_display = c.max_display.max((te[k] - ta[k]).abs());
            let d = (e[k] - a[k] as f64).abs();
            sum += d;
            if d > c.max_abs {
                c.max_abs = d;
                c.worst = xy(i);
            }
        }
    }
    let n = (c.pixels - c.masked - c.nonfinite).max(1);
    c.mean_abs = sum / (3 * n) as f64;
    c
}

/// How far `test` lies from `reference` in linear radiance, in the numbers the accuracy report
/// and the benchmarks quote beside a `Comparison`'s verdict (`linear_error`). Every field is 0
/// for identical films.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinearError {
    /// Root mean square of the difference, averaged over every pixel and each of its three
    /// channels alike: `sqrt(sum over pixels and channels of d^2 / (3 * w * h))`. Summed in f64
    /// from the f32 films, so the sum of up to millions of squares loses nothing an f32
    /// difference could carry.
    pub rmse: f64,
    /// The largest |difference| over all pixels and channels.
    pub max_abs: f64,
    /// Pixels with some channel more than 1/255 apart (in linear radiance, not displayed).
    pub pixels_over_1_255: usize,
}

/// The RMSE, largest difference and pixels over 1/255 of `test` against `reference`, both
/// linear and of one size (it panics otherwise, as `compare` does).
///
/// A non-finite test channel counts as an infinite difference (unless the reference holds the
/// same infinity), so RMSE and max are infinite rather than silently skipping the pixel. Each
/// f32 channel is exact in f64 and so is its difference (two f32 values differ by at most 2^24
/// ulps of the larger, which fits f64's 53 bits), so the only rounding is in the sum.
pub fn linear_error(reference: &Film, test: &Film) -> LinearError {
    assert_eq!((reference.width, reference.height), (test.width, test.height), "films of different sizes");
    let (mut sum_sq, mut max_abs, mut pixels_over_1_255) = (0.0f64, 0.0f64, 0);
    for (r, t) in reference.pixels.iter().zip(&test.pixels) {
        let mut over = false;
        for k in 0..3 {
            let (r, t) = (f64::from(r[k]), f64::from(t[k]));
            // `r == t` first, so equal infinities are no error; any other non-finite value
            // (NaN included, which `f64::max` would drop) is an infinite one.
            let d = if r == t {
                0.0
            } else {
                let d = (t - r).abs();
                if d.is_finite() { d } else { f64::INFINITY }
            };
            sum_sq += d * d;
            max_abs = max_abs.max(d);
            over |= d > 1.0 / 255.0;
        }
        pixels_over_1_255 += usize::from(over);
    }
    let rmse = (sum_sq / (3 * reference.pixels.len()).max(1) as f64).sqrt();
    LinearError { rmse, max_abs, pixels_over_1_255 }
}

/// Writes what a failed comparison needs for a look: `NAME.expected`, `NAME.actual` and
/// `NAME.diff` (|difference|), each as a PNG (the scene's tone mapping; the diff scaled so the
/// largest is white) and as a linear EXR, into `dir`.
pub fn write_diff_images(
    dir: &Path,
    name: &str,
    expected: &Film,
    actual: &Film,
    settings: &RenderSettings,
) -> Result<(), FilmError> {
    std::fs::create_dir_all(dir).map_err(|source| FilmError::Write { path: dir.to_path_buf(), source })?;
    let diff = abs_diff(expected, actual);
    let scaled = scaled_to_one(&diff);
    let linear = RenderSettings { tonemap: Tonemap::Clamp, gamma: Gamma::Power(1.0), ..settings.clone() };
    for (suffix, film, png_settings) in
        [("expected", expected, settings), ("actual", actual, settings), ("diff", &scaled, &linear)]
    {
        film.save(&dir.join(format!("{name}.{suffix}.png")), png_settings)?;
    }
    for (suffix, film) in [("expected", expected), ("actual", actual), ("diff", &diff)] {
        film.save(&dir.join(format!("{name}.{suffix}.exr")), settings)?;
    }
    Ok(())
}

/// |expected - actual| per channel; a non-finite `actual` channel is the largest f32.
pub fn abs_diff(expected: &Film, actual: &Film) -> Film {
    let pixels = expected
        .pixels
        .iter()
        .zip(&actual.pixels)
        .map(|(e, a)| [0, 1, 2].map(|k| if a[k].is_finite() { (e[k] - a[k]).abs() } else { f32::MAX }))
        .collect();
    Film { width: expected.width, height: expected.height, pixels }
}

/// `diff` divided by its largest channel, so that the largest difference shows white.
pub fn scaled_to_one(diff: &Film) -> Film {
    let max = diff.pixels.iter().flatten().fold(0.0f32, |m, &x| m.max(x)).max(1e-30);
    Film { pixels: diff.pixels.iter().map(|d| d.map(|x| x / max)).collect(), ..diff.clone() }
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

    const DISPLAY: Tolerance = Tolerance { display: Some(1.0 / 255.0), linear: None, relative: None };

    #[test]
    fn identical_films_pass_and_perturbed_ones_fail() {
        let a = film(32, 32, |x, y| [x as f32 / 32.0, y as f32 / 32.0, 0.5]);
        let c = compare(&a, &a, None, Tonemap::Clamp, &DISPLAY);
        assert!(c.passes(&Criteria::default()), "{c}");
        assert!(c.all_within());
        assert_eq!(c.within, 32 * 32);

        // Negative controls: a one-pixel shift, one bright pixel, a NaN.
        let shifted = shifted_by_one_pixel(&a);
        assert!(!compare(&a, &shifted, None, Tonemap::Clamp, &DISPLAY).passes(&Criteria::default()));
        let mut spot = a.clone();
        spot.pixels[100] = [1.0, 1.0, 1.0];
        let c = compare(&a, &spot, None, Tonemap::Clamp, &DISPLAY);
        assert_eq!(c.within, 32 * 32 - 1);
        assert_eq!(c.worst, (100 % 32, 100 / 32));
        assert_eq!(c.first_outside.as_ref().map(|f| f.0), Some((100 % 32, 100 / 32)));
        assert!(c.require_all_within().is_err());
        let mut nan = a.clone();
        nan.pixels[5] = [f32::NAN, 0.0, 0.0];
        assert!(!compare(&a, &nan, None, Tonemap::Clamp, &DISPLAY).passes(&Criteria::default()));
    }

    #[test]
    fn masked_pixels_are_left_out_but_counted() {
        let a = film(8, 8, |_, _| [0.5; 3]);
        let mut b = a.clone();
        b.pixels[3] = [0.0; 3];
        let mut mask = vec![false; 64];
        mask[3] = true;
        let c = compare(&a, &b, Some(&mask), Tonemap::Clamp, &DISPLAY);
        assert_eq!((c.masked, c.within, c.mean_abs), (1, 63, 0.0));
    }

    /// Each bound on its own: a difference of 2/255 fails the display bound of 1/255 but passes
    /// a linear one of 1e-2; a relative bound of 1e-3 takes 1e-4 on 0.5 and refuses 1e-3; below
    /// REL_FLOOR the relative bound is absolute.
    #[test]
    fn each_bound_is_checked_on_its_own() {
        let t = Tonemap::Clamp;
        let e = [0.5, 0.5, 0.5];
        let off = |d: f32| [0.5 + d, 0.5, 0.5];
        assert!(DISPLAY.check(e, off(2.0 / 255.0), t).is_err());
        let linear = Tolerance { linear: Some(1e-2), ..Default::default() };
        assert!(linear.check(e, off(2.0 / 255.0), t).is_ok());
        assert!(linear.check(e, off(2e-2), t).is_err());
        let rel = Tolerance::relative(1e-3);
        assert!(rel.check(e, off(1e-4), t).is_ok());
        assert!(rel.check(e, off(1e-3), t).is_err());
        assert!(rel.check([0.0; 3], [5e-7, 0.0, 0.0], t).is_ok());
        assert!(rel.check([0.0; 3], [2e-6, 0.0, 0.0], t).is_err());
        assert!(rel.check(e, [f32::NAN, 0.5, 0.5], t).is_err());
        // No bound at all still refuses a non-finite value.
        assert!(Tolerance::default().check(e, [f32::INFINITY, 0.5, 0.5], t).is_err());
    }

    /// Two 2x1 films, differences chosen exactly representable: (0.5, 0, 0) in the first pixel
    /// and (0.25, 0.25, 0) in the second, so the sum of squares is 0.25 + 0.0625 + 0.0625 =
    /// 0.375 over 6 channels, RMSE sqrt(0.0625) = 0.25, max 0.5. A NaN is an infinite error, not
    /// a skipped pixel.
    #[test]
    fn linear_error_matches_hand_computed_values() {
        let reference = film(2, 1, |_, _| [0.25, 0.5, 0.75]);
        let test = Film { pixels: vec![[0.75, 0.5, 0.75], [0.5, 0.75, 0.75]], ..reference.clone() };
        assert_eq!(linear_error(&reference, &test), LinearError { rmse: 0.25, max_abs: 0.5, pixels_over_1_255: 2 });
        let same = linear_error(&reference, &reference);
        assert_eq!(same, LinearError { rmse: 0.0, max_abs: 0.0, pixels_over_1_255: 0 });
        let mut nan = reference.clone();
        nan.pixels[1] = [f32::NAN, 0.5, 0.75];
        let e = linear_error(&reference, &nan);
        assert_eq!((e.rmse, e.max_abs, e.pixels_over_1_255), (f64::INFINITY, f64::INFINITY, 1));
    }

    #[test]
    fn a_uniform_expected_value_is_judged_in_f64() {
        let f = film(4, 4, |_, _| [0.1, 0.2, 0.3]);
        let c = compare_uniform([0.1, 0.2, 0.3], &f, Tonemap::Clamp, &Tolerance::relative(1e-6));
        assert!(c.all_within(), "{c}");
        let c = compare_uniform([0.1, 0.2, 0.31], &f, Tonemap::Clamp, &Tolerance::relative(1e-6));
        assert_eq!((c.within, c.first_outside.map(|f| f.0)), (0, Some((0, 0))));
    }
}
