//! An 8-wide bounding volume hierarchy over anything with a bounding box.
//!
//! `build.rs` makes a binary tree (binned SAH, or the report's median split for
//! comparison); here it is collapsed into nodes of up to eight children whose boxes are
//! stored plane by plane, so one 8-lane slab test (one AVX instruction per step) checks
//! all eight, as Embree's BVH8 does. Eight children rather than four halve the number of
//! dependent node fetches on the way to a leaf, which is what a ray through a large mesh
//! waits for. Traversal is iterative; the closest-hit query visits hit children nearest
//! first, skips stacked nodes that start beyond the closest hit so far, and prefetches the
//! nodes it stacks.

pub use super::build::LeafTest;
use super::build::{self, BinNode, Box4, Ref, MAX_LEAF};
use crate::math::{Aabb, Ray};
use rayon::prelude::*;
use wide::f32x8;

/// How the builder chooses splits.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SplitMethod {
    /// Surface area heuristic evaluated over 16 centroid bins per axis.
    Sah,
    /// Median of the centroids along the largest axis (the original report's method).
    Median,
}

/// Children per node: the lanes of one AVX register.
pub(super) const WIDTH: usize = 8;

/// One value per child of a node.
pub(super) type Lanes = f32x8;

/// A child reference: an interior child is its node index; a leaf is
/// `LEAF | block << 2 | (count − 1)`: its primitives fill the first `count` of the four
/// slots `4·block..4·block + 4` of the caller's array (leaves hold at most [`MAX_LEAF`] = 4
/// primitives, and each starts a block of four so that the caller can store a leaf's
/// triangles for a 4-lane test, `triangles.rs`).
pub(super) const LEAF: u32 = 1 << 31;
/// Slots per leaf.
pub const SLOTS: usize = 4;
/// Block numbers must fit the 29 bits a leaf reference leaves for them; every leaf holds a
/// primitive, so there are no more blocks than primitives.
const MAX_PRIMS: usize = 1 << 29;
/// [`Bvh::build`]'s order entry of a slot that no primitive fills.
pub const EMPTY_SLOT: u32 = u32::MAX;
/// Traversal stack entries. A visit pushes at most seven more entries than it pops, so a
/// tree of depth `d` needs at most `7d + 1`; the builder bounds the binary depth, and so
/// this one, by 40 SAH levels plus log2(2^29 / 4) median levels.
const STACK: usize = 512;
/// The stack that almost every tree fits (depth up to 13: a balanced 8-wide tree of that
/// depth holds 2^39 leaves). Traversal zeroes its stack on every ray, and 4 KB of zeroes
/// cost more than a whole node visit, so trees that fit use this one.
const SMALL_STACK: usize = 92;

const _: () = assert!(MAX_LEAF <= SLOTS);

#[inline]
fn leaf_ref(block: u32, count: u32) -> u32 {
    LEAF | block << 2 | (count - 1)
}

/// The slots of a leaf's primitives.
#[inline(always)]
pub(super) fn leaf_range(r: u32) -> std::ops::Range<u32> {
    let first = ((r & !LEAF) >> 2) * SLOTS as u32;
    first..first + (r & 3) + 1
}

/// Eight children, 256 bytes: four cache lines, aligned to pairs of them, which the L2
/// spatial prefetcher fetches together.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(128))]
pub(super) struct Node {
    /// The children's boxes by plane: min x, min y, min z, max x, max y, max z; lane `i`
    /// is child `i`. Unused lanes hold an inverted box, which the slab test never hits.
    pub(super) planes: [Lanes; 6],
    pub(super) child: [u32; WIDTH],
    /// Number of used lanes.
    pub(super) len: u32,
}

impl Node {
    pub(super) const EMPTY: Node = Node {
        planes: [
            Lanes::splat(f32::INFINITY),
            Lanes::splat(f32::INFINITY),
            Lanes::splat(f32::INFINITY),
            Lanes::splat(f32::NEG_INFINITY),
            Lanes::splat(f32::NEG_INFINITY),
            Lanes::splat(f32::NEG_INFINITY),
        ],
        child: [0; WIDTH],
        len: 0,
    };

