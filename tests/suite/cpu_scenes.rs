//! Every scene in `scenes/` renders with the CPU reference at 64x64: every pixel finite, one eye
//! ray per pixel and no non-finite sample; and each pixel shows the object the scene file puts
//! there. For that, every object gets a colour of its own (ambient only, no lights, depth 0), and
//! a brute-force f64 intersection written here, independent of `cpu::intersect`, says which
//! object each pixel centre's ray meets first.

use std::path::{Path, PathBuf};

use glam::DVec3;
use whitted::film::Film;
use whitted::scene::{Material, MaterialKind, SamplerKind, Scene, load_file};

fn scene_files() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    whitted::scene::scene_files(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
}

const SIZE: u32 = 64;
/// The background of the coded render: a colour no object code has (codes are multiples of 1/16).
const BACKGROUND: [f32; 3] = [0.03, 0.03, 0.03];

/// Object `i`'s colour: three multiples of 1/16 in [1/16, 1], exact in f32, 4096 in all.
fn code(i: usize) -> DVec3 {
    let d = |k: usize| ((k % 16) + 1) as f64 / 16.0;
    DVec3::new(d(i), d(i / 16), d(i / 256))
}

/// The scene with lights off, depth 0, one sample at each pixel centre and every object in a
/// matte material of its own that shows exactly its code (ka = 1, ambient 1): objects numbered
/// spheres, then planes, then quadrics, then triangles.
fn coded(mut s: Scene) -> Scene {
    s.resize(SIZE, SIZE);
    s.render.samples = 1;
    s.render.sampler = SamplerKind::Regular;
    s.render.max_depth = 0;
    s.render.background = BACKGROUND.map(f64::from).into();
    s.lights.clear();
    s.ambient = DVec3::ONE;
    s.materials.clear();
    let n = s.object_count();
    assert!(n <= 4096, "{n} objects: more than the codes");
    s.materials = (0..n).map(|i| Material { ka: 1.0, cd: code(i), ..Material::unlit(MaterialKind::Matte) }).collect();
    let mut k = 0..;
    s.spheres.iter_mut().for_each(|o| o.material = k.next().unwrap());
    s.planes.iter_mut().for_each(|o| o.material = k.next().unwrap());
    s.quadrics.iter_mut().for_each(|o| o.material = k.next().unwrap());
    s.triangles.iter_mut().for_each(|o| o.material = k.next().unwrap());
    s
}

/// What a ray meets first, by brute force in f64: `Some(object)`, `None` for nothing, and
/// `Err(())` where the answer is too close to call (a silhouette, a triangle edge, two objects
/// at nearly the same distance), which the check leaves out.
fn first_object(s: &Scene, o: DVec3, d: DVec3) -> Result<Option<usize>, ()> {
    const MARGIN: f64 = 1e-4;
    let mut hits: Vec<(f64, usize)> = Vec::new();
    let mut close = false;
    for (i, sp) in s.spheres.iter().enumerate() {
        let f = o - sp.center;
        let b = f.dot(d);
        let perp = (f - b * d).length_squared();
        let disc = sp.radius * sp.radius - perp;
        close |= disc.abs() < MARGIN * sp.radius * sp.radius;
        if disc > 0.0 {
            let root = disc.sqrt();
            for t in [-b - root, -b + root] {
                if t > 1e-9 {
                    hits.push((t, i));
                    break;
                }
            }
        }
    }
    let base = s.spheres.len();
    for (i, p) in s.planes.iter().enumerate() {
        let denom = p.normal.dot(d);
        if denom.abs() > 1e-12 {
            let t = (p.point - o).dot(p.normal) / denom;
            if t > 1e-9 {
                hits.push((t, base + i));
            }
        }
    }
    let base = base + s.planes.len();
    for (i, q) in s.quadrics.iter().enumerate() {
        // In the quadric's own frame: w along its axis, the origin at its base.
        let (u, v) = (q.axis.any_orthonormal_vector(), q.axis.cross(q.axis.any_orthonormal_vector()));
        let local = |p: DVec3| DVec3::new(p.dot(u), p.dot(v), p.dot(q.axis));
        let (lo, ld) = (local(o - q.base), local(d));
        let r = q.radius;
        match q.kind {
            whitted::scene::QuadricKind::Disk => {
                if ld.z.abs() > 1e-12 {
                    let t = -lo.z / ld.z;
                    let p = lo + t * ld;
                    let rho = (p.x * p.x + p.y * p.y).sqrt();
                    close |= t > 1e-9 && (rho - r).abs() < MARGIN * r;
                    if t > 1e-9 && rho < r {
                        hits.push((t, base + i));
                    }
                }
            }
            whitted::scene::QuadricKind::Cylinder => {
                // x^2 + y^2 = r^2 for 0 <= z <= height.
                let a = ld.x * ld.x + ld.y * ld.y;
                let b = lo.x * ld.x + lo.y * ld.y;
                let c = lo.x * lo.x + lo.y * lo.y - r * r;
                let disc = b * b - a * c;
                close |= a > 0.0 && disc.abs() < MARGIN * a * r * r;
                if a > 0.0 && disc > 0.0 {
                    for t in [(-b - disc.sqrt()) / a, (-b + disc.sqrt()) / a] {
                        let z = lo.z + t * ld.z;
                        close |= t > 1e-9 && (z.abs() < MARGIN * q.height || (z - q.height).abs() < MARGIN * q.height);
                        if t > 1e-9 && (0.0..=q.height).contains(&z) {
                            hits.push((t, base + i));
                            break;
                        }
                    }
                }
            }
        }
    }
    let base = base + s.quadrics.len();
    for (i, tri) in s.triangles.iter().enumerate() {
        // Moller-Trumbore, with the barycentrics' distance from the edges as the margin.
        let [a, b, c] = tri.v;
        let (e1, e2) = (b - a, c - a);
        let p = d.cross(e2);
        let det = e1.dot(p);
        if det.abs() < 1e-300 {
            continue;
        }
        let tv = o - a;
        let u = tv.dot(p) / det;
        let q = tv.cross(e1);
        let v = d.dot(q) / det;
        let t = e2.dot(q) / det;
        let edge = u.min(v).min(1.0 - u - v);
        if t > 1e-9 && edge.abs() < MARGIN {
            close = true;
        }
        if t > 1e-9 && edge > 0.0 {
            hits.push((t, base + i));
        }
    }
    hits.sort_by(|a, b| a.0.total_cmp(&b.0));
    if hits.len() >= 2 && hits[1].0 - hits[0].0 < MARGIN * hits[0].0 {
        close = true;
    }
    if close {
        return Err(());
    }
    Ok(hits.first().map(|h| h.1))
}

