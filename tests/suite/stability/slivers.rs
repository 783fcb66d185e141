//! Degenerate and sliver triangles.

use super::*;

/// A 65x33 pinhole camera at `eye` whose centre row (py = 16, where yv = 0 exactly) holds rays in
/// the plane through `eye`, `p` and `q`: each crosses the line pq, and those of the middle ~41
/// columns cross it between p and q. So one image aims 41 rays exactly (to rounding) at points
/// of the segment. With p = q it is aimed at the point only (centre pixel).
fn row_camera(eye: DVec3, p: DVec3, q: DVec3) -> whitted::scene::Camera {
    let mid = 0.5 * (p + q);
    let w = (eye - mid).normalize();
    let n = (p - eye).cross(q - eye);
    let up = if n.length_squared() > 0.0 { n.normalize() } else { up_for(w) };
    let mut cam = camera(Projection::Pinhole { view_distance: 1.0 }, eye, mid, up, 1.0);
    let xv = |x: DVec3| (x - eye).dot(cam.u) / -(x - eye).dot(cam.w);
    let span = xv(p).abs().max(xv(q).abs());
    cam.pixel_size = if span > 0.0 { span / 20.0 } else { 1e-6 };
    cam
}

/// The images that aim rays at triangle `v`: from two random eyes around it, a row across its
/// longest edge and a row across its medial segment parallel to that edge (halfway inside a
/// sliver); and a 3x3 image whose centre ray runs along the longest edge's own line, from
/// beyond one end. Each is (camera, width, height).
fn cameras_at(v: [DVec3; 3], rng: &mut Rng) -> Vec<(whitted::scene::Camera, u32, u32)> {
    let (i, j) = [(0, 1), (1, 2), (2, 0)]
        .into_iter()
        .max_by(|a, b| (v[a.1] - v[a.0]).length_squared().total_cmp(&(v[b.1] - v[b.0]).length_squared()))
        .unwrap();
    let k = 3 - i - j;
    let (mi, mj) = (0.5 * (v[i] + v[k]), 0.5 * (v[j] + v[k]));
    let len = (v[j] - v[i]).length().max(1e-3);
    let centre = (v[0] + v[1] + v[2]) / 3.0;
    let mut out = Vec::new();
    for _ in 0..2 {
        let eye = centre + 2.0 * len * rng.unit_vector();
        out.push((row_camera(eye, v[i], v[j]), 65, 33));
        out.push((row_camera(eye, mi, mj), 65, 33));
    }
    if v[i] != v[j] {
        let eye = v[i] - (v[j] - v[i]);
        let w = (eye - v[j]).normalize();
        out.push((camera(Projection::Pinhole { view_distance: 1.0 }, eye, v[j], up_for(w), 1e-6), 3, 3));
    }
    out
}

const DEGENERATE_BACKGROUND: [f32; 3] = [0.1, 0.2, 0.3];

/// A scene of the given triangles, lit and shaded so that any hit shows (or comes out NaN,
/// which `render` rejects): matte green with ambient 1, a point light with shadows.
fn lit_triangles(cam: whitted::scene::Camera, width: u32, height: u32, tris: &[[DVec3; 3]]) -> Scene {
    let mut s = scene(width, height, cam);
    s.render.background = rgb(DEGENERATE_BACKGROUND);
    s.ambient = DVec3::ONE;
    s.lights.push(point_light(DVec3::new(5.0, 5.0, 5.0), DVec3::ONE, true));
    let m = s.add_material(matte(0.5, 0.5, DVec3::new(0.0, 1.0, 0.0)));
    s.triangles.extend(tris.iter().map(|&v| triangle(v, m)));
    s
}

