//! Ray queries over the whole scene: a BVH (or, for comparison, a brute-force loop) over
//! the scene's primitives, which it owns (the analytic objects and the meshes), and the
//! closest-hit and any-hit queries. For the winning hit it finds the primitive, and
//! [`crate::shape::surface`] builds its surface record.
//!
//! Moving geometry (motion blur) is found at each ray's time: a moving analytic object is
//! an ordinary [`Primitive::Object`] whose test uses its transform at that time; a moving
//! mesh is one [`Primitive::Instance`] over its own object-space BVH. Both are bounded in
//! the top level by everything they cover during the shutter. Instances of shared geometry
//! are [`Primitive::Instance`]s too, each with its own transform over one tree per geometry
//! (as Cycles and Embree store instances).

mod build;
mod bvh;
mod coherent;
mod instance;
mod triangles;

pub use bvh::{Bvh, LeafTest, SplitMethod, TraversalStats, EMPTY_SLOT, SLOTS};
use coherent::CoherentTests;
pub use coherent::{PrimitiveTests, RayLanes};

use crate::math::{Aabb, Ray, Region, Vec3};
use crate::shape::surface::{need, object_surface, triangle_surface, write_plain, TrianglePoint};
use crate::shape::{intersect_triangle, AffineNormal, Mesh, MeshGeometry, Object, SurfaceInteraction, SurfaceNeeds};
use instance::{MeshInstance, Prototype};
use rayon::prelude::*;
use std::collections::HashMap;
use std::sync::Arc;
use std::time::{Duration, Instant};
use triangles::TriangleBlock;

/// Which acceleration structure to use (`--accel`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AccelKind {
    Bvh(SplitMethod),
    /// Test every primitive for every ray.
    BruteForce,
}

impl Default for AccelKind {
    fn default() -> Self {
        AccelKind::Bvh(SplitMethod::Sah)
    }
}

/// One slot of the acceleration structure's primitive array. A triangle's vertices are in
/// triangle block of its slot's block of four (`triangles.rs`), stored for the 4-lane test.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Primitive {
    /// Triangle `triangle` of mesh `mesh`.
    Triangle {
        mesh: u32,
        triangle: u32,
    },
    Object(u32),
    /// A mesh with object-space vertices (an instance or a moving mesh): index into the
    /// accelerator's instances.
    Instance(u32),
    /// The rest of a leaf's block of four slots, which no query visits.
    Empty,
}

/// The cheap result of the traversal phase.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    pub t: f32,
    pub prim: u32,
    /// For an instance ([`Primitive::Instance`]), which of its triangles (the instance's
    /// own numbering); 0 otherwise.
    pub sub: u32,
}

/// Buffers of [`Accel::intersect_coherent`], kept by the caller between calls.
#[derive(Clone, Debug, Default)]
pub struct CoherentScratch {
    lanes: coherent::RayLanes,
    closest: Vec<Option<(f32, u32)>>,
    subs: Vec<u32>,
}

/// Bytes a scene's geometry holds ([`Accel::memory`]), as `--stats` reports them: the
/// meshes' vertex data and triangles, the objects; the trees and the primitives in their leaf
/// order (a static mesh's triangles stored again there, four to a block, with edges
/// precomputed for the test).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct MemoryUse {
    pub geometry: usize,
    pub accel: usize,
    /// Triangles stored: a geometry shared by instances counts once.
    pub triangles: usize,
    /// Triangles in the scene: each instance counts its geometry's.
    pub placed_triangles: usize,
}

impl MemoryUse {
    /// Geometry and acceleration bytes per stored triangle (`None` without triangles).
    pub fn bytes_per_triangle(&self) -> Option<f64> {
        (self.triangles > 0).then(|| (self.geometry + self.accel) as f64 / self.triangles as f64)
    }
}

#[derive(Clone, Debug)]
pub struct Accel {
    /// The analytic objects and the meshes the tree is over (primitives refer to them by
    /// index).
    objects: Vec<Object>,
    meshes: Vec<Mesh>,
    kind: AccelKind,
    bvh: Option<Bvh>,
    /// In the tree's leaf order, blocks of four slots.
    prims: Vec<Primitive>,
    /// The triangles of `prims`, block `k` holding those of slots `4k..4k + 4`; empty when
    /// no slot holds a triangle.
    blocks: Vec<TriangleBlock>,
    instances: Vec<MeshInstance>,
    /// Each object's [`Object::affine_normal`].
    affine_normals: Vec<Option<AffineNormal>>,
    pub build_time: Duration,
}

