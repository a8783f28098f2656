//! What Whitted's Russian roulette of light rays (`--min-weight`, default 1/255) changes:
//! fewer rays, and on the course scenes an image that is the exact ray tree's within
//! noise, with the same mean (a cut-off at the same weight, POV-Ray's `adc_bailout`,
//! darkens Test2 by the light of every second reflection).

mod common;

use common::*;
use raytracer::color::{Display, ViewTransform};
use raytracer::film::{encode, Film};
use raytracer::integrator::{IntegratorKind, RayStats, DEFAULT_MIN_WEIGHT};
use raytracer::job::{RenderOptions, Rendered};
use raytracer::metrics::{flip, RgbImage32, DEFAULT_PPD};

fn render_with(name: &str, max_depth: u32, min_weight: f32) -> (Film, RayStats) {
    let job = seed_job(
        name,
        RenderOptions {
            integrator: IntegratorKind::Whitted,
            resolution: Some((320, 180)),
            spp: Some(4),
            max_depth,
            min_weight: Some(min_weight),
            ..Default::default()
        },
    );
    let Rendered { film, report, .. } = job.run(&|_| {}).unwrap();
    (film, report.stats)
}

fn mean(film: &Film) -> f64 {
    let sum: f64 = film.pixels.iter().map(|p| (p.x + p.y + p.z) as f64).sum();
    sum / (3 * film.pixels.len()) as f64
}

fn check(name: &str, fewer_rays: f64) {
    let (exact, exact_stats) = render_with(name, 5, 0.0);
    let (rr, rr_stats) = render_with(name, 5, DEFAULT_MIN_WEIGHT);
    // All that the rays below the first reflection add (Test2's all weigh less than
    // 1/255, so this is what a cut-off would lose there).
    let (shallow, _) = render_with(name, 1, 0.0);
    let ray_ratio = rr_stats.rays as f64 / exact_stats.rays as f64;
    let (m0, m1, deep) = (mean(&exact), mean(&rr), mean(&exact) - mean(&shallow));
    let display = Display::new(ViewTransform::AgX);
    let image = |f: &Film| RgbImage32::from_rgb8(&encode(f, &display));
    let f = flip(&image(&exact), &image(&rr), DEFAULT_PPD).mean;
    println!(
        "{name}: rays {ray_ratio:.4} of the exact tree's, mean {m0:.6} -> {m1:.6} ({:+.2e}; deep rays add {:.2e}), FLIP {f:.5}",
        m1 / m0 - 1.0,
        deep / m0
    );
    assert!(
        ray_ratio < fewer_rays,
        "{name}: rays {ray_ratio:.4} of the exact tree's"
    );
    assert!(
        (m1 - m0).abs() < 0.5 * deep,
        "{name}: mean {m0} -> {m1}, the deep rays add {deep}"
    );
    assert!(f < 0.002, "{name}: FLIP {f} against the exact tree");
}

#[test]
fn test1_roulette_is_unbiased_and_saves_rays() {
    check("Test1", 0.97);
}

#[test]
fn test2_roulette_is_unbiased_and_saves_rays() {
    check("Test2", 0.97);
}
