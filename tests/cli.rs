//! The `whitted` binary end to end: what a user types and what they get back.

use std::path::PathBuf;
use std::process::Command;

fn whitted() -> Command {
    Command::new(env!("CARGO_BIN_EXE_whitted"))
}

fn scene(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes").join(name)
}

fn out_dir(test: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("cli").join(test);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn render_writes_a_png_of_the_requested_size_and_json_stats() {
    let dir = out_dir("render");
    let png = dir.join("four_orbs.png");
    let out = whitted()
        .args(["render", scene("four_orbs.toml").to_str().unwrap(), "-o", png.to_str().unwrap()])
        .args(["--backend", "cpu", "--width", "48", "--height", "32", "--samples", "2", "--json"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let img = image::open(&png).unwrap().to_rgb8();
    assert_eq!(img.dimensions(), (48, 32));
    assert!(img.pixels().any(|p| p.0 != [0, 0, 0]), "the orbs are visible");
    let stats: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for key in ["adapter", "backend", "width", "height", "samples", "max_depth", "gpu_ms", "wall_ms", "rays"] {
        assert!(stats.get(key).is_some(), "missing {key} in {stats}");
    }
    assert_eq!(stats["width"], 48);
    assert_eq!(stats["samples"], 2);
    assert_eq!(stats["rays"]["eye"], 48 * 32 * 2);
    assert_eq!(stats["rays"]["nonfinite"], 0);
    assert!(stats["gpu_ms"].is_null(), "the CPU reference has no GPU time");
    // No temporary file is left beside the output.
    let names: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(names.len(), 1, "{names:?}");
}

#[test]
fn exr_output_holds_linear_radiance() {
    let dir = out_dir("exr");
    let exr = dir.join("f.exr");
    let out = whitted()
        .args(["render", scene("fractal_reflections.toml").to_str().unwrap(), "-o", exr.to_str().unwrap()])
        .args(["--backend", "cpu", "--width", "16", "--height", "16"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let img = image::open(&exr).unwrap().to_rgb32f();
    assert_eq!(img.dimensions(), (16, 16));
    // The white background is radiance 1 exactly in the corners.
    assert_eq!(img.get_pixel(0, 0).0, [1.0, 1.0, 1.0]);
}

#[test]
fn a_bad_scene_fails_with_file_line_column_and_leaves_no_output() {
    let dir = out_dir("bad");
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, "[camera]\neye = [0, 0, 5]\nlook_at = [0, 0, 5]\nfov = 40\n").unwrap();
    let png = dir.join("never.png");
    let out = whitted().args(["render", bad.to_str().unwrap(), "-o", png.to_str().unwrap()]).output().unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("bad.toml:3:11: camera.look_at"), "{err}");
    assert!(!png.exists());
}

#[test]
fn an_unknown_output_format_is_refused_before_anything_is_written() {
    let dir = out_dir("format");
    let out_file = dir.join("image.jpg");
    let out = whitted()
        .args(["render", scene("four_orbs.toml").to_str().unwrap(), "-o", out_file.to_str().unwrap()])
        .args(["--backend", "cpu", "--width", "8", "--height", "8"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("unsupported output format"));
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0, "nothing written");
    let missing = dir.join("no/such/dir/x.png");
    let out = whitted()
        .args(["render", scene("four_orbs.toml").to_str().unwrap(), "-o", missing.to_str().unwrap()])
        .args(["--backend", "cpu"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("the directory does not exist"));
}

#[test]
fn info_lists_counts_and_effects() {
    let out = whitted().args(["info", scene("reflective_shapes.toml").to_str().unwrap()]).output().unwrap();
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("objects:"), "{text}");
    assert!(text.contains("shadows") && text.contains("reflection"), "{text}");
}
