//! Closest and any hits of many rays at once, for rays that go the same way (the camera
//! rays of a tile, its shadow rays towards one light): the tree is walked once for all of
//! them with interval arithmetic, which leaves the few leaves that any of them can reach,
//! and then each leaf's box is tested against all the rays in a vectorised loop and its
//! primitives against those that cross it (16 at a time where the shape has a many-ray
//! test, `shape::lanes`). The results are exactly those of [`Bvh::closest`] and
//! [`Bvh::any`] (the same primitive tests on the same rays); what is saved is every ray
//! walking the tree on its own.

use super::bvh::SLOTS;
use super::bvh::{leaf_range, Bvh, Lanes, Node, TraversalStats, LEAF};
use super::{Accel, Primitive};
use crate::math::Ray;
use crate::shape::RayArrays;

/// Most leaves a set of rays may share before [`Bvh::closest_coherent`] gives up and
/// traverses ray by ray (scattered rays, or a tile that sees many small triangles).
const MAX_LEAVES: usize = 128;

/// A leaf crossed by fewer than one in this many rays of a set has its primitives tested
/// ray by ray rather than by a many-ray test over the whole set.
const SPARSE_FRACTION: u64 = 4;

/// [`RayLanes::best`] of a ray that has hit nothing.
const NO_HIT: u32 = u32::MAX;

/// Fewest rays of one octant of directions that [`Bvh::closest_coherent`] walks together
/// when it splits a set of rays that go every way.
const OCTANT_MIN: usize = 8;

/// Bounds on a set of rays: a box around their origins and, per axis, the range of their
/// inverse directions, so that one interval product bounds where all of them cross a
/// plane. An axis along which the directions change sign (or are zero) bounds nothing.
struct RayInterval {
    /// No rays at all.
    empty: bool,
    org: [(f32, f32); 3],
    inv: [Option<(f32, f32)>; 3],
    t_max: f32,
}

impl RayInterval {
    /// The bounds of the rays held in `lanes`.
    fn new(lanes: &RayLanes) -> RayInterval {
        let lo = |v: &[f32]| reduce(v, f32::INFINITY, |a, b| if a < b { a } else { b });
        let hi = |v: &[f32]| reduce(v, f32::NEG_INFINITY, |a, b| if a > b { a } else { b });
        let n = lanes.n;
        let org = |k: usize| (lo(&lanes.org[k][..n]), hi(&lanes.org[k][..n]));
        // The inverse directions of an axis bound something only when they all have the
        // same sign (then 1/d is monotonic between them); an infinite one means d = 0.
        let inv = |k: usize| {
            let (a, b) = (lo(&lanes.inv[k][..n]), hi(&lanes.inv[k][..n]));
            (a.is_finite() && b.is_finite() && (a > 0.0 || b < 0.0)).then_some((a, b))
        };
        RayInterval {
            empty: n == 0,
            org: [org(0), org(1), org(2)],
            inv: [inv(0), inv(1), inv(2)],
            t_max: hi(&lanes.t_max[..n]),
        }
    }

    /// Which direction components are negative, when every axis has one sign for all the
    /// rays.
    fn signs(&self) -> Option<[bool; 3]> {
        let [x, y, z] = self.inv;
        Some([x?.1 < 0.0, y?.1 < 0.0, z?.1 < 0.0])
    }

    /// Whether the directions bound where the rays go along some axis.
    fn bounds_directions(&self) -> bool {
        self.inv.iter().any(Option::is_some)
    }

    /// For each of the node's boxes: a lower bound on the distance at which any of the
    /// rays enters it, and whether some ray may cross it within `(0, t_max)`.
    fn cull(&self, n: &Node) -> (u32, Lanes) {
        let mut enter = Lanes::ZERO;
        let mut exit = Lanes::splat(self.t_max);
        for k in 0..3 {
            let Some((i0, i1)) = self.inv[k] else { continue };
            let (o0, o1) = self.org[k];
            let (i0, i1) = (Lanes::splat(i0), Lanes::splat(i1));
            // (plane − origin) · inverse direction over both intervals.
            let span = |plane: Lanes| {
                let (a, b) = (plane - Lanes::splat(o1), plane - Lanes::splat(o0));
                let (p, q, r, s) = (a * i0, a * i1, b * i0, b * i1);
                (
                    p.fast_min(q).fast_min(r.fast_min(s)),
                    p.fast_max(q).fast_max(r.fast_max(s)),
                )
            };
            let (lo_a, hi_a) = span(n.planes[k]);
            let (lo_b, hi_b) = span(n.planes[k + 3]);
            // Rays enter a slab at its nearer plane and leave at the farther one.
            enter = enter.fast_max(lo_a.fast_min(lo_b));
            exit = exit.fast_min(hi_a.fast_max(hi_b));
        }
        // `!(enter > exit)` keeps a box whose bounds came out NaN.
        let lanes = (1u32 << n.len) - 1;
        (!enter.simd_gt(exit).to_bitmask() & lanes, enter)
    }
}

/// Folds `v` with `f` (min or max) in 16 independent lanes, which the compiler keeps in
/// vector registers; one running value would be a chain of dependent compares as long as
/// the slice, and took a sixth of a normals render.
#[inline]
fn reduce(v: &[f32], init: f32, f: impl Fn(f32, f32) -> f32) -> f32 {
    let mut acc = [init; 16];
    let chunks = v.chunks_exact(16);
    let rest = chunks.remainder();
    for c in chunks {
        for (a, &x) in acc.iter_mut().zip(c) {
            *a = f(*a, x);
        }
    }
    let m = rest.iter().fold(init, |m, &x| f(m, x));
    acc.iter().fold(m, |m, &x| f(m, x))
}

