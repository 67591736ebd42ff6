"""The OSS asset library (issue 12), as tools/make_assets.py built it into
OSS_ASSETS_DIR (CTest's fixture blender.assets_library, small previews):
complete (every preset in every model, every fitted preset file), every
asset marked, cataloged, tagged and with a preview; renders finite in a
Blender without the add-on; a material taken from it is bound to the scene
where it lands; the operator registers the library."""

import glob
import os
import subprocess
import sys

import bpy
import pytest

import scene_util as su

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
LIBRARY = os.environ.get("OSS_ASSETS_DIR", "")


def _blend():
    from oss_material import assets
    if not LIBRARY:
        pytest.skip("OSS_ASSETS_DIR is not set: CTest's blender.assets_library builds the library "
                    "(tools/make_assets.py) and sets it")
    return os.path.join(LIBRARY, assets.BLEND_NAME)


@pytest.fixture
def addon():
    yield from su.registered_addon(32, 24)


def _catalogs():
    from oss_material import assets
    out = {}
    with open(os.path.join(LIBRARY, assets.CATALOG_FILE), encoding="utf-8") as f:
        for line in f:
            line = line.strip()
            if line and not line.startswith("#") and not line.startswith("VERSION"):
                uid, path, _ = line.split(":")
                out[uid] = path
    return out


def test_the_library_is_complete_and_every_asset_is_marked_cataloged_tagged_and_previewed(addon):
    import oss
    from oss_material import assets
    from oss_material.nodes import group
    blend = _blend()
    with bpy.data.libraries.load(blend, assets_only=True) as (data_from, _):
        marked = set(data_from.materials)
    with bpy.data.libraries.load(blend, link=False) as (data_from, data_to):
        assert set(data_from.materials) == marked  # nothing unmarked
        data_to.materials = list(data_from.materials)
    fitted = sorted(glob.glob(os.path.join(ROOT, "presets", "fitted", "*.json")))
    calibrated = [p for p in oss.presets() if p["paper"]]  # the library holds these, not the -paper twins
    expected = len(calibrated) * len(oss.MODELS) + len(fitted)
    assert len(data_to.materials) == expected, sorted(marked)
    catalogs = _catalogs()
    seen = set()
    for mat in data_to.materials:
        data = mat.asset_data
        assert data is not None, mat.name
        assert catalogs.get(data.catalog_id, "").startswith("OSS/"), (mat.name, data.catalog_id)
        tags = {t.name for t in data.tags}
        assert "OSS" in tags and data.description, mat.name
        preview = mat.preview
        assert preview is not None and preview.image_size[0] >= 16, mat.name
        pixels = list(preview.image_pixels_float)
        assert len(pixels) == preview.image_size[0] * preview.image_size[1] * 4
        assert max(pixels[3::4]) > 0.5 and max(pixels[0::4]) > 0.05, f"{mat.name}: an empty preview"
        from oss_material import material as materials
        node = materials.find_node(mat)
        assert node is not None, mat.name
        model = group.group_model(node.node_tree)
        assert group.TITLES[model] in tags, (mat.name, tags)
        assert mat.node_tree.animation_data is None or not mat.node_tree.animation_data.drivers, \
            f"{mat.name}: a library material with drivers would append the library's scene"
        assert mat.get(assets.UNBOUND), mat.name
        preset = mat.get("oss_preset")
        if mat.get("oss_preset_file"):  # a fitted preset file: its own catalog, whatever its base preset
            assert catalogs[data.catalog_id] == assets.catalog_path(assets.FITTED), mat.name
            assert "fitted" in tags, (mat.name, tags)
        elif preset:
            seen.add((preset, model))
            assert catalogs[data.catalog_id] == assets.catalog_path(assets.catalog_of(preset))
            if model == "oss":  # the calibrated values (presets/calibrated), as the core's preset holds them
                want = oss.Material(preset)
                for name in ("d", "rho_d"):
                    have = materials.socket(node, name).default_value
                    assert abs(have - getattr(want, name)) <= 1e-6 * max(1.0, getattr(want, name)), \
                        (mat.name, name, have)
    assert seen == {(p["name"], m) for p in calibrated for m in oss.MODELS}
    print(f"{len(data_to.materials)} assets in {len(set(catalogs.values()))} catalogs: "
          f"{', '.join(sorted(set(catalogs.values())))}")


def test_every_asset_renders_finite_without_the_add_on(tmp_path):
    blend = _blend()
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    p = subprocess.run([bpy.app.binary_path, "-b", "--factory-startup", "--python-exit-code", "1",
                        "--python", os.path.join(HERE, "check_assets_render.py"), "--", blend, str(tmp_path),
                        su.compat.EEVEE],
                       capture_output=True, text=True, env=env, timeout=900)
    lines = [line for line in p.stdout.splitlines() if line.startswith(("asset ", "rendered ", "failed"))]
    print("\n".join(lines[-3:]))
    assert p.returncode == 0, "\n".join(lines) + p.stderr[-2000:]
    assert any(line.startswith("rendered ") for line in lines)