/// Pixels whose colour is not the code of the object `first_object` finds there (or the
/// background), with (pixels checked, distinct objects seen).
fn wrong_pixels(s: &Scene, film: &Film) -> (Vec<String>, usize, usize) {
    let mut wrong = Vec::new();
    let (mut checked, mut seen) = (0, std::collections::BTreeSet::new());
    for y in 0..SIZE {
        for x in 0..SIZE {
            let ray = whitted::camera::primary_ray(&s.camera, SIZE, SIZE, x, y, 0.5, 0.5);
            let Ok(object) = first_object(s, ray.o, ray.d) else { continue };
            let expected = object.map_or(BACKGROUND, |i| code(i).as_vec3().to_array());
            checked += 1;
            seen.insert(object);
            let got = film.get(x, y);
            if got != expected {
                wrong.push(format!("({x}, {y}): {got:?}, expected {expected:?} (object {object:?})"));
            }
        }
    }
    (wrong, checked, seen.len())
}

#[test]
fn every_scene_renders_finite_at_64x64() {
    let files = scene_files();
    assert!(files.len() >= 7, "expected at least 7 scenes in scenes/, found {}", files.len());
    let mut failures = Vec::new();
    for path in &files {
        let name = path.file_name().unwrap().to_string_lossy();
        let mut scene = load_file(path).unwrap_or_else(|e| panic!("{e}"));
        scene.resize(SIZE, SIZE);
        scene.render.samples = 1;
        let (film, counts) = crate::common::cpu(&scene);
        assert_eq!((film.width, film.height, film.pixels.len()), (SIZE, SIZE, (SIZE * SIZE) as usize), "{name}");
        if counts.eye != (SIZE * SIZE) as u64 {
            failures.push(format!("{name}: {} eye rays, expected {}", counts.eye, SIZE * SIZE));
        }
        if counts.nonfinite != 0 {
            failures.push(format!("{name}: {} non-finite samples", counts.nonfinite));
        }
        if let Some(i) = film.pixels.iter().position(|p| !p.iter().all(|c| c.is_finite())) {
            failures.push(format!("{name}: pixel ({}, {}) is {:?}", i % 64, i / 64, film.pixels[i]));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Each scene's pixels show the objects the brute force finds there, on at least 90% of the
/// pixels (the rest are too close to an edge to call) and at least two distinct things (objects
/// or the background) per scene. Negative control: the same check against the image moved by
/// one pixel finds wrong pixels in every scene.
#[test]
fn every_scene_shows_its_objects_where_they_are() {
    for path in scene_files() {
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let s = coded(load_file(&path).unwrap_or_else(|e| panic!("{e}")));
        let (film, _) = crate::common::cpu(&s);
        let (wrong, checked, distinct) = wrong_pixels(&s, &film);
        assert!(
            wrong.is_empty(),
            "{name}: {} of {checked} pixels wrong: {:?}",
            wrong.len(),
            &wrong[..wrong.len().min(5)]
        );
        assert!(checked * 10 >= (SIZE * SIZE) as usize * 9, "{name}: only {checked} pixels could be called");
        assert!(distinct >= 2, "{name}: {distinct} distinct objects seen");
        println!("{name}: {checked} pixels called, {distinct} distinct objects or background");
        let mut moved = film.clone();
        for y in (1..SIZE).rev() {
            for x in 0..SIZE {
                moved.pixels[(y * SIZE + x) as usize] = film.pixels[((y - 1) * SIZE + x) as usize];
            }
        }
        assert!(!wrong_pixels(&s, &moved).0.is_empty(), "{name}: negative control: the image moved by a row passed");
    }
}
