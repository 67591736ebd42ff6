"""The per-pixel data of a fit (oss-fit, oss-compare --fit): at every pixel
of the meshes, the shading inputs the models read there, rendered by Blender
(position P, normal N, tangent T, view V, the thickness bake), each light's
visibility traced by Blender's ray caster, and the region (face, hands) of the
pixel; saved as one .npz per frame. Blender side (bpy).

The inputs are rendered as emission into the Combined pass, each in two
renders that survive half-precision film (EEVEE Next stores every pass at
half precision even in a 32-bit EXR, and EEVEE's AOVs are half floats in every
version). Each component x in [lo, lo + span) maps to u = (x - lo) / span in
[0, 1) (span a power of two, so the scaling is exact), then
  coarse = floor(1024 u) / 1024   (a multiple of 2^-10: exact in half)
  fine   = fract(1024 u)          (rounded to half: error <= 2^-12)
and u = coarse + fine / 1024 to within 2^-22 of the span (3.8e-6 for a span
of 16 scene units, 4.8e-7 for unit vectors), in every engine and version.
Emission stays positive (Cycles skips negative emission).
"""

import io
import json
import math
import os
import zipfile

from . import files

try:
    import bpy  # Blender side; load() is bpy-free (the driver reads the files)
except ImportError:
    bpy = None

LEVELS = 1024.0
# The fixed ranges of the tests' small scenes (tests/blender/scene_util.py);
# capture() sizes the position's and thickness's range to the scene instead.
INPUT_RANGES = {"P": (-8.0, 16.0), "N": (-1.0, 2.0), "T": (-1.0, 2.0), "V": (-1.0, 2.0)}
THICKNESS_ATTRIBUTE = "OSS Thickness"  # oss_material.thickness.DEFAULT_ATTRIBUTE
FORMAT = "oss-capture"


def capture_path(out, frame):
    """Where a run writes the capture of a frame (job.image_path's, for CAPTURE)."""
    return os.path.join(out, "fit", f"capture_{frame:04d}.npz")

VERSION = 4  # 2: the key light of the exact models (meta "key_light"); 3: visibility on the rendered triangles;
# 4: the world's radiance (meta "world")


def _power_of_two_at_least(x):
    return 2.0 ** math.ceil(math.log2(max(x, 2.0 ** -20)))


def scene_ranges(objects):
    """INPUT_RANGES with P's and the thickness's ranges sized to the objects'
    world bounding box (a margin of one unit), so that any scene encodes."""
    import numpy as np
    from mathutils import Vector
    corners = np.array([tuple(o.matrix_world @ Vector(c)) for o in objects for c in o.bound_box])
    lo = float(np.floor(corners.min()) - 1.0)
    span = _power_of_two_at_least(float(corners.max()) + 1.0 - lo)
    diagonal = float(np.linalg.norm(corners.max(0) - corners.min(0)))
    return dict(INPUT_RANGES, P=(lo, span), thickness=(0.0, _power_of_two_at_least(2.0 * diagonal)))


def _source(tree, name):
    """The node output of an input: as the add-on's material reads it
    (oss_material.material.new_material: Geometry, a radial Z tangent, the
    thickness attribute's Fac)."""
    if name == "thickness":
        attr = tree.nodes.new("ShaderNodeAttribute")
        attr.attribute_type, attr.attribute_name = "GEOMETRY", THICKNESS_ATTRIBUTE
        return attr.outputs["Fac"]
    if name == "T":
        tangent = tree.nodes.new("ShaderNodeTangent")
        tangent.direction_type, tangent.axis = "RADIAL", "Z"
        return tangent.outputs["Tangent"]
    geo = tree.nodes.new("ShaderNodeNewGeometry")
    return geo.outputs[{"P": "Position", "N": "Normal", "V": "Incoming"}[name]]


