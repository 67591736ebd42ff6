"""Operators (bpy.ops.oss.*): assign, presets, preset files, light binding,
GLSL export, validation. Problems are reported with self.report({'ERROR'}, ...), never as
tracebacks, and the scene is left as it was."""

import bpy
from bpy.props import BoolProperty, EnumProperty, IntProperty, StringProperty
from bpy_extras.io_utils import ExportHelper, ImportHelper

from . import eevee_graph, export, lights, material as materials, params
from .native import load
from .nodes import group as groups

# The menu of models, from the groups' titles (the test that the add-on knows
# exactly the core's models, oss.MODELS, is tests/python/test_addon_params.py:
# the menu is made at import, before the native module may be loaded).
MODEL_ITEMS = [(model, title, groups.DESCRIPTIONS[model]) for model, title in groups.TITLES.items()]
MODE_ITEMS = [("scene", "Scene Lights",
               "Every light of the scene, with shadows and the world, in Blender's light loop"),
              ("exact", "Exact (Key Light)", "The paper's equations to the letter for one key point light, "
                                             "without shadows (for comparisons)")]


def _native():
    return load()


# What an operator reports instead of raising: the user's problems, the core's
# validation, file-system errors and a missing native module.
REPORTED = (materials.OssError, ValueError, RuntimeError, OSError, ImportError)


def reports_errors(execute):
    """Wraps execute(): a REPORTED exception becomes an ERROR report and CANCELLED."""
    def wrapper(self, context):
        try:
            return execute(self, context)
        except REPORTED as exc:
            self.report({"ERROR"}, f"{self.bl_label}: {exc}")
            return {"CANCELLED"}
    wrapper.__doc__ = execute.__doc__
    return wrapper


def _preset_names(native):
    return [p["name"] for p in native.presets()]


def _check_preset(native, preset):
    names = _preset_names(native)
    if preset not in names:
        raise materials.OssError(f"unknown preset '{preset}'; known presets: {', '.join(names)}")


def _resolve_light(context, name):
    if name:
        obj = bpy.data.objects.get(name)
        if obj is None:
            raise materials.OssError(f"light '{name}' does not exist (deleted?)")
        materials.check_light(obj)
        return obj
    obj = getattr(context.scene, "oss_light", None)
    if obj is not None:
        if obj.name not in context.scene.objects:
            raise materials.OssError(f"the key light '{obj.name}' is not in this scene (deleted?)")
        materials.check_light(obj)
        return obj
    for o in context.scene.objects:
        if o.type == "LIGHT" and o.data.type == "POINT":
            return o
    raise materials.OssError("no point light in the scene: add one, or pick the key light in the OSS Material panel")


def _active_node(context):
    """(material, OSS group node) of the active object's active material."""
    obj = context.object
    mat = obj.active_material if obj else None
    node = materials.find_node(mat)
    if node is None:
        raise materials.OssError("the active material is not an OSS material (use Assign OSS Material first)")
    return mat, node


def _selected_meshes(context):
    """The selected objects (the active one where none is selected), all meshes."""
    objects = list(context.selected_objects) or ([context.object] if context.object else [])
    if not objects:
        raise materials.OssError("no object selected")
    others = [o.name for o in objects if o.type != "MESH"]
    if others:
        raise materials.OssError(f"not meshes: {', '.join(others)}; OSS Material is assigned to meshes only")
    return objects


def _lit_by(light):
    """What lights a new material, for the operator's report."""
    return f"key light '{light.name}'" if light else "the scene's lights"


def preset_values(native, model, material, mode):
    """The socket values that a preset's (or a preset file's) `material` sets on
    a group of `model` in `mode`: all but mm_per_unit, which the scene's unit
    scale drives."""
    values = params.socket_values(native, model, material, mode)
    values.pop("mm_per_unit", None)
    return values


