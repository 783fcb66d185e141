// Walking the BVH over triangles (and spheres) that src/gpu/bvh.rs builds (its twin: the builder, whose layout and
// threading this traversal assumes; the CPU reference stays brute force on purpose).
// Needs: pack.wgsl, precision.wgsl, camera.wgsl, intersect.wgsl, scene.wgsl.

// The BVH nodes and the triangles are bound as arrays of 16-byte words, not of their structs,
// because lavapipe loads a storage buffer lane by lane in one loop per load instruction, and a
// struct load is one instruction per member: four loops for a node and six for the part of a
// triangle the traversal reads, against two and three as words (docs/lavapipe.md, item 5). The
// words follow the structs' layouts in pack.wgsl, member by member (tests/layout.rs checks
// those against the host's).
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

// Depth-first through the BVH without a stack (src/gpu/bvh.rs: preorder with skip links),
// pruning boxes beyond the closest hit so far: the closest triangle or (with BVH_SPHERES) sphere
// hit before t_max, or with `any_hit` the first shadow-casting one (callers pass a constant, so
// each call site compiles to one of the two loops). A sphere hit carries the sphere, as the flat
// loop's does (`closest_sphere`); a triangle hit its index.
fn bvh_closest(ray: Ray, t_max: real, any_hit: bool) -> Closest {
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
                // Leaves hold at least one primitive; each test sits at the end of its loop
                // (see `render`).
                let first = n.leaf & LEAF_FIRST_MASK;
                let last = first + ((n.leaf >> LEAF_COUNT_SHIFT) & LEAF_COUNT_MASK);
                var i = first;
                if BVH_SPHERES && (n.leaf & SPHERE_LEAF) != 0u {
                    loop {
                        let s = spheres[i];
                        if any_hit {
                            if sphere_occludes(s, ray, best.t) {
                                best.kind = KIND_SPHERE;
                                return best;
                            }
                        } else {
                            closest_sphere(s, ray, &best);
                        }
                        i++;
                        if i >= last {
                            break;
                        }
                    }
                } else {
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
        }
        node = next;
        if node >= end {
            break;
        }
    }
    return best;
}
