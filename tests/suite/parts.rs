//! Parts of a frame (`render --crop`, `--tile`) and `merge`: on both back ends, parts streamed to
//! PNG and EXR and merged give the whole-frame image bit for bit; merging refuses parts that do
//! not cover the frame exactly once. The GPU renders in tiles of 8 pixels here, so a part's
//! window starts inside tiles, bands and workgroups alike.

use crate::common;

use std::path::{Path, PathBuf};

use whitted::output::merge::{MergeError, merge};
use whitted::output::{ImageWriter, Window};
use whitted::scene::Scene;
use whitted::{Backend, Request};

fn dir(test: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("parts").join(test);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Hall of mirrors at 72x40 with 4 samples: reflections, shadows, jittered samples, a size no
/// tile divides.
fn scene() -> Scene {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes/hall_of_mirrors.toml");
    let mut s = whitted::load_file(&path).unwrap();
    (s.render.width, s.render.height, s.render.samples) = (72, 40, 4);
    s
}

/// Renders `window` of `scene` on `on` (the CPU reference, or the GPU with small tiles)
/// straight into the image file at `path`, as `whitted render --crop` and `--tile` do.
fn render(on: &Backend, scene: &Scene, window: Window, path: &Path) {
    let mut writer = ImageWriter::create(path, window, &scene.render).unwrap();
    on.render_into(&Request::new(scene).window(window), &mut writer).unwrap();
    writer.finish().unwrap();
}

/// The decoded pixels, bit for bit: 8-bit RGB for PNG, the f32 bits for EXR.
fn pixels(path: &Path) -> (u32, u32, Vec<u32>) {
    let img = image::open(path).unwrap();
    let (w, h) = (img.width(), img.height());
    let bits = match path.extension().unwrap().to_str().unwrap() {
        "png" => img.to_rgb8().into_raw().into_iter().map(u32::from).collect(),
        _ => img.to_rgb32f().into_raw().into_iter().map(f32::to_bits).collect(),
    };
    (w, h, bits)
}

fn backends() -> Vec<(&'static str, Backend<'static>)> {
    let mut v = vec![("cpu", Backend::Cpu)];
    if common::gpu().is_some() {
        let small_tiles = common::gpu_with(|t| t.samples_per_tile = 64 * 4).unwrap();
        v.push(("gpu", Backend::Gpu(Box::leak(Box::new(small_tiles)))));
    }
    v
}

/// Three bands of a job array, and three crops that tile the frame unevenly: each set merges to
/// the whole-frame render bit for bit, in PNG and in EXR. Negative control: one part rendered at
/// depth 0 makes the merge differ.
#[test]
fn merged_parts_are_the_whole_frame_bit_for_bit() {
    let s = scene();
    let (w, h) = (s.render.width, s.render.height);
    let crops = [(0, 0, 29, 17), (29, 0, 72, 17), (0, 17, 72, 40)];
    for (name, on) in backends() {
        for ext in ["png", "exr"] {
            let d = dir(&format!("{name}-{ext}"));
            let whole = d.join(format!("whole.{ext}"));
            render(&on, &s, Window::full(w, h), &whole);
            let expected = pixels(&whole);
            assert_eq!((expected.0, expected.1), (w, h));

            let bands: Vec<PathBuf> = (1..=3)
                .map(|i| {
                    let p = d.join(format!("band-{i}.{ext}"));
                    render(&on, &s, Window::band(i, 3, w, h).unwrap(), &p);
                    p
                })
                .collect();
            let cropped: Vec<PathBuf> = crops
                .iter()
                .enumerate()
                .map(|(i, &(x0, y0, x1, y1))| {
                    let p = d.join(format!("crop-{i}.{ext}"));
                    render(&on, &s, Window::crop(x0, y0, x1, y1, w, h).unwrap(), &p);
                    p
                })
                .collect();
            // A part holds only its window (the image crate shows an EXR's display window, so
            // the data window is read from the header).
            let size = match ext {
                "png" => image::image_dimensions(&cropped[1]).unwrap(),
                _ => {
                    let meta = exr::meta::MetaData::read_from_file(&cropped[1], false).unwrap();
                    let (layer, display) = (&meta.headers[0], meta.headers[0].shared_attributes.display_window);
                    assert_eq!(layer.own_attributes.layer_position.x(), 29);
                    assert_eq!((display.size.x(), display.size.y()), (72, 40));
                    (layer.layer_size.x() as u32, layer.layer_size.y() as u32)
                }
            };
            assert_eq!(size, (43, 17), "{name} {ext}");

            for (set, parts) in [("bands", &bands), ("crops", &cropped)] {
                let merged = d.join(format!("merged-{set}.{ext}"));
                let m = merge(parts, &merged).unwrap();
                assert_eq!((m.width, m.height, m.parts), (w, h, 3));
                assert!(pixels(&merged) == expected, "{name} {ext} {set}: the merge differs from the whole frame");
            }

            // Negative control: the middle band from a depth-0 render.
            let mut flat = s.clone();
            flat.render.max_depth = 0;
            let wrong = d.join(format!("band-2-depth0.{ext}"));
            render(&on, &flat, Window::band(2, 3, w, h).unwrap(), &wrong);
            let merged = d.join(format!("merged-wrong.{ext}"));
            merge(&[bands[0].clone(), wrong, bands[2].clone()], &merged).unwrap();
            assert!(pixels(&merged) != expected, "{name} {ext}: a wrong part went unnoticed");
        }
    }
}

/// Parts that leave a gap, overlap, belong to another frame or another format are refused with
/// the file and the reason, and no output is written.
#[test]
fn merge_refuses_parts_that_do_not_cover_the_frame_once() {
    let s = scene();
    let (w, h) = (s.render.width, s.render.height);
    let d = dir("refused");
    let part = |name: &str, window: Window, scene: &Scene| {
        let p = d.join(name);
        render(&Backend::Cpu, scene, window, &p);
        p
    };
    let b1 = part("b1.png", Window::band(1, 2, w, h).unwrap(), &s);
    let b2 = part("b2.png", Window::band(2, 2, w, h).unwrap(), &s);
    let out = d.join("out.png");
    merge(&[b1.clone(), b2.clone()], &out).unwrap();
    std::fs::remove_file(&out).unwrap();

    let refused = |parts: &[PathBuf], out: &Path| {
        let e = merge(parts, out).unwrap_err();
        assert!(!out.exists(), "{e}: an output was written");
        e
    };
    match refused(std::slice::from_ref(&b1), &out) {
        MergeError::Gap { x: 0, y: 20, covered: 1440, total: 2880, .. } => {}
        e => panic!("expected a gap at row 20, got {e}"),
    }
    let overlapping = part("o.png", Window::crop(10, 15, 20, 25, w, h).unwrap(), &s);
    let e = refused(&[b1.clone(), b2.clone(), overlapping.clone()], &out);
    assert!(matches!(e, MergeError::Overlap { .. }), "{e}");
    assert!(e.to_string().contains("o.png") && e.to_string().contains("10,15,20,25 of 72x40"), "{e}");

    let mut wider = s.clone();
    wider.render.width = 80;
    let other = part("other.png", Window::band(2, 2, 80, h).unwrap(), &wider);
    let e = refused(&[b1.clone(), other], &out);
    assert!(e.to_string().contains("other.png") && e.to_string().contains("80x40 frame"), "{e}");

    let exr = part("b2.exr", Window::band(2, 2, w, h).unwrap(), &s);
    let e = refused(&[b1.clone(), exr], &out);
    assert!(e.to_string().contains("b2.exr") && e.to_string().contains("not a PNG part"), "{e}");

    std::fs::write(d.join("junk.png"), b"not a png").unwrap();
    let e = refused(&[b1.clone(), d.join("junk.png")], &out);
    assert!(e.to_string().contains("junk.png: not a PNG"), "{e}");

    // Headers that pass and pixels that do not decode (cut short): found while the merged
    // image is being written, which is then removed. In both formats.
    for ext in ["png", "exr"] {
        let (first, second) = (d.join(format!("c1.{ext}")), d.join(format!("c2.{ext}")));
        render(&Backend::Cpu, &s, Window::band(1, 2, w, h).unwrap(), &first);
        render(&Backend::Cpu, &s, Window::band(2, 2, w, h).unwrap(), &second);
        let bytes = std::fs::read(&second).unwrap();
        std::fs::write(&second, &bytes[..bytes.len() * 2 / 3]).unwrap();
        let out = d.join(format!("cut.{ext}"));
        let e = refused(&[first, second], &out);
        assert!(matches!(e, MergeError::Part { .. }) && e.to_string().contains(&format!("c2.{ext}: ")), "{e}");
        let names: Vec<String> =
            std::fs::read_dir(&d).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
        assert!(!names.iter().any(|n| n.ends_with(".tmp")), "{names:?}");
    }
}

/// A film held whole that cannot be allocated is an error with the bytes it needs, not an abort.
#[test]
fn a_film_too_large_to_hold_says_how_much_it_needs() {
    let side = 1 << 30;
    let huge = Window::full(side, side);
    let e = whitted::film::FilmSink::new(&huge).err().expect("no allocator holds 2^60 pixels");
    let text = e.to_string();
    assert!(text.contains("1073741824x1073741824 film needs 12884901888.0 GiB"), "{text}");
    // Negative control: a film that fits is reserved.
    assert!(whitted::film::FilmSink::new(&Window::full(64, 64)).is_ok());
}
