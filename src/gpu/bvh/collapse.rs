//! The second step of the BVH build: the binary tree collapsed into 8-wide nodes by the cost
//! model of Ylitie, Karras and Laine (2017), their children put in slots by ray octant. This is
//! `obvhs::cwbvh::bvh2_to_cwbvh` (obvhs 0.4, itself after Jan van Bergen's GPU-Raytracer) done
//! again, decision for decision and in the same f32 arithmetic, so that it makes the very tree
//! obvhs made, with three differences: the cost table is filled by forking subtrees (the
//! binary tree's layout gives each its slice, as in `sah`); the wide nodes below a large one
//! are made in parallel, each into its own list, then joined in obvhs's depth-first order; and
//! it writes only what the kernel keeps (src/gpu/bvh.rs quantises the boxes itself), naming
//! each child slot's binary node so that the boxes can be quantised in parallel afterwards.
//! obvhs does all of it on one thread and allocates a `Bvh2` copy of the tree to start from.

use glam::Vec3A;
use rayon::prelude::*;

use super::sah::{BuildNode, FORK_MIN};

/// obvhs's cost of testing a primitive, relative to a box test.
const PRIM_COST: f32 = 0.3;
/// Decisions per binary node: the best way to spend 1..=7 of a wide node's eight slots on it.
const WAYS: usize = 7;
const INVALID: u8 = u8::MAX;
/// A slot with no child (in `Wide::kids`).
pub(super) const NO_CHILD: u32 = u32::MAX;

#[derive(Clone, Copy, PartialEq, Default)]
enum Kind {
    Leaf,
    Internal,
    #[default]
    Distribute,
}

#[derive(Clone, Copy, Default)]
struct Decision {
    cost: f32,
    kind: Kind,
    left: u8,
    right: u8,
}

/// A wide node as the collapse leaves it, boxes not yet quantised: the fields of the kernel's
/// node (`GpuBvhNode` in src/gpu/bvh.rs) that say what its children are, and the binary node in
/// each child slot.
#[derive(Clone, Copy)]
pub(super) struct Wide {
    /// Slots holding inner children.
    pub(super) imask: u8,
    /// The node of the first inner child.
    pub(super) child_base: u32,
    /// The slot of the first leaf child's first primitive.
    pub(super) prim_base: u32,
    /// Each child slot's kind and place.
    pub(super) child_meta: [u8; 8],
    pub(super) kids: [u32; 8],
}

impl Wide {
    const EMPTY: Wide = Wide { imask: 0, child_base: 0, prim_base: 0, child_meta: [0; 8], kids: [NO_CHILD; 8] };
}

/// The wide nodes (the root first) and the item in each primitive slot, in obvhs's order.
#[derive(Default)]
pub(super) struct Collapsed {
    pub(super) nodes: Vec<Wide>,
    pub(super) slots: Vec<u32>,
    /// Levels of the wide tree, the root counting 1.
    pub(super) depth: usize,
}

/// A node's box as obvhs reads it: clamped to where f32 arithmetic on it stays finite.
fn aabb(n: &BuildNode) -> (Vec3A, Vec3A) {
    let limit = 2f32.powi(125);
    let clamp = |b: [f32; 3]| Vec3A::from_array(b.map(|x| x.clamp(-limit, limit)));
    (clamp(n.lo), clamp(n.hi))
}

fn half_area(n: &BuildNode) -> f32 {
    let (lo, hi) = aabb(n);
    let d = hi - lo;
    (d.x + d.y) * d.z + d.x * d.y
}

fn center(n: &BuildNode) -> Vec3A {
    let (lo, hi) = aabb(n);
    (hi + lo) * 0.5
}

/// Collapses the binary tree `tree` (node 0 the root) into wide nodes with leaf children of up
/// to `leaf_size` primitives.
pub(super) fn collapse(tree: &[BuildNode], leaf_size: u32) -> Collapsed {
    let mut decisions = vec![Decision::default(); tree.len() * WAYS];
    let (root, below) = decisions.split_at_mut(WAYS);
    cost(tree, 0, leaf_size, root, below);
    Converter { tree, decisions: &decisions }.convert_forked(0)
}

