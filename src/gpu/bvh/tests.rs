//! The BVH build's tests: trees walked and checked, and the build pinned to one tree.

use super::sah::round_f32;
use super::*;

fn tri(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> Triangle {
    Triangle { v: [a, b, c].map(DVec3::from_array), normals: None, material: 0, casts_shadows: true }
}

#[test]
fn every_triangle_is_in_exactly_one_leaf_inside_its_ancestors_bounds() {
    let mut tris = Vec::new();
    let mut x = 0x1234_5678u64;
    let mut rnd = || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        (x >> 11) as f64 / (1u64 << 53) as f64 * 200.0 - 100.0
    };
    for _ in 0..1000 {
        let p = [rnd(), rnd(), rnd()];
        tris.push(tri(p, [p[0] + rnd() * 0.01, p[1], p[2]], [p[0], p[1] + rnd() * 0.01, p[2] + 0.3]));
    }
    let bvh = check_tree(&tris, DVec3::new(1e5, -3.0, 7.0));
    assert!(bvh.nodes.len() > 1 && bvh.refs.is_empty());
}

fn check_tree(tris: &[Triangle], origin: DVec3) -> Bvh {
    check_mixed_tree(tris, &[], &[], origin)
}

/// Builds the tree and walks every child of every node, keeping the decoded boxes of the
/// path down: each primitive's f32 bounds (the kernel's vertices for triangles) must lie
/// inside every one of them, every primitive be in exactly one leaf, every node be reached
/// exactly once, leaves hold at most `LEAF_SIZE`, and the depth stay within `MAX_DEPTH`.
fn check_mixed_tree(tris: &[Triangle], spheres: &[(DVec3, DVec3)], quadrics: &[(DVec3, DVec3)], origin: DVec3) -> Bvh {
    let bvh = build_with(tris, spheres, quadrics, origin);
    assert!(bvh.depth <= MAX_DEPTH, "depth {}", bvh.depth);
    let lens = (bvh.order.len(), bvh.sphere_order.len(), bvh.quadric_order.len());
    assert_eq!(lens, (tris.len(), spheres.len(), quadrics.len()));
    let slots = tris.len() + spheres.len() + quadrics.len();
    let only_triangles = spheres.is_empty() && quadrics.is_empty();
    assert_eq!(bvh.refs.len(), if only_triangles { 0 } else { slots });
    // The primitive in slot `s`: its kind and index into the caller's list.
    let prim = |s: usize| -> (Kind, usize) {
        match bvh.refs.get(s) {
            Some(&r) if r & SPHERE_REF != 0 => (Kind::Sphere, bvh.sphere_order[(r & !SPHERE_REF) as usize]),
            Some(&r) if r & QUADRIC_REF != 0 => (Kind::Quadric, bvh.quadric_order[(r & !QUADRIC_REF) as usize]),
            Some(&r) => (Kind::Triangle, bvh.order[r as usize]),
            None => (Kind::Triangle, bvh.order[s]),
        }
    };
    let corners = |(lo, hi): (DVec3, DVec3)| vec![lo.to_array().map(|x| x as f32), hi.to_array().map(|x| x as f32)];
    let points = |(kind, i): (Kind, usize)| -> Vec<[f32; 3]> {
        match kind {
            Kind::Sphere => corners(spheres[i]),
            Kind::Quadric => corners(quadrics[i]),
            Kind::Triangle => tris[i].v.iter().map(|&v| (v - origin).to_array().map(|x| x as f32)).collect(),
        }
    };
    let mut seen_slots = vec![0; slots];
    let mut seen_nodes = vec![0; bvh.nodes.len()];
    let mut stack = vec![(0u32, Vec::<([f32; 3], [f32; 3])>::new())];
    while let Some((n, path)) = stack.pop() {
        seen_nodes[n as usize] += 1;
        assert!(path.len() < MAX_DEPTH);
        let node = bvh.nodes[n as usize];
        for c in 0..8 {
            let mut down = path.clone();
            down.push(node.child_box(c));
            match node.child(c) {
                Child::Empty => {}
                Child::Node(j) => stack.push((j, down)),
                Child::Leaf { first, count } => {
                    assert!((1..=LEAF_SIZE).contains(&count));
                    for s in first..first + count {
                        seen_slots[s as usize] += 1;
                        for p in points(prim(s as usize)) {
                            let inside = down.iter().all(|(lo, hi)| (0..3).all(|a| lo[a] <= p[a] && p[a] <= hi[a]));
                            assert!(inside, "slot {s} outside a box on its path: {p:?} {down:?}");
                        }
                    }
                }
            }
        }
    }
    assert!(seen_slots.iter().all(|&c| c == 1), "a slot in no leaf or in two");
    assert!(seen_nodes.iter().all(|&c| c == 1), "a node unreached or reached twice");
    let mut sorted = bvh.order.clone();
    sorted.sort();
    assert!(sorted.iter().copied().eq(0..tris.len()));
    let mut sorted = bvh.sphere_order.clone();
    sorted.sort();
    assert!(sorted.iter().copied().eq(0..spheres.len()));
    let mut sorted = bvh.quadric_order.clone();
    sorted.sort();
    assert!(sorted.iter().copied().eq(0..quadrics.len()));
    bvh
}

