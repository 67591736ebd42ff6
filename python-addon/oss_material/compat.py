"""What differs between the Blenders we support (3.4, 4.x, 5.x), in one place;
no other module names a version-specific identifier
(tests/python/test_compat_only.py greps for them):
- the node-group interface (NodeTree.inputs/outputs in 3.x,
  NodeTree.interface in 4.0+);
- the anisotropic glossy lobe (its own node in 3.x, Glossy's in 4.0+);
- the scene-lit graphs' EEVEE branch (3.x's Principled BSDF only,
  EEVEE_BRANCH);
- Cycles' spot cone (with its cosine in 3.x, without in 4.0+);
- EEVEE's engine id (BLENDER_EEVEE_NEXT in 4.2-4.5) and its settings (EEVEE
  Next has no soft-shadow switch or shadow map sizes, a material's shadows
  read its shader with use_transparent_shadow, not shadow_method, and the
  Material Output's Thickness shapes its translucency; every version bakes
  the world's probe for every render, 3.x-4.1 with a scene setting, EEVEE
  Next with a world one, eevee_uniform_world_probe; EEVEE Next allocates a
  shadow pool, eevee_shadow_pool);
- 5.x: an action's F-curves are in its slot's channelbag, and
  Material.use_nodes is deprecated;
- 5.x: an image format's media type comes before its file format (multilayer
  EXR is MULTI_LAYER_IMAGE's), and a new world has a node tree whose grey
  Background overrides world.color;
- Principled v2 (4.0): "Subsurface Weight" and "Subsurface Scale" for 3.x's
  "Subsurface", the Base Color for "Subsurface Color", and RANDOM_WALK_SKIN
  for 3.x's RANDOM_WALK; Glass without SHARP (GGX at roughness 0)."""

import math

import bpy

VERSION = tuple(bpy.app.version)
HAS_INTERFACE = VERSION >= (4, 0, 0)
PRINCIPLED_V2 = VERSION >= (4, 0, 0)
EEVEE_NEXT = VERSION >= (4, 2, 0)

# Render engine ids, by the names the batch tool and the tests use.
EEVEE = "BLENDER_EEVEE_NEXT" if (4, 2, 0) <= VERSION < (5, 0, 0) else "BLENDER_EEVEE"
CYCLES = "CYCLES"
ENGINES = {"eevee": EEVEE, "cycles": CYCLES}


def film_rounding(engine):
    """The largest relative rounding of a pixel in `engine`'s render result:
    EEVEE Next (4.2+) keeps its film at half precision, even for 32-bit EXR
    output (2^-11); Cycles and 3.x-4.1 EEVEE keep float (2^-24)."""
    return 2.0 ** -11 if (engine == EEVEE and EEVEE_NEXT) else 2.0 ** -24


def light_rounding(engine):
    """(r, g, b): the largest relative rounding of the light a pixel's BSDFs
    receive. EEVEE Next keeps the direct light of each closure of a
    many-closure material in an R11F_G11F_B10F buffer (6, 6 and 5 mantissa
    bits: 2^-7, 2^-7, 2^-6) before its half-float film; elsewhere it is the
    film's rounding."""
    if engine == EEVEE and EEVEE_NEXT:
        return (2.0 ** -7, 2.0 ** -7, 2.0 ** -6)
    return (film_rounding(engine),) * 3


def closure_colour_error(engine, colour_max):
    """The largest absolute error of a BSDF's colour whose largest channel is
    `colour_max` (a number or numpy array): EEVEE Next stores closure colours
    in its G-buffer as 10-bit unorms with a shared 2-bit exponent (up to 8),
    so 0.5 / 1023 times 1, 2, 4 or 8; elsewhere colours are floats (0)."""
    if not (engine == EEVEE and EEVEE_NEXT):
        return 0.0 * colour_max
    scale = 1.0 + (colour_max > 1.0) + 2.0 * (colour_max > 2.0) + 4.0 * (colour_max > 4.0)
    return 0.5 / 1023.0 * scale


def gltf_attribute_name(gltf_name):
    """The mesh attribute that Blender's glTF exporter (export_attributes)
    writes as the custom attribute `gltf_name` ('_THICKNESS'): 3.4's writes
    every attribute as '_' + its name in capitals, 3.5's and later only those
    whose name starts with '_', as they are (glTF-Blender-IO #1829)."""
    return gltf_name.lstrip("_") if VERSION < (3, 5, 0) else gltf_name


def blender_name():
    """'Blender 4.3.2' (the report and the tests say which Blender rendered)."""
    return f"Blender {bpy.app.version_string}"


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