    fn set(&mut self, lane: usize, b: Box4, child: u32) {
        for axis in 0..3 {
            self.planes[axis].as_mut_array()[lane] = b.lo[axis];
            self.planes[axis + 3].as_mut_array()[lane] = b.hi[axis];
        }
        self.child[lane] = child;
    }

    fn child_bounds(&self, lane: usize) -> Aabb {
        let p = |i: usize| self.planes[i].as_array()[lane];
        Aabb::new(
            crate::math::Vec3::new(p(0), p(1), p(2)),
            crate::math::Vec3::new(p(3), p(4), p(5)),
        )
    }
}

/// Counters of one traversal; summed over a render by the caller.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct TraversalStats {
    /// Node boxes tested (eight per full node).
    pub node_visits: u64,
    /// Ray–primitive tests.
    pub intersection_tests: u64,
}

/// The node array. Leaves refer to ranges of the caller's primitive array, which the
/// caller stores in the order [`Bvh::build`] returns, so that a leaf's primitives sit
/// next to each other in memory, each leaf at the start of a block of [`SLOTS`].
#[derive(Clone, Debug, PartialEq)]
pub struct Bvh {
    /// Node 0 is the root.
    nodes: Vec<Node>,
    prim_count: usize,
    bounds: Aabb,
    /// Whether traversal fits in [`SMALL_STACK`] entries.
    small_stack: bool,
    /// Number of leaves.
    leaves: usize,
}

impl Bvh {
    /// Builds over the primitives' bounding boxes (primitive `i` has `bounds[i]`). Returns
    /// the tree and the leaf order: slot `k` of the reordered primitive array must hold
    /// primitive `order[k]`, or nothing for [`EMPTY_SLOT`] (the rest of a leaf's block,
    /// which no query visits). The result does not depend on the number of threads.
    pub fn build(bounds: &[Aabb], method: SplitMethod) -> (Self, Vec<u32>) {
        Self::build_for_cost(bounds, method, 1.0, LeafTest::OneByOne)
    }

    /// [`Bvh::build`] for primitives whose test costs `1 / traversal_cost` node visits: the
    /// SAH then stops splitting small nodes later for expensive primitives (a shape behind
    /// a transform) than for cheap ones (triangles), whose leaves may hold up to four.
    /// The SAH charges a leaf as `leaf_test` tests it.
    pub fn build_for_cost(
        bounds: &[Aabb],
        method: SplitMethod,
        traversal_cost: f32,
        leaf_test: LeafTest,
    ) -> (Self, Vec<u32>) {
        assert!(
            bounds.len() < MAX_PRIMS,
            "a BVH holds fewer than {MAX_PRIMS} primitives"
        );
        let mut refs: Vec<Ref> = bounds
            .par_iter()
            .with_min_len(4096)
            .enumerate()
            .map(|(i, b)| Ref::new(b, i as u32))
            .collect();
        let bin = build::build(&mut refs, method, traversal_cost, leaf_test);
        let sorted: Vec<u32> = refs.par_iter().with_min_len(4096).map(Ref::index).collect();
        let mut order = Vec::with_capacity(sorted.len() + sorted.len() / 2);
        let mut bvh = Bvh {
            nodes: Vec::with_capacity(bin.len() / 4 + 1),
            prim_count: bounds.len(),
            bounds: Aabb::EMPTY,
            small_stack: true,
            leaves: 0,
        };
        bvh.nodes.push(Node::EMPTY);
        if let Some(root) = bin.first() {
            bvh.bounds = root.bounds.to_aabb();
            if root.count > 0 {
                bvh.nodes[0].set(0, root.bounds, place_leaf(root, &sorted, &mut order));
                bvh.nodes[0].len = 1;
            } else {
                collapse(&bin, &sorted, 0, &mut bvh.nodes, &mut order, 0);
            }
        }
        bvh.small_stack = 7 * bvh.depth() < SMALL_STACK;
        bvh.leaves = bvh
            .nodes
            .iter()
            .map(|n| n.child[..n.len as usize].iter().filter(|&&c| c & LEAF != 0).count())
            .sum();
        (bvh, order)
    }

