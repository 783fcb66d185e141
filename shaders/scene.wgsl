// The scene as the kernel reads it: the scene's bindings and settings, the accessors that read
// them from storage, from the small-scene uniform block or from the register copies, and the
// queries over the whole scene: the closest hit, shadow-ray occlusion and the hit record.
// CPU twin: `closest_hit`, `occluded` in src/cpu/scene.rs, over the hit records of src/cpu/intersect.rs.
// Host side: the bind group layout in src/gpu/pipeline.rs, binding for binding.
// Needs: intersect.wgsl, bvh.wgsl, registers.wgsl.

// Specialisation ("simulate only the effects a scene calls for"): the host sets the HAS_*
// constants here and in shade.wgsl from `scene::Features`, so a scene without triangles never
// runs the triangle loop. Every default is `true`, the general kernel; a specialised kernel
// renders the same image bit for bit (tests/suite/parity.rs).
override HAS_SPHERES: bool = true;
override HAS_PLANES: bool = true;
override HAS_TRIANGLES: bool = true;
override HAS_QUADRICS: bool = true;
override HAS_SMOOTH: bool = true;
// Whether the BVH holds spheres, and whether it holds quadrics (src/gpu/pack.rs puts them there
// when a scene has many); the flat loop of that kind then has none to test.
override BVH_SPHERES: bool = true;
override BVH_QUADRICS: bool = true;
// Where a tree holds spheres or quadrics, a handful of triangles beside them (SPD balls' and
// rings' floor) are tested one by one instead (pack.rs, `settings.flat_triangles`): lavapipe before
// Mesa 23 runs each of the walk's primitive branches, masked, for every primitive, so a triangle
// branch in the walk costs every sphere and quadric a triangle test. A specialised kernel sets
// BVH_TRIANGLES or FLAT_TRIANGLES off, the general one asks the settings.
override BVH_TRIANGLES: bool = true;
override FLAT_TRIANGLES: bool = true;

// Primitive and light counts, when the host specialises them (small scenes): a loop whose trip
// count is known when the pipeline is built unrolls into straight-line code with constant
// buffer offsets, which lavapipe runs markedly faster. DYNAMIC means "read it from Settings".
const DYNAMIC: u32 = 0xffffffffu;
override SPHERE_COUNT: u32 = DYNAMIC;
override PLANE_COUNT: u32 = DYNAMIC;
override QUADRIC_COUNT: u32 = DYNAMIC;
override LIGHT_COUNT: u32 = DYNAMIC;

@group(0) @binding(0) var<uniform> settings_ubo: Settings;
@group(0) @binding(1) var<storage, read> sphere_words: array<vec4<u32>>;   // Sphere, see load_sphere
@group(0) @binding(2) var<storage, read> planes: array<Plane>;
@group(0) @binding(3) var<storage, read> triangle_words: array<vec4<u32>>;  // Triangle, see load_triangle (bvh.wgsl)
@group(0) @binding(4) var<storage, read> tri_normals: array<TriNormals>;
@group(0) @binding(5) var<storage, read> materials: array<Material>;
@group(0) @binding(6) var<storage, read> lights: array<Light>;
@group(0) @binding(9) var<storage, read> bvh_words: array<vec4<u32>>;      // BvhNode, see load_node (bvh.wgsl)
@group(0) @binding(10) var<uniform> small: SmallScene;
@group(0) @binding(13) var<storage, read> quadric_words: array<vec4<u32>>; // Quadric, see load_quadric

// Why the kernel copies uniforms into private variables first: lavapipe (Mesa 22.3) turns every
// uniform-buffer load inside control flow into an eight-lane gather, even at a constant offset,
// because it cannot know that lane 0 is active there; only loads at the top level of the kernel
// become one scalar load. Everything below runs inside the pixel test and the bounce loop, so
// `render` copies the settings (and a small scene, below) once at its top, and the rest of the
// kernel reads the copies (docs/lavapipe.md, item 1). GPUs keep such copies in registers.
var<private> settings: Settings;


