//! Primary rays: `primary_ray` of shaders/camera.wgsl against src/camera.rs, through
//! tests/suite/twins/camera.wgsl.

use bytemuck::{Pod, Zeroable};
use glam::DVec3;
use whitted::gpu::pack::GpuSettings;
use whitted::sampling;
use whitted::scene::{Camera, Projection};

use crate::common::{self, Rng};
use crate::twins::bounds::{E, V, ZERO, bounds, exact3, normalize, vadd, values, vneg, vscale, vsub};
use crate::twins::harness::{Data, d3, f3, module, must_fail, run, variant};

pub(crate) const CAMERA: &str = include_str!("camera.wgsl");

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub(crate) struct CameraCase {
    cam: GpuSettings,
    px: u32,
    py: u32,
    sx: f32,
    sy: f32,
}

/// Random cameras (orthonormal bases rounded to f32, pixel sizes 1e-4..1, view distances
/// 0.1..100), image sizes from 1 to the largest, pixels anywhere in them including the last,
/// and sample positions from the samplers. Pinhole and orthographic alternate.
fn camera_cases() -> Vec<(CameraCase, Camera)> {
    let mut rng = Rng(31);
    let sizes = [1u32, 2, 3, 64, 600, 1023, 16384];
    let mut cases = Vec::new();
    for i in 0..6_000 {
        let w = rng.unit_vector();
        let u = rng.perpendicular(w);
        let (u, v, w) = (f3(u), f3(w.cross(u)), f3(w));
        let pixel_size = rng.log_uniform(-4.0, 0.0) as f32;
        let view_distance = rng.log_uniform(-1.0, 2.0) as f32;
        let pick = |rng: &mut Rng| {
            if rng.f64() < 0.5 { sizes[(rng.next_u64() % 7) as usize] } else { 1 + (rng.next_u64() % 16384) as u32 }
        };
        let (width, height) = (pick(&mut rng), pick(&mut rng));
        let corner = |rng: &mut Rng, n: u32| match rng.next_u64() % 4 {
            0 => 0,
            1 => n - 1,
            _ => (rng.next_u64() % n as u64) as u32,
        };
        let (px, py) = (corner(&mut rng, width), corner(&mut rng, height));
        let samples = 1 + (rng.next_u64() % 64) as u32;
        let s = (rng.next_u64() % samples as u64) as u32;
        let (sx, sy) = sampling::sample_unit((rng.next_u64() % 3) as u32, samples, s, px, py);
        let pinhole = i % 2 == 0;
        let mut settings = GpuSettings::zeroed();
        settings.cam_u = u;
        settings.cam_v = v;
        settings.cam_w = w;
        settings.pixel_size = pixel_size;
        settings.view_distance = if pinhole { view_distance } else { 0.0 };
        settings.projection = if pinhole { 0 } else { 1 };
        settings.width = width;
        settings.height = height;
        let camera = Camera {
            projection: if pinhole {
                Projection::Pinhole { view_distance: view_distance as f64 }
            } else {
                Projection::Orthographic
            },
            eye: rng.in_ball() * 100.0,
            u: d3(u),
            v: d3(v),
            w: d3(w),
            pixel_size: pixel_size as f64,
        };
        cases.push((CameraCase { cam: settings, px, py, sx: sx as f32, sy: sy as f32 }, camera));
    }
    cases
}

/// `primary_ray` by the bounds: (origin, direction), eye-relative.
///
/// xv = s (0.5 (2 px - W) + sx) and yv = s (0.5 (H - 2 py) - sy): the integer parts and halves
/// are exact, then one sum and one product (2 U relative). The point on the view plane is
/// xv u + yv v, two products and a sum per component; the pinhole subtracts d w (a product and a
/// difference) and normalizes (a dot product, sqrt, a division per component). In all, a
/// pinhole direction is within some 25 U of the twin's per component (|d| = 1), an orthographic
/// origin within about 3 U of |xv| + |yv| per component, and its direction, -w, is exact.
fn camera_expect(c: &CameraCase) -> (V, V) {
    let s = E::exact(c.cam.pixel_size as f64);
    let a = 0.5 * (2.0 * c.px as f64 - c.cam.width as f64);
    let b = 0.5 * (c.cam.height as f64 - 2.0 * c.py as f64);
    let xv = s.mul(E::exact(a).add(E::exact(c.sx as f64)));
    let yv = s.mul(E::exact(b).sub(E::exact(c.sy as f64)));
    let (u, v, w) = (exact3(c.cam.cam_u), exact3(c.cam.cam_v), exact3(c.cam.cam_w));
    let on_plane = vadd(vscale(xv, u), vscale(yv, v));
    if c.cam.projection == 0 {
        let dir = normalize(vsub(on_plane, vscale(E::exact(c.cam.view_distance as f64), w)));
        ([ZERO; 3], dir)
    } else {
        (on_plane, vneg(w))
    }
}

