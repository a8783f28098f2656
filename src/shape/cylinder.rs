use super::{longitude, LocalSurface};
use crate::math::{roots::solve_quadratic, Aabb, Vec2, Vec3};
use std::f32::consts::TAU;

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
        Cylinder { radius, half_depth: 0.5 * depth }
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
        // caps
        if d.z != 0.0 {
            for z in [-h, h] {
                let t = (z - o.z) / d.z;
                if t > 0.0 && t < best {
                    let (x, y) = (o.x + t * d.x, o.y + t * d.y);
                    if x * x + y * y <= r * r {
                        best = t;
                    }
                }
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
            LocalSurface {
                normal: Vec3::new(p.x, p.y, 0.0),
                dpdu: Vec3::new(-p.y, p.x, 0.0) * TAU,
                uv: Vec2::new(longitude(p.x, p.y), 0.5 + p.z / (2.0 * h)),
            }
        } else {
            let s = p.z.signum();
            LocalSurface {
                normal: Vec3::new(0.0, 0.0, s),
                dpdu: Vec3::new(2.0 * r, 0.0, 0.0),
                uv: Vec2::new(0.5 * (p.x / r + 1.0), 0.5 * (p.y / r + 1.0)),
            }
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
