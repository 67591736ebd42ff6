"""Readable inputs (issue 12): every socket of every OSS group is named by
its label and unit from the core's table (oss.param_table(): label,
unit_label, group), has the table's doc as its tooltip, sits in its panel
(4.0+) or in the panels' order (3.x), and the add-on, its drivers and its
exporter find sockets by identifier, so renaming a label breaks nothing."""

import math

import bpy
import pytest

import scene_util as su


@pytest.fixture
def addon():
    yield from su.registered_addon(32, 24)


def _specs(oss, params, model, mode):
    return [params.tangent_socket()] + params.material_sockets(oss, model, mode) + params.shading_sockets() + \
        (params.light_sockets() if mode == "exact" else [])


def test_the_table_has_a_label_and_a_group_for_every_row():
    import oss
    labels = [row["label"] for row in oss.param_table()]
    assert all(labels) and len(set(labels)) == len(labels)
    for row in oss.param_table():
        assert row["group"] in oss.PARAM_GROUPS, row["name"]
        assert row["label"] != row["name"], f"{row['name']}: the label is the identifier"
        if row["unit"]:
            assert row["unit_label"] and "^" not in row["unit_label"], row
    assert {r["name"]: r["label"] for r in oss.param_table()}["sigma_s"] == "Scattering \u03c3s\u2032"
    assert {r["name"]: r["unit_label"] for r in oss.param_table()}["sigma_a"] == "mm\u207b\u00b9"


@pytest.mark.parametrize("mode", ["scene", "exact"])
@pytest.mark.parametrize("model", ["oss", "bssrdf", "brdf"])
def test_every_socket_has_a_label_a_unit_and_a_tooltip(addon, model, mode):
    import oss
    from oss_material import params
    from oss_material.nodes import group
    tree = group.ensure_group(oss, model, mode)
    items = {i.identifier: i for i in su.compat.group_inputs(tree).values()}
    ids = group.group_sockets(tree)
    specs = _specs(oss, params, model, mode)
    assert set(ids) == {s.name for s in specs} and len(items) == len(specs)
    table = {r["name"]: r for r in oss.param_table()}
    for spec in specs:
        item = items[ids[spec.name]]
        row = table.get(spec.name)
        label = row["label"] if row else params.ADDON_LABELS[spec.name][0]
        assert item.name.startswith(label), (spec.name, item.name)
        assert item.name != spec.name
        if row and row["unit"]:
            assert item.name.endswith(f"({row['unit_label']})"), (spec.name, item.name)
        assert item.description == su.compat.socket_description(spec.doc), spec.name
        if row:
            assert su.compat.socket_description(row["doc"]).removesuffix("...") in item.description
    # A model's group has exactly the inputs the model reads in the mode
    # (none it does not use): the core's read_by.
    read = {r["name"] for r in oss.param_table() if model in r["read_by"][mode]}
    assert {n for n in ids if n in table} == read


@pytest.mark.parametrize("model", ["oss", "bssrdf", "brdf"])
def test_inputs_are_grouped_like_principled(addon, model):
    import oss
    from oss_material import params
    from oss_material.nodes import group
    tree = group.ensure_group(oss, model, "exact")
    specs = {s.name: s for s in _specs(oss, params, model, "exact")}
    ids = group.group_sockets(tree)
    name_of = {ids[n]: n for n in ids}
    order = [name_of[i.identifier] for i in su.compat.group_inputs(tree).values()]
    groups = [specs[n].group for n in order]
    # The panels' order, whatever the Blender: Base, Subsurface, Specular, ...
    assert groups == sorted(groups, key=list(oss.PARAM_GROUPS).index), order
    panels = su.compat.group_panels(tree)
    if su.compat.HAS_PANELS:
        expected = {}
        for n in order:
            if specs[n].group != "Base":
                expected.setdefault(specs[n].group, []).append(specs[n].socket_name)
        assert panels == expected
        print(f"{model}: panels {', '.join(panels)}")
    else:
        assert panels == {}
        print(f"{model}: 3.x, no panels; the order {' / '.join(dict.fromkeys(groups))}")


def test_driven_inputs_are_hidden_on_the_node(addon):
    from oss_material import material as materials
    mat = su.assign([bpy.data.objects["Sphere"]], model="oss", mode="exact", light="Key")
    node = materials.find_node(mat)
    for name in ("mm_per_unit", "light_position", "light_color", "light_power"):
        assert su.oss_input(node, name).hide, name
    assert not su.oss_input(node, "sigma_a").hide


