//! The resolved scene: every default applied, every value validated, world units, f64.
//!
//! Both back ends consume exactly this: the CPU reference traces it directly, the GPU back end
//! packs it into flat f32 buffers (`gpu::pack`). Nothing here is optional or left for a tracer
//! to interpret, so any difference between the two images comes from arithmetic and algorithm.
//!
//! The GPU sees only spheres, planes and triangles; rectangles, disks, boxes, cylinders and
//! Sierpinski gaskets become triangles at load time (`scene::shapes`), so both back ends see the
//! same geometry.

use glam::DVec3;

/// An RGB triple of linear radiance or reflectance.
pub type Rgb = DVec3;

#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    pub render: RenderSettings,
    pub camera: Camera,
    /// Ambient radiance `ls * color` (Suffern's `Ambient::L`).
    pub ambient: Rgb,
    pub lights: Vec<Light>,
    pub materials: Vec<Material>,
    pub spheres: Vec<Sphere>,
    pub planes: Vec<Plane>,
    pub triangles: Vec<Triangle>,
    /// Disks and cylinders among the objects the scene file gave: curved shapes whose
    /// triangles are an approximation with `segments` (`LoadOptions::segments` changes it).
    pub curved_shapes: usize,
    /// Things the loader dropped or changed, for the user to read (degenerate input).
    pub warnings: Vec<String>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SamplerKind {
    Regular,
    Jittered,
    MultiJittered,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Tonemap {
    /// Divide by the largest channel when it exceeds 1 (Suffern's default).
    MaxToOne,
    /// Clamp each channel to [0, 1].
    Clamp,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Gamma {
    /// `c^(1/g)`; the book uses 1.0.
    Power(f64),
    /// The sRGB transfer function.
    Srgb,
}

/// How secondary (reflected and shadow) rays avoid re-hitting the surface they leave.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RayOffset {
    /// Start the ray off the surface by the hit point's floating-point error bound, along the
    /// geometric normal (pbrt-v4's approach): correct at every scale and offset.
    ErrorBound,
    /// The book's fixed `kEpsilon`: start at the hit point and ignore hits with t below 1e-3
    /// (spheres, planes) or 1e-4 (triangles). Kept to show what it costs: too large near the
    /// origin, below one f32 ulp beyond |x| = 2048.
    BookEpsilon,
}

/// The floating-point width of the GPU kernel's geometry: ray origins and directions, the
/// intersection tests, hit points, normals, error bounds and ray offsets (shaders/precision.wgsl).
/// Shading, the scene's buffers and the film are f32 in both. The CPU reference is f64
/// throughout whatever this says.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Precision {
    #[default]
    F32,
    /// Needs an adapter with `SHADER_F64` (lavapipe has it; many GPUs run f64 at 1/32 or 1/64
    /// of the f32 rate).
    F64,
}

#[derive(Clone, Debug, PartialEq)]
pub struct RenderSettings {
    pub width: u32,
    pub height: u32,
    pub samples: u32,
    pub sampler: SamplerKind,
    /// Reflection depth: `trace` at depth > max_depth returns black.
    pub max_depth: u32,
    /// `max_depth = "auto"`: the depth is `MAX_DEPTH` and the bail-out decides where each path
    /// stops (`crate::bailout`).
    pub depth_auto: bool,
    /// Certified bail-out threshold in linear radiance (`crate::bailout`): a path stops where the
    /// most its remaining bounces could add is below it. 0: off, the exact render.
    pub bailout: f64,
    pub background: Rgb,
    pub tonemap: Tonemap,
    pub gamma: Gamma,
    pub ray_offset: RayOffset,
    pub precision: Precision,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Projection {
    /// Suffern's pinhole: rays through the view plane at distance `view_distance`.
    Pinhole { view_distance: f64 },
    /// Parallel rays along `-w` from the view plane through the eye.
    Orthographic,
}

/// The book's camera with its orthonormal basis already computed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    pub projection: Projection,
    pub eye: DVec3,
    /// Right, up and backward (`w` points from look_at to the eye).
    pub u: DVec3,
    pub v: DVec3,
    pub w: DVec3,
    /// Size of one pixel on the view plane: `pixel_size / zoom`.
    pub pixel_size: f64,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LightKind {
    Point {
        position: DVec3,
    },
    /// `direction` points from the scene toward the light, as in the book.
    Directional {
        direction: DVec3,
    },
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Light {
    pub kind: LightKind,
    /// Radiance `ls * color`.
    pub radiance: Rgb,
    pub shadows: bool,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MaterialKind {
    Matte,
    Phong,
    Reflective,
    Emissive,
}

/// One flat material record. Matte has `ks = kr = 0`, Phong has `kr = 0`; Emissive uses only
/// `emission`. The shading model is in `cpu::shade` (and its twin in `shaders/shade.wgsl`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    pub kind: MaterialKind,
    pub ka: f64,
    pub kd: f64,
    pub cd: Rgb,
    pub ks: f64,
    pub cs: Rgb,
    pub exp: f64,
    pub kr: f64,
    pub cr: Rgb,
    /// Emitted radiance `ls * ce` (Emissive only; zero otherwise).
    pub emission: Rgb,
}

impl Material {
    /// A material of `kind` with every coefficient zero: no light from any term until the
    /// caller sets some (the loader fills in the scene file's values and the book's defaults).
    pub fn unlit(kind: MaterialKind) -> Material {
        Material {
            kind,
            ka: 0.0,
            kd: 0.0,
            cd: DVec3::ZERO,
            ks: 0.0,
            cs: DVec3::ONE,
            exp: 1.0,
            kr: 0.0,
            cr: DVec3::ONE,
            emission: DVec3::ZERO,
        }
    }

    pub fn is_reflective(&self) -> bool {
        self.kind == MaterialKind::Reflective && self.kr > 0.0 && self.cr.max_element() > 0.0
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sphere {
    pub center: DVec3,
    pub radius: f64,
    pub material: u32,
    pub casts_shadows: bool,
}

/// An infinite plane through `point` with unit `normal`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plane {
    pub point: DVec3,
    pub normal: DVec3,
    pub material: u32,
    pub casts_shadows: bool,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Triangle {
    pub v: [DVec3; 3],
    /// Per-vertex unit normals for smooth shading; `None` shades with the geometric normal.
    pub normals: Option<[DVec3; 3]>,
    pub material: u32,
    pub casts_shadows: bool,
}

impl Triangle {
    /// Twice the area: zero for a degenerate triangle.
    pub fn double_area(&self) -> f64 {
        (self.v[1] - self.v[0]).cross(self.v[2] - self.v[0]).length()
    }
}

impl Scene {
    pub fn object_count(&self) -> usize {
        self.spheres.len() + self.planes.len() + self.triangles.len()
    }

    /// Axis-aligned bounds of the bounded objects (planes are infinite and left out).
    pub fn bounds(&self) -> Option<(DVec3, DVec3)> {
        let mut lo = DVec3::splat(f64::INFINITY);
        let mut hi = DVec3::splat(f64::NEG_INFINITY);
        for s in &self.spheres {
            lo = lo.min(s.center - s.radius);
            hi = hi.max(s.center + s.radius);
        }
        for t in &self.triangles {
            for v in t.v {
                lo = lo.min(v);
                hi = hi.max(v);
            }
        }
        (lo.x <= hi.x).then_some((lo, hi))
    }
}
