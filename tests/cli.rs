//! The command line as a user runs it: exit codes, messages, and no output file on failure.

mod common;

use common::*;
use std::path::Path;
use std::process::Command;

fn raytracer(args: &[&str], dir: &Path) -> (i32, String, String) {
    run_raytracer(args, dir)
}

#[test]
fn no_arguments_renders_the_default_scene() {
    let dir = out_dir("cli-default");
    let _ = std::fs::remove_file(dir.join("render.png"));
    let (code, _, err) = raytracer(&[], &dir);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("wrote render.png"), "{err}");
    let img = image::open(dir.join("render.png")).unwrap();
    assert_eq!((img.width(), img.height()), (960, 540));
}

#[test]
fn bad_scene_exits_2_with_location_and_writes_nothing() {
    let dir = out_dir("cli-bad");
    let scene = dir.join("bad.txt");
    std::fs::write(&scene, "CAMERAS 1\nname Cam\nlocation 1 2\n").unwrap();
    let _ = std::fs::remove_file(dir.join("out.png"));
    let (code, _, err) = raytracer(&["render", "bad.txt", "-o", "out.png"], &dir);
    assert_eq!(code, 2);
    assert!(err.starts_with("bad.txt:3:"), "{err}");
    assert!(err.contains("error: expected 3 numbers"), "{err}");
    assert!(!dir.join("out.png").exists());
}

#[test]
fn missing_texture_names_the_path_and_the_places_tried() {
    let dir = out_dir("cli-texture");
    let scene = dir.join("tex.txt");
    std::fs::write(
        &scene,
        "CAMERAS 1\nname Cam\nlocation 0 -5 0\ngaze 0 1 0\nup 0 0 1\nSPHERES 1\nname Ball\nmaterial_texture C:\\textures\\gone.png\n",
    )
    .unwrap();
    let (code, _, err) = raytracer(&["render", "tex.txt", "-o", "out.png"], &dir);
    assert_eq!(code, 2);
    assert!(
        err.starts_with("tex.txt:7:1: error: object `Ball`: texture `C:\\textures\\gone.png` not found (looked in: "),
        "{err}"
    );
    assert!(err.contains("gone.png)"), "{err}");
}

#[test]
fn bad_arguments_exit_2() {
    let dir = out_dir("cli-args");
    for args in [
        &["render", "x.txt", "--resolution", "10"][..],
        &["render", "x.txt", "--spp", "0"],
        &["render", "x.txt", "--integrator", "magic"],
        &["render", "x.txt", "-o", "out.gif"],
        &["render", "x.txt", "--min-weight", "2"],
        &["render", "x.txt", "--min-weight", "-0.1"],
        &["render", "x.txt", "--dither=-1"],
        &["render", "x.txt", "--dither", "inf"],
    ] {
        let (code, _, err) = raytracer(args, &dir);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(!err.is_empty());
    }
    let (code, _, err) = raytracer(&["render", "does-not-exist.txt"], &dir);
    assert_eq!(code, 2);
    assert!(err.contains("does-not-exist.txt"), "{err}");
}

