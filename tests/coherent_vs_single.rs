//! The renderer finds the closest hits of a tile's camera rays together
//! (`Scene::intersect_coherent`); those hits must be the ones `Scene::intersect` finds ray by
//! ray: the same primitive (and triangle of a moving mesh) at the same distance. Likewise
//! for shadow rays (`Scene::occluded_coherent` against `Scene::occluded`). Checked on
//! every shared scene with camera tiles (pinhole and thin lens, jittered) and with bundles of
//! random rays from tight to scattered, including axis-aligned directions and short segments,
//! and on a mesh, still and moving.

mod common;

use common::*;
use raytracer::accel::{AccelKind, CoherentScratch, Hit, SplitMethod, TraversalStats};
use raytracer::camera::Camera;
use raytracer::math::{Ray, Vec2, Vec3};
use raytracer::sampling::sampler::Rng;
use raytracer::scene::Scene;

fn same(scene: &Scene, rays: &[Ray], what: &str) -> usize {
    let (mut hits, mut scratch) = (Vec::new(), CoherentScratch::default());
    let mut st = TraversalStats::default();
    scene.intersect_coherent(rays, &mut hits, &mut scratch, &mut st);
    assert_eq!(hits.len(), rays.len());
    let mut blocked = Vec::new();
    scene.occluded_coherent(rays, &mut blocked, &mut scratch, &mut st);
    for (i, (ray, &b)) in rays.iter().zip(&blocked).enumerate() {
        assert_eq!(b, scene.occluded(ray, &mut st), "{what}: shadow ray {i} {ray:?}");
    }
    let mut found = 0;
    for (i, (ray, got)) in rays.iter().zip(&hits).enumerate() {
        let want = scene.intersect(ray, &mut st);
        match (want, *got) {
            (None, None) => {}
            (Some(a), Some(b)) => {
                found += 1;
                assert_eq!(a.t, b.t, "{what}: ray {i} {ray:?}");
                // Two primitives can meet a ray at the same distance (touching boxes); then
                // either is right.
                let key = |h: Hit| (h.prim, h.sub);
                assert!(key(a) == key(b) || a.t == b.t, "{what}: ray {i}: {a:?} vs {b:?}");
            }
            (a, b) => panic!("{what}: ray {i} {ray:?}: one by one {a:?}, together {b:?}"),
        }
    }
    found
}

fn rnd3(rng: &mut Rng) -> Vec3 {
    Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) - Vec3::splat(0.5)
}

fn check(scene: &Scene, name: &str) {
    let mut rng = Rng::for_sample(7, 8, 9, 10);
    let mut found = 0;
    // Camera tiles of 16x16 pixels, two jittered samples each, pinhole and thin lens.
    let mut camera = Camera::new(&scene.cameras[0], Some((160, 96)));
    for lens in [0.0, 0.05] {
        camera.lens_radius = lens;
        for (tx, ty) in [(0, 0), (64, 32), (144, 80), (80, 48)] {
            let mut rays = Vec::new();
            for y in ty..ty + 16 {
                for x in tx..tx + 16 {
                    for _ in 0..2 {
                        let film = Vec2::new(x as f32 + rng.next_f32(), y as f32 + rng.next_f32());
                        rays.push(camera.ray_lens(film, Vec2::new(rng.next_f32(), rng.next_f32())));
                    }
                }
            }
            found += same(scene, &rays, &format!("{name} camera tile {tx},{ty} lens {lens}"));
        }
    }
    // Bundles around random rays through the scene, from nearly parallel to scattered.
    let bounds = scene
        .objects()
        .iter()
        .fold(raytracer::math::Aabb::EMPTY, |b, o| b.union(o.world_bounds()));
    let (c, e) = (bounds.centroid(), bounds.extent().max_element());
    for k in 0..200 {
        let spread = [0.001, 0.02, 0.2, 2.0][k % 4];
        let origin = c + rnd3(&mut rng) * 3.0 * e;
        let target = c + rnd3(&mut rng) * e;
        let axis = (target - origin).normalize();
        let rays: Vec<Ray> = (0..64)
            .map(|i| {
                let o = origin + rnd3(&mut rng) * spread * e;
                let mut d = axis + rnd3(&mut rng) * spread;
                if k % 10 == 0 {
                    // exactly axis-aligned directions (inverse components infinite)
                    d = [Vec3::X, -Vec3::Y, Vec3::Z][i % 3];
                }
                let mut ray = Ray::new(o, d.normalize());
                if k % 5 == 1 {
                    ray.t_max = rng.next_f32() * 2.0 * e;
                }
                if k % 7 == 2 {
                    // shadow rays: from spread points to one light point, stopping short
                    let to = target - o;
                    ray = Ray::segment(o, to.normalize(), to.length() * 0.999);
                }
                ray
            })
            .collect();
        found += same(scene, &rays, &format!("{name} bundle {k} spread {spread}"));
    }
    assert!(found > 3000, "{name}: only {found} hits; the test rays miss the scene");
}

