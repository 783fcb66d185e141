//! The TOML loader: every scene in `scenes/` loads, each kind of bad input is rejected with the
//! exact line and column of the offending key or value and a message that names it, and the
//! table of valid keys (`scene::keys`) agrees with what the loader reads and what the docs list.

use std::path::{Path, PathBuf};

use whitted::scene::MaterialKind;
use whitted::scene::keys::{KeyTable, MATERIAL_KEYS, OBJECT_KEYS, ObjectKind, TableType};
use whitted::scene::{Scene, SceneError, check_samples, load_file, load_str};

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

/// The benchmark scene the README and benches/ scripts use (with its POV-Ray twin beside it).
#[test]
fn the_benchmark_scene_loads() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/scenes");
    let scene = load_file(&dir.join("four_orbs_lit.toml")).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!((scene.spheres.len(), scene.planes.len(), scene.lights.len()), (4, 1, 2));
    assert!(scene.warnings.is_empty(), "{:?}", scene.warnings);
    assert!(dir.join("four_orbs_lit.pov").is_file(), "benches/scenes/four_orbs_lit.pov is missing");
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
    let text = format!(
        "{CAMERA}[materials.m]\ntype = \"matte\"\n[[objects]]\ntype = \"sphere\"\ncenter = [0.0, 0.0, 0.0]\n  \
         colour = 1.0\nmaterial = \"m\"\n"
    );
    // No key of a sphere is near `colour`, so there is no suggestion; the sphere's keys are listed.
    fails_at(
        &text,
        10,
        3,
        &["objects[0]: unknown key colour (a sphere takes type, material, shadows, center, radius)"],
    );
}

#[test]
fn unknown_key_in_an_inline_table() {
    fails_at("[[objects]]\ntype = \"box\"\ntransform = { scale = 2.0, spin = 3.0 }\n", 3, 28, &["spin"]);
}

/// Three spheres, the third with `radius` misspelt: the error is at the key, names the object
/// by its path, suggests the key meant and lists only a sphere's keys.
#[test]
fn misspelt_key_gets_a_suggestion() {
    let sphere =
        |r: &str| format!("[[objects]]\ntype = \"sphere\"\ncenter = [0.0, 0.0, 0.0]\n{r} = 1.0\nmaterial = \"m\"\n");
    let text = format!(
        "{CAMERA}[materials.m]\ntype = \"matte\"\n{}{}{}",
        sphere("radius"),
        sphere("radius"),
        sphere("raduis")
    );
    // The camera takes 4 lines, the material 2, each sphere 5: the third sphere's key is on line 20.
    fails_at(
        &text,
        20,
        1,
        &["bad.toml:20:1: objects[2]: unknown key raduis; did you mean radius? \
           (a sphere takes type, material, shadows, center, radius)"],
    );
}

#[test]
fn misspelt_material_key_gets_a_suggestion() {
    let text = format!("{CAMERA}[materials.gold]\ntype = \"phong\"\nexponent = 10.0\n");
    // `exponent` is two edits from no key, so no suggestion; `kss` is one from `ks`.
    fails_at(
        &text,
        7,
        1,
        &["materials.gold: unknown key exponent (a phong material takes type, ka, kd, cd, ks, cs, exp)"],
    );
    let text = format!("{CAMERA}[materials.gold]\ntype = \"phong\"\nkss = 0.5\n");
    fails_at(&text, 7, 1, &["materials.gold: unknown key kss; did you mean ks?"]);
}

/// `normal` is a key of planes and disks, not of spheres: the error says which types take it and
/// lists only a sphere's keys.
#[test]
fn key_not_valid_for_the_object_type() {
    let text = format!(
        "{CAMERA}[materials.m]\ntype = \"matte\"\n[[objects]]\ntype = \"sphere\"\ncenter = [0.0, 0.0, 0.0]\n\
         radius = 1.0\nnormal = [0.0, 1.0, 0.0]\nmaterial = \"m\"\n"
    );
    // The camera takes 4 lines; `normal` is on line 11.
    fails_at(
        &text,
        11,
        1,
        &["objects[0]: a sphere takes no normal (plane and disk objects do); \
           its keys are type, material, shadows, center, radius"],
    );
}

