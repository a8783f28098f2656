"""Our accelerator beside Embree 3 on the same triangles and the same rays (issue 32), and
the path tracer beside Cycles on a mesh-heavy scene. Prints a table and appends it, dated,
to bench/RESULTS.md. Run from the repository root, with the venv's Python (bpy, numpy):

    cargo build --release && .venv/bin/python bench/mesh_vs_embree.py [--rounds 5] [--reps 3]

Embree is Debian's libembree-dev (Embree 3.13), called from the small C harness
bench/embree/trace.c, which this script compiles with `gcc -O3 -march=native` (and, when
the header is missing, installs libembree-dev with apt-get first, saying so). Ours is
benches/rays.rs (`cargo bench --bench rays`), built here with `cargo bench --no-run`.
Both read the same ray file and trace each ray over (0, inf); Embree gets every case's
triangles in world space as one triangle geometry (built with RTC_BUILD_QUALITY_HIGH by
default, --quality medium for Embree's and Cycles' default), ours the scene file this
script writes (or our exporter writes) with the same vertices. Only tracing is timed;
builds are timed on their own (Embree's on its own 2 threads, ours on rayon's).

Cases:
  ico8       the 1.31M-triangle icosphere of bench/icosphere.py (--level 8), the camera of
             bench/run.py's mesh_case: primary rays at 1920x1080
  grid       a displaced grid of 999,698 triangles seen from above at an angle, 1920x1080
  spheres    10,000 separate 80-triangle spheres (icospheres of level 1, one MESHES entry
             each: a shared OBJ under its own matrix), in a cube, 1920x1080
  *-random   the same geometry, 1M incoherent rays: origins uniform in the bounding box,
             directions uniform on the sphere
  wild files two .blend files of ../shared/scenes/wild with many mesh objects, exported by
             blender/export_cli.py for ours and written from bpy's evaluated depsgraph
             (instances included) for Embree; primary rays from the file's camera at 1920 wide

Camera rays are stored tile by tile (16x16 pixel tiles, as the renderer's, and 4x4 blocks
inside a tile), so a group of 16 consecutive rays (Embree's rtcIntersect16 packet, our
coherent-16) is a 4x4 block and a group of 256 (ours: the renderer's batch of camera rays)
is one tile. Each round runs Embree, then ours, on the same case: medians of --rounds
rounds, ratios paired round by round; inside a round every number is the median of
--reps passes after one untimed pass.

Cycles row: the 10,000 spheres (linked duplicates of one mesh) over a floor under a sun,
built as a .blend with bpy, rendered by Cycles (bpy, CPU, 2 threads, 16 spp, no denoising,
no adaptive sampling; the seconds of the render call, as bench/run.py's cycles_seconds) and
by our CLI (`render --integrator path --spp 16 --threads 2`) on our export of the same
file, at the same resolution, alternating.
"""
import argparse
import datetime
import json
import os
import pathlib
import platform
import shutil
import statistics
import subprocess
import sys
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
SHARED = (ROOT / ".." / "shared").resolve()
WORK = ROOT / "target" / "bench" / "embree"
BIN = ROOT / "target" / "release" / "raytracer"
WILD = ["gltf-blender-io/tests/scenes/22_simple_GN.blend", "classroom/assets/lamps/lamps.blend"]
TILE, BLOCK = 16, 4

sys.path.insert(0, str(ROOT / "bench"))
from icosphere import icosphere  # noqa: E402
from run import cpu_model  # noqa: E402


# ---------------------------------------------------------------- files both tracers read

def write_triangles(path, v, f):
    """The C harness's triangle file: uint32 vertex and triangle counts, float32 xyz,
    uint32 abc."""
    v, f = np.ascontiguousarray(v, np.float32), np.ascontiguousarray(f, np.uint32)
    with open(path, "wb") as out:
        out.write(np.array([len(v), len(f)], np.uint32).tobytes())
        out.write(v.tobytes())
        out.write(f.tobytes())


