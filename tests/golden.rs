//! Fidelity to Blender: our Whitted render of each course scene, from the seed's export,
//! against Cycles' own render (`expected/TestN.png`), by FLIP.
//!
//! The targets are stated at 960x540, 16 spp: FLIP ≤ 0.15, 0.18, 0.25 for Test1-3
//! (we measured 0.059, 0.135, 0.126 there). To keep CI fast these tests run at 480x270
//! with 4 spp, where the measured values are the same to three decimals; each threshold is
//! the measured value plus 0.02. On failure the render and the FLIP heat map are written
//! to `target/test-output/golden/`.

mod common;

use common::*;
use raytracer::color::{Display, ViewTransform};
use raytracer::film::encode;
use raytracer::integrator::IntegratorKind;
use raytracer::job::RenderOptions;
use raytracer::metrics::{flip, flip_heatmap, RgbImage32, DEFAULT_PPD};

const W: u32 = 480;
const H: u32 = 270;

fn check(name: &str, threshold: f32) {
    let film = film(&seed_job(
        name,
        RenderOptions {
            integrator: IntegratorKind::Whitted,
            resolution: Some((W, H)),
            spp: Some(4),
            seed: Some(0),
            ..Default::default()
        },
    ));
    let ours = encode(&film, &Display::new(ViewTransform::AgX));
    let reference = RgbImage32::open(shared().join(format!("scenes/course/expected/{name}.png")))
        .unwrap()
        .resize(W, H);
    let test = RgbImage32::from_rgb8(&ours);
    let f = flip(&reference, &test, DEFAULT_PPD);
    println!("{name}: FLIP {:.4} (threshold {threshold})", f.mean);
    if f.mean > threshold {
        let dir = out_dir("golden");
        ours.save(dir.join(format!("{name}-whitted.png"))).unwrap();
        flip_heatmap(&f.error_map, W, H)
            .save(dir.join(format!("{name}-flip.png")))
            .unwrap();
        panic!(
            "{name}: FLIP {:.4} > {threshold}; render and heat map in {}",
            f.mean,
            dir.display()
        );
    }
}

#[test]
fn test1_whitted_matches_cycles() {
    check("Test1", 0.08);
}

#[test]
fn test2_whitted_matches_cycles() {
    check("Test2", 0.155);
}

#[test]
fn test3_whitted_matches_cycles() {
    check("Test3", 0.145);
}