impl Accel {
    pub fn build(objects: Vec<Object>, meshes: Vec<Mesh>, kind: AccelKind) -> Self {
        let start = Instant::now();
        let mut prims: Vec<Primitive> = (0..objects.len() as u32).map(Primitive::Object).collect();
        let mut bounds: Vec<Aabb> = objects.iter().map(Object::world_bounds).collect();
        let mut instances = Vec::new();
        // One object-space tree per geometry, whatever the number of its instances.
        let mut prototypes: HashMap<*const MeshGeometry, Arc<Prototype>> = HashMap::new();
        for (mi, m) in meshes.iter().enumerate() {
            if let Some(placement) = &m.placement {
                let proto = prototypes
                    .entry(Arc::as_ptr(&m.geometry))
                    .or_insert_with(|| Arc::new(Prototype::build(&m.geometry, kind)));
                let inst = MeshInstance::new(placement, mi as u32, Arc::clone(proto));
                bounds.push(inst.world_bounds());
                prims.push(Primitive::Instance(instances.len() as u32));
                instances.push(inst);
                continue;
            }
            let g = &m.geometry;
            let (p, b): (Vec<Primitive>, Vec<Aabb>) = (0..g.triangles.len())
                .into_par_iter()
                .with_min_len(4096)
                .map(|ti| {
                    let triangle = Primitive::Triangle {
                        mesh: mi as u32,
                        triangle: ti as u32,
                    };
                    (triangle, Aabb::from_points(&g.triangle(ti)))
                })
                .unzip();
            prims.extend(p);
            bounds.extend(b);
        }
        // Instances cost at least as much as a shape behind a transform.
        let shapes = objects.len() + instances.len();
        let bvh = match kind {
            AccelKind::Bvh(method) => {
                let triangles = prims.len() - shapes;
                // Leaves are charged by blocks of four where triangles, tested four at a
                // time, are most of the work.
                let leaf_test = if triangles >= shapes * 4 {
                    LeafTest::FourAtOnce
                } else {
                    LeafTest::OneByOne
                };
                let cost = traversal_cost(shapes, triangles);
                let (bvh, order) = Bvh::build_for_cost(&bounds, method, cost, leaf_test);
                prims = order
                    .par_iter()
                    .with_min_len(4096)
                    .map(|&i| {
                        if i == EMPTY_SLOT {
                            Primitive::Empty
                        } else {
                            prims[i as usize]
                        }
                    })
                    .collect();
                Some(bvh)
            }
            AccelKind::BruteForce => None,
        };
        let blocks = triangle_blocks(&prims, &meshes);
        Accel {
            affine_normals: objects.iter().map(Object::affine_normal).collect(),
            objects,
            meshes,
            kind,
            bvh,
            prims,
            blocks,
            instances,
            build_time: start.elapsed(),
        }
    }

    /// The analytic objects, as primitives refer to them.
    pub fn objects(&self) -> &[Object] {
        &self.objects
    }

    /// The meshes, as triangles refer to them.
    pub fn meshes(&self) -> &[Mesh] {
        &self.meshes
    }

    pub fn kind(&self) -> AccelKind {
        self.kind
    }

    pub fn bvh(&self) -> Option<&Bvh> {
        self.bvh.as_ref()
    }

    /// Number of primitives (the slots that hold one).
    pub fn primitive_count(&self) -> usize {
        self.prims.iter().filter(|p| **p != Primitive::Empty).count()
    }

    /// What the scene's geometry and its acceleration structures hold in memory: shared
    /// geometry and its tree counted once.
    pub fn memory(&self) -> MemoryUse {
        let mut geometries: HashMap<*const MeshGeometry, &MeshGeometry> = HashMap::new();
        for m in &self.meshes {
            geometries.insert(Arc::as_ptr(&m.geometry), &m.geometry);
        }
        let mut prototypes: HashMap<*const Prototype, &Prototype> = HashMap::new();
        for inst in &self.instances {
            prototypes.insert(Arc::as_ptr(inst.prototype()), inst.prototype());
        }
        let instances =
            std::mem::size_of_val(self.instances.as_slice()) + prototypes.values().map(|p| p.bytes()).sum::<usize>();
        MemoryUse {
            geometry: geometries.values().map(|g| g.bytes()).sum::<usize>()
                + std::mem::size_of_val(self.objects.as_slice()),
            accel: self.bvh.as_ref().map_or(0, Bvh::bytes)
                + std::mem::size_of_val(self.prims.as_slice())
                + std::mem::size_of_val(self.blocks.as_slice())
                + instances,
            triangles: geometries.values().map(|g| g.triangles.len()).sum(),
            placed_triangles: self.meshes.iter().map(|m| m.geometry.triangles.len()).sum(),
        }
    }

