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
COMPARE_DIR = os.path.join(ROOT, "compare")  # oss_compare, the batch tool
AOVS = ("P", "N", "T", "V")
for _path in (ADDON_DIR, COMPARE_DIR):
    if _path not in sys.path:
        sys.path.insert(0, _path)

from oss_material import compat  # noqa: E402  (every version difference; the tests name none)
from oss_compare import capture  # noqa: E402  (the fit's input capture: the tests' encoding too)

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


def registered_world(width, height, prepare=None):
    """A pytest fixture body: the test scene (build) as dict(scene,
    objects=[sphere, plane], key) with the add-on registered, unregistered
    afterwards; prepare(scene, key), if given, adjusts the scene first."""
    scene, sphere, plane, key = build(width, height)
    if prepare is not None:
        prepare(scene, key)
    mod = use_addon()
    mod.register()
    yield dict(scene=scene, objects=[sphere, plane], key=key)
    mod.unregister()


def assign_world(world, **kwargs):
    """assign() on the objects of a registered_world."""
    return assign(world["objects"], **kwargs)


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


def smooth_sphere(name, **kwargs):
    """A UV sphere (bpy.ops.mesh.primitive_uv_sphere_add(**kwargs)) named
    `name`, shaded smooth; it is the active object."""
    bpy.ops.mesh.primitive_uv_sphere_add(**kwargs)
    sphere = bpy.context.object
    sphere.name = name
    bpy.ops.object.shade_smooth()
    return sphere


def key_light(scene, location, energy=1000.0, color=None):
    """The point light "Key" (object and data) of `energy` W at `location`,
    in `scene`."""
    light_data = bpy.data.lights.new("Key", "POINT")
    light_data.energy = energy
    if color is not None:
        light_data.color = color
    light = bpy.data.objects.new("Key", light_data)
    light.location = location
    scene.collection.objects.link(light)
    return light


def camera(scene, location, rotation):
    """The camera "Camera" at `location`, turned by the Euler angles
    `rotation`: the scene's camera."""
    cam = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    cam.location = location
    cam.rotation_euler = rotation
    scene.collection.objects.link(cam)
    scene.camera = cam
    return cam


def build(width=64, height=48):
    scene = empty_scene()
    sphere = smooth_sphere("Sphere", segments=48, ring_count=24, radius=1.0, location=(0.0, 0.0, 1.0))
    bpy.ops.mesh.primitive_plane_add(size=8.0, location=(0.0, 0.0, 0.0))
    plane = bpy.context.object
    plane.name = "Plane"
    light = key_light(scene, (1.5, -1.0, 2.5), color=(1.0, 0.9, 0.8))
    camera(scene, (0.0, -5.0, 2.2), (math.radians(80), 0.0, 0.0))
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
    compat.eevee_shadow_pool(scene, 64)  # the same pixels at the tests' sizes, faster
    scene.world = compat.new_world("World", (0.0, 0.0, 0.0))
    return scene, sphere, plane, light


def render_inputs(scene, engine, objects, folder):
    """{name: (h*w, 3) float64} shading inputs P, N, T, V as `engine` sees them:
    eight renders of the fit's capture encoding (oss_compare.capture, which
    gives its precision), in the fixed ranges of this scene."""
    return capture.render_inputs(scene, engine, objects, folder, render=render)[0]


# render(scene, engine, path) renders a still into path; read_combined(path)
# is its Combined pass, (h*w, 4) RGBA float32 (OpenImageIO).
render, read_combined = capture.render_still, capture.read_combined