/// A leaf that some ray of the set may reach: its box, its child reference and a lower
/// bound on where the rays enter it.
#[derive(Clone, Copy, Debug, Default)]
struct SharedLeaf {
    lo: [f32; 3],
    hi: [f32; 3],
    child: u32,
    enter: f32,
}

/// The rays of one query split by component, so that testing all of them against one
/// box is a loop the compiler vectorises; kept by the caller between queries.
#[derive(Clone, Debug, Default)]
pub struct RayLanes {
    /// How many rays are loaded: the buffers below keep the length of the largest query
    /// so far, so that loading a larger query after a smaller one fills nothing twice.
    n: usize,
    org: [Vec<f32>; 3],
    dir: [Vec<f32>; 3],
    inv: [Vec<f32>; 3],
    t_max: Vec<f32>,
    crosses: Vec<bool>,
    /// The indices of the rays marked in `crosses`, for the leaves whose primitives are
    /// tested ray by ray ([`RayLanes::list_crossing`]).
    crossing: Vec<u32>,
    /// The primitive each ray hits so far ([`NO_HIT`] for none); its distance is then the
    /// ray's `t_max`.
    best: Vec<u32>,
    /// Hit distances of the last many-ray primitive test.
    t: Vec<f32>,
    /// The leaves the rays share, nearest first.
    leaves: Vec<SharedLeaf>,
    split: OctantSplit,
}

/// The rays of a query sorted by the octant of their directions: their indices, a copy of
/// one octant's rays, and its results.
#[derive(Clone, Debug, Default)]
struct OctantSplit {
    ids: Vec<u32>,
    rays: Vec<Ray>,
    out: Vec<Option<(f32, u32)>>,
}

impl RayLanes {
    fn load(&mut self, rays: &[Ray]) {
        let n = rays.len();
        self.n = n;
        // Grown, never shrunk: every lane below `n` is written here (or, for `crosses` and
        // `t`, by the test that reads it) before anything reads it, so a fill on each load
        // would be wasted stores (measured in bench/RESULTS.md).
        if self.t_max.len() < n {
            for v in self.org.iter_mut().chain(&mut self.dir).chain(&mut self.inv) {
                v.resize(n, 0.0);
            }
            self.t_max.resize(n, 0.0);
            self.crosses.resize(n, false);
            self.crossing.resize(n, 0);
            self.best.resize(n, NO_HIT);
            self.t.resize(n, f32::INFINITY);
        }
        // One pass over the rays (their fields are strided), then one vectorised pass for
        // the inverse directions.
        let [ox, oy, oz] = &mut self.org;
        let [dx, dy, dz] = &mut self.dir;
        let (ox, oy, oz, dx, dy, dz) = (
            &mut ox[..n],
            &mut oy[..n],
            &mut oz[..n],
            &mut dx[..n],
            &mut dy[..n],
            &mut dz[..n],
        );
        let t_max = &mut self.t_max[..n];
        for (i, r) in rays.iter().enumerate() {
            (ox[i], oy[i], oz[i]) = (r.origin.x, r.origin.y, r.origin.z);
            (dx[i], dy[i], dz[i]) = (r.dir.x, r.dir.y, r.dir.z);
            t_max[i] = r.t_max;
        }
        for (inv, dir) in self.inv.iter_mut().zip(&self.dir) {
            for (v, &d) in inv[..n].iter_mut().zip(&dir[..n]) {
                *v = 1.0 / d;
            }
        }
        self.best[..n].fill(NO_HIT);
    }

    /// The indices of the rays that cross the current leaf, in order, in the first
    /// entries of `crossing`; returns how many. Which rays cross is as good as random, and
    /// a loop over all the rays that skipped the others mispredicted its branch on a good
    /// share of them, once for each primitive of the leaf; here the flags become one bit
    /// mask per 64 rays, and only the set bits are visited.
    fn list_crossing(&mut self) -> usize {
        let n = self.n;
        let (crosses, crossing) = (&self.crosses[..n], &mut self.crossing[..n]);
        let mut k = 0;
        for (c, flags) in crosses.chunks(64).enumerate() {
            let mut mask = flags.iter().enumerate().fold(0u64, |m, (j, &f)| m | (f as u64) << j);
            while mask != 0 {
                crossing[k] = (c * 64) as u32 + mask.trailing_zeros();
                k += 1;
                mask &= mask - 1;
            }
        }
        k
    }

