//! The command line as another program drives it (the Blender engine, a farm): the EXR laid
//! out as a Blender view layer, previews while the render refines, progress lines, and the
//! scene file's own integrator and threads.

mod common;

use common::*;
use std::path::{Path, PathBuf};

/// (exit code, stderr): what a driving program reads.
fn raytracer(args: &[&str], dir: &Path) -> (i32, String) {
    let (code, _, err) = run_raytracer(args, dir);
    (code, err)
}

/// Channel name -> values of every channel of an EXR's first layer.
fn channels(path: &Path) -> Vec<(String, Vec<f32>)> {
    let image = exr::prelude::read_all_flat_layers_from_file(path).unwrap();
    let layer = &image.layer_data[0];
    layer
        .channel_data
        .list
        .iter()
        .map(|c| (c.name.to_string(), c.sample_data.values_as_f32().collect()))
        .collect()
}

/// def_scene at 64x36 with `extra` settings lines added to its SCENE_SETTINGS.
fn scene_with(dir: &Path, extra: &str) -> PathBuf {
    let text = std::fs::read_to_string(seed_scene("def_scene")).unwrap();
    let text = text.replacen("SCENE_SETTINGS\n", &format!("SCENE_SETTINGS\n{extra}"), 1);
    let path = dir.join(format!("scene-{}.txt", extra.len()));
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn layer_names_the_channels_as_blender_does() {
    let dir = out_dir("driven-layer");
    let (code, err) = raytracer(
        &[
            "render",
            "--resolution",
            "32x18",
            "--layer",
            "Sunny Side",
            "-o",
            "l.exr",
        ],
        &dir,
    );
    assert_eq!(code, 0, "{err}");
    let names: Vec<String> = channels(&dir.join("l.exr")).into_iter().map(|c| c.0).collect();
    for c in ["R", "G", "B", "A"] {
        assert!(names.contains(&format!("Sunny Side.Combined.{c}")), "{names:?}");
    }
    let (code, err) = raytracer(&["render", "--layer", "L", "-o", "l.png"], &dir);
    assert_eq!(code, 2);
    assert!(err.contains("--preview and --layer write EXR"), "{err}");
}

#[test]
fn previews_refine_and_progress_is_reported_in_lines() {
    let dir = out_dir("driven-preview");
    let base = ["render", "--integrator", "path", "--spp", "16", "--resolution", "48x27"];
    let _ = std::fs::remove_file(dir.join("p.exr"));
    let mut args = base.to_vec();
    args.extend([
        "--preview",
        "p.exr",
        "--preview-interval",
        "0",
        "--progress-lines",
        "-o",
        "a.exr",
    ]);
    let (code, err) = raytracer(&args, &dir);
    assert_eq!(code, 0, "{err}");
    let previews: Vec<&str> = err.lines().filter(|l| l.starts_with("preview ")).collect();
    assert_eq!(previews, ["preview 1", "preview 2", "preview 4", "preview 8"]);
    let progress: Vec<(u64, u64)> = err
        .lines()
        .filter_map(|l| l.strip_prefix("progress "))
        .map(|l| {
            let (a, b) = l.split_once(' ').unwrap();
            (a.parse().unwrap(), b.parse().unwrap())
        })
        .collect();
    let total = 48 * 27 * 16;
    assert_eq!(progress.first(), Some(&(0, total)));
    assert_eq!(progress.last(), Some(&(total, total)));
    assert!(progress.windows(2).all(|w| w[0].0 <= w[1].0), "{progress:?}");
    // The preview holds the image after 8 samples; the output after 16 is the render without
    // previews up to the order of the sums.
    let preview = &channels(&dir.join("p.exr"))[0].1;
    let mut args = base.to_vec();
    args.extend(["-o", "b.exr"]);
    assert_eq!(raytracer(&args, &dir).0, 0);
    let (a, b) = (channels(&dir.join("a.exr")), channels(&dir.join("b.exr")));
    for ((name, a), (_, b)) in a.iter().zip(&b) {
        let worst = a
            .iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs() / y.abs().max(1.0))
            .fold(0.0, f32::max);
        assert!(worst < 1e-5, "{name}: {worst}");
    }
    assert!(preview.iter().zip(&a[0].1).any(|(p, f)| (p - f).abs() > 1e-3));
    let (code, err) = raytracer(&["render", "--preview", "p.png"], &dir);
    assert_eq!(code, 2);
    assert!(err.contains("give NAME.exr (found p.png)"), "{err}");
}

