//! The path tracer on small analytic scenes: values against closed forms from the
//! conventions doc (point light §1, world §5, glass §7.6, bounces and clamps §10).

mod common;

use common::render_path;
use raytracer::math::Vec3;

const RES: u32 = 16;

/// Mean radiance over the whole (small) image.
fn mean_radiance(text: &str, spp: u32) -> Vec3 {
    let film = render_path(text, RES, spp, 1);
    film.pixels.iter().copied().sum::<Vec3>() / film.pixels.len() as f32
}

fn settings(world: f32, extra: &str) -> String {
    format!("FORMAT raytracer 1\nSCENE_SETTINGS\nbackground_color 1 1 1\nbackground_strength {world}\nclamp_indirect 0\n{extra}")
}

fn camera(z: f32, lens: f32) -> String {
    format!("CAMERAS 1\nname Camera\nlocation 0 0 {z}\ngaze 0 0 -1\nup 0 1 0\nfocal {lens}\nsensor 36 24\nresolution {RES} {RES}\nclip_start 0.01\nclip_end 100\n")
}

const FLOOR: &str = "PLANES 1\nname Floor\npoints 4\n-50 -50 0\n50 -50 0\n-50 50 0\n50 50 0\nmaterial_diffuse 1 1 1\nmaterial_specular 0 0 0\n";

#[test]
fn point_light_on_white_diffuse() {
    // L = ρP/(4π²d²) = 0.63326 for 100 W at 2 m (§1); a narrow view keeps cos³ ≈ 1.
    let text = settings(0.0, "max_bounces 0\n")
        + &camera(5.0, 2000.0)
        + "LIGHTS 1\nname L\nlocation 0 0 2\nintensity 100\ncolor 1 1 1\nlight_type POINT\n"
        + FLOOR;
    let l = mean_radiance(&text, 4);
    assert!((l.x / 0.63326 - 1.0).abs() < 2e-3, "{l}");
}

#[test]
fn soft_sphere_light_follows_the_disk_law() {
    // r = 1 at d = 2 with soft falloff: × d²/(d²+r²) = 0.8 (§1)
    let text = settings(0.0, "max_bounces 0\n")
        + &camera(5.0, 2000.0)
        + "LIGHTS 1\nname L\nlocation 0 0 2\nintensity 100\ncolor 1 1 1\nlight_type POINT\nshadow_soft_size 1\nuse_soft_falloff 1\n"
        + FLOOR;
    let l = mean_radiance(&text, 64);
    assert!((l.x / (0.63326 * 0.8) - 1.0).abs() < 0.01, "{l}");
}

#[test]
fn diffuse_sphere_in_a_uniform_world_is_albedo_times_world() {
    // A convex diffuse object under a uniform world L shows ρL whatever the bounces (§5).
    let text = settings(2.0, "")
        + &camera(5.0, 300.0)
        + "LIGHTS 0\nSPHERES 1\nname Ball\nlocation 0 0 0\nscale 1 1 1\nmaterial_diffuse 0.5 0.5 0.5\nmaterial_specular 0 0 0\n";
    let l = mean_radiance(&text, 256);
    assert!((l.x - 1.0).abs() < 0.01, "{l}");
}

#[test]
fn white_furnace_sphere_keeps_the_world() {
    let text = settings(1.0, "max_bounces 64\ndiffuse_bounces 64\n")
        + &camera(5.0, 300.0)
        + "LIGHTS 0\nSPHERES 1\nname Ball\nlocation 0 0 0\nscale 1 1 1\nmaterial_diffuse 1 1 1\nmaterial_specular 0 0 0\n";
    let l = mean_radiance(&text, 64);
    assert!((l.x - 1.0).abs() < 0.005, "{l}");
}

