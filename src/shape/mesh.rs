//! Triangle meshes: vertices, normals, UVs and triangles, static in world space or moving
//! with their object over the shutter.

use crate::math::{Aabb, Mat4, Motion, Vec2, Vec3};

/// A triangle mesh. A static mesh has its vertices already in world space (transforming
/// once at load keeps triangles out of the per-ray transform path); a moving one keeps
/// them in object space, placed at each ray's time by [`Mesh::motion`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    pub name: String,
    /// World space, or object space when the mesh moves.
    pub positions: Vec<Vec3>,
    /// Per-vertex unit normals (in the space of `positions`), or empty for flat shading.
    pub normals: Vec<Vec3>,
    /// Per-vertex UVs, or empty.
    pub uvs: Vec<Vec2>,
    pub triangles: Vec<[u32; 3]>,
    pub material: u32,
    /// The object matrix mirrored space: the winding of the faces is reversed relative to
    /// their outward side.
    pub mirrored: bool,
    /// Bounds of the vertices in object space (the entry's `matrix`'s); Generated texture
    /// coordinates are relative to them.
    pub bounds: Aabb,
    /// Set for a mesh that moves during the shutter (motion blur).
    pub motion: Option<Box<MeshMotion>>,
    /// MikkTSpace tangents, for a mesh whose material has a tangent-space Normal Map.
    pub tangents: Option<Box<super::MeshTangents>>,
    /// Per vertex, the attributes its material reads (RGBA), in the order of the
    /// material's attribute names; empty for one the mesh lacks (it reads as zero).
    pub attributes: Vec<Vec<[f32; 4]>>,
}

/// How a moving mesh is placed.
#[derive(Clone, Debug, PartialEq)]
pub struct MeshMotion {
    /// Object-to-world over the shutter.
    pub motion: Motion,
    /// Object-to-world at the frame. Texture coordinates of a point of a moving mesh are
    /// those the point has in the static scene (world space at the frame, like every static
    /// mesh), so textures stay on the surface as it moves.
    pub frame: Mat4,
}

impl Mesh {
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
    /// mesh moves), interpolated linearly with the barycentrics, as Cycles does.
    pub fn attributes_at(&self, i: usize, p: Vec3, placement: Option<&crate::math::Transform>, out: &mut [[f32; 4]]) {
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
    pub fn barycentrics_at(&self, i: usize, p: Vec3, placement: Option<&crate::math::Transform>) -> (f32, f32) {
        let [a, b, c] = self.triangle(i);
        let q = placement.map_or(p, |xf| xf.point_to_object(p));
        super::tangents::barycentrics(a, b, c, q)
    }

    pub fn triangle_bounds(&self, i: usize) -> Aabb {
        Aabb::from_points(&self.triangle(i))
    }
}
