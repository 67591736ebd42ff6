"""Export GLSL: the active OSS material through the core's GLSL generator, in
the material's mode: a scene-lit material (the default) as the light loop
over up to N engine lights (`generate_glsl(lights=N)`, what the artist sees
in Blender's light loop), an exact-mode one as the single key light shader
(`lights=0`). The files are written by the core's one writer
(`native.write_file_set`, core/include/oss/output_files.h), all or nothing:
regular files through temporary names renamed over them, symlinks written
through, devices and FIFOs written into, sockets and block devices refused,
a new file's mode from the umask; a failure raises OSError and leaves no
partial file and an earlier export untouched."""

import json
import os

from . import material as materials
from . import params
from .nodes import group as groups

# The scene-lit shader's light arrays: OSS_MAX_LIGHTS = N, 1..16 (the core's range).
MIN_LIGHTS, MAX_LIGHTS = 1, 16


def material_of(native, node):
    """The oss.Material of a group node's socket values (ValueError if out of range)."""
    model = groups.group_model(node.node_tree)
    return model, params.material_from_sockets(native, model, materials.read_values(native, node))


def shader_lights(node, lights):
    """The generator's `lights` for a group node: `lights` (1..16) for a
    scene-lit material, 0 (the key light) for an exact-mode one."""
    if groups.group_mode(node.node_tree) == "exact":
        return 0
    if not MIN_LIGHTS <= lights <= MAX_LIGHTS:
        raise ValueError(f"lights = {lights} is out of range for a scene-lit material: "
                         f"expected {MIN_LIGHTS} <= lights <= {MAX_LIGHTS}")
    return lights


def describe(node, lights):
    """What an export of `node` holds, for the report."""
    n = shader_lights(node, lights)
    return f"scene lights, up to {n}" if n else "exact mode, one key light"


def vertex_path(path):
    return path[:-5] + ".vert" if path.endswith(".frag") else path + ".vert"


def export(native, node, path, target="gles300", uniforms=False, precision="highp", snippet=False,
           ocio_view=None, name="", lights=4):
    """Writes the shader(s) of the group node's material in its mode (`lights`:
    the light arrays of a scene-lit material; an exact one exports its key
    light); returns the list of written paths."""
    model, mat = material_of(native, node)
    shader = native.generate_glsl(model, mat, target=target, uniforms=uniforms, precision=precision,
                                  snippet=snippet, name=name, ocio_view=ocio_view,
                                  lights=shader_lights(node, lights))
    files = [(path, shader["fragment"])]
    if not snippet:
        files.append((vertex_path(path), shader["vertex"]))
    if shader["textures"]:
        manifest = []
        for t in shader["textures"]:
            tex_path = f"{path}.{t['sampler']}.f32"
            files.append((tex_path, t["values"]))
            manifest.append({k: t[k] for k in ("sampler", "width", "height", "depth", "channels", "interpolation")}
                            | {"file": os.path.basename(tex_path)})
        files.append((path + ".textures.json", json.dumps({"textures": manifest}, indent=2) + "\n"))
    native.write_file_set(files)
    return [p for p, _ in files]