// Small scenes (src/gpu/pack.rs `fits_small`) also come as one uniform buffer, and the host sets
// SMALL_SCENE for them. When every count is also baked in (SPHERE_COUNT and the rest, at most
// UNROLL_LIMIT each), the kernel copies the scene into private arrays at its top and reads them
// at constant indices only (registers.wgsl): the data stay in registers, with no per-lane loads
// at all. The data are the same either way, so the image is too (tests/suite/parity.rs
// checks it bit for bit against the general kernel, which reads storage).
override SMALL_SCENE: bool = false;
// Set on CPU adapters only (src/gpu/context.rs `register_copies`): a GPU reads uniforms cheaply
// anywhere, and the copies would only cost it registers.
override REGISTER_COPIES: bool = false;
override MATERIAL_COUNT: u32 = DYNAMIC;
override TRIANGLE_COUNT: u32 = DYNAMIC;

// The register path's override constants, private copies and written-out loops are in
// registers.wgsl (IN_REGISTERS, TRIS_IN_REGISTERS).

// Index `i` comes from a loop over the scene's count: the general path, not the register one.
fn get_sphere(i: u32) -> Sphere {
    if SMALL_SCENE {
        return small.spheres[i];
    }
    return load_sphere(i);
}
fn get_plane(i: u32) -> Plane {
    if SMALL_SCENE {
        return small.planes[i];
    }
    return planes[i];
}
fn get_quadric(i: u32) -> Quadric {
    if SMALL_SCENE {
        return small.quadrics[i];
    }
    return load_quadric(i);
}
fn get_light(i: u32) -> Light {
    if SMALL_SCENE {
        return small.lights[i];
    }
    return lights[i];
}
// With the materials in registers, a material index (which differs per lane) picks by a chain
// of selects over all of them (registers.wgsl) rather than by an indexed load.
fn get_material(i: u32) -> Material {
    if IN_REGISTERS {
        return reg_material(i);
    }
    if SMALL_SCENE {
        return small.materials[i];
    }
    return materials[i];
}

fn sphere_count() -> u32 {
    return select(SPHERE_COUNT, settings.num_spheres, SPHERE_COUNT == DYNAMIC);
}
fn plane_count() -> u32 {
    return select(PLANE_COUNT, settings.num_planes, PLANE_COUNT == DYNAMIC);
}
fn quadric_count() -> u32 {
    return select(QUADRIC_COUNT, settings.num_quadrics, QUADRIC_COUNT == DYNAMIC);
}
fn triangle_count() -> u32 {
    return settings.num_triangles;
}
// Triangles tested one by one (see FLAT_TRIANGLES), their count baked in where it is small.
fn flat_triangles() -> bool {
    return HAS_TRIANGLES && FLAT_TRIANGLES && settings.flat_triangles != 0u;
}
fn flat_triangle_count() -> u32 {
    return select(TRIANGLE_COUNT, settings.num_triangles, TRIANGLE_COUNT == DYNAMIC);
}
// Primitives in the BVH: its triangles, its spheres with BVH_SPHERES, its quadrics with
// BVH_QUADRICS.
fn bvh_count() -> u32 {
    return select(0u, settings.num_triangles, BVH_TRIANGLES && settings.flat_triangles == 0u)
        + select(0u, settings.num_bvh_spheres, BVH_SPHERES) + select(0u, settings.num_bvh_quadrics, BVH_QUADRICS);
}
// Whether this kernel can walk the BVH at all.
override BVH_WALK: bool = (HAS_TRIANGLES && BVH_TRIANGLES || BVH_SPHERES || BVH_QUADRICS) && !TRIS_IN_REGISTERS;
fn light_count() -> u32 {
    return select(LIGHT_COUNT, settings.num_lights, LIGHT_COUNT == DYNAMIC);
}

const KIND_MISS: u32 = 0u;
const KIND_SPHERE: u32 = 1u;
const KIND_PLANE: u32 = 2u;
const KIND_TRIANGLE: u32 = 3u;
const KIND_QUADRIC: u32 = 4u;

// The closest hit so far. The winning sphere, plane, quadric or (in registers) triangle travels along (a
// select per field as each primitive wins), so the hit record never indexes the scene by a
// per-lane index: with the scene in registers that would be a dynamically indexed private array,
// which lavapipe keeps in memory.
struct Closest {
    t: real,
    kind: u32,
    index: u32,                // BVH triangles: index into `triangle_words` (load_triangle)
    sphere: Sphere,
    plane: Plane,
    quadric: Quadric,
    tri: Triangle,             // with TRIS_IN_REGISTERS only
}

// One primitive against the closest hit so far; shared by the general loops below and the
// register path's written-out ones (registers.wgsl), so both compute the same thing.
fn closest_sphere(s: Sphere, ray: Ray, best: ptr<function, Closest>) {
    let t = sphere_t(s, ray, (*best).t);
    if t > 0.0 {
        (*best).t = t;
        (*best).kind = KIND_SPHERE;
        (*best).sphere = s;
    }
}

