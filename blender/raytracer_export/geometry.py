"""Objects: analytic primitives (verified against the mesh) and triangle meshes."""
import math

import numpy as np
from mathutils import Matrix

from . import compat

PRIMITIVE_WORDS = ("sphere", "cube", "plane", "torus", "cylinder", "cone")
SECTIONS = {"sphere": "SPHERES", "cube": "CUBES", "plane": "PLANES", "torus": "TORUSES",
            "cylinder": "CYLINDERS", "cone": "CONES"}
REL_TOL = 1e-4


def named_primitive(object_name, mesh_name):
    """The primitive word in the object (first) or mesh name, as the seed matched it."""
    for name in (object_name, mesh_name or ""):
        low = name.lower()
        for word in PRIMITIVE_WORDS:
            if word in low:
                return word
    return None


def mesh_vertices(mesh):
    n = len(mesh.vertices)
    co = np.empty(n * 3, dtype=np.float64)
    mesh.vertices.foreach_get("co", co)
    return co.reshape(n, 3)


# ---- primitive recognition: (ok, params, reason) ----

def _close(a, b, scale):
    return np.all(np.abs(np.asarray(a) - np.asarray(b)) <= REL_TOL * max(scale, 1e-12))


def verify_sphere(v):
    if len(v) < 12:
        return None, f"{len(v)} vertices is too few for a sphere"
    radius = float(np.linalg.norm(v, axis=1).max())
    if radius <= 0 or not _close(np.linalg.norm(v, axis=1), radius, radius):
        return None, "vertices are not on a sphere centred at the origin"
    lo, hi = v.min(axis=0), v.max(axis=0)
    if not _close(lo, -hi, radius) or not _close(hi[2], radius, radius):
        return None, "bounding box is not that of a sphere"
    return {"radius": radius}, None


def verify_cube(v):
    if len(v) != 8:
        return None, f"{len(v)} vertices (a cube has 8)"
    h = np.abs(v).max(axis=0)
    if np.any(h <= 0) or not _close(np.abs(v), np.broadcast_to(h, v.shape), h.max()):
        return None, "vertices are not the corners of a box centred at the origin"
    if len({tuple(np.sign(p)) for p in v}) != 8:
        return None, "vertices are not the 8 distinct corners of a box"
    return {"half": tuple(float(x) for x in h)}, None


def verify_plane(v):
    if len(v) != 4:
        return None, f"{len(v)} vertices (a plane has 4)"
    h = np.abs(v[:, :2]).max(axis=0)
    if np.any(h <= 0) or not _close(v[:, 2], 0.0, h.max()):
        return None, "vertices are not in the local XY plane"
    if not _close(np.abs(v[:, :2]), np.broadcast_to(h, (4, 2)), h.max()):
        return None, "vertices are not the corners of a rectangle centred at the origin"
    if len({tuple(np.sign(p[:2])) for p in v}) != 4:
        return None, "vertices are not 4 distinct corners"
    return {}, None


def verify_torus(v):
    if len(v) < 9:
        return None, f"{len(v)} vertices is too few for a torus"
    rho = np.hypot(v[:, 0], v[:, 1])
    major = float(rho.mean())
    dist = np.hypot(rho - major, v[:, 2])
    minor = float(dist.mean())
    if major <= 0 or minor <= 0 or minor >= major:
        return None, "vertices do not form a ring torus"
    if not _close(dist, minor, major + minor):
        return None, "vertices are not on a torus around the local Z axis"
    return {"major_radius": major, "minor_radius": minor}, None


def verify_cylinder(v):
    z = v[:, 2]
    half = float(np.abs(z).max())
    rho = np.hypot(v[:, 0], v[:, 1])
    radius = float(rho.max())
    size = max(half, radius)
    if half <= 0 or radius <= 0:
        return None, "degenerate cylinder"
    ends = _close(np.abs(z), half, size)
    rim = np.abs(rho - radius) <= REL_TOL * size
    centre = rho <= REL_TOL * size
    if not ends or not np.all(rim | centre):
        return None, "vertices are not on two end circles centred on the local Z axis"
    top, bottom = rim & (z > 0), rim & (z < 0)
    if top.sum() < 3 or top.sum() != bottom.sum():
        return None, "end circles do not match"
    return {"radius": radius, "depth": 2.0 * half}, None


