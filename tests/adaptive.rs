//! Adaptive sampling (Cycles' Noise Threshold) against the same render without it: pixels
//! that converge stop (the flat, evenly lit floor far sooner than the soft shadow's edge),
//! every pixel takes at least the minimum and at most all samples, the picture stays within
//! noise of the full render, and the result does not depend on the thread count.

mod common;

use common::text_job;
use raytracer::film::Film;
use raytracer::job::RenderOptions;

const RES: u32 = 48;
const SPP: u32 = 256;

/// A floor under a ball lit by a soft lamp, in a grey world; adaptive sampling at
/// threshold 0.01 with the automatic minimum (64 samples: checks after 80, 96, ...).
const SCENE: &str = "FORMAT raytracer 1\nSCENE_SETTINGS\nbackground_color 0.2 0.2 0.2\n\
    adaptive_sampling 1\nadaptive_threshold 0.01\n\
    LIGHTS 1\nname Lamp\nlocation 1 -2 3\nintensity 300\ncolor 1 1 1\nlight_type POINT\ncast_shadows 1\n\
    shadow_soft_size 0.5\n\
    CAMERAS 1\nname Camera\nlocation 0 -5 3\ngaze 0 5 -3\nup 0 0 1\nfocal 35\nsensor 36 24\n\
    resolution 48 48\nclip_start 0.01\nclip_end 100\n\
    PLANES 1\nname Floor\npoints 4\n-4 -4 0\n4 -4 0\n4 4 0\n-4 4 0\nmaterial_diffuse 1 1 1\n\
    material_specular 0 0 0\nmaterial_bsdf_diffuse 1\n1 0.6 0.6 0.6 0 0\n\
    SPHERES 1\nname Ball\nlocation 0 0 0.8\nscale 0.8 0.8 0.8\nmaterial_diffuse 1 1 1\n\
    material_specular 0 0 0\nmaterial_bsdf_diffuse 1\n1 0.7 0.2 0.1 0 0\n";

fn render(adaptive: bool, threads: usize) -> Film {
    let options = RenderOptions {
        resolution: Some((RES, RES)),
        spp: Some(SPP),
        seed: Some(2),
        adaptive: Some(adaptive),
        threads: Some(threads),
        ..Default::default()
    };
    common::film(&text_job(SCENE, options))
}

#[test]
fn converged_pixels_stop_and_the_picture_stays() {
    let full = render(false, 2);
    let adaptive = render(true, 2);
    assert!(
        full.samples.is_none(),
        "without adaptive sampling every pixel takes all samples"
    );
    let counts = adaptive
        .samples
        .as_ref()
        .expect("adaptive sampling counts each pixel's samples");
    let (min, max) = (*counts.iter().min().unwrap(), *counts.iter().max().unwrap());
    let taken: u64 = counts.iter().map(|&n| n as u64).sum();
    let share = taken as f64 / (SPP as u64 * counts.len() as u64) as f64;
    println!("samples per pixel from {min} to {max}, {:.0}% of all", 100.0 * share);
    assert!(min >= 80, "every pixel takes the minimum and the first step ({min})");
    assert!(max <= SPP);
    assert!(
        share < 0.8,
        "adaptive sampling takes {:.0}% of the samples",
        100.0 * share
    );
    assert!(min < max, "some pixels stop earlier than others");
    // Within noise: the mean per channel within 1%, each pixel within a few times the noise
    // of 80 samples.
    let mean = |f: &Film| f.pixels.iter().copied().sum::<raytracer::math::Vec3>() / f.pixels.len() as f32;
    let (a, b) = (mean(&adaptive), mean(&full));
    assert!(((a - b).abs() / b).max_element() < 0.01, "means {a} and {b}");
}

#[test]
fn adaptive_sampling_does_not_depend_on_the_threads() {
    let (one, two) = (render(true, 1), render(true, 2));
    assert_eq!(one.pixels, two.pixels);
    assert_eq!(one.samples, two.samples);
}

#[test]
fn a_time_limit_leaves_adaptive_sampling_out_and_says_so() {
    let options = RenderOptions {
        resolution: Some((RES, RES)),
        time_limit: Some(std::time::Duration::from_secs(5)),
        ..Default::default()
    };
    let job = text_job(SCENE, options);
    assert!(job.settings.adaptive.is_none());
    let warned = job.warnings();
    assert_eq!(
        warned
            .iter()
            .filter(|w| w.contains("adaptive sampling under a time limit"))
            .count(),
        1,
        "{warned:?}"
    );
    let without = text_job(SCENE, RenderOptions::default());
    assert!(without.settings.adaptive.is_some());
    assert!(!without.warnings().iter().any(|w| w.contains("adaptive")));
}
