"""Build the installable extension zip of the add-on.

    python blender/build_zip.py [OUT_DIR] [--binary PATH]     (default OUT_DIR: blender/dist)

The zip holds the package files at its root, next to blender_manifest.toml, as
`blender --command extension build` lays it out. Install it with
Edit > Preferences > Get Extensions > Install from Disk (Blender 4.2 or newer).

``--binary PATH`` puts a renderer program into the zip (as ``bin/raytracer``), where the
render engine finds it without any setting. A program runs on one platform only, so the
zip's manifest then names this machine's platform and the zip's name ends with it, as
``extension build --split-platforms`` names its zips.
"""
import argparse
import os
import platform
import re
import sys
import zipfile

HERE = os.path.dirname(os.path.abspath(__file__))
PACKAGE = os.path.join(HERE, "raytracer_export")
MANIFEST = "blender_manifest.toml"


def manifest_text():
    with open(os.path.join(PACKAGE, MANIFEST), encoding="utf-8") as f:
        return f.read()


def manifest_field(name):
    m = re.search(rf'^{name}\s*=\s*"([^"]*)"', manifest_text(), re.M)
    if m is None:
        raise SystemExit(f"error: {MANIFEST} has no {name}")
    return m.group(1)


def host_platform():
    """This machine's platform as Blender's extension manifests name it."""
    system = {"win32": "windows", "darwin": "macos"}.get(sys.platform, "linux")
    machine = platform.machine().lower()
    arch = "arm64" if machine in ("arm64", "aarch64") else "x64"
    return f"{system}-{arch}"


def build(out_dir, binary=None):
    os.makedirs(out_dir, exist_ok=True)
    name = f"{manifest_field('id')}-{manifest_field('version')}"
    manifest = manifest_text()
    if binary is not None:
        if not os.path.isfile(binary):
            raise SystemExit(f"error: the renderer program to bundle does not exist: {binary}")
        plat = host_platform()
        name += "-" + plat.replace("-", "_")
        # Before the first table ([permissions]), or it would belong to that table.
        line = f'platforms = ["{plat}"]\n\n'
        at = manifest.find("\n[") + 1
        manifest = manifest[:at] + line + manifest[at:] if at else manifest + "\n" + line
    zip_path = os.path.join(out_dir, f"{name}.zip")
    with zipfile.ZipFile(zip_path, "w", zipfile.ZIP_DEFLATED) as z:
        for root, dirs, files in os.walk(PACKAGE):
            dirs[:] = sorted(d for d in dirs if d != "__pycache__")
            for file_name in sorted(files):
                if file_name.endswith((".pyc", ".pyo")):
                    continue
                path = os.path.join(root, file_name)
                arcname = os.path.relpath(path, PACKAGE)
                if arcname == MANIFEST:
                    z.writestr(MANIFEST, manifest)
                else:
                    z.write(path, arcname)
        if binary is not None:
            exe = "raytracer.exe" if sys.platform == "win32" else "raytracer"
            info = zipfile.ZipInfo(f"bin/{exe}")
            info.compress_type = zipfile.ZIP_DEFLATED
            info.external_attr = 0o100755 << 16  # executable where unzip keeps modes
            with open(binary, "rb") as f:
                z.writestr(info, f.read())
    return zip_path


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description="Build the add-on's extension zip.")
    parser.add_argument("out_dir", nargs="?", default=os.path.join(HERE, "dist"))
    parser.add_argument("--binary", help="a raytracer program to bundle as bin/raytracer")
    args = parser.parse_args()
    print(build(args.out_dir, args.binary))