def verify_cone(v):
    z = v[:, 2]
    half = float(np.abs(z).max())
    rho = np.hypot(v[:, 0], v[:, 1])
    radius = float(rho.max())
    size = max(half, radius)
    if half <= 0 or radius <= 0:
        return None, "degenerate cone"
    tol = REL_TOL * size
    apex = (np.abs(z - half) <= tol) & (rho <= tol)
    base_rim = (np.abs(z + half) <= tol) & (np.abs(rho - radius) <= tol)
    base_centre = (np.abs(z + half) <= tol) & (rho <= tol)
    if apex.sum() != 1 or not np.all(apex | base_rim | base_centre) or base_rim.sum() < 3:
        return None, ("vertices are not a base circle at -depth/2 and one apex at "
                      "+depth/2 on the local Z axis")
    return {"radius": radius, "depth": 2.0 * half}, None


def _default_cube_uv(p, n):
    """UV of Blender's default cube unwrap at corner p (each coordinate +-1) of the face
    with axis normal n: the renderer's analytic cube uses exactly this layout."""
    x, y, z = p
    q = 0.125
    axis = int(np.argmax(np.abs(n)))
    if axis == 0:
        return (0.375 + q * (z + 1), q * (y + 1)) if n[0] < 0 else (0.375 + q * (z + 1), 0.5 + q * (1 - y))
    if axis == 1:
        return (0.375 + q * (z + 1), 0.75 + q * (1 - x)) if n[1] < 0 else (0.375 + q * (z + 1), 0.25 + q * (x + 1))
    return (0.125 + q * (x + 1), 0.5 + q * (1 - y)) if n[2] < 0 else (0.625 + q * (1 - x), 0.5 + q * (1 - y))


def cube_face_uvs(mesh, half):
    """The cube's UVs per face (-X, +X, -Y, +Y, -Z, +Z) at its corners (s, t) = (0,0), (1,0),
    (0,1), (1,1), s and t along the face's other two axes in x, y, z order (the `face_uvs`
    key), or None when the mesh has no UV map or uses Blender's default cube unwrap, which
    the renderer's analytic cube already has."""
    uv_layer = render_uv_layer(mesh)
    if uv_layer is None:
        return None
    h = np.asarray(half)
    faces = [[None] * 4 for _ in range(6)]
    default = True
    for poly in mesh.polygons:
        n = np.array(poly.normal)
        axis = int(np.argmax(np.abs(n)))
        face = 2 * axis + (1 if n[axis] > 0 else 0)
        others = [a for a in range(3) if a != axis]
        for li in poly.loop_indices:
            p = np.sign(np.array(mesh.vertices[mesh.loops[li].vertex_index].co) / h)
            got = tuple(float(c) for c in uv_layer.data[li].uv)
            want = _default_cube_uv(p, n)
            default &= abs(got[0] - want[0]) <= 1e-4 and abs(got[1] - want[1]) <= 1e-4
            s, t = (p[others[0]] > 0), (p[others[1]] > 0)
            faces[face][int(s) + 2 * int(t)] = got
    if default or any(c is None for f in faces for c in f):
        return None
    return faces


VERIFIERS = {"sphere": verify_sphere, "cube": verify_cube, "plane": verify_plane,
             "torus": verify_torus, "cylinder": verify_cylinder, "cone": verify_cone}


def recognise(word, vertices):
    return VERIFIERS[word](vertices)


# ---- writers ----

