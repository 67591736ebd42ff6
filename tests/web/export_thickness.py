"""Builds a sphere (radius 2 cm, at x = -3.5 cm, by its object location) and a
thin slab (6 x 6 cm, 2 mm thick along Blender's y, at x = +3.5 cm, in its
mesh), both with their primitives' default UV maps, and exports both with
the add-on's one-call route, oss_material.gltf.export_gltf (bake, then
Blender's glTF exporter with the bake as `_THICKNESS`), for
tests/web/test_gltf_thickness.py; with TEX.glb, the same bake again with
texture=True (KHR_materials_volume thickness textures over the UVs).

    blender -b --factory-startup --python-exit-code 1 --python-use-system-env \\
        --python tests/web/export_thickness.py -- OUT.glb [TEX.glb]
(PYTHONPATH=build/plugin: the native module.)
"""

import os
import sys

import bmesh
import bpy

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "python-addon"))

SPHERE_R, SPHERE_X = 0.02, -0.035
SLAB_HALF, SLAB_H, SLAB_X = 0.03, 0.002, 0.035
TEXTURE_SIZE = 256


def build():
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj)
    scene = bpy.context.scene
    me = bpy.data.meshes.new("Sphere")
    bm = bmesh.new()
    bm.loops.layers.uv.new("UVMap")
    bmesh.ops.create_uvsphere(bm, u_segments=48, v_segments=24, radius=SPHERE_R, calc_uvs=True)
    bm.to_mesh(me)
    bm.free()
    sphere = bpy.data.objects.new("Sphere", me)
    sphere.location = (SPHERE_X, 0.0, 0.0)
    # The slab: a cube subdivided into 8 x 8 grids per face (interior vertices
    # of the big faces have the face's normal exactly), then scaled in the mesh.
    me = bpy.data.meshes.new("Slab")
    bm = bmesh.new()
    bm.loops.layers.uv.new("UVMap")
    bmesh.ops.create_cube(bm, size=2.0, calc_uvs=True)
    bmesh.ops.subdivide_edges(bm, edges=bm.edges[:], cuts=7, use_grid_fill=True)
    for v in bm.verts:
        v.co.x, v.co.y, v.co.z = SLAB_X + SLAB_HALF * v.co.x, 0.5 * SLAB_H * v.co.y, SLAB_HALF * v.co.z
    bm.to_mesh(me)
    bm.free()
    slab = bpy.data.objects.new("Slab", me)
    for obj in (sphere, slab):
        for p in obj.data.polygons:
            p.use_smooth = True
        scene.collection.objects.link(obj)
    return [sphere, slab]


def main(out, tex=None):
    from oss_material import gltf
    objects = build()
    written = gltf.export_gltf(objects, out, rays=64, seed=1)
    if tex:
        written += gltf.export_gltf(objects, tex, bake=False, texture=True, texture_size=TEXTURE_SIZE)
    # The originals: unchanged but for their bake attribute, named as before.
    assert [o.name for o in objects] == ["Sphere", "Slab"] and len(bpy.data.objects) == 2, list(bpy.data.objects)
    print(f"export_thickness: Blender {bpy.app.version_string}: wrote {written}")


if __name__ == "__main__":
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    if len(argv) not in (1, 2):
        raise SystemExit("usage: blender -b --factory-startup --python-exit-code 1 --python export_thickness.py "
                         "-- OUT.glb [TEX.glb]")
    main(*(os.path.abspath(a) for a in argv))