def test_renaming_labels_breaks_nothing(addon, tmp_path):
    # A user (or a later version) renames every socket: the add-on finds its
    # inputs by identifier; the drivers (light, unit scale) follow the
    # identifier (4.x) or the index (3.x); Check, Export GLSL and presets work.
    import oss
    from oss_material import export, material as materials
    scene = bpy.context.scene
    mat = su.assign([bpy.data.objects["Sphere"]], model="oss", preset="skin1", mode="exact", light="Key")
    node = materials.find_node(mat)
    for item in su.compat.group_inputs(node.node_tree).values():
        item.name = "renamed " + item.name
    assert all(s.name.startswith("renamed ") for s in node.inputs if s.name != "")
    assert materials.bound_light(mat, node).name == "Key"
    light = bpy.data.objects["Key"]
    light.location = (0.25, -0.5, 2.0)
    scene.unit_settings.scale_length = 0.01
    bpy.context.view_layer.update()
    scene.frame_set(scene.frame_current)
    assert tuple(su.oss_input(node, "light_position").default_value) == pytest.approx((0.25, -0.5, 2.0))
    assert su.oss_input(node, "mm_per_unit").default_value == pytest.approx(10.0)
    assert bpy.ops.oss.check_material() == {"FINISHED"}
    assert bpy.ops.oss.apply_preset(preset="marble") == {"FINISHED"}
    assert tuple(su.oss_input(node, "sigma_a").default_value) == pytest.approx(oss.Material("marble").sigma_a)
    model, optics = export.material_of(oss, node)
    assert model == "oss" and optics.sigma_s == pytest.approx(oss.Material("marble").sigma_s)
    written = export.export(oss, node, str(tmp_path / "m.frag"))
    assert all(bpy.path.abspath(p) for p in written)
    assert bpy.ops.oss.set_mode(mode="scene") == {"FINISHED"}
    assert su.oss_input(node, "mm_per_unit").default_value == pytest.approx(10.0)
    scene.unit_settings.scale_length = 1.0
    bpy.context.view_layer.update()
    assert su.oss_input(node, "mm_per_unit").default_value == pytest.approx(1000.0)


def test_an_unknown_input_is_named(addon):
    from oss_material import material as materials
    mat = su.assign([bpy.data.objects["Sphere"]], model="brdf")
    with pytest.raises(KeyError, match="no input 'rho_ts'.*sigma_a"):
        materials.socket(materials.find_node(mat), "rho_ts")


def test_mean_free_path_round_trip():
    # Both ways through the core (mean_free_path, mean_free_path_coefficients)
    # for every preset, in mm and in scene units of 1 cm.
    import oss
    from oss_material import params
    checked = 0
    for p in oss.presets():
        m = oss.Material(p["name"])
        for mm_per_unit in (1000.0, 10.0, 1.0):
            mfp = params.mean_free_path_units(oss, m.sigma_a, m.sigma_s, mm_per_unit)
            # No absorption (spectralon's sigma_a = 0): no mean free path.
            assert all((v > 0 and math.isfinite(v)) == (a > 0) for v, a in zip(mfp, m.sigma_a)), p["name"]
            if not all(a > 0 for a in m.sigma_a):
                continue
            sa, ss = params.coefficients_of_mean_free_path(oss, mfp, m.sigma_a, m.sigma_s, mm_per_unit)
            assert sa == pytest.approx(m.sigma_a, rel=1e-12), p["name"]
            assert ss == pytest.approx(m.sigma_s, rel=1e-12), p["name"]
            checked += 1
    assert checked >= 3 * 12
    with pytest.raises(ValueError, match="mean_free_path = 0 in channel G: expected a finite mean free path > 0"):
        oss.mean_free_path_coefficients(mean_free_path=(1.0, 0.0, 1.0), albedo=(0.5, 0.5, 0.5))
    with pytest.raises(ValueError, match="albedo = 1 in channel R"):
        oss.mean_free_path_coefficients(mean_free_path=(1.0, 1.0, 1.0), albedo=(1.0, 0.5, 0.5))


@pytest.mark.parametrize("model", ["oss", "brdf"])
def test_the_panels_mean_free_path_edits_the_coefficients_in_scene_units(addon, model):
    # Material.oss_mean_free_path (the panel's field, unit LENGTH): scene
    # units, both ways through the core, the albedo kept.
    import oss
    mat = su.assign([bpy.data.objects["Sphere"]], model=model, preset="skin1")
    from oss_material import material as materials
    node = materials.find_node(mat)
    scene = bpy.context.scene
    skin = oss.Material("skin1")
    expect = oss.mean_free_path(sigma_a=skin.sigma_a, sigma_s=skin.sigma_s)  # mm
    assert tuple(mat.oss_mean_free_path) == pytest.approx([v / 1000.0 for v in expect], rel=1e-6)
    scene.unit_settings.scale_length = 0.01  # 1 unit = 1 cm: 10 mm per unit
    bpy.context.view_layer.update()
    assert tuple(mat.oss_mean_free_path) == pytest.approx([v / 10.0 for v in expect], rel=1e-6)
    alpha = oss.dipole_constants(sigma_a=skin.sigma_a, sigma_s=skin.sigma_s)["alpha"]
    mat.oss_mean_free_path = (0.2, 0.1, 0.05)  # 2, 1 and 0.5 mm
    sa = tuple(su.oss_input(node, "sigma_a").default_value)
    ss = tuple(su.oss_input(node, "sigma_s").default_value)
    assert oss.mean_free_path(sigma_a=sa, sigma_s=ss) == pytest.approx((2.0, 1.0, 0.5), rel=1e-5)
    assert oss.dipole_constants(sigma_a=sa, sigma_s=ss)["alpha"] == pytest.approx(alpha, rel=1e-5)
    assert tuple(mat.oss_mean_free_path) == pytest.approx((0.2, 0.1, 0.05), rel=1e-5)
    mat.oss_mean_free_path = (0.0, 0.1, 0.1)  # no mean free path of 0: nothing changes (the message names it)
    assert tuple(su.oss_input(node, "sigma_a").default_value) == pytest.approx(sa)
    scene.unit_settings.scale_length = 1.0
