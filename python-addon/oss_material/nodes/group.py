"""Creates (or reuses) the node group of a model in a mode: interface sockets
from the core's parameter table, and the model's graph. Two modes (README
"The two modes"): "scene" (the default), the model as Blender BSDFs inside
Blender's light loop (nodes/scene.py), and "exact", one key light fed by
drivers and the paper's equations to the letter in Math nodes, emitted
(nodes/models.py). The group is an ordinary ShaderNodeTree: a .blend saved
with it renders identically in a Blender without the add-on."""

import bpy

from .. import compat
from .. import params
from . import models, sanitize, scene
from .builder import Graph

# Bumped whenever the graph changes; an older group in a file is rebuilt.
GRAPH_VERSION = 6
TAG = "oss_material"
SOCKET_TYPES = {"FLOAT": "NodeSocketFloat", "VECTOR": "NodeSocketVector", "COLOR": "NodeSocketColor"}
# Each of the core's models (oss.MODELS) as the add-on shows it, in menu order.
TITLES = {"oss": "OSS", "bssrdf": "Scaled BSSRDF", "brdf": "BRDF"}
DESCRIPTIONS = {"oss": "The paper's subsurface model (eqs. 5 and 6)",
                "bssrdf": "Jensen 2001 dipole with the scaled light distance",
                "brdf": "Ward specular + Lambert with the dipole's total diffuse reflectance"}
MODES = ("scene", "exact")
GRAPHS = {"scene": scene.MODELS, "exact": models.MODELS}


def group_name(model, mode="scene"):
    return f"OSS Material {TITLES[model]}" + (" (exact)" if mode == "exact" else "")


def is_oss_group(tree):
    return tree is not None and TAG in tree.keys()


def group_model(tree):
    return tree[TAG]["model"] if is_oss_group(tree) else None


def group_mode(tree):
    """'scene' or 'exact'; groups made before the modes existed are exact."""
    return tree[TAG].get("mode", "exact") if is_oss_group(tree) else None


def _add_inputs(tree, specs):
    for spec in specs:
        item = compat.new_socket(tree, spec.name, "INPUT", SOCKET_TYPES[spec.kind])
        if spec.kind == "COLOR":
            item.default_value = (*spec.default[:3], 1.0)
        else:
            item.default_value = spec.default
            item.min_value = spec.min
            item.max_value = spec.max
        item.description = spec.doc


def _build(tree, native, model, mode):
    compat.clear_interface(tree)
    tree.nodes.clear()
    specs = params.material_sockets(native, model, mode) + params.shading_sockets() + \
        (params.light_sockets() if mode == "exact" else [])
    tangent = compat.new_socket(tree, "T", "INPUT", "NodeSocketVector")
    tangent.description = "Tangent hint for Ward anisotropy (wire a Tangent node; made orthogonal to N)"
    tangent.default_value = (1.0, 0.0, 0.0)
    _add_inputs(tree, specs)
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
    p = sanitize.inputs(g, group_in, specs, ranges={"light_power": (0.0, 1e12)},
                        defaults={"light_power": 0.0, "light_color": (0.0, 0.0, 0.0)})
    shading = {"P": geometry.outputs["Position"], "N": geometry.outputs["Normal"],
               "V": geometry.outputs["Incoming"], "T": group_in.outputs["T"],
               "thickness": p["thickness"]}
    shown = [group_in, group_out, geometry]
    if mode == "exact":
        p["L"] = g.mul(p["light_power"], p["L_per_W"])
        radiance = GRAPHS[mode][model](g, shading, p)
        emission = g.node("ShaderNodeEmission")
        g.feed(emission.inputs["Color"], radiance)
        emission.inputs["Strength"].default_value = 1.0
        tree.links.new(emission.outputs[0], group_out.inputs["Emission"])
        g.feed(group_out.inputs["Radiance"], radiance)
        shown.append(emission)
    else:
        tree.links.new(GRAPHS[mode][model](g, shading, p), group_out.inputs["BSDF"])
    for n in shown:
        n.hide = False
    group_in.location, group_out.location = (-400, 0), (g.count // 25 * 220 + 400, 0)
    tree[TAG] = {"model": model, "mode": mode, "version": GRAPH_VERSION}


def ensure_group(native, model, mode="scene"):
    """The group of `model` in `mode`, created or rebuilt if missing or outdated."""
    if model not in models.MODELS:
        raise ValueError(f"unknown model '{model}': expected one of {', '.join(models.MODELS)}")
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
