"""EEVEE's graph for the meshes under a material (nodes/scene.py
EEVEE_GRAPHS, issue 22 part 4): which of the scene-lit group's EEVEE
outputs the Material Output reads, and the shadow mode, chosen from the
objects that hold the material, their thickness bakes and the material's
values; the operators refresh it, and two handlers follow edits between
them (depsgraph_update_post, and render_pre in background mode)."""

import math

import bpy
from bpy.app.handlers import persistent

from . import compat, params
from .material import EEVEE_GRAPH_KEY, MESHES_KEY, find_node, socket, socket_path, wire_eevee_output
from .nodes import group as groups
from .nodes import registry


def _users(mat):
    """The objects whose slots hold `mat`."""
    return [o for o in bpy.data.objects if any(slot.material == mat for slot in o.material_slots)]


def _thickness_source(mat, node):
    """What the material's thickness input reads: ("attribute", name) for
    the thickness node's geometry attribute (material.new_material), ("value",
    t) for an unlinked input, None for anything else (a user's graph)."""
    sock = socket(node, "thickness")
    if not sock.is_linked:
        return "value", float(sock.default_value)
    source = sock.links[0].from_node
    if source.bl_idname == "ShaderNodeAttribute" and source.attribute_type == "GEOMETRY" and \
            sock.links[0].from_socket.identifier == "Fac":  # its name is "Factor" on 4.0+
        return "attribute", source.attribute_name
    return None


def _mm_per_unit(mat, node):
    """The value mm_per_unit renders with: its driver's (bind_units: 1000 x
    the scene's unit scale), which an operator may run before the depsgraph
    has evaluated it, else the socket's."""
    path = socket_path(node, "mm_per_unit") + ".default_value"
    anim = mat.node_tree.animation_data
    for fc in anim.drivers if anim is not None else ():
        if fc.data_path == path:
            var = fc.driver.variables[0] if len(fc.driver.variables) else None
            target = var.targets[0].id if var is not None else None
            if fc.driver.expression == "1000 * scale_length" and target is not None:
                return 1000.0 * target.unit_settings.scale_length
            return None  # a driver of the user's
    return float(socket(node, "mm_per_unit").default_value)


def far_side_transmittance(native, model, values, t_mm):
    """The largest channel's transmittance through `t_mm` of the far-side
    term that nodes/scene.py gates (far_side_gate), from the core: the
    model's own (nodes/<model>.py far_side_transmittance; OSS's
    exp(-sigma_tr t), the BSSRDF's R_d(t) / R_d(0))."""
    return registry.MODULES[model].far_side_transmittance(native, values, t_mm)


def _optics(native, node, model):
    """The node's values that the far-side closures read (the model's
    FAR_SIDE_INPUTS), or None where one is linked, not finite or out of the
    table's range (the graph's sanitised value would differ)."""
    names = registry.MODULES[model].FAR_SIDE_INPUTS
    specs = {spec.name: spec for spec in params.material_sockets(native, model, "scene")}
    values = {}
    for name in names:
        sock = socket(node, name)
        if sock.is_linked:
            return None
        v = tuple(sock.default_value)[:3] if specs[name].kind in ("VECTOR", "COLOR") else (float(sock.default_value),)
        if not all(math.isfinite(x) and specs[name].min <= x <= specs[name].max for x in v):
            return None
        values[name] = v if len(v) == 3 else v[0]
    return values


def _meshes(mat, node, depsgraph=None):
    """(thinnest, unbaked) over the objects that hold `mat`: the smallest
    baked thickness (scene units; None: no mesh has a bake) and whether a
    mesh has none; None when not known (no holder, a holder that is not a
    mesh, a thickness input that reads something else than a bake)."""
    from . import thickness
    users = _users(mat)
    try:
        source = _thickness_source(mat, node)
    except KeyError:  # a group without the input (made by another version)
        return None
    if not users or any(o.type != "MESH" for o in users) or source is None:
        return None
    if source[0] == "value":  # one thickness for every mesh; 0 (the default): as no bake
        found = [source[1] if source[1] != 0.0 else None] * len(users)
    else:
        found = [thickness.thinnest(o, source[1], depsgraph) for o in users]
    baked = [t for t in found if t is not None]
    return (min(baked) if baked else None), len(baked) < len(found)


