"""OSS materials: a material whose surface is one OSS group node, fed by a
Tangent node, the thickness bake's attribute, a driver on the scene's unit
scale and, in the exact mode, drivers on the key light (plain transform and
property drivers, and one simple expression, which Blender evaluates without
Python: they run in any Blender)."""

import bpy

from . import compat, params
from .nodes import group as groups

NODE_NAME = "OSS Material"
TANGENT_NAME = "OSS Tangent"
THICKNESS_NAME = "OSS Thickness"
# The colour attribute the thickness bake writes (thickness.py) and the
# material reads; without it the Attribute node gives 0 (no attenuation).
THICKNESS_ATTRIBUTE = "OSS Thickness"
# The Material Output of EEVEE's own graph (nodes/scene.py, EEVEE's branch).
EEVEE_OUTPUT_NAME = "OSS EEVEE Output"
# The material's record of its EEVEE graph (nodes/scene.py EEVEE_GRAPHS),
# chosen for the meshes it is on (eevee_graph.py); absent: "full".
EEVEE_GRAPH_KEY = "oss_eevee_graph"
# ... and of what that choice read (eevee_graph.follow_edits): the objects that held the
# material, whether their meshes were known (all meshes, a thickness input fed
# by the bake's attribute), the thinnest baked thickness (scene units; -1: no
# bake) and whether a mesh had no bake.
MESHES_KEY = "oss_eevee_meshes"


class OssError(Exception):
    """A problem to report to the user (operators turn it into a report)."""


def check_light(light, native=None):
    """Raises OssError unless `light` is a usable key light: a point light
    whose power and colour the core accepts (a negative, NaN or infinite
    value is named in the core's words, oss.Light.problem). `native`: the
    `oss` module (loaded when not given)."""
    if light is None:
        raise OssError("no key light: pick a point light in the OSS Material panel (or add one)")
    if light.name not in bpy.data.objects or light.type != "LIGHT":
        raise OssError(f"'{light.name}' is not a light object")
    if light.data.type != "POINT":
        raise OssError(f"light '{light.name}' is a {light.data.type} light; the OSS models need a POINT light")
    from . import lights
    from .native import load
    problem = lights.core_light(native or load(), light).problem(light.name)
    if problem:
        raise OssError(problem)


def find_node(material):
    """The OSS group node of a material, or None."""
    if material is None or not compat.has_nodes(material):
        return None
    node = material.node_tree.nodes.get(NODE_NAME)
    if node is not None and node.type == "GROUP" and groups.is_oss_group(node.node_tree):
        return node
    for n in material.node_tree.nodes:
        if n.type == "GROUP" and groups.is_oss_group(n.node_tree):
            return n
    return None


def socket(node, name):
    """The input socket of an OSS group node for a parameter `name` (the
    table's identifier: "sigma_a", "thickness", "T"), found by the socket's
    identifier that the group stores (nodes/group.py): a socket's name is its
    label ("Absorption \u03c3a (mm\u207b\u00b9)"), which a user or a later
    version may change. Groups made before labels (version < 7) name their
    sockets by the parameter. Raises KeyError naming the parameter."""
    identifier = groups.group_sockets(node.node_tree).get(name)
    sock = compat.input_socket(node, identifier) if identifier else node.inputs.get(name)
    if sock is None:
        known = ", ".join(groups.group_sockets(node.node_tree)) or ", ".join(s.name for s in node.inputs)
        raise KeyError(f"the OSS node '{node.name}' has no input '{name}' (its inputs: {known})")
    return sock


def socket_path(node, name):
    """The data path (from the material's node tree) of the input `name`,
    unchanged when its label is renamed (compat.input_data_path)."""
    return compat.input_data_path(node, socket(node, name))


def hide_driven(node):
    """Hides the inputs the add-on drives (params.DRIVEN) on the node."""
    for name in params.DRIVEN:
        if name in groups.group_sockets(node.node_tree):
            socket(node, name).hide = True


