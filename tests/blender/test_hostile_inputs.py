"""The add-on never renders NaN or negative pixels: every input of the group
node gets NaN, +1e30 and -1e30 (values a link, a driver or a script can bring
past a socket's range), and every input sits at the ends of its range, in
both modes, for every model, in EEVEE and Cycles; and Check names what it
cannot accept."""

import math

import bpy
import numpy as np
import pytest

import scene_util as su

HOSTILE = (float("nan"), 1e30, -1e30)


@pytest.fixture(scope="module")
def world():
    scene, sphere, plane, key = su.build(16, 12)
    su.compat.eevee_hard_shadows(scene)
    addon = su.use_addon()
    addon.register()
    yield dict(scene=scene, objects=[sphere, plane])
    addon.unregister()


def _assign(world, model, mode):
    mat = su.assign(world["objects"], model=model, preset="skin1", mode=mode, light="Key")
    from oss_material import material as materials
    return mat, materials.find_node(mat)


def _set(socket, value):
    if socket.type == "RGBA":
        socket.default_value = (value, value, value, 1.0)
    elif socket.type == "VECTOR":
        socket.default_value = (value, value, value)
    else:
        socket.default_value = value


@pytest.mark.parametrize("engine", su.ENGINES)
@pytest.mark.parametrize("mode", ["scene", "exact"])
@pytest.mark.parametrize("model", ["oss", "brdf", "bssrdf"])
def test_every_input_hostile_renders_finite_and_nonnegative(world, engine, model, mode, tmp_path):
    mat, node = _assign(world, model, mode)
    # Every input through a linked Value node (a link passes any float, and
    # overrides the drivers of the exact mode's light inputs). Three renders:
    # input i gets HOSTILE[(i + k) % 3] in render k, so each input meets each
    # hostile value once, beside the others'.
    tangent = su.oss_input(node, "T").identifier
    sockets = [s for s in node.inputs if s.type in ("VALUE", "RGBA", "VECTOR") and s.identifier != tangent]
    values = []
    for socket in sockets:
        value = mat.node_tree.nodes.new("ShaderNodeValue")
        mat.node_tree.links.new(value.outputs[0], socket)
        values.append(value)
    bad = []
    for k in range(len(HOSTILE)):
        for i, value in enumerate(values):
            value.outputs[0].default_value = HOSTILE[(i + k) % len(HOSTILE)]
        px = su.read_combined(su.render(world["scene"], engine, str(tmp_path / f"h{k}.exr")))
        if not (np.all(np.isfinite(px)) and np.all(px[:, :3] >= 0.0)):
            bad.append(", ".join(f"{s.name} = {HOSTILE[(i + k) % 3]}" for i, s in enumerate(sockets)))
    assert not bad, f"{model} {mode} {engine}: NaN or negative pixels with " + " / ".join(bad)


@pytest.mark.parametrize("engine", su.ENGINES)
@pytest.mark.parametrize("mode", ["scene", "exact"])
@pytest.mark.parametrize("model", ["oss", "brdf", "bssrdf"])
def test_every_input_at_the_ends_of_its_range_renders_finite_and_nonnegative(world, engine, model, mode, tmp_path):
    # The range walk of the core's and the GLSL's tests, on the graph: every
    # input at its socket's minimum, then its maximum, then alternating, with
    # sigma_a = sigma_s = 1e-40 (a float subnormal, below the dipole's
    # extinction floor, which the graph applies) in the last render.
    import oss
    from oss_material import params
    mat, node = _assign(world, model, mode)
    specs = {s.name: s for s in params.material_sockets(oss, model, mode) + params.shading_sockets() +
             (params.light_sockets() if mode == "exact" else [])}
    names = list(specs)
    sockets = [su.oss_input(node, name) for name in names]
    assert len(sockets) == len(specs)
    ends = [[specs[n].min for n in names], [specs[n].max for n in names],
            [specs[n].min if i % 2 else specs[n].max for i, n in enumerate(names)]]
    bad = []
    for k, values in enumerate(ends):
        for name, socket, value in zip(names, sockets, values):
            _set(socket, 1e-40 if k == 2 and name in ("sigma_a", "sigma_s") else value)
        px = su.read_combined(su.render(world["scene"], engine, str(tmp_path / f"e{k}.exr")))
        if not (np.all(np.isfinite(px)) and np.all(px[:, :3] >= 0.0)):
            bad.append(", ".join(f"{n} = {v}" for n, v in zip(names, values)))
    assert not bad, f"{model} {mode} {engine}: NaN or negative pixels with " + " / ".join(bad)


def test_check_names_what_it_cannot_accept(world):
    mat, node = _assign(world, "oss", "scene")
    su.oss_input(node, "ward_variant").default_value = math.nan
    with pytest.raises(RuntimeError, match="'ward_variant' = nan"):
        bpy.ops.oss.check_material()
    su.oss_input(node, "ward_variant").default_value = 0.0
    mat, node = _assign(world, "bssrdf", "scene")
    su.oss_input(node, "sigma_a").default_value = (0.0, 0.0, 0.0)
    su.oss_input(node, "sigma_s").default_value = (0.0, 0.0, 0.0)
    with pytest.raises(RuntimeError,
                       match="sigma_a' \\+ 'sigma_s' = 0 in channel R: expected sigma_a \\+ sigma_s >= 0.001"):
        bpy.ops.oss.check_material()
