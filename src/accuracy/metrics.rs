//! How far a film is from a reference film, in the four numbers the accuracy report quotes.
//!
//! Two of them are on linear radiance (what the tracer computes) and two on the displayed image
//! (what a user sees), because a knob can move one without the other: a darker background
//! change below 1/255 is invisible but shows in the RMSE, and a one-pixel silhouette shift is
//! small in RMSE but obvious to an eye, which FLIP models.

use whitted::compare::{LinearError, Tolerance, linear_error};
use whitted::film::Film;
use whitted::scene::RenderSettings;

/// The display tolerance of the repository's comparator (`compare::Criteria::default`): one
/// 8-bit step.
pub const ONE_STEP: f32 = 1.0 / 255.0;

/// The error of one film against a reference. Every field is 0 for identical films.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ImageError {
    /// Root mean square of the linear radiance difference (`whitted::compare::LinearError`).
    pub rmse: f64,
    /// The largest |difference| of linear radiance over all pixels and channels.
    pub max_abs: f64,
    /// Mean of the FLIP error map of the displayed images, in FLIP's own units of 0..1 (0:
    /// indistinguishable; the paper treats about 0.01 as hard to see side by side).
    pub flip_mean: f64,
    /// Fraction (0..1, not percent) of pixels with some channel more than 1/255 apart after the
    /// scene's tone mapping: the repository comparator's display criterion, pixel by pixel.
    pub frac_over_1_255: f64,
    /// Relative MSE, the HDR measure: the mean over pixels and channels of
    /// `(test - ref)^2 / (ref^2 + REL_MSE_EPS)`, so an error in a dim pixel counts as much as a
    /// proportionate one in a bright pixel, as a user writing EXR needs (Rousselle et al. 2011).
    pub rel_mse: f64,
}

/// The term that keeps relative MSE finite where the reference is black: 1e-2, as in
/// Rousselle, Knaus and Zwicker (2011) and the denoising literature after them.
pub const REL_MSE_EPS: f64 = 1e-2;

/// `rel_mse` of `test` against `reference` (`ImageError::rel_mse`); a non-finite test channel is
/// an infinite error.
pub fn rel_mse(reference: &Film, test: &Film) -> f64 {
    let n = reference.pixels.len() * 3;
    let sum: f64 = reference
        .pixels
        .iter()
        .zip(&test.pixels)
        .flat_map(|(r, t)| (0..3).map(move |c| (f64::from(r[c]), f64::from(t[c]))))
        .map(|(r, t)| if t.is_finite() { (t - r).powi(2) / (r * r + REL_MSE_EPS) } else { f64::INFINITY })
        .sum();
    sum / n as f64
}

/// Which of the four numbers a Pareto front, a selection or a plot is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Metric {
    Rmse,
    MaxAbs,
    FlipMean,
    FracOver1_255,
    RelMse,
}

impl Metric {
    /// The `accuracy.csv` column name.
    pub fn column(self) -> &'static str {
        match self {
            Metric::Rmse => "rmse",
            Metric::MaxAbs => "max_abs",
            Metric::FlipMean => "flip_mean",
            Metric::FracOver1_255 => "frac_over_1_255",
            Metric::RelMse => "rel_mse",
        }
    }

    /// An axis label, with the unit.
    pub fn label(self) -> &'static str {
        match self {
            Metric::Rmse => "RMSE (linear radiance)",
            Metric::MaxAbs => "max |error| (linear radiance)",
            Metric::FlipMean => "FLIP mean",
            Metric::FracOver1_255 => "fraction of pixels > 1/255 off",
            Metric::RelMse => "relative MSE",
        }
    }
}

impl ImageError {
    pub fn get(&self, metric: Metric) -> f64 {
        match metric {
            Metric::Rmse => self.rmse,
            Metric::MaxAbs => self.max_abs,
            Metric::FlipMean => self.flip_mean,
            Metric::FracOver1_255 => self.frac_over_1_255,
            Metric::RelMse => self.rel_mse,
        }
    }
}

