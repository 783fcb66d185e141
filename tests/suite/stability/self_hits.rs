//! Self-intersection, observable in the image: spawned rays never re-hit the surface they left.

use super::far::{check_coverage, covered_by_triangle};
use super::*;

/// The lone objects of `no_self_intersection_in_the_image`.
#[derive(Clone, Copy, Debug)]
enum Lone {
    Sphere,
    Triangle,
    Plane,
}

const SELF_SIZE: u32 = 64;
const SELF_KD: f64 = 0.8;
const SELF_LS: f64 = 3.0;
const SELF_KR: f64 = 0.5;
/// The background: pure blue, so the reflected ray's contribution (kr * 1) lands in the one
/// channel the red diffuse colour never touches.
const SELF_BACKGROUND: [f32; 3] = [0.0, 0.0, 1.0];

/// An orthographic camera's orientation. Lavapipe specialises the kernel on the uniform
/// orthographic ray direction and basis (it inlines uniforms that feed control flow, here the
/// watertight test's axis choice) and compiles it anew, ~0.25 s, for each new one it has not
/// cached; so the cases share three random bases and get their variety from the objects'
/// random orientations relative to them.
struct CameraBasis {
    u: DVec3,
    v: DVec3,
    w: DVec3,
}

impl CameraBasis {
    fn random(rng: &mut Rng) -> CameraBasis {
        let w = rng.unit_vector();
        let u = rng.perpendicular(w);
        CameraBasis { u, v: w.cross(u), w }
    }
}

/// One configuration: the scene, and what its image must show.
struct SelfCase {
    name: String,
    scene: Scene,
    /// Red of every pixel that sees the object, where n.wi is the same everywhere (triangle,
    /// plane): kd * 1 / pi * ls * |n.w|.
    red: Option<f64>,
    /// Pixel centres inside the object's outline where that is easy to count (the sphere's disc).
    outline: Option<usize>,
}

/// A lone `shape` of size `scale` centred `offset` from the origin in a random direction, seen
/// by a 64x64 orthographic camera with basis `view` (looking along -w) from `eye_distance *
/// scale` (farther for grazing views of the plane), lit by one directional light along `w`
/// (back toward the camera: n.wi = n.w > 0 at every visible point, n turned toward the viewer)
/// with shadows. Material: Reflective with ka = 0, kd = 0.8,
/// red cd, ks = 0, kr = 0.5, cr = 1; max_depth 1; background pure blue; ambient 0. A pixel that
/// sees the object is therefore exactly (kd / pi * ls * n.w, 0, kr): red 0 means its shadow ray
/// hit the object itself, blue other than kr means its reflected ray did.
fn self_intersection_case(
    shape: Lone,
    scale: f64,
    offset: f64,
    eye_distance: f64,
    view: &CameraBasis,
    rng: &mut Rng,
) -> SelfCase {
    let centre = if offset == 0.0 { DVec3::ZERO } else { offset * rng.unit_vector() };
    let w = view.w;
    // A normal at angle acos(cos) to w, of random sign (so the stored normal faces either way).
    let normal_at = |cos: f64, rng: &mut Rng| {
        let n = cos * w + (1.0 - cos * cos).sqrt() * rng.perpendicular(w);
        if rng.f64() < 0.5 { -n } else { n }
    };
    let width = match shape {
        Lone::Sphere => 2.4,
        Lone::Triangle => 2.1,
        Lone::Plane => 2.0,
    };
    // Grazing views of the plane need the eye farther away, or the view plane (the rays' start)
    // would cut through the object plane.
    let cos = match shape {
        Lone::Sphere => 1.0,
        Lone::Triangle => rng.range(0.3, 1.0),
        Lone::Plane => rng.log_uniform(-1.5, 0.0), // |n.w| from 0.03 to 1
    };
    let eye = centre + eye_distance.max(2.0 / cos) * scale * w;
    let cam = whitted::scene::Camera {
        projection: Projection::Orthographic,
        eye,
        u: view.u,
        v: view.v,
        w,
        pixel_size: width * scale / 64.0,
    };
    let mut s = scene(SELF_SIZE, SELF_SIZE, cam);
    s.render.max_depth = 1;
    s.render.background = rgb(SELF_BACKGROUND);
    s.lights.push(Light {
        kind: LightKind::Directional { direction: w },
        radiance: DVec3::splat(SELF_LS),
        shadows: true,
    });
    let red = DVec3::new(1.0, 0.0, 0.0);
    let m = s.add_material(reflective(phong(0.0, SELF_KD, red, 0.0, DVec3::ONE, 1.0), SELF_KR, DVec3::ONE));
    let diffuse = |cos: f64| SELF_KD / PI * SELF_LS * cos;
    let (red, outline) = match shape {
        Lone::Sphere => {
            s.spheres.push(sphere(centre, scale, m));
            // Orthographic pixel centres (xv, yv) = ps (px + 0.5 - 32, 32 - py - 0.5) inside r.
            let half = SELF_SIZE as f64 / 2.0;
            let r = 64.0 / width;
            let inside = (0..SELF_SIZE)
                .flat_map(|py| (0..SELF_SIZE).map(move |px| (px as f64 + 0.5 - half, half - py as f64 - 0.5)))
                .filter(|(x, y)| x * x + y * y < r * r)
                .count();
            (None, Some(inside))
        }
        Lone::Triangle => {
            // A random near-equilateral triangle inscribed in the circle of radius `scale`.
            let n = normal_at(cos, rng);
            let a1 = rng.perpendicular(n);
            let a2 = n.cross(a1);
            let t0 = rng.range(0.0, 2.0 * PI);
            let angles = [t0, t0 + 2.0 * PI / 3.0 + rng.range(-0.3, 0.3), t0 + 4.0 * PI / 3.0 + rng.range(-0.3, 0.3)];
            let v = angles.map(|a| centre + scale * (a.cos() * a1 + a.sin() * a2));
            s.triangles.push(triangle(v, m));
            (Some(diffuse(cos)), Some(covered_by_triangle(&s.camera, SELF_SIZE, v)))
        }
        Lone::Plane => {
            s.planes.push(plane(centre, normal_at(cos, rng), m));
            (Some(diffuse(cos)), None)
        }
    };
    let name = format!("{shape:?} x{scale:e} at {offset:e}, eye {eye_distance:e} away");
    SelfCase { name, scene: s, red, outline }
}