/// Spheres among the triangles, some sharing a leaf-sized region with triangles: every slot
/// names its kind and index, and every primitive lies inside its ancestors.
#[test]
fn spheres_and_triangles_share_one_tree_through_refs() {
    let tris: Vec<Triangle> = (0..50).map(|i| tiny_tri_at([i as f64, 0.0, 0.0])).collect();
    let spheres: Vec<(DVec3, DVec3)> = (0..70)
        .map(|i| {
            let c = DVec3::new(i as f64 * 0.7, 0.005, 0.0);
            (c - 0.1, c + 0.1)
        })
        .collect();
    let bvh = check_mixed_tree(&tris, &spheres, &[], DVec3::ZERO);
    assert_eq!(bvh.refs.iter().filter(|&&r| r & SPHERE_REF != 0).count(), 70);
}

/// Quadrics beside spheres and triangles, and quadrics alone (a tree of one kind that is not
/// triangles still names its primitives through refs): every slot names its kind and index.
#[test]
fn quadrics_share_the_tree_through_refs_of_their_own() {
    let tris: Vec<Triangle> = (0..30).map(|i| tiny_tri_at([i as f64, 0.0, 0.0])).collect();
    let boxes = |n: usize, y: f64| -> Vec<(DVec3, DVec3)> {
        (0..n).map(|i| (DVec3::new(i as f64 * 0.5, y, 0.0), DVec3::new(i as f64 * 0.5 + 0.3, y + 2.0, 0.3))).collect()
    };
    let (spheres, quadrics) = (boxes(20, 0.0), boxes(40, 0.01));
    let bvh = check_mixed_tree(&tris, &spheres, &quadrics, DVec3::ZERO);
    let tagged = |tag| bvh.refs.iter().filter(|&&r| r & (SPHERE_REF | QUADRIC_REF) == tag).count();
    assert_eq!((tagged(0), tagged(SPHERE_REF), tagged(QUADRIC_REF)), (30, 20, 40));
    let alone = check_mixed_tree(&[], &[], &quadrics, DVec3::ZERO);
    assert!(alone.refs.iter().all(|&r| r & QUADRIC_REF != 0) && alone.refs.len() == 40);
}

fn tiny_tri_at(p: [f64; 3]) -> Triangle {
    tri(p, [p[0] + 0.01, p[1], p[2]], [p[0], p[1] + 0.01, p[2]])
}

