//! The renderer traces a tile's samples together: camera rays through the coherent query,
//! Whitted's ray trees level by level and the path tracer's paths round by round. Each
//! pixel must come out exactly as its one ray traced alone (`Integrator::li`), bit for bit:
//! per pixel the terms are added in the same order either way. One sample per pixel, so the
//! film holds each sample's value undivided.

mod common;

use common::*;
use raytracer::accel::AccelKind;
use raytracer::accel::SplitMethod;
use raytracer::camera::Camera;
use raytracer::film::Film;
use raytracer::integrator::{Integrator, IntegratorKind, RayStats};
use raytracer::math::{Vec2, Vec3};
use raytracer::render::{render, RenderSettings};
use raytracer::sampling::sampler::{jitter, JitterKeys, PathRandom, PixelStratum, Rng, Sobol};
use raytracer::scene::Scene;

/// The seed of the one-sample renders.
const SEED: u64 = 3;

/// One sample per pixel of the whole image, as the renderer traces it.
fn render_one_sample(scene: &Scene, camera: &Camera, integrator: &Integrator) -> Film {
    let settings = RenderSettings {
        spp: 1,
        seed: SEED,
        ..Default::default()
    };
    render(scene, camera, integrator, &settings, &|_| {}).0
}

/// The first sample of pixel `(x, y)` traced on its own (`Integrator::li`).
fn sample_alone(scene: &Scene, camera: &Camera, integrator: &Integrator, x: u32, y: u32) -> Vec3 {
    let mut stats = RayStats::default();
    let pixel = Vec2::new(x as f32, y as f32);
    match integrator {
        Integrator::Path(path) => {
            // the renderer's Sobol dimensions: filter (box: the pixel square), lens
            let mut sobol = Sobol::new(x, y, 0, SEED);
            let film = pixel + sobol.next_2d();
            sobol.next_2d();
            path.li(scene, &camera.ray(film), &mut sobol, &mut stats)
        }
        other => {
            let ray = camera.ray(pixel + Vec2::splat(0.5));
            other.li(scene, &ray, &mut Rng::for_sample(x, y, 0, 0), &mut stats)
        }
    }
}

fn check(name: &str, kind: IntegratorKind) {
    let scene = load_scene(name, AccelKind::Bvh(SplitMethod::Sah));
    let camera = Camera::new(&scene.cameras[0], Some((72, 40)));
    let integrator = Integrator::new(kind, &scene, 5).unwrap();
    let film = render_one_sample(&scene, &camera, &integrator);
    let (mut differ, mut lit) = (0, 0);
    for y in 0..camera.height {
        for x in 0..camera.width {
            let alone = sample_alone(&scene, &camera, &integrator, x, y);
            lit += (alone.max_element() > 0.01) as u32;
            if film.get(x, y) != alone {
                differ += 1;
                eprintln!("{name} {kind:?} ({x}, {y}): batched {} alone {alone}", film.get(x, y));
            }
        }
    }
    assert_eq!(differ, 0, "{name} {kind:?}: {differ} pixels differ");
    assert!(
        lit > camera.width * camera.height / 4,
        "{name} {kind:?}: only {lit} lit pixels"
    );
}

#[test]
fn whitted() {
    for name in ["def_scene", "Test1", "Test2", "Test3"] {
        check(name, IntegratorKind::Whitted);
    }
}

#[test]
fn path() {
    for name in ["def_scene", "Test1", "Test3"] {
        check(name, IntegratorKind::Path);
    }
}

#[test]
fn normals() {
    check("Test2", IntegratorKind::Normals);
}

/// Several samples of a tile are traced as one batch (here one of four and then one of
/// two): each pixel is still the mean of its samples, each traced alone. Only the order of
/// the sum differs, so they agree to rounding.
#[test]
fn samples_batched_together_give_each_pixels_mean() {
    let scene = load_scene("Test1", AccelKind::Bvh(SplitMethod::Sah));
    let camera = Camera::new(&scene.cameras[0], Some((48, 27)));
    let settings = RenderSettings {
        spp: 6,
        seed: 5,
        ..Default::default()
    };
    for kind in [IntegratorKind::Whitted, IntegratorKind::Path] {
        let integrator = Integrator::new(kind, &scene, 5).unwrap();
        let (film, _) = render(&scene, &camera, &integrator, &settings, &|_| {});
        let mut stats = RayStats::default();
        let mut lit = 0;
        for y in 0..camera.height {
            for x in 0..camera.width {
                let pixel = Vec2::new(x as f32, y as f32);
                let sum: Vec3 = (0..settings.spp)
                    .map(|s| match &integrator {
                        Integrator::Path(path) => {
                            let mut sobol = Sobol::new(x, y, s, settings.seed);
                            let film = pixel + sobol.next_2d();
                            sobol.next_2d();
                            path.li(&scene, &camera.ray(film), &mut sobol, &mut stats)
                        }
                        other => {
                            // the renderer's stratified jitter (box filter)
                            let key = Rng::pixel_key(x, y, settings.seed) as u32;
                            let u = jitter(key, JitterKeys::new(s, settings.seed));
                            let film = pixel + PixelStratum::new(s, settings.spp).place(u);
                            other.li(&scene, &camera.ray(film), &mut Rng::for_sample(x, y, s, 0), &mut stats)
                        }
                    })
                    .sum();
                let mean = sum / settings.spp as f32;
                let got = film.get(x, y);
                lit += (mean.max_element() > 0.01) as u32;
                assert!(
                    (got - mean).abs().max_element() <= 1e-5 * mean.max_element().max(1.0),
                    "{kind:?} ({x}, {y}): rendered {got}, mean of samples alone {mean}"
                );
            }
        }
        assert!(
            lit > camera.width * camera.height / 4,
            "{kind:?}: only {lit} lit pixels"
        );
    }
}