class OSS_OT_assign_material(bpy.types.Operator):
    """Assign an OSS material (model, preset, mode) to the selected meshes"""
    bl_idname = "oss.assign_material"
    bl_label = "Assign OSS Material"
    bl_options = {"REGISTER", "UNDO"}

    model: EnumProperty(name="Model", items=MODEL_ITEMS, default="oss")
    mode: EnumProperty(name="Mode", items=MODE_ITEMS, default="scene")
    preset: StringProperty(name="Preset", default="skin1", description="A measured material, e.g. skin1, marble")
    light: StringProperty(name="Light", default="",
                          description="Exact mode: the key light object (default: the scene's key light)")
    replace: BoolProperty(name="Replace Active Slot", default=False,
                          description="Replace the active slot's material instead of adding a slot")

    @reports_errors
    def execute(self, context):
        native = _native()
        _check_preset(native, self.preset)
        objects = _selected_meshes(context)
        light = _resolve_light(context, self.light) if self.mode == "exact" else None
        mat = materials.new_material(native, self.model, self.preset, light, mode=self.mode, scene=context.scene)
        for obj in objects:
            materials.assign(obj, mat, self.replace)
        eevee_graph.refresh_eevee_graph(native, mat)  # EEVEE's closures for these meshes and their bakes
        self.report({"INFO"}, f"assigned '{mat.name}' to {len(objects)} object(s), lit by {_lit_by(light)}")
        return {"FINISHED"}


class OSS_OT_apply_preset(bpy.types.Operator):
    """Set the active OSS material's parameters from a measured preset"""
    bl_idname = "oss.apply_preset"
    bl_label = "Apply OSS Preset"
    bl_options = {"REGISTER", "UNDO"}

    preset: StringProperty(name="Preset", default="skin1")

    @reports_errors
    def execute(self, context):
        native = _native()
        _check_preset(native, self.preset)
        mat, node = _active_node(context)
        model, mode = groups.group_model(node.node_tree), groups.group_mode(node.node_tree)
        materials.set_values(node, preset_values(native, model, native.Material(self.preset), mode))
        mat["oss_preset"] = self.preset
        eevee_graph.refresh_eevee_graph(native, mat)  # the far side's closures follow the values
        return {"FINISHED"}


class OSS_OT_set_light(bpy.types.Operator):
    """Drive the active OSS material's light inputs from a point light"""
    bl_idname = "oss.set_light"
    bl_label = "Use as OSS Key Light"
    bl_options = {"REGISTER", "UNDO"}

    light: StringProperty(name="Light", default="")

    @reports_errors
    def execute(self, context):
        mat, node = _active_node(context)
        if groups.group_mode(node.node_tree) != "exact":
            raise materials.OssError(f"'{mat.name}' is lit by every light of the scene; a key light is for "
                                     "the exact mode (assign with Mode: Exact)")
        light = _resolve_light(context, self.light)
        materials.bind_light(mat, node, light)
        return {"FINISHED"}


class OSS_OT_set_mode(bpy.types.Operator):
    """Switch the active OSS material between the scene's lights and the exact key-light mode"""
    bl_idname = "oss.set_mode"
    bl_label = "Set OSS Mode"
    bl_options = {"REGISTER", "UNDO"}

    mode: EnumProperty(name="Mode", items=MODE_ITEMS, default="scene")
    light: StringProperty(name="Light", default="", description="Exact mode: the key light object")

    @reports_errors
    def execute(self, context):
        native = _native()
        mat, node = _active_node(context)
        light = _resolve_light(context, self.light) if self.mode == "exact" else None
        materials.switch_mode(native, mat, node, self.mode, light, context.scene)
        eevee_graph.refresh_eevee_graph(native, mat)
        return {"FINISHED"}