#[test]
fn the_scene_names_its_integrator_samples_and_threads() {
    let dir = out_dir("driven-integrator");
    let normals = scene_with(&dir, "integrator normals\nthreads 1\n");
    let run = |scene: &Path, extra: &[&str], out: &str| {
        let mut args = vec!["render", scene.to_str().unwrap(), "--resolution", "32x18", "-o", out];
        args.extend(extra);
        let (code, err) = raytracer(&args, &dir);
        assert_eq!(code, 0, "{err}");
        std::fs::read(dir.join(out)).unwrap()
    };
    let plain = seed_scene("def_scene");
    assert_eq!(
        run(&normals, &[], "n.png"),
        run(&plain, &["--integrator", "normals"], "m.png")
    );
    assert_eq!(
        run(&normals, &["--integrator", "whitted"], "w.png"),
        run(&plain, &[], "x.png")
    );
    // A file that names its integrator gives it its samples (Whitted antialiasing here).
    let whitted = scene_with(&dir, "integrator whitted\nsamples 4\n");
    assert_eq!(run(&whitted, &[], "w4.png"), run(&plain, &["--spp", "4"], "p4.png"));
    let (code, err) = raytracer(
        &["info", scene_with(&dir, "integrator magic\n").to_str().unwrap()],
        &dir,
    );
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("integrator"), "{err}");
}

#[test]
fn sample_subsets_combine_into_the_whole_render() {
    let dir = out_dir("driven-samples");
    for integrator in ["path", "whitted"] {
        let run = |extra: &[&str], out: &str| {
            let mut args = vec![
                "render",
                "--integrator",
                integrator,
                "--spp",
                "8",
                "--resolution",
                "40x24",
                "-o",
                out,
            ];
            args.extend(extra);
            let (code, err) = raytracer(&args, &dir);
            assert_eq!(code, 0, "{err}");
            (
                channels(&dir.join(out)),
                raytracer::film::image_io::SampleCount::read(&dir.join(out)).unwrap(),
            )
        };
        let (whole, count) = run(&[], "whole.exr");
        let (a, count_a) = run(&["--samples", "0..3"], "a.exr");
        let (b, count_b) = run(&["--samples", "3..8", "--preview", "p.exr"], "b.exr");
        let sample_count = |taken, first| Some(raytracer::film::image_io::SampleCount { taken, first, spp: 8 });
        assert_eq!(
            (count, count_a, count_b),
            (sample_count(8, 0), sample_count(3, 0), sample_count(5, 3))
        );
        for ((name, w), ((_, a), (_, b))) in whole.iter().zip(a.iter().zip(&b)) {
            for ((w, a), b) in w.iter().zip(a).zip(b) {
                let merged = (3.0 * *a as f64 + 5.0 * *b as f64) / 8.0;
                let err = (merged - *w as f64).abs() / (w.abs() as f64).max(1e-3);
                assert!(err < 1e-6, "{integrator} {name}: {merged} vs {w}");
            }
        }
    }
    let (code, err) = raytracer(&["render", "--spp", "4", "--samples", "2..6", "-o", "x.exr"], &dir);
    assert_eq!(code, 2);
    assert!(err.contains("not a range of samples of a 4-sample render"), "{err}");
    let (code, err) = raytracer(&["render", "--samples", "3..3"], &dir);
    assert_eq!(code, 2);
    assert!(err.contains("expected samples A..B"), "{err}");
}
