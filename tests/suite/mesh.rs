//! Meshes from OBJ and PLY files (`type = "mesh"`) through the scene loader: the small files
//! in tests/data/mesh/ give the triangles, transforms and normals they should, every format of
//! the same mesh gives the same scene, zero-area faces are dropped with one warning, and each
//! bad file in tests/data/mesh/bad/ gives one error that names the file, the line and column
//! (or byte) and what is wrong.

use std::path::{Path, PathBuf};

use whitted::glam::DVec3;
use whitted::scene::{Scene, SceneError, Triangle, load_file, load_str};

fn dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/mesh")
}

/// Six lines: the camera and the material `m`.
const HEAD: &str = "[camera]\neye = [0, 0, 5]\nlook_at = [0, 0, 0]\nfov = 40\n[materials.m]\ntype = \"matte\"\n";

/// A scene "in" tests/data/mesh with one mesh (`[[objects]]` on line 7, `file` on line 10,
/// `keys` from line 11).
fn text(file: &str, keys: &str) -> String {
    format!("{HEAD}[[objects]]\ntype = \"mesh\"\nmaterial = \"m\"\nfile = \"{file}\"\n{keys}")
}

fn scene_path() -> PathBuf {
    dir().join("scene.toml")
}

fn load(file: &str, keys: &str) -> Result<Scene, SceneError> {
    load_str(&text(file, keys), &scene_path())
}

fn triangles(file: &str, keys: &str) -> Vec<Triangle> {
    let s = load(file, keys).unwrap_or_else(|e| panic!("{e}"));
    assert!(s.warnings.is_empty(), "{file}: {:?}", s.warnings);
    s.triangles
}

/// The pyramid's five vertices; its faces are the base quad 0 1 2 3 and the sides 0 4 1,
/// 1 4 2, 2 4 3, 3 4 0, so the fanned quad makes six triangles.
const PYRAMID: [[f64; 3]; 5] =
    [[-1.0, 0.0, -1.0], [1.0, 0.0, -1.0], [1.0, 0.0, 1.0], [-1.0, 0.0, 1.0], [0.0, 1.5, 0.0]];
const PYRAMID_TRIANGLES: [[usize; 3]; 6] = [[0, 1, 2], [0, 2, 3], [0, 4, 1], [1, 4, 2], [2, 4, 3], [3, 4, 0]];
const PYRAMIDS: [&str; 4] = ["pyramid.obj", "pyramid_ascii.ply", "pyramid_le.ply", "pyramid_be.ply"];

fn v(a: [f64; 3]) -> DVec3 {
    DVec3::from_array(a)
}

#[test]
fn every_format_of_the_pyramid_gives_its_six_triangles() {
    for file in PYRAMIDS {
        let t = triangles(file, "");
        let want: Vec<[DVec3; 3]> = PYRAMID_TRIANGLES.iter().map(|f| f.map(|i| v(PYRAMID[i]))).collect();
        let got: Vec<[DVec3; 3]> = t.iter().map(|t| t.v).collect();
        assert_eq!(got, want, "{file}");
        assert!(t.iter().all(|t| t.normals.is_none() && t.material == 0 && t.casts_shadows), "{file}");
    }
}

/// OBJ and the three PLY encodings of one mesh load to equal scenes, flat and smooth; a
/// different mesh (the same positions with the file's own normals) does not.
#[test]
fn obj_and_the_three_ply_encodings_give_the_same_scene() {
    for keys in ["", "smooth = true\n", "smooth = true\nshadows = false\ntransform = { rotate_x = 30.0 }\n"] {
        let first = load(PYRAMIDS[0], keys).unwrap();
        for file in &PYRAMIDS[1..] {
            assert_eq!(load(file, keys).unwrap(), first, "{file} against {} with {keys:?}", PYRAMIDS[0]);
        }
    }
    let smooth = load("pyramid.obj", "smooth = true\n").unwrap();
    assert_ne!(load("pyramid_normals.ply", "smooth = true\n").unwrap(), smooth, "negative control");
    assert_eq!(
        load("pyramid_normals.ply", "").unwrap(),
        load("pyramid.obj", "").unwrap(),
        "flat shading ignores the file's normals"
    );
}

/// The scene's directory, not the current one, is where `file` is looked up.
#[test]
fn a_scene_file_finds_its_mesh_beside_it() {
    let s = load_file(&dir().join("pyramid.toml")).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!((s.triangles.len(), s.warnings.len()), (6, 0));
    let moved = std::fs::read_to_string(dir().join("pyramid.toml")).unwrap();
    let e = load_str(&moved, &dir().join("bad/pyramid.toml")).unwrap_err().to_string();
    assert!(e.contains("objects[0].file: cannot read mesh") && e.contains("bad/pyramid_le.ply"), "{e}");
}