def _trs(matrix):
    """Location, XYZ euler and scale with T*Rz*Ry*Rx*S = matrix, in double precision.

    Like ``Matrix.decompose`` a negative determinant negates all three scales. Of the two
    euler solutions, the one with the smaller sum of absolute angles is kept, as
    Blender's ``to_euler`` does; computing in doubles keeps the angles exact near
    gimbal lock, where mathutils' single precision loses digits.
    """
    m = np.array([[float(matrix[r][c]) for c in range(4)] for r in range(4)])
    loc = m[:3, 3]
    basis = m[:3, :3]
    scale = np.linalg.norm(basis, axis=0)
    if np.linalg.det(basis) < 0:
        scale = -scale
    rot = basis / np.where(scale == 0, 1.0, scale)
    return tuple(loc), _euler_xyz(rot), tuple(scale)


def _euler_xyz(r):
    cy = math.hypot(r[0][0], r[1][0])
    if cy > 16 * np.finfo(np.float32).eps:
        e1 = (math.atan2(r[2][1], r[2][2]), math.atan2(-r[2][0], cy),
              math.atan2(r[1][0], r[0][0]))
        e2 = (math.atan2(-r[2][1], -r[2][2]), math.atan2(-r[2][0], -cy),
              math.atan2(-r[1][0], -r[0][0]))
        return min(e1, e2, key=lambda e: sum(abs(a) for a in e))
    return (math.atan2(-r[1][2], r[1][1]), math.atan2(-r[2][0], cy), 0.0)


def write_motion(ctx, motion, fold=None):
    """``matrix_t0``/``matrix_t1``: the world matrices at shutter open and close, and
    ``matrix_steps`` those of the motion steps between (row-major, one a row), times ``fold``
    (the canonical shape's placement in object space) for analytic primitives, so that they
    map what the entry describes to world as ``matrix`` does."""
    if motion is not None:
        fold = Matrix.Identity(4) if fold is None else fold
        ctx.line("motion_blur", True)
        ctx.matrix("matrix_t0", motion[0] @ fold)
        ctx.matrix("matrix_t1", motion[-1] @ fold)
        between = [m @ fold for m in motion[1:-1]]
        if between:
            ctx.block("matrix_steps", [[float(m[r][c]) for r in range(4) for c in range(4)]
                                       for m in between])


def primitive_fold(word, params, vertices_obj):
    """The canonical shape in object space: the primitive's size where the canonical shape
    is unit sized; for a plane, the square [-1, 1]^2 (z = 0) onto its four vertices, with
    the corner roles the renderer gives the plane's ``points``."""
    if word == "sphere":
        return Matrix.Diagonal((params["radius"],) * 3 + (1.0,))
    if word == "cube":
        return Matrix.Diagonal(params["half"] + (1.0,))
    if word == "plane":
        v = [_vec(p) for p in vertices_obj]
        size = max((v[1] - v[0]).length, (v[2] - v[0]).length, 1e-30)
        if (v[1] + v[2] - v[0] - v[3]).length <= 1e-4 * size:
            p0, p1, p2 = v[0], v[1], v[2]
        else:
            p0, p1, p2 = v[0], v[1], v[3]
        x, y = 0.5 * (p1 - p0), 0.5 * (p2 - p0)
        z, c = x.cross(y).normalized(), 0.5 * (p1 + p2)
        return Matrix(((x[0], y[0], z[0], c[0]), (x[1], y[1], z[1], c[1]),
                       (x[2], y[2], z[2], c[2]), (0.0, 0.0, 0.0, 1.0)))
    return Matrix.Identity(4)