def test_a_material_from_the_library_binds_to_the_scene_where_it_lands(addon):
    from oss_material import assets, material as materials
    blend = _blend()
    scene = bpy.context.scene
    scene.unit_settings.scale_length = 0.01
    scenes = len(bpy.data.scenes)
    with bpy.data.libraries.load(blend, link=False) as (data_from, data_to):
        data_to.materials = [n for n in data_from.materials if n.startswith("Skin1 (OSS")][:1]
    mat = data_to.materials[0]  # (the add-on may bind it at once: the append updates the depsgraph)
    sphere = bpy.data.objects["Sphere"]
    sphere.data.materials.clear()
    sphere.data.materials.append(mat)  # what dropping it on the object does
    bpy.context.view_layer.update()  # depsgraph_update_post: the add-on binds it
    assert not mat.get(assets.UNBOUND)
    assert len(bpy.data.scenes) == scenes  # the library's scene did not come along
    node = materials.find_node(mat)
    # The node has this Blender's group (panels on 4.0+, whichever Blender
    # made the library), the preset's values kept.
    assert bool(su.compat.group_panels(node.node_tree)) == su.compat.HAS_PANELS
    import oss
    assert tuple(su.oss_input(node, "sigma_a").default_value) == pytest.approx(oss.Material("skin1").sigma_a)
    assert su.oss_input(node, "mm_per_unit").default_value == pytest.approx(10.0)
    scene.unit_settings.scale_length = 1.0
    bpy.context.view_layer.update()
    assert su.oss_input(node, "mm_per_unit").default_value == pytest.approx(1000.0)
    assert su.oss_input(node, "mm_per_unit").hide
    su.select(sphere)
    assert bpy.ops.oss.check_material() == {"FINISHED"}


def test_the_whole_library_arriving_at_once_keeps_every_value(addon):
    # Every asset appended together: each is bound (and on 4.x regrouped onto
    # a group with panels) with its own preset's values.
    import oss
    from oss_material import assets, material as materials
    with bpy.data.libraries.load(_blend(), link=False) as (data_from, data_to):
        data_to.materials = list(data_from.materials)
    bpy.context.view_layer.update()
    for mat in data_to.materials:
        assert not mat.get(assets.UNBOUND), mat.name
        node = materials.find_node(mat)
        assert bool(su.compat.group_panels(node.node_tree)) == su.compat.HAS_PANELS, mat.name
        if mat.get("oss_preset_file"):  # the fitted file's values, not its base preset's
            fitted = os.path.join(ROOT, "presets", "fitted", mat["oss_preset_file"])
            want = oss.load_preset_file(fitted).material.sigma_s
        elif mat.get("oss_preset"):
            want = oss.Material(mat["oss_preset"]).sigma_s
        else:
            continue
        assert tuple(su.oss_input(node, "sigma_s").default_value) == pytest.approx(want, rel=1e-6), mat.name


def test_a_file_holding_an_unbound_material_is_bound_when_opened(addon, tmp_path):
    from oss_material import assets, material as materials
    blend = _blend()
    with bpy.data.libraries.load(blend, link=False) as (data_from, data_to):
        data_to.materials = [n for n in data_from.materials if n.startswith("Marble (BRDF")][:1]
    mat = data_to.materials[0]
    name = mat.name
    bpy.data.objects["Sphere"].data.materials.append(mat)
    assets.unregister()  # saved by a Blender without the add-on's handlers
    mat[assets.UNBOUND] = 1
    path = str(tmp_path / "unbound.blend")
    bpy.ops.wm.save_as_mainfile(filepath=path)
    assets.register()
    bpy.ops.wm.open_mainfile(filepath=path)
    mat = bpy.data.materials[name]
    assert not mat.get(assets.UNBOUND)
    assert materials.find_node(mat) is not None


def test_the_operator_registers_the_library_once(addon, tmp_path):
    from oss_material import assets
    _blend()
    libraries = bpy.context.preferences.filepaths.asset_libraries
    before = len(libraries)
    assert bpy.ops.oss.register_asset_library(directory=LIBRARY) == {"FINISHED"}
    assert bpy.ops.oss.register_asset_library(directory=LIBRARY) == {"FINISHED"}
    assert len(libraries) == before + 1
    lib = assets.registered_library(LIBRARY)
    assert lib.name == assets.LIBRARY_NAME
    with pytest.raises(RuntimeError, match="no OSS asset library at .*make assets"):
        bpy.ops.oss.register_asset_library(directory=str(tmp_path))
    bpy.ops.preferences.asset_library_remove(index=list(libraries).index(lib))


if __name__ == "__main__":
    sys.exit(pytest.main([__file__]))
