//! The scene as flat `#[repr(C)]` Pod buffers for the kernel. Each struct's WGSL twin is in
//! `shaders/pack.wgsl` (same name without the `Gpu` prefix); `tests/suite/layout.rs` checks sizes and
//! member offsets against naga's layouter, which is what makes the explicit `_pad` fields safe.
//!
//! Precision: the host works in f64 and makes the eye the origin before converting to f32, so a
//! scene translated by 1e5 packs to the same f32 values as the original. Planes store their point
//! nearest the eye for the same reason. Material products (ka cd La, kd cd / pi, ...) are formed
//! in f64 and rounded once.

use bytemuck::{Pod, Zeroable};
use glam::DVec3;

use super::bvh::{self, GpuBvhNode};
use crate::bailout::{self, Bailout};
use crate::sampling::{grid, sampler_code};
use crate::scene::{LightKind, MaterialKind, Projection, QuadricKind, Scene, Triangle};

fn v3(v: DVec3) -> [f32; 3] {
    v.as_vec3().to_array()
}

/// `Settings` in shaders/pack.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct GpuSettings {
    /// The camera basis (`scene::Camera::u`, `v`, `w`), in f32.
    pub cam_u: [f32; 3],
    /// Size of one pixel on the view plane.
    pub pixel_size: f32,
    /// `scene::Camera::v`.
    pub cam_v: [f32; 3],
    /// The pinhole's eye to view plane distance (0 for orthographic).
    pub view_distance: f32,
    /// `scene::Camera::w`.
    pub cam_w: [f32; 3],
    /// 0: pinhole, 1: orthographic.
    pub projection: u32,
    /// Radiance of a ray that hits nothing.
    pub background: [f32; 3],
    /// Reflection depth.
    pub max_depth: u32,
    /// Frame width in pixels.
    pub width: u32,
    /// Frame height in pixels.
    pub height: u32,
    /// Samples per pixel.
    pub samples: u32,
    /// The sampler (`sampling::sampler_code`).
    pub sampler: u32,
    /// Columns of the sampling grid (`sampling::grid`).
    pub grid_m: u32,
    /// Rows of the sampling grid.
    pub grid_n: u32,
    /// Spheres the flat loop tests.
    pub num_spheres: u32,
    /// Planes.
    pub num_planes: u32,
    /// Triangles packed (zero-area ones left out).
    pub num_triangles: u32,
    /// Lights.
    pub num_lights: u32,
    /// The current tile's first column.
    pub tile_x: u32,
    /// The current tile's first row.
    pub tile_y: u32,
    /// The current tile's index in the render's plan.
    pub tile_index: u32,
    /// Texels per row of the film buffer: the width, padded to 256 bytes (16 texels).
    pub film_row: u32,
    /// The certified bail-out threshold (`crate::bailout`); 0 when off.
    pub bailout: f32,
    /// Spheres in the BVH, in its slot order: all of the scene's or none. `num_spheres` counts
    /// those the flat loop tests (then none are in the tree).
    pub num_bvh_spheres: u32,
    /// The window being rendered (`output::Window`): its first column, the column after its
    /// last, and the row after its last. Film rows start at `window_x0`.
    pub window_x0: u32,
    /// The column after the window's last.
    pub window_x1: u32,
    /// The row after the window's last.
    pub window_y1: u32,
    /// With spheres in the BVH: the 16-byte word of the BVH buffer where its slot references
    /// (`Packed::bvh_refs`) start, after the nodes.
    pub bvh_refs: u32,
    /// This dispatch's samples of each pixel, `sample_begin..sample_end` of `samples`
    /// (`Tuning::pass_samples`): a pass after the first continues the sums in the film.
    pub sample_begin: u32,
    /// The sample after this dispatch's last (see `sample_begin`).
    pub sample_end: u32,
    /// 1 where some material in use transmits (`Scene::has_transmission`): the general
    /// kernel then traces with its stack (`trace_branching`), and otherwise as before.
    pub transmits: u32,
    /// Exact cylinders and disks the flat loop tests (none when they are in the BVH).
    pub num_quadrics: u32,
    /// Quadrics in the BVH, in its slot order: all of the scene's or none, as for spheres.
    pub num_bvh_quadrics: u32,
    /// 1 where the BVH holds spheres or quadrics and the triangles, at most `SMALL_TRIANGLES`,
    /// are tested one by one beside it instead of in it (`FLAT_TRIANGLES` in shaders/scene.wgsl).
    pub flat_triangles: u32,
    /// Padding to WGSL's 16-byte struct size.
    pub _pad1: u32,
    /// Padding.
    pub _pad2: u32,
}