def write_primitive(ctx, word, name, matrix_world, params, vertices_obj, info=None):
    """One analytic object: the seed's keys plus ``matrix``, and ``object_matrix`` (the
    object's own world matrix) where the canonical shape is not the object: the nodes that
    read object space (Texture Coordinate Object, Generated, Normal; Vector Transform;
    object-space normal maps) then see Blender's object, not the unit shape."""
    ctx.text("name", name)
    fold = primitive_fold(word, params, vertices_obj)
    if word == "plane":
        corners = [matrix_world @ _vec(p) for p in vertices_obj]
        ctx.block("points", [tuple(c) for c in corners])
        # The plane's frame is made of its corners (a unit normal): never the object's.
        ctx.matrix("object_matrix", matrix_world)
        ctx.line("visible", True)
        write_object_info(ctx, info)
        return
    # Fold the primitive's size into the transform where the canonical shape is unit sized.
    m = matrix_world @ fold
    loc, rot, scale = _trs(m)
    ctx.line("translation" if word == "cube" else "location", *loc)
    ctx.line("rotation", *rot)
    ctx.line("scale", *scale)
    ctx.matrix("matrix", m)
    if any(abs(fold[r][c] - (1.0 if r == c else 0.0)) > 1e-7 for r in range(4) for c in range(4)):
        ctx.matrix("object_matrix", matrix_world)
    if word == "torus":
        ctx.line("major_radius", params["major_radius"])
        ctx.line("minor_radius", params["minor_radius"])
    elif word in ("cylinder", "cone"):
        ctx.line("radius", params["radius"])
        ctx.line("depth", params["depth"])
    elif word == "cube" and params.get("face_uvs") is not None:
        ctx.block("face_uvs", [tuple(c for corner in face for c in corner) for face in params["face_uvs"]])
    ctx.line("visible", True)
    write_object_info(ctx, info)


def _vec(p):
    from mathutils import Vector
    return Vector((float(p[0]), float(p[1]), float(p[2])))


def render_uv_layer(mesh):
    """The UV map Cycles renders with (Texture Coordinate UV, Normal Map tangents): the one
    active for rendering, which need not be the one active in the editor."""
    for layer in mesh.uv_layers:
        if layer.active_render:
            return layer
    return mesh.uv_layers.active


def write_object_info(ctx, info):
    """What the Object Info node reads, where it is not the default (white, pass indices 0,
    Cycles' random number of an object of the entry's name), and the object's holdout."""
    if info is None:
        return
    if tuple(info["color"]) != (1.0, 1.0, 1.0, 1.0):
        ctx.line("object_color", *info["color"])
    if info["pass_index"]:
        ctx.line("pass_index", int(info["pass_index"]))
    if info.get("material_pass_index"):
        ctx.line("material_pass_index", int(info["material_pass_index"]))
    if info.get("random") is not None:
        ctx.line("object_random", info["random"])
    if info.get("holdout"):
        ctx.line("holdout", True)


def _lookup3_final(a, b, c):
    """Bob Jenkins' lookup3 final mix of three words (Cycles' hash functions end with it)."""
    m = 0xFFFFFFFF
    rot = lambda x, k: ((x << k) | (x >> (32 - k))) & m  # noqa: E731
    c ^= b; c = (c - rot(b, 14)) & m  # noqa: E702
    a ^= c; a = (a - rot(c, 11)) & m  # noqa: E702
    b ^= a; b = (b - rot(a, 25)) & m  # noqa: E702
    c ^= b; c = (c - rot(b, 16)) & m  # noqa: E702
    a ^= c; a = (a - rot(c, 4)) & m  # noqa: E702
    b ^= a; b = (b - rot(a, 14)) & m  # noqa: E702
    c ^= b; c = (c - rot(b, 24)) & m  # noqa: E702
    return c


def _hash_uint2(kx, ky):
    """Bob Jenkins' lookup3 of two words, Cycles' hash_uint2."""
    m = 0xFFFFFFFF
    a = b = c = (0xDEADBEEF + (2 << 2) + 13) & m
    return _lookup3_final((a + kx) & m, (b + ky) & m, c)


def _hash_uint(kx):
    """Cycles' hash_uint (lookup3 of one word)."""
    m = 0xFFFFFFFF
    a = b = c = (0xDEADBEEF + (1 << 2) + 13) & m
    return _lookup3_final((a + kx) & m, b, c)


