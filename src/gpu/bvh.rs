//! A bounding volume hierarchy over the triangles, and over the spheres when a scene has many,
//! built on the host and flattened for the kernel (`BvhNode` in shaders/pack.wgsl, walked in
//! shaders/bvh.wgsl). Planes are unbounded and stay in a flat list; so do the spheres of a scene
//! with few of them (`Tuning::bvh_spheres_from`), which the kernel tests from registers or a
//! uniform block faster than it walks a tree.
//!
//! It is built in two steps:
//! - **A binary tree** (`sah`), split by the surface area heuristic (MacDonald and Booth 1990; binned as
//!   in Wald 2007, pbrt-v4 `BVHAggregate::buildRecursive`) down to one primitive per leaf: of the
//!   planes between `SAH_BINS` bins of the centroids along each axis, the one that minimises
//!   `area(left) * count(left) + area(right) * count(right)`, proportional to the expected number
//!   of primitive tests below the node for rays that hit it. Where the centroids coincide, and
//!   below level `SAH_LEVELS` (which bounds the depth), the split is the median along the widest
//!   axis instead.
//! - **An 8-wide compressed tree** (CWBVH: Ylitie, Karras and Laine 2017), which `obvhs`
//!   collapses the binary one into by the paper's cost model. A node holds its up to eight
//!   children's boxes as 8-bit offsets on a grid anchored at its own lower corner, one power of
//!   two per axis: 80 bytes, five of the 16-byte words lavapipe loads lane by lane, for eight box
//!   tests. A leaf child holds up to `LEAF_SIZE` consecutive primitive slots. The children sit in
//!   slots chosen so that the ray's octant gives a near-to-far order for free (the hit mask's
//!   bit order, see `traversal order` in shaders/bvh.wgsl). docs/lavapipe.md has what this saved
//!   over the threaded binary tree it replaced.
//!
//! **Boxes are conservative in f32.** obvhs's own quantisation works in rounded f32 and can
//! pull a box in by an ulp, so this module recomputes every child box (`quantise`). A bound
//! decodes in the kernel as `origin + scale * q` with `scale` a power of two and `q` a byte: the
//! product is exact, so the sum rounds once, and identically on host and GPU (with or without a
//! fused multiply-add). The host picks each `q` by evaluating that very expression, so a decoded
//! box contains the f32 bounds of everything below it: for triangles, the f32 vertices the
//! kernel tests (the f64 bounds rounded outward contain them); for spheres, the f64 bounds of
//! the f32 centre and radius, rounded outward. The kernel then runs its widened slab test on the
//! decoded box (`box_hit4`), so the watertight triangle test decides every hit and the hierarchy
//! only skips primitives that cannot be hit.
//!
//! **Slots and kinds.** The kernel reads a leaf's primitives by slot. Triangles (and spheres)
//! are packed in slot order, so in a tree of one kind a slot is the buffer index. A tree that
//! holds spheres too carries `refs`, one word per slot: the index in its kind's buffer, with
//! `SPHERE_REF` set for spheres.

mod sah;

use bytemuck::{Pod, Zeroable};
use glam::{DVec3, Vec3A};
use obvhs::{
    aabb::Aabb,
    bvh2::{Bvh2, node::Bvh2Node},
    cwbvh::bvh2_to_cwbvh::bvh2_to_cwbvh,
};

use crate::scene::Triangle;
use sah::{BuildNode, Item, round_f32, split};

/// Primitives per leaf child: the most a child's 8-bit metadata can count (three bits, unary).
pub const LEAF_SIZE: u32 = 3;
/// A bound on the binary tree's depth, and so on the wide tree's (each wide level takes at least
/// one binary level), which is the kernel's stack of node groups (`BVH_STACK` in
/// shaders/bvh.wgsl). SAH splits stop at level `SAH_LEVELS`; median splits below it add at most
/// log2(n) + 1 levels, which stays under this for any primitive count a storage binding holds.
pub const MAX_DEPTH: usize = 64;