#[derive(Debug, thiserror::Error, PartialEq, Eq)]
pub enum MetricsError {
    #[error("the films differ in size: reference {reference:?}, test {test:?}")]
    SizeMismatch { reference: (u32, u32), test: (u32, u32) },
    #[error("the {which} film is {width}x{height} but holds {pixels} pixels")]
    Malformed { which: &'static str, width: u32, height: u32, pixels: usize },
    #[error("the films are empty ({width}x{height}): there is no error to measure")]
    Empty { width: u32, height: u32 },
    #[error("a {width}x{height} film is too large for FLIP, which indexes RGB bytes with 32 bits")]
    TooLarge { width: u32, height: u32 },
}

/// FLIP's per-pixel error, 0..1, row-major like a `Film`. Made only by `image_error_with_map`,
/// so its size always matches its values.
#[derive(Clone, Debug, PartialEq)]
pub struct FlipMap {
    width: u32,
    height: u32,
    values: Vec<f32>,
}

impl FlipMap {
    /// The map through FLIP's magma colour scale (black: no error, pale yellow: 1), the way the
    /// FLIP tool shows it, for the contact sheet.
    pub fn to_rgb_image(&self) -> image::RgbImage {
        let map = nv_flip::FlipImageFloat::with_data(self.width, self.height, &self.values);
        let rgb = map.apply_color_lut(&nv_flip::magma_lut()).to_vec();
        image::RgbImage::from_raw(self.width, self.height, rgb).expect("FLIP returns width * height RGB pixels")
    }

    /// The colour scale the maps are drawn in, `width` pixels wide and one high: an error of
    /// `x / (width - 1)` at column `x`, through the same lookup as `to_rgb_image`, so a sheet's
    /// legend cannot drift from its maps.
    pub fn scale(width: u32) -> image::RgbImage {
        let width = width.max(2);
        let values: Vec<f32> = (0..width).map(|x| x as f32 / (width - 1) as f32).collect();
        FlipMap { width, height: 1, values }.to_rgb_image()
    }
}

/// `test` against `reference`, with the scene's tone mapping and gamma for the displayed
/// metrics. See `ImageError` for each number.
pub fn image_error(reference: &Film, test: &Film, settings: &RenderSettings) -> Result<ImageError, MetricsError> {
    image_error_with_map(reference, test, settings).map(|(e, _)| e)
}

/// `image_error`, and the FLIP error map it averaged.
///
/// RMSE and max are `whitted::compare::linear_error`'s, so a non-finite test channel is an
/// infinite difference; on the displayed side it is what the tone mapping shows, black.
pub fn image_error_with_map(
    reference: &Film,
    test: &Film,
    settings: &RenderSettings,
) -> Result<(ImageError, FlipMap), MetricsError> {
    check_sizes(reference, test)?;
    let LinearError { rmse, max_abs, .. } = linear_error(reference, test);

    let one_step = Tolerance::display(ONE_STEP);
    let over = reference
        .pixels
        .iter()
        .zip(&test.pixels)
        .filter(|(r, t)| one_step.check(r.map(f64::from), **t, settings.tonemap).is_err())
        .count();
    let frac_over_1_255 = over as f64 / reference.pixels.len() as f64;

    let map = flip_map(reference, test, settings);
    // Summed in f64 rather than through FLIP's pool, whose running sum is an f32: over the
    // 16384 values of a 128x128 map that can be off by up to n * 2^-24, about 1e-3 of the
    // mean, enough to blur two configurations a sweep is trying to tell apart.
    let flip_mean = map.values.iter().map(|&v| f64::from(v)).sum::<f64>() / map.values.len() as f64;
    Ok((ImageError { rmse, max_abs, flip_mean, frac_over_1_255, rel_mse: rel_mse(reference, test) }, map))
}

fn check_sizes(reference: &Film, test: &Film) -> Result<(), MetricsError> {
    for (which, f) in [("reference", reference), ("test", test)] {
        if f.pixels.len() as u64 != u64::from(f.width) * u64::from(f.height) {
            return Err(MetricsError::Malformed { which, width: f.width, height: f.height, pixels: f.pixels.len() });
        }
    }
    let (r, t) = ((reference.width, reference.height), (test.width, test.height));
    if r != t {
        return Err(MetricsError::SizeMismatch { reference: r, test: t });
    }
    if reference.pixels.is_empty() {
        return Err(MetricsError::Empty { width: r.0, height: r.1 });
    }
    if reference.pixels.len() as u64 * 3 > u64::from(u32::MAX) {
        return Err(MetricsError::TooLarge { width: r.0, height: r.1 });
    }
    Ok(())
}

/// FLIP (Andersson et al. 2020, LDR variant) of the two films as displayed: tone mapped and
/// encoded with the scene's gamma into the 8-bit values a PNG of the render holds. FLIP takes
/// its input as sRGB-encoded, which is how a monitor shows those bytes whatever gamma the scene
/// chose, so this measures the picture the user actually looks at. The viewing condition is
/// FLIP's default of 67 pixels per degree (a 0.7 m distance from a 24-inch 4K screen).
fn flip_map(reference: &Film, test: &Film, settings: &RenderSettings) -> FlipMap {
    let (w, h) = (reference.width, reference.height);
    let to_flip = |f: &Film| nv_flip::FlipImageRgb8::with_data(w, h, &f.to_rgb8(settings.tonemap, settings.gamma));
    let map = nv_flip::flip(to_flip(reference), to_flip(test), nv_flip::DEFAULT_PIXELS_PER_DEGREE);
    FlipMap { width: w, height: h, values: map.to_vec() }
}

#[cfg(test)]
mod tests {
    use super::*;
    use whitted::compare::shifted_by_one_pixel;
    use whitted::scene::{Gamma, RayOffset, SamplerKind, Tonemap};

