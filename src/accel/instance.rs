//! A mesh with object-space vertices as one primitive of the scene's BVH (a two-level
//! structure): an instance of geometry that several meshes share, or a moving mesh. Its
//! triangles stay in object space under a tree of their own, built once per geometry and
//! shared by every instance of it (a [`Prototype`]); a ray is brought into object space with
//! the inverse of the mesh's transform at the ray's time. Static meshes used once do not
//! come here; their world-space triangles sit directly in the top-level BVH.

use super::bvh::{EMPTY_SLOT, SLOTS};
use super::triangles::TriangleBlock;
use super::{AccelKind, Bvh, LeafTest, TraversalStats};
use crate::math::{Aabb, Ray, Transform, Vec3};
use crate::shape::{intersect_triangle, MeshGeometry, MeshPlacement, TriangleHit};
use std::sync::Arc;

/// The object-space tree and test triangles of one geometry.
#[derive(Clone, Debug)]
pub(super) struct Prototype {
    /// `None` for the brute-force accelerator (every triangle tested).
    bvh: Option<Bvh>,
    /// The triangles with their edges precomputed, as in the top level: block `k` holds
    /// slots `4k..4k + 4` of the BVH's leaf order.
    blocks: Vec<TriangleBlock>,
    bounds: Aabb,
}

impl Prototype {
    pub fn build(geometry: &MeshGeometry, kind: AccelKind) -> Prototype {
        let boxes: Vec<Aabb> = (0..geometry.triangles.len())
            .map(|ti| geometry.triangle_bounds(ti))
            .collect();
        let bounds = boxes.iter().fold(Aabb::EMPTY, |acc, b| acc.union(*b));
        let (bvh, order) = match kind {
            AccelKind::Bvh(method) => {
                let (bvh, order) = Bvh::build_for_cost(&boxes, method, 1.0, LeafTest::FourAtOnce);
                (Some(bvh), order)
            }
            AccelKind::BruteForce => (None, (0..boxes.len() as u32).collect()),
        };
        let blocks = TriangleBlock::fill(&order, |&ti| {
            (ti != EMPTY_SLOT).then(|| ((0, ti), geometry.triangle(ti as usize)))
        });
        Prototype { bvh, blocks, bounds }
    }

    /// Bytes its tree and its triangles (stored for the test) hold.
    pub fn bytes(&self) -> usize {
        self.bvh.as_ref().map_or(0, Bvh::bytes) + std::mem::size_of_val(self.blocks.as_slice())
    }

    /// The nearest hit below `t_max` in block `k`: distance and slot.
    #[inline(always)]
    fn block_closest(&self, k: usize, o: Vec3, d: Vec3, t_max: f32) -> Option<(f32, u32)> {
        let block = &self.blocks[k];
        let (t, lane) = block.closest(o, d, t_max, block.lanes)?;
        Some((t, (k * SLOTS + lane) as u32))
    }

    /// Whether a triangle of block `k` blocks the ray below `t_max`.
    #[inline(always)]
    fn block_occludes(&self, k: usize, o: Vec3, d: Vec3, t_max: f32) -> bool {
        let block = &self.blocks[k];
        block.hits(o, d, t_max, block.lanes).0 != 0
    }
}

#[derive(Clone, Debug)]
pub(super) struct MeshInstance {
    /// Index of the mesh in the scene's mesh list.
    pub mesh: u32,
    /// A copy of the mesh's placement: the ray test has no access to the meshes.
    pub placement: MeshPlacement,
    proto: Arc<Prototype>,
}

/// A triangle of an instance in world space at a ray's time, for the surface record.
#[derive(Clone, Copy, Debug)]
pub(super) struct PlacedTriangle {
    /// Barycentrics of the hit (weights of vertices 1 and 2).
    pub b1: f32,
    pub b2: f32,
    pub e1: Vec3,
    pub e2: Vec3,
    /// Index in the mesh's triangle list.
    pub triangle: u32,
}