/// A dense cluster and three outliers far along x: the median split would cut the cluster in
/// two and give both halves the outliers' huge box; the area heuristic splits off the
/// outliers instead, so no child of the root spans the gap.
#[test]
fn area_heuristic_splits_off_outliers() {
    let mut tris: Vec<Triangle> = (0..100).map(|i| tiny_tri_at([i as f64 * 0.02, 0.0, 0.0])).collect();
    tris.extend((0..3).map(|i| tiny_tri_at([1000.0 + i as f64, 0.0, 0.0])));
    let bvh = check_tree(&tris, DVec3::ZERO);
    let root = bvh.nodes[0];
    let (mut near, mut far) = (0, 0);
    for c in (0..8).filter(|&c| root.child(c) != Child::Empty) {
        let (lo, hi) = root.child_box(c);
        assert!(hi[0] < 10.0 || lo[0] > 990.0, "child {c} spans the gap: {root:?}");
        if hi[0] < 10.0 { near += 1 } else { far += 1 }
    }
    assert!(near > 0 && far > 0);
}

/// Centroids at powers of two make the area heuristic peel off a few triangles per level
/// (depth 205 here without the median fallback below `SAH_LEVELS`). The f32 bounds of the
/// far ones overflow to infinity; their boxes stop at f32::MAX.
#[test]
fn depth_stays_bounded_for_geometric_spacing() {
    let tris: Vec<Triangle> = (0..1000).map(|i| tiny_tri_at([2f64.powi(i), 0.0, 0.0])).collect();
    let bvh = build(&tris, DVec3::ZERO);
    assert!(bvh.depth <= MAX_DEPTH, "depth {}", bvh.depth);
    // The near ones, within f32 range, are checked as any tree's.
    check_tree(&tris[..120], DVec3::ZERO);
}

/// Boxes are exact where the grid allows: a unit cube's corners land on grid points.
#[test]
fn quantised_boxes_are_tight_on_the_grid_and_never_inward() {
    for (lo, hi) in [(0.0f32, 1.0f32), (-3.1, 7.3), (1e-30, 2e-30), (5.0, 5.0), (-1e30, 1e30), (f32::MIN, f32::MAX)] {
        let k = grid_exponent(lo, hi);
        assert!(decode(lo, pow2(k), 255) >= hi, "{lo} {hi} {k}");
        assert!(k == -126 || decode(lo, pow2(k - 1), 255) < hi, "not the smallest: {lo} {hi} {k}");
    }
}

/// FNV-1a over everything the build hands the packer, to pin a tree bit for bit.
fn fingerprint(bvh: &Bvh) -> u64 {
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    let words = bvh.order.iter().chain(&bvh.sphere_order).map(|&i| i as u64);
    let words = words.chain(bvh.refs.iter().map(|&r| r as u64)).chain([bvh.depth as u64]);
    let bytes = bytemuck::cast_slice::<_, u8>(&bvh.nodes).iter().copied();
    for b in bytes.chain(words.flat_map(u64::to_le_bytes)) {
        h = (h ^ b as u64).wrapping_mul(0x0100_0000_01b3);
    }
    h
}

/// A displaced grid (many centroids tie, as in a mesh, so the median splits' tie-breaking
/// matters), random slivers and spheres: enough primitives that the build forks.
fn big_mixed_scene() -> (Vec<Triangle>, Vec<(DVec3, DVec3)>) {
    let mut x = 0x9e37_79b9_7f4a_7c15u64;
    let mut rnd = move || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        (x >> 11) as f64 / (1u64 << 53) as f64
    };
    let n = 120;
    let h = |i: usize, j: usize| ((i * 7 + j * 3) % 11) as f64 * 0.01;
    let p = |i: usize, j: usize| [i as f64 * 0.1, h(i, j), j as f64 * 0.1];
    let mut tris = Vec::new();
    for i in 0..n {
        for j in 0..n {
            tris.push(tri(p(i, j), p(i + 1, j), p(i, j + 1)));
            tris.push(tri(p(i + 1, j), p(i + 1, j + 1), p(i, j + 1)));
        }
    }
    for _ in 0..3000 {
        let a = [rnd() * 20.0 - 5.0, rnd() * 3.0, rnd() * 20.0 - 5.0];
        tris.push(tri(a, [a[0] + rnd() * 0.2, a[1], a[2]], [a[0], a[1] + 0.1, a[2] + rnd()]));
    }
    let spheres = (0..2000)
        .map(|_| {
            let c = DVec3::new(rnd() * 12.0, rnd() - 0.5, rnd() * 12.0);
            let r = rnd() * 0.05;
            (c - r, c + r)
        })
        .collect();
    (tris, spheres)
}

