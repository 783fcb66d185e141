//! A bounding volume hierarchy over the triangles, and over the spheres when a scene has many,
//! built on the host in f64 and flattened for the kernel (`BvhNode` in shaders/pack.wgsl,
//! traversed in shaders/bvh.wgsl). Planes are unbounded and stay in a flat list; so do the
//! spheres of a scene with few of them (`Tuning::bvh_spheres_from`), which the kernel tests
//! from registers or a uniform block faster than it walks a tree.
//!
//! Leaves hold one kind of primitive: triangles, or spheres (`SPHERE_LEAF`), so each leaf is
//! one loop over one buffer. Where a leaf-sized set mixes the two, the builder splits it by kind.
//!
//! Each node is split by the surface area heuristic (MacDonald and Booth 1990; binned as in
//! Wald 2007, pbrt-v4 `BVHAggregate::buildRecursive`): of the planes between `SAH_BINS` bins of
//! the centroids along each axis, the one that minimises `area(left) * count(left) +
//! area(right) * count(right)`, proportional to the expected number of triangle tests below
//! the node for rays that hit it. Leaves hold at most `LEAF_SIZE` triangles. Where the centroids coincide,
//! and below level `SAH_LEVELS` (which bounds the depth), the split is the median along the
//! widest axis instead (docs/lavapipe.md has what this saved).
//!
//! The kernel walks the tree without a stack (a "threaded" BVH, Smits 1998): nodes are stored in
//! depth-first preorder, so a node's first child is the next node, and each node links to the
//! node after its subtree, where the walk goes when the node's box is missed or its leaf is done.
//! That visits nodes in the same order as a stack-based depth-first walk, first child first.
//! lavapipe keeps a per-lane stack in memory and loads and stores it one lane at a time.
//!
//! Bounds are rounded outward when converted to f32 (and the kernel widens its slab test by
//! a few ulps), so a box never excludes a point of a triangle it holds: the watertight triangle
//! test decides every hit, and the hierarchy only skips triangles that cannot be hit.

use bytemuck::{Pod, Zeroable};
use glam::DVec3;

use crate::scene::Triangle;

pub const LEAF_SIZE: usize = 4;
/// A bound on the tree's depth (the builder recurses that deep). SAH splits stop at level
/// `SAH_LEVELS`; median splits below it add at most log2(n / LEAF_SIZE) + 1 levels, which stays
/// under this for any triangle count a storage binding can hold.
pub const MAX_DEPTH: usize = 64;
const SAH_LEVELS: usize = 32;
const SAH_BINS: usize = 16;

/// `BvhNode` in shaders/pack.wgsl, in depth-first preorder. `skip`: the index of the first node
/// after this one's subtree (the node count at the end). `leaf`: 0 for interior nodes (whose
/// first child is the next node); for leaves, primitives `first .. first + count` of the
/// reordered triangle list, or of the sphere list with `SPHERE_LEAF` set, as
/// `kind | count << LEAF_COUNT_SHIFT | first`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct GpuBvhNode {
    pub lo: [f32; 3],
    pub skip: u32,
    pub hi: [f32; 3],
    pub leaf: u32,
}

/// `LEAF_COUNT_SHIFT` in shaders/pack.wgsl: leaves index at most 2^28 primitives of each kind
/// (far beyond any storage binding) and hold at most 7 (`LEAF_SIZE` is 4).
pub const LEAF_COUNT_SHIFT: u32 = 28;
/// `SPHERE_LEAF` in shaders/pack.wgsl: the leaf's primitives are spheres.
pub const SPHERE_LEAF: u32 = 1 << 31;
const LEAF_COUNT_MASK: u32 = 0x7;
const _: () = assert!(LEAF_SIZE <= LEAF_COUNT_MASK as usize);

impl GpuBvhNode {
    /// The leaf's triangle range (empty for interior nodes and sphere leaves).
    pub fn triangles(&self) -> std::ops::Range<u32> {
        if self.leaf & SPHERE_LEAF != 0 { 0..0 } else { self.prims() }
    }