/// Fills the decisions of binary node `n` (`mine`) and of its descendants (`below`, which
/// starts at its first child): obvhs's `calculate_cost_impl`.
fn cost(tree: &[BuildNode], n: usize, leaf_size: u32, mine: &mut [Decision], below: &mut [Decision]) {
    let node = &tree[n];
    let half_area = half_area(node);
    if node.count == 1 {
        let leaf = Decision { cost: half_area * 1.0 * PRIM_COST, kind: Kind::Leaf, ..Default::default() };
        mine.fill(leaf);
        return;
    }
    let first = node.first as usize;
    let (children, rest) = below.split_at_mut(2 * WAYS);
    let (l, r) = children.split_at_mut(WAYS);
    let (l_below, r_below) = rest.split_at_mut((2 * tree[first].count as usize - 2) * WAYS);
    let mut left = || cost(tree, first, leaf_size, l, l_below);
    let mut right = || cost(tree, first + 1, leaf_size, r, r_below);
    if node.count >= FORK_MIN as u32 {
        rayon::join(left, right);
    } else {
        left();
        right();
    }
    let (l, r) = (&*l, &*r);

    // One slot (i = 0; i = 1 in the paper): a leaf, or an inner node spending its slots on
    // the two children.
    let cost_leaf = if node.count <= leaf_size { (node.count as f32) * half_area * PRIM_COST } else { f32::INFINITY };
    let mut distribute = (f32::INFINITY, INVALID, INVALID);
    for k in 0..WAYS {
        let c = l[k].cost + r[WAYS - 1 - k].cost;
        if c < distribute.0 {
            distribute = (c, k as u8, (WAYS - 1 - k) as u8);
        }
    }
    let cost_internal = distribute.0 + half_area;
    let (kind, cost) =
        if cost_leaf < cost_internal { (Kind::Leaf, cost_leaf) } else { (Kind::Internal, cost_internal) };
    mine[0] = Decision { cost, kind, left: distribute.1, right: distribute.2 };

    // i + 1 slots (i = 2..7 in the paper): as with i, or distributed between the children.
    for i in 1..WAYS {
        let mut distribute = (mine[i - 1].cost, INVALID, INVALID);
        for k in 0..i {
            let c = l[k].cost + r[i - k - 1].cost;
            if c < distribute.0 {
                distribute = (c, k as u8, (i - k - 1) as u8);
            }
        }
        mine[i] = if distribute.1 != INVALID {
            Decision { cost: distribute.0, kind: Kind::Distribute, left: distribute.1, right: distribute.2 }
        } else {
            mine[i - 1]
        };
    }
}

struct Converter<'a> {
    tree: &'a [BuildNode],
    /// `WAYS` per binary node.
    decisions: &'a [Decision],
}

