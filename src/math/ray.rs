//! Rays: origin, direction, extent and the shutter time they see the scene at.

use glam::Vec3;

/// A ray `origin + t * dir` valid for `t` in `(0, t_max)`, at `time` in the shutter.
///
/// `dir` is normalised for camera and secondary rays, so `t` is a distance in world units;
/// shapes transform rays into object space without renormalising, which keeps `t` shared
/// between the two spaces.
///
/// `time ∈ [0, 1)` is the fraction of the shutter interval (0 = open) at which the ray
/// sees the scene; moving objects are placed where they are at that time. A camera ray
/// gets its time from the sampler; every ray spawned from a surface must carry the time of
/// the ray that found the surface, which is why secondary rays are made by
/// [`SurfaceInteraction::spawn_ray`](crate::shape::SurfaceInteraction::spawn_ray) (the
/// constructors here start at time 0); Whitted's opaque shadow rays, built from its lanes
/// of lit points, take the time those lanes copied from the record.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    pub origin: Vec3,
    pub dir: Vec3,
    pub t_max: f32,
    pub time: f32,
}

impl Ray {
    /// An unbounded ray at shutter open (camera rays before their time is drawn, tools, tests).
    pub fn new(origin: Vec3, dir: Vec3) -> Self {
        Ray::segment(origin, dir, f32::INFINITY)
    }

    /// A ray limited to `(0, t_max)` at shutter open.
    pub fn segment(origin: Vec3, dir: Vec3, t_max: f32) -> Self {
        Ray {
            origin,
            dir,
            t_max,
            time: 0.0,
        }
    }

    /// The same ray at shutter time `time`.
    #[inline]
    pub fn at_time(self, time: f32) -> Self {
        Ray { time, ..self }
    }

    #[inline]
    pub fn at(&self, t: f32) -> Vec3 {
        self.origin + self.dir * t
    }
}

/// The one place where secondary rays get their origin moved off a surface.
///
/// The hit point is pushed along the geometric normal, to the side the new ray leaves
/// towards, by an amount that scales with the magnitude of the point's coordinates: f32
/// rounding error of an intersection grows with |p|, so a fixed epsilon either leaks at
/// contacts near the origin or causes acne far from it.
#[inline]
pub fn offset_ray_origin(p: Vec3, geometric_normal: Vec3, dir: Vec3) -> Vec3 {
    let scale = ray_offset(p);
    let n = if geometric_normal.dot(dir) < 0.0 {
        -geometric_normal
    } else {
        geometric_normal
    };
    p + n * scale
}

/// The shadow ray from surface point `p` (geometric normal `ng`) towards the point at
/// `dist` along the unit direction `wi`, at time 0: its origin moved off the surface by
/// [`offset_ray_origin`], then aimed from there at that point and ending just short of it
/// (along `wi` the segment would end beside it, inside an emissive surface seen at an
/// angle, which then shadows itself). An infinite `dist` gives the unbounded ray along
/// `wi`. Written with selects, so that a loop of lanes over it vectorises.
#[inline(always)]
pub fn shadow_ray_to(p: Vec3, ng: Vec3, wi: Vec3, dist: f32) -> Ray {
    let origin = offset_ray_origin(p, ng, wi);
    let v = p + wi * dist - origin;
    let len = v.length();
    let finite = dist.is_finite();
    Ray {
        origin,
        dir: if finite { v / len } else { wi },
        t_max: if finite { len * (1.0 - 1e-4) } else { f32::INFINITY },
        time: 0.0,
    }
}

/// How far [`offset_ray_origin`] moves a ray leaving `p`.
#[inline]
pub fn ray_offset(p: Vec3) -> f32 {
    const REL: f32 = 1.0e-4;
    const ABS: f32 = 1.0e-5;
    ABS + REL * p.abs().max_element()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn offset_moves_to_the_side_of_the_new_direction() {
        let p = Vec3::new(100.0, 0.0, 0.0);
        let n = Vec3::Z;
        assert!(offset_ray_origin(p, n, Vec3::Z).z > 0.0);
        assert!(offset_ray_origin(p, n, -Vec3::Z).z < 0.0);
        // grows with the coordinates' magnitude
        let near = offset_ray_origin(Vec3::ZERO, n, Vec3::Z).z;
        let far = offset_ray_origin(p, n, Vec3::Z).z;
        assert!(far > 10.0 * near);
    }
}
