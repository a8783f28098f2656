//! Runs an integrator over the image: square tiles in parallel (rayon), each pixel's
//! samples from their own deterministic stream, so the result is the same for any number
//! of threads.

use crate::camera::Camera;
use crate::film::Film;
use crate::integrator::{Integrator, RayStats};
use crate::math::{Vec2, Vec3};
use crate::sampler::{pixel_offset, shutter_time, PathRandom, Rng, Sobol};
use crate::sampling::sample_blackman_harris;
use crate::scene::Scene;
use rayon::prelude::*;
use std::ops::Range;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

const TILE: u32 = 16;

/// Settings of one render that do not come from the scene file.
#[derive(Clone, Copy, Debug)]
pub struct RenderSettings {
    pub spp: u32,
    pub seed: u64,
    /// Blackman–Harris pixel filter of this width in pixels (support ±width, Cycles'
    /// convention); 0 keeps the stratified box over the pixel.
    pub filter_width: f32,
    /// Progressive rendering: passes of doubling sample counts until the next pass would
    /// end after this limit (at least one sample, at most `spp`).
    pub time_limit: Option<Duration>,
}

impl Default for RenderSettings {
    fn default() -> Self {
        RenderSettings {
            spp: 1,
            seed: 0,
            filter_width: 0.0,
            time_limit: None,
        }
    }
}

/// What a render produced besides the image.
#[derive(Clone, Copy, Debug, Default)]
pub struct RenderReport {
    pub stats: RayStats,
    pub render_time: Duration,
    /// Samples per pixel actually taken (less than asked when a time limit stopped it).
    pub samples: u32,
}

/// Renders the whole image. `progress` is called from worker threads with the number of
/// pixel samples finished so far, over all passes.
pub fn render(
    scene: &Scene,
    camera: &Camera,
    integrator: &Integrator,
    settings: &RenderSettings,
    progress: &(dyn Fn(u64) + Sync),
) -> (Film, RenderReport) {
    let start = Instant::now();
    let (w, h) = (camera.width, camera.height);
    let spp = settings.spp.max(1);
    let mut film = Film::new(w, h);
    film.display_referred = integrator.display_referred();
    let mut stats = RayStats::default();
    let mut done = 0;
    let mut pass = 1;
    while done < spp {
        let samples = match settings.time_limit {
            None => done..spp,
            Some(_) => done..(done + pass).min(spp),
        };
        let pass_start = Instant::now();
        stats.add(&render_pass(
            scene,
            camera,
            integrator,
            settings,
            samples.clone(),
            &mut film,
            progress,
        ));
        done = samples.end;
        pass *= 2;
        if let Some(limit) = settings.time_limit {
            // The next pass doubles the samples, so it takes about twice as long.
            if start.elapsed() + 2 * pass_start.elapsed() > limit {
                break;
            }
        }
    }
    for p in &mut film.pixels {
        *p /= done as f32;
    }
    (
        film,
        RenderReport {
            stats,
            render_time: start.elapsed(),
            samples: done,
        },
    )
}

