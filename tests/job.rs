//! The library's one call from a scene to a film (`job::RenderJob`): what it takes from the
//! scene, what the options override, and the errors it gives for options that cannot be.

mod common;

use common::*;
use raytracer::integrator::IntegratorKind;
use raytracer::job::{JobError, RenderJob, RenderOptions};
use raytracer::render::PixelRegion;
use raytracer::scene;
use std::path::Path;

const SCENE: &str = "FORMAT raytracer 1\nSCENE_SETTINGS\nsamples 12\nseed 5\nanimated_seed 1\nframe_current 3\n\
    denoising 1\nbackground_color 0.2 0.2 0.2\n\
    CAMERAS 2\nname Front\nlocation 0 -6 1\ngaze 0 1 0\nup 0 0 1\nfocal 35\nsensor 36 24\nresolution 64 36\n\
    clip_start 0.1\nclip_end 100\n\
    name Side\nlocation 6 0 1\ngaze -1 0 0\nup 0 0 1\nfocal 35\nsensor 36 24\nresolution 32 18\nclip_start 0.1\nclip_end 100\n\
    LIGHTS 1\nname L\nlocation 2 -2 5\nintensity 500\nlight_type POINT\n\
    SPHERES 1\nname Ball\nlocation 0 0 1\nscale 1 1 1\n";

fn job(options: RenderOptions) -> Result<RenderJob, JobError> {
    let parsed = scene::parse_str(SCENE, Path::new("job.txt")).unwrap_or_else(|e| panic!("{e}"));
    RenderJob::new(&parsed.desc, options)
}

#[test]
fn the_scene_gives_the_defaults_and_options_override_them() {
    let path = job(RenderOptions::default()).unwrap();
    assert_eq!(path.settings.spp, 12, "the path tracer takes the scene's samples");
    assert_ne!(path.settings.seed, 5, "an animated seed changes with the frame");
    assert_eq!((path.camera.width, path.camera.height), (64, 36));
    // The scene asks for denoising, which only a build without a denoiser leaves out.
    let denoise_warned = path.warnings().iter().any(|w| w.contains("denoising"));
    assert_eq!(denoise_warned, !raytracer::film::denoise::AVAILABLE);
    let whitted = job(RenderOptions {
        integrator: IntegratorKind::Whitted,
        camera: Some("Side".into()),
        seed: Some(9),
        ..Default::default()
    })
    .unwrap();
    assert_eq!(whitted.settings.spp, 1, "the other integrators take 1 sample");
    assert_eq!(whitted.settings.seed, 9);
    assert_eq!((whitted.camera.width, whitted.camera.height), (32, 18));
    assert!(whitted.warnings().iter().any(|w| w.contains("path-tracer samples")));
    assert!(whitted
        .warnings()
        .iter()
        .any(|w| w.contains("denoising applies to the path tracer")));
    assert_eq!(whitted.total_samples(), 32 * 18);
}

#[test]
fn options_that_cannot_be_are_errors_that_say_why() {
    let unknown = job(RenderOptions {
        camera: Some("Top".into()),
        ..Default::default()
    });
    let message = unknown.err().expect("an unknown camera").to_string();
    assert_eq!(message, "no camera named `Top` (the scene has: Front, Side)");
    let outside = job(RenderOptions {
        region: Some(PixelRegion {
            x0: 0,
            y0: 0,
            x1: 65,
            y1: 10,
        }),
        ..Default::default()
    });
    let message = outside.err().expect("a region outside the frame").to_string();
    assert!(message.contains("reaches outside the 64x36 frame"), "{message}");
    let view = job(RenderOptions {
        view: Some("No Such View".into()),
        ..Default::default()
    })
    .unwrap();
    assert!(view.display().is_err(), "an unknown view fails before any rendering");
}

#[test]
fn a_cropped_region_is_the_region_of_the_whole_frame() {
    let options = RenderOptions {
        integrator: IntegratorKind::Whitted,
        spp: Some(2),
        ..Default::default()
    };
    let whole = film(&job(options.clone()).unwrap());
    let region = PixelRegion {
        x0: 10,
        y0: 5,
        x1: 40,
        y1: 30,
    };
    let part = film(
        &job(RenderOptions {
            region: Some(region),
            crop: true,
            threads: Some(1),
            ..options
        })
        .unwrap(),
    );
    assert_eq!((part.width, part.height), (30, 25));
    for y in 0..25 {
        for x in 0..30 {
            assert_eq!(part.get(x, y), whole.get(x + 10, y + 5), "pixel {x},{y}");
        }
    }
}
