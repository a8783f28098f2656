//! An interrupted render keeps its work: stopped (SIGINT, SIGTERM, or the library's stop
//! flag) it returns what it has, each pixel's sample count, and where it stopped; resumed
//! from the file it wrote, it takes the samples the uninterrupted render would have taken,
//! so the result equals that render (within 1e-6; bit for bit where a tile had nothing).

mod common;

use common::*;
use raytracer::film::part::read_part;
use raytracer::film::unfinished::{read_unfinished, write_unfinished};
use raytracer::film::Film;
use raytracer::integrator::IntegratorKind;
use raytracer::job::{RenderJob, RenderOptions};
use raytracer::scene;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};

/// def_scene with `extra` lines added to its SCENE_SETTINGS, written into `dir`.
fn scene_file(dir: &Path, extra: &str) -> PathBuf {
    seed_scene_with("def_scene", extra, dir)
}

const ADAPTIVE: &str = "adaptive_sampling 1\nadaptive_threshold 0.003\nadaptive_min_samples 4\n";

fn job(scene: &Path, spp: u32, passes: bool) -> RenderJob {
    let parsed = scene::load(scene).unwrap();
    let options = RenderOptions {
        integrator: IntegratorKind::Path,
        resolution: Some((96, 54)),
        spp: Some(spp),
        passes,
        denoise: Some(false),
        ..RenderOptions::default()
    };
    RenderJob::new(&parsed.desc, options).unwrap()
}

/// Largest difference relative to the largest value, over colour, alpha and passes.
fn assert_close(a: &Film, b: &Film, what: &str) {
    let rel = |x: f32, y: f32, scale: f32| (x - y).abs() / scale.max(1.0);
    let scale = a.pixels.iter().map(|p| p.max_element()).fold(0.0f32, f32::max);
    let worst = a
        .pixels
        .iter()
        .zip(&b.pixels)
        .map(|(p, q)| (0..3).map(|c| rel(p[c], q[c], scale)).fold(0.0, f32::max))
        .fold(0.0, f32::max);
    assert!(worst <= 1e-6, "{what}: colour differs by {worst} (relative)");
    assert_eq!(a.samples, b.samples, "{what}: sample counts");
    match (&a.passes, &b.passes) {
        (Some(p), Some(q)) => {
            for (x, y) in p.iter().zip(q) {
                assert!((x.albedo - y.albedo).abs().max_element() <= 1e-6, "{what}: albedo");
                assert!((x.normal - y.normal).abs().max_element() <= 1e-5, "{what}: normal");
                assert_eq!((x.depth, x.object), (y.depth, y.object), "{what}: first-sample passes");
            }
        }
        (None, None) => {}
        _ => panic!("{what}: one film has passes, the other not"),
    }
}

/// Stops the render once `after` pixel samples are done, writes the file it leaves,
/// resumes from that file, and compares with the uninterrupted render.
fn interrupted_then_resumed(name: &str, extra: &str, spp: u32, after: u64) {
    let dir = out_dir(&format!("interrupt-{name}"));
    let scene = scene_file(&dir, extra);
    let job = job(&scene, spp, true);
    let whole = job.run(&|_| {}).unwrap();
    let stop = AtomicBool::new(false);
    let progress = |done: u64| {
        if done >= after {
            stop.store(true, Ordering::Relaxed);
        }
    };
    let stopped = job.resume(&progress, None, Some(&stop), None).unwrap();
    assert!(stopped.report.interrupted, "{name}: the render was not stopped");
    let counts = stopped
        .film
        .samples
        .clone()
        .expect("an interrupted film counts its samples");
    assert!(
        counts.iter().any(|&c| c < spp),
        "{name}: every pixel has all its samples"
    );
    // Through the file, as `render --resume` reads it.
    let file = dir.join("stopped.exr");
    let stamp = job.stamp(b"scene", stopped.report.samples);
    write_unfinished(&file, &stopped.film, stopped.stopped.as_ref().unwrap(), &stamp).unwrap();
    let (read_stamp, resume) = read_unfinished(&file).unwrap();
    assert_eq!(read_stamp.interrupted, Some(stopped.stopped.as_ref().unwrap().pass));
    assert_eq!(resume.stopped, stopped.stopped.clone().unwrap());
    let resumed = job
        .resume(&|_| {}, None, Some(&AtomicBool::new(false)), Some(resume))
        .unwrap();
    assert!(!resumed.report.interrupted);
    assert_close(&whole.film, &resumed.film, name);
}

#[test]
fn a_render_stopped_in_its_only_pass_resumes_to_the_same_image() {
    interrupted_then_resumed("progressive", "", 16, 96 * 54 * 16 / 3);
}

#[test]
fn an_adaptive_render_stopped_between_checks_resumes_to_the_same_image() {
    // Past the first check (at 4 samples), in a later pass: some pixels have stopped,
    // some were woken by their neighbours.
    interrupted_then_resumed("adaptive", ADAPTIVE, 128, 96 * 54 * 40);
}

