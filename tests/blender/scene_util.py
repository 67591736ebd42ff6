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


def use_addon():
    if ADDON_DIR not in sys.path:
        sys.path.insert(0, ADDON_DIR)
    import oss_material
    return oss_material


def empty_scene():
    bpy.ops.wm.read_factory_settings(use_empty=True)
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
    r.image_settings.file_format = "OPEN_EXR_MULTILAYER"
    r.image_settings.color_depth = "32"
    r.image_settings.exr_codec = "ZIP"
    scene.view_settings.view_transform = "Standard"
    scene.view_settings.look = "None"
    scene.view_settings.exposure = 0.0
    scene.view_settings.gamma = 1.0
    scene.cycles.samples = 1
    scene.cycles.use_denoising = False
    scene.cycles.pixel_filter_type = "BOX"
    scene.cycles.max_bounces = 0
    scene.eevee.taa_render_samples = 1
    world = bpy.data.worlds.new("World")
    world.color = (0.0, 0.0, 0.0)
    scene.world = world
    layer = scene.view_layers[0]
    for name in AOVS:
        aov = layer.aovs.add()
        aov.name, aov.type = name, "COLOR"
    return scene, sphere, plane, light


def add_aov_outputs(mat):
    """AOVs of the shading inputs the group sees: P, N, V from a Geometry node
    and T from the material's own Tangent node (the one wired into the group)."""
    from oss_material import material as materials
    tree = mat.node_tree
    geo = tree.nodes.new("ShaderNodeNewGeometry")
    tangent = tree.nodes[materials.TANGENT_NAME]
    for name, socket in (("P", geo.outputs["Position"]), ("N", geo.outputs["Normal"]),
                         ("T", tangent.outputs["Tangent"]), ("V", geo.outputs["Incoming"])):
        out = tree.nodes.new("ShaderNodeOutputAOV")
        if hasattr(out, "aov_name"):  # Blender 4.x
            out.aov_name = name
        else:  # 3.x: the AOV output's own `name` property
            out.name = name
        tree.links.new(socket, out.inputs["Color"])


def render(scene, engine, path):
    scene.render.engine = engine
    scene.render.filepath = path
    bpy.ops.render.render(write_still=True)
    return path


def read_layers(path):
    """{pass name: (h, w, 3) float32 array} from a multilayer EXR (OpenImageIO)."""
    import numpy as np
    import OpenImageIO as oiio
    inp = oiio.ImageInput.open(path)
    if inp is None:
        raise RuntimeError(f"cannot open {path}: {oiio.geterror()}")
    spec = inp.spec()
    pixels = inp.read_image(0, 0, 0, spec.nchannels, "float")
    inp.close()
    names = list(spec.channelnames)
    out = {}
    for name in ("Combined",) + AOVS:
        idx = [next(i for i, n in enumerate(names) if n.endswith(f".{name}.{c}")) for c in "RGB"]
        out[name] = np.asarray(pixels)[:, :, idx]
    return out