#[test]
fn key_not_valid_for_the_material_type() {
    let text = format!("{CAMERA}[materials.chalk]\ntype = \"matte\"\nkd = 0.5\nkr = 0.5\n");
    fails_at(
        &text,
        8,
        1,
        &[
            "materials.chalk: a matte material takes no kr (reflective and transparent materials do); its keys are type, ka, kd, cd",
        ],
    );
    let text = format!("{CAMERA}[materials.lamp]\ntype = \"emissive\"\nkd = 0.5\n");
    fails_at(&text, 7, 1, &["materials.lamp: an emissive material takes no kd", "its keys are type, ls, ce"]);
}

/// Spheres, planes and triangles take no `transform`: given one, the loader says so (and what
/// to write instead) rather than ignoring it.
#[test]
fn transform_on_a_sphere_plane_or_triangle_is_an_error() {
    let cases = [
        ("sphere", "center = [0.0, 0.0, 0.0]\nradius = 1.0\n", "give its center and radius in world coordinates"),
        ("plane", "point = [0.0, 0.0, 0.0]\nnormal = [0.0, 1.0, 0.0]\n", "give its point and normal"),
        (
            "triangle",
            "v0 = [0.0, 0.0, 0.0]\nv1 = [1.0, 0.0, 0.0]\nv2 = [0.0, 1.0, 0.0]\n",
            "give its v0, v1, v2, n0, n1 and n2",
        ),
    ];
    for (kind, keys, hint) in cases {
        let text = format!(
            "{CAMERA}[materials.m]\ntype = \"matte\"\n[[objects]]\ntype = \"{kind}\"\nmaterial = \"m\"\n\
             transform = {{ translate = [0.0, 1.0, 0.0] }}\n{keys}"
        );
        fails_at(
            &text,
            10,
            1,
            &[
                &format!("objects[0]: a {kind} takes no transform"),
                hint,
                "(only rectangle, disk, box, cylinder, sierpinski and mesh objects take a transform)",
            ],
        );
    }
}

// ---- the table of valid keys ----

/// Two values of every key any object or material type takes: the first for the table as first
/// written, the second for the change that must show in the loaded scene. A key added to
/// `scene::keys` without values here fails the test until it gets some.
fn key_values(key: &str) -> (&'static str, &'static str) {
    match key {
        "material" => ("\"m\"", "\"n\""),
        "shadows" => ("true", "false"),
        "center" | "point" | "p0" | "v0" | "min" => ("[0.0, 0.0, 0.0]", "[0.0, 0.0, -1.0]"),
        "radius" | "size" => ("1.0", "2.0"),
        "normal" => ("[0.0, 1.0, 0.0]", "[0.0, 0.0, 1.0]"),
        "v1" | "a" => ("[1.0, 0.0, 0.0]", "[2.0, 0.0, 0.0]"),
        "v2" | "b" => ("[0.0, 1.0, 0.0]", "[0.0, 2.0, 0.0]"),
        "n0" | "n1" | "n2" => ("[0.0, 0.0, 1.0]", "[0.0, 1.0, 1.0]"),
        "max" => ("[1.0, 1.0, 1.0]", "[2.0, 1.0, 1.0]"),
        "y0" => ("0.0", "-1.0"),
        "y1" => ("1.0", "2.0"),
        "solid" => ("false", "true"),
        "segments" => ("8", "9"),
        "level" => ("1", "2"),
        "transform" => ("{ scale = 1.0 }", "{ scale = 2.0 }"),
        // Relative to the scene's directory: `load` names it bad.toml, so the current one, which
        // cargo sets to the package's.
        "file" => ("\"tests/data/mesh/pyramid.obj\"", "\"tests/data/mesh/normals.obj\""),
        "smooth" => ("false", "true"),
        "ka" | "ks" => ("0.1", "0.2"),
        "kd" | "kr" => ("0.5", "0.6"),
        "exp" => ("10.0", "20.0"),
        "ls" => ("1.0", "2.0"),
        "kt" => ("0.7", "0.8"),
        "ior" => ("1.5", "1.33"),
        "eta_in" => ("1.5", "1.6"),
        "eta_out" => ("1.0", "1.1"),
        "cf_in" | "cf_out" => ("[1.0, 1.0, 1.0]", "[0.5, 0.25, 1.0]"),
        "cd" | "cs" | "cr" | "ce" => ("[1.0, 1.0, 1.0]", "[0.5, 0.25, 1.0]"),
        other => panic!("tests/suite/loader.rs: no test values for the key `{other}`"),
    }
}

