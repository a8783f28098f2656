//! The BVH (SAH and median) returns the same closest hit as the brute-force loop for 100k
//! random rays in every shared scene: same primitive, t within 1e-4 relative.

mod common;

use common::*;
use raytracer::accel::{AccelKind, SplitMethod, TraversalStats};
use raytracer::math::{Ray, Vec3};
use raytracer::sampling::sampler::Rng;

fn check(name: &str) {
    let brute = load_scene(name, AccelKind::BruteForce);
    let bounds = brute
        .objects()
        .iter()
        .fold(raytracer::math::Aabb::EMPTY, |b, o| b.union(o.world_bounds()));
    let (c, e) = (bounds.centroid(), bounds.extent().max_element());
    for method in [SplitMethod::Sah, SplitMethod::Median] {
        let bvh = load_scene(name, AccelKind::Bvh(method));
        let mut rng = Rng::for_sample(1, 2, 3, 4);
        let mut st = TraversalStats::default();
        let mut hits = 0;
        for i in 0..100_000 {
            // Origins in a box twice the scene's size, directions uniform on the sphere;
            // every tenth ray starts at the camera, so the tested rays include views a
            // render makes.
            let origin = if i % 10 == 0 {
                brute.cameras[0].location
            } else {
                c + (Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) - Vec3::splat(0.5)) * 2.0 * e
            };
            let z = 1.0 - 2.0 * rng.next_f32();
            let phi = std::f32::consts::TAU * rng.next_f32();
            let r = (1.0 - z * z).max(0.0).sqrt();
            let ray = Ray::new(origin, Vec3::new(r * phi.cos(), r * phi.sin(), z));
            let a = brute.intersect(&ray, &mut st);
            let b = bvh.intersect(&ray, &mut st);
            match (a, b) {
                (None, None) => {}
                (Some(a), Some(b)) => {
                    hits += 1;
                    let (sa, sb) = (brute.surface(&ray, a), bvh.surface(&ray, b));
                    assert_eq!(sa.owner, sb.owner, "{name} {method:?}: ray {i} {ray:?}");
                    assert!(
                        (a.t - b.t).abs() <= 1e-4 * a.t,
                        "{name} {method:?}: t {} vs {}",
                        a.t,
                        b.t
                    );
                }
                _ => panic!("{name} {method:?}: ray {i} {ray:?}: brute force {a:?}, bvh {b:?}"),
            }
            assert_eq!(bvh.occluded(&ray, &mut st), a.is_some());
        }
        assert!(hits > 1000, "{name}: only {hits} hits; the test rays miss the scene");
    }
}

#[test]
fn def_scene() {
    check("def_scene");
}

#[test]
fn test1() {
    check("Test1");
}

#[test]
fn test2() {
    check("Test2");
}

#[test]
fn test3() {
    check("Test3");
}
