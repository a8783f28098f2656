"""The farm driver on a real Dask cluster: a LocalCluster on loopback, 2 worker processes of
1 thread each (issue 31). What a job renders across workers must equal what one machine
renders: regions bit for bit, sample ranges within 1e-6, frames of an animation as the
frames rendered one by one, also when a worker is killed in the middle, also when the job is
run again over the parts it kept.

The scenes travel with the tasks: each job is planned from a copy of its files that is
deleted before the workers run, so a worker that read the driver's files would fail."""
import os
import pathlib
import shutil
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import OpenEXR
import psutil
import pytest

from conftest import ROOT, SHARED, run

distributed = pytest.importorskip("distributed")
from raytracer_farm import plan_job, run_job  # noqa: E402
from raytracer_farm.job import Binary  # noqa: E402

SCENE = SHARED / "scenes" / "seed-ascii" / "Test2.txt"  # with its image texture, tex2.jpg
OPTIONS = ["--integrator", "path", "--resolution", "96x54"]


@pytest.fixture(scope="module")
def cluster():
    c = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                 dashboard_address=":0", host="127.0.0.1")
    client = distributed.Client(c)
    yield client
    client.close()
    c.close()


@pytest.fixture(scope="module")
def binary(raytracer):
    return Binary.find(str(raytracer))


def channels(path):
    """The EXR's channels by name (all parts), as float arrays."""
    return {k: np.asarray(v.pixels, dtype=np.float64)
            for part in OpenEXR.File(str(path)).parts for k, v in part.channels.items()}


def copied_scene(tmp_path):
    """Test2 and its texture in a directory of their own, to delete once planned."""
    src = tmp_path / "src"
    src.mkdir()
    shutil.copy(SCENE, src)
    shutil.copy(SCENE.parent / "tex2.jpg", src)
    return src / SCENE.name


def one_machine(raytracer, scene, out, *options):
    run([raytracer, "render", scene, "-o", out, "--quiet", *options])
    return channels(out)


def farm(binary, cluster, scene, out, tmp_path, tiles="1x1", sample_parts=1, options=OPTIONS,
         frames=None, forget_source=True):
    job = plan_job(binary, scene, str(out), tmp_path / "job", frames, tiles, sample_parts, options)
    if forget_source:
        shutil.rmtree(scene.parent)
    return job, run_job(job, cluster, binary, quiet=True)


def test_regions_are_the_pixels_of_the_one_machine_render(raytracer, binary, cluster, tmp_path):
    options = OPTIONS + ["--spp", "16"]
    reference = one_machine(raytracer, SCENE, tmp_path / "one.exr", *options)
    job, report = farm(binary, cluster, copied_scene(tmp_path), tmp_path / "farm.exr", tmp_path,
                       tiles="2x2", options=options)
    assert (report.rendered, len(job.tasks)) == (4, 4)
    merged = channels(tmp_path / "farm.exr")
    assert merged.keys() == reference.keys()
    for name in reference:
        np.testing.assert_array_equal(merged[name], reference[name], err_msg=name)


def test_sample_ranges_merge_to_the_one_machine_render(raytracer, binary, cluster, tmp_path):
    options = OPTIONS + ["--spp", "32"]
    reference = one_machine(raytracer, SCENE, tmp_path / "one.exr", *options)
    _, report = farm(binary, cluster, copied_scene(tmp_path), tmp_path / "farm.exr", tmp_path,
                     sample_parts=2, options=options)
    assert report.rendered == 2
    merged = channels(tmp_path / "farm.exr")
    assert merged.keys() == reference.keys()
    for name, ref in reference.items():
        assert np.abs(merged[name] - ref).max() <= 1e-6 * max(1.0, np.abs(ref).max()), name
    # A half differs from the whole: the merge is what makes them equal.
    half = channels(sorted((tmp_path / "job" / "parts" / "still").glob("part*.exr"))[0])
    assert np.abs(half["RGB"] - reference["RGB"]).max() > 1e-3