#[test]
fn bounce_limit_counts_vertices_like_cycles() {
    // Camera inside a closed emissive diffuse sphere (ρ = 0.5, E = 1): Σ ρ^k for k ≤ n+1 (§10).
    for (n, want) in [(0, 1.5), (1, 1.75), (2, 1.875)] {
        let text = settings(0.0, &format!("max_bounces {n}\ndiffuse_bounces 4\n"))
            + &camera(0.0, 50.0)
            + "LIGHTS 0\nSPHERES 1\nname Room\nlocation 0 0 0\nscale 3 3 3\nmaterial_diffuse 0.5 0.5 0.5\nmaterial_specular 0 0 0\nmaterial_emission 1 1 1\nmaterial_emission_strength 1\n";
        let l = mean_radiance(&text, 64);
        assert!((l.x - want).abs() < 0.01, "n = {n}: {l} vs {want}");
    }
}

#[test]
fn direct_clamp_scales_by_the_mean() {
    // Emission (100, 50, 25) with clamp_direct 5 → (8.5714, 4.2857, 2.1429) (§10)
    let text = settings(0.0, "clamp_direct 5\n")
        + &camera(5.0, 2000.0)
        + "LIGHTS 0\nPLANES 1\nname E\npoints 4\n-50 -50 0\n50 -50 0\n-50 50 0\n50 50 0\nmaterial_diffuse 0 0 0\nmaterial_specular 0 0 0\nmaterial_emission 1 0.5 0.25\nmaterial_emission_strength 100\n";
    let l = mean_radiance(&text, 1);
    assert!(
        (l - Vec3::new(8.5714, 4.2857, 2.1429)).abs().max_element() < 1e-3,
        "{l}"
    );
}

#[test]
fn glass_slab_transmits_one_minus_fresnel_without_eta_squared() {
    // An emitter seen through a 0.2 m slab of IOR 1.5 at normal incidence:
    // E(1−R)²/(1−R²) with R = 0.04, summed over internal reflections.
    let r: f32 = 0.04;
    let want = (1.0 - r).powi(2) / (1.0 - r * r);
    let text = settings(0.0, "max_bounces 12\ntransmission_bounces 12\nglossy_bounces 12\n")
        + &camera(6.0, 2000.0)
        + "LIGHTS 0\nCUBES 1\nname Slab\ntranslation 0 0 0\nrotation 0 0 0\nscale 5 5 0.1\nmaterial_diffuse 0 0 0\nmaterial_specular 0 0 0\nmaterial_transparency 1\nmaterial_refractive_index 1.5\n"
        + "PLANES 1\nname E\npoints 4\n-200 -200 -3\n200 -200 -3\n-200 200 -3\n200 200 -3\nmaterial_diffuse 0 0 0\nmaterial_specular 0 0 0\nmaterial_emission 1 1 1\nmaterial_emission_strength 1\n";
    let l = mean_radiance(&text, 256);
    assert!((l.x / want - 1.0).abs() < 0.01, "{l} vs {want}");
}

#[test]
fn visible_area_light_and_sun_disk_radiance() {
    // §3: a 2×2 square of 100 W seen directly has L = P/(πA) = 7.95775 at any angle.
    let text = settings(0.0, "")
        + &camera(0.0, 2000.0).replace("gaze 0 0 -1", "gaze 0 0 1")
        + "LIGHTS 1\nname A\nlocation 0 0 3\nintensity 100\nlight_type AREA\narea_shape SQUARE\narea_size 2\ndirection 0 0 -1\nvisible_camera 1\n";
    let l = mean_radiance(&text, 4);
    assert!((l.x - 7.95775).abs() < 1e-3, "{l}");
    // The same light with visible_camera 0 is not seen.
    let hidden = mean_radiance(&text.replace("visible_camera 1", "visible_camera 0"), 4);
    assert_eq!(hidden, Vec3::ZERO);
    // §2: a sun of strength 100 and angle 0.2 seen directly: S/(π sin²(angle/2)) = 3193.76.
    let sun = settings(0.0, "")
        + &camera(0.0, 2000.0).replace("gaze 0 0 -1", "gaze 0 0 1")
        + "LIGHTS 1\nname S\nlocation 0 0 3\nintensity 100\nlight_type SUN\nangle 0.2\ndirection 0 0 -1\nvisible_camera 1\n";
    let l = mean_radiance(&sun, 4);
    assert!((l.x / 3193.76 - 1.0).abs() < 1e-3, "{l}");
}