/// scale 2, rotate_y 90, translate (1, 2, 3) takes (x, y, z) to (2z + 1, 2y + 2, -2x + 3).
#[test]
fn the_transform_places_the_mesh() {
    let keys = "transform = { scale = 2.0, rotate_y = 90.0, translate = [1.0, 2.0, 3.0] }\n";
    let placed = |p: [f64; 3]| DVec3::new(2.0 * p[2] + 1.0, 2.0 * p[1] + 2.0, -2.0 * p[0] + 3.0);
    for file in PYRAMIDS {
        let t = triangles(file, keys);
        for (tri, face) in t.iter().zip(PYRAMID_TRIANGLES) {
            for (got, i) in tri.v.iter().zip(face) {
                assert!((*got - placed(PYRAMID[i])).length() < 1e-12, "{file}: {got} for vertex {i}");
            }
        }
    }
    // Negative control: the untransformed mesh is elsewhere.
    assert!((triangles("pyramid.obj", "")[0].v[0] - placed(PYRAMID[0])).length() > 1.0);
}

#[test]
fn smooth_shading_uses_the_files_normals() {
    let d = std::f64::consts::FRAC_1_SQRT_2;
    // pyramid_normals.ply gives (-1, 0, -1), (1, 0, -1), (1, 0, 1), (-1, 0, 1), (0, 3, 0).
    let unit = [[-d, 0.0, -d], [d, 0.0, -d], [d, 0.0, d], [-d, 0.0, d], [0.0, 1.0, 0.0]];
    let t = triangles("pyramid_normals.ply", "smooth = true\n");
    for (tri, face) in t.iter().zip(PYRAMID_TRIANGLES) {
        let n = tri.normals.expect("smooth");
        for (got, i) in n.iter().zip(face) {
            assert!((*got - v(unit[i])).length() < 1e-7, "{got} for vertex {i}");
        }
    }
    assert!(triangles("pyramid_normals.ply", "smooth = false\n").iter().all(|t| t.normals.is_none()));
    // normals.obj: per-corner `vn`s (0, 0, 2) and (1, 0, 1); its last corner has none, so it
    // gets the computed normal of its vertex, +z (the quad lies in z = 0).
    let t = triangles("normals.obj", "smooth = true\n");
    let diagonal = v([1.0, 0.0, 1.0]).normalize();
    assert_eq!(t[0].normals, Some([DVec3::Z, diagonal, DVec3::Z]));
    assert_eq!(t[1].normals, Some([DVec3::Z, diagonal, DVec3::Z]));
}

/// Without normals in the file, each vertex gets the area-weighted mean of its faces' normals.
/// Worked by hand for the pyramid: the apex's four sides cancel sideways, leaving +y; base
/// corner 0 lies in both base triangles (twice the area times -y, each) and two sides, whose
/// cross products are (0, 2, -3) and (-3, 2, 0), so its normal is (-3, -4, -3) / sqrt(34).
#[test]
fn smooth_shading_computes_area_weighted_normals() {
    let t = triangles("pyramid_le.ply", "smooth = true\n");
    let corner0 = DVec3::new(-3.0, -4.0, -3.0) / 34f64.sqrt();
    let n0 = t[0].normals.unwrap();
    assert!((n0[0] - corner0).length() < 1e-12, "{}", n0[0]);
    let apex = t[2].normals.unwrap()[1];
    assert!((apex - DVec3::Y).length() < 1e-12, "{apex}");
    // Negative control: unweighted, the mean of the unit normals of corner 0's four faces is
    // another direction.
    let unit_mean =
        (2.0 * DVec3::NEG_Y + v([0.0, 2.0, -3.0]).normalize() + v([-3.0, 2.0, 0.0]).normalize()).normalize();
    assert!((unit_mean - corner0).length() > 0.05);
}

#[test]
fn zero_area_faces_are_dropped_with_one_warning() {
    let s = load("degenerate.obj", "").unwrap();
    assert_eq!(s.triangles.len(), 2);
    let (scene, mesh) = (scene_path(), dir().join("degenerate.obj"));
    assert_eq!(
        s.warnings,
        [format!(
            "{}:7:1: objects[0]: dropped 2 of its 4 triangle(s): zero area (collinear or repeated vertices); \
             the first is the face at {}:6",
            scene.display(),
            mesh.display()
        )]
    );
    // Negative control: a mesh without such faces warns of nothing.
    assert!(load("pyramid.obj", "").unwrap().warnings.is_empty());
}

/// Where a bad file's error points: a line and column, or a byte offset counted from the end
/// of the header (the `end_header` line's newline), or the scene's `file` value.
#[derive(Clone, Copy, Debug)]
enum At {
    Line(usize, usize),
    AfterHeader(u64),
    Scene,
}

