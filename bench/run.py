"""Benchmarks of the release binary: prints a table and appends it, dated, to
bench/RESULTS.md. Medians of --runs runs (default 5). Run from the repository root:

    cargo build --release && $(bash scripts/venv.sh) bench/run.py

Cases (issue numbers in the table):
  test1-normals   seed-ascii Test1 at 1920x1080, normals, 1 spp (render time, tests/ray)
  test2-bvh/none  seed-ascii Test2 at 960x540, normals, BVH against brute force
  test1-whitted   seed-ascii Test1 at 1920x1080, Whitted, 16 spp, depth 5, and Mitsuba 3 on the
                  same scene (bench/mitsuba_test1.py), alternating with it run by run
  test2-whitted   seed-ascii Test2 at 1920x1080, Whitted, 4 spp
  test1-path      course Test1.blend through our exporter, path tracer at 1920x1080, 16 spp,
                  the scene's bounce limits (issue 5's throughput target)
  test1-principled  the same with Blender's default Principled BSDF for every material
  mesh            a 1.3M-triangle icosphere (bench/icosphere.py): BVH build time, and primary
                  rays at 1920x1080 on one thread next to Embree (embreex) on the same rays
                  (bench/mesh_vs_embree.py is the fuller comparison: Embree from C, 1 and 2
                  threads, 16-ray packets, more meshes, incoherent rays, and Cycles)

The issues' time targets were set on one machine, where Cycles renders Test1 at 1920x1080,
16 spp in 12.8 s. Machines here differ by up to 1.8x, so the path case also runs Cycles
(bpy, 2 threads) on the same scene, alternating with ours and with Whitted Test1 runs, and
the table gives every target case's time scaled to that machine as well: time x 12.8 s /
Cycles' time here, paired run by run where the runs alternate (--no-cycles skips it). The
machines also change speed within minutes, so a scaled time is good to about 10%.
"""
import argparse
import datetime
import json
import os
import pathlib
import platform
import re
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
SHARED = (ROOT / ".." / "shared").resolve()
BIN = ROOT / "target" / "release" / "raytracer"
WORK = ROOT / "target" / "bench"


# Cycles' time for Test1 at 1920x1080, 16 spp, on the machine where the targets were set.
CYCLES_TARGET_MACHINE_S = 12.8


def cycles_seconds():
    """Cycles (bpy, CPU, 2 threads) rendering course Test1.blend at 1920x1080, 16 spp: the
    seconds of `cycles_reference.py`'s render call (scene sync, BVH build and render)."""
    with tempfile.TemporaryDirectory() as d:
        p = subprocess.run([sys.executable, str(SHARED / "tools" / "cycles_reference.py"),
                            str(SHARED / "scenes" / "course" / "Test1.blend"), str(pathlib.Path(d) / "c.png"),
                            "--width", "1920", "--samples", "16", "--threads", "2"],
                           check=True, capture_output=True, text=True)
    return float(re.search(r"cycles: .* ([0-9.]+) s", p.stdout).group(1))


# Mitsuba 3's time for a Test1-like scene at 1920x1080, 16 spp (llvm_ad_rgb, direct
# integrator), measured where the Whitted target (500 ms) was set.
MITSUBA_TARGET_MACHINE_S = 0.65


def mitsuba_seconds(scene):
    """Mitsuba 3 rendering the seed scene's spheres, planes and point lights (bench/
    mitsuba_test1.py) at 1920x1080, 16 spp: the seconds of one render after a warm-up."""
    p = subprocess.run([sys.executable, str(ROOT / "bench" / "mitsuba_test1.py"), str(scene),
                        "--width", "1920", "--spp", "16", "--runs", "1"],
                       check=True, capture_output=True, text=True, errors="replace")
    return float(re.search(r"mitsuba: render ([0-9.]+) s", p.stdout).group(1))


def run_stats(args, runs):
    """Runs `raytracer render ... --stats-json` `runs` times; returns the list of stats."""
    out = []
    for _ in range(runs):
        with tempfile.TemporaryDirectory() as d:
            js = pathlib.Path(d) / "s.json"
            img = pathlib.Path(d) / "o.png"
            cmd = [str(BIN), "render", *map(str, args), "-o", str(img), "--stats-json", str(js), "--quiet"]
            subprocess.run(cmd, check=True)
            out.append(json.loads(js.read_text()))
    return out


def cpu_model():
    """The processor's name, family and model: machines of this kind differ (the same build
    measured 1.4x apart on two of them)."""
    info = {}
    try:
        for line in open("/proc/cpuinfo"):
            key, _, value = line.partition(":")
            info.setdefault(key.strip(), value.strip())
    except OSError:
        return platform.processor() or "unknown CPU"
    return f"{info.get('model name', '?')} family {info.get('cpu family', '?')} model {info.get('model', '?')}"


