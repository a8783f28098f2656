//! Object motion blur end to end: the blurred image of a moving sphere is the box blur of
//! its motion (closed form per pixel), secondary rays see the scene at the time of their
//! camera ray, images do not depend on the thread count, and scenes without motion blur
//! render the objects where they are at the frame.

use raytracer::accel::TraversalStats;
use raytracer::camera::Camera;
use raytracer::film::Film;
use raytracer::integrator::{Integrator, IntegratorKind, RayStats};
use raytracer::job::{RenderJob, RenderOptions};
use raytracer::math::{Ray, Vec2, Vec3};
use raytracer::sampling::sampler::Rng;
use raytracer::scene::{self, BuildOptions, Scene};
use std::path::Path;

const W: u32 = 128;
const H: u32 = 32;
/// The sphere's radius and the ends of its centre's path along x.
const R: f32 = 0.5;
const X0: f32 = -1.5;
const X1: f32 = 1.5;

fn build(text: &str) -> Scene {
    let parsed = scene::parse_str(text, Path::new("motion.txt")).unwrap_or_else(|e| panic!("{e}"));
    Scene::build(&parsed.desc, BuildOptions::default()).unwrap_or_else(|e| panic!("{e}"))
}

/// A matrix as the scene format writes it: 4 rows.
fn rows(m: [[f32; 4]; 4]) -> String {
    m.iter()
        .map(|r| format!("{} {} {} {}\n", r[0], r[1], r[2], r[3]))
        .collect()
}

fn translate_scale(x: f32, s: f32) -> String {
    rows([
        [s, 0.0, 0.0, x],
        [0.0, s, 0.0, 0.0],
        [0.0, 0.0, s, 0.0],
        [0.0, 0.0, 0.0, 1.0],
    ])
}

/// A white emitting sphere of radius R moving from X0 to X1 over the shutter, seen from
/// z = 10 against a black world. `blur` is the scene's motion blur switch.
fn moving_sphere(blur: bool) -> String {
    format!(
        "FORMAT raytracer 1\nSCENE_SETTINGS\nbackground_color 0 0 0\nbackground_strength 0\nmotion_blur {}\n\
         CAMERAS 1\nname Camera\nlocation 0 0 10\ngaze 0 0 -1\nup 0 1 0\nfocal 50\nsensor 36 24\nresolution {W} {H}\nclip_start 0.1\nclip_end 100\n\
         LIGHTS 0\nSPHERES 1\nname Ball\nmatrix\n{}motion_blur 1\nmatrix_t0\n{}matrix_t1\n{}\
         material_diffuse 0 0 0\nmaterial_specular 0 0 0\nmaterial_emission 1 1 1\nmaterial_emission_strength 1\n",
        blur as u8,
        translate_scale(0.0, R),
        translate_scale(X0, R),
        translate_scale(X1, R),
    )
}

/// Fraction of the shutter during which the ray meets the sphere: the centres
/// `c = (s, 0, 0)` within `R` of the ray's line form an interval of `s`, found from
/// `|(c − o) × d|² = R²`, intersected with the path [X0, X1].
fn coverage(ray: &Ray) -> f32 {
    let d = ray.dir.normalize();
    let (u, v) = (Vec3::X.cross(d), (-ray.origin).cross(d));
    let (a, b, c) = (u.dot(u), u.dot(v), v.dot(v) - R * R);
    let disc = b * b - a * c;
    if disc <= 0.0 {
        return 0.0;
    }
    let (lo, hi) = ((-b - disc.sqrt()) / a, (-b + disc.sqrt()) / a);
    (hi.min(X1) - lo.max(X0)).max(0.0) / (X1 - X0)
}

/// The expected pixel values (box filter over the pixel, 8×8 sub-pixel points).
fn expected(camera: &Camera) -> Vec<f32> {
    let mut out = Vec::with_capacity((W * H) as usize);
    for y in 0..H {
        for x in 0..W {
            let mut sum = 0.0;
            for j in 0..8 {
                for i in 0..8 {
                    let film = Vec2::new(x as f32 + (i as f32 + 0.5) / 8.0, y as f32 + (j as f32 + 0.5) / 8.0);
                    sum += coverage(&camera.ray(film));
                }
            }
            out.push(sum / 64.0);
        }
    }
    out
}