def set_values(node, values):
    for name, v in values.items():
        sock = socket(node, name)
        if sock.type == "RGBA":
            sock.default_value = (*tuple(v)[:3], 1.0)
        else:
            sock.default_value = v


def read_values(native, node):
    model, mode = groups.group_model(node.node_tree), groups.group_mode(node.node_tree)
    out = {}
    for spec in params.material_sockets(native, model, mode):
        v = socket(node, spec.name).default_value
        out[spec.name] = tuple(v)[:3] if spec.kind in ("VECTOR", "COLOR") else float(v)
    return out


def bind_light(material, node, light):
    """Drivers from the light object onto the node's light inputs."""
    check_light(light)
    unbind_light(material, node)

    def driver(socket_name, index, setup):
        path = socket_path(node, socket_name) + ".default_value"
        fcurve = material.node_tree.driver_add(path, index) if index is not None else \
            material.node_tree.driver_add(path)
        fcurve.driver.type = "AVERAGE"
        var = fcurve.driver.variables.new()
        setup(var)
        return fcurve

    for i, axis in enumerate("XYZ"):
        def loc(var, axis=axis):
            var.type = "TRANSFORMS"
            var.targets[0].id = light
            var.targets[0].transform_type = f"LOC_{axis}"
            var.targets[0].transform_space = "WORLD_SPACE"
        driver("light_position", i, loc)

    for i in range(3):
        def col(var, i=i):
            var.type = "SINGLE_PROP"
            var.targets[0].id_type = "LIGHT"
            var.targets[0].id = light.data
            var.targets[0].data_path = f"color[{i}]"
        driver("light_color", i, col)

    def power(var):
        var.type = "SINGLE_PROP"
        var.targets[0].id_type = "LIGHT"
        var.targets[0].id = light.data
        var.targets[0].data_path = "energy"
    driver("light_power", None, power)
    material["oss_light"] = light.name


def bind_units(material, node, scene):
    """mm_per_unit = 1000 x the scene's unit scale (metres per Blender unit),
    through a driver: a simple expression, evaluated without Python."""
    if "mm_per_unit" not in groups.group_sockets(node.node_tree) and "mm_per_unit" not in node.inputs:
        return
    path = socket_path(node, "mm_per_unit") + ".default_value"
    material.node_tree.driver_remove(path)
    fcurve = material.node_tree.driver_add(path)
    fcurve.driver.type = "SCRIPTED"
    var = fcurve.driver.variables.new()
    var.name = "scale_length"
    var.type = "SINGLE_PROP"
    var.targets[0].id_type = "SCENE"
    var.targets[0].id = scene
    var.targets[0].data_path = "unit_settings.scale_length"
    fcurve.driver.expression = "1000 * scale_length"


def unbind_light(material, node):
    tree = material.node_tree
    if tree.animation_data is None:
        return
    names = [name for name, *_ in params.LIGHT_SOCKETS if _has_input(node, name)]
    paths = {socket_path(node, name) + ".default_value" for name in names}
    for fc in list(tree.animation_data.drivers):
        if fc.data_path in paths:
            tree.animation_data.drivers.remove(fc)


def unbind_units(material, node):
    tree = material.node_tree
    if tree.animation_data is None or not _has_input(node, "mm_per_unit"):
        return
    path = socket_path(node, "mm_per_unit") + ".default_value"
    for fc in list(tree.animation_data.drivers):
        if fc.data_path == path:
            tree.animation_data.drivers.remove(fc)


def _has_input(node, name):
    try:
        socket(node, name)
        return True
    except KeyError:
        return False


def bound_light(material, node):
    """The light object the drivers read, or None."""
    tree = material.node_tree
    if tree.animation_data is None:
        return None
    if not _has_input(node, "light_position"):
        return None
    path = socket_path(node, "light_position") + ".default_value"
    for fc in tree.animation_data.drivers:
        if fc.data_path == path:
            for var in fc.driver.variables:
                if var.targets[0].id is not None:
                    return var.targets[0].id
    return None