fn closest_plane(p: Plane, ray: Ray, best: ptr<function, Closest>) {
    let t = plane_t(p, ray, (*best).t);
    if t > 0.0 {
        (*best).t = t;
        (*best).kind = KIND_PLANE;
        (*best).plane = p;
    }
}

fn closest_quadric(q: Quadric, ray: Ray, best: ptr<function, Closest>) {
    let t = quadric_t(q, ray, (*best).t);
    if t > 0.0 {
        (*best).t = t;
        (*best).kind = KIND_QUADRIC;
        (*best).quadric = q;
    }
}

// t where `tri`, the triangle of index (BVH slot) `index`, is nearer than the closest hit so
// far, else -1. At exactly the distance of the closest triangle so far the lower index wins, so
// the winner does not depend on the order triangles are met in: the BVH meets them in an order
// that depends on the ray's octant, the register path in index order, and the two must give
// the same image (tests/suite/parity.rs). `triangle_tb` is asked for hits up to a hair beyond the
// closest (TIE_SLACK, some 17 ulps of f32, above the rounding between its scaled comparison and
// the t it returns), and t itself decides.
const TIE_SLACK: real = 1.000001;

fn triangle_wins(tri: Triangle, index: u32, ray: Ray, sh: RayShear, best: Closest) -> real {
    let t = triangle_tb(tri, ray, sh, best.t * TIE_SLACK).x;
    let tie = t == best.t && best.kind == KIND_TRIANGLE && index < best.index;
    return select(real(-1.0), t, t > 0.0 && (t < best.t || tie));
}

// Makes `tri` the closest hit if it wins; whether it did. The BVH walk and the driver's
// candidates (bvh.wgsl, accel.wgsl) keep its index, which the hit record reads it back by.
fn take_triangle(tri: Triangle, index: u32, ray: Ray, sh: RayShear, best: ptr<function, Closest>) -> bool {
    let t = triangle_wins(tri, index, ray, sh, *best);
    if t > 0.0 {
        (*best).t = t;
        (*best).kind = KIND_TRIANGLE;
        (*best).index = index;
    }
    return t > 0.0;
}

// The register path also carries the triangle itself (see `Closest`).
fn closest_triangle(tri: Triangle, index: u32, ray: Ray, sh: RayShear, best: ptr<function, Closest>) {
    if take_triangle(tri, index, ray, sh, best) {
        (*best).tri = tri;
    }
}

fn closest_hit(ray: Ray) -> Closest {
    var best: Closest;
    best.t = T_MAX;
    best.kind = KIND_MISS;
    if IN_REGISTERS {
        reg_closest(ray, &best);
    } else {
        if HAS_SPHERES {
            for (var i = 0u; i < sphere_count(); i++) {
                closest_sphere(get_sphere(i), ray, &best);
            }
        }
        if HAS_PLANES {
            for (var i = 0u; i < plane_count(); i++) {
                closest_plane(get_plane(i), ray, &best);
            }
        }
        if HAS_QUADRICS {
            for (var i = 0u; i < quadric_count(); i++) {
                closest_quadric(get_quadric(i), ray, &best);
            }
        }
        if flat_triangles() {
            let sh = ray_shear(ray.d);
            for (var i = 0u; i < flat_triangle_count(); i++) {
                take_triangle(load_triangle(i), i, ray, sh, &best);
            }
        }
    }
    if BVH_WALK && bvh_count() > 0u {
        let tb = bvh_closest(ray, best.t, false);
        if tb.kind != KIND_MISS {
            best.t = tb.t;
            best.kind = tb.kind;
            best.index = tb.index;
            best.sphere = tb.sphere;
            best.quadric = tb.quadric;
        }
    }
    return best;
}

// Whether one primitive casts a shadow on `ray` before t_max; `&` rather than `&&`, which
// would branch.
fn sphere_occludes(s: Sphere, ray: Ray, t_max: real) -> bool {
    return (s.casts_shadows != 0u) & (sphere_t(s, ray, t_max) > 0.0);
}

fn plane_occludes(p: Plane, ray: Ray, t_max: real) -> bool {
    return (p.casts_shadows != 0u) & (plane_t(p, ray, t_max) > 0.0);
}

fn quadric_occludes(q: Quadric, ray: Ray, t_max: real) -> bool {
    return (q.casts_shadows != 0u) & (quadric_t(q, ray, t_max) > 0.0);
}