/// A scene with one table of type `kind` from `table` (an object, or the material of a sphere)
/// with every key its type takes set to its first value, then `key` set to `value`.
fn table_scene<T: TableType + std::fmt::Display>(
    table: &KeyTable<T>,
    kind: T,
    key: &str,
    value: &str,
    values: fn(&str) -> (&'static str, &'static str),
) -> String {
    let mut keys = table.keys_of(kind);
    if !keys.contains(&key) {
        keys.push(key);
    }
    let mut body = format!("type = \"{kind}\"\n");
    for k in keys.into_iter().filter(|k| *k != "type") {
        body += &format!("{k} = {}\n", if k == key { value } else { values(k).0 });
    }
    if table.noun == "object" {
        format!("{CAMERA}[materials.m]\ntype = \"matte\"\n[materials.n]\ntype = \"phong\"\n[[objects]]\n{body}")
    } else {
        format!(
            "{CAMERA}[materials.m]\n{body}[[objects]]\ntype = \"sphere\"\ncenter = [0.0, 0.0, 0.0]\nradius = 1.0\n\
             material = \"m\"\n"
        )
    }
}

/// Whether the loader takes `key` for a table of type `kind` and reads it: the table with every
/// key of its type loads, so does the table with `key` changed to its second value, and the two
/// scenes differ.
fn key_is_read<T: TableType + std::fmt::Display>(
    table: &KeyTable<T>,
    kind: T,
    key: &str,
    values: fn(&str) -> (&'static str, &'static str),
) -> Result<(), String> {
    let (first, second) = values(key);
    let load_text = |value| {
        let text = table_scene(table, kind, key, value, values);
        load(&text).map_err(|e| format!("{} {kind} with {key} = {value}: {e}\n{text}", table.noun))
    };
    let (a, b) = (load_text(first)?, load_text(second)?);
    if a == b {
        return Err(format!("{} {kind}: changing {key} from {first} to {second} has no effect", table.noun));
    }
    Ok(())
}

/// Every key `scene::keys` lists for a type is accepted by the loader for that type and changes
/// the loaded scene, so the table lists no key the loader ignores; and every type it lists loads.
#[test]
fn every_key_in_the_table_is_read_for_its_type() {
    fn probe<T: TableType + std::fmt::Display>(table: &KeyTable<T>, failures: &mut Vec<String>) -> usize {
        let mut probed = 0;
        for &kind in table.types() {
            for key in table.keys_of(kind).into_iter().filter(|k| *k != "type") {
                probed += 1;
                if let Err(e) = key_is_read(table, kind, key, key_values) {
                    failures.push(e);
                }
            }
        }
        probed
    }
    let mut failures = Vec::new();
    let probed = probe(&OBJECT_KEYS, &mut failures) + probe(&MATERIAL_KEYS, &mut failures);
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    assert!(probed >= 50, "only {probed} keys probed");
}