def new_material(native, model, preset, light, name=None, mode="scene", scene=None):
    """A new material with the model's group in `mode`, the preset's values,
    the scene's unit scale and (exact mode) the key light."""
    oss_material = native.Material(preset) if preset else native.Material()
    if mode == "exact":
        check_light(light)
    tree = groups.ensure_group(native, model, mode)
    suffix = f"{model}, exact" if mode == "exact" else model
    mat = bpy.data.materials.new(name or f"OSS {preset or 'default'} ({suffix})")
    compat.enable_nodes(mat)
    nodes = mat.node_tree.nodes
    nodes.clear()
    out = nodes.new("ShaderNodeOutputMaterial")
    out.location = (500, 0)  # right of the group node (260 wide) and of EEVEE's thickness value
    node = nodes.new("ShaderNodeGroup")
    node.node_tree = tree
    node.name = node.label = NODE_NAME
    node.location = (0, 0)
    node.width = 260
    tangent = nodes.new("ShaderNodeTangent")
    tangent.name = TANGENT_NAME
    tangent.direction_type = "RADIAL"
    tangent.axis = "Z"
    tangent.location = (-260, -200)
    thickness = nodes.new("ShaderNodeAttribute")
    thickness.name = THICKNESS_NAME
    thickness.attribute_type = "GEOMETRY"
    thickness.attribute_name = THICKNESS_ATTRIBUTE
    thickness.location = (-260, -400)
    links = mat.node_tree.links
    links.new(tangent.outputs["Tangent"], socket(node, "T"))
    # The bake stores (t, t, t, 1): the Fac output, the mean of r, g, b, is t.
    links.new(thickness.outputs["Fac"], socket(node, "thickness"))
    hide_driven(node)
    links.new(node.outputs[0], out.inputs["Surface"])
    compat.eevee_one_interface(mat.node_tree, out)
    wire_eevee_output(mat, node)
    set_values(node, params.socket_values(native, model, oss_material, mode))
    _bind(native, mat, node, model, mode, light, scene)
    mat["oss_preset"] = preset or ""
    # Held by no object yet: the full graph, until a holder (an operator, or
    # a slot set by hand: eevee_graph.follow_edits) makes it pick again.
    from .eevee_graph import refresh_eevee_graph
    refresh_eevee_graph(native, mat)
    return mat


def wire_eevee_output(mat, node):
    """Where the group has EEVEE's own output (nodes/group.py EEVEE_OUTPUT),
    a Material Output of target EEVEE takes it, and the outputs that the
    group's first output feeds take Cycles' target; otherwise that EEVEE
    output is removed and those outputs serve every engine again."""
    nodes, links = mat.node_tree.nodes, mat.node_tree.links
    own = [link.to_node for link in node.outputs[0].links if link.to_node.bl_idname == "ShaderNodeOutputMaterial"]
    eevee = nodes.get(EEVEE_OUTPUT_NAME)
    if not groups.has_eevee_output(node.node_tree):
        if eevee is not None:
            nodes.remove(eevee)
            for out in own:
                out.target = "ALL"
        return
    if eevee is None and not own:
        return  # the group feeds the user's own shader graph: one graph for every engine
    for out in own:
        out.target = "CYCLES"
    if eevee is None:
        eevee = nodes.new("ShaderNodeOutputMaterial")
        eevee.name = eevee.label = EEVEE_OUTPUT_NAME
        eevee.target = "EEVEE"
        eevee.location = (500, -160)
        compat.eevee_one_interface(mat.node_tree, eevee)
    graph = mat.get(EEVEE_GRAPH_KEY, "full")
    output = groups.EEVEE_OUTPUTS[graph if graph in groups.eevee_graphs(node.node_tree) else "full"]
    links.new(node.outputs[output], eevee.inputs["Surface"])


