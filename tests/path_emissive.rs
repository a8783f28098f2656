//! Emissive objects and meshes as lights: next-event estimation of their surfaces against
//! closed forms for a white diffuse floor, and the variance it saves over BSDF rays alone.

mod common;

use common::render_path;
use raytracer::math::Vec3;
use std::f64::consts::PI;

const RES: u32 = 16;

/// The pixels of a render (red channel; the scenes are grey).
fn pixels(text: &str, spp: u32, seed: u64) -> Vec<f64> {
    render_path(text, RES, spp, seed)
        .pixels
        .iter()
        .map(|p| p.x as f64)
        .collect()
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

fn variance(v: &[f64]) -> f64 {
    let m = mean(v);
    v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (v.len() - 1) as f64
}

/// No world, direct light only (the emitters are black, so nothing else bounces back).
const HEAD: &str = "FORMAT raytracer 1\nSCENE_SETTINGS\nbackground_color 0 0 0\nbackground_strength 0\nclamp_indirect 0\nmax_bounces 0\n\
    LIGHTS 0\n";

/// A camera at `from` looking at the origin through a very long lens: every pixel sees the
/// floor within a few centimetres of the origin, beside the emitter rather than through it.
fn camera(from: Vec3) -> String {
    let g = -from;
    format!(
        "CAMERAS 1\nname Camera\nlocation {} {} {}\ngaze {} {} {}\nup 0 0 1\nfocal 4000\nsensor 36 24\nresolution {RES} {RES}\nclip_start 0.01\nclip_end 100\n",
        from.x, from.y, from.z, g.x, g.y, g.z
    )
}

const FLOOR: &str = "PLANES 1\nname Floor\npoints 4\n-50 -50 0\n50 -50 0\n-50 50 0\n50 50 0\nmaterial_diffuse 1 1 1\nmaterial_specular 0 0 0\n";

/// A black emitter of radiance `l`; `textured` routes the emission through a (white) checker
/// texture, which keeps it out of next-event estimation: the old BSDF-only estimator.
fn emission(l: f32, textured: bool) -> String {
    let mut s = format!(
        "material_diffuse 0 0 0\nmaterial_specular 0 0 0\nmaterial_bsdf_emission 1\n1 1 1 1 {l} {}\n",
        textured as u8
    );
    if textured {
        s += "material_checker_color1 1 1 1\nmaterial_checker_color2 1 1 1\n";
    }
    s
}

/// Sphere of radius 0.5 centred 2 m above the origin: E = πL(r/d)², so the white floor
/// shows ρL(r/d)² = L/16.
fn sphere_scene(l: f32, textured: bool) -> String {
    HEAD.to_string()
        + &camera(Vec3::new(2.0, 0.0, 2.0))
        + "SPHERES 1\nname Ball\nlocation 0 0 2\nscale 0.5 0.5 0.5\n"
        + &emission(l, textured)
        + FLOOR
}

/// Irradiance factor of a rectangle a×b at height h seen from below one corner: π times
/// the form factor of a parallel rectangle.
fn corner_factor(a: f64, b: f64, h: f64) -> f64 {
    let (x, y) = (a / h, b / h);
    let (sx, sy) = ((1.0 + x * x).sqrt(), (1.0 + y * y).sqrt());
    0.5 * (x / sx * (y / sx).atan() + y / sy * (x / sy).atan())
}

#[test]
fn emissive_sphere_lights_the_floor_as_the_closed_form() {
    let l = 16.0;
    let got = mean(&pixels(&sphere_scene(l, false), 16, 1));
    let want = l as f64 * (0.5f64 / 2.0).powi(2);
    println!("sphere: {got} vs {want} ({:+.3}%)", 100.0 * (got / want - 1.0));
    assert!((got / want - 1.0).abs() < 0.01, "{got} vs {want}");
    // 1.5 m to the side: E = πL(r/D)²·cos θ with D = 2.5, cos θ = 0.8. Seen at an angle the
    // sphere's samples need shadow rays aimed exactly at them (they used to shadow
    // themselves, 4% too dark here).
    let side = HEAD.to_string()
        + &camera(Vec3::new(2.0, 0.0, 2.0)).replace("location 2 0 2", "location 3.5 0 2")
        + "SPHERES 1\nname Ball\nlocation 0 0 2\nscale 0.5 0.5 0.5\n"
        + &emission(l, false)
        + FLOOR;
    let got = mean(&pixels(&side, 64, 1));
    let want = l as f64 * (0.5f64 / 2.5).powi(2) * 0.8;
    println!(
        "sphere, off axis: {got} vs {want} ({:+.3}%)",
        100.0 * (got / want - 1.0)
    );
    assert!((got / want - 1.0).abs() < 0.01, "{got} vs {want}");
}

#[test]
fn emissive_quad_as_plane_and_as_mesh_matches_the_rectangle_formula() {
    // A 2×1.5 quad 1 m above the origin, centred there: four corner rectangles of 1×0.75.
    let (a, b, h) = (1.0, 0.75, 1.0);
    let l = 3.0f32;
    let want = l as f64 * 4.0 * corner_factor(a, b, h) / PI;
    let plane = format!(
        "PLANES 1\nname Quad\npoints 4\n-1 -0.75 1\n1 -0.75 1\n-1 0.75 1\n1 0.75 1\n{}\
         MESHES 1\nname FloorMesh\nvertices 4\n-50 -50 0\n50 -50 0\n-50 50 0\n50 50 0\nfaces 2\n0 1 2\n1 3 2\nmaterial_diffuse 1 1 1\nmaterial_specular 0 0 0\n",
        emission(l, false)
    );
    // The same quad as a mesh of unequal triangles (a fan around an off-centre vertex), so
    // the area CDF matters; lit from below its floor is the PLANES floor.
    let mesh = format!(
        "MESHES 1\nname QuadMesh\nvertices 5\n-1 -0.75 1\n1 -0.75 1\n1 0.75 1\n-1 0.75 1\n0.6 0.3 1\nfaces 4\n0 1 4\n1 2 4\n2 3 4\n3 0 4\n{}{FLOOR}",
        emission(l, false)
    );
    let from = Vec3::new(4.0, 0.0, 2.0);
    for (name, objects) in [("plane", plane), ("mesh", mesh)] {
        let text = HEAD.to_string() + &camera(from) + &objects;
        let got = mean(&pixels(&text, 16, 2));
        println!("quad as {name}: {got} vs {want} ({:+.3}%)", 100.0 * (got / want - 1.0));
        assert!((got / want - 1.0).abs() < 0.01, "{name}: {got} vs {want}");
    }
}

#[test]
fn next_event_estimation_cuts_the_variance_of_an_emissive_sphere() {
    let l = 16.0;
    let spp = 4;
    let nee = pixels(&sphere_scene(l, false), spp, 3);
    let bsdf_only = pixels(&sphere_scene(l, true), spp, 3);
    let (v_nee, v_bsdf) = (variance(&nee), variance(&bsdf_only));
    let ratio = v_bsdf / v_nee;
    println!(
        "pixel variance at {spp} spp: BSDF only {v_bsdf:.3e} (mean {:.4}), NEE+MIS {v_nee:.3e} (mean {:.4}): ratio {ratio:.1}",
        mean(&bsdf_only),
        mean(&nee)
    );
    assert!(ratio > 20.0, "{ratio}");
    // Both estimate the same thing (the BSDF-only one is noisy: 5 standard errors).
    let se = (v_bsdf / bsdf_only.len() as f64).sqrt();
    assert!((mean(&bsdf_only) - mean(&nee)).abs() < 5.0 * se + 1e-3);
}

#[test]
fn camera_sees_emissive_surfaces_at_their_radiance() {
    // Blender shows emissive objects to the camera (unlike lamps by default): L exactly.
    let text = HEAD.to_string()
        + "CAMERAS 1\nname Camera\nlocation 0 0 -5\ngaze 0 0 1\nup 0 1 0\nfocal 2000\nsensor 36 24\nresolution 16 16\nclip_start 0.01\nclip_end 100\n"
        + "SPHERES 1\nname Ball\nlocation 0 0 2\nscale 0.5 0.7 1.5\n"
        + &emission(5.0, false);
    let p = pixels(&text, 2, 1);
    assert!(p.iter().all(|&x| (x - 5.0).abs() < 1e-4), "{:?}", &p[..4]);
}
