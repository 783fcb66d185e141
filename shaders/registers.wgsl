// The small-scene register path (CPU adapters): the scene copied into private arrays once, at the
// kernel's top, and every access to those arrays at a constant index, so that the data stay in
// registers. No CPU twin; it is the GPU's way of reading the same data. Used by scene.wgsl and
// shade.wgsl where IN_REGISTERS (and TRIS_IN_REGISTERS) hold; the general path there reads the
// same data from buffers, and tests/suite/parity.rs holds the two to the same image bit for bit.
// Needs: shade.wgsl.
//
// Why each loop over the copies is written out below, sixteen calls at constant indices, rather
// than left to the compiler: lavapipe (Mesa 22.3) keeps a private array in registers only when
// every access to it has a constant index. NIR unrolls a loop of constant trip count only while
// trip count x body cost stays under a fixed budget, and gives up on a loop that still holds
// another loop. A triangle test, or a light with its shadow ray, is over that budget, so in
// hall_of_mirrors (8 triangles, 4 lights) the triangle and light loops stayed loops, their
// counter indexed the copies, and llvmpipe kept the whole scene in memory and loaded it lane by
// lane: over half of that kernel's instructions (docs/lavapipe.md). Each `reg_*_k(k, ...)` below
// does slot k's work when k is below the scene's count, an override constant, so calls beyond
// the count fold away (src/gpu/shader.rs `prune_register_fans` drops them from the source
// first); tests/suite/shaders.rs checks that each fan calls its helper for exactly the slots
// 0..UNROLL_LIMIT. The lights are the exception: a loop that picks each light by a chain of
// selects, since a fan of light terms was a fan of shadow rays (`direct` in shade.wgsl loops over them).

// Capacity of the private copies: src/gpu/shader.rs UNROLL_LIMIT.
const UNROLL_LIMIT: u32 = 16u;
override IN_REGISTERS: bool = SMALL_SCENE && REGISTER_COPIES
    && SPHERE_COUNT <= UNROLL_LIMIT && PLANE_COUNT <= UNROLL_LIMIT && QUADRIC_COUNT <= UNROLL_LIMIT
    && LIGHT_COUNT <= UNROLL_LIMIT && MATERIAL_COUNT <= UNROLL_LIMIT;
// A few triangles are tested brute force from registers too, instead of through the BVH, whose
// per-lane node and triangle loads lavapipe makes one lane at a time. The copies are in BVH slot
// order, so a copy's index is its slot, which is what settles a tie between two triangles on
// either path (`triangle_wins`).
override TRIS_IN_REGISTERS: bool = IN_REGISTERS && TRIANGLE_COUNT <= UNROLL_LIMIT;

var<private> reg_spheres: array<Sphere, UNROLL_LIMIT>;
var<private> reg_planes: array<Plane, UNROLL_LIMIT>;
var<private> reg_quadrics: array<Quadric, UNROLL_LIMIT>;
var<private> reg_lights: array<Light, UNROLL_LIMIT>;
var<private> reg_materials: array<Material, UNROLL_LIMIT>;
var<private> reg_triangles: array<Triangle, UNROLL_LIMIT>;

// ---- copying the scene in, at the top of `render` ----

fn reg_copy_k(k: u32) {
    if k < SPHERE_COUNT {
        reg_spheres[k] = small.spheres[k];
    }
    if k < PLANE_COUNT {
        reg_planes[k] = small.planes[k];
    }
    if k < QUADRIC_COUNT {
        reg_quadrics[k] = small.quadrics[k];
    }
    if k < LIGHT_COUNT {
        reg_lights[k] = small.lights[k];
    }
    if k < MATERIAL_COUNT {
        reg_materials[k] = small.materials[k];
    }
    if TRIS_IN_REGISTERS && k < TRIANGLE_COUNT {
        reg_triangles[k] = small.triangles[k];
    }
}

fn reg_copy_scene() {
    reg_copy_k(0u); reg_copy_k(1u); reg_copy_k(2u); reg_copy_k(3u);
    reg_copy_k(4u); reg_copy_k(5u); reg_copy_k(6u); reg_copy_k(7u);
    reg_copy_k(8u); reg_copy_k(9u); reg_copy_k(10u); reg_copy_k(11u);
    reg_copy_k(12u); reg_copy_k(13u); reg_copy_k(14u); reg_copy_k(15u);
}

// ---- closest hit: spheres, then planes, then quadrics, then triangles, each in index order, as the general
// loops in scene.wgsl `closest_hit` go (the order decides exact ties) ----