def write_rays(path, o, d):
    np.ascontiguousarray(np.concatenate([o, d], axis=1), np.float32).tofile(path)


def write_obj(path, v, f):
    """float32 vertices written so that they read back exactly (9 significant digits)."""
    with open(path, "w") as out:
        np.savetxt(out, np.asarray(v, np.float32).astype(np.float64), fmt="v %.9g %.9g %.9g")
        np.savetxt(out, np.asarray(f) + 1, fmt="f %d %d %d")


def tile_order(W, H):
    """Pixel indices (row-major) in the order 16x16 tiles, 4x4 blocks inside, row by row."""
    y, x = np.divmod(np.arange(W * H), W)
    key = ((y // TILE) * ((W + TILE - 1) // TILE) + x // TILE) * TILE * TILE
    key += ((y % TILE) // BLOCK * (TILE // BLOCK) + (x % TILE) // BLOCK) * BLOCK * BLOCK
    key += (y % BLOCK) * BLOCK + x % BLOCK
    return np.argsort(key, kind="stable")


def look_at(loc, target, world_up=(0.0, 0.0, 1.0)):
    """Our scene format's camera (location, gaze, up) looking from loc at target."""
    loc = np.asarray(loc, float)
    gaze = np.asarray(target, float) - loc
    gaze /= np.linalg.norm(gaze)
    right = np.cross(gaze, world_up)
    right /= np.linalg.norm(right)
    return loc, gaze, np.cross(right, gaze)


def camera_rays(loc, gaze, up, W, H, focal=50.0, sensor=36.0):
    """Pixel centres of Blender's camera with AUTO sensor fit, as bench/run.py's mesh_case,
    in tile order."""
    right = np.cross(gaze, up)
    s = sensor / focal / max(W, H)
    xs = (np.arange(W) + 0.5 - W / 2) * s
    ys = (H / 2 - (np.arange(H) + 0.5)) * s
    X, Y = np.meshgrid(xs, ys)
    d = X[..., None] * right + Y[..., None] * up + gaze
    d = (d / np.linalg.norm(d, axis=-1, keepdims=True)).reshape(-1, 3)[tile_order(W, H)]
    return np.broadcast_to(loc, d.shape).astype(np.float32), d.astype(np.float32)


def random_rays(lo, hi, n, seed=1):
    """Incoherent rays: origins uniform in the box, directions uniform on the sphere."""
    rng = np.random.default_rng(seed)
    o = lo + (hi - lo) * rng.random((n, 3))
    d = rng.normal(size=(n, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    return o.astype(np.float32), d.astype(np.float32)


def scene_text(cam, W, H, meshes):
    loc, gaze, up = cam
    v = lambda a: " ".join(f"{x:.9g}" for x in a)  # noqa: E731
    return (
        "FORMAT raytracer 1\nSCENE_SETTINGS\nbackground_color 0 0 0\n"
        f"CAMERAS 1\nname Cam\nlocation {v(loc)}\ngaze {v(gaze)}\nup {v(up)}\nfocal 50\nsensor 36 24\n"
        f"resolution {W} {H}\nclip_start 0.001\nclip_end 1000\nLIGHTS 0\n"
        f"MESHES {len(meshes)}\n" + "".join(meshes)
    )


# ---------------------------------------------------------------- the synthetic cases

def displaced_grid(n=708):
    """n x n vertices over [-1, 1]^2 (2 (n-1)^2 triangles), heights of a few waves."""
    x = np.linspace(-1.0, 1.0, n)
    X, Y = np.meshgrid(x, x)
    Z = 0.08 * np.sin(7 * X) * np.cos(5 * Y) + 0.03 * np.sin(23 * X + 17 * Y) + 0.01 * np.cos(61 * X * Y)
    v = np.stack([X, Y, Z], -1).reshape(-1, 3)
    i = np.arange(n * n).reshape(n, n)
    a, b, c, d = i[:-1, :-1].ravel(), i[:-1, 1:].ravel(), i[1:, :-1].ravel(), i[1:, 1:].ravel()
    return v.astype(np.float32), np.concatenate([np.stack([a, b, d], 1), np.stack([a, d, c], 1)])


def sphere_positions(count=10000, half=10.0, seed=7):
    rng = np.random.default_rng(seed)
    return (rng.uniform(-half, half, (count, 3))).astype(np.float32)


SPHERE_SCALE = np.float32(0.25)  # a power of two: scaled vertices are exact in float32


def synthetic_cases():
    """(name, scene file, triangle file, [(ray label, ray file)]) for the generated scenes."""
    WORK.mkdir(parents=True, exist_ok=True)
    W, H = 1920, 1080
    cases = []

    v, f = icosphere(8)
    write_obj(WORK / "ico8.obj", v, f)
    cam = (np.array([0.0, -3.2, 0.0]), np.array([0.0, 1.0, 0.0]), np.array([0.0, 0.0, 1.0]))
    cases.append(("ico8", cam, v, f, ["name Ico\nobj ico8.obj\n"]))

    v, f = displaced_grid()
    write_obj(WORK / "grid.obj", v, f)
    cases.append(("grid", look_at((0.0, -2.3, 1.5), (0.0, 0.05, -0.1)), v, f, ["name Grid\nobj grid.obj\n"]))

    sv, sf = icosphere(1)
    write_obj(WORK / "sphere1.obj", sv, sf)
    pos = sphere_positions()
    # The shared sphere under each entry's matrix (scale, then translation), in world space
    # for Embree: x * 0.25 is exact, and the translation adds with one rounding, as glam's
    # transform_point3 does for a diagonal matrix.
    v = ((sv[None] * SPHERE_SCALE) + pos[:, None]).reshape(-1, 3)
    f = (sf[None] + (np.arange(len(pos)) * len(sv))[:, None, None]).reshape(-1, 3)
    s = f"{float(SPHERE_SCALE):.9g}"
    meshes = [f"name S{i}\nmatrix\n{s} 0 0 {p[0]:.9g}\n0 {s} 0 {p[1]:.9g}\n0 0 {s} {p[2]:.9g}\n0 0 0 1\nobj sphere1.obj\n"
              for i, p in enumerate(pos)]
    cases.append(("spheres", look_at((0.0, -38.0, 6.0), (0.0, 0.0, 0.0)), v, f, meshes))

    out = []
    for name, cam, v, f, meshes in cases:
        scene = WORK / f"{name}.txt"
        scene.write_text(scene_text(cam, W, H, meshes))
        tris = WORK / f"{name}.tris"
        write_triangles(tris, v, f)
        primary = WORK / f"{name}-primary.rays"
        write_rays(primary, *camera_rays(*cam, W, H))
        rand = WORK / f"{name}-random.rays"
        write_rays(rand, *random_rays(v.min(0), v.max(0), 1_000_000))
        out.append((name, scene, tris, [(f"primary {W}x{H}", primary), ("random 1M", rand)]))
    return out


# ---------------------------------------------------------------- bpy (in a subprocess)

def bpy_dump(blend, tris_path, rays_path, width):
    """In Blender: the evaluated scene's mesh triangles in world space (instances included,
    objects hidden for rendering left out) and the camera's primary rays, pixel centres in
    tile order, from the camera's view frame (shift, sensor fit and aspect included)."""
    import bpy

    bpy.ops.wm.open_mainfile(filepath=str(blend))
    scene = bpy.context.scene
    layer = bpy.context.view_layer
    dg = bpy.context.evaluated_depsgraph_get()
    verts, faces, base, objects = [], [], 0, 0
    for inst in dg.object_instances:
        ob = inst.object
        if ob.type != "MESH":
            continue
        owner = inst.parent.original if inst.is_instance else ob.original
        if owner.hide_render or not owner.visible_get(view_layer=layer):
            continue
        if not inst.is_instance and not inst.show_self:
            continue
        m = ob.to_mesh()
        m.calc_loop_triangles()
        co = np.empty(3 * len(m.vertices), np.float32)
        m.vertices.foreach_get("co", co)
        tri = np.empty(3 * len(m.loop_triangles), np.int64)
        m.loop_triangles.foreach_get("vertices", tri)
        ob.to_mesh_clear()
        mw = np.array(inst.matrix_world, dtype=np.float64)
        p = co.reshape(-1, 3).astype(np.float64) @ mw[:3, :3].T + mw[:3, 3]
        verts.append(p.astype(np.float32))
        faces.append(tri.reshape(-1, 3) + base)
        base += len(p)
        objects += 1
    write_triangles(tris_path, np.concatenate(verts), np.concatenate(faces))

    r = scene.render
    W = width
    H = round(width * r.resolution_y / r.resolution_x)
    r.resolution_x, r.resolution_y, r.resolution_percentage = W, H, 100
    cam = scene.camera
    assert cam.data.type == "PERSP", cam.data.type
    tr, br, bl, tl = (np.array(c, dtype=np.float64) for c in cam.data.view_frame(scene=scene))
    u = (np.arange(W) + 0.5) / W
    w = (np.arange(H) + 0.5) / H
    U, V = np.meshgrid(u, w)
    local = tl + U[..., None] * (tr - tl) + V[..., None] * (bl - tl)
    mw = np.array(cam.matrix_world, dtype=np.float64)
    rot = mw[:3, :3] / np.linalg.norm(mw[:3, :3], axis=0)
    d = local.reshape(-1, 3) @ rot.T
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    d = d[tile_order(W, H)]
    write_rays(rays_path, np.broadcast_to(mw[:3, 3], d.shape), d)
    print(json.dumps({"objects": objects, "triangles": int(sum(len(f) for f in faces)), "width": W, "height": H}))


def bpy_spheres_blend(out, width, height):
    """In Blender: the spheres case as a .blend (linked duplicates of one level-1 icosphere,
    each at 0.25 scale), over a floor, under a sun, seen by the spheres case's camera."""
    import bpy
    from mathutils import Vector

    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    sv, sf = icosphere(1)
    mesh = bpy.data.meshes.new("Sphere")
    mesh.from_pydata(sv.tolist(), [], sf.tolist())
    mat = bpy.data.materials.new("Grey")
    mat.use_nodes = True
    mesh.materials.append(mat)
    for i, p in enumerate(sphere_positions()):
        ob = bpy.data.objects.new(f"S{i}", mesh)
        ob.location = tuple(float(x) for x in p)
        ob.scale = (float(SPHERE_SCALE),) * 3
        scene.collection.objects.link(ob)
    floor = bpy.data.meshes.new("Floor")
    floor.from_pydata([(-40, -40, -10.5), (40, -40, -10.5), (40, 40, -10.5), (-40, 40, -10.5)], [], [(0, 1, 2, 3)])
    floor.materials.append(mat)
    scene.collection.objects.link(bpy.data.objects.new("Floor", floor))
    sun = bpy.data.lights.new("Sun", "SUN")
    sun.energy = 3.0
    sun_ob = bpy.data.objects.new("Sun", sun)
    sun_ob.rotation_euler = (0.6, 0.2, 0.4)
    scene.collection.objects.link(sun_ob)
    world = bpy.data.worlds.new("World")
    world.use_nodes = True
    world.node_tree.nodes["Background"].inputs["Color"].default_value = (0.05, 0.05, 0.06, 1.0)
    scene.world = world
    cam = bpy.data.cameras.new("Cam")
    cam.lens, cam.sensor_width = 50.0, 36.0
    cam_ob = bpy.data.objects.new("Cam", cam)
    cam_ob.location = (0.0, -38.0, 6.0)
    cam_ob.rotation_euler = (-Vector(cam_ob.location)).to_track_quat("-Z", "Y").to_euler()
    scene.collection.objects.link(cam_ob)
    scene.camera = cam_ob
    scene.render.resolution_x, scene.render.resolution_y, scene.render.resolution_percentage = width, height, 100
    scene.render.engine = "CYCLES"
    bpy.ops.wm.save_as_mainfile(filepath=str(out))


# ---------------------------------------------------------------- the two tracers

def embree_harness():
    """bench/embree/trace.c compiled against Debian's Embree 3 (installed when missing)."""
    if not pathlib.Path("/usr/include/embree3/rtcore.h").exists():
        print("embree3/rtcore.h missing: installing Debian's libembree-dev (apt-get install -y libembree-dev)", flush=True)
        subprocess.run(["apt-get", "install", "-y", "libembree-dev"], check=True,
                       env={**os.environ, "DEBIAN_FRONTEND": "noninteractive"})
    src, exe = ROOT / "bench" / "embree" / "trace.c", WORK / "trace"
    WORK.mkdir(parents=True, exist_ok=True)
    subprocess.run(["gcc", "-O3", "-march=native", "-Wall", "-o", str(exe), str(src), "-lembree3", "-lpthread", "-lm"], check=True)
    return exe


def ours_bench():
    """benches/rays.rs, built by `cargo bench --no-run` (the release profile: fat LTO)."""
    p = subprocess.run(["cargo", "bench", "--bench", "rays", "--no-run", "--message-format=json"], cwd=ROOT,
                       check=True, capture_output=True, text=True)
    for line in p.stdout.splitlines():
        msg = json.loads(line)
        if msg.get("reason") == "compiler-artifact" and msg["target"]["name"] == "rays" and msg.get("executable"):
            return msg["executable"]
    raise SystemExit("cargo bench --no-run built no `rays` executable")


def run_json(cmd):
    return json.loads(subprocess.run(list(map(str, cmd)), check=True, capture_output=True, text=True).stdout)


MODES = [("E", 1, 1), ("E", 1, 16), ("E", 2, 1), ("E", 2, 16),
         ("O", 1, 1), ("O", 1, 16), ("O", 1, 256), ("O", 2, 1), ("O", 2, 16), ("O", 2, 256)]
PAIRS = [(1, 1, 1), (1, 16, 16), (2, 1, 1), (2, 16, 16)]  # (threads, our mode, Embree's mode)


def measure(trace, rays_exe, scene, tris, rays, rounds, reps, quality):
    """`rounds` rounds of Embree then ours on one ray file; per-round Mrays/s by mode."""
    per = {m: [] for m in MODES}
    info = {}
    for _ in range(rounds):
        e = run_json([trace, tris, rays, "--threads", "1,2", "--modes", "1,16", "--reps", reps, "--quality", quality])
        o = run_json([rays_exe, scene, rays, "--threads", "1,2", "--modes", "1,16,256", "--reps", reps])
        for tag, js in (("E", e), ("O", o)):
            for r in js["runs"]:
                per[(tag, r["threads"], r["mode"])].append(r["mrays_per_s"])
                info[(tag, "hits", r["threads"], r["mode"])] = r["hits"]
                info[(tag, "t_sum", r["threads"], r["mode"])] = r["t_sum"]
            info.setdefault((tag, "build"), []).append(js["build_ms"])
        info["E", "native16"] = e.get("native_ray16")
        info["triangles"] = (e["triangles"], o["triangles"])
        info["rays"] = e["rays"]
    return per, info


def cycles_row(rounds, width, height):
    """Cycles and our path tracer on the spheres scene, alternating: seconds per round."""
    blend, scene = WORK / "spheres-lit.blend", WORK / "spheres-lit.txt"
    subprocess.run([sys.executable, __file__, "--bpy-spheres-blend", str(blend), str(width), str(height)], check=True,
                   capture_output=True)
    subprocess.run([sys.executable, str(ROOT / "blender" / "export_cli.py"), str(blend), str(scene)], check=True,
                   capture_output=True)
    cyc, ours, wall = [], [], []
    for _ in range(rounds):
        p = subprocess.run([sys.executable, str(SHARED / "tools" / "cycles_reference.py"), str(blend), str(WORK / "cycles.png"),
                            "--width", str(width), "--samples", "16", "--threads", "2"],
                           check=True, capture_output=True, text=True)
        cyc.append(float(p.stdout.strip().split("\n")[-1].split()[-2]))
        js = WORK / "ours-stats.json"
        t0 = time.perf_counter()
        subprocess.run([str(BIN), "render", str(scene), "-o", str(WORK / "ours.png"), "--integrator", "path", "--spp", "16",
                        "--threads", "2", "--resolution", f"{width}x{height}", "--stats-json", str(js), "--quiet"], check=True)
        wall.append(time.perf_counter() - t0)
        s = json.loads(js.read_text())
        ours.append((s["build_ms"] + s["render_ms"]) / 1e3)
        # Placed, not stored: the spheres are instances of one mesh since issue 32.
        tris = s.get("placed_triangles", s["triangles"])
    return cyc, ours, wall, tris


# ---------------------------------------------------------------- the table

def main():
    if len(sys.argv) > 1 and sys.argv[1] == "--bpy-dump":
        return bpy_dump(sys.argv[2], sys.argv[3], sys.argv[4], int(sys.argv[5]))
    if len(sys.argv) > 1 and sys.argv[1] == "--bpy-spheres-blend":
        return bpy_spheres_blend(sys.argv[2], int(sys.argv[3]), int(sys.argv[4]))
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--reps", type=int, default=3, help="timed passes inside each run (their median)")
    ap.add_argument("--quality", choices=["high", "medium"], default="high", help="Embree's build quality")
    ap.add_argument("--cases", default="", help="comma-separated case names (default: all)")
    ap.add_argument("--no-cycles", action="store_true")
    ap.add_argument("--cycles-rounds", type=int, default=3)
    ap.add_argument("--no-append", action="store_true")
    ap.add_argument("--label", default="")
    a = ap.parse_args()
    if shutil.which("gcc") is None:
        raise SystemExit("gcc is needed for the Embree harness")
    trace, rays_exe = embree_harness(), ours_bench()
    print(f"embree harness {trace}\nours {rays_exe}", flush=True)

    runs = []  # (case label, scene, tris, rays)
    for name, scene, tris, ray_files in synthetic_cases():
        for label, rays in ray_files:
            runs.append((f"{name} {label}", scene, tris, rays))
    for rel in WILD:
        blend = SHARED / "scenes" / "wild" / rel
        stem = blend.stem
        scene, tris, rays = WORK / f"{stem}.txt", WORK / f"{stem}.tris", WORK / f"{stem}.rays"
        subprocess.run([sys.executable, str(ROOT / "blender" / "export_cli.py"), str(blend), str(scene)], check=True,
                       capture_output=True)
        p = subprocess.run([sys.executable, __file__, "--bpy-dump", str(blend), str(tris), str(rays), "1920"],
                           check=True, capture_output=True, text=True)
        d = json.loads(p.stdout.strip().splitlines()[-1])
        runs.append((f"{stem}.blend ({d['objects']} mesh objects) primary {d['width']}x{d['height']}", scene, tris, rays))
    if a.cases:
        keep = a.cases.split(",")
        runs = [r for r in runs if any(r[0].startswith(k) for k in keep)]

    rows, native = [], None
    for label, scene, tris, rays in runs:
        print(f"{label} ...", flush=True)
        per, info = measure(trace, rays_exe, scene, tris, rays, a.rounds, a.reps, a.quality)
        med = {m: statistics.median(v) for m, v in per.items()}
        ratios = [statistics.median(o / e for o, e in zip(per["O", t, om], per["E", t, em])) for t, om, em in PAIRS]
        best = statistics.median(max(per["O", t, m][k] for m in (1, 16, 256)) / max(per["E", t, m][k] for m in (1, 16))
                                 for t in (1, 2) for k in range(a.rounds))
        eh, oh = info["E", "hits", 1, 1], info["O", "hits", 1, 1]
        consistent = all(info[tag, "hits", t, m] == (eh if tag == "E" else oh) for tag, t, m in MODES)
        et, ot = info["E", "t_sum", 1, 1], info["O", "t_sum", 1, 1]
        hits = f"{eh} / {oh}" + ("" if eh == oh else f" (ours {oh - eh:+d})") + ("" if consistent else " (modes disagree!)")
        tri_e, tri_o = info["triangles"]
        tris_cell = f"{tri_e}" if tri_e == tri_o else f"{tri_e} / ours {tri_o}"
        builds = f"{statistics.median(info['E', 'build']):.0f} / {statistics.median(info['O', 'build']):.0f}"
        rows.append([label, tris_cell, f"{info['rays']}",
                     *(f"{med[m]:.2f}" for m in MODES),
                     " / ".join(f"{r:.2f}" for r in ratios), f"{best:.2f}", hits,
                     f"{(ot - et) / et:+.1e}" if et else "-", builds])
        print(" | ".join(rows[-1]), flush=True)
        native = info["E", "native16"]

    head = ["case", "triangles", "rays",
            "Embree 1T x1", "Embree 1T x16", "Embree 2T x1", "Embree 2T x16",
            "ours 1T x1", "ours 1T c16", "ours 1T c256", "ours 2T x1", "ours 2T c16", "ours 2T c256",
            "ours/Embree 1T x1 / 1T 16 / 2T x1 / 2T 16", "best ours / best Embree", "hits Embree / ours",
            "t sum ours vs Embree", "build ms Embree / ours"]
    stamp = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    load = " ".join(f"{x:.1f}" for x in os.getloadavg())
    cmd = " ".join([".venv/bin/python bench/mesh_vs_embree.py", *sys.argv[1:]])
    text = (f"## {stamp} ours vs Embree 3.13 (C, bench/embree/trace.c) ({platform.machine()} {cpu_model()}, "
            f"{os.cpu_count()} cores, load {load}, {a.rounds} rounds of {a.reps} passes, medians){' ' + a.label if a.label else ''}\n\n"
            f"`{cmd}`. Mrays/s. Embree: one triangle geometry in world space, RTC_BUILD_QUALITY_{a.quality.upper()}, "
            f"default scene flags, rtcIntersect1 (x1) and rtcIntersect16 (x16; native 16-wide kernels: {native}); "
            "ours: Accel::intersect (x1) and intersect_coherent on groups of 16 and 256 (c16, c256). "
            "Camera rays tile by tile (4x4 blocks in 16x16 tiles). Ratios are paired round by round (x16 against c16); "
            "best = our best mode over Embree's best mode. Hits: rays that hit anything (the same in every mode "
            "and thread count unless marked). Builds: Embree's on its own threads, ours the whole scene build.\n\n"
            "| " + " | ".join(head) + " |\n|" + "---|" * len(head) + "\n"
            + "".join("| " + " | ".join(r) + " |\n" for r in rows))

    if not a.no_cycles:
        W, H = 960, 540
        print("cycles ...", flush=True)
        cyc, ours, wall, tris = cycles_row(a.cycles_rounds, W, H)
        ratio = statistics.median(o / c for o, c in zip(ours, cyc))
        text += (f"\nPath tracing, 16 spp, {W}x{H}, 2 threads, the spheres (10,000 linked duplicates of one "
                 f"80-triangle sphere) over a floor under a sun ({tris} triangles), built by bpy, exported by our "
                 f"exporter: Cycles (CPU, no denoising, no adaptive sampling; its render call, sync and BVH included) "
                 f"{statistics.median(cyc):.2f} s, ours (`render --integrator path --spp 16 --threads 2`; BVH build + "
                 f"render) {statistics.median(ours):.2f} s (the whole process {statistics.median(wall):.2f} s), "
                 f"ours/Cycles {ratio:.2f} ({a.cycles_rounds} rounds, alternating, paired).\n")
    print(text)
    if not a.no_append:
        with (ROOT / "bench" / "RESULTS.md").open("a") as f:
            f.write(text + "\n")


if __name__ == "__main__":
    main()
