"""What differs between Blender 3.x (the Debian 3.4.1 we run) and 4.x, in one
place: the node-group interface API (NodeTree.inputs/outputs in 3.x,
NodeTree.interface.new_socket in 4.0+, documented in the 4.x API), and the
anisotropic glossy lobe (its own node in 3.x, merged into Glossy in 4.0)."""

import bpy

HAS_INTERFACE = bpy.app.version >= (4, 0, 0)


def clear_interface(tree):
    if HAS_INTERFACE:
        tree.interface.clear()
    else:
        tree.inputs.clear()
        tree.outputs.clear()


def new_socket(tree, name, in_out, socket_type):
    """Adds a group socket ('INPUT' or 'OUTPUT') and returns its interface item."""
    if HAS_INTERFACE:
        return tree.interface.new_socket(name=name, in_out=in_out, socket_type=socket_type)
    sockets = tree.inputs if in_out == "INPUT" else tree.outputs
    return sockets.new(socket_type, name)


def input_names(tree):
    if HAS_INTERFACE:
        return [i.name for i in tree.interface.items_tree if i.item_type == "SOCKET" and i.in_out == "INPUT"]
    return [s.name for s in tree.inputs]


# An anisotropic glossy BSDF: 3.x's Anisotropic BSDF, or 4.0's Glossy BSDF,
# which took over its Anisotropy and Tangent inputs.
ANISOTROPIC_BSDF = "ShaderNodeBsdfAnisotropic" if hasattr(bpy.types, "ShaderNodeBsdfAnisotropic") \
    else "ShaderNodeBsdfGlossy"
