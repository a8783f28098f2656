//! A bounding volume hierarchy over anything with a bounding box.
//!
//! Built top-down (binned SAH, or the report's median split for comparison) straight into a
//! flat depth-first array: a node's first child is the next node, only the second child's
//! index is stored. Traversal is iterative with a small fixed stack and visits the nearer
//! child first.

use crate::math::{Aabb, Ray, Vec3};

/// How the builder chooses splits.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SplitMethod {
    /// Surface area heuristic evaluated over 16 centroid bins per axis.
    Sah,
    /// Median of the centroids along the largest axis (the original report's method).
    Median,
}

/// A flattened node, 32 bytes.
#[derive(Clone, Copy, Debug)]
#[repr(C)]
pub struct Node {
    min: [f32; 3],
    /// Interior: index of the second child. Leaf: first primitive in `Bvh::order`.
    offset: u32,
    max: [f32; 3],
    /// Number of primitives; 0 marks an interior node.
    count: u32,
}

impl Node {
    #[inline]
    fn bounds(&self) -> Aabb {
        Aabb::new(Vec3::from(self.min), Vec3::from(self.max))
    }
}

/// Counters of one traversal; summed over a render by the caller.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct TraversalStats {
    pub node_visits: u64,
    pub intersection_tests: u64,
}

/// The node array. Leaves refer to ranges of the caller's primitive array, which the
/// caller stores in the order [`Bvh::build`] returns, so that a leaf's primitives sit
/// next to each other in memory.
#[derive(Clone, Debug)]
pub struct Bvh {
    nodes: Vec<Node>,
    prim_count: usize,
}

const BINS: usize = 16;
const MAX_LEAF: usize = 4;
const STACK: usize = 64;

struct BuildRef {
    bounds: Aabb,
    centroid: Vec3,
    index: u32,
}

impl Bvh {
    /// Builds over the primitives' bounding boxes (primitive `i` has `bounds[i]`). Returns
    /// the tree and the leaf order: position `k` of the reordered primitive array must hold
    /// primitive `order[k]`.
    pub fn build(bounds: &[Aabb], method: SplitMethod) -> (Self, Vec<u32>) {
        let mut refs: Vec<BuildRef> = bounds
            .iter()
            .enumerate()
            .map(|(i, b)| BuildRef { bounds: *b, centroid: b.centroid(), index: i as u32 })
            .collect();
        let mut bvh = Bvh { nodes: Vec::with_capacity(2 * bounds.len().max(1)), prim_count: bounds.len() };
        let mut order = Vec::with_capacity(bounds.len());
        if refs.is_empty() {
            // An empty leaf whose inverted box no ray can hit.
            bvh.nodes.push(Node { min: [f32::INFINITY; 3], offset: 0, max: [f32::NEG_INFINITY; 3], count: 0 });
            return (bvh, order);
        }
        bvh.build_node(&mut refs, method, 0, &mut order);
        (bvh, order)
    }

    pub fn node_count(&self) -> usize {
        self.nodes.len()
    }

    pub fn bounds(&self) -> Aabb {
        self.nodes[0].bounds()
    }

    /// Depth of the deepest leaf (root = 1).
    pub fn depth(&self) -> usize {
        fn rec(b: &Bvh, i: usize) -> usize {
            let n = &b.nodes[i];
            if n.count > 0 {
                1
            } else {
                1 + rec(b, i + 1).max(rec(b, n.offset as usize))
            }
        }
        if self.prim_count == 0 {
            0
        } else {
            rec(self, 0)
        }
    }

    fn build_node(&mut self, refs: &mut [BuildRef], method: SplitMethod, depth: usize, order: &mut Vec<u32>) {
        let bounds = refs.iter().fold(Aabb::EMPTY, |b, r| b.union(r.bounds));
        let index = self.nodes.len();
        self.nodes.push(Node { min: bounds.min.into(), offset: 0, max: bounds.max.into(), count: 0 });

        let split = if refs.len() <= 1 || depth >= STACK - 2 {
            None
        } else {
            match method {
                SplitMethod::Sah => sah_split(refs, &bounds),
                SplitMethod::Median => median_split(refs),
            }
        };
        match split {
            None => {
                self.nodes[index].offset = order.len() as u32;
                self.nodes[index].count = refs.len() as u32;
                order.extend(refs.iter().map(|r| r.index));
            }
            Some(mid) => {
                let (left, right) = refs.split_at_mut(mid);
                self.build_node(left, method, depth + 1, order);
                self.nodes[index].offset = self.nodes.len() as u32;
                self.build_node(right, method, depth + 1, order);
            }
        }
    }

