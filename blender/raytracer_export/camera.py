"""CAMERAS: every camera object, the scene camera first."""
from mathutils import Vector


def camera_axes(matrix_world):
    """World location, gaze (local -Z) and up (local +Y) of an object matrix."""
    rot = matrix_world.to_3x3()
    gaze = (rot @ Vector((0.0, 0.0, -1.0))).normalized()
    up = (rot @ Vector((0.0, 1.0, 0.0))).normalized()
    return matrix_world.translation.copy(), gaze, up


def focus_distance(cam, location, gaze, focus_matrix=None):
    """Cycles' focus distance: the focus object projected on the view axis."""
    if focus_matrix is not None:
        return max(0.0, (focus_matrix.translation - location).dot(gaze))
    return float(cam.dof.focus_distance)


def write_camera(ctx, scene, name, cam, matrix_world, focus_matrix=None):
    location, gaze, up = camera_axes(matrix_world)
    r = scene.render
    pct = r.resolution_percentage / 100.0
    res_x, res_y = int(r.resolution_x * pct), int(r.resolution_y * pct)
    ctx.text("name", name)
    ctx.line("location", *location)
    ctx.line("gaze", *gaze)
    ctx.line("up", *up)
    ctx.line("focal", float(cam.lens))
    ctx.line("sensor", float(cam.sensor_width), float(cam.sensor_height))
    ctx.line("sensor_fit", cam.sensor_fit)
    ctx.line("shift", float(cam.shift_x), float(cam.shift_y))
    ctx.line("resolution", res_x, res_y)
    ctx.line("dof_enabled", bool(cam.dof.use_dof))
    ctx.line("focus_distance", focus_distance(cam, location, gaze, focus_matrix))
    ctx.line("aperture_fstop", float(cam.dof.aperture_fstop))
    ctx.line("aperture_blades", int(cam.dof.aperture_blades))
    if cam.type == "PANO":
        # The renderer has no panoramic projections: the camera is written as the
        # perspective one Blender shows in the viewport.
        ctx.warn("camera type PANO is not supported by the renderer (PERSP or ORTHO); "
                 "written as PERSP", object=name)
        ctx.line("camera_type", "PERSP")
    else:
        ctx.line("camera_type", cam.type)
    if cam.type == "ORTHO":
        ctx.line("ortho_scale", float(cam.ortho_scale))
    ctx.line("clip_start", float(cam.clip_start))
    ctx.line("clip_end", float(cam.clip_end))


def write_cameras(ctx, scene, entries):
    """``entries``: (name, lines) per camera; the scene camera first, then by name."""
    scene_cam = scene.camera.name if scene.camera is not None else None
    entries = sorted(entries, key=lambda e: (e[0] != scene_cam, e[0]))
    ctx.line(f"CAMERAS {len(entries)}")
    for _name, lines in entries:
        ctx.lines.extend(lines)