/// Zero-area triangles, built in code (the loader drops them), rendered on both back ends with
/// rays aimed exactly at them: rows of rays across every one and rays along their own lines
/// (`cameras_at`). They are never hit: every pixel is the background, exactly, and no eye ray
/// counts a hit; the packer leaves them out. (Before it did, lavapipe hit them in these images:
/// once rounded to f32 relative to the eye their vertices are not exactly collinear, and the
/// NaN normal packed for them gave 1 to 50 NaN samples per image.) Negative control: a triangle
/// made from one of them by moving a vertex off the line by 5% of its length shows in the same
/// kind of image.
#[test]
fn zero_area_triangles_are_never_visible() {
    let zero = zero_area_triangles();
    for v in &zero {
        assert_eq!(
            whitted::scene::Triangle { v: *v, normals: None, material: 0, casts_shadows: true }.double_area(),
            0.0
        );
    }
    // The packer leaves them out (their f64 normal is NaN) and packs the rest.
    let fat = [DVec3::ZERO, DVec3::X, DVec3::Y];
    let mut tris = zero.clone();
    tris.insert(5, fat);
    let packed = whitted::gpu::pack::pack(&lit_triangles(row_camera(DVec3::Z, DVec3::X, DVec3::Y), 4, 4, &tris));
    assert_eq!(packed.settings.num_triangles, 1, "only the one triangle with an area is packed");
    assert_eq!(packed.triangles[0].ng, [0.0, 0.0, 1.0]);
    for b in backends() {
        let mut rng = Rng(21);
        let mut images = 0;
        for &v in &zero {
            for (cam, width, height) in cameras_at(v, &mut rng) {
                let s = lit_triangles(cam, width, height, &zero);
                let (film, counts) = render(b, &s);
                images += 1;
                let shown = film.pixels.iter().position(|&p| p != DEGENERATE_BACKGROUND);
                assert!(
                    shown.is_none() && counts.eye_hits == 0,
                    "{}: aimed at {v:?}: pixel {shown:?} = {:?}, {counts:?}",
                    b.name(),
                    shown.map(|i| film.pixels[i])
                );
            }
        }
        eprintln!("{}: {images} images aimed at zero-area triangles", b.name());

        // Negative control.
        let [p, q, r] = zero[4];
        let fat = [p, q, r + 0.05 * (r - p).length() * (r - p).any_orthonormal_vector()];
        let (cam, width, height) = cameras_at(fat, &mut rng)[1];
        let (film, counts) = render(b, &lit_triangles(cam, width, height, &[fat]));
        let shown = film.pixels.iter().filter(|&&p| p != DEGENERATE_BACKGROUND).count();
        assert!(shown > 20 && counts.eye_hits == shown as u64, "{}: negative control: {shown} pixels", b.name());
    }
}

/// Whether the f32 kernel must hit triangle `v` where a medial row from `eye` aims: those rays
/// cross it halfway between its long edge and the opposite vertex, d = (its height over the
/// long edge) / 2 from either, while the kernel's eye-relative f32 vertices and rays are off by
/// about r 2^-24 per coordinate (r the farthest vertex from the eye) and the watertight test's
/// edge functions by a few roundings more. With d above 8 r 2^-24 the sign of every edge
/// function along the row is certain.
fn medial_row_is_robust(v: [DVec3; 3], eye: DVec3) -> bool {
    let edge = [(0, 1), (1, 2), (2, 0)].into_iter().map(|(a, b)| (v[b] - v[a]).length()).fold(0.0, f64::max);
    let height = (v[1] - v[0]).cross(v[2] - v[0]).length() / edge;
    let r = v.iter().map(|p| (*p - eye).length()).fold(0.0, f64::max);
    height / 2.0 > 8.0 * r * f32::EPSILON as f64 / 2.0
}

/// The rays of the centre row of `s`'s image that hit its triangle in f64 with both neighbours
/// hitting too: at least a pixel from either end of the segment the row crosses.
fn interior_row_hits(s: &Scene) -> u64 {
    let (w, h) = (s.render.width, s.render.height);
    let hit = |px: u32| {
        let ray = whitted::camera::primary_ray(&s.camera, w, h, px, h / 2, 0.5, 0.5);
        whitted::cpu::intersect::triangle(&s.triangles[0], &ray, whitted::cpu::intersect::T_MAX).is_some()
    };
    let row: Vec<bool> = (0..w).map(hit).collect();
    row.windows(3).filter(|n| n.iter().all(|&x| x)).count() as u64
}

/// `s` with its triangle moved in its own plane, perpendicular to its longest edge, by twice its
/// height (away from the opposite vertex): the medial row then passes 1.5 heights beside it.
fn moved_off_its_medial_row(s: &Scene) -> Scene {
    let v = s.triangles[0].v;
    let (a, b) = [(0, 1), (1, 2), (2, 0)]
        .into_iter()
        .max_by(|x, y| (v[x.1] - v[x.0]).length().total_cmp(&(v[y.1] - v[y.0]).length()))
        .unwrap();
    let apex = v[3 - a - b];
    let along = (v[b] - v[a]).normalize();
    let to_apex = apex - v[a];
    let across = to_apex - to_apex.dot(along) * along;
    let mut out = s.clone();
    out.triangles[0].v = v.map(|p| p - 2.0 * across);
    out
}

