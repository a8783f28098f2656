//! A render region gives exactly the pixels of the whole-frame render, and a transparent
//! film leaves out exactly what the world adds to camera rays that meet nothing, for every
//! integrator and any thread count.

mod common;

use common::seed_job;
use raytracer::film::Film;
use raytracer::integrator::IntegratorKind;
use raytracer::job::RenderOptions;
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
        let world = seed_job(
            "Test1",
            RenderOptions {
                integrator: kind,
                ..Default::default()
            },
        )
        .integrator
        .camera_world();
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
