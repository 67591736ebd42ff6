"""Preset files in the add-on: Assign OSS Preset File (the file's model, mode
and values on a new material), the preset menu's Apply OSS Preset File, and
Save OSS Preset File; a round trip core -> module -> add-on -> module; every
bad file a report that changes nothing."""

import json
import os

import bpy
import numpy as np
import pytest

import scene_util as su


@pytest.fixture
def addon():
    yield from su.registered_addon(32, 24)


_select = su.select


def _f32(v):
    """A value as a float socket holds it (a choice or a flag as it is)."""
    if isinstance(v, (str, bool)):
        return v
    return tuple(float(np.float32(x)) for x in v) if isinstance(v, tuple) else float(np.float32(v))


def _file_params(oss, model):
    """What a preset file of `model` holds (the core's preset_file_params)."""
    table = {row["name"]: row for row in oss.param_table()}
    reads = {n for n, r in table.items() if model in r["read_by"]["exact"] + r["read_by"]["scene"]}
    followed = {table[n]["follows"] for n in reads if table[n]["follows"]}
    return [n for n in table if n in reads | followed]


# Values that differ from every default and preset, inside every range.
FITTED = {
    "oss": dict(rho_d=0.8125, rho_ts=0.0421, rho_s=0.13, f_s=(1.0, 0.9, 0.7), d=0.37, alpha_x=0.21, alpha_y=0.42,
                ward_variant="duer", eta_t=1.36, eta_b=1.41, g=0.1, dL_min=0.7, L_all=True),
    "brdf": dict(rho_s=0.31, alpha_x=0.15, alpha_y=0.15, texture_color=(0.9, 0.8, 0.75), ward_variant="balanced"),
    "bssrdf": dict(k=2.5, fresnel="schlick", eta=1.44),
}


def _socket_values(node):
    from oss_material import material as materials
    import oss
    return materials.read_values(oss, node)


@pytest.mark.parametrize("model", ["oss", "brdf", "bssrdf"])
@pytest.mark.parametrize("mode", ["scene", "exact"])
def test_round_trip_through_the_add_on(addon, tmp_path, model, mode):
    import oss
    from oss_material import material as materials
    from oss_material import params
    fitted = oss.Material("skin2", **FITTED[model])
    path = tmp_path / "fitted.json"
    oss.save_preset_file(str(path), fitted, model, mode=mode, name="skin fitted", base_preset="skin2",
                         fit={"train_error": 0.02})
    sphere = bpy.data.objects["Sphere"]
    _select(sphere)
    assert bpy.ops.oss.assign_preset_file(filepath=str(path), light="Key") == {"FINISHED"}
    mat = sphere.active_material
    node = materials.find_node(mat)
    from oss_material.nodes import group as groups
    assert (groups.group_model(node.node_tree), groups.group_mode(node.node_tree)) == (model, mode)
    assert mat.name == f"OSS skin fitted ({model}{', exact' if mode == 'exact' else ''})"
    assert mat["oss_preset"] == "skin2" and mat["oss_preset_file"] == str(path)
    if mode == "exact":
        assert materials.bound_light(mat, node).name == "Key"
    # Every socket holds the file's value, as a float socket holds it (the
    # unit scale drives mm_per_unit).
    expected = params.socket_values(oss, model, fitted, mode)
    expected.pop("mm_per_unit", None)
    got = _socket_values(node)
    for name, v in expected.items():
        assert got[name] == _f32(v), name
    # Saved by the add-on and read by the module: the same values (float32).
    saved = tmp_path / "saved.json"
    assert bpy.ops.oss.save_preset_file(filepath=str(saved)) == {"FINISHED"}
    back = oss.load_preset_file(str(saved))
    assert (back.name, back.model, back.mode, back.base_preset, back.fit) == (mat.name, model, mode, "skin2", None)
    socket_names = {s.name for s in params.material_sockets(oss, model, mode)} - {"mm_per_unit"}
    for name in _file_params(oss, model):
        if name in socket_names:
            assert back.material.get(name) == _f32(fitted.get(name)), name
    # A second trip through the add-on is exact: float32 values stay as they are.
    _select(bpy.data.objects["Plane"])
    assert bpy.ops.oss.assign_preset_file(filepath=str(saved), light="Key") == {"FINISHED"}
    again = tmp_path / "again.json"
    assert bpy.ops.oss.save_preset_file(filepath=str(again)) == {"FINISHED"}
    twice = oss.load_preset_file(str(again))
    for name in _file_params(oss, model):
        assert twice.material.get(name) == back.material.get(name), name