fn triangle_occludes(tri: Triangle, ray: Ray, sh: RayShear, t_max: real) -> bool {
    return (tri.casts_shadows != 0u) & (triangle_tb(tri, ray, sh, t_max).x > 0.0);
}

// Whether a shadow-casting object lies on `ray` before t_max. The sphere and plane loops have no
// early exit: a `return` inside would keep them from unrolling, and SIMD lanes run every test
// anyway.
fn occluded(ray: Ray, t_max: real) -> bool {
    var hit = false;
    if IN_REGISTERS {
        hit = reg_occluded(ray, t_max);
    } else {
        if HAS_SPHERES {
            for (var i = 0u; i < sphere_count(); i++) {
                hit = hit | sphere_occludes(get_sphere(i), ray, t_max);
            }
        }
        if HAS_PLANES {
            for (var i = 0u; i < plane_count(); i++) {
                hit = hit | plane_occludes(get_plane(i), ray, t_max);
            }
        }
        if HAS_QUADRICS {
            for (var i = 0u; i < quadric_count(); i++) {
                hit = hit | quadric_occludes(get_quadric(i), ray, t_max);
            }
        }
        if flat_triangles() {
            let sh = ray_shear(ray.d);
            for (var i = 0u; i < flat_triangle_count(); i++) {
                hit = hit | triangle_occludes(load_triangle(i), ray, sh, t_max);
            }
        }
    }
    if BVH_WALK && bvh_count() > 0u && !hit {
        hit = bvh_closest(ray, t_max, true).kind != KIND_MISS;
    }
    return hit;
}

// With BVH_TEXELS (twin: `bvh_texels_for` in src/gpu/tuning.rs: lavapipe before Mesa 23) the
// triangles' words are read as the texels of an Rgba32Uint texture, 2^TEXEL_ROW_BITS a row
// (twin: `TEXEL_ROW` in src/gpu/pack.rs), and so are the BVH's (`bvh_word` in bvh.wgsl), and
// `triangle_words` is left empty. Mesa 22.3.6 loads a storage buffer at per-lane addresses in a
// loop over the lanes that puts each word into its vector through the stack, a
// store-forwarding stall per word and lane, where a texel fetch is straight-line code; Mesa
// 25.0.7 loads buffers in straight-line code, in fewer instructions than the texel fetch
// (docs/lavapipe.md, "Why Mesa 22.3.6 is slow on the triangle path").
override BVH_TEXELS: bool = false;
const TEXEL_ROW_BITS: u32 = 12u;

@group(0) @binding(16) var triangle_texels: texture_2d<u32>;

fn texel_of(w: u32) -> vec2<u32> {
    return vec2<u32>(w & ((1u << TEXEL_ROW_BITS) - 1u), w >> TEXEL_ROW_BITS);
}

fn triangle_word(w: u32) -> vec4<u32> {
    if BVH_TEXELS {
        return textureLoad(triangle_texels, texel_of(w), 0);
    }
    return triangle_words[w];
}

// A sphere and a quadric from their 16-byte words, as a triangle is (below): the BVH walk loads
// them at per-lane indices, which lavapipe runs as one loop over the lanes per load, so two and
// three loads rather than one per member.
fn load_sphere(i: u32) -> Sphere {
    let a = sphere_words[2u * i];
    let b = sphere_words[2u * i + 1u];
    return Sphere(bitcast<vec3<f32>>(a.xyz), bitcast<f32>(a.w), b.x, b.y, 0u, 0u);
}

fn load_quadric(i: u32) -> Quadric {
    let a = quadric_words[3u * i];
    let b = quadric_words[3u * i + 1u];
    let c = quadric_words[3u * i + 2u];
    return Quadric(bitcast<vec3<f32>>(a.xyz), bitcast<f32>(a.w), bitcast<vec3<f32>>(b.xyz), bitcast<f32>(b.w), c.x, c.y,
        c.z, 0u);
}

// A triangle as the intersection tests read it: every member but the geometric normal `ng`,
// which only the hit record needs, from its 16-byte words (three loads instead of six; see
// load_node in bvh.wgsl).
fn load_triangle(i: u32) -> Triangle {
    return triangle_of(triangle_word(4u * i), triangle_word(4u * i + 1u), triangle_word(4u * i + 2u));
}