impl Converter<'_> {
    fn decision(&self, n: usize, i: usize) -> Decision {
        self.decisions[n * WAYS + i]
    }

    /// The binary nodes that become the children of a wide node made of binary node `n`, with
    /// `i + 1` slots to fill: obvhs's `get_children`.
    fn children(&self, n: usize, i: usize, out: &mut [u32; 8], count: &mut usize) {
        let node = &self.tree[n];
        if node.count == 1 {
            out[*count] = n as u32;
            *count += 1;
            return;
        }
        let d = self.decision(n, i);
        let first = node.first as usize;
        for (child, ways) in [(first, d.left as usize), (first + 1, d.right as usize)] {
            if self.decisions[child * WAYS + ways].kind == Kind::Distribute {
                self.children(child, ways, out, count);
            } else {
                out[*count] = child as u32;
                *count += 1;
            }
        }
    }

    /// The children of binary node `n` put in the slots where the octant order wants them:
    /// obvhs's `order_children`, a greedy assignment by the dot product of each child's offset
    /// from the node's centre with each octant's direction.
    fn order(&self, n: usize, children: &mut [u32; 8], count: usize) {
        let p = center(&self.tree[n]);
        let mut cost = [[f32::MAX; 8]; 8];
        for (s, row) in (0..8).map(|s| (s, direction(s))) {
            for c in 0..count {
                cost[c][s] = row.dot(center(&self.tree[children[c] as usize]) - p);
            }
        }
        let mut assignment = [usize::MAX; 8];
        let mut slot_filled = [false; 8];
        loop {
            let (mut min_cost, mut min_slot, mut min_index) = (f32::MAX, usize::MAX, usize::MAX);
            for c in 0..count {
                if assignment[c] == usize::MAX {
                    for (s, &filled) in slot_filled.iter().enumerate() {
                        if !filled && cost[c][s] < min_cost {
                            (min_cost, min_slot, min_index) = (cost[c][s], s, c);
                        }
                    }
                }
            }
            if min_slot == usize::MAX {
                break;
            }
            slot_filled[min_slot] = true;
            assignment[min_index] = min_slot;
        }
        let original = std::mem::replace(children, [NO_CHILD; 8]);
        for c in 0..count {
            children[assignment[c]] = original[c];
        }
    }

    /// Pushes the items of the leaves below binary node `n` to `slots`; returns how many.
    fn push_items(&self, n: usize, slots: &mut Vec<u32>) -> u32 {
        let node = &self.tree[n];
        if node.count == 1 {
            slots.push(node.first);
            return 1;
        }
        self.push_items(node.first as usize, slots) + self.push_items(node.first as usize + 1, slots)
    }

    /// Makes wide node `w` of `out` from binary node `n`: its children's slots, the items of its
    /// leaf children pushed to `out.slots`, and nodes for its inner children appended to
    /// `out.nodes` (not yet filled). Returns the inner children's binary nodes, by slot.
    fn make_node(&self, out: &mut Collapsed, w: usize, n: usize) -> ([u32; 8], usize) {
        let mut kids = [NO_CHILD; 8];
        let mut count = 0;
        self.children(n, 0, &mut kids, &mut count);
        self.order(n, &mut kids, count);
        let mut node =
            Wide { child_base: out.nodes.len() as u32, prim_base: out.slots.len() as u32, kids, ..Wide::EMPTY };
        let (mut imask, mut inner, mut inner_count, mut prims) = (0u8, [NO_CHILD; 8], 0, 0u32);
        for (slot, &kid) in kids.iter().enumerate() {
            if kid == NO_CHILD {
                continue;
            }
            if self.decision(kid as usize, 0).kind == Kind::Leaf {
                let count = self.push_items(kid as usize, &mut out.slots);
                // The count in unary in the top three bits, the first slot's offset below.
                node.child_meta[slot] = prims as u8 | [0, 0b0010_0000, 0b0110_0000, 0b1110_0000][count as usize];
                prims += count;
            } else {
                imask |= 1 << slot;
                node.child_meta[slot] = (24 + slot as u8) | 0b0010_0000;
                inner[inner_count] = kid;
                inner_count += 1;
            }
        }
        node.imask = imask;
        out.nodes.resize_with(out.nodes.len() + inner_count, || Wide::EMPTY);
        out.nodes[w] = node;
        (inner, inner_count)
    }

    /// Fills wide node `w` of `out` from binary node `n` and makes its subtree, depth first
    /// (obvhs's `convert_to_cwbvh_impl`); returns the subtree's levels.
    fn convert(&self, out: &mut Collapsed, w: usize, n: usize) -> usize {
        let (inner, count) = self.make_node(out, w, n);
        let base = out.nodes[w].child_base as usize;
        let mut below = 0;
        for (k, &kid) in inner[..count].iter().enumerate() {
            below = below.max(self.convert(out, base + k, kid as usize));
        }
        below + 1
    }

    /// The subtree of binary node `n` as a wide tree of its own (its root node 0), the subtrees
    /// of its inner children made in parallel where they are large, then joined in the order
    /// `convert` would have made them in: the children's nodes, then each child's descendants.
    fn convert_forked(&self, n: usize) -> Collapsed {
        let mut out = Collapsed { nodes: vec![Wide::EMPTY], ..Default::default() };
        if (self.tree[n].count as usize) < FORK_MIN {
            out.depth = self.convert(&mut out, 0, n);
            return out;
        }
        let (inner, count) = self.make_node(&mut out, 0, n);
        let subs: Vec<Collapsed> = inner[..count].par_iter().map(|&kid| self.convert_forked(kid as usize)).collect();
        // Each child's tree numbers its nodes from its root, 0, and its primitive slots from 0;
        // here its root is node 1 + k, its descendants start at `nodes`, its slots at `slots`.
        let mut records = Vec::with_capacity(count);
        let (mut nodes, mut slots) = (1 + count, out.slots.len());
        let mut placed = Vec::with_capacity(count);
        for sub in &subs {
            placed.push((nodes, slots));
            nodes += sub.nodes.len() - 1;
            slots += sub.slots.len();
        }
        out.nodes.truncate(1);
        out.nodes.reserve(nodes - 1);
        out.slots.reserve(slots - out.slots.len());
        let shift = |wide: &Wide, (nodes, slots): (usize, usize)| Wide {
            child_base: wide.child_base + nodes as u32 - 1,
            prim_base: wide.prim_base + slots as u32,
            ..*wide
        };
        for (sub, &at) in subs.iter().zip(&placed) {
            records.push(shift(&sub.nodes[0], at));
        }
        out.nodes.extend(records);
        for (sub, &at) in subs.iter().zip(&placed) {
            out.nodes.extend(sub.nodes[1..].iter().map(|w| shift(w, at)));
            out.slots.extend_from_slice(&sub.slots);
        }
        out.depth = 1 + subs.iter().map(|s| s.depth).max().unwrap_or(0);
        out
    }
}

/// Octant `s`'s direction: negative along x, y, z where bits 2, 1, 0 are set.
fn direction(s: usize) -> Vec3A {
    let sign = |bit: usize| if s & bit != 0 { -1.0 } else { 1.0 };
    Vec3A::new(sign(0b100), sign(0b010), sign(0b001))
}
