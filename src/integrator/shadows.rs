//! Shadow rays queued by the batched integrators: each waits with the term it adds to a
//! pixel when nothing blocks it, and a whole queue is tested by one coherent query.

use super::RayStats;
use crate::accel::CoherentScratch;
use crate::math::{Ray, Vec3};
use crate::scene::Scene;

#[derive(Clone, Debug, Default)]
pub struct ShadowQueue {
    rays: Vec<Ray>,
    /// The pixel (index into the batch) and the term of each ray.
    terms: Vec<(u32, Vec3)>,
    blocked: Vec<bool>,
}

impl ShadowQueue {
    pub fn clear(&mut self) {
        self.rays.clear();
        self.terms.clear();
    }

    /// Queues `ray`, which adds `term` to pixel `pixel` when clear (opaque occluders only).
    #[inline]
    pub fn push(&mut self, ray: Ray, pixel: u32, term: Vec3) {
        self.rays.push(ray);
        self.terms.push((pixel, term));
    }

    /// Traces the queued rays together and adds the terms of the clear ones to `out`.
    pub fn resolve(&mut self, scene: &Scene, out: &mut [Vec3], scratch: &mut CoherentScratch, stats: &mut RayStats) {
        if self.rays.is_empty() {
            return;
        }
        scene.occluded_coherent(&self.rays, &mut self.blocked, scratch, &mut stats.traversal);
        for (&(pixel, term), &blocked) in self.terms.iter().zip(&self.blocked) {
            if !blocked {
                out[pixel as usize] += term;
            }
        }
    }
}
