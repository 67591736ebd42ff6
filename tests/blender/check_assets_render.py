"""Renders every material of the OSS asset library in a Blender WITHOUT the
add-on (nothing of oss_material is imported: a render farm's Blender), in
EEVEE, tiny, and checks that each render is finite and lights the ball.

    blender -b --factory-startup --python-exit-code 1 --python check_assets_render.py -- LIBRARY.blend OUT_DIR ENGINE

ENGINE: this Blender's EEVEE id (compat.EEVEE, given by test_assets.py: this
script imports nothing of the add-on).

Prints one line per asset and "rendered N assets"; exits 1 naming the assets
that failed."""

import math
import os
import sys

import bpy
import numpy as np
import OpenImageIO as oiio

args = sys.argv[sys.argv.index("--") + 1:]
library, out, engine = args[0], args[1], args[2]
os.makedirs(out, exist_ok=True)
assert "oss_material" not in sys.modules

bpy.ops.wm.read_factory_settings(use_empty=True)
scene = bpy.context.scene
scene.render.engine = engine
bpy.ops.mesh.primitive_uv_sphere_add(radius=0.05, location=(0.0, 0.0, 0.0))
ball = bpy.context.object
light = bpy.data.objects.new("Key", bpy.data.lights.new("Key", "POINT"))
light.data.energy = 5.0
light.location = (0.1, -0.15, 0.15)
scene.collection.objects.link(light)
cam = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
cam.location = (0.0, -0.25, 0.0)
cam.rotation_euler = (math.radians(90), 0.0, 0.0)
scene.collection.objects.link(cam)
scene.camera = cam
r = scene.render
r.resolution_x, r.resolution_y, r.resolution_percentage = 32, 24, 100
r.film_transparent = True
r.image_settings.file_format = "OPEN_EXR"
r.image_settings.color_depth = "32"
scene.eevee.taa_render_samples = 1

with bpy.data.libraries.load(library, link=False) as (data_from, data_to):
    data_to.materials = list(data_from.materials)
failed, count = [], 0
for mat in data_to.materials:
    ball.data.materials.clear()
    ball.data.materials.append(mat)
    path = os.path.join(out, f"asset{count:03d}.exr")
    r.filepath = path
    bpy.ops.render.render(write_still=True)
    px = oiio.ImageBuf(path).get_pixels(oiio.FLOAT).reshape(-1, 4)
    hit = px[px[:, 3] > 0.5, :3]
    ok = bool(np.all(np.isfinite(px)) and len(hit) > 20 and hit.max() > 1e-4 and np.all(px[:, :3] >= 0.0))
    print(f"asset '{mat.name}': {'ok' if ok else 'FAILED'} (ball pixels {len(hit)}, "
          f"mean {hit.mean(axis=0) if len(hit) else 'none'})", flush=True)
    if not ok:
        failed.append(mat.name)
    count += 1
print(f"rendered {count} assets without the add-on with Blender {bpy.app.version_string}", flush=True)
if failed:
    print("failed: " + ", ".join(failed), flush=True)
    sys.stdout.flush()
    os._exit(1)
os._exit(0)
