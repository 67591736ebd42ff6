"""The character scene, built by script inside Blender from HUMAN.blend (see
README.md): a 1.8 m human on a turntable, a key point light orbiting it, a
full-body camera and a close-up camera, 120 frames.

Scale: 1 scene unit = 1 m, so the materials use 1000 mm per scene unit (the
optical coefficients, in mm^-1, become 1000x per unit for the path-traced
ground truth). The scaled dipole's k stays the parameter table's default: it
is the paper's artistic scale, not a unit conversion.
"""

import math
import os

import bpy
import mathutils

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE = os.path.join(HERE, "HUMAN.blend")
HEIGHT_M = 1.8
MM_PER_UNIT = 1000.0
FRAMES = 120
LIGHT_RADIUS = 1.5        # m, the orbit of the key light
LIGHT_POWER_W = 4.0 * math.pi * LIGHT_RADIUS ** 2  # irradiance 1 W/m^2 at the orbit's radius
# The paper's Figures 2-3 and Figure 1, with the paper's values (oss.presets():
# "skin1" is the calibrated Skin1, "skin1-paper" the paper's).
VARIANTS = {"skin": "skin1-paper", "white": "white_coated-paper"}
# The regions of the per-region metrics (oss-compare's face and hands crops):
# spheres (name, centre, radius in m) in the character's pose at frame 1,
# measured on the evaluated mesh: the head spans z = 1.55 to 1.79 m, and the
# hands hang at x = +-0.39 m, z = 0.92 m.
REGIONS = (("face", (0.0, -0.01, 1.67), 0.15),
           ("hands", (0.39, -0.025, 0.92), 0.11), ("hands", (-0.39, -0.025, 0.92), 0.11))


def _link_human(scene):
    with bpy.data.libraries.load(SOURCE, link=False) as (src, dst):
        if "Cube" not in src.objects:
            raise RuntimeError(f"{SOURCE} has no object 'Cube' (the human mesh)")
        dst.objects = ["Cube"]
    human = dst.objects[0]
    human.name = "Character"
    scene.collection.objects.link(human)
    for m in human.modifiers:
        if m.type == "SUBSURF":
            m.levels, m.render_levels = 2, 2
    for p in human.data.polygons:
        p.use_smooth = True
    # 10.7 units tall in the source, centred on the origin: scale to 1.8 m
    # and stand it on z = 0 (the bounding box is of the unmodified mesh, whose
    # mirror and subdivision keep its extent to within a few mm).
    zs = [v.co.z for v in human.data.vertices]
    scale = HEIGHT_M / (max(zs) - min(zs))
    human.scale = (scale,) * 3
    human.location = (0.0, 0.0, -min(zs) * scale)
    human.data.materials.clear()
    return human


def _keyframe_spin(obj, axis_index, start, end, turns):
    from oss_material import compat  # the worker puts the add-on on sys.path first
    obj.rotation_euler[axis_index] = 0.0
    obj.keyframe_insert("rotation_euler", index=axis_index, frame=start)
    obj.rotation_euler[axis_index] = 2.0 * math.pi * turns
    obj.keyframe_insert("rotation_euler", index=axis_index, frame=end)
    for fc in compat.action_fcurves(obj):
        for k in fc.keyframe_points:
            k.interpolation = "LINEAR"


def build(scene=None, variant="skin", frames=FRAMES, resolution=(960, 540)):
    """Builds the character into `scene` (default: a new empty file). Returns
    a dict of the objects: character, turntable, light, camera, closeup."""
    if variant not in VARIANTS:
        raise ValueError(f"unknown variant '{variant}': expected one of {', '.join(VARIANTS)}")
    if scene is None:
        bpy.ops.wm.read_factory_settings(use_empty=True)
        scene = bpy.context.scene
    scene.frame_start, scene.frame_end = 1, frames
    human = _link_human(scene)

    # The turntable: one turn over the animation.
    turntable = bpy.data.objects.new("Turntable", None)
    scene.collection.objects.link(turntable)
    human.parent = turntable
    _keyframe_spin(turntable, 2, 1, frames, 1.0)

    # The key light orbits against the turntable and rises and falls, so the
    # lit side, the back-lit hands, the ears and the feet all come into view.
    rig = bpy.data.objects.new("LightRig", None)
    scene.collection.objects.link(rig)
    _keyframe_spin(rig, 2, 1, frames, -0.5)
    light = bpy.data.objects.new("Key", bpy.data.lights.new("Key", "POINT"))
    light.data.energy = LIGHT_POWER_W
    light.data.shadow_soft_size = 0.05
    light.parent = rig
    light.location = (0.0, -LIGHT_RADIUS, 1.2)
    light.keyframe_insert("location", index=2, frame=1)
    light.location.z = 1.8
    light.keyframe_insert("location", index=2, frame=frames // 2)
    light.location.z = 0.6
    light.keyframe_insert("location", index=2, frame=frames)
    scene.collection.objects.link(light)

    def camera(name, location, target, lens):
        cam = bpy.data.objects.new(name, bpy.data.cameras.new(name))
        cam.data.lens = lens
        cam.location = location
        direction = mathutils.Vector(target) - mathutils.Vector(location)
        cam.rotation_euler = direction.to_track_quat("-Z", "Y").to_euler()
        scene.collection.objects.link(cam)
        return cam

    full = camera("Camera", (0.0, -5.6, 0.9), (0.0, 0.0, 0.88), 50.0)
    # The close-up: head, shoulders and both hands (the arms hang to z = 0.9 m
    # at x = +-0.39 m), 0.85 to 1.85 m in height, for the face and hands crops.
    closeup = camera("CloseUp", (0.0, -2.6, 1.36), (0.0, 0.0, 1.34), 50.0)
    scene.camera = full

    from oss_material import compat  # the worker puts the add-on on sys.path first
    scene.world = compat.new_world("World", (0.0, 0.0, 0.0))
    r = scene.render
    r.resolution_x, r.resolution_y, r.resolution_percentage = resolution[0], resolution[1], 100
    r.film_transparent = True
    scene.view_settings.view_transform = "Standard"
    scene.view_settings.look = "None"
    return {"scene": scene, "character": human, "turntable": turntable, "light": light, "camera": full,
            "closeup": closeup, "preset": VARIANTS[variant]}