def test_the_preset_menu_applies_a_file_of_the_materials_model(addon, tmp_path):
    import oss
    from oss_material import material as materials
    sphere = bpy.data.objects["Sphere"]
    _select(sphere)
    bpy.ops.oss.assign_material(model="oss", preset="skin1", mode="scene")
    node = materials.find_node(sphere.active_material)
    path = tmp_path / "oss.json"
    oss.save_preset_file(str(path), oss.Material("marble", rho_d=0.5), "oss", mode="exact", base_preset="marble")
    assert bpy.ops.oss.apply_preset_file(filepath=str(path)) == {"FINISHED"}
    assert tuple(su.oss_input(node, "sigma_s").default_value) == pytest.approx((2.19, 2.62, 3.00))
    assert su.oss_input(node, "rho_d").default_value == 0.5
    assert sphere.active_material["oss_preset"] == "marble"
    # A file of another model is refused, and nothing changes.
    brdf = tmp_path / "brdf.json"
    oss.save_preset_file(str(brdf), oss.Material("ketchup"), "brdf")
    before = _socket_values(node)
    with pytest.raises(RuntimeError, match=r"Apply OSS Preset File: preset file '.*brdf\.json' is for the model "
                                           r"'brdf', and 'OSS skin1 \(oss\)' is 'oss'"):
        bpy.ops.oss.apply_preset_file(filepath=str(brdf))
    assert _socket_values(node) == before
    # The menu lists the presets and the file entry.
    from oss_material import ui
    assert hasattr(ui.OSS_MT_presets, "draw")


def _write(tmp_path, text):
    path = tmp_path / f"bad{len(list(tmp_path.iterdir()))}.json"
    path.write_text(text)
    return str(path)


GOOD = ('{"format": "oss-preset", "version": 1, "name": "n", "model": "oss", "mode": "MODE", '
        '"values": {"rho_d": RHO_D}}')


def _bad_files(tmp_path):
    return [
        (_write(tmp_path, GOOD.replace("MODE", "scene").replace("RHO_D", "11")),
         "key 'values.rho_d': parameter 'rho_d' = 11 is out of range"),
        (_write(tmp_path, GOOD.replace("MODE", "scene").replace("RHO_D", "0.5").replace('"rho_d"', '"rho_x"')),
         "unknown key 'values.rho_x'"),
        (_write(tmp_path, GOOD.replace("MODE", "scene").replace("RHO_D", "0.5")[:50]), "is not valid JSON"),
        (_write(tmp_path, GOOD.replace("MODE", "scene").replace("RHO_D", "0.5").replace('"oss"', '"phong"')),
         "key 'model': unknown model 'phong'"),
        (str(tmp_path / "none.json"), "cannot be read: No such file or directory"),
    ]


def test_a_bad_file_is_a_report_and_changes_nothing(addon, tmp_path):
    sphere = bpy.data.objects["Sphere"]
    _select(sphere)
    count = len(bpy.data.materials)
    for path, message in _bad_files(tmp_path):
        with pytest.raises(RuntimeError) as err:
            bpy.ops.oss.assign_preset_file(filepath=path)
        assert f"Assign OSS Preset File: preset file '{path}': {message}" in str(err.value)
        assert sphere.active_material is None and len(bpy.data.materials) == count
    # The menu's apply keeps the active material's values.
    bpy.ops.oss.assign_material(model="oss", preset="skin1", mode="scene")
    from oss_material import material as materials
    node = materials.find_node(sphere.active_material)
    before = _socket_values(node)
    for path, message in _bad_files(tmp_path):
        with pytest.raises(RuntimeError, match="Apply OSS Preset File: preset file"):
            bpy.ops.oss.apply_preset_file(filepath=path)
        assert _socket_values(node) == before


