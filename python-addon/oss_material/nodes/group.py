"""Creates (or reuses) the node group of a model in a mode: interface sockets
from the core's parameter table, and the model's graph, built by its module
(nodes/<model>.py, found by nodes/registry.py). Two modes (README "The two
modes"): "scene" (the default), the model as Blender BSDFs inside Blender's
light loop (its `scene`, from the helpers of nodes/scene.py), and "exact", one
key light fed by drivers and the paper's equations to the letter in Math
nodes, emitted (its `exact`, from the terms of nodes/models.py). The group is
an ordinary ShaderNodeTree: a .blend saved with it renders identically in a
Blender without the add-on."""

import bpy

from .. import compat
from .. import params
from ..native import load as load_native
from . import registry, sanitize
from .builder import Graph
from .registry import MODES

# Bumped whenever the graph changes; an older group in a file is rebuilt.
GRAPH_VERSION = 10  # 7: labelled, grouped sockets found by identifier; 8: EEVEE's own output;
# 9: EEVEE's graphs by the far-side closures the meshes need (nodes/scene.py EEVEE_GRAPHS);
# 10: EEVEE 3.x's Translucent BSDF takes the crossing's hue (nodes/scene.py crossing_hue)
# The scene-lit group's outputs for EEVEE alone (nodes/scene.py, EEVEE's
# branch), where the model has them: the material feeds one to a Material
# Output whose target is EEVEE (EEVEE_OUTPUT, the full graph, unless the
# material's meshes need fewer closures: material.eevee_graph), and "BSDF"
# to one whose target is Cycles.
EEVEE_OUTPUT = "EEVEE BSDF"
EEVEE_OUTPUTS = {"full": EEVEE_OUTPUT, "opaque": "EEVEE Opaque BSDF", "front": "EEVEE Front BSDF"}
TAG = "oss_material"
SOCKET_TYPES = {"FLOAT": "NodeSocketFloat", "VECTOR": "NodeSocketVector", "COLOR": "NodeSocketColor"}
# Each of the core's models as the add-on shows it, in menu order: the
# model registry's rows (oss.MODEL_INFO, core/include/oss/model_info.h).
_MODEL_INFO = sorted(load_native().MODEL_INFO, key=lambda row: row["menu_position"])
TITLES = {row["name"]: row["title"] for row in _MODEL_INFO}
DESCRIPTIONS = {row["name"]: row["description"] for row in _MODEL_INFO}


def group_name(model, mode="scene"):
    return f"OSS Material {TITLES[model]}" + (" (exact)" if mode == "exact" else "")


def is_oss_group(tree):
    return tree is not None and TAG in tree.keys()


def group_model(tree):
    return tree[TAG]["model"] if is_oss_group(tree) else None


def group_mode(tree):
    """'scene' or 'exact'; groups made before the modes existed are exact."""
    return tree[TAG].get("mode", "exact") if is_oss_group(tree) else None


# Panels closed by default (Principled keeps its rarely used ones closed).
CLOSED_PANELS = ("Light", "Advanced")


def _add_inputs(tree, specs, groups):
    """The group's inputs, grouped (params.grouped): panels on 4.0+, a
    readable order on 3.x. Each socket is named by its label and unit, its
    tooltip is the table's doc; returns {parameter name: socket identifier}
    (stored in the group: material.socket finds inputs by it)."""
    identifiers, panels = {}, {}
    for spec in params.grouped(specs, groups):
        panel = None
        if spec.group != "Base":
            if spec.group not in panels:
                panels[spec.group] = compat.new_panel(tree, spec.group, f"OSS {spec.group.lower()} inputs",
                                                      closed=spec.group in CLOSED_PANELS)
            panel = panels[spec.group]
        item = compat.new_socket_in(tree, spec.socket_name, "INPUT", SOCKET_TYPES[spec.kind], panel)
        if spec.kind == "COLOR":
            item.default_value = (*spec.default[:3], 1.0)
        else:
            item.default_value = spec.default
            item.min_value = spec.min
            item.max_value = spec.max
        item.description = compat.socket_description(spec.doc)
        identifiers[spec.name] = item.identifier
    return identifiers


def group_sockets(tree):
    """{parameter name: socket identifier} of an OSS group ({} for groups
    made before version 7, whose sockets are named by the parameter)."""
    return dict(tree[TAG].get("sockets", {})) if is_oss_group(tree) else {}