# Cycles' spot cone: 3.x multiplies the smoothstep mask by the cosine to the
# axis; 4.0's spot_light_attenuation is the smoothstep alone (measured on 4.3:
# the 3.x form is 1 / cos brighter, 0.21 for a 70 degree cone).
CYCLES_SPOT_COSINE = VERSION < (4, 0, 0)


# Blender 3.x's EEVEE gets the scene-lit models' own one-closure graph
# (nodes/scene.py, EEVEE's branch; eevee_principled reads 3.x's Principled
# BSDF: Principled v2 of 4.0+ has another Fresnel and other inputs); 4.x keeps
# Cycles' graph (neither form measured there).
EEVEE_BRANCH = VERSION < (4, 0, 0)


# An anisotropic glossy BSDF: 3.x's Anisotropic BSDF, or 4.0's Glossy BSDF,
# which took over its Anisotropy and Tangent inputs.
ANISOTROPIC_BSDF = "ShaderNodeBsdfAnisotropic" if hasattr(bpy.types, "ShaderNodeBsdfAnisotropic") \
    else "ShaderNodeBsdfGlossy"


def group_inputs(tree):
    """{name: interface item} of a group's inputs; each has min_value,
    max_value, default_value and description in every version."""
    if HAS_INTERFACE:
        return {i.name: i for i in tree.interface.items_tree if i.item_type == "SOCKET" and i.in_out == "INPUT"}
    return {s.name: s for s in tree.inputs}


def group_output_names(tree):
    """The names of a group's outputs, in order."""
    if HAS_INTERFACE:
        return [i.name for i in tree.interface.items_tree if i.item_type == "SOCKET" and i.in_out == "OUTPUT"]
    return [s.name for s in tree.outputs]


def set_shadows_read_shader(mat, on):
    """EEVEE: whether the material's shadows evaluate its shader (so that a
    Transparent BSDF on shadow rays lets light through): shadow_method HASHED
    in 3.x-4.1, use_transparent_shadow in EEVEE Next."""
    if EEVEE_NEXT:
        mat.use_transparent_shadow = on
    else:
        mat.shadow_method = "HASHED" if on else "OPAQUE"


def shadows_read_shader(mat):
    """Whether the material's EEVEE shadows evaluate its shader (set_shadows_read_shader)."""
    return bool(mat.use_transparent_shadow) if EEVEE_NEXT else mat.shadow_method == "HASHED"


def eevee_one_interface(tree, output):
    """EEVEE Next (4.2+) approximates an object's inside from the Material
    Output's Thickness, by default its smallest dimension: a Translucent BSDF
    then takes light from the front through a sphere of that size (measured
    on 4.3: 8 to 33% more light on the scene-lit BSSRDF's lit side). The
    add-on carries its own thickness (the bake), so it connects 0, which
    "treats the object as having only one interface" as Cycles does. Earlier
    versions have no such input."""
    if "Thickness" in output.inputs:
        zero = tree.nodes.new("ShaderNodeValue")
        zero.name = zero.label = "OSS one interface (EEVEE thickness 0)"
        zero.outputs[0].default_value = 0.0
        zero.location = (output.location[0] - 200, output.location[1] - 200)
        tree.links.new(zero.outputs[0], output.inputs["Thickness"])


def eevee_hard_shadows(scene, map_size="2048"):
    """EEVEE's sharpest shadows: 3.x-4.1 turn soft shadows off and size the
    maps; EEVEE Next's shadows are virtual maps without those settings, and
    it takes a light's own radius (the tests' lights have none)."""
    if not EEVEE_NEXT:
        scene.eevee.use_soft_shadows = False
        scene.eevee.shadow_cube_size = map_size
        scene.eevee.shadow_cascade_size = map_size


def eevee_uniform_world_probe(scene, exact=True):
    """EEVEE bakes the world's light probe again for every render: 3.x-4.1
    its reflection cubemap (scene.eevee.gi_cubemap_resolution, 512 px a face
    by default: about 2 s on llvmpipe for a 32-px render of one sphere), EEVEE
    Next its world sphere probe (world.probe_resolution, 1024 px by default:
    0.7 s of a 1.5 s 64x48 render on 4.3.2, 0.9 s of 1.9 s on 5.2.2). A world
    of one uniform colour (no world, or a Background node with nothing linked
    into it) has a uniform probe at any size, so 3.x-4.1 take the smallest,
    64 px (measured on 3.4.1: the parity scene's pixels bit for bit; a glossy
    metallic sphere under a grey world 9 of its 3072 values apart, by at most
    5e-4, 0.12%). EEVEE Next takes its smallest, 128 px, only for a black world,
    whose probe is black at any size (the same pixels, bit for bit): under a
    grey one its smaller probe changed a glossy metallic sphere by up to 1.4%
    on 5.2.2, so it takes 128 px under a grey world only when not `exact`
    (a preview, not a measurement). Returns whether it changed a setting; a
    world with a texture or a sky is left as it is, and so is EEVEE Next
    without a world (it has no world probe to size)."""
    if not _world_is_uniform(scene.world):
        return False
    if EEVEE_NEXT:
        if scene.world is None or (exact and any(uniform_world_radiance(scene.world))):
            return False
        scene.world.probe_resolution = "128"
    else:
        scene.eevee.gi_cubemap_resolution = "64"
    return True