/// An output that cannot be written is a bad argument, found before the render: a long
/// render is not thrown away at the end for a mistyped directory.
#[test]
fn unwritable_output_is_refused_before_rendering() {
    let dir = out_dir("cli-unwritable");
    let seed = seed_scene("def_scene");
    let seed = seed.to_str().unwrap();
    std::fs::create_dir_all(dir.join("taken.png")).unwrap();
    std::fs::write(dir.join("file"), "").unwrap();
    for (output, stats, message) in [
        (
            "no/such/dir/out.png",
            None,
            "no/such/dir/out.png: cannot be written: the directory `no/such/dir` does not exist",
        ),
        ("taken.png", None, "taken.png: cannot be written: it is a directory"),
        (
            "file/out.png",
            None,
            "file/out.png: cannot be written: the directory `file` is not a directory",
        ),
        (
            "out.png",
            Some("gone/stats.json"),
            "gone/stats.json: cannot be written: the directory `gone` does not exist",
        ),
    ] {
        let _ = std::fs::remove_file(dir.join("out.png"));
        let mut args = vec!["render", seed, "-o", output, "--resolution", "16x9"];
        args.extend(stats.iter().flat_map(|s| ["--stats-json", s]));
        let (code, _, err) = raytracer(&args, &dir);
        assert_eq!(code, 2, "{output}: {err}");
        assert_eq!(err.trim_end(), message);
        assert!(!dir.join("out.png").exists(), "{output}: rendered anyway");
    }
    // The check leaves no temporary file behind (`.NAME.PID.tmp`).
    let names = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name());
    let left: Vec<_> = names.filter(|n| n.to_string_lossy().ends_with(".tmp")).collect();
    assert!(left.is_empty(), "{left:?}");
}

/// A message names the file once and says what is wrong once (no repeated cause).
#[test]
fn image_errors_are_said_once() {
    let dir = out_dir("cli-said-once");
    let (code, _, err) = raytracer(&["compare", "a.png", "b.png"], &dir);
    assert_eq!(code, 2, "{err}");
    assert_eq!(err.matches("No such file").count(), 1, "{err}");
    assert!(err.contains("a.png"), "{err}");
}

#[test]
fn info_json_counts_and_stats_json() {
    let dir = out_dir("cli-info");
    let seed = seed_scene("Test2");
    let (code, out, _) = raytracer(&["info", seed.to_str().unwrap(), "--json"], &dir);
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["cubes"], 140);
    assert_eq!(v["planes"], 1);
    assert_eq!(v["lights"], 2);
    assert!(v["warnings"].as_array().unwrap().is_empty());
    let (code, _, err) = raytracer(
        &[
            "render",
            seed.to_str().unwrap(),
            "-o",
            "t2.ppm",
            "--resolution",
            "96x54",
            "--integrator",
            "normals",
            "--stats-json",
            "s.json",
            "--quiet",
        ],
        &dir,
    );
    assert_eq!(code, 0, "{err}");
    assert!(err.is_empty(), "--quiet prints nothing: {err}");
    let s: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join("s.json")).unwrap()).unwrap();
    for key in [
        "rays",
        "hits",
        "intersection_tests",
        "node_visits",
        "tests_per_ray",
        "build_ms",
        "render_ms",
        "geometry_bytes",
        "accel_bytes",
        "placed_triangles",
    ] {
        assert!(s.get(key).is_some(), "{key}");
    }
    assert_eq!(s["rays"], 96 * 54);
    // Test2 is analytic cubes and a plane: no triangles, no bytes per triangle.
    assert_eq!(
        (s["triangles"].clone(), s["bytes_per_triangle"].clone()),
        (0.into(), serde_json::Value::Null)
    );
    assert!(s["accel_bytes"].as_u64().unwrap() > 0);
    assert_eq!(&std::fs::read(dir.join("t2.ppm")).unwrap()[..2], b"P6");
}

/// `raytracer probe … | head -1` is normal use: a reader that stops early is not an error.
#[test]
fn probe_stops_quietly_when_the_reader_closes_the_pipe() {
    use std::io::Read;
    use std::process::Stdio;
    let dir = out_dir("probe_pipe");
    let rays = dir.join("rays.txt");
    std::fs::write(&rays, "0 -10 1 0 1 0\n".repeat(200_000)).unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_raytracer"))
        .args([
            "probe",
            seed_scene("Test1").to_str().unwrap(),
            "--rays",
            rays.to_str().unwrap(),
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut first = [0u8; 64];
    child.stdout.take().unwrap().read_exact(&mut first).unwrap();
    // Dropping the read end closes the pipe while probe still has lines to write.
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    assert!(stderr.is_empty(), "{stderr}");
}
