//! The canonical capped cone (Blender's cone primitive): side and base tests, normals, UVs.

use super::{disk_cap, disk_hit, round_side, LocalSurface};
use crate::math::{roots::solve_quadratic, Aabb, Vec3};

/// A capped cone around Z like Blender's cone primitive: base disk of `radius` at
/// z = −depth/2, apex at z = +depth/2.
///
/// UVs: the side has `u` = longitude and `v = z/depth + 0.5` (0 at the base, 1 at the apex);
/// the base is mapped planar like the cylinder's caps.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cone {
    pub radius: f32,
    pub half_depth: f32,
}

impl Cone {
    pub fn new(radius: f32, depth: f32) -> Self {
        Cone {
            radius,
            half_depth: 0.5 * depth,
        }
    }

    /// Radius shrinks linearly: `ρ(z) = k (h − z)` with `k = radius / depth`.
    #[inline]
    fn slope(&self) -> f32 {
        self.radius / (2.0 * self.half_depth)
    }

    #[inline]
    pub fn intersect(&self, o: Vec3, d: Vec3, t_max: f32) -> Option<f32> {
        let (r, h, k) = (self.radius, self.half_depth, self.slope());
        let k2 = k * k;
        let mut best = t_max;
        // side: x² + y² = k² (h − z)²
        let hz = h - o.z;
        let a = d.x * d.x + d.y * d.y - k2 * d.z * d.z;
        let b = 2.0 * (o.x * d.x + o.y * d.y + k2 * hz * d.z);
        let c = o.x * o.x + o.y * o.y - k2 * hz * hz;
        if let Some((t0, t1)) = solve_quadratic(a, b, c) {
            for t in [t0, t1] {
                // The quadric is a double cone; keep the nappe below the apex.
                if t > 0.0 && t < best && (o.z + t * d.z).abs() <= h {
                    best = t;
                    break;
                }
            }
        }
        if let Some(t) = disk_hit(o, d, -h, r, best) {
            best = t;
        }
        (best < t_max).then_some(best)
    }

    pub fn surface(&self, p: Vec3) -> LocalSurface {
        let (r, h, k) = (self.radius, self.half_depth, self.slope());
        let radial = (p.x * p.x + p.y * p.y).sqrt();
        let rho = k * (h - p.z);
        // Distances to the side (along the normal) and to the base plane decide the part.
        let side_dist = (radial - rho).abs() / (1.0 + k * k).sqrt();
        let cap_dist = (p.z + h).abs();
        if side_dist <= cap_dist {
            round_side(p, k * radial, h)
        } else {
            disk_cap(p, -1.0, r)
        }
    }

    pub fn bounds(&self) -> Aabb {
        let (r, h) = (self.radius, self.half_depth);
        Aabb::new(Vec3::new(-r, -r, -h), Vec3::new(r, r, h))
    }
}

#[cfg(test)]
mod tests {
    use super::super::{test_util::*, Shape};
    use super::*;

    #[test]
    fn side_base_and_apex() {
        let c = Cone::new(1.0, 2.0);
        // at z = 0 the radius is 0.5
        assert!((c.intersect(Vec3::new(-5.0, 0.0, 0.0), Vec3::X, f32::INFINITY).unwrap() - 4.5).abs() < 1e-5);
        // through the base from below
        assert!((c.intersect(Vec3::new(0.3, 0.0, -5.0), Vec3::Z, f32::INFINITY).unwrap() - 4.0).abs() < 1e-5);
        // from above towards the apex region: hits the side where ρ = 0.3, z = 0.4
        let t = c.intersect(Vec3::new(0.3, 0.0, 5.0), -Vec3::Z, f32::INFINITY).unwrap();
        assert!((t - 4.6).abs() < 1e-4);
        // the upper nappe of the double cone is not part of the shape
        assert!(c.intersect(Vec3::new(-5.0, 0.0, 1.5), Vec3::X, f32::INFINITY).is_none());
        let s = Shape::Cone(c);
        assert_unit_normal_points_outward(&s, Vec3::new(0.5, 0.0, 0.0));
        assert_unit_normal_points_outward(&s, Vec3::new(0.2, 0.1, -1.0));
    }
}