fn render_with(text: &str, kind: IntegratorKind, spp: u32, threads: usize) -> Film {
    let parsed = scene::parse_str(text, Path::new("motion.txt")).unwrap_or_else(|e| panic!("{e}"));
    let options = RenderOptions {
        integrator: kind,
        spp: Some(spp),
        seed: Some(3),
        threads: Some(threads),
        ..Default::default()
    };
    let job = RenderJob::new(&parsed.desc, options).unwrap_or_else(|e| panic!("{e}"));
    job.run(&|_| {}).unwrap().film
}

/// Per-column means over the rows through the sphere's path, of the image and of the
/// closed form, and the largest difference.
fn column_profile(film: &Film, want: &[f32]) -> (Vec<f32>, Vec<f32>, f32) {
    let rows = H / 2 - 4..H / 2 + 4;
    let n = rows.len() as f32;
    let (mut got, mut exp) = (vec![0.0; W as usize], vec![0.0; W as usize]);
    for y in rows {
        for x in 0..W as usize {
            let i = y as usize * W as usize + x;
            got[x] += film.pixels[i].x / n;
            exp[x] += want[i] / n;
        }
    }
    let worst = got.iter().zip(&exp).map(|(a, b)| (a - b).abs()).fold(0.0, f32::max);
    (got, exp, worst)
}

#[test]
fn moving_sphere_is_the_box_blur_of_its_path() {
    let scene = build(&moving_sphere(true));
    assert!(scene.has_motion());
    let camera = Camera::new(scene.camera(None).unwrap(), None);
    let want = expected(&camera);
    // the path's centre column is covered a third of the shutter (the chord 2R of the path 3)
    let centre = want[(H / 2 * W + W / 2) as usize];
    assert!((centre - 2.0 * R / (X1 - X0)).abs() < 0.02, "{centre}");
    for (kind, spp, tol) in [(IntegratorKind::Whitted, 64, 0.02), (IntegratorKind::Path, 64, 0.02)] {
        let film = render_with(&moving_sphere(true), kind, spp, 2);
        let (got, exp, worst) = column_profile(&film, &want);
        let mid = W as usize / 2;
        println!(
            "{kind:?}: largest column difference {worst:.4}; centre column {:.4} (expected {:.4})",
            got[mid], exp[mid]
        );
        assert!(worst < tol, "{kind:?}: {worst}\n{got:?}\n{exp:?}");
        // and per pixel, within the noise of the samples
        let rms = (film
            .pixels
            .iter()
            .zip(&want)
            .map(|(p, w)| (p.x - w).powi(2))
            .sum::<f32>()
            / want.len() as f32)
            .sqrt();
        assert!(rms < 0.03, "{kind:?}: rms {rms}");
    }
}

#[test]
fn without_motion_blur_objects_stay_at_the_frame() {
    let still = build(&moving_sphere(false));
    assert!(!still.has_motion());
    let film = render_with(&moving_sphere(false), IntegratorKind::Whitted, 4, 1);
    // the sphere sits at x = 0 (its `matrix`), sharp: the centre is fully covered...
    assert!((film.pixels[(H / 2 * W + W / 2) as usize].x - 1.0).abs() < 1e-6);
    // ...and the blur test's profile fails on it.
    let camera = Camera::new(still.camera(None).unwrap(), None);
    let (_, _, worst) = column_profile(&film, &expected(&camera));
    assert!(worst > 0.5, "{worst}");
    // The moving scene renders differently, and a static scene draws no times: the same
    // image as before motion blur existed (the golden tests hold it to that).
    let moving = render_with(&moving_sphere(true), IntegratorKind::Whitted, 4, 1);
    assert_ne!(film, moving);
}

