//! The subcommands besides render: info (and --explain), accuracy, diff, parity, merge.

use std::path::PathBuf;

use super::{out_dir, scene, whitted};

#[test]
fn info_lists_counts_and_effects() {
    let out = whitted().args(["info", scene("reflective_shapes.toml").to_str().unwrap()]).output().unwrap();
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("objects:"), "{text}");
    assert!(text.contains("shadows") && text.contains("reflection"), "{text}");
}

/// `--explain --json` carries every effect with its reason, and on the GPU the kernel variant
/// that ran; `--kernel general` runs the general kernel (no HAS_* constants) and writes the same
/// image, byte for byte, as the specialised one.
#[test]
fn explain_names_every_effect_and_the_kernel_variant() {
    let dir = out_dir("explain");
    let run = |backend: &str, kernel: &str, out: &str| {
        let file = dir.join(out);
        let o = whitted()
            .args(["render", scene("hall_of_mirrors.toml").to_str().unwrap(), "-o", file.to_str().unwrap()])
            .args(["--backend", backend, "--kernel", kernel, "--width", "24", "--height", "16", "--samples", "1"])
            .args(["--explain", "--json"])
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert!(String::from_utf8_lossy(&o.stderr).contains("effects the kernel simulates:"));
        let stats: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        (stats, std::fs::read(&file).unwrap())
    };
    let (cpu, _) = run("cpu", "specialised", "cpu.exr");
    let effects = cpu["features"]["effects"].as_array().unwrap();
    let on: Vec<&str> = effects.iter().filter(|e| e["on"] == true).map(|e| e["name"].as_str().unwrap()).collect();
    assert_eq!(on, ["spheres", "planes", "triangles", "point-lights", "shadows", "specular", "reflection"]);
    let shadows = effects.iter().find(|e| e["name"] == "shadows").unwrap();
    assert_eq!(shadows["reason"], "lights 0, 1, 2 and 3 cast shadows and 15 objects cast them");
    assert!(cpu["features"]["kernel"].is_null(), "the CPU reference runs no kernel");
    assert_eq!(cpu["precision"], "f64", "the CPU reference is f64 throughout");

    // The GPU half, where there is an adapter (see tests/common: without one this test fails
    // unless WHITTED_SKIP_GPU=1).
    if super::no_gpu("the GPU half") {
        return;
    }
    let (special, special_exr) = run("gpu", "specialised", "special.exr");
    let (general, general_exr) = run("gpu", "general", "general.exr");
    let kernel = &special["features"]["kernel"];
    assert_eq!(kernel["kernel"], "specialised");
    assert_eq!((kernel["precision"].as_str(), special["precision"].as_str()), (Some("f32"), Some("f32")));
    assert_eq!(kernel["cached"], false, "a fresh process builds its pipeline");
    assert_eq!(kernel["triangles"]["path"], "registers", "{kernel}");
    let names = |k: &serde_json::Value| -> Vec<String> {
        k["constants"].as_array().unwrap().iter().map(|c| c[0].as_str().unwrap().to_string()).collect()
    };
    assert!(names(kernel).contains(&"HAS_SHADOWS".to_string()));
    assert_eq!(general["features"]["kernel"]["kernel"], "general");
    assert!(!names(&general["features"]["kernel"]).iter().any(|n| n.starts_with("HAS_")));
    assert_eq!(general["features"]["kernel"]["triangles"]["path"], "bvh");
    assert!(special_exr == general_exr, "the general and specialised kernels wrote different images");
    assert_eq!(special["rays"], general["rays"]);
}

