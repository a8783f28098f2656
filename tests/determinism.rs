//! The same scene, settings and seed give the same image whatever the thread count, and
//! secondary rays leave surfaces cleanly (no self-hits, no acne).

mod common;

use common::*;
use raytracer::accel::{AccelKind, SplitMethod, TraversalStats};
use raytracer::camera::Camera;
use raytracer::integrator::{Integrator, IntegratorKind};
use raytracer::math::{offset_ray_origin, Ray, Vec3};
use raytracer::render::{render, RenderSettings};
use raytracer::sampler::Rng;

#[test]
fn image_does_not_depend_on_thread_count() {
    let scene = load_scene("Test1", AccelKind::Bvh(SplitMethod::Sah));
    let camera = Camera::new(scene.camera(None).unwrap(), Some((160, 90)));
    let integrator = Integrator::new(IntegratorKind::Whitted, &scene, 5).unwrap();
    let settings = RenderSettings {
        spp: 4,
        seed: 7,
        ..Default::default()
    };
    let run = |threads| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| render(&scene, &camera, &integrator, &settings, &|_| {}).0)
    };
    let one = run(1);
    assert_eq!(one, run(2));
    assert_eq!(one, run(3));
    // and the seed matters
    let other = render(
        &scene,
        &camera,
        &integrator,
        &RenderSettings {
            spp: 4,
            seed: 8,
            ..Default::default()
        },
        &|_| {},
    )
    .0;
    assert_ne!(one, other);
}

/// pbrt's "reintersect" check: rays spawned from a hit through the one offset function, in
/// random directions on the side they leave towards, never hit the same convex surface
/// again, on every shape of the shared scenes.
#[test]
fn spawned_rays_do_not_hit_their_own_surface() {
    for name in ["def_scene", "Test1", "Test2", "Test3"] {
        let scene = load_scene(name, AccelKind::Bvh(SplitMethod::Sah));
        let mut rng = Rng::for_sample(0, 0, 0, 42);
        let mut st = TraversalStats::default();
        let cam = Camera::new(scene.camera(None).unwrap(), Some((64, 36)));
        let mut checked = 0;
        for y in 0..36 {
            for x in 0..64 {
                let ray = cam.ray(raytracer::math::Vec2::new(x as f32 + 0.5, y as f32 + 0.5));
                let Some(hit) = scene.intersect(&ray, &mut st) else {
                    continue;
                };
                let si = scene.surface(&ray, hit);
                let n = if si.front_face { si.ng } else { -si.ng };
                for _ in 0..8 {
                    // a random direction on the arriving side
                    let d = Vec3::new(rng.next_f32() - 0.5, rng.next_f32() - 0.5, rng.next_f32() - 0.5).normalize();
                    let d = if d.dot(n) < 0.0 { -d } else { d };
                    let spawned = Ray::new(offset_ray_origin(si.p, n, d), d);
                    if let Some(h2) = scene.intersect(&spawned, &mut st) {
                        let s2 = scene.surface(&spawned, h2);
                        // all shapes in these scenes are convex: leaving outward cannot meet the same one
                        assert!(
                            s2.owner != si.owner || !si.front_face,
                            "{name}: self-hit at t = {} from {:?}",
                            h2.t,
                            si.p
                        );
                    }
                    checked += 1;
                }
            }
        }
        assert!(checked > 1000);
    }
}