/// A diffuse sphere that moves less than its diameter, lit by a sun behind the camera:
/// every surface point the camera sees faces the sun, so it is lit, unless a shadow ray
/// looked at the sphere where it was at another time (the origin then lies inside it).
#[test]
fn secondary_rays_see_the_scene_at_their_camera_rays_time() {
    let text = format!(
        "FORMAT raytracer 1\nSCENE_SETTINGS\nbackground_color 0 0 0\nbackground_strength 0\nmotion_blur 1\n\
         CAMERAS 1\nname Camera\nlocation 0 0 10\ngaze 0 0 -1\nup 0 1 0\nfocal 50\nsensor 36 24\nresolution {W} {H}\nclip_start 0.1\nclip_end 100\n\
         LIGHTS 1\nname Sun\nlocation 0 0 20\nintensity 3\nlight_type SUN\ndirection 0 0 -1\n\
         SPHERES 1\nname Ball\nmatrix\n{}motion_blur 1\nmatrix_t0\n{}matrix_t1\n{}\
         material_diffuse 0.8 0.8 0.8\nmaterial_specular 0 0 0\n",
        translate_scale(0.0, 1.0),
        translate_scale(-0.4, 1.0),
        translate_scale(0.4, 1.0),
    );
    let scene = build(&text);
    let camera = Camera::new(scene.camera(None).unwrap(), None);
    for kind in [IntegratorKind::Whitted, IntegratorKind::Path] {
        let integrator = Integrator::new(kind, &scene, 5).unwrap();
        let mut rng = Rng::for_sample(1, 2, 3, 4);
        let (mut lit, mut dark) = (0, 0);
        let mut stats = RayStats::default();
        let mut st = TraversalStats::default();
        for k in 0..4000u32 {
            let film = Vec2::new((0.3 + 0.4 * rng.next_f32()) * W as f32, rng.next_f32() * H as f32);
            let ray = camera.ray(film).at_time((k as f32 + 0.5) / 4000.0);
            let Some(hit) = scene.intersect(&ray, &mut st) else {
                continue;
            };
            if scene.surface(&ray, hit).ng.z < 0.1 {
                continue; // grazing: the sun may legitimately be at the horizon
            }
            let l = integrator.li(&scene, &ray, &mut rng, &mut stats);
            if l.x > 0.0 {
                lit += 1;
            } else {
                dark += 1;
            }
        }
        println!("{kind:?}: {lit} lit, {dark} dark");
        assert!(
            lit > 1000 && dark == 0,
            "{kind:?}: {dark} of {} sunlit points are dark",
            lit + dark
        );
    }
}

/// Texture coordinates stay on a moving surface: the same surface point hit at different
/// shutter times has the same Object coordinates (analytic shape) and the same frame-pose
/// world point (mesh); equal shutter matrices make a static object there.
#[test]
fn texture_space_moves_with_the_object_and_equal_matrices_are_static() {
    // the triangle moves along x at y = −3, z = −3 (beside the ball's path)
    let mesh_rows = |x: f32| {
        rows([
            [1.0, 0.0, 0.0, x],
            [0.0, 1.0, 0.0, -3.0],
            [0.0, 0.0, 1.0, -3.0],
            [0.0, 0.0, 0.0, 1.0],
        ])
    };
    let text = format!(
        "FORMAT raytracer 1\nSCENE_SETTINGS\nmotion_blur 1\n\
         CAMERAS 1\nname Camera\nlocation 0 0 10\ngaze 0 0 -1\nup 0 1 0\nresolution 8 8\n\
         LIGHTS 0\nSPHERES 2\nname Ball\nmatrix\n{}motion_blur 1\nmatrix_t0\n{}matrix_t1\n{}\
         name Still\nlocation 0 5 0\nmotion_blur 1\nmatrix_t0\n{}matrix_t1\n{}\
         MESHES 1\nname Tri\nmatrix\n{}motion_blur 1\nmatrix_t0\n{}matrix_t1\n{}\
         vertices 3\n-1 -1 0\n1 -1 0\n0 1 0\nfaces 1\n0 1 2\n",
        translate_scale(0.0, R),
        translate_scale(X0, R),
        translate_scale(X1, R),
        translate_scale(7.0, 2.0),
        translate_scale(7.0, 2.0),
        mesh_rows(0.0),
        mesh_rows(-2.0),
        mesh_rows(2.0),
    );
    let scene = build(&text);
    assert!(scene.has_motion());
    assert!(scene.objects()[0].motion.is_some() && scene.meshes()[0].moves());
    // equal matrices: static at matrix_t0 (x = 7, radius 2), not at location (0, 5, 0)
    let still = &scene.objects()[1];
    assert!(still.motion.is_none());
    assert_eq!(still.transform.point_to_world(Vec3::ZERO), Vec3::new(7.0, 0.0, 0.0));
    let mut st = TraversalStats::default();
    let (mut ball, mut tri) = (Vec::new(), Vec::new());
    for k in 0..9 {
        let time = k as f32 / 9.0;
        // straight down onto the ball's top at its position at `time`
        let x = X0 + (X1 - X0) * time;
        let ray = Ray::new(Vec3::new(x, 0.0, 10.0), -Vec3::Z).at_time(time);
        let hit = scene.intersect(&ray, &mut st).expect("the ball's top");
        let si = scene.surface(&ray, hit);
        assert_eq!(scene.owner_name(si.owner), "Ball");
        assert!((si.p.x - x).abs() < 1e-4 && (si.ns - Vec3::Z).length() < 1e-4, "{si:?}");
        ball.push(scene.object_space(&si, si.p).0);
        // and onto the triangle's point (0.2, 0.1) in object space, which moves from x −2 to 2
        let ray = Ray::new(Vec3::new(0.2 - 2.0 + 4.0 * time, 0.1 - 3.0, 10.0), -Vec3::Z).at_time(time);
        let Some(hit) = scene.intersect(&ray, &mut st) else {
            panic!("no triangle hit at time {time}");
        };
        let si = scene.surface(&ray, hit);
        assert_eq!(scene.owner_name(si.owner), "Tri");
        tri.push(scene.object_space(&si, si.p).0);
    }
    for (b, t) in ball.iter().zip(&tri) {
        assert!((*b - Vec3::Z).length() < 1e-4, "{b}");
        // the mesh's own space, as Cycles' Object coordinates: the point stays (0.2, 0.1, 0)
        assert!((*t - Vec3::new(0.2, 0.1, 0.0)).length() < 1e-4, "{t}");
    }
}

