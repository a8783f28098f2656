//! A render split into parts (regions, sample ranges) as a farm splits it, and `merge`
//! putting it back together: the merged render is the one-machine render (regions bit for
//! bit, sample ranges within f32 rounding), and parts that do not belong together are
//! refused with exit 2 and nothing written.

mod common;

use common::*;
use raytracer::film::part::{read_part, Part};
use std::path::{Path, PathBuf};

fn raytracer(args: &[&str], dir: &Path) {
    let (code, _, err) = run_raytracer(args, dir);
    assert_eq!(code, 0, "raytracer {args:?}: {err}");
}

/// def_scene (path tracer) at 64x36 with `extra` lines added to its SCENE_SETTINGS.
fn scene(dir: &Path, extra: &str) -> PathBuf {
    seed_scene_with("def_scene", extra, dir)
}

const BASE: [&str; 8] = [
    "render",
    "scene.txt",
    "--integrator",
    "path",
    "--resolution",
    "64x36",
    "--no-denoise",
    "--passes",
];

fn render(dir: &Path, spp: &str, out: &str, extra: &[&str]) {
    let mut args = BASE.to_vec();
    args.extend(["--spp", spp, "-o", out, "--quiet"]);
    args.extend(extra);
    raytracer(&args, dir);
}

fn part(dir: &Path, name: &str) -> Part {
    read_part(&dir.join(name)).unwrap()
}

const QUARTERS: [&str; 4] = ["0,0,30,20", "30,0,64,20", "0,20,30,36", "30,20,64,36"];

/// Four regions of an adaptive render, merged, are the whole render bit for bit (every
/// pass, the sample counts too), and a region EXR places its pixels by its data window.
#[test]
fn regions_merge_into_the_whole_render_bit_for_bit() {
    let dir = out_dir("parts-regions");
    scene(
        &dir,
        "adaptive_sampling 1\nadaptive_threshold 0.003\nadaptive_min_samples 4\n",
    );
    render(&dir, "128", "whole.exr", &[]);
    let mut names = vec!["merge", "merged.exr"];
    let files: Vec<String> = (0..4).map(|i| format!("r{i}.exr")).collect();
    for (region, file) in QUARTERS.iter().zip(&files) {
        render(&dir, "128", file, &["--region", region]);
        names.push(file);
    }
    let r1 = part(&dir, "r1.exr");
    assert_eq!(
        (r1.frame, r1.region.x0, r1.region.y0, r1.region.x1),
        ((64, 36), 30, 0, 64)
    );
    raytracer(&names, &dir);
    let (whole, merged) = (part(&dir, "whole.exr"), part(&dir, "merged.exr"));
    assert_eq!(merged.stamp, whole.stamp);
    let counts = whole.channels.iter().find(|(n, _)| n.ends_with("Debug Sample Count.X"));
    let counts = &counts.expect("an adaptive render writes its sample counts").1;
    assert!(counts.iter().any(|&c| c < 128.0), "some pixels converge early");
    for ((name, a), (_, b)) in whole.channels.iter().zip(&merged.channels) {
        let same = a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits());
        assert!(same, "channel {name} differs");
    }
    // And the picture: the view and dither applied once, to the whole.
    let mut png = BASE[..7].to_vec();
    png.extend(["--spp", "128", "-o", "whole.png", "--quiet"]);
    raytracer(&png, &dir);
    let mut merge_png = vec!["merge", "merged.png"];
    merge_png.extend(files.iter().map(String::as_str));
    raytracer(&merge_png, &dir);
    let read = |n: &str| image::open(dir.join(n)).unwrap().to_rgb8();
    assert_eq!(read("whole.png"), read("merged.png"));
}

/// Two sample ranges of a 16-sample render, merged, are the 16-sample render within f32
/// rounding; the depth and object index come from the range with the first sample.
#[test]
fn sample_ranges_merge_into_the_whole_render() {
    let dir = out_dir("parts-samples");
    scene(&dir, "");
    render(&dir, "16", "whole.exr", &[]);
    render(&dir, "16", "a.exr", &["--samples", "0..5"]);
    render(&dir, "16", "b.exr", &["--samples", "5..16"]);
    raytracer(&["merge", "merged.exr", "b.exr", "a.exr"], &dir);
    let (whole, merged) = (part(&dir, "whole.exr"), part(&dir, "merged.exr"));
    assert_eq!(merged.stamp.samples, whole.stamp.samples);
    for ((name, a), (_, b)) in whole.channels.iter().zip(&merged.channels) {
        for (x, y) in a.iter().zip(b) {
            assert!((x - y).abs() <= 1e-6 * x.abs().max(1.0), "{name}: {x} vs {y}");
        }
    }
}

/// Parts of different renders, overlapping parts, a gap, a corrupt file: exit 2, a message
/// naming the files, no output.
#[test]
fn parts_that_do_not_belong_together_are_refused() {
    let dir = out_dir("parts-refused");
    scene(&dir, "");
    render(&dir, "4", "left.exr", &["--region", "0,0,32,36"]);
    render(&dir, "4", "right.exr", &["--region", "32,0,64,36"]);
    render(&dir, "4", "right-seed.exr", &["--region", "32,0,64,36", "--seed", "9"]);
    render(&dir, "4", "wide.exr", &["--region", "20,0,64,36"]);
    render(&dir, "8", "right-8.exr", &["--region", "32,0,64,36"]);
    let mut bytes = std::fs::read(dir.join("right.exr")).unwrap();
    bytes.truncate(bytes.len() / 2);
    std::fs::write(dir.join("torn.exr"), bytes).unwrap();
    let _ = std::fs::remove_file(dir.join("out.exr"));
    for (parts, expected) in [
        (&["left.exr", "right-seed.exr"][..], "fingerprint"),
        (&["left.exr", "wide.exr"], "overlap"),
        (&["left.exr"], "uncovered"),
        (&["left.exr", "right-8.exr"], "sample sequence"),
        (&["left.exr", "torn.exr"], "torn.exr"),
        (&["left.exr", "left.exr", "right.exr"], "samples 0..4 and 0..4"),
    ] {
        let mut args = vec!["merge", "out.exr"];
        args.extend(parts);
        let (code, _, err) = run_raytracer(&args, &dir);
        assert_eq!(code, 2, "{parts:?}: {err}");
        assert!(err.contains(expected), "{parts:?}: {err}");
        assert!(!dir.join("out.exr").exists(), "{parts:?} wrote an output");
    }
    let (code, _, err) = run_raytracer(&["merge", "out.exr", "left.exr", "right.exr"], &dir);
    assert_eq!(code, 0, "{err}");
}
