//! Triangle meshes: a mesh's geometry (vertices, normals, UVs, triangles), which several
//! meshes may share, and where each mesh puts it: in world space, or placed by a transform
//! (an instance of shared geometry, or a mesh that moves over the shutter).

use crate::math::{Aabb, Mat4, Motion, Transform, Vec2, Vec3};
use std::sync::Arc;

/// What Blender's mesh data-block holds: one triangle mesh's vertex data, in the space its
/// [`Mesh`] says, shared by every mesh that shows it (instances).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MeshGeometry {
    /// World space (a mesh without a placement) or object space.
    pub positions: Vec<Vec3>,
    /// Per-vertex unit normals (in the space of `positions`), or empty for flat shading.
    pub normals: Vec<Vec3>,
    /// Per-vertex UVs, or empty.
    pub uvs: Vec<Vec2>,
    pub triangles: Vec<[u32; 3]>,
    /// Bounds of the vertices in object space (the entry's `matrix`'s); Generated texture
    /// coordinates are relative to them.
    pub bounds: Aabb,
    /// MikkTSpace tangents, for a mesh whose material has a tangent-space Normal Map.
    pub tangents: Option<Box<super::MeshTangents>>,
    /// Per vertex, the attributes its material reads (RGBA), in the order of the
    /// material's attribute names; empty for one the mesh lacks (it reads as zero).
    pub attributes: Vec<Vec<[f32; 4]>>,
}

/// One mesh of the scene: its geometry, its material and where it is. A static mesh used
/// once has its vertices already in world space (transforming once at load keeps its
/// triangles out of the per-ray transform path); an instance and a moving mesh keep them
/// in object space, placed by [`Mesh::placement`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    pub name: String,
    pub geometry: Arc<MeshGeometry>,
    pub material: u32,
    /// The object matrix mirrored space: the winding of the faces is reversed relative to
    /// their outward side.
    pub mirrored: bool,
    /// Set for a mesh whose vertices are in object space.
    pub placement: Option<Box<MeshPlacement>>,
}

/// Where a mesh with object-space vertices is.
#[derive(Clone, Debug, PartialEq)]
pub struct MeshPlacement {
    /// Object-to-world at the frame: where a static instance is at every time. Texture
    /// coordinates of a point of a moving mesh are those the point has at the frame (like
    /// every static mesh's), so textures stay on the surface as it moves.
    pub frame: Transform,
    /// Object-to-world over the shutter, for a mesh that moves (motion blur).
    pub motion: Option<Motion>,
}

impl MeshPlacement {
    /// The object-to-world transform at shutter time `t`.
    pub fn transform_at(&self, t: f32) -> Transform {
        match &self.motion {
            Some(m) => m.transform_at(t),
            None => self.frame,
        }
    }

    /// The world-to-object matrix at shutter time `t`.
    #[inline]
    pub fn to_object_at(&self, t: f32) -> Mat4 {
        match &self.motion {
            Some(m) => m.to_object_at(t),
            None => self.frame.to_object,
        }
    }

    /// World bounds of everything the object-space box `b` covers during the shutter.
    pub fn world_bounds(&self, b: Aabb) -> Aabb {
        match &self.motion {
            Some(m) => m.swept_bounds(b),
            None => self.frame.bounds_to_world(b),
        }
    }
}

impl MeshGeometry {
    /// Bytes its vertex data, triangles, tangents and attributes hold.
    pub fn bytes(&self) -> usize {
        use std::mem::size_of_val;
        let tangents = self.tangents.as_ref().map_or(0, |t| {
            size_of_val(t.tangents.as_slice()) + size_of_val(t.normals.as_slice())
        });
        let attributes: usize = self.attributes.iter().map(|a| size_of_val(a.as_slice())).sum();
        size_of_val(self.positions.as_slice())
            + size_of_val(self.normals.as_slice())
            + size_of_val(self.uvs.as_slice())
            + size_of_val(self.triangles.as_slice())
            + tangents
            + attributes
    }

    pub fn triangle(&self, i: usize) -> [Vec3; 3] {
        let [a, b, c] = self.triangles[i];
        [
            self.positions[a as usize],
            self.positions[b as usize],
            self.positions[c as usize],
        ]
    }

    /// The attributes at world point `p` of triangle `i` (placed by `placement` when the
    /// vertices are in object space), interpolated linearly with the barycentrics, as
    /// Cycles does.
    pub fn attributes_at(&self, i: usize, p: Vec3, placement: Option<&Transform>, out: &mut [[f32; 4]]) {
        let [a, b, c] = self.triangle(i);
        let q = placement.map_or(p, |xf| xf.point_to_object(p));
        let (b1, b2) = super::tangents::barycentrics(a, b, c, q);
        let b0 = 1.0 - b1 - b2;
        let [ia, ib, ic] = self.triangles[i].map(|k| k as usize);
        for (o, values) in out.iter_mut().zip(&self.attributes) {
            if values.is_empty() {
                continue;
            }
            let (va, vb, vc) = (values[ia], values[ib], values[ic]);
            *o = std::array::from_fn(|k| va[k] * b0 + vb[k] * b1 + vc[k] * b2);
        }
    }

    /// Cycles' barycentrics (u, v) of point `p` of triangle `i`: the weights of its second
    /// and third corners.
    pub fn barycentrics_at(&self, i: usize, p: Vec3, placement: Option<&Transform>) -> (f32, f32) {
        let [a, b, c] = self.triangle(i);
        let q = placement.map_or(p, |xf| xf.point_to_object(p));
        super::tangents::barycentrics(a, b, c, q)
    }

    pub fn triangle_bounds(&self, i: usize) -> Aabb {
        Aabb::from_points(&self.triangle(i))
    }
}

impl Mesh {
    /// A mesh of material 0 with `geometry` in world space.
    pub fn new(name: impl Into<String>, geometry: MeshGeometry) -> Mesh {
        Mesh {
            name: name.into(),
            geometry: Arc::new(geometry),
            ..Default::default()
        }
    }

    /// The transform that places the vertices at shutter time `t`; `None` when they are in
    /// world space.
    pub fn transform_at(&self, t: f32) -> Option<Transform> {
        self.placement.as_ref().map(|p| p.transform_at(t))
    }

    /// World bounds of everything the mesh covers during the shutter.
    pub fn world_bounds(&self) -> Aabb {
        match &self.placement {
            Some(p) => p.world_bounds(self.geometry.bounds),
            None => Aabb::from_points(&self.geometry.positions),
        }
    }

    /// Triangle `i` in world space at the frame.
    pub fn world_triangle(&self, i: usize) -> [Vec3; 3] {
        let t = self.geometry.triangle(i);
        match &self.placement {
            Some(p) => t.map(|v| p.frame.point_to_world(v)),
            None => t,
        }
    }

    /// Whether the mesh moves during the shutter.
    pub fn moves(&self) -> bool {
        self.placement.as_ref().is_some_and(|p| p.motion.is_some())
    }
}