def eevee_world_probe_size(scene):
    """The size in pixels of the world probe that EEVEE bakes for every
    render (eevee_uniform_world_probe): 3.x-4.1's cubemap face, EEVEE Next's
    world sphere probe (None without a world)."""
    if EEVEE_NEXT:
        return None if scene.world is None else int(scene.world.probe_resolution)
    return int(scene.eevee.gi_cubemap_resolution)


def eevee_shadow_pool(scene, megabytes):
    """EEVEE Next's shadows are pages of a pool allocated for every render,
    512 MB by default. At the tests' sizes (64x48 px) 64 MB holds every page:
    the same pixels, bit for bit, and about 0.4 s less a render on llvmpipe
    (4.3.2: 1.5 to 1.1 s; 5.2.2: 1.1 to 0.7 s). 3.x-4.1 have no pool (their
    maps are sized by eevee_hard_shadows)."""
    if EEVEE_NEXT:
        scene.eevee.shadow_pool_size = str(megabytes)


def uniform_world_radiance(world):
    """The radiance (linear RGB) of a world of one uniform colour: black
    without a world or with nothing on its output, world.color without nodes,
    else its Background's Color times Strength; None for a world with a
    texture, a sky or any other linked node (_world_is_uniform)."""
    if not _world_is_uniform(world):
        return None
    if world is None:
        return (0.0, 0.0, 0.0)
    if not has_nodes(world) or world.node_tree is None:
        return tuple(float(c) for c in world.color)
    surface = _world_outputs(world.node_tree)[0].inputs["Surface"]
    if not surface.is_linked:
        return (0.0, 0.0, 0.0)
    node = surface.links[0].from_node
    strength = float(node.inputs["Strength"].default_value)
    return tuple(float(c) * strength for c in node.inputs["Color"].default_value[:3])


def _world_outputs(tree):
    """The world's active World Output nodes, or all of them when none is active."""
    return [n for n in tree.nodes if n.type == "OUTPUT_WORLD" and n.is_active_output] or \
           [n for n in tree.nodes if n.type == "OUTPUT_WORLD"]


def _world_is_uniform(world):
    if world is None or not has_nodes(world) or world.node_tree is None:
        return True
    outputs = _world_outputs(world.node_tree)
    if len(outputs) != 1:
        return False
    surface = outputs[0].inputs["Surface"]
    if not surface.is_linked:
        return True
    node = surface.links[0].from_node
    return node.type == "BACKGROUND" and not any(i.is_linked for i in node.inputs)


def principled_subsurface(bsdf, radius, albedo):
    """Full subsurface scattering on a Principled BSDF whose Base Color is
    already `albedo`, with the per-channel `radius` (scene units) and the
    random-walk method of 3.4 (4.x calls it RANDOM_WALK_SKIN; its new
    RANDOM_WALK is another algorithm)."""
    bsdf.inputs["Subsurface Radius"].default_value = radius
    if PRINCIPLED_V2:
        bsdf.inputs["Subsurface Weight"].default_value = 1.0
        bsdf.inputs["Subsurface Scale"].default_value = 1.0
        bsdf.subsurface_method = "RANDOM_WALK_SKIN"
    else:
        bsdf.inputs["Subsurface"].default_value = 1.0
        bsdf.inputs["Subsurface Color"].default_value = (*albedo, 1.0)
        bsdf.subsurface_method = "RANDOM_WALK"


GLASS_HAS_SHARP = not PRINCIPLED_V2


def sharp_glass(glass):
    """A smooth dielectric boundary: SHARP in 3.x, GGX at roughness 0 in 4.x."""
    if GLASS_HAS_SHARP:
        glass.distribution = "SHARP"
    else:
        glass.distribution = "GGX"
        glass.inputs["Roughness"].default_value = 0.0