    /// The leaf's sphere range (empty for interior nodes and triangle leaves).
    pub fn spheres(&self) -> std::ops::Range<u32> {
        if self.leaf & SPHERE_LEAF != 0 { self.prims() } else { 0..0 }
    }

    fn prims(&self) -> std::ops::Range<u32> {
        let first = self.leaf & ((1 << LEAF_COUNT_SHIFT) - 1);
        first..first + (self.leaf >> LEAF_COUNT_SHIFT & LEAF_COUNT_MASK)
    }
}

/// The tree as built: interior nodes have `count = 0` and children at `first`, `first + 1`.
#[derive(Clone, Copy, Default)]
struct BuildNode {
    lo: [f32; 3],
    hi: [f32; 3],
    first: u32,
    count: u32,
}

/// The flattened tree and the order in which triangles and spheres must be packed.
pub struct Bvh {
    pub nodes: Vec<GpuBvhNode>,
    /// Indices into the builder's triangles, in leaf order.
    pub order: Vec<usize>,
    /// Indices into the builder's sphere bounds, in leaf order.
    pub sphere_order: Vec<usize>,
    pub depth: usize,
}

/// f64 to f32, rounded toward -inf (`down`) or +inf.
fn round_f32(x: f64, down: bool) -> f32 {
    let f = x as f32;
    match (down, (f as f64).partial_cmp(&x)) {
        (true, Some(std::cmp::Ordering::Greater)) => f.next_down(),
        (false, Some(std::cmp::Ordering::Less)) => f.next_up(),
        _ => f,
    }
}

struct Item {
    lo: DVec3,
    hi: DVec3,
    centroid: DVec3,
    index: usize,
    sphere: bool,
}

/// Builds the hierarchy over `triangles`, with coordinates relative to `origin` (the eye).
pub fn build(triangles: &[Triangle], origin: DVec3) -> Bvh {
    build_with_spheres(triangles, &[], origin)
}

/// Builds one hierarchy over `triangles` (world coordinates, made relative to `origin`) and the
/// spheres whose eye-relative bounds are `spheres` (computed from the f32 values the kernel
/// tests, so that rounding cannot move a sphere out of its box).
pub fn build_with_spheres(triangles: &[Triangle], spheres: &[(DVec3, DVec3)], origin: DVec3) -> Bvh {
    let tris = triangles.iter().enumerate().map(|(index, t)| {
        let v = t.v.map(|p| p - origin);
        let lo = v[0].min(v[1]).min(v[2]);
        let hi = v[0].max(v[1]).max(v[2]);
        Item { lo, hi, centroid: (lo + hi) * 0.5, index, sphere: false }
    });
    let balls = spheres.iter().enumerate().map(|(index, &(lo, hi))| Item {
        lo,
        hi,
        centroid: (lo + hi) * 0.5,
        index,
        sphere: true,
    });
    let mut items: Vec<Item> = tris.chain(balls).collect();
    let mut nodes = vec![BuildNode::default()];
    let mut depth = 0;
    if items.is_empty() {
        // Never walked (the kernel checks the primitive counts); one node keeps the buffer valid.
        let empty = GpuBvhNode { skip: 1, ..GpuBvhNode::zeroed() };
        return Bvh { nodes: vec![empty], order: Vec::new(), sphere_order: Vec::new(), depth };
    }
    let n = items.len();
    split(&mut items, 0, n, 0, 1, &mut nodes, &mut depth);
    // Each primitive's index in its own kind's packed buffer: the triangles and the spheres are
    // each packed in the order the leaves hold them.
    let (mut t, mut s) = (0u32, 0u32);
    let local: Vec<u32> = items
        .iter()
        .map(|it| {
            let k = if it.sphere { &mut s } else { &mut t };
            *k += 1;
            *k - 1
        })
        .collect();
    let mut threaded = Vec::with_capacity(nodes.len());
    thread(&nodes, &items, &local, 0, &mut threaded);
    let order_of = |sphere: bool| items.iter().filter(|i| i.sphere == sphere).map(|i| i.index).collect();
    Bvh { nodes: threaded, order: order_of(false), sphere_order: order_of(true), depth }
}