/// Every file in tests/data/mesh/bad/, where its error points and what it says.
const BAD: &[(&str, At, &str)] = &[
    ("mesh.stl", At::Scene, "mesh.stl: unknown mesh file type; a mesh file's name ends in .obj or .ply"),
    ("obj_bad_corner.obj", At::Line(4, 5), "f: `2/1/1/1` is not a corner (v, v/vt, v//vn or v/vt/vn)"),
    ("obj_forward_out_of_range.obj", At::Line(2, 7), "f: vertex index 5 is out of range: the file has 4 vertices"),
    ("obj_index_out_of_range.obj", At::Line(5, 7), "f: vertex index 4 is out of range: the file has 3 vertices"),
    ("obj_infinite.obj", At::Line(2, 3), "v: `1e999` is not a finite number"),
    ("obj_nan.obj", At::Line(2, 5), "v: `nan` is not a finite number"),
    ("obj_negative_index.obj", At::Line(4, 9), "f: vertex index -5 reaches before the first vertex: 3 defined above"),
    ("obj_no_faces.obj", At::Line(5, 1), "the file ends with no faces (`f` statements)"),
    (
        "obj_normal_out_of_range.obj",
        At::Line(5, 16),
        "f: normal index 2 is out of range: the file has 1 normal (`vn` lines)",
    ),
    ("obj_not_a_number.obj", At::Line(2, 5), "v: `0,5` is not a number"),
    ("obj_short_vertex.obj", At::Line(2, 1), "v: needs 3 coordinates, got 2"),
    ("obj_two_vertex_face.obj", At::Line(5, 1), "f: a face needs at least 3 vertices, got 2"),
    ("obj_zero_index.obj", At::Line(4, 3), "f: vertex index 0: OBJ indices count from 1"),
    ("ply_ascii_extra_value.ply", At::Line(11, 7), "vertex[1]: `7` is one value too many"),
    ("ply_ascii_huge_count.ply", At::Line(13, 1), "the file ends after 3 of the 1000000000000 `vertex` elements"),
    ("ply_ascii_index_out_of_range.ply", At::Line(13, 7), "face[0].vertex_indices: vertex index 3 is out of range"),
    ("ply_ascii_infinite.ply", At::Line(12, 3), "vertex[2].y: `inf` is not a finite number"),
    ("ply_ascii_not_a_number.ply", At::Line(11, 3), "vertex[1].y: `zero` is not a number"),
    ("ply_ascii_truncated.ply", At::Line(13, 1), "vertex: the file ends after 3 of the 5 `vertex` elements"),
    ("ply_ascii_two_vertex_face.ply", At::Line(14, 1), "a face needs at least 3 vertices, got 2"),
    (
        "ply_binary_huge_count.ply",
        At::AfterHeader(0),
        "vertex: the header declares 1000000000000 `vertex` elements of at least 12 bytes each \
         (12000000000000 bytes), but only 49 bytes follow",
    ),
    (
        "ply_binary_index_out_of_range.ply",
        At::AfterHeader(58),
        "face[1].vertex_indices: vertex index 3 is out of range",
    ),
    ("ply_binary_nan.ply", At::AfterHeader(16), "vertex[1].y: NaN is not a finite number"),
    ("ply_binary_negative_index.ply", At::AfterHeader(41), "face[0].vertex_indices: vertex index -1 is negative"),
    ("ply_binary_truncated.ply", At::AfterHeader(37), "face[0].vertex_indices: the file ends inside this value"),
    ("ply_binary_two_vertex_face.ply", At::AfterHeader(49), "a face needs at least 3 vertices, got 2"),
    ("ply_empty_face_element.ply", At::Line(7, 1), "face: the mesh has no faces"),
    ("ply_float_indices.ply", At::Line(7, 1), "face: `vertex_indices` must be a list of integers"),
    ("ply_no_end_header.ply", At::Line(5, 1), "header: the file ends inside the header"),
    ("ply_no_face_element.ply", At::Line(7, 1), "header: the header declares no `face` element"),
    ("ply_no_vertex_element.ply", At::Line(5, 1), "header: the header declares no `vertex` element"),
    ("ply_no_z.ply", At::Line(3, 1), "vertex: the vertex element has no `z` property"),
    ("ply_not_ply.ply", At::Line(1, 1), "header: not a PLY file: its first line must be `ply`"),
    ("ply_unsupported_format.ply", At::Line(2, 8), "format: unsupported format `binary_middle_endian`"),
    ("ply_unsupported_type.ply", At::Line(6, 10), "vertex: unsupported property type `int64`"),
    ("ply_unsupported_version.ply", At::Line(2, 14), "format: unsupported PLY version `2.0` (only 1.0)"),
];