def set_lights_visible_to_transmission(scene, visible):
    """Cycles' ray visibility of every light of the scene for rays after a
    transmission (Object.visible_transmission, 3.0 and later)."""
    for obj in scene.objects:
        if obj.type == "LIGHT":
            obj.visible_transmission = visible


def set_equirectangular(camera_data):
    """A Cycles equirectangular panorama over the whole sphere (latitude -90
    to 90 degrees, longitude -180 to 180): its settings live on the camera's
    Cycles properties in 3.x and on the camera itself from 4.0 on."""
    camera_data.type = "PANO"
    owner = camera_data if hasattr(camera_data, "panorama_type") else camera_data.cycles
    owner.panorama_type = "EQUIRECTANGULAR"
    owner.latitude_min, owner.latitude_max = -0.5 * math.pi, 0.5 * math.pi
    owner.longitude_min, owner.longitude_max = -math.pi, math.pi


def reference_settings():
    """How this Blender makes the comparison's reference materials (the
    report records it beside the Blender that rendered)."""
    sss = ("Principled v2: Subsurface Weight 1, Subsurface Scale 1, colour from Base Color, RANDOM_WALK_SKIN "
           "(3.4's RANDOM_WALK)" if PRINCIPLED_V2 else
           "Principled: Subsurface 1, Subsurface Color = Base Color, RANDOM_WALK")
    glass = "Glass SHARP" if GLASS_HAS_SHARP else "Glass GGX at roughness 0 (3.4's SHARP)"
    return {"principled-sss": sss, "groundtruth": glass + " around the volume", "eevee": EEVEE}


def set_exr(image_settings, multilayer=False):
    """32-bit float EXR output (ZIP), multilayer (every pass) or plain RGBA;
    5.x picks the media type before the file format."""
    if hasattr(image_settings, "media_type"):
        image_settings.media_type = "MULTI_LAYER_IMAGE" if multilayer else "IMAGE"
    image_settings.file_format = "OPEN_EXR_MULTILAYER" if multilayer else "OPEN_EXR"
    image_settings.color_depth = "32"
    image_settings.exr_codec = "ZIP"


def enable_nodes(idblock):
    """Gives a material a node tree: use_nodes in 3.x and 4.x; 5.0 deprecates
    it (a material always has one, and the flag warns), so it is set there
    only if the tree is missing."""
    if VERSION < (5, 0, 0) or idblock.node_tree is None:
        idblock.use_nodes = True


def has_nodes(idblock):
    """Whether a material is drawn by its node tree (use_nodes before 5.0)."""
    if VERSION < (5, 0, 0):
        return idblock.use_nodes
    return idblock.node_tree is not None


def action_fcurves(obj):
    """The F-curves animating `obj`: Action.fcurves up to 4.x; 5.0 removed it
    for slotted actions, whose curves live in the slot's channelbag (4.4+)."""
    anim = obj.animation_data
    if hasattr(anim.action, "fcurves"):
        return list(anim.action.fcurves)
    from bpy_extras import anim_utils
    channelbag = anim_utils.action_get_channelbag_for_slot(anim.action, anim.action_slot)
    return list(channelbag.fcurves) if channelbag is not None else []


def new_world(name, color):
    """A world of one flat colour in every version (set_world_color)."""
    world = bpy.data.worlds.new(name)
    set_world_color(world, color)
    return world


def set_world_color(world, color):
    """A flat world colour: world.color, and in 5.x, whose new worlds have a
    node tree, its Background's colour as well (which would override it)."""
    world.color = color
    if world.node_tree is not None:
        for node in world.node_tree.nodes:
            if node.type == "BACKGROUND":
                node.inputs["Color"].default_value = (*color, 1.0)
                node.inputs["Strength"].default_value = 1.0


def gpu_backend():
    """The GPU module's backend ('OPENGL', 'VULKAN', ...), for the tests' output."""
    import gpu
    get = getattr(gpu.platform, "backend_type_get", None)
    return get() if get else "OPENGL"


def gpu_shader(vertex_source, fragment_source, attributes, varyings, constants, outputs):
    """A shader of Blender's GPU module from GLSL bodies without in/out/uniform
    declarations: `attributes` (vertex inputs, slot order), `varyings`
    (smooth, vertex to fragment), `constants` (uniforms, set with
    uniform_float) and `outputs` (fragment outputs, slot order) are lists of
    (type, name), types as the GPU module names them ('VEC3', 'FLOAT').
    Built with GPUShaderCreateInfo, which 3.2 and later have: 5.x removed the
    gpu.types.GPUShader(vertex, fragment) constructor of 3.x and 4.x, so one
    way serves every supported Blender."""
    import gpu
    info = gpu.types.GPUShaderCreateInfo()
    for slot, (kind, name) in enumerate(attributes):
        info.vertex_in(slot, kind, name)
    interface = gpu.types.GPUStageInterfaceInfo("oss_varyings")
    for kind, name in varyings:
        interface.smooth(kind, name)
    info.vertex_out(interface)
    for kind, name in constants:
        info.push_constant(kind, name)
    for slot, (kind, name) in enumerate(outputs):
        info.fragment_out(slot, kind, name)
    info.vertex_source(vertex_source)
    info.fragment_source(fragment_source)
    return gpu.shader.create_from_info(info)


