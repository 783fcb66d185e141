//! The NFF reader (`scene::nff`): the SPD's size-1 scenes load with the counts their files give,
//! a small hand-written file resolves to the scene built in code, cones get the segment count
//! the half-pixel rule asks for, and every kind of bad input is one error that names the file,
//! line, column and what is wrong. The last test loads every SPD file in tests/data/spd.

use std::f64::consts::PI;
use std::path::{Path, PathBuf};
use std::time::Instant;

use whitted::glam::{DMat3, DVec3};
use whitted::scene::nff::{self, MAX_CONE_SEGMENTS, MIN_CONE_SEGMENTS, cone_segments};
use whitted::scene::shapes;
use whitted::scene::*;

fn data(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data").join(rel)
}

fn load(path: &Path) -> Scene {
    load_file(path).unwrap_or_else(|e| panic!("{e}"))
}

fn with_segments(path: &Path, n: u32) -> Scene {
    load_file_with(path, &LoadOptions { segments: Some(n), ..Default::default() }).unwrap_or_else(|e| panic!("{e}"))
}

/// The SPD's background, view resolution and depth, which every SPD file shares.
#[track_caller]
fn spd_settings(s: &Scene) {
    assert_eq!(s.render.background, DVec3::new(0.078, 0.361, 0.753));
    assert_eq!((s.render.width, s.render.height, s.render.samples), (512, 512, 1));
    assert_eq!(s.render.max_depth, nff::MAX_DEPTH);
    assert_eq!(s.ambient, DVec3::ZERO);
    let share = PI * (1.0 / (s.lights.len() as f64).sqrt());
    for l in &s.lights {
        assert!(l.shadows);
        assert_eq!(l.radiance, DVec3::splat(share));
    }
}

/// Counted by hand from each file: its `s` lines; the triangles its polygons make (a `p n` or
/// `pp n` makes n - 2), plus 2 per cone segment at 16 segments; its `l` and `f` lines; its `c`
/// lines; and what its warnings say: teapot-1's four patches at the spout's tip (lines 163, 167, 171, 175) whose three vertices lie on a line.
#[test]
fn every_committed_spd_file_loads_with_the_counts_its_file_gives() {
    struct Counts {
        name: &'static str,
        spheres: usize,
        /// At 16 segments per cone.
        triangles: usize,
        lights: usize,
        materials: usize,
        cones: usize,
        warnings: &'static [&'static str],
    }
    let c = |name, spheres, triangles, lights, materials, cones, warnings| Counts {
        name,
        spheres,
        triangles,
        lights,
        materials,
        cones,
        warnings,
    };
    let expected = [
        c("balls-1", 10, 2, 3, 2, 0, &[]),
        // 145 quads and two 144-vertex gear outlines; the second f (T = 0.8) serves 2 outlines
        // and the 144 quads of their teeth's sides.
        c("gears-1", 0, 145 * 2 + 2 * 142, 5, 2, 0, &[]),
        c("mount-1", 4, 8, 1, 2, 0, &[]),
        // Each cylinder is 1.094 long with radius 0.0741, 14.8 radii: 4 stacks of at most 4
        // (`shapes::CONE_STACK_RADII`).
        c("rings-1", 30, 2 + 30 * 32 * 4, 3, 7, 30, &[]),
        c("teapot-1", 0, 56 - 4 + 2, 2, 3, 0, &[":163: dropped 4 object(s) with no area"]),
        c("tetra-1", 0, 4, 1, 1, 0, &[]),
        // The trunk and branches are 6.5 to 7 radii (of their wider end) long: 2 stacks each.
        c("tree-1", 3, 2 + 3 * 32 * 2, 7, 2, 3, &[]),
    ];
    let dir = data("spd");
    let mut on_disk: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| {
            let p = e.unwrap().path();
            (p.extension()? == "nff").then(|| p.file_stem().unwrap().to_string_lossy().into_owned())
        })
        .collect();
    on_disk.sort();
    assert_eq!(on_disk, expected.iter().map(|e| e.name).collect::<Vec<_>>());
    for Counts { name, spheres, triangles, lights, materials, cones, warnings } in expected {
        let s = with_segments(&dir.join(format!("{name}.nff")), 16);
        let got = (s.spheres.len(), s.triangles.len(), s.lights.len(), s.materials.len(), s.curved_shapes);
        assert_eq!(got, (spheres, triangles, lights, materials, cones), "{name}");
        spd_settings(&s);
        assert_eq!(s.planes.len(), 0, "{name}");
        assert_eq!(s.warnings.len(), warnings.len().min(1), "{name}: {:?}", s.warnings);
        for w in warnings {
            assert!(s.warnings[0].contains(w), "{name}: {:?} does not say {w}", s.warnings);
        }
    }
}