    /// The rays that cross the current leaf, for a many-ray primitive test.
    fn arrays(&self) -> RayArrays<'_> {
        let n = self.n;
        let [ox, oy, oz] = &self.org;
        let [dx, dy, dz] = &self.dir;
        RayArrays {
            org: [&ox[..n], &oy[..n], &oz[..n]],
            dir: [&dx[..n], &dy[..n], &dz[..n]],
            t_max: &self.t_max[..n],
            active: &self.crosses[..n],
        }
    }

    /// Marks in `crosses` the rays that cross the box within `(0, t_max)`: the slab test
    /// of [`Bvh::closest`], ray by ray. Returns how many do.
    ///
    /// With `negative`, every ray's direction has that sign pattern (see
    /// [`RayInterval::signs`]), so each axis's nearer plane is known for all of them and
    /// the per-ray ordering of the two slab distances is left out: along a positive
    /// direction `(lo − o)/d ≤ (hi − o)/d` exactly (rounding is monotonic), so the result
    /// is the same.
    fn cross(&mut self, leaf: &SharedLeaf, negative: Option<[bool; 3]>) -> usize {
        match negative {
            Some(neg) => {
                let (mut near, mut far) = (leaf.lo, leaf.hi);
                for k in 0..3 {
                    if neg[k] {
                        (near[k], far[k]) = (far[k], near[k]);
                    }
                }
                self.cross_with::<true>(near, far)
            }
            None => self.cross_with::<false>(leaf.lo, leaf.hi),
        }
    }

    /// [`RayLanes::cross`] of the planes `a`, `b` of each axis: ordered per ray, or with
    /// `ORDERED`, `a` the nearer for every ray.
    #[inline(always)]
    fn cross_with<const ORDERED: bool>(&mut self, a: [f32; 3], b: [f32; 3]) -> usize {
        // `if` rather than `f32::min`: no NaN handling, so this compiles to packed min/max.
        let min = |a: f32, b: f32| if a < b { a } else { b };
        let max = |a: f32, b: f32| if a > b { a } else { b };
        let order = |t0: f32, t1: f32| if ORDERED { (t0, t1) } else { (min(t0, t1), max(t0, t1)) };
        let [ox, oy, oz] = &self.org;
        let [ix, iy, iz] = &self.inv;
        let n = self.n;
        let (ox, oy, oz, ix, iy, iz) = (&ox[..n], &oy[..n], &oz[..n], &ix[..n], &iy[..n], &iz[..n]);
        let crosses = &mut self.crosses[..n];
        let t_max = &self.t_max[..n];
        for i in 0..n {
            let (x0, x1) = order((a[0] - ox[i]) * ix[i], (b[0] - ox[i]) * ix[i]);
            let (y0, y1) = order((a[1] - oy[i]) * iy[i], (b[1] - oy[i]) * iy[i]);
            let (z0, z1) = order((a[2] - oz[i]) * iz[i], (b[2] - oz[i]) * iz[i]);
            let near = max(max(x0, y0), max(z0, 0.0));
            let far = min(min(x1, y1), min(z1, t_max[i]));
            crosses[i] = near <= far;
        }
        // Counted in a loop of its own: inside the one above it kept that from vectorising.
        crosses.iter().map(|&c| c as u32).sum::<u32>() as usize
    }
}

/// How [`Bvh::closest_coherent`] and [`Bvh::any_coherent`] test primitives.
pub trait PrimitiveTests {
    /// Ray `i` against primitive `prim`: its hit distance below `t_max`.
    fn one(&mut self, i: usize, prim: u32, t_max: f32) -> Option<f32>;

    /// All the `rays.active` rays against `prim` at once: sets `t[i]` to ray `i`'s hit
    /// distance below `rays.t_max[i]` or to infinity, exactly as [`PrimitiveTests::one`]
    /// would. Returns false for primitives without such a test.
    fn all(&mut self, prim: u32, rays: &RayArrays, t: &mut [f32]) -> bool;

    /// Whether primitive `prim` blocks ray `i` below `t_max` (any hit).
    fn any(&mut self, i: usize, prim: u32, t_max: f32) -> bool {
        self.one(i, prim, t_max).is_some()
    }

    /// Ray `i` against the leaf slots `prims`, for a ray that traverses on its own: the
    /// nearest hit below `t_max`, its distance and slot. By default slot by slot with
    /// [`PrimitiveTests::one`].
    fn leaf(&mut self, i: usize, prims: std::ops::Range<u32>, mut t_max: f32) -> Option<(f32, u32)> {
        let mut best = None;
        for prim in prims {
            if let Some(t) = self.one(i, prim, t_max) {
                t_max = t;
                best = Some((t, prim));
            }
        }
        best
    }

    /// Whether something among the leaf slots `prims` blocks ray `i` below `t_max`, for a
    /// ray that traverses on its own. By default slot by slot with [`PrimitiveTests::any`].
    fn leaf_any(&mut self, i: usize, mut prims: std::ops::Range<u32>, t_max: f32) -> bool {
        prims.any(|prim| self.any(i, prim, t_max))
    }

    /// [`PrimitiveTests::all`] of the rays `ids` only: sets `t[i]` for `i` in `ids` to ray
    /// `i`'s hit distance, where it is below `rays.t_max[i]`, or to something at or above
    /// that (infinity for no hit). False for primitives without such a test.
    fn listed(&mut self, _prim: u32, _rays: &RayArrays, _ids: &[u32], _t: &mut [f32]) -> bool {
        false
    }

    /// Which of the leaf slots `first..first + 4` one 4-lane test covers (bit `k` for
    /// slot `first + k`): the leaf's triangles, which [`PrimitiveTests::block`] then tests
    /// ray by ray. None by default.
    fn block_lanes(&mut self, _first: u32) -> u32 {
        0
    }

    /// Ray `i` against the slots `lanes` of the leaf at `first` in one 4-lane test: the
    /// nearest hit below `t_max`, its distance and slot, the same as
    /// [`PrimitiveTests::one`] slot by slot.
    fn block(&mut self, _i: usize, _first: u32, _lanes: u32, _t_max: f32) -> Option<(f32, u32)> {
        None
    }
}

