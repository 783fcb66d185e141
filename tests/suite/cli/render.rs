//! `whitted render`: outputs, statistics, bad arguments, interruption and failed writes.

use std::path::PathBuf;

use super::{out_dir, scene, whitted};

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
    for key in ["adapter", "backend", "width", "height", "samples", "max_depth", "gpu_ms", "wall_ms", "timer", "rays"] {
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

/// A scene that is all background, mid-grey radiance 0.25 (an exact binary fraction), with the
/// sRGB curve and a gamma of 2.2 as its encodings: EXR output must hold 0.25 itself, while the
/// PNG holds the encoded value. A pixel of 1.0 would not tell: every gamma maps 1 to itself.
#[test]
fn exr_output_holds_linear_radiance() {
    let dir = out_dir("exr");
    for (gamma, png_value) in [("\"srgb\"", 137u8), ("2.2", 136)] {
        let toml = dir.join("grey.toml");
        std::fs::write(
            &toml,
            format!(
                "[render]\nwidth = 8\nheight = 8\nbackground = [0.25, 0.25, 0.25]\ngamma = {gamma}\n\
                 [camera]\neye = [0, 0, 5]\nlook_at = [0, 0, 0]\nfov = 40\n"
            ),
        )
        .unwrap();
        for ext in ["exr", "png"] {
            let file = dir.join(format!("grey.{ext}"));
            let out = whitted()
                .args(["render", toml.to_str().unwrap(), "-o", file.to_str().unwrap(), "--backend", "cpu"])
                .output()
                .unwrap();
            assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
            let img = image::open(&file).unwrap();
            if ext == "exr" {
                assert_eq!(img.to_rgb32f().get_pixel(3, 3).0, [0.25; 3], "gamma {gamma}");
            } else {
                // sRGB: 1.055 * 0.25^(1/2.4) - 0.055 = 0.5371 -> 137; 0.25^(1/2.2) = 0.5325 -> 136.
                assert_eq!(img.to_rgb8().get_pixel(3, 3).0, [png_value; 3], "gamma {gamma}");
            }
        }
    }
}

/// A sample count that leaves a cell of the sampling grid empty is refused on the command line
/// as in a scene file, naming the counts that fill it.
#[test]
fn samples_that_leave_the_grid_short_are_refused() {
    let dir = out_dir("samples");
    let png = dir.join("x.png");
    let out = whitted()
        .args(["render", scene("four_orbs.toml").to_str().unwrap(), "-o", png.to_str().unwrap()])
        .args(["--backend", "cpu", "--width", "8", "--height", "8", "--samples", "5"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--samples") && err.contains("use 4 or 6"), "{err}");
    assert!(!png.exists());
}

#[test]
fn a_bad_scene_fails_with_file_line_column_and_leaves_no_output() {
    let dir = out_dir("bad");
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, "[camera]\neye = [0, 0, 5]\nlook_at = [0, 0, 5]\nfov = 40\n").unwrap();
    let png = dir.join("never.png");
    // RUST_BACKTRACE set, as on many developers' machines: still one line, no backtrace.
    let out = whitted()
        .args(["render", bad.to_str().unwrap(), "-o", png.to_str().unwrap()])
        .env("RUST_BACKTRACE", "1")
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.starts_with("error: ") && err.contains("bad.toml:3:11: camera.look_at"), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "one line, no backtrace: {err}");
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
    let err = String::from_utf8_lossy(&out.stderr);
    let expected =
        format!("{}: cannot write image: {} does not exist\n", missing.display(), dir.join("no/such/dir").display());
    assert_eq!(err, format!("error: {expected}"));
    // Onto a directory: one line, the reason once.
    let onto = dir.join("a.png");
    std::fs::create_dir(&onto).unwrap();
    let out = whitted()
        .args(["render", scene("four_orbs.toml").to_str().unwrap(), "-o", onto.to_str().unwrap()])
        .args(["--backend", "cpu", "--width", "8", "--height", "8"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.lines().count() == 1 && err.matches("Is a directory").count() == 1, "{err}");
}

/// `--accel`: `bvh` reports the BVH path; `driver` reports the driver's structures and writes
/// the BVH path's image where the adapter has ray queries (our test decides every hit on both
/// paths), and is otherwise one error line naming `--accel`; `driver` with f64 geometry is always
/// that error (ray queries are f32), which is the negative control: the option is read.
#[test]
fn accel_picks_the_way_triangles_are_found() {
    if super::no_gpu("the whole test (--accel needs an adapter)") {
        return;
    }
    let dir = out_dir("accel");
    let run = |accel: &str, extra: &[&str], out: &str| {
        let file = dir.join(out);
        let o = whitted()
            .args(["render", scene("sierpinski.toml").to_str().unwrap(), "-o", file.to_str().unwrap()])
            .args(["--backend", "gpu", "--width", "32", "--height", "24", "--accel", accel, "--json", "--explain"])
            .args(extra)
            .output()
            .unwrap();
        (o, file)
    };
    let (bvh, bvh_file) = run("bvh", &[], "bvh.exr");
    assert!(bvh.status.success(), "{}", String::from_utf8_lossy(&bvh.stderr));
    let stats: serde_json::Value = serde_json::from_slice(&bvh.stdout).unwrap();
    assert_eq!(stats["features"]["kernel"]["accel"], "bvh");
    assert_eq!(stats["features"]["kernel"]["triangles"]["path"], "bvh");
    let (driver, driver_file) = run("driver", &[], "driver.exr");
    if whitted::gpu::GpuContext::new().is_ok_and(|c| c.ray_query) {
        assert!(driver.status.success(), "{}", String::from_utf8_lossy(&driver.stderr));
        let stats: serde_json::Value = serde_json::from_slice(&driver.stdout).unwrap();
        assert_eq!(stats["features"]["kernel"]["accel"], "driver");
        assert!(String::from_utf8_lossy(&driver.stderr).contains("the driver's acceleration structures"));
        assert!(std::fs::read(&driver_file).unwrap() == std::fs::read(&bvh_file).unwrap(), "the two paths differ");
    } else {
        assert_eq!(driver.status.code(), Some(1));
        assert!(String::from_utf8_lossy(&driver.stderr).contains("--accel bvh"));
        let why = "this adapter has no ray queries (the refusal was checked instead)";
        crate::common::skip(crate::common::Reason::NoRayQueries, "the driver path's image", why);
    }
    let (f64_driver, f64_file) = run("driver", &["--precision", "f64"], "f64.exr");
    assert_eq!(f64_driver.status.code(), Some(1), "{}", String::from_utf8_lossy(&f64_driver.stderr));
    let err = String::from_utf8_lossy(&f64_driver.stderr);
    assert!(err.contains("ray queries") && err.lines().filter(|l| l.starts_with("error")).count() == 1, "{err}");
    assert!(!f64_file.exists(), "a failed render left an output");
}

/// `--max-depth auto` on the bail-out's benchmark (facing kr = 0.9 mirrors): depth 1000 with the
/// 1/255 bail-out, which stops every path that misses the ball long before 1000 and says so in
/// `--json`; without it every such path reaches depth 1000.
#[test]
fn max_depth_auto_bails_out_and_reports_what_it_saved() {
    let dir = out_dir("auto");
    let bench = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("benches/scenes/parallel_mirrors.toml");
    let run = |extra: &[&str]| {
        let out = whitted()
            .args(["render", bench.to_str().unwrap(), "-o", dir.join("m.png").to_str().unwrap()])
            .args(["--backend", "cpu", "--width", "16", "--height", "16", "--json"])
            .args(extra)
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        serde_json::from_slice::<serde_json::Value>(&out.stdout).unwrap()
    };
    let auto = run(&["--max-depth", "auto"]);
    assert_eq!((auto["max_depth"].as_u64(), auto["depth_auto"].as_bool()), (Some(1000), Some(true)));
    assert_eq!(auto["bailout"].as_f64(), Some(1.0 / 255.0));
    let deepest = auto["deepest_bounce"].as_u64().unwrap();
    assert!(deepest > 10 && deepest < 100, "{auto}");
    assert!(auto["bounces_saved"].as_u64().unwrap() > 100 * 900, "{auto}");
    let exact = run(&["--bailout", "0"]);
    assert_eq!((exact["deepest_bounce"].as_u64(), exact["bounces_saved"].as_u64()), (Some(1000), Some(0)));
    assert!(exact["rays"]["reflected"].as_u64() > auto["rays"]["reflected"].as_u64().map(|r| r * 10));
}

#[test]
fn bad_depth_and_bailout_arguments_are_refused() {
    for (args, says) in [
        (&["--max-depth", "deep"][..], "must be an integer in 0..=1000 or \"auto\""),
        (&["--max-depth", "1001"], "0..=1000"),
        (&["--bailout", "-1"], "--bailout -1: must be a finite number >= 0"),
        (&["--max-depth", "auto", "--bailout", "0"], "would trace every path to depth 1000"),
    ] {
        let out = whitted()
            .args(["render", scene("four_orbs.toml").to_str().unwrap(), "-o", "/nonexistent/x.png"])
            .args(args)
            .output()
            .unwrap();
        assert!(!out.status.success(), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(says), "{args:?}: {err}");
    }
}

/// Output into a pipe that was closed (`whitted info SCENE | head -0`) ends the process
/// quietly, without a panic about a broken pipe.
#[test]
fn a_closed_pipe_ends_the_output_quietly() {
    use std::process::Stdio;
    let mut child = whitted()
        .args(["info", scene("hall_of_mirrors.toml").to_str().unwrap()])
        .env("RUST_BACKTRACE", "1")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take()); // the reader goes away before the first line is written
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked") && !err.contains("Broken pipe"), "{err}");
}

/// `--width` alone keeps the scene's aspect ratio (sierpinski.toml is 600x450), and so does
/// `--height` alone; both give exactly that size. Negative control: the old rule (the other side
/// from the file) would give 60x450 and 600x45.
#[test]
fn one_size_option_keeps_the_aspect_ratio() {
    let dir = out_dir("aspect");
    let png = dir.join("s.png");
    for (args, expected) in [
        (&["--width", "60"][..], (60, 45)),
        (&["--height", "45"], (60, 45)),
        (&["--width", "20", "--height", "30"], (20, 30)),
    ] {
        let out = whitted()
            .args(["render", scene("sierpinski.toml").to_str().unwrap(), "-o", png.to_str().unwrap()])
            .args(["--backend", "cpu", "--max-depth", "0"])
            .args(args)
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        assert_eq!(image::open(&png).unwrap().to_rgb8().dimensions(), expected, "{args:?}");
    }
}

/// A GPU render with XDG_RUNTIME_DIR unset prints nothing of Mesa's about it: whitted points the
/// variable at a private directory of its own.
#[test]
fn a_render_without_xdg_runtime_dir_is_quiet() {
    let dir = out_dir("xdg");
    let png = dir.join("o.png");
    let out = whitted()
        .env_remove("XDG_RUNTIME_DIR")
        .args(["render", scene("four_orbs.toml").to_str().unwrap(), "-o", png.to_str().unwrap()])
        .args(["--width", "8", "--height", "8"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("XDG_RUNTIME_DIR"), "{err}");
}

/// A WGPU_BACKEND that names no backend is an error that says so (wgpu alone would skip the
/// entry and fall back silently); `--backend auto` does not hide it behind the CPU reference.
/// Negative control: a valid value renders.
#[test]
fn a_bad_wgpu_backend_is_an_error() {
    let dir = out_dir("wgpu_backend");
    let png = dir.join("o.png");
    let run = |value: &str| {
        whitted()
            .env("WGPU_BACKEND", value)
            .args(["render", scene("four_orbs.toml").to_str().unwrap(), "-o", png.to_str().unwrap()])
            .args(["--width", "8", "--height", "8"])
            .output()
            .unwrap()
    };
    let bad = run("vulcan");
    let err = String::from_utf8_lossy(&bad.stderr);
    assert_eq!(bad.status.code(), Some(1), "{err}");
    assert!(
        err.starts_with("error: WGPU_BACKEND=vulcan: unknown backend \"vulcan\"") && err.lines().count() == 1,
        "{err}"
    );
    assert!(!png.exists(), "no output for a failed render");
    let good = run("vulkan");
    assert!(good.status.success(), "{}", String::from_utf8_lossy(&good.stderr));
}

/// `--quiet` leaves stderr empty on a successful render (no summary line, no progress bar);
/// negative control: without it the summary line is there. Not a terminal here, so neither run
/// draws a bar.
#[test]
fn quiet_renders_say_nothing() {
    let dir = out_dir("quiet");
    let png = dir.join("o.png");
    let run = |quiet: bool| {
        let mut c = whitted();
        c.args(["render", scene("four_orbs.toml").to_str().unwrap(), "-o", png.to_str().unwrap()]).args([
            "--backend",
            "cpu",
            "--width",
            "8",
            "--height",
            "8",
        ]);
        if quiet {
            c.arg("--quiet");
        }
        c.output().unwrap()
    };
    let (q, loud) = (run(true), run(false));
    assert!(q.status.success() && loud.status.success());
    assert_eq!(String::from_utf8_lossy(&q.stderr), "");
    assert!(String::from_utf8_lossy(&loud.stderr).contains("8x8, 1 spp"), "{}", String::from_utf8_lossy(&loud.stderr));
}

/// Every key `render --json` prints (with `--explain`, on both back ends), at the top level and
/// in `rays`, is documented in docs/json.md. Negative control: a key it does not print is not
/// found there by the same check.
#[test]
fn every_render_json_key_is_documented() {
    let doc = std::fs::read_to_string(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("docs/json.md")).unwrap();
    let documented = |key: &str| doc.lines().any(|l| l.starts_with('|') && l.contains(&format!("`{key}`")));
    assert!(!documented("no_such_key"));
    let dir = out_dir("json_doc");
    let png = dir.join("o.png");
    for backend in ["cpu", "gpu"] {
        let out = whitted()
            .args(["render", scene("sierpinski.toml").to_str().unwrap(), "-o", png.to_str().unwrap()])
            .args(["--backend", backend, "--width", "8", "--json", "--explain"])
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let top = v.as_object().unwrap();
        let rays = v["rays"].as_object().unwrap();
        for key in top.keys().chain(rays.keys()) {
            assert!(documented(key), "{backend}: `{key}` is not in docs/json.md");
        }
    }
}

/// A real SIGINT during a render (CPU and GPU): the render stops early, exit status 130, one
/// line saying so, and the output file that was already there is untouched, with no temporary
/// file left beside it. The render asked for would take minutes on the CPU.
#[cfg(unix)]
#[test]
fn ctrl_c_stops_the_render_and_leaves_the_output_alone() {
    let dir = out_dir("sigint");
    let png = dir.join("keep.png");
    for backend in ["cpu", "gpu"] {
        std::fs::write(&png, b"the previous image").unwrap();
        let child = whitted()
            .args(["render", scene("hall_of_mirrors.toml").to_str().unwrap(), "-o", png.to_str().unwrap()])
            .args(["--backend", backend, "--width", "1500", "--samples", "16"])
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        std::thread::sleep(std::time::Duration::from_millis(1500));
        let started = std::time::Instant::now();
        // SAFETY: kill with a valid pid and signal number has no memory effects.
        assert_eq!(unsafe { libc::kill(child.id() as libc::pid_t, libc::SIGINT) }, 0);
        let out = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(130), "{backend}: {err}");
        assert!(err.ends_with("error: interrupted; no output written\n"), "{backend}: {err}");
        assert!(started.elapsed().as_secs() < 20, "{backend}: took {:?} to stop", started.elapsed());
        assert_eq!(std::fs::read(&png).unwrap(), b"the previous image", "{backend}: the old output changed");
        let names: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert_eq!(names.len(), 1, "{backend}: {names:?}");
    }
}

/// A disk that fills mid-write (simulated with a file-size limit, RLIMIT_FSIZE, which fails
/// writes past it as a full disk does) is one error naming the file; the previous output stays
/// and no temporary file is left. Negative control: without the limit the same render succeeds.
#[cfg(unix)]
#[test]
fn a_write_that_fails_midway_leaves_the_previous_output() {
    use std::os::unix::process::CommandExt;
    let dir = out_dir("full_disk");
    let png = dir.join("keep.png");
    for ext in ["png", "exr"] {
        let out_path = png.with_extension(ext);
        std::fs::write(&out_path, b"the previous image").unwrap();
        let mut cmd = whitted();
        cmd.args(["render", scene("hall_of_mirrors.toml").to_str().unwrap(), "-o", out_path.to_str().unwrap()]).args([
            "--backend",
            "cpu",
            "--width",
            "128",
            "--quiet",
        ]);
        // SAFETY: between fork and exec only async-signal-safe calls: signal and setrlimit.
        unsafe {
            cmd.pre_exec(|| {
                libc::signal(libc::SIGXFSZ, libc::SIG_IGN);
                let limit = libc::rlimit { rlim_cur: 4096, rlim_max: 4096 };
                if libc::setrlimit(libc::RLIMIT_FSIZE, &limit) != 0 {
                    return Err(std::io::Error::last_os_error());
                }
                Ok(())
            });
        }
        let out = cmd.output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{ext}: {err}");
        assert!(err.starts_with("error: ") && err.contains("cannot write image: File too large"), "{ext}: {err}");
        assert_eq!(err.lines().count(), 1, "{ext}: {err}");
        assert_eq!(std::fs::read(&out_path).unwrap(), b"the previous image", "{ext}: the old output changed");
        let names: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert_eq!(names.len(), 1, "{ext}: {names:?}");
        std::fs::remove_file(&out_path).unwrap();
        // Negative control: the image is larger than the limit, and without it is written.
        let ok = whitted()
            .args(["render", scene("hall_of_mirrors.toml").to_str().unwrap(), "-o", out_path.to_str().unwrap()])
            .args(["--backend", "cpu", "--width", "128", "--quiet"])
            .output()
            .unwrap();
        assert!(ok.status.success());
        assert!(std::fs::metadata(&out_path).unwrap().len() > 4096);
        std::fs::remove_file(&out_path).unwrap();
    }
}

/// A WGPU_ADAPTER_NAME that matches no adapter is one error naming it and the adapters found
/// (run in a child process, since it changes the environment). Negative control: without it the
/// same render succeeds.
#[test]
fn an_adapter_name_that_matches_nothing_is_named_in_the_error() {
    let dir = out_dir("adapter_name");
    let png = dir.join("o.png");
    let run = |name: Option<&str>| {
        let mut c = whitted();
        if let Some(n) = name {
            c.env("WGPU_ADAPTER_NAME", n);
        }
        c.args(["render", scene("four_orbs.toml").to_str().unwrap(), "-o", png.to_str().unwrap()])
            .args(["--width", "8", "--height", "8", "--backend", "gpu"])
            .output()
            .unwrap()
    };
    let bad = run(Some("no-such-adapter-anywhere"));
    let err = String::from_utf8_lossy(&bad.stderr);
    assert_eq!(bad.status.code(), Some(1), "{err}");
    assert!(err.contains("no-such-adapter-anywhere") && err.contains("found:") && err.lines().count() == 1, "{err}");
    assert!(!png.exists(), "no output for a failed render");
    let good = run(None);
    assert!(good.status.success(), "{}", String::from_utf8_lossy(&good.stderr));
}
