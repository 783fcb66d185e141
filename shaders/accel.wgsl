// Finding triangle hits through the driver's acceleration structures (`--accel driver`; the
// host builds them in src/gpu/accel.rs): the same function as bvh.wgsl's walk, `bvh_closest`,
// which this file replaces in the kernel source (src/gpu/shader.rs `kernel_source_with`), after
// `enable wgpu_ray_query;`. Only triangles are in the structures; the kernel is built with
// BVH_SPHERES off and the spheres stay in the flat list. Ray queries are f32: this file is never
// in the f64 kernel.
//
// The driver only proposes. Its own triangle test need not be watertight (lavapipe's let a ray
// through a shared vertex of a closed mesh slip through, tests/suite/stability/), so the structures
// hold each triangle slightly enlarged (accel.rs), every triangle is a candidate
// (FORCE_NO_OPAQUE), and each candidate is decided by our watertight test, which gives t, the
// tie rule and, in `hit_record`, the hit point, its error bound and the spawn offset, as on the
// BVH path. A candidate that wins is confirmed, so the driver prunes what lies beyond it.
// Needs: scene.wgsl.

@group(0) @binding(12) var tlas: acceleration_structure;

fn bvh_closest(ray: Ray, t_max: real, any_hit: bool) -> Closest {
    var best: Closest;
    best.t = t_max;
    best.kind = KIND_MISS;
    let sh = ray_shear(ray.d);
    // The enlarged triangles reach a little beyond t_max's triangle too; our test cuts at t_max.
    let reach = f32(t_max) * 1.0001;
    var rq: ray_query;
    rayQueryInitialize(&rq, tlas, RayDesc(RAY_FLAG_FORCE_NO_OPAQUE, 0xffu, 0.0, reach, vec3<f32>(ray.o), vec3<f32>(ray.d)));
    while rayQueryProceed(&rq) {
        let c = rayQueryGetCandidateIntersection(&rq);
        if c.kind == RAY_QUERY_INTERSECTION_TRIANGLE {
            let i = c.primitive_index;
            let tri = load_triangle(i);
            if any_hit {
                if triangle_occludes(tri, ray, sh, t_max) {
                    best.kind = KIND_TRIANGLE;
                    rayQueryTerminate(&rq);
                }
            } else if take_triangle(tri, i, ray, sh, &best) {
                rayQueryConfirmIntersection(&rq);
            }
        }
    }
    return best;
}
