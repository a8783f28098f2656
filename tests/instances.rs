//! Instanced meshes (`instance_of`, issue 32): shared geometry stored once, each entry a
//! transform over one object-space tree. Checked against what they stand for: the same
//! scene with every copy written out renders bit for bit the same (equal data is shared
//! too), the same copies flattened into world space are hit where the instances are, and
//! ten thousand instances of a 100k-triangle mesh fit in well under a gigabyte.

mod common;

use common::*;
use raytracer::accel::TraversalStats;
use raytracer::math::{Mat4, Ray, Vec3};
use raytracer::sampling::sampler::Rng;
use raytracer::shape::Owner;
use std::fmt::Write;

/// A smooth UV sphere of `rings` x `segments` quads (two triangles each): positions,
/// normals, UVs and faces.
fn uv_sphere(rings: u32, segments: u32) -> (Vec<Vec3>, Vec<[f32; 2]>, Vec<[u32; 3]>) {
    let mut p = Vec::new();
    let mut uv = Vec::new();
    for r in 0..=rings {
        let theta = std::f32::consts::PI * r as f32 / rings as f32;
        for s in 0..=segments {
            let phi = std::f32::consts::TAU * s as f32 / segments as f32;
            p.push(Vec3::new(theta.sin() * phi.cos(), theta.sin() * phi.sin(), theta.cos()));
            uv.push([s as f32 / segments as f32, r as f32 / rings as f32]);
        }
    }
    let at = |r: u32, s: u32| r * (segments + 1) + s;
    let mut f = Vec::new();
    for r in 0..rings {
        for s in 0..segments {
            f.push([at(r, s), at(r + 1, s), at(r + 1, s + 1)]);
            f.push([at(r, s), at(r + 1, s + 1), at(r, s + 1)]);
        }
    }
    (p, uv, f)
}

fn matrix_lines(out: &mut String, key: &str, m: Mat4) {
    writeln!(out, "{key}").unwrap();
    for row in 0..4 {
        let r = m.row(row);
        writeln!(out, "{} {} {} {}", r.x, r.y, r.z, r.w).unwrap();
    }
}

/// The data lines of a mesh entry: vertices, normals, UVs, faces.
fn data_lines(out: &mut String, p: &[Vec3], n: &[Vec3], uv: &[[f32; 2]], f: &[[u32; 3]]) {
    writeln!(out, "vertices {}", p.len()).unwrap();
    p.iter().for_each(|v| writeln!(out, "{} {} {}", v.x, v.y, v.z).unwrap());
    writeln!(out, "normals {}", n.len()).unwrap();
    n.iter().for_each(|v| writeln!(out, "{} {} {}", v.x, v.y, v.z).unwrap());
    writeln!(out, "uvs {}", uv.len()).unwrap();
    uv.iter().for_each(|v| writeln!(out, "{} {}", v[0], v[1]).unwrap());
    writeln!(out, "faces {}", f.len()).unwrap();
    f.iter()
        .for_each(|t| writeln!(out, "{} {} {}", t[0], t[1], t[2]).unwrap());
}

/// How the copies of the sphere are written.
#[derive(Clone, Copy, PartialEq)]
enum Copies {
    /// The first entry has the data, the others `instance_of` it.
    Instanced,
    /// Every entry has the same data of its own.
    Written,
    /// Every entry has its vertices already placed in world space (identity matrix).
    Flattened,
}

/// Twenty rotated, non-uniformly scaled (one mirrored) spheres of 5,120 triangles over a
/// floor under a sun, some of another colour: 102,400 triangles in all, past the
/// flattening limit.
fn spheres_scene(copies: Copies) -> String {
    spheres_scene_lit(copies, false)
}

