//! Top-down construction of the binary tree that `bvh.rs` collapses into an 8-wide one.
//!
//! Binned SAH over all three axes in a single pass, the centroid bounds carried down from
//! the partition, and large subtrees built in parallel. Every subtree over the references
//! `[a, b)` writes its nodes into its own fixed slice of slots (see [`BinNode`]), so the
//! tree is the same whichever thread builds which part.

use super::bvh::SplitMethod;
use crate::math::Aabb;
use glam::{BVec4A, Vec4};

pub(super) const BINS: usize = 16;
/// The builder never makes larger leaves: leaf references store `count - 1` in two bits,
/// and a leaf fills one block of four slots (one 4-lane triangle test). Leaves of up to 8
/// triangles were measured no faster on the icosphere (with triangles tested one by one).
pub(super) const MAX_LEAF: usize = 4;
/// Below this depth SAH may leave a tree unbalanced; past it, median splits (always
/// balanced) finish the subtree, which bounds the depth by `SAH_DEPTH + log2(n)`.
const SAH_DEPTH: usize = 40;
/// Subtrees with fewer references are built on the current thread.
const PARALLEL_MIN: usize = 4096;

/// A box as two SIMD vectors (the fourth lane is ignored).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Box4 {
    pub lo: Vec4,
    pub hi: Vec4,
}

impl Box4 {
    pub const EMPTY: Box4 = Box4 {
        lo: Vec4::splat(f32::INFINITY),
        hi: Vec4::splat(f32::NEG_INFINITY),
    };

    #[inline(always)]
    fn union(self, o: Box4) -> Box4 {
        Box4 {
            lo: self.lo.min(o.lo),
            hi: self.hi.max(o.hi),
        }
    }

    #[inline(always)]
    fn grow(self, p: Vec4) -> Box4 {
        Box4 {
            lo: self.lo.min(p),
            hi: self.hi.max(p),
        }
    }

    #[inline(always)]
    pub fn half_area(self) -> f32 {
        let e = self.hi - self.lo;
        if e.x < 0.0 {
            return 0.0;
        }
        e.x * e.y + e.y * e.z + e.z * e.x
    }

    pub fn to_aabb(self) -> Aabb {
        Aabb::new(self.lo.truncate(), self.hi.truncate())
    }
}

/// One primitive's box during the build. Its index rides in the unused fourth lane of `lo`,
/// which keeps a reference at 32 bytes. The lane's bits are tagged so that they read as a
/// normal float: a raw small integer is a denormal, and SIMD arithmetic on denormals
/// (which the fourth lane goes through even though nobody reads it) takes a ~100-cycle
/// microcode assist per instruction.
#[derive(Clone, Copy, Debug)]
pub(super) struct Ref {
    lo: Vec4,
    hi: Vec4,
}

/// Sets the exponent's top bit; indices are below 2^29, so the exponent stays finite.
const INDEX_TAG: u32 = 1 << 30;

impl Ref {
    pub fn new(b: &Aabb, index: u32) -> Ref {
        debug_assert!(index < 1 << 29);
        Ref {
            lo: b.min.extend(f32::from_bits(index | INDEX_TAG)),
            hi: b.max.extend(0.0),
        }
    }

    pub fn index(&self) -> u32 {
        self.lo.w.to_bits() & !INDEX_TAG
    }

    #[inline(always)]
    fn bounds(&self) -> Box4 {
        Box4 {
            lo: self.lo,
            hi: self.hi,
        }
    }

    /// Twice the centroid: the factor does not matter for binning, and saves a multiply.
    #[inline(always)]
    fn centroid2(&self) -> Vec4 {
        self.lo + self.hi
    }
}

/// A node of the binary tree. The subtree over references `[a, b)` owns the `2(b − a) − 1`
/// slots starting at its root (a binary tree with at most one leaf per reference has at
/// most that many nodes), so the left child is always the next slot and the right child
/// starts after the left child's share; unused slots stay as holes.
#[derive(Clone, Copy, Debug)]
pub(super) struct BinNode {
    pub bounds: Box4,
    /// Interior: slot of the right child. Leaf: first reference.
    pub offset: u32,
    /// Number of references; 0 marks an interior node.
    pub count: u32,
}

impl BinNode {
    const HOLE: BinNode = BinNode {
        bounds: Box4::EMPTY,
        offset: 0,
        count: 0,
    };
}

/// How a leaf's primitives are tested, which decides what the SAH charges for a leaf.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LeafTest {
    /// One after another: a leaf costs one test per primitive.
    OneByOne,
    /// Up to four in one 4-lane test (triangles): a leaf of one to four costs one test,
    /// so the SAH fills leaves rather than splitting them (Embree's SAH block size).
    FourAtOnce,
}

impl LeafTest {
    /// The tests that `n` primitives cost.
    #[inline(always)]
    fn tests(self, n: u32) -> u32 {
        match self {
            LeafTest::OneByOne => n,
            LeafTest::FourAtOnce => n.div_ceil(4),
        }
    }
}