/// What each SPD picture needs from the mapping: the orientation the file gives (+z up in all
/// but tetra), the sphereflake's materials, the teapot's smooth normals.
#[test]
fn spd_scenes_resolve_their_views_and_materials() {
    let balls = load(&data("spd/balls-1.nff"));
    // from 2.1 1.3 1.7, at the origin, up +z: the image's up is +z tilted away from the eye,
    // and its right is level.
    let w = DVec3::new(2.1, 1.3, 1.7).normalize();
    assert!((balls.camera.w - w).length() < 1e-12);
    assert!((balls.camera.v.z - (1.0 - w.z * w.z).sqrt()).abs() < 1e-12);
    assert!(balls.camera.u.z.abs() < 1e-12);
    // A 45-degree view over the 512 pixels of the image's height.
    match balls.camera.projection {
        Projection::Pinhole { view_distance } => {
            assert!((view_distance - 256.0 / (22.5f64.to_radians()).tan()).abs() < 1e-9)
        }
        other => panic!("{other:?}"),
    }
    // f 1 0.75 0.33 0.8 0 100000 0 1: a matte floor; f 1 0.9 0.7 0.5 0.5 3.0827 0 1: the balls.
    let floor = balls.materials[0];
    assert_eq!(
        (floor.kind, floor.kd, floor.cd, floor.ka),
        (MaterialKind::Matte, 0.8, DVec3::new(1.0, 0.75, 0.33), 0.0)
    );
    let ball = balls.materials[1];
    assert_eq!(ball.kind, MaterialKind::Reflective);
    assert_eq!((ball.kd, ball.ks, ball.exp, ball.kr), (0.5, 0.5 / PI, 3.0827, 0.5));
    assert_eq!((ball.cs, ball.cr, ball.ka), (DVec3::ONE, DVec3::ONE, 0.0));
    assert!(balls.spheres.iter().all(|s| s.material == 1));

    let teapot = load(&data("spd/teapot-1.nff"));
    let smooth = teapot.triangles.iter().filter(|t| t.normals.is_some()).count();
    assert_eq!(smooth, 56 - 4);
    for t in teapot.triangles.iter().filter_map(|t| t.normals) {
        assert!(t.iter().all(|n| (n.length() - 1.0).abs() < 1e-12));
    }
    // The first f goes unused: the floor takes the second, the teapot the third.
    assert_eq!(teapot.triangles[0].material, 1);
    assert!(teapot.triangles[2..].iter().all(|t| t.material == 2));
}

/// The ear clipping of the L in small.nff, worked by hand: vertices 0..5 are (2,1) (1,1) (1,2)
/// (0,2) (0,0) (2,0) at z = 0, concave at 1.
fn l_triangles() -> Vec<[DVec3; 3]> {
    let p = |x: f64, y: f64| DVec3::new(x, y, 0.0);
    vec![
        [p(2.0, 0.0), p(2.0, 1.0), p(1.0, 1.0)],
        [p(1.0, 1.0), p(1.0, 2.0), p(0.0, 2.0)],
        [p(1.0, 1.0), p(0.0, 2.0), p(0.0, 0.0)],
        [p(1.0, 1.0), p(0.0, 0.0), p(2.0, 0.0)],
    ]
}