def input_material(name, level, lo, span):
    """An emission material that shows input `name` at `level` (coarse or fine)."""
    from oss_material import compat
    mat = bpy.data.materials.new(f"OSS input {name} {level}")
    compat.enable_nodes(mat)
    t = mat.node_tree
    t.nodes.clear()
    out = t.nodes.new("ShaderNodeOutputMaterial")
    emission = t.nodes.new("ShaderNodeEmission")
    emission.inputs["Strength"].default_value = 1.0
    scaled = t.nodes.new("ShaderNodeVectorMath")  # 1024 u = (x - lo) * (1024 / span)
    scaled.operation = "MULTIPLY_ADD"
    scaled.inputs[1].default_value = (LEVELS / span,) * 3
    scaled.inputs[2].default_value = (-lo * LEVELS / span,) * 3
    t.links.new(_source(t, name), scaled.inputs[0])
    part = t.nodes.new("ShaderNodeVectorMath")
    part.operation = "FLOOR" if level == "coarse" else "FRACTION"
    t.links.new(scaled.outputs[0], part.inputs[0])
    result = part.outputs[0]
    if level == "coarse":
        div = t.nodes.new("ShaderNodeVectorMath")
        div.operation = "SCALE"
        div.inputs["Scale"].default_value = 1.0 / LEVELS
        t.links.new(part.outputs[0], div.inputs[0])
        result = div.outputs[0]
    t.links.new(result, emission.inputs["Color"])
    t.links.new(emission.outputs[0], out.inputs["Surface"])
    return mat


def read_combined(path):
    """The Combined pass, (h*w, 4) RGBA float32, top row first, from an EXR
    (OpenImageIO): a multilayer file's Combined channels, or a plain RGBA."""
    import numpy as np
    import OpenImageIO as oiio
    inp = oiio.ImageInput.open(path)
    if inp is None:
        raise RuntimeError(f"cannot open {path}: {oiio.geterror()}")
    spec = inp.spec()
    pixels = np.asarray(inp.read_image(0, 0, 0, spec.nchannels, "float"))
    inp.close()
    names = list(spec.channelnames)
    idx = [next((i for i, n in enumerate(names) if n.endswith(f"Combined.{c}")), None) for c in "RGBA"]
    if None in idx:
        idx = [names.index(c) for c in "RGBA"]
    return pixels[:, :, idx].reshape(-1, 4)


def render_still(scene, engine, path):
    from oss_material import compat
    scene.render.engine = engine
    if engine == compat.EEVEE:
        compat.eevee_uniform_world_probe(scene)  # the same image, without 2 s of world bake
    scene.render.filepath = path
    bpy.ops.render.render(write_still=True)
    return path


def render_inputs(scene, engine, objects, folder, names=tuple(INPUT_RANGES), ranges=None, render=render_still):
    """({name: (h*w, 3) float64}, alpha (h*w,)): the inputs as `engine` sees
    them, two renders each (the encoding above), and the Combined alpha of the
    first. The objects' materials are restored afterwards."""
    import numpy as np
    ranges = ranges or INPUT_RANGES
    saved = {o.name: [s.material for s in o.material_slots] for o in objects}
    out, alpha = {}, None
    try:
        for name in names:
            lo, span = ranges[name]
            u = 0.0
            for level, weight in (("coarse", 1.0), ("fine", 1.0 / LEVELS)):
                mat = input_material(name, level, lo, span)
                for o in objects:
                    for slot in o.material_slots:
                        slot.material = mat
                path = os.path.join(folder, f"input_{engine}_{name}_{level}.exr")
                px = read_combined(render(scene, engine, path))
                if alpha is None:
                    alpha = px[:, 3].astype(np.float64)
                u = u + weight * px[:, :3].astype(np.float64)
                bpy.data.materials.remove(mat)
            out[name] = lo + span * u
    finally:
        for o in objects:
            for slot, m in zip(o.material_slots, saved[o.name]):
                slot.material = m
    return out, alpha


