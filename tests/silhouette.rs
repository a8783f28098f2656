//! Our normals render of each course scene (from the seed's export) covers the same pixels
//! as the objects in Blender's own render of the .blend: silhouette IoU ≥ 0.98.

mod common;

use common::*;
use raytracer::film::to_rgb8;
use raytracer::integrator::IntegratorKind;
use raytracer::job::RenderOptions;

const W: u32 = 480;
const H: u32 = 270;

/// Pixels that differ from the top-left (background) pixel by more than 3/255 in a channel.
fn mask(img: &image::RgbImage) -> Vec<bool> {
    let bg = img.get_pixel(0, 0).0;
    img.pixels()
        .map(|p| p.0.iter().zip(bg).any(|(&a, b)| a.abs_diff(b) > 3))
        .collect()
}

/// The expected image's mask at 1920x1080, reduced to our size by majority vote per block.
fn expected_mask(name: &str) -> Vec<bool> {
    let img = image::open(shared().join(format!("scenes/course/expected/{name}.png")))
        .unwrap()
        .to_rgb8();
    let full = mask(&img);
    let (fw, fh) = img.dimensions();
    let (bx, by) = (fw / W, fh / H);
    let mut out = Vec::with_capacity((W * H) as usize);
    for y in 0..H {
        for x in 0..W {
            let mut n = 0;
            for j in 0..by {
                for i in 0..bx {
                    n += full[((y * by + j) * fw + x * bx + i) as usize] as u32;
                }
            }
            out.push(2 * n >= bx * by);
        }
    }
    out
}

fn iou(a: &[bool], b: &[bool]) -> f64 {
    let inter = a.iter().zip(b).filter(|(x, y)| **x && **y).count();
    let union = a.iter().zip(b).filter(|(x, y)| **x || **y).count();
    inter as f64 / union.max(1) as f64
}

fn check(name: &str) {
    let film = film(&seed_job(
        name,
        RenderOptions {
            integrator: IntegratorKind::Normals,
            resolution: Some((W, H)),
            spp: Some(1),
            ..Default::default()
        },
    ));
    let ours = to_rgb8(&film);
    let score = iou(&mask(&ours), &expected_mask(name));
    let dir = out_dir("silhouette");
    ours.save(dir.join(format!("{name}-normals.png"))).unwrap();
    println!("{name}: silhouette IoU {score:.4}");
    assert!(
        score >= 0.98,
        "{name}: silhouette IoU {score:.4} < 0.98 (render in {})",
        dir.display()
    );
}

#[test]
fn test1_silhouette() {
    check("Test1");
}

#[test]
fn test2_silhouette() {
    check("Test2");
}

#[test]
fn test3_silhouette() {
    check("Test3");
}
