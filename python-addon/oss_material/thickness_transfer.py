"""The thickness bake's transfer (thickness.py, "Where the values go"): when
a mesh's modifiers change its topology, the bake's values reach the
evaluated vertices through a Geometry Nodes modifier put last in the stack,
which reads a baked copy of the evaluated vertices (an object outside the
scene) and stores each value on the evaluated vertex of the same index; and
the mesh's own attribute holds the nearest evaluated vertex's value, the
preview where the counts differ."""

import bpy
import numpy as np

from . import compat

# The transfer: its node group carries this ID property (the attribute's
# name), by which a later bake finds its modifier; the group's Object Info
# node of this name holds the baked copy.
TRANSFER_TAG = "oss_thickness_transfer"
BAKED_NODE = "OSS baked thickness"
TRANSFER_GROUP = "OSS Thickness Transfer"


def _nearest_values(mesh, co, values):
    """At each vertex of `mesh` (object space), the value of the nearest of
    the points `co` (object space, (n, 3)): a KD-tree (mathutils.kdtree)."""
    from mathutils import kdtree
    tree = kdtree.KDTree(len(co))
    for i, p in enumerate(co.tolist()):
        tree.insert(p, i)
    tree.balance()
    cage = np.empty(3 * len(mesh.vertices), dtype=np.float64)
    mesh.vertices.foreach_get("co", cage)
    return values[[tree.find(p)[1] for p in cage.reshape(-1, 3).tolist()]]


# ---------------------------------------------------------------- the transfer

def _transfer_modifier(obj, attribute):
    """`obj`'s transfer modifier of `attribute`, or None."""
    for m in obj.modifiers:
        if m.type == "NODES" and m.node_group is not None and m.node_group.get(TRANSFER_TAG) == attribute:
            return m
    return None


def _baked_object(tree):
    node = tree.nodes.get(BAKED_NODE) if tree is not None else None
    return node.inputs["Object"].default_value if node is not None else None


def _points_mesh(name, co, attribute, thickness):
    """A mesh of loose vertices at `co` with the FLOAT point attribute `attribute`."""
    mesh = bpy.data.meshes.new(name)
    mesh.vertices.add(len(co))
    mesh.vertices.foreach_set("co", np.ascontiguousarray(co, dtype=np.float32).ravel())
    attr = mesh.attributes.new(attribute, "FLOAT", "POINT")
    attr.data.foreach_set("value", np.asarray(thickness, dtype=np.float32))
    mesh.update()
    return mesh


def _store_baked(obj, baked, attribute, co, thickness):
    """The baked copy, `baked` reused when nothing else uses it: an object
    outside the scene (the depsgraph evaluates it because the transfer's
    Object Info reads it; renders do not draw it)."""
    mesh = _points_mesh(f"{attribute} of {obj.name}", co, attribute, thickness)
    if baked is None or baked.users > 1 or baked.type != "MESH":
        baked = bpy.data.objects.new(f"{attribute} of {obj.name}", mesh)
    else:
        old, baked.data = baked.data, mesh
        if old.users == 0:
            bpy.data.meshes.remove(old)
    return baked


def _link(tree, output, node, name):
    tree.links.new(output, compat.enabled_socket(node.inputs, name))


def _out(node, name):
    return compat.enabled_socket(node.outputs, name)


def _node(tree, idname, x, y, **settings):
    node = tree.nodes.new(idname)
    for key, value in settings.items():
        setattr(node, key, value)
    node.location = (x, y)
    return node