/// `Sphere` in shaders/pack.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct GpuSphere {
    /// Centre, relative to the eye.
    pub center: [f32; 3],
    /// Radius.
    pub radius: f32,
    /// Index into the material buffer.
    pub material: u32,
    /// 1 when it blocks shadow rays.
    pub casts_shadows: u32,
    /// Padding to WGSL's 16-byte struct alignment.
    pub _pad0: u32,
    /// Padding.
    pub _pad1: u32,
}

/// `Plane` in shaders/pack.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct GpuPlane {
    /// The plane's point nearest the eye, relative to the eye.
    pub point: [f32; 3],
    /// Index into the material buffer.
    pub material: u32,
    /// Unit normal.
    pub normal: [f32; 3],
    /// 1 when it blocks shadow rays.
    pub casts_shadows: u32,
}

/// `Triangle` in shaders/pack.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct GpuTriangle {
    /// First vertex, relative to the eye.
    pub v0: [f32; 3],
    /// Index into the material buffer.
    pub material: u32,
    /// Second vertex, relative to the eye.
    pub v1: [f32; 3],
    /// 1 when it blocks shadow rays.
    pub casts_shadows: u32,
    /// Third vertex, relative to the eye.
    pub v2: [f32; 3],
    /// Index of its vertex normals in the normal buffer, or `NO_NORMALS`.
    pub normals: u32,
    /// Unit geometric normal, from the f64 vertices.
    pub ng: [f32; 3],
    /// Padding.
    pub _pad0: u32,
}

/// `Quadric` in shaders/pack.wgsl: an exact cylinder side or disk (`scene::Quadric`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct GpuQuadric {
    /// The cylinder's axis start or the disk's centre, relative to the eye.
    pub base: [f32; 3],
    /// Radius.
    pub radius: f32,
    /// Unit axis (cylinder) or normal (disk).
    pub axis: [f32; 3],
    /// The cylinder's length along the axis; 0 for a disk.
    pub height: f32,
    /// 0: cylinder, 1: disk.
    pub kind: u32,
    /// Index into the material buffer.
    pub material: u32,
    /// 1 when it blocks shadow rays.
    pub casts_shadows: u32,
    /// Padding.
    pub _pad0: u32,
}

/// `TriNormals` in shaders/pack.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct GpuTriNormals {
    /// Unit normal at `v0` (w unused).
    pub n0: [f32; 4],
    /// Unit normal at `v1`.
    pub n1: [f32; 4],
    /// Unit normal at `v2`.
    pub n2: [f32; 4],
}

/// `Material` in shaders/pack.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct GpuMaterial {
    /// `ka cd` times the ambient radiance.
    pub ambient: [f32; 3],
    /// Phong exponent.
    pub exp: f32,
    /// `kd cd / pi`.
    pub diffuse: [f32; 3],
    /// 1 for an emissive material.
    pub emissive: u32,
    /// `ks cs`.
    pub specular: [f32; 3],
    /// 1 when `ks > 0`.
    pub has_specular: u32,
    /// `kr cr`; a Dielectric's `cf_in`.
    pub reflect: [f32; 3],
    /// 1 when a hit spawns a mirror reflection (`scene::Material::is_reflective`); a
    /// Dielectric's `ior` (`eta_in / eta_out`) as f32 bits. A scene with a Dielectric transmits,
    /// so its kernel asks `transmits` before it reads this (`trace_branching`).
    pub reflects: u32,
    /// Emitted radiance; where the material `transmits`, which emits nothing, a Transparent's
    /// `kt`, `ior` and 0, a Dielectric's `cf_out`: the material stays five vec4s, the size the
    /// register copies of a small scene were tuned for.
    pub emission: [f32; 3],
    /// 0: no transmission; 1: Transparent; 2: Dielectric (`scene::Material::transmits`).
    pub transmits: u32,
}

