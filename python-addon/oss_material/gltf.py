"""Export glTF with the thickness bake: mesh objects as Blender's own glTF
exporter writes them, each primitive with the custom vertex attribute
`_THICKNESS` (glTF's convention for an application's attribute: float
SCALAR, scene units, the bake of thickness.bake_thickness), which three.js's
GLTFLoader names `_thickness` and the three.js module of `oss-glsl --target
threejs` reads as it reads `a_thickness` (docs/threejs.md).

    gltf.export_gltf([bpy.data.objects["Head"]], "/tmp/head.glb")  # this module, oss_material.gltf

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

texture=True also writes the thickness as a texture over each mesh's active
UV map, in glTF's standard place: the material extension KHR_materials_volume
(`thicknessTexture`, the G channel, times `thicknessFactor`, in the mesh's
coordinate space: the node's scale applies), which GLTFLoader reads into
MeshPhysicalMaterial's `thicknessMap` and `thickness` and the three.js module
reads with `createMaterial({ thicknessFrom: mesh.material })`. The texture is
the exported mesh's thickness rasterised here over its UV triangles (each
texel centre: the barycentric interpolation of the vertex values, as a GPU
interpolates the attribute; islands extended by thickness_texture.TEXTURE_MARGIN texels for the
filter at seams), not a Cycles bake: the same values on every Blender, no
render engine involved (a Cycles DIFFUSE or EMIT bake wrote zeros in
Debian's Blender 3.4 here, even of a constant colour; 5.2's worked). It is
quantised to an 8-bit greyscale PNG from 0 to `texture_max` (default: the
object's largest baked thickness; a smaller one clamps the thicker parts,
where transmission is negligible, and shrinks the step, texture_max / 255),
then added to the exporter's .glb (its JSON and BIN chunks rewritten here). Overlapping UV
islands: the later triangle's value wins. Each object gets its own texture
and so its own material (a copy where a material is shared). glTF asks for
KHR_materials_transmission beside the volume extension; it is not added, so
other viewers draw the file as before."""

import math
import os
import tempfile

import bpy
import numpy as np
from bpy.props import BoolProperty, FloatProperty, IntProperty, StringProperty
from bpy_extras.io_utils import ExportHelper

from . import compat, gltf_file, thickness_texture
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


def export_gltf(objects, path, bake=True, attribute=bakes.DEFAULT_ATTRIBUTE, depsgraph=None, texture=False,
                texture_size=512, texture_max=None, **bake_options):
    """Exports the mesh objects `objects` to `path` (a .glb) with each one's
    thickness as `_THICKNESS`; bake=True bakes each first (bake_options: thickness.bake_thickness's cone_angle,
    rays, seed), bake=False exports the bake `attribute` they have.
    texture=True also writes each one's thickness as a texture_size x
    texture_size KHR_materials_volume thickness texture over its active UV
    map, 8 bits from 0 to texture_max (scene units; None: each object's
    largest baked thickness). Returns the list of written paths. Raises
    OssError (one line) for a non-mesh, a mesh without a bake, a path of
    another extension, texture=True on a mesh without a UV map; OSError from
    the writer."""
    objects = list(objects)
    if not str(path).lower().endswith(".glb"):
        raise OssError(f"'{path}': expected a path ending in .glb (a binary glTF)")
    if not objects:
        raise OssError("no objects: give the meshes to export")
    for obj in objects:
        bakes._check_object(obj)
    if texture:
        if not (isinstance(texture_size, int) and 4 <= texture_size <= 16384):
            raise OssError(f"texture_size {texture_size!r}: expected a whole number of texels from 4 to 16384")
        if texture_max is not None and not (math.isfinite(texture_max) and texture_max > 0):
            raise OssError(f"texture_max {texture_max!r}: expected a thickness above 0 (scene units) or None")
        for obj in objects:
            thickness_texture.uv_index(obj, obj.data)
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
        textures = []
        for obj, copy in zip(objects, copies) if texture else ():
            tex_coord = thickness_texture.uv_index(obj, copy.data)
            values = _read_thickness(copy.data, blender_attribute_name(), obj.name)
            top = float(texture_max) if texture_max is not None else float(values.max())
            if not top > 0:
                raise OssError(f"'{obj.name}': its baked thickness is 0 everywhere: no texture to scale")
            baked = thickness_texture.thickness_texture(copy.data, values, texture_size)
            grey = np.rint(np.clip(baked / top, 0.0, 1.0) * 255.0).astype(np.uint8)
            # The file's thickness is in the mesh's space: the node's scale applies.
            scale = abs(float(np.linalg.det(np.array(copy.matrix_world)[:3, :3]))) ** (1.0 / 3.0)
            textures.append((obj.name, gltf_file.png_grey8(grey), tex_coord, top / scale))
        # The file's node and mesh names are the originals': swap names while exporting.
        for obj, copy in zip(objects, copies):
            for a, b in ((obj, copy), (obj.data, copy.data)):
                name = a.name
                a.name = f"{name} (OSS glTF original)"
                b.name = name
                renamed.append((a, b, name))
        for o in view_layer.objects:
            if o.select_get():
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
    data = files[0][1]
    _check_file(gltf_file.chunks(data)[0], [o.name for o in objects])
    if texture:
        data = gltf_file.add_textures(data, textures)
    native.write_file_set([(path, data)])
    return [path]


class OSS_OT_export_gltf(bpy.types.Operator, ExportHelper):
    """Bake the thickness of the selected meshes and export them as glTF (.glb) with it as the vertex attribute _THICKNESS (and optionally a thickness texture), for the three.js module"""  # noqa: E501 (the tooltip: one line)
    bl_idname = "oss.export_gltf"
    bl_label = "Export glTF with Thickness"
    filename_ext = ".glb"

    filter_glob: StringProperty(default="*.glb", options={"HIDDEN"})
    bake: BoolProperty(name="Bake First", default=True,
                       description="Bake the thickness before exporting (off: export the bake the meshes have)")
    cone_angle: FloatProperty(name="Cone Angle", default=15.0, min=0.0, max=89.0,
                              description="Half angle of the cone of rays around the inward normal, in degrees")
    rays: IntProperty(name="Rays", default=32, min=1, max=4096, description="Rays per vertex")
    texture: BoolProperty(name="Thickness Texture", default=False,
                          description="Also bake the thickness into a texture over each mesh's active UV map "
                          "(KHR_materials_volume's thickness texture)")
    texture_size: IntProperty(name="Texture Size", default=512, min=4, max=16384,
                              description="Width and height of each thickness texture, in texels")
    texture_max: FloatProperty(name="Texture Max", default=0.0, min=0.0, unit="LENGTH",
                               description="The thickness of the texture's white (8 bits from 0 to it; thicker "
                                           "clamps). 0: each mesh's largest baked thickness")

    @reports_errors
    def execute(self, context):
        objects = [o for o in context.selected_objects if o.type == "MESH"]
        if not objects:
            raise OssError("no mesh selected: select the meshes to export")
        options = {"cone_angle": self.cone_angle, "rays": self.rays} if self.bake else {}
        written = export_gltf(objects, self.filepath, bake=self.bake, texture=self.texture,
                              texture_size=self.texture_size, texture_max=self.texture_max or None, **options)
        self.report({"INFO"}, f"wrote {', '.join(written)} ({len(objects)} meshes with {GLTF_ATTRIBUTE}"
                              f"{' and a ' + gltf_file.VOLUME + ' thickness texture' if self.texture else ''})")
        return {"FINISHED"}


CLASSES = (OSS_OT_export_gltf,)