/// Appends node `i`'s subtree to `out` in preorder, with skip links; `local[k]` is item `k`'s
/// index among the items of its kind.
fn thread(nodes: &[BuildNode], items: &[Item], local: &[u32], i: usize, out: &mut Vec<GpuBvhNode>) {
    let n = nodes[i];
    let at = out.len();
    out.push(GpuBvhNode { lo: n.lo, skip: 0, hi: n.hi, leaf: 0 });
    if n.count == 0 {
        thread(nodes, items, local, n.first as usize, out);
        thread(nodes, items, local, n.first as usize + 1, out);
    } else {
        let kind = if items[n.first as usize].sphere { SPHERE_LEAF } else { 0 };
        out[at].leaf = kind | n.count << LEAF_COUNT_SHIFT | local[n.first as usize];
    }
    out[at].skip = out.len() as u32;
}

fn split(
    items: &mut [Item],
    start: usize,
    end: usize,
    node: usize,
    level: usize,
    nodes: &mut Vec<BuildNode>,
    depth: &mut usize,
) {
    *depth = (*depth).max(level);
    let slice = &mut items[start..end];
    let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
    let (mut clo, mut chi) = (lo, hi);
    for it in slice.iter() {
        lo = lo.min(it.lo);
        hi = hi.max(it.hi);
        clo = clo.min(it.centroid);
        chi = chi.max(it.centroid);
    }
    nodes[node].lo = [round_f32(lo.x, true), round_f32(lo.y, true), round_f32(lo.z, true)];
    nodes[node].hi = [round_f32(hi.x, false), round_f32(hi.y, false), round_f32(hi.z, false)];
    let mixed = slice.iter().any(|it| it.sphere != slice[0].sphere);
    if slice.len() <= LEAF_SIZE && !mixed {
        nodes[node].first = start as u32;
        nodes[node].count = slice.len() as u32;
        return;
    }
    let mid = match sah_split(slice, clo, chi).filter(|_| level < SAH_LEVELS) {
        // A leaf-sized mix of triangles and spheres: one leaf of each.
        _ if slice.len() <= LEAF_SIZE => partition(slice, |it| !it.sphere),
        Some((axis, bin)) => partition(slice, |it| centroid_bin(it, axis, clo, chi) < bin),
        None => {
            let extent = chi - clo;
            let axis = if extent.x >= extent.y && extent.x >= extent.z {
                0
            } else if extent.y >= extent.z {
                1
            } else {
                2
            };
            let mid = slice.len() / 2;
            slice.select_nth_unstable_by(mid, |a, b| a.centroid[axis].total_cmp(&b.centroid[axis]));
            mid
        }
    };
    let left = nodes.len();
    nodes.push(BuildNode::default());
    nodes.push(BuildNode::default());
    nodes[node].first = left as u32;
    nodes[node].count = 0;
    split(items, start, start + mid, left, level + 1, nodes, depth);
    split(items, start + mid, end, left + 1, level + 1, nodes, depth);
}

/// The bin of `it`'s centroid along `axis`, of `SAH_BINS` equal bins spanning [clo, chi].
fn centroid_bin(it: &Item, axis: usize, clo: DVec3, chi: DVec3) -> usize {
    let extent = chi[axis] - clo[axis];
    let b = ((it.centroid[axis] - clo[axis]) / extent * SAH_BINS as f64) as usize;
    b.min(SAH_BINS - 1)
}

/// Half the surface area of a box (the factor of two cancels in every comparison).
fn half_area(lo: DVec3, hi: DVec3) -> f64 {
    let d = (hi - lo).max(DVec3::ZERO);
    d.x * d.y + d.y * d.z + d.z * d.x
}