/// [`spheres_scene`], with the red balls glowing when `emissive`.
fn spheres_scene_lit(copies: Copies, emissive: bool) -> String {
    let (p, uv, f) = uv_sphere(40, 64);
    let mut s = String::from(
        "FORMAT raytracer 1\nSCENE_SETTINGS\nbackground_color 0.3 0.35 0.4\nbackground_strength 1\n\
         CAMERAS 1\nname Cam\nlocation 0 -14 9\ngaze 0 0.84 -0.54\nup 0 0 1\nfocal 35\nsensor 36 24\n\
         resolution 64 64\nclip_start 0.01\nclip_end 100\n\
         LIGHTS 1\nname Sun\nlocation 0 0 10\nintensity 3\ncolor 1 1 0.9\nlight_type SUN\nangle 0.1\n\
         direction -0.3 0.4 -1\ncast_shadows 1\n\
         PLANES 1\nname Floor\npoints 4\n-20 -20 -1.5\n20 -20 -1.5\n-20 20 -1.5\n20 20 -1.5\n\
         material_diffuse 0.7 0.7 0.7\n\
         MESHES 20\n",
    );
    let mut rng = Rng::for_sample(7, 1, 2, 3);
    for i in 0..20 {
        let mut u = || rng.next_f32();
        let at = Vec3::new((i % 5) as f32 * 3.0 - 6.0, (i / 5) as f32 * 3.0 - 4.5, 0.0);
        let rotation = glam::Quat::from_euler(glam::EulerRot::XYZ, u() * 6.0, u() * 6.0, u() * 6.0);
        let mut scale = Vec3::new(0.6 + 0.8 * u(), 0.6 + 0.8 * u(), 0.6 + 0.8 * u());
        if i == 7 {
            scale.x = -scale.x;
        }
        let m = Mat4::from_scale_rotation_translation(scale, rotation, at);
        writeln!(s, "name Ball.{i:02}").unwrap();
        match copies {
            Copies::Instanced if i > 0 => writeln!(s, "instance_of Ball.00").unwrap(),
            Copies::Flattened => {
                let normal = glam::Mat3::from_mat4(m).inverse().transpose();
                let placed: Vec<Vec3> = p.iter().map(|&v| m.transform_point3(v)).collect();
                let normals: Vec<Vec3> = p.iter().map(|&v| (normal * v).normalize()).collect();
                data_lines(&mut s, &placed, &normals, &uv, &f);
            }
            _ => data_lines(&mut s, &p, &p, &uv, &f),
        }
        if copies != Copies::Flattened {
            matrix_lines(&mut s, "matrix", m);
        }
        let colour = if i % 3 == 0 { "0.8 0.2 0.1" } else { "0.2 0.5 0.8" };
        writeln!(s, "material_diffuse {colour}").unwrap();
        if emissive && i % 3 == 0 {
            writeln!(s, "material_emission 1 0.5 0.2\nmaterial_emission_strength 4").unwrap();
        }
    }
    s
}

/// A scene's linear film at 48x48, path traced at 8 spp.
fn pixels(text: &str) -> Vec<Vec3> {
    let film = render_path(text, 48, 8, 5);
    (0..48)
        .flat_map(|y| (0..48).map(move |x| (x, y)))
        .map(|(x, y)| film.get(x, y))
        .collect()
}

/// Instances and the same copies written out in full are one scene: the copies' equal data
/// is found and shared, so the pictures are equal bit for bit.
#[test]
fn copies_render_exactly_as_instances() {
    let (instanced, written) = (spheres_scene(Copies::Instanced), spheres_scene(Copies::Written));
    for text in [&instanced, &written] {
        let m = scene_from_text(text).accel().memory();
        assert_eq!((m.triangles, m.placed_triangles), (5_120, 20 * 5_120));
    }
    let a = pixels(&instanced);
    assert!(a.iter().any(|p| p.x > 0.3 && p.z < 0.2), "the red balls show");
    assert!(a == pixels(&written), "instances and written copies differ");
}

/// The instances are hit where the same copies flattened into world space are: same mesh,
/// same triangle, the same distance and normal up to float rounding.
#[test]
fn instances_are_hit_where_flattened_copies_are() {
    let instanced = scene_from_text(&spheres_scene(Copies::Instanced));
    let flat = scene_from_text(&spheres_scene(Copies::Flattened));
    let m = flat.accel().memory();
    assert_eq!((m.triangles, m.placed_triangles), (20 * 5_120, 20 * 5_120));
    let mut rng = Rng::for_sample(3, 1, 4, 1);
    let mut st = TraversalStats::default();
    let (mut hits, mut differ) = (0, 0);
    let n = 40_000;
    for i in 0..n {
        let origin = if i % 2 == 0 {
            Vec3::new(0.0, -14.0, 9.0)
        } else {
            Vec3::new(rng.next_f32() - 0.5, rng.next_f32() - 0.5, rng.next_f32()) * 30.0
        };
        let target = Vec3::new(
            rng.next_f32() * 16.0 - 8.0,
            rng.next_f32() * 13.0 - 6.5,
            rng.next_f32() * 3.0 - 1.5,
        );
        let ray = Ray::new(origin, (target - origin).normalize());
        let (a, b) = (
            instanced.accel().intersect(&ray, &mut st),
            flat.accel().intersect(&ray, &mut st),
        );
        let (Some(a), Some(b)) = (a, b) else {
            differ += usize::from(a.is_some() != b.is_some());
            continue;
        };
        let (sa, sb) = (instanced.accel().surface(&ray, a), flat.accel().surface(&ray, b));
        if sa.owner != sb.owner {
            // Rays through an edge may take the neighbour triangle, or miss by a rounding.
            differ += 1;
            continue;
        }
        hits += usize::from(matches!(sa.owner, Owner::Mesh { .. }));
        assert!((a.t - b.t).abs() <= 2e-5 * a.t.max(1.0), "t {} vs {}", a.t, b.t);
        // Flattened vertex normals are placed, then normalised, then interpolated; an
        // instance's are interpolated, then placed (as in Cycles, whose flattened and
        // instanced meshes differ alike): under a non-uniform scale the two weight the
        // corners slightly differently.
        assert!((sa.ng - sb.ng).length() < 1e-4, "{} vs {}", sa.ng, sb.ng);
        assert!((sa.ns - sb.ns).length() < 5e-3, "{} vs {}", sa.ns, sb.ns);
        assert!((sa.uv - sb.uv).length() < 1e-4, "{} vs {}", sa.uv, sb.uv);
        assert_eq!(sa.front_face, sb.front_face);
    }
    assert!(hits > 10_000, "{hits} mesh hits");
    assert!(differ * 2_000 < n, "{differ} of {n} rays differ");
}