    /// Starts fetching the node of `child` (an interior child) into the cache, for a
    /// stacked child that is visited later: by then its lines have mostly arrived, where
    /// fetched at the visit they would stall it.
    #[inline(always)]
    fn prefetch(&self, child: u32) {
        #[cfg(target_arch = "x86_64")]
        if let Some(n) = self.nodes.get(child as usize) {
            use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
            let p = (n as *const Node).cast::<i8>();
            // SAFETY: prefetching has no effect on memory; every address is inside `n`.
            unsafe {
                for line in 0..std::mem::size_of::<Node>() / 64 {
                    _mm_prefetch::<_MM_HINT_T0>(p.add(64 * line));
                }
            }
        }
    }

    #[inline]
    pub(super) fn node(&self, i: usize) -> &Node {
        &self.nodes[i]
    }

    pub fn leaf_count(&self) -> usize {
        self.leaves
    }

    pub fn node_count(&self) -> usize {
        self.nodes.len()
    }

    /// Bytes its nodes hold.
    pub fn bytes(&self) -> usize {
        std::mem::size_of_val(self.nodes.as_slice())
    }

    pub fn bounds(&self) -> Aabb {
        self.bounds
    }

    /// Whether some leaf passes `leaf` (given its primitives) after its box and every box
    /// above it passed `keep`: a region whose tests reject what it cannot meet holds no
    /// primitive when this is false.
    pub fn any_leaf(&self, keep: impl Fn(&Aabb) -> bool, leaf: impl Fn(std::ops::Range<u32>) -> bool) -> bool {
        let mut stack = [0u32; SMALL_STACK];
        let mut sp = 1;
        while sp > 0 {
            sp -= 1;
            let n = &self.nodes[stack[sp] as usize];
            for lane in 0..n.len as usize {
                if !keep(&n.child_bounds(lane)) {
                    continue;
                }
                let child = n.child[lane];
                if child & LEAF != 0 {
                    if leaf(leaf_range(child)) {
                        return true;
                    }
                    continue;
                }
                // A stack too small for the tree answers "maybe".
                if sp == stack.len() {
                    return true;
                }
                stack[sp] = child;
                sp += 1;
            }
        }
        false
    }

    /// Depth of the deepest leaf in nodes (a root holding only leaves = 1).
    pub fn depth(&self) -> usize {
        fn rec(b: &Bvh, i: usize) -> usize {
            let n = &b.nodes[i];
            let below = n.child[..n.len as usize]
                .iter()
                .map(|&c| if c & LEAF != 0 { 0 } else { rec(b, c as usize) });
            1 + below.max().unwrap_or(0)
        }
        if self.prim_count == 0 {
            0
        } else {
            rec(self, 0)
        }
    }

    /// Closest hit: `test(prim, t_max)` returns the primitive's hit distance below `t_max`.
    /// Returns the winning distance and primitive.
    #[inline]
    pub fn closest<F>(&self, ray: &Ray, stats: &mut TraversalStats, mut test: F) -> Option<(f32, u32)>
    where
        F: FnMut(u32, f32) -> Option<f32>,
    {
        self.closest_leaf(ray, stats, |prims, mut t_max| {
            let mut best = None;
            for prim in prims {
                if let Some(t) = test(prim, t_max) {
                    t_max = t;
                    best = Some((t, prim));
                }
            }
            best
        })
    }

    /// Closest hit, a leaf at a time: `leaf(prims, t_max)` returns the nearest hit below
    /// `t_max` among the leaf's primitives (slots `prims`), its distance and slot.
    #[inline]
    pub fn closest_leaf<F>(&self, ray: &Ray, stats: &mut TraversalStats, leaf: F) -> Option<(f32, u32)>
    where
        F: FnMut(std::ops::Range<u32>, f32) -> Option<(f32, u32)>,
    {
        if self.small_stack {
            self.closest_with::<SMALL_STACK, F>(ray, stats, leaf)
        } else {
            self.closest_with::<STACK, F>(ray, stats, leaf)
        }
    }

