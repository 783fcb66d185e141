// Buffer layouts. Each struct's Rust twin is in src/gpu/pack.rs (same name with a `Gpu` prefix);
// tests/suite/layout.rs checks sizes and member offsets against naga's layouter, so they cannot drift.
// Needs: nothing.

// All positions are relative to the camera's eye (the host subtracts it in f64 before packing
// f32), so f32 precision is spent where the image is, whatever the scene's world offset.

struct Settings {              // twin: `GpuSettings`
    cam_u: vec3<f32>,
    pixel_size: f32,           // the book's s / zoom
    cam_v: vec3<f32>,
    view_distance: f32,        // the book's d (pinhole)
    cam_w: vec3<f32>,
    projection: u32,           // 0 pinhole, 1 orthographic
    background: vec3<f32>,
    max_depth: u32,
    width: u32,
    height: u32,
    samples: u32,
    sampler: u32,              // 0 regular, 1 jittered, 2 multi-jittered
    grid_m: u32,               // sampling grid (src/sampling.rs `grid`)
    grid_n: u32,
    num_spheres: u32,
    num_planes: u32,
    num_triangles: u32,
    num_lights: u32,
    tile_x: u32,               // this dispatch's tile origin in pixels
    tile_y: u32,
    tile_index: u32,           // which slot of `counters` this tile adds to
    film_row: u32,             // texels per film row, padded to 256 bytes
    bailout: f32,              // certified bail-out threshold (src/bailout.rs); 0: off
    num_bvh_spheres: u32,      // spheres in the BVH (then num_spheres, the flat list's, is 0)
    window_x0: u32,            // the rendered window of the frame (src/output Window): its
    window_x1: u32,            // first column, the column after its last, and the row after its
    window_y1: u32,            // last; film rows hold the window's columns from window_x0
    bvh_refs: u32,             // with BVH_SPHERES or BVH_QUADRICS: the word of `bvh_words` where slot references start
    sample_begin: u32,         // this dispatch's samples of each pixel: sample_begin..sample_end
    sample_end: u32,           // of `samples` (a pass after the first continues the film's sums)
    transmits: u32,            // 1: some material transmits (shade.wgsl `trace_branching`)
    num_quadrics: u32,         // quadrics the flat loop tests (0 when they are in the BVH)
    num_bvh_quadrics: u32,     // quadrics in the BVH
    flat_triangles: u32,       // 1: the triangles are tested one by one, not in the BVH (scene.wgsl)
    _pad1: u32,
    _pad2: u32,
}

struct Sphere {                // twin: `GpuSphere`
    center: vec3<f32>,
    radius: f32,
    material: u32,
    casts_shadows: u32,
    _pad0: u32,
    _pad1: u32,
}

struct Plane {                 // twin: `GpuPlane`
    point: vec3<f32>,          // the point of the plane nearest the eye
    material: u32,
    normal: vec3<f32>,
    casts_shadows: u32,
}

struct Quadric {               // twin: `GpuQuadric`: an exact cylinder side or disk (scene::Quadric)
    base: vec3<f32>,           // the cylinder's axis start, the disk's centre
    radius: f32,
    axis: vec3<f32>,           // unit: the cylinder's axis, the disk's normal
    height: f32,               // the cylinder's length along `axis`; 0 for a disk
    kind: u32,                 // 0 cylinder, 1 disk
    material: u32,
    casts_shadows: u32,
    _pad0: u32,
}

struct Triangle {              // twin: `GpuTriangle`
    v0: vec3<f32>,
    material: u32,
    v1: vec3<f32>,
    casts_shadows: u32,
    v2: vec3<f32>,
    normals: u32,              // index into `tri_normals`, or NO_NORMALS for flat shading
    ng: vec3<f32>,             // unit geometric normal, computed in f64 on the host
    _pad0: u32,
}

struct TriNormals {            // twin: `GpuTriNormals`
    n0: vec4<f32>,
    n1: vec4<f32>,
    n2: vec4<f32>,
}

