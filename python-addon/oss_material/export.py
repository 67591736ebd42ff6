"""Export GLSL: the active OSS material through the core's GLSL generator,
written to temporary names and renamed, so a failure leaves no partial file
and an earlier export untouched."""

import json
import os
import tempfile

from . import material as materials
from . import params
from .nodes import group as groups


def material_of(native, node):
    """The oss.Material of a group node's socket values (ValueError if out of range)."""
    model = groups.group_model(node.node_tree)
    return model, params.material_from_sockets(native, model, materials.read_values(native, node))


def vertex_path(path):
    return path[:-5] + ".vert" if path.endswith(".frag") else path + ".vert"


def _write_all(files):
    temps = []
    try:
        for path, data in files:
            folder = os.path.dirname(os.path.abspath(path))
            fd, tmp = tempfile.mkstemp(prefix=".oss-", dir=folder)
            temps.append(tmp)
            with os.fdopen(fd, "wb") as f:
                f.write(data if isinstance(data, bytes) else data.encode())
        for (path, _), tmp in zip(files, temps):
            os.replace(tmp, path)
    except OSError:
        for tmp in temps:
            if os.path.exists(tmp):
                os.remove(tmp)
        raise


def export(native, node, path, target="gles300", uniforms=False, precision="highp", snippet=False,
           ocio_view=None, name=""):
    """Writes the shader(s); returns the list of written paths."""
    model, mat = material_of(native, node)
    shader = native.generate_glsl(model, mat, target=target, uniforms=uniforms, precision=precision,
                                  snippet=snippet, name=name, ocio_view=ocio_view)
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
