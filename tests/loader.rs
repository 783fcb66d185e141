//! The TOML loader: every scene in `scenes/` loads, and each kind of bad input is rejected with
//! the exact line and column of the offending key or value and a message that names it.

use std::path::{Path, PathBuf};

use whitted::scene::{Scene, SceneError, load_file, load_str};

fn scene_files() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    whitted::scene::scene_files(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
}

#[test]
fn every_scene_file_loads() {
    let files = scene_files();
    assert!(files.len() >= 7, "expected at least 7 scenes in scenes/, found {}", files.len());
    for path in &files {
        let scene = load_file(path).unwrap_or_else(|e| panic!("{e}"));
        assert!(scene.object_count() > 0, "{}: no objects", path.display());
        assert!(scene.warnings.is_empty(), "{}: {:?}", path.display(), scene.warnings);
    }
}

fn load(text: &str) -> Result<Scene, SceneError> {
    load_str(text, Path::new("bad.toml"))
}

/// Asserts that `text` fails at `line`:`col` with a message that contains every one of `names`.
#[track_caller]
fn fails_at(text: &str, line: usize, col: usize, names: &[&str]) {
    let e = match load(text) {
        Ok(_) => panic!("loaded without error:\n{text}"),
        Err(e) => e,
    };
    let msg = e.to_string();
    assert_eq!(e.line_col(), Some((line, col)), "{msg}");
    assert!(msg.starts_with(&format!("bad.toml:{line}:{col}: ")), "{msg}");
    for n in names {
        assert!(msg.contains(n), "message does not name `{n}`: {msg}");
    }
}

/// A valid camera, for scenes whose error comes after the camera is checked.
const CAMERA: &str = "[camera]\neye = [0.0, 0.0, 5.0]\nlook_at = [0.0, 0.0, 0.0]\nfov = 40.0\n";

#[test]
fn the_valid_base_scene_loads() {
    let text = format!(
        "{CAMERA}[materials.m]\ntype = \"matte\"\n[[objects]]\ntype = \"sphere\"\ncenter = [0.0, 0.0, 0.0]\n\
         radius = 1.0\nmaterial = \"m\"\n"
    );
    let s = load(&text).unwrap();
    assert_eq!(s.spheres.len(), 1);
}

// ---- unknown keys ----

#[test]
fn unknown_key_at_top_level() {
    // Before the first table header, so it is a key of the scene itself.
    fails_at("# a scene\nlamps = 3\n[camera]\neye = [0.0, 0.0, 5.0]\n", 2, 1, &["lamps"]);
}

#[test]
fn unknown_key_in_a_table() {
    fails_at("[render]\nwidth = 64\nwidht = 64\n", 3, 1, &["widht"]);
}

#[test]
fn unknown_key_in_an_object() {
    fails_at(
        "[[objects]]\ntype = \"sphere\"\ncenter = [0.0, 0.0, 0.0]\n  radus = 1.0\nmaterial = \"m\"\n",
        4,
        3,
        &["radus"],
    );
}

#[test]
fn unknown_key_in_an_inline_table() {
    fails_at("[[objects]]\ntype = \"box\"\ntransform = { scale = 2.0, spin = 3.0 }\n", 3, 28, &["spin"]);
}

#[test]
fn key_not_valid_for_the_object_type() {
    let text = format!(
        "{CAMERA}[materials.m]\ntype = \"matte\"\n[[objects]]\ntype = \"sphere\"\ncenter = [0.0, 0.0, 0.0]\n\
         radius = 1.0\nnormal = [0.0, 1.0, 0.0]\nmaterial = \"m\"\n"
    );
    // The camera takes 4 lines; `normal` is on line 11.
    fails_at(&text, 11, 10, &["objects[0].normal", "sphere"]);
}

#[test]
fn key_not_valid_for_the_material_type() {
    let text = format!("{CAMERA}[materials.chalk]\ntype = \"matte\"\nkd = 0.5\nkr = 0.5\n");
    fails_at(&text, 8, 6, &["materials.chalk.kr", "matte"]);
}

// ---- unknown names and types ----

#[test]
fn unknown_material_name() {
    let text = format!(
        "{CAMERA}[materials.m]\ntype = \"matte\"\n[[objects]]\ntype = \"sphere\"\ncenter = [0.0, 0.0, 0.0]\n\
         radius = 1.0\nmaterial = \"gold\"\n"
    );
    fails_at(&text, 11, 12, &["objects[0].material", "gold"]);
}

#[test]
fn unknown_object_type() {
    let text = format!("{CAMERA}[materials.m]\ntype = \"matte\"\n[[objects]]\ntype = \"cone\"\nmaterial = \"m\"\n");
    fails_at(&text, 8, 8, &["objects[0].type", "cone"]);
}

#[test]
fn unknown_material_type() {
    let text = format!("{CAMERA}[materials.m]\ntype = \"glass\"\n");
    fails_at(&text, 6, 8, &["materials.m.type", "glass"]);
}

