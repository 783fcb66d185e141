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

@group(0) @binding(0) var<uniform> settings: Settings;
@group(0) @binding(1) var<storage, read> spheres: array<Sphere>;
@group(0) @binding(2) var<storage, read> planes: array<Plane>;
@group(0) @binding(3) var<storage, read> triangles: array<Triangle>;
@group(0) @binding(4) var<storage, read> tri_normals: array<TriNormals>;
@group(0) @binding(5) var<storage, read> materials: array<Material>;
@group(0) @binding(6) var<storage, read> lights: array<Light>;
@group(0) @binding(7) var film: texture_storage_2d<rgba32float, write>;
@group(0) @binding(8) var<storage, read_write> counters: array<atomic<u32>>;
@group(0) @binding(9) var<storage, read> bvh: array<BvhNode>;
@group(0) @binding(10) var<uniform> small: SmallScene;

// Small scenes (src/gpu/pack.rs `fits_small`) also come as one uniform buffer, and the host sets
// SMALL_SCENE for them: the sphere, plane and light loops index every lane alike, and lavapipe
// reads such uniform loads faster than storage-buffer ones (four_orbs_lit at 512x512, best of 7
// interleaved runs: 49-51 ms against 55-56 ms). The data are the same either way, so the image
// is too (tests/parity.rs checks it bit for bit against the general kernel, which reads storage).
override SMALL_SCENE: bool = false;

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
fn get_material(i: u32) -> Material {
    if SMALL_SCENE {
        return small.materials[i];
    }
    return materials[i];
}

// Traversal stack depth: src/gpu/bvh.rs keeps trees within bvh::MAX_DEPTH = 48 levels.
const BVH_STACK: u32 = 48u;

// Per-workgroup sums of the ray counts: one global atomic per counter per workgroup.
var<workgroup> wg_counts: array<atomic<u32>, 5>;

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

struct Closest {
    t: f32,
    kind: u32,
    index: u32,
}

fn closest_hit(ray: Ray) -> Closest {
    var best = Closest(T_MAX, KIND_MISS, 0u);
    if HAS_SPHERES {
        for (var i = 0u; i < sphere_count(); i++) {
            let t = sphere_t(get_sphere(i), ray, best.t);
            if t > 0.0 {
                best = Closest(t, KIND_SPHERE, i);
            }
        }
    }
    if HAS_PLANES {
        for (var i = 0u; i < plane_count(); i++) {
            let t = plane_t(get_plane(i), ray, best.t);
            if t > 0.0 {
                best = Closest(t, KIND_PLANE, i);
            }
        }
    }
    if HAS_TRIANGLES && triangle_count() > 0u {
        let tb = bvh_triangles(ray, best.t, false);
        if tb.kind != KIND_MISS {
            best = tb;
        }
    }
    return best;
}

// Depth-first through the triangle BVH, pruning boxes beyond the closest hit so far: the
// closest triangle hit before t_max, or with `any_hit` the first shadow-casting one (callers
// pass a constant, so each call site compiles to one of the two loops).
fn bvh_triangles(ray: Ray, t_max: f32, any_hit: bool) -> Closest {
    var best = Closest(t_max, KIND_MISS, 0u);
    let sh = ray_shear(ray.d);
    let inv = safe_inverse(ray.d);
    var stack: array<u32, BVH_STACK>;
    var sp = 0u;
    var node = 0u;
    loop {
        let n = bvh[node];
        if box_hit(n.lo, n.hi, ray.o, inv, best.t) {
            if n.count == 0u {
                stack[sp] = n.first + 1u;
                sp += 1u;
                node = n.first;
                continue;
            }
            for (var i = n.first; i < n.first + n.count; i++) {
                let tri = triangles[i];
                if any_hit && tri.casts_shadows == 0u {
                    continue;
                }
                let t = triangle_tb(tri, ray, sh, best.t).x;
                if t > 0.0 {
                    best = Closest(t, KIND_TRIANGLE, i);
                    if any_hit {
                        return best;
                    }
                }
            }
        }
        if sp == 0u {
            break;
        }
        sp -= 1u;
        node = stack[sp];
    }
    return best;
}

// Whether a shadow-casting object lies on `ray` before t_max (any hit ends the search).
fn occluded(ray: Ray, t_max: f32) -> bool {
    if HAS_SPHERES {
        for (var i = 0u; i < sphere_count(); i++) {
            let s = get_sphere(i);
            if s.casts_shadows != 0u && sphere_t(s, ray, t_max) > 0.0 {
                return true;
            }
        }
    }
    if HAS_PLANES {
        for (var i = 0u; i < plane_count(); i++) {
            let p = get_plane(i);
            if p.casts_shadows != 0u && plane_t(p, ray, t_max) > 0.0 {
                return true;
            }
        }
    }
    if HAS_TRIANGLES && triangle_count() > 0u {
        return bvh_triangles(ray, t_max, true).kind != KIND_MISS;
    }
    return false;
}