def object_random(name):
    """Cycles' random number of an object (not an instance): hash_uint2(hash_string(name),
    0) / 0xFFFFFFFF in float32, over the name's UTF-8 bytes read unsigned."""
    h = 0
    for byte in name.encode("utf-8"):
        h = (h * 37 + byte) & 0xFFFFFFFF
    return float(np.float32(_hash_uint2(h, 0)) * np.float32(1.0 / 0xFFFFFFFF))


def instance_random(random_id):
    """Cycles' random number of an instance, from the depsgraph's random_id."""
    return float(np.float32(random_id & 0xFFFFFFFF) * np.float32(1.0 / 0xFFFFFFFF))


def pointiness(mesh):
    """Cycles' Pointiness per vertex (its attr_create_pointiness): vertices at one place
    welded, the angle between each vertex's normal and the mean of its edges' directions
    over pi, then averaged with the neighbours' once."""
    co = mesh_vertices(mesh).astype(np.float32)
    n = len(co)
    normals = np.empty(n * 3)
    mesh.vertices.foreach_get("normal", normals)
    normals = normals.reshape(n, 3).astype(np.float32)
    edges = np.empty(len(mesh.edges) * 2, dtype=np.int64)
    mesh.edges.foreach_get("vertices", edges)
    edges = edges.reshape(-1, 2)
    eps = np.float32(np.finfo(np.float32).eps)
    # Step 1: duplicates, found in the order of the coordinates' sums, as Cycles sorts them.
    sums = co.sum(axis=1)
    order = sorted(range(n), key=lambda i: (sums[i], i))
    orig = list(range(n))
    for k, i in enumerate(order):
        for j in order[k + 1:]:
            if sums[j] - sums[i] > 3 * eps:
                break
            d = co[j] - co[i]
            if float(np.dot(d, d)) < eps:
                orig[i] = j
                break
    for i in range(n):
        o = orig[i]
        while o != orig[o]:
            o = orig[o]
        orig[i] = o
    orig = np.array(orig, dtype=np.int64)
    # Step 2: welded vertex normals.
    acc = np.zeros((n, 3), dtype=np.float32)
    np.add.at(acc, orig, normals)
    vn = acc[orig]
    vn = vn / np.maximum(np.linalg.norm(vn, axis=1, keepdims=True), 1e-30)
    # Step 3: the angle to the mean edge direction, each welded edge once.
    e = orig[edges]
    seen, unique = set(), []
    for a, b in e:
        key = (min(a, b), max(a, b))
        if key not in seen:
            seen.add(key)
            unique.append((a, b))
    unique = np.array(unique, dtype=np.int64).reshape(-1, 2)
    counter = np.zeros(n)
    edge_acc = np.zeros((n, 3), dtype=np.float32)
    if len(unique):
        d = co[unique[:, 1]] - co[unique[:, 0]]
        d = d / np.maximum(np.linalg.norm(d, axis=1, keepdims=True), 1e-30)
        np.add.at(edge_acc, unique[:, 0], d)
        np.add.at(edge_acc, unique[:, 1], -d)
        np.add.at(counter, unique[:, 0], 1)
        np.add.at(counter, unique[:, 1], 1)
    raw = np.zeros(n, dtype=np.float32)
    own = (orig == np.arange(n)) & (counter > 0)
    mean = edge_acc[own] / counter[own, None].astype(np.float32)
    dots = np.clip(np.sum(vn[own] * mean, axis=1), -1.0, 1.0)
    raw[own] = np.arccos(dots) / np.pi
    # Step 4: blurred over the one-ring, then copied to the duplicates.
    data = raw.copy()
    if len(unique):
        np.add.at(data, unique[:, 0], raw[unique[:, 1]])
        np.add.at(data, unique[:, 1], raw[unique[:, 0]])
    data = data / (counter + 1)
    return data[orig].astype(np.float64)


