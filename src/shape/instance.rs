use super::{Cube, LocalSurface, Shape};
use crate::math::{Aabb, Motion, Ray, Transform, Vec2, Vec3};
use std::borrow::Cow;

/// A scene object: a canonical shape placed by a transform, with its material.
#[derive(Clone, Debug, PartialEq)]
pub struct Object {
    pub name: String,
    pub shape: Shape,
    /// Where a static object is. A moving object is placed by [`Object::motion`] instead
    /// (this is then its pose at the frame, for reference only): code that needs the
    /// placement of a hit uses [`Object::transform_at`] with the ray's time.
    pub transform: Transform,
    /// Canonical-shape-to-world over the shutter for an object that moves (motion blur).
    pub motion: Option<Box<Motion>>,
    pub material: u32,
    /// Cubes with their own UV map: the UVs of each face's corners (see [`Cube::face_uv`]).
    pub face_uvs: Option<Box<[[Vec2; 4]; 6]>>,
}

/// Out of line, so the interpolation's code stays out of the static shapes' test in the
/// top-level traversal loop.
#[inline(never)]
fn moving_ray_to_object(m: &Motion, ray: &Ray) -> (Vec3, Vec3) {
    let to_object = m.to_object_at(ray.time);
    (
        to_object.transform_point3(ray.origin),
        to_object.transform_vector3(ray.dir),
    )
}

impl Object {
    /// Nearest hit distance along the world ray; `t` is shared between spaces because the
    /// object-space direction is not renormalised. A moving object is tested where it is
    /// at the ray's time.
    #[inline]
    pub fn intersect(&self, ray: &Ray, t_max: f32) -> Option<f32> {
        let (o, d) = self.ray_to_object(ray);
        self.shape.intersect(o, d, t_max)
    }

    /// The ray's origin and direction in object space (at the ray's time when moving).
    #[inline]
    fn ray_to_object(&self, ray: &Ray) -> (Vec3, Vec3) {
        match &self.motion {
            None => (
                self.transform.point_to_object(ray.origin),
                self.transform.vector_to_object(ray.dir),
            ),
            Some(m) => moving_ray_to_object(m, ray),
        }
    }

    /// The object's placement at shutter time `time` (the static transform when it does
    /// not move).
    #[inline]
    pub fn transform_at(&self, time: f32) -> Cow<'_, Transform> {
        match &self.motion {
            None => Cow::Borrowed(&self.transform),
            Some(m) => Cow::Owned(m.transform_at(time)),
        }
    }

    /// Object-space surface data at world distance `t` along `ray`, and the object-space
    /// point.
    pub fn local_surface(&self, ray: &Ray, t: f32) -> (Vec3, LocalSurface) {
        let (o, d) = self.ray_to_object(ray);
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

    /// World bounds; for a moving object, of everything it covers during the shutter.
    pub fn world_bounds(&self) -> Aabb {
        match &self.motion {
            None => self.transform.bounds_to_world(self.shape.bounds()),
            Some(m) => m.swept_bounds(self.shape.bounds()),
        }
    }
}
