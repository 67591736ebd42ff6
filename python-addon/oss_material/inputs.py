"""The panel's fields of an OSS material's inputs (issue 12, README "The
Blender add-on"): grouped like the node's panels (oss.PARAM_GROUPS), named by
the core's labels and units, each with a help button whose tooltip is the
table's doc (a field's own tooltip is Blender's "Input value used for
unconnected socket"); and the mean free path, the distance an artist sets (as
Principled's Subsurface Radius), in the scene's units beside sigma_a and
sigma_s', converted both ways by the core (params.mean_free_path_units)."""

import bpy
from bpy.props import FloatVectorProperty, StringProperty

from . import material as materials
from . import params
from .native import load
from .nodes import group as groups


def node_specs(native, node):
    """The SocketSpecs of an OSS group node's inputs, in the panels' order."""
    model, mode = groups.group_model(node.node_tree), groups.group_mode(node.node_tree)
    specs = [params.tangent_socket()] + params.material_sockets(native, model, mode) + params.shading_sockets() + \
        (params.light_sockets() if mode == "exact" else [])
    return params.grouped(specs, list(native.PARAM_GROUPS))


def _spec(native, name):
    """The SocketSpec of the input `name` of any model (oss.MODELS) in any mode, or None."""
    material = [spec for model in native.MODELS for mode in groups.MODES
                for spec in params.material_sockets(native, model, mode)]
    for spec in material + params.light_sockets() + params.shading_sockets() + [params.tangent_socket()]:
        if spec.name == name:
            return spec
    return None


class OSS_OT_input_help(bpy.types.Operator):
    """What an OSS input means"""
    bl_idname = "oss.input_help"
    bl_label = "OSS Input"
    bl_options = {"INTERNAL"}

    name: StringProperty(name="Input", default="", description="The input's name in the parameter table")

    @classmethod
    def description(cls, context, properties):
        spec = _spec(load(), properties.name)
        return f"{spec.socket_name}: {spec.doc}" if spec else f"unknown OSS input '{properties.name}'"

    def execute(self, context):
        spec = _spec(load(), self.name)
        if spec is None:
            self.report({"ERROR"}, f"unknown OSS input '{self.name}'")
            return {"CANCELLED"}
        self.report({"INFO"}, f"{spec.socket_name} ({spec.name}): {spec.doc}")
        return {"FINISHED"}


# -- the mean free path ------------------------------------------------------
def _mm_per_unit(node):
    """The node's millimetres per scene unit: its driven input, or (the BRDF
    model has none) 1000 x the scene's unit scale."""
    try:
        return float(materials.socket(node, "mm_per_unit").default_value)
    except KeyError:
        return 1000.0 * bpy.context.scene.unit_settings.scale_length


def mean_free_path(mat):
    """The material's mean free path per channel in scene units (inf where
    sigma_a = 0); raises KeyError/ValueError for a material that has none."""
    node = materials.find_node(mat)
    if node is None:
        raise KeyError(f"'{mat.name}' is not an OSS material")
    sa = tuple(materials.socket(node, "sigma_a").default_value)[:3]
    ss = tuple(materials.socket(node, "sigma_s").default_value)[:3]
    return params.mean_free_path_units(load(), sa, ss, _mm_per_unit(node))


def set_mean_free_path(mat, value):
    """Sets sigma_a and sigma_s' from a mean free path in scene units, keeping
    the reduced albedo (ValueError naming a bad value)."""
    node = materials.find_node(mat)
    if node is None:
        raise KeyError(f"'{mat.name}' is not an OSS material")
    a, s = materials.socket(node, "sigma_a"), materials.socket(node, "sigma_s")
    sa, ss = params.coefficients_of_mean_free_path(load(), tuple(value), tuple(a.default_value)[:3],
                                                   tuple(s.default_value)[:3], _mm_per_unit(node))
    a.default_value, s.default_value = sa, ss


def _get(mat):
    try:
        return tuple(min(v, 1e30) for v in mean_free_path(mat))  # inf (no absorption) shown as 1e30
    except (KeyError, ValueError):
        return (0.0, 0.0, 0.0)


def _set(mat, value):
    try:
        set_mean_free_path(mat, value)
    except (KeyError, ValueError) as exc:
        print(f"OSS Material: mean free path of '{mat.name}' not set: {exc}")


def _mfp_property():
    return FloatVectorProperty(
        name="Mean free path \u2113", size=3, unit="LENGTH", subtype="NONE", min=0.0, precision=4,
        get=_get, set=_set,
        description="The diffuse mean free path 1/\u03c3tr per channel (R, G, B) in the scene's units, as "
                    "Principled's Subsurface Radius: setting it scales \u03c3a and \u03c3s\u2032 and keeps "
                    "their albedo (the core's mean_free_path_coefficients)")


# -- drawing -----------------------------------------------------------------
def draw(layout, mat, node):
    """The node's inputs, grouped, with help buttons and the mean free path."""
    native = load()
    col = layout.column()
    current = None
    for spec in node_specs(native, node):
        if spec.name == "T":
            continue  # wired to the Tangent node
        if spec.group != current:
            current = spec.group
            if current != "Base":
                col.separator()
                col.label(text=current)
        try:
            sock = materials.socket(node, spec.name)
        except KeyError:
            continue
        row = col.row(align=True)
        if sock.is_linked:
            row.label(text=f"{spec.socket_name}: linked")
        else:
            row.enabled = spec.name not in params.DRIVEN  # driven: shown, set by the add-on
            row.prop(sock, "default_value", text=spec.socket_name)
        row.operator(OSS_OT_input_help.bl_idname, text="", icon="QUESTION").name = spec.name
        if spec.name == "sigma_s":
            mfp = col.row(align=True)
            mfp.prop(mat, "oss_mean_free_path")
            mfp.operator(OSS_OT_input_help.bl_idname, text="", icon="QUESTION").name = "sigma_s"


CLASSES = (OSS_OT_input_help,)


def register():
    bpy.types.Material.oss_mean_free_path = _mfp_property()


def unregister():
    del bpy.types.Material.oss_mean_free_path

