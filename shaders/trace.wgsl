// The Whitted kernel: one invocation per pixel, every sample of it, iterative.
// CPU twin: src/cpu/shade.rs (recursive). The loop carries the throughput T (the product of
// kr * cr so far) and adds T * direct(hit) per bounce: the same sum as the book's recursion
// L = direct + kr cr trace(depth + 1), term for term.
//
// Prepended at build time (src/gpu/shader.rs): types.wgsl, sampling.wgsl, intersect.wgsl.

// Specialisation ("simulate only the effects a scene calls for"): the host sets these from
// `scene::Features`, so a scene without triangles never runs the triangle loop. Every default is
// `true`, the general kernel; a specialised kernel renders the same image bit for bit.
override HAS_SPHERES: bool = true;
override HAS_PLANES: bool = true;
override HAS_TRIANGLES: bool = true;
override HAS_SMOOTH: bool = true;
override HAS_SHADOWS: bool = true;
override HAS_SPECULAR: bool = true;
override HAS_REFLECTION: bool = true;
override HAS_EMISSION: bool = true;
// One sample per pixel: the host sets it so the sample loop and the sampler vanish (about 8%
// of a 1-sample frame on lavapipe). The general kernel computes the same centre through
// sample_unit.
override ONE_SAMPLE: bool = false;

// Primitive and light counts, when the host specialises them (small scenes): a loop whose trip
// count is known when the pipeline is built unrolls into straight-line code with constant
// buffer offsets, which lavapipe runs markedly faster. DYNAMIC means "read it from Settings".
const DYNAMIC: u32 = 0xffffffffu;
override SPHERE_COUNT: u32 = DYNAMIC;
override PLANE_COUNT: u32 = DYNAMIC;
override LIGHT_COUNT: u32 = DYNAMIC;

@group(0) @binding(0) var<uniform> settings_ubo: Settings;
@group(0) @binding(1) var<storage, read> spheres: array<Sphere>;
@group(0) @binding(2) var<storage, read> planes: array<Plane>;
@group(0) @binding(3) var<storage, read> triangle_words: array<vec4<u32>>;  // Triangle, see load_triangle
@group(0) @binding(4) var<storage, read> tri_normals: array<TriNormals>;
@group(0) @binding(5) var<storage, read> materials: array<Material>;
@group(0) @binding(6) var<storage, read> lights: array<Light>;
// The film: the rows of this tile's band of the image (src/gpu/render.rs binds the band),
// each `settings.film_row` texels long, padded to 256 bytes as a readback copy needs. A storage
// buffer rather than a storage texture, because lavapipe's textureStore cost a quarter of a
// four-orbs frame: 512x512, 1 spp, best of 5 in two interleaved rounds, 8.2 and 11.1 ms with
// the texture, 6.1 and 6.4 ms with the buffer.
@group(0) @binding(7) var<storage, read_write> film: array<vec4<f32>>;
@group(0) @binding(8) var<storage, read_write> counters: array<atomic<u32>>;
@group(0) @binding(9) var<storage, read> bvh_words: array<vec4<u32>>;      // BvhNode, see load_node
@group(0) @binding(10) var<uniform> small: SmallScene;

// Why the kernel copies uniforms into private variables first: lavapipe (Mesa 22.3) turns every
// uniform-buffer load inside control flow into an eight-lane gather, even at a constant offset,
// because it cannot know that lane 0 is active there; only loads at the top level of the kernel
// become one scalar load. Everything below runs inside the pixel test and the bounce loop, so
// `render` copies the settings (and a small scene, below) once at its top, and the rest of the
// kernel reads the copies. With the rest of the small-scene path below, this took four_orbs_lit
// at 256x256 from 143 to 73 M kernel instructions (benches/jit_instructions.sh), with the image
// unchanged bit for bit. GPUs keep such copies in registers.
var<private> settings: Settings;