def _bvh(scene, depsgraph):
    """Blender's BVH of every rendered mesh, world space, on the mesh's own
    triangles (loop_triangles, which the renderers draw): a BVH of its
    polygons would split a non-planar quad along its own diagonal, a surface
    up to 0.5 mm off the rendered one on the character's subdivided body
    (measured), which shadowed 38% of the points that face the light."""
    from mathutils.bvhtree import BVHTree
    verts, tris = [], []
    for obj in scene.objects:
        if obj.type != "MESH" or obj.hide_render:
            continue
        ev = obj.evaluated_get(depsgraph)
        mesh = ev.to_mesh()
        mesh.calc_loop_triangles()
        base = len(verts)
        verts.extend(obj.matrix_world @ v.co for v in mesh.vertices)
        tris.extend([base + i for i in t.vertices] for t in mesh.loop_triangles)
        ev.to_mesh_clear()
    return BVHTree.FromPolygons(verts, tris, epsilon=0.0)


def visibility(scene, P, N, lights, eps):
    """(n, len(lights)) float64: 1 where a light reaches the point, else 0.
    A shadow ray from P to the light counts the surfaces it crosses; the
    light is visible when it crosses none, or exactly one where the light is
    behind the surface (NoL < 0: the body's own far side, whose crossing the
    models' thickness term attenuates). Any other crossing shadows the point
    (a body's shadow on itself: the bake's exp(-sigma_tr t) is ~0 through a
    torso). eps: the ray's offset (scene units)."""
    import numpy as np
    from mathutils import Vector
    bvh = _bvh(scene, bpy.context.evaluated_depsgraph_get())
    out = np.zeros((len(P), len(lights)))
    for j, light in enumerate(lights):
        pos = np.array(light["position"], dtype=float)
        sun = light["type"] == "sun"
        far = -np.array(light["direction"], dtype=float)
        for i, (p, n) in enumerate(zip(P, N)):
            if sun:
                d, dist = far, 1e6
            else:
                d = pos - p
                dist = float(np.linalg.norm(d))
                if dist <= 2.0 * eps:
                    continue
                d = d / dist
            allowed = 1 if float(np.dot(n, d)) < 0.0 else 0
            start, left, crossings = p + eps * d, dist - 2.0 * eps, 0
            while left > 0.0 and crossings <= allowed:
                hit, _, _, t = bvh.ray_cast(Vector(start), Vector(d), left)
                if hit is None:
                    break
                crossings += 1
                step = t + eps
                start, left = start + step * d, left - step
            out[i, j] = 1.0 if crossings <= allowed else 0.0
    return out


def region_names(spheres):
    """The distinct region names of (name, centre, radius) spheres, in order."""
    return list(dict.fromkeys(name for name, _, _ in spheres))


def regions(P, frame_matrix, rest_matrix, spheres):
    """(n,) int: 1 + the index in region_names(spheres) of the region whose
    sphere (name, centre, radius in the reference object's rest pose, world
    units) holds the point (the first such sphere), 0 for none. P is moved to
    the rest pose by rest_matrix @ frame_matrix^-1."""
    import numpy as np
    out = np.zeros(len(P), dtype=np.int32)
    if not spheres:
        return out
    m = np.array(rest_matrix) @ np.linalg.inv(np.array(frame_matrix))
    rest = P @ m[:3, :3].T + m[:3, 3]
    names = region_names(spheres)
    for name, centre, radius in reversed(list(spheres)):
        inside = np.linalg.norm(rest - np.array(centre), axis=1) <= radius
        out[inside] = names.index(name) + 1
    return out


