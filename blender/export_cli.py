"""Headless export of a .blend file to the raytracer's scene format.

Inside Blender:
    blender -b SCENE.blend --python-exit-code 1 --python blender/export_cli.py -- OUT.txt [options]
With Blender as a Python module (bpy):
    python blender/export_cli.py SCENE.blend OUT.txt [options]

Options: --selection-only, --no-apply-modifiers, --copy-textures, --frame N (or
--frames 1-250 with a #### in OUT),
--primitives analytic|mesh, --verbose.
Warnings go to stderr as `warning: object 'X', material 'Y', node 'Z': ...`, one line per
kind of problem with a count and a few names (``--verbose``: one line per warning).
Exit codes: 0 success, 1 export or write failure, 2 bad arguments or missing scene file.
"""
import argparse
import os
import sys
import traceback

HERE = os.path.dirname(os.path.abspath(__file__))


class CliError(Exception):
    def __init__(self, message, code):
        super().__init__(message)
        self.code = code


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        raise CliError(f"{self.prog}: {message}", 2)


def make_parser(with_scene):
    p = _Parser(prog="export_cli.py", description="Export a Blender scene for the raytracer.")
    if with_scene:
        p.add_argument("scene", help="the .blend file to export")
    p.add_argument("output", help="the scene file to write (.txt)")
    p.add_argument("--selection-only", action="store_true",
                   help="export only the selected objects")
    p.add_argument("--no-apply-modifiers", dest="apply_modifiers", action="store_false",
                   help="export meshes without their modifiers")
    p.add_argument("--copy-textures", action="store_true",
                   help="copy image textures next to the output and refer to them by name")
    frames = p.add_mutually_exclusive_group()
    frames.add_argument("--frame", type=int, default=None,
                        help="frame to export (default: current)")
    frames.add_argument("--frames", type=parse_frames, default=None,
                        help="frames to export, one file each, e.g. 1-250 or 1-5,8: the output "
                             "names a run of # that each frame's number replaces "
                             "(scene_####.txt), as Blender names frames")
    p.add_argument("--primitives", choices=("analytic", "mesh"), default="mesh",
                   help="analytic: meshes that are exactly a named primitive become that "
                        "shape (the seed's format); mesh: every mesh as its triangles, as "
                        "Blender renders it")
    p.add_argument("--verbose", action="store_true",
                   help="print every warning, not one line per kind of problem")
    return p


def parse_frames(text):
    """``1-5,8`` -> [1, 2, 3, 4, 5, 8] (what the renderer's --frames takes)."""
    frames = []
    for part in text.split(","):
        low, sep, high = part.strip().partition("-")
        try:
            a, b = (int(low), int(high)) if sep and low else (int(part), int(part))
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected frames like 1-5,8, found '{part}'")
        if a > b:
            raise argparse.ArgumentTypeError(f"expected a range low-high, found '{part}'")
        frames.extend(range(a, b + 1))
    return frames


def frame_path(path, frame):
    """``path`` with its last run of ``#`` replaced by the zero-padded frame number; None
    when it has none."""
    end = path.rfind("#") + 1
    if not end:
        return None
    start = len(path[:end].rstrip("#"))
    return f"{path[:start]}{frame:0{end - start}d}{path[end:]}"


def split_argv(argv):
    """(inside_blender, our arguments).

    Blender passes its own arguments first and ours after ``--``; a plain Python run
    has the script name first.
    """
    if "--" in argv:
        return True, argv[argv.index("--") + 1:]
    return False, argv[1:]


def check_output(path):
    out_dir = os.path.dirname(os.path.abspath(path)) or "."
    if not os.path.isdir(out_dir):
        raise CliError(f"error: output directory does not exist: {out_dir}", 1)
    if os.path.isdir(path):
        raise CliError(f"error: output path is a directory: {path}", 1)
    if not os.access(out_dir, os.W_OK) or (os.path.exists(path) and not os.access(path, os.W_OK)):
        raise CliError(f"error: output is not writable: {path}", 1)


def run(argv):
    inside, args_in = split_argv(argv)
    args = make_parser(with_scene=not inside).parse_args(args_in)
    if not inside:
        if not os.path.isfile(args.scene):
            raise CliError(f"error: scene file not found: {args.scene}", 2)
    if args.frames is not None and frame_path(args.output, 0) is None:
        raise CliError(f"error: --frames writes one file per frame: give the output a run of # "
                       f"for the frame number (scene_####.txt), found {args.output}", 2)
    outputs = ([(args.output, args.frame)] if args.frames is None else
               [(frame_path(args.output, f), f) for f in args.frames])
    for output, _ in outputs:
        check_output(output)
    try:
        import bpy
    except ImportError:
        raise CliError("error: bpy is not available; run inside Blender or install the bpy "
                       "module (scripts/venv.sh)", 1)
    if not inside:
        try:
            bpy.ops.wm.open_mainfile(filepath=os.path.abspath(args.scene))
        except RuntimeError as exc:
            raise CliError(f"error: cannot open {args.scene}: {exc}", 2)
    if HERE not in sys.path:
        sys.path.insert(0, HERE)
    from raytracer_export import engine, properties

    # Without the add-on, Blender reads a scene rendered by it as an EEVEE scene and hides
    # its settings (they stay in the file): the engine and its settings are registered for
    # the export, and only for it (a script may enable the add-on afterwards).
    borrowed = not hasattr(bpy.types.Scene, "raytracer")
    if borrowed:
        properties.register_settings()
        engine.register()
    try:
        for output, frame in outputs:
            export_one(args, output, frame)
    finally:
        if borrowed:
            engine.unregister()
            properties.unregister_settings()
    return 0


def export_one(args, output, frame):
    import bpy
    from raytracer_export.context import ExportOptions, summarize
    from raytracer_export.exporter import export_scene, write_file

    options = ExportOptions(selection_only=args.selection_only,
                            apply_modifiers=args.apply_modifiers,
                            copy_textures=args.copy_textures, frame=frame,
                            primitives=args.primitives)
    ctx = export_scene(bpy.context, os.path.abspath(output), options)
    try:
        write_file(output, ctx)
    except OSError as exc:
        raise CliError(f"error: cannot write {output}: {exc}", 1)
    lines = [str(w) for w in ctx.warnings] if args.verbose else summarize(ctx.warnings)
    for line in lines:
        print(line, file=sys.stderr)
    kinds = "" if args.verbose else f" of {len(lines)} kinds"
    print(f"exported {output} ({len(ctx.warnings)} warnings{kinds})")


def main(argv=None):
    argv = sys.argv if argv is None else argv
    try:
        code = run(argv)
    except CliError as exc:
        print(exc, file=sys.stderr)
        code = exc.code
    except Exception as exc:  # a bug or an unexpected scene: say so, exit 1
        traceback.print_exc()
        print(f"error: export failed: {exc}", file=sys.stderr)
        code = 1
    sys.stdout.flush()
    sys.stderr.flush()
    return code


if __name__ == "__main__":
    code = main()
    if code:
        sys.exit(code)
