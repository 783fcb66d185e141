//! Watertight meshes: no ray slips between the triangles of a closed mesh.

use super::*;

const MESH_EMISSION: DVec3 = DVec3::new(0.2, 0.6, 0.9);
const MESH_BACKGROUND: DVec3 = DVec3::new(1.0, 0.0, 0.0);

/// A closed mesh of the watertightness tests and the interior points it is seen from.
struct ClosedMesh {
    name: &'static str,
    verts: Vec<DVec3>,
    faces: Vec<[usize; 3]>,
    eyes: Vec<DVec3>,
}

fn closed_meshes() -> Vec<ClosedMesh> {
    let (ico, ico_faces) = icosphere(3);
    let (jit, jit_faces) = jittered_icosphere(2, &mut Rng(4));
    // The jittered mesh again, moved and scaled as in the CPU unit test: other f32 roundings.
    let moved: Vec<DVec3> = jit.iter().map(|&v| DVec3::splat(4096.5) + 10.0 * v).collect();
    let mesh = |name, verts, faces, eyes| ClosedMesh { name, verts, faces, eyes };
    vec![
        mesh("icosphere", ico, ico_faces, vec![DVec3::ZERO, DVec3::new(0.1, -0.2, 0.3)]),
        mesh("jittered icosphere", jit, jit_faces.clone(), vec![DVec3::ZERO, DVec3::new(0.2, 0.1, -0.15)]),
        mesh("jittered icosphere, moved", moved, jit_faces, vec![DVec3::splat(4096.5) + DVec3::new(-3.0, -3.0, 0.5)]),
    ]
}

/// A scene holding only the mesh, emissive `MESH_EMISSION`, on the `MESH_BACKGROUND`.
fn mesh_scene(width: u32, height: u32, cam: whitted::scene::Camera, tris: &[whitted::scene::Triangle]) -> Scene {
    let mut s = scene(width, height, cam);
    s.render.background = MESH_BACKGROUND;
    let m = s.add_material(emissive(MESH_EMISSION));
    s.triangles.extend(tris.iter().map(|t| whitted::scene::Triangle { material: m, ..*t }));
    s
}

/// Six 64x64 pinhole views with a 90-degree field, along +-x, +-y, +-z from `eye`: together
/// every direction. Returns (pixels showing the background, pixels showing anything else but
/// the mesh's emission), summed over the views.
fn background_pixels_seen_from(b: Backend, eye: DVec3, tris: &[whitted::scene::Triangle]) -> (usize, usize) {
    let (mut background, mut other) = (0, 0);
    for w in [DVec3::X, -DVec3::X, DVec3::Y, -DVec3::Y, DVec3::Z, -DVec3::Z] {
        let cam = camera(Projection::Pinhole { view_distance: 1.0 }, eye, eye - w, up_for(w), 2.0 / 64.0);
        let (film, counts) = render(b, &mesh_scene(64, 64, cam, tris));
        let bg = film.pixels.iter().filter(|&&p| rgb(p) == MESH_BACKGROUND).count();
        assert_eq!(counts.eye_hits as usize, film.pixels.len() - bg);
        background += bg;
        other += film.pixels.iter().filter(|&&p| check_rgb(p, MESH_EMISSION, b.rel_tol()).is_err()).count() - bg;
    }
    (background, other)
}

/// Whether a 3x3, 1-sample image from `eye` with `look_at = target` shows the mesh in every
/// pixel. The centre pixel's ray runs along -w, exactly toward the target; the pixel size is
/// 1e-6 of the view distance, so the other eight pass within ~1e-6 radians of it.
fn mesh_seen_toward(b: Backend, eye: DVec3, target: DVec3, tris: &[whitted::scene::Triangle]) -> bool {
    let w = (eye - target).normalize();
    let cam = camera(Projection::Pinhole { view_distance: 1.0 }, eye, target, up_for(w), 1e-6);
    let (film, _) = render(b, &mesh_scene(3, 3, cam, tris));
    film.pixels.iter().all(|&p| check_rgb(p, MESH_EMISSION, b.rel_tol()).is_ok())
}

/// A closed icosphere (1280 triangles), a closed jittered icosphere (320) and the latter moved
/// to 4096.5 and scaled by 10, emissive, seen from inside on a background of another colour:
/// (a) six 90-degree views covering every direction show no background pixel; (b) 3x3 images
/// whose centre ray is aimed exactly at an edge midpoint or a vertex (where a test that is not
/// watertight lets rays slip between neighbours), ~150 edges and ~80 vertices spread over each
/// mesh, show the mesh in every pixel. Negative control: the icosphere with one triangle removed
/// shows background pixels in (a), and a ray aimed at that triangle's centroid finds the hole.
#[test]
fn closed_meshes_are_watertight_from_inside() {
    for b in backends() {
        for ClosedMesh { name, verts, faces, eyes } in closed_meshes() {
            let tris = mesh_triangles(&verts, &faces, 0);
            for &eye in &eyes {
                let (background, other) = background_pixels_seen_from(b, eye, &tris);
                assert_eq!((background, other), (0, 0), "{}: {name} from {eye:?}: background / wrong pixels", b.name());
            }
            let edges = edges(&faces);
            let mut targets: Vec<(&str, DVec3)> = edges
                .iter()
                .step_by(edges.len() / 150)
                .map(|&(i, j)| ("edge midpoint", 0.5 * (verts[i] + verts[j])))
                .collect();
            targets.extend(verts.iter().step_by(verts.len() / 80).map(|&v| ("vertex", v)));
            assert!(targets.len() >= 225, "{name}: {} targets", targets.len());
            let eye = *eyes.last().unwrap();
            let missed: Vec<_> = targets.iter().filter(|(_, t)| !mesh_seen_toward(b, eye, *t, &tris)).collect();
            assert!(
                missed.is_empty(),
                "{}: {name}: {} of {} rays slipped through, first toward {:?}",
                b.name(),
                missed.len(),
                targets.len(),
                missed[0]
            );
        }

        // Negative control: one triangle fewer.
        let ClosedMesh { verts, faces, eyes, .. } = closed_meshes().swap_remove(0);
        let mut tris = mesh_triangles(&verts, &faces, 0);
        let removed = tris.remove(tris.len() / 3);
        let (background, _) = background_pixels_seen_from(b, eyes[0], &tris);
        assert!(background > 0, "{}: negative control: a mesh with a hole showed no background", b.name());
        let centroid = (removed.v[0] + removed.v[1] + removed.v[2]) / 3.0;
        assert!(
            !mesh_seen_toward(b, eyes[1], centroid, &tris),
            "{}: negative control: the hole was not found",
            b.name()
        );
        eprintln!("{}: the mesh with a hole shows {background} background pixels", b.name());
    }
}