    #[inline(always)]
    fn closest_with<const N: usize, F>(&self, ray: &Ray, stats: &mut TraversalStats, mut leaf: F) -> Option<(f32, u32)>
    where
        F: FnMut(std::ops::Range<u32>, f32) -> Option<(f32, u32)>,
    {
        let slab = SlabRay::new(ray);
        let mut t_max = ray.t_max;
        let mut best = None;
        // Counted locally: a store through `stats` per node would stay in the loop.
        let (mut visits, mut tests) = (0u64, 0u64);
        // Pending children and the distances at which the ray enters them.
        let mut stack = [(0u32, 0f32); N];
        let mut sp = 0;
        let mut cur = 0u32;
        loop {
            if cur & LEAF == 0 {
                let n = &self.nodes[cur as usize];
                visits += u64::from(n.len);
                let (mask, t_near) = slab.hit(n, t_max);
                if mask.count_ones() == 1 {
                    cur = n.child[mask.trailing_zeros() as usize];
                    continue;
                }
                if mask != 0 {
                    // Stack all hit children, farthest at the bottom, and go to the nearest.
                    let base = sp;
                    let t_near = t_near.to_array();
                    let mut m = mask;
                    while m != 0 {
                        let i = m.trailing_zeros() as usize;
                        m &= m - 1;
                        stack[sp] = (n.child[i], t_near[i]);
                        if n.child[i] & LEAF == 0 {
                            self.prefetch(n.child[i]);
                        }
                        sp += 1;
                    }
                    sort_farthest_first(&mut stack[base..sp]);
                    sp -= 1;
                    cur = stack[sp].0;
                    continue;
                }
            } else {
                let prims = leaf_range(cur);
                tests += prims.len() as u64;
                if let Some((t, prim)) = leaf(prims, t_max) {
                    t_max = t;
                    best = Some((t, prim));
                }
            }
            // Pop, skipping children that start beyond the closest hit so far.
            loop {
                if sp == 0 {
                    stats.node_visits += visits;
                    stats.intersection_tests += tests;
                    return best;
                }
                sp -= 1;
                if stack[sp].1 <= t_max {
                    cur = stack[sp].0;
                    break;
                }
            }
        }
    }

    /// Any hit (shadow rays): stops at the first primitive for which `test` returns true.
    #[inline]
    pub fn any<F>(&self, ray: &Ray, stats: &mut TraversalStats, mut test: F) -> bool
    where
        F: FnMut(u32, f32) -> bool,
    {
        self.any_leaf_hit(ray, stats, |mut prims, t_max| prims.any(|p| test(p, t_max)))
    }

    /// Any hit, a leaf at a time: stops at the first leaf for which `leaf(prims, t_max)`
    /// (the leaf's slots) returns true.
    #[inline]
    pub fn any_leaf_hit<F>(&self, ray: &Ray, stats: &mut TraversalStats, leaf: F) -> bool
    where
        F: FnMut(std::ops::Range<u32>, f32) -> bool,
    {
        if self.small_stack {
            self.any_with::<SMALL_STACK, F>(ray, stats, leaf)
        } else {
            self.any_with::<STACK, F>(ray, stats, leaf)
        }
    }

    #[inline(always)]
    fn any_with<const N: usize, F>(&self, ray: &Ray, stats: &mut TraversalStats, mut leaf: F) -> bool
    where
        F: FnMut(std::ops::Range<u32>, f32) -> bool,
    {
        let slab = SlabRay::new(ray);
        let (mut visits, mut tests) = (0u64, 0u64);
        let mut stack = [0u32; N];
        let mut sp = 0;
        let mut cur = 0u32;
        let hit = 'walk: loop {
            if cur & LEAF == 0 {
                let n = &self.nodes[cur as usize];
                visits += u64::from(n.len);
                let (mut mask, _) = slab.hit(n, ray.t_max);
                if mask != 0 {
                    cur = n.child[mask.trailing_zeros() as usize];
                    mask &= mask - 1;
                    while mask != 0 {
                        stack[sp] = n.child[mask.trailing_zeros() as usize];
                        sp += 1;
                        mask &= mask - 1;
                    }
                    continue;
                }
            } else {
                let prims = leaf_range(cur);
                tests += prims.len() as u64;
                if leaf(prims, ray.t_max) {
                    break 'walk true;
                }
            }
            if sp == 0 {
                break false;
            }
            sp -= 1;
            cur = stack[sp];
        };
        stats.node_visits += visits;
        stats.intersection_tests += tests;
        hit
    }
}