// A triangle from its first three words.
fn triangle_of(a: vec4<u32>, b: vec4<u32>, c: vec4<u32>) -> Triangle {
    var tri: Triangle;
    tri.v0 = bitcast<vec3<f32>>(a.xyz);
    tri.material = a.w;
    tri.v1 = bitcast<vec3<f32>>(b.xyz);
    tri.casts_shadows = b.w;
    tri.v2 = bitcast<vec3<f32>>(c.xyz);
    tri.normals = c.w;
    return tri;
}

// A unit vector across unit `a`: the branchless basis of Duff et al. (2017), which the CPU
// reference takes from glam (any_orthonormal_vector) where `cylinder_beyond` needs it.
fn any_across(a: vec3<real>) -> vec3<real> {
    let sign = select(real(-1.0), real(1.0), a.z >= 0.0);
    let k = -1.0 / (sign + a.z);
    let b = a.x * a.y * k;
    return vec3<real>(b, sign + a.y * a.y * k, -a.y);
}

// The full record for the winning primitive: re-projected point, normals, error bound.
fn hit_record(c: Closest, ray: Ray) -> Hit {
    if c.kind == KIND_SPHERE {
        let s = c.sphere;
        let center = vec3<real>(s.center);
        let radius = real(s.radius);
        let raw = ray.o + c.t * ray.d;
        let n = normalize((raw - center) / radius);
        let p = center + radius * n;
        let err = ERR_K * EPS * (max_abs(center) + radius);
        return Hit(c.t, p, n, n, err, s.material);
    }
    // The re-projection of the twin `cylinder_beyond` (the axial position of the raw point and
    // the radial direction there), or the disk's plane.
    if HAS_QUADRICS && c.kind == KIND_QUADRIC {
        let q = c.quadric;
        let base = vec3<real>(q.base);
        let axis = vec3<real>(q.axis);
        let r = real(q.radius);
        let raw = ray.o - base + c.t * ray.d;
        let z = dot(raw, axis);
        if q.kind == 1u {
            let p = base + (raw - z * axis);
            let err = ERR_K * EPS * (max_abs(p) + max_abs(base));
            return Hit(c.t, p, axis, axis, err, q.material);
        }
        let radial = raw - z * axis;
        // A point on the axis has no radial direction; it cannot be on the side (r > 0) but
        // rounding may put it there, and any unit normal across the axis then serves.
        var n = any_across(axis);
        if dot(radial, radial) > 0.0 {
            n = normalize(radial);
        }
        let p = base + z * axis + r * n;
        let err = ERR_K * EPS * (max_abs(base) + abs(z) + r);
        return Hit(c.t, p, n, n, err, q.material);
    }
    // Without triangles a hit that is not a sphere or quadric is a plane (and the triangle code
    // below goes).
    if c.kind == KIND_PLANE || !HAS_TRIANGLES {
        let pl = c.plane;
        let point = vec3<real>(pl.point);
        let normal = vec3<real>(pl.normal);
        let raw = ray.o + c.t * ray.d;
        let p = raw - dot(raw - point, normal) * normal;
        let err = ERR_K * EPS * (max_abs(p) + max_abs(point));
        return Hit(c.t, p, normal, normal, err, pl.material);
    }
    var tri: Triangle;
    if TRIS_IN_REGISTERS {
        tri = c.tri;
    } else {
        tri = load_triangle(c.index);
        tri.ng = bitcast<vec3<f32>>(triangle_word(4u * c.index + 3u).xyz);
    }
    let tb = triangle_tb(tri, ray, ray_shear(ray.d), T_MAX);
    let b = tb.yzw;
    let v0 = vec3<real>(tri.v0);
    let v1 = vec3<real>(tri.v1);
    let v2 = vec3<real>(tri.v2);
    let p = b.x * v0 + b.y * v1 + b.z * v2;
    let ng = vec3<real>(tri.ng);
    var ns = ng;
    if HAS_SMOOTH && tri.normals != NO_NORMALS {
        let nn = tri_normals[tri.normals];
        let s = b.x * vec3<real>(nn.n0.xyz) + b.y * vec3<real>(nn.n1.xyz) + b.z * vec3<real>(nn.n2.xyz);
        if dot(s, s) > 0.0 {
            ns = normalize(s);
        }
    }
    let scale = abs(b.x) * max_abs(v0) + abs(b.y) * max_abs(v1) + abs(b.z) * max_abs(v2);
    return Hit(c.t, p, ng, ns, ERR_K * EPS * scale, tri.material);
}

