//! The resolved scene: every default applied, every value validated, world units, f64.
//!
//! Both back ends consume exactly this: the CPU reference traces it directly, the GPU back end
//! packs it into flat f32 buffers (`gpu::pack`). Nothing here is optional or left for a tracer
//! to interpret, so any difference between the two images comes from arithmetic and algorithm.
//!
//! Both back ends trace spheres, planes, quadrics (the book's open cylinders and disks, exact)
//! and triangles; rectangles, boxes, Sierpinski gaskets, NFF cones, and cylinders and disks given
//! `segments`, become triangles at load time (`scene::shapes`), so both back ends see the same
//! geometry.

use glam::DVec3;

/// An RGB triple of linear radiance or reflectance.
pub type Rgb = DVec3;

/// A scene ready to render: settings, camera, lights, materials and the primitives both back ends
/// trace, every default applied and every value checked. `load_file` and `load_str` make one from
/// TOML or NFF; `Scene::new` starts one in code. Objects name their material by index into `materials`.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    /// Image size, sampling, reflection depth and output encoding (the `[render]` table).
    pub render: RenderSettings,
    /// The camera, its basis resolved (the `[camera]` table).
    pub camera: Camera,
    /// Ambient radiance `ls * color` (Suffern's `Ambient::L`).
    pub ambient: Rgb,
    /// Point and directional lights, in file order.
    pub lights: Vec<Light>,
    /// Every material the file defines; objects refer to them by index.
    pub materials: Vec<Material>,
    /// Spheres, in file order.
    pub spheres: Vec<Sphere>,
    /// Infinite planes, in file order.
    pub planes: Vec<Plane>,
    /// Exact open cylinders and disks, in file order (a solid cylinder is three: its side and
    /// two caps).
    pub quadrics: Vec<Quadric>,
    /// Triangles in world coordinates: those the file gives and those its rectangles, disks, boxes,
    /// cylinders and Sierpinski gaskets were tessellated into, zero-area ones dropped.
    pub triangles: Vec<Triangle>,
    /// Disks and cylinders among the objects the scene file gave (an NFF file's cones and
    /// cylinders): curved shapes whose `segments` (`LoadOptions::segments`) tessellate them,
    /// which NFF cones always are and TOML disks and cylinders are when given `segments`.
    pub curved_shapes: usize,
    /// Things the loader dropped or changed, for the user to read (degenerate input).
    pub warnings: Vec<String>,
}

spelled! {
    /// Where a pixel's samples lie (`render.sampler`). Each kind puts sample `s` of N in cell
    /// `(s % m, s / m)` of an m x n grid (see `check_samples`); with one sample, all three trace the
    /// pixel centre. Positions depend only on pixel and sample index, so both back ends use the same.
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    pub enum SamplerKind {
        /// The centre of each cell.
        Regular,
        /// One hashed random point in each cell.
        Jittered,
        /// Kensler's correlated multi-jittering: jittered, and each of the N fine rows and N fine columns
        /// holds one sample (the default).
        MultiJittered,
    }
}

spelled! {
    /// How out-of-gamut linear colours are brought into [0, 1] (`render.tonemap`): for PNG output and
    /// for the comparator's display bound. EXR output is not tone mapped.
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    pub enum Tonemap {
        /// Divide by the largest channel when it exceeds 1 (Suffern's default).
        MaxToOne,
        /// Clamp each channel to [0, 1].
        Clamp,
    }
}

/// The encoding PNG output applies after tone mapping (`render.gamma`); EXR output stays linear.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Gamma {
    /// `c^(1/g)`; the book uses 1.0.
    Power(f64),
    /// The sRGB transfer function.
    Srgb,
}

spelled! {
    /// How secondary (reflected and shadow) rays avoid re-hitting the surface they leave
    /// (`render.ray_offset`).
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
}

spelled! {
    /// The floating-point width of the GPU kernel's geometry: ray origins and directions, the
    /// intersection tests, hit points, normals, error bounds and ray offsets (shaders/precision.wgsl).
    /// Shading, the scene's buffers and the film are f32 in both. The CPU reference is f64
    /// throughout whatever this says (`render.precision`).
    #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
    pub enum Precision {
        /// f32 geometry (the default); runs on every adapter.
        #[default]
        F32,
        /// Needs an adapter with `SHADER_F64` (lavapipe has it; many GPUs run f64 at 1/32 or 1/64
        /// of the f32 rate).
        F64,
    }
}

