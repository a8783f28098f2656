//! The frustum of a film rectangle's camera rays, and which bounding volumes it may meet:
//! what lets the renderer skip tiles that see nothing.

use crate::math::{Aabb, Region, Vec3};

/// A pyramid of camera rays cut at a near and a far depth: four side planes through the
/// camera, and the depths along the view axis.
#[derive(Clone, Copy, Debug)]
pub struct Frustum {
    pub(super) apex: Vec3,
    /// Normals of the side planes, pointing inwards.
    pub(super) sides: [Vec3; 4],
    pub(super) forward: Vec3,
    pub(super) near: f32,
    pub(super) far: f32,
    /// The corners relative to the apex: the near four, then the far four.
    pub(super) corners: [Vec3; 8],
    /// How far the farthest corner is from the apex: the scale of the projections.
    pub(super) reach: f32,
    /// The directions of its edges: the four corner rays, then the two of the near and far
    /// rectangles.
    pub(super) edges: [Vec3; 6],
}

impl Region for Frustum {
    /// False only when the box lies wholly outside one of the frustum's planes (a box that
    /// straddles several may still miss it, see [`Frustum::may_meet_solid`]): the cheap
    /// test for the tree's boxes. NaN from an unbounded box counts as inside.
    fn may_meet_box(&self, b: &Aabb) -> bool {
        // The box corner farthest along `n`, relative to the apex, and the nearest.
        let (lo, hi) = (b.min - self.apex, b.max - self.apex);
        let farthest = |n: Vec3| Vec3::select(n.cmpge(Vec3::ZERO), hi, lo).dot(n);
        let nearest = |n: Vec3| Vec3::select(n.cmpge(Vec3::ZERO), lo, hi).dot(n);
        let outside = self.sides.iter().any(|&n| farthest(n) < 0.0)
            || farthest(self.forward) < self.near
            || nearest(self.forward) > self.far;
        !outside
    }

    /// Exact up to a tolerance: both are convex, so they are apart exactly when some axis
    /// separates them, and for polyhedra it is among the face normals of either and the
    /// cross products of their edges (26 axes here). A separation must exceed a tolerance
    /// far above the rounding of the projections.
    fn may_meet_solid(&self, centre: Vec3, half: [Vec3; 3]) -> bool {
        let centre = centre - self.apex;
        let reach = self.reach + centre.length() + half.iter().map(|h| h.length()).sum::<f32>();
        let apart = |n: Vec3| {
            let (mut lo, mut hi) = (f32::INFINITY, f32::NEG_INFINITY);
            for c in &self.corners {
                let d = c.dot(n);
                (lo, hi) = (lo.min(d), hi.max(d));
            }
            let r = half.iter().map(|h| h.dot(n).abs()).sum::<f32>();
            let m = centre.dot(n);
            let tolerance = 1e-5 * n.length() * reach;
            m - r > hi + tolerance || m + r < lo - tolerance
        };
        let [a, b, c] = half;
        let faces = [b.cross(c), c.cross(a), a.cross(b)];
        let own = self.sides.iter().chain([&self.forward]);
        if own.chain(&faces).any(|&n| apart(n)) {
            return false;
        }
        !half.iter().any(|h| self.edges.iter().any(|&e| apart(h.cross(e))))
    }
}

#[cfg(test)]
mod tests {
    use super::super::tests::desc;
    use super::*;
    use crate::camera::Camera;
    use crate::math::{Ray, Vec2};
    use crate::scene::desc::SensorFit;

    /// A turned, shifted camera and the frustum of one tile of its film.
    fn tile_frustum(within: Aabb) -> (Camera, Vec2, Vec2, Frustum) {
        let mut d = desc((160, 90), 35.0, SensorFit::Auto, (0.05, -0.03));
        d.location = Vec3::new(1.0, -2.0, 0.5);
        d.gaze = Vec3::new(0.3, 1.0, -0.2).normalize();
        d.up = Vec3::Z;
        let cam = Camera::new(&d, None);
        let (lo, hi) = (Vec2::new(32.0, 16.0), Vec2::new(48.0, 32.0));
        let f = cam.frustum(lo, hi, &within).unwrap();
        (cam, lo, hi, f)
    }

