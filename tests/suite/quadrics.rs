//! Exact cylinders and disks (`scene::Quadric`), loaded from the scene format and rendered on
//! every back end: they cover exactly the pixels their true outline covers, a solid cylinder is
//! three of them, `segments` still tessellates, and a transparent open one is warned about.

use std::path::Path;

use glam::DVec3;
use whitted::camera::primary_ray;
use whitted::scene::{LoadOptions, QuadricKind, Scene, load_str, load_str_with};

use crate::common::{Backend, backends, render, rgb};

/// A 64x64 orthographic view down -z (one unit per pixel) of `object`, emissive white on black,
/// depth 0.
fn view_of(object: &str) -> String {
    format!(
        r#"
[render]
width = 64
height = 64
max_depth = 0
background = [0.0, 0.0, 0.0]

[camera]
type = "orthographic"
eye = [0.0, 0.0, 50.0]
look_at = [0.0, 0.0, 0.0]

[materials.white]
type = "emissive"
ls = 1.0
ce = [1.0, 1.0, 1.0]

[[objects]]
{object}
material = "white"
"#
    )
}

fn load(text: &str) -> Scene {
    load_str(text, Path::new("quadric.toml")).unwrap_or_else(|e| panic!("{e}"))
}

/// Pixels whose centre ray's footprint `inside` says the outline covers but the render leaves
/// black, or the other way round, leaving out those within `margin` of the outline (`inside`
/// returns a signed distance: positive inside).
fn wrong_pixels(b: Backend, s: &Scene, inside: impl Fn(f64, f64) -> f64, margin: f64) -> (usize, usize) {
    let (film, _) = render(b, s);
    let (w, h) = (s.render.width, s.render.height);
    let (mut wrong, mut covered) = (0, 0);
    for y in 0..h {
        for x in 0..w {
            let o = primary_ray(&s.camera, w, h, x, y, 0.5, 0.5).o;
            let d = inside(o.x, o.y);
            if d.abs() < margin {
                continue;
            }
            let lit = rgb(film.get(x, y)) == DVec3::ONE;
            covered += lit as usize;
            wrong += (lit != (d > 0.0)) as usize;
        }
    }
    (wrong, covered)
}

/// A disk face on covers the pixel centres inside its circle, and only those (a circle of radius
/// 20.3 about (0.37, 0.11): about 1300 pixels, some 130 of them within a pixel of the rim).
/// Negative control: the same disk as 12 segments misses pixels along the rim.
#[test]
fn a_disk_face_on_covers_the_pixel_centres_inside_its_circle() {
    let disk = r#"type = "disk"
center = [0.37, 0.11, 0.0]
normal = [0.0, 0.0, 1.0]
radius = 20.3"#;
    let exact = load(&view_of(disk));
    assert_eq!((exact.quadrics.len(), exact.triangles.len()), (1, 0));
    let circle = |x: f64, y: f64| 20.3 - ((x - 0.37).powi(2) + (y - 0.11).powi(2)).sqrt();
    let polygon = load(&view_of(&format!("{disk}\nsegments = 12")));
    assert_eq!((polygon.quadrics.len(), polygon.triangles.len()), (0, 12));
    for b in backends() {
        let (wrong, covered) = wrong_pixels(b, &exact, circle, 1e-6);
        assert_eq!(wrong, 0, "{}: {wrong} pixels wrong of {covered} covered", b.name());
        assert!(covered > 1250, "{}: {covered}", b.name());
        let (wrong, _) = wrong_pixels(b, &polygon, circle, 1e-6);
        assert!(wrong > 10, "{}: negative control: the 12-gon covers the circle ({wrong} wrong)", b.name());
    }
}