/// The `[render]` table resolved. `RenderSettings::default()` is what a file that leaves every key
/// out gets (docs/scene-format.md).
#[derive(Clone, Debug, PartialEq)]
pub struct RenderSettings {
    /// Image width in pixels, 1..=`MAX_IMAGE_SIDE`.
    pub width: u32,
    /// Image height in pixels, 1..=`MAX_IMAGE_SIDE`.
    pub height: u32,
    /// Samples per pixel, 1..=`MAX_SAMPLES`, a count that fills its sampling grid
    /// (`check_samples`); 1 traces the pixel centre.
    pub samples: u32,
    /// Sample pattern inside a pixel (used only when `samples` > 1).
    pub sampler: SamplerKind,
    /// Reflection depth: `trace` at depth > max_depth returns black.
    pub max_depth: u32,
    /// `max_depth = "auto"`: the depth is `MAX_DEPTH` and the bail-out decides where each path
    /// stops (`crate::bailout`).
    pub depth_auto: bool,
    /// Certified bail-out threshold in linear radiance (`crate::bailout`): a path stops where the
    /// most its remaining bounces could add is below it. 0: off, the exact render.
    pub bailout: f64,
    /// Radiance of a ray that hits nothing.
    pub background: Rgb,
    /// Tone mapping for PNG output and for the display bound of comparisons.
    pub tonemap: Tonemap,
    /// Encoding of PNG output, after tone mapping.
    pub gamma: Gamma,
    /// How reflected and shadow rays avoid the surface they start on (both back ends).
    pub ray_offset: RayOffset,
    /// Floating-point width of the GPU kernel's geometry; the CPU reference is f64 regardless.
    pub precision: Precision,
}

/// How the camera turns a point on the view plane into a ray (`camera.type`, `ProjectionType`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Projection {
    /// Suffern's pinhole: rays through the view plane at distance `view_distance`.
    Pinhole {
        /// Eye to view plane (the book's `d`), in view-plane units; the loader derives it from
        /// `fov` when the file gives that instead.
        view_distance: f64,
    },
    /// Parallel rays along `-w` from the view plane through the eye.
    Orthographic,
}

spelled! {
    /// The `camera.type` of a `Projection`, as the scene file spells it.
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    pub enum ProjectionType {
        /// `Projection::Pinhole`.
        Pinhole,
        /// `Projection::Orthographic`.
        Orthographic,
    }
}

/// The book's camera with its orthonormal basis already computed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Pinhole or orthographic, with the pinhole's view distance.
    pub projection: Projection,
    /// Camera position in world coordinates.
    pub eye: DVec3,
    /// Right, up and backward (`w` points from look_at to the eye).
    pub u: DVec3,
    /// Unit up vector of the image, `w x u`.
    pub v: DVec3,
    /// Unit backward vector, from `look_at` toward the eye: the camera looks along `-w`.
    pub w: DVec3,
    /// Size of one pixel on the view plane: `pixel_size / zoom`.
    pub pixel_size: f64,
}

/// Where a light shines from (`type` of a `[[lights]]` table, `LightType`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LightKind {
    /// A point light, without distance attenuation as in the book.
    Point {
        /// Light position in world coordinates; shadow rays end here.
        position: DVec3,
    },
    /// `direction` points from the scene toward the light, as in the book.
    Directional {
        /// Unit vector toward the light; shadow rays along it have no end.
        direction: DVec3,
    },
}

spelled! {
    /// The `type` of a `LightKind`, as the scene file spells it.
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    pub enum LightType {
        /// `LightKind::Point`.
        Point,
        /// `LightKind::Directional`.
        Directional,
    }
}

/// One light of the `[[lights]]` array.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Light {
    /// Point or directional, with its position or direction.
    pub kind: LightKind,
    /// Radiance `ls * color`.
    pub radiance: Rgb,
    /// Whether its direct light is tested with shadow rays (`shadows`; default false, as in the book).
    pub shadows: bool,
}

spelled! {
    /// The book's material class, which decides which coefficients of a `Material` take part
    /// (`type` of a `[materials.NAME]` table).
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    pub enum MaterialKind {
        /// Ambient plus Lambertian diffuse (`ka`, `kd`, `cd`).
        Matte,
        /// Matte plus a glossy highlight (`ks`, `cs`, `exp`).
        Phong,
        /// Phong plus a perfect mirror (`kr`, `cr`), as the book's Reflective extends Phong.
        Reflective,
        /// Emits `emission` on both sides and nothing else: no lighting, no reflection.
        Emissive,
        /// The book's Transparent (ch. 27): Phong plus a perfect mirror (`kr`, `cr`) and a
        /// perfect transmitter (`kt`, `ior`), whose transmitted radiance is scaled by `kt / eta^2`;
        /// past the critical angle the whole of the reflected ray returns (total internal
        /// reflection), whatever `kr`. Inside is the side the shading normal points away from.
        Transparent,
        /// The book's Dielectric (ch. 28): Phong plus a Fresnel reflector and transmitter for
        /// an interface between the indices `eta_in` (inside) and `eta_out`, with colour
        /// filters `cf_in` and `cf_out` raised to the distance a ray then travels on that side.
        Dielectric,
    }
}

