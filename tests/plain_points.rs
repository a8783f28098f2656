//! The Whitted renderer shades the commonest hits from `Scene::plain_point` without a
//! surface record; that shortcut must give exactly what the record gives.

mod common;

use common::load_scene;
use raytracer::accel::{AccelKind, SplitMethod, TraversalStats};
use raytracer::camera::Camera;
use raytracer::math::{Ray, Vec2, Vec3};
use raytracer::sampling::sampler::Rng;

/// For camera rays and random rays through the shared scenes, every hit that
/// `plain_point` answers has the point, normal, material and side of its full surface
/// record, bit for bit; and it answers most hits of Test1 (spheres and a plane, no
/// texture), so the shortcut is taken at all.
#[test]
fn plain_points_match_the_surface_record() {
    for name in ["def_scene", "Test1", "Test2", "Test3"] {
        let scene = load_scene(name, AccelKind::Bvh(SplitMethod::Sah));
        let cam = Camera::new(scene.camera(None).unwrap(), Some((64, 36)));
        let mut rng = Rng::for_sample(0, 0, 0, 7);
        let mut st = TraversalStats::default();
        let (mut hits, mut plain) = (0, 0);
        for y in 0..36 {
            for x in 0..64 {
                let camera_ray = cam.ray(Vec2::new(x as f32 + 0.5, y as f32 + 0.5));
                // and a ray from somewhere along it in a random direction
                let d = Vec3::new(rng.next_f32() - 0.5, rng.next_f32() - 0.5, rng.next_f32() - 0.5).normalize();
                let random = Ray::new(camera_ray.at(2.0 + 4.0 * rng.next_f32()), d);
                for ray in [camera_ray, random] {
                    let Some(hit) = scene.intersect(&ray, &mut st) else {
                        continue;
                    };
                    hits += 1;
                    let Some((p, ng, material)) = scene.plain_point(&ray, hit) else {
                        continue;
                    };
                    plain += 1;
                    let si = scene.surface(&ray, hit);
                    assert_eq!((p, ng, ng, material), (si.p, si.ng, si.ns, si.material), "{name}");
                    assert_eq!(ray.dir.dot(ng) < 0.0, si.front_face, "{name}");
                }
            }
        }
        assert!(hits > 500, "{name}: {hits} hits");
        if name == "Test1" {
            assert!(plain * 10 > hits * 9, "Test1: {plain} of {hits} hits plain");
        }
    }
}