class OSS_OT_check_material(bpy.types.Operator):
    """Check the active OSS material's values and key light"""
    bl_idname = "oss.check_material"
    bl_label = "Check OSS Material"

    @reports_errors
    def execute(self, context):
        native = _native()
        mat, node = _active_node(context)
        model, optics = export.material_of(native, node)  # raises ValueError naming a value out of range
        native.make_model(model, optics)  # the model's own checks (the dipole's extinction floor)
        if groups.group_mode(node.node_tree) == "exact":
            light = materials.bound_light(mat, node)
            if light is None:
                raise materials.OssError("the material's light inputs are not driven by a light "
                                         "(Use as OSS Key Light)")
            materials.check_light(light, native)  # also names a NaN or negative power or colour
            self.report({"INFO"}, f"OSS material OK (key light '{light.name}')")
            return {"FINISHED"}
        problems = lights.light_problems(native, context.scene)
        if problems:
            raise materials.OssError("; ".join(p for _, p in problems) + " (renders skip these lights)")
        count = len(lights.scene_lights(context.scene))
        self.report({"INFO"}, f"OSS material OK ({count} light(s) in the scene)")
        return {"FINISHED"}


class OSS_OT_export_glsl(bpy.types.Operator, ExportHelper):
    """Export the active OSS material as GLSL for a game engine, in its mode (scene lights or the key light)"""
    bl_idname = "oss.export_glsl"
    bl_label = "Export GLSL"
    filename_ext = ".frag"

    filter_glob: StringProperty(default="*.frag;*.glsl", options={"HIDDEN"})
    target: EnumProperty(name="Target", default="gles300", items=[
        ("gles100", "OpenGL ES 2.0", "GLSL ES 1.00 (WebGL 1)"), ("gles300", "OpenGL ES 3.0", "GLSL ES 3.00 (WebGL 2)"),
        ("glsl330", "GLSL 3.30", "Desktop GLSL, Blender's GPU module"), ("vk450", "Vulkan", "Vulkan GLSL 4.50")])
    uniforms: BoolProperty(name="Parameters as Uniforms", default=False)
    precision: EnumProperty(name="Precision", default="highp",
                            items=[("highp", "highp", "fp32"), ("mediump", "mediump", "fp16, with clamps")])
    snippet: BoolProperty(name="Functions Only", default=False, description="node_oss_* functions, no main()")
    ocio: BoolProperty(name="View Transform", default=False,
                       description="Append the scene's OCIO view transform (Blender's config)")
    lights: IntProperty(name="Max Lights", default=4, min=export.MIN_LIGHTS, max=export.MAX_LIGHTS,
                        description="Scene-lit materials: the size of the shader's light arrays (OSS_MAX_LIGHTS), "
                                    "the most lights the engine sends; an exact-mode material exports its one "
                                    "key light")

    @reports_errors
    def execute(self, context):
        native = _native()
        mat, node = _active_node(context)
        view = context.scene.view_settings.view_transform if self.ocio else None
        written = export.export(native, node, self.filepath, target=self.target, uniforms=self.uniforms,
                                precision=self.precision, snippet=self.snippet, ocio_view=view,
                                name=mat.name, lights=self.lights)
        self.report({"INFO"}, f"wrote {', '.join(written)} ({export.describe(node, self.lights)})")
        return {"FINISHED"}


# --- preset files (README "Preset files") -----------------------------------
# A fitted preset file holds one model's values in one mode (the output of
# oss-fit); the core reads and checks it (oss.load_preset_file: a bad file is
# one ValueError naming the file and the key, reported like any other).


class PresetFileBrowser:
    """The file browser's settings of the preset-file operators: JSON files."""
    filename_ext = ".json"

    filter_glob: StringProperty(default="*.json", options={"HIDDEN"})


def _load_preset_file(native, filepath):
    if not filepath:
        raise materials.OssError("no preset file given (filepath)")
    path = bpy.path.abspath(filepath)
    return path, native.load_preset_file(path)