/// One flat material record. Matte has `ks = kr = 0`, Phong has `kr = 0`; Emissive uses only
/// `emission`. The shading model is in `cpu::shade` (and its twin in `shaders/shade.wgsl`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    /// The material class: which of the coefficients below are used.
    pub kind: MaterialKind,
    /// Ambient reflection coefficient, >= 0.
    pub ka: f64,
    /// Diffuse reflection coefficient, >= 0.
    pub kd: f64,
    /// Diffuse colour (reflectance), also scaling the ambient term.
    pub cd: Rgb,
    /// Specular (glossy highlight) coefficient, >= 0.
    pub ks: f64,
    /// Specular colour.
    pub cs: Rgb,
    /// Phong exponent of the highlight, > 0.
    pub exp: f64,
    /// Perfect-mirror reflection coefficient, >= 0.
    pub kr: f64,
    /// Mirror reflection colour.
    pub cr: Rgb,
    /// Emitted radiance `ls * ce` (Emissive only; zero otherwise).
    pub emission: Rgb,
    /// Transmission coefficient, >= 0 (Transparent only; zero otherwise).
    pub kt: f64,
    /// Index of refraction of the inside relative to the outside, > 0: a Transparent's `ior`,
    /// a Dielectric's `eta_in / eta_out` (only the ratio enters Snell's law and Fresnel's
    /// equations); 1 otherwise.
    pub ior: f64,
    /// A Dielectric's filter colours inside and outside, in [0, 1] per channel: a ray that
    /// travels a distance `t` on that side is scaled by `cf^t` (book: `cf.powc(t)`). White
    /// (no filter) for every other material.
    pub cf_in: Rgb,
    /// See `cf_in`.
    pub cf_out: Rgb,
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
            kt: 0.0,
            ior: 1.0,
            cf_in: DVec3::ONE,
            cf_out: DVec3::ONE,
        }
    }

    /// Whether a hit on this material spawns a reflected ray (depth allowing): a Reflective
    /// material with `kr > 0` and some channel of `cr` above zero. A Transparent one reflects
    /// by its own rule (`transmits`).
    pub fn is_reflective(&self) -> bool {
        self.kind == MaterialKind::Reflective && self.kr > 0.0 && self.cr.max_element() > 0.0
    }

    /// Whether a hit on this material spawns a transmitted ray, or at total internal
    /// reflection a reflected one (depth allowing): every Transparent and Dielectric material.
    pub fn transmits(&self) -> bool {
        matches!(self.kind, MaterialKind::Transparent | MaterialKind::Dielectric)
    }

    /// Whether some ray leaving a hit on this material is filtered by distance (a Dielectric
    /// with a filter colour below white in some channel).
    pub fn filters(&self) -> bool {
        self.kind == MaterialKind::Dielectric && self.cf_in.min(self.cf_out).min_element() < 1.0
    }

    /// The most one hit's children can carry in all, per channel, over both sides of the
    /// surface: total internal reflection returns the reflected ray whole (1), otherwise the
    /// mirror part plus `kt / eta^2` with `eta` = `ior` entering and `1 / ior` leaving
    /// (`crate::bailout` bounds a subtree with it). A Dielectric's `F + (1 - F) / eta^2` is at
    /// most the larger of 1 and `1 / eta^2`, and its filters only take away. `kr cr` for a
    /// mirror, zero for the rest.
    pub fn branch_weight(&self) -> Rgb {
        match self.kind {
            MaterialKind::Dielectric => DVec3::splat(self.ior.powi(2).max(self.ior.powi(-2)).max(1.0)),
            MaterialKind::Transparent => {
                let scale = self.ior.powi(2).max(self.ior.powi(-2));
                (self.kr * self.cr + DVec3::splat(self.kt * scale)).max(DVec3::ONE)
            }
            _ if self.is_reflective() => self.kr * self.cr,
            _ => DVec3::ZERO,
        }
    }
}

/// A sphere (`type = "sphere"`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sphere {
    /// Centre in world coordinates.
    pub center: DVec3,
    /// Radius in world units, > 0.
    pub radius: f64,
    /// Index into `Scene::materials`.
    pub material: u32,
    /// Whether it blocks shadow rays (`shadows`, default true).
    pub casts_shadows: bool,
}

/// An infinite plane through `point` with unit `normal`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plane {
    /// A point on the plane, in world coordinates.
    pub point: DVec3,
    /// Unit normal; surfaces are two-sided, so either sign shades the same.
    pub normal: DVec3,
    /// Index into `Scene::materials`.
    pub material: u32,
    /// Whether it blocks shadow rays (`shadows`, default true).
    pub casts_shadows: bool,
}

