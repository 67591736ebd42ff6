"""Builds the parity test scene by script (no committed .blend): a plane and a
sphere under a point light, a fixed camera, and render settings for exact
pixel comparisons (Cycles: 1 sample, 0.01 box filter; EEVEE: 1 sample; view
transform Standard; 32-bit float multilayer EXR with shading AOVs)."""

import math
import os
import sys

import bpy

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
ADDON_DIR = os.path.join(ROOT, "python-addon")
AOVS = ("P", "N", "T", "V")
if ADDON_DIR not in sys.path:
    sys.path.insert(0, ADDON_DIR)

from oss_material import compat  # noqa: E402  (every version difference; the tests name none)

EEVEE, CYCLES = compat.EEVEE, compat.CYCLES
ENGINES = [EEVEE, CYCLES]


def use_addon():
    import oss_material
    return oss_material


def oss_input(node, name):
    """The OSS node's input for a parameter name ("sigma_a"): sockets are
    named by their labels, and found by identifier (material.socket)."""
    from oss_material import material
    return material.socket(node, name)


def select(*objects):
    """Selects exactly `objects`, the first one active."""
    bpy.ops.object.select_all(action="DESELECT")
    for o in objects:
        o.select_set(True)
    bpy.context.view_layer.objects.active = objects[0]


def registered_addon(width=32, height=24):
    """A pytest fixture body: the test scene (build) with the add-on
    registered, unregistered afterwards."""
    build(width, height)
    mod = use_addon()
    mod.register()
    yield mod
    mod.unregister()


def assign(objects, **kwargs):
    """bpy.ops.oss.assign_material on `objects` (the first one active), into
    the active slot; returns the material."""
    select(*objects)
    assert bpy.ops.oss.assign_material(replace=True, **kwargs) == {"FINISHED"}
    return objects[0].active_material


def empty_scene():
    if bpy.app.background:
        bpy.ops.wm.read_factory_settings(use_empty=True)
    else:  # with a window (xvfb): keep the window manager, clear the data
        for collection in (bpy.data.objects, bpy.data.meshes, bpy.data.lights, bpy.data.cameras,
                           bpy.data.materials, bpy.data.node_groups):
            for item in list(collection):
                collection.remove(item)
    return bpy.context.scene


def build(width=64, height=48):
    scene = empty_scene()
    bpy.ops.mesh.primitive_uv_sphere_add(segments=48, ring_count=24, radius=1.0, location=(0.0, 0.0, 1.0))
    sphere = bpy.context.object
    sphere.name = "Sphere"
    bpy.ops.object.shade_smooth()
    bpy.ops.mesh.primitive_plane_add(size=8.0, location=(0.0, 0.0, 0.0))
    plane = bpy.context.object
    plane.name = "Plane"
    light_data = bpy.data.lights.new("Key", "POINT")
    light_data.energy = 1000.0
    light_data.color = (1.0, 0.9, 0.8)
    light = bpy.data.objects.new("Key", light_data)
    light.location = (1.5, -1.0, 2.5)
    scene.collection.objects.link(light)
    cam_data = bpy.data.cameras.new("Camera")
    cam = bpy.data.objects.new("Camera", cam_data)
    cam.location = (0.0, -5.0, 2.2)
    cam.rotation_euler = (math.radians(80), 0.0, 0.0)
    scene.collection.objects.link(cam)
    scene.camera = cam
    r = scene.render
    r.resolution_x, r.resolution_y, r.resolution_percentage = width, height, 100
    r.filter_size = 0.01
    r.film_transparent = True  # background alpha 0: the hit mask
    compat.set_exr(r.image_settings, multilayer=True)
    scene.view_settings.view_transform = "Standard"
    scene.view_settings.look = "None"
    scene.view_settings.exposure = 0.0
    scene.view_settings.gamma = 1.0
    scene.cycles.samples = 1
    scene.cycles.use_denoising = False
    scene.cycles.pixel_filter_type = "BOX"
    scene.cycles.max_bounces = 0
    scene.eevee.taa_render_samples = 1
    scene.world = compat.new_world("World", (0.0, 0.0, 0.0))
    return scene, sphere, plane, light