# Panels of a node group's inputs (4.0+: NodeTreeInterface.new_panel, as
# Principled BSDF groups its own); 3.x groups have a flat list of sockets,
# which the add-on orders by panel instead.
HAS_PANELS = HAS_INTERFACE


def new_panel(tree, name, description="", closed=False):
    """A panel of group inputs, or None where groups have none (3.x)."""
    if not HAS_PANELS:
        return None
    return tree.interface.new_panel(name=name, description=description, default_closed=closed)


def new_socket_in(tree, name, in_out, socket_type, panel=None):
    """new_socket, inside `panel` (new_panel's; None: at the top level)."""
    if panel is None:
        return new_socket(tree, name, in_out, socket_type)
    return tree.interface.new_socket(name=name, in_out=in_out, socket_type=socket_type, parent=panel)


def group_panels(tree):
    """{panel name: [socket names, in order]} of a group's input panels
    ({} where groups have none)."""
    if not HAS_PANELS:
        return {}
    out = {}
    for item in tree.interface.items_tree:
        if item.item_type == "PANEL":
            out[item.name] = [c.name for c in item.interface_items if c.item_type == "SOCKET"]
    return out


def input_socket(node, identifier):
    """A node's input socket of this identifier, or None: 4.0+ looks up
    node.inputs[key] by identifier, 3.x by name only."""
    for socket in node.inputs:
        if socket.identifier == identifier:
            return socket
    return None


def input_data_path(node, socket):
    """The data path of a node's input socket that does not change when the
    socket is renamed (drivers): 4.0+ resolves inputs["identifier"], 3.x
    resolves inputs[...] by name or by index only, so by index there."""
    base = f'nodes["{bpy.utils.escape_identifier(node.name)}"].inputs'
    if HAS_INTERFACE:
        return f'{base}["{socket.identifier}"]'
    index = next(i for i, s in enumerate(node.inputs) if s.identifier == socket.identifier)
    return f"{base}[{index}]"


# 3.x keeps a group socket's tooltip in a char[64] (63 bytes, UTF-8); 4.0's
# interface sockets keep any length.
SOCKET_DESCRIPTION_BYTES = None if HAS_INTERFACE else 63


def socket_description(text):
    """`text` as a group socket's tooltip holds it: whole on 4.0+, on 3.x cut
    at a word to fit 63 bytes, with "..." (the panel's help shows it whole)."""
    limit = SOCKET_DESCRIPTION_BYTES
    if limit is None or len(text.encode()) <= limit:
        return text
    cut = text.encode()[:limit - 3].decode(errors="ignore")
    cut = cut.rsplit(" ", 1)[0] if " " in cut else cut
    return cut.rstrip(" ,;:(") + "..."


def show_asset_library(space, name):
    """Points a File Browser area in Asset Browser mode at the asset library
    `name`: FileAssetSelectParams.asset_library_ref in 3.x,
    asset_library_reference in 4.0+."""
    space.params.filter_search = ""
    if hasattr(space.params, "asset_library_reference"):
        space.params.asset_library_reference = name
    else:
        space.params.asset_library_ref = name


def mark_modifier_group(tree):
    """Lets a Geometry Nodes group be a modifier's: 4.0+ accept only groups
    flagged is_modifier (GEO_NODE_ASSET_MODIFIER: the node_group pointer's
    poll refuses others, also from Python); 3.x have no such flag and take
    any geometry node group."""
    if hasattr(tree, "is_modifier"):
        tree.is_modifier = True


def enabled_socket(sockets, name):
    """The socket called `name` that the node uses at its current data type:
    3.x geometry nodes (Sample Index, Store Named Attribute, Switch, Compare,
    Named Attribute) carry one socket per type under one name and enable the
    node's; 4.x nodes have the one socket."""
    for socket in sockets:
        if socket.name == name and socket.enabled:
            return socket
    raise KeyError(f"no enabled socket '{name}' among {[s.name for s in sockets]}")
