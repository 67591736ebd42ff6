"""The OSS Material panel (Properties > Material) and the preset menu."""

import bpy

from . import export, inputs, lights, material as materials
from .native import load
from .nodes import group as groups


class OSS_MT_presets(bpy.types.Menu):
    bl_idname = "OSS_MT_presets"
    bl_label = "OSS Presets"

    def draw(self, context):
        for p in load().presets():
            self.layout.operator("oss.apply_preset", text=p["name"]).preset = p["name"]
        self.layout.separator()
        self.layout.operator("oss.apply_preset_file", text="From Preset File...", icon="FILE_FOLDER")


class OSS_PT_material(bpy.types.Panel):
    bl_idname = "OSS_PT_material"
    bl_label = "OSS Material"
    bl_space_type = "PROPERTIES"
    bl_region_type = "WINDOW"
    bl_context = "material"

    def draw(self, context):
        layout = self.layout
        scene = context.scene
        col = layout.column()
        col.prop(scene, "oss_model", text="Model")
        col.prop(scene, "oss_preset", text="Preset")
        col.prop(scene, "oss_mode", text="Mode")
        if scene.oss_mode == "exact":
            col.prop(scene, "oss_light", text="Key Light")
        op = col.operator("oss.assign_material", icon="MATERIAL")
        op.model, op.preset, op.mode = scene.oss_model, scene.oss_preset, scene.oss_mode
        op.light = scene.oss_light.name if scene.oss_light else ""
        op = col.operator("oss.assign_preset_file", text="Assign from Preset File...", icon="FILE_FOLDER")
        op.light = scene.oss_light.name if scene.oss_light else ""
        col.operator("oss.bake_thickness", icon="MOD_THICKNESS")
        col.operator("oss.export_gltf", text="Export glTF with Thickness...", icon="EXPORT")
        col.operator("oss.register_asset_library", icon="ASSET_MANAGER")

        obj = context.object
        mat = obj.active_material if obj else None
        node = materials.find_node(mat)
        if node is None:
            return
        box = layout.box()
        exact = groups.group_mode(node.node_tree) == "exact"
        box.label(text=f"{groups.TITLES[groups.group_model(node.node_tree)]} model, "
                       f"{'exact (key light)' if exact else 'scene lights'}", icon="NODE_MATERIAL")
        row = box.row()
        row.menu("OSS_MT_presets", text="Preset")
        switch = box.operator("oss.set_mode", text="Use Exact Mode" if not exact else "Use Scene Lights")
        switch.mode = "scene" if exact else "exact"
        switch.light = scene.oss_light.name if scene.oss_light else ""
        if exact:
            light = materials.bound_light(mat, node)
            box.label(text=f"Key light: {light.name if light else 'none'}", icon="LIGHT_POINT")
            row.operator("oss.set_light").light = scene.oss_light.name if scene.oss_light else ""
        else:
            for _, problem in lights.light_problems(load(), scene):
                box.label(text=f"{problem}: skipped", icon="ERROR")
        if obj is not None and obj.type == "MESH" and materials.THICKNESS_ATTRIBUTE not in obj.data.attributes:
            box.label(text="No thickness bake: the far side is lit as if thin", icon="INFO")
        try:
            export.material_of(load(), node)
        except ValueError as exc:
            box.label(text=str(exc), icon="ERROR")
        box.operator("oss.export_glsl", icon="EXPORT")
        box.operator("oss.save_preset_file", icon="FILE_TICK")
        box.operator("oss.check_material", icon="CHECKMARK")
        inputs.draw(layout.box(), mat, node)


CLASSES = inputs.CLASSES + (OSS_MT_presets, OSS_PT_material)