/// `BvhNode` in shaders/pack.wgsl: one node of the 8-wide tree, `obvhs::cwbvh::node::CwBvhNode`
/// with the exponents and the inner-child mask in one word. Child `c`'s box is
/// `origin + scale * q` per axis for its bytes `q = lo_x[c] ..= hi_x[c]` (and y, z), `scale` the
/// power of two whose f32 exponent byte is `exp_imask`'s byte for that axis.
///
/// `child_meta[c]`: 0 for an empty slot; for an inner child `0b001` in the top three bits and
/// `24 + c` below (its node is `child_base` plus the inner children in lower slots, the
/// `imask` bits below `c`); for a leaf child, its primitive count in unary in the top three bits
/// and its first slot's offset from `prim_base` below.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, PartialEq)]
pub struct GpuBvhNode {
    /// The corner of the node's quantisation grid.
    pub origin: [f32; 3],
    /// Exponent bytes of the x, y and z scales, then `imask`: which slots hold inner children.
    pub exp_imask: u32,
    /// The node of its first inner child.
    pub child_base: u32,
    /// The slot of its first leaf child's first primitive.
    pub prim_base: u32,
    /// Each child slot's kind and place (above).
    pub child_meta: [u8; 8],
    /// Each child's box in grid steps from `origin`: low x,
    pub lo_x: [u8; 8],
    /// high x,
    pub hi_x: [u8; 8],
    /// low y,
    pub lo_y: [u8; 8],
    /// high y,
    pub hi_y: [u8; 8],
    /// low z
    pub lo_z: [u8; 8],
    /// and high z.
    pub hi_z: [u8; 8],
}

/// A `refs` word naming a sphere. GPU twin: `SPHERE_REF` in shaders/bvh.wgsl.
pub const SPHERE_REF: u32 = 1 << 31;

/// What a child slot of a node holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Child {
    Empty,
    /// An inner node, by index.
    Node(u32),
    /// Primitive slots `first .. first + count`.
    Leaf {
        first: u32,
        count: u32,
    },
}

impl GpuBvhNode {
    /// Slots holding inner children.
    pub fn imask(&self) -> u8 {
        (self.exp_imask >> 24) as u8
    }

    /// The grid step along `axis`.
    pub fn scale(&self, axis: usize) -> f32 {
        f32::from_bits((self.exp_imask >> (8 * axis) & 0xff) << 23)
    }

    pub(crate) fn child(&self, c: usize) -> Child {
        let meta = self.child_meta[c] as u32;
        if meta == 0 {
            Child::Empty
        } else if self.imask() & (1 << c) != 0 {
            Child::Node(self.child_base + (self.imask() as u32 & ((1 << c) - 1)).count_ones())
        } else {
            Child::Leaf { first: self.prim_base + (meta & 0x1f), count: (meta >> 5).count_ones() }
        }
    }

    /// Child `c`'s box as the kernel decodes it.
    pub fn child_box(&self, c: usize) -> ([f32; 3], [f32; 3]) {
        let q = [(self.lo_x[c], self.hi_x[c]), (self.lo_y[c], self.hi_y[c]), (self.lo_z[c], self.hi_z[c])];
        let lo = std::array::from_fn(|a| decode(self.origin[a], self.scale(a), q[a].0));
        let hi = std::array::from_fn(|a| decode(self.origin[a], self.scale(a), q[a].1));
        (lo, hi)
    }
}

/// A grid bound, as shaders/bvh.wgsl computes it: the product is exact (a byte times a power of
/// two), so only the sum rounds.
fn decode(origin: f32, scale: f32, q: u8) -> f32 {
    origin + scale * q as f32
}

/// 2^k as an f32, for k in -126..=127.
fn pow2(k: i32) -> f32 {
    f32::from_bits(((k + 127) as u32) << 23)
}

/// The smallest power-of-two exponent whose 255 steps from `lo` reach `hi` in f32.
fn grid_exponent(lo: f32, hi: f32) -> i32 {
    let step = (hi as f64 - lo as f64) / 255.0;
    let mut k = if step > 0.0 { (step.log2().ceil() as i32 - 1).clamp(-126, 127) } else { -126 };
    while k < 127 && decode(lo, pow2(k), 255) < hi {
        k += 1;
    }
    k
}

/// The flattened tree and the order in which triangles and spheres must be packed.
pub struct Bvh {
    /// Node 0 is the root.
    pub nodes: Vec<GpuBvhNode>,
    /// Indices into the builder's triangles, in slot order.
    pub order: Vec<usize>,
    /// Indices into the builder's sphere bounds, in slot order.
    pub sphere_order: Vec<usize>,
    /// With spheres in the tree: per slot, the primitive's index in `order` or (with
    /// `SPHERE_REF`) in `sphere_order`. Empty otherwise.
    pub refs: Vec<u32>,
    /// Levels of the wide tree, the root counting 1 (0 when it is empty).
    pub depth: usize,
}

