"""Export glTF with the thickness bake: mesh objects as Blender's own glTF
exporter writes them, each primitive with the custom vertex attribute
`_THICKNESS` (glTF's convention for an application's attribute: float
SCALAR, scene units, the bake of thickness.bake_thickness), which three.js's
GLTFLoader names `_thickness` and the three.js module of `oss-glsl --target
threejs` reads as it reads `a_thickness` (docs/threejs.md).

    from oss_material import gltf
    gltf.export_gltf([bpy.data.objects["Head"]], "/tmp/head.glb")

What is exported: for each object, its evaluated mesh as renders evaluate it
(render subdivision levels, the modifiers shown in renders: the surface the
bake is of), with the object's transform (its node's) and its materials,
through a temporary object that holds that mesh and a FLOAT point attribute
of the thickness (the bake's first channel); the originals are not changed
except by the bake itself (bake=True, the default, bakes first). The
temporary objects carry the originals' names in the file, and are removed
afterwards whatever happens. No skinning or shape keys are exported (the
mesh is evaluated); lights and cameras are not exported.

Blender's exporter names a custom attribute from the Blender attribute's
name: 3.4 exports every attribute as '_' + NAME.upper(); 3.5 and later only
those whose name starts with '_', as NAME.upper() (glTF-Blender-IO #1829),
both with `export_attributes=True`; the attribute is named for the running
version, and the written file is checked for `_THICKNESS` on every
primitive. The exporter writes into a temporary folder; the .glb is then
published by the core's writer (native.write_file_set: an earlier file
untouched on failure).

Not done: a thickness texture over the UVs (the vertex attribute only)."""

import json
import os
import struct
import tempfile

import bpy
import numpy as np
from bpy.props import BoolProperty, FloatProperty, IntProperty, StringProperty
from bpy_extras.io_utils import ExportHelper

from . import compat
from . import thickness as bakes
from .material import OssError
from .native import load
from .operators import reports_errors

GLTF_ATTRIBUTE = "_THICKNESS"  # in the file; GLTFLoader: geometry.attributes._thickness


def blender_attribute_name():
    """The Blender attribute name that the running exporter writes as `_THICKNESS`."""
    return compat.gltf_attribute_name(GLTF_ATTRIBUTE)


def _read_thickness(mesh, attribute, obj_name):
    attr = mesh.attributes.get(attribute)
    if attr is None or attr.domain != "POINT" or attr.data_type not in ("FLOAT_COLOR", "FLOAT"):
        raise OssError(f"'{obj_name}' has no thickness bake '{attribute}' on its evaluated mesh: bake it "
                       f"(Bake OSS Thickness, or export with bake=True)")
    if attr.data_type == "FLOAT":
        values = np.empty(len(attr.data), dtype=np.float32)
        attr.data.foreach_get("value", values)
        return values
    rgba = np.empty(4 * len(attr.data), dtype=np.float32)
    attr.data.foreach_get("color", rgba)
    return rgba[0::4].copy()


def _export_copy(obj, depsgraph, attribute):
    """A temporary object of `obj`'s evaluated mesh (render settings), world
    transform, with the FLOAT point attribute the exporter writes as
    _THICKNESS; the bake's own attribute left out of the copy."""
    with bakes._render_stack(obj, depsgraph, True):
        mesh = bpy.data.meshes.new_from_object(obj.evaluated_get(depsgraph), preserve_all_data_layers=True,
                                               depsgraph=depsgraph)
    try:
        values = _read_thickness(mesh, attribute, obj.name)
        for name in (attribute, blender_attribute_name()):
            if mesh.attributes.get(name) is not None:
                mesh.attributes.remove(mesh.attributes[name])
        mesh.attributes.new(blender_attribute_name(), "FLOAT", "POINT").data.foreach_set("value", values)
        copy = bpy.data.objects.new(f"{obj.name} (OSS glTF export)", mesh)
    except BaseException:  # the copy's mesh is removed, and the error goes on
        bpy.data.meshes.remove(mesh)
        raise
    copy.matrix_world = obj.matrix_world
    return copy


def _chunks(data):
    """The JSON and BIN chunks of a GLB (glTF 2.0, section "Binary glTF Layout")."""
    magic, version, length = struct.unpack_from("<4sII", data, 0)
    if magic != b"glTF" or version != 2 or length != len(data):
        raise OssError("the exporter's .glb is not a glTF 2.0 binary")
    chunks, at = {}, 12
    while at < length:
        size, kind = struct.unpack_from("<I4s", data, at)
        chunks[kind] = data[at + 8:at + 8 + size]
        at += 8 + size
    return json.loads(chunks[b"JSON"]), chunks.get(b"BIN\x00")


def _check_file(doc, names):
    """Every primitive of the exported meshes carries a float SCALAR _THICKNESS."""
    for mesh in doc.get("meshes", []):
        for prim in mesh["primitives"]:
            index = prim["attributes"].get(GLTF_ATTRIBUTE)
            acc = doc["accessors"][index] if index is not None else None
            if acc is None or acc["type"] != "SCALAR" or acc["componentType"] != 5126:
                raise OssError(f"Blender {bpy.app.version_string}'s glTF exporter wrote no float SCALAR "
                               f"{GLTF_ATTRIBUTE} on mesh '{mesh.get('name')}' (attributes: "
                               f"{', '.join(prim['attributes'])}) of {', '.join(names)}")


