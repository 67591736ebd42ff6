"""OSS Material: the Ward BRDF, the scaled Jensen dipole and the OSS model of
Lee, Kim, Chin 2014 as a material node for EEVEE and Cycles.

Registration only; the work is in material.py, nodes/, operators.py,
thickness.py, gltf.py (with gltf_file.py and thickness_texture.py), lights.py
and ui.py."""

# Read by Blender 3.4 (the legacy zip); Blender 4.2 and later read the
# extension's blender_manifest.toml (python-addon/blender_manifest.toml.in)
# instead. The version is the project's: python-addon/CMakeLists.txt checks it.
bl_info = {
    "name": "OSS Material",
    "author": "OSS Material developers",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "Properties > Material > OSS Material",
    "description": "Real-time subsurface scattering materials (Ward BRDF, scaled dipole BSSRDF, OSS)",
    "category": "Material",
}

_registered = False
SCENE_PROPERTIES = ("oss_light", "oss_model", "oss_mode", "oss_preset")


def _scene_properties():
    import bpy
    from .native import load

    presets = [(p["name"], p["name"], p["description"]) for p in load().presets()]
    from .operators import MODE_ITEMS, MODEL_ITEMS
    return {
        "oss_light": bpy.props.PointerProperty(
            name="Key Light", type=bpy.types.Object,
            description="Exact mode: the point light the OSS materials follow",
            poll=lambda self, obj: obj.type == "LIGHT" and obj.data.type == "POINT"),
        "oss_model": bpy.props.EnumProperty(name="Model", items=MODEL_ITEMS, default="oss"),
        "oss_mode": bpy.props.EnumProperty(name="Mode", items=MODE_ITEMS, default="scene"),
        "oss_preset": bpy.props.EnumProperty(name="Preset", items=presets, default="skin1"),
    }


def register():
    global _registered
    if _registered:
        raise RuntimeError("OSS Material is already registered (enabled twice?)")
    import bpy
    from .native import load
    load()  # one clear ImportError when the native module is missing
    from . import assets, eevee_graph, gltf, inputs, lights, operators, thickness, ui
    for cls in operators.CLASSES + thickness.CLASSES + gltf.CLASSES + assets.CLASSES + ui.CLASSES:
        bpy.utils.register_class(cls)
    lights.register()
    eevee_graph.register()  # EEVEE's graph follows edits of the values and new holders
    assets.register()  # binds materials dragged in from the asset library
    inputs.register()  # Material.oss_mean_free_path
    props = _scene_properties()
    assert tuple(props) == SCENE_PROPERTIES
    for name, prop in props.items():
        setattr(bpy.types.Scene, name, prop)
    _registered = True


def unregister():
    global _registered
    if not _registered:
        return
    import bpy
    from . import assets, eevee_graph, gltf, inputs, lights, operators, thickness, ui
    for name in reversed(SCENE_PROPERTIES):
        delattr(bpy.types.Scene, name)
    inputs.unregister()
    assets.unregister()
    eevee_graph.unregister()
    lights.unregister()
    for cls in reversed(operators.CLASSES + thickness.CLASSES + gltf.CLASSES + assets.CLASSES + ui.CLASSES):
        bpy.utils.unregister_class(cls)
    _registered = False
SCENE_PROPERTIES = ("oss_light", "oss_model", "oss_mode", "oss_preset")