    /// Whether `region` may hold part of a primitive: the tree's boxes by
    /// [`Region::may_meet_box`], then in the leaves each primitive's own bounds by
    /// [`Region::may_meet_solid`] (a placed shape's box under its transform, which is
    /// tighter than its world box). Without a tree every region may.
    pub fn may_meet(&self, region: &impl Region) -> bool {
        let Some(bvh) = &self.bvh else { return true };
        let solid = |p: u32| match self.prims[p as usize] {
            Primitive::Triangle { .. } => {
                let (v0, e1, e2) = self.triangle_at(p);
                Some(Aabb::from_points(&[v0, v0 + e1, v0 + e2]).as_solid())
            }
            Primitive::Object(i) => Some(self.objects[i as usize].solid()),
            Primitive::Instance(i) => Some(self.instances[i as usize].world_bounds().as_solid()),
            Primitive::Empty => None,
        };
        let meets = |p: u32| solid(p).is_some_and(|(centre, half)| region.may_meet_solid(centre, half));
        bvh.any_leaf(|b| region.may_meet_box(b), |prims| prims.into_iter().any(meets))
    }

    /// The bounds of everything in the tree (empty without one).
    pub fn bounds(&self) -> Aabb {
        self.bvh.as_ref().map_or(Aabb::EMPTY, Bvh::bounds)
    }

    /// The triangle of slot `prim` (which holds one): vertex 0 and the two edges.
    #[inline]
    fn triangle_at(&self, prim: u32) -> (Vec3, Vec3, Vec3) {
        let p = prim as usize;
        self.blocks[p / SLOTS].triangle(p % SLOTS)
    }

    /// The mesh and triangle numbers of slot `prim` if it holds a triangle, read from its
    /// block (which the ray test has just brought into the cache) rather than `prims`.
    #[inline(always)]
    fn triangle_ids(&self, prim: u32) -> Option<(u32, u32)> {
        let p = prim as usize;
        self.blocks.get(p / SLOTS)?.ids(p % SLOTS)
    }

    /// The primitive's hit distance below `t_max`; an instance's hit also sets `sub` to
    /// its triangle (a later, closer hit of another primitive leaves a stale value, which
    /// only an instance's hit reads).
    #[inline(always)]
    fn test(&self, prim: u32, ray: &Ray, t_max: f32, sub: &mut u32) -> Option<f32> {
        match self.prims[prim as usize] {
            Primitive::Triangle { .. } => {
                let (v0, e1, e2) = self.triangle_at(prim);
                intersect_triangle(ray.origin, ray.dir, t_max, v0, e1, e2).map(|h| h.t)
            }
            Primitive::Object(i) => self.objects[i as usize].intersect(ray, t_max),
            Primitive::Instance(i) => self.instances[i as usize].intersect(ray, t_max).map(|(t, local)| {
                *sub = local;
                t
            }),
            Primitive::Empty => None,
        }
    }

    /// The nearest hit below `t_max` among a leaf's slots `prims`: its triangles in one
    /// 4-lane test, then the other primitives one by one (so of a triangle and a shape at
    /// exactly the same distance, the triangle wins). A hit sets `sub` to what
    /// [`Hit::sub`] of the hit is, so that the caller need not look the winner up.
    #[inline(always)]
    fn leaf_closest(
        &self,
        prims: std::ops::Range<u32>,
        ray: &Ray,
        mut t_max: f32,
        sub: &mut u32,
    ) -> Option<(f32, u32)> {
        let first = prims.start;
        let mut rest = (1u32 << prims.len()) - 1;
        let mut best = None;
        if let Some(block) = self.blocks.get(first as usize / SLOTS) {
            if let Some((t, lane)) = block.closest(ray.origin, ray.dir, t_max, block.lanes) {
                t_max = t;
                best = Some((t, first + lane as u32));
                *sub = 0;
            }
            rest &= !block.lanes;
        }
        while rest != 0 {
            let prim = first + rest.trailing_zeros();
            rest &= rest - 1;
            let mut local = 0;
            if let Some(t) = self.test(prim, ray, t_max, &mut local) {
                t_max = t;
                best = Some((t, prim));
                *sub = local;
            }
        }
        best
    }

