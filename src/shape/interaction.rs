//! The surface record of a hit in world space (point, normals, UVs, tangents, owner), and
//! what a material needs of it.

use crate::math::{offset_ray_origin, Ray, Vec2, Vec3};

/// Which scene element a hit belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Owner {
    Object(u32),
    Mesh { mesh: u32, triangle: u32 },
}

/// What shading reads of a surface record on a material besides the point, the normals and
/// the side, so that records can skip the rest for materials that do not read it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SurfaceNeeds {
    /// Nothing more (no texture, no bump map).
    Plain,
    /// The UV (a texture).
    Uv,
    /// The UV and the tangents `dpdu`, `dpdv` (a bump map).
    Tangents,
}

/// The full surface record of the closest hit, in world space.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfaceInteraction {
    pub t: f32,
    pub p: Vec3,
    /// Unit geometric normal, on the shape's outward side.
    pub ng: Vec3,
    /// Unit shading normal (interpolated for smooth meshes), on the same side as `ng`.
    pub ns: Vec3,
    pub uv: Vec2,
    /// Tangents along +u and +v in world space (not unit; their lengths are |∂p/∂u|, |∂p/∂v|).
    /// Zero in records made for a material that does not read them ([`SurfaceNeeds`]).
    pub dpdu: Vec3,
    pub dpdv: Vec3,
    /// The ray arrived from the outward side.
    pub front_face: bool,
    pub material: u32,
    pub owner: Owner,
    /// Shutter time of the ray that found the hit; rays leaving the surface inherit it.
    pub time: f32,
}

impl Default for SurfaceInteraction {
    fn default() -> Self {
        SurfaceInteraction::EMPTY
    }
}

impl SurfaceInteraction {
    /// A record with every field zero, to fill buffers that are then written in place.
    pub const EMPTY: SurfaceInteraction = SurfaceInteraction {
        t: 0.0,
        p: Vec3::ZERO,
        ng: Vec3::ZERO,
        ns: Vec3::ZERO,
        uv: Vec2::ZERO,
        dpdu: Vec3::ZERO,
        dpdv: Vec3::ZERO,
        front_face: false,
        material: 0,
        owner: Owner::Object(0),
        time: 0.0,
    };

    /// A ray leaving the surface along `dir`: its origin moved off the surface to the side
    /// `dir` goes (see [`offset_ray_origin`]), at the time of the ray that arrived. How
    /// integrators make secondary rays, so none forgets the time (Whitted's opaque shadow
    /// rays, built from its lanes of lit points, take the time the lanes copied from here).
    #[inline]
    pub fn spawn_ray(&self, dir: Vec3) -> Ray {
        Ray::new(offset_ray_origin(self.p, self.ng, dir), dir).at_time(self.time)
    }

    /// Like [`SurfaceInteraction::spawn_ray`], limited to `(0, t_max)`.
    #[inline]
    pub fn spawn_segment(&self, dir: Vec3, t_max: f32) -> Ray {
        Ray {
            t_max,
            ..self.spawn_ray(dir)
        }
    }

    /// The shading normal turned towards the side the ray came from.
    #[inline]
    pub fn facing_normal(&self) -> Vec3 {
        if self.front_face {
            self.ns
        } else {
            -self.ns
        }
    }
}