impl Bvh {
    /// The closest hit of every ray (`out[i]` for `rays[i]`), as [`Bvh::closest`] would
    /// find it with `tests.one` as its test.
    pub fn closest_coherent<T: PrimitiveTests>(
        &self,
        rays: &[Ray],
        stats: &mut TraversalStats,
        lanes: &mut RayLanes,
        out: &mut Vec<Option<(f32, u32)>>,
        tests: &mut T,
    ) {
        self.coherent::<T, false>(rays, stats, lanes, out, tests);
    }

    /// Whether each ray is blocked (`out[i]` for `rays[i]`), as [`Bvh::any`] would find
    /// with `tests.any` as its test.
    pub fn any_coherent<T: PrimitiveTests>(
        &self,
        rays: &[Ray],
        stats: &mut TraversalStats,
        lanes: &mut RayLanes,
        found: &mut Vec<Option<(f32, u32)>>,
        out: &mut Vec<bool>,
        tests: &mut T,
    ) {
        self.coherent::<T, true>(rays, stats, lanes, found, tests);
        out.clear();
        out.extend(found.iter().map(Option::is_some));
    }

    /// Both queries: with `ANY`, a ray stops at its first hit (its `t_max` becomes −∞, so
    /// that no further box is crossed), and `out[i]` is that hit rather than the closest.
    fn coherent<T: PrimitiveTests, const ANY: bool>(
        &self,
        rays: &[Ray],
        stats: &mut TraversalStats,
        lanes: &mut RayLanes,
        out: &mut Vec<Option<(f32, u32)>>,
        tests: &mut T,
    ) {
        lanes.load(rays);
        let bounds = RayInterval::new(lanes);
        // Rays whose directions change sign on every axis bound nothing but their length.
        // In a tree of more leaves than a walk may share they are split by octant; a small
        // tree is walked whole, like brute force with vectorised tests (splitting there too
        // slowed the path tracer down: bench/RESULTS.md).
        if !bounds.bounds_directions() && self.leaf_count() > MAX_LEAVES && rays.len() >= 2 * OCTANT_MIN {
            self.by_octant::<T, ANY>(rays, stats, lanes, out, tests);
            return;
        }
        self.walk::<T, ANY>(rays, None, &bounds, stats, lanes, out, tests);
    }

    /// [`Bvh::coherent`] of rays that go every way (reflections off differently turned
    /// faces): each octant of directions is bounded, so its rays are walked together, and
    /// octants with too few rays to share a walk go ray by ray.
    fn by_octant<T: PrimitiveTests, const ANY: bool>(
        &self,
        rays: &[Ray],
        stats: &mut TraversalStats,
        lanes: &mut RayLanes,
        out: &mut Vec<Option<(f32, u32)>>,
        tests: &mut T,
    ) {
        let octant =
            |r: &Ray| (r.dir.x < 0.0) as usize | ((r.dir.y < 0.0) as usize) << 1 | ((r.dir.z < 0.0) as usize) << 2;
        let mut start = [0usize; 9];
        for r in rays {
            start[octant(r) + 1] += 1;
        }
        for o in 0..8 {
            start[o + 1] += start[o];
        }
        let mut split = std::mem::take(&mut lanes.split);
        split.ids.clear();
        split.ids.resize(rays.len(), 0);
        let mut fill = start;
        for (i, r) in rays.iter().enumerate() {
            let o = octant(r);
            split.ids[fill[o]] = i as u32;
            fill[o] += 1;
        }
        out.clear();
        out.resize(rays.len(), None);
        // Once one octant's rays turn out to share too many leaves (diffuse bounces), the
        // others are unlikely to share fewer, and each failed walk costs a partial one.
        let mut walks = true;
        for o in 0..8 {
            let ids = &split.ids[start[o]..start[o + 1]];
            if ids.len() < OCTANT_MIN || !walks {
                for &i in ids {
                    out[i as usize] = self.one_ray::<T, ANY>(&rays[i as usize], i as usize, stats, tests);
                }
                continue;
            }
            split.rays.clear();
            split.rays.extend(ids.iter().map(|&i| rays[i as usize]));
            lanes.load(&split.rays);
            let bounds = RayInterval::new(lanes);
            walks = self.walk::<T, ANY>(&split.rays, Some(ids), &bounds, stats, lanes, &mut split.out, tests);
            for (&i, &found) in ids.iter().zip(&split.out) {
                out[i as usize] = found;
            }
        }
        lanes.split = split;
    }

    /// The query of one ray on its own.
    #[inline]
    fn one_ray<T: PrimitiveTests, const ANY: bool>(
        &self,
        r: &Ray,
        i: usize,
        stats: &mut TraversalStats,
        tests: &mut T,
    ) -> Option<(f32, u32)> {
        if ANY {
            self.any_leaf_hit(r, stats, |prims, t| tests.leaf_any(i, prims, t))
                .then_some((0.0, u32::MAX))
        } else {
            self.closest_leaf(r, stats, |prims, t| tests.leaf(i, prims, t))
        }
    }