    fn settings(tonemap: Tonemap) -> RenderSettings {
        RenderSettings {
            width: 0,
            height: 0,
            samples: 1,
            sampler: SamplerKind::Regular,
            max_depth: 1,
            depth_auto: false,
            bailout: 0.0,
            background: glam::DVec3::ZERO,
            tonemap,
            gamma: Gamma::Power(1.0),
            ray_offset: RayOffset::ErrorBound,
            precision: whitted::scene::Precision::F32,
        }
    }

    fn film(w: u32, h: u32, f: impl Fn(u32, u32) -> [f32; 3]) -> Film {
        Film { width: w, height: h, pixels: (0..w * h).map(|i| f(i % w, i / w)).collect() }
    }

    /// Two 2x1 films, differences chosen exactly representable: (0.5, 0, 0) in the first pixel
    /// and (0.25, 0.25, 0) in the second, so the sum of squares is 0.25 + 0.0625 + 0.0625 =
    /// 0.375 over 6 channels, RMSE sqrt(0.0625) = 0.25, max 0.5.
    /// Relative MSE by its formula: a 10% error in a pixel of 1 and the same relative error in
    /// a pixel of 0.1 count alike but for the 1e-2 term, which weighs the dim pixel down; a
    /// black reference pixel is measured against 1e-2 alone. Control: the films swapped give
    /// another value (the measure is relative to the reference).
    #[test]
    fn relative_mse_is_the_squared_error_over_the_reference_squared() {
        let film = |v: [f32; 3]| Film { width: 1, height: 1, pixels: vec![v] };
        let (r, t) = (film([1.0, 0.1, 0.0]), film([1.1, 0.11, 0.1]));
        let (a, b, c) = (0.01f64 / 1.01, 0.0001 / 0.02, 0.01 / 0.01);
        let expected = (a + b + c) / 3.0;
        assert!((rel_mse(&r, &t) - expected).abs() < 1e-6 * expected, "{} vs {expected}", rel_mse(&r, &t));
        assert!((rel_mse(&t, &r) - expected).abs() > 1e-3);
    }

    #[test]
    fn rmse_and_max_match_hand_computed_values() {
        let reference = film(2, 1, |_, _| [0.25, 0.5, 0.75]);
        let test = Film { pixels: vec![[0.75, 0.5, 0.75], [0.5, 0.75, 0.75]], ..reference.clone() };
        let e = image_error(&reference, &test, &settings(Tonemap::Clamp)).unwrap();
        assert_eq!(e.rmse, 0.25);
        assert_eq!(e.max_abs, 0.5);
        assert_eq!(e.frac_over_1_255, 1.0);

        let same = image_error(&reference, &reference, &settings(Tonemap::Clamp)).unwrap();
        assert_eq!(same, ImageError { rmse: 0.0, max_abs: 0.0, flip_mean: 0.0, frac_over_1_255: 0.0, rel_mse: 0.0 });
    }

