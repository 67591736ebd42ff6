"""Exports a classic scene (scenes/classic.py: bunny, head) at given frames for
bench/threejs_head_to_head.py: the mesh as glTF with the add-on's
oss_material.gltf.export_gltf (the thickness bake as the vertex attribute
`_THICKNESS` and a KHR_materials_volume thickness texture over a UV map that
this script adds, Smart UV Project: the npm meshes have none), and a JSON of
the camera and lights at each frame, in glTF's axes (+y up: Blender's
(x, y, z) is glTF's (x, z, -y)), and the world's grey.

    blender -b --factory-startup --python-exit-code 1 --python-use-system-env \\
        --python bench/export_classic_gltf.py -- SCENE OUT.glb OUT.json W H FRAME [FRAME ...]
(PYTHONPATH=build/plugin: the native module.)
"""

import json
import math
import os
import sys

import bpy

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, ".."))
sys.path[:0] = [os.path.join(ROOT, "python-addon"), os.path.join(ROOT, "scenes")]

TEXTURE_SIZE = 512


def gl(v):
    """Blender's z-up vector in glTF's y-up axes (what the glTF exporter does)."""
    return [float(v[0]), float(v[2]), float(-v[1])]


def add_uv(obj):
    """A UV map over the whole mesh (Smart UV Project), for the thickness texture."""
    bpy.context.view_layer.objects.active = obj
    obj.select_set(True)
    bpy.ops.object.mode_set(mode="EDIT")
    bpy.ops.mesh.select_all(action="SELECT")
    bpy.ops.uv.smart_project(angle_limit=math.radians(66.0), island_margin=0.02)
    bpy.ops.object.mode_set(mode="OBJECT")


def main(name, glb, out_json, width, height, frames):
    import classic
    from oss_material import gltf
    built = classic.build(name, resolution=(width, height))
    scene, obj, cam = built["scene"], built["meshes"][0], built["camera"]
    add_uv(obj)
    gltf.export_gltf([obj], glb, texture=True, texture_size=TEXTURE_SIZE)
    views = {}
    for frame in frames:
        scene.frame_set(frame)
        m = cam.matrix_world
        look = -m.col[2].xyz  # the camera looks along its -z
        up = m.col[1].xyz
        rx, ry = width, height
        half_h = 18.0 if ry > rx else 18.0 * ry / rx  # AUTO sensor fit: 36 mm across the larger side
        fov = math.degrees(2.0 * math.atan(half_h / cam.data.lens))
        lights = []
        for light in (o for o in scene.objects if o.type == "LIGHT"):
            lights.append({"name": light.name, "type": light.data.type.lower(),
                           "position": gl(light.matrix_world.translation), "power_w": float(light.data.energy),
                           "color": [float(c) for c in light.data.color],
                           "radius": float(light.data.shadow_soft_size)})
        views[str(frame)] = {"camera": {"position": gl(m.translation), "look": gl(look), "up": gl(up), "fov": fov,
                                        "near": float(cam.data.clip_start), "far": float(cam.data.clip_end),
                                        "resolution": [width, height]},
                             "lights": lights, "backlit": frame in built["backlit"]}
    with open(out_json, "w") as f:
        json.dump({"scene": name, "preset": built["preset"], "world_grey": classic.WORLD_GREY,
                   "mm_per_unit": classic.MM_PER_UNIT, "frames": views}, f, indent=1)
    print(f"export_classic_gltf: Blender {bpy.app.version_string}: {name} -> {glb}, {out_json}")


if __name__ == "__main__":
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    if len(argv) < 6:
        raise SystemExit(__doc__)
    main(argv[0], os.path.abspath(argv[1]), os.path.abspath(argv[2]), int(argv[3]), int(argv[4]),
         [int(a) for a in argv[5:]])
