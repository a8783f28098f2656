//! Errors and warnings as a user sees them: the seed scenes with one realistic mistake
//! each, written to a file and loaded through the public API, and the exact
//! `path:line:col: error: …` text asserted.

use raytracer::scene::desc::Span;
use raytracer::scene::{error_at, load, Parsed, SceneError};
use std::path::{Path, PathBuf};

const SEED: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/scenes/seed-ascii");

fn seed(name: &str) -> String {
    let path = Path::new(SEED).join(name);
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// A scratch directory removed on drop.
struct Scratch(PathBuf);

impl Scratch {
    fn new(test: &str) -> Self {
        let dir = std::env::temp_dir().join(format!("raytracer-parse-errors-{}-{test}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("scratch dir");
        Scratch(dir)
    }

    /// Writes `text` as `name` and loads it.
    fn load(&self, name: &str, text: &str) -> (PathBuf, Result<Parsed, SceneError>) {
        let path = self.0.join(name);
        std::fs::write(&path, text).expect("write scene");
        let parsed = load(&path);
        (path, parsed)
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// `text` with the first line equal to `from` replaced by `to` (removed when `to` is None).
fn edit(text: &str, from: &str, to: Option<&str>) -> String {
    let mut done = false;
    let mut out = Vec::new();
    for line in text.lines() {
        if !done && line == from {
            done = true;
            out.extend(to);
        } else {
            out.push(line);
        }
    }
    assert!(done, "no line `{from}`");
    out.join("\n") + "\n"
}

/// Loads an edited seed file and returns the first error's text with the path shortened
/// to `FILE`.
fn first_error(scratch: &Scratch, seed_name: &str, from: &str, to: Option<&str>) -> String {
    let (path, parsed) = scratch.load(seed_name, &edit(&seed(seed_name), from, to));
    match parsed {
        Ok(_) => panic!("{seed_name}: `{from}` → {to:?} loaded"),
        Err(e) => e.to_string().replace(&path.display().to_string(), "FILE"),
    }
}

#[test]
fn seed_files_with_one_mistake_each() {
    let s = Scratch::new("mistakes");
    let cases: &[(&str, &str, Option<&str>, &str)] = &[
        ("def_scene.txt", "CAMERAS 1", Some("CAMERAS 2"), "FILE:14:1: error: CAMERAS declares 2 entries but 1 follows"),
        (
            "def_scene.txt",
            "gaze -0.6515582203865051 0.6141704320907593 -0.445271372795105",
            None,
            "FILE:15:1: error: missing required key `gaze` for camera `Camera`",
        ),
        ("def_scene.txt", "focal 50.0", Some("focal 50.0 mm"), "FILE:19:12: error: expected 1 number after `focal`, found 2"),
        ("def_scene.txt", "resolution 1920 1080", Some("resolution 1920 1080.5"), "FILE:21:17: error: expected a non-negative integer, found `1080.5`"),
        ("def_scene.txt", "light_type POINT", Some("light_type Point"), "FILE:34:12: error: expected one of POINT, SUN, SPOT, AREA after `light_type`, found `Point`"),
        ("def_scene.txt", "points 4", Some("points 3"), "FILE:67:8: error: expected `points 4`, found `points 3`"),
        ("def_scene.txt", "TORUSES 0", Some("TORI 0"), "FILE:81:1: error: unknown section `TORI`; the sections are SCENE_SETTINGS, CAMERAS, LIGHTS, SPHERES, CUBES, PLANES, TORUSES, CYLINDERS, CONES, MESHES"),
        ("def_scene.txt", "CONES 0", Some("SPHERES 0"), "FILE:83:1: error: duplicate section `SPHERES` (first at line 37)"),
        ("Test1.txt", "name Sphere_01", Some("name"), "FILE:58:1: error: expected text after `name`, found end of line"),
        ("Test2.txt", "material_texture tex2.jpg", Some("material_texture"), "FILE:59:1: error: expected text after `material_texture`, found end of line"),
        ("Test3.txt", "material_bump_strength 0.5416666865348816", Some("material_bump_strength nan"), "FILE:73:24: error: expected a finite number, found `nan`"),
        ("Test3.txt", "location 0.0 0.0 0.0", Some("location 0.0 0.0 1e39"), "FILE:60:18: error: number `1e39` is out of range (the largest is about 3.4e38)"),
        ("Test3.txt", "SCENE_SETTINGS", Some("FORMAT raytracer 2"), "FILE:1:18: error: unsupported format version 2: this program reads `FORMAT raytracer 1`"),
    ];
    for &(file, from, to, want) in cases {
        assert_eq!(first_error(&s, file, from, to), want, "{file}: `{from}` → {to:?}");
    }
}

#[test]
fn several_mistakes_are_all_reported() {
    let s = Scratch::new("several");
    let text = edit(&seed("def_scene.txt"), "focal 50.0", Some("focal fifty"));
    let text = edit(&text, "cast_shadows 1", Some("cast_shadows yes"));
    let (path, parsed) = s.load("two.txt", &text);
    let e = parsed.expect_err("two errors");
    let p = path.display();
    let all: Vec<String> = e.all().map(|e| e.to_string()).collect();
    assert_eq!(
        all,
        [
            format!("{p}:19:7: error: expected a number, found `fifty`"),
            format!("{p}:35:14: error: expected 0 or 1, found `yes`"),
        ]
    );
}

#[test]
fn warnings_do_not_stop_loading() {
    let s = Scratch::new("warnings");
    let text = edit(&seed("def_scene.txt"), "fps 24", Some("fps 24\nsheen 1"));
    let text = edit(&text, "visible 1", Some("visible 1\nvisible 0"));
    let (path, parsed) = s.load("warn.txt", &text);
    let parsed = parsed.unwrap_or_else(|e| panic!("{e}"));
    let p = path.display();
    let warnings: Vec<String> = parsed.warnings.iter().map(|w| w.to_string()).collect();
    assert_eq!(
        warnings,
        [
            format!("{p}:9:1: warning: unknown key `sheen` in SCENE_SETTINGS; it is ignored"),
            format!("{p}:44:1: warning: `visible` is given twice for sphere `Sphere` (first at line 43); the last value is used"),
        ]
    );
    assert!(!parsed.desc.objects[0].visible);
    assert_eq!(parsed.desc.source, path);
}

#[test]
fn missing_file_has_no_location() {
    let e = load(Path::new("no/such/scene.txt")).expect_err("missing");
    assert_eq!(e.span, None);
    assert!(
        e.to_string()
            .starts_with("no/such/scene.txt: error: cannot read the scene file: "),
        "{e}"
    );
}

#[test]
fn builder_errors_use_the_same_format() {
    let e = error_at(
        Path::new("scenes/a.txt"),
        Span { line: 7, col: 1 },
        "cannot read texture `wood.png`",
    );
    assert_eq!(e.to_string(), "scenes/a.txt:7:1: error: cannot read texture `wood.png`");
}

/// `instance_of` errors point at the value that is wrong: a name no entry with data has, the
/// name of another instance, or data given beside it.
#[test]
fn instance_of_mistakes() {
    let s = Scratch::new("instances");
    let scene = |extra: &str| {
        format!(
            "FORMAT raytracer 1\nSCENE_SETTINGS\nCAMERAS 1\nname Cam\nlocation 0 -5 0\ngaze 0 1 0\nup 0 0 1\n\
             focal 50\nsensor 36 24\nresolution 32 18\nclip_start 0.1\nclip_end 100\nMESHES 3\n\
             name Tri\nvertices 3\n0 0 0\n1 0 0\n0 1 0\nfaces 1\n0 1 2\n\
             name Copy\ninstance_of Tri\n{extra}"
        )
    };
    let cases = [
        ("name Other\ninstance_of Tree\n", "FILE:24:1: error: `instance_of` names `Tree`, but MESHES has no entry of that name with data"),
        ("name Other\ninstance_of Copy\n", "FILE:24:1: error: `instance_of` names `Copy`, which is itself an instance: name the entry that has the data"),
        ("name Other\ninstance_of Tri\nfaces 1\n0 1 2\n", "FILE:25:1: error: `faces` cannot be combined with `instance_of` (line 24): an instance shows the data of the entry it names"),
    ];
    for (extra, want) in cases {
        let (path, parsed) = s.load("inst.txt", &scene(extra));
        let got = parsed
            .err()
            .map(|e| e.to_string().replace(&path.display().to_string(), "FILE"));
        assert_eq!(got.as_deref(), Some(want), "{extra}");
    }
    // A valid one loads and shares the data, even when it comes before its source.
    let early = scene("").replace("MESHES 3\n", "MESHES 3\nname Early\ninstance_of Tri\n");
    let (_, parsed) = s.load("ok.txt", &early);
    let desc = parsed.expect("loads").desc;
    let of: Vec<Option<usize>> = desc
        .meshes
        .iter()
        .map(|m| match m.data {
            raytracer::scene::desc::MeshData::Instance { of, .. } => Some(of),
            _ => None,
        })
        .collect();
    assert_eq!(of, [Some(1), None, Some(1)]);
}