def _bind(native, mat, node, model, mode, light, scene):
    """The mode's material settings and drivers."""
    # EEVEE: shadow maps that read the material, so that the body's thickness
    # transmittance (nodes/scene.py, through_body) reaches them.
    compat.set_shadows_read_shader(mat, mode == "scene" and native.reads_thickness(model, mode) and
                                   mat.get(EEVEE_GRAPH_KEY, "full") == "full")
    bind_units(mat, node, scene or bpy.context.scene)
    if mode == "exact":
        bind_light(mat, node, light)


def switch_mode(native, mat, node, mode, light=None, scene=None):
    """Turns an OSS material to the other mode in place: the group node gets
    the mode's group, the values both modes share are kept (the others come
    from the material's preset), the links to the Tangent and thickness nodes
    and from the shader output are restored, and the drivers are rebound. The
    rest of the user's node tree is left as it is."""
    model = groups.group_model(node.node_tree)
    if groups.group_mode(node.node_tree) == mode:
        return
    if mode == "exact":
        check_light(light)
    preset = mat.get("oss_preset") or ""
    values = params.socket_values(native, model, native.Material(preset) if preset else native.Material(), mode)
    values.update({k: v for k, v in read_values(native, node).items() if k in values})
    unbind_light(mat, node)
    unbind_units(mat, node)  # its path may name another input of the other group (3.x: by index)
    _repoint(native, mat, node, model, mode, values)
    _bind(native, mat, node, model, mode, light, scene)


def _repoint(native, mat, node, model, mode, values):
    """Gives the node this Blender's group of `model` in `mode`
    (groups.ensure_group), with the links to the Tangent and thickness nodes
    and from its output restored, and `values` set."""
    targets = [link.to_socket for link in node.outputs[0].links]
    node.node_tree = groups.ensure_group(native, model, mode)
    links = mat.node_tree.links
    for source, name in ((TANGENT_NAME, "T"), (THICKNESS_NAME, "thickness")):
        feeder = mat.node_tree.nodes.get(source)
        if feeder is not None:
            links.new(feeder.outputs[0 if source == TANGENT_NAME else "Fac"], socket(node, name))
    for target in targets:
        links.new(node.outputs[0], target)
    wire_eevee_output(mat, node)
    hide_driven(node)
    set_values(node, values)


def regroup(native, mat, node):
    """A material that arrived with a group made elsewhere (the asset
    library, made by Blender 3.4, or an older version of the add-on) gets
    this file's group of its model and mode, built by this Blender (panels on
    4.0+), its values kept. Returns True when it changed the group. Call
    before binding (the drivers' paths name the group's sockets)."""
    tree = node.node_tree
    model, mode = groups.group_model(tree), groups.group_mode(tree)
    current = tree[groups.TAG].get("version") == groups.GRAPH_VERSION and \
        bool(compat.group_panels(tree)) == compat.HAS_PANELS
    if current:
        return False
    values = read_values(native, node)
    unbind_light(mat, node)
    unbind_units(mat, node)
    if tree.name == groups.group_name(model, mode):
        # Not rebuilt in place: the other materials that use it would lose
        # their values before they are regrouped themselves.
        tree.name = f"{tree.name} (made elsewhere)"
    _repoint(native, mat, node, model, mode, values)
    return True


def assign(obj, mat, replace):
    """Puts the material on a mesh: in the active slot when it is empty or when
    `replace`, else in a new slot that every face then uses (the existing
    slots and their materials are kept)."""
    if obj.type != "MESH":
        raise OssError(f"'{obj.name}' is a {obj.type.lower()} object; OSS Material is assigned to meshes only")
    slots = obj.material_slots
    if len(slots) == 0:
        obj.data.materials.append(mat)
        return
    active = obj.active_material_index
    if replace or slots[active].material is None:
        slots[active].material = mat
        return
    obj.data.materials.append(mat)
    index = len(obj.material_slots) - 1
    for poly in obj.data.polygons:
        poly.material_index = index
    obj.active_material_index = index
