//! The canonical capped cylinder: side and cap tests, normals and UVs.

use super::{disk_cap, disk_hit, round_side, LocalSurface};
use crate::math::{roots::solve_quadratic, Aabb, Vec3};

/// A capped cylinder around Z: `x² + y² ≤ radius²`, `|z| ≤ depth/2`.
///
/// UVs: the side has `u` = longitude (0 at +X, counter-clockwise) and `v = z/depth + 0.5`;
/// each cap is mapped planar, `u = (x/radius + 1)/2`, `v = (y/radius + 1)/2`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cylinder {
    pub radius: f32,
    pub half_depth: f32,
}

impl Cylinder {
    pub fn new(radius: f32, depth: f32) -> Self {
        Cylinder {
            radius,
            half_depth: 0.5 * depth,
        }
    }

    #[inline]
    pub fn intersect(&self, o: Vec3, d: Vec3, t_max: f32) -> Option<f32> {
        let (r, h) = (self.radius, self.half_depth);
        let mut best = t_max;
        // side
        let a = d.x * d.x + d.y * d.y;
        if a > 0.0 {
            let b = 2.0 * (o.x * d.x + o.y * d.y);
            let c = o.x * o.x + o.y * o.y - r * r;
            if let Some((t0, t1)) = solve_quadratic(a, b, c) {
                for t in [t0, t1] {
                    if t > 0.0 && t < best && (o.z + t * d.z).abs() <= h {
                        best = t;
                        break;
                    }
                }
            }
        }
        for z in [-h, h] {
            if let Some(t) = disk_hit(o, d, z, r, best) {
                best = t;
            }
        }
        (best < t_max).then_some(best)
    }

    pub fn surface(&self, p: Vec3) -> LocalSurface {
        let (r, h) = (self.radius, self.half_depth);
        let radial = (p.x * p.x + p.y * p.y).sqrt();
        // Which part was hit: whichever surface the point is closest to.
        let side_dist = (radial - r).abs();
        let cap_dist = (p.z.abs() - h).abs();
        if side_dist <= cap_dist {
            round_side(p, 0.0, h)
        } else {
            disk_cap(p, p.z.signum(), r)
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
    fn side_and_caps() {
        let c = Cylinder::new(1.0, 2.0);
        assert!((c.intersect(Vec3::new(-5.0, 0.0, 0.5), Vec3::X, f32::INFINITY).unwrap() - 4.0).abs() < 1e-5);
        assert!((c.intersect(Vec3::new(0.2, 0.3, 5.0), -Vec3::Z, f32::INFINITY).unwrap() - 4.0).abs() < 1e-5);
        assert!((c.intersect(Vec3::new(0.2, 0.3, -5.0), Vec3::Z, f32::INFINITY).unwrap() - 4.0).abs() < 1e-5);
        // above the top, parallel to it: miss
        assert!(c.intersect(Vec3::new(-5.0, 0.0, 1.5), Vec3::X, f32::INFINITY).is_none());
        // from inside through the cap
        assert!((c.intersect(Vec3::ZERO, Vec3::Z, f32::INFINITY).unwrap() - 1.0).abs() < 1e-6);
        // diagonal that enters through the cap and leaves through the side
        let d = Vec3::new(1.0, 0.0, -1.0).normalize();
        let t = c.intersect(Vec3::new(-0.5, 0.0, 1.5), d, f32::INFINITY).unwrap();
        assert!((t - 0.5 * 2f32.sqrt()).abs() < 1e-5);
        let s = Shape::Cylinder(c);
        assert_unit_normal_points_outward(&s, Vec3::new(0.0, 1.0, 0.3));
        assert_unit_normal_points_outward(&s, Vec3::new(0.1, 0.2, 1.0));
        assert_unit_normal_points_outward(&s, Vec3::new(0.1, 0.2, -1.0));
    }
}
