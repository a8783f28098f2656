"""Build the installable extension zip of the add-on.

    python blender/build_zip.py [OUT_DIR]     (default: blender/dist)

The zip holds the package files at its root, next to blender_manifest.toml, as
`blender --command extension build` lays it out. Install it with
Edit > Preferences > Get Extensions > Install from Disk (Blender 4.2 or newer).
"""
import os
import re
import sys
import zipfile

HERE = os.path.dirname(os.path.abspath(__file__))
PACKAGE = os.path.join(HERE, "raytracer_export")


def manifest_field(name):
    with open(os.path.join(PACKAGE, "blender_manifest.toml"), encoding="utf-8") as f:
        m = re.search(rf'^{name}\s*=\s*"([^"]*)"', f.read(), re.M)
    if m is None:
        raise SystemExit(f"error: blender_manifest.toml has no {name}")
    return m.group(1)


def build(out_dir):
    os.makedirs(out_dir, exist_ok=True)
    zip_path = os.path.join(out_dir, f"{manifest_field('id')}-{manifest_field('version')}.zip")
    with zipfile.ZipFile(zip_path, "w", zipfile.ZIP_DEFLATED) as z:
        for root, dirs, files in os.walk(PACKAGE):
            dirs[:] = sorted(d for d in dirs if d != "__pycache__")
            for name in sorted(files):
                if name.endswith((".pyc", ".pyo")):
                    continue
                path = os.path.join(root, name)
                z.write(path, os.path.relpath(path, PACKAGE))
    return zip_path


if __name__ == "__main__":
    print(build(sys.argv[1] if len(sys.argv) > 1 else os.path.join(HERE, "dist")))
