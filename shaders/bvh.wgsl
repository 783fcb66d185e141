// Walking the 8-wide BVH over triangles (and spheres) that src/gpu/bvh.rs builds (its twin is the
// builder, whose layout and grid this walk assumes, and whose tests walk every node the same
// way; the CPU reference stays brute force on purpose). The loop is obvhs's `traverse!` (the
// CWBVH walk of Ylitie, Karras and Laine 2017), written for one lane.
// Needs: scene.wgsl.

// The BVH nodes (and the triangles, `load_triangle` in scene.wgsl) are bound as arrays of
// 16-byte words, not of their structs, because lavapipe loads a storage buffer lane by lane in
// one loop per load instruction, and a struct load is one instruction per member: eleven loops
// for a node against five as words (docs/lavapipe.md, item 5). The words follow the structs'
// layouts in pack.wgsl, member by member (tests/suite/layout.rs checks those against the host's).
//
// With BVH_TEXELS (scene.wgsl) the walk reads the node words and sphere references as the texels
// of an Rgba32Uint texture, as `load_triangle` reads the triangles' words.
@group(0) @binding(15) var bvh_texels: texture_2d<u32>;

fn bvh_word(w: u32) -> vec4<u32> {
    if BVH_TEXELS {
        return textureLoad(bvh_texels, texel_of(w), 0);
    }
    return bvh_words[w];
}

fn load_node(i: u32) -> BvhNode {
    let a = bvh_word(5u * i);
    let b = bvh_word(5u * i + 1u);
    let c = bvh_word(5u * i + 2u);
    let d = bvh_word(5u * i + 3u);
    let e = bvh_word(5u * i + 4u);
    return BvhNode(bitcast<vec3<f32>>(a.xyz), a.w, b.x, b.y, b.zw, c.xy, c.zw, d.xy, d.zw, e.xy, e.zw);
}

// Twins: `SPHERE_REF`, `QUADRIC_REF`. Where the tree holds spheres or quadrics, a slot names its
// primitive through a reference word (the references follow the nodes in `bvh_words`); otherwise
// the slot is the triangle's index. The general kernel (BVH_SPHERES and BVH_QUADRICS left true)
// asks the settings which it is.
const SPHERE_REF: u32 = 0x80000000u;
const QUADRIC_REF: u32 = 0x40000000u;

fn bvh_has_refs() -> bool {
    return (BVH_SPHERES && settings.num_bvh_spheres > 0u) || (BVH_QUADRICS && settings.num_bvh_quadrics > 0u);
}

fn slot_ref(slot: u32) -> u32 {
    return bvh_word(settings.bvh_refs + slot / 4u)[slot % 4u];
}

// The ray in a node's grid, per axis: t at grid step q is q * step + base (obvhs's transformed
// ray). `near`/`far` pick each axis's lower or upper bound bytes by the direction's sign, so the
// first is where the ray enters that slab. `base` is rounded: (origin - o) * inv carries two
// roundings of |base| at most, which the host's exact decode does not have, so the near distance
// starts that much earlier and the far one that much later (`base_near`, `base_far`); the one
// rounding of each fused multiply-add is relative and within `BOX_WIDEN`. So a box the exact
// decode contains is never culled, as with `box_hit`. `step` is exact: a power of two times
// `inv`.
struct NodeRay {
    step: vec3<real>,
    base_near: vec3<real>,
    base_far: vec3<real>,
    neg: vec3<bool>,
}

fn node_ray(n: BvhNode, o: vec3<real>, inv: vec3<real>) -> NodeRay {
    let e = vec3<u32>(n.exp_imask, n.exp_imask >> 8u, n.exp_imask >> 16u) & vec3<u32>(0xffu);
    let scale = bitcast<vec3<f32>>(e << vec3<u32>(23u));
    let base = (vec3<real>(n.origin) - o) * inv;
    let err = abs(base) * (4.0 * UNIT_ROUNDOFF);
    return NodeRay(vec3<real>(scale) * inv, base - err, base + err, inv < vec3<real>(0.0));
}

