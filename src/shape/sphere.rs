//! The canonical unit sphere: its ray test, normal and Blender's UV-sphere UVs.

use super::{longitude, nearest_root, LocalSurface};
use crate::math::{Aabb, Vec2, Vec3};
use std::f32::consts::{FRAC_1_PI, TAU};

/// The unit sphere at the origin. UVs follow Blender's UV sphere: `u = 0.5 + atan2(y, x)/2π`
/// (so +X is u = 0.5), `v = 0.5 + asin(z)/π` (south pole 0, north pole 1).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Sphere;

impl Sphere {
    #[inline]
    pub fn intersect(&self, o: Vec3, d: Vec3, t_max: f32) -> Option<f32> {
        // Ray Tracing Gems ch. 7: the discriminant from the perpendicular distance to the
        // centre loses no precision when the origin is far away.
        let a = d.length_squared();
        let b = -o.dot(d) / a; // parameter of the point closest to the centre
        let perp = o + d * b;
        let disc = 1.0 - perp.length_squared();
        if disc < 0.0 {
            return None;
        }
        let h = (disc / a).sqrt();
        nearest_root(b - h, b + h, t_max)
    }

    pub fn surface(&self, p: Vec3) -> LocalSurface {
        let u = (longitude(p.x, p.y) + 0.5).fract();
        let v = 0.5 + p.z.clamp(-1.0, 1.0).asin() * FRAC_1_PI;
        LocalSurface {
            normal: p,
            dpdu: Vec3::new(-p.y, p.x, 0.0) * TAU,
            uv: Vec2::new(u, v),
        }
    }

    pub fn bounds(&self) -> Aabb {
        Aabb::new(Vec3::splat(-1.0), Vec3::splat(1.0))
    }
}

#[cfg(test)]
mod tests {
    use super::super::{test_util::*, Shape};
    use super::*;

    #[test]
    fn hits_front_back_and_misses() {
        let s = Sphere;
        assert!((s.intersect(Vec3::new(0.0, 0.0, -5.0), Vec3::Z, f32::INFINITY).unwrap() - 4.0).abs() < 1e-5);
        // non-unit direction: t scales
        assert!(
            (s.intersect(Vec3::new(0.0, 0.0, -5.0), Vec3::Z * 2.0, f32::INFINITY)
                .unwrap()
                - 2.0)
                .abs()
                < 1e-5
        );
        // from inside: the far root
        assert!((s.intersect(Vec3::ZERO, Vec3::X, f32::INFINITY).unwrap() - 1.0).abs() < 1e-6);
        // behind, beyond t_max, and a miss
        assert!(s.intersect(Vec3::new(0.0, 0.0, 5.0), Vec3::Z, f32::INFINITY).is_none());
        assert!(s.intersect(Vec3::new(0.0, 0.0, -5.0), Vec3::Z, 3.9).is_none());
        assert!(s
            .intersect(Vec3::new(0.0, 1.01, -5.0), Vec3::Z, f32::INFINITY)
            .is_none());
        // far away origin keeps precision
        let t = s
            .intersect(Vec3::new(0.0, 0.0, -1.0e4), Vec3::Z, f32::INFINITY)
            .unwrap();
        assert!((t - 9999.0).abs() < 1e-2);
    }

    #[test]
    fn uv_matches_blender_uv_sphere() {
        let uv = |p: Vec3| Sphere.surface(p).uv;
        assert!((uv(Vec3::X) - Vec2::new(0.5, 0.5)).length() < 1e-6);
        assert!((uv(Vec3::Y) - Vec2::new(0.75, 0.5)).length() < 1e-6);
        let p = Vec3::new(0.5, 0.5, -std::f32::consts::FRAC_1_SQRT_2);
        assert!((uv(p) - Vec2::new(0.625, 0.25)).length() < 1e-5);
        assert_unit_normal_points_outward(&Shape::Sphere(Sphere), Vec3::new(0.6, 0.0, 0.8));
    }
}