/// tests/data/nff/small.nff, built in code with the mapping docs/scene-format.md gives.
fn small_in_code() -> Scene {
    let (from, at, up) = (DVec3::new(0.0, -10.0, 2.0), DVec3::new(0.0, 0.0, 1.0), DVec3::new(0.0, 0.5, 1.0));
    let render = RenderSettings {
        width: 80,
        height: 60,
        max_depth: 4,
        background: DVec3::new(0.1, 0.2, 0.3),
        ..RenderSettings::default()
    };
    let pinhole = Projection::Pinhole { view_distance: 30.0 / 15f64.to_radians().tan() };
    let camera = Camera::new(pinhole, from, at, up, 1.0).unwrap();
    let mut s = Scene::new(render, camera);
    for (position, radiance) in [
        (DVec3::new(5.0, -5.0, 10.0), PI * DVec3::splat(1.0 / 2f64.sqrt())),
        (DVec3::new(-5.0, -5.0, 10.0), PI * DVec3::new(0.2, 0.4, 0.6)),
    ] {
        s.lights.push(Light { kind: LightKind::Point { position }, radiance, shadows: true });
    }
    let mut matte = Material::unlit(MaterialKind::Matte);
    matte.kd = 0.7;
    matte.cd = DVec3::new(0.9, 0.5, 0.1);
    let matte = s.add_material(matte);
    // `f ... 0.6 1.5`: T = 0.6, so the book's Transparent with kt = T and ior 1.5.
    let mut shiny = Material::unlit(MaterialKind::Transparent);
    (shiny.kd, shiny.cd, shiny.ks, shiny.exp, shiny.kr) = (0.4, DVec3::ONE, 0.5 / PI, 20.0, 0.5);
    (shiny.kt, shiny.ior) = (0.6, 1.5);
    let shiny = s.add_material(shiny);
    s.spheres.push(Sphere { center: DVec3::new(0.0, 0.0, 1.0), radius: 1.0, material: matte, casts_shadows: true });
    let tri = |v: [DVec3; 3], normals, material| Triangle { v, normals, material, casts_shadows: true };
    let q = |x: f64, y: f64| DVec3::new(x, y, 0.0);
    // The quad is convex: the fan from its first vertex.
    s.triangles.push(tri([q(-3.0, -3.0), q(3.0, -3.0), q(3.0, 3.0)], None, matte));
    s.triangles.push(tri([q(-3.0, -3.0), q(3.0, 3.0), q(-3.0, 3.0)], None, matte));
    for v in l_triangles() {
        s.triangles.push(tri(v, None, shiny));
    }
    s.triangles.push(tri(
        [DVec3::new(0.0, 0.0, 3.0), DVec3::new(1.0, 0.0, 3.0), DVec3::new(0.0, 1.0, 3.0)],
        Some([DVec3::Z, DVec3::new(1.0, 0.0, 1.0).normalize(), DVec3::new(0.0, 1.0, 1.0).normalize()]),
        shiny,
    ));
    // The cone is tessellated; the cylinder (equal radii) is the book's exact open cylinder.
    let pixel_angle = 2.0 * 15f64.to_radians().tan() / 60.0;
    let (base, r0, apex, r1) = (DVec3::new(2.0, 0.0, 0.0), 0.5, DVec3::new(2.0, 0.0, 2.0), 0.0);
    let mut out = Vec::new();
    shapes::cone(base, r0, apex, r1, cone_segments(from, pixel_angle, base, r0, apex, r1), &mut out);
    s.triangles.extend(out.into_iter().map(|(v, n)| tri(v, n, shiny)));
    s.quadrics.push(Quadric {
        kind: QuadricKind::Cylinder,
        base: DVec3::new(-2.0, 0.0, 0.0),
        axis: DVec3::Z,
        height: 2.0,
        radius: 0.25,
        material: shiny,
        casts_shadows: true,
    });
    s.curved_shapes = 2;
    s
}

#[test]
fn a_small_file_resolves_to_the_scene_built_in_code() {
    let got = load(&data("nff/small.nff"));
    let want = small_in_code();
    assert_eq!(got.render, want.render);
    assert_eq!(got.camera, want.camera);
    // The basis, checked against its geometry rather than Camera::new: looking along +y from
    // -y with up tilted toward -y, right is +x, and the image's up is the part of `up`
    // perpendicular to the view.
    let c = got.camera;
    assert_eq!(c.u, DVec3::X);
    let view = (DVec3::new(0.0, 0.0, 1.0) - DVec3::new(0.0, -10.0, 2.0)).normalize();
    assert!((c.w + view).length() < 1e-15);
    let up = DVec3::new(0.0, 0.5, 1.0);
    assert!((c.v - (up - up.dot(view) * view).normalize()).length() < 1e-15);
    // angle 30 spans the 60 pixels of the image's height.
    let Projection::Pinhole { view_distance } = c.projection else { panic!() };
    assert!(((30.0 * c.pixel_size / view_distance).atan().to_degrees() - 15.0).abs() < 1e-12);

    assert_eq!(got.ambient, DVec3::ZERO);
    assert_eq!(got.lights, want.lights);
    assert_eq!(got.materials, want.materials);
    assert_eq!(got.spheres, want.spheres);
    assert_eq!(got.triangles.len(), want.triangles.len());
    for (i, (g, w)) in got.triangles.iter().zip(&want.triangles).enumerate() {
        assert_eq!(g, w, "triangle {i}");
    }
    assert_eq!(got.curved_shapes, want.curved_shapes);
    assert_eq!(got.warnings, want.warnings);
    assert_eq!(got, want);

    // The L's triangles cover it: area 3, wound as the file winds it (+z).
    let l = &got.triangles[2..6];
    let area: f64 = l.iter().map(|t| 0.5 * t.double_area()).sum();
    assert!((area - 3.0).abs() < 1e-15, "{area}");
    assert!(l.iter().all(|t| (t.v[1] - t.v[0]).cross(t.v[2] - t.v[0]).z > 0.0));
}