/// Checks one bad file's error; `Err` says how it differs from `BAD`.
fn check_bad(name: &str, at: At, message: &str) -> Result<(), String> {
    let mesh = dir().join("bad").join(name);
    let e = match load(&format!("bad/{name}"), "") {
        Ok(_) => return Err(format!("{name}: loaded without error")),
        Err(e) => e,
    };
    let text = e.to_string();
    let prefix = match at {
        At::Line(line, col) => {
            if e.line_col() != Some((line, col)) {
                return Err(format!("{name}: at {:?}, not {line}:{col}: {text}", e.line_col()));
            }
            format!("{}:{line}:{col}: ", mesh.display())
        }
        At::AfterHeader(rel) => {
            let bytes = std::fs::read(&mesh).unwrap();
            let data = bytes.windows(11).position(|w| w == b"end_header\n").expect("a header") as u64 + 11;
            if e.byte_offset() != Some(data + rel) {
                return Err(format!("{name}: at byte {:?}, not {}: {text}", e.byte_offset(), data + rel));
            }
            format!("{}: byte {}: ", mesh.display(), data + rel)
        }
        At::Scene => format!("{}:10:8: objects[0].file: ", scene_path().display()),
    };
    if !text.starts_with(&prefix) || !text.contains(message) {
        return Err(format!("{name}:\n  got  {text}\n  want {prefix}...{message}"));
    }
    if text.contains('\n') {
        return Err(format!("{name}: the message is more than one line: {text}"));
    }
    Ok(())
}

/// Every bad file gives one error, never a panic, that names the mesh file and where in it the
/// problem is, and says what it is.
#[test]
fn each_bad_file_gives_one_located_error() {
    let failures: Vec<String> = BAD.iter().filter_map(|(n, at, m)| check_bad(n, *at, m).err()).collect();
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    let mut listed: Vec<&str> = BAD.iter().map(|(n, ..)| *n).collect();
    listed.sort();
    let mut files: Vec<String> = std::fs::read_dir(dir().join("bad"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    files.sort();
    assert_eq!(files, listed, "every file in tests/data/mesh/bad/ and no other is in BAD");
    assert!(BAD.len() >= 15);
}

/// Negative controls for `check_bad`: a good file, a wrong location and a wrong message fail it.
#[test]
fn the_bad_file_check_can_fail() {
    assert!(check_bad("../pyramid.obj", At::Line(1, 1), "").unwrap_err().contains("loaded without error"));
    assert!(check_bad("obj_nan.obj", At::Line(2, 4), "").unwrap_err().contains("not 2:4"));
    assert!(check_bad("ply_binary_nan.ply", At::AfterHeader(12), "").unwrap_err().contains("at byte"));
    assert!(check_bad("obj_nan.obj", At::Line(2, 5), "is not a number").unwrap_err().contains("want"));
}

#[test]
fn a_missing_mesh_file_names_it_and_the_field() {
    let e = load("no_such_mesh.ply", "").unwrap_err();
    let text = e.to_string();
    let want = format!(
        "{}:10:8: objects[0].file: cannot read mesh {}: ",
        scene_path().display(),
        dir().join("no_such_mesh.ply").display()
    );
    assert!(text.starts_with(&want), "{text}");
    assert!(matches!(e, SceneError::Invalid { .. }), "{e:?}");
}

/// `file` and `smooth` are checked in the scene file like every other key.
#[test]
fn file_and_smooth_are_checked_in_the_scene() {
    let scene = scene_path().display().to_string();
    let err = |text: &str| load_str(text, &scene_path()).unwrap_err().to_string();
    let no_file = format!("{HEAD}[[objects]]\ntype = \"mesh\"\nmaterial = \"m\"\n");
    assert_eq!(err(&no_file), format!("{scene}:7:1: objects[0].file: missing `file`"));
    let number = format!("{HEAD}[[objects]]\ntype = \"mesh\"\nmaterial = \"m\"\nfile = 3\n");
    assert!(err(&number).starts_with(&format!("{scene}:10:8: objects[0].file: must be a string")), "{}", err(&number));
    let e = load("pyramid.obj", "smooth = \"yes\"\n").unwrap_err().to_string();
    assert_eq!(e, format!("{scene}:11:10: objects[0].smooth: must be true or false"));
    let e = load("pyramid.obj", "segments = 3\n").unwrap_err().to_string();
    assert!(e.contains("objects[0]: a mesh takes no segments"), "{e}");
    // `smooth` belongs to meshes only.
    let sphere = format!(
        "{HEAD}[[objects]]\ntype = \"sphere\"\nmaterial = \"m\"\ncenter = [0, 0, 0]\nradius = 1\nsmooth = true\n"
    );
    assert!(err(&sphere).contains("a sphere takes no smooth (mesh objects do)"), "{}", err(&sphere));
}
