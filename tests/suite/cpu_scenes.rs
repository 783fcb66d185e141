//! Every scene in `scenes/` renders with the CPU reference at 64x64: every pixel finite, the
//! image not constant, one eye ray per pixel and no non-finite sample.

use std::path::{Path, PathBuf};

use whitted::film::Film;
use whitted::scene::{load_file, load_str};

fn scene_files() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    whitted::scene::scene_files(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
}

/// The largest difference between two pixels in any one channel (max - min over the image).
fn spread(film: &Film) -> f32 {
    (0..3)
        .map(|c| {
            let (lo, hi) =
                film.pixels.iter().fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), p| (lo.min(p[c]), hi.max(p[c])));
            hi - lo
        })
        .fold(0.0, f32::max)
}

#[test]
fn every_scene_renders_finite_and_not_constant_at_64x64() {
    let files = scene_files();
    assert!(files.len() >= 7, "expected at least 7 scenes in scenes/, found {}", files.len());
    let mut failures = Vec::new();
    for path in &files {
        let name = path.file_name().unwrap().to_string_lossy();
        let mut scene = load_file(path).unwrap_or_else(|e| panic!("{e}"));
        scene.resize(64, 64);
        scene.render.samples = 1;
        let (film, counts) = whitted::cpu::render(&scene);
        assert_eq!((film.width, film.height, film.pixels.len()), (64, 64, 64 * 64), "{name}");
        if counts.eye != 64 * 64 {
            failures.push(format!("{name}: {} eye rays, expected {}", counts.eye, 64 * 64));
        }
        if counts.nonfinite != 0 {
            failures.push(format!("{name}: {} non-finite samples", counts.nonfinite));
        }
        if let Some(i) = film.pixels.iter().position(|p| !p.iter().all(|c| c.is_finite())) {
            failures.push(format!("{name}: pixel ({}, {}) is {:?}", i % 64, i / 64, film.pixels[i]));
        }
        let s = spread(&film);
        if s.is_nan() || s <= 1e-3 {
            failures.push(format!("{name}: the image is constant (largest channel spread {s})"));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Negative control for the "not constant" check: a scene with nothing in it renders as its
/// background everywhere and must fail it.
#[test]
fn an_empty_scene_is_constant() {
    let text = "[render]\nwidth = 64\nheight = 64\nbackground = [0.2, 0.3, 0.4]\n\
                [camera]\neye = [0.0, 0.0, 5.0]\nlook_at = [0.0, 0.0, 0.0]\nfov = 40.0\n";
    let scene = load_str(text, Path::new("empty.toml")).unwrap();
    let (film, counts) = whitted::cpu::render(&scene);
    assert_eq!(counts.eye, 64 * 64);
    assert!(spread(&film) <= 1e-3, "spread {}", spread(&film));
}
