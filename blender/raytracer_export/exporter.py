"""The export pipeline: walk the depsgraph, convert, write the scene file."""
import math
import os

import bpy
import numpy as np

from . import camera, compat, geometry, lights, materials, nodes, world
from .context import FORMAT_LINE, ExportContext, ExportOptions, summarize

GEOMETRY_TYPES = {"MESH", "CURVE", "SURFACE", "META", "FONT", "CURVES", "POINTCLOUD"}
# Legacy object types whose evaluated mesh the depsgraph also lists as an instance of
# the object itself.
SELF_INSTANCING = {"CURVE", "SURFACE", "FONT", "META"}
IGNORED_TYPES = {"EMPTY", "ARMATURE", "LATTICE", "SPEAKER", "LIGHT_PROBE", "CAMERA", "LIGHT"}


class Item:
    """One thing to export: an object or an instance, with its world matrix."""

    __slots__ = ("name", "key", "ob", "matrix", "original", "data_name", "random_id", "holdout")

    def __init__(self, name, key, ob, matrix, original, data_name, random_id=None, holdout=False):
        self.name, self.key, self.ob, self.matrix, self.original = name, key, ob, matrix, original
        self.data_name = data_name  # the name of the object's own data, for primitive words
        self.random_id = random_id  # an instance's (Cycles' Object Info Random), else None
        self.holdout = holdout  # Cycles' use_holdout (see _holdout)


def _visible(ob, view_layer):
    if ob.hide_render:
        return False
    try:
        return ob.visible_get(view_layer=view_layer)
    except (TypeError, RuntimeError):
        return not ob.hide_get()


def _holdout(ob, view_layer):
    """Cycles' object holdout: the object's Holdout switch or its collection's Holdout in the
    view layer (an instance takes its instancer's, as Cycles does)."""
    try:
        return bool(ob.holdout_get(view_layer=view_layer))
    except (TypeError, RuntimeError):
        return bool(getattr(ob, "is_holdout", False))


def collect(depsgraph, view_layer, options):
    """Yield the visible objects and instances of the evaluated scene as Items.

    Consume each item before the next: an instance's object is only valid while the
    depsgraph iterator stands on it.
    """
    counts = {}
    for inst in depsgraph.object_instances:
        ob = inst.object
        if inst.is_instance:
            owner = inst.parent.original
            if owner.type in SELF_INSTANCING and ob.original == owner:
                continue  # a curve's or metaball's own evaluated mesh, exported with it
            if not _visible(owner, view_layer) or ob.original.hide_render:
                continue
            if options.selection_only and not owner.select_get(view_layer=view_layer):
                continue
            # Geometry-nodes instances of geometry are temporary objects named after
            # their owner; their data names what they show.
            geometry_instance = ob.original == owner
            part = ob.data.name if geometry_instance and ob.data is not None else ob.name
            name = f"{owner.name}/{part}"
            key = (owner.name, ob.name, tuple(inst.persistent_id))
        else:
            owner = ob.original
            if not inst.show_self or not _visible(owner, view_layer):
                continue
            if options.selection_only and not owner.select_get(view_layer=view_layer):
                continue
            name, key = owner.name, (owner.name,)
            geometry_instance = False
        n = counts.get(name, 0)
        counts[name] = n + 1
        if n:
            name = f"{name}.{n}"
        # Evaluated meshes with modifiers are renamed ("Mesh" in Blender 5), so take the
        # data name from the original object, except for geometry-nodes geometry.
        data = ob.data if geometry_instance else ob.original.data
        yield Item(name, key, ob, inst.matrix_world.copy(), ob.original,
                   data.name if data is not None else "",
                   inst.random_id if inst.is_instance else None, _holdout(owner, view_layer))


def _split_time(t):
    frame = math.floor(t)
    return int(frame), float(t - frame)


def motion_samples(ob):
    """How many times Cycles samples an object's transform over the shutter: 2^steps + 1
    (Object > Motion Blur > Steps, 1 by default: shutter open, middle and close), so that
    objects with more or fewer steps share their sample times."""
    steps = max(1, int(getattr(getattr(ob, "cycles", None), "motion_steps", 1)))
    return (2 << (steps - 1)) + 1


def shutter_times(scene, frame, count):
    """``count`` evenly spaced times from shutter open to close, in frames."""
    shutter = scene.render.motion_blur_shutter
    pos = compat.motion_blur_position(scene)
    t0 = {"START": frame, "END": frame - shutter}.get(pos, frame - shutter / 2)
    return [t0 + shutter * i / (count - 1) for i in range(count)]


