"""Renders every material of the OSS asset library in a Blender WITHOUT the
add-on (nothing of oss_material is imported: a render farm's Blender), in
EEVEE, tiny, and checks that each render is finite and lights the ball.

    blender -b --factory-startup --python-exit-code 1 --python check_assets_render.py -- LIBRARY.blend OUT_DIR ENGINE

ENGINE: this Blender's EEVEE id (compat.EEVEE, given by test_assets.py: this
script imports nothing of the add-on).

All the assets in one render: one ball each, on a grid seen by an
orthographic camera, under one sun (the same light on every ball), so that
each ball fills its own 16 x 16 px tile. One render instead of one per asset:
EEVEE's cost per render (its world bake, its shadow maps) is paid once.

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

TILE = 16        # pixels per ball
SPACING = 0.12   # metres between ball centres (radius 0.05: 1 px margin at least)

bpy.ops.wm.read_factory_settings(use_empty=True)
scene = bpy.context.scene
scene.render.engine = engine
with bpy.data.libraries.load(library, link=False) as (data_from, data_to):
    data_to.materials = list(data_from.materials)
materials = list(data_to.materials)
cols = max(1, math.ceil(math.sqrt(len(materials))))
rows = max(1, math.ceil(len(materials) / cols))
balls = []
for i, mat in enumerate(materials):
    row, col = divmod(i, cols)
    # Row 0 at the top of the frame; the camera looks down -Y.
    x = (col - (cols - 1) / 2) * SPACING
    z = ((rows - 1) / 2 - row) * SPACING
    bpy.ops.mesh.primitive_uv_sphere_add(radius=0.05, location=(x, 0.0, z))
    ball = bpy.context.object
    ball.data.materials.append(mat)
    balls.append((mat, row, col))
sun = bpy.data.objects.new("Key", bpy.data.lights.new("Key", "SUN"))
sun.data.energy = 3.0
sun.rotation_euler = (math.radians(60), 0.0, math.radians(30))  # from the camera's side, up and right
scene.collection.objects.link(sun)
cam = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
cam.data.type = "ORTHO"
cam.data.ortho_scale = cols * SPACING  # the frame's width: cols tiles
cam.location = (0.0, -1.0, 0.0)
cam.rotation_euler = (math.radians(90), 0.0, 0.0)
scene.collection.objects.link(cam)
scene.camera = cam
r = scene.render
r.resolution_x, r.resolution_y, r.resolution_percentage = cols * TILE, rows * TILE, 100
r.film_transparent = True
r.image_settings.file_format = "OPEN_EXR"
r.image_settings.color_depth = "32"
scene.eevee.taa_render_samples = 1
if "64" in {item.identifier for item in scene.eevee.bl_rna.properties["gi_cubemap_resolution"].enum_items}:
    scene.eevee.gi_cubemap_resolution = "64"  # the world is empty: the same image, without EEVEE 3.x's 2 s bake

path = os.path.join(out, "assets.exr")
r.filepath = path
bpy.ops.render.render(write_still=True)
image = oiio.ImageBuf(path).get_pixels(oiio.FLOAT)  # (rows * TILE, cols * TILE, 4), top row first
failed = []
for mat, row, col in balls:
    px = image[row * TILE:(row + 1) * TILE, col * TILE:(col + 1) * TILE].reshape(-1, 4)
    hit = px[px[:, 3] > 0.5, :3]
    ok = bool(np.all(np.isfinite(px)) and len(hit) > 20 and hit.max() > 1e-4 and np.all(px[:, :3] >= 0.0))
    print(f"asset '{mat.name}': {'ok' if ok else 'FAILED'} (ball pixels {len(hit)}, "
          f"mean {hit.mean(axis=0) if len(hit) else 'none'})", flush=True)
    if not ok:
        failed.append(mat.name)
# The tiles hold nothing but their own ball: alpha 0 at every tile's corners.
corners = image[::TILE, ::TILE, 3]
if np.any(corners > 0.5):
    failed.append(f"the grid (a ball reaches a tile's corner: {int(np.sum(corners > 0.5))} corners)")
print(f"rendered {len(balls)} assets without the add-on with Blender {bpy.app.version_string}", flush=True)
if failed:
    print("failed: " + ", ".join(failed), flush=True)
    sys.stdout.flush()
    os._exit(1)
os._exit(0)
