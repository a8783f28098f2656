"""Export the course scenes and compare with the original program's exports (seed).

Every key the seed wrote is compared within 1e-5, except the intentional differences
listed in INTENTIONAL below, each of which is checked against Blender's own data instead.
"""
import math
import os

import pytest
from conftest import (COURSE, SEED, added_keys, bpy, check_with_raytracer, export,
                      spec_keys, written_keys)

import scene_reader

SCENES = ["Test1", "Test2", "Test3", "def_scene"]
OBJECT_SECTIONS = ("SPHERES", "CUBES", "PLANES", "TORUSES", "CYLINDERS", "CONES")
TOL = 1e-5

# (scene, section, object or None for all, key): why we differ from the seed.
INTENTIONAL = {
    ("Test1", "SPHERES", None, "material_specular"):
        "the Glossy BSDF is coloured; the seed wrote white, we write the glossy colour",
    ("Test1", "PLANES", None, "material_specular"):
        "the Glossy BSDF is coloured; the seed wrote white, we write the glossy colour",
    ("def_scene", None, None, "material_diffuse"):
        "objects without a material render with Cycles' default grey 0.8, not the seed's 0.5",
    ("def_scene", None, None, "material_ambient"):
        "0.1 x material_diffuse, which is the default grey 0.8 (see material_diffuse)",
    **{(scene, "SCENE_SETTINGS", None, key):
       "the seed always wrote Blender's default bounce limits; these files set their own "
       "(max 2, glossy 0, transmission 1), which Cycles renders with"
       for scene in ("Test2", "Test3")
       for key in ("max_bounces", "glossy_bounces", "transmission_bounces")},
    ("def_scene", "CUBES", "Cube", "rotation"):
        "the cube is mirrored (negative determinant); the seed's euler with its negated scale "
        "does not reproduce matrix_world (error 0.48). We decompose the matrix so that "
        "T*R*S equals it",
}


def intentional(scene, section, name, key):
    for s, sec, obj, k in INTENTIONAL:
        if s == scene and k == key and sec in (None, section) and obj in (None, name):
            return True
    return False


def close(a, b, tol=TOL):
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            return False
        return all(close(x, y, tol) for x, y in zip(a, b))
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        return abs(a - b) <= tol
    return a == b


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    out = {}
    base = tmp_path_factory.mktemp("course")
    for name in SCENES:
        bpy.ops.wm.open_mainfile(filepath=os.path.join(COURSE, name + ".blend"))
        d = base / name
        d.mkdir()
        scene, warnings = export(d / f"{name}.txt", copy_textures=True)
        out[name] = (scene, warnings, d / f"{name}.txt", _blender_facts())
    return out


def _blender_facts():
    """What the intentional differences are checked against, read from bpy."""
    cy = bpy.context.scene.cycles
    facts = {"__cycles__": {k: getattr(cy, k) for k in ("max_bounces", "diffuse_bounces",
                                                        "glossy_bounces",
                                                        "transmission_bounces")},
             "__render__": {"dither_intensity": bpy.context.scene.render.dither_intensity}}
    for ob in bpy.context.scene.objects:
        facts[ob.name] = {"matrix": [list(r) for r in ob.matrix_world]}
        mat = ob.active_material
        if mat is not None and mat.node_tree is not None:
            for n in mat.node_tree.nodes:
                if n.bl_idname == "ShaderNodeBsdfAnisotropic":
                    facts[ob.name]["glossy_color"] = list(n.inputs["Color"].default_value)[:3]
    return facts


@pytest.mark.parametrize("name", SCENES)
def test_format_line_and_sections(exported, name):
    scene, warnings, path, _ = exported[name]
    assert scene.format == ["raytracer", "1"]
    with open(path) as f:
        assert f.readline() == "FORMAT raytracer 1\n"
    assert warnings == []
    seed = scene_reader.read(os.path.join(SEED, name + ".txt"))
    for section in ("CAMERAS", "LIGHTS") + OBJECT_SECTIONS:
        assert len(scene.entries(section)) == len(seed.entries(section)), section
    assert scene.entries("MESHES") == []


@pytest.mark.parametrize("name", SCENES)
def test_scene_settings_match_seed(exported, name):
    scene = exported[name][0]
    seed = scene_reader.read(os.path.join(SEED, name + ".txt"))
    cycles = exported[name][3]["__cycles__"]
    for key, value in seed.settings.items():
        if intentional(name, "SCENE_SETTINGS", None, key):
            assert not close(scene.settings[key], value), f"{key} is no longer different"
            assert scene.settings[key] == cycles[key], key
            continue
        assert close(scene.settings[key], value), key


@pytest.mark.parametrize("name", SCENES)
def test_dither_intensity_is_the_scenes(exported, name):
    """The course's expected images are dithered (Blender's default, 1), and the renderer
    dithers 8-bit output as the file says."""
    scene, _, _, facts = exported[name]
    assert close(scene.settings["dither_intensity"], facts["__render__"]["dither_intensity"])


