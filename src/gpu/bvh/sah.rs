//! The first step of the BVH build: a binary tree, split by the surface area heuristic (binned,
//! `SAH_BINS` bins of the centroids per axis) down to one primitive per leaf, with the median
//! along the widest axis where the centroids coincide and below level `SAH_LEVELS`. Its boxes
//! are f32, rounded outward.
//!
//! The two subtrees of a node are built in parallel (rayon) above `FORK_MIN` items. A tree of
//! `n` one-primitive leaves has exactly `2n - 1` nodes, so a subtree's place in the node array
//! follows from its item count alone: each fork writes its own slice of one preallocated array,
//! in the order a serial depth-first build would (a node's two children together, then the left
//! child's subtree, then the right's). The tree is the same whatever the threads do.

use glam::DVec3;

const SAH_LEVELS: usize = 32;
const SAH_BINS: usize = 16;
/// Up to this many items a node is split by `few_split`, which visits only the bins they fill.
const FEW: usize = 16;
/// Below this many items a node's subtrees are built one after the other on the thread that
/// split it: handing one to another thread costs more than the work it would share.
pub(super) const FORK_MIN: usize = 4096;

/// f64 to f32, rounded toward -inf (`down`) or +inf.
pub(super) fn round_f32(x: f64, down: bool) -> f32 {
    let f = x as f32;
    match (down, (f as f64).partial_cmp(&x)) {
        (true, Some(std::cmp::Ordering::Greater)) => f.next_down(),
        (false, Some(std::cmp::Ordering::Less)) => f.next_up(),
        _ => f,
    }
}

/// The binary tree as built: a node holds `count` items; a leaf (`count == 1`) the item
/// `first`, an interior node children at `first` and `first + 1`. A node's descendants are
/// the `2 * count - 2` nodes from its first child on, which lets later passes fork as this one.
#[derive(Clone, Copy, Default)]
pub(super) struct BuildNode {
    pub(super) lo: [f32; 3],
    pub(super) hi: [f32; 3],
    pub(super) first: u32,
    pub(super) count: u32,
}

/// A primitive as the build sees it: its f64 box, and its index in its kind's list. The build
/// moves items around on every level, so they are kept small (56 bytes): the centroid is
/// recomputed where it is needed.
pub(super) struct Item {
    pub(super) lo: DVec3,
    pub(super) hi: DVec3,
    pub(super) index: u32,
    pub(super) kind: Kind,
}

/// Which list an item's index is into.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(super) enum Kind {
    Triangle,
    Sphere,
    Quadric,
}

impl Item {
    fn centroid(&self) -> DVec3 {
        (self.lo + self.hi) * 0.5
    }
}

/// The bounds of a set of items, of their boxes and of their centroids: what splitting a node
/// needs. A node gets them from its parent's partition pass rather than from a pass of its own.
#[derive(Clone, Copy)]
struct Extent {
    lo: DVec3,
    hi: DVec3,
    clo: DVec3,
    chi: DVec3,
}

impl Extent {
    const EMPTY: Extent =
        Extent { lo: DVec3::INFINITY, hi: DVec3::NEG_INFINITY, clo: DVec3::INFINITY, chi: DVec3::NEG_INFINITY };

    fn add(&mut self, it: &Item, centroid: DVec3) {
        self.lo = self.lo.min(it.lo);
        self.hi = self.hi.max(it.hi);
        self.clo = self.clo.min(centroid);
        self.chi = self.chi.max(centroid);
    }

    fn of(items: &[Item]) -> Extent {
        let mut e = Extent::EMPTY;
        for it in items {
            e.add(it, it.centroid());
        }
        e
    }
}

/// The binary tree over `items`, which it reorders so that every leaf's item is at its `first`.
/// Node 0 is the root.
pub(super) fn build(items: &mut [Item]) -> Vec<BuildNode> {
    let mut nodes = vec![BuildNode::default(); 2 * items.len() - 1];
    let (root, below) = nodes.split_first_mut().expect("at least one item");
    let extent = Extent::of(items);
    split(items, 0, extent, 1, root, below, 1);
    nodes
}