def _decide(native, mat, node, meshes):
    """The graph (nodes/scene.py EEVEE_GRAPHS) for `meshes` (_meshes) and
    the node's values:
      - a mesh without a bake (the thickness reads 0) needs the Translucent
        BSDF (its far side is lit where the shadows let light in), and no
        Transparent one (through_body's colour is 0 where t = 0), where the
        model's translucent_without_bake says so (OSS with rho_ts = 0 has a
        Translucent BSDF of colour 0, and needs none);
      - a mesh with a bake needs neither where its thinnest point lets less
        than OPAQUE_TRANSMITTANCE through (far_side_gate is closed on every
        pixel: Translucent colour 0, shadow rays' transmittance below
        1e-4), else both (t <= 0 somewhere included: the gate opens as
        t -> 0, and the neighbours let light through).
    "full" (both) whenever something is not known: `meshes` None, a value
    linked or out of the table's range, mm_per_unit not the bound scene's."""
    from .nodes import scene
    model = groups.group_model(node.node_tree)
    try:
        reads = model in registry.MODULES and native.reads_thickness(model, "scene")
        values = _optics(native, node, model) if reads else None
        mm = _mm_per_unit(mat, node) if values is not None else None
    except KeyError:  # a group without one of the inputs (made by another version)
        return "full"
    if meshes is None or values is None or mm is None or not (math.isfinite(mm) and mm > 0.0):
        return "full"
    thinnest, unbaked = meshes
    if thinnest is not None and not (
            thinnest > 0.0 and far_side_transmittance(native, model, values, thinnest * mm) <
            scene.OPAQUE_TRANSMITTANCE):
        return "full"
    if unbaked and registry.MODULES[model].translucent_without_bake(values):
        return "opaque"
    return "front"


def eevee_graph(native, mat, depsgraph=None):
    """Which of EEVEE's graphs (nodes/scene.py EEVEE_GRAPHS) the meshes
    under `mat` need: from the objects that hold it (any number: a material
    is shared), their bakes (thickness.thinnest) and its values (_decide)."""
    node = find_node(mat)
    if node is None or groups.group_mode(node.node_tree) != "scene":
        return "full"
    return _decide(native, mat, node, _meshes(mat, node, depsgraph))


def _apply_graph(native, mat, node, graph):
    mat[EEVEE_GRAPH_KEY] = graph
    wire_eevee_output(mat, node)
    mode = groups.group_mode(node.node_tree)
    model = groups.group_model(node.node_tree)
    compat.set_shadows_read_shader(mat, mode == "scene" and native.reads_thickness(model, mode) and graph == "full")


def refresh_eevee_graph(native, mat, depsgraph=None):
    """Records on `mat` the EEVEE graph its meshes need (eevee_graph), feeds
    it to the EEVEE Material Output (Blender 3.x; wire_eevee_output) and
    sets the shadow mode: shadows that read the shader (hashed) only for
    the full graph, the one with the shadow rays' Transparent BSDF. Called
    where the meshes, their bakes or the values may have changed: by the
    assign, preset, mode and bake operators; between them, the handler
    below follows edits of the values and new holders. Also records what
    the choice read (MESHES_KEY), for the handler. Returns the graph."""
    node = find_node(mat)
    if node is None:
        return None
    meshes, graph = None, "full"
    if groups.group_mode(node.node_tree) == "scene":
        meshes = _meshes(mat, node, depsgraph)
        graph = _decide(native, mat, node, meshes)
        mat[MESHES_KEY] = {"known": int(meshes is not None), "users": {o.name: 1 for o in _users(mat)},
                           "thinnest": -1.0 if meshes is None or meshes[0] is None else meshes[0],
                           "unbaked": int(meshes is not None and meshes[1])}
    else:
        mat.pop(MESHES_KEY, None)
    _apply_graph(native, mat, node, graph)
    return graph


