//! The analytic primitives in their canonical object space, and triangles.
//!
//! Every analytic shape is tested in two phases (see `accel`): `intersect` returns only the
//! distance of the nearest hit, and `surface` builds the normal, tangent and UV for the one
//! winning hit from its object-space position; [`surface`] turns any hit, on an object or
//! a triangle, into its world-space record.

mod cone;
mod cube;
mod cylinder;
mod interaction;
pub mod lanes;
mod mesh;
mod object;
mod plane;
mod sphere;
pub mod surface;
mod tangents;
mod torus;
mod triangle;

pub use cone::Cone;
pub use cube::Cube;
pub use cylinder::Cylinder;
pub use interaction::{Owner, SurfaceInteraction, SurfaceNeeds};
pub use lanes::RayArrays;
pub use mesh::{Mesh, MeshGeometry, MeshPlacement};
pub use object::{AffineNormal, Object};
pub use plane::Plane;
pub use sphere::Sphere;
pub use tangents::{MeshTangents, TangentFrame};
pub use torus::Torus;
pub use triangle::{intersect_triangle, TriangleHit};

use crate::math::{Aabb, Vec2, Vec3};

/// Surface data of a hit in object space.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LocalSurface {
    /// Outward geometric normal (not necessarily unit length).
    pub normal: Vec3,
    /// Tangent along increasing `u` (not necessarily unit length); bump mapping builds
    /// its frame from it.
    pub dpdu: Vec3,
    pub uv: Vec2,
}

/// A canonical object-space primitive. Object placement lives in the [`crate::math::Transform`]
/// of the scene object that owns it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Shape {
    Sphere(Sphere),
    Cube(Cube),
    Plane(Plane),
    Torus(Torus),
    Cylinder(Cylinder),
    Cone(Cone),
}

impl Shape {
    /// Distance to the nearest hit of the object-space ray `o + t d` with `0 < t < t_max`.
    /// `d` need not be unit length.
    #[inline]
    pub fn intersect(&self, o: Vec3, d: Vec3, t_max: f32) -> Option<f32> {
        match self {
            Shape::Sphere(s) => s.intersect(o, d, t_max),
            Shape::Cube(s) => s.intersect(o, d, t_max),
            Shape::Plane(s) => s.intersect(o, d, t_max),
            Shape::Torus(s) => s.intersect(o, d, t_max),
            Shape::Cylinder(s) => s.intersect(o, d, t_max),
            Shape::Cone(s) => s.intersect(o, d, t_max),
        }
    }

    /// Normal, tangent and UV at an object-space point on the surface.
    pub fn surface(&self, p: Vec3) -> LocalSurface {
        match self {
            Shape::Sphere(s) => s.surface(p),
            Shape::Cube(s) => s.surface(p),
            Shape::Plane(s) => s.surface(p),
            Shape::Torus(s) => s.surface(p),
            Shape::Cylinder(s) => s.surface(p),
            Shape::Cone(s) => s.surface(p),
        }
    }

    /// Outward normal (not unit) at an object-space surface point, without the UV and
    /// tangent work of [`Shape::surface`] where a shape can skip it.
    #[inline]
    pub fn normal(&self, p: Vec3) -> Vec3 {
        match self {
            Shape::Sphere(_) => p,
            Shape::Plane(_) => Vec3::Z,
            _ => self.surface(p).normal,
        }
    }

    /// Tangent along increasing `v` at an object-space surface point (not unit length;
    /// its length is `|∂p/∂v|`, which bump mapping needs to scale height gradients).
    pub fn dpdv(&self, p: Vec3) -> Vec3 {
        let rho = (p.x * p.x + p.y * p.y).sqrt().max(1e-12);
        let (c, s) = (p.x / rho, p.y / rho);
        match self {
            Shape::Sphere(_) => std::f32::consts::PI * Vec3::new(-c * p.z, -s * p.z, rho),
            Shape::Cube(cube) => cube.dpdv(p),
            Shape::Plane(_) => Vec3::Y * 2.0,
            Shape::Torus(t) => std::f32::consts::TAU * Vec3::new(-p.z * c, -p.z * s, rho - t.major_radius),
            Shape::Cylinder(cyl) => match self.surface(p).normal.z {
                z if z != 0.0 => Vec3::Y * 2.0 * cyl.radius,
                _ => Vec3::Z * 2.0 * cyl.half_depth,
            },
            Shape::Cone(cone) => {
                if self.surface(p).normal == -Vec3::Z {
                    Vec3::Y * 2.0 * cone.radius
                } else {
                    let k = cone.radius / (2.0 * cone.half_depth);
                    2.0 * cone.half_depth * Vec3::new(-k * c, -k * s, 1.0)
                }
            }
        }
    }