/// The tree of a fixed input, pinned to the one the serial build made (commit 80e593d):
/// a change to the build that changes the tree (or lets it depend on thread scheduling)
/// fails here, and must say why it is worth a different tree.
#[test]
fn the_tree_is_the_one_the_serial_build_made() {
    let (tris, spheres) = big_mixed_scene();
    let bvh = build_with(&tris, &spheres, &[], DVec3::new(0.5, 2.0, -3.0));
    assert_eq!(fingerprint(&bvh), 0x7d55_188c_6688_e310, "{} nodes", bvh.nodes.len());
}

/// The build forks (the scene is well over `sah::FORK_MIN` primitives); on one thread, where
/// every fork runs in order, it makes the same tree as on several.
#[test]
fn one_thread_builds_the_tree_many_do() {
    let (tris, spheres) = big_mixed_scene();
    let origin = DVec3::new(0.5, 2.0, -3.0);
    let pool = |n| rayon::ThreadPoolBuilder::new().num_threads(n).build().unwrap();
    let one = pool(1).install(|| build_with(&tris, &spheres, &[], origin));
    let four = pool(4).install(|| build_with(&tris, &spheres, &[], origin));
    assert!(tris.len() + spheres.len() > 4 * sah::FORK_MIN);
    assert_eq!(fingerprint(&one), fingerprint(&four));
}

#[test]
fn outward_rounding_never_rounds_inward() {
    for x in [0.1f64, -0.1, 1e5 + 0.3, -7.77e-9, 3.0] {
        assert!(round_f32(x, true) as f64 <= x && round_f32(x, false) as f64 >= x);
    }
}

/// `collapse` makes the wide tree obvhs's `bvh2_to_cwbvh` makes of the same binary tree (the
/// fields the kernel keeps, and the primitive order), on the mixed scene and on one whose far
/// boxes are clamped, so their areas overflow to infinity.
#[test]
fn collapse_makes_the_tree_obvhs_makes() {
    use obvhs::{aabb::Aabb, bvh2::Bvh2, bvh2::node::Bvh2Node, cwbvh::bvh2_to_cwbvh::bvh2_to_cwbvh};
    let (tris, spheres) = big_mixed_scene();
    let far: Vec<Triangle> = (0..1000).map(|i| tiny_tri_at([2f64.powi(i), 0.0, 0.0])).collect();
    for (tris, spheres) in [(&tris[..], &spheres[..]), (&far[..], &[][..])] {
        let mut items = items(tris, spheres, &[], DVec3::new(0.5, 2.0, -3.0));
        let tree = sah::build(&mut items);
        let ours = collapse(&tree, LEAF_SIZE);
        let limit = 2f32.powi(125);
        let clamp = |b: [f32; 3]| glam::Vec3A::from_array(b.map(|x| x.clamp(-limit, limit)));
        let bvh2 = Bvh2 {
            nodes: tree
                .iter()
                .map(|b| Bvh2Node {
                    aabb: Aabb { min: clamp(b.lo), max: clamp(b.hi) },
                    prim_count: if b.count == 1 { 1 } else { 0 },
                    first_index: b.first,
                    meta1: 0,
                    meta2: 0,
                })
                .collect(),
            primitive_indices: (0..items.len() as u32).collect(),
            ..Bvh2::default()
        };
        let theirs = bvh2_to_cwbvh(&bvh2, LEAF_SIZE, true, false);
        assert_eq!(ours.slots, theirs.primitive_indices);
        assert_eq!(ours.nodes.len(), theirs.nodes.len());
        for (i, (a, b)) in ours.nodes.iter().zip(&theirs.nodes).enumerate() {
            assert_eq!(
                (a.imask, a.child_base, a.prim_base, a.child_meta),
                (b.imask, b.child_base_idx, b.primitive_base_idx, b.child_meta),
                "node {i}"
            );
        }
    }
}