def has_eevee_output(tree):
    """Whether an OSS group has EEVEE's own output (nodes/scene.py)."""
    return is_oss_group(tree) and EEVEE_OUTPUT in compat.group_output_names(tree)


def eevee_graphs(tree):
    """The EEVEE graphs (nodes/scene.py EEVEE_GRAPHS) an OSS group has an
    output for: ("full",) for a model with one EEVEE graph, () for none."""
    names = compat.group_output_names(tree) if is_oss_group(tree) else []
    return tuple(graph for graph, output in EEVEE_OUTPUTS.items() if output in names)


def _build(tree, native, model, mode):
    compat.clear_interface(tree)
    tree.nodes.clear()
    specs = params.material_sockets(native, model, mode) + params.shading_sockets() + \
        (params.light_sockets() if mode == "exact" else [])
    identifiers = _add_inputs(tree, [params.tangent_socket()] + specs, list(native.PARAM_GROUPS))
    output = "Emission" if mode == "exact" else "BSDF"
    compat.new_socket(tree, output, "OUTPUT", "NodeSocketShader")
    if mode == "exact":
        compat.new_socket(tree, "Radiance", "OUTPUT", "NodeSocketColor")

    g = Graph(tree, native)
    group_in = g.node("NodeGroupInput")
    group_out = g.node("NodeGroupOutput")
    geometry = g.node("ShaderNodeNewGeometry")
    # A driven key light of a terawatt is already far past any scene's; the
    # other light inputs keep their sockets' ranges (positions within 1e6). A
    # NaN power or colour is no light (0), as the core skips such a light.
    by_id = {o.identifier: o for o in group_in.outputs}
    sockets = {name: by_id[ident] for name, ident in identifiers.items()}
    p = sanitize.inputs(g, sockets, specs, ranges={"light_power": (0.0, 1e12)},
                        defaults={"light_power": 0.0, "light_color": (0.0, 0.0, 0.0)})
    shading = {"P": geometry.outputs["Position"], "N": geometry.outputs["Normal"],
               "V": geometry.outputs["Incoming"], "T": sockets["T"],
               "thickness": p["thickness"]}
    shown = [group_in, group_out, geometry]
    if mode == "exact":
        p["L"] = g.mul(p["light_power"], p["L_per_W"])
        radiance = registry.builder(model, mode)(g, shading, p)
        emission = g.node("ShaderNodeEmission")
        g.feed(emission.inputs["Color"], radiance)
        emission.inputs["Strength"].default_value = 1.0
        tree.links.new(emission.outputs[0], group_out.inputs["Emission"])
        g.feed(group_out.inputs["Radiance"], radiance)
        shown.append(emission)
    else:
        shaders = registry.builder(model, mode)(g, shading, p)
        if isinstance(shaders, tuple):
            shaders, eevee = shaders
            for graph, shader in eevee.items():
                compat.new_socket(tree, EEVEE_OUTPUTS[graph], "OUTPUT", "NodeSocketShader")
                tree.links.new(shader, group_out.inputs[EEVEE_OUTPUTS[graph]])
        tree.links.new(shaders, group_out.inputs["BSDF"])
    for n in shown:
        n.hide = False
    group_in.location, group_out.location = (-400, 0), (g.count // 25 * 220 + 400, 0)
    tree[TAG] = {"model": model, "mode": mode, "version": GRAPH_VERSION, "sockets": identifiers}


def ensure_group(native, model, mode="scene"):
    """The group of `model` in `mode`, created or rebuilt if missing or outdated."""
    if model not in registry.MODULES:
        raise ValueError(f"unknown model '{model}': expected one of {', '.join(registry.MODULES)}")
    if mode not in MODES:
        raise ValueError(f"unknown mode '{mode}': expected one of {', '.join(MODES)}")
    name = group_name(model, mode)
    tree = bpy.data.node_groups.get(name)
    if tree is not None and is_oss_group(tree) and tree[TAG].get("version") == GRAPH_VERSION \
            and tree[TAG].get("model") == model and group_mode(tree) == mode:
        return tree
    if tree is None:
        tree = bpy.data.node_groups.new(name, "ShaderNodeTree")
    _build(tree, native, model, mode)
    return tree