def shutter_matrices(scene, view_layer, options, frame, at_time):
    """{key: [matrix at each motion step]} for the items (and the scene camera, under the
    key ``("camera",)``) that move during the shutter. Every item is sampled at the finest
    steps any object asks for, then keeps the subset of its own steps (the times nest).
    ``at_time(frame, subframe)`` moves the scene there and returns its evaluated depsgraph;
    the scene is left at the shutter's close (the caller moves it back to the frame)."""
    finest = max([motion_samples(ob) for ob in scene.objects] + [3])
    mats = []
    for t in shutter_times(scene, frame, finest):
        dg = at_time(*_split_time(t))
        at = {it.key: (it.matrix, it.original) for it in collect(dg, view_layer, options)}
        if scene.camera is not None:
            cam = scene.camera.evaluated_get(dg)
            at[("camera",)] = (cam.matrix_world.copy(), scene.camera)
        mats.append(at)
    moving = {}
    for key, (m0, original) in mats[0].items():
        stride = (finest - 1) // (motion_samples(original) - 1)
        steps = [mats[i].get(key, (None, None))[0] for i in range(0, finest, stride)]
        if any(m is None for m in steps):
            continue
        if any(abs(m0[r][c] - m[r][c]) > 1e-7 for m in steps for r in range(4) for c in range(4)):
            moving[key] = steps
    return moving


def _blurs(ob):
    """Cycles' per-object switch (Object > Visibility > Motion Blur)."""
    return bool(getattr(getattr(ob, "cycles", None), "use_motion_blur", True))


def object_info(item, entry_name, material):
    """What the Object Info node reads of an entry: the object's colour and pass index,
    its material's pass index, and Cycles' random number (an instance's from the
    depsgraph, an object's from its name: written only where the entry's name differs)."""
    ob = item.original
    if item.random_id is not None:
        random = geometry.instance_random(item.random_id)
    elif entry_name != ob.name:
        random = geometry.object_random(ob.name)
    else:
        random = None
    return {"color": tuple(float(c) for c in ob.color), "pass_index": ob.pass_index,
            "material_pass_index": material.pass_index if material is not None else 0,
            "random": random, "holdout": item.holdout}


def _first_material(ob):
    for slot in ob.material_slots:
        if slot.material is not None:
            return slot.material
    return None


