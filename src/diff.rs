//! `whitted diff`: two images compared by the same comparator the parity tests use
//! (`compare::compare` under `compare::Criteria`), for users keeping golden images.
//!
//! EXR files hold linear radiance, compared as such, with the display bound judged after the
//! tone mapping the caller names (the book's `max_to_one` unless told). PNG files already hold
//! display values: they are compared as values in 0..1 with no further mapping, so the display
//! bound is a bound on the stored 8-bit steps. Comparing an EXR with a PNG would compare
//! radiance with its encoding, so it is refused.

use std::path::{Path, PathBuf};

use crate::compare::{Comparison, Criteria, compare};
use crate::film::Film;
use crate::scene::{Gamma, RayOffset, RenderSettings, SamplerKind, Tonemap};

/// What an image file holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Encoding {
    /// EXR: linear f32 radiance.
    Linear,
    /// PNG: 8-bit display values, read as v / 255.
    Display,
}

/// Why two images cannot be compared.
#[derive(Debug, thiserror::Error)]
pub enum DiffError {
    /// The file is neither `.exr` nor `.png` (by extension, any case).
    #[error("{}: unsupported image format (use .exr for linear radiance or .png for display values)", .0.display())]
    Format(PathBuf),
    /// The file could not be opened or decoded.
    #[error("{}: cannot read the image: {source}", path.display())]
    Read {
        /// The image that failed.
        path: PathBuf,
        /// The decoder's error.
        #[source]
        source: image::ImageError,
    },
    /// One image is EXR and the other PNG: linear radiance against its display encoding.
    #[error("{} is {} and {} is {}: compare EXR with EXR or PNG with PNG", a.display(), kind(*ka), b.display(), kind(*kb))]
    Mixed {
        /// The first image.
        a: PathBuf,
        /// What the first image holds.
        ka: Encoding,
        /// The second image.
        b: PathBuf,
        /// What the second image holds.
        kb: Encoding,
    },
    /// The images differ in size.
    #[error("{} is {}x{} pixels and {} is {}x{}", a.display(), sa.0, sa.1, b.display(), sb.0, sb.1)]
    Size {
        /// The first image.
        a: PathBuf,
        /// Its (width, height) in pixels.
        sa: (u32, u32),
        /// The second image.
        b: PathBuf,
        /// Its (width, height) in pixels.
        sb: (u32, u32),
    },
}

fn kind(e: Encoding) -> &'static str {
    match e {
        Encoding::Linear => "linear (EXR)",
        Encoding::Display => "display values (PNG)",
    }
}

/// Reads an EXR or PNG as a film, and says which it was.
pub fn read_image(path: &Path) -> Result<(Film, Encoding), DiffError> {
    let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    let encoding = match ext.as_deref() {
        Some("exr") => Encoding::Linear,
        Some("png") => Encoding::Display,
        _ => return Err(DiffError::Format(path.into())),
    };
    let img = image::open(path).map_err(|source| DiffError::Read { path: path.into(), source })?;
    let (width, height) = (img.width(), img.height());
    let pixels = match encoding {
        Encoding::Linear => img.to_rgb32f().pixels().map(|p| p.0).collect(),
        Encoding::Display => img.to_rgb8().pixels().map(|p| p.0.map(|v| v as f32 / 255.0)).collect(),
    };
    Ok((Film { width, height, pixels }, encoding))
}

/// Render settings that say how to display the films of `encoding`: `tonemap` and the book's
/// gamma 1 for linear ones, and no mapping at all for display values (their FLIP then sees the
/// stored bytes). The comparator's display bound is taken after tone mapping and before gamma
/// (`compare::Tolerance`), so for it only the tone mapping matters.
pub fn display_settings(encoding: Encoding, tonemap: Tonemap, width: u32, height: u32) -> RenderSettings {
    RenderSettings {
        width,
        height,
        samples: 1,
        sampler: SamplerKind::MultiJittered,
        max_depth: 0,
        depth_auto: false,
        bailout: 0.0,
        background: glam::DVec3::ZERO,
        tonemap: if encoding == Encoding::Display { Tonemap::Clamp } else { tonemap },
        gamma: Gamma::Power(1.0),
        ray_offset: RayOffset::ErrorBound,
        precision: crate::scene::Precision::F32,
    }
}

/// The two images, read and checked to be comparable.
pub struct Pair {
    /// The expected image (the golden one).
    pub a: Film,
    /// The image judged against `a`.
    pub b: Film,
    /// What both files hold.
    pub encoding: Encoding,
}

/// Reads `a` (expected) and `b` (actual) and checks that they can be compared: the same
/// encoding (`DiffError::Mixed` otherwise) and the same size (`DiffError::Size`).
pub fn read_pair(a: &Path, b: &Path) -> Result<Pair, DiffError> {
    let (fa, ka) = read_image(a)?;
    let (fb, kb) = read_image(b)?;
    if ka != kb {
        return Err(DiffError::Mixed { a: a.into(), ka, b: b.into(), kb });
    }
    if (fa.width, fa.height) != (fb.width, fb.height) {
        return Err(DiffError::Size { a: a.into(), sa: (fa.width, fa.height), b: b.into(), sb: (fb.width, fb.height) });
    }
    Ok(Pair { a: fa, b: fb, encoding: ka })
}

/// `b` against `a` (the expected image) under `criteria`, `tonemap` for linear films.
pub fn diff(pair: &Pair, criteria: &Criteria, tonemap: Tonemap) -> Comparison {
    let s = display_settings(pair.encoding, tonemap, pair.a.width, pair.a.height);
    compare(&pair.a, &pair.b, None, s.tonemap, &criteria.tolerance)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_png_compares_in_stored_steps_and_an_exr_in_radiance() {
        let dir = std::env::temp_dir().join(format!("whitted-diff-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let film = |v: f32| Film { width: 4, height: 2, pixels: vec![[v, 0.5, 0.25]; 8] };
        let s = display_settings(Encoding::Linear, Tonemap::Clamp, 4, 2);
        let within = Criteria { tolerance: crate::compare::Tolerance::display(1.0 / 255.0), ..Default::default() };
        for ext in ["png", "exr"] {
            let (a, b, c) = (dir.join(format!("a.{ext}")), dir.join(format!("b.{ext}")), dir.join(format!("c.{ext}")));
            film(0.5).save(&a, &s).unwrap();
            film(0.5 + 0.5 / 255.0).save(&b, &s).unwrap(); // half a step: the same PNG value or within
            film(0.5 + 3.0 / 255.0).save(&c, &s).unwrap(); // three steps
            assert!(diff(&read_pair(&a, &b).unwrap(), &within, Tonemap::Clamp).all_within(), "{ext}");
            assert!(!diff(&read_pair(&a, &c).unwrap(), &within, Tonemap::Clamp).all_within(), "{ext}");
        }
        assert!(matches!(read_pair(&dir.join("a.png"), &dir.join("a.exr")), Err(DiffError::Mixed { .. })));
        let _ = std::fs::remove_dir_all(&dir);
    }
}