/// Builds the tree over `items` (bounded by `extent`, the first being item `start`, `level`
/// deep) into `node` and, for the levels below, `below`: its `2 * items.len() - 2` descendants,
/// the first of which is node `base`.
fn split(
    items: &mut [Item],
    start: usize,
    extent: Extent,
    level: usize,
    node: &mut BuildNode,
    below: &mut [BuildNode],
    base: usize,
) {
    node.lo = extent.lo.to_array().map(|x| round_f32(x, true));
    node.hi = extent.hi.to_array().map(|x| round_f32(x, false));
    if items.len() == 1 {
        node.first = start as u32;
        node.count = 1;
        return;
    }
    let sah = if level >= SAH_LEVELS {
        None
    } else if items.len() == 2 {
        pair_split(items, &extent)
    } else if items.len() <= FEW {
        few_split(items, &extent)
    } else {
        sah_split(items, &extent)
    };
    let (mid, left, right) = match sah {
        Some((axis, bin)) => partition(items, axis, bin, &extent),
        None => {
            let spread = extent.chi - extent.clo;
            let axis = if spread.x >= spread.y && spread.x >= spread.z {
                0
            } else if spread.y >= spread.z {
                1
            } else {
                2
            };
            let mid = items.len() / 2;
            items.select_nth_unstable_by(mid, |a, b| a.centroid()[axis].total_cmp(&b.centroid()[axis]));
            (mid, Extent::of(&items[..mid]), Extent::of(&items[mid..]))
        }
    };
    node.first = base as u32;
    node.count = items.len() as u32;
    let fork = items.len() >= FORK_MIN;
    let (children, rest) = below.split_at_mut(2);
    let [l, r] = children else { unreachable!() };
    let (l_below, r_below) = rest.split_at_mut(2 * mid - 2);
    let (l_items, r_items) = items.split_at_mut(mid);
    let mut build_left = || split(l_items, start, left, level + 1, l, l_below, base + 2);
    let mut build_right = || split(r_items, start + mid, right, level + 1, r, r_below, base + 2 * mid);
    if fork {
        rayon::join(build_left, build_right);
    } else {
        build_left();
        build_right();
    }
}

/// The bins of `centroid` along each axis, of `SAH_BINS` equal bins spanning `extent`'s
/// centroids (meaningless along an axis where those coincide).
fn centroid_bins(centroid: DVec3, extent: &Extent) -> [usize; 3] {
    let t = (centroid - extent.clo) / (extent.chi - extent.clo) * SAH_BINS as f64;
    t.to_array().map(|x| (x as usize).min(SAH_BINS - 1))
}

/// Half the surface area of a box (the factor of two cancels in every comparison).
fn half_area(lo: DVec3, hi: DVec3) -> f64 {
    let d = (hi - lo).max(DVec3::ZERO);
    d.x * d.y + d.y * d.z + d.z * d.x
}

