//! The first step of the BVH build: a binary tree, split by the surface area heuristic (binned,
//! `SAH_BINS` bins of the centroids per axis) down to one primitive per leaf, with the median
//! along the widest axis where the centroids coincide and below level `SAH_LEVELS`. Its boxes
//! are f32, rounded outward.

use glam::DVec3;

const SAH_LEVELS: usize = 32;
const SAH_BINS: usize = 16;

/// f64 to f32, rounded toward -inf (`down`) or +inf.
pub(super) fn round_f32(x: f64, down: bool) -> f32 {
    let f = x as f32;
    match (down, (f as f64).partial_cmp(&x)) {
        (true, Some(std::cmp::Ordering::Greater)) => f.next_down(),
        (false, Some(std::cmp::Ordering::Less)) => f.next_up(),
        _ => f,
    }
}

/// The binary tree as built: interior nodes have `count = 0` and children at `first`,
/// `first + 1` (the layout obvhs's `Bvh2` has); leaves one item, `first`.
#[derive(Clone, Copy, Default)]
pub(super) struct BuildNode {
    pub(super) lo: [f32; 3],
    pub(super) hi: [f32; 3],
    pub(super) first: u32,
    pub(super) count: u32,
}

/// A primitive as the build sees it: its f64 box and centroid, and its index in its kind's list.
pub(super) struct Item {
    pub(super) lo: DVec3,
    pub(super) hi: DVec3,
    pub(super) centroid: DVec3,
    pub(super) index: usize,
    pub(super) sphere: bool,
}

/// Builds the binary tree over `items[start..end]` into `nodes[node]` and below, `level` deep.
pub(super) fn split(
    items: &mut [Item],
    start: usize,
    end: usize,
    node: usize,
    level: usize,
    nodes: &mut Vec<BuildNode>,
) {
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
    if slice.len() == 1 {
        nodes[node].first = start as u32;
        nodes[node].count = 1;
        return;
    }
    let mid = match sah_split(slice, clo, chi).filter(|_| level < SAH_LEVELS) {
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
    split(items, start, start + mid, left, level + 1, nodes);
    split(items, start + mid, end, left + 1, level + 1, nodes);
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