/// The cheapest binned split `(axis, first bin of the right side)`, or None where every
/// centroid falls in one bin on every axis.
fn sah_split(slice: &[Item], clo: DVec3, chi: DVec3) -> Option<(usize, usize)> {
    let empty = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY), 0usize);
    let mut best: Option<(f64, usize, usize)> = None;
    for axis in 0..3 {
        if chi[axis] <= clo[axis] {
            continue;
        }
        let mut bins = [empty; SAH_BINS];
        for it in slice {
            let b = &mut bins[centroid_bin(it, axis, clo, chi)];
            *b = (b.0.min(it.lo), b.1.max(it.hi), b.2 + 1);
        }
        // Right-to-left sweep: cost of the right side for each split, then left-to-right.
        let mut right = [(0.0, 0usize); SAH_BINS];
        let mut acc = empty;
        for b in (1..SAH_BINS).rev() {
            acc = (acc.0.min(bins[b].0), acc.1.max(bins[b].1), acc.2 + bins[b].2);
            right[b] = (half_area(acc.0, acc.1) * acc.2 as f64, acc.2);
        }
        let mut acc = empty;
        for b in 1..SAH_BINS {
            let l = bins[b - 1];
            acc = (acc.0.min(l.0), acc.1.max(l.1), acc.2 + l.2);
            // Both sides must hold a triangle.
            if acc.2 == 0 || right[b].1 == 0 {
                continue;
            }
            let cost = half_area(acc.0, acc.1) * acc.2 as f64 + right[b].0;
            if best.is_none_or(|(c, _, _)| cost < c) {
                best = Some((cost, axis, b));
            }
        }
    }
    best.map(|(_, axis, bin)| (axis, bin))
}

/// Moves the items for which `left` holds to the front; returns how many there are.
fn partition(slice: &mut [Item], left: impl Fn(&Item) -> bool) -> usize {
    let mut mid = 0;
    for i in 0..slice.len() {
        if left(&slice[i]) {
            slice.swap(i, mid);
            mid += 1;
        }
    }
    mid
}