/// The cone and cylinder of small.nff, tessellated (the cylinder only where the load asks for
/// segments: it is otherwise exact), lie on their true surfaces, with the normals of those
/// surfaces, checked from the geometry rather than against `shapes::cone`.
#[test]
fn cones_lie_on_their_surfaces_with_their_normals() {
    let s = load(&data("nff/small.nff"));
    assert_eq!(s.quadrics.len(), 1, "the cylinder is not the exact one");
    let cut = with_segments(&data("nff/small.nff"), 12);
    assert!(cut.quadrics.is_empty(), "segments left the cylinder exact");
    let stacks = |r: f64| whitted::scene::shapes::cone_stacks(2.0, r) as usize;
    assert_eq!(cut.triangles.len(), 7 + (2 * stacks(0.5) - 1) * 12 + 2 * stacks(0.25) * 12);
    let cones = &s.triangles[7..];
    assert!(cones.iter().all(|t| t.v.iter().all(|v| v.x > 1.0)), "a triangle of the cylinder");
    for (base, r0, r1, cones, segments) in [
        (DVec3::new(2.0, 0.0, 0.0), 0.5, 0.0, cones, None),
        (DVec3::new(-2.0, 0.0, 0.0), 0.25, 0.25, &cut.triangles[7..], Some(12)),
    ] {
        let mine: Vec<_> = cones.iter().filter(|t| (t.v[0].x - base.x).abs() < 1.0).collect();
        let segments = segments.unwrap_or_else(|| {
            cone_segments(
                DVec3::new(0.0, -10.0, 2.0),
                2.0 * 15f64.to_radians().tan() / 60.0,
                base,
                r0,
                base + 2.0 * DVec3::Z,
                r1,
            )
        });
        // A point at the apex leaves one triangle per segment in the last stack.
        let stacks = whitted::scene::shapes::cone_stacks(2.0, r0.max(r1)) as usize;
        let per = if r1 == 0.0 { 2 * stacks - 1 } else { 2 * stacks };
        assert_eq!(mine.len(), per * segments as usize);
        // The slant, from the base's rim to the apex's, in the plane of the axis.
        let slant = |radial: DVec3| 2.0 * DVec3::Z + (r1 - r0) * radial;
        for t in mine {
            let normals = t.normals.unwrap();
            for (p, n) in t.v.iter().zip(normals) {
                let h = (p.z - base.z) / 2.0;
                let off = *p - base - DVec3::Z * p.z;
                assert!((off.length() - (r0 + h * (r1 - r0))).abs() < 1e-12, "{p}");
                assert!((n.length() - 1.0).abs() < 1e-12);
                let radial = DVec3::new(n.x, n.y, 0.0).normalize();
                assert!(n.dot(slant(radial)).abs() < 1e-12, "{n} is not perpendicular to the slant");
                if off.length() > 0.0 {
                    assert!((radial - off.normalize()).length() < 1e-9, "{n} does not face out at {p}");
                }
            }
        }
    }
}

