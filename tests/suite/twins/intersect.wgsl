// Test entry points for sphere_t, plane_t, quadric_t and triangle_tb in shaders/intersect.wgsl (twin:
// src/cpu/intersect.rs), run by tests/suite/twins/intersect.rs. Appended to
// shader::module_source(&["intersect.wgsl"]). Each case is a ray, its t_max and one primitive.

struct SphereCase {
    o: vec3<f32>,
    t_max: f32,
    d: vec3<f32>,
    _pad: u32,
    s: Sphere,
}

struct PlaneCase {
    o: vec3<f32>,
    t_max: f32,
    d: vec3<f32>,
    _pad: u32,
    pl: Plane,
}

struct QuadricCase {
    o: vec3<f32>,
    t_max: f32,
    d: vec3<f32>,
    _pad: u32,
    q: Quadric,
}

struct TriangleCase {
    o: vec3<f32>,
    t_max: f32,
    d: vec3<f32>,
    _pad: u32,
    tri: Triangle,
}

@group(0) @binding(20) var<storage, read> sphere_cases: array<SphereCase>;
@group(0) @binding(22) var<storage, read> plane_cases: array<PlaneCase>;
@group(0) @binding(23) var<storage, read> triangle_cases: array<TriangleCase>;
@group(0) @binding(24) var<storage, read> quadric_cases: array<QuadricCase>;
// (t, 0, 0, 0) for spheres, planes and quadrics, triangle_tb's (t, b0, b1, b2) for triangles.
@group(0) @binding(21) var<storage, read_write> twin_out: array<vec4<f32>>;

@compute @workgroup_size(64)
fn twin_sphere(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if i >= arrayLength(&sphere_cases) {
        return;
    }
    let c = sphere_cases[i];
    twin_out[i] = vec4<f32>(sphere_t(c.s, Ray(c.o, c.d), c.t_max), 0.0, 0.0, 0.0);
}

@compute @workgroup_size(64)
fn twin_plane(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if i >= arrayLength(&plane_cases) {
        return;
    }
    let c = plane_cases[i];
    twin_out[i] = vec4<f32>(plane_t(c.pl, Ray(c.o, c.d), c.t_max), 0.0, 0.0, 0.0);
}

@compute @workgroup_size(64)
fn twin_triangle(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if i >= arrayLength(&triangle_cases) {
        return;
    }
    let c = triangle_cases[i];
    let ray = Ray(c.o, c.d);
    twin_out[i] = triangle_tb(c.tri, ray, ray_shear(ray.d), c.t_max);
}

@compute @workgroup_size(64)
fn twin_quadric(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if i >= arrayLength(&quadric_cases) {
        return;
    }
    let c = quadric_cases[i];
    twin_out[i] = vec4<f32>(quadric_t(c.q, Ray(c.o, c.d), c.t_max), 0.0, 0.0, 0.0);
}
