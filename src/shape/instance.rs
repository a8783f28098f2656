use super::{Cube, LocalSurface, Shape};
use crate::math::{Aabb, Ray, Transform, Vec2, Vec3};

/// A scene object: a canonical shape placed by a transform, with its material.
#[derive(Clone, Debug, PartialEq)]
pub struct Object {
    pub name: String,
    pub shape: Shape,
    pub transform: Transform,
    pub material: u32,
    /// Cubes with their own UV map: the UVs of each face's corners (see [`Cube::face_uv`]).
    pub face_uvs: Option<Box<[[Vec2; 4]; 6]>>,
}

impl Object {
    /// Nearest hit distance along the world ray; `t` is shared between spaces because the
    /// object-space direction is not renormalised.
    #[inline]
    pub fn intersect(&self, ray: &Ray, t_max: f32) -> Option<f32> {
        let o = self.transform.point_to_object(ray.origin);
        let d = self.transform.vector_to_object(ray.dir);
        self.shape.intersect(o, d, t_max)
    }

    /// Object-space surface data at world distance `t` along `ray`, and the object-space
    /// point.
    pub fn local_surface(&self, ray: &Ray, t: f32) -> (Vec3, LocalSurface) {
        let o = self.transform.point_to_object(ray.origin);
        let d = self.transform.vector_to_object(ray.dir);
        let p = o + d * t;
        (p, self.shape.surface(p))
    }

    /// The UV at an object-space surface point: the shape's own layout unless the object
    /// carries a UV map of its own.
    pub fn uv(&self, p_obj: Vec3, shape_uv: Vec2) -> Vec2 {
        match &self.face_uvs {
            Some(faces) => Cube::face_uv(faces, p_obj),
            None => shape_uv,
        }
    }

    pub fn world_bounds(&self) -> Aabb {
        self.transform.bounds_to_world(self.shape.bounds())
    }
}