class OSS_OT_assign_preset_file(bpy.types.Operator, ImportHelper, PresetFileBrowser):
    """Assign an OSS material from a fitted preset file (its model, mode and values) to the selected meshes"""
    bl_idname = "oss.assign_preset_file"
    bl_label = "Assign OSS Preset File"
    bl_options = {"REGISTER", "UNDO"}
    light: StringProperty(name="Light", default="",
                          description="A preset file of the exact mode: the key light object (default: the "
                                      "scene's key light)")
    replace: BoolProperty(name="Replace Active Slot", default=False,
                          description="Replace the active slot's material instead of adding a slot")

    @reports_errors
    def execute(self, context):
        native = _native()
        path, preset = _load_preset_file(native, self.filepath)
        objects = _selected_meshes(context)
        light = _resolve_light(context, self.light) if preset.mode == "exact" else None
        values = preset_values(native, preset.model, preset.material, preset.mode)
        suffix = f"{preset.model}, exact" if preset.mode == "exact" else preset.model
        mat = materials.new_material(native, preset.model, preset.base_preset or "", light,
                                     name=f"OSS {preset.name or 'preset file'} ({suffix})", mode=preset.mode,
                                     scene=context.scene)
        try:
            materials.set_values(materials.find_node(mat), values)
            mat["oss_preset_file"] = path
            for obj in objects:
                materials.assign(obj, mat, self.replace)
            eevee_graph.refresh_eevee_graph(native, mat)
        except Exception:
            bpy.data.materials.remove(mat)  # nothing is left half made
            raise
        self.report({"INFO"}, f"assigned '{mat.name}' from {path} to {len(objects)} object(s), "
                              f"lit by {_lit_by(light)}")
        return {"FINISHED"}


class OSS_OT_apply_preset_file(bpy.types.Operator, ImportHelper, PresetFileBrowser):
    """Set the active OSS material's parameters from a fitted preset file of its model"""
    bl_idname = "oss.apply_preset_file"
    bl_label = "Apply OSS Preset File"
    bl_options = {"REGISTER", "UNDO"}

    @reports_errors
    def execute(self, context):
        native = _native()
        path, preset = _load_preset_file(native, self.filepath)
        mat, node = _active_node(context)
        model, mode = groups.group_model(node.node_tree), groups.group_mode(node.node_tree)
        if preset.model != model:
            raise materials.OssError(f"preset file '{path}' is for the model '{preset.model}', and '{mat.name}' "
                                     f"is '{model}': use Assign OSS Preset File for a new material")
        materials.set_values(node, preset_values(native, model, preset.material, mode))
        mat["oss_preset"] = preset.base_preset or ""
        mat["oss_preset_file"] = path
        eevee_graph.refresh_eevee_graph(native, mat)
        note = "" if preset.mode == mode else f" (the file is for the {preset.mode} mode; the material stays {mode})"
        self.report({"INFO"}, f"applied {path} to '{mat.name}'{note}")
        return {"FINISHED"}


class OSS_OT_save_preset_file(bpy.types.Operator, ExportHelper, PresetFileBrowser):
    """Save the active OSS material's model, mode and values as a preset file"""
    bl_idname = "oss.save_preset_file"
    bl_label = "Save OSS Preset File"

    @reports_errors
    def execute(self, context):
        native = _native()
        mat, node = _active_node(context)
        model, optics = export.material_of(native, node)  # raises ValueError naming a value out of range
        path = bpy.path.abspath(self.filepath)
        native.save_preset_file(path, optics, model, mode=groups.group_mode(node.node_tree), name=mat.name,
                                base_preset=mat.get("oss_preset") or None)
        self.report({"INFO"}, f"wrote {path}")
        return {"FINISHED"}


CLASSES = (OSS_OT_assign_material, OSS_OT_apply_preset, OSS_OT_set_light, OSS_OT_set_mode, OSS_OT_check_material,
           OSS_OT_export_glsl, OSS_OT_assign_preset_file, OSS_OT_apply_preset_file, OSS_OT_save_preset_file)