    /// Whether something among a leaf's slots `prims` blocks the ray below `t_max`.
    #[inline(always)]
    fn leaf_occludes(&self, prims: std::ops::Range<u32>, ray: &Ray, t_max: f32) -> bool {
        let first = prims.start;
        let mut rest = (1u32 << prims.len()) - 1;
        if let Some(block) = self.blocks.get(first as usize / SLOTS) {
            if block.hits(ray.origin, ray.dir, t_max, block.lanes).0 != 0 {
                return true;
            }
            rest &= !block.lanes;
        }
        while rest != 0 {
            let prim = first + rest.trailing_zeros();
            rest &= rest - 1;
            if self.occludes(prim, ray, t_max) {
                return true;
            }
        }
        false
    }

    /// Whether the primitive blocks the ray below `t_max` (an any-hit query inside a moving
    /// mesh).
    #[inline(always)]
    fn occludes(&self, prim: u32, ray: &Ray, t_max: f32) -> bool {
        match self.prims[prim as usize] {
            Primitive::Instance(i) => self.instances[i as usize].occluded(ray, t_max),
            _ => self.test(prim, ray, t_max, &mut 0).is_some(),
        }
    }

    /// The hit record of primitive `prim` at `t`; `sub` is the triangle that the last
    /// successful test of an instance reported, which belongs to the hit only when the
    /// mesh is the winner.
    #[inline]
    fn hit(&self, t: f32, prim: u32, sub: u32) -> Hit {
        let sub = match self.prims[prim as usize] {
            Primitive::Instance(_) => sub,
            _ => 0,
        };
        Hit { t, prim, sub }
    }

    /// The closest hit along `ray` within `(0, ray.t_max)`.
    pub fn intersect(&self, ray: &Ray, stats: &mut TraversalStats) -> Option<Hit> {
        let mut sub = 0;
        match &self.bvh {
            Some(bvh) => bvh
                .closest_leaf(ray, stats, |prims, t_max| {
                    self.leaf_closest(prims, ray, t_max, &mut sub)
                })
                .map(|(t, prim)| Hit { t, prim, sub }),
            None => {
                let mut best: Option<Hit> = None;
                let mut t_max = ray.t_max;
                for p in 0..self.prims.len() as u32 {
                    stats.intersection_tests += 1;
                    if let Some(t) = self.test(p, ray, t_max, &mut sub) {
                        t_max = t;
                        best = Some(self.hit(t, p, sub));
                    }
                }
                best
            }
        }
    }

    /// The closest hits of `rays` (`hits[i]` for `rays[i]`), the same as
    /// [`Accel::intersect`] ray by ray, for rays that go the same way: see
    /// [`Bvh::closest_coherent`].
    pub fn intersect_coherent(
        &self,
        rays: &[Ray],
        hits: &mut Vec<Option<Hit>>,
        scratch: &mut CoherentScratch,
        stats: &mut TraversalStats,
    ) {
        hits.clear();
        let Some(bvh) = &self.bvh else {
            hits.extend(rays.iter().map(|r| self.intersect(r, stats)));
            return;
        };
        let mut tests = CoherentTests::new(self, rays, &mut scratch.subs);
        bvh.closest_coherent(rays, stats, &mut scratch.lanes, &mut scratch.closest, &mut tests);
        // Without instances no hit has a triangle of its own to report.
        if self.instances.is_empty() {
            hits.extend(
                scratch
                    .closest
                    .iter()
                    .map(|h| h.map(|(t, prim)| Hit { t, prim, sub: 0 })),
            );
            return;
        }
        let subs = &scratch.subs;
        let found = scratch.closest.iter().zip(subs.iter());
        hits.extend(found.map(|(h, &sub)| h.map(|(t, prim)| self.hit(t, prim, sub))));
    }

    /// Whether anything blocks each of `rays` (`blocked[i]` for `rays[i]`), the same as
    /// [`Accel::occluded`] ray by ray, for rays that go the same way (shadow rays of a
    /// tile towards one light).
    pub fn occluded_coherent(
        &self,
        rays: &[Ray],
        blocked: &mut Vec<bool>,
        scratch: &mut CoherentScratch,
        stats: &mut TraversalStats,
    ) {
        let Some(bvh) = &self.bvh else {
            blocked.clear();
            blocked.extend(rays.iter().map(|r| self.occluded(r, stats)));
            return;
        };
        let mut tests = CoherentTests::new(self, rays, &mut scratch.subs);
        bvh.any_coherent(
            rays,
            stats,
            &mut scratch.lanes,
            &mut scratch.closest,
            blocked,
            &mut tests,
        );
    }