/// Ear clipping: the triangles of a concave outline cover exactly its area and wind as it does,
/// in any plane and either winding; a convex one is the fan from its first vertex; an outline
/// that crosses itself is reported.
#[test]
fn polygons_triangulate_into_their_own_area() {
    // A star of k points (concave at every inner vertex), like a gear's teeth.
    let star = |k: usize, inner: f64| -> Vec<DVec3> {
        (0..2 * k)
            .map(|i| {
                let phi = PI * i as f64 / k as f64;
                let r = if i % 2 == 0 { 1.0 } else { inner };
                DVec3::new(r * phi.cos(), r * phi.sin(), 0.0)
            })
            .collect()
    };
    let tilt = DMat3::from_axis_angle(DVec3::new(1.0, 2.0, 3.0).normalize(), 0.7);
    for (k, inner) in [(5, 0.4), (12, 0.8), (72, 0.9)] {
        let flat = star(k, inner);
        // Shoelace, in the star's own plane: 2k triangles (centre, outer, inner).
        let area = 0.5
            * (0..flat.len()).map(|i| flat[i].truncate().perp_dot(flat[(i + 1) % flat.len()].truncate())).sum::<f64>();
        for reversed in [false, true] {
            let mut p: Vec<DVec3> = flat.iter().map(|v| tilt * *v).collect();
            let mut normal = tilt * DVec3::Z;
            if reversed {
                p.reverse();
                normal = -normal;
            }
            let mut tris = Vec::new();
            assert!(shapes::triangulate_polygon(&p, &mut tris), "{k}");
            assert_eq!(tris.len(), p.len() - 2, "{k}");
            let mut sum = 0.0;
            for [a, b, c] in tris {
                let n = (p[b] - p[a]).cross(p[c] - p[a]);
                assert!(n.dot(normal) > 0.0, "{k} {reversed}: triangle {a} {b} {c} winds the wrong way");
                sum += 0.5 * n.length();
            }
            assert!((sum - area).abs() < 1e-12 * area, "{k} {reversed}: {sum} != {area}");
        }
    }
    let square = [DVec3::ZERO, DVec3::X, DVec3::new(1.0, 1.0, 0.0), DVec3::Y];
    let mut tris = Vec::new();
    assert!(shapes::triangulate_polygon(&square, &mut tris));
    assert_eq!(tris, [[0, 1, 2], [0, 2, 3]]);
    // Outlines that cross themselves: a bowtie, and a pentagram, whose every turn is to the
    // left but which goes round twice.
    let bowtie = [DVec3::ZERO, DVec3::new(2.0, 2.0, 0.0), DVec3::new(2.0, 0.0, 0.0), DVec3::Y];
    let pentagram: Vec<DVec3> =
        (0..5).map(|k| DVec3::new((0.8 * PI * k as f64).cos(), (0.8 * PI * k as f64).sin(), 0.0)).collect();
    for p in [&bowtie[..], &pentagram] {
        let mut tris = Vec::new();
        assert!(!shapes::triangulate_polygon(p, &mut tris), "{p:?}");
        assert_eq!(tris.len(), p.len() - 2);
    }
}

/// A cylinder of radius 1 about the z axis seen from `distance` beyond its surface, through
/// 512 pixels over 45 degrees.
fn segments_at(distance: f64, pixel_angle: f64) -> u32 {
    cone_segments(DVec3::new(distance + 1.0, 0.0, 0.5), pixel_angle, DVec3::ZERO, 1.0, DVec3::Z, 1.0)
}

#[test]
fn cone_segments_keep_the_outline_within_half_a_pixel() {
    let pixel_angle = 2.0 * 22.5f64.to_radians().tan() / 512.0;
    let sagitta = |n: u32| 1.0 - (PI / n as f64).cos();
    let mut inside_the_range = 0;
    for distance in [0.5, 1.0, 2.0, 5.0, 10.0, 30.0, 100.0, 1000.0] {
        let n = segments_at(distance, pixel_angle);
        let half_pixel = 0.5 * distance * pixel_angle;
        assert!((MIN_CONE_SEGMENTS..=MAX_CONE_SEGMENTS).contains(&n), "{distance}: {n}");
        if n > MIN_CONE_SEGMENTS && n < MAX_CONE_SEGMENTS {
            inside_the_range += 1;
            // Within half a pixel, and the fewest that are.
            assert!(sagitta(n) <= half_pixel, "{distance}: {n}");
            assert!(sagitta(n - 1) > half_pixel, "{distance}: {n} is not the fewest");
        }
    }
    assert!(inside_the_range >= 4);
    // Worked by hand: 10 units away one pixel spans 0.01618, so the sagitta may be 0.00809:
    // pi / acos(1 - 0.00809) = 24.7, so 25 segments.
    assert_eq!(segments_at(10.0, pixel_angle), 25);
    // Nearer needs more; far or thin gets the fewest; an eye inside gets the most.
    assert!(segments_at(2.0, pixel_angle) > segments_at(10.0, pixel_angle));
    assert_eq!(segments_at(1e6, pixel_angle), MIN_CONE_SEGMENTS);
    assert_eq!(
        cone_segments(DVec3::new(0.5, 0.0, 0.5), pixel_angle, DVec3::ZERO, 1.0, DVec3::Z, 1.0),
        MAX_CONE_SEGMENTS
    );
    assert_eq!(segments_at(1e-9, pixel_angle), MAX_CONE_SEGMENTS);
    // A cone is judged by its larger radius, from the nearest point of its axis.
    let cone = cone_segments(DVec3::new(11.0, 0.0, -3.0), pixel_angle, DVec3::ZERO, 1.0, DVec3::Z, 0.0);
    assert_eq!(cone, cone_segments(DVec3::new(11.0, 0.0, -3.0), pixel_angle, DVec3::ZERO, 1.0, DVec3::Z, 1.0));
    assert_eq!(cone, segments_at(130f64.sqrt() - 1.0, pixel_angle));
}