// Child boxes of four slots (their grid bytes: one word per bound and axis) against the ray,
// as `box_hit` tests one.
fn boxes_hit4(r: NodeRay, lo: vec3<u32>, hi: vec3<u32>, t_max: real) -> vec4<bool> {
    let near = select(lo, hi, r.neg);
    let far = select(hi, lo, r.neg);
    let nx = fma(vec4<real>(unpack4xU8(near.x)), vec4<real>(r.step.x), vec4<real>(r.base_near.x));
    let ny = fma(vec4<real>(unpack4xU8(near.y)), vec4<real>(r.step.y), vec4<real>(r.base_near.y));
    let nz = fma(vec4<real>(unpack4xU8(near.z)), vec4<real>(r.step.z), vec4<real>(r.base_near.z));
    let fx = fma(vec4<real>(unpack4xU8(far.x)), vec4<real>(r.step.x), vec4<real>(r.base_far.x));
    let fy = fma(vec4<real>(unpack4xU8(far.y)), vec4<real>(r.step.y), vec4<real>(r.base_far.y));
    let fz = fma(vec4<real>(unpack4xU8(far.z)), vec4<real>(r.step.z), vec4<real>(r.base_far.z));
    let t_near = max(max(nx, ny), max(nz, vec4<real>(0.0)));
    let t_far = min(min(fx, fy), min(fz, vec4<real>(t_max))) * BOX_WIDEN;
    return t_near <= t_far;
}

// The hit mask of four slots (obvhs `CwBvhNode::intersect_ray`): a hit inner child sets bit
// 24 + its priority, a hit leaf child the bits of its primitives' offsets from `prim_base`. Per
// meta byte: inner children have both bits 3 and 4 set (24 + slot), leaves never (offset < 24);
// an inner child's priority is its slot xor the ray's octant.
fn four_hits(meta8: u32, hit: vec4<bool>, oct_inv4: u32) -> u32 {
    let inner = (meta8 & (meta8 << 1u)) & 0x10101010u;
    let shift = (meta8 ^ (oct_inv4 & ((inner >> 4u) * 0xffu))) & 0x1f1f1f1fu;
    let bits = (meta8 >> 5u) & 0x07070707u;
    let m = select(vec4<u32>(0u), unpack4xU8(bits) << unpack4xU8(shift), hit);
    return m.x | m.y | m.z | m.w;
}

fn node_hits(n: BvhNode, o: vec3<real>, inv: vec3<real>, t_max: real, oct_inv4: u32) -> u32 {
    let r = node_ray(n, o, inv);
    let lo4 = boxes_hit4(r, vec3<u32>(n.lo_x.x, n.lo_y.x, n.lo_z.x), vec3<u32>(n.hi_x.x, n.hi_y.x, n.hi_z.x), t_max);
    let hi4 = boxes_hit4(r, vec3<u32>(n.lo_x.y, n.lo_y.y, n.lo_z.y), vec3<u32>(n.hi_x.y, n.hi_y.y, n.hi_z.y), t_max);
    return four_hits(n.child_meta.x, lo4, oct_inv4) | four_hits(n.child_meta.y, hi4, oct_inv4);
}

// Groups of node children still to visit: one per level at most, and the tree has at most
// bvh::MAX_DEPTH levels.
const BVH_STACK: u32 = 64u;