    /// Whether anything blocks `ray` within `(0, ray.t_max)`.
    pub fn occluded(&self, ray: &Ray, stats: &mut TraversalStats) -> bool {
        match &self.bvh {
            Some(bvh) => bvh.any_leaf_hit(ray, stats, |prims, t_max| self.leaf_occludes(prims, ray, t_max)),
            None => (0..self.prims.len() as u32).any(|p| {
                stats.intersection_tests += 1;
                self.occludes(p, ray, ray.t_max)
            }),
        }
    }

    /// The unit shading normal of a hit (outward), for callers that need nothing else;
    /// cheaper than [`Accel::surface`] for analytic shapes.
    pub fn shading_normal(&self, ray: &Ray, hit: Hit) -> Vec3 {
        if let Some((mesh, _)) = self.triangle_ids(hit.prim) {
            let mesh = &self.meshes[mesh as usize];
            // A flat triangle's normal needs neither the hit's barycentrics nor the mesh data.
            if !mesh.geometry.normals.is_empty() {
                return self.surface(ray, hit).ns;
            }
            let (_, e1, e2) = self.triangle_at(hit.prim);
            let n = e1.cross(e2).normalize();
            return if mesh.mirrored { -n } else { n };
        }
        match self.prims[hit.prim as usize] {
            Primitive::Object(i) => self.objects[i as usize].world_normal(ray, hit.t),
            Primitive::Triangle { .. } | Primitive::Instance(_) | Primitive::Empty => self.surface(ray, hit).ns,
        }
    }

    /// Builds the full surface record of a hit found by [`Accel::intersect`].
    pub fn surface(&self, ray: &Ray, hit: Hit) -> SurfaceInteraction {
        let mut si = SurfaceInteraction::EMPTY;
        self.surface_for(ray, hit, &[], &mut si);
        si
    }

    /// [`Accel::surface`], skipping for analytic objects what `needs` says their material
    /// does not read (materials beyond the slice get everything): without a texture or bump
    /// map nothing reads the UV, and a sphere's costs an atan2 and an asin; only a bump map
    /// reads the tangents, two more transformed vectors.
    /// Writes the record to `out`: one returned by value was built on the stack and copied,
    /// and the copy's wide loads stalled on the narrow stores just made.
    ///
    /// The commonest record, an untextured static sphere or plane, is inlined into the
    /// caller's loop over hits: behind a call its normalisation was a latency chain that
    /// the next hit's could not overlap. Everything else is out of line.
    #[inline(always)]
    pub fn surface_for(&self, ray: &Ray, hit: Hit, needs: &[SurfaceNeeds], out: &mut SurfaceInteraction) {
        if let Some((affine, material, i)) = self.plain(hit, needs) {
            let p = ray.at(hit.t);
            write_plain(out, ray, hit.t, p, affine.unit_at(p), material, i);
            return;
        }
        self.general_surface(ray, hit, needs, out);
    }

    /// For a hit of [`Accel::surface_for`]'s inlined case (an analytic object with an
    /// affine normal whose material reads nothing more): that normal, the material and
    /// the object.
    #[inline(always)]
    fn plain(&self, hit: Hit, needs: &[SurfaceNeeds]) -> Option<(&AffineNormal, u32, u32)> {
        if self.triangle_ids(hit.prim).is_some() {
            return None;
        }
        let Primitive::Object(i) = self.prims[hit.prim as usize] else {
            return None;
        };
        let material = self.objects[i as usize].material;
        match (&self.affine_normals[i as usize], need(needs, material)) {
            (Some(affine), SurfaceNeeds::Plain) => Some((affine, material, i)),
            _ => None,
        }
    }

    /// The point, unit geometric normal (outward) and material of a hit of
    /// [`Accel::surface_for`]'s inlined case, for callers that need no more than that;
    /// `None` for every other hit.
    #[inline(always)]
    pub fn plain_point(&self, ray: &Ray, hit: Hit, needs: &[SurfaceNeeds]) -> Option<(Vec3, Vec3, u32)> {
        let (affine, material, _) = self.plain(hit, needs)?;
        let p = ray.at(hit.t);
        Some((p, affine.unit_at(p), material))
    }

