"""The function a Dask worker runs for one part: the scene and its files in, the part's EXR out.

The driver sends this module by value (cloudpickle), so a worker needs only Dask and the
``raytracer`` binary, not this package. Keep it self-contained: standard library only.
"""

from __future__ import annotations

import hashlib
import os
import pathlib
import platform
import shutil
import subprocess
import sys
import tempfile
import time


def _parent_death_signal():
    """On Linux, the renderer is killed with its worker: a worker killed by its PID must not
    leave an orphan render using the machine's cores."""
    if sys.platform.startswith("linux"):
        import ctypes
        import signal
        PR_SET_PDEATHSIG = 1
        ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGKILL)


def _binary(hint: str | None) -> str:
    """The driver's choice (``--worker-raytracer``), else ``$RAYTRACER_BIN`` on this machine,
    else the driver's own binary when this machine has that path, else ``raytracer`` on PATH."""
    explicit, driver = hint if isinstance(hint, tuple) else (hint, None)
    for c in (explicit, os.environ.get("RAYTRACER_BIN"), driver, shutil.which("raytracer")):
        if c and os.path.isfile(c):
            return c
    raise RuntimeError(f"this worker ({platform.node()}) has no raytracer binary: put it on "
                       "PATH or set RAYTRACER_BIN for the worker")


def _files_dir(files: dict[str, bytes], files_key: str) -> pathlib.Path:
    """The job's files on this machine, written once per worker machine under their content
    key (a directory renamed into place, so concurrent tasks never see half of it)."""
    root = pathlib.Path(tempfile.gettempdir()) / f"raytracer-farm-{os.getuid() if hasattr(os, 'getuid') else 0}"
    done = root / files_key[:32]
    if done.is_dir():
        return done
    root.mkdir(parents=True, exist_ok=True)
    staging = pathlib.Path(tempfile.mkdtemp(dir=root, prefix=".files-"))
    for name, data in files.items():
        path = staging / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(data)
    try:
        os.rename(staging, done)
    except OSError:
        shutil.rmtree(staging, ignore_errors=True)
        if not done.is_dir():
            raise
    return done


def _write_scene(directory: pathlib.Path, name: str, data: bytes) -> pathlib.Path:
    """The scene beside its files, under a name that holds its hash: frames and jobs that share
    the files never overwrite each other's scene."""
    path = directory / f"{hashlib.sha256(data).hexdigest()[:16]}-{name}"
    if not path.is_file():
        fd, tmp = tempfile.mkstemp(dir=directory, prefix=".scene-")
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        os.replace(tmp, path)
    return path


def render_part(binary: str | tuple, version: str, files: dict[str, bytes], files_key: str,
                scene_name: str, scene: bytes, args: list[str], threads: int | None) -> dict:
    """Renders one part and returns ``{"exr": bytes, "seconds", "worker"}``. ``threads``: the
    renderer's threads (None: this machine's cores shared by the worker's task slots)."""
    exe = _binary(binary)
    found = subprocess.run([exe, "--version"], capture_output=True, text=True).stdout.strip()
    if found != version:
        raise RuntimeError(f"{exe} is {found or 'not a raytracer'}, the job was planned with "
                           f"{version}: install the same raytracer on every worker")
    directory = _files_dir(files, files_key)
    scene_path = _write_scene(directory, scene_name, scene)
    if threads is None:
        threads = max(1, (os.cpu_count() or 1) // _task_slots())
    with tempfile.TemporaryDirectory(prefix="raytracer-part-") as tmp:
        out = pathlib.Path(tmp) / "part.exr"
        cmd = [exe, "render", str(scene_path), "-o", str(out), "--quiet", "--threads", str(threads),
               *args]
        start = time.perf_counter()
        p = subprocess.run(cmd, capture_output=True, text=True,
                           preexec_fn=_parent_death_signal if os.name == "posix" else None)
        seconds = time.perf_counter() - start
        if p.returncode != 0:
            raise RuntimeError(f"raytracer render {scene_name} {' '.join(args)} exited "
                               f"{p.returncode}:\n{p.stderr.strip()}")
        return {"exr": out.read_bytes(), "seconds": seconds, "worker": platform.node()}


def _task_slots() -> int:
    """How many tasks this worker runs at once (its Dask threads)."""
    try:
        from distributed import get_worker
        w = get_worker()
        return max(1, int(getattr(w.state, "nthreads", None) or w.nthreads))
    except (ImportError, ValueError, AttributeError):
        return 1
