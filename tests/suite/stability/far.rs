//! Far small spheres: the pixels hit match the projected disc.

use super::*;

/// The number of pixel centres of a `size` x `size` image (pixel size 1 on a view plane at
/// `view_distance`) whose rays hit a sphere of radius `r` centred on the view axis at distance
/// `dist`. The rays that touch the sphere form a cone of half-angle asin(r / dist), which cuts
/// the view plane in a disc of radius
///     rho = view_distance * tan(asin(r / dist)) = view_distance * r / sqrt(dist^2 - r^2);
/// pixel centre (xv, yv) = (px + 0.5 - size/2, size/2 - py - 0.5) is covered when
/// xv^2 + yv^2 < rho^2.
fn covered_pixel_centres(size: u32, view_distance: f64, r: f64, dist: f64) -> usize {
    let rho = view_distance * r / (dist * dist - r * r).sqrt();
    let half = size as f64 / 2.0;
    (0..size)
        .flat_map(|py| (0..size).map(move |px| (px as f64 + 0.5 - half, half - py as f64 - 0.5)))
        .filter(|(x, y)| x * x + y * y < rho * rho)
        .count()
}

/// The pixel centres of a `size` x `size` orthographic image from `cam` that lie inside the
/// triangle `v` projected along the view direction, counted in f64: the triangle's outline.
pub(super) fn covered_by_triangle(cam: &whitted::scene::Camera, size: u32, v: [DVec3; 3]) -> usize {
    let p = v.map(|x| ((x - cam.eye).dot(cam.u) / cam.pixel_size, (x - cam.eye).dot(cam.v) / cam.pixel_size));
    let edge = |a: (f64, f64), b: (f64, f64), q: (f64, f64)| (b.0 - a.0) * (q.1 - a.1) - (b.1 - a.1) * (q.0 - a.0);
    let half = size as f64 / 2.0;
    (0..size)
        .flat_map(|py| (0..size).map(move |px| (px as f64 + 0.5 - half, half - py as f64 - 0.5)))
        .filter(|&q| {
            let e = [edge(p[0], p[1], q), edge(p[1], p[2], q), edge(p[2], p[0], q)];
            e.iter().all(|&x| x > 0.0) || e.iter().all(|&x| x < 0.0)
        })
        .count()
}

/// `Ok` when `hits` is within 1% of `expected` (and at most one pixel off for tiny discs).
pub(super) fn check_coverage(hits: usize, expected: usize) -> Result<(), String> {
    let tol = (0.01 * expected as f64).max(1.0);
    if (hits as f64 - expected as f64).abs() <= tol {
        Ok(())
    } else {
        Err(format!("{hits} pixels hit, expected {expected} (tolerance {tol})"))
    }
}

/// A radius-1 sphere at 1e6 and a radius-1e-3 sphere at 1e5, each alone on the view axis and
/// emissive, in a 64x64 image whose view distance makes the disc cover ~30% of it. The number of
/// pixels hit must match the analytic count of covered pixel centres within 1%. A naive
/// discriminant b^2 - c (b^2 ~ dist^2) keeps only ~4 of r^2's 16 digits for r = 1 at 1e6 and
/// none for r = 1e-3 at 1e5 (r^2 / b^2 = 1e-16), where the disc then comes out a third too
/// small; the stable form r^2 - |f - b d|^2 keeps them.
#[test]
fn far_small_spheres_cover_their_projected_disc() {
    const SIZE: u32 = 64;
    for &(r, dist) in &[(1.0_f64, 1e6_f64), (1e-3, 1e5)] {
        // Disc radius for 30% of the image: rho = sqrt(0.3 * 64^2 / pi) ~ 19.8 pixels.
        let rho = (0.3 * (SIZE * SIZE) as f64 / PI).sqrt();
        let view_distance = rho * (dist * dist - r * r).sqrt() / r;
        let mut s = scene(SIZE, SIZE, pinhole_down_z(DVec3::ZERO, view_distance, 1.0));
        let m = s.add_material(emissive(DVec3::ONE));
        s.spheres.push(sphere(DVec3::new(0.0, 0.0, -dist), r, m));
        let expected = covered_pixel_centres(SIZE, view_distance, r, dist);
        let fraction = expected as f64 / (SIZE * SIZE) as f64;
        assert!((0.2..=0.4).contains(&fraction), "covered fraction {fraction}");
        for b in backends() {
            let (film, counts) = render(b, &s);
            let hits = film.pixels.iter().filter(|p| p[0] > 0.5).count();
            assert_eq!(hits as u64, counts.eye_hits);
            check_coverage(hits, expected).unwrap_or_else(|e| panic!("{} r {r} at {dist}: {e}", b.name()));
            // Negative control: a sphere 3% larger (6% more area) is told apart.
            let wrong = covered_pixel_centres(SIZE, view_distance, 1.03 * r, dist);
            assert!(check_coverage(hits, wrong).is_err(), "negative control: {wrong} vs {hits}");
        }
    }
}