    /// [`Accel::surface_for`] of every other hit.
    #[inline(never)]
    fn general_surface(&self, ray: &Ray, hit: Hit, needs: &[SurfaceNeeds], out: &mut SurfaceInteraction) {
        // Each arm stores its record into `out` itself: a record chosen by the `match` was
        // built on the stack and copied, stalling as above.
        if let Some((mesh, triangle)) = self.triangle_ids(hit.prim) {
            let (v0, e1, e2) = self.triangle_at(hit.prim);
            let h = intersect_triangle(ray.origin, ray.dir, f32::INFINITY, v0, e1, e2);
            let (b1, b2) = h.map_or((0.0, 0.0), |h| (h.b1, h.b2));
            let at = TrianglePoint {
                b1,
                b2,
                e1,
                e2,
                mesh,
                triangle,
            };
            *out = triangle_surface(&self.meshes[mesh as usize], ray, hit.t, at, None);
            return;
        }
        match self.prims[hit.prim as usize] {
            Primitive::Object(i) => {
                let o = &self.objects[i as usize];
                object_surface(o, i, ray, hit.t, need(needs, o.material), out);
            }
            Primitive::Triangle { .. } => unreachable!("a triangle's block holds its ids"),
            Primitive::Instance(i) => *out = self.instance_surface(i, ray, hit),
            Primitive::Empty => unreachable!("no query reports an empty slot's hit"),
        }
    }
}

/// The triangles of `prims` (in their final order) by blocks of four slots, for the
/// 4-lane test; none when no slot holds a triangle, so that the leaves of analytic scenes
/// do not look for any.
fn triangle_blocks(prims: &[Primitive], meshes: &[Mesh]) -> Vec<TriangleBlock> {
    if !prims.iter().any(|p| matches!(p, Primitive::Triangle { .. })) {
        return Vec::new();
    }
    TriangleBlock::fill(prims, |p| match *p {
        Primitive::Triangle { mesh, triangle } => {
            let vertices = meshes[mesh as usize].geometry.triangle(triangle as usize);
            Some(((mesh, triangle), vertices))
        }
        _ => None,
    })
}

impl Accel {
    /// The surface record of a hit on an instance or a moving mesh (out of line, to keep it out of the
    /// static meshes' path).
    #[inline(never)]
    fn instance_surface(&self, i: u32, ray: &Ray, hit: Hit) -> SurfaceInteraction {
        let inst = &self.instances[i as usize];
        let xf = inst.placement.transform_at(ray.time);
        let tri = inst.placed(ray, hit.sub, &xf);
        let at = TrianglePoint {
            b1: tri.b1,
            b2: tri.b2,
            e1: tri.e1,
            e2: tri.e2,
            mesh: inst.mesh,
            triangle: tri.triangle,
        };
        triangle_surface(&self.meshes[inst.mesh as usize], ray, hit.t, at, Some(&xf))
    }
}