/// What `check_self_hits` found in one image.
#[derive(Debug, Default)]
struct SelfReport {
    /// Pixels that show the object (anything but the exact background).
    seen: usize,
    /// Seen pixels with red <= 0: the shadow ray hit something.
    shadowed: usize,
    /// Seen pixels whose blue is not kr: the reflected ray hit something.
    reflected_back: usize,
    /// Seen pixels with green != 0 or red off its closed form.
    wrong: usize,
    first: Option<String>,
}

impl SelfReport {
    fn failures(&self) -> usize {
        self.shadowed + self.reflected_back + self.wrong
    }
}

/// Checks every pixel of a `self_intersection_case` image: the exact background, or
/// (red > 0, green == 0, blue == kr within `rel`), with red equal to `red` within `rel` where
/// that is given.
fn check_self_hits(film: &Film, red: Option<f64>, rel: f64) -> SelfReport {
    let mut r = SelfReport::default();
    // One channel against its expected value, through the one comparator.
    let close = |a: f32, e: f64| check_rgb([a; 3], DVec3::splat(e), rel).is_ok();
    for (i, &p) in film.pixels.iter().enumerate() {
        if p == SELF_BACKGROUND {
            continue;
        }
        r.seen += 1;
        let (shadowed, reflected_back) = (p[0] <= 0.0, !close(p[2], SELF_KR));
        let wrong = p[1] != 0.0 || red.is_some_and(|e| !close(p[0], e));
        r.shadowed += shadowed as usize;
        r.reflected_back += reflected_back as usize;
        r.wrong += (wrong && !shadowed) as usize;
        if shadowed || reflected_back || wrong {
            r.first.get_or_insert_with(|| {
                format!(
                    "pixel ({}, {}) = {p:?}, expected ({red:?} > 0, 0, {SELF_KR})",
                    i as u32 % film.width,
                    i as u32 / film.width
                )
            });
        }
    }
    r
}

