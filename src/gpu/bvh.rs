//! A bounding volume hierarchy over the triangles, and over the spheres and the quadrics (exact
//! cylinders and disks) when a scene has many, built on the host and flattened for the kernel
//! (`BvhNode` in shaders/pack.wgsl, walked in shaders/bvh.wgsl). Planes are unbounded and stay in
//! a flat list; so do the spheres and quadrics of a scene with few of them
//! (`Tuning::bvh_spheres_from`), which the kernel tests from registers or a uniform block faster
//! than it walks a tree.
//!
//! It is built in two steps:
//! - **A binary tree** (`sah`), split by the surface area heuristic (MacDonald and Booth 1990; binned as
//!   in Wald 2007, pbrt-v4 `BVHAggregate::buildRecursive`) down to one primitive per leaf: of the
//!   planes between `SAH_BINS` bins of the centroids along each axis, the one that minimises
//!   `area(left) * count(left) + area(right) * count(right)`, proportional to the expected number
//!   of primitive tests below the node for rays that hit it. Where the centroids coincide, and
//!   below level `SAH_LEVELS` (which bounds the depth), the split is the median along the widest
//!   axis instead.
//! - **An 8-wide compressed tree** (CWBVH: Ylitie, Karras and Laine 2017), which `collapse`
//!   makes of the binary one by the paper's cost model, as the `obvhs` crate does. A node holds its up to eight
//!   children's boxes as 8-bit offsets on a grid anchored at its own lower corner, one power of
//!   two per axis: 80 bytes, five of the 16-byte words lavapipe loads lane by lane, for eight box
//!   tests. A leaf child holds up to `LEAF_SIZE` consecutive primitive slots. The children sit in
//!   slots chosen so that the ray's octant gives a near-to-far order for free (the hit mask's
//!   bit order, see `traversal order` in shaders/bvh.wgsl). docs/lavapipe.md has what this saved
//!   over the threaded binary tree it replaced.
//!
//! **Boxes are conservative in f32.** obvhs's quantisation works in rounded f32 and can pull a
//! box in by an ulp, so this module computes every child box itself (`quantise`). A bound
//! decodes in the kernel as `origin + scale * q` with `scale` a power of two and `q` a byte: the
//! product is exact, so the sum rounds once, and identically on host and GPU (with or without a
//! fused multiply-add). The host picks each `q` by evaluating that very expression, so a decoded
//! box contains the f32 bounds of everything below it: for triangles, the f32 vertices the
//! kernel tests (the f64 bounds rounded outward contain them); for spheres, the f64 bounds of
//! the f32 centre and radius, rounded outward. The kernel then runs its widened slab test on the
//! decoded box (`box_hit4`), so the watertight triangle test decides every hit and the hierarchy
//! only skips primitives that cannot be hit.
//!
//! **Slots and kinds.** The kernel reads a leaf's primitives by slot. Triangles (and spheres
//! and quadrics) are packed in slot order, so in a tree of one kind a slot is the buffer index. A
//! tree that holds spheres or quadrics too carries `refs`, one word per slot: the index in its
//! kind's buffer, with `SPHERE_REF` set for spheres and `QUADRIC_REF` for quadrics.
//!
//! **In parallel, and the same tree.** Each step forks (rayon) where there is enough work:
//! the binary tree's subtrees, the collapse's, the quantisation of each node. What each fork
//! writes and where follows from the input alone, so the tree never depends on the threads
//! (`tests::one_thread_builds_the_tree_many_do`); `tests::the_tree_is_the_one_the_serial_build_made`
//! pins it to the tree of the serial build this replaced.

mod collapse;
mod sah;

use bytemuck::{Pod, Zeroable};
use glam::DVec3;
use rayon::prelude::*;

use crate::scene::Triangle;
use collapse::{NO_CHILD, Wide, collapse};
use sah::{BuildNode, Item, Kind};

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
/// A `refs` word naming a quadric (an exact cylinder or disk). GPU twin: `QUADRIC_REF`.
pub const QUADRIC_REF: u32 = 1 << 30;

/// What a child slot of a node holds (for the tests' walks of the tree).
#[cfg(test)]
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

    #[cfg(test)]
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
    /// Indices into the builder's quadric bounds, in slot order.
    pub quadric_order: Vec<usize>,
    /// With spheres or quadrics in the tree: per slot, the primitive's index in `order`, or
    /// (with `SPHERE_REF`) in `sphere_order`, or (with `QUADRIC_REF`) in `quadric_order`.
    /// Empty otherwise.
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
    build_with(triangles, &[], &[], origin)
}