def test_a_job_run_again_renders_only_the_parts_it_lacks(raytracer, binary, cluster, tmp_path):
    options = OPTIONS + ["--spp", "8"]
    scene = copied_scene(tmp_path)
    job, first = farm(binary, cluster, scene, tmp_path / "farm.png", tmp_path, tiles="3x1",
                      sample_parts=2, options=options, forget_source=False)
    assert (first.rendered, first.skipped) == (6, 0)
    picture = (tmp_path / "farm.png").read_bytes()
    kept = {t.path: t.path.stat().st_mtime_ns for t in job.tasks}
    lost = job.tasks[1].path, job.tasks[4].path
    for p in lost:
        p.unlink()
    (tmp_path / "farm.png").unlink()
    job, again = farm(binary, cluster, scene, tmp_path / "farm.png", tmp_path, tiles="3x1",
                      sample_parts=2, options=options)
    assert (again.rendered, again.skipped) == (2, 4)
    for t in job.tasks:
        if t.path not in lost:
            assert t.path.stat().st_mtime_ns == kept[t.path], "a kept part was rendered again"
    assert (tmp_path / "farm.png").read_bytes() == picture


def test_a_changed_scene_renders_anew(binary, tmp_path):
    scene = copied_scene(tmp_path)
    a = plan_job(binary, scene, str(tmp_path / "o.png"), tmp_path / "job", None, "2x1", 1, OPTIONS)
    scene.write_text(scene.read_text() + "\n# changed\n")
    b = plan_job(binary, scene, str(tmp_path / "o.png"), tmp_path / "job", None, "2x1", 1, OPTIONS)
    assert {t.key for t in a.tasks}.isdisjoint(t.key for t in b.tasks)


def test_a_worker_killed_in_the_middle_changes_nothing(raytracer, binary, cluster, tmp_path):
    # Parts of ~2 s each, so that the kill lands while a part renders.
    options = ["--integrator", "path", "--resolution", "320x180", "--spp", "256"]
    reference = one_machine(raytracer, SCENE, tmp_path / "one.exr", *options)
    scene = copied_scene(tmp_path)
    job = plan_job(binary, scene, str(tmp_path / "farm.exr"), tmp_path / "job", None, "4x2", 1,
                   options)
    shutil.rmtree(scene.parent)
    killed, orphans = [], []

    def kill_a_busy_worker():
        # Once the first part is in, kill (SIGKILL, by PID) the worker whose render started
        # last: its part is far from done.
        deadline = time.time() + 120
        while time.time() < deadline and not any(t.path.exists() for t in job.tasks):
            time.sleep(0.02)
        time.sleep(0.2)
        renders = [(c.create_time(), pid, c) for pid in cluster.run(os.getpid).values()
                   for c in psutil.Process(pid).children(recursive=True) if c.name() == "raytracer"]
        if renders:
            _, pid, render = max(renders, key=lambda r: r[0])
            os.kill(pid, signal.SIGKILL)
            killed.append(render)
            # Its render dies with it (no orphan keeps the cores busy).
            _, alive = psutil.wait_procs([render], timeout=1.0)
            orphans.extend(c for c in alive if running(c))

    t = threading.Thread(target=kill_a_busy_worker)
    t.start()
    report = run_job(job, cluster, binary, quiet=True)
    t.join()
    assert killed, "no worker was rendering to be killed"
    assert not orphans, f"renders outlived their killed worker: {orphans}"
    assert report.rendered == 8
    merged = channels(tmp_path / "farm.exr")
    for name in reference:
        np.testing.assert_array_equal(merged[name], reference[name], err_msg=name)
    cluster.wait_for_workers(2, timeout=60)  # the nanny restarts it for the next tests


def running(process):
    """Alive and not a zombie (a dead orphan stays a zombie where nobody reaps it)."""
    try:
        return process.status() != psutil.STATUS_ZOMBIE
    except psutil.NoSuchProcess:
        return False