/// An f32 box.
#[derive(Clone, Copy)]
struct Bounds {
    lo: [f32; 3],
    hi: [f32; 3],
}

impl Bounds {
    const EMPTY: Bounds = Bounds { lo: [f32::INFINITY; 3], hi: [f32::NEG_INFINITY; 3] };

    fn union(self, o: Bounds) -> Bounds {
        Bounds {
            lo: std::array::from_fn(|a| self.lo[a].min(o.lo[a])),
            hi: std::array::from_fn(|a| self.hi[a].max(o.hi[a])),
        }
    }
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
    if items.is_empty() {
        // Never walked (the kernel checks the primitive counts); one node keeps the buffer valid.
        let empty = GpuBvhNode::zeroed();
        return Bvh { nodes: vec![empty], order: Vec::new(), sphere_order: Vec::new(), refs: Vec::new(), depth: 0 };
    }
    let n = items.len();
    let mut nodes = vec![BuildNode::default()];
    split(&mut items, 0, n, 0, 1, &mut nodes);

    // The collapse only reads the boxes for its cost model and the child order; they are
    // clamped to where f32 arithmetic on them stays finite (a box beyond is still quantised
    // from its own bounds below).
    let limit = 2f32.powi(125);
    let clamp = |b: [f32; 3]| Vec3A::from_array(b.map(|x| x.clamp(-limit, limit)));
    let bvh2 = Bvh2 {
        nodes: nodes
            .iter()
            .map(|b| Bvh2Node {
                aabb: Aabb { min: clamp(b.lo), max: clamp(b.hi) },
                prim_count: b.count,
                first_index: b.first,
                meta1: 0,
                meta2: 0,
            })
            .collect(),
        primitive_indices: (0..n as u32).collect(),
        ..Bvh2::default()
    };
    let wide = bvh2_to_cwbvh(&bvh2, LEAF_SIZE, true, false);
    // Item (position in `items`) of each primitive slot.
    let slots: Vec<usize> = wide.primitive_indices.iter().map(|&i| i as usize).collect();
    let bounds: Vec<Bounds> = items
        .iter()
        .map(|it| Bounds {
            lo: it.lo.to_array().map(|x| round_f32(x, true).max(f32::MIN)),
            hi: it.hi.to_array().map(|x| round_f32(x, false).min(f32::MAX)),
        })
        .collect();
    let mut out: Vec<GpuBvhNode> = wide
        .nodes
        .iter()
        .map(|w| GpuBvhNode {
            origin: [0.0; 3],
            exp_imask: (w.imask as u32) << 24,
            child_base: w.child_base_idx,
            prim_base: w.primitive_base_idx,
            child_meta: w.child_meta,
            ..GpuBvhNode::zeroed()
        })
        .collect();
    let (_, depth) = quantise(&mut out, 0, &slots, &bounds);

    let of_kind = |sphere: bool| -> Vec<usize> {
        slots.iter().filter(|&&i| items[i].sphere == sphere).map(|&i| items[i].index).collect()
    };
    let (order, sphere_order) = (of_kind(false), of_kind(true));
    let refs = if sphere_order.is_empty() {
        Vec::new()
    } else {
        let (mut t, mut s) = (0u32, 0u32);
        slots
            .iter()
            .map(|&i| {
                let (k, tag) = if items[i].sphere { (&mut s, SPHERE_REF) } else { (&mut t, 0) };
                *k += 1;
                (*k - 1) | tag
            })
            .collect()
    };
    Bvh { nodes: out, order, sphere_order, refs, depth }
}

