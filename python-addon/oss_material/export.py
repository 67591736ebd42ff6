"""Export GLSL: the active OSS material through the core's GLSL generator, in
the material's mode: a scene-lit material (the default) as the light loop
over up to N engine lights (`generate_glsl(lights=N)`, what the artist sees
in Blender's light loop), an exact-mode one as the single key light shader
(`lights=0`). Files are written to temporary names and renamed; a failure
removes them and puts back any file already renamed, so it leaves no partial
file and an earlier export untouched."""

import json
import os
import shutil
import tempfile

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


def _keep(path, tmp):
    """A second name for an earlier file, to put it back if the export fails:
    a hard link beside it (the same file, mode included), or a copy where the
    file system has no links."""
    backup = tmp + ".old"
    try:
        os.link(path, backup)
    except OSError:
        shutil.copy2(path, backup)
    return backup


def _remove(paths):
    for p in paths:
        if os.path.lexists(p):
            os.remove(p)


def _write_all(files):
    temps, kept, renamed = [], {}, []
    try:
        for path, data in files:
            folder = os.path.dirname(os.path.abspath(path))
            fd, tmp = tempfile.mkstemp(prefix=".oss-", dir=folder)
            temps.append(tmp)
            with os.fdopen(fd, "wb") as f:
                f.write(data if isinstance(data, bytes) else data.encode())
        for (path, _), tmp in zip(files, temps):
            if os.path.isfile(path):
                kept[path] = _keep(path, tmp)
        for (path, _), tmp in zip(files, temps):
            os.replace(tmp, path)
            renamed.append(path)
    except OSError:
        # Put back what was renamed (the earlier file, or nothing), newest first.
        for path in reversed(renamed):
            if path in kept:
                os.replace(kept.pop(path), path)
            else:
                os.remove(path)
        _remove(temps)
        _remove(kept.values())
        raise
    _remove(kept.values())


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
    _write_all(files)
    return [p for p, _ in files]
