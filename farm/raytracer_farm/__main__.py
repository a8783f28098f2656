"""``python -m raytracer_farm``: render a scene or a Blender animation on a Dask cluster.

    python -m raytracer_farm SCENE -o OUT [--frames 1-250] [--tiles 2x2] [--sample-parts 2]
        [--scheduler tcp://HOST:8786 | --workers N]

Exit codes: 0 done, 1 a part or a merge failed (the parts finished so far are kept: run the
same command again to go on), 2 bad arguments or input.
"""

from __future__ import annotations

import argparse
import pathlib
import sys

from .job import Binary, FarmError, blender_for_export, export_blend, plan_job


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="python -m raytracer_farm",
        description="Render a raytracer scene or a .blend on several machines with Dask: "
                    "frames, regions and sample ranges as tasks, merged into the frames.")
    p.add_argument("scene", type=pathlib.Path,
                   help="a .blend (exported with Blender first) or an exported scene; with "
                        "--frames, an exported scene's name has a run of # for the frame")
    p.add_argument("-o", "--output", required=True,
                   help="the picture (.png, .jpg, .ppm, or .exr for the linear image); with "
                        "--frames, a run of # for the frame number (frame_####.png)")
    p.add_argument("--frames", help="frames to render, e.g. 1-250 or 1-5,8")
    p.add_argument("--tiles", default="1x1", help="regions of each frame, COLUMNSxROWS (1x1)")
    p.add_argument("--sample-parts", type=int, default=1,
                   help="ranges of the sample sequence each region is split into (1)")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--scheduler", help="a Dask scheduler's address (tcp://host:8786); "
                                           "default: a cluster on this machine")
    where.add_argument("--workers", type=int, default=None,
                       help="the local cluster's workers (default: one per 2 cores)")
    p.add_argument("--threads-per-worker", type=int, default=None,
                   help="the local cluster's tasks at once per worker (default 1)")
    p.add_argument("--render-threads", type=int, default=None,
                   help="the renderer's threads in each task (default: the worker machine's "
                        "cores shared by its tasks)")
    p.add_argument("--job-dir", type=pathlib.Path, default=None,
                   help="where the parts are kept (default: .raytracer-farm/ beside the output); "
                        "the same job run again renders only the parts it lacks")
    p.add_argument("--retries", type=int, default=2,
                   help="times a failed part is tried again (a dead worker's parts are always "
                        "re-run)")
    p.add_argument("--raytracer", help="the renderer on this machine (plan, merge); default "
                                       "$RAYTRACER_BIN, `raytracer` on PATH, this checkout's")
    p.add_argument("--worker-raytracer",
                   help="the renderer's path on the workers (default: their RAYTRACER_BIN, this "
                        "machine's path when they have it, `raytracer` on their PATH)")
    p.add_argument("--blender", help="the Blender program that exports a .blend")
    p.add_argument("--blender-python", help="or a Python with the bpy module that exports it")
    for flag, what in (("--spp", "samples per pixel"), ("--resolution", "WxH"),
                       ("--integrator", "normals, whitted or path"), ("--camera", "camera name")):
        p.add_argument(flag, help=f"as raytracer render: {what}")
    denoise = p.add_mutually_exclusive_group()
    denoise.add_argument("--denoise", dest="denoise", action="store_true", default=None,
                         help="denoise each frame (default: as the scene asks)")
    denoise.add_argument("--no-denoise", dest="denoise", action="store_false")
    p.add_argument("-q", "--quiet", action="store_true", help="print nothing but errors")
    return p


def render_options(a) -> list[str]:
    out = []
    for flag in ("spp", "resolution", "integrator", "camera"):
        value = getattr(a, flag)
        if value is not None:
            out += [f"--{flag}", value]
    return out


def client_for(a):
    """The scheduler's client, or a local cluster's (closed with the client)."""
    import distributed
    if a.scheduler:
        return distributed.Client(a.scheduler), None
    import os
    workers = a.workers or max(1, (os.cpu_count() or 1) // 2)
    cluster = distributed.LocalCluster(n_workers=workers, threads_per_worker=a.threads_per_worker or 1,
                                       processes=True, dashboard_address=":0")
    return distributed.Client(cluster), cluster


def main(argv=None) -> int:
    a = parser().parse_args(argv)
    try:
        from .run import run_job
        binary = Binary.find(a.raytracer)
        output = pathlib.Path(a.output)
        job_dir = a.job_dir or output.parent / ".raytracer-farm" / output.name.replace("#", "")
        scene = a.scene
        if not scene.is_file() and not a.frames:
            raise FarmError(f"{scene}: no such file")
        if scene.suffix == ".blend":
            blender, blender_python = blender_for_export(a.blender, a.blender_python)
            scene = export_blend(scene, job_dir / "scene", a.frames, blender, blender_python)
        job = plan_job(binary, scene, a.output, job_dir, a.frames, a.tiles, a.sample_parts,
                       render_options(a))
        client, cluster = client_for(a)
        try:
            report = run_job(job, client, binary, a.worker_raytracer, a.retries, a.render_threads,
                             a.denoise, a.quiet)
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
    except FarmError as e:
        print(f"error: {e}", file=sys.stderr)
        return e.code
    if not a.quiet:
        print(f"{report.rendered} parts rendered, {report.skipped} kept from before, in "
              f"{report.wall_seconds:.1f} s ({report.render_seconds:.1f} s of rendering)",
              file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