# Shading inputs are rendered as emission into the Combined pass, each vector
# in two renders that survive half-precision film: EEVEE Next stores every
# pass at half precision even in a 32-bit EXR (a position stored as P + 16
# keeps 1/64 of a unit), and EEVEE's AOVs are half floats in every version. Each
# component x in [lo, lo + span) maps to u = (x - lo) / span in [0, 1) (span a
# power of two, so the scaling is exact), then
#   coarse = floor(1024 u) / 1024   (a multiple of 2^-10: exact in half)
#   fine   = fract(1024 u)          (rounded to half: error <= 2^-12)
# and u = coarse + fine / 1024 to within 2^-22 of the span: 3.8e-6 for
# positions, 4.8e-7 for unit vectors, in every engine and version.
# Emission is kept positive (Cycles skips negative emission).
INPUT_RANGES = {"P": (-8.0, 16.0), "N": (-1.0, 2.0), "T": (-1.0, 2.0), "V": (-1.0, 2.0)}
INPUT_LEVELS = 1024.0


def _input_material(name, level):
    mat = bpy.data.materials.new(f"OSS input {name} {level}")
    compat.enable_nodes(mat)
    t = mat.node_tree
    t.nodes.clear()
    out = t.nodes.new("ShaderNodeOutputMaterial")
    emission = t.nodes.new("ShaderNodeEmission")
    emission.inputs["Strength"].default_value = 1.0
    geo = t.nodes.new("ShaderNodeNewGeometry")
    tangent = t.nodes.new("ShaderNodeTangent")  # configured as the add-on's
    tangent.direction_type, tangent.axis = "RADIAL", "Z"
    source = {"P": geo.outputs["Position"], "N": geo.outputs["Normal"], "T": tangent.outputs["Tangent"],
              "V": geo.outputs["Incoming"]}[name]
    lo, span = INPUT_RANGES[name]
    scaled = t.nodes.new("ShaderNodeVectorMath")  # 1024 u = (x - lo) * (1024 / span)
    scaled.operation = "MULTIPLY_ADD"
    scaled.inputs[1].default_value = (INPUT_LEVELS / span,) * 3
    scaled.inputs[2].default_value = (-lo * INPUT_LEVELS / span,) * 3
    t.links.new(source, scaled.inputs[0])
    part = t.nodes.new("ShaderNodeVectorMath")
    part.operation = "FLOOR" if level == "coarse" else "FRACTION"
    t.links.new(scaled.outputs[0], part.inputs[0])
    result = part.outputs[0]
    if level == "coarse":
        div = t.nodes.new("ShaderNodeVectorMath")
        div.operation = "SCALE"
        div.inputs["Scale"].default_value = 1.0 / INPUT_LEVELS
        t.links.new(part.outputs[0], div.inputs[0])
        result = div.outputs[0]
    t.links.new(result, emission.inputs["Color"])
    t.links.new(emission.outputs[0], out.inputs["Surface"])
    return mat


def render_inputs(scene, engine, objects, folder):
    """{name: (h*w, 3) float64} shading inputs P, N, T, V as `engine` sees them
    (eight renders; see INPUT_RANGES for the encoding and its precision)."""
    import numpy as np
    saved = {o.name: [s.material for s in o.material_slots] for o in objects}
    out = {}
    try:
        for name in INPUT_RANGES:
            u = 0.0
            for level, weight in (("coarse", 1.0), ("fine", 1.0 / INPUT_LEVELS)):
                mat = _input_material(name, level)
                for o in objects:
                    for slot in o.material_slots:
                        slot.material = mat
                path = os.path.join(folder, f"input_{engine}_{name}_{level}.exr")
                u = u + weight * read_combined(render(scene, engine, path))[:, :3].astype(np.float64)
                bpy.data.materials.remove(mat)
            lo, span = INPUT_RANGES[name]
            out[name] = lo + span * u
    finally:
        for o in objects:
            for slot, m in zip(o.material_slots, saved[o.name]):
                slot.material = m
    return out


def render(scene, engine, path):
    scene.render.engine = engine
    scene.render.filepath = path
    bpy.ops.render.render(write_still=True)
    return path


def read_combined(path):
    """The Combined pass, (h*w, 4) RGBA float32, from a multilayer EXR (OpenImageIO)."""
    import numpy as np
    import OpenImageIO as oiio
    inp = oiio.ImageInput.open(path)
    if inp is None:
        raise RuntimeError(f"cannot open {path}: {oiio.geterror()}")
    spec = inp.spec()
    pixels = np.asarray(inp.read_image(0, 0, 0, spec.nchannels, "float"))
    inp.close()
    names = list(spec.channelnames)
    idx = [next(i for i, n in enumerate(names) if n.endswith(f"Combined.{c}")) for c in "RGBA"]
    return pixels[:, :, idx].reshape(-1, 4)