#[test]
fn unknown_light_type() {
    let text = format!("{CAMERA}[[lights]]\ntype = \"spot\"\nposition = [0.0, 1.0, 0.0]\n");
    fails_at(&text, 6, 8, &["lights[0].type", "spot"]);
}

// ---- vectors ----

#[test]
fn zero_plane_normal() {
    let text = format!(
        "{CAMERA}[materials.m]\ntype = \"matte\"\n[[objects]]\ntype = \"plane\"\npoint = [0.0, 0.0, 0.0]\n\
         normal = [0.0, 0.0, 0.0]\nmaterial = \"m\"\n"
    );
    fails_at(&text, 10, 10, &["objects[0].normal", "zero"]);
}

#[test]
fn zero_light_direction() {
    let text = format!("{CAMERA}[[lights]]\ntype = \"directional\"\ndirection = [0.0, 0.0, 0.0]\n");
    fails_at(&text, 7, 13, &["lights[0].direction", "zero"]);
}

#[test]
fn zero_camera_up() {
    fails_at(
        "[camera]\neye = [0.0, 0.0, 5.0]\nlook_at = [0.0, 0.0, 0.0]\nup = [0.0, 0.0, 0.0]\nfov = 40.0\n",
        4,
        6,
        &["camera.up", "zero"],
    );
}

#[test]
fn camera_up_parallel_to_the_view_direction() {
    fails_at(
        "[camera]\neye = [0.0, 5.0, 0.0]\nlook_at = [0.0, 0.0, 0.0]\nup = [0.0, 2.0, 0.0]\nfov = 40.0\n",
        4,
        6,
        &["camera.up", "parallel"],
    );
}

#[test]
fn look_at_equal_to_eye() {
    fails_at(
        "[camera]\neye = [1.0, 2.0, 3.0]\nlook_at = [1.0, 2.0, 3.0]\nfov = 40.0\n",
        3,
        11,
        &["camera.look_at", "eye"],
    );
}

#[test]
fn vector_with_two_components() {
    fails_at("[camera]\neye = [0.0, 5.0]\nlook_at = [0.0, 0.0, 0.0]\nfov = 40.0\n", 2, 7, &["camera.eye", "3"]);
}

// ---- numbers out of range ----

#[test]
fn zero_radius() {
    let text = format!(
        "{CAMERA}[materials.m]\ntype = \"matte\"\n[[objects]]\ntype = \"sphere\"\ncenter = [0.0, 0.0, 0.0]\n\
         radius = 0.0\nmaterial = \"m\"\n"
    );
    fails_at(&text, 10, 10, &["objects[0].radius", "positive"]);
}

#[test]
fn negative_cylinder_radius() {
    let text = format!(
        "{CAMERA}[materials.m]\ntype = \"matte\"\n[[objects]]\ntype = \"cylinder\"\ny0 = 0.0\ny1 = 1.0\n\
         radius = -2.0\nmaterial = \"m\"\n"
    );
    fails_at(&text, 11, 10, &["objects[0].radius", "positive"]);
}

#[test]
fn width_zero() {
    fails_at("[render]\nwidth = 0\n", 2, 9, &["render.width"]);
}

#[test]
fn height_zero() {
    fails_at("[render]\nwidth = 64\nheight = 0\n", 3, 10, &["render.height"]);
}

#[test]
fn samples_zero() {
    fails_at("[render]\nsamples = 0\n", 2, 11, &["render.samples"]);
}

// ---- syntax ----

#[test]
fn toml_syntax_error() {
    // The second `=` is where the parser gives up; a syntax error has no field to name, so the
    // message names what it found.
    fails_at("[render]\nwidth = 64\nheight = = 64\n", 3, 10, &["`=`"]);
}

// ---- files ----

#[test]
fn missing_file_names_the_path() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/no_such_scene.toml");
    let e = load_file(&path).unwrap_err();
    assert!(matches!(e, SceneError::Io { .. }), "{e:?}");
    assert_eq!(e.line_col(), None);
    assert!(e.to_string().contains(&*path.to_string_lossy()), "{e}");
}

/// Degenerate geometry is dropped with a warning that names the file, line and object, and the
/// rest of the scene still loads.
#[test]
fn zero_area_triangles_are_dropped_with_a_located_warning() {
    let text = r#"[camera]
eye = [0, 0, 5]
look_at = [0, 0, 0]
fov = 40
[materials.m]
type = "matte"
[[objects]]
type = "triangle"
v0 = [0, 0, 0]
v1 = [1, 1, 1]
v2 = [2, 2, 2]
material = "m"
[[objects]]
type = "triangle"
v0 = [0, 0, 0]
v1 = [1, 0, 0]
v2 = [0, 1, 0]
material = "m"
"#;
    let s = whitted::scene::load_str(text, std::path::Path::new("degenerate.toml")).unwrap();
    assert_eq!(s.triangles.len(), 1, "the good triangle stays");
    assert_eq!(s.warnings.len(), 1, "{:?}", s.warnings);
    let w = &s.warnings[0];
    assert!(w.starts_with("degenerate.toml:7:1: objects[0]: dropped 1 of its 1 triangle"), "{w}");
}
