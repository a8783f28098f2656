"""Keyframe helpers for the tests that animate objects in bpy (used by blender/tests and
tests/python)."""


def linear_keys(ob):
    """Makes an object's keyframes linear (Blender 5 moved F-curves into layered actions)."""
    action = ob.animation_data.action
    curves = getattr(action, "fcurves", None)
    if curves is None or len(curves) == 0:
        curves = [fc for layer in action.layers for strip in layer.strips
                  for bag in strip.channelbags for fc in bag.fcurves]
    for fc in curves:
        for k in fc.keyframe_points:
            k.interpolation = "LINEAR"