/// tree-1's cones (true cones: their radii differ), as the loader tessellates them, have the
/// counts the rule gives for each from the file's own view; `LoadOptions::segments` overrides
/// them. rings-1's cones are cylinders (equal radii): exact open cylinders, unless the load
/// gives segments, and then tessellated with that count.
#[test]
fn the_loader_uses_the_rule_and_the_override() {
    // (file, eye, half the vertical angle in degrees, polygons' triangles, cylinders).
    for (name, eye, half_angle, floor, cylinders) in [
        ("spd/tree-1.nff", DVec3::new(4.5, 0.4, 2.0), 22.5, 2, 0),
        ("spd/rings-1.nff", DVec3::new(-1.0, -2.61313, 0.5), 22.5, 2, 30),
    ] {
        let path = data(name);
        let text = std::fs::read_to_string(&path).unwrap();
        let pixel_angle = 2.0 * f64::to_radians(half_angle).tan() / 512.0;
        let (mut expected, mut expected_40, mut cones) = (floor, floor, 0);
        let words: Vec<&str> = text.split_whitespace().collect();
        for (i, _) in words.iter().enumerate().filter(|(_, w)| **w == "c") {
            let x: Vec<f64> = words[i + 1..i + 9].iter().map(|w| w.parse().unwrap()).collect();
            let (base, apex) = (DVec3::new(x[0], x[1], x[2]), DVec3::new(x[4], x[5], x[6]));
            let stacks = whitted::scene::shapes::cone_stacks((apex - base).length(), x[3].max(x[7]));
            if x[3] != x[7] {
                let n = cone_segments(eye, pixel_angle, base, x[3], apex, x[7]);
                expected += 2 * (n * stacks) as usize;
            }
            expected_40 += 2 * 40 * stacks as usize;
            cones += 1;
        }
        let s = load(&path);
        assert_eq!((s.triangles.len(), s.quadrics.len()), (expected, cylinders), "{name}");
        assert!(s.quadrics.iter().all(|q| q.kind == QuadricKind::Cylinder), "{name}");
        assert_eq!(s.curved_shapes, cones, "{name}");
        let cut = with_segments(&path, 40);
        assert_eq!((cut.triangles.len(), cut.quadrics.len()), (expected_40, 0), "{name}");
    }
    // A cylinder 8 radii long is cut in two; one 4 radii long is not; a needle is capped.
    assert_eq!(whitted::scene::shapes::cone_stacks(8.0, 1.0), 2);
    assert_eq!(whitted::scene::shapes::cone_stacks(3.99, 1.0), 1);
    assert_eq!(whitted::scene::shapes::cone_stacks(1e9, 1.0), whitted::scene::shapes::MAX_CONE_STACKS);
}