def random_per_island(mesh):
    """Cycles' Random Per Island per vertex: hash_uint_to_float of the root of the vertex's
    set in Cycles' disjoint set (union by rank with path compression) over the edges."""
    n = len(mesh.vertices)
    edges = np.empty(len(mesh.edges) * 2, dtype=np.int64)
    mesh.edges.foreach_get("vertices", edges)
    parents, ranks = list(range(n)), [0] * n

    def find(x):
        root = x
        while parents[root] != root:
            root = parents[root]
        while parents[x] != root:
            parents[x], x = root, parents[x]
        return root

    for a, b in edges.reshape(-1, 2).tolist():
        ra, rb = find(a), find(b)
        if ra == rb:
            continue
        if ranks[ra] < ranks[rb]:
            ra, rb = rb, ra
        parents[rb] = ra
        if ranks[ra] == ranks[rb]:
            ranks[ra] += 1
    return np.array([float(np.float32(_hash_uint(find(v))) * np.float32(1.0 / 0xFFFFFFFF))
                     for v in range(n)])


def default_color_name(mesh):
    """The name of the mesh's colour attribute for rendering (Cycles' default), or None."""
    attrs = getattr(mesh, "color_attributes", None)
    if attrs is None or len(attrs) == 0:
        return None
    index = getattr(attrs, "render_color_index", -1)
    return attrs[index].name if 0 <= index < len(attrs) else None


def corner_attribute(mesh, name, loop_vert):
    """Attribute ``name`` per corner (see :func:`_corner_attribute`); Geometry's Pointiness
    and Random Per Island are computed here, as Cycles computes them."""
    if name in (".pointiness", ".random_per_island"):
        v = pointiness(mesh) if name == ".pointiness" else random_per_island(mesh)
        rgba = np.ones((len(v), 4))
        rgba[:, :3] = v[:, None]
        return rgba[loop_vert], None
    return _corner_attribute(mesh, name, loop_vert)


def _corner_attribute(mesh, name, loop_vert):
    """Attribute ``name`` per corner as RGBA (colours as Blender stores them, linear: a byte
    colour's ``color`` is decoded from sRGB; a float (v, v, v, 1), a vector (x, y, z, 1)),
    or (None, why) when it cannot be read."""
    attr = mesh.attributes.get(name)
    if attr is None:
        return None, "the mesh has no such attribute"
    if attr.domain not in ("POINT", "CORNER"):
        return None, f"its domain {attr.domain} is not exported (only point and corner)"
    n = len(attr.data)
    kind = attr.data_type
    if kind in ("FLOAT_COLOR", "BYTE_COLOR"):
        v = np.empty(n * 4)
        attr.data.foreach_get("color", v)
        v = v.reshape(n, 4)
    elif kind in ("FLOAT_VECTOR", "FLOAT2", "FLOAT"):
        width = {"FLOAT_VECTOR": 3, "FLOAT2": 2, "FLOAT": 1}[kind]
        raw = np.empty(n * width)
        attr.data.foreach_get("value" if kind == "FLOAT" else "vector", raw)
        raw = raw.reshape(n, width)
        v = np.ones((n, 4))
        v[:, :3] = raw if width == 3 else (np.repeat(raw, 3, axis=1) if width == 1 else 0.0)
        if width == 2:
            v[:, :2], v[:, 2] = raw, 0.0
    else:
        return None, f"its type {kind} is not exported"
    return (v[loop_vert] if attr.domain == "POINT" else v), None