def animation(tmp_path):
    """A .blend of 5 frames: a cube moving along x and turning, with motion blur on."""
    import math

    import bpy
    from test_motion_blur_vs_cycles import _keys
    from test_path_vs_cycles import add_light, new_scene
    from conftest import material

    scene = new_scene((0.3, 0.4, 0.6), 1.0)
    scene.render.resolution_x, scene.render.resolution_y = 64, 36
    scene.cycles.samples = 8
    scene.render.use_motion_blur = True
    scene.frame_start, scene.frame_end = 1, 5
    bpy.ops.mesh.primitive_plane_add(size=30)
    bpy.context.object.data.materials.append(material("Floor", "ShaderNodeBsdfDiffuse"))
    bpy.ops.mesh.primitive_cube_add(size=1.2)
    cube = bpy.context.object
    cube.data.materials.append(material("Red", "ShaderNodeBsdfDiffuse", Color=(0.8, 0.15, 0.1, 1)))
    for frame, x in ((1, -3.0), (5, 3.0)):
        cube.location = (x, 0, 0.8)
        cube.rotation_euler = (0, 0, math.radians(30 * frame))
        cube.keyframe_insert("location", frame=frame)
        cube.keyframe_insert("rotation_euler", frame=frame)
    add_light(scene, "SUN", (0, 0, 5), 3.0, rotation=(math.radians(35), 0, 0))
    blend = tmp_path / "anim.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(blend))
    return blend


def test_an_animation_renders_as_its_frames_one_by_one(raytracer, cluster, tmp_path):
    blend = animation(tmp_path)
    out = tmp_path / "frames" / "f_####.exr"
    # The driver's command line, as a user runs it, on the test's cluster.
    p = subprocess.run([sys.executable, "-m", "raytracer_farm", blend, "--frames", "1-5",
                        "-o", out, "--tiles", "2x1", "--raytracer", raytracer,
                        "--scheduler", cluster.scheduler.address],
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert "10 parts rendered" in p.stderr
    run([sys.executable, ROOT / "blender" / "export_cli.py", blend, tmp_path / "one_####.txt",
         "--frames", "1-5"])
    assert "motion_blur 1" in (tmp_path / "one_0003.txt").read_text()
    frames = [channels(tmp_path / "frames" / f"f_{n:04d}.exr") for n in range(1, 6)]
    for n, merged in enumerate(frames, start=1):
        reference = one_machine(raytracer, tmp_path / f"one_{n:04d}.txt", tmp_path / f"one_{n}.exr")
        for name in reference:
            np.testing.assert_array_equal(merged[name], reference[name], err_msg=f"frame {n} {name}")
    # The cube moves: the frames differ from each other.
    assert np.abs(frames[0]["RGB"] - frames[4]["RGB"]).max() > 0.05


def test_bad_input_is_exit_2_with_the_reason(raytracer, tmp_path):
    p = subprocess.run([sys.executable, "-m", "raytracer_farm", tmp_path / "missing.txt",
                        "-o", tmp_path / "o.png", "--raytracer", raytracer],
                       capture_output=True, text=True)
    assert p.returncode == 2 and "missing.txt: no such file" in p.stderr, p.stderr
    p = subprocess.run([sys.executable, "-m", "raytracer_farm", SCENE, "--frames", "1-3",
                        "-o", tmp_path / "o.png", "--raytracer", raytracer],
                       capture_output=True, text=True)
    assert p.returncode == 2 and "run of #" in p.stderr, p.stderr
    assert not (tmp_path / "o.png").exists()
    p = subprocess.run([sys.executable, "-m", "raytracer_farm", SCENE, "-o", tmp_path / "o.png",
                        "--raytracer", tmp_path / "no-such-raytracer"], capture_output=True, text=True)
    assert p.returncode == 2 and "no-such-raytracer: no such raytracer binary" in p.stderr, p.stderr
