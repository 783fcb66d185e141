//! Primary rays from the book's cameras. GPU twin: `primary_ray` in `shaders/camera.wgsl`.

use glam::DVec3;

use crate::scene::{Camera, Projection};

/// A ray `o + t d` in world coordinates.
#[derive(Clone, Copy, Debug)]
pub struct Ray {
    /// Origin.
    pub o: DVec3,
    /// Unit length.
    pub d: DVec3,
}

/// The ray through view-plane point (`px + sx`, `py + sy`) of a `width` x `height` image, pixel
/// rows counted from the top, `sx`, `sy` in [0, 1). The view plane is centred on the view axis:
/// `xv = s (px + sx - W/2)`, `yv = s (H/2 - py - sy)` (Suffern's `xv`, `yv` with rows flipped so
/// row 0 is the top of the image).
pub fn primary_ray(cam: &Camera, width: u32, height: u32, px: u32, py: u32, sx: f64, sy: f64) -> Ray {
    let s = cam.pixel_size;
    let xv = s * (px as f64 + sx - 0.5 * width as f64);
    let yv = s * (0.5 * height as f64 - py as f64 - sy);
    match cam.projection {
        Projection::Pinhole { view_distance } => {
            Ray { o: cam.eye, d: (xv * cam.u + yv * cam.v - view_distance * cam.w).normalize() }
        }
        Projection::Orthographic => Ray { o: cam.eye + xv * cam.u + yv * cam.v, d: -cam.w },
    }
}
