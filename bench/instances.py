"""Large mesh scenes (issue 32): build time, memory and a small render of

  instances   10,000 instances of a 100,352-triangle UV sphere (a billion triangles placed)
  grid10m     a 10M-triangle displaced grid, one mesh (an OBJ file)
  grid100m    ten instances of that grid (100M triangles placed)

For each: the scene file's load and the accelerator build as the renderer reports them
(`--stats-json`: build_ms, geometry and tree bytes), the whole process's wall time and peak
resident memory (getrusage of the child), for a 160x90 normals render on all cores.
Medians of --runs runs. Run from the repository root:

    cargo build --release && python3 bench/instances.py [--runs 3] [--cases instances,grid10m]

Appends its table, dated, to bench/RESULTS.md.
"""
import argparse
import datetime
import json
import os
import pathlib
import platform
import resource
import statistics
import subprocess
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
BIN = ROOT / "target" / "release" / "raytracer"
WORK = ROOT / "target" / "bench" / "instances"

CAMERA = ("CAMERAS 1\nname Cam\nlocation {loc}\ngaze {gaze}\nup 0 0 1\nfocal 35\nsensor 36 24\n"
          "resolution 160 90\nclip_start 0.01\nclip_end 10000\n")


def uv_sphere(rings, segments):
    theta = np.linspace(0, np.pi, rings + 1)[:, None]
    phi = np.linspace(0, 2 * np.pi, segments + 1)[None, :]
    p = np.stack([np.sin(theta) * np.cos(phi), np.sin(theta) * np.sin(phi),
                  np.cos(theta) * np.ones_like(phi)], -1).reshape(-1, 3)
    at = lambda r, s: r * (segments + 1) + s
    r, s = np.meshgrid(np.arange(rings), np.arange(segments), indexing="ij")
    f = np.concatenate([np.stack([at(r, s), at(r + 1, s), at(r + 1, s + 1)], -1).reshape(-1, 3),
                        np.stack([at(r, s), at(r + 1, s + 1), at(r, s + 1)], -1).reshape(-1, 3)])
    return p, f


def rows(a, fmt):
    return "\n".join(fmt % tuple(r) for r in a) + "\n"


def matrix(m):
    return "matrix\n" + "".join(" ".join(repr(float(x)) for x in row) + "\n" for row in m)