fn reg_sphere_closest_k(k: u32, ray: Ray, best: ptr<function, Closest>) {
    if k < SPHERE_COUNT {
        closest_sphere(reg_spheres[k], ray, best);
    }
}

fn reg_plane_closest_k(k: u32, ray: Ray, best: ptr<function, Closest>) {
    if k < PLANE_COUNT {
        closest_plane(reg_planes[k], ray, best);
    }
}

fn reg_quadric_closest_k(k: u32, ray: Ray, best: ptr<function, Closest>) {
    if k < QUADRIC_COUNT {
        closest_quadric(reg_quadrics[k], ray, best);
    }
}

fn reg_triangle_closest_k(k: u32, ray: Ray, sh: RayShear, best: ptr<function, Closest>) {
    if TRIS_IN_REGISTERS && k < TRIANGLE_COUNT {
        closest_triangle(reg_triangles[k], k, ray, sh, best);
    }
}

fn reg_closest(ray: Ray, best: ptr<function, Closest>) {
    if HAS_SPHERES {
        reg_sphere_closest_k(0u, ray, best); reg_sphere_closest_k(1u, ray, best);
        reg_sphere_closest_k(2u, ray, best); reg_sphere_closest_k(3u, ray, best);
        reg_sphere_closest_k(4u, ray, best); reg_sphere_closest_k(5u, ray, best);
        reg_sphere_closest_k(6u, ray, best); reg_sphere_closest_k(7u, ray, best);
        reg_sphere_closest_k(8u, ray, best); reg_sphere_closest_k(9u, ray, best);
        reg_sphere_closest_k(10u, ray, best); reg_sphere_closest_k(11u, ray, best);
        reg_sphere_closest_k(12u, ray, best); reg_sphere_closest_k(13u, ray, best);
        reg_sphere_closest_k(14u, ray, best); reg_sphere_closest_k(15u, ray, best);
    }
    if HAS_PLANES {
        reg_plane_closest_k(0u, ray, best); reg_plane_closest_k(1u, ray, best);
        reg_plane_closest_k(2u, ray, best); reg_plane_closest_k(3u, ray, best);
        reg_plane_closest_k(4u, ray, best); reg_plane_closest_k(5u, ray, best);
        reg_plane_closest_k(6u, ray, best); reg_plane_closest_k(7u, ray, best);
        reg_plane_closest_k(8u, ray, best); reg_plane_closest_k(9u, ray, best);
        reg_plane_closest_k(10u, ray, best); reg_plane_closest_k(11u, ray, best);
        reg_plane_closest_k(12u, ray, best); reg_plane_closest_k(13u, ray, best);
        reg_plane_closest_k(14u, ray, best); reg_plane_closest_k(15u, ray, best);
    }
    if HAS_QUADRICS {
        reg_quadric_closest_k(0u, ray, best); reg_quadric_closest_k(1u, ray, best);
        reg_quadric_closest_k(2u, ray, best); reg_quadric_closest_k(3u, ray, best);
        reg_quadric_closest_k(4u, ray, best); reg_quadric_closest_k(5u, ray, best);
        reg_quadric_closest_k(6u, ray, best); reg_quadric_closest_k(7u, ray, best);
        reg_quadric_closest_k(8u, ray, best); reg_quadric_closest_k(9u, ray, best);
        reg_quadric_closest_k(10u, ray, best); reg_quadric_closest_k(11u, ray, best);
        reg_quadric_closest_k(12u, ray, best); reg_quadric_closest_k(13u, ray, best);
        reg_quadric_closest_k(14u, ray, best); reg_quadric_closest_k(15u, ray, best);
    }
    if HAS_TRIANGLES && TRIS_IN_REGISTERS {
        let sh = ray_shear(ray.d);
        reg_triangle_closest_k(0u, ray, sh, best); reg_triangle_closest_k(1u, ray, sh, best);
        reg_triangle_closest_k(2u, ray, sh, best); reg_triangle_closest_k(3u, ray, sh, best);
        reg_triangle_closest_k(4u, ray, sh, best); reg_triangle_closest_k(5u, ray, sh, best);
        reg_triangle_closest_k(6u, ray, sh, best); reg_triangle_closest_k(7u, ray, sh, best);
        reg_triangle_closest_k(8u, ray, sh, best); reg_triangle_closest_k(9u, ray, sh, best);
        reg_triangle_closest_k(10u, ray, sh, best); reg_triangle_closest_k(11u, ray, sh, best);
        reg_triangle_closest_k(12u, ray, sh, best); reg_triangle_closest_k(13u, ray, sh, best);
        reg_triangle_closest_k(14u, ray, sh, best); reg_triangle_closest_k(15u, ray, sh, best);
    }
}