/// Glowing instances are lights placed where they are: next-event estimation draws its
/// points on their world-space surfaces (a point drawn in object space would lie around the
/// origin), and the glow lights the scene.
#[test]
fn glowing_instances_are_sampled_where_they_are() {
    use raytracer::light::emissive::EmissiveSurfaces;
    let scene = scene_from_text(&spheres_scene_lit(Copies::Instanced, true));
    let lights = EmissiveSurfaces::new(&scene);
    let mut rng = Rng::for_sample(5, 4, 3, 2);
    let p = Vec3::new(0.5, -9.0, 6.0);
    let mut glowing = 0;
    for (i, mesh) in scene.meshes().iter().enumerate() {
        let Some(k) = lights.index_of(Owner::Mesh {
            mesh: i as u32,
            triangle: 0,
        }) else {
            continue;
        };
        assert!(mesh.placement.is_some(), "{} is an instance", mesh.name);
        glowing += 1;
        let b = mesh.world_bounds();
        for _ in 0..200 {
            let u = raytracer::math::Vec2::new(rng.next_f32(), rng.next_f32());
            let s = lights.sample(&scene, k, p, u).expect("a sample");
            let q = p + s.wi * s.distance;
            let inside = q.cmpge(b.min - 1e-3).all() && q.cmple(b.max + 1e-3).all();
            assert!(inside, "{}: sampled {q} outside {b:?}", mesh.name);
        }
    }
    assert_eq!(glowing, 7, "balls 0, 3, ..., 18 glow");
    let mean = |text: &str| {
        let f = render_path(text, 32, 8, 9);
        (0..32)
            .flat_map(|y| (0..32).map(move |x| (x, y)))
            .map(|(x, y)| f.get(x, y))
            .sum::<Vec3>()
    };
    let (lit, unlit) = (
        mean(&spheres_scene_lit(Copies::Instanced, true)),
        mean(&spheres_scene(Copies::Instanced)),
    );
    assert!(lit.x > unlit.x * 1.1, "the glow shows: {lit} vs {unlit}");
}

/// Issue 32's instance scene: 10,000 instances of a 100,352-triangle mesh (a billion
/// triangles placed) keep one copy of the mesh and its tree, under a gigabyte in all, and
/// render. (Its build time is measured by `bench/instances.py`, not asserted here.)
#[test]
fn ten_thousand_instances_of_a_100k_triangle_mesh() {
    let (p, uv, f) = uv_sphere(224, 224);
    assert_eq!(f.len(), 100_352);
    let mut s = String::from(
        "FORMAT raytracer 1\nSCENE_SETTINGS\nbackground_color 0 0 0\n\
         CAMERAS 1\nname Cam\nlocation 0 -160 120\ngaze 0 0.8 -0.6\nup 0 0 1\nfocal 35\nsensor 36 24\n\
         resolution 64 36\nclip_start 0.01\nclip_end 1000\nLIGHTS 0\nMESHES 10000\nname Ball.0\n",
    );
    data_lines(&mut s, &p, &p, &uv, &f);
    for i in 0..10_000 {
        if i > 0 {
            writeln!(s, "name Ball.{i}\ninstance_of Ball.0").unwrap();
        }
        let at = Vec3::new((i % 100) as f32 * 2.5 - 125.0, (i / 100) as f32 * 2.5 - 125.0, 0.0);
        matrix_lines(&mut s, "matrix", Mat4::from_translation(at));
    }
    let scene = scene_from_text(&s);
    let m = scene.accel().memory();
    assert_eq!((m.triangles, m.placed_triangles), (100_352, 1_003_520_000));
    assert!(m.geometry + m.accel < 1 << 30, "{} + {} bytes", m.geometry, m.accel);
    // The mesh's vertex data is held once, not per instance.
    assert!(m.geometry < 20 << 20, "{} bytes of geometry", m.geometry);
    let film = film(&text_job(
        &s,
        raytracer::job::RenderOptions {
            integrator: raytracer::integrator::IntegratorKind::Normals,
            ..Default::default()
        },
    ));
    let lit = (0..36)
        .flat_map(|y| (0..64).map(move |x| (x, y)))
        .filter(|&(x, y)| film.get(x, y).length() > 0.1);
    assert!(lit.count() > 64 * 36 / 2, "the field of balls fills most of the frame");
}
