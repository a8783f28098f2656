//! Our display encoding against Blender 5.0.1's own 8-bit output.
//!
//! Fixture: `tests/data/color/blender_views.json`, made by `scripts/color/blender_views.py`
//! (Cycles renders of a float texture through an emission shader, saved as 8-bit PNG with the
//! given view transform, exposure and gamma; dither 0). Run with `--nocapture` to see the
//! per-group statistics. When bpy is installed in `.venv`, our formula-generated AgX table is
//! also compared entry by entry with Blender's baked LUT (read in place, never copied).

use glam::Vec3;
use raytracer::color::{agx, Display, ViewTransform};
use serde_json::Value;
use std::path::PathBuf;
use std::time::Instant;

const FIXTURE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/color/blender_views.json");

fn load() -> Value {
    let text = std::fs::read_to_string(FIXTURE).expect("fixture present");
    serde_json::from_str(&text).expect("valid JSON")
}

fn inputs(doc: &Value) -> Vec<Vec3> {
    doc["inputs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|rgb| {
            let c: Vec<f32> = rgb
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_f64().unwrap() as f32)
                .collect();
            Vec3::new(c[0], c[1], c[2])
        })
        .collect()
}

struct Stats {
    max: i32,
    sum: i64,
    n: i64,
}

impl Stats {
    fn mean(&self) -> f64 {
        self.sum as f64 / self.n.max(1) as f64
    }
}

#[test]
fn views_match_blender_within_two_levels() {
    let doc = load();
    let xs = inputs(&doc);
    let groups: Vec<(String, usize, usize)> = doc["groups"]
        .as_object()
        .unwrap()
        .iter()
        .map(|(k, v)| {
            let r = v.as_array().unwrap();
            (
                k.clone(),
                r[0].as_u64().unwrap() as usize,
                r[1].as_u64().unwrap() as usize,
            )
        })
        .collect();
    let mut worst = 0;
    for out in doc["outputs"].as_array().unwrap() {
        let view: ViewTransform = out["view"].as_str().unwrap().parse().unwrap();
        let display = Display {
            view: view.clone(),
            exposure_ev: out["exposure"].as_f64().unwrap() as f32,
            gamma: out["gamma"].as_f64().unwrap() as f32,
            // Blender's output here was made with dither 0.
            dither: 0.0,
        };
        let want: Vec<i32> = out["rgb8"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_i64().unwrap() as i32)
            .collect();
        assert_eq!(want.len(), xs.len() * 3);
        let bulk = display.encode_buffer(&xs);
        let mut line = format!(
            "{:8} exp {:+.1} gamma {:.1}:",
            view.to_string(),
            display.exposure_ev,
            display.gamma
        );
        for (name, a, b) in &groups {
            let mut s = Stats { max: 0, sum: 0, n: 0 };
            for i in *a..*b {
                let direct = display.encode(xs[i]);
                for c in 0..3 {
                    let w = want[3 * i + c];
                    for got in [direct[c] as i32, bulk[3 * i + c] as i32] {
                        let d = (got - w).abs();
                        assert!(d <= 2, "{line} input {} channel {c}: ours {got}, Blender {w}", xs[i]);
                    }
                    let d = (direct[c] as i32 - w).abs();
                    s.max = s.max.max(d);
                    s.sum += d as i64;
                    s.n += 1;
                }
            }
            worst = worst.max(s.max);
            line += &format!("  {name} max {} mean {:.4};", s.max, s.mean());
        }
        println!("{line}");
    }
    println!("worst difference over all views: {worst} levels");
}

#[test]
fn documented_saturated_colours() {
    // docs/blender-conventions.md §9, Blender 5.0.1 AgX.
    let d = Display::new(ViewTransform::AgX);
    let cases: [([f32; 3], [u8; 3]); 4] = [
        ([1.0, 0.0, 0.0], [219, 57, 33]),
        ([0.0, 1.0, 0.0], [110, 197, 81]),
        ([0.0, 0.0, 1.0], [20, 86, 209]),
        ([10.0, 0.0, 0.0], [255, 190, 181]),
    ];
    for (rgb, want) in cases {
        let got = d.encode(Vec3::from_array(rgb));
        let max = (0..3).map(|c| (got[c] as i32 - want[c] as i32).abs()).max().unwrap();
        assert!(max <= 1, "{rgb:?}: ours {got:?}, Blender {want:?}");
    }
}