    /// Object-space bounds.
    pub fn bounds(&self) -> Aabb {
        match self {
            Shape::Sphere(s) => s.bounds(),
            Shape::Cube(s) => s.bounds(),
            Shape::Plane(s) => s.bounds(),
            Shape::Torus(s) => s.bounds(),
            Shape::Cylinder(s) => s.bounds(),
            Shape::Cone(s) => s.bounds(),
        }
    }

    pub fn kind_name(&self) -> &'static str {
        match self {
            Shape::Sphere(_) => "sphere",
            Shape::Cube(_) => "cube",
            Shape::Plane(_) => "plane",
            Shape::Torus(_) => "torus",
            Shape::Cylinder(_) => "cylinder",
            Shape::Cone(_) => "cone",
        }
    }
}

/// Picks the smallest root in `(0, t_max)` of a sorted pair.
#[inline]
pub(crate) fn nearest_root(t0: f32, t1: f32, t_max: f32) -> Option<f32> {
    if t0 > 0.0 && t0 < t_max {
        Some(t0)
    } else if t1 > 0.0 && t1 < t_max {
        Some(t1)
    } else {
        None
    }
}

/// Distance in `(0, t_max)` at which the ray meets the disk of `radius` around the Z axis
/// in the plane `z`.
#[inline]
pub(crate) fn disk_hit(o: Vec3, d: Vec3, z: f32, radius: f32, t_max: f32) -> Option<f32> {
    let t = (z - o.z) / d.z;
    if !(t > 0.0 && t < t_max) {
        return None;
    }
    let (x, y) = (o.x + t * d.x, o.y + t * d.y);
    (x * x + y * y <= radius * radius).then_some(t)
}

/// The round side of a cylinder or cone at `p`: outward normal `(x, y, nz)`, tangent
/// along the longitude, `u` = longitude, `v = z/depth + 0.5`.
#[inline]
pub(crate) fn round_side(p: Vec3, nz: f32, half_depth: f32) -> LocalSurface {
    LocalSurface {
        normal: Vec3::new(p.x, p.y, nz),
        dpdu: Vec3::new(-p.y, p.x, 0.0) * std::f32::consts::TAU,
        uv: Vec2::new(longitude(p.x, p.y), 0.5 + p.z / (2.0 * half_depth)),
    }
}

/// A disk cap of `radius` facing `normal_z` (±1), mapped planar:
/// `u = (x/radius + 1)/2`, `v = (y/radius + 1)/2`.
#[inline]
pub(crate) fn disk_cap(p: Vec3, normal_z: f32, radius: f32) -> LocalSurface {
    LocalSurface {
        normal: Vec3::new(0.0, 0.0, normal_z),
        dpdu: Vec3::new(2.0 * radius, 0.0, 0.0),
        uv: Vec2::new(0.5 * (p.x / radius + 1.0), 0.5 * (p.y / radius + 1.0)),
    }
}

/// `atan2(y, x)` mapped to `[0, 1)`, the longitude used by the round shapes' UVs.
#[inline]
pub(crate) fn longitude(x: f32, y: f32) -> f32 {
    let u = y.atan2(x) * (0.5 * std::f32::consts::FRAC_1_PI);
    if u < 0.0 {
        u + 1.0
    } else {
        u
    }
}

#[cfg(test)]
pub(crate) mod test_util {
    use super::*;

    /// Numerically checks that `surface(p).normal` is perpendicular to the surface by
    /// comparing with the direction to nearby hits; used by each shape's tests.
    pub fn assert_unit_normal_points_outward(shape: &Shape, p: Vec3) {
        let n = shape.surface(p).normal.normalize();
        // A ray from just outside along -n must hit the surface right there.
        let o = p + n * 1e-2;
        let t = shape.intersect(o, -n, 1.0).expect("ray back along the normal hits");
        assert!((t - 1e-2).abs() < 2e-3, "t = {t} at p = {p}");
    }
}