impl MeshInstance {
    /// Mesh number `index`, placed by `placement` over its geometry's `proto`.
    pub fn new(placement: &MeshPlacement, index: u32, proto: Arc<Prototype>) -> MeshInstance {
        MeshInstance {
            mesh: index,
            placement: placement.clone(),
            proto,
        }
    }

    /// The shared tree this instance shows.
    pub fn prototype(&self) -> &Arc<Prototype> {
        &self.proto
    }

    /// Everything the mesh covers during the shutter (see [`crate::math::Motion::swept_bounds`]).
    pub fn world_bounds(&self) -> Aabb {
        if self.proto.bounds.is_empty() {
            return Aabb::EMPTY;
        }
        self.placement.world_bounds(self.proto.bounds)
    }

    /// The ray in object space at its time, limited to `t_max`. The direction is not
    /// renormalised, so distances along it are world distances.
    #[inline]
    fn to_object(&self, ray: &Ray, t_max: f32) -> Ray {
        let to_object = self.placement.to_object_at(ray.time);
        Ray {
            origin: to_object.transform_point3(ray.origin),
            dir: to_object.transform_vector3(ray.dir),
            t_max,
            time: ray.time,
        }
    }

    /// The triangle of slot `i`: vertex 0 and the two edges.
    #[inline(always)]
    fn triangle(&self, i: u32) -> (Vec3, Vec3, Vec3) {
        let i = i as usize;
        self.proto.blocks[i / SLOTS].triangle(i % SLOTS)
    }

    #[inline(always)]
    fn test(&self, o: Vec3, d: Vec3, i: u32, t_max: f32) -> Option<TriangleHit> {
        let (v0, e1, e2) = self.triangle(i);
        intersect_triangle(o, d, t_max, v0, e1, e2)
    }

    /// The nearest hit below `t_max` of the world ray at its time: the distance and the
    /// instance's own index of the triangle (for [`MeshInstance::placed`]). Out of line:
    /// the top-level traversal loop of static scenes stays as compact as before.
    #[cold]
    #[inline(never)]
    pub fn intersect(&self, ray: &Ray, t_max: f32) -> Option<(f32, u32)> {
        let local = self.to_object(ray, t_max);
        let (o, d) = (local.origin, local.dir);
        let proto = &*self.proto;
        match &proto.bvh {
            Some(bvh) => {
                // Node visits inside an instance are not counted in the render's statistics.
                let mut stats = TraversalStats::default();
                bvh.closest_leaf(&local, &mut stats, |prims, t_max| {
                    proto.block_closest(prims.start as usize / SLOTS, o, d, t_max)
                })
            }
            None => {
                let mut best = None;
                let mut t_best = t_max;
                for k in 0..proto.blocks.len() {
                    if let Some((t, slot)) = proto.block_closest(k, o, d, t_best) {
                        t_best = t;
                        best = Some((t, slot));
                    }
                }
                best
            }
        }
    }

    /// Whether anything of the instance blocks the world ray below `t_max` at its time.
    #[cold]
    #[inline(never)]
    pub fn occluded(&self, ray: &Ray, t_max: f32) -> bool {
        let local = self.to_object(ray, t_max);
        let (o, d) = (local.origin, local.dir);
        let proto = &*self.proto;
        match &proto.bvh {
            Some(bvh) => bvh.any_leaf_hit(&local, &mut TraversalStats::default(), |prims, t_max| {
                proto.block_occludes(prims.start as usize / SLOTS, o, d, t_max)
            }),
            None => (0..proto.blocks.len()).any(|k| proto.block_occludes(k, o, d, t_max)),
        }
    }