/// `Light` in shaders/pack.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct GpuLight {
    /// Point light: position relative to the eye; directional: unit direction toward the light.
    pub position: [f32; 3],
    /// 0: point, 1: directional.
    pub kind: u32,
    /// Radiance.
    pub radiance: [f32; 3],
    /// 1 when its direct light is tested with shadow rays (and something can block them).
    pub shadows: u32,
}

/// Capacities of `SmallScene` in shaders/pack.wgsl: spheres,
pub const SMALL_SPHERES: usize = 64;
/// planes,
pub const SMALL_PLANES: usize = 32;
/// quadrics,
pub const SMALL_QUADRICS: usize = 16;
/// lights
pub const SMALL_LIGHTS: usize = 16;
/// and materials.
pub const SMALL_MATERIALS: usize = 64;
/// Triangles are copied only when there are at most this many (the kernel then tests them all,
/// from registers, instead of walking the BVH); equal to `shader::UNROLL_LIMIT`.
pub const SMALL_TRIANGLES: usize = 16;

/// `SmallScene` in shaders/pack.wgsl: the spheres, planes, quadrics, lights and materials of a
/// scene that fits, and its triangles when there are at most `SMALL_TRIANGLES`, as one uniform
/// buffer (10.25 KiB, within every adapter's 16 KiB minimum uniform binding).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct GpuSmallScene {
    /// The first `num_spheres` are the scene's.
    pub spheres: [GpuSphere; SMALL_SPHERES],
    /// The first `num_planes` are the scene's.
    pub planes: [GpuPlane; SMALL_PLANES],
    /// The first `num_lights` are the scene's.
    pub lights: [GpuLight; SMALL_LIGHTS],
    /// The scene's materials, zero-filled after them.
    pub materials: [GpuMaterial; SMALL_MATERIALS],
    /// The scene's triangles, when there are at most `SMALL_TRIANGLES`.
    pub triangles: [GpuTriangle; SMALL_TRIANGLES],
    /// The first `num_quadrics` are the scene's.
    pub quadrics: [GpuQuadric; SMALL_QUADRICS],
}

/// Texels per row of the BVH walk's textures (`TEXEL_ROW_BITS` in shaders/bvh.wgsl): a power
/// of two, so the kernel finds a word's texel by mask and shift.
pub(crate) const TEXEL_ROW: u32 = 1 << 12;

/// Rows of the texture `buffers::texels` makes of `bytes` (16-byte words, `TEXEL_ROW` a row).
pub(crate) fn texel_rows(bytes: usize) -> u32 {
    ((bytes / 16).max(1) as u32).div_ceil(TEXEL_ROW)
}

/// Bytes per row of the film and its readback: 16 bytes per texel, padded to 256
/// (`COPY_BYTES_PER_ROW_ALIGNMENT`); `GpuSettings::film_row` is this in texels.
pub fn padded_row_bytes(width: u32) -> u64 {
    let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT as u64;
    (width as u64 * 16).div_ceil(align) * align
}

/// `NO_NORMALS` in shaders/pack.wgsl.
pub const NO_NORMALS: u32 = u32::MAX;