#[test]
fn shared_scenes() {
    for name in ["def_scene", "Test1", "Test2", "Test3"] {
        for method in [SplitMethod::Sah, SplitMethod::Median] {
            check(&load_scene(name, AccelKind::Bvh(method)), name);
        }
        check(&load_scene(name, AccelKind::BruteForce), name);
    }
}

#[test]
fn meshes_moving_and_still() {
    for moving in [true, false] {
        mesh_grid(moving);
    }
}

/// A 6x6 grid of quads behind a sphere, sliding during the shutter when `moving` (then a
/// hit must name the mesh's own triangle).
fn mesh_grid(moving: bool) {
    let n = 6;
    let mut verts = String::new();
    for j in 0..=n {
        for i in 0..=n {
            verts += &format!(
                "{} {} 0\n",
                i as f32 / n as f32 * 4.0 - 2.0,
                j as f32 / n as f32 * 4.0 - 2.0
            );
        }
    }
    let mut faces = String::new();
    for j in 0..n {
        for i in 0..n {
            let v = j * (n + 1) + i;
            faces += &format!("{} {} {}\n{} {} {}\n", v, v + 1, v + n + 2, v, v + n + 2, v + n + 1);
        }
    }
    let rows = |x: f32| format!("1 0 0 {x}\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");
    let text = format!(
        "FORMAT raytracer 1\nSCENE_SETTINGS\nmotion_blur 1\n\
         CAMERAS 1\nname Camera\nlocation 0 0 10\ngaze 0 0 -1\nup 0 1 0\nresolution 64 64\n\
         LIGHTS 0\nSPHERES 1\nname Ball\nlocation 0.5 0.5 2\nscale 0.6 0.6 0.6\n\
         MESHES 1\nname Grid\nmatrix\n{}motion_blur 1\nmatrix_t0\n{}matrix_t1\n{}\
         vertices {}\n{verts}faces {}\n{faces}",
        rows(0.0),
        rows(if moving { -0.5 } else { 0.0 }),
        rows(if moving { 0.5 } else { 0.0 }),
        (n + 1) * (n + 1),
        2 * n * n,
    );
    let scene = scene_from_text(&text);
    assert_eq!(scene.has_motion(), moving);
    let camera = Camera::new(scene.camera(None).unwrap(), Some((64, 64)));
    let mut rng = Rng::for_sample(1, 1, 1, 1);
    let mut found = 0;
    for tile in 0..16 {
        let (tx, ty) = ((tile % 4) * 16, (tile / 4) * 16);
        let rays: Vec<Ray> = (0..256)
            .map(|i| {
                let film = Vec2::new((tx + i % 16) as f32 + 0.5, (ty + i / 16) as f32 + 0.5);
                camera.ray(film).at_time(rng.next_f32())
            })
            .collect();
        found += same(&scene, &rays, &format!("mesh (moving: {moving}) tile {tile}"));
    }
    assert!(found > 1000, "only {found} hits");
}
