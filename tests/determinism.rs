//! The same scene, settings and seed give the same image whatever the thread count, and
//! secondary rays leave surfaces cleanly (no self-hits, no acne).

mod common;

use common::*;
use raytracer::accel::{AccelKind, SplitMethod, TraversalStats};
use raytracer::camera::Camera;
use raytracer::integrator::IntegratorKind;
use raytracer::job::RenderOptions;
use raytracer::math::{offset_ray_origin, Ray, Vec3};
use raytracer::sampling::sampler::Rng;

#[test]
fn image_does_not_depend_on_thread_count() {
    let run = |threads, seed| {
        film(&seed_job(
            "Test1",
            RenderOptions {
                integrator: IntegratorKind::Whitted,
                resolution: Some((160, 90)),
                spp: Some(4),
                seed: Some(seed),
                threads: Some(threads),
                ..Default::default()
            },
        ))
    };
    let one = run(1, 7);
    assert_eq!(one, run(2, 7));
    assert_eq!(one, run(3, 7));
    // and the seed matters
    assert_ne!(one, run(2, 8));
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

/// With moving objects (a sphere and a mesh under motion blur) the image still does not
/// depend on the thread count, for the per-sample stream and for the Sobol path tracer.
#[test]
fn moving_scene_does_not_depend_on_thread_count() {
    // shutter matrices: scale k, turned by rz about z, at (x, 0, 0.5)
    let m = |x: f32, rz: f32, k: f32| {
        let (c, s) = (k * rz.cos(), k * rz.sin());
        format!("{c} {} 0 {x}\n{s} {c} 0 0\n0 0 {k} 0.5\n0 0 0 1\n", -s)
    };
    let text = format!(
        "FORMAT raytracer 1\nSCENE_SETTINGS\nbackground_color 0.2 0.2 0.2\nmotion_blur 1\n\
         CAMERAS 1\nname Camera\nlocation 0 -6 3\ngaze 0 1 -0.5\nup 0 0 1\nfocal 35\nsensor 36 24\nresolution 64 36\nclip_start 0.1\nclip_end 100\n\
         LIGHTS 1\nname L\nlocation 2 -2 5\nintensity 500\nlight_type POINT\nshadow_soft_size 0.5\n\
         SPHERES 1\nname Ball\nlocation 0 0 0.5\nscale 0.5 0.5 0.5\nmotion_blur 1\nmatrix_t0\n{}matrix_t1\n{}\
         PLANES 1\nname Floor\npoints 4\n-9 -9 0\n9 -9 0\n-9 9 0\n9 9 0\n\
         MESHES 1\nname Tet\nmatrix\n{}motion_blur 1\nmatrix_t0\n{}matrix_t1\n{}\
         vertices 4\n0 0 0.8\n0.7 0 -0.4\n-0.4 0.6 -0.4\n-0.4 -0.6 -0.4\nfaces 4\n0 1 2\n0 2 3\n0 3 1\n1 3 2\n",
        m(-1.5, 0.0, 0.5),
        m(-0.5, 0.0, 0.5),
        m(1.5, 0.0, 1.0),
        m(1.5, 0.0, 1.0),
        m(2.0, 1.2, 1.0),
    );
    assert!(scene_from_text(&text).has_motion());
    for (kind, spp) in [(IntegratorKind::Whitted, 4), (IntegratorKind::Path, 8)] {
        let run = |threads| {
            film(&text_job(
                &text,
                RenderOptions {
                    integrator: kind,
                    spp: Some(spp),
                    seed: Some(11),
                    threads: Some(threads),
                    ..Default::default()
                },
            ))
        };
        let one = run(1);
        assert_eq!(one, run(2), "{kind:?}");
    }
}