def triangulated_arrays(mesh, tri_mask=None, attributes=()):
    """Split-vertex triangle arrays: positions, normals, uvs (or None), faces, and the
    named ``attributes`` (per corner RGBA arrays) per vertex.

    ``tri_mask`` (bool per loop triangle) keeps a subset, e.g. one material's faces.
    """
    mesh.calc_loop_triangles()
    ntri = len(mesh.loop_triangles)
    if ntri == 0:
        return None
    tri_loops = np.empty(ntri * 3, dtype=np.int64)
    mesh.loop_triangles.foreach_get("loops", tri_loops)
    # Cycles shades a flat face's triangles with each triangle's own normal (a non-planar
    # quad's two differ from the face's normal).
    tri_normals = np.empty(ntri * 3, dtype=np.float64)
    mesh.loop_triangles.foreach_get("normal", tri_normals)
    tri_smooth = np.empty(ntri, dtype=bool)
    mesh.loop_triangles.foreach_get("use_smooth", tri_smooth)
    tri_normals = tri_normals.reshape(ntri, 3)
    if tri_mask is not None:
        tri_loops = tri_loops.reshape(ntri, 3)[tri_mask].reshape(-1)
        tri_normals, tri_smooth = tri_normals[tri_mask], tri_smooth[tri_mask]
        ntri = len(tri_loops) // 3
        if ntri == 0:
            return None
    nloops = len(mesh.loops)
    loop_vert = np.empty(nloops, dtype=np.int64)
    mesh.loops.foreach_get("vertex_index", loop_vert)
    # Per triangle corner from here on.
    normals = compat.corner_normals(mesh)[tri_loops]
    flat = np.repeat(~tri_smooth, 3)
    normals[flat] = np.repeat(tri_normals, 3, axis=0)[flat]
    uv_layer = render_uv_layer(mesh)
    uvs = None
    if uv_layer is not None:
        uvs = np.empty(nloops * 2, dtype=np.float64)
        uv_layer.data.foreach_get("uv", uvs)
        uvs = uvs.reshape(nloops, 2)[tri_loops]
    positions = mesh_vertices(mesh)
    corner_vert = loop_vert[tri_loops]
    # A corner's identity: its vertex, its normal and its UV (rounded to float32 precision).
    key_cols = [corner_vert[:, None].astype(np.float64), np.round(normals, 6)]
    if uvs is not None:
        key_cols.append(np.round(uvs, 6))
    # Corners of one vertex with different attribute values are split too.
    attributes = [(n, values[tri_loops]) for n, values in attributes]
    key_cols += [np.round(values, 6) for _, values in attributes]
    keys = np.hstack(key_cols)
    uniq, first, inverse = np.unique(keys, axis=0, return_index=True, return_inverse=True)
    out_pos = positions[corner_vert[first]]
    out_nrm = normals[first]
    out_uv = uvs[first] if uvs is not None else None
    faces = np.asarray(inverse).reshape(ntri, 3)
    colors = [(n, values[first]) for n, values in attributes]
    return out_pos, out_nrm, out_uv, faces, colors


def _encode(text):
    return text.replace("%", "%25").replace(" ", "%20").replace("\t", "%09")


def write_mesh_entry(ctx, name, matrix_world, info, instance_of=None):
    """The keys of a MESHES entry besides its data: an instance names the entry whose data
    it shows."""
    ctx.text("name", name)
    if instance_of is not None:
        ctx.text("instance_of", instance_of)
    ctx.matrix("matrix", matrix_world)
    ctx.line("visible", True)
    write_object_info(ctx, info)


def write_mesh(ctx, name, matrix_world, mesh, tri_mask=None, attributes=(), info=None):
    """``attributes``: (name, per-corner RGBA) pairs to write as the mesh's colours."""
    arrays = triangulated_arrays(mesh, tri_mask, attributes)
    if arrays is None:
        return False
    pos, nrm, uv, faces, colors = arrays
    write_mesh_entry(ctx, name, matrix_world, info)
    ctx.array_block("vertices", pos)
    ctx.array_block("normals", nrm)
    if uv is not None:
        ctx.array_block("uvs", uv)
    if colors:
        ctx.text("color_names", " ".join(_encode(n) for n, _ in colors))
        ctx.array_block("colors", np.vstack([v for _, v in colors]))
        default = default_color_name(mesh)
        if default is not None and any(n == default for n, _ in colors):
            ctx.text("color_default", _encode(default))
    ctx.array_block("faces", faces.astype(np.int64))
    return True
