"""Exports the character's head (scenes/HUMAN.blend, sized as scenes/character.py
builds it: 1.8 m, subdivided twice, smooth) as a binary glTF for the three.js
parity test, with Blender's own glTF exporter (Y up, normals, no materials).

    blender -b --factory-startup --python-exit-code 1 --python tests/web/export_head.py -- OUT.glb
"""

import os
import sys

import bpy

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "scenes"))
import character  # noqa: E402  (scenes/character.py: the same mesh, scale and modifiers)

# The head and neck: everything above this height (m) of the 1.8 m character.
NECK_Z = 1.52


def main(out):
    scene = bpy.context.scene
    for obj in list(scene.objects):
        bpy.data.objects.remove(obj)
    human = character._link_human(scene)
    # Bake scale and modifiers into the mesh, then keep the head only.
    depsgraph = bpy.context.evaluated_depsgraph_get()
    mesh = bpy.data.meshes.new_from_object(human.evaluated_get(depsgraph))
    mesh.transform(human.matrix_world)
    head = bpy.data.objects.new("Head", mesh)
    scene.collection.objects.link(head)
    bpy.data.objects.remove(human)
    import bmesh
    bm = bmesh.new()
    bm.from_mesh(mesh)
    bmesh.ops.delete(bm, geom=[v for v in bm.verts if v.co.z < NECK_Z], context="VERTS")
    bm.to_mesh(mesh)
    bm.free()
    for p in mesh.polygons:
        p.use_smooth = True
    if len(mesh.polygons) < 100:
        raise RuntimeError(f"the head has only {len(mesh.polygons)} faces above z = {NECK_Z} m")
    for obj in scene.objects:
        obj.select_set(obj == head)
    bpy.context.view_layer.objects.active = head
    bpy.ops.export_scene.gltf(filepath=out, export_format="GLB", use_selection=True, export_normals=True,
                              export_materials="NONE", export_texcoords=False, export_yup=True)
    tris = sum(len(p.vertices) - 2 for p in mesh.polygons)
    print(f"export_head: {out}: {len(mesh.vertices)} vertices, {tris} triangles")


if __name__ == "__main__":
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    if len(argv) != 1:
        raise SystemExit("usage: blender -b --factory-startup --python-exit-code 1 --python export_head.py -- OUT.glb")
    main(os.path.abspath(argv[0]))
