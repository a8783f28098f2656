//! Helpers shared by the integration tests.
#![allow(dead_code)]

use raytracer::accel::AccelKind;
use raytracer::film::Film;
use raytracer::job::{RenderJob, RenderOptions};
use raytracer::scene::{self, BuildOptions, Scene};
use std::path::{Path, PathBuf};

/// `../shared` beside the checkout: the course scenes, their seed exports and references.
pub fn shared() -> PathBuf {
    let p = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../shared"));
    assert!(
        p.is_dir(),
        "{} is missing: the tests need ../shared beside the checkout",
        p.display()
    );
    p
}

pub fn seed_scene(name: &str) -> PathBuf {
    shared().join("scenes/seed-ascii").join(format!("{name}.txt"))
}

/// A course scene's seed export with `extra` lines added to its SCENE_SETTINGS, written into
/// `dir` as scene.txt (for scenes without textures beside them, such as def_scene).
pub fn seed_scene_with(name: &str, extra: &str, dir: &Path) -> PathBuf {
    let text = std::fs::read_to_string(seed_scene(name)).unwrap();
    let text = text.replacen("SCENE_SETTINGS\n", &format!("SCENE_SETTINGS\n{extra}"), 1);
    let path = dir.join("scene.txt");
    std::fs::write(&path, text).unwrap();
    path
}

pub fn load_scene(name: &str, accel: AccelKind) -> Scene {
    let parsed = scene::load(&seed_scene(name)).unwrap_or_else(|e| panic!("{e}"));
    Scene::build(&parsed.desc, BuildOptions { accel }).unwrap_or_else(|e| panic!("{e}"))
}

/// A directory for a test's output files under `target/`, kept for inspection.
pub fn out_dir(test: &str) -> PathBuf {
    let d = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/target/test-output")).join(test);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Builds a scene written inline in a test.
pub fn scene_from_text(text: &str) -> Scene {
    let parsed = scene::parse_str(text, std::path::Path::new("test.txt")).unwrap_or_else(|e| panic!("{e}"));
    Scene::build(&parsed.desc, BuildOptions::default()).unwrap_or_else(|e| panic!("{e}"))
}

/// The render job of a course scene (the seed's export) with these options.
pub fn seed_job(name: &str, options: RenderOptions) -> RenderJob {
    let parsed = scene::load(&seed_scene(name)).unwrap_or_else(|e| panic!("{e}"));
    RenderJob::new(&parsed.desc, options).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// The render job of a scene written inline in a test.
pub fn text_job(text: &str, options: RenderOptions) -> RenderJob {
    let parsed = scene::parse_str(text, std::path::Path::new("test.txt")).unwrap_or_else(|e| panic!("{e}"));
    RenderJob::new(&parsed.desc, options).unwrap_or_else(|e| panic!("{e}"))
}

/// The job's linear film.
pub fn film(job: &RenderJob) -> Film {
    job.run(&|_| {}).unwrap_or_else(|e| panic!("{e}")).film
}

/// The path tracer's linear film of an inline scene at `res`×`res`.
pub fn render_path(text: &str, res: u32, spp: u32, seed: u64) -> Film {
    film(&text_job(
        text,
        RenderOptions {
            resolution: Some((res, res)),
            spp: Some(spp),
            seed: Some(seed),
            ..Default::default()
        },
    ))
}

/// Runs the `raytracer` binary in `dir` as a user would: (exit code, stdout, stderr).
pub fn run_raytracer(args: &[&str], dir: &Path) -> (i32, String, String) {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_raytracer"))
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}
