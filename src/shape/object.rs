//! A scene object: a canonical shape placed by a (possibly moving) transform, with its
//! material, and the object-to-world maps of its hits.

use super::{Cube, LocalSurface, Shape};
use crate::math::{Aabb, Mat3, Motion, Ray, Transform, Vec2, Vec3};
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

/// A world normal that is an affine function of the world hit point, `m·p + c` (not unit
/// length): true of static spheres and planes, whose surface record then needs neither the
/// hit taken back to object space nor a branch on the shape.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AffineNormal {
    pub m: Mat3,
    pub c: Vec3,
    /// The unit normal when it is the same everywhere (`m = 0`, a plane), normalised once
    /// here rather than at every hit.
    pub constant: Option<Vec3>,
}

impl AffineNormal {
    #[inline]
    pub fn at(&self, p: Vec3) -> Vec3 {
        self.m * p + self.c
    }

    /// The unit normal at `p`.
    #[inline(always)]
    pub fn unit_at(&self, p: Vec3) -> Vec3 {
        match self.constant {
            Some(n) => n,
            None => self.at(p).normalize(),
        }
    }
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

    /// The unit world normal at distance `t` along `ray`, through object space (at the
    /// ray's time when moving).
    #[inline(always)]
    pub fn world_normal(&self, ray: &Ray, t: f32) -> Vec3 {
        let xf = self.transform_at(ray.time);
        let p = xf.point_to_object(ray.origin) + xf.vector_to_object(ray.dir) * t;
        xf.normal_to_world(self.shape.normal(p))
    }

    /// The object's world normal as an affine function of the world point, where it is one.
    ///
    /// With world-to-object `p_o = A·p + b`, normals go to world by `Aᵀ` (the inverse
    /// transpose of object-to-world). A unit sphere's object normal is `p_o`, so its world
    /// normal is `Aᵀ(A·p + b) = (AᵀA)·p + Aᵀb`; a plane's is `Aᵀ·z` everywhere.
    pub fn affine_normal(&self) -> Option<AffineNormal> {
        if self.motion.is_some() {
            return None;
        }
        let a = Mat3::from_mat4(self.transform.to_object);
        let b = self.transform.to_object.w_axis.truncate();
        let at = a.transpose();
        match self.shape {
            Shape::Sphere(_) => Some(AffineNormal {
                m: at * a,
                c: at * b,
                constant: None,
            }),
            Shape::Plane(_) => {
                let c = at * Vec3::Z;
                Some(AffineNormal {
                    m: Mat3::ZERO,
                    c,
                    constant: Some(c.normalize()),
                })
            }
            _ => None,
        }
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

    /// Where the object can be, as a parallelepiped (centre and half edges) for
    /// [`crate::math::Region::may_meet_solid`]: a static object's canonical box under its
    /// transform, a moving one's swept world box.
    pub fn solid(&self) -> (Vec3, [Vec3; 3]) {
        if self.motion.is_some() {
            return self.world_bounds().as_solid();
        }
        let (c, [x, y, z]) = self.shape.bounds().as_solid();
        let m = &self.transform.to_world;
        let axis = |v: Vec3| m.transform_vector3(v);
        (m.transform_point3(c), [axis(x), axis(y), axis(z)])
    }

    /// World bounds; for a moving object, of everything it covers during the shutter.
    pub fn world_bounds(&self) -> Aabb {
        match &self.motion {
            None => self.transform.bounds_to_world(self.shape.bounds()),
            Some(m) => m.swept_bounds(self.shape.bounds()),
        }
    }
}
