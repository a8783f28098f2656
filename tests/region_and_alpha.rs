//! A render region gives exactly the pixels of the whole-frame render, a transparent
//! film leaves out exactly what the world adds to camera rays that meet nothing, and a
//! holdout leaves a hole in the alpha, for every integrator and any thread count.

mod common;

use common::{seed_job, text_job};
use raytracer::film::Film;
use raytracer::integrator::IntegratorKind;
use raytracer::job::RenderOptions;
use raytracer::math::Vec3;
use raytracer::render::PixelRegion;

/// Test1 at 96x54, 4 spp, with `threads` threads and the rest of `options`.
fn film(kind: IntegratorKind, options: &RenderOptions, threads: usize) -> Film {
    let options = RenderOptions {
        integrator: kind,
        resolution: Some((96, 54)),
        spp: Some(4),
        max_depth: 4,
        threads: Some(threads),
        ..options.clone()
    };
    common::film(&seed_job("Test1", options))
}

const KINDS: [IntegratorKind; 3] = [IntegratorKind::Normals, IntegratorKind::Whitted, IntegratorKind::Path];

#[test]
fn a_region_is_the_same_pixels_as_the_whole_frame() {
    // Edges that cut through tiles (16 px) on every side.
    let region = PixelRegion {
        x0: 13,
        y0: 7,
        x1: 70,
        y1: 41,
    };
    for kind in KINDS {
        let base = RenderOptions {
            seed: Some(3),
            ..Default::default()
        };
        let full = film(kind, &base, 2);
        let region_of = |crop| RenderOptions {
            region: Some(region),
            crop,
            ..base.clone()
        };
        let part = film(kind, &region_of(false), 1);
        for y in 0..full.height {
            for x in 0..full.width {
                let inside = (region.x0..region.x1).contains(&x) && (region.y0..region.y1).contains(&y);
                let want = if inside {
                    full.get(x, y)
                } else {
                    raytracer::math::Vec3::ZERO
                };
                assert_eq!(part.get(x, y), want, "{kind:?} pixel {x},{y}");
            }
        }
        let cropped = part.crop(region.x0, region.y0, region.width(), region.height());
        assert_eq!(cropped.get(0, 0), full.get(region.x0, region.y0));
        assert_eq!((cropped.width, cropped.height), (57, 34));
        assert_eq!(film(kind, &region_of(true), 2).pixels, cropped.pixels);
    }
}

#[test]
fn blenders_border_becomes_pixels_as_blender_truncates_them() {
    // x from 0.15·256 = 38.4 → 38 to 0.65·256 = 166.4 → 166; y from the bottom.
    let r = PixelRegion::from_border([0.15, 0.2, 0.65, 0.9], 256, 144).unwrap();
    assert_eq!((r.x0, r.x1), (38, 166));
    assert_eq!((r.y0, r.y1), (144 - 129, 144 - 28));
    assert!(PixelRegion::from_border([0.5, 0.5, 0.5, 0.9], 256, 144).is_none());
}

#[test]
fn a_transparent_film_leaves_out_the_world_seen_by_the_camera() {
    for kind in [IntegratorKind::Whitted, IntegratorKind::Path] {
        let base = RenderOptions {
            seed: Some(0),
            ..Default::default()
        };
        let opaque = film(kind, &base, 2);
        let clear = RenderOptions {
            transparent: true,
            ..base
        };
        let transparent = film(kind, &clear, 2);
        let alpha = transparent.alpha.as_ref().expect("a transparent film has alpha");
        let job = seed_job(
            "Test1",
            RenderOptions {
                integrator: kind,
                ..Default::default()
            },
        );
        let world = job
            .integrator
            .camera_world(&job.scene)
            .expect("Test1's world is constant");
        let (mut empty, mut full) = (0, 0);
        for (i, (&a, (&t, &o))) in alpha
            .iter()
            .zip(transparent.pixels.iter().zip(&opaque.pixels))
            .enumerate()
        {
            assert!((0.0..=1.0).contains(&a), "alpha {a}");
            if a == 0.0 {
                // Nothing met: nothing at all, where the opaque film shows the world.
                assert_eq!(t, raytracer::math::Vec3::ZERO, "pixel {i}");
                assert!((o - world).abs().max_element() <= 1e-5 * world.max_element().max(1.0));
                empty += 1;
            } else {
                // The opaque film is the transparent one plus the world over the rest.
                let expect = t + world * (1.0 - a);
                assert!(
                    (o - expect).abs().max_element() <= 1e-4 * o.max_element().max(1.0),
                    "pixel {i}: {o} vs {expect}"
                );
                full += (a == 1.0) as u32;
            }
        }
        assert!(empty > 100 && full > 100, "{kind:?}: {empty} empty, {full} covered");
        // The same image with another thread count.
        let again = film(kind, &clear, 1);
        assert_eq!(again.pixels, transparent.pixels);
        assert_eq!(again.alpha, transparent.alpha);
    }
}

/// A ball on a floor under a point light, the ball's keys `ball`, the world grey.
fn ball_scene(ball: &str) -> String {
    format!(
        "FORMAT raytracer 1\nSCENE_SETTINGS\nbackground_color 0.2 0.3 0.4\nbackground_strength 1\n\
         CAMERAS 1\nname Camera\nlocation 0 -6 3\ngaze 0 0.9 -0.45\nup 0 0.45 0.9\nfocal 35\nsensor 36 24\n\
         resolution 48 32\nclip_start 0.1\nclip_end 100\n\
         LIGHTS 1\nname Light\nlocation 2 -2 5\nintensity 300\ncolor 1 1 1\nlight_type POINT\n\
         PLANES 1\nname Floor\npoints 4\n-5 -5 0\n5 -5 0\n-5 5 0\n5 5 0\n\
         material_bsdf_diffuse 1\n1 0.8 0.8 0.8 0 0\n\
         SPHERES 1\nname Ball\nlocation 0 0 1\nscale 1 1 1\n{ball}\n"
    )
}

