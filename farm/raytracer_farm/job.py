"""A job on the driver's side: what to render, where its parts are kept, how frames are merged.

Everything here runs on the driver and calls the ``raytracer`` binary for the decisions that
belong to the renderer (``plan`` for the split, ``info`` for the files a scene reads, ``merge``
for the frames), so the split and the checks live in one place, the renderer.

A part is identified by a key: a hash of the scene's bytes, the files it reads, the render
arguments and the renderer's version. Parts are kept under the job directory by key, written
atomically, so a job run again (after a crash, a lost worker, Ctrl-C) renders only the parts it
does not have, and a changed scene never reuses a stale part.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
import pathlib
import re
import shutil
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parents[2]
EXPORT_CLI = ROOT / "blender" / "export_cli.py"


class FarmError(Exception):
    """A job that cannot be planned, rendered or merged, with the reason for the user and the
    exit code: 2 for bad input (as the renderer's), 1 for a failure on the way."""

    def __init__(self, message: str, code: int = 2):
        super().__init__(message)
        self.code = code


@dataclasses.dataclass(frozen=True)
class Binary:
    """The ``raytracer`` binary the driver runs (plan, info, merge)."""

    path: str

    @staticmethod
    def find(given: str | None) -> "Binary":
        """The given path, else ``$RAYTRACER_BIN``, else ``raytracer`` on ``PATH``, else this
        checkout's release build."""
        if given:
            if not pathlib.Path(given).is_file():
                raise FarmError(f"{given}: no such raytracer binary")
            return Binary(str(pathlib.Path(given).resolve()))
        candidates = [os.environ.get("RAYTRACER_BIN"), shutil.which("raytracer"),
                      str(ROOT / "target" / "release" / "raytracer")]
        for c in candidates:
            if c and pathlib.Path(c).is_file():
                return Binary(str(pathlib.Path(c).resolve()))
        raise FarmError("no raytracer binary: give --raytracer PATH, set RAYTRACER_BIN, put "
                        "`raytracer` on PATH, or build this checkout (cargo build --release)")

    def run(self, *args) -> str:
        p = subprocess.run([self.path, *map(str, args)], capture_output=True, text=True)
        if p.returncode != 0:
            what = " ".join(map(str, args[:2]))
            raise FarmError(f"raytracer {what} failed (exit {p.returncode}):\n{p.stderr.strip()}",
                            2 if p.returncode == 2 else 1)
        return p.stdout

    def version(self) -> str:
        return self.run("--version").strip()


@dataclasses.dataclass
class Task:
    """One part: ``raytracer render SCENE ARGS`` writes it, kept at ``path``."""

    frame: int | None
    index: int
    args: list[str]
    key: str
    path: pathlib.Path


@dataclasses.dataclass
class Frame:
    """A frame's scene, its parts and the picture they merge into."""

    number: int | None
    scene_name: str
    scene: bytes
    output: pathlib.Path
    tasks: list[Task]


@dataclasses.dataclass
class Job:
    """What a job renders: its frames, and the files (textures, OBJ meshes) their scenes
    read, by path relative to the scene (shared by all frames, shipped once)."""

    frames: list[Frame]
    files: dict[str, bytes]
    files_key: str
    version: str
    directory: pathlib.Path

    @property
    def tasks(self) -> list[Task]:
        return [t for f in self.frames for t in f.tasks]

    def missing(self) -> list[Task]:
        """The parts not yet on disk."""
        return [t for t in self.tasks if not t.path.is_file()]


def frame_name(pattern: str, frame: int | None) -> str:
    """``pattern`` with its (last) run of ``#`` replaced by the zero-padded frame, as Blender
    names frames; ``frame`` None: the pattern as it is."""
    runs = list(re.finditer(r"#+", pattern))
    if frame is None:
        return pattern
    if not runs:
        raise FarmError(f"{pattern}: several frames need a run of # in the name for the frame number")
    r = runs[-1]
    digits = f"{frame:0{len(r.group())}d}"
    return pattern[:r.start()] + digits + pattern[r.end():]


def export_blend(blend: pathlib.Path, out_dir: pathlib.Path, frames: str | None,
                 blender: str | None, blender_python: str | None) -> pathlib.Path:
    """Exports a .blend into ``out_dir`` (one scene per frame with ``frames``) and returns the
    scene path (with a ``####`` run for frames)."""
    out_dir.mkdir(parents=True, exist_ok=True)
    scene = out_dir / (blend.stem + ("_####.txt" if frames else ".txt"))
    options = [str(scene)] + (["--frames", frames] if frames else [])
    if blender:
        cmd = [blender, "-b", str(blend), "--python-exit-code", "1", "--python", str(EXPORT_CLI),
               "--", *options]
    else:
        cmd = [blender_python or sys.executable, str(EXPORT_CLI), str(blend), *options]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        raise FarmError(f"exporting {blend} failed (exit {p.returncode}):\n{p.stderr.strip()}",
                        2 if p.returncode == 2 else 1)
    for line in p.stderr.splitlines():
        if line.startswith("warning:"):
            print(f"export: {line}", file=sys.stderr)
    return scene


def blender_for_export(blender: str | None, blender_python: str | None) -> tuple[str | None, str | None]:
    """Which Blender exports a .blend: the one given, else this Python if it has bpy, else
    ``blender`` on PATH."""
    if blender or blender_python:
        return blender, blender_python
    import importlib.util
    if importlib.util.find_spec("bpy") is not None:
        return None, sys.executable
    found = shutil.which("blender")
    if found:
        return found, None
    raise FarmError("a .blend needs Blender to export it: give --blender PATH (the Blender "
                    "program) or --blender-python PY (a Python with the bpy module)")


def _digest(*parts: bytes) -> str:
    h = hashlib.sha256()
    for p in parts:
        h.update(len(p).to_bytes(8, "little"))
        h.update(p)
    return h.hexdigest()


def _safe_relative(relative: str, path: str) -> str:
    """The name a file travels under: its path relative to the scene, without climbing out
    of the scene's directory (the renderer also finds a file by its name beside the scene)."""
    rel = pathlib.PurePosixPath(relative.replace("\\", "/"))
    if rel.is_absolute() or ".." in rel.parts or not rel.parts:
        return pathlib.Path(path).name
    return str(rel)


def _read_files(binary: Binary, scene: pathlib.Path, into: dict[str, bytes]) -> None:
    info = json.loads(binary.run("info", scene, "--json"))
    for f in info.get("files", []):
        name = _safe_relative(f["relative"], f["path"])
        data = pathlib.Path(f["path"]).read_bytes()
        if into.setdefault(name, data) != data:
            raise FarmError(f"{scene}: two different files travel as {name}; give them "
                            "different names")


def plan_job(binary: Binary, scene: pathlib.Path, output: str, directory: pathlib.Path,
             frames: str | None = None, tiles: str = "1x1", sample_parts: int = 1,
             render_options: list[str] = ()) -> Job:
    """Plans a job of an exported scene (``scene`` with a run of ``#`` when ``frames``):
    ``raytracer plan`` splits it, ``raytracer info`` lists the files each frame reads.
    ``render_options`` are plan's options that change the render (``--spp 64``)."""
    cmd = ["plan", scene, "--tiles", tiles, "--sample-parts", sample_parts, *render_options]
    if frames:
        cmd += ["--frames", frames]
    planned = json.loads(binary.run(*cmd))
    version = binary.version()
    files: dict[str, bytes] = {}
    scenes: dict[str, bytes] = {}
    for t in planned["tasks"]:
        if t["scene"] not in scenes:
            scenes[t["scene"]] = pathlib.Path(t["scene"]).read_bytes()
            _read_files(binary, pathlib.Path(t["scene"]), files)
    files_key = _digest(*(x for name in sorted(files) for x in (name.encode(), files[name])))
    by_frame: dict[int | None, Frame] = {}
    for t in planned["tasks"]:
        number = t["frame"]
        if number not in by_frame:
            by_frame[number] = Frame(number, pathlib.Path(t["scene"]).name, scenes[t["scene"]],
                                     pathlib.Path(frame_name(output, number)), [])
        frame = by_frame[number]
        key = _digest(frame.scene, files_key.encode(), json.dumps(t["args"]).encode(),
                      version.encode())[:20]
        stem = "still" if number is None else f"frame{number:06d}"
        path = directory / "parts" / stem / f"part{len(frame.tasks):04d}-{key}.exr"
        frame.tasks.append(Task(number, len(frame.tasks), t["args"], key, path))
    return Job(list(by_frame.values()), files, files_key, version, directory)


def keep_part(task: Task, data: bytes) -> None:
    """Writes a finished part where the job keeps it: a temporary file, then a rename, so a
    killed driver never leaves a torn part that a later run would take as done."""
    task.path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=task.path.parent, prefix=".part-", suffix=".exr")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        os.replace(tmp, task.path)
    except BaseException:
        pathlib.Path(tmp).unlink(missing_ok=True)
        raise


def merge_frame(binary: Binary, frame: Frame, denoise: bool | None) -> None:
    """``raytracer merge`` of the frame's parts into its output (which the renderer writes
    atomically, through the view the scene asks for)."""
    frame.output.parent.mkdir(parents=True, exist_ok=True)
    flags = {None: [], True: ["--denoise"], False: ["--no-denoise"]}[denoise]
    binary.run("merge", frame.output, *(t.path for t in frame.tasks), *flags, "--quiet")