// The closest triangle, (with BVH_SPHERES) sphere or (with BVH_QUADRICS) quadric hit before
// t_max, or with `any_hit` the first shadow-casting one (callers pass a constant, so each call
// site compiles to one of the two loops). A sphere or quadric hit carries its primitive, as the
// flat loops' do (`closest_sphere`, `closest_quadric`); a triangle hit its index. Boxes beyond
// the closest hit so far are pruned.
//
// Traversal order: `group` holds a node's hit inner children as bits 24-31 of its y, highest
// priority first, over the node's inner-slot mask in bits 0-7 (which `countOneBits` turns into
// the child's node index); `prims` holds the hit leaf children's primitives as bits 0-23 over
// the node's first slot. A node's primitives are tested before its inner children are entered.
//
// The loop's shape is Aila and Laine's (2009) "while-while": a lane steps through inner nodes
// until it holds primitives (or the tree is done), then tests them all. Lanes run in lockstep
// here (8 to a subgroup on lavapipe) and a loop turns until its last lane has left, so a lane
// that found primitives waits in the node loop for the others rather than holding the leaf loop
// open for them one node at a time: the leaf loop starts with (nearly) every lane holding
// primitives. Each lane tests the same primitives and enters the same nodes in the same order
// as with one node step per turn, so the hits are the same bit for bit (docs/lavapipe.md, "Keeping
// the lanes busy", has the lane counts and times of both shapes).
fn bvh_closest(ray: Ray, t_max: real, any_hit: bool) -> Closest {
    var best: Closest;
    best.t = t_max;
    best.kind = KIND_MISS;
    // lanes: lanes_tick(select(LANES_WALK_CALLS, LANES_SHADOW_CALLS, any_hit));
    let sh = ray_shear(ray.d);
    let inv = safe_inverse(ray.d);
    let oct_inv4 = select(0x04040404u, 0u, ray.d.x < 0.0) | select(0x02020202u, 0u, ray.d.y < 0.0)
        | select(0x01010101u, 0u, ray.d.z < 0.0);
    var stack: array<vec2<u32>, BVH_STACK>;
    var depth = 0u;
    // The root, as the only hit child of a group whose first node is node 0.
    var group = vec2<u32>(0u, 0x80000000u);
    var prims = vec2<u32>(0u, 0u);
    loop {
        // Inner nodes, until this lane holds primitives or has nothing left to visit.
        var done = false;
        loop {
            // lanes: lanes_tick(select(LANES_WALK, LANES_SHADOW_WALK, any_hit));
            if (group.y & 0xff000000u) != 0u {
                let hits = group.y;
                let bit = firstLeadingBit(hits);
                group.y &= ~(1u << bit);
                if (group.y & 0xff000000u) != 0u {
                    stack[depth] = group;
                    depth++;
                }
                let slot = (bit - 24u) ^ (oct_inv4 & 0xffu);
                let n = load_node(group.x + countOneBits(hits & ~(0xffffffffu << slot)));
                let m = node_hits(n, ray.o, inv, best.t, oct_inv4);
                group = vec2<u32>(n.child_base, (m & 0xff000000u) | (n.exp_imask >> 24u));
                prims = vec2<u32>(n.prim_base, m & 0x00ffffffu);
            } else {
                group = vec2<u32>(0u);
            }
            if prims.y == 0u && (group.y & 0xff000000u) == 0u {
                if depth == 0u {
                    done = true;
                    break;
                }
                depth--;
                group = stack[depth];
            }
            if prims.y != 0u {
                break;
            }
        }
        // The primitives of the node just entered. Each test sits at the end of its loop, as the
        // `done` one below does (see `render`): a lane's break in mid-body leaves the rest of the
        // body to run masked once more.
        if !done {
            loop {
                // lanes: lanes_tick(select(LANES_LEAF, LANES_SHADOW_LEAF, any_hit));
                let k = firstLeadingBit(prims.y);
                prims.y &= ~(1u << k);
                var i = prims.x + k;
                var kind = KIND_TRIANGLE;
                if bvh_has_refs() {
                    let r = slot_ref(i);
                    kind = select(select(KIND_TRIANGLE, KIND_QUADRIC, (r & QUADRIC_REF) != 0u), KIND_SPHERE,
                        (r & SPHERE_REF) != 0u);
                    i = r & ~(SPHERE_REF | QUADRIC_REF);
                }
                if BVH_SPHERES && kind == KIND_SPHERE {
                    let s = load_sphere(i);
                    if any_hit {
                        if sphere_occludes(s, ray, best.t) {
                            best.kind = KIND_SPHERE;
                            return best;
                        }
                    } else {
                        closest_sphere(s, ray, &best);
                    }
                } else if BVH_QUADRICS && kind == KIND_QUADRIC {
                    let q = load_quadric(i);
                    if any_hit {
                        if quadric_occludes(q, ray, best.t) {
                            best.kind = KIND_QUADRIC;
                            return best;
                        }
                    } else {
                        closest_quadric(q, ray, &best);
                    }
                } else if BVH_TRIANGLES {
                    let tri = load_triangle(i);
                    if any_hit {
                        if triangle_occludes(tri, ray, sh, best.t) {
                            best.kind = KIND_TRIANGLE;
                            return best;
                        }
                    } else {
                        take_triangle(tri, i, ray, sh, &best);
                    }
                }
                if prims.y == 0u {
                    break;
                }
            }
        }
        if done {
            break;
        }
    }
    return best;
}