def _recorded(mat):
    """The meshes that the last refresh read (_meshes' form), or None."""
    rec = mat.get(MESHES_KEY)
    if rec is None or not rec.get("known"):
        return None
    return (None if rec["thinnest"] < 0.0 else float(rec["thinnest"])), bool(rec["unbaked"])


def follow_edits(native, depsgraph):
    """Between the operators (depsgraph_update_post): an OSS material whose
    values were edited picks its graph again from the meshes its last
    refresh read (cheap: no mesh is read); an object that holds an OSS
    material it did not hold at that refresh (a slot set by hand) makes
    that material refresh. Only a changed graph is written."""
    edited, holders = set(), set()
    for update in depsgraph.updates:
        item = update.id.original if update.id is not None else None
        if isinstance(item, bpy.types.Material) and MESHES_KEY in item:
            edited.add(item.name)
        elif isinstance(item, bpy.types.Object) and item.type == "MESH":
            for slot in item.material_slots:
                mat = slot.material
                if mat is not None and MESHES_KEY in mat and item.name not in mat[MESHES_KEY]["users"]:
                    holders.add(mat.name)
    for name in holders:
        refresh_eevee_graph(native, bpy.data.materials[name], depsgraph)
    for name in edited - holders:
        mat = bpy.data.materials.get(name)
        node = find_node(mat)
        if node is None or groups.group_mode(node.node_tree) != "scene":
            continue
        graph = _decide(native, mat, node, _recorded(mat))
        if graph != mat.get(EEVEE_GRAPH_KEY, "full"):
            _apply_graph(native, mat, node, graph)


def follow_before_render(native):
    """Before a render (render_pre), which a script may start without any
    depsgraph update since its last edits (a frame_set evaluates without
    depsgraph_update_post): every followed material whose holders are not
    those of its last refresh refreshes, and the others pick their graph
    again from what that refresh read and their values now. A material
    that no object holds keeps its graph."""
    holders = {}
    for obj in bpy.data.objects:
        for slot in obj.material_slots:
            if slot.material is not None and MESHES_KEY in slot.material:
                holders.setdefault(slot.material.name, set()).add(obj.name)
    for mat in [m for m in bpy.data.materials if MESHES_KEY in m]:
        node = find_node(mat)
        if node is None or groups.group_mode(node.node_tree) != "scene":
            continue
        now = holders.get(mat.name, set())
        if not now:
            continue  # not rendered: its graph stays, for when it is held again (a script swapping materials)
        if now != set(mat[MESHES_KEY]["users"].keys()):
            refresh_eevee_graph(native, mat)
            continue
        graph = _decide(native, mat, node, _recorded(mat))
        if graph != mat.get(EEVEE_GRAPH_KEY, "full"):
            _apply_graph(native, mat, node, graph)


def _followed():
    return any(MESHES_KEY in m for m in bpy.data.materials)


@persistent
def _on_depsgraph(scene, depsgraph=None):
    if depsgraph is not None and _followed():
        from .native import load
        follow_edits(load(), depsgraph)


@persistent
def _on_render_pre(scene, *_):
    # Background mode only: there a render runs on the main thread, after
    # the script's edits. With a window, an interactive render's callbacks
    # run on its job's thread, where data must not change; there every edit
    # updates the depsgraph first (_on_depsgraph).
    if bpy.app.background and _followed():
        from .native import load
        follow_before_render(load())


HANDLERS = ((bpy.app.handlers.depsgraph_update_post, _on_depsgraph), (bpy.app.handlers.render_pre, _on_render_pre))


def register():
    for handlers, fn in HANDLERS:
        handlers.append(fn)


def unregister():
    for handlers, fn in HANDLERS:
        if fn in handlers:
            handlers.remove(fn)
