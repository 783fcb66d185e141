//! Building a scene in code rather than from TOML: the defaults a scene file starts from, a
//! camera from where it is and what it looks at, and an empty scene to add objects to. The
//! loader uses the same defaults and the same camera basis, so a scene built here and one loaded
//! from the equivalent file are equal.

use glam::DVec3;

use super::types::*;

impl Default for RenderSettings {
    /// What a scene file's `[render]` table leaves unsaid: 400x400, one sample (multi-jittered
    /// when there are more), depth 5, black background, the book's tone mapping and gamma 1,
    /// error-bound ray offsets, f32 geometry, no bail-out.
    fn default() -> RenderSettings {
        RenderSettings {
            width: 400,
            height: 400,
            samples: 1,
            sampler: SamplerKind::MultiJittered,
            max_depth: 5,
            depth_auto: false,
            bailout: 0.0,
            background: DVec3::ZERO,
            tonemap: Tonemap::MaxToOne,
            gamma: Gamma::Power(1.0),
            ray_offset: RayOffset::ErrorBound,
            precision: Precision::F32,
        }
    }
}

/// Why a camera has no orthonormal basis.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum CameraError {
    /// `eye`, `look_at` or `up` has an infinite or NaN component.
    #[error("eye, look_at and up must be finite")]
    NotFinite,
    /// `look_at` equals `eye`, or `eye - look_at` overflows.
    #[error("look_at equals eye: the camera has no view direction")]
    NoViewDirection,
    /// `up` is the zero vector.
    #[error("up is the zero vector")]
    ZeroUp,
    /// `up` is parallel to `eye - look_at` (within about 1e-9 rad), so `up x w` has no direction.
    #[error("up is parallel to the view direction (eye - look_at); pick another up")]
    UpParallelToView,
}

/// The book's camera basis: `w` from `look_at` to `eye`, `u = up x w`, `v = w x u`, all unit.
pub(crate) fn camera_basis(eye: DVec3, look_at: DVec3, up: DVec3) -> Result<(DVec3, DVec3, DVec3), CameraError> {
    if !(eye.is_finite() && look_at.is_finite() && up.is_finite()) {
        return Err(CameraError::NotFinite);
    }
    let view = eye - look_at;
    if view.length() == 0.0 || !view.is_finite() {
        return Err(CameraError::NoViewDirection);
    }
    let w = view.normalize();
    if up.length() == 0.0 {
        return Err(CameraError::ZeroUp);
    }
    let u = up.cross(w);
    // |up x w| = sin(angle) |up|; below ~1e-9 the basis is numerically meaningless.
    if u.length() <= 1e-9 * up.length() {
        return Err(CameraError::UpParallelToView);
    }
    let u = u.normalize();
    Ok((u, w.cross(u), w))
}

impl Camera {
    /// A camera at `eye` looking at `look_at`, `up` pointing up in the image, with pixels
    /// `pixel_size` wide on the view plane (a pinhole's view plane lies `view_distance` in
    /// front of the eye, as in the book).
    ///
    /// ```
    /// use whitted::glam::DVec3;
    /// use whitted::scene::{Camera, CameraError, Projection};
    ///
    /// let pinhole = Projection::Pinhole { view_distance: 100.0 };
    /// let cam = Camera::new(pinhole, DVec3::new(0.0, 0.0, 5.0), DVec3::ZERO, DVec3::Y, 1.0).unwrap();
    /// assert_eq!((cam.u, cam.v, cam.w), (DVec3::X, DVec3::Y, DVec3::Z));
    /// assert_eq!(Camera::new(pinhole, DVec3::ZERO, DVec3::ZERO, DVec3::Y, 1.0), Err(CameraError::NoViewDirection));
    /// ```
    pub fn new(
        projection: Projection,
        eye: DVec3,
        look_at: DVec3,
        up: DVec3,
        pixel_size: f64,
    ) -> Result<Camera, CameraError> {
        let (u, v, w) = camera_basis(eye, look_at, up)?;
        Ok(Camera { projection, eye, u, v, w, pixel_size })
    }
}

impl Scene {
    /// A scene with nothing in it yet: no lights, materials or objects, no ambient light.
    pub fn new(render: RenderSettings, camera: Camera) -> Scene {
        Scene {
            render,
            camera,
            ambient: DVec3::ZERO,
            lights: Vec::new(),
            materials: Vec::new(),
            spheres: Vec::new(),
            planes: Vec::new(),
            quadrics: Vec::new(),
            triangles: Vec::new(),
            curved_shapes: 0,
            warnings: Vec::new(),
        }
    }

    /// Adds a material and returns its index, for an object's `material`.
    pub fn add_material(&mut self, m: Material) -> u32 {
        self.materials.push(m);
        (self.materials.len() - 1) as u32
    }
}