    #[test]
    fn a_nan_is_an_infinite_error_not_a_skipped_pixel() {
        let reference = film(2, 2, |_, _| [0.5; 3]);
        let mut test = reference.clone();
        test.pixels[3] = [f32::NAN, 0.5, 0.5];
        let e = image_error(&reference, &test, &settings(Tonemap::Clamp)).unwrap();
        assert_eq!((e.rmse, e.max_abs), (f64::INFINITY, f64::INFINITY));
        assert_eq!(e.frac_over_1_255, 0.25);
    }

    #[test]
    fn flip_of_an_image_with_itself_is_zero_and_of_a_shifted_one_is_not() {
        let reference = film(32, 32, |x, y| {
            let checker = if (x / 4 + y / 4) % 2 == 0 { 0.9 } else { 0.1 };
            [checker, x as f32 / 32.0, y as f32 / 32.0]
        });
        let s = settings(Tonemap::Clamp);
        let (same, map) = image_error_with_map(&reference, &reference, &s).unwrap();
        assert_eq!(same.flip_mean, 0.0);
        assert!(map.values.iter().all(|&v| v == 0.0));

        let (shifted, map) = image_error_with_map(&reference, &shifted_by_one_pixel(&reference), &s).unwrap();
        assert!(shifted.flip_mean > 0.05, "{shifted:?}");
        assert_eq!(map.values.len(), 32 * 32);
        let picture = map.to_rgb_image();
        assert_eq!(picture.dimensions(), (32, 32));
        let first = picture.get_pixel(0, 0);
        assert!(picture.pixels().any(|p| p != first), "the error map is one colour");
    }

    /// The 1/255 criterion after tone mapping: with `max_to_one`, a pixel at (4, 2, 1) and one
    /// at (8, 4, 2) display alike (both (1, 0.5, 0.25)) although their radiance differs by 4,
    /// while 2/255 off in a dark pixel counts and 0.5/255 does not. Of the five pixels, two are
    /// over: 0.4.
    #[test]
    fn the_one_step_fraction_is_judged_after_tone_mapping() {
        let reference =
            Film { width: 5, height: 1, pixels: vec![[4.0, 2.0, 1.0], [0.2; 3], [0.2; 3], [0.2; 3], [0.0; 3]] };
        let d = 1.0 / 255.0;
        let test = Film {
            pixels: vec![
                [8.0, 4.0, 2.0],
                [0.2 + 2.0 * d, 0.2, 0.2],
                [0.2, 0.2 - 0.5 * d, 0.2],
                [0.2; 3],
                [0.0, 0.0, 0.1],
            ],
            ..reference.clone()
        };
        let e = image_error(&reference, &test, &settings(Tonemap::MaxToOne)).unwrap();
        assert_eq!(e.frac_over_1_255, 0.4);
        assert_eq!(e.max_abs, 4.0);
        // Clamping shows both of those as white, so the same two pixels are over.
        let e = image_error(&reference, &test, &settings(Tonemap::Clamp)).unwrap();
        assert_eq!(e.frac_over_1_255, 0.4);
    }

    #[test]
    fn bad_sizes_are_errors_not_panics() {
        let s = settings(Tonemap::Clamp);
        let a = film(4, 4, |_, _| [0.5; 3]);
        let b = film(4, 3, |_, _| [0.5; 3]);
        assert_eq!(image_error(&a, &b, &s), Err(MetricsError::SizeMismatch { reference: (4, 4), test: (4, 3) }));
        let short = Film { pixels: vec![[0.0; 3]; 15], ..a.clone() };
        assert!(matches!(image_error(&a, &short, &s), Err(MetricsError::Malformed { which: "test", .. })));
        let empty = film(0, 7, |_, _| [0.0; 3]);
        assert_eq!(image_error(&empty, &empty, &s), Err(MetricsError::Empty { width: 0, height: 7 }));
    }
}
