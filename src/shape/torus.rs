use super::{longitude, LocalSurface};
use crate::math::{Aabb, Vec2, Vec3};

/// PLACEHOLDER — being replaced by the torus helper.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Torus {
    pub major_radius: f32,
    pub minor_radius: f32,
}

impl Torus {
    pub fn new(major_radius: f32, minor_radius: f32) -> Self {
        Torus { major_radius, minor_radius }
    }
    pub fn intersect(&self, _o: Vec3, _d: Vec3, _t_max: f32) -> Option<f32> {
        None
    }
    pub fn surface(&self, p: Vec3) -> LocalSurface {
        LocalSurface { normal: p, dpdu: Vec3::X, uv: Vec2::new(longitude(p.x, p.y), 0.0) }
    }
    pub fn bounds(&self) -> Aabb {
        let (a, b) = (self.major_radius + self.minor_radius, self.minor_radius);
        Aabb::new(Vec3::new(-a, -a, -b), Vec3::new(a, a, b))
    }
}