/// `whitted diff` on renders of a scene: an image against itself is within the bounds (exit 0);
/// against the same scene at depth 0 it is beyond them (exit 1) and the difference image is
/// written; an EXR against a PNG cannot be compared (exit 2, saying why).
#[test]
fn diff_passes_equal_images_fails_different_ones_and_refuses_mixed_kinds() {
    let dir = out_dir("diff");
    let render = |name: &str, depth: &str| {
        let out = dir.join(name);
        let status = whitted()
            .args(["render", scene("hall_of_mirrors.toml").to_str().unwrap(), "-o", out.to_str().unwrap()])
            .args(["--backend", "cpu", "--width", "24", "--height", "24", "--max-depth", depth])
            .status()
            .unwrap();
        assert!(status.success());
        out
    };
    let (deep, shallow, png) = (render("deep.exr", "4"), render("shallow.exr", "0"), render("deep.png", "4"));
    let diff = |a: &PathBuf, b: &PathBuf, extra: &[&str]| {
        whitted().args(["diff", a.to_str().unwrap(), b.to_str().unwrap()]).args(extra).output().unwrap()
    };
    let same = diff(&deep, &deep, &["--flip", "--json"]);
    assert_eq!(same.status.code(), Some(0), "{}", String::from_utf8_lossy(&same.stderr));
    let stats: serde_json::Value = serde_json::from_slice(&same.stdout).unwrap();
    assert_eq!((stats["pass"].as_bool(), stats["flip_mean"].as_f64()), (Some(true), Some(0.0)));
    let map = dir.join("diff.png");
    let other = diff(&deep, &shallow, &["-o", map.to_str().unwrap()]);
    assert_eq!(other.status.code(), Some(1), "{}", String::from_utf8_lossy(&other.stdout));
    assert!(String::from_utf8_lossy(&other.stdout).starts_with("BEYOND"));
    assert!(image::open(&map).unwrap().to_rgb8().pixels().any(|p| p.0 != [0, 0, 0]));
    let mixed = diff(&deep, &png, &[]);
    assert_eq!(mixed.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&mixed.stderr).contains("compare EXR with EXR or PNG with PNG"));
}

/// `whitted parity` passes a shipped scene on this adapter (exit 0), and fails it (exit 1, a
/// FAIL line) when the mask may cover no pixel at all, which four orbs' silhouettes need.
#[test]
fn parity_passes_a_book_scene_and_fails_it_under_an_impossible_mask() {
    if super::no_gpu("the whole test (parity needs an adapter)") {
        return;
    }
    let dir = out_dir("parity");
    let run = |extra: &[&str]| {
        whitted()
            .args(["parity", scene("four_orbs.toml").to_str().unwrap(), "--height", "32"])
            .args(["--out", dir.to_str().unwrap()])
            .args(extra)
            .output()
            .unwrap()
    };
    let ok = run(&[]);
    assert_eq!(
        ok.status.code(),
        Some(0),
        "{}{}",
        String::from_utf8_lossy(&ok.stdout),
        String::from_utf8_lossy(&ok.stderr)
    );
    assert!(String::from_utf8_lossy(&ok.stdout).contains("pass four_orbs"));
    // Every adapter wgpu finds (here lavapipe through Vulkan, and through GL where the GL
    // backend finds it): each that opens passes. One this machine cannot open says so in a
    // `FAIL adapter:` line, which is the machine's, not the kernel's, and makes the exit status 1.
    let every = run(&["--all-adapters"]);
    let text = String::from_utf8_lossy(&every.stdout);
    assert!(text.matches("pass four_orbs").count() >= 1, "{text}");
    let fails: Vec<&str> = text.lines().filter(|l| l.starts_with("FAIL")).collect();
    assert!(fails.iter().all(|l| l.starts_with("FAIL adapter:")), "{text}");
    assert_eq!(every.status.code(), Some(if fails.is_empty() { 0 } else { 1 }), "{text}");
    // A failing scene writes its expected, actual and diff images, whichever check failed.
    let strict = run(&["--max-masked", "0"]);
    assert_eq!(strict.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&strict.stdout).contains("FAIL four_orbs"));
    let written = std::fs::read_dir(&dir).unwrap().count();
    assert!(written >= 3, "{written} images written for the failing scene");

    // A scene at depth 0 without shadows passes: the count check's negative control ("counts
    // of depth 0 without shadows") is the scene itself there, so it is skipped and said so.
    // four_orbs casts no shadows; the control still runs at its own depth 12 (above).
    let text = std::fs::read_to_string(scene("four_orbs.toml")).unwrap();
    assert!(text.contains("max_depth = 12") && !text.contains("shadows = true"), "four_orbs.toml changed");
    let flat = dir.join("four_orbs_flat.toml");
    std::fs::write(&flat, text.replace("max_depth = 12", "max_depth = 0")).unwrap();
    let out = whitted()
        .args(["parity", flat.to_str().unwrap(), "--height", "32", "--out", dir.to_str().unwrap()])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{stdout}{}", String::from_utf8_lossy(&out.stderr));
    assert!(stdout.contains("skipped: counts of depth 0 without shadows"), "{stdout}");
    assert!(!String::from_utf8_lossy(&ok.stdout).contains("skipped"), "at depth 12 every control runs");
}