/// A cylinder seen side on, turned 30 degrees in the image plane and moved, covers the rectangle
/// of its outline (2 r across its axis, y0..y1 along it). Negative control: five segments, whose
/// outline reaches r on one side and r cos 36 degrees on the other, seen this way.
#[test]
fn a_cylinder_side_on_covers_its_outline() {
    let cylinder = r#"type = "cylinder"
y0 = -15.0
y1 = 12.0
radius = 8.7
transform = { rotate_z = 30.0, translate = [1.3, -0.4, 0.0] }"#;
    let exact = load(&view_of(cylinder));
    assert_eq!((exact.quadrics.len(), exact.triangles.len()), (1, 0));
    let q = exact.quadrics[0];
    assert_eq!(q.kind, QuadricKind::Cylinder);
    let (c, s) = (30f64.to_radians().cos(), 30f64.to_radians().sin());
    assert!((q.axis - DVec3::new(-s, c, 0.0)).length() < 1e-15, "{:?}", q.axis);
    // Signed distance inside the rectangle: across the axis and along it.
    let outline = |x: f64, y: f64| {
        let (px, py) = (x - 1.3, y + 0.4);
        let along = -s * px + c * py;
        let across = (c * px + s * py).abs();
        (8.7 - across).min(along + 15.0).min(12.0 - along)
    };
    let pentagon = load(&view_of(&format!("{cylinder}\nsegments = 5")));
    for b in backends() {
        let (wrong, covered) = wrong_pixels(b, &exact, outline, 1e-6);
        assert_eq!(wrong, 0, "{}: {wrong} pixels wrong of {covered} covered", b.name());
        assert!(covered > 400, "{}: {covered}", b.name());
        let (wrong, _) = wrong_pixels(b, &pentagon, outline, 1e-6);
        assert!(wrong > 10, "{}: negative control: five segments cover the outline ({wrong} wrong)", b.name());
    }
}

/// A solid cylinder is its side and two caps facing out, placed by the transform; `segments`
/// (on the object, or for every object through `LoadOptions::segments`) tessellates it instead.
#[test]
fn a_solid_cylinder_loads_as_three_quadrics_unless_tessellated() {
    let solid = r#"type = "cylinder"
y0 = 1.0
y1 = 3.0
radius = 0.5
solid = true
transform = { scale = 2.0, translate = [0.0, 0.0, -4.0] }"#;
    let s = load(&view_of(solid));
    let kinds: Vec<QuadricKind> = s.quadrics.iter().map(|q| q.kind).collect();
    assert_eq!(kinds, [QuadricKind::Cylinder, QuadricKind::Disk, QuadricKind::Disk]);
    let (side, bottom, top) = (s.quadrics[0], s.quadrics[1], s.quadrics[2]);
    assert_eq!((side.base, side.height, side.radius), (DVec3::new(0.0, 2.0, -4.0), 4.0, 1.0));
    assert_eq!((bottom.base, bottom.axis), (DVec3::new(0.0, 2.0, -4.0), DVec3::NEG_Y));
    assert_eq!((top.base, top.axis), (DVec3::new(0.0, 6.0, -4.0), DVec3::Y));
    assert!(s.triangles.is_empty() && s.curved_shapes == 1);
    let tessellated =
        load_str_with(&view_of(solid), Path::new("q.toml"), &LoadOptions { segments: Some(8), spd_rays: false })
            .unwrap();
    assert_eq!((tessellated.quadrics.len(), tessellated.triangles.len()), (0, 16 + 2 * 8));
    let own = load(&view_of(&format!("{solid}\nsegments = 5")));
    assert_eq!((own.quadrics.len(), own.triangles.len()), (0, 10 + 2 * 5));
}

/// A transparent open cylinder or disk is not closed, and the loader says so, naming it; a solid
/// one is closed and loads quietly.
#[test]
fn a_transparent_open_cylinder_is_warned_about() {
    let glass = |object: &str| {
        view_of(object).replace("type = \"emissive\"\nls = 1.0\nce = [1.0, 1.0, 1.0]", "type = \"transparent\"")
    };
    let open = load(&glass("type = \"cylinder\"\ny0 = 0.0\ny1 = 1.0\nradius = 1.0"));
    assert_eq!(open.warnings.len(), 1, "{:?}", open.warnings);
    assert!(open.warnings[0].contains("objects[0]") && open.warnings[0].contains("not closed"), "{:?}", open.warnings);
    let disk = load(&glass("type = \"disk\"\ncenter = [0.0, 0.0, 0.0]\nnormal = [0.0, 1.0, 0.0]\nradius = 1.0"));
    assert_eq!(disk.warnings.len(), 1, "{:?}", disk.warnings);
    let solid = load(&glass("type = \"cylinder\"\ny0 = 0.0\ny1 = 1.0\nradius = 1.0\nsolid = true"));
    assert!(solid.warnings.is_empty(), "{:?}", solid.warnings);
}
