use super::{LocalSurface, Shape};
use crate::math::{Aabb, Ray, Transform, Vec3};

/// A scene object: a canonical shape placed by a transform, with its material.
#[derive(Clone, Debug, PartialEq)]
pub struct Object {
    pub name: String,
    pub shape: Shape,
    pub transform: Transform,
    pub material: u32,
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

    pub fn world_bounds(&self) -> Aabb {
        self.transform.bounds_to_world(self.shape.bounds())
    }
}