    /// The shared walk of `rays`, loaded in `lanes` and bounded by `bounds`; the rays are
    /// `ids` of the query (all of it for `None`), which is how `tests` knows them. False
    /// when the rays could not share a walk and went one by one.
    #[allow(clippy::too_many_arguments)]
    fn walk<T: PrimitiveTests, const ANY: bool>(
        &self,
        rays: &[Ray],
        ids: Option<&[u32]>,
        bounds: &RayInterval,
        stats: &mut TraversalStats,
        lanes: &mut RayLanes,
        out: &mut Vec<Option<(f32, u32)>>,
        tests: &mut T,
    ) -> bool {
        out.clear();
        let id = |i: usize| ids.map_or(i, |ids| ids[i] as usize);
        let bounded = bounds.bounds_directions() || self.leaf_count() <= MAX_LEAVES;
        if !bounded || !self.shared_leaves(bounds, &mut lanes.leaves) {
            // Splitting the rays into smaller sets that share fewer leaves paid at 1080p on
            // a large mesh but cost more at lower resolutions, where most of the smaller
            // sets fail too (bench/RESULTS.md); so the rays traverse one by one.
            out.extend(
                rays.iter()
                    .enumerate()
                    .map(|(i, r)| self.one_ray::<T, ANY>(r, id(i), stats, tests)),
            );
            return false;
        }
        let count = lanes.leaves.len();
        let n = rays.len();
        let negative = bounds.signs();
        let mut counted = 0u64;
        // Nearest leaves first, so that the farther ones are mostly cut off by `t_max`.
        for k in 0..count {
            let leaf = lanes.leaves[k];
            let crossing = lanes.cross(&leaf, negative) as u64;
            if crossing == 0 {
                continue;
            }
            // A many-ray test costs every ray of the set; when few cross the leaf (small
            // triangles of a dense mesh), testing only those is cheaper.
            let dense = crossing * SPARSE_FRACTION >= n as u64;
            let mut listed = None;
            let prims = leaf_range(leaf.child);
            let first = prims.start;
            // Few rays: each tests the leaf's triangles in one 4-lane test, as on its own.
            let block = if dense { 0 } else { tests.block_lanes(first) };
            if block != 0 {
                let count = *listed.get_or_insert_with(|| lanes.list_crossing());
                let (t_max, best) = (&mut lanes.t_max[..n], &mut lanes.best[..n]);
                test_block::<T, ANY>(tests, first, block, &lanes.crossing[..count], ids, t_max, best);
                counted += crossing * u64::from(block.count_ones());
            }
            for prim in prims {
                if block & 1 << (prim - first) != 0 {
                    continue;
                }
                counted += crossing;
                let mut t = std::mem::take(&mut lanes.t);
                if dense && tests.all(prim, &lanes.arrays(), &mut t[..n]) {
                    keep_closer::<ANY>(&t[..n], prim, &mut lanes.t_max[..n], &mut lanes.best[..n]);
                } else {
                    let count = *listed.get_or_insert_with(|| lanes.list_crossing());
                    let crossing = &lanes.crossing[..count];
                    let listed_test = tests.listed(prim, &lanes.arrays(), crossing, &mut t[..n]);
                    let (t_max, best) = (&mut lanes.t_max[..n], &mut lanes.best[..n]);
                    if listed_test {
                        keep_closer_listed::<ANY>(&t[..n], crossing, prim, t_max, best);
                    } else {
                        test_one_by_one::<T, ANY>(tests, prim, crossing, ids, t_max, best);
                    }
                }
                lanes.t = t;
            }
        }
        // A closest hit's distance is the ray's `t_max` now; an any-hit query needs none.
        let hits = lanes.best[..n].iter().zip(&lanes.t_max[..n]);
        out.extend(hits.map(|(&prim, &t)| (prim != NO_HIT).then_some((if ANY { 0.0 } else { t }, prim))));
        stats.node_visits += (count * rays.len()) as u64;
        stats.intersection_tests += counted;
        true
    }

    /// Collects into `leaves`, nearest first, the leaves that some ray within `bounds`
    /// may reach; false when there are more than [`MAX_LEAVES`].
    fn shared_leaves(&self, bounds: &RayInterval, leaves: &mut Vec<SharedLeaf>) -> bool {
        leaves.clear();
        if bounds.empty {
            return true;
        }
        let mut stack = [0u32; 64];
        let mut sp = 1;
        while sp > 0 {
            sp -= 1;
            let n = self.node(stack[sp] as usize);
            let (mut mask, enter) = bounds.cull(n);
            while mask != 0 {
                let lane = mask.trailing_zeros() as usize;
                mask &= mask - 1;
                let child = n.child[lane];
                if child & LEAF != 0 {
                    if leaves.len() == MAX_LEAVES {
                        return false;
                    }
                    let plane = |i: usize| n.planes[i].as_array()[lane];
                    leaves.push(SharedLeaf {
                        lo: [plane(0), plane(1), plane(2)],
                        hi: [plane(3), plane(4), plane(5)],
                        child,
                        enter: enter.as_array()[lane],
                    });
                } else {
                    if sp == stack.len() {
                        return false;
                    }
                    stack[sp] = child;
                    sp += 1;
                }
            }
        }
        leaves.sort_unstable_by(|a, b| a.enter.total_cmp(&b.enter));
        true
    }
}

/// What a hit at `t` leaves as the ray's `t_max`: the distance for a closest-hit query,
/// −∞ for an any-hit query, whose ray is then done.
#[inline(always)]
fn found<const ANY: bool>(t: f32) -> f32 {
    if ANY {
        f32::NEG_INFINITY
    } else {
        t
    }
}

/// A leaf's first strategy, after a many-ray test of `prim` for every ray (`t[i]`): each
/// ray keeps the hit if it is closer. Without branches, so that it runs in vector lanes:
/// which ray hits is as good as random to the branch predictor.
#[inline(always)]
fn keep_closer<const ANY: bool>(t: &[f32], prim: u32, t_max: &mut [f32], best: &mut [u32]) {
    for (i, &t) in t.iter().enumerate() {
        let hit = t < t_max[i];
        t_max[i] = if hit { found::<ANY>(t) } else { t_max[i] };
        best[i] = if hit { prim } else { best[i] };
    }
}