#[test]
fn a_render_interrupted_twice_resumes_to_the_same_image() {
    let dir = out_dir("interrupt-twice");
    let scene = scene_file(&dir, ADAPTIVE);
    let job = job(&scene, 128, false);
    let whole = job.run(&|_| {}).unwrap();
    let mut from = None;
    for after in [96 * 54 * 10, 96 * 54 * 30] {
        let stop = AtomicBool::new(false);
        let progress = |done: u64| {
            if done >= after {
                stop.store(true, Ordering::Relaxed);
            }
        };
        let stopped = job.resume(&progress, None, Some(&stop), from.take()).unwrap();
        assert!(stopped.report.interrupted);
        from = Some(raytracer::render::Resume {
            film: stopped.film,
            stopped: stopped.stopped.unwrap(),
        });
    }
    let resumed = job.resume(&|_| {}, None, None, from).unwrap();
    assert_close(&whole.film, &resumed.film, "twice");
}

/// Runs `raytracer ARGS`, sends SIGINT once it reports progress, and returns the exit code
/// and stderr.
fn interrupt(args: &[&str], dir: &Path) -> (i32, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_raytracer"))
        .args(args)
        .arg("--progress-lines")
        .current_dir(dir)
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut err = BufReader::new(child.stderr.take().unwrap());
    let mut text = String::new();
    let mut line = String::new();
    while err.read_line(&mut line).unwrap() > 0 {
        text.push_str(&line);
        let done = line
            .strip_prefix("progress ")
            .and_then(|l| l.split(' ').next()?.parse::<u64>().ok());
        line.clear();
        if done.is_some_and(|d| d > 0) {
            let pid = child.id().to_string();
            assert!(Command::new("kill").args(["-INT", &pid]).status().unwrap().success());
            break;
        }
    }
    std::io::Read::read_to_string(&mut err, &mut text).unwrap();
    (child.wait().unwrap().code().unwrap_or(-1), text)
}

#[test]
fn sigint_writes_what_the_render_has_and_resume_finishes_it() {
    let dir = out_dir("interrupt-cli");
    scene_file(&dir, "");
    let args = [
        "render",
        "scene.txt",
        "--integrator",
        "path",
        "--spp",
        "512",
        "--resolution",
        "320x180",
        "--threads",
        "1",
        "--no-denoise",
    ];
    let _ = std::fs::remove_file(dir.join("out.png"));
    let _ = std::fs::remove_file(dir.join("out.resume.exr"));
    let (code, err) = interrupt(&[&args[..], &["-o", "out.png"]].concat(), &dir);
    assert_eq!(code, 130, "{err}");
    assert!(err.contains("--resume out.resume.exr"), "{err}");
    assert!(dir.join("out.png").is_file(), "the picture of what it had");
    let part = read_part(&dir.join("out.resume.exr")).unwrap();
    assert!(part.stamp.interrupted.is_some());

    // Resumed: the same picture as the uninterrupted render's.
    let (code, _, err) = run_raytracer(
        &[&args[..], &["-o", "out.png", "--resume", "out.resume.exr", "-q"]].concat(),
        &dir,
    );
    assert_eq!(code, 0, "{err}");
    let (code, _, err) = run_raytracer(&[&args[..], &["-o", "whole.png", "-q"]].concat(), &dir);
    assert_eq!(code, 0, "{err}");
    // The means it kept were rounded to f32 once: a pixel may land one 8-bit step apart.
    let a = image::open(dir.join("out.png")).unwrap().to_rgb8();
    let b = image::open(dir.join("whole.png")).unwrap().to_rgb8();
    let steps = |p: &image::Rgb<u8>, q: &image::Rgb<u8>| (0..3).map(|c| p[c].abs_diff(q[c])).max().unwrap_or(0);
    let worst = a.pixels().zip(b.pixels()).map(|(p, q)| steps(p, q)).max().unwrap_or(0);
    let differ = a.pixels().zip(b.pixels()).filter(|(p, q)| p != q).count();
    assert!(
        worst <= 1 && differ * 1000 < a.len() / 3,
        "resumed and uninterrupted pictures differ: {differ} pixels, by up to {worst}"
    );

    // Another scene's (or settings') render is not resumed; nor is it merged.
    let mut other = args.to_vec();
    other[5] = "256";
    let (code, _, err) = run_raytracer(
        &[&other[..], &["-o", "x.png", "--resume", "out.resume.exr"]].concat(),
        &dir,
    );
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("resume with the scene and arguments"), "{err}");
    let (code, _, err) = run_raytracer(&["merge", "m.exr", "out.resume.exr"], &dir);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("interrupted render"), "{err}");
    assert!(!dir.join("m.exr").exists());
}
