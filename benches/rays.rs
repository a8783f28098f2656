//! Ray throughput of our accelerator on a scene file and a file of rays, the counterpart of
//! `bench/embree/trace.c` (Embree on the same triangles and rays); `bench/mesh_vs_embree.py`
//! runs the two side by side.
//!
//! ```sh
//! cargo bench --bench rays -- SCENE.txt RAYS.bin [--threads 1,2] [--modes 1,16,256] [--reps 5] [--dump T.bin]
//! ```
//!
//! RAYS.bin holds float32 `ox oy oz dx dy dz` per ray, each traced over `(0, inf)`. The scene
//! is loaded and built as the renderer does (`BuildOptions::default()`, timed as `build_ms`).
//! Then, for every thread count T (a rayon pool of T threads, the rays split into T
//! contiguous chunks) and mode, the rays are traced: mode 1 with `Accel::intersect` ray by
//! ray, mode N > 1 with `Accel::intersect_coherent` over consecutive groups of N rays (256 is
//! the renderer's batch of camera rays: a 16x16 tile at one sample per pixel). One untimed
//! pass, then `--reps` timed passes; only tracing is timed. Prints one JSON object with the
//! keys `trace.c` prints: per (threads, mode) the median and best seconds, Mrays/s of the
//! median, the rays that hit anything and the sum of their hit distances. `--dump` writes
//! every ray's hit distance (float32, inf for a miss), as `trace.c --dump` does, to find the
//! rays where the two tracers disagree.

use rayon::prelude::*;
use raytracer::accel::{Accel, CoherentScratch, Hit, TraversalStats};
use raytracer::math::{Ray, Vec3};
use raytracer::scene::{self, BuildOptions, Scene};
use std::time::Instant;

fn main() {
    // `cargo bench` passes `--bench` to harness-less benches; it is not ours.
    let args: Vec<String> = std::env::args().skip(1).filter(|a| a != "--bench").collect();
    let usage = "usage: rays SCENE.txt RAYS.bin [--threads 1,2] [--modes 1,16,256] [--reps 5] [--dump T.bin]";
    let [scene_path, rays_path] = [0, 1].map(|i| args.get(i).expect(usage).clone());
    let (mut threads, mut modes, mut reps, mut dump) = (vec![1, 2], vec![1, 16, 256], 5, None);
    let list = |s: &str| -> Vec<usize> { s.split(',').map(|x| x.parse().expect(usage)).collect() };
    for pair in args[2..].chunks(2) {
        match (pair[0].as_str(), pair.get(1)) {
            ("--threads", Some(v)) => threads = list(v),
            ("--modes", Some(v)) => modes = list(v),
            ("--reps", Some(v)) => reps = v.parse::<usize>().expect(usage).max(1),
            ("--dump", Some(v)) => dump = Some(v.clone()),
            _ => panic!("{usage}"),
        }
    }

    let bytes = std::fs::read(&rays_path).unwrap_or_else(|e| panic!("{rays_path}: {e}"));
    let floats: Vec<f32> = bytes
        .chunks_exact(4)
        .map(|b| f32::from_le_bytes(b.try_into().unwrap()))
        .collect();
    let rays: Vec<Ray> = floats
        .chunks_exact(6)
        .map(|r| Ray::new(Vec3::new(r[0], r[1], r[2]), Vec3::new(r[3], r[4], r[5])))
        .collect();

    let parsed = scene::load(std::path::Path::new(&scene_path)).unwrap_or_else(|e| panic!("{e}"));
    let start = Instant::now();
    let scene = Scene::build(&parsed.desc, BuildOptions::default()).unwrap_or_else(|e| panic!("{e}"));
    let build_ms = 1e3 * start.elapsed().as_secs_f64();
    let accel = scene.accel();
    if let Some(path) = dump {
        let mut stats = TraversalStats::default();
        let t = rays.iter().flat_map(|r| {
            let t = accel.intersect(r, &mut stats).map_or(f32::INFINITY, |h| h.t);
            t.to_le_bytes()
        });
        std::fs::write(&path, t.collect::<Vec<u8>>()).unwrap_or_else(|e| panic!("{path}: {e}"));
    }

    let mut runs = Vec::new();
    for &t in &threads {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(t.max(1)).build().unwrap();
        for &mode in &modes {
            let group = mode.max(1);
            let chunk = rays.len().div_ceil(t.max(1)).div_ceil(group) * group;
            let mut secs = Vec::new();
            let mut result = (0, 0.0);
            for rep in 0..=reps {
                let start = Instant::now();
                let parts: Vec<(u64, f64)> =
                    pool.install(|| rays.par_chunks(chunk.max(1)).map(|c| trace(accel, c, group)).collect());
                let took = start.elapsed().as_secs_f64();
                if rep > 0 {
                    secs.push(took);
                }
                result = parts.iter().fold((0, 0.0), |(h, s), &(ph, ps)| (h + ph, s + ps));
            }
            secs.sort_by(f64::total_cmp);
            let median = if reps % 2 == 1 {
                secs[reps / 2]
            } else {
                0.5 * (secs[reps / 2 - 1] + secs[reps / 2])
            };
            runs.push(format!(
                "{{\"threads\": {t}, \"mode\": {mode}, \"seconds\": {median:.6}, \"best_seconds\": {:.6}, \
                 \"mrays_per_s\": {:.3}, \"hits\": {}, \"t_sum\": {:.6}}}",
                secs[0],
                rays.len() as f64 / median / 1e6,
                result.0,
                result.1
            ));
        }
    }
    println!(
        "{{\"tracer\": \"ours\", \"triangles\": {}, \"primitives\": {}, \"rays\": {}, \"build_ms\": {build_ms:.1}, \
         \"accel_build_ms\": {:.1}, \"runs\": [{}]}}",
        scene.triangle_count(),
        accel.primitive_count(),
        rays.len(),
        1e3 * accel.build_time.as_secs_f64(),
        runs.join(", ")
    );
}

/// Traces one contiguous chunk of rays in groups of `group` (one by one for 1); returns how
/// many hit and the sum of their hit distances.
fn trace(accel: &Accel, rays: &[Ray], group: usize) -> (u64, f64) {
    let mut stats = TraversalStats::default();
    let (mut hits, mut t_sum) = (0, 0.0);
    let mut count = |h: &Option<Hit>| {
        if let Some(h) = h {
            hits += 1;
            t_sum += h.t as f64;
        }
    };
    if group == 1 {
        for ray in rays {
            count(&accel.intersect(ray, &mut stats));
        }
    } else {
        let (mut found, mut scratch) = (Vec::with_capacity(group), CoherentScratch::default());
        for g in rays.chunks(group) {
            accel.intersect_coherent(g, &mut found, &mut scratch, &mut stats);
            found.iter().for_each(&mut count);
        }
    }
    (hits, t_sum)
}
