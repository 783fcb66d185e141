//! A bounding volume hierarchy over the triangles, built on the host in f64 and flattened for
//! the kernel (`BvhNode` in shaders/types.wgsl, traversed in shaders/trace.wgsl). Spheres and
//! planes stay in flat lists: book scenes have a handful of them, but tessellated cylinders and
//! Sierpinski gaskets have hundreds to thousands of triangles.
//!
//! Median split of the centroids along the widest axis, leaves of at most `LEAF_SIZE`
//! triangles: simple, O(n log n), and its depth is bounded by log2(n / LEAF_SIZE) + 1.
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
/// A bound on the tree's depth (the builder recurses that deep; the median split stays far below).
pub const MAX_DEPTH: usize = 48;

/// `BvhNode` in shaders/types.wgsl, in depth-first preorder. `skip`: the index of the first node
/// after this one's subtree (the node count at the end). `leaf`: 0 for interior nodes (whose
/// first child is the next node); for leaves, triangles `first .. first + count` of the reordered
/// triangle list as `count << LEAF_COUNT_SHIFT | first`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct GpuBvhNode {
    pub lo: [f32; 3],
    pub skip: u32,
    pub hi: [f32; 3],
    pub leaf: u32,
}

/// `LEAF_COUNT_SHIFT` in shaders/types.wgsl: leaves index at most 2^28 triangles (far beyond any
/// storage binding) and hold at most 15 (`LEAF_SIZE` is 4).
pub const LEAF_COUNT_SHIFT: u32 = 28;
const _: () = assert!(LEAF_SIZE < 1 << (32 - LEAF_COUNT_SHIFT));

impl GpuBvhNode {
    /// The leaf's triangle range (empty for interior nodes).
    pub fn triangles(&self) -> std::ops::Range<u32> {
        let first = self.leaf & ((1 << LEAF_COUNT_SHIFT) - 1);
        first..first + (self.leaf >> LEAF_COUNT_SHIFT)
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

/// The flattened tree and the order in which triangles must be packed.
pub struct Bvh {
    pub nodes: Vec<GpuBvhNode>,
    pub order: Vec<usize>,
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
}

/// Builds the hierarchy over `triangles`, with coordinates relative to `origin` (the eye).
pub fn build(triangles: &[Triangle], origin: DVec3) -> Bvh {
    let mut items: Vec<Item> = triangles
        .iter()
        .enumerate()
        .map(|(index, t)| {
            let v = t.v.map(|p| p - origin);
            let lo = v[0].min(v[1]).min(v[2]);
            let hi = v[0].max(v[1]).max(v[2]);
            Item { lo, hi, centroid: (lo + hi) * 0.5, index }
        })
        .collect();
    let mut nodes = vec![BuildNode::default()];
    let mut depth = 0;
    if items.is_empty() {
        // Never walked (the kernel checks the triangle count); one node keeps the buffer valid.
        let empty = GpuBvhNode { skip: 1, ..GpuBvhNode::zeroed() };
        return Bvh { nodes: vec![empty], order: Vec::new(), depth };
    }
    let n = items.len();
    split(&mut items, 0, n, 0, 1, &mut nodes, &mut depth);
    let mut threaded = Vec::with_capacity(nodes.len());
    thread(&nodes, 0, &mut threaded);
    Bvh { nodes: threaded, order: items.iter().map(|i| i.index).collect(), depth }
}

/// Appends node `i`'s subtree to `out` in preorder, with skip links.
fn thread(nodes: &[BuildNode], i: usize, out: &mut Vec<GpuBvhNode>) {
    let n = nodes[i];
    let at = out.len();
    out.push(GpuBvhNode { lo: n.lo, skip: 0, hi: n.hi, leaf: 0 });
    if n.count == 0 {
        thread(nodes, n.first as usize, out);
        thread(nodes, n.first as usize + 1, out);
    } else {
        out[at].leaf = n.count << LEAF_COUNT_SHIFT | n.first;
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
    if slice.len() <= LEAF_SIZE {
        nodes[node].first = start as u32;
        nodes[node].count = slice.len() as u32;
        return;
    }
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
    let left = nodes.len();
    nodes.push(BuildNode::default());
    nodes.push(BuildNode::default());
    nodes[node].first = left as u32;
    nodes[node].count = 0;
    split(items, start, start + mid, left, level + 1, nodes, depth);
    split(items, start + mid, end, left + 1, level + 1, nodes, depth);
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
        let origin = DVec3::new(1e5, -3.0, 7.0);
        let bvh = build(&tris, origin);
        assert!(bvh.depth <= MAX_DEPTH);
        let mut seen = vec![0; tris.len()];
        // Walk every node as the kernel would if every box were hit (interior: next node; leaf:
        // its skip link), keeping the path of open ancestors: a node is inside every ancestor
        // whose skip link lies beyond it. Check each leaf's triangles lie inside every box on
        // the way down, and that the walk ends exactly at the node count.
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
                for slot in node.triangles() {
                    let t = &tris[bvh.order[slot as usize]];
                    seen[bvh.order[slot as usize]] += 1;
                    for &a in &path {
                        let (lo, hi) = (bvh.nodes[a].lo, bvh.nodes[a].hi);
                        for v in t.v {
                            let v = v - origin;
                            for k in 0..3 {
                                assert!(lo[k] as f64 <= v[k] && v[k] <= hi[k] as f64, "vertex outside node {a}");
                            }
                        }
                    }
                }
                n = node.skip as usize;
            } else {
                n += 1;
            }
        }
        assert_eq!(n, bvh.nodes.len());
        assert!(seen.iter().all(|&c| c == 1));
    }

    #[test]
    fn outward_rounding_never_rounds_inward() {
        for x in [0.1f64, -0.1, 1e5 + 0.3, -7.77e-9, 3.0] {
            assert!(round_f32(x, true) as f64 <= x && round_f32(x, false) as f64 >= x);
        }
    }
}