/// Adds the sum of samples `samples` of every pixel to `film`, tile by tile in parallel.
fn render_pass(
    scene: &Scene,
    camera: &Camera,
    integrator: &Integrator,
    settings: &RenderSettings,
    samples: Range<u32>,
    film: &mut Film,
    progress: &(dyn Fn(u64) + Sync),
) -> RayStats {
    let (w, h) = (camera.width, camera.height);
    let tiles: Vec<(u32, u32)> = (0..h.div_ceil(TILE))
        .flat_map(|ty| (0..w.div_ceil(TILE)).map(move |tx| (tx * TILE, ty * TILE)))
        .collect();
    let done = AtomicU64::new(0);
    // Samples of earlier passes, and samples per pixel in this one.
    let base = samples.start as u64 * w as u64 * h as u64;
    let per_pixel = samples.len() as u64;
    let results: Vec<(Vec<Vec3>, RayStats)> = tiles
        .par_iter()
        .map(|&(x0, y0)| {
            let (x1, y1) = ((x0 + TILE).min(w), (y0 + TILE).min(h));
            let mut stats = RayStats::default();
            let mut out = Vec::with_capacity(((x1 - x0) * (y1 - y0)) as usize);
            for y in y0..y1 {
                for x in x0..x1 {
                    out.push(render_pixel(
                        scene,
                        camera,
                        integrator,
                        settings,
                        samples.clone(),
                        x,
                        y,
                        &mut stats,
                    ));
                }
            }
            let finished = done.fetch_add(out.len() as u64, Ordering::Relaxed) + out.len() as u64;
            progress(base + finished * per_pixel);
            (out, stats)
        })
        .collect();
    let mut stats = RayStats::default();
    for (&(x0, y0), (pixels, s)) in tiles.iter().zip(&results) {
        stats.add(s);
        let tw = (x0 + TILE).min(w) - x0;
        for (i, p) in pixels.iter().enumerate() {
            let (x, y) = (x0 + i as u32 % tw, y0 + i as u32 / tw);
            film.pixels[(y * w + x) as usize] += *p;
        }
    }
    stats
}

// Not inlined into the tile loop: when it was (after the motion-blur changes grew its
// callees), the normals integrator on an 80k-triangle mesh lost 7% and Whitted 4%.
#[inline(never)]
#[allow(clippy::too_many_arguments)]
fn render_pixel(
    scene: &Scene,
    camera: &Camera,
    integrator: &Integrator,
    settings: &RenderSettings,
    samples: Range<u32>,
    x: u32,
    y: u32,
    stats: &mut RayStats,
) -> Vec3 {
    let spp = settings.spp.max(1);
    // Ray times are drawn only when something moves, so static images stay as they were.
    let moving = scene.has_motion();
    let mut sum = Vec3::ZERO;
    for s in samples {
        if let Integrator::Path(path) = integrator {
            // The filter, the lens, the shutter time (moving scenes) and the path take
            // successive Sobol dimensions.
            let mut sobol = Sobol::new(x, y, s, settings.seed);
            let film = Vec2::new(x as f32, y as f32) + filter_offset(sobol.next_2d(), settings.filter_width);
            let lens = sobol.next_2d();
            let mut ray = if camera.lens_radius > 0.0 {
                camera.ray_lens(film, lens)
            } else {
                camera.ray(film)
            };
            if moving {
                ray.time = sobol.next_f32();
            }
            sum += path.li(scene, &ray, &mut sobol, stats);
            continue;
        }
        let mut rng = Rng::for_sample(x, y, s, settings.seed);
        // Strata need the final count; a time-limited render may stop early, so it jitters.
        let u = if settings.time_limit.is_some() && spp > 1 {
            rng.next_2d()
        } else {
            pixel_offset(s, spp, &mut rng)
        };
        let film = Vec2::new(x as f32, y as f32) + filter_offset(u, settings.filter_width);
        let mut ray = if camera.lens_radius > 0.0 {
            camera.ray_lens(film, rng.next_2d())
        } else {
            camera.ray(film)
        };
        if moving {
            let count = if settings.time_limit.is_some() { 1 } else { spp };
            ray.time = shutter_time(x, y, settings.seed, s, count, &mut rng);
        }
        sum += integrator.li(scene, &ray, &mut rng, stats);
    }
    sum
}

/// Moves a stratified point of the pixel square to a filter-distributed offset from the
/// pixel corner: Cycles samples the filter by importance, separably in x and y.
#[inline]
fn filter_offset(u: Vec2, width: f32) -> Vec2 {
    if width <= 0.0 {
        return u;
    }
    let warp = |u: f32| 0.5 + (2.0 * sample_blackman_harris(u) - 1.0) * width;
    Vec2::new(warp(u.x), warp(u.y))
}