def instances_scene():
    path = WORK / "instances.txt"
    if path.exists():
        return path
    p, f = uv_sphere(224, 224)
    out = ["FORMAT raytracer 1\nSCENE_SETTINGS\nbackground_color 0 0 0\n",
           CAMERA.format(loc="0 -160 120", gaze="0 0.8 -0.6"), "LIGHTS 0\nMESHES 10000\n",
           "name Ball.0\n", f"vertices {len(p)}\n", rows(p, "%.7g %.7g %.7g"),
           f"normals {len(p)}\n", rows(p, "%.7g %.7g %.7g"), f"faces {len(f)}\n", rows(f, "%d %d %d")]
    for i in range(10_000):
        if i:
            out.append(f"name Ball.{i}\ninstance_of Ball.0\n")
        m = np.eye(4)
        m[0, 3], m[1, 3] = (i % 100) * 2.5 - 125.0, (i // 100) * 2.5 - 125.0
        out.append(matrix(m))
    path.write_text("".join(out))
    return path


def grid_obj(n=2237):
    """An n x n vertex grid, heights from a few sines: 2(n-1)^2 triangles (10.0M for 2237)."""
    obj = WORK / f"grid{n}.obj"
    if obj.exists():
        return obj
    x, y = np.meshgrid(np.linspace(-50, 50, n), np.linspace(-50, 50, n))
    z = 2.0 * np.sin(x * 0.37) * np.cos(y * 0.23) + 0.5 * np.sin(x * 2.1 + y * 1.7)
    v = np.stack([x, y, z], -1).reshape(-1, 3)
    i = np.arange(n * n).reshape(n, n)[:-1, :-1].reshape(-1) + 1  # OBJ indices start at 1
    f = np.concatenate([np.stack([i, i + 1, i + n], -1), np.stack([i + 1, i + n + 1, i + n], -1)])
    with open(obj, "w") as out:
        out.write(rows(v, "v %.6g %.6g %.6g"))
        out.write(rows(f, "f %d %d %d"))
    return obj


def grid_scene(copies):
    path = WORK / f"grid_x{copies}.txt"
    obj = grid_obj()
    out = ["FORMAT raytracer 1\nSCENE_SETTINGS\nbackground_color 0 0 0\n",
           CAMERA.format(loc="0 -180 140", gaze="0 0.8 -0.6"), f"LIGHTS 0\nMESHES {copies}\n",
           f"name Grid.0\nobj {obj.name}\n"]
    for i in range(copies):
        if i:
            out.append(f"name Grid.{i}\ninstance_of Grid.0\n")
        m = np.eye(4)
        m[0, 3], m[2, 3] = (i % 5) * 110.0 - 220.0, (i // 5) * 20.0
        out.append(matrix(m))
    path.write_text("".join(out))
    return path


def run(scene):
    """One render: (stats, wall seconds, peak RSS in GiB)."""
    js = WORK / "stats.json"
    before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    t0 = time.perf_counter()
    subprocess.run([BIN, "render", scene, "-o", WORK / "out.png", "--integrator", "normals",
                    "--stats-json", js, "--quiet"], check=True)
    wall = time.perf_counter() - t0
    rss = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    if rss < before:
        rss = before  # ru_maxrss is the largest child's so far; runs are ordered largest last
    return json.loads(js.read_text()), wall, rss / 2 ** 20


CASES = {"instances": instances_scene, "grid10m": lambda: grid_scene(1),
         "grid100m": lambda: grid_scene(10)}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--cases", default=",".join(CASES))
    a = ap.parse_args()
    WORK.mkdir(parents=True, exist_ok=True)
    lines = ["| case | triangles stored | placed | build | build per M stored | geometry + tree | "
             "bytes/stored triangle | process wall | peak RSS |", "|---|---|---|---|---|---|---|---|---|"]
    for name in a.cases.split(","):
        t0 = time.perf_counter()
        scene = CASES[name]()
        print(f"{name}: scene ready in {time.perf_counter() - t0:.1f} s", flush=True)
        results = [run(scene) for _ in range(a.runs)]
        s = results[0][0]
        build = statistics.median(r[0]["build_ms"] for r in results)
        wall = statistics.median(r[1] for r in results)
        rss = max(r[2] for r in results)
        mem = (s["geometry_bytes"] + s["accel_bytes"]) / 2 ** 30
        row = (f"| {name} | {s['triangles']:,} | {s['placed_triangles']:,} | {build:.0f} ms | "
               f"{build / max(s['triangles'] / 1e6, 1e-9):.0f} ms | {mem:.2f} GiB | "
               f"{s['bytes_per_triangle']:.1f} | {wall:.1f} s | {rss:.2f} GiB |")
        print(row, flush=True)
        lines.append(row)
    stamp = datetime.datetime.now().strftime("%Y-%m-%d %H:%M")
    cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")),
               platform.processor())
    text = (f"\n## Large mesh scenes ({stamp}, {cpu}, {os.cpu_count()} threads)\n\n"
            f"`python3 bench/instances.py --runs {a.runs} --cases {a.cases}`: medians of {a.runs} "
            "runs of a 160x90 normals render; build = the accelerator (the scene's load is in the "
            "process wall time); peak RSS of the largest run.\n\n" + "\n".join(lines) + "\n")
    with open(ROOT / "bench" / "RESULTS.md", "a") as f:
        f.write(text)
    print(text)


if __name__ == "__main__":
    main()