class SceneExporter:
    def __init__(self, ctx, scene, view_layer):
        self.ctx, self.scene, self.view_layer = ctx, scene, view_layer
        self.material_cache = {}
        self.cameras, self.lights, self.meshes = [], [], []
        # {geometry key: {material index: name of the entry with the data}}: the first user
        # of a mesh data-block writes it, the others are instances of that entry.
        self.written_meshes = {}
        # entry name: (its Blender material, its converted material, its name's suffix)
        self.mesh_entries = {}
        self.camera_objects = set()  # names of the original camera objects exported
        self.primitives = {word: [] for word in geometry.PRIMITIVE_WORDS}

    def material(self, object_name, material):
        key = material.name if material is not None else None
        if key not in self.material_cache:
            self.material_cache[key] = materials.convert_material(self.ctx, object_name,
                                                                  material)
        return self.material_cache[key]

    def add(self, item, motion):
        ob = item.ob
        kind = ob.type
        # Entries are converted now: an instance's object is only valid during iteration.
        if kind == "CAMERA":
            sub = self.ctx.sub()
            focus = ob.data.dof.focus_object
            camera.write_camera(sub, self.scene, item.name, ob.data, item.matrix,
                                focus.matrix_world if focus is not None else None)
            self.cameras.append((item.name, sub.lines))
            self.camera_objects.add(item.original.name)
        elif kind == "LIGHT":
            sub = self.ctx.sub()
            lights.write_light(sub, item.name, ob, item.matrix)
            self.lights.append((item.name, sub.lines))
        elif kind in GEOMETRY_TYPES:
            self.add_geometry(item, motion)
        elif kind not in IGNORED_TYPES:
            self.ctx.warn(f"object type {kind} is not exported", object=item.name)

    def add_camera_motion(self, motion):
        """Camera motion blur: the scene camera's matrix at the frame and over the shutter
        (Cycles blurs the camera's own motion as well as the objects')."""
        cam = self.scene.camera
        if motion is None or cam is None or not _blurs(cam):
            return
        for i, (name, lines) in enumerate(self.cameras):
            if name == cam.name:
                sub = self.ctx.sub()
                sub.matrix("matrix", cam.matrix_world)
                geometry.write_motion(sub, motion)
                self.cameras[i] = (name, lines + sub.lines)

    def add_scene_camera(self, depsgraph):
        """Blender renders through ``scene.camera`` wherever it sits: in a collection that
        is excluded, hidden or disabled for rendering, or hidden itself. Export it even then."""
        cam = self.scene.camera
        if cam is None or cam.type != "CAMERA" or cam.name in self.camera_objects:
            return
        if self.ctx.options.selection_only and not cam.select_get(view_layer=self.view_layer):
            return
        ob = cam.evaluated_get(depsgraph)
        self.add(Item(cam.name, (cam.name,), ob, ob.matrix_world.copy(), cam, cam.data.name),
                 None)

    def add_geometry(self, item, motion):
        ob, opts = item.ob, self.ctx.options
        use_original = (not opts.apply_modifiers and ob.type == "MESH"
                        and item.original.type == "MESH")
        key = self.geometry_key(item, use_original)
        if key in self.written_meshes:
            self.add_instance(item, self.written_meshes[key], motion)
            return
        if use_original:
            mesh, owner = item.original.data, None
        else:
            mesh, owner = ob.to_mesh(), ob
        try:
            if mesh is None or len(mesh.vertices) == 0:
                return
            word = (geometry.named_primitive(item.original.name, item.data_name)
                    if ob.type == "MESH" and opts.primitives == "analytic" else None)
            if word is not None:
                verts = geometry.mesh_vertices(mesh)
                params, reason = geometry.recognise(word, verts)
                # The analytic cube has Blender's default unwrap; other UVs travel along.
                if word == "cube" and params is not None:
                    params["face_uvs"] = geometry.cube_face_uvs(mesh, params["half"])
                if params is not None:
                    first = _first_material(ob)
                    mat = self.material(item.name, first)
                    info = object_info(item, item.name, first)
                    self.primitives[word].append((item.name, item.matrix, params, verts, mat,
                                                  motion, info))
                    return
                self.ctx.warn(f"the name says '{word}' but the mesh is not Blender's {word} "
                              f"primitive ({reason}); exported as a mesh", object=item.name)
            written = self.add_mesh(item, mesh, ob, motion)
            if key is not None:
                self.written_meshes[key] = written
        finally:
            if owner is not None:
                owner.to_mesh_clear()

    def geometry_key(self, item, use_original):
        """What makes two items show the same geometry: the same (evaluated) data-block,
        read the same way, with the same materials in their slots. Items of one object's
        collection instances, linked duplicates without modifiers and Geometry Nodes
        instances of one geometry share their evaluated data. ``None`` (never shared) for
        analytic primitives, which are written as shapes."""
        ob = item.ob
        data = item.original.data if use_original else ob.data
        if data is None:
            return None
        if (self.ctx.options.primitives == "analytic" and ob.type == "MESH"
                and geometry.named_primitive(item.original.name, item.data_name) is not None):
            return None
        slots = tuple(s.material.name if s.material is not None else None for s in ob.material_slots)
        return (ob.type, data.as_pointer(), use_original, slots)

    def add_instance(self, item, written, motion):
        """Entries showing the data of the entries ``written`` ({material index: name}) at
        the item's own place, with its own object info."""
        for data_name in written.values():
            material, desc, suffix = self.mesh_entries[data_name]
            name = item.name if len(written) == 1 else f"{item.name}.{suffix}"
            sub = self.ctx.sub()
            geometry.write_mesh_entry(sub, name, item.matrix, object_info(item, name, material),
                                      instance_of=data_name)
            geometry.write_motion(sub, motion)
            self.meshes.append((name, sub.lines, desc))

    def add_mesh(self, item, mesh, ob, motion):
        """Store the mesh's text now (the mesh is freed after this call); returns the
        entries written, {material index: entry name}."""
        slots = [s.material for s in ob.material_slots]
        mesh.calc_loop_triangles()
        ntri = len(mesh.loop_triangles)
        written = {}
        if ntri == 0:
            return written
        mat_index = np.zeros(ntri, dtype=np.int64)
        mesh.loop_triangles.foreach_get("material_index", mat_index)
        used = sorted(set(int(i) for i in mat_index)) if slots else [0]
        for idx in used:
            material = slots[idx] if idx < len(slots) else None
            suffix = material.name if material is not None else idx
            name = item.name if len(used) == 1 else f"{item.name}.{suffix}"
            desc = self.material(item.name, material)
            attributes = self.mesh_attributes(item.name, mesh, desc, material)
            sub = self.ctx.sub()
            if not geometry.write_mesh(sub, name, item.matrix, mesh,
                                       None if len(used) == 1 else (mat_index == idx), attributes,
                                       object_info(item, name, material)):
                continue
            geometry.write_motion(sub, motion)
            self.meshes.append((name, sub.lines, desc))
            self.mesh_entries[name] = (material, desc, suffix)
            written[idx] = name
        return written

    def mesh_attributes(self, object_name, mesh, desc, material):
        """The (name, per-corner RGBA) attributes the material's graphs read, with the
        mesh's default colour attribute under its own name; one the mesh cannot give is
        warned about (Cycles renders it black, and so does the renderer)."""
        lines = list(desc.graph or []) + list(getattr(desc.texture, "nodes", None) or [])
        names = nodes.attribute_names(lines)
        if not names:
            return []
        loop_vert = np.empty(len(mesh.loops), dtype=np.int64)
        mesh.loops.foreach_get("vertex_index", loop_vert)
        out = []
        for name in names:
            real = geometry.default_color_name(mesh) if name == "" else name
            values, why = (None, "the mesh has no colour attribute") if real is None else \
                geometry.corner_attribute(mesh, real, loop_vert)
            if values is None:
                label = f"'{real}'" if real else "the default colour attribute"
                self.ctx.warn(f"attribute {label} is not exported ({why}); it renders black",
                              object=object_name, material=material.name if material else None)
            elif all(n != real for n, _ in out):
                out.append((real, values))
        return out

    def write(self, frame):
        ctx = self.ctx
        ctx.lines.append(FORMAT_LINE)
        world.write_scene_settings(ctx, self.scene, frame)
        camera.write_cameras(ctx, self.scene, self.cameras)
        lights.write_lights(ctx, self.lights)
        for word in geometry.PRIMITIVE_WORDS:
            entries = sorted(self.primitives[word], key=lambda e: e[0])
            ctx.line(f"{geometry.SECTIONS[word]} {len(entries)}")
            for name, matrix, params, verts, desc, motion, info in entries:
                geometry.write_primitive(ctx, word, name, matrix, params, verts, info)
                geometry.write_motion(ctx, motion, geometry.primitive_fold(word, params, verts))
                materials.write_material(ctx, desc)
        meshes = sorted(self.meshes, key=lambda e: e[0])
        ctx.line(f"MESHES {len(meshes)}")
        for name, lines, desc in meshes:
            ctx.lines.extend(lines)
            materials.write_material(ctx, desc)
        # What was lost on the way, where `raytracer info` shows it: one comment line per
        # kind of problem, right after the FORMAT line.
        ctx.lines[1:1] = [f"# {line}" for line in summarize(ctx.warnings)]