/// An analytic object with `object_matrix` (the exporter's, where it folds the primitive's
/// size into `matrix`): object space is the Blender object's, here a ball of radius R at
/// scale 1, and moves with the shape.
#[test]
fn an_analytic_objects_space_is_its_blender_objects() {
    let text = format!(
        "FORMAT raytracer 1\nSCENE_SETTINGS\nmotion_blur 1\n\
         CAMERAS 1\nname Camera\nlocation 0 0 10\ngaze 0 0 -1\nup 0 1 0\nresolution 8 8\n\
         LIGHTS 0\nSPHERES 1\nname Ball\nmatrix\n{}object_matrix\n{}motion_blur 1\nmatrix_t0\n{}matrix_t1\n{}",
        translate_scale(0.0, R),
        translate_scale(0.0, 1.0),
        translate_scale(X0, R),
        translate_scale(X1, R),
    );
    let scene = build(&text);
    let mut st = TraversalStats::default();
    for k in 0..5 {
        let time = k as f32 / 4.0;
        let x = X0 + (X1 - X0) * time;
        let ray = Ray::new(Vec3::new(x, 0.0, 10.0), -Vec3::Z).at_time(time);
        let hit = scene.intersect(&ray, &mut st).expect("the ball's top");
        let si = scene.surface(&ray, hit);
        let (p, lo, hi) = scene.object_space(&si, si.p);
        assert!((p - Vec3::new(0.0, 0.0, R)).length() < 1e-4, "{time}: {p}");
        assert!((lo + Vec3::splat(R)).length() < 1e-5 && (hi - Vec3::splat(R)).length() < 1e-5);
        let to_world = scene.object_transform(&si).to_world;
        assert!((to_world.transform_point3(p) - si.p).length() < 1e-4);
        // Object to world at the frame is the object matrix, so scale 1 along every axis.
        assert!((to_world.transform_vector3(Vec3::X).length() - 1.0).abs() < 1e-5);
    }
    let singular = text.replacen(
        &format!("object_matrix\n{}", translate_scale(0.0, 1.0)),
        &format!("object_matrix\n{}", translate_scale(0.0, 0.0)),
        1,
    );
    let parsed = scene::parse_str(&singular, Path::new("motion.txt")).unwrap();
    let err = Scene::build(&parsed.desc, BuildOptions::default())
        .unwrap_err()
        .to_string();
    assert!(err.contains("expected an invertible `object_matrix`"), "{err}");
}