/// Negative controls for the check above: a key the table does not list for the type is
/// rejected, and a change that cannot show (the same value twice) is reported as no effect.
#[test]
fn the_key_table_check_can_fail() {
    let e = key_is_read(&OBJECT_KEYS, ObjectKind::Box, "radius", key_values).unwrap_err();
    assert!(e.contains("a box takes no radius"), "{e}");
    let e = key_is_read(&MATERIAL_KEYS, MaterialKind::Matte, "kr", key_values).unwrap_err();
    assert!(e.contains("a matte material takes no kr"), "{e}");
    let unchanged = |k: &str| (key_values(k).0, key_values(k).0);
    let e = key_is_read(&OBJECT_KEYS, ObjectKind::Cylinder, "segments", unchanged).unwrap_err();
    assert!(e.contains("changing segments from 8 to 8 has no effect"), "{e}");
}

/// The keys docs/scene-format.md lists for `kind` in its table of `table`'s types: the backticked
/// names in the second column of the row `| "kind" | ... |`.
fn documented_keys(doc: &str, kind: &str) -> Option<Vec<String>> {
    let row = doc.lines().find(|l| l.starts_with(&format!("| `\"{kind}\"` |")))?;
    let column = row.split('|').nth(2)?;
    Some(column.split('`').skip(1).step_by(2).map(str::to_string).collect())
}