/// Sets node `i`'s grid and child boxes from the f32 bounds of the primitives below each child
/// (`bounds` by item, `slots` the item of each slot); returns the node's bounds and the levels of
/// its subtree.
fn quantise(nodes: &mut [GpuBvhNode], i: usize, slots: &[usize], bounds: &[Bounds]) -> (Bounds, usize) {
    let mut node = nodes[i];
    let mut children = [None; 8];
    let mut below = 0;
    for (c, child) in children.iter_mut().enumerate() {
        *child = match node.child(c) {
            Child::Empty => None,
            Child::Node(j) => {
                let (b, d) = quantise(nodes, j as usize, slots, bounds);
                below = below.max(d);
                Some(b)
            }
            Child::Leaf { first, count } => {
                Some((first..first + count).fold(Bounds::EMPTY, |b, s| b.union(bounds[slots[s as usize]])))
            }
        };
    }
    let all = children.iter().flatten().fold(Bounds::EMPTY, |a, &b| a.union(b));
    node.origin = all.lo;
    let mut exp_imask = node.exp_imask & 0xff00_0000;
    for axis in 0..3 {
        let k = grid_exponent(all.lo[axis], all.hi[axis]);
        exp_imask |= ((k + 127) as u32) << (8 * axis);
        let (o, s) = (all.lo[axis], pow2(k));
        let steps = |x: f32| (x as f64 - o as f64) / s as f64;
        let (lo, hi) = match axis {
            0 => (&mut node.lo_x, &mut node.hi_x),
            1 => (&mut node.lo_y, &mut node.hi_y),
            _ => (&mut node.lo_z, &mut node.hi_z),
        };
        for (c, b) in children.iter().enumerate() {
            let Some(b) = b else {
                (lo[c], hi[c]) = (0, 0);
                continue;
            };
            let (clo, chi) = (b.lo[axis], b.hi[axis]);
            let mut qlo = steps(clo).floor().clamp(0.0, 255.0) as u8;
            while qlo > 0 && decode(o, s, qlo) > clo {
                qlo -= 1;
            }
            let mut qhi = (steps(chi).ceil().clamp(0.0, 255.0) as u8).max(qlo);
            // Ends by 255, which `grid_exponent` made reach the node's upper bound.
            while decode(o, s, qhi) < chi {
                qhi += 1;
            }
            (lo[c], hi[c]) = (qlo, qhi);
        }
    }
    node.exp_imask = exp_imask;
    nodes[i] = node;
    (all, below + 1)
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
        let bvh = check_tree(&tris, DVec3::new(1e5, -3.0, 7.0));
        assert!(bvh.nodes.len() > 1 && bvh.refs.is_empty());
    }

    fn check_tree(tris: &[Triangle], origin: DVec3) -> Bvh {
        check_mixed_tree(tris, &[], origin)
    }

    /// Builds the tree and walks every child of every node, keeping the decoded boxes of the
    /// path down: each primitive's f32 bounds (the kernel's vertices for triangles) must lie
    /// inside every one of them, every primitive be in exactly one leaf, every node be reached
    /// exactly once, leaves hold at most `LEAF_SIZE`, and the depth stay within `MAX_DEPTH`.
    fn check_mixed_tree(tris: &[Triangle], spheres: &[(DVec3, DVec3)], origin: DVec3) -> Bvh {
        let bvh = build_with_spheres(tris, spheres, origin);
        assert!(bvh.depth <= MAX_DEPTH, "depth {}", bvh.depth);
        assert_eq!((bvh.order.len(), bvh.sphere_order.len()), (tris.len(), spheres.len()));
        let slots = tris.len() + spheres.len();
        assert_eq!(bvh.refs.len(), if spheres.is_empty() { 0 } else { slots });
        // The primitive in slot `s`: (sphere, index into the caller's list).
        let prim = |s: usize| -> (bool, usize) {
            match bvh.refs.get(s) {
                Some(&r) if r & SPHERE_REF != 0 => (true, bvh.sphere_order[(r & !SPHERE_REF) as usize]),
                Some(&r) => (false, bvh.order[r as usize]),
                None => (false, bvh.order[s]),
            }
        };
        let points = |(sphere, i): (bool, usize)| -> Vec<[f32; 3]> {
            if sphere {
                let (lo, hi) = spheres[i];
                vec![lo.to_array().map(|x| x as f32), hi.to_array().map(|x| x as f32)]
            } else {
                tris[i].v.iter().map(|&v| (v - origin).to_array().map(|x| x as f32)).collect()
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
        let bvh = check_mixed_tree(&tris, &spheres, DVec3::ZERO);
        assert_eq!(bvh.refs.iter().filter(|&&r| r & SPHERE_REF != 0).count(), 70);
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
        for (lo, hi) in [(0.0f32, 1.0f32), (-3.1, 7.3), (1e-30, 2e-30), (5.0, 5.0), (-1e30, 1e30), (f32::MIN, f32::MAX)]
        {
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
        let bvh = build_with_spheres(&tris, &spheres, DVec3::new(0.5, 2.0, -3.0));
        assert_eq!(fingerprint(&bvh), 0x7d55_188c_6688_e310, "{} nodes", bvh.nodes.len());
    }

    #[test]
    fn outward_rounding_never_rounds_inward() {
        for x in [0.1f64, -0.1, 1e5 + 0.3, -7.77e-9, 3.0] {
            assert!(round_f32(x, true) as f64 <= x && round_f32(x, false) as f64 >= x);
        }
    }
}