    /// Whether the ray meets the parallelepiped `c ± h[0] ± h[1] ± h[2]` within its range.
    fn ray_meets_solid(ray: &Ray, c: Vec3, h: [Vec3; 3]) -> bool {
        let to_local = crate::math::Mat3::from_cols(h[0], h[1], h[2]).inverse();
        let (o, d) = (to_local * (ray.origin - c), to_local * ray.dir);
        Aabb::new(-Vec3::ONE, Vec3::ONE).hit(o, d.recip(), ray.t_max).is_some()
    }

    /// Every box and parallelepiped that a camera ray through the film rectangle meets
    /// within its range is kept by the rectangle's frustum; of the solids around it, those
    /// the exact test culls are met by none of its rays, and it culls more than the box
    /// test does.
    #[test]
    fn frustum_keeps_every_solid_its_rays_meet() {
        let big = Aabb::new(Vec3::splat(-500.0), Vec3::splat(500.0));
        let (cam, lo, hi, f) = tile_frustum(big);
        let mut rng = crate::sampling::sampler::Rng::for_sample(9, 8, 7, 6);
        let rays: Vec<Ray> = (0..256)
            .map(|i| cam.ray(lo + (hi - lo) * Vec2::new((i % 16) as f32 + 0.5, (i / 16) as f32 + 0.5) / 16.0))
            .collect();
        let (mut boxes_kept, mut solids_kept, mut culled_checked) = (0, 0, 0);
        for k in 0..3000 {
            let mut v = || Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) - Vec3::splat(0.5);
            let size = 0.02 + 0.3 * v().x.abs();
            let mut half = [v() * size, v() * size, v() * size];
            if k % 5 == 0 {
                half[2] = Vec3::ZERO; // flat, like a placed plane
            }
            let mut point = |lo: Vec2, hi: Vec2| {
                let u = Vec2::new(rng.next_f32(), rng.next_f32());
                let ray = cam.ray(lo + (hi - lo) * u);
                ray.origin + ray.dir * (ray.t_max * rng.next_f32().powi(4))
            };
            let inside = point(lo, hi);
            let around = point(lo - (hi - lo), hi + (hi - lo));
            let bounds = |c: Vec3| {
                let r = half[0].abs() + half[1].abs() + half[2].abs();
                Aabb::new(c - r, c + r)
            };
            assert!(f.may_meet_box(&bounds(inside)), "box around {inside} culled");
            assert!(f.may_meet_solid(inside, half), "solid around {inside} culled");
            boxes_kept += f.may_meet_box(&bounds(around)) as u32;
            if f.may_meet_solid(around, half) {
                solids_kept += 1;
            } else if k % 5 != 0 {
                culled_checked += 1;
                assert!(
                    !rays.iter().any(|r| ray_meets_solid(r, around, half)),
                    "solid at {around} met but culled"
                );
            }
        }
        assert!(
            solids_kept < boxes_kept,
            "solids kept {solids_kept}, boxes {boxes_kept}"
        );
        assert!(
            solids_kept > 300 && culled_checked > 1000,
            "kept {solids_kept}, culled {culled_checked}"
        );
        // Behind the camera, beyond the far clip, and an unbounded box.
        let around = |p: Vec3| Aabb::new(p - Vec3::splat(0.1), p + Vec3::splat(0.1));
        let centre = cam.ray((lo + hi) * 0.5);
        for b in [
            around(cam.position - centre.dir),
            around(cam.position + centre.dir * 150.0),
        ] {
            assert!(!f.may_meet_box(&b));
            let (c, h) = b.as_solid();
            assert!(!f.may_meet_solid(c, h));
        }
        assert!(f.may_meet_box(&around(cam.position + centre.dir * 50.0)));
        assert!(f.may_meet_box(&Aabb::new(Vec3::splat(f32::NEG_INFINITY), Vec3::splat(f32::INFINITY))));
        // The frustum ends behind the deepest point of the scene.
        let scene = around(cam.position + centre.dir * 5.0);
        let near_scene = tile_frustum(scene).3;
        let (c, h) = around(cam.position + centre.dir * 8.0).as_solid();
        assert!(f.may_meet_solid(c, h) && !near_scene.may_meet_solid(c, h));
        // A thin lens has none.
        let mut d = desc((160, 90), 50.0, SensorFit::Auto, (0.0, 0.0));
        d.dof_enabled = true;
        assert!(Camera::new(&d, None).frustum(lo, hi, &big).is_none());
    }
}