/// The cheapest binned split `(axis, first bin of the right side)`, or None where every
/// centroid falls in one bin on every axis. One pass over the items fills the bins of all
/// three axes.
fn sah_split(items: &[Item], extent: &Extent) -> Option<(usize, usize)> {
    let empty = (DVec3::INFINITY, DVec3::NEG_INFINITY, 0usize);
    let mut bins = [[empty; SAH_BINS]; 3];
    for it in items {
        let b = centroid_bins(it.centroid(), extent);
        for (axis, bins) in bins.iter_mut().enumerate() {
            let b = &mut bins[b[axis]];
            *b = (b.0.min(it.lo), b.1.max(it.hi), b.2 + 1);
        }
    }
    let mut best: Option<(f64, usize, usize)> = None;
    for (axis, bins) in bins.iter().enumerate() {
        if extent.chi[axis] <= extent.clo[axis] {
            continue;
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

/// `sah_split` of two items, which half the interior nodes hold, without the bins: along an axis
/// where their centroids differ they fall in the first bin and the last, so every split there
/// costs the same (the sum of the two half areas), and `sah_split` keeps the first of equal
/// costs: the first bin boundary of the first such axis.
fn pair_split(items: &[Item], extent: &Extent) -> Option<(usize, usize)> {
    debug_assert_eq!(items.len(), 2);
    (0..3).find(|&axis| extent.chi[axis] > extent.clo[axis]).map(|axis| (axis, 1))
}

/// `sah_split` of at most `FEW` items, over the bins they fill (in order along each axis) rather
/// than all of them, for the many small nodes near the leaves. It finds the same split: every
/// boundary between two filled bins puts the same items on each side, so `sah_split` costs them
/// all the same (min and max are exact, whatever the order) and keeps the first, the one just
/// after the last filled bin on the left; and it compares the candidates in the same order.
fn few_split(items: &[Item], extent: &Extent) -> Option<(usize, usize)> {
    debug_assert!(items.len() <= FEW);
    let mut bins = [[0usize; 3]; FEW];
    for (b, it) in bins.iter_mut().zip(items) {
        *b = centroid_bins(it.centroid(), extent);
    }
    let empty = (0usize, DVec3::INFINITY, DVec3::NEG_INFINITY, 0usize);
    let union =
        |a: (usize, DVec3, DVec3, usize), b: (usize, DVec3, DVec3, usize)| (b.0, a.1.min(b.1), a.2.max(b.2), a.3 + b.3);
    let mut best: Option<(f64, usize, usize)> = None;
    for axis in (0..3).filter(|&axis| extent.chi[axis] > extent.clo[axis]) {
        // The items by bin (insertion sort), then the filled bins: (bin, lo, hi, count).
        let mut order = [0usize; FEW];
        for i in 0..items.len() {
            let mut j = i;
            while j > 0 && bins[order[j - 1]][axis] > bins[i][axis] {
                order[j] = order[j - 1];
                j -= 1;
            }
            order[j] = i;
        }
        let mut filled = [empty; FEW];
        let mut count = 0;
        for &i in &order[..items.len()] {
            let b = bins[i][axis];
            if count == 0 || filled[count - 1].0 != b {
                filled[count] = (b, DVec3::INFINITY, DVec3::NEG_INFINITY, 0);
                count += 1;
            }
            filled[count - 1] = union(filled[count - 1], (b, items[i].lo, items[i].hi, 1));
        }
        let mut right = [0.0; FEW];
        let mut acc = empty;
        for k in (1..count).rev() {
            acc = union(acc, filled[k]);
            right[k] = half_area(acc.1, acc.2) * acc.3 as f64;
        }
        let mut acc = empty;
        for k in 1..count {
            acc = union(acc, filled[k - 1]);
            let cost = half_area(acc.1, acc.2) * acc.3 as f64 + right[k];
            if best.is_none_or(|(c, _, _)| cost < c) {
                best = Some((cost, axis, filled[k - 1].0 + 1));
            }
        }
    }
    best.map(|(_, axis, bin)| (axis, bin))
}

/// Moves the items whose centroid falls below bin `bin` along `axis` to the front, keeping
/// their order (the rest are permuted as a serial swap pass leaves them, which the median
/// splits below see); returns how many there are and the extents of both sides.
fn partition(items: &mut [Item], axis: usize, bin: usize, extent: &Extent) -> (usize, Extent, Extent) {
    let (mut left, mut right) = (Extent::EMPTY, Extent::EMPTY);
    let mut mid = 0;
    for i in 0..items.len() {
        let c = items[i].centroid();
        if centroid_bins(c, extent)[axis] < bin {
            left.add(&items[i], c);
            items.swap(i, mid);
            mid += 1;
        } else {
            right.add(&items[i], c);
        }
    }
    (mid, left, right)
}
