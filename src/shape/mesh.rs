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
    /// World bounds of the vertices (at the frame for a moving mesh); Generated texture
    /// coordinates are relative to them.
    pub bounds: Aabb,
    /// Set for a mesh that moves during the shutter (motion blur).
    pub motion: Option<Box<MeshMotion>>,
    /// MikkTSpace tangents, for a mesh whose material has a tangent-space Normal Map.
    pub tangents: Option<Box<super::MeshTangents>>,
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
    pub fn triangle(&self, i: usize) -> [Vec3; 3] {
        let [a, b, c] = self.triangles[i];
        [
            self.positions[a as usize],
            self.positions[b as usize],
            self.positions[c as usize],
        ]
    }

    pub fn triangle_bounds(&self, i: usize) -> Aabb {
        Aabb::from_points(&self.triangle(i))
    }
}