#[cfg(test)]
mod tests {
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
        check_tree(&tris, DVec3::new(1e5, -3.0, 7.0));
    }

    /// Builds the tree and walks every node as the kernel would if every box were hit
    /// (interior: next node; leaf: its skip link), keeping the path of open ancestors: a node is
    /// inside every ancestor whose skip link lies beyond it. Checks each leaf's triangles lie
    /// inside every box on the way down, that every triangle is in exactly one leaf, that the
    /// walk ends exactly at the node count, and the depth bound.
    fn check_tree(tris: &[Triangle], origin: DVec3) -> Bvh {
        check_mixed_tree(tris, &[], origin)
    }

    /// `check_tree` over triangles and sphere boxes: each sphere's box must lie inside its
    /// ancestors' too, and every sphere be in exactly one sphere leaf.
    fn check_mixed_tree(tris: &[Triangle], spheres: &[(DVec3, DVec3)], origin: DVec3) -> Bvh {
        let bvh = build_with_spheres(tris, spheres, origin);
        assert!(bvh.depth <= MAX_DEPTH, "depth {}", bvh.depth);
        assert_eq!((bvh.order.len(), bvh.sphere_order.len()), (tris.len(), spheres.len()));
        let inside = |path: &[usize], p: DVec3| {
            path.iter().all(|&a| {
                let (lo, hi) = (bvh.nodes[a].lo, bvh.nodes[a].hi);
                (0..3).all(|k| lo[k] as f64 <= p[k] && p[k] <= hi[k] as f64)
            })
        };
        let mut seen = vec![0; tris.len()];
        let mut seen_spheres = vec![0; spheres.len()];
        let mut path: Vec<usize> = Vec::new();
        let mut n = 0usize;
        while n < bvh.nodes.len() {
            while path.last().is_some_and(|&a| bvh.nodes[a].skip as usize <= n) {
                path.pop();
            }
            path.push(n);
            let node = bvh.nodes[n];
            assert!(node.skip as usize > n && node.skip as usize <= bvh.nodes.len());
            if node.leaf != 0 {
                assert!(node.triangles().is_empty() != node.spheres().is_empty(), "a leaf holds one kind");
                for slot in node.triangles() {
                    let i = bvh.order[slot as usize];
                    seen[i] += 1;
                    assert!(tris[i].v.iter().all(|&v| inside(&path, v - origin)), "vertex outside node");
                }
                for slot in node.spheres() {
                    let i = bvh.sphere_order[slot as usize];
                    seen_spheres[i] += 1;
                    let (lo, hi) = spheres[i];
                    assert!(inside(&path, lo) && inside(&path, hi), "sphere {i} outside its ancestors");
                }
                n = node.skip as usize;
            } else {
                n += 1;
            }
        }
        assert_eq!(n, bvh.nodes.len());
        assert!(seen.iter().all(|&c| c == 1));
        assert!(seen_spheres.iter().all(|&c| c == 1));
        bvh
    }

    /// Spheres among the triangles, some of them sharing a leaf-sized region with triangles:
    /// every leaf still holds one kind, and every primitive is in one leaf inside its ancestors.
    #[test]
    fn spheres_and_triangles_share_one_tree_in_separate_leaves() {
        let tris: Vec<Triangle> = (0..50).map(|i| tiny_tri_at([i as f64, 0.0, 0.0])).collect();
        let spheres: Vec<(DVec3, DVec3)> = (0..70)
            .map(|i| {
                let c = DVec3::new(i as f64 * 0.7, 0.005, 0.0);
                (c - 0.1, c + 0.1)
            })
            .collect();
        let bvh = check_mixed_tree(&tris, &spheres, DVec3::ZERO);
        assert!(bvh.nodes.iter().any(|n| !n.spheres().is_empty()));
    }

    fn tiny_tri_at(p: [f64; 3]) -> Triangle {
        tri(p, [p[0] + 0.01, p[1], p[2]], [p[0], p[1] + 0.01, p[2]])
    }

    /// A dense cluster and three outliers far along x: the median split would cut the cluster in
    /// two and give both halves the outliers' huge box; the area heuristic splits off the
    /// outliers instead.
    #[test]
    fn area_heuristic_splits_off_outliers() {
        let mut tris: Vec<Triangle> = (0..100).map(|i| tiny_tri_at([i as f64 * 0.02, 0.0, 0.0])).collect();
        tris.extend((0..3).map(|i| tiny_tri_at([1000.0 + i as f64, 0.0, 0.0])));
        let bvh = check_tree(&tris, DVec3::ZERO);
        // The root's second child starts where the first child's subtree ends.
        let second = bvh.nodes[1].skip as usize;
        let count =
            |from: usize, to: usize| -> u32 { bvh.nodes[from..to].iter().map(|n| n.triangles().len() as u32).sum() };
        assert_eq!((count(1, second), count(second, bvh.nodes.len())), (100, 3));
    }

    /// Centroids at powers of two make the area heuristic peel off a few triangles per level
    /// (depth 205 here without the median fallback below `SAH_LEVELS`). The f32 bounds of the
    /// far ones overflow to infinity, which still contains them.
    #[test]
    fn depth_stays_bounded_for_geometric_spacing() {
        let tris: Vec<Triangle> = (0..1000).map(|i| tiny_tri_at([2f64.powi(i), 0.0, 0.0])).collect();
        check_tree(&tris, DVec3::ZERO);
    }

    #[test]
    fn outward_rounding_never_rounds_inward() {
        for x in [0.1f64, -0.1, 1e5 + 0.3, -7.77e-9, 3.0] {
            assert!(round_f32(x, true) as f64 <= x && round_f32(x, false) as f64 >= x);
        }
    }
}