/// docs/scene-format.md lists, for every object and material type, exactly the keys of its own
/// that `scene::keys` gives it (the keys every type takes are listed apart).
#[test]
fn the_format_doc_lists_the_table_of_keys() {
    fn rows<T: TableType + std::fmt::Display>(doc: &str, table: &KeyTable<T>) {
        for &kind in table.types() {
            let name: &str = kind.into();
            let listed = documented_keys(doc, name).unwrap_or_else(|| panic!("no row for {} type {kind}", table.noun));
            assert_eq!(listed, kind.own_keys(), "docs/scene-format.md, {} type {kind}", table.noun);
        }
    }
    let doc = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/scene-format.md")).unwrap();
    rows(&doc, &OBJECT_KEYS);
    rows(&doc, &MATERIAL_KEYS);
    // Negative control: another type's row does not match.
    let sphere = ObjectKind::Sphere.own_keys();
    assert_ne!(documented_keys(&doc, "plane").unwrap(), sphere, "sphere's keys against plane's row");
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
fn max_depth_auto_is_depth_1000_with_the_default_bail_out() {
    let s = load(&format!("[render]\nmax_depth = \"auto\"\n{CAMERA}")).unwrap();
    assert_eq!((s.render.max_depth, s.render.depth_auto, s.render.bailout), (1000, true, 1.0 / 255.0));
    let s = load(&format!("[render]\nmax_depth = \"auto\"\nbailout = 0.01\n{CAMERA}")).unwrap();
    assert_eq!((s.render.max_depth, s.render.bailout), (1000, 0.01));
    let s = load(&format!("[render]\nmax_depth = 7\nbailout = 0.5\n{CAMERA}")).unwrap();
    assert_eq!((s.render.max_depth, s.render.depth_auto, s.render.bailout), (7, false, 0.5));
    // The default is the exact render.
    assert_eq!(load(CAMERA).unwrap().render.bailout, 0.0);
    // Under sRGB, one display step near black is 12.92 times less linear radiance.
    let s = load(&format!("[render]\nmax_depth = \"auto\"\ngamma = \"srgb\"\n{CAMERA}")).unwrap();
    assert_eq!(s.render.bailout, whitted::scene::auto_bailout(whitted::scene::Gamma::Srgb));
    assert!((s.render.bailout - 1.0 / 255.0 / 12.92).abs() < 1e-12);
}

#[test]
fn max_depth_other_than_an_integer_or_auto() {
    fails_at("[render]\nmax_depth = \"deep\"\n", 2, 13, &["render.max_depth", "\"auto\""]);
    fails_at("[render]\nmax_depth = 1001\n", 2, 13, &["render.max_depth", "0..=1000"]);
    fails_at("[render]\nmax_depth = -1\n", 2, 13, &["render.max_depth"]);
}

#[test]
fn bailout_negative_or_zero_with_auto_depth() {
    fails_at("[render]\nbailout = -0.1\n", 2, 11, &["render.bailout", "negative"]);
    fails_at("[render]\nmax_depth = \"auto\"\nbailout = 0\n", 3, 11, &["render.bailout", "auto"]);
}

/// `render.precision` is "f32" (the default) or "f64"; anything else names the field and both.
#[test]
fn precision_is_f32_or_f64() {
    let p = |v: &str| load(&format!("[render]\nprecision = \"{v}\"\n{CAMERA}")).map(|s| s.render.precision);
    assert_eq!(p("f64").unwrap(), whitted::scene::Precision::F64);
    assert_eq!(p("f32").unwrap(), whitted::scene::Precision::F32);
    assert_eq!(load(CAMERA).unwrap().render.precision, whitted::scene::Precision::F32);
    fails_at("[render]\nprecision = \"f16\"\n", 2, 13, &["render.precision", "f16", "f32", "f64"]);
}

#[test]
fn samples_zero() {
    fails_at("[render]\nsamples = 0\n", 2, 11, &["render.samples"]);
}

/// 5 samples make a 2x3 grid with one cell empty; 10 a 3x4 grid with two.
#[test]
fn samples_that_leave_the_sampling_grid_short_are_rejected() {
    fails_at(
        "[render]\nwidth = 64\nsamples = 5\n",
        3,
        11,
        &["bad.toml:3:11: render.samples: samples = 5 leaves a cell of the 2x3 sampling grid empty", "use 4 or 6"],
    );
    fails_at(
        "[render]\nsamples = 10\n",
        2,
        11,
        &["samples = 10 leaves 2 cells of the 3x4 sampling grid empty", "use 9 or 12"],
    );
    for n in [1, 2, 3, 4, 6, 8, 9, 12, 16, 4096] {
        let text = format!("[render]\nsamples = {n}\n{CAMERA}");
        assert_eq!(load(&text).unwrap_or_else(|e| panic!("{e}")).render.samples, n);
    }
}

/// `check_samples` accepts exactly the counts whose `sampling::grid` is full, and the two counts
/// it suggests are the nearest such counts on either side.
#[test]
fn check_samples_accepts_exactly_the_full_grids() {
    let full = |n: u32| {
        let (m, rows) = whitted::sampling::grid(n);
        m * rows == n
    };
    let max = whitted::scene::MAX_SAMPLES as u32;
    for n in 1..=max {
        match check_samples(n) {
            Ok(()) => assert!(full(n), "{n} accepted"),
            Err(e) => {
                assert!(!full(n), "{n} rejected: {e}");
                let below = (1..n).rev().find(|&k| full(k)).unwrap();
                let above = (n + 1..).find(|&k| full(k)).unwrap();
                assert!(e.ends_with(&format!("use {below} or {above}")), "{e}");
            }
        }
    }
    assert!(check_samples(0).is_err() && check_samples(max + 1).is_err());
    // Negative control for the `full` test itself: 5 leaves a 2x3 grid short.
    assert!(!full(5));
}

// ---- ambient light ----

#[test]
fn ambient_needs_ls() {
    let e = load(&format!("{CAMERA}[ambient]\ncolor = [1.0, 0.5, 0.5]\n")).unwrap_err().to_string();
    assert!(e.starts_with("bad.toml:5:1: ambient.ls: missing `ls`"), "{e}");
    // An empty table too (the case that used to give full white ambient light).
    let e = load(&format!("{CAMERA}[ambient]\n")).unwrap_err().to_string();
    assert!(e.starts_with("bad.toml:5:1: ambient.ls: missing `ls`"), "{e}");
    let s = load(&format!("{CAMERA}[ambient]\nls = 0.5\ncolor = [1.0, 0.5, 0.5]\n")).unwrap();
    assert_eq!(s.ambient, glam::DVec3::new(0.5, 0.25, 0.25));
    assert_eq!(load(CAMERA).unwrap().ambient, glam::DVec3::ZERO, "no [ambient] table: no ambient light");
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

/// `LoadOptions::segments` re-tessellates every disk and cylinder (and only those), and the
/// scene counts its curved shapes.
#[test]
fn the_segments_option_re_tessellates_curved_shapes() {
    let text = format!(
        "{CAMERA}[materials.m]\ntype = \"matte\"\n\
         [[objects]]\ntype = \"disk\"\ncenter = [0, 0, 0]\nnormal = [0, 1, 0]\nradius = 1\nsegments = 12\nmaterial = \"m\"\n\
         [[objects]]\ntype = \"box\"\nmin = [0, 0, 0]\nmax = [1, 1, 1]\nmaterial = \"m\"\n"
    );
    let own = load(&text).unwrap();
    assert_eq!((own.triangles.len(), own.curved_shapes), (12 + 12, 1));
    let fine = whitted::scene::load_str_with(
        &text,
        Path::new("t.toml"),
        &whitted::scene::LoadOptions { segments: Some(40), ..Default::default() },
    )
    .unwrap();
    assert_eq!((fine.triangles.len(), fine.curved_shapes), (40 + 12, 1));
    // The scene's own value is still checked.
    let bad = text.replace("segments = 12", "segments = 2");
    assert!(
        whitted::scene::load_str_with(
            &bad,
            Path::new("t.toml"),
            &whitted::scene::LoadOptions { segments: Some(40), ..Default::default() }
        )
        .is_err()
    );
}

/// A value of the wrong TOML type is named by its key path in the format's words (not Rust's
/// `f64`, `i64`), and an unknown key of a fixed table by its table, with the nearest valid key.
#[test]
fn type_errors_speak_toml_and_name_the_key() {
    let cases = [
        (
            "[camera]\neye = [0, 0, 5]\nlook_at = [0, 0, 0]\nfov = \"wide\"\n",
            "t.toml:4:7: camera.fov: expected a number, found the string \"wide\"",
        ),
        ("[render]\nwidth = 1.5\n", "t.toml:2:9: render.width: expected an integer, found the number 1.5"),
        (
            "[[lights]]\ntype = \"point\"\nposition = [1, 2, \"x\"]\n",
            "t.toml:3:19: lights[0].position: expected a number, found the string \"x\"",
        ),
        ("[render]\nwidht = 3\n", "t.toml:2:1: render: unknown key widht; did you mean width?"),
        ("camera = 3\n", "t.toml:1:10: camera: expected a table, found the integer 3"),
    ];
    for (text, expected) in cases {
        let e = whitted::scene::load_str(text, std::path::Path::new("t.toml")).unwrap_err().to_string();
        assert!(e.starts_with(expected), "{text:?}:\n  got      {e}\n  expected {expected}");
        assert!(!e.contains("f64") && !e.contains("i64"), "{e}");
    }
}

/// Values that load but are probably not what was meant give a warning naming the file, line and
/// field: a mirror with `kr` above 1, and a scene with no objects at all. Negative control:
/// `kr = 1` and a scene with an object warn of nothing.
#[test]
fn doubtful_values_warn() {
    let camera = "[camera]\neye = [0, 0, 5]\nlook_at = [0, 0, 0]\nfov = 40\n";
    let with_kr = |kr: &str| {
        format!(
            "{camera}[materials.m]\ntype = \"reflective\"\nkr = {kr}\n[[objects]]\ntype = \"sphere\"\n\
             center = [0, 0, 0]\nradius = 1\nmaterial = \"m\"\n"
        )
    };
    let s = whitted::scene::load_str(&with_kr("1.5"), std::path::Path::new("w.toml")).unwrap();
    assert_eq!(
        s.warnings,
        ["w.toml:7:6: materials.m.kr: kr = 1.5 is above 1, so the mirror reflects more light than reaches it"]
    );
    let s = whitted::scene::load_str(&with_kr("1.0"), std::path::Path::new("w.toml")).unwrap();
    assert!(s.warnings.is_empty(), "{:?}", s.warnings);
    let s = whitted::scene::load_str(camera, std::path::Path::new("e.toml")).unwrap();
    assert_eq!(s.warnings, ["e.toml: the scene has no objects: the image is the background alone"]);
}