@pytest.mark.parametrize("name", SCENES)
def test_cameras_and_lights_match_seed(exported, name):
    scene = exported[name][0]
    seed = scene_reader.read(os.path.join(SEED, name + ".txt"))
    for section in ("CAMERAS", "LIGHTS"):
        ours = scene.by_name(section)
        for entry in seed.entries(section):
            mine = ours[entry["name"]]
            for key, value in entry.items():
                assert close(mine[key], value), (section, entry["name"], key, mine[key], value)
    # the seed's light order is by name; ours too
    assert [e["name"] for e in scene.entries("LIGHTS")] == \
        [e["name"] for e in seed.entries("LIGHTS")]


@pytest.mark.parametrize("name", SCENES)
def test_objects_match_seed(exported, name):
    scene, _, _, facts = exported[name]
    seed = scene_reader.read(os.path.join(SEED, name + ".txt"))
    differing = set()
    for section in OBJECT_SECTIONS:
        ours = scene.by_name(section)
        assert sorted(ours) == sorted(e["name"] for e in seed.entries(section))
        for entry in seed.entries(section):
            mine = ours[entry["name"]]
            for key, value in entry.items():
                if close(mine[key], value):
                    continue
                assert intentional(name, section, entry["name"], key), \
                    (section, entry["name"], key, mine[key], value)
                differing.add((section, key))
                _check_intentional(mine, key, facts[entry["name"]])
    expected = {(sec, k) for (s, sec, _, k) in INTENTIONAL
                if s == name and sec != "SCENE_SETTINGS"}
    # every listed difference really occurs (sections given as None match any)
    for sec, key in expected:
        assert any(k == key and (sec is None or sec == s) for s, k in differing), (sec, key)


def _check_intentional(mine, key, fact):
    if key == "material_specular":
        assert close(mine[key], fact["glossy_color"])
    elif key == "material_diffuse":
        assert close(mine[key], [0.8, 0.8, 0.8])
    elif key == "material_ambient":
        assert close(mine[key], [0.08, 0.08, 0.08])
    elif key == "rotation":
        assert close(mine["matrix"], fact["matrix"], 1e-6)
        assert close(_compose(mine["translation"], mine["rotation"], mine["scale"]),
                     fact["matrix"], 1e-5)


def _compose(t, r, s):
    """T * Rz*Ry*Rx * S as a 4x4 list (scene-format.md)."""
    cx, sx, cy, sy, cz, sz = (math.cos(r[0]), math.sin(r[0]), math.cos(r[1]), math.sin(r[1]),
                              math.cos(r[2]), math.sin(r[2]))
    rot = [[cy * cz, sx * sy * cz - cx * sz, cx * sy * cz + sx * sz],
           [cy * sz, sx * sy * sz + cx * cz, cx * sy * sz - sx * cz],
           [-sy, sx * cy, cx * cy]]
    m = [[rot[i][j] * s[j] for j in range(3)] + [t[i]] for i in range(3)]
    return m + [[0.0, 0.0, 0.0, 1.0]]


@pytest.mark.parametrize("name", SCENES)
def test_matrix_blocks_agree_with_trs(exported, name):
    scene = exported[name][0]
    for section in ("SPHERES", "CUBES"):
        for e in scene.entries(section):
            loc = e.get("location", e.get("translation"))
            assert close(_compose(loc, e["rotation"], e["scale"]), e["matrix"], 1e-5), e["name"]


def test_textures_copied_beside_output(exported):
    for name, texture_key in (("Test2", "material_texture"), ("Test3", "material_bump_map")):
        scene, _, path, _ = exported[name]
        section = "CUBES" if name == "Test2" else "SPHERES"
        entry = scene.entries(section)[0]
        assert os.path.isfile(os.path.join(os.path.dirname(path), entry[texture_key]))


def test_test2_texture_tint_and_weights(exported):
    """Test2 multiplies its texture by (0.8, 0.3, 0.1); Mix factor 0.4 weights the lobes."""
    cube = exported["Test2"][0].entries("CUBES")[0]
    assert close(cube["material_texture_tint"], [0.8, 0.3, 0.1], 1e-6)
    lobes = scene_reader.lobes(cube)
    assert [kind for kind, _ in lobes] == ["DIFFUSE", "GLOSSY"]
    assert close([row[0] for _, row in lobes], [0.6, 0.4], 1e-6)
    # the diffuse colour is the texture (tinted by the row's colour); the glossy is not
    assert lobes[0][1][-1] == 1 and lobes[1][1][-1] == 0
    assert close(lobes[0][1][1:4], [0.8, 0.3, 0.1], 1e-6)


@pytest.mark.parametrize("name", SCENES)
def test_raytracer_info_reads_export(exported, name):
    """The Rust parser reads our file: same counts, and it only ignores documented keys."""
    scene, _, path, _ = exported[name]
    check_with_raytracer(path, scene)


@pytest.mark.parametrize("name", SCENES)
def test_every_written_key_is_documented(exported, name):
    documented = spec_keys() | added_keys()
    assert written_keys(exported[name][2]) - documented == set()
