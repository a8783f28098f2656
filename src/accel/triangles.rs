//! The triangles of the BVH's leaves, stored four to a block in SIMD layout (as Embree's
//! `Triangle4`): a leaf's triangles are tested against a ray in one pass of 4-lane
//! arithmetic, without a branch per triangle, where one test after another made a ray
//! wait on each unpredictable exit of the one before.
//!
//! Each lane performs exactly the operations of the one-triangle test
//! ([`crate::shape::intersect_triangle`]), in the same order, so a block gives the same
//! distances, bit for bit, and the same winner (the lowest lane among equal distances, as
//! testing the triangles in order with a strict `t < t_max` does).

use super::bvh::SLOTS;
use crate::math::Vec3;
use glam::Vec4;
use rayon::prelude::*;

// A block's lanes are the slots of one BVH leaf.
const _: () = assert!(SLOTS == 4);

/// Up to four triangles: vertex 0 and the two edges from it, component by component
/// (lane `i` is the block's triangle `i`), and which mesh triangles they are. Three cache
/// lines; the ids sit beside the vertices, as in Embree's `Triangle4`, so that the hit's
/// surface record finds them in the lines the test has just read.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(64))]
pub(super) struct TriangleBlock {
    v0: [Vec4; 3],
    e1: [Vec4; 3],
    e2: [Vec4; 3],
    mesh: [u32; 4],
    triangle: [u32; 4],
    /// Bit `i` is set when lane `i` holds a triangle (the other slots of the leaf hold
    /// other primitives, or nothing).
    pub(super) lanes: u32,
}

impl TriangleBlock {
    /// A block without triangles.
    pub const EMPTY: TriangleBlock = TriangleBlock {
        v0: [Vec4::ZERO; 3],
        e1: [Vec4::ZERO; 3],
        e2: [Vec4::ZERO; 3],
        mesh: [0; 4],
        triangle: [0; 4],
        lanes: 0,
    };

    /// The blocks of a primitive array, block `k` holding slots `4k..4k + 4`:
    /// `triangle(slot)` is a slot's triangle (its mesh and triangle numbers and its three
    /// vertices), or `None` for a slot that holds something else or nothing.
    pub fn fill<T: Sync>(
        slots: &[T],
        triangle: impl Fn(&T) -> Option<((u32, u32), [Vec3; 3])> + Sync,
    ) -> Vec<TriangleBlock> {
        slots
            .par_chunks(SLOTS)
            .with_min_len(1024)
            .map(|slots| {
                let mut block = TriangleBlock::EMPTY;
                for (lane, slot) in slots.iter().enumerate() {
                    if let Some((ids, vertices)) = triangle(slot) {
                        block.set(lane, ids, vertices);
                    }
                }
                block
            })
            .collect()
    }

    /// Puts triangle `ids` (mesh and triangle numbers) with vertices `[a, b, c]` into
    /// `lane`, as vertex `a` and the edges `b − a`, `c − a` that the test reads.
    pub fn set(&mut self, lane: usize, (mesh, triangle): (u32, u32), [a, b, c]: [Vec3; 3]) {
        let (v0, e1, e2) = (a, b - a, c - a);
        for k in 0..3 {
            self.v0[k][lane] = v0[k];
            self.e1[k][lane] = e1[k];
            self.e2[k][lane] = e2[k];
        }
        self.mesh[lane] = mesh;
        self.triangle[lane] = triangle;
        self.lanes |= 1 << lane;
    }

    /// The mesh and triangle numbers of `lane`, if it holds a triangle.
    #[inline]
    pub fn ids(&self, lane: usize) -> Option<(u32, u32)> {
        (self.lanes & 1 << lane != 0).then(|| (self.mesh[lane], self.triangle[lane]))
    }

    /// The triangle of `lane`: vertex 0 and the two edges.
    #[inline]
    pub fn triangle(&self, lane: usize) -> (Vec3, Vec3, Vec3) {
        let get = |v: &[Vec4; 3]| Vec3::new(v[0][lane], v[1][lane], v[2][lane]);
        (get(&self.v0), get(&self.e1), get(&self.e2))
    }