def med(stats, key):
    return statistics.median(s[key] for s in stats)


def exported_test1():
    """Test1.blend as our exporter writes it (the path tracer needs what the seed's files lose:
    the scene's bounce limits, glossy colours, light falloff). Exported on every run, so that a
    changed exporter is measured too. With the analytic primitives, the course's shapes, as in
    every table before the exporter's default became meshes."""
    scene = WORK / "stq" / "Test1.txt"
    scene.parent.mkdir(parents=True, exist_ok=True)
    blend = SHARED / "scenes" / "course" / "Test1.blend"
    subprocess.run([sys.executable, str(ROOT / "blender" / "export_cli.py"), str(blend), str(scene),
                    "--primitives", "analytic"], check=True, capture_output=True)
    return scene


def lit_mesh_scene():
    """The benchmark's icosphere (written by `mesh_case`) over a floor under a soft point light."""
    scene = WORK / "icosphere-lit.txt"
    scene.write_text(
        "FORMAT raytracer 1\nSCENE_SETTINGS\nbackground_color 0.05 0.05 0.05\n"
        "CAMERAS 1\nname Cam\nlocation 0 -3.2 0\ngaze 0 1 0\nup 0 0 1\nfocal 50\nsensor 36 24\n"
        "resolution 1920 1080\nclip_start 0.001\nclip_end 1000\n"
        "LIGHTS 1\nname L\nlocation 1 -2 2\nintensity 100\ncolor 1 1 1\nlight_type POINT\ncast_shadows 1\n"
        "shadow_soft_size 0.1\n"
        "PLANES 1\nname Floor\npoints 4\n-5 -5 -1\n5 -5 -1\n-5 5 -1\n5 5 -1\nvisible 1\n"
        "material_diffuse 0.8 0.8 0.8\nmaterial_reflectivity 0.1\n"
        "MESHES 1\nname Ico\nobj icosphere8.obj\n"
    )
    return scene


def mesh_case(runs):
    WORK.mkdir(parents=True, exist_ok=True)
    obj = WORK / "icosphere8.obj"
    if not obj.exists():
        subprocess.run([sys.executable, str(ROOT / "bench" / "icosphere.py"), str(obj), "--level", "8"], check=True)
    W, H = 1920, 1080
    loc, gaze, up, focal, sensor = np.array([0.0, -3.2, 0.0]), np.array([0.0, 1.0, 0.0]), np.array([0.0, 0.0, 1.0]), 50.0, 36.0
    scene = WORK / "icosphere.txt"
    scene.write_text(
        "FORMAT raytracer 1\nSCENE_SETTINGS\nbackground_color 0 0 0\n"
        f"CAMERAS 1\nname Cam\nlocation {loc[0]} {loc[1]} {loc[2]}\ngaze {gaze[0]} {gaze[1]} {gaze[2]}\n"
        f"up {up[0]} {up[1]} {up[2]}\nfocal {focal}\nsensor {sensor} 24\nresolution {W} {H}\nclip_start 0.001\nclip_end 1000\n"
        f"LIGHTS 0\nMESHES 1\nname Ico\nobj {obj.name}\n"
    )
    # The same primary rays (pixel centres, Blender's camera with AUTO fit), for Embree.
    right = np.cross(gaze, up)
    s = sensor / focal / W
    xs = (np.arange(W) + 0.5 - W / 2) * s
    ys = (H / 2 - (np.arange(H) + 0.5)) * s
    X, Y = np.meshgrid(xs, ys)
    d = X[..., None] * right + Y[..., None] * up + gaze
    d = (d / np.linalg.norm(d, axis=-1, keepdims=True)).reshape(-1, 3).astype(np.float32)
    o = np.broadcast_to(loc.astype(np.float32), d.shape).copy()

    try:
        from embreex import rtcore_scene as rtcs
        from embreex.mesh_construction import TriangleMesh

        v, f = [], []
        for line in obj.read_text().splitlines():
            if line.startswith("v "):
                v.append(line.split()[1:4])
            elif line.startswith("f "):
                f.append(line.split()[1:4])
        v = np.array(v, dtype=np.float32)
        f = np.array(f, dtype=np.int32) - 1
    except ImportError as e:
        print(f"embreex not available ({e}); Embree column left empty", file=sys.stderr)
        rtcs = None

    # Ours and Embree alternate run by run, so that both see the same machine load.
    ours, builds, traces, hits = [], [], [], 0
    for _ in range(runs):
        ours += run_stats([scene, "--threads", "1"], 1)
        if rtcs is None:
            continue
        t0 = time.perf_counter()
        sc = rtcs.EmbreeScene()
        TriangleMesh(sc, v[f])
        # Embree builds lazily on the first query: time a one-ray query as the build.
        sc.run(o[:1], d[:1])
        t1 = time.perf_counter()
        ids = sc.run(o, d)
        t2 = time.perf_counter()
        builds.append(t1 - t0)
        traces.append(t2 - t1)
        hits = int((ids >= 0).sum())
    embree = None
    if rtcs is not None:
        per_run = [len(d) / t / 1e6 for t in traces]
        embree = {"build_ms": 1e3 * statistics.median(builds), "mrays": statistics.median(per_run), "per_run": per_run, "hits": hits}
    return ours, embree, len(f) if embree else None