/// The second strategy, after a test of `prim` for the rays `crossing` only (those that
/// cross the leaf, when few do): the same for them. A ray already stopped (any-hit) has
/// `t_max` −∞ and keeps it.
#[inline(always)]
fn keep_closer_listed<const ANY: bool>(t: &[f32], crossing: &[u32], prim: u32, t_max: &mut [f32], best: &mut [u32]) {
    for &i in crossing {
        let i = i as usize;
        let hit = t[i] < t_max[i];
        t_max[i] = if hit { found::<ANY>(t[i]) } else { t_max[i] };
        best[i] = if hit { prim } else { best[i] };
    }
}

/// The third strategy, for primitives without a many-ray test (moving ones, instances):
/// `prim` tested ray by ray for the rays `crossing`, which `ids` maps to the query's.
#[inline(always)]
fn test_one_by_one<T: PrimitiveTests, const ANY: bool>(
    tests: &mut T,
    prim: u32,
    crossing: &[u32],
    ids: Option<&[u32]>,
    t_max: &mut [f32],
    best: &mut [u32],
) {
    ray_by_ray::<ANY>(crossing, ids, t_max, best, |id, t| {
        if ANY {
            tests.any(id, prim, t).then_some((0.0, prim))
        } else {
            tests.one(id, prim, t).map(|t| (t, prim))
        }
    });
}

/// The slots `block` of the leaf at `first` tested in one 4-lane test ray by ray, for the
/// rays `crossing`, which `ids` maps to the query's.
#[inline(always)]
fn test_block<T: PrimitiveTests, const ANY: bool>(
    tests: &mut T,
    first: u32,
    block: u32,
    crossing: &[u32],
    ids: Option<&[u32]>,
    t_max: &mut [f32],
    best: &mut [u32],
) {
    ray_by_ray::<ANY>(crossing, ids, t_max, best, |id, t| tests.block(id, first, block, t));
}

/// For each ray of `crossing` (which `ids` maps to the query's) still going: `test(id,
/// t_max)` is its hit, a distance and a slot, which becomes its `t_max` and best.
#[inline(always)]
fn ray_by_ray<const ANY: bool>(
    crossing: &[u32],
    ids: Option<&[u32]>,
    t_max: &mut [f32],
    best: &mut [u32],
    mut test: impl FnMut(usize, f32) -> Option<(f32, u32)>,
) {
    for &i in crossing {
        let i = i as usize;
        // A ray stopped by an earlier primitive of this leaf is done.
        if ANY && best[i] != NO_HIT {
            continue;
        }
        let id = ids.map_or(i, |ids| ids[i] as usize);
        if let Some((t, slot)) = test(id, t_max[i]) {
            t_max[i] = found::<ANY>(t);
            best[i] = slot;
        }
    }
}

/// The primitive tests of [`Accel::intersect_coherent`].
pub(super) struct CoherentTests<'a> {
    accel: &'a Accel,
    rays: &'a [Ray],
    /// The triangle of a moving mesh that each ray hit last; empty when there are no
    /// moving meshes (no hit then has a triangle of its own).
    subs: &'a mut [u32],
}

impl<'a> CoherentTests<'a> {
    pub(super) fn new(accel: &'a Accel, rays: &'a [Ray], subs: &'a mut Vec<u32>) -> Self {
        subs.clear();
        // Only moving meshes report which of their triangles was hit.
        if !accel.instances.is_empty() {
            subs.resize(rays.len(), 0);
        }
        CoherentTests { accel, rays, subs }
    }
}