/// `info` describes several scenes in one run, each with its load time and BVH.
#[test]
fn info_takes_several_scenes() {
    let out = whitted()
        .args(["info", scene("four_orbs.toml").to_str().unwrap(), scene("sierpinski.toml").to_str().unwrap()])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(text.lines().filter(|l| l.starts_with("scene:")).count(), 2, "{text}");
    assert!(text.contains("loaded in:") && text.contains("nodes over 1024 triangles"), "{text}");
}

/// `info` on SPD rings-1: its 30 cylinders are exact quadrics, in the BVH with its 30 spheres,
/// and its floor's two triangles are tested one by one beside the tree, so the BVH line names no
/// triangles (`info_takes_several_scenes` sees Sierpinski's line name its own).
#[test]
fn info_names_what_the_tree_holds() {
    let rings = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/spd/rings-1.nff");
    let out = whitted().args(["info", rings.to_str().unwrap()]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("(30 spheres, 0 planes, 30 quadrics, 2 triangles)"), "{text}");
    let bvh = text.lines().find(|l| l.starts_with("BVH:")).unwrap_or_default();
    assert!(bvh.contains("nodes over 30 spheres and 30 quadrics,") && !bvh.contains("triangles"), "{bvh}");
}

/// A job array on the command line: `--tile I/N` parts merged by `whitted merge` are the
/// whole-frame render's pixels (tests/suite/parts.rs checks both back ends and both formats through
/// the library), and bad `--tile` and `--crop` values are one clear error each.
#[test]
fn tiles_rendered_apart_merge_into_the_whole_frame() {
    let dir = out_dir("tiles");
    let render = |extra: &[&str], out: &std::path::Path| {
        whitted()
            .args(["render", scene("reflective_shapes.toml").to_str().unwrap(), "-o", out.to_str().unwrap()])
            .args(["--backend", "cpu", "--width", "48", "--height", "32", "--quiet"])
            .args(extra)
            .output()
            .unwrap()
    };
    let whole = dir.join("whole.png");
    assert!(render(&[], &whole).status.success());
    let mut parts = Vec::new();
    for i in 1..=4 {
        let part = dir.join(format!("part-{i}.png"));
        let out = render(&["--tile", &format!("{i}/4"), "--json"], &part);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let stats: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(stats["window"]["y0"], (i - 1) * 8, "{stats}");
        assert_eq!(stats["rays"]["eye"], 48 * 8, "{stats}");
        parts.push(part);
    }
    let merged = dir.join("merged.png");
    let out = whitted().arg("merge").args(&parts).arg("-o").arg(&merged).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let pixels = |p: &std::path::Path| image::open(p).unwrap().to_rgb8().into_raw();
    assert!(pixels(&merged) == pixels(&whole), "the merged tiles differ from the whole frame");
    // Negative control: three of four tiles are refused, naming the first pixel missing.
    let out = whitted().arg("merge").args(&parts[..3]).arg("-o").arg(&merged).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert_eq!(
        err,
        "error: the parts leave pixel (0, 24) of the 48x32 frame uncovered (1152 of 1536 pixels covered)\n"
    );

    for (args, status, message) in [
        (&["--tile", "0/4"][..], 2, "must be I/N, the I-th of N bands with I from 1 to N"),
        (&["--tile", "5/4"][..], 2, "must be I/N"),
        (&["--crop", "1,2,3"][..], 2, "must be four pixel coordinates X0,Y0,X1,Y1"),
        (&["--crop", "0,0,64,8"][..], 1, "error: --crop 0,0,64,8 reaches past the 48x32 frame\n"),
        (&["--crop", "8,8,8,9"][..], 1, "error: --crop 8,8,8,9 is empty"),
        (&["--tile", "1/40"][..], 1, "error: --tile 1/40: the frame has only 32 rows to share among 40 bands\n"),
        (&["--tile", "1/2", "--crop", "0,0,1,1"][..], 2, "cannot be used with"),
    ] {
        let out = render(args, &dir.join("bad.png"));
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(status), "{args:?}: {err}");
        assert!(err.contains(message), "{args:?}: {err}");
        assert!(!dir.join("bad.png").exists());
    }
}