def main():
    global BIN
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--no-append", action="store_true")
    ap.add_argument("--bin", default=str(BIN), help="the raytracer binary (e.g. a saved build, for a before/after pair)")
    ap.add_argument("--label", default="", help="added to the table's heading")
    ap.add_argument("--no-cycles", action="store_true", help="skip the Cycles yardstick (about 20 s a run)")
    ap.add_argument("--no-mitsuba", action="store_true", help="skip the Mitsuba 3 yardstick (about 5 s a run)")
    a = ap.parse_args()
    BIN = pathlib.Path(a.bin)
    seed = SHARED / "scenes" / "seed-ascii"
    rows = []

    t1 = run_stats([seed / "Test1.txt", "--integrator", "normals"], a.runs)
    rows.append(("test1-normals 1920x1080 1spp", f"{med(t1, 'render_ms'):.1f} ms", f"{med(t1, 'tests_per_ray'):.3f} tests/ray", "target <= 30 ms, <= 1.8 tests/ray; original C++ 316 ms, Mitsuba 3 45 ms"))

    t2b = run_stats([seed / "Test2.txt", "--resolution", "960x540", "--integrator", "normals"], a.runs)
    t2n = run_stats([seed / "Test2.txt", "--resolution", "960x540", "--integrator", "normals", "--accel", "none"], a.runs)
    ratio = med(t2n, "render_ms") / med(t2b, "render_ms")
    rows.append(("test2 960x540 bvh", f"{med(t2b, 'render_ms'):.1f} ms", f"{med(t2b, 'tests_per_ray'):.3f} tests/ray", f"none: {med(t2n, 'render_ms'):.1f} ms, {med(t2n, 'tests_per_ray'):.1f} tests/ray; BVH {ratio:.1f}x faster (target >= 10x, <= 2.0 tests/ray)"))

    w1_args = [seed / "Test1.txt", "--spp", "16", "--max-depth", "5"]
    # Ours and Mitsuba alternate, run by run.
    w1, mit = [], []
    for _ in range(a.runs):
        w1 += run_stats(w1_args, 1)
        if not a.no_mitsuba:
            mit.append(mitsuba_seconds(seed / "Test1.txt"))
    note = "target <= 500 ms; original C++ ~8 s, Mitsuba 3 direct 0.65 s"
    if mit:
        ratio = statistics.median(w["render_ms"] / 1e3 / m for w, m in zip(w1, mit))
        note += (f"; Mitsuba here {statistics.median(mit):.2f} s (bench/mitsuba_test1.py), ours/Mitsuba {ratio:.2f} "
                 f"(target 0.5/0.65 = 0.77), i.e. {1e3 * MITSUBA_TARGET_MACHINE_S * ratio:.0f} ms on the targets' machine")
    rows.append(("test1-whitted 1920x1080 16spp depth 5", f"{med(w1, 'render_ms'):.0f} ms", f"{med(w1, 'mrays_per_s'):.1f} Mrays/s", note))
    w2 = run_stats([seed / "Test2.txt", "--spp", "4"], a.runs)
    rows.append(("test2-whitted 1920x1080 4spp", f"{med(w2, 'render_ms'):.0f} ms", f"{med(w2, 'mrays_per_s'):.1f} Mrays/s", "target <= 300 ms; original C++ ~3.5 s"))

    # Ours and Cycles alternate, so that both see the same machine load; at most 3 Cycles
    # runs, each between a path-tracer run and a Whitted Test1 run (the target nearest).
    test1 = exported_test1()
    principled = WORK / "Test1-principled.txt"
    subprocess.run([sys.executable, str(ROOT / "bench" / "principled_variant.py"), str(test1), str(principled)], check=True)
    p1, p1p, cyc, w1_beside = [], [], [], []
    for k in range(a.runs):
        p1 += run_stats([test1, "--integrator", "path", "--spp", "16"], 1)
        p1p += run_stats([principled, "--integrator", "path", "--spp", "16"], 1)
        if not a.no_cycles and k < 3:
            cyc.append(cycles_seconds())
            w1_beside += run_stats(w1_args, 1)
    note = "our exporter's file, its bounce limits; target <= 1.5 s; Mitsuba 3 path (depth 5) 2.0 s, Cycles 12.8 s"
    if cyc:
        ratio = statistics.median(p["render_ms"] / 1e3 / c for p, c in zip(p1, cyc))
        note += f"; Cycles here {statistics.median(cyc):.1f} s, ours/Cycles {ratio:.3f} (target 1.5/12.8 = 0.117)"
    rows.append(("test1-path 1920x1080 16spp", f"{med(p1, 'render_ms'):.0f} ms", f"{med(p1, 'mrays_per_s'):.1f} Mrays/s", note))
    ratio = statistics.median(q["render_ms"] / p["render_ms"] for p, q in zip(p1, p1p))
    rows.append(("test1-principled path 1920x1080 16spp", f"{med(p1p, 'render_ms'):.0f} ms", f"{med(p1p, 'mrays_per_s'):.1f} Mrays/s",
                 f"the same file with Blender's default Principled BSDF for every material (bench/principled_variant.py); {ratio:.2f}x the test1-path time, run by run"))
    if cyc:
        # Every time target, scaled to the machine where the targets were set: the path and
        # Whitted Test1 cases by their runs beside each Cycles run (median of the paired
        # ratios), the others by the median Cycles time, minutes apart from their own runs.
        scale = CYCLES_TARGET_MACHINE_S / statistics.median(cyc)

        def paired(st):
            return 1e3 * CYCLES_TARGET_MACHINE_S * statistics.median(s["render_ms"] / 1e3 / c for s, c in zip(st, cyc))

        # With the original C++ program's times there (0 where it has none), as speed-ups.
        scaled = [("test1-normals", med(t1, "render_ms") * scale, 30, 316), ("test1-whitted (paired)", paired(w1_beside), 500, 8000),
                  ("test2-whitted", med(w2, "render_ms") * scale, 300, 3500), ("test1-path (paired)", paired(p1), 1500, 0)]
        cells = ", ".join(f"{name} {t:.0f} ms (target {target}{f'; {cpp / t:.0f}x the original C++' if cpp else ''})"
                          for name, t, target, cpp in scaled)
        rows.append(("scaled to the targets' machine", f"x{scale:.2f}", "", f"time x 12.8 s / Cycles' {statistics.median(cyc):.1f} s here: {cells}"))

    ours, embree, _ = mesh_case(a.runs)
    mr = med(ours, "mrays_per_s")
    if embree:
        # Ratio of each run's pair (same load), then the median.
        ratio = statistics.median(o["mrays_per_s"] / e for o, e in zip(ours, embree["per_run"]))
        erow = (
            f"Embree (embreex, 1 thread): build {embree['build_ms']:.0f} ms, {embree['mrays']:.2f} Mrays/s; "
            f"ours/Embree {ratio:.2f}; hits {ours[0]['hits']} vs {embree['hits']}"
        )
    else:
        erow = "Embree n/a"
    per_tri = ours[0].get("bytes_per_triangle")
    memory = f"; {per_tri:.0f} bytes/triangle (geometry + BVH)" if per_tri else ""
    rows.append((f"mesh {ours[0]['primitives']} tris 1920x1080 1 thread", f"build {med(ours, 'build_ms'):.0f} ms", f"{mr:.2f} Mrays/s", erow + memory + " (targets: build <= 1 s, >= 50% of Embree)"))

    lit = lit_mesh_scene()
    for integrator in ("whitted", "path"):
        m = run_stats([lit, "--integrator", integrator, "--spp", "2"], a.runs)
        rows.append((f"mesh-lit {integrator} 1920x1080 2spp", f"{med(m, 'render_ms'):.0f} ms", f"{med(m, 'mrays_per_s'):.1f} Mrays/s", "the same mesh over a floor under a point light: shadow and bounce rays on a dense mesh"))

    stamp = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    load = " ".join(f"{x:.1f}" for x in os.getloadavg())
    head = f"## {stamp} ({platform.machine()} {cpu_model()}, {os.cpu_count()} cores, load {load}, {a.runs} runs, medians){' ' + a.label if a.label else ''}\n\n| case | time | per ray | notes |\n|---|---|---|---|\n"
    table = head + "".join(f"| {c} | {t} | {p} | {n} |\n" for c, t, p, n in rows)
    print(table)
    if not a.no_append:
        res = ROOT / "bench" / "RESULTS.md"
        if not res.exists():
            res.write_text("# Benchmark results\n\nAppended by `bench/run.py`; newest last.\n\n")
        with res.open("a") as f:
            f.write(table + "\n")


if __name__ == "__main__":
    main()