/// Which quadric a `Quadric` is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum QuadricKind {
    /// The book's OpenCylinder, about any axis: the points at distance `radius` from the axis
    /// between `base` and `base + height * axis`, seen from both sides; its geometric normal
    /// points away from the axis.
    Cylinder,
    /// The book's Disk: the points of the plane through `base` with normal `axis` within
    /// `radius` of `base`; `height` is 0.
    Disk,
}

/// An exact curved shape in world coordinates, traced as the quadric it is on both back ends
/// (`cpu::intersect::quadric`, WGSL `quadric_t`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Quadric {
    /// Cylinder or disk.
    pub kind: QuadricKind,
    /// A cylinder's axis point at its start; a disk's centre.
    pub base: DVec3,
    /// Unit vector: a cylinder's axis (start to end), a disk's normal.
    pub axis: DVec3,
    /// A cylinder's length along `axis`, > 0; 0 for a disk.
    pub height: f64,
    /// Radius, > 0.
    pub radius: f64,
    /// Index into `Scene::materials`.
    pub material: u32,
    /// Whether it blocks shadow rays (`shadows`, default true).
    pub casts_shadows: bool,
}

impl Quadric {
    /// Axis-aligned bounds: a disk of radius r about unit normal n reaches r sqrt(1 - n_i^2)
    /// along axis i; a cylinder is the hull of its two end disks.
    pub fn bounds(&self) -> (DVec3, DVec3) {
        let n = self.axis;
        let reach = (DVec3::ONE - n * n).max(DVec3::ZERO).map(f64::sqrt) * self.radius;
        let end = self.base + self.height * n;
        (self.base.min(end) - reach, self.base.max(end) + reach)
    }
}

/// A triangle in world coordinates: one the file gives, or one of a tessellated shape's.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Triangle {
    /// The three vertices, in world coordinates.
    pub v: [DVec3; 3],
    /// Per-vertex unit normals for smooth shading; `None` shades with the geometric normal.
    pub normals: Option<[DVec3; 3]>,
    /// Index into `Scene::materials`.
    pub material: u32,
    /// Whether it blocks shadow rays (`shadows` of the object it came from, default true).
    pub casts_shadows: bool,
}

impl Triangle {
    /// Twice the area: zero for a degenerate triangle.
    pub fn double_area(&self) -> f64 {
        (self.v[1] - self.v[0]).cross(self.v[2] - self.v[0]).length()
    }
}

impl Scene {
    /// How many primitives the tracers see: spheres, planes, quadrics and triangles (a box
    /// counts as its 12 triangles, a solid cylinder as its 3 quadrics).
    pub fn object_count(&self) -> usize {
        self.spheres.len() + self.planes.len() + self.quadrics.len() + self.triangles.len()
    }

    /// Axis-aligned bounds of the bounded objects (planes are infinite and left out).
    pub fn bounds(&self) -> Option<(DVec3, DVec3)> {
        let mut lo = DVec3::splat(f64::INFINITY);
        let mut hi = DVec3::splat(f64::NEG_INFINITY);
        for s in &self.spheres {
            lo = lo.min(s.center - s.radius);
            hi = hi.max(s.center + s.radius);
        }
        for q in &self.quadrics {
            let (a, b) = q.bounds();
            lo = lo.min(a);
            hi = hi.max(b);
        }
        for t in &self.triangles {
            for v in t.v {
                lo = lo.min(v);
                hi = hi.max(v);
            }
        }
        (lo.x <= hi.x).then_some((lo, hi))
    }

    /// Per material, whether some object uses it: only those can change the image.
    pub fn materials_in_use(&self) -> Vec<bool> {
        let mut used = vec![false; self.materials.len()];
        let ids = self.spheres.iter().map(|s| s.material).chain(self.planes.iter().map(|p| p.material));
        let ids = ids.chain(self.quadrics.iter().map(|q| q.material));
        for m in ids.chain(self.triangles.iter().map(|t| t.material)) {
            used[m as usize] = true;
        }
        used
    }

    /// Whether some object's material transmits (`Material::transmits`): the kernel then
    /// carries a stack of pending branches, and the bail-out's budget is shared among a sample's
    /// branches (`bailout::Bailout::skips`).
    pub fn has_transmission(&self) -> bool {
        self.materials.iter().zip(self.materials_in_use()).any(|(m, used)| used && m.transmits())
    }

    /// Whether some object casts shadows. Without one, no shadow ray can be blocked, so neither
    /// back end casts (or counts) any: the rule in `crate::stats`.
    pub fn has_shadow_casters(&self) -> bool {
        self.spheres.iter().any(|s| s.casts_shadows)
            || self.planes.iter().any(|p| p.casts_shadows)
            || self.quadrics.iter().any(|q| q.casts_shadows)
            || self.triangles.iter().any(|t| t.casts_shadows)
    }
}