/// A node visit measured against the scene's average primitive test: a triangle
/// test costs about one visit, a shape (ray transform plus quadric or slab test) about four.
/// Leaves of single shapes cut Test2's tests per ray from 3.6 to 2.1 and its render time by
/// a third, while leaves that small slow the triangle mesh down.
fn traversal_cost(shapes: usize, triangles: usize) -> f32 {
    const SHAPE_COST: f32 = 4.0;
    let n = (shapes + triangles).max(1) as f32;
    n / (shapes as f32 * SHAPE_COST + triangles as f32).max(1.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Transform;
    use crate::shape::{Shape, Sphere};

    fn sphere(at: Vec3, r: f32) -> Object {
        Object {
            name: "s".into(),
            shape: Shape::Sphere(Sphere),
            transform: Transform::from_trs(at, Vec3::ZERO, Vec3::splat(r)).unwrap(),
            motion: None,
            material: 0,
            face_uvs: None,
        }
    }

    /// The memory count adds up what the meshes and the tree hold: for a grid of 2·n²
    /// triangles, the vertices and index triples, then the tree's nodes and one stored
    /// triangle per primitive.
    #[test]
    fn memory_counts_the_geometry_and_the_tree() {
        let n = 20;
        let positions: Vec<Vec3> = (0..=n)
            .flat_map(|y| (0..=n).map(move |x| Vec3::new(x as f32, y as f32, 0.0)))
            .collect();
        let at = |x: u32, y: u32| y * (n + 1) + x;
        let triangles: Vec<[u32; 3]> = (0..n)
            .flat_map(|y| {
                (0..n).flat_map(move |x| {
                    [
                        [at(x, y), at(x + 1, y), at(x, y + 1)],
                        [at(x + 1, y), at(x + 1, y + 1), at(x, y + 1)],
                    ]
                })
            })
            .collect();
        let mesh = Mesh::new(
            "grid",
            MeshGeometry {
                positions,
                triangles,
                ..Default::default()
            },
        );
        let accel = Accel::build(Vec::new(), vec![mesh.clone()], AccelKind::Bvh(SplitMethod::Sah));
        let m = accel.memory();
        let (vertices, tris) = (((n + 1) * (n + 1)) as usize, (2 * n * n) as usize);
        assert_eq!(m.triangles, tris);
        assert_eq!(m.geometry, vertices * 12 + tris * 12);
        let tree = accel.bvh().expect("a tree").bytes();
        assert!(tree > 0);
        let slots = accel.prims.len();
        assert!(slots >= tris && slots.is_multiple_of(SLOTS));
        let blocks = slots / SLOTS * std::mem::size_of::<TriangleBlock>();
        assert_eq!(m.accel, tree + slots * std::mem::size_of::<Primitive>() + blocks);
        let per = m.bytes_per_triangle().expect("triangles");
        assert!((per - (m.geometry + m.accel) as f64 / tris as f64).abs() < 1e-9);
        let none = Accel::build(
            vec![sphere(Vec3::ZERO, 1.0)],
            Vec::new(),
            AccelKind::Bvh(SplitMethod::Sah),
        );
        assert_eq!(none.memory().bytes_per_triangle(), None);

        // Three instances of the grid's geometry: it and its tree are counted once.
        let placed = |x: f32| Mesh {
            placement: Some(Box::new(crate::shape::MeshPlacement {
                frame: Transform::from_trs(Vec3::new(x, 0.0, 0.0), Vec3::ZERO, Vec3::ONE).unwrap(),
                motion: None,
            })),
            ..mesh.clone()
        };
        let three = Accel::build(
            Vec::new(),
            vec![placed(0.0), placed(30.0), placed(60.0)],
            AccelKind::Bvh(SplitMethod::Sah),
        );
        let m3 = three.memory();
        assert_eq!((m3.triangles, m3.placed_triangles), (tris, 3 * tris));
        assert_eq!(m3.geometry, m.geometry);
        let proto = three.instances[0].prototype().bytes();
        assert!(proto >= tree);
        let top = three.bvh().expect("a tree").bytes() + three.prims.len() * std::mem::size_of::<Primitive>();
        assert_eq!(
            m3.accel,
            top + proto + 3 * std::mem::size_of::<instance::MeshInstance>()
        );
    }

    /// The shortcut for flat triangles gives the normal of the full surface record.
    #[test]
    fn flat_triangle_shading_normal_matches_the_surface() {
        for mirrored in [false, true] {
            let geometry = MeshGeometry {
                positions: vec![
                    Vec3::new(-1.0, -1.0, 0.5),
                    Vec3::new(2.0, -1.0, 0.0),
                    Vec3::new(-1.0, 2.0, 0.2),
                ],
                triangles: vec![[0, 1, 2]],
                ..Default::default()
            };
            let mesh = Mesh {
                mirrored,
                ..Mesh::new("tri", geometry)
            };
            let meshes = vec![mesh];
            let accel = Accel::build(Vec::new(), meshes.clone(), AccelKind::Bvh(SplitMethod::Sah));
            let ray = Ray::new(Vec3::new(0.0, 0.0, 5.0), -Vec3::Z);
            let mut st = TraversalStats::default();
            let hit = accel.intersect(&ray, &mut st).expect("hits the triangle");
            let fast = accel.shading_normal(&ray, hit);
            let full = accel.surface(&ray, hit).ns;
            assert!((fast - full).length() < 1e-6, "{fast} vs {full}");
        }
    }

    /// The affine world normal of static spheres and planes (the record without UVs) is
    /// the normal of the full record, which takes the hit to object space, under rotation,
    /// non-uniform and negative scale; the record with UVs but no tangents is the full one
    /// with its tangents zeroed.
    #[test]
    fn affine_normals_match_the_object_space_normal() {
        use crate::sampling::sampler::Rng;
        use crate::shape::Plane;
        let mut rng = Rng::for_sample(1, 2, 3, 4);
        let mut u = |lo: f32, hi: f32| lo + (hi - lo) * rng.next_f32();
        let mut checked = 0;
        for k in 0..200 {
            let shape = if k % 2 == 0 {
                Shape::Sphere(Sphere)
            } else {
                Shape::Plane(Plane)
            };
            let sign = if k % 3 == 0 { -1.0 } else { 1.0 };
            let scale = Vec3::new(u(0.2, 3.0) * sign, u(0.2, 3.0), u(0.2, 3.0));
            let rotation = Vec3::new(u(-3.0, 3.0), u(-3.0, 3.0), u(-3.0, 3.0));
            let at = Vec3::new(u(-20.0, 20.0), u(-20.0, 20.0), u(-20.0, 20.0));
            let object = Object {
                name: "o".into(),
                shape,
                transform: Transform::from_trs(at, rotation, scale).unwrap(),
                motion: None,
                material: 0,
                face_uvs: None,
            };
            assert!(object.affine_normal().is_some());
            let objects = [object];
            let accel = Accel::build(objects.to_vec(), Vec::new(), AccelKind::Bvh(SplitMethod::Sah));
            let mut st = TraversalStats::default();
            for _ in 0..20 {
                let target = objects[0]
                    .transform
                    .point_to_world(Vec3::new(u(-0.9, 0.9), u(-0.9, 0.9), 0.0));
                let origin = target + Vec3::new(u(-30.0, 30.0), u(-30.0, 30.0), u(-30.0, 30.0));
                let ray = Ray::new(origin, (target - origin).normalize());
                let Some(hit) = accel.intersect(&ray, &mut st) else {
                    continue;
                };
                let mut records = [SurfaceInteraction::EMPTY; 3];
                for (needs, si) in [SurfaceNeeds::Plain, SurfaceNeeds::Uv, SurfaceNeeds::Tangents]
                    .iter()
                    .zip(&mut records)
                {
                    accel.surface_for(&ray, hit, std::slice::from_ref(needs), si);
                }
                let [fast, uv, full] = records;
                assert!((fast.ng - full.ng).length() < 2e-4, "{k}: {} vs {}", fast.ng, full.ng);
                assert_eq!(fast.front_face, full.front_face);
                // Without tangents the record is the full one with them zeroed.
                let zeroed = SurfaceInteraction {
                    dpdu: Vec3::ZERO,
                    dpdv: Vec3::ZERO,
                    ..full
                };
                assert_eq!(uv, zeroed, "{k}");
                assert!(full.dpdu.length() > 0.0 && full.dpdv.length() > 0.0, "{k}");
                checked += 1;
            }
        }
        assert!(checked > 2000, "only {checked} hits");
    }

    #[test]
    fn bvh_brute_force_and_surface_agree() {
        let objects: Vec<Object> = (0..50)
            .map(|i| sphere(Vec3::new(i as f32 * 0.7, (i % 7) as f32, (i % 3) as f32), 0.4))
            .collect();
        let mesh = Mesh::new(
            "tri",
            MeshGeometry {
                positions: vec![
                    Vec3::new(-5.0, -5.0, -2.0),
                    Vec3::new(50.0, -5.0, -2.0),
                    Vec3::new(-5.0, 50.0, -2.0),
                ],
                triangles: vec![[0, 1, 2]],
                ..Default::default()
            },
        );
        let meshes = vec![mesh];
        let bvh = Accel::build(objects.clone(), meshes.clone(), AccelKind::Bvh(SplitMethod::Sah));
        let brute = Accel::build(objects.clone(), meshes.clone(), AccelKind::BruteForce);
        let mut st = TraversalStats::default();
        for i in 0..400 {
            let a = i as f32 * 0.1;
            let ray = Ray::new(
                Vec3::new(15.0, 3.0, 20.0),
                Vec3::new(a.sin() * 0.8, a.cos() * 0.5, -1.0).normalize(),
            );
            let h1 = bvh.intersect(&ray, &mut st);
            let h2 = brute.intersect(&ray, &mut st);
            assert_eq!(h1.map(|h| h.t), h2.map(|h| h.t));
            if let (Some(h1), Some(h2)) = (h1, h2) {
                let s1 = bvh.surface(&ray, h1);
                let s2 = brute.surface(&ray, h2);
                assert_eq!(s1.owner, s2.owner);
                assert!((s1.ng.length() - 1.0).abs() < 1e-4);
                assert!(s1.front_face);
            }
            assert_eq!(bvh.occluded(&ray, &mut st), h2.is_some());
        }
    }
}
