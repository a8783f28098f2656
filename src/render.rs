//! Runs an integrator over the image: square tiles in parallel (rayon), each pixel's
//! samples from their own deterministic stream, so the result is the same for any number
//! of threads.

use crate::camera::Camera;
use crate::film::Film;
use crate::integrator::{Integrator, RayStats};
use crate::math::{Vec2, Vec3};
use crate::sampler::{pixel_offset, Rng};
use crate::scene::Scene;
use rayon::prelude::*;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

const TILE: u32 = 16;

/// Settings of one render that do not come from the scene file.
#[derive(Clone, Copy, Debug)]
pub struct RenderSettings {
    pub spp: u32,
    pub seed: u64,
}

impl Default for RenderSettings {
    fn default() -> Self {
        RenderSettings { spp: 1, seed: 0 }
    }
}

/// What a render produced besides the image.
#[derive(Clone, Copy, Debug, Default)]
pub struct RenderReport {
    pub stats: RayStats,
    pub render_time: Duration,
}

/// Renders the whole image. `progress` is called from worker threads with the number of
/// pixels finished so far.
pub fn render(scene: &Scene, camera: &Camera, integrator: &Integrator, settings: &RenderSettings, progress: &(dyn Fn(u64) + Sync)) -> (Film, RenderReport) {
    let start = Instant::now();
    let (w, h) = (camera.width, camera.height);
    let tiles: Vec<(u32, u32)> = (0..h.div_ceil(TILE)).flat_map(|ty| (0..w.div_ceil(TILE)).map(move |tx| (tx * TILE, ty * TILE))).collect();
    let done = AtomicU64::new(0);
    let results: Vec<(Vec<Vec3>, RayStats)> = tiles
        .par_iter()
        .map(|&(x0, y0)| {
            let (x1, y1) = ((x0 + TILE).min(w), (y0 + TILE).min(h));
            let mut stats = RayStats::default();
            let mut out = Vec::with_capacity(((x1 - x0) * (y1 - y0)) as usize);
            for y in y0..y1 {
                for x in x0..x1 {
                    out.push(render_pixel(scene, camera, integrator, settings, x, y, &mut stats));
                }
            }
            progress(done.fetch_add(out.len() as u64, Ordering::Relaxed) + out.len() as u64);
            (out, stats)
        })
        .collect();

    let mut film = Film::new(w, h);
    film.display_referred = integrator.display_referred();
    let mut stats = RayStats::default();
    for (&(x0, y0), (pixels, s)) in tiles.iter().zip(&results) {
        stats.add(s);
        let tw = (x0 + TILE).min(w) - x0;
        for (i, p) in pixels.iter().enumerate() {
            let (x, y) = (x0 + i as u32 % tw, y0 + i as u32 / tw);
            film.pixels[(y * w + x) as usize] = *p;
        }
    }
    (film, RenderReport { stats, render_time: start.elapsed() })
}

#[inline]
fn render_pixel(scene: &Scene, camera: &Camera, integrator: &Integrator, settings: &RenderSettings, x: u32, y: u32, stats: &mut RayStats) -> Vec3 {
    let spp = settings.spp.max(1);
    let mut sum = Vec3::ZERO;
    for s in 0..spp {
        let mut rng = Rng::for_sample(x, y, s, settings.seed);
        let offset = pixel_offset(s, spp, &mut rng);
        let ray = camera.ray(Vec2::new(x as f32, y as f32) + offset);
        sum += integrator.li(scene, &ray, &mut rng, stats);
    }
    sum / spp as f32
}
