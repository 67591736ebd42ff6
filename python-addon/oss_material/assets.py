"""The OSS asset library (issue 12, README "The asset library"): a .blend of
every preset in every model (and the fitted preset files), each a marked,
cataloged, tagged material asset with a rendered preview, made by
`make assets` (tools/make_assets.py) and carried in the add-on's packages
under assets/ (python-addon/package.cmake).

- OSS_OT_register_asset_library adds the folder to Preferences > File Paths >
  Asset Libraries as "OSS Material".
- A library material carries no drivers (appending a material appends the
  IDs its drivers read: the library's own scene would come along), only the
  mark UNBOUND. When it lands in a file (dragged from the Asset Browser onto
  an object, appended, or a file holding one is opened) the handlers below
  bind it as Assign OSS Material does: the scene's unit scale, and in the
  exact mode the scene's key light. Without the add-on it renders as any OSS
  material does (plain nodes), with the library's 1000 mm per unit."""

import os
import uuid

import bpy
from bpy.app.handlers import persistent
from bpy.props import StringProperty

from . import eevee_graph, material as materials
from .native import load
from .nodes import group as groups

LIBRARY_NAME = "OSS Material"
BLEND_NAME = "oss_material_assets.blend"
CATALOG_FILE = "blender_assets.cats.txt"
UNBOUND = "oss_unbound"  # a library material's mark: bind me where I land
# The catalog of each measured material (an unknown preset goes to "Other").
CATALOGS = {
    "Skin": ("skin1", "skin2", "paper_skin"),
    "Food": ("apple", "chicken1", "chicken2", "potato"),
    "Liquids": ("cream", "ketchup", "skimmilk", "wholemilk"),
    "Stone": ("marble",),
    "Coatings": ("white_coated", "spectralon"),
}
FITTED = "Fitted"  # preset files (presets/fitted/*.json)
OTHER = "Other"
ROOT = "OSS"  # catalogs are OSS/Skin, OSS/Food, ...
_NAMESPACE = uuid.UUID("5b0c8f3e-7f57-4d0a-9a4e-2f1c0a6b12c3")


def catalog_of(preset):
    for catalog, names in CATALOGS.items():
        if preset in names:
            return catalog
    return OTHER


def catalog_path(catalog):
    return f"{ROOT}/{catalog}"


def catalog_id(catalog):
    """A catalog's UUID: the same in every build (uuid5 of its path)."""
    return str(uuid.uuid5(_NAMESPACE, catalog_path(catalog)))


def catalog_text(catalogs):
    """blender_assets.cats.txt for `catalogs` (and their parent OSS)."""
    lines = ["# This is an Asset Catalog Definition file for Blender.", "#",
             "# Written by tools/make_assets.py (make assets): the catalogs of the OSS Material presets.",
             "", "VERSION 1", ""]
    lines.append(f"{uuid.uuid5(_NAMESPACE, ROOT)}:{ROOT}:{ROOT}")
    for catalog in catalogs:
        lines.append(f"{catalog_id(catalog)}:{catalog_path(catalog)}:{ROOT}-{catalog}")
    return "\n".join(lines) + "\n"


def library_dir():
    """The library the add-on's package carries (assets/ beside this file)."""
    return os.path.join(os.path.dirname(os.path.abspath(__file__)), "assets")


def check_library(directory):
    """Raises OssError unless `directory` holds the library's .blend."""
    path = os.path.join(directory, BLEND_NAME)
    if not os.path.isfile(path):
        raise materials.OssError(f"no OSS asset library at {directory} ({BLEND_NAME} missing): "
                                 "build it with `make assets` (it is packaged into the add-on by `make addon`)")
    return path


def registered_library(directory=None):
    """The preferences' asset library entry of `directory`, or None."""
    target = os.path.realpath(directory or library_dir())
    for lib in bpy.context.preferences.filepaths.asset_libraries:
        if os.path.realpath(bpy.path.abspath(lib.path)) == target:
            return lib
    return None


def register_library(directory=None):
    """Adds `directory` (default: the packaged library) to the preferences'
    asset libraries as "OSS Material"; returns the entry (the existing one
    when already there)."""
    directory = os.path.abspath(directory or library_dir())
    check_library(directory)
    lib = registered_library(directory)
    if lib is None:
        libraries = bpy.context.preferences.filepaths.asset_libraries
        before = len(libraries)
        bpy.ops.preferences.asset_library_add(directory=directory)
        if len(libraries) != before + 1:
            raise materials.OssError(f"Blender did not add the asset library {directory}")
        lib = libraries[-1]
        lib.name = LIBRARY_NAME
    return lib


class OSS_OT_register_asset_library(bpy.types.Operator):
    """Add the OSS presets (a material asset per preset and model, with previews) to the Asset Browser"""
    bl_idname = "oss.register_asset_library"
    bl_label = "Register OSS Asset Library"

    directory: StringProperty(name="Folder", default="", subtype="DIR_PATH",
                              description="The library's folder (default: the one the add-on carries)")

    def execute(self, context):
        try:
            lib = register_library(bpy.path.abspath(self.directory) if self.directory else None)
        except materials.OssError as exc:
            self.report({"ERROR"}, f"{self.bl_label}: {exc}")
            return {"CANCELLED"}
        self.report({"INFO"}, f"asset library '{lib.name}': {lib.path} (Asset Browser > {lib.name})")
        return {"FINISHED"}


# -- binding materials that arrive from the library ---------------------------
def _key_light(scene):
    obj = getattr(scene, "oss_light", None)
    if obj is not None and obj.name in scene.objects:
        return obj
    return next((o for o in scene.objects if o.type == "LIGHT" and o.data.type == "POINT"), None)


def bind_arrived(scene):
    """Binds every local material marked UNBOUND to `scene` (its unit scale;
    exact mode: its key light); returns the names bound."""
    native = load()
    bound = []
    for mat in bpy.data.materials:
        if mat.library is not None or not mat.get(UNBOUND):
            continue
        node = materials.find_node(mat)
        del mat[UNBOUND]
        if node is None:
            continue
        materials.regroup(native, mat, node)  # on 4.x: the group with panels (the library's is 3.4's)
        model, mode = groups.group_model(node.node_tree), groups.group_mode(node.node_tree)
        light = _key_light(scene) if mode == "exact" else None
        if mode == "exact" and light is None:
            print(f"OSS Material: '{mat.name}' (exact mode) has no key light: add a point light and "
                  "use 'Use as OSS Key Light'")
            materials.bind_units(mat, node, scene)
        else:
            materials._bind(native, mat, node, model, mode, light, scene)
        materials.hide_driven(node)
        eevee_graph.refresh_eevee_graph(native, mat)  # EEVEE's closures for the meshes it was dropped on
        bound.append(mat.name)
    return bound


def _pending():
    return any(m.get(UNBOUND) and m.library is None for m in bpy.data.materials)


@persistent
def _on_depsgraph(scene, *_):
    if _pending():
        bind_arrived(bpy.context.scene or scene)


@persistent
def _on_load(*_):
    scene = bpy.context.scene
    if scene is not None and _pending():
        bind_arrived(scene)


HANDLERS = (("depsgraph_update_post", _on_depsgraph), ("load_post", _on_load))
CLASSES = (OSS_OT_register_asset_library,)


def register():
    for name, func in HANDLERS:
        handlers = getattr(bpy.app.handlers, name)
        if func not in handlers:
            handlers.append(func)


def unregister():
    for name, func in reversed(HANDLERS):
        handlers = getattr(bpy.app.handlers, name)
        if func in handlers:
            handlers.remove(func)