def export_gltf(objects, path, bake=True, attribute=bakes.DEFAULT_ATTRIBUTE, depsgraph=None, **bake_options):
    """Exports the mesh objects `objects` to `path` (a .glb) with each one's
    thickness as `_THICKNESS`; bake=True bakes each first (bake_options: thickness.bake_thickness's cone_angle,
    rays, seed), bake=False exports the bake `attribute` they have. Returns
    the list of written paths. Raises OssError (one line) for a non-mesh, a
    mesh without a bake, a path of another extension; OSError from the
    writer."""
    objects = list(objects)
    if not str(path).lower().endswith(".glb"):
        raise OssError(f"'{path}': expected a path ending in .glb (a binary glTF)")
    if not objects:
        raise OssError("no objects: give the meshes to export")
    for obj in objects:
        bakes._check_object(obj)
    if not hasattr(bpy.types, "EXPORT_SCENE_OT_gltf"):
        raise OssError("Blender's glTF exporter is not enabled: enable the add-on 'glTF 2.0 format' "
                       "(io_scene_gltf2) in Preferences > Add-ons")
    native = load()
    if bake:
        for obj in objects:
            bakes.bake_thickness(obj, depsgraph, attribute=attribute, **bake_options)
    if depsgraph is None:
        depsgraph = bpy.context.evaluated_depsgraph_get()
    depsgraph.update()
    scene = bpy.context.scene
    view_layer = bpy.context.view_layer
    selected = [o for o in view_layer.objects if o.select_get()]
    active = view_layer.objects.active
    copies, renamed = [], []
    try:
        for obj in objects:
            copy = _export_copy(obj, depsgraph, attribute)
            copies.append(copy)
            scene.collection.objects.link(copy)
        # The file's node and mesh names are the originals': swap names while exporting.
        for obj, copy in zip(objects, copies):
            for a, b in ((obj, copy), (obj.data, copy.data)):
                name = a.name
                a.name = f"{name} (OSS glTF original)"
                b.name = name
                renamed.append((a, b, name))
        for o in selected:
            o.select_set(False)
        for copy in copies:
            copy.select_set(True)
        view_layer.objects.active = copies[0]
        with tempfile.TemporaryDirectory(prefix="oss-gltf-") as tmp:
            result = bpy.ops.export_scene.gltf(filepath=os.path.join(tmp, "export.glb"), export_format="GLB",
                                               use_selection=True, export_apply=False, export_attributes=True,
                                               export_yup=True, export_normals=True, export_cameras=False,
                                               export_lights=False)
            if result != {"FINISHED"}:
                raise OssError(f"Blender's glTF exporter did not finish ({result})")
            files = []
            for name in sorted(os.listdir(tmp)):
                with open(os.path.join(tmp, name), "rb") as f:
                    files.append((name, f.read()))
    finally:
        for a, b, name in reversed(renamed):
            b.name = f"{name} (OSS glTF export)"
            a.name = name
        for copy in copies:
            mesh = copy.data
            bpy.data.objects.remove(copy)
            if mesh.users == 0:
                bpy.data.meshes.remove(mesh)
        for o in selected:
            if o.name in view_layer.objects:
                o.select_set(True)
        view_layer.objects.active = active
    if [name for name, _ in files] != ["export.glb"]:
        raise OssError(f"Blender's glTF exporter wrote {', '.join(n for n, _ in files)}: expected one .glb")
    _check_file(_chunks(files[0][1])[0], [o.name for o in objects])
    native.write_file_set([(path, files[0][1])])
    return [path]


class OSS_OT_export_gltf(bpy.types.Operator, ExportHelper):
    """Bake the thickness of the selected meshes and export them as glTF (.glb) with it as the vertex attribute _THICKNESS, for the three.js module"""  # noqa: E501 (the tooltip: one line)
    bl_idname = "oss.export_gltf"
    bl_label = "Export glTF with Thickness"
    filename_ext = ".glb"

    filter_glob: StringProperty(default="*.glb", options={"HIDDEN"})
    bake: BoolProperty(name="Bake First", default=True,
                       description="Bake the thickness before exporting (off: export the bake the meshes have)")
    cone_angle: FloatProperty(name="Cone Angle", default=15.0, min=0.0, max=89.0,
                              description="Half angle of the cone of rays around the inward normal, in degrees")
    rays: IntProperty(name="Rays", default=32, min=1, max=4096, description="Rays per vertex")

    @reports_errors
    def execute(self, context):
        objects = [o for o in context.selected_objects if o.type == "MESH"]
        if not objects:
            raise OssError("no mesh selected: select the meshes to export")
        options = {"cone_angle": self.cone_angle, "rays": self.rays} if self.bake else {}
        written = export_gltf(objects, self.filepath, bake=self.bake, **options)
        self.report({"INFO"}, f"wrote {', '.join(written)} ({len(objects)} meshes with {GLTF_ATTRIBUTE})")
        return {"FINISHED"}


CLASSES = (OSS_OT_export_gltf,)