/// Builds the binary tree over `refs`, reordering them into leaf order. Slot 0 is the root.
/// `traversal_cost` is the SAH's cost of a node visit in units of one leaf test.
pub(super) fn build(refs: &mut [Ref], method: SplitMethod, traversal_cost: f32, leaf_test: LeafTest) -> Vec<BinNode> {
    let mut nodes = vec![BinNode::HOLE; (2 * refs.len()).saturating_sub(1)];
    if refs.is_empty() {
        return nodes;
    }
    let (bounds, cbounds) = bounds_of(refs);
    let builder = Builder {
        method,
        traversal_cost,
        leaf_test,
    };
    builder.node(refs, &mut nodes, 0, 0, bounds, cbounds, 0);
    nodes
}

struct Builder {
    method: SplitMethod,
    /// The cost of visiting a node in units of one leaf test.
    traversal_cost: f32,
    leaf_test: LeafTest,
}

/// A chosen split: references `[0, mid)` go left.
struct Split {
    mid: usize,
    left: (Box4, Box4),
    right: (Box4, Box4),
}

impl Builder {
    /// Builds the subtree over `refs` (which start at `ref_base` in the whole array) into
    /// `nodes` (its slots, the first of which is `slot`). `cbounds` bounds the doubled
    /// centroids.
    #[allow(clippy::too_many_arguments)]
    fn node(
        &self,
        refs: &mut [Ref],
        nodes: &mut [BinNode],
        ref_base: usize,
        slot: usize,
        bounds: Box4,
        cbounds: Box4,
        depth: usize,
    ) {
        let split = self.split(refs, bounds, cbounds, depth);
        let Some(Split { mid, left, right }) = split else {
            nodes[0] = BinNode {
                bounds,
                offset: ref_base as u32,
                count: refs.len() as u32,
            };
            return;
        };
        let right_slot = 2 * mid; // relative to `slot`
        let parallel = refs.len() >= PARALLEL_MIN;
        nodes[0] = BinNode {
            bounds,
            offset: (slot + right_slot) as u32,
            count: 0,
        };
        let (lrefs, rrefs) = refs.split_at_mut(mid);
        let (lnodes, rnodes) = nodes[1..].split_at_mut(right_slot - 1);
        let (rbase, rslot) = (ref_base + mid, slot + right_slot);
        if parallel {
            rayon::join(
                || self.node(lrefs, lnodes, ref_base, slot + 1, left.0, left.1, depth + 1),
                || self.node(rrefs, rnodes, rbase, rslot, right.0, right.1, depth + 1),
            );
        } else {
            self.node(lrefs, lnodes, ref_base, slot + 1, left.0, left.1, depth + 1);
            self.node(rrefs, rnodes, rbase, rslot, right.0, right.1, depth + 1);
        }
    }

    fn split(&self, refs: &mut [Ref], bounds: Box4, cbounds: Box4, depth: usize) -> Option<Split> {
        if refs.len() <= 1 {
            return None;
        }
        if self.method == SplitMethod::Median || depth >= SAH_DEPTH {
            return (refs.len() > MAX_LEAF).then(|| median_split(refs, cbounds));
        }
        match sah_split(refs, bounds, cbounds, self.traversal_cost, self.leaf_test) {
            SahChoice::Leaf => None,
            SahChoice::Split(s) => Some(s),
            // All centroids coincide: only splitting the list in half keeps leaves small.
            SahChoice::NoPlane => (refs.len() > MAX_LEAF).then(|| halves(refs, refs.len() / 2)),
        }
    }
}

/// Bounds of the boxes and of the doubled centroids.
fn bounds_of(refs: &[Ref]) -> (Box4, Box4) {
    refs.iter().fold((Box4::EMPTY, Box4::EMPTY), |(b, c), r| {
        (b.union(r.bounds()), c.grow(r.centroid2()))
    })
}

fn halves(refs: &[Ref], mid: usize) -> Split {
    Split {
        mid,
        left: bounds_of(&refs[..mid]),
        right: bounds_of(&refs[mid..]),
    }
}

enum SahChoice {
    Leaf,
    Split(Split),
    NoPlane,
}

/// Maps doubled centroids to bin numbers along each axis (lanes x, y, z).
#[derive(Clone, Copy)]
struct Binner {
    scale: Vec4,
    /// `min * scale + 0.5`: subtracting it puts bin `k` around `k`.
    offset: Vec4,
    /// Bins in use: [`BINS`], or fewer for small nodes, whose many sweeps would otherwise
    /// dominate the build.
    count: usize,
    last: Vec4,
}

/// Adding 2^23 to a float in [0, 2^23) leaves its nearest integer in the low mantissa bits:
/// a float-to-int conversion without the saturating `as` casts' per-lane checks.
const ROUND: f32 = 8_388_608.0;

impl Binner {
    fn new(cbounds: Box4, refs: usize) -> Binner {
        let count = refs.clamp(2, BINS);
        let extent = cbounds.hi - cbounds.lo;
        let s = |e: f32| if e > 0.0 { count as f32 / e } else { 0.0 };
        let scale = Vec4::new(s(extent.x), s(extent.y), s(extent.z), 0.0);
        Binner {
            scale,
            offset: cbounds.lo * scale + Vec4::splat(0.5),
            count,
            last: Vec4::splat((count - 1) as f32),
        }
    }