/// Each file in tests/data/nff/bad: the line and column, the field, and words the message must
/// hold. Every file there must be listed.
#[test]
fn bad_input_is_one_error_that_names_file_line_and_what_is_wrong() {
    let cases: &[(&str, usize, usize, &str, &[&str])] = &[
        ("angle_out_of_range", 5, 7, "v.angle", &["between 0 and 180", "180"]),
        ("at_equals_from", 1, 1, "v.at", &["at equals from"]),
        ("cone_without_axis", 10, 1, "c", &["base and apex coincide"]),
        ("extra_vertex", 14, 1, "p", &["the number `1`", "`p` at line 10", "3 numbers"]),
        ("huge_vertex_count", 10, 3, "p", &["4000000000", "4096"]),
        ("infinite", 10, 3, "l", &["finite", "1e999"]),
        ("light_colour_cut_short", 11, 1, "l.color", &["colour blue", "found `s`"]),
        ("missing_view", 1, 1, "v", &["no view"]),
        ("nan", 10, 9, "s.radius", &["finite", "nan"]),
        ("negative_colour", 10, 7, "b", &["must not be negative", "-0.2"]),
        ("negative_cone_radius", 10, 19, "c.apex_radius", &["negative apex_radius", "-0.1", "two-sided"]),
        ("negative_kd", 10, 9, "f.Kd", &["Kd must not be negative", "-0.5"]),
        ("negative_radius", 10, 9, "s.radius", &["negative radius", "-1"]),
        ("no_material", 6, 1, "s", &["no material", "`f`"]),
        ("not_a_number", 10, 7, "s", &["center z", "`zero`"]),
        ("object_before_view", 3, 1, "s", &["before the view"]),
        // Found by tests/suite/fuzz.rs: the reader indexed past the last word looking for the normal.
        ("patch_ends_before_normal", 13, 6, "pp", &["the file ends where vertex 3's normal x should be"]),
        ("polygon_two_vertices", 10, 3, "p", &["at least 3 vertices", "got 2"]),
        ("second_view", 10, 1, "v", &["second view", "line 1"]),
        ("shine_zero_with_ks", 10, 17, "f.Shine", &["must be positive where Ks > 0"]),
        ("too_few_numbers", 11, 1, "s.radius", &["sphere's radius", "found `s`"]),
        ("too_many_numbers", 10, 11, "s", &["unexpected `2`", "4 numbers"]),
        ("truncated_at_end", 13, 1, "pp", &["file ends after 2 of the 3 vertices", "line 10"]),
        ("truncated_polygon", 14, 1, "p", &["declares 4 vertices, but only 3 follow", "found `f`"]),
        ("unknown_entity", 11, 1, "", &["unknown entity `t`"]),
        ("up_parallel_to_view", 1, 1, "v.up", &["parallel"]),
        ("vertex_count_not_a_number", 10, 3, "p", &["vertex count", "`four`"]),
        ("view_key_too_many_numbers", 2, 12, "v.from", &["unexpected `1` after `from`", "3 numbers"]),
        ("view_key_twice", 4, 1, "v.from", &["given twice", "line 2"]),
        ("view_without_angle", 1, 1, "v.angle", &["no `angle`", "`f`"]),
        ("zero_normal", 12, 7, "pp", &["vertex 2's normal is the zero vector"]),
        ("zero_resolution", 6, 16, "v.resolution", &["y resolution", "1..=16384", "got 0"]),
        ("zero_up", 1, 1, "v.up", &["zero vector"]),
    ];
    let dir = data("nff/bad");
    let mut on_disk: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path().file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    on_disk.sort();
    assert_eq!(on_disk, cases.iter().map(|c| c.0.to_string()).collect::<Vec<_>>());
    assert!(cases.len() >= 15);
    for &(name, line, col, field, words) in cases {
        let path = dir.join(format!("{name}.nff"));
        let e = match load_file(&path) {
            Ok(_) => panic!("{name}: loaded without error"),
            Err(e) => e,
        };
        let msg = e.to_string();
        let SceneError::Invalid { path: p, line: l, col: c, field: f, message } = &e else { panic!("{name}: {msg}") };
        assert_eq!((p, *l, *c, f.as_str()), (&path, line, col, field), "{name}: {msg}");
        let prefix = format!("{}:{line}:{col}: ", path.display());
        assert!(msg.starts_with(&prefix), "{name}: {msg}");
        for w in words {
            assert!(message.contains(w), "{name}: the message does not say `{w}`: {msg}");
        }
        assert!(!msg.contains('\n'), "{name}: not one line: {msg}");
    }
}

/// Degenerate input that is not wrong enough to stop the load: one warning per kind, naming
/// how many and the line of the first; the objects with no area are gone.
#[test]
fn degenerate_objects_are_dropped_with_one_warning_each() {
    let text = "v\nfrom 0 0 5\nat 0 0 0\nup 0 1 0\nangle 45\nf 1 1 1 1 0 1 0 1\n\
                s 0 0 0 0\n\
                p 3\n0 0 0\n1 1 1\n2 2 2\n\
                c 0 0 0 0 0 1 0 0\n\
                p 4\n0 0 0\n2 2 0\n2 0 0\n0 1 0\n\
                p 4\n0 0 0\n2 2 0\n2 0 0\n0 1 0\n\
                s 0 0 0 1\n";
    let s = load_str(text, Path::new("w.nff")).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!((s.spheres.len(), s.triangles.len(), s.curved_shapes), (1, 4, 1));
    let expected = [
        "w.nff:8: dropped 2 object(s) with no area",
        "w.nff:13: 2 polygon(s) cross themselves",
        "dropped 1 zero-radius sphere(s) of 2",
    ];
    assert_eq!(s.warnings.len(), expected.len(), "{:?}", s.warnings);
    for (w, e) in s.warnings.iter().zip(expected) {
        assert!(w.starts_with(e) || w.contains(e), "{w} does not say {e}");
    }
}