def test_assign_errors_leave_no_material(addon, tmp_path):
    import oss
    path = tmp_path / "exact.json"
    oss.save_preset_file(str(path), oss.Material("skin1"), "oss", mode="exact")
    count = len(bpy.data.materials)
    # An exact-mode file needs a key light.
    _select(bpy.data.objects["Sphere"])
    bpy.data.objects.remove(bpy.data.objects["Key"])
    with pytest.raises(RuntimeError, match="no point light in the scene"):
        bpy.ops.oss.assign_preset_file(filepath=str(path))
    _select(bpy.data.objects["Camera"])
    with pytest.raises(RuntimeError, match="meshes only"):
        bpy.ops.oss.assign_preset_file(filepath=str(path))
    with pytest.raises(RuntimeError, match=r"no preset file given"):
        bpy.ops.oss.assign_preset_file(filepath="")
    assert len(bpy.data.materials) == count


def test_saving_a_bad_material_writes_nothing(addon, tmp_path):
    from oss_material import material as materials
    _select(bpy.data.objects["Sphere"])
    bpy.ops.oss.assign_material(model="oss", preset="skin1", mode="scene")
    node = materials.find_node(bpy.data.objects["Sphere"].active_material)
    su.oss_input(node, "ward_variant").default_value = 1.5  # inside the socket's [0, 2], not a choice
    with pytest.raises(RuntimeError, match="Save OSS Preset File: parameter 'ward_variant' = 1.5"):
        bpy.ops.oss.save_preset_file(filepath=str(tmp_path / "x.json"))
    su.oss_input(node, "ward_variant").default_value = 0.0
    with pytest.raises(RuntimeError, match=r"Save OSS Preset File: preset file .* cannot be written"):
        bpy.ops.oss.save_preset_file(filepath=str(tmp_path / "no" / "such" / "x.json"))
    assert os.listdir(tmp_path) == []


def test_oss_compare_worker_puts_the_files_values_on_its_model_rows(addon, tmp_path):
    # oss-compare --preset-file: the job carries each file's values to the
    # worker, whose material for that row (oss for a scene-mode file,
    # oss-exact for an exact one) gets them; the other rows keep the preset.
    import oss
    from oss_compare import job as jobs
    from oss_compare import row_materials
    from oss_material import material as materials
    scene_file, exact_file = tmp_path / "oss.json", tmp_path / "exact.json"
    oss.save_preset_file(str(scene_file), oss.Material("skin1", **FITTED["oss"]), "oss")
    oss.save_preset_file(str(exact_file), oss.Material("skin1", rho_ts=0.05, d=0.9), "oss", mode="exact")
    job = jobs.from_values({"models": "oss,oss-exact,brdf", "preset_files": [str(scene_file), str(exact_file)]})
    plan = json.loads(json.dumps(job.to_dict()))  # as the worker reads its plan
    mats = row_materials.Materials(oss, "skin1", bpy.data.objects["Key"], 1000.0, 5.0, "none",
                            plan["preset_file_materials"])
    scene_node = materials.find_node(mats.get("oss"))
    assert su.oss_input(scene_node, "rho_d").default_value == _f32(FITTED["oss"]["rho_d"])
    assert tuple(su.oss_input(scene_node, "f_s").default_value)[:3] == _f32(FITTED["oss"]["f_s"])
    assert su.oss_input(scene_node, "ward_variant").default_value == 1.0  # duer
    exact_node = materials.find_node(mats.get("oss-exact"))
    assert su.oss_input(exact_node, "rho_ts").default_value == _f32(0.05)
    assert su.oss_input(exact_node, "d").default_value == _f32(0.9)
    assert su.oss_input(exact_node, "L_all").default_value == 0.0
    brdf_node = materials.find_node(mats.get("brdf"))
    assert su.oss_input(brdf_node, "rho_s").default_value == _f32(oss.Material("skin1").rho_s)