    /// Triangle `local` (as [`MeshInstance::intersect`] numbers it) placed at the ray's time
    /// by `xf`, with the ray's barycentrics on it.
    pub fn placed(&self, ray: &Ray, local: u32, xf: &Transform) -> PlacedTriangle {
        let (o, d) = (xf.point_to_object(ray.origin), xf.vector_to_object(ray.dir));
        let h = self.test(o, d, local, f32::INFINITY);
        let (_, e1, e2) = self.triangle(local);
        PlacedTriangle {
            b1: h.map_or(0.0, |h| h.b1),
            b2: h.map_or(0.0, |h| h.b2),
            e1: xf.vector_to_world(e1),
            e2: xf.vector_to_world(e2),
            triangle: self.proto.blocks[local as usize / SLOTS]
                .ids(local as usize % SLOTS)
                .map_or(0, |(_, triangle)| triangle),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::{Accel, SplitMethod};
    use super::*;
    use crate::math::Mat4;
    use crate::math::Motion;
    use crate::shape::{Mesh, Object, Owner, Shape, Sphere};
    use glam::Quat;

    struct Rnd(u32);
    impl Rnd {
        fn f(&mut self) -> f32 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 17;
            self.0 ^= self.0 << 5;
            self.0 as f32 / u32::MAX as f32
        }
        fn v(&mut self, s: f32) -> Vec3 {
            (Vec3::new(self.f(), self.f(), self.f()) - Vec3::splat(0.5)) * s
        }
        fn pose(&mut self, at: Vec3) -> Mat4 {
            let axis = self.v(1.0).normalize_or(Vec3::Z);
            Mat4::from_scale_rotation_translation(
                Vec3::splat(0.3) + self.v(0.4).abs(),
                Quat::from_axis_angle(axis, self.f() * 6.0),
                at + self.v(2.0),
            )
        }
    }

    /// Moving and static spheres and meshes: the BVH and brute force find the same hits at
    /// random times, every hit lies inside its primitive's swept bounds, and a moving
    /// object's hit and normal are those of a static copy placed where it is at that time.
    #[test]
    fn moving_geometry_bvh_brute_force_and_bounds_agree() {
        let mut r = Rnd(2024);
        let mut objects = Vec::new();
        for i in 0..40 {
            let at = Vec3::new((i % 8) as f32 * 1.5, (i / 8) as f32 * 1.5, 0.0);
            let m0 = r.pose(at);
            let moving = i % 3 != 0;
            let m1 = if moving { r.pose(at) } else { m0 };
            objects.push(Object {
                name: format!("s{i}"),
                shape: Shape::Sphere(Sphere),
                transform: Transform::from_matrix(m0).unwrap(),
                motion: Motion::new(m0, m1).map(Box::new),
                material: 0,
                face_uvs: None,
            });
        }
        let soup = |r: &mut Rnd, n: usize| {
            let positions: Vec<Vec3> = (0..3 * n).map(|_| r.v(2.0)).collect();
            let triangles = (0..n as u32).map(|i| [3 * i, 3 * i + 1, 3 * i + 2]).collect();
            (positions, triangles)
        };
        let mut meshes = Vec::new();
        for k in 0..3 {
            let (positions, triangles) = soup(&mut r, 150);
            let at = Vec3::new(3.0 + 3.0 * k as f32, 3.0, 0.5);
            let (m0, m1) = (r.pose(at), r.pose(at));
            let mut geometry = MeshGeometry {
                normals: positions.iter().map(|p| p.normalize_or(Vec3::Z)).collect(),
                positions,
                triangles,
                ..Default::default()
            };
            let placement = (k < 2).then(|| MeshPlacement {
                frame: Transform::from_matrix(m0).unwrap(),
                motion: Motion::new(m0, m1),
            });
            if placement.is_none() {
                geometry.positions = geometry.positions.iter().map(|&p| m0.transform_point3(p)).collect();
            }
            meshes.push(Mesh {
                placement: placement.map(Box::new),
                ..Mesh::new(format!("m{k}"), geometry)
            });
        }
        let bvh = Accel::build(objects.clone(), meshes.clone(), AccelKind::Bvh(SplitMethod::Sah));
        let brute = Accel::build(objects.clone(), meshes.clone(), AccelKind::BruteForce);
        assert_eq!(bvh.instances.len(), 2);
        let mut st = TraversalStats::default();
        let (mut hits, mut moving_hits) = (0, 0);
        for _ in 0..10_000 {
            let target = Vec3::new(r.f() * 13.0 - 1.0, r.f() * 9.0 - 1.5, r.f() * 2.0 - 1.0);
            let origin = Vec3::new(5.0, 3.0, 12.0) + r.v(4.0);
            let ray = Ray::new(origin, (target - origin).normalize()).at_time(r.f());
            let h1 = bvh.intersect(&ray, &mut st);
            let h2 = brute.intersect(&ray, &mut st);
            assert_eq!(h1.map(|h| h.t), h2.map(|h| h.t), "time {}", ray.time);
            assert_eq!(bvh.occluded(&ray, &mut st), h2.is_some());
            let (Some(h1), Some(h2)) = (h1, h2) else {
                continue;
            };
            hits += 1;
            let s1 = bvh.surface(&ray, h1);
            let s2 = brute.surface(&ray, h2);
            assert_eq!((s1.owner, s1.time), (s2.owner, ray.time));
            assert!((s1.ns - s2.ns).length() < 1e-5);
            // a hit on moving geometry lies inside the bounds it has in the top level
            let p = ray.at(h2.t);
            let swept = match s2.owner {
                Owner::Object(i) => objects[i as usize]
                    .motion
                    .as_ref()
                    .map(|_| objects[i as usize].world_bounds()),
                Owner::Mesh { mesh, .. } => brute
                    .instances
                    .iter()
                    .find(|m| m.mesh == mesh)
                    .map(|m| m.world_bounds()),
            };
            if let Some(b) = swept {
                assert!(p.cmpge(b.min).all() && p.cmple(b.max).all(), "{p} outside {b:?}");
            }
            // the same hit on a static copy placed where the object is at that time
            let placed = match s2.owner {
                Owner::Object(i) => objects[i as usize].motion.as_ref().map(|m| m.matrix_at(ray.time)),
                Owner::Mesh { mesh, .. } => meshes[mesh as usize]
                    .placement
                    .as_ref()
                    .and_then(|p| p.motion.as_ref())
                    .map(|m| m.matrix_at(ray.time)),
            };
            let Some(matrix) = placed else {
                continue;
            };
            moving_hits += 1;
            let xf = Transform::from_matrix(matrix).unwrap();
            let (t, n) = match s2.owner {
                Owner::Object(i) => {
                    let o = Object {
                        transform: xf,
                        motion: None,
                        ..objects[i as usize].clone()
                    };
                    let t = o.intersect(&ray, f32::INFINITY).expect("static copy is hit");
                    let (p, local) = o.local_surface(&ray, t);
                    // UV and tangent too
                    assert!((local.uv - s2.uv).length() < 1e-3, "{} vs {}", local.uv, s2.uv);
                    let dpdu = xf.vector_to_world(local.dpdu);
                    assert!(
                        (dpdu - s2.dpdu).length() < 1e-3 * dpdu.length().max(1.0),
                        "{dpdu} vs {}",
                        s2.dpdu
                    );
                    (t, xf.normal_to_world(p))
                }
                Owner::Mesh { mesh, triangle } => {
                    let g = &meshes[mesh as usize].geometry;
                    let [a, b, c] = g.triangle(triangle as usize).map(|v| xf.point_to_world(v));
                    let h = intersect_triangle(ray.origin, ray.dir, f32::INFINITY, a, b - a, c - a).expect("hit");
                    let [na, nb, nc] = g.triangles[triangle as usize].map(|v| g.normals[v as usize]);
                    (
                        h.t,
                        xf.normal_to_world(na * (1.0 - h.b1 - h.b2) + nb * h.b1 + nc * h.b2),
                    )
                }
            };
            assert!((t - h2.t).abs() < 1e-3 * t.max(1.0), "{t} vs {}", h2.t);
            assert!((n - s2.ns).length() < 1e-3, "{n} vs {}", s2.ns);
        }
        assert!(
            hits > 1500 && moving_hits > 1000,
            "{hits} hits, {moving_hits} on moving geometry"
        );
    }
}