// The full record for the winning primitive: re-projected point, normals, error bound.
fn hit_record(c: Closest, ray: Ray) -> Hit {
    if c.kind == KIND_SPHERE {
        let s = get_sphere(c.index);
        let raw = ray.o + c.t * ray.d;
        let n = normalize((raw - s.center) / s.radius);
        let p = s.center + s.radius * n;
        let err = ERR_K * EPS * (max_abs(s.center) + s.radius);
        return Hit(c.t, p, n, n, err, s.material);
    }
    if c.kind == KIND_PLANE {
        let pl = get_plane(c.index);
        let raw = ray.o + c.t * ray.d;
        let p = raw - dot(raw - pl.point, pl.normal) * pl.normal;
        let err = ERR_K * EPS * (max_abs(p) + max_abs(pl.point));
        return Hit(c.t, p, pl.normal, pl.normal, err, pl.material);
    }
    let tri = triangles[c.index];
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

// Ambient plus, per light facing the surface and not in shadow, diffuse and glossy specular.
fn direct(h: Hit, wo: vec3<f32>, n: vec3<f32>, m: Material, counts: ptr<function, Counts>) -> vec3<f32> {
    var l = m.ambient;
    for (var i = 0u; i < light_count(); i++) {
        let light = get_light(i);
        var wi = light.position;
        if light.kind == 0u {
            wi = normalize(light.position - h.p);
        }
        let ndotwi = dot(n, wi);
        if ndotwi <= 0.0 {
            continue;
        }
        if HAS_SHADOWS && light.shadows != 0u {
            (*counts).shadow += 1u;
            let o = offset_origin(h, wi);
            var t_max = T_MAX;
            if light.kind == 0u {
                t_max = length(light.position - o);
            }
            if occluded(Ray(o, wi), t_max) {
                continue;
            }
        }
        var f = m.diffuse;
        if HAS_SPECULAR && m.has_specular != 0u {
            let r = -wi + 2.0 * ndotwi * n;
            let rdotwo = dot(r, wo);
            if rdotwo > 0.0 {
                f += m.specular * pow(rdotwo, m.exp);
            }
        }
        l += f * light.radiance * ndotwi;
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
        l += throughput * direct(h, wo, n, m, counts);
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

// Workgroup shape, set by the host (src/gpu/shader.rs `workgroup`) so it can be tuned per adapter.
override WG_X: u32 = 8u;
override WG_Y: u32 = 8u;

@compute @workgroup_size(WG_X, WG_Y, 1)
fn render(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(local_invocation_index) lidx: u32) {
    let px = settings.tile_x + gid.x;
    let py = settings.tile_y + gid.y;
    var counts = Counts(0u, 0u, 0u, 0u, 0u);
    if px < settings.width && py < settings.height {
        var sum = vec3<f32>(0.0);
        let samples = select(settings.samples, 1u, ONE_SAMPLE);
        for (var s = 0u; s < samples; s++) {
            // One sample is the pixel centre, exactly what sample_unit returns for it.
            var uv = vec2<f32>(0.5);
            if !ONE_SAMPLE {
                uv = sample_unit(settings.sampler, settings.samples, settings.grid_m, settings.grid_n, s, px, py);
            }
            counts.eye += 1u;
            let l = trace(primary_ray(px, py, uv.x, uv.y), &counts);
            if is_nonfinite(l) {
                counts.nonfinite += 1u;
            } else {
                sum += l;
            }
        }
        textureStore(film, vec2<u32>(px, py), vec4<f32>(sum / f32(samples), 1.0));
    }
    atomicAdd(&wg_counts[0], counts.eye);
    atomicAdd(&wg_counts[1], counts.eye_hits);
    atomicAdd(&wg_counts[2], counts.reflected);
    atomicAdd(&wg_counts[3], counts.shadow);
    atomicAdd(&wg_counts[4], counts.nonfinite);
    workgroupBarrier();
    if lidx == 0u {
        let base = settings.tile_index * COUNTER_STRIDE;
        atomicAdd(&counters[base + C_EYE], atomicLoad(&wg_counts[0]));
        atomicAdd(&counters[base + C_EYE_HITS], atomicLoad(&wg_counts[1]));
        atomicAdd(&counters[base + C_REFLECTED], atomicLoad(&wg_counts[2]));
        atomicAdd(&counters[base + C_SHADOW], atomicLoad(&wg_counts[3]));
        atomicAdd(&counters[base + C_NONFINITE], atomicLoad(&wg_counts[4]));
    }
}