/// NFF is read where the name ends in `.nff`, in any case, by `load_str` too; anything else is
/// TOML.
#[test]
fn the_extension_picks_the_format() {
    let text = std::fs::read_to_string(data("spd/tetra-1.nff")).unwrap();
    for name in ["a.nff", "A.NFF", "dir.toml/b.Nff"] {
        assert_eq!(load_str(&text, Path::new(name)).unwrap().triangles.len(), 4, "{name}");
    }
    for name in ["a.toml", "a", "nff"] {
        assert!(load_str(&text, Path::new(name)).is_err(), "{name} read as NFF");
    }
}

/// Every SPD file the repository carries (tests/data/spd: the seven scenes at size 1, and at
/// sizes 2 and 3 in `larger/`, but for gears-3, 623 KB), with the load time of each.
#[test]
fn every_spd_file_in_the_repository_loads() {
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/spd");
    let mut files: Vec<PathBuf> = Vec::new();
    for dir in [data.clone(), data.join("larger")] {
        let entries = std::fs::read_dir(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
        files.extend(entries.map(|e| e.unwrap().path()).filter(|p| p.extension().is_some_and(|e| e == "nff")));
    }
    files.sort();
    assert_eq!(files.len(), 20, "{files:?}");
    for path in &files {
        let start = Instant::now();
        let s = load(path);
        let took = start.elapsed();
        let name = path.file_stem().unwrap().to_string_lossy();
        println!(
            "{name:>10}: {:>8.1} ms, {:>6} spheres, {:>7} triangles, {} lights, {} materials",
            took.as_secs_f64() * 1e3,
            s.spheres.len(),
            s.triangles.len(),
            s.lights.len(),
            s.materials.len()
        );
        spd_settings(&s);
        assert!(s.object_count() > 0, "{name}");
        for w in &s.warnings {
            let expected = match &*name {
                "teapot-1" => "dropped 4 object(s) with no area",
                _ => "no warning",
            };
            assert!(w.contains(expected), "{name}: {w}");
        }
    }
    // The SPD's sizes: a sphereflake of size n has sum_{k=0..n} 9^k spheres, a Sierpinski
    // tetrahedron of size n has 4^(n-1) tetrahedra of 4 faces.
    let at = |name: &str| load(&data.join("larger").join(format!("{name}.nff")));
    assert_eq!(at("balls-3").spheres.len(), 1 + 9 + 81 + 729);
    assert_eq!(at("tetra-3").triangles.len(), 4 * 4usize.pow(3 - 1));
}

/// `--spd-rays`: a transmitter with `Ks = 0` (as gears' glass is) spawns no reflected ray by
/// default, since it would carry no light; with `LoadOptions::spd_rays` it spawns one at every
/// transmitting hit, weighted 2^-40, as the tracer behind the SPD's published counts does, and
/// the image stays the same to a part in 1e9. Control: the default spawns none.
#[test]
fn spd_rays_spawn_the_reflection_at_every_transmitting_hit() {
    let text = "v\nfrom 0 0 5\nat 0 0 0\nup 0 1 0\nangle 30\nhither 1\nresolution 16 16\nb 0.2 0.3 0.4\nl 2 4 4\n\
                f 0.9 0.9 0.9 0.2 0 100000 0.8 1.1\ns 0 0 0 1\nf 1 0 0 1 0 0 0 0\np 4\n-3 -3 -2\n3 -3 -2\n3 3 -2\n-3 3 -2\n";
    let load = |spd_rays| {
        let options = LoadOptions { spd_rays, ..Default::default() };
        whitted::scene::load_str_with(text, Path::new("t.nff"), &options).unwrap_or_else(|e| panic!("{e}"))
    };
    let (plain, spd) = (load(false), load(true));
    assert_eq!(plain.materials[0].kr, 0.0);
    assert!(spd.materials[0].kr > 0.0 && spd.materials[0].kr < 1e-11, "{:?}", spd.materials[0]);
    for b in crate::common::backends() {
        let (a, ca) = crate::common::render(b, &plain);
        let (c, cc) = crate::common::render(b, &spd);
        assert!(ca.refracted > 0 && ca.reflected == 0, "{}: {ca:?}", b.name());
        assert_eq!(cc.reflected, cc.refracted, "{}: every transmitting hit reflects too: {cc:?}", b.name());
        crate::common::compare_images(&c, &a, 1e-9, 0.0).unwrap_or_else(|e| panic!("{}: {e}", b.name()));
    }
}