    #[inline(always)]
    fn bins(&self, c: Vec4) -> [usize; 3] {
        let b = (c * self.scale - self.offset).clamp(Vec4::ZERO, self.last) + Vec4::splat(ROUND);
        let bin = |x: f32| (x.to_bits() & 0xff) as usize;
        [bin(b.x), bin(b.y), bin(b.z)]
    }
}

/// Binned SAH, all three axes from one pass over the references.
fn sah_split(refs: &mut [Ref], bounds: Box4, cbounds: Box4, traversal_cost: f32, leaf_test: LeafTest) -> SahChoice {
    let binner = Binner::new(cbounds, refs.len());
    let nb = binner.count;
    let mut boxes = [[Box4::EMPTY; BINS]; 3];
    let mut counts = [[0u32; BINS]; 3];
    for r in refs.iter() {
        let (rb, bins) = (r.bounds(), binner.bins(r.centroid2()));
        for axis in 0..3 {
            boxes[axis][bins[axis]] = boxes[axis][bins[axis]].union(rb);
            counts[axis][bins[axis]] += 1;
        }
    }

    let mut best: Option<(f32, usize, usize)> = None; // (cost, axis, first bin on the right)
    for axis in 0..3 {
        if binner.scale[axis] == 0.0 {
            continue;
        }
        // Sweep from the right for the area and count of every right-hand side.
        let mut right_area = [0.0f32; BINS];
        let mut right_count = [0u32; BINS];
        let (mut acc, mut n) = (Box4::EMPTY, 0);
        for i in (1..nb).rev() {
            acc = acc.union(boxes[axis][i]);
            n += counts[axis][i];
            right_area[i] = acc.half_area();
            right_count[i] = n;
        }
        let (mut acc, mut n) = (Box4::EMPTY, 0);
        for i in 1..nb {
            acc = acc.union(boxes[axis][i - 1]);
            n += counts[axis][i - 1];
            if n == 0 || right_count[i] == 0 {
                continue;
            }
            let cost =
                acc.half_area() * leaf_test.tests(n) as f32 + right_area[i] * leaf_test.tests(right_count[i]) as f32;
            if best.is_none_or(|(c, _, _)| cost < c) {
                best = Some((cost, axis, i));
            }
        }
    }
    let Some((cost, axis, boundary)) = best else {
        return SahChoice::NoPlane;
    };
    let parent_area = bounds.half_area();
    let leaf_cost = leaf_test.tests(refs.len() as u32) as f32;
    let split_cost = traversal_cost
        + if parent_area > 0.0 {
            cost / parent_area
        } else {
            leaf_cost
        };
    if refs.len() <= MAX_LEAF && split_cost >= leaf_cost {
        return SahChoice::Leaf;
    }
    let fold = |bins: &[Box4]| bins.iter().fold(Box4::EMPTY, |a, &b| a.union(b));
    let (lb, rb) = (fold(&boxes[axis][..boundary]), fold(&boxes[axis][boundary..nb]));
    let (mid, lc, rc) = partition(refs, |r| binner.bins(r.centroid2())[axis] < boundary);
    SahChoice::Split(Split {
        mid,
        left: (lb, lc),
        right: (rb, rc),
    })
}

/// In-place partition; returns the number of references for which `left` holds and the
/// centroid bounds of both sides. Branch-free: near the root a reference's side is as good
/// as random, and a mispredicted branch per reference cost more than moving every one.
fn partition(refs: &mut [Ref], left: impl Fn(&Ref) -> bool) -> (usize, Box4, Box4) {
    let (mut lc, mut rc) = (Box4::EMPTY, Box4::EMPTY);
    let mut mid = 0;
    for i in 0..refs.len() {
        let r = refs[i];
        let goes_left = left(&r);
        let c = r.centroid2();
        let (to_left, to_right) = (BVec4A::splat(goes_left), BVec4A::splat(!goes_left));
        lc = Box4 {
            lo: Vec4::select(to_left, lc.lo.min(c), lc.lo),
            hi: Vec4::select(to_left, lc.hi.max(c), lc.hi),
        };
        rc = Box4 {
            lo: Vec4::select(to_right, rc.lo.min(c), rc.lo),
            hi: Vec4::select(to_right, rc.hi.max(c), rc.hi),
        };
        refs[i] = refs[mid];
        refs[mid] = r;
        mid += usize::from(goes_left);
    }
    (mid, lc, rc)
}

/// Median of the centroids along the largest axis of their bounds.
fn median_split(refs: &mut [Ref], cbounds: Box4) -> Split {
    let axis = Aabb::new(cbounds.lo.truncate(), cbounds.hi.truncate()).largest_axis();
    let mid = refs.len() / 2;
    refs.select_nth_unstable_by(mid, |a, b| a.centroid2()[axis].total_cmp(&b.centroid2()[axis]));
    halves(refs, mid)
}
