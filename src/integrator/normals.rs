//! The normals integrator: the shading normal as a colour (a debugging view, display-referred).

use super::{CameraRays, RayStats, Transparency};
use crate::accel::Hit;
use crate::math::{Ray, Vec3};
use crate::sampling::sampler::Rng;
use crate::scene::Scene;

/// Shows the world-space shading normal as colour: `0.5·(n + 1)`, with `n` turned to face
/// the camera (as Cycles' Normal pass does for back faces). Rays that miss show the
/// background colour as the Standard view would display it.
#[derive(Clone, Debug)]
pub struct Normals {
    background: Vec3,
}

impl Normals {
    pub fn new(scene: &Scene) -> Self {
        let bg = scene.background();
        Normals {
            background: Vec3::new(srgb(bg.x), srgb(bg.y), srgb(bg.z)),
        }
    }

    #[inline]
    pub fn li(&self, scene: &Scene, ray: &Ray, _rng: &mut Rng, stats: &mut RayStats) -> Vec3 {
        let hit = scene.intersect(ray, &mut stats.traversal);
        self.li_hit(scene, ray, hit, stats)
    }

    /// [`Normals::li_hit`] of a ray that meets nothing.
    pub fn camera_miss(&self) -> Vec3 {
        self.background
    }

    /// Adds [`Normals::li_hit`] of each camera ray to its sum; with a transparent film a
    /// ray that meets nothing adds nothing but its transparency (a debugging view: holdouts
    /// show their normals).
    pub fn li_batch(
        &self,
        scene: &Scene,
        camera: CameraRays,
        sums: &mut [Vec3],
        mut alpha: Transparency,
        stats: &mut RayStats,
    ) {
        let rays = camera.rays.iter().zip(camera.hits.iter());
        for (i, ((ray, &hit), sum)) in rays.zip(sums.iter_mut()).enumerate() {
            if hit.is_none() && alpha.world {
                stats.rays += 1;
                alpha.add(i as u32, 1.0);
            } else {
                *sum += self.li_hit(scene, ray, hit, stats);
            }
        }
    }

    /// [`Normals::li`] for a ray whose closest hit is already known.
    #[inline]
    pub fn li_hit(&self, scene: &Scene, ray: &Ray, hit: Option<Hit>, stats: &mut RayStats) -> Vec3 {
        stats.rays += 1;
        match hit {
            Some(hit) => {
                stats.hits += 1;
                0.5 * (scene.facing_normal(ray, hit) + Vec3::ONE)
            }
            None => self.background,
        }
    }
}

/// The sRGB OETF of a linear value clipped to [0, 1].
fn srgb(x: f32) -> f32 {
    let x = x.clamp(0.0, 1.0);
    if x <= 0.003_130_8 {
        12.92 * x
    } else {
        1.055 * x.powf(1.0 / 2.4) - 0.055
    }
}