/// Every buffer the kernel reads, ready to upload. Empty arrays get one zeroed element (storage
/// bindings cannot be empty); the counts in `settings` say how many are real.
#[derive(Clone, Debug)]
pub struct Packed {
    /// The uniform settings.
    pub settings: GpuSettings,
    /// Spheres (in the BVH's slot order when it holds them).
    pub spheres: Vec<GpuSphere>,
    /// Planes.
    pub planes: Vec<GpuPlane>,
    /// Exact cylinders and disks, in the scene's order.
    pub quadrics: Vec<GpuQuadric>,
    /// Triangles, in the BVH's slot order.
    pub triangles: Vec<GpuTriangle>,
    /// Vertex normals of the smooth triangles.
    pub tri_normals: Vec<GpuTriNormals>,
    /// Materials, by the scene's index.
    pub materials: Vec<GpuMaterial>,
    /// Lights.
    pub lights: Vec<GpuLight>,
    /// The hierarchy over the triangles and, when there are many, the spheres; `triangles`, and
    /// `spheres` when `settings.num_bvh_spheres` is not 0, are in its slot order.
    pub bvh: Vec<GpuBvhNode>,
    /// With spheres in the hierarchy, its slots' primitives (`bvh::Bvh::refs`), padded to
    /// whole words; bound after the nodes, from word `settings.bvh_refs`.
    pub bvh_refs: Vec<u32>,
    /// The same spheres, planes, lights and materials (and triangles, when at most
    /// `SMALL_TRIANGLES`) as one uniform block, when they fit
    /// (all zero otherwise).
    pub small: Box<GpuSmallScene>,
    /// Whether `small` holds the scene (the kernel then reads it instead of storage).
    pub fits_small: bool,
    /// The bail-out's bound table, `BAILOUT_ENTRIES` entries (`bailout::kernel_table`).
    pub bailout_table: Vec<[f32; 4]>,
    /// Levels of the BVH, the root counting 1 (0 when it is empty).
    pub bvh_depth: usize,
    /// Wall time of the BVH build on the host, in milliseconds.
    pub bvh_build_ms: f64,
}