/// Fills node `at` from binary interior node `slot`: its two children are opened, widest
/// (largest surface, so most likely hit) first, until there are eight or only leaves. The
/// interior children get consecutive nodes, so that siblings sit next to each other, and
/// the leaves consecutive blocks of `order` (`sorted` is the binary tree's leaf order).
fn collapse(bin: &[BinNode], sorted: &[u32], slot: usize, nodes: &mut Vec<Node>, order: &mut Vec<u32>, at: usize) {
    let mut kids = [0; WIDTH];
    kids[..2].copy_from_slice(&[slot + 1, bin[slot].offset as usize]);
    let mut k = 2;
    while k < WIDTH {
        let area = |i: usize| bin[kids[i]].bounds.half_area();
        let Some(i) = (0..k)
            .filter(|&i| bin[kids[i]].count == 0)
            .max_by(|&a, &b| area(a).total_cmp(&area(b)))
        else {
            break;
        };
        let s = kids[i];
        kids[i] = s + 1;
        kids[k] = bin[s].offset as usize;
        k += 1;
    }
    nodes[at].len = k as u32;
    let mut interior = Vec::with_capacity(WIDTH);
    for (lane, &s) in kids[..k].iter().enumerate() {
        let b = &bin[s];
        let child = if b.count > 0 {
            place_leaf(b, sorted, order)
        } else {
            interior.push((nodes.len(), s));
            nodes.push(Node::EMPTY);
            (nodes.len() - 1) as u32
        };
        nodes[at].set(lane, b.bounds, child);
    }
    for (node, s) in interior {
        collapse(bin, sorted, s, nodes, order, node);
    }
}

/// Appends the primitives of binary leaf `b` to `order` as a new block (filled up with
/// [`EMPTY_SLOT`]) and returns its leaf reference.
fn place_leaf(b: &BinNode, sorted: &[u32], order: &mut Vec<u32>) -> u32 {
    let block = (order.len() / SLOTS) as u32;
    order.extend_from_slice(&sorted[b.offset as usize..(b.offset + b.count) as usize]);
    order.resize(order.len().next_multiple_of(SLOTS), EMPTY_SLOT);
    leaf_ref(block, b.count)
}

/// Insertion sort of a few stack entries by decreasing entry distance.
#[inline(always)]
fn sort_farthest_first(entries: &mut [(u32, f32)]) {
    for i in 1..entries.len() {
        let mut j = i;
        while j > 0 && entries[j - 1].1 < entries[j].1 {
            entries.swap(j - 1, j);
            j -= 1;
        }
    }
}

/// A ray set up for the 8-wide slab test: origin and reciprocal direction splatted per
/// axis, and per axis which plane the ray enters through (the min plane when the direction
/// is positive), so that each slab costs a subtract and a multiply and an inverted box
/// gives entry > exit.
struct SlabRay {
    org: [Lanes; 3],
    inv: [Lanes; 3],
    near: [usize; 3],
    far: [usize; 3],
}

impl SlabRay {
    #[inline(always)]
    fn new(ray: &Ray) -> SlabRay {
        let inv = ray.dir.recip();
        let near = |axis: usize| if inv[axis] < 0.0 { axis + 3 } else { axis };
        SlabRay {
            org: [
                Lanes::splat(ray.origin.x),
                Lanes::splat(ray.origin.y),
                Lanes::splat(ray.origin.z),
            ],
            inv: [Lanes::splat(inv.x), Lanes::splat(inv.y), Lanes::splat(inv.z)],
            near: [near(0), near(1), near(2)],
            far: [(near(0) + 3) % 6, (near(1) + 3) % 6, (near(2) + 3) % 6],
        }
    }