    /// Closest hit: `test(prim, t_max)` returns the primitive's hit distance below `t_max`.
    /// Returns the winning distance and primitive.
    #[inline]
    pub fn closest<F>(&self, ray: &Ray, stats: &mut TraversalStats, mut test: F) -> Option<(f32, u32)>
    where
        F: FnMut(u32, f32) -> Option<f32>,
    {
        let inv = ray.dir.recip();
        let mut t_max = ray.t_max;
        let mut best = None;
        let mut stack = [0u32; STACK];
        let mut sp = 0;
        stats.node_visits += 1;
        if self.prim_count == 0 || self.nodes[0].bounds().hit(ray.origin, inv, t_max).is_none() {
            return None;
        }
        let mut node = 0usize;
        loop {
            let n = &self.nodes[node];
            if n.count > 0 {
                for prim in n.offset..n.offset + n.count {
                    stats.intersection_tests += 1;
                    if let Some(t) = test(prim, t_max) {
                        t_max = t;
                        best = Some((t, prim));
                    }
                }
            } else {
                let (a, b) = (node + 1, n.offset as usize);
                stats.node_visits += 2;
                let ta = self.nodes[a].bounds().hit(ray.origin, inv, t_max);
                let tb = self.nodes[b].bounds().hit(ray.origin, inv, t_max);
                match (ta, tb) {
                    (Some(ta), Some(tb)) => {
                        let (near, far) = if ta <= tb { (a, b) } else { (b, a) };
                        stack[sp] = far as u32;
                        sp += 1;
                        node = near;
                        continue;
                    }
                    (Some(_), None) => {
                        node = a;
                        continue;
                    }
                    (None, Some(_)) => {
                        node = b;
                        continue;
                    }
                    (None, None) => {}
                }
            }
            // Pop, skipping nodes that a closer hit has made unreachable.
            loop {
                if sp == 0 {
                    return best;
                }
                sp -= 1;
                let candidate = stack[sp] as usize;
                if self.nodes[candidate].bounds().hit(ray.origin, inv, t_max).is_some() {
                    node = candidate;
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
        let inv = ray.dir.recip();
        let mut stack = [0u32; STACK];
        let mut sp = usize::from(self.prim_count > 0);
        while sp > 0 {
            sp -= 1;
            let n = &self.nodes[stack[sp] as usize];
            stats.node_visits += 1;
            if n.bounds().hit(ray.origin, inv, ray.t_max).is_none() {
                continue;
            }
            if n.count > 0 {
                for prim in n.offset..n.offset + n.count {
                    stats.intersection_tests += 1;
                    if test(prim, ray.t_max) {
                        return true;
                    }
                }
            } else {
                let idx = stack[sp];
                stack[sp] = n.offset;
                stack[sp + 1] = idx + 1;
                sp += 2;
            }
        }
        false
    }
}

/// Binned SAH. Returns the partition point, or `None` when a leaf is cheaper.
fn sah_split(refs: &mut [BuildRef], bounds: &Aabb) -> Option<usize> {
    let cb = refs.iter().fold(Aabb::EMPTY, |b, r| b.grow(r.centroid));
    let extent = cb.extent();
    let mut best: Option<(f32, usize, usize)> = None; // (cost, axis, bin boundary)
    for axis in 0..3 {
        if extent[axis] <= 0.0 {
            continue;
        }
        let scale = BINS as f32 / extent[axis];
        let bin_of = |c: Vec3| (((c[axis] - cb.min[axis]) * scale) as usize).min(BINS - 1);
        let mut counts = [0usize; BINS];
        let mut boxes = [Aabb::EMPTY; BINS];
        for r in refs.iter() {
            let b = bin_of(r.centroid);
            counts[b] += 1;
            boxes[b] = boxes[b].union(r.bounds);
        }
        // Sweep from the right to get the area and count of every right-hand side.
        let mut right_area = [0.0f32; BINS];
        let mut right_count = [0usize; BINS];
        let (mut acc_box, mut acc_n) = (Aabb::EMPTY, 0);
        for i in (1..BINS).rev() {
            acc_box = acc_box.union(boxes[i]);
            acc_n += counts[i];
            right_area[i] = acc_box.half_area();
            right_count[i] = acc_n;
        }
        let (mut left_box, mut left_n) = (Aabb::EMPTY, 0);
        for i in 1..BINS {
            left_box = left_box.union(boxes[i - 1]);
            left_n += counts[i - 1];
            if left_n == 0 || right_count[i] == 0 {
                continue;
            }
            let cost = left_box.half_area() * left_n as f32 + right_area[i] * right_count[i] as f32;
            if best.is_none_or(|(c, _, _)| cost < c) {
                best = Some((cost, axis, i));
            }
        }
    }
    let parent_area = bounds.half_area();
    let leaf_cost = refs.len() as f32;
    let Some((cost, axis, boundary)) = best else {
        // All centroids coincide: split the list in half if it is too long for a leaf.
        return (refs.len() > MAX_LEAF).then_some(refs.len() / 2);
    };
    // Traversal costs about one intersection test in these units.
    let split_cost = 1.0 + if parent_area > 0.0 { cost / parent_area } else { leaf_cost };
    if refs.len() <= MAX_LEAF && split_cost >= leaf_cost {
        return None;
    }
    let scale = BINS as f32 / extent[axis];
    let mid = partition(refs, |r| ((((r.centroid[axis] - cb.min[axis]) * scale) as usize).min(BINS - 1)) < boundary);
    Some(mid)
}

fn median_split(refs: &mut [BuildRef]) -> Option<usize> {
    if refs.len() <= MAX_LEAF {
        return None;
    }
    let cb = refs.iter().fold(Aabb::EMPTY, |b, r| b.grow(r.centroid));
    let axis = cb.largest_axis();
    let mid = refs.len() / 2;
    refs.select_nth_unstable_by(mid, |a, b| a.centroid[axis].total_cmp(&b.centroid[axis]));
    Some(mid)
}

/// In-place partition; returns the number of elements for which `pred` holds.
fn partition<T>(v: &mut [T], pred: impl Fn(&T) -> bool) -> usize {
    let mut i = 0;
    for j in 0..v.len() {
        if pred(&v[j]) {
            v.swap(i, j);
            i += 1;
        }
    }
    i
}

#[cfg(test)]
mod tests {
    use super::*;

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
            let sorted: Vec<Aabb> = order.iter().map(|&i| boxes[i as usize]).collect();
            for _ in 0..2000 {
                let o = Vec3::new(rnd(), rnd(), rnd()) * 30.0 - Vec3::splat(5.0);
                let d = (Vec3::new(rnd(), rnd(), rnd()) - Vec3::splat(0.5)).normalize();
                let ray = Ray::new(o, d);
                let inv = d.recip();
                let test = |p: u32, t_max: f32| sorted[p as usize].hit(o, inv, t_max).filter(|&t| t > 0.0);
                let brute = (0..sorted.len() as u32).filter_map(|p| test(p, f32::INFINITY).map(|t| (t, p))).min_by(|a, b| a.0.total_cmp(&b.0));
                let mut st = TraversalStats::default();
                let got = bvh.closest(&ray, &mut st, test);
                assert_eq!(got.map(|g| g.0), brute.map(|b| b.0), "{method:?}");
                assert_eq!(bvh.any(&ray, &mut st, |p, t| test(p, t).is_some()), brute.is_some());
            }
        }
    }

    #[test]
    fn empty_and_single() {
        let mut st = TraversalStats::default();
        let (bvh, _) = Bvh::build(&[], SplitMethod::Sah);
        assert!(bvh.closest(&Ray::new(Vec3::ZERO, Vec3::X), &mut st, |_, _| Some(1.0)).is_none());
        let (bvh, _) = Bvh::build(&[Aabb::new(Vec3::splat(-1.0), Vec3::ONE)], SplitMethod::Sah);
        assert_eq!(bvh.depth(), 1);
        assert_eq!(bvh.closest(&Ray::new(Vec3::new(-5.0, 0.0, 0.0), Vec3::X), &mut st, |_, _| Some(4.0)), Some((4.0, 0)));
    }

    #[test]
    fn identical_centroids_do_not_recurse_forever() {
        let boxes = vec![Aabb::new(Vec3::ZERO, Vec3::ONE); 1000];
        let (bvh, order) = Bvh::build(&boxes, SplitMethod::Sah);
        assert!(bvh.depth() < STACK);
        assert_eq!(order.len(), 1000);
    }
}