struct BvhNode {               // twin: `GpuBvhNode` in src/gpu/bvh.rs: one node of the 8-wide tree
    origin: vec3<f32>,         // the grid's corner, eye-relative
    exp_imask: u32,            // f32 exponent bytes of the x, y, z grid steps; inner-child slots
    child_base: u32,           // the first inner child's node
    prim_base: u32,            // the first leaf child's primitive slot
    child_meta: vec2<u32>,     // per child slot, a byte: kind, and offset or priority
    lo_x: vec2<u32>,           // per child slot, a byte: its box in grid steps
    hi_x: vec2<u32>,
    lo_y: vec2<u32>,
    hi_y: vec2<u32>,
    lo_z: vec2<u32>,
    hi_z: vec2<u32>,
}

struct Material {              // twin: `GpuMaterial`: the book's coefficients, pre-multiplied in f64
    ambient: vec3<f32>,        // ka * cd * ambient radiance
    exp: f32,
    diffuse: vec3<f32>,        // kd * cd / pi
    emissive: u32,             // 1: return `emission`, no lighting, no reflection
    specular: vec3<f32>,       // ks * cs
    has_specular: u32,
    reflect: vec3<f32>,        // kr * cr; a Dielectric's cf_in
    reflects: u32,             // 1: a mirror; a Dielectric's ior as f32 bits (read after `transmits`)
    emission: vec3<f32>,       // ls * ce; Transparent: (kt, ior, 0); Dielectric: cf_out
    transmits: u32,            // 0: no; 1: Transparent; 2: Dielectric (shade.wgsl `split`)
}

struct Light {                 // twin: `GpuLight`
    position: vec3<f32>,       // point: position; directional: unit direction toward the light
    kind: u32,                 // 0 point, 1 directional
    radiance: vec3<f32>,       // ls * color
    shadows: u32,
}

// Capacities of SmallScene. Twin: `SMALL_SPHERES`, `SMALL_PLANES`, `SMALL_QUADRICS`,
// `SMALL_LIGHTS`, `SMALL_MATERIALS`, `SMALL_TRIANGLES`.
const SMALL_SPHERES: u32 = 64u;
const SMALL_PLANES: u32 = 32u;
const SMALL_QUADRICS: u32 = 16u;
const SMALL_LIGHTS: u32 = 16u;
const SMALL_MATERIALS: u32 = 64u;
const SMALL_TRIANGLES: u32 = 16u;

struct SmallScene {            // twin: `GpuSmallScene`
    spheres: array<Sphere, SMALL_SPHERES>,
    planes: array<Plane, SMALL_PLANES>,
    lights: array<Light, SMALL_LIGHTS>,
    materials: array<Material, SMALL_MATERIALS>,
    triangles: array<Triangle, SMALL_TRIANGLES>,  // only when the scene has at most this many
    quadrics: array<Quadric, SMALL_QUADRICS>,
}

const NO_NORMALS: u32 = 0xffffffffu;  // twin: `NO_NORMALS`

// The certified bail-out's bounds (src/bailout.rs `kernel_table`): remaining[k].rgb is the most
// radiance a ray that may still reflect k more times can return, rounded up to f32.
const BAILOUT_ENTRIES: u32 = 1001u;  // twin: `BAILOUT_ENTRIES`
struct BailoutTable {          // pack::BAILOUT_ENTRIES vec4s
    remaining: array<vec4<f32>, BAILOUT_ENTRIES>,
}

// Ray counts, one slot of COUNTER_STRIDE u32 per tile (twin: `COUNTER_STRIDE` in
// src/gpu/tiles.rs): each counter is 64-bit, its low word at C_* and its high word after it
// (render.wgsl `add_count`), except C_DEEPEST, one word that holds a maximum.
const COUNTER_STRIDE: u32 = 22u;
const C_EYE: u32 = 0u;
const C_EYE_HITS: u32 = 2u;
const C_REFLECTED: u32 = 4u;
const C_SHADOW: u32 = 6u;
const C_NONFINITE: u32 = 8u;
const C_BAILOUTS: u32 = 10u;
const C_SAVED: u32 = 12u;
const C_CUT: u32 = 14u;
const C_DEEPEST: u32 = 16u;
const C_REFRACTED: u32 = 18u;
const C_DROPPED: u32 = 20u;