impl PrimitiveTests for CoherentTests<'_> {
    #[inline]
    fn one(&mut self, i: usize, prim: u32, t_max: f32) -> Option<f32> {
        let mut sub = 0;
        let t = self.accel.test(prim, &self.rays[i], t_max, &mut sub);
        if let (Some(_), Some(slot)) = (t, self.subs.get_mut(i)) {
            *slot = sub;
        }
        t
    }

    #[inline]
    fn any(&mut self, i: usize, prim: u32, t_max: f32) -> bool {
        self.accel.occludes(prim, &self.rays[i], t_max)
    }

    /// The leaf test of [`Accel::intersect`], triangles four at a time.
    #[inline]
    fn leaf(&mut self, i: usize, prims: std::ops::Range<u32>, t_max: f32) -> Option<(f32, u32)> {
        let mut sub = 0;
        let hit = self.accel.leaf_closest(prims, &self.rays[i], t_max, &mut sub);
        if let (Some(_), Some(slot)) = (hit, self.subs.get_mut(i)) {
            *slot = sub;
        }
        hit
    }

    #[inline]
    fn leaf_any(&mut self, i: usize, prims: std::ops::Range<u32>, t_max: f32) -> bool {
        self.accel.leaf_occludes(prims, &self.rays[i], t_max)
    }

    fn all(&mut self, prim: u32, rays: &RayArrays, t: &mut [f32]) -> bool {
        match self.accel.prims[prim as usize] {
            Primitive::Object(i) => {
                let o = &self.accel.objects[i as usize];
                o.motion.is_none() && crate::shape::lanes::intersect(&o.shape, &o.transform.to_object, rays, t)
            }
            Primitive::Triangle { .. } => {
                let (v0, e1, e2) = self.accel.triangle_at(prim);
                crate::shape::lanes::triangle(v0, e1, e2, rays, t);
                true
            }
            Primitive::Instance(_) | Primitive::Empty => false,
        }
    }

    fn block_lanes(&mut self, first: u32) -> u32 {
        self.accel.blocks.get(first as usize / SLOTS).map_or(0, |b| b.lanes)
    }

    fn block(&mut self, i: usize, first: u32, lanes: u32, t_max: f32) -> Option<(f32, u32)> {
        let (block, ray) = (&self.accel.blocks[first as usize / SLOTS], &self.rays[i]);
        let (t, lane) = block.closest(ray.origin, ray.dir, t_max, lanes)?;
        Some((t, first + lane as u32))
    }

    fn listed(&mut self, prim: u32, rays: &RayArrays, ids: &[u32], t: &mut [f32]) -> bool {
        match self.accel.prims[prim as usize] {
            Primitive::Object(i) => {
                let o = &self.accel.objects[i as usize];
                o.motion.is_none()
                    && crate::shape::lanes::intersect_listed(&o.shape, &o.transform.to_object, rays, ids, t)
            }
            _ => false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{Aabb, Vec3};
    use crate::sampling::sampler::Rng;

    fn boxes(rng: &mut Rng, n: usize) -> Vec<Aabb> {
        (0..n)
            .map(|_| {
                let c = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 20.0;
                let h = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 0.6 + Vec3::splat(0.01);
                Aabb::new(c - h, c + h)
            })
            .collect()
    }

    /// Boxes as the primitives, tested one ray at a time.
    struct BoxTests<'a> {
        boxes: &'a [Aabb],
        rays: &'a [Ray],
    }

    impl PrimitiveTests for BoxTests<'_> {
        fn one(&mut self, i: usize, prim: u32, t_max: f32) -> Option<f32> {
            let r = &self.rays[i];
            self.boxes[prim as usize]
                .hit(r.origin, r.dir.recip(), t_max)
                .filter(|&t| t > 0.0)
        }

        fn all(&mut self, _: u32, _: &RayArrays, _: &mut [f32]) -> bool {
            false
        }
    }

    /// A tree over `n` random boxes and the boxes in the tree's primitive order.
    fn tree_of_boxes(rng: &mut Rng, n: usize) -> (Bvh, Vec<Aabb>) {
        let boxes = boxes(rng, n);
        let (bvh, order) = Bvh::build(&boxes, crate::accel::SplitMethod::Sah);
        let sorted = order
            .iter()
            .map(|&i| super::super::bvh::tests::slot_box(&boxes, i))
            .collect();
        (bvh, sorted)
    }

    /// Every leaf box that some ray of a bundle crosses is among the shared leaves: the
    /// interval bounds never cull what a ray reaches.
    #[test]
    fn shared_leaves_hold_every_leaf_a_ray_reaches() {
        let mut rng = Rng::for_sample(3, 1, 4, 1);
        let (bvh, sorted) = tree_of_boxes(&mut rng, 300);
        let (mut culled_some, mut shared) = (0, 0);
        for k in 0..400 {
            let spread = [0.0005, 0.005, 0.05][k % 3];
            let o = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 30.0 - Vec3::splat(5.0);
            let axis = (Vec3::splat(10.0) - o).normalize();
            let jitter = |rng: &mut Rng| Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) - Vec3::splat(0.5);
            let rays: Vec<Ray> = (0..64)
                .map(|_| {
                    Ray::new(
                        o + jitter(&mut rng) * spread,
                        (axis + jitter(&mut rng) * spread).normalize(),
                    )
                })
                .collect();
            let mut lanes = RayLanes::default();
            lanes.load(&rays);
            let mut leaves = Vec::new();
            if !bvh.shared_leaves(&RayInterval::new(&lanes), &mut leaves) {
                continue;
            }
            shared += 1;
            let listed: Vec<u32> = leaves.iter().flat_map(|l| leaf_range(l.child)).collect();
            if listed.len() < sorted.iter().filter(|b| !b.is_empty()).count() {
                culled_some += 1;
            }
            for r in &rays {
                let inv = r.dir.recip();
                for (p, b) in sorted.iter().enumerate().filter(|(_, b)| !b.is_empty()) {
                    if b.hit(r.origin, inv, r.t_max).is_some() {
                        assert!(listed.contains(&(p as u32)), "bundle {k}: box {p} reached but culled");
                    }
                }
            }
            // and the hits are those of ray-by-ray traversal
            let mut tests = BoxTests {
                boxes: &sorted,
                rays: &rays,
            };
            let mut out = Vec::new();
            let mut st = TraversalStats::default();
            bvh.closest_coherent(&rays, &mut st, &mut lanes, &mut out, &mut tests);
            for (i, r) in rays.iter().enumerate() {
                let one = bvh.closest(r, &mut st, |p, t| tests.one(i, p, t));
                assert_eq!(out[i].map(|h| h.0), one.map(|h| h.0), "bundle {k} ray {i}");
            }
        }
        assert!(
            shared > 200 && culled_some > 200,
            "{shared} bundles shared, {culled_some} culled"
        );
    }

    /// Bundles too wide to share at most [`MAX_LEAVES`] leaves traverse ray by ray; both
    /// queries give each ray's own result either way.
    #[test]
    fn wide_bundles_give_each_rays_result() {
        let mut rng = Rng::for_sample(6, 2, 8, 3);
        let (bvh, sorted) = tree_of_boxes(&mut rng, 3000);
        for (k, spread) in [0.01f32, 0.05, 0.2, 1.0, 4.0].into_iter().enumerate() {
            let o = Vec3::new(-8.0, 10.0, 10.0);
            let axis = (Vec3::splat(10.0) - o).normalize();
            let rays: Vec<Ray> = (0..256)
                .map(|i| {
                    let (u, v) = ((i % 16) as f32 / 15.0 - 0.5, (i / 16) as f32 / 15.0 - 0.5);
                    let d = axis + Vec3::new(u, v, 0.3 * u * v) * spread;
                    let mut r = Ray::new(o, d.normalize());
                    r.t_max = if i % 5 == 0 { 12.0 } else { f32::INFINITY };
                    r
                })
                .collect();
            queries_match_ray_by_ray(&bvh, &sorted, &rays, &format!("spread {k}"));
        }
    }

    /// A set whose size is not a multiple of the 64 rays of a crossing mask, tested ray
    /// by ray in every leaf ([`BoxTests`] has no many-ray test): the last, partial mask
    /// lists its rays too.
    #[test]
    fn odd_sized_sets_test_every_crossing_ray() {
        let mut rng = Rng::for_sample(9, 1, 3, 5);
        let (bvh, sorted) = tree_of_boxes(&mut rng, 3000);
        for n in [1usize, 63, 65, 150] {
            let o = Vec3::new(-6.0, 9.0, 10.0);
            let rays: Vec<Ray> = (0..n)
                .map(|i| {
                    let (u, v) = ((i % 13) as f32 / 12.0 - 0.5, (i / 13) as f32 / 12.0 - 0.5);
                    Ray::new(o, (Vec3::splat(10.0) - o + Vec3::new(u, v, 0.0) * 8.0).normalize())
                })
                .collect();
            let hits = queries_match_ray_by_ray(&bvh, &sorted, &rays, &format!("{n} rays"));
            assert!(n < 60 || hits > 0, "{n} rays: no hits");
        }
    }

    /// Checks that the closest and any-hit queries of `rays` as a set give every ray its
    /// own result; returns how many rays hit.
    fn queries_match_ray_by_ray(bvh: &Bvh, sorted: &[Aabb], rays: &[Ray], what: &str) -> usize {
        let mut tests = BoxTests { boxes: sorted, rays };
        let (mut lanes, mut out, mut blocked) = (RayLanes::default(), Vec::new(), Vec::new());
        let mut st = TraversalStats::default();
        bvh.closest_coherent(rays, &mut st, &mut lanes, &mut out, &mut tests);
        let mut found = Vec::new();
        bvh.any_coherent(rays, &mut st, &mut lanes, &mut found, &mut blocked, &mut tests);
        let mut hits = 0;
        for (i, r) in rays.iter().enumerate() {
            let one = bvh.closest(r, &mut st, |p, t| tests.one(i, p, t));
            assert_eq!(out[i], one, "{what} ray {i}");
            assert_eq!(blocked[i], one.is_some(), "{what} ray {i}");
            hits += one.is_some() as usize;
        }
        hits
    }

    /// Rays whose directions span every octant (reflections off differently turned faces)
    /// are walked octant by octant; each ray still gets its own result, whether its octant
    /// holds a coherent cluster, a few stray rays, or rays spread over it.
    #[test]
    fn rays_going_every_way_give_each_rays_result() {
        let mut rng = Rng::for_sample(4, 4, 2, 9);
        let (bvh, sorted) = tree_of_boxes(&mut rng, 3000);
        assert!(bvh.leaf_count() > MAX_LEAVES);
        for (k, spread) in [0.02f32, 0.2, 1.0].into_iter().enumerate() {
            let o = Vec3::new(12.0, 8.0, 11.0);
            let rays: Vec<Ray> = (0..256)
                .map(|i| {
                    // Most rays in four tight clusters of different octants, a few strays.
                    let cluster = [
                        Vec3::new(-1.0, -0.4, -0.3),
                        Vec3::new(0.3, -1.0, 0.5),
                        Vec3::new(-0.5, 0.6, -1.0),
                        Vec3::new(0.7, 0.7, 0.2),
                    ];
                    let jitter = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) - Vec3::splat(0.5);
                    let d = if i % 37 == 0 {
                        jitter
                    } else {
                        cluster[i % 4] + jitter * spread
                    };
                    let mut r = Ray::new(o + jitter * 0.1, d.normalize());
                    r.t_max = if i % 7 == 0 { 9.0 } else { f32::INFINITY };
                    r
                })
                .collect();
            let hits = queries_match_ray_by_ray(&bvh, &sorted, &rays, &format!("spread {k}"));
            assert!(hits > 20, "spread {k}: only {hits} hits");
        }
    }

    /// Rays that scatter over many leaves fall back to one traversal each.
    #[test]
    fn scattered_rays_fall_back() {
        let mut rng = Rng::for_sample(2, 7, 1, 8);
        let boxes = boxes(&mut rng, 3000);
        let (bvh, _) = Bvh::build(&boxes, crate::accel::SplitMethod::Sah);
        let rays: Vec<Ray> = (0..64)
            .map(|_| {
                let d = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) - Vec3::splat(0.5);
                Ray::new(Vec3::splat(10.0), d.normalize())
            })
            .collect();
        let mut lanes = RayLanes::default();
        lanes.load(&rays);
        let mut leaves = Vec::new();
        assert!(!bvh.shared_leaves(&RayInterval::new(&lanes), &mut leaves));
    }
}