/// Builds one hierarchy over `triangles` (world coordinates, made relative to `origin`), the
/// spheres whose eye-relative bounds are `spheres` and the quadrics whose eye-relative bounds are
/// `quadrics` (each computed from the f32 values the kernel tests, so that rounding cannot move
/// a primitive out of its box).
pub fn build_with(
    triangles: &[Triangle],
    spheres: &[(DVec3, DVec3)],
    quadrics: &[(DVec3, DVec3)],
    origin: DVec3,
) -> Bvh {
    let mut items = items(triangles, spheres, quadrics, origin);
    if items.is_empty() {
        // Never walked (the kernel checks the primitive counts); one node keeps the buffer valid.
        let empty = GpuBvhNode::zeroed();
        return Bvh {
            nodes: vec![empty],
            order: Vec::new(),
            sphere_order: Vec::new(),
            quadric_order: Vec::new(),
            refs: Vec::new(),
            depth: 0,
        };
    }
    let nodes = sah::build(&mut items);

    let wide = collapse(&nodes, LEAF_SIZE);
    let out: Vec<GpuBvhNode> = wide.nodes.par_iter().map(|w| quantise(w, &nodes)).collect();
    let slots: Vec<usize> = wide.slots.iter().map(|&i| i as usize).collect();
    let depth = wide.depth;

    let of_kind = |kind: Kind| -> Vec<usize> {
        slots.iter().filter(|&&i| items[i].kind == kind).map(|&i| items[i].index as usize).collect()
    };
    let (order, sphere_order, quadric_order) = (of_kind(Kind::Triangle), of_kind(Kind::Sphere), of_kind(Kind::Quadric));
    let refs = if sphere_order.is_empty() && quadric_order.is_empty() {
        Vec::new()
    } else {
        // Each kind's slots are numbered in slot order, which is the order its list is packed in.
        let mut next = [0u32; 3];
        slots
            .iter()
            .map(|&i| {
                let (k, tag) = match items[i].kind {
                    Kind::Triangle => (0, 0),
                    Kind::Sphere => (1, SPHERE_REF),
                    Kind::Quadric => (2, QUADRIC_REF),
                };
                next[k] += 1;
                (next[k] - 1) | tag
            })
            .collect()
    };
    Bvh { nodes: out, order, sphere_order, quadric_order, refs, depth }
}

/// The build's view of the triangles (made relative to `origin`) and the sphere and quadric
/// bounds.
fn items(triangles: &[Triangle], spheres: &[(DVec3, DVec3)], quadrics: &[(DVec3, DVec3)], origin: DVec3) -> Vec<Item> {
    let tris = triangles.par_iter().enumerate().map(|(index, t)| {
        let v = t.v.map(|p| p - origin);
        let lo = v[0].min(v[1]).min(v[2]);
        let hi = v[0].max(v[1]).max(v[2]);
        Item { lo, hi, index: index as u32, kind: Kind::Triangle }
    });
    let boxes = |list: &[(DVec3, DVec3)], kind| -> Vec<Item> {
        list.iter().enumerate().map(|(index, &(lo, hi))| Item { lo, hi, index: index as u32, kind }).collect()
    };
    let mut items: Vec<Item> = tris.collect();
    items.extend(boxes(spheres, Kind::Sphere));
    items.extend(boxes(quadrics, Kind::Quadric));
    items
}

/// Node `w` with its grid and child boxes set from the f32 bounds of what lies below each
/// child: the binary node in its slot's box, clamped to finite values. (That box is the union
/// of its primitives' f64 bounds rounded outward, which is the union of each one's rounded
/// bounds: rounding is monotonic.)
fn quantise(w: &Wide, tree: &[BuildNode]) -> GpuBvhNode {
    let mut node = GpuBvhNode {
        exp_imask: (w.imask as u32) << 24,
        child_base: w.child_base,
        prim_base: w.prim_base,
        child_meta: w.child_meta,
        ..GpuBvhNode::zeroed()
    };
    let children = w.kids.map(|k| {
        (k != NO_CHILD).then(|| {
            let b = &tree[k as usize];
            Bounds { lo: b.lo.map(|x| x.max(f32::MIN)), hi: b.hi.map(|x| x.min(f32::MAX)) }
        })
    });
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
    node
}

#[cfg(test)]
mod tests;