/// A small sphere in the middle of a wide view: most tiles see nothing, and the renderer
/// fills those with the integrator's miss radiance without tracing them
/// (`Integrator::camera_miss`). Every pixel must still be its ray traced alone, bit for
/// bit, including a light that camera rays can see, which turns the shortcut off for the
/// path tracer.
#[test]
fn tiles_that_see_nothing_match_rays_traced_alone() {
    for visible in [0, 1] {
        let text = format!(
            "CAMERAS 1\nname Camera\nlocation 0 -10 0\ngaze 0 1 0\nup 0 0 1\nfocal 50\nsensor 36 24\n\
             resolution 96 64\n\
             LIGHTS 1\nname Lamp\nlocation 1.5 -1 1.2\nintensity 200\nlight_type POINT\n\
             shadow_soft_size 0.3\nvisible_camera {visible}\n\
             SPHERES 1\nname Ball\nlocation 0 0 0\nscale 0.6 0.6 0.6\nmaterial_diffuse 0.8 0.3 0.2\n\
             material_reflectivity 0.2\n\
             SCENE_SETTINGS\nbackground_color 0.2 0.3 0.4\nbackground_strength 1.0\n"
        );
        let scene = scene_from_text(&text);
        let camera = Camera::new(&scene.cameras[0], None);
        // Most of the 6 x 4 tiles see nothing.
        let empty = (0..4)
            .flat_map(|ty| (0..6).map(move |tx| (tx, ty)))
            .filter(|&(tx, ty)| {
                let lo = Vec2::new(tx as f32, ty as f32) * 16.0 - Vec2::ONE;
                let f = camera.frustum(lo, lo + Vec2::splat(18.0), &scene.bounds()).unwrap();
                !scene.may_meet(&f)
            })
            .count();
        assert!(empty >= 16, "only {empty} of 24 tiles see nothing");
        for kind in [IntegratorKind::Whitted, IntegratorKind::Normals, IntegratorKind::Path] {
            let integrator = Integrator::new(kind, &scene, 5).unwrap();
            assert_eq!(
                integrator.camera_miss(&scene).is_none(),
                visible == 1 && kind == IntegratorKind::Path
            );
            let film = render_one_sample(&scene, &camera, &integrator);
            for y in 0..camera.height {
                for x in 0..camera.width {
                    let alone = sample_alone(&scene, &camera, &integrator, x, y);
                    assert_eq!(film.get(x, y), alone, "{kind:?} visible {visible} ({x}, {y})");
                }
            }
        }
    }
}