/// Slivers (long and thin, needles, nearly collinear off every axis; heights 1e-4 down to
/// 1e-20, at the origin and 1e4 away), each alone, reflective and glossy, lit by a point and a
/// directional light with shadows, depth 2, hit by the rays of `cameras_at` (rows across the
/// longest edge and halfway inside the sliver, and along the edge's line): every pixel finite
/// (`render` checks samples and pixels), on both back ends, and where the medial row is robust
/// (`medial_row_is_robust`) it hits the sliver. Negative control: with the sliver moved off the
/// row by twice its height, that check fails.
#[test]
fn sliver_triangles_render_finite() {
    for b in backends() {
        let mut rng = Rng(22);
        let (mut images, mut hits, mut packed, mut with_area, mut thickest) = (0, 0, 0, 0, Vec::new());
        for height in [1e-4, 1e-6, 1e-10, 1e-14, 1e-16, 1e-20] {
            for offset in [DVec3::ZERO, DVec3::new(1e4, -2e3, 5e2)] {
                for v in whitted::fixtures::sliver_triangles(height) {
                    let v = v.map(|p| p + offset);
                    for (i, (cam, w, h)) in cameras_at(v, &mut rng).into_iter().enumerate() {
                        let mut s = scene(w, h, cam);
                        s.render.max_depth = 2;
                        s.render.background = DVec3::new(0.1, 0.2, 0.3);
                        s.ambient = DVec3::splat(0.5);
                        s.lights.push(point_light(v[0] + DVec3::new(1.0, 3.0, 2.0), DVec3::ONE, true));
                        s.lights.push(Light {
                            kind: LightKind::Directional { direction: DVec3::new(0.2, 1.0, -0.4).normalize() },
                            radiance: DVec3::ONE,
                            shadows: true,
                        });
                        let m = s.add_material(reflective(
                            phong(0.2, 0.6, DVec3::new(0.9, 0.5, 0.1), 0.3, DVec3::ONE, 10.0),
                            0.5,
                            DVec3::ONE,
                        ));
                        s.triangles.push(triangle(v, m));
                        packed += whitted::gpu::pack::pack(&s).settings.num_triangles;
                        // Moved 1e4 away, the thinnest become exactly collinear in f64 too.
                        with_area += (s.triangles[0].double_area() > 0.0) as u32;
                        let (_, counts) = render(b, &s);
                        images += 1;
                        hits += counts.eye_hits;
                        // Images 1 and 3 aim the row across the sliver's medial segment.
                        if (i == 1 || i == 3) && medial_row_is_robust(v, s.camera.eye) {
                            let interior = interior_row_hits(&s);
                            thickest.push((counts.eye_hits, interior));
                            if thickest.len() == 1 {
                                // Negative control: the sliver moved in its plane, across its
                                // longest edge, by twice its height, so that the row passes
                                // beside it: a triangle test fatter than the sliver would still
                                // count the row's hits.
                                let moved = moved_off_its_medial_row(&s);
                                assert_eq!(interior_row_hits(&moved), 0, "the moved sliver still meets the row in f64");
                                let got = render(b, &moved).1.eye_hits;
                                assert!(got < interior, "negative control: {got} hits on a sliver moved off the row");
                            }
                        }
                    }
                }
            }
        }
        eprintln!("{}: {hits} eye rays hit slivers in {images} images ({with_area} with an area in f64)", b.name());
        assert_eq!(packed, with_area, "every sliver with an f64 normal is packed");
        assert!(with_area >= images / 2, "{with_area} of {images} slivers have an area in f64");
        // Where the medial row is robust (`medial_row_is_robust`), every ray of the row that is a
        // whole pixel (1/20 of the segment) from both of its ends hits, on both back ends.
        // Thinner slivers may vanish in f32; for them the test asks only that every hit that is
        // made shades to a finite value.
        assert!(thickest.len() >= 4, "only {} robust medial rows", thickest.len());
        for &(hits, interior) in &thickest {
            assert!(interior >= 30, "the medial row aims only {interior} rays well inside the sliver");
            assert!(hits >= interior, "{}: a medial row across a 1e-6 sliver: {thickest:?} (hits, interior)", b.name());
        }
    }
}