    /// The lanes whose box the ray crosses within `(0, t_max)`, and the entry distances.
    /// A NaN product (a ray in a box's plane) is replaced by the other operand of its
    /// min or max: `fast_min`/`fast_max` return the second one, as the SSE instructions do.
    #[inline(always)]
    fn hit(&self, n: &Node, t_max: f32) -> (u32, Lanes) {
        let t = |plane: usize, axis: usize| (n.planes[plane] - self.org[axis]) * self.inv[axis];
        let ([nx, ny, nz], [fx, fy, fz]) = (self.near, self.far);
        let t_near = t(nx, 0).fast_max(t(ny, 1)).fast_max(t(nz, 2).fast_max(Lanes::ZERO));
        let t_far = t(fx, 0)
            .fast_min(t(fy, 1))
            .fast_min(t(fz, 2).fast_min(Lanes::splat(t_max)));
        (t_near.simd_le(t_far).to_bitmask(), t_near)
    }
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use crate::math::Vec3;

    /// A region that overlaps some primitive's box always has a leaf; a region that
    /// overlaps none of the leaves' boxes has none.
    #[test]
    fn any_leaf_finds_every_region_that_holds_a_primitive() {
        let mut rng = crate::sampling::sampler::Rng::for_sample(1, 1, 2, 3);
        let mut v = || Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32());
        let boxes: Vec<Aabb> = (0..400)
            .map(|_| {
                let (c, h) = (v() * 20.0, v() * 0.3 + Vec3::splat(0.01));
                Aabb::new(c - h, c + h)
            })
            .collect();
        let (bvh, _) = Bvh::build(&boxes, SplitMethod::Sah);
        let overlap = |a: &Aabb, b: &Aabb| a.min.cmple(b.max).all() && b.min.cmple(a.max).all();
        let (mut found, mut none) = (0, 0);
        for _ in 0..2000 {
            let (c, h) = (v() * 24.0 - Vec3::splat(2.0), v() * 2.0);
            let region = Aabb::new(c - h, c + h);
            let some = bvh.any_leaf(|b| overlap(b, &region), |_| true);
            if boxes.iter().any(|b| overlap(b, &region)) {
                assert!(some, "region {region:?} holds a box but no leaf was found");
                found += 1;
            } else {
                none += !some as u32;
            }
        }
        assert!(
            found > 200 && none > 200,
            "{found} regions held a box, {none} had no leaf"
        );
        assert!(!bvh.any_leaf(|_| false, |_| true));
        assert!(!bvh.any_leaf(|_| true, |_| false));
    }

    /// Unit boxes on a grid; a ray must find the same nearest box as brute force.
    #[test]
    fn closest_and_any_agree_with_brute_force() {
        let mut boxes = Vec::new();
        let mut seed = 12345u32;
        let mut rnd = || {
            seed ^= seed << 13;
            seed ^= seed >> 17;
            seed ^= seed << 5;
            seed as f32 / u32::MAX as f32
        };
        for _ in 0..500 {
            let c = Vec3::new(rnd(), rnd(), rnd()) * 20.0;
            let h = Vec3::new(rnd(), rnd(), rnd()) * 0.5 + Vec3::splat(0.01);
            boxes.push(Aabb::new(c - h, c + h));
        }
        for method in [SplitMethod::Sah, SplitMethod::Median] {
            let (bvh, order) = Bvh::build(&boxes, method);
            let sorted: Vec<Aabb> = order.iter().map(|&i| slot_box(&boxes, i)).collect();
            for _ in 0..2000 {
                let o = Vec3::new(rnd(), rnd(), rnd()) * 30.0 - Vec3::splat(5.0);
                let d = (Vec3::new(rnd(), rnd(), rnd()) - Vec3::splat(0.5)).normalize();
                let ray = Ray::new(o, d);
                let inv = d.recip();
                let test = |p: u32, t_max: f32| sorted[p as usize].hit(o, inv, t_max).filter(|&t| t > 0.0);
                let brute = (0..sorted.len() as u32)
                    .filter(|&p| !sorted[p as usize].is_empty())
                    .filter_map(|p| test(p, f32::INFINITY).map(|t| (t, p)))
                    .min_by(|a, b| a.0.total_cmp(&b.0));
                let mut st = TraversalStats::default();
                let got = bvh.closest(&ray, &mut st, test);
                assert_eq!(got.map(|g| g.0), brute.map(|b| b.0), "{method:?}");
                assert_eq!(bvh.any(&ray, &mut st, |p, t| test(p, t).is_some()), brute.is_some());
            }
        }
    }

    /// The box of a slot of a tree's order: an empty box for an empty slot, which
    /// brute-force loops skip (`Aabb::hit` does not miss an empty box).
    pub(in crate::accel) fn slot_box(boxes: &[Aabb], i: u32) -> Aabb {
        if i == EMPTY_SLOT {
            Aabb::EMPTY
        } else {
            boxes[i as usize]
        }
    }

    #[test]
    fn empty_and_single() {
        let mut st = TraversalStats::default();
        let (bvh, _) = Bvh::build(&[], SplitMethod::Sah);
        assert!(bvh
            .closest(&Ray::new(Vec3::ZERO, Vec3::X), &mut st, |_, _| Some(1.0))
            .is_none());
        let (bvh, _) = Bvh::build(&[Aabb::new(Vec3::splat(-1.0), Vec3::ONE)], SplitMethod::Sah);
        assert_eq!(bvh.depth(), 1);
        assert_eq!(
            bvh.closest(&Ray::new(Vec3::new(-5.0, 0.0, 0.0), Vec3::X), &mut st, |_, _| Some(4.0)),
            Some((4.0, 0))
        );
    }

    /// The same boxes give the same tree on 1, 2 and 3 threads; every primitive lands in
    /// exactly one leaf, leaves stay within `MAX_LEAF` and each starts a block whose other
    /// slots are empty.
    #[test]
    fn deterministic_and_complete() {
        let mut seed = 777u32;
        let mut rnd = || {
            seed ^= seed << 13;
            seed ^= seed >> 17;
            seed ^= seed << 5;
            seed as f32 / u32::MAX as f32
        };
        let boxes: Vec<Aabb> = (0..30_000)
            .map(|_| {
                let c = Vec3::new(rnd(), rnd(), rnd()) * 100.0;
                Aabb::new(c, c + Vec3::new(rnd(), rnd(), rnd()))
            })
            .collect();
        for method in [SplitMethod::Sah, SplitMethod::Median] {
            let on = |threads: usize| {
                rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .unwrap()
                    .install(|| Bvh::build(&boxes, method))
            };
            let (one, order) = on(1);
            assert_eq!(on(2), (one.clone(), order.clone()));
            assert_eq!(on(3), (one.clone(), order.clone()));
            let mut seen: Vec<u32> = order.iter().copied().filter(|&p| p != EMPTY_SLOT).collect();
            seen.sort_unstable();
            assert!(seen.iter().enumerate().all(|(i, &p)| p == i as u32));
            assert_eq!(order.len() % SLOTS, 0);
            let mut covered = vec![0u32; boxes.len()];
            let mut filled = vec![false; order.len()];
            for n in &one.nodes {
                for (lane, &c) in n.child[..n.len as usize].iter().enumerate() {
                    if c & LEAF != 0 {
                        assert!(leaf_range(c).len() <= MAX_LEAF);
                        assert_eq!(leaf_range(c).start as usize % SLOTS, 0);
                        for p in leaf_range(c) {
                            filled[p as usize] = true;
                            covered[order[p as usize] as usize] += 1;
                            let b = boxes[order[p as usize] as usize];
                            assert_eq!(
                                n.child_bounds(lane).union(b),
                                n.child_bounds(lane),
                                "leaf box contains its primitives"
                            );
                        }
                    }
                }
            }
            assert!(covered.iter().all(|&c| c == 1));
            assert!(filled.iter().zip(&order).all(|(&f, &p)| f == (p != EMPTY_SLOT)));
            assert!(one.depth() < 40, "{method:?}: depth {}", one.depth());
        }
    }

    #[test]
    fn identical_centroids_do_not_recurse_forever() {
        let boxes = vec![Aabb::new(Vec3::ZERO, Vec3::ONE); 1000];
        let (bvh, order) = Bvh::build(&boxes, SplitMethod::Sah);
        assert!(bvh.depth() < STACK);
        assert_eq!(order.iter().filter(|&&p| p != EMPTY_SLOT).count(), 1000);
    }
}
