//! Our LDR-FLIP against NVIDIA's `flip-evaluator` on real image pairs.
//!
//! Fixtures in `tests/data/flip/` are made by `scripts/color/flip_reference.py`: 256x144
//! reductions of the course's Blender renders, degraded copies and low-sample re-renders, and
//! NVIDIA's mean FLIP for each pair (default 67.02 pixels per degree), one full error map
//! (16-bit PNG) and the magma colours the tool produced. The same pairs check PSNR and SSIM
//! against independent numpy implementations in that script.

use raytracer::metrics::{self, flip, flip_heatmap, RgbImage32, DEFAULT_PPD};
use serde_json::Value;
use std::path::PathBuf;

fn data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/flip")
        .join(name)
}

fn fixture() -> Value {
    let text = std::fs::read_to_string(data("flip_reference.json")).expect("fixture present");
    serde_json::from_str(&text).expect("valid JSON")
}

fn open(name: &str) -> RgbImage32 {
    RgbImage32::open(data(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

#[test]
fn mean_flip_matches_nvidia() {
    let doc = fixture();
    let ppd = doc["ppd"].as_f64().unwrap() as f32;
    assert!((ppd - DEFAULT_PPD).abs() < 1e-3, "fixture ppd {ppd}");
    let mut worst = 0.0f32;
    for pair in doc["pairs"].as_array().unwrap() {
        let r = open(pair["reference"].as_str().unwrap());
        let t = open(pair["test"].as_str().unwrap());
        let want = pair["mean"].as_f64().unwrap() as f32;
        let got = flip(&r, &t, DEFAULT_PPD).mean;
        let d = (got - want).abs();
        worst = worst.max(d);
        println!(
            "{:22} ours {got:.6}  NVIDIA {want:.6}  |diff| {d:.2e}   (PSNR {:.2} dB, SSIM {:.4})",
            pair["test"].as_str().unwrap(),
            metrics::psnr(&r, &t),
            metrics::ssim(&r, &t),
        );
        assert!(d <= 0.005, "{pair}: ours {got}");
        // PSNR and SSIM against the independent numpy versions in the generator script.
        let (p, q) = (metrics::psnr(&r, &t), metrics::ssim(&r, &t));
        assert!((p as f64 - pair["psnr"].as_f64().unwrap()).abs() < 1e-3, "PSNR {p}");
        assert!((q as f64 - pair["ssim"].as_f64().unwrap()).abs() < 1e-5, "SSIM {q}");
    }
    println!("worst |ours - NVIDIA| = {worst:.2e}");
}

#[test]
fn error_map_matches_nvidia_per_pixel() {
    let doc = fixture();
    let em = &doc["errormap"];
    let r = open(em["reference"].as_str().unwrap());
    let t = open(em["test"].as_str().unwrap());
    let scale = em["scale"].as_f64().unwrap() as f32;
    let theirs = image::open(data(em["file"].as_str().unwrap())).unwrap().to_luma16();
    let ours = flip(&r, &t, DEFAULT_PPD);
    assert_eq!(ours.error_map.len(), theirs.len());
    let (mut max, mut sum) = (0.0f32, 0.0f64);
    for (o, p) in ours.error_map.iter().zip(theirs.pixels()) {
        let d = (o - p.0[0] as f32 / scale).abs();
        max = max.max(d);
        sum += d as f64;
    }
    let mean = sum / ours.error_map.len() as f64;
    println!("per-pixel |ours - NVIDIA|: max {max:.2e}, mean {mean:.2e}");
    assert!(max < 2e-3 && mean < 1e-4, "max {max}, mean {mean}");
}

#[test]
fn magma_table_matches_nvidia() {
    let doc = fixture();
    let samples = doc["magma_samples"].as_object().unwrap();
    assert!(samples.len() > 50);
    for (k, c) in samples {
        let k: usize = k.parse().unwrap();
        let c: Vec<f32> = c
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap() as f32)
            .collect();
        for i in 0..3 {
            assert!(
                (metrics::flip::MAGMA[k][i] - c[i]).abs() < 1e-6,
                "magma[{k}] {:?} vs {c:?}",
                metrics::flip::MAGMA[k]
            );
        }
    }
    // The heat map uses the same entries.
    let img = flip_heatmap(&[0.0, 0.5, 1.0], 3, 1);
    assert_eq!(
        img.get_pixel(1, 0).0,
        metrics::flip::MAGMA[128].map(raytracer::color::quantize_u8)
    );
}