// ---- shadow rays: any occluder in slot k (the order does not matter for an `or`) ----

fn reg_occludes_k(k: u32, ray: Ray, sh: RayShear, t_max: real, hit: ptr<function, bool>) {
    if HAS_SPHERES && k < SPHERE_COUNT {
        *hit = *hit | sphere_occludes(reg_spheres[k], ray, t_max);
    }
    if HAS_PLANES && k < PLANE_COUNT {
        *hit = *hit | plane_occludes(reg_planes[k], ray, t_max);
    }
    if HAS_QUADRICS && k < QUADRIC_COUNT {
        *hit = *hit | quadric_occludes(reg_quadrics[k], ray, t_max);
    }
    if HAS_TRIANGLES && TRIS_IN_REGISTERS && k < TRIANGLE_COUNT {
        *hit = *hit | triangle_occludes(reg_triangles[k], ray, sh, t_max);
    }
}

// Spheres, planes, quadrics and (with TRIS_IN_REGISTERS) triangles; the caller walks the BVH otherwise.
fn reg_occluded(ray: Ray, t_max: real) -> bool {
    var hit = false;
    // Unused (and removed) when no triangle is in registers.
    let sh = ray_shear(ray.d);
    reg_occludes_k(0u, ray, sh, t_max, &hit); reg_occludes_k(1u, ray, sh, t_max, &hit);
    reg_occludes_k(2u, ray, sh, t_max, &hit); reg_occludes_k(3u, ray, sh, t_max, &hit);
    reg_occludes_k(4u, ray, sh, t_max, &hit); reg_occludes_k(5u, ray, sh, t_max, &hit);
    reg_occludes_k(6u, ray, sh, t_max, &hit); reg_occludes_k(7u, ray, sh, t_max, &hit);
    reg_occludes_k(8u, ray, sh, t_max, &hit); reg_occludes_k(9u, ray, sh, t_max, &hit);
    reg_occludes_k(10u, ray, sh, t_max, &hit); reg_occludes_k(11u, ray, sh, t_max, &hit);
    reg_occludes_k(12u, ray, sh, t_max, &hit); reg_occludes_k(13u, ray, sh, t_max, &hit);
    reg_occludes_k(14u, ray, sh, t_max, &hit); reg_occludes_k(15u, ray, sh, t_max, &hit);
    return hit;
}

// ---- the lights, for shade.wgsl `direct`, which adds them in index order ----
//
// A loop over the lights, not a fan: each light's term holds a shadow ray and its whole occlusion
// fan, so sixteen written-out calls were sixteen inlined copies of it, which NIR built before
// folding away the slots past LIGHT_COUNT (seconds per pipeline, docs/lavapipe.md). The loop's
// counter picks the light by a chain of selects over the slots, like the material below, so no
// copy is indexed by a variable.

fn reg_light_k(k: u32, i: u32, light: ptr<function, Light>) {
    if k < LIGHT_COUNT {
        if i == k {
            *light = reg_lights[k];
        }
    }
}

fn reg_light(i: u32) -> Light {
    var light = reg_lights[0];
    reg_light_k(1u, i, &light); reg_light_k(2u, i, &light); reg_light_k(3u, i, &light);
    reg_light_k(4u, i, &light); reg_light_k(5u, i, &light); reg_light_k(6u, i, &light);
    reg_light_k(7u, i, &light); reg_light_k(8u, i, &light); reg_light_k(9u, i, &light);
    reg_light_k(10u, i, &light); reg_light_k(11u, i, &light); reg_light_k(12u, i, &light);
    reg_light_k(13u, i, &light); reg_light_k(14u, i, &light); reg_light_k(15u, i, &light);
    return light;
}

// ---- the hit's material: its index differs per lane, so a chain of selects over all slots ----

fn reg_material_k(k: u32, i: u32, m: ptr<function, Material>) {
    if k < MATERIAL_COUNT {
        if i == k {
            *m = reg_materials[k];
        }
    }
}

fn reg_material(i: u32) -> Material {
    var m = reg_materials[0];
    reg_material_k(1u, i, &m); reg_material_k(2u, i, &m); reg_material_k(3u, i, &m);
    reg_material_k(4u, i, &m); reg_material_k(5u, i, &m); reg_material_k(6u, i, &m);
    reg_material_k(7u, i, &m); reg_material_k(8u, i, &m); reg_material_k(9u, i, &m);
    reg_material_k(10u, i, &m); reg_material_k(11u, i, &m); reg_material_k(12u, i, &m);
    reg_material_k(13u, i, &m); reg_material_k(14u, i, &m); reg_material_k(15u, i, &m);
    return m;
}