/// CPU time consumed so far by all threads of this process (Linux), in seconds: robust to
/// other processes competing for the cores, unlike wall time.
fn process_cpu_seconds() -> Option<f64> {
    let mut ns = 0u64;
    for task in std::fs::read_dir("/proc/self/task").ok()? {
        let stat = std::fs::read_to_string(task.ok()?.path().join("schedstat")).ok()?;
        ns += stat.split_whitespace().next()?.parse::<u64>().ok()?;
    }
    Some(ns as f64 * 1e-9)
}

#[test]
fn encode_speed_1080p() {
    let (w, h) = (1920usize, 1080usize);
    let pixels: Vec<Vec3> = (0..w * h)
        .map(|i| {
            let x = (i % w) as f32 / w as f32;
            let y = (i / w) as f32 / h as f32;
            Vec3::new(x * 4.0, y, (x * y * 37.0).fract()) * 2.0
        })
        .collect();
    for view in [ViewTransform::AgX, ViewTransform::Standard] {
        let display = Display::new(view.clone());
        let enc = display.encoder(); // builds the AgX table once (not timed below)
        let mut out = vec![0u8; w * h * 3];
        let mut best = f64::INFINITY;
        let mut best_cpu = f64::INFINITY;
        for _ in 0..5 {
            let c = process_cpu_seconds();
            let t = Instant::now();
            enc.encode_into(&pixels, &mut out);
            best = best.min(t.elapsed().as_secs_f64());
            if let (Some(a), Some(b)) = (c, process_cpu_seconds()) {
                best_cpu = best_cpu.min(b - a);
            }
        }
        println!(
            "{view}: 1920x1080 encoded in {:.1} ms wall, {:.1} ms CPU (best of 5, {} threads)",
            best * 1e3,
            best_cpu * 1e3,
            rayon::current_num_threads()
        );
        // Generous bound: the machine is shared with concurrent builds.
        assert!(best < 0.5, "{view} encode took {best} s");
    }
}

/// Blender's baked `AgX_Base_sRGB.cube`, if bpy is installed in the project venv
/// (`scripts/venv.sh`). Only read here, to validate our table; never copied.
fn blender_agx_cube() -> Option<String> {
    let venv_lib = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(".venv/lib");
    for py in std::fs::read_dir(venv_lib).ok()?.flatten() {
        let bpy = py.path().join("site-packages/bpy");
        for ver in std::fs::read_dir(&bpy).into_iter().flatten().flatten() {
            let cube = ver.path().join("datafiles/colormanagement/luts/AgX_Base_sRGB.cube");
            if let Ok(text) = std::fs::read_to_string(&cube) {
                return Some(text);
            }
        }
    }
    None
}

#[test]
fn agx_table_matches_blenders_lut_when_available() {
    let Some(text) = blender_agx_cube() else {
        println!("bpy not installed in .venv: skipped");
        return;
    };
    let rows: Vec<[f32; 3]> = text
        .lines()
        .map(str::trim)
        .filter(|l| l.starts_with(|c: char| c.is_ascii_digit() || c == '-'))
        .map(|l| {
            let v: Vec<f32> = l.split_whitespace().map(|t| t.parse().unwrap()).collect();
            [v[0], v[1], v[2]]
        })
        .collect();
    let n = agx::LUT_SIZE;
    assert_eq!(rows.len(), n * n * n);
    let lut = agx::lut();
    let mut max = 0.0f32;
    for b in 0..n {
        for g in 0..n {
            for r in 0..n {
                let ours = lut.entry(r, g, b);
                let theirs = rows[(b * n + g) * n + r];
                for c in 0..3 {
                    max = max.max((ours[c] - theirs[c]).abs());
                }
            }
        }
    }
    println!("our AgX table vs Blender's AgX_Base_sRGB.cube: max |diff| {max:.2e} over {n}^3 entries");
    assert!(max < 1e-5, "{max}");
}