/// The path tracer shades vertices with a Diffuse + Glossy BSDF in lanes, and the rest one
/// by one. Both routes run the same arithmetic, so the image must not depend on which a
/// vertex takes, bit for bit: here every vertex takes the scalar route in one render. The
/// last scene mixes both kinds of vertex in every round: a transparent occluder (shadow
/// rays then test transmittance one by one), glass, a rough-glossy-only and a
/// diffuse-only material, Principled ones (plain, textured, without a specular layer, seen
/// from its back), a soft and a shadowless light, a sun and an emissive sphere. Another
/// has more point lights than are weighed at each vertex.
#[test]
fn path_lanes_match_the_scalar_route() {
    let mixed = "CAMERAS 1\nname Camera\nlocation 0 -6 1.5\ngaze 0 1 -0.2\nup 0 0 1\nfocal 35\n\
        sensor 36 24\nresolution 64 40\n\
        LIGHTS 3\nname Soft\nlocation 1.5 -1 2.5\nintensity 300\nlight_type POINT\nshadow_soft_size 0.4\n\
        name Flat\nlocation -2 -1 1\nintensity 100\nlight_type POINT\ncast_shadows 0\n\
        name Sun\nlocation 0 0 5\nrotation 0.4 0.2 0\nintensity 2\nlight_type SUN\n\
        SPHERES 6\nname Lamp\nlocation 2.5 -0.5 2\nscale 0.3 0.3 0.3\nmaterial_bsdf_emission 1\n1 1 0.8 0.6 20 0\n\
        name Veil\nlocation -0.6 -1.5 0.6\nscale 0.5 0.5 0.5\n\
        material_bsdf_transparent 1\n1 0.6 0.8 0.9 0\n\
        name Glass\nlocation 0.8 0 0.6\nscale 0.6 0.6 0.6\nmaterial_bsdf_glass 1\n1 1 1 1 0.05 1.45 0\n\
        name Shiny\nlocation -1 0.5 0.7\nscale 0.7 0.7 0.7\nmaterial_bsdf_glossy 1\n1 0.9 0.7 0.3 0.3 0\n\
        name Plastic\nlocation 2 1 0.5\nscale 0.5 0.5 0.5\nmaterial_bsdf_principled 1\n\
        1 0.2 0.4 0.8 0 0.4 1.5 0 0.5 0 0.03 1.5 0 0 0 0 1 0\n\
        name Tiled\nlocation 0.2 1.5 1.4\nscale 0.6 0.6 0.6\nmaterial_checker_scale 4\n\
        material_bsdf_principled 1\n0.8 0.9 0.9 0.9 0 0.3 1.45 0 0.8 0 0.03 1.5 0 0 0 0 1 1\n\
        PLANES 3\nname Front\npoints 4\n-3 2 0\n-2 2 0\n-3 2 2\n-2 2 2\n\
        material_bsdf_principled 1\n0.9 0.7 0.6 0.2 0 0.5 1.5 0 0 0 0.03 1.5 0 0 0 0 1 0\n\
        name Back\npoints 4\n-2 2 0\n-2 2 2\n-1 2 0\n-1 2 2\n\
        material_bsdf_principled 1\n1 0.3 0.7 0.3 0 0.35 1.5 0 0.5 0 0.03 1.5 0 0 0 0 1 0\n\
        name Floor\npoints 4\n-8 -8 0\n8 -8 0\n-8 8 0\n8 8 0\nmaterial_bsdf_diffuse 1\n1 0.8 0.8 0.8 0 0\n\
        SCENE_SETTINGS\nbackground_color 0.1 0.1 0.15\nbackground_strength 1.0\n";
    let settings = RenderSettings {
        spp: 3,
        seed: 7,
        ..Default::default()
    };
    // More lights than each vertex weighs by importance: one is picked by power alone.
    let mut many = String::from(
        "CAMERAS 1\nname Camera\nlocation 0 -6 1.5\ngaze 0 1 -0.2\nup 0 0 1\nfocal 35\n\
        sensor 36 24\nresolution 64 40\nLIGHTS 70\n",
    );
    for k in 0..70 {
        let (x, y) = ((k % 10) as f32 - 4.5, (k / 10) as f32 - 3.0);
        many += &format!(
            "name L{k}\nlocation {x} {y} 3\nintensity {}\nlight_type POINT\n",
            5 + k % 7
        );
    }
    many += "SPHERES 1\nname Ball\nlocation 0 0 0.8\nscale 0.8 0.8 0.8\nmaterial_bsdf_diffuse 1\n1 0.7 0.5 0.3 0 0\n\
        material_bsdf_glossy 1\n0.3 0.9 0.9 0.9 0.2 0\n\
        PLANES 1\nname Floor\npoints 4\n-8 -8 0\n8 -8 0\n-8 8 0\n8 8 0\nmaterial_bsdf_diffuse 1\n1 0.8 0.8 0.8 0 0\n";
    let scenes = ["def_scene", "Test1", "Test2", "Test3"]
        .map(|name| (name, load_scene(name, AccelKind::Bvh(SplitMethod::Sah))))
        .into_iter()
        .chain([
            ("mixed", scene_from_text(mixed)),
            ("many lights", scene_from_text(&many)),
        ]);
    for (name, scene) in scenes {
        let camera = Camera::new(&scene.cameras[0], Some((64, 40)));
        let tracer = raytracer::integrator::PathTracer::new(&scene);
        let lanes = Integrator::Path(tracer.clone());
        let scalar = Integrator::Path(tracer.with_lanes(false));
        let (a, _) = render(&scene, &camera, &lanes, &settings, &|_| {});
        let (b, _) = render(&scene, &camera, &scalar, &settings, &|_| {});
        let mut lit = 0;
        for y in 0..camera.height {
            for x in 0..camera.width {
                assert_eq!(a.get(x, y), b.get(x, y), "{name} ({x}, {y})");
                lit += (a.get(x, y).max_element() > 0.01) as u32;
            }
        }
        assert!(lit > camera.width * camera.height / 4, "{name}: only {lit} lit pixels");
    }
}
