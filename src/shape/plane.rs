//! The canonical plane square: its ray test and Blender's plane UVs.

use super::LocalSurface;
use crate::math::{Aabb, Vec2, Vec3};

/// The square [-1, 1]² in the z = 0 plane, two-sided, normal +Z. A file's four corners
/// become this square under an affine transform. UVs are Blender's plane primitive:
/// `u = (x + 1)/2`, `v = (y + 1)/2`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Plane;

impl Plane {
    #[inline]
    pub fn intersect(&self, o: Vec3, d: Vec3, t_max: f32) -> Option<f32> {
        let t = -o.z / d.z;
        if !(t > 0.0 && t < t_max) {
            return None;
        }
        let p = o + d * t;
        (p.x.abs() <= 1.0 && p.y.abs() <= 1.0).then_some(t)
    }

    pub fn surface(&self, p: Vec3) -> LocalSurface {
        LocalSurface {
            normal: Vec3::Z,
            dpdu: Vec3::X * 2.0,
            uv: Vec2::new(0.5 * (p.x + 1.0), 0.5 * (p.y + 1.0)),
        }
    }

    pub fn bounds(&self) -> Aabb {
        Aabb::new(Vec3::new(-1.0, -1.0, 0.0), Vec3::new(1.0, 1.0, 0.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hits_inside_square_only() {
        let p = Plane;
        assert_eq!(
            p.intersect(Vec3::new(0.5, 0.5, 2.0), -Vec3::Z, f32::INFINITY),
            Some(2.0)
        );
        assert_eq!(
            p.intersect(Vec3::new(0.5, 0.5, -2.0), Vec3::Z, f32::INFINITY),
            Some(2.0)
        );
        assert_eq!(p.intersect(Vec3::new(1.5, 0.5, 2.0), -Vec3::Z, f32::INFINITY), None);
        assert_eq!(p.intersect(Vec3::new(0.5, 0.5, 2.0), Vec3::X, f32::INFINITY), None);
        assert_eq!(p.surface(Vec3::new(-1.0, 1.0, 0.0)).uv, Vec2::new(0.0, 1.0));
    }
}