def _build_transfer(tree, baked, attribute):
    """The transfer's nodes: when the geometry has as many points as the
    baked copy, each point gets the copy's FLOAT `attribute` at its index,
    stored as the FLOAT_COLOR point attribute `attribute` (a float converts
    to (t, t, t, 1)); otherwise the geometry passes unchanged (the Switch on
    geometry evaluates only the branch it takes)."""
    tree.nodes.clear()
    compat.clear_interface(tree)
    compat.new_socket(tree, "Geometry", "INPUT", "NodeSocketGeometry")
    compat.new_socket(tree, "Geometry", "OUTPUT", "NodeSocketGeometry")
    compat.mark_modifier_group(tree)
    tree[TRANSFER_TAG] = attribute
    geometry = _out(_node(tree, "NodeGroupInput", -900, 0), "Geometry")
    info = _node(tree, "GeometryNodeObjectInfo", -900, -300, name=BAKED_NODE, label=BAKED_NODE,
                 transform_space="ORIGINAL")
    info.inputs["Object"].default_value = baked
    baked_geometry = _out(info, "Geometry")
    sizes = [_node(tree, "GeometryNodeAttributeDomainSize", -650, y, component="MESH") for y in (200, 0)]
    _link(tree, geometry, sizes[0], "Geometry")
    _link(tree, baked_geometry, sizes[1], "Geometry")
    same = _node(tree, "FunctionNodeCompare", -450, 100, data_type="INT", operation="EQUAL")
    _link(tree, _out(sizes[0], "Point Count"), same, "A")
    _link(tree, _out(sizes[1], "Point Count"), same, "B")
    value = _node(tree, "GeometryNodeInputNamedAttribute", -650, -450, data_type="FLOAT")
    compat.enabled_socket(value.inputs, "Name").default_value = attribute
    sample = _node(tree, "GeometryNodeSampleIndex", -450, -300, data_type="FLOAT", domain="POINT")
    _link(tree, baked_geometry, sample, "Geometry")
    _link(tree, _out(value, "Attribute"), sample, "Value")
    _link(tree, _out(_node(tree, "GeometryNodeInputIndex", -650, -600), "Index"), sample, "Index")
    store = _node(tree, "GeometryNodeStoreNamedAttribute", -250, -100, data_type="FLOAT_COLOR", domain="POINT")
    _link(tree, geometry, store, "Geometry")
    compat.enabled_socket(store.inputs, "Name").default_value = attribute
    _link(tree, _out(sample, "Value"), store, "Value")
    switch = _node(tree, "GeometryNodeSwitch", -50, 0, input_type="GEOMETRY")
    _link(tree, _out(same, "Result"), switch, "Switch")
    _link(tree, geometry, switch, "False")
    _link(tree, _out(store, "Geometry"), switch, "True")
    _link(tree, _out(switch, "Output"), _node(tree, "NodeGroupOutput", 150, 0), "Geometry")


def _install_transfer(obj, attribute, co, thickness):
    """Writes the baked copy and the transfer modifier (last in the stack);
    returns the modifier's name."""
    mod = _transfer_modifier(obj, attribute)
    tree = mod.node_group if mod is not None else None
    if tree is None or tree.users > 1:  # a group shared with another object's transfer stays theirs, and its copy
        tree = bpy.data.node_groups.new(TRANSFER_GROUP, "GeometryNodeTree")
    baked = _store_baked(obj, _baked_object(tree), attribute, co, thickness)
    _build_transfer(tree, baked, attribute)
    if mod is not None and mod != obj.modifiers[-1]:
        obj.modifiers.remove(mod)  # modifiers.new appends: the transfer goes last
        mod = None
    if mod is None:
        mod = obj.modifiers.new(attribute, "NODES")
    mod.node_group = tree
    return mod.name


def _remove_transfer(obj, attribute):
    """Removes `obj`'s transfer of `attribute`, and its group and baked copy
    once nothing else uses them."""
    mod = _transfer_modifier(obj, attribute)
    if mod is None:
        return
    tree = mod.node_group
    obj.modifiers.remove(mod)
    if tree.users == 0:
        baked = _baked_object(tree)
        bpy.data.node_groups.remove(tree)
        if baked is not None and baked.users == 0:
            mesh = baked.data
            bpy.data.objects.remove(baked)
            if mesh is not None and mesh.users == 0:
                bpy.data.meshes.remove(mesh)