def capture(scene, objects, lights, path, folder, frame, region_spheres=(), region_object=None, rest_matrix=None,
            key_light=None):
    """Renders and traces frame `frame`'s data into `path` (.npz, written
    under a temporary name and renamed when complete). lights: light objects.
    key_light: (light object, L_per_W) of the exact models (the one point
    light their node reads, and the factor of its power), recorded as meta
    "key_light" {name, position, color, power, L_per_W, L}; None: no exact fit.
    Meta "world": the world's radiance (linear RGB) where it is one colour
    (compat.uniform_world_radiance), which the scene-lit fit adds as the
    models' ambient light; None for a world with a texture or a sky.
    Cycles at one sample per pixel through the pixel's centre (a box filter
    0.01 wide), no bounces: each pixel's inputs are those of its centre."""
    import numpy as np
    from oss_material import compat, lights as oss_lights
    scene.frame_set(frame)
    r, c = scene.render, scene.cycles
    saved = (r.engine, r.filepath, c.samples, c.max_bounces, c.use_denoising, c.pixel_filter_type,
             c.filter_width, r.film_transparent)
    c.samples, c.max_bounces, c.use_denoising = 1, 0, False
    c.pixel_filter_type, c.filter_width, r.film_transparent = "BOX", 0.01, True
    ranges = scene_ranges(objects)
    names = ("P", "N", "T", "V", "thickness")
    try:
        inputs, alpha = render_inputs(scene, compat.CYCLES, objects, folder, names, ranges)
    finally:
        (r.engine, r.filepath, c.samples, c.max_bounces, c.use_denoising, c.pixel_filter_type,
         c.filter_width, r.film_transparent) = saved
    w, h = r.resolution_x * r.resolution_percentage // 100, r.resolution_y * r.resolution_percentage // 100
    index = np.flatnonzero(alpha >= 0.999)
    P, N, T, V = (inputs[k][index] for k in "PNTV")
    N = N / np.maximum(np.linalg.norm(N, axis=1, keepdims=True), 1e-12)
    thickness = inputs["thickness"][index, 0]
    light_list = [oss_lights.light_kwargs(o) for o in lights]
    diagonal = ranges["thickness"][1] / 2.0
    vis = visibility(scene, P, N, light_list, eps=1e-5 * max(diagonal, 1e-3))
    region = regions(P, region_object.matrix_world if region_object else np.eye(4),
                     rest_matrix if rest_matrix is not None else np.eye(4), list(region_spheres))
    meta = {"format": FORMAT, "version": VERSION, "frame": frame, "width": w, "height": h,
            "camera": scene.camera.name, "lights": light_list, "light_names": [o.name for o in lights],
            "regions": region_names(region_spheres), "ranges": ranges,
            "blender": compat.blender_name(), "key_light": None,
            "world": compat.uniform_world_radiance(scene.world)}
    if key_light is not None:
        obj, per_w = key_light
        kw = oss_lights.light_kwargs(obj)
        meta["key_light"] = {"name": obj.name, "position": kw["position"], "color": kw["color"],
                             "power": kw["power"], "L_per_W": per_w, "L": kw["power"] * per_w}
    npz = io.BytesIO()
    np.savez_compressed(npz, P=P, N=N, T=T, V=V, thickness=thickness, visibility=vis, index=index,
                        region=region, meta=np.array(json.dumps(meta)))
    files.write(path, npz.getvalue())
    return {"pixels": int(len(index)), "visible": float(vis.mean()) if vis.size else 0.0}


def is_current(path):
    """Whether `path` is a capture file of this format and version (one made
    by an earlier version is captured again); reads its meta only."""
    try:
        _check(path, _read(path, meta_only=True)["meta"])
    except ValueError:
        return False
    return True


def _read(path, meta_only=False):
    """The file's arrays (or only its meta) and meta as a dict; ValueError naming the file."""
    import numpy as np
    try:
        with np.load(path) as z:
            data = {k: z[k] for k in (("meta",) if meta_only else z.files)}
        data["meta"] = json.loads(str(data["meta"]))
    except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile) as exc:  # a truncated file included
        raise ValueError(f"capture file '{path}' cannot be read: {exc}") from None
    return data


def _check(path, meta):
    if meta.get("format") != FORMAT or meta.get("version") != VERSION:
        raise ValueError(f"capture file '{path}': expected format '{FORMAT}' version {VERSION}, got "
                         f"'{meta.get('format')}' version {meta.get('version')} (oss-compare --fit captures it "
                         f"again)")


def load(path):
    """A capture file: {P, N, T, V, thickness, visibility, index, region} arrays
    and meta (a dict). Raises ValueError naming the file when it is not one."""
    data = _read(path)
    _check(path, data["meta"])
    return data