fn check_rays(cases: &[(CameraCase, Camera)], out: &[[f32; 4]]) -> Result<String, String> {
    let mut worst = 0.0f64;
    for (k, (c, cam)) in cases.iter().enumerate() {
        let twin = whitted::camera::primary_ray(cam, c.cam.width, c.cam.height, c.px, c.py, c.sx as f64, c.sy as f64);
        let (o, d) = camera_expect(c);
        let gpu_o = DVec3::new(out[2 * k][0] as f64, out[2 * k][1] as f64, out[2 * k][2] as f64);
        let gpu_d = DVec3::new(out[2 * k + 1][0] as f64, out[2 * k + 1][1] as f64, out[2 * k + 1][2] as f64);
        // The twin's origin is in world space: made eye-relative in f64 (its own rounding in
        // forming eye + xv u + yv v, and this difference, a few f64 ulps of |eye| + |o|).
        let twin_o = twin.o - cam.eye;
        let o_bound = bounds(o) + 4.0 * f64::EPSILON * (cam.eye.abs() + twin.o.abs());
        let (o_err, d_err) = ((gpu_o - twin_o).abs(), (gpu_d - twin.d).abs());
        let what = if c.cam.projection == 0 { "pinhole" } else { "orthographic" };
        if o_err.cmpgt(o_bound).any() || d_err.cmpgt(bounds(d)).any() {
            return Err(format!(
                "{what} ray {k}: shader o {gpu_o:?} d {gpu_d:?}, twin (eye-relative) o {twin_o:?} d {:?}; \
                 |error| o {o_err:?} d {d_err:?}, bounds o {o_bound:?} d {:?}; case {c:?}",
                twin.d,
                bounds(d)
            ));
        }
        if (values(d) - twin.d).abs().cmpgt(bounds(d)).any() {
            return Err(format!("ray {k}: the twin disagrees with the bound analysis: {:?} vs {:?}", twin.d, d));
        }
        for i in 0..3 {
            if d[i].e > 0.0 {
                worst = worst.max(d_err[i] / d[i].e);
            }
            if o_bound[i] > 0.0 {
                worst = worst.max(o_err[i] / o_bound[i]);
            }
        }
    }
    Ok(format!("{} rays within bounds; worst |error| / bound {worst:.3}", cases.len()))
}

/// `primary_ray` of camera.wgsl against `whitted::camera::primary_ray`, pinhole and
/// orthographic: directions (and orthographic origins) within the bounds of `camera_expect`;
/// pinhole origins exactly at the eye (0, eye-relative).
#[test]
fn primary_ray_against_cpu_primary_ray() {
    if common::gpu().is_none() {
        return;
    }
    let cases = camera_cases();
    let gpu_cases: Vec<CameraCase> = cases.iter().map(|c| c.0).collect();
    let source = module(&["camera.wgsl"], CAMERA);
    let gpu = |s: &str| {
        let out = vec![0u8; gpu_cases.len() * 32];
        let bytes = bytemuck::cast_slice(&gpu_cases);
        let bufs =
            run(s, "twin_primary_ray", &[], &[(20, Data::Read(bytes)), (21, Data::ReadWrite(&out))], gpu_cases.len());
        bytemuck::pod_collect_to_vec::<u8, [f32; 4]>(&bufs[0])
    };
    match check_rays(&cases, &gpu(&source)) {
        Ok(summary) => eprintln!("primary_ray: {summary}"),
        Err(e) => panic!("primary_ray (shaders/camera.wgsl) drifted from whitted::camera::primary_ray: {e}"),
    }
    // Negative control: the pixel size 1e-4 too large.
    let changed = variant(&source, "let s = real(cam.pixel_size);", "let s = real(cam.pixel_size) * 1.0001;");
    must_fail(check_rays(&cases, &gpu(&changed)), "pixel size 1e-4 too large");
}
