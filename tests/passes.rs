//! The passes besides the colour against closed forms, and the denoiser (in the `denoise`
//! build) against a converged render.
//!
//! A camera looks straight down at a diffuse square of albedo (0.6, 0.5, 0.4), object pass
//! index 7, 4 m below it, in a grey world: every pixel's Denoising Albedo is that albedo,
//! its Denoising Normal is the camera-space normal facing the camera (Cycles' camera space
//! looks along +z, so (0, 0, −1)), its Depth is 4 and its Object Index 7. A perfect mirror
//! of colour 0.8 in the same place shows the world in the albedo, times 0.8² as in Cycles:
//! the guides look through specular surfaces, the data passes stop at them.

mod common;

use common::text_job;
use raytracer::film::Film;
use raytracer::job::RenderOptions;
use raytracer::math::Vec3;

const RES: u32 = 8;

fn scene(lobe: &str) -> String {
    format!(
        "FORMAT raytracer 1\nSCENE_SETTINGS\nbackground_color 0.3 0.4 0.5\nbackground_strength 2\n\
         LIGHTS 0\nCAMERAS 1\nname Camera\nlocation 0 0 4\ngaze 0 0 -1\nup 0 1 0\nfocal 50\n\
         sensor 36 24\nresolution {RES} {RES}\nclip_start 0.01\nclip_end 100\n\
         PLANES 1\nname Square\npoints 4\n-3 -3 0\n3 -3 0\n3 3 0\n-3 3 0\npass_index 7\n\
         material_diffuse 1 1 1\nmaterial_specular 0 0 0\n{lobe}"
    )
}

const DIFFUSE: &str = "material_bsdf_diffuse 1\n1 0.6 0.5 0.4 0 0\n";
const MIRROR: &str = "material_bsdf_glossy 1\n1 0.8 0.8 0.8 0 0\n";

fn render(text: &str, spp: u32, denoise: Option<bool>) -> Film {
    let options = RenderOptions {
        resolution: Some((RES, RES)),
        spp: Some(spp),
        seed: Some(1),
        passes: true,
        denoise,
        ..Default::default()
    };
    common::film(&text_job(text, options))
}

fn close(a: Vec3, b: Vec3, tol: f32) -> bool {
    (a - b).abs().max_element() <= tol
}

#[test]
fn a_diffuse_square_gives_its_albedo_normal_depth_and_index() {
    let film = render(&scene(DIFFUSE), 4, Some(false));
    let passes = film.passes.expect("the render made passes");
    for p in &passes {
        assert!(close(p.albedo, Vec3::new(0.6, 0.5, 0.4), 1e-5), "albedo {}", p.albedo);
        assert!(
            close(p.guide_normal, Vec3::new(0.0, 0.0, -1.0), 1e-5),
            "guide normal {}",
            p.guide_normal
        );
        assert!(close(p.normal, Vec3::Z, 1e-5), "normal {}", p.normal);
        assert!((p.depth - 4.0).abs() < 1e-4, "depth {}", p.depth);
        assert_eq!(p.object, 7.0);
        // The length of the camera ray, at least the depth (its z), at most that at the
        // film's corners (27° off the axis).
        assert!((4.0..4.5).contains(&p.guide_depth), "denoising depth {}", p.guide_depth);
    }
}

#[test]
fn a_mirror_shows_the_world_it_reflects_in_the_albedo() {
    let film = render(&scene(MIRROR), 4, Some(false));
    let world = Vec3::new(0.3, 0.4, 0.5) * 2.0;
    for p in film.passes.expect("the render made passes") {
        // As Cycles writes it: the world as the path meets it (the mirror's 0.8 in the path
        // throughput), times the mirror's specular albedo that the guides carried (0.8 again).
        assert!(
            close(p.albedo, world * 0.64, 1e-4),
            "albedo {} (world {world})",
            p.albedo
        );
        // The guides never met a diffuse surface, so they have no normal; the data passes
        // are the mirror's own.
        assert_eq!(p.guide_normal, Vec3::ZERO);
        assert!(close(p.normal, Vec3::Z, 1e-5));
        assert!((p.depth - 4.0).abs() < 1e-4);
    }
}

#[test]
fn passes_do_not_change_the_picture() {
    let text = scene(DIFFUSE);
    let with = render(&text, 4, Some(false));
    let options = RenderOptions {
        resolution: Some((RES, RES)),
        spp: Some(4),
        seed: Some(1),
        denoise: Some(false),
        ..Default::default()
    };
    let without = common::film(&text_job(&text, options));
    assert_eq!(with.pixels, without.pixels);
    assert!(without.passes.is_none());
}

/// A noisy render denoised is closer to the converged one than the noisy render is, and
/// keeps its mean: diffuse balls on the square, lit by a soft point light, path traced at
/// 8 spp against 1024.
#[cfg(feature = "denoise")]
#[test]
fn denoising_brings_a_noisy_render_closer_to_the_converged_one() {
    let balls = "SPHERES 2\nname Red\nlocation -1 0 0.8\nscale 0.8 0.8 0.8\nmaterial_diffuse 1 1 1\n\
                 material_specular 0 0 0\nmaterial_bsdf_diffuse 1\n1 0.7 0.1 0.1 0 0\n\
                 name Green\nlocation 1.2 0.5 0.6\nscale 0.6 0.6 0.6\nmaterial_diffuse 1 1 1\n\
                 material_specular 0 0 0\nmaterial_bsdf_diffuse 1\n1 0.1 0.6 0.2 0 0\n";
    let light = "LIGHTS 1\nname Lamp\nlocation 1 -2 3\nintensity 300\ncolor 1 1 1\nlight_type POINT\n\
                 cast_shadows 1\nshadow_soft_size 0.5\n";
    let text = scene(DIFFUSE).replace("LIGHTS 0\n", light) + balls;
    let text = text.replace(&format!("resolution {RES} {RES}"), "resolution 64 64");
    let render = |spp, denoise| {
        let options = RenderOptions {
            resolution: Some((64, 64)),
            spp: Some(spp),
            seed: Some(3),
            denoise: Some(denoise),
            ..Default::default()
        };
        common::film(&text_job(&text, options))
    };
    let reference = render(1024, false);
    let (noisy, denoised) = (render(8, false), render(8, true));
    // On x/(1+x) of each channel, so that a few bright highlights do not decide it.
    let error = |f: &Film| {
        let tone = |v: Vec3| v / (Vec3::ONE + v);
        let sum: f64 = f
            .pixels
            .iter()
            .zip(&reference.pixels)
            .map(|(a, b)| (tone(*a) - tone(*b)).length_squared() as f64)
            .sum();
        sum / f.pixels.len() as f64
    };
    let mean = |f: &Film| f.pixels.iter().copied().sum::<Vec3>() / f.pixels.len() as f32;
    let (e_noisy, e_denoised) = (error(&noisy), error(&denoised));
    println!("mean squared error: noisy {e_noisy:.3e}, denoised {e_denoised:.3e}");
    assert!(
        e_denoised < 0.5 * e_noisy,
        "denoised {e_denoised:.3e}, noisy {e_noisy:.3e}"
    );
    let (m, r) = (mean(&denoised), mean(&reference));
    assert!(close(m, r, 0.02 * r.max_element()), "mean {m} vs {r}");
}