def export_scene(context, filepath, options=None):
    """Convert the context's scene; returns the ExportContext (lines and warnings)."""
    options = options or ExportOptions()
    scene = context.scene
    frame = scene.frame_current if options.frame is None else int(options.frame)
    original_frame = (scene.frame_current, scene.frame_subframe)

    def at_time(f, subframe):
        scene.frame_set(f, subframe=subframe)
        return context.evaluated_depsgraph_get()

    try:
        return _export(scene, context.view_layer, at_time, frame, filepath, options)
    finally:
        if (scene.frame_current, scene.frame_subframe) != original_frame:
            scene.frame_set(original_frame[0], subframe=original_frame[1])


def export_depsgraph(depsgraph, filepath, options=None, frame_set=None):
    """Convert the scene of an evaluated depsgraph, at its frame, for one view layer: what a
    render engine is given. ``frame_set(frame, subframe=)`` (the engine's) re-evaluates the
    depsgraph at other times for motion blur; without it motion blur is not exported."""
    options = options or ExportOptions()
    scene = depsgraph.scene
    frame = scene.frame_current

    at = [(frame, 0.0)]  # where the depsgraph stands

    def at_time(f, subframe):
        if (f, subframe) != at[0]:
            frame_set(f, subframe=subframe)
            at[0] = (f, subframe)
        return depsgraph

    return _export(scene, depsgraph.view_layer, at_time, frame, filepath, options,
                   blur=frame_set is not None)


def _export(scene, view_layer, at_time, frame, filepath, options, blur=True):
    """The scene at ``frame``; ``at_time(frame, subframe)`` moves the scene to a time and
    gives its evaluated depsgraph (for the shutter's times when ``blur``)."""
    blend_dir = os.path.dirname(bpy.data.filepath) if bpy.data.filepath else ""
    ctx = ExportContext(options, filepath, blend_dir)
    motion = {}
    if scene.render.use_motion_blur and blur:
        motion = shutter_matrices(scene, view_layer, options, frame, at_time)
    depsgraph = at_time(frame, 0.0)
    exporter = SceneExporter(ctx, scene, view_layer)
    for item in collect(depsgraph, view_layer, options):
        exporter.add(item, motion.get(item.key) if _blurs(item.original) else None)
    exporter.add_scene_camera(depsgraph)
    exporter.add_camera_motion(motion.get(("camera",)))
    exporter.write(frame)
    return ctx


def write_file(filepath, ctx):
    with open(filepath, "w", encoding="utf-8", newline="\n") as f:
        f.write(ctx.result())