    /// The lanes among `lanes` whose triangle the ray `o + t·d` crosses at some
    /// `t` in `(0, t_max)`, and the distances (Möller–Trumbore, two-sided).
    #[inline(always)]
    pub fn hits(&self, o: Vec3, d: Vec3, t_max: f32, lanes: u32) -> (u32, Vec4) {
        let splat = |v: Vec3| [Vec4::splat(v.x), Vec4::splat(v.y), Vec4::splat(v.z)];
        let (o, d) = (splat(o), splat(d));
        // glam's scalar `Vec3::cross` and `dot`, lane by lane.
        let cross = |a: [Vec4; 3], b: [Vec4; 3]| {
            [
                a[1] * b[2] - b[1] * a[2],
                a[2] * b[0] - b[2] * a[0],
                a[0] * b[1] - b[0] * a[1],
            ]
        };
        let dot = |a: [Vec4; 3], b: [Vec4; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
        let p = cross(d, self.e2);
        let det = dot(self.e1, p);
        let inv = Vec4::ONE / det;
        let s = [o[0] - self.v0[0], o[1] - self.v0[1], o[2] - self.v0[2]];
        let b1 = dot(s, p) * inv;
        let q = cross(s, self.e1);
        let b2 = dot(d, q) * inv;
        let t = dot(self.e2, q) * inv;
        // The scalar test's conditions, NaNs included: it rejects `det == 0`, a `b1`
        // outside [0, 1] (or NaN), `b2 < 0` and `b1 + b2 > 1`, and keeps `0 < t < t_max`.
        let keep = !det.cmpeq(Vec4::ZERO).bitmask()
            & b1.cmpge(Vec4::ZERO).bitmask()
            & b1.cmple(Vec4::ONE).bitmask()
            & !b2.cmplt(Vec4::ZERO).bitmask()
            & !(b1 + b2).cmpgt(Vec4::ONE).bitmask()
            & t.cmpgt(Vec4::ZERO).bitmask()
            & t.cmplt(Vec4::splat(t_max)).bitmask();
        (keep & lanes, t)
    }

    /// The nearest hit among `lanes` below `t_max`: its distance and lane.
    #[inline(always)]
    pub fn closest(&self, o: Vec3, d: Vec3, t_max: f32, lanes: u32) -> Option<(f32, usize)> {
        let (mut hit, t) = self.hits(o, d, t_max, lanes);
        if hit == 0 {
            return None;
        }
        let t = t.to_array();
        let mut lane = hit.trailing_zeros() as usize;
        hit &= hit - 1;
        while hit != 0 {
            let i = hit.trailing_zeros() as usize;
            hit &= hit - 1;
            if t[i] < t[lane] {
                lane = i;
            }
        }
        Some((t[lane], lane))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::sampler::Rng;
    use crate::shape::intersect_triangle;

    /// Random triangles and rays aimed near them, many passing close to an edge or lying
    /// in a triangle's plane: the block's distances and winners are those of the scalar test
    /// run triangle by triangle, bit for bit.
    #[test]
    fn a_block_gives_the_scalar_tests_results() {
        let mut rng = Rng::for_sample(5, 6, 7, 8);
        let v = |rng: &mut Rng| Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 2.0 - Vec3::ONE;
        let (mut hits, mut rays) = (0, 0);
        for round in 0..2000 {
            let tris: Vec<[Vec3; 3]> = (0..4)
                .map(|k| {
                    let a = v(&mut rng);
                    // Every fourth round has a triangle with a shared edge, a degenerate
                    // one and one in the ray's plane.
                    match (round % 4, k) {
                        (0, 1) => [a, Vec3::ZERO, Vec3::X],
                        (0, 2) => [a, a, a],
                        (0, 3) => [Vec3::ZERO, Vec3::X, Vec3::new(0.5, 0.0, 0.0)],
                        _ => [a, v(&mut rng), v(&mut rng)],
                    }
                })
                .collect();
            let mut block = TriangleBlock::EMPTY;
            for (lane, [a, b, c]) in tris.iter().enumerate() {
                block.set(lane, (0, lane as u32), [*a, *b, *c]);
            }
            for k in 0..8 {
                // Aimed at a point near one of the triangles, often just past an edge.
                let [a, b, c] = tris[k % 4];
                let (u, w) = (rng.next_f32() * 1.2 - 0.1, rng.next_f32() * 1.2 - 0.1);
                let target = a + (b - a) * u * (1.0 - w) + (c - a) * w;
                let o = v(&mut rng) * 3.0;
                let mut d = (target - o).normalize_or(Vec3::X);
                if round % 4 == 0 {
                    d.z = 0.0;
                }
                let t_max = if rays % 3 == 0 { 2.0 } else { f32::INFINITY };
                rays += 1;
                let lanes = if rays % 5 == 0 { 0b1011 } else { 0b1111 };
                let mut want = None;
                let mut best = t_max;
                for (lane, [a, b, c]) in tris.iter().enumerate() {
                    if lanes & (1 << lane) == 0 {
                        continue;
                    }
                    if let Some(h) = intersect_triangle(o, d, best, *a, *b - *a, *c - *a) {
                        best = h.t;
                        want = Some((h.t, lane));
                    }
                }
                let got = block.closest(o, d, t_max, lanes);
                assert_eq!(got.map(|(t, l)| (t.to_bits(), l)), want.map(|(t, l)| (t.to_bits(), l)));
                hits += want.is_some() as u32;
            }
        }
        assert!(hits > 1000, "{hits} hits of {rays} rays");
    }

    #[test]
    fn set_and_read_back() {
        let mut block = TriangleBlock::EMPTY;
        let v0 = Vec3::new(1.0, 2.0, 3.0);
        block.set(2, (7, 9), [v0, v0 + Vec3::X, v0 + Vec3::Y]);
        assert_eq!(block.lanes, 0b100);
        assert_eq!(block.triangle(2), (v0, Vec3::X, Vec3::Y));
        assert_eq!((block.ids(2), block.ids(1)), (Some((7, 9)), None));
        assert_eq!(std::mem::size_of::<TriangleBlock>(), 192);
    }
}