impl Packed {
    /// The scene's storage buffers as the kernel binds them, by name, with their sizes in
    /// bytes: what `tiles::check_limits` holds against the binding limit and `whitted info`
    /// reports.
    pub fn buffers(&self) -> [(&'static str, usize); 8] {
        [
            ("sphere", size_of_val(&self.spheres[..])),
            ("plane", size_of_val(&self.planes[..])),
            ("quadric", size_of_val(&self.quadrics[..])),
            ("triangle", size_of_val(&self.triangles[..])),
            ("vertex-normal", size_of_val(&self.tri_normals[..])),
            ("material", size_of_val(&self.materials[..])),
            ("light", size_of_val(&self.lights[..])),
            ("BVH", size_of_val(&self.bvh[..]) + size_of_val(&self.bvh_refs[..])),
        ]
    }

    /// The BVH buffer's contents: the nodes, then the slot references.
    pub fn bvh_bytes(&self) -> Vec<u8> {
        [bytemuck::cast_slice(&self.bvh[..]), bytemuck::cast_slice(&self.bvh_refs[..])].concat()
    }
}

/// The eye-relative box of the quadric the kernel tests, `q`'s f32 values: the exact bounds of
/// that shape (`scene::Quadric::bounds` on the f32 values widened to f64), widened on every side
/// by what the kernel's test admits beyond it, so that no hit it would report lies outside.
///
/// The test (`quadric_t` in shaders/intersect.wgsl) accepts points past a cylinder's ends or a
/// disk's rim by its `rim_slack`, `ERR_K * EPS * (|base| + |o - base| + t)` (max norms), with
/// `ERR_K * EPS` = 64 * 2^-24. For a ray whose origin `o` and hit lie within `reach` of the eye
/// (every ray but those leaving a plane beyond the bounded objects), `|o - base| <= reach +
/// |base|` and `t <= 2 sqrt(3) reach`, so the slack is below `ERR_K * EPS * (2 |base| + 5 reach)`.
/// The kernel's own rounding of the axis projection (its axis is unit only to f32) and of the
/// radius test is far below that, and the slab test widens each box by `BOX_WIDEN` on top.
fn quadric_box(q: &GpuQuadric, reach: f64) -> (DVec3, DVec3) {
    let f = |v: [f32; 3]| DVec3::from(v.map(f64::from));
    let (base, axis) = (f(q.base), f(q.axis));
    let exact = crate::scene::Quadric {
        kind: if q.kind == 0 { QuadricKind::Cylinder } else { QuadricKind::Disk },
        base,
        axis,
        height: q.height as f64,
        radius: q.radius as f64 * (1.0 + 4.0 * f32::EPSILON as f64),
        material: q.material,
        casts_shadows: q.casts_shadows != 0,
    };
    let (lo, hi) = exact.bounds();
    let slack = 64.0 * 2f64.powi(-24) * (2.0 * base.abs().max_element() + 5.0 * reach);
    (lo - slack, hi + slack)
}

/// Whether a scene's `count` spheres (or quadrics) go into the BVH, for the count from which
/// they do (`Tuning::bvh_spheres_from`): all of them or none. Render's choice of `--accel auto`
/// asks it too, since the driver's structures would leave them to the flat loop.
pub fn in_tree(count: usize, from: usize) -> bool {
    count > 0 && count >= from
}

fn non_empty<T: Zeroable>(mut v: Vec<T>) -> Vec<T> {
    if v.is_empty() {
        v.push(T::zeroed());
    }
    v
}

/// Entries of `BailoutTable` in shaders/pack.wgsl: one per reflection a ray may still take,
/// 0..=`scene::MAX_DEPTH`. 16 KiB as a uniform block, within every adapter's 16 KiB minimum.
pub const BAILOUT_ENTRIES: usize = crate::scene::MAX_DEPTH as usize + 1;

/// The scene packed with its own bail-out (`Bailout::of`), its spheres in the BVH from the
/// default count (`tuning::BVH_SPHERES_FROM`).
pub fn pack(scene: &Scene) -> Packed {
    pack_with(scene, &Bailout::of(scene), super::tuning::BVH_SPHERES_FROM)
}

/// The scene packed with the bail-out `bailout` (tests give another rule than the scene's), its
/// spheres in the BVH when it has at least `bvh_spheres_from` of them (`Tuning::bvh_spheres_from`;
/// fewer stay in the flat list).
pub fn pack_with(scene: &Scene, bailout: &Bailout, bvh_spheres_from: usize) -> Packed {
    let eye = scene.camera.eye;
    let r = &scene.render;
    let (grid_m, grid_n) = grid(r.samples);
    let (projection, view_distance) = match scene.camera.projection {
        Projection::Pinhole { view_distance } => (0, view_distance),
        Projection::Orthographic => (1, 0.0),
    };
    let settings = GpuSettings {
        cam_u: v3(scene.camera.u),
        pixel_size: scene.camera.pixel_size as f32,
        cam_v: v3(scene.camera.v),
        view_distance: view_distance as f32,
        cam_w: v3(scene.camera.w),
        projection,
        background: v3(r.background),
        max_depth: r.max_depth,
        width: r.width,
        height: r.height,
        samples: r.samples,
        sampler: sampler_code(r.sampler),
        grid_m,
        grid_n,
        num_spheres: scene.spheres.len() as u32,
        num_planes: scene.planes.len() as u32,
        num_triangles: 0, // set below, to the triangles actually packed
        num_lights: scene.lights.len() as u32,
        tile_x: 0,
        tile_y: 0,
        tile_index: 0,
        film_row: (padded_row_bytes(r.width) / 16) as u32,
        bailout: bailout.eps as f32,
        num_bvh_spheres: 0, // set below
        // The whole frame; a render of a window sets its own (src/gpu/render.rs).
        window_x0: 0,
        window_x1: r.width,
        window_y1: r.height,
        bvh_refs: 0, // set below
        // Every sample in one pass; a render in passes sets each dispatch's (src/gpu/render.rs).
        sample_begin: 0,
        sample_end: r.samples,
        transmits: scene.has_transmission() as u32,
        num_quadrics: 0,     // set below
        num_bvh_quadrics: 0, // set below
        flat_triangles: 0,   // set below
        _pad1: 0,
        _pad2: 0,
    };
    let spheres: Vec<GpuSphere> = scene
        .spheres
        .iter()
        .map(|s| GpuSphere {
            center: v3(s.center - eye),
            radius: s.radius as f32,
            material: s.material,
            casts_shadows: s.casts_shadows as u32,
            _pad0: 0,
            _pad1: 0,
        })
        .collect();
    let planes: Vec<GpuPlane> = scene
        .planes
        .iter()
        .map(|p| GpuPlane {
            // The plane's point nearest the eye, relative to the eye.
            point: v3(p.normal * (p.point - eye).dot(p.normal)),
            material: p.material,
            normal: v3(p.normal),
            casts_shadows: p.casts_shadows as u32,
        })
        .collect();
    let quadrics: Vec<GpuQuadric> = scene
        .quadrics
        .iter()
        .map(|q| GpuQuadric {
            base: v3(q.base - eye),
            radius: q.radius as f32,
            axis: v3(q.axis),
            height: q.height as f32,
            kind: match q.kind {
                QuadricKind::Cylinder => 0,
                QuadricKind::Disk => 1,
            },
            material: q.material,
            casts_shadows: q.casts_shadows as u32,
            _pad0: 0,
        })
        .collect();
    let mut tri_normals = Vec::new();
    // Zero-area triangles (repeated or collinear vertices, to f64 precision) are left out: their
    // normal would be NaN, and once rounded to f32 relative to the eye their vertices are no
    // longer exactly collinear, so the kernel's watertight test can hit them. The CPU reference
    // never hits them either (`cpu::intersect::triangle` rejects a zero cross product).
    let packable: Vec<Triangle> = scene
        .triangles
        .iter()
        .filter(|t| {
            let len2 = (t.v[1] - t.v[0]).cross(t.v[2] - t.v[0]).length_squared();
            len2 > 0.0 && len2 < f64::INFINITY
        })
        .copied()
        .collect();
    // Spheres in the tree are bounded by the f32 centre and radius the kernel tests, so that
    // rounding to f32 cannot move a sphere outside its box.
    let in_bvh = in_tree(spheres.len(), bvh_spheres_from);
    let sphere_bounds: Vec<(DVec3, DVec3)> = if in_bvh {
        spheres
            .iter()
            .map(|s| {
                let (c, r) = (DVec3::from(s.center.map(f64::from)), s.radius as f64);
                (c - r, c + r)
            })
            .collect()
    } else {
        Vec::new()
    };
    // Quadrics go into the tree from the same count as spheres: below it the register path
    // wins, above it the tree (docs/lavapipe.md, "Quadrics in the BVH").
    let quadrics_in_bvh = in_tree(quadrics.len(), bvh_spheres_from);
    let quadric_bounds: Vec<(DVec3, DVec3)> = if quadrics_in_bvh {
        let reach = scene.bounds().map_or(0.0, |(lo, hi)| (lo - eye).abs().max((hi - eye).abs()).max_element());
        quadrics.iter().map(|q| quadric_box(q, reach)).collect()
    } else {
        Vec::new()
    };
    // A few triangles beside spheres or quadrics in the tree (a floor) stay out of it and are
    // tested one by one (`FLAT_TRIANGLES` in shaders/scene.wgsl says why), in the scene's order.
    let flat_triangles = (in_bvh || quadrics_in_bvh) && packable.len() <= SMALL_TRIANGLES;
    let in_tree: &[Triangle] = if flat_triangles { &[] } else { &packable };
    // Packed in the BVH's slot order, so a leaf's triangles (or spheres, or quadrics) are contiguous.
    let started = std::time::Instant::now();
    let hierarchy = bvh::build_with(in_tree, &sphere_bounds, &quadric_bounds, eye);
    let bvh_build_ms = started.elapsed().as_secs_f64() * 1e3;
    let triangle_order: Vec<usize> = if flat_triangles { (0..packable.len()).collect() } else { hierarchy.order };
    let spheres: Vec<GpuSphere> =
        if in_bvh { hierarchy.sphere_order.iter().map(|&i| spheres[i]).collect() } else { spheres };
    let num_bvh_spheres = if in_bvh { spheres.len() as u32 } else { 0 };
    let quadrics: Vec<GpuQuadric> =
        if quadrics_in_bvh { hierarchy.quadric_order.iter().map(|&i| quadrics[i]).collect() } else { quadrics };
    let num_bvh_quadrics = if quadrics_in_bvh { quadrics.len() as u32 } else { 0 };
    let triangles: Vec<GpuTriangle> = triangle_order
        .iter()
        .map(|&i| &packable[i])
        .map(|t| {
            let cross = (t.v[1] - t.v[0]).cross(t.v[2] - t.v[0]);
            let normals = match t.normals {
                Some(n) => {
                    let w = |v: DVec3| [v.x as f32, v.y as f32, v.z as f32, 0.0];
                    tri_normals.push(GpuTriNormals { n0: w(n[0]), n1: w(n[1]), n2: w(n[2]) });
                    tri_normals.len() as u32 - 1
                }
                None => NO_NORMALS,
            };
            GpuTriangle {
                v0: v3(t.v[0] - eye),
                material: t.material,
                v1: v3(t.v[1] - eye),
                casts_shadows: t.casts_shadows as u32,
                v2: v3(t.v[2] - eye),
                normals,
                ng: v3(cross.normalize()),
                _pad0: 0,
            }
        })
        .collect();
    let dielectric = |m: &crate::scene::Material| m.kind == MaterialKind::Dielectric;
    let materials: Vec<GpuMaterial> = scene
        .materials
        .iter()
        .map(|m| GpuMaterial {
            ambient: v3(m.ka * m.cd * scene.ambient),
            exp: m.exp as f32,
            diffuse: v3(m.kd * m.cd * std::f64::consts::FRAC_1_PI),
            emissive: (m.kind == MaterialKind::Emissive) as u32,
            specular: v3(m.ks * m.cs),
            has_specular: (m.ks > 0.0) as u32,
            // A Dielectric has no mirror part, so its filters and index take the mirror's and
            // the emission's slots (shaders/shade.wgsl `split` reads them so); Emissive and
            // Transparent are distinct kinds, so one slot serves both.
            reflect: if dielectric(m) { v3(m.cf_in) } else { v3(m.kr * m.cr) },
            reflects: if dielectric(m) { (m.ior as f32).to_bits() } else { m.is_reflective() as u32 },
            emission: match m.kind {
                MaterialKind::Transparent => v3(DVec3::new(m.kt, m.ior, 0.0)),
                MaterialKind::Dielectric => v3(m.cf_out),
                _ => v3(m.emission),
            },
            transmits: match m.kind {
                MaterialKind::Transparent => 1,
                MaterialKind::Dielectric => 2,
                _ => 0,
            },
        })
        .collect();
    let casters = scene.has_shadow_casters();
    let lights: Vec<GpuLight> = scene
        .lights
        .iter()
        .map(|l| {
            let (position, kind) = match l.kind {
                LightKind::Point { position } => (v3(position - eye), 0),
                LightKind::Directional { direction } => (v3(direction), 1),
            };
            // A light casts shadow rays only where something can block them (crate::stats).
            GpuLight { position, kind, radiance: v3(l.radiance), shadows: (l.shadows && casters) as u32 }
        })
        .collect();
    let mut bvh_refs = hierarchy.refs;
    bvh_refs.resize(bvh_refs.len().next_multiple_of(4), 0);
    let settings = GpuSettings {
        num_triangles: triangles.len() as u32,
        num_spheres: spheres.len() as u32 - num_bvh_spheres,
        num_bvh_spheres,
        num_quadrics: quadrics.len() as u32 - num_bvh_quadrics,
        num_bvh_quadrics,
        flat_triangles: flat_triangles as u32,
        bvh_refs: (size_of_val(&hierarchy.nodes[..]) / 16) as u32,
        ..settings
    };
    // Spheres and quadrics in the tree are read from storage as the walk meets them, so the
    // small-scene block (whose kernel may test triangles from registers instead of walking) is
    // not used.
    let fits_small = !in_bvh
        && !quadrics_in_bvh
        && spheres.len() <= SMALL_SPHERES
        && planes.len() <= SMALL_PLANES
        && quadrics.len() <= SMALL_QUADRICS
        && lights.len() <= SMALL_LIGHTS
        && materials.len() <= SMALL_MATERIALS;
    let mut small: Box<GpuSmallScene> = bytemuck::zeroed_box();
    if fits_small {
        small.spheres[..spheres.len()].copy_from_slice(&spheres);
        small.planes[..planes.len()].copy_from_slice(&planes);
        small.quadrics[..quadrics.len()].copy_from_slice(&quadrics);
        small.lights[..lights.len()].copy_from_slice(&lights);
        small.materials[..materials.len()].copy_from_slice(&materials);
        if triangles.len() <= SMALL_TRIANGLES {
            // In BVH slot order, like `triangles`: a triangle's slot is its index on both
            // paths, which is what breaks ties between equal distances (`triangle_wins` in scene.wgsl).
            small.triangles[..triangles.len()].copy_from_slice(&triangles);
        }
    }
    Packed {
        small,
        fits_small,
        bailout_table: bailout::kernel_table(bailout, BAILOUT_ENTRIES),
        settings,
        spheres: non_empty(spheres),
        planes: non_empty(planes),
        quadrics: non_empty(quadrics),
        triangles: non_empty(triangles),
        tri_normals: non_empty(tri_normals),
        materials: non_empty(materials),
        lights: non_empty(lights),
        bvh: hierarchy.nodes,
        bvh_refs,
        bvh_depth: hierarchy.depth,
        bvh_build_ms,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every point `quadric_t` can accept on a tilted cylinder, for rays that start and end
    /// within `reach` of the eye: on its f32 circle (to its rounding) and as far past either end
    /// as its rim slack lets it (`|f| <= 2 reach`, `t <= 2 sqrt(3) reach`), lies in its box; and
    /// the box of the exact shape alone (the negative control) leaves out the farthest of them.
    #[test]
    fn a_quadric_box_holds_every_point_the_test_accepts() {
        let axis = DVec3::new(0.3, 0.8, -0.52).normalize();
        let q = GpuQuadric {
            base: [1e3, -2.5e2, 7e2],
            radius: 0.25,
            axis: v3(axis),
            height: 40.0,
            kind: 0,
            material: 0,
            casts_shadows: 1,
            _pad0: 0,
        };
        let reach = 2e3;
        let (lo, hi) = quadric_box(&q, reach);
        let base = DVec3::from(q.base.map(f64::from));
        let a = DVec3::from(q.axis.map(f64::from));
        let (u, w) = a.any_orthonormal_pair();
        let slack = 64.0 * 2f64.powi(-24) * (base.abs().max_element() + 2.0 * reach + 2.0 * 3f64.sqrt() * reach);
        let inside = |p: DVec3, lo: DVec3, hi: DVec3| p.cmpge(lo).all() && p.cmple(hi).all();
        let mut farthest = Vec::new();
        for k in 0..64 {
            let angle = k as f64 * std::f64::consts::TAU / 64.0;
            let radial = (u * angle.cos() + w * angle.sin()) * q.radius as f64 * (1.0 + 2.0 * f32::EPSILON as f64);
            for z in [-slack, 0.0, 0.5 * q.height as f64, q.height as f64, q.height as f64 + slack] {
                let p = base + z * a + radial;
                assert!(inside(p, lo, hi), "z {z}, angle {angle}: {p} outside {lo} .. {hi}");
                if z == q.height as f64 + slack {
                    farthest.push(p);
                }
            }
        }
        let exact = crate::scene::Quadric {
            kind: QuadricKind::Cylinder,
            base,
            axis: a,
            height: q.height as f64,
            radius: q.radius as f64,
            material: 0,
            casts_shadows: true,
        };
        let (elo, ehi) = exact.bounds();
        assert!(farthest.iter().any(|&p| !inside(p, elo, ehi)), "the control: the exact box holds every point");
    }
}
