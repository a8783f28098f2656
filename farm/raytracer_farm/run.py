"""Runs a planned job on a Dask client: ship the data once, one task per missing part, keep
each part as it arrives, then merge the frames.

Dask does the distributed work: it places tasks on workers, moves the scattered files to the
workers that need them, and re-runs the tasks of a worker that dies (``allowed-failures``);
``retries`` re-runs a task whose render failed (a full disk, a killed renderer).
"""

from __future__ import annotations

import dataclasses
import sys
import time

import cloudpickle
import distributed

from . import worker
from .job import Binary, FarmError, Job, keep_part, merge_frame

# Workers receive the task function by value: they need Dask and the binary, not this package.
cloudpickle.register_pickle_by_value(worker)


@dataclasses.dataclass
class Report:
    """What a run did: parts rendered and skipped (already kept), wall time, the renderer's
    time summed over the parts (the rest of the wall time is overhead and waiting)."""

    rendered: int
    skipped: int
    wall_seconds: float
    render_seconds: float


class Progress:
    """A bar on a terminal, else one line per part (for logs and farms' job output)."""

    def __init__(self, total: int, quiet: bool):
        self.total, self.done, self.quiet = total, 0, quiet
        self.start = time.perf_counter()
        self.bar = sys.stderr.isatty()

    def part(self, task, result) -> None:
        self.done += 1
        if self.quiet:
            return
        elapsed = time.perf_counter() - self.start
        if self.bar:
            width = 30
            filled = width * self.done // max(1, self.total)
            sys.stderr.write(f"\r[{'#' * filled}{' ' * (width - filled)}] {self.done}/{self.total} "
                             f"parts, {elapsed:.1f} s")
            if self.done == self.total:
                sys.stderr.write("\n")
            sys.stderr.flush()
        else:
            frame = "" if task.frame is None else f"frame {task.frame} "
            print(f"part {self.done}/{self.total}: {frame}part {task.index} in "
                  f"{result['seconds']:.2f} s on {result['worker']} ({elapsed:.1f} s)",
                  file=sys.stderr, flush=True)


def run_job(job: Job, client: distributed.Client, binary: Binary, worker_binary: str | None = None,
            retries: int = 2, threads: int | None = None, denoise: bool | None = None,
            quiet: bool = False) -> Report:
    """Renders the job's missing parts on ``client``'s workers, then merges every frame.
    ``worker_binary``: the renderer's path on the workers (default: theirs, see
    ``worker._binary``); ``threads``: the renderer's threads per part (default: the worker
    machine's cores shared by its task slots)."""
    start = time.perf_counter()
    todo = job.missing()
    progress = Progress(len(todo), quiet)
    render_seconds = 0.0
    if todo:
        # One future for all the files (a dict would scatter file by file), one per scene.
        files = client.scatter([job.files])[0]
        scene_futures = client.scatter([f.scene for f in job.frames])
        scenes = {id(f): s for f, s in zip(job.frames, scene_futures)}
        frame_of = {id(t): f for f in job.frames for t in f.tasks}
        hint = (worker_binary, binary.path)
        futures = {}
        for t in todo:
            frame = frame_of[id(t)]
            fut = client.submit(worker.render_part, hint, job.version, files, job.files_key,
                                frame.scene_name, scenes[id(frame)], t.args, threads,
                                key=f"raytracer-part-{t.frame}-{t.index}-{t.key}", retries=retries, pure=False)
            futures[fut] = t
        try:
            for fut in distributed.as_completed(futures):
                t = futures[fut]
                try:
                    result = fut.result()
                except Exception as e:
                    raise FarmError(f"part {t.index} of frame {t.frame} failed after {retries} "
                                    f"retries: {e}", 1) from e
                keep_part(t, result["exr"])
                render_seconds += result["seconds"]
                progress.part(t, result)
        finally:
            # Only reached with work left on an error or Ctrl-C: stop the parts still queued.
            for fut in futures:
                if not fut.done():
                    fut.cancel()
    for frame in job.frames:
        merge_frame(binary, frame, denoise)
        if not quiet:
            print(f"wrote {frame.output}", file=sys.stderr)
    return Report(len(todo), len(job.tasks) - len(todo), time.perf_counter() - start, render_seconds)