// Small scenes (src/gpu/pack.rs `fits_small`) also come as one uniform buffer, and the host sets
// SMALL_SCENE for them. When every count is also baked in (SPHERE_COUNT and the rest, at most
// UNROLL_LIMIT each), the kernel copies the scene into private arrays at its top and reads them
// at constant indices only (registers.wgsl): the data stay in registers, with no per-lane loads
// at all. The data are the same either way, so the image is too (tests/parity.rs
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
    return spheres[i];
}
fn get_plane(i: u32) -> Plane {
    if SMALL_SCENE {
        return small.planes[i];
    }
    return planes[i];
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
fn triangle_count() -> u32 {
    return settings.num_triangles;
}
fn light_count() -> u32 {
    return select(LIGHT_COUNT, settings.num_lights, LIGHT_COUNT == DYNAMIC);
}

const KIND_MISS: u32 = 0u;
const KIND_SPHERE: u32 = 1u;
const KIND_PLANE: u32 = 2u;
const KIND_TRIANGLE: u32 = 3u;

// The closest hit so far. The winning sphere, plane or (in registers) triangle travels along (a
// select per field as each primitive wins), so the hit record never indexes the scene by a
// per-lane index: with the scene in registers that would be a dynamically indexed private array,
// which lavapipe keeps in memory.
struct Closest {
    t: f32,
    kind: u32,
    index: u32,                // BVH triangles: index into `triangle_words` (load_triangle)
    sphere: Sphere,
    plane: Plane,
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

fn closest_triangle(tri: Triangle, ray: Ray, sh: RayShear, best: ptr<function, Closest>) {
    let t = triangle_tb(tri, ray, sh, (*best).t).x;
    if t > 0.0 {
        (*best).t = t;
        (*best).kind = KIND_TRIANGLE;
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
    }
    if HAS_TRIANGLES && !TRIS_IN_REGISTERS && triangle_count() > 0u {
        let tb = bvh_triangles(ray, best.t, false);
        if tb.kind != KIND_MISS {
            best.t = tb.t;
            best.kind = KIND_TRIANGLE;
            best.index = tb.index;
        }
    }
    return best;
}

// The BVH nodes and the triangles are bound as arrays of 16-byte words, not of their structs,
// because lavapipe loads a storage buffer lane by lane in one loop per load instruction, and a
// struct load is one instruction per member: four loops for a node and six for the part of a
// triangle the traversal reads, against two and three as words. Sierpinski, 600x128, 1 spp:
// 380 -> 351 M kernel instructions (benches/jit_instructions.sh). The words follow the structs'
// layouts in types.wgsl, member by member (tests/layout.rs checks those against the host's).
fn load_node(i: u32) -> BvhNode {
    let a = bvh_words[2u * i];
    let b = bvh_words[2u * i + 1u];
    return BvhNode(bitcast<vec3<f32>>(a.xyz), a.w, bitcast<vec3<f32>>(b.xyz), b.w);
}

// Every member but the geometric normal `ng`, which only the hit record needs.
fn load_triangle(i: u32) -> Triangle {
    var tri: Triangle;
    let a = triangle_words[4u * i];
    let b = triangle_words[4u * i + 1u];
    let c = triangle_words[4u * i + 2u];
    tri.v0 = bitcast<vec3<f32>>(a.xyz);
    tri.material = a.w;
    tri.v1 = bitcast<vec3<f32>>(b.xyz);
    tri.casts_shadows = b.w;
    tri.v2 = bitcast<vec3<f32>>(c.xyz);
    tri.normals = c.w;
    return tri;
}

// Depth-first through the triangle BVH without a stack (src/gpu/bvh.rs: preorder with skip
// links), pruning boxes beyond the closest hit so far: the closest triangle hit before t_max,
// or with `any_hit` the first shadow-casting one (callers pass a constant, so each call site
// compiles to one of the two loops).
fn bvh_triangles(ray: Ray, t_max: f32, any_hit: bool) -> Closest {
    var best: Closest;
    best.t = t_max;
    best.kind = KIND_MISS;
    let sh = ray_shear(ray.d);
    let inv = safe_inverse(ray.d);
    let end = arrayLength(&bvh_words) / 2u;
    var node = 0u;
    loop {
        let n = load_node(node);
        var next = n.skip;
        if box_hit(n.lo, n.hi, ray.o, inv, best.t) {
            if n.leaf == 0u {
                next = node + 1u;
            } else {
                // Leaves hold at least one triangle; the test sits at the end (see `render`).
                let first = n.leaf & ((1u << LEAF_COUNT_SHIFT) - 1u);
                let last = first + (n.leaf >> LEAF_COUNT_SHIFT);
                var i = first;
                loop {
                    let tri = load_triangle(i);
                    let t = triangle_tb(tri, ray, sh, best.t).x;
                    if t > 0.0 && (!any_hit || tri.casts_shadows != 0u) {
                        best.t = t;
                        best.kind = KIND_TRIANGLE;
                        best.index = i;
                        if any_hit {
                            return best;
                        }
                    }
                    i++;
                    if i >= last {
                        break;
                    }
                }
            }
        }
        node = next;
        if node >= end {
            break;
        }
    }
    return best;
}

// Whether one primitive casts a shadow on `ray` before t_max; `&` rather than `&&`, which
// would branch.
fn sphere_occludes(s: Sphere, ray: Ray, t_max: f32) -> bool {
    return (s.casts_shadows != 0u) & (sphere_t(s, ray, t_max) > 0.0);
}

fn plane_occludes(p: Plane, ray: Ray, t_max: f32) -> bool {
    return (p.casts_shadows != 0u) & (plane_t(p, ray, t_max) > 0.0);
}

fn triangle_occludes(tri: Triangle, ray: Ray, sh: RayShear, t_max: f32) -> bool {
    return (tri.casts_shadows != 0u) & (triangle_tb(tri, ray, sh, t_max).x > 0.0);
}

// Whether a shadow-casting object lies on `ray` before t_max. The sphere and plane loops have no
// early exit: a `return` inside would keep them from unrolling, and SIMD lanes run every test
// anyway.
fn occluded(ray: Ray, t_max: f32) -> bool {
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
    }
    if HAS_TRIANGLES && !TRIS_IN_REGISTERS && triangle_count() > 0u && !hit {
        hit = bvh_triangles(ray, t_max, true).kind != KIND_MISS;
    }
    return hit;
}

// The full record for the winning primitive: re-projected point, normals, error bound.
fn hit_record(c: Closest, ray: Ray) -> Hit {
    if c.kind == KIND_SPHERE {
        let s = c.sphere;
        let raw = ray.o + c.t * ray.d;
        let n = normalize((raw - s.center) / s.radius);
        let p = s.center + s.radius * n;
        let err = ERR_K * EPS * (max_abs(s.center) + s.radius);
        return Hit(c.t, p, n, n, err, s.material);
    }
    // Without triangles a hit that is not a sphere is a plane (and the triangle code below goes).
    if c.kind == KIND_PLANE || !HAS_TRIANGLES {
        let pl = c.plane;
        let raw = ray.o + c.t * ray.d;
        let p = raw - dot(raw - pl.point, pl.normal) * pl.normal;
        let err = ERR_K * EPS * (max_abs(p) + max_abs(pl.point));
        return Hit(c.t, p, pl.normal, pl.normal, err, pl.material);
    }
    var tri: Triangle;
    if TRIS_IN_REGISTERS {
        tri = c.tri;
    } else {
        tri = load_triangle(c.index);
        tri.ng = bitcast<vec3<f32>>(triangle_words[4u * c.index + 3u].xyz);
    }
    let tb = triangle_tb(tri, ray, ray_shear(ray.d), T_MAX);
    let b = tb.yzw;
    let p = b.x * tri.v0 + b.y * tri.v1 + b.z * tri.v2;
    var ns = tri.ng;
    if HAS_SMOOTH && tri.normals != NO_NORMALS {
        let nn = tri_normals[tri.normals];
        let s = b.x * nn.n0.xyz + b.y * nn.n1.xyz + b.z * nn.n2.xyz;
        if dot(s, s) > 0.0 {
            ns = normalize(s);
        }
    }
    let scale = abs(b.x) * max_abs(tri.v0) + abs(b.y) * max_abs(tri.v1) + abs(b.z) * max_abs(tri.v2);
    return Hit(c.t, p, tri.ng, ns, ERR_K * EPS * scale, tri.material);
}

struct Counts {
    eye: u32,
    eye_hits: u32,
    reflected: u32,
    shadow: u32,
    nonfinite: u32,
}

// What a light's contribution at a hit depends on: the hit, the direction back along the ray,
// the shading normal turned toward it, and the material.
struct Surface {
    h: Hit,
    wo: vec3<f32>,
    n: vec3<f32>,
    m: Material,
}

// One light's diffuse and glossy specular term, zero when it faces away or is in shadow.
fn light_term(light: Light, s: Surface, counts: ptr<function, Counts>) -> vec3<f32> {
    var wi = light.position;
    if light.kind == 0u {
        wi = normalize(light.position - s.h.p);
    }
    let ndotwi = dot(s.n, wi);
    var lit = ndotwi > 0.0;
    if lit && HAS_SHADOWS && light.shadows != 0u {
        (*counts).shadow += 1u;
        let o = offset_origin(s.h, wi);
        var t_max = T_MAX;
        if light.kind == 0u {
            t_max = length(light.position - o);
        }
        lit = !occluded(Ray(o, wi), t_max);
    }
    var l = vec3<f32>(0.0);
    if lit {
        var f = s.m.diffuse;
        if HAS_SPECULAR && s.m.has_specular != 0u {
            let r = -wi + 2.0 * ndotwi * s.n;
            let rdotwo = dot(r, s.wo);
            if rdotwo > 0.0 {
                f += s.m.specular * pow(rdotwo, s.m.exp);
            }
        }
        l = f * light.radiance * ndotwi;
    }
    return l;
}

// Ambient plus every light's term, in index order.
fn direct(s: Surface, counts: ptr<function, Counts>) -> vec3<f32> {
    var l = s.m.ambient;
    if IN_REGISTERS {
        reg_lights_sum(s, &l, counts);
    } else {
        for (var i = 0u; i < light_count(); i++) {
            l += light_term(get_light(i), s, counts);
        }
    }
    return l;
}

fn primary_ray(px: u32, py: u32, sx: f32, sy: f32) -> Ray {
    let s = settings.pixel_size;
    // 2 px - W and H - 2 py are exact integers in f32; the halves are exact too.
    let xv = s * (0.5 * f32(i32(2u * px) - i32(settings.width)) + sx);
    let yv = s * (0.5 * f32(i32(settings.height) - i32(2u * py)) - sy);
    let on_plane = xv * settings.cam_u + yv * settings.cam_v;
    if settings.projection == 0u {
        return Ray(vec3<f32>(0.0), normalize(on_plane - settings.view_distance * settings.cam_w));
    }
    return Ray(on_plane, -settings.cam_w);
}

fn trace(primary: Ray, counts: ptr<function, Counts>) -> vec3<f32> {
    var ray = primary;
    var l = vec3<f32>(0.0);
    var throughput = vec3<f32>(1.0);
    for (var depth = 0u; ; depth++) {
        let c = closest_hit(ray);
        if c.kind == KIND_MISS {
            l += throughput * settings.background;
            break;
        }
        if depth == 0u {
            (*counts).eye_hits += 1u;
        }
        let h = hit_record(c, ray);
        let m = get_material(h.material);
        if HAS_EMISSION && m.emissive != 0u {
            l += throughput * m.emission;
            break;
        }
        let wo = -ray.d;
        let n = select(h.ns, -h.ns, dot(h.ns, wo) < 0.0);
        l += throughput * direct(Surface(h, wo, n, m), counts);
        if !HAS_REFLECTION || m.reflects == 0u || depth >= settings.max_depth {
            break;
        }
        (*counts).reflected += 1u;
        throughput *= m.reflect;
        let wr = -wo + 2.0 * dot(n, wo) * n;
        ray = Ray(offset_origin(h, wr), wr);
    }
    return l;
}

// Non-finite without comparing x != x (which finite-math compilers may fold to false): the
// exponent bits are all ones exactly for inf and NaN.
fn is_nonfinite(v: vec3<f32>) -> bool {
    let e = bitcast<vec3<u32>>(v) & vec3<u32>(0x7f800000u);
    return any(e == vec3<u32>(0x7f800000u));
}

// One pixel, every sample of it; the ray counts add up in `counts`.
fn render_pixel(px: u32, py: u32, counts: ptr<function, Counts>) {
    if px >= settings.width || py >= settings.height {
        return;
    }
    var sum = vec3<f32>(0.0);
    let samples = select(settings.samples, 1u, ONE_SAMPLE);
    var s = 0u;
    loop {
        // One sample is the pixel centre, exactly what sample_unit returns for it.
        var uv = vec2<f32>(0.5);
        if !ONE_SAMPLE {
            uv = sample_unit(settings.sampler, settings.samples, settings.grid_m, settings.grid_n, s, px, py);
        }
        (*counts).eye += 1u;
        let l = trace(primary_ray(px, py, uv.x, uv.y), counts);
        if is_nonfinite(l) {
            (*counts).nonfinite += 1u;
        } else {
            sum += l;
        }
        // At the end of the body, as for the row loop in `render`.
        s++;
        if s >= samples {
            break;
        }
    }
    film[(py - settings.tile_y) * settings.film_row + px] = vec4<f32>(sum / f32(samples), 1.0);
}

// Workgroup shape, set by the host (src/gpu/shader.rs `workgroup`) so it can be tuned per adapter.
override WG_X: u32 = 8u;
override WG_Y: u32 = 8u;
// Image rows per invocation (src/gpu/shader.rs `rows_per_invocation`): several on CPU adapters,
// where the prologue and the counter atomics below cost a fifth of a four-orbs frame when paid
// per pixel. Invocation (x, y) renders rows y * ROWS_PER_INVOCATION + k of column x.
override ROWS_PER_INVOCATION: u32 = 1u;

@compute @workgroup_size(WG_X, WG_Y, 1)
fn render(@builtin(global_invocation_id) gid: vec3<u32>) {
    // At the top level, outside all control flow (see `settings` above).
    settings = settings_ubo;
    if IN_REGISTERS {
        reg_copy_scene();
    }
    var counts = Counts(0u, 0u, 0u, 0u, 0u);
    let px = settings.tile_x + gid.x;
    // The loop tests its condition at the end of its body: lavapipe does not branch around
    // masked-off code, so a loop that fails its test at the top (a `for`, or `break if` in a
    // `continuing` block, which naga and Mesa move to the top) runs its whole body once more
    // with every lane off. four_orbs_lit at 256x256, 4 rows: 56.9 -> 51.8 M kernel instructions
    // (benches/jit_instructions.sh); the sample loop's fix took it on to 34 M.
    var row = 0u;
    loop {
        render_pixel(px, settings.tile_y + gid.y * ROWS_PER_INVOCATION + row, &counts);
        row++;
        if row >= ROWS_PER_INVOCATION {
            break;
        }
    }
    // One global atomic per counter and invocation, not a workgroup reduction: on lavapipe the
    // reduction's workgroup atomics and barrier cost more than these (73 -> 67 M instructions
    // per 256x256 four-orbs frame), and GPU compilers aggregate same-address atomics across a
    // subgroup themselves.
    let base = settings.tile_index * COUNTER_STRIDE;
    atomicAdd(&counters[base + C_EYE], counts.eye);
    if counts.eye_hits != 0u {
        atomicAdd(&counters[base + C_EYE_HITS], counts.eye_hits);
    }
    if counts.reflected != 0u {
        atomicAdd(&counters[base + C_REFLECTED], counts.reflected);
    }
    if counts.shadow != 0u {
        atomicAdd(&counters[base + C_SHADOW], counts.shadow);
    }
    if counts.nonfinite != 0u {
        atomicAdd(&counters[base + C_NONFINITE], counts.nonfinite);
    }
}
