use crate::math::{Aabb, Vec2, Vec3};

/// A triangle mesh with its vertices already in world space (transforming once at load
/// keeps triangles out of the per-ray transform path).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    pub name: String,
    pub positions: Vec<Vec3>,
    /// Per-vertex unit normals, or empty for flat shading.
    pub normals: Vec<Vec3>,
    /// Per-vertex UVs, or empty.
    pub uvs: Vec<Vec2>,
    pub triangles: Vec<[u32; 3]>,
    pub material: u32,
    /// The object matrix mirrored space: the winding of the faces is reversed relative to
    /// their outward side.
    pub mirrored: bool,
    /// World bounds of the vertices (Generated texture coordinates are relative to them).
    pub bounds: Aabb,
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