/// A sphere, a triangle and a plane, each alone, at scales 1e-4..1e4, 1e5 from the origin, seen
/// from 3 and 1e3 times their size (the GPU packs positions relative to the eye in f32, so the
/// eye distance is what sets its rounding; the world offset is what sets the CPU's), with every
/// visible point spawning one shadow ray and one reflected ray from `offset_origin`. None may
/// find the surface it left: every pixel that sees the object must show red > 0, green = 0 and
/// blue = kr (see `self_intersection_case`). The ray counts say each seen pixel spawned both
/// rays, and the pixels seen are the object's outline (a plane fills the image; a sphere or
/// triangle covers the pixel centres inside its projection, counted in f64, within 1%).
#[test]
fn no_self_intersection_in_the_image() {
    for b in backends() {
        let mut rng = Rng(11);
        let views: Vec<CameraBasis> = (0..3).map(|_| CameraBasis::random(&mut rng)).collect();
        let mut spawned = 0u64;
        let mut cases = 0;
        for shape in [Lone::Sphere, Lone::Triangle, Lone::Plane] {
            for scale in [1e-4, 1e-2, 1.0, 1e2, 1e4] {
                for offset in [0.0, 1e3, 1e5] {
                    for eye_distance in [3.0, 1e3] {
                        cases += 1;
                        let view = &views[cases % views.len()];
                        let case = self_intersection_case(shape, scale, offset, eye_distance, view, &mut rng);
                        let (film, counts) = render(b, &case.scene);
                        let what = format!("{}: {}", b.name(), case.name);
                        let report = check_self_hits(&film, case.red, b.rel_tol());
                        assert_eq!(
                            report.failures(),
                            0,
                            "{what}: {} shadow-ray and {} reflected-ray re-hits, {} wrong, of {} pixels seen; first {}",
                            report.shadowed,
                            report.reflected_back,
                            report.wrong,
                            report.seen,
                            report.first.unwrap()
                        );
                        assert_eq!(counts.eye_hits, report.seen as u64, "{what}: {counts:?}");
                        assert_eq!((counts.shadow, counts.reflected), (counts.eye_hits, counts.eye_hits), "{what}");
                        match (shape, case.outline) {
                            (Lone::Plane, _) => assert_eq!(report.seen, (SELF_SIZE * SELF_SIZE) as usize, "{what}"),
                            (_, Some(inside)) => {
                                check_coverage(report.seen, inside).unwrap_or_else(|e| panic!("{what}: {e}"))
                            }
                            (_, None) => unreachable!("spheres and triangles have outlines"),
                        }
                        spawned += counts.shadow + counts.reflected;
                    }
                }
            }
        }
        // Every seen pixel spawned one shadow and one reflected ray (asserted per case).
        eprintln!("{}: {spawned} shadow and reflected rays spawned", b.name());

        // Negative controls. (1) One seen pixel's red set to 0, another's blue: both reported.
        let case = self_intersection_case(Lone::Sphere, 1.0, 1e3, 3.0, &views[0], &mut rng);
        let (film, _) = render(b, &case.scene);
        assert_eq!(check_self_hits(&film, None, b.rel_tol()).failures(), 0);
        let seen: Vec<usize> = (0..film.pixels.len()).filter(|&i| film.pixels[i] != SELF_BACKGROUND).collect();
        let mut flipped = film.clone();
        flipped.pixels[seen[seen.len() / 2]][0] = 0.0;
        flipped.pixels[seen[seen.len() / 3]][2] = 0.0;
        let report = check_self_hits(&flipped, None, b.rel_tol());
        assert_eq!((report.shadowed, report.reflected_back), (1, 1), "negative control: flipped pixels {report:?}");
        // (2) A second sphere behind the camera's view plane (no eye ray reaches it) shadows the
        // middle of the first and catches the reflected rays from there.
        let mut s = case.scene.clone();
        let cam = s.camera;
        s.spheres.push(sphere(cam.eye + 1.6 * cam.w + 0.6 * cam.u, 1.5, s.spheres[0].material));
        let (film, counts) = render(b, &s);
        let report = check_self_hits(&film, None, b.rel_tol());
        assert_eq!(report.seen as u64, counts.eye_hits, "the occluder is not seen");
        assert!(
            report.shadowed > 0 && report.reflected_back > 0,
            "negative control: an occluder behind the camera was not noticed: {report:?}"
        );
    }
}