/// A Holdout shader alone, and mixed half and half with a diffuse.
const HOLDOUT: &str = "material_nodes 2\n0 Holdout\n1 Output surface=@0.Holdout";
const HALF_HOLDOUT: &str = "material_nodes 4\n0 Holdout\n1 BsdfDiffuse color=0.8,0.2,0.1\n\
    2 MixShader fac=0.5 shader1=@0.Holdout shader2=@1.BSDF\n3 Output surface=@2.Shader";
const DIFFUSE: &str = "material_bsdf_diffuse 1\n1 0.8 0.2 0.1 0 0";

fn render_text(text: &str, kind: IntegratorKind, transparent: bool, threads: usize) -> Film {
    let options = RenderOptions {
        integrator: kind,
        spp: Some(4),
        seed: Some(1),
        threads: Some(threads),
        transparent,
        ..Default::default()
    };
    common::film(&text_job(text, options))
}

/// The film's alpha, which it must have, each value in [0, 1].
fn alpha_of(film: &Film) -> &[f32] {
    let alpha = film.alpha.as_deref().expect("the film has an alpha channel");
    assert!(alpha.iter().all(|a| (0.0..=1.0).contains(a)));
    alpha
}

#[test]
fn a_holdout_is_a_black_hole_in_the_alpha_with_or_without_a_transparent_film() {
    for kind in [IntegratorKind::Whitted, IntegratorKind::Path] {
        for transparent in [false, true] {
            let film = render_text(&ball_scene(HOLDOUT), kind, transparent, 2);
            let alpha = alpha_of(&film);
            let holes = alpha.iter().zip(&film.pixels).filter(|(&a, _)| a == 0.0);
            let (mut n, mut opaque) = (0, 0);
            for (_, &p) in holes {
                n += 1;
                opaque += (p != Vec3::ZERO) as u32;
            }
            // The ball covers a good part of the frame; what it covers shows nothing.
            assert!(n > 150, "{kind:?}: {n} holes");
            assert_eq!(opaque, 0, "{kind:?}: holes with a colour");
            if !transparent {
                assert!(alpha.iter().filter(|&&a| a == 1.0).count() > 600, "{kind:?}");
            }
            let again = render_text(&ball_scene(HOLDOUT), kind, transparent, 1);
            assert_eq!((again.pixels, again.alpha), (film.pixels.clone(), film.alpha.clone()));
        }
    }
}

#[test]
fn a_holdout_object_leaves_the_holdout_shaders_hole_and_half_a_holdout_half_of_it() {
    for kind in [IntegratorKind::Whitted, IntegratorKind::Path] {
        let shader = render_text(&ball_scene(HOLDOUT), kind, false, 2);
        let object = render_text(&ball_scene(&format!("{DIFFUSE}\nholdout 1")), kind, false, 2);
        assert_eq!(alpha_of(&object), alpha_of(&shader), "{kind:?}");
        let half = render_text(&ball_scene(HALF_HOLDOUT), kind, false, 2);
        // Where the whole pixel is the ball, its every sample is half transparent.
        for (i, (&h, &s)) in alpha_of(&half).iter().zip(alpha_of(&shader)).enumerate() {
            if s == 0.0 {
                assert_eq!(h, 0.5, "{kind:?} pixel {i}");
                assert!(half.pixels[i].max_element() > 0.0, "{kind:?} pixel {i} is lit");
            } else {
                assert!(h >= s, "{kind:?} pixel {i}");
            }
        }
    }
}

#[test]
fn a_scene_without_holdouts_has_no_alpha_unless_the_film_is_transparent() {
    let text = ball_scene(DIFFUSE);
    assert!(render_text(&text, IntegratorKind::Path, false, 2).alpha.is_none());
    assert!(render_text(&text, IntegratorKind::Path, true, 2).alpha.is_some());
}

#[test]
fn a_transparent_film_leaves_out_the_world_seen_through_transparent_surfaces() {
    // A half-transparent plane over the whole view, nothing behind it: half of every
    // sample is the world, which the film leaves out.
    let text = "FORMAT raytracer 1\nSCENE_SETTINGS\nbackground_color 0.2 0.3 0.4\nbackground_strength 1\n\
        CAMERAS 1\nname Camera\nlocation 0 0 5\ngaze 0 0 -1\nup 0 1 0\nfocal 35\nsensor 36 24\n\
        resolution 24 16\nclip_start 0.1\nclip_end 100\n\
        PLANES 1\nname Veil\npoints 4\n-50 -50 0\n50 -50 0\n-50 50 0\n50 50 0\n\
        material_bsdf_transparent 1\n1 0.5 0.5 0.5 0\n";
    let film = render_text(text, IntegratorKind::Path, true, 2);
    assert!(alpha_of(&film).iter().all(|&a| a == 0.5));
    assert!(film.pixels.iter().all(|&p| p == Vec3::ZERO));
    let opaque = render_text(text, IntegratorKind::Path, false, 2);
    let half_world = Vec3::new(0.1, 0.15, 0.2);
    assert!(opaque
        .pixels
        .iter()
        .all(|&p| (p - half_world).abs().max_element() < 1e-6));
}
