"""The scene-lit material as an artist edits the scene: lights added, moved,
re-coloured and deleted change the next render with no operator; unusable
lights are skipped and named; one scene built in metres and in centimetres
renders the same; a saved .blend renders the same without the add-on."""

import os
import subprocess

import bpy
import numpy as np
import pytest

import scene_util as su

ENGINES = su.ENGINES


def _hard_shadows(scene, key):
    key.data.shadow_soft_size = 0.0
    su.compat.eevee_hard_shadows(scene)
    scene.cycles.light_sampling_threshold = 0.0


@pytest.fixture
def addon():
    yield from su.registered_world(48, 36, prepare=_hard_shadows)


_assign = su.assign_world


def _render(world, engine, path):
    return su.read_combined(su.render(world["scene"], engine, path))[:, :3]


@pytest.mark.parametrize("engine", ENGINES)
def test_light_edits_change_the_next_render(addon, engine, tmp_path):
    _assign(addon, model="oss", preset="skin1")
    base = _render(addon, engine, str(tmp_path / "base.exr"))
    fill = bpy.data.objects.new("Fill", bpy.data.lights.new("Fill", "POINT"))
    fill.data.energy, fill.data.shadow_soft_size = 500.0, 0.0
    fill.location = (-2.0, -2.0, 2.0)
    addon["scene"].collection.objects.link(fill)
    added = _render(addon, engine, str(tmp_path / "added.exr"))
    assert added.sum() > base.sum() * 1.05  # a second light adds light
    fill.data.color = (1.0, 0.0, 0.0)
    red = _render(addon, engine, str(tmp_path / "red.exr"))
    assert red[:, 0].sum() > red[:, 2].sum() * 1.05 and red[:, 1].sum() < added[:, 1].sum()
    fill.location = (2.0, -2.0, 0.5)
    moved = _render(addon, engine, str(tmp_path / "moved.exr"))
    assert np.abs(moved - red).max() > 1e-2
    bpy.data.objects.remove(fill)
    back = _render(addon, engine, str(tmp_path / "back.exr"))
    np.testing.assert_allclose(back, base, rtol=1e-5, atol=1e-7)  # deleted: as before


@pytest.mark.parametrize("engine", ENGINES)
def test_unusable_lights_are_skipped_and_named(addon, engine, tmp_path):
    _assign(addon, model="oss", preset="skin1")
    good = _render(addon, engine, str(tmp_path / "good.exr"))
    bad = []
    for name, energy, color in (("Negative", -500.0, (1.0, 1.0, 1.0)), ("NaN power", float("nan"), (1.0, 1.0, 1.0)),
                                ("NaN colour", 500.0, (float("nan"), 1.0, 1.0))):
        obj = bpy.data.objects.new(name, bpy.data.lights.new(name, "POINT"))
        obj.data.energy, obj.data.color = energy, color
        obj.location = (-1.0, -2.0, 2.0)
        addon["scene"].collection.objects.link(obj)
        bad.append(obj)
    with pytest.raises(RuntimeError) as info:
        bpy.ops.oss.check_material()
    for obj in bad:
        assert f"light '{obj.name}'" in str(info.value)
    px = _render(addon, engine, str(tmp_path / "bad.exr"))
    assert np.all(np.isfinite(px)) and np.all(px >= 0.0)
    np.testing.assert_allclose(px, good, rtol=1e-5, atol=1e-7)  # skipped, not clamped
    assert not any(o.hide_render for o in bad)  # the user's scene is as it was


def _scale_scene(world, factor):
    """The same scene built in other units: every position and size times
    `factor`, the unit scale divided by it, and point-light powers times
    factor^2 (Blender's falloff is in its own units)."""
    scene = world["scene"]
    for obj in scene.objects:
        obj.location = obj.location * factor
        if obj.type == "MESH":
            obj.scale = obj.scale * factor
        elif obj.type == "LIGHT" and obj.data.type != "SUN":
            obj.data.energy *= factor * factor
            obj.data.shadow_buffer_clip_start *= factor
        elif obj.type == "CAMERA":
            obj.data.clip_start *= factor
            obj.data.clip_end *= factor
    scene.unit_settings.scale_length /= factor
    bpy.context.view_layer.update()


@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("mode", ["scene", "exact"])
def test_metres_and_centimetres_render_the_same(addon, engine, mode, tmp_path):
    from oss_material import material as materials
    sphere = addon["objects"][0]
    # Cycles: light through a thin shell (thickness in scene units), so that
    # the mm conversion of the thickness shows. EEVEE draws that light through
    # hashed shadow maps, noisy at one sample: it renders the opaque sphere.
    t = 0.003 if engine == "CYCLES" else 0.0
    attr = sphere.data.attributes.new(materials.THICKNESS_ATTRIBUTE, "FLOAT_COLOR", "POINT")
    attr.data.foreach_set("color", [t, t, t, 1.0] * len(sphere.data.vertices))
    if t:
        addon["key"].location = (0.5, 2.5, 1.5)  # behind the shell
    mat = _assign(addon, model="oss", preset="skin1", mode=mode, light="Key")
    node = materials.find_node(mat)
    if mode == "exact" or engine == su.EEVEE:
        # The Ward lobe has no length in it, but EEVEE draws a point light's
        # highlight with a minimum light size in Blender units (measured: the
        # highlight of the centimetre scene is up to 2x dimmer); and the
        # exact mode's lobe is unit-free as well, only dL is not.
        su.oss_input(node, "rho_s").default_value = 0.0
    if engine == su.EEVEE:
        # EEVEE's shadow-map texels and biases are in Blender units: shadow
        # edges differ (1.5% of the pixels on 3.4) and, on 5.2, scattered
        # pixels of the centimetre scene's lit side go black with any
        # material. The material's units are what this test is about.
        addon["key"].data.use_shadow = False
    metres = _render(addon, engine, str(tmp_path / "m.exr"))
    assert su.oss_input(node, "mm_per_unit").default_value == pytest.approx(1000.0)
    _scale_scene(addon, 100.0)
    # The thickness a bake measures is in scene units: 100 times larger.
    attr.data.foreach_set("color", [100 * t, 100 * t, 100 * t, 1.0] * len(sphere.data.vertices))
    if mode == "exact":
        addon["key"].data.energy /= 1e4  # the exact mode's L is power * L_per_W, with no falloff
    centimetres = _render(addon, engine, str(tmp_path / "cm.exr"))
    assert su.oss_input(node, "mm_per_unit").default_value == pytest.approx(10.0)
    assert metres.max() > 0.05
    # Same pixels to float precision of the scaled geometry (positions are
    # 100x).
    # EEVEE Next rounds each closure's light to 6 or 5 bits (compat.light_rounding)
    # and sizes its point lights in Blender units, so the two lights differ
    # slightly and their roundings by up to two steps (4 x light_rounding; at
    # 2e-3, 22% of the pixels differed on 4.3, by 0.99 to 1.019; at one step
    # 5.3% did on 5.2).
    rtol = np.maximum(2e-3, 4.0 * np.array(su.compat.light_rounding(engine)))
    close = np.all(np.abs(centimetres - metres) <= rtol * np.abs(metres) + 2e-4, axis=1)
    # EEVEE: up to 0.2% (3 pixels here) where a silhouette's rasterisation
    # moves with the scaled positions (1 pixel measured on 4.3, 0 on 3.4, 5.2).
    allowed = 0 if engine == su.CYCLES else int(0.002 * close.size)
    assert (~close).sum() <= allowed, f"{int((~close).sum())} of {close.size} pixels differ"


@pytest.mark.parametrize("mode", ["scene", "exact"])
def test_saved_blend_renders_the_same_without_the_addon(addon, mode, tmp_path):
    from oss_material import material as materials
    sphere = addon["objects"][0]
    attr = sphere.data.attributes.new(materials.THICKNESS_ATTRIBUTE, "FLOAT_COLOR", "POINT")
    attr.data.foreach_set("color", [0.004, 0.004, 0.004, 1.0] * len(sphere.data.vertices))
    _assign(addon, model="oss", preset="skin1", mode=mode, light="Key")
    scene = addon["scene"]
    scene.unit_settings.scale_length = 0.5  # the driver must survive too
    here = su.read_combined(su.render(scene, "CYCLES", str(tmp_path / "here.exr")))
    blend = str(tmp_path / "farm.blend")
    bpy.ops.wm.save_as_mainfile(filepath=blend, copy=True)
    # A fresh Blender: factory settings, no add-on, no native module on the path.
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    out = str(tmp_path / "farm.exr")
    r = subprocess.run([bpy.app.binary_path, "-b", "--factory-startup", blend, "--python-exit-code", "1",
                        "--python-expr",
                        f"import bpy, sys; assert 'oss' not in sys.modules; "
                        f"bpy.context.scene.render.filepath = {out!r}; bpy.ops.render.render(write_still=True)"],
                       capture_output=True, text=True, env=env, timeout=300)
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    farm = su.read_combined(out)
    assert np.max(here[:, :3]) > 0.05  # lit, not black
    # Identical to float rounding: two Cycles processes under load differ in a
    # few pixels by one ulp (seen: 7.5e-9 at 0.1), so 1e-6 relative, no more.
    np.testing.assert_allclose(farm, here, rtol=1e-6, atol=0.0)


@pytest.mark.parametrize("engine", ENGINES)
def test_the_world_lights_the_material(addon, engine, tmp_path):
    scene = addon["scene"]
    addon["key"].hide_render = True
    su.compat.set_world_color(scene.world, (0.5, 0.5, 0.5))  # a uniform grey sky of radiance 0.5
    scene.cycles.samples = 64
    _assign(addon, model="brdf", preset="marble")
    from oss_material import material as materials
    node = materials.find_node(addon["objects"][0].active_material)
    su.oss_input(node, "rho_s").default_value = 0.0
    px = su.read_combined(su.render(scene, engine, str(tmp_path / "world.exr")))
    import oss
    albedo = np.array(oss.BrdfModel(oss.Material("marble")).albedo)
    # The sphere's top faces the sky: Lambert under a uniform sky of radiance
    # 0.5 gives albedo * 0.5 where the whole hemisphere is sky; the floor
    # hides part of it lower down, so the brightest pixels are compared.
    top = np.sort(px[px[:, 3] > 0.5, 0])[-20:].mean()
    assert top == pytest.approx(albedo[0] * 0.5, rel=0.1), (top, albedo[0] * 0.5)


@pytest.mark.parametrize("engine", ENGINES)
def test_values_out_of_range_never_make_negative_light(addon, engine, tmp_path):
    mat = _assign(addon, model="oss", preset="skin1")
    from oss_material import material as materials
    node = materials.find_node(mat)
    for name, value in (("rho_d", -2.0), ("rho_ts", -1.0), ("rho_s", -0.5)):
        linked = mat.node_tree.nodes.new("ShaderNodeValue")  # a linked value: no socket range stops it
        linked.outputs[0].default_value = value
        mat.node_tree.links.new(linked.outputs[0], su.oss_input(node, name))
    px = su.read_combined(su.render(addon["scene"], engine, str(tmp_path / "neg.exr")))
    assert np.all(np.isfinite(px)) and np.all(px[:, :3] >= 0.0)


@pytest.mark.parametrize("engine", ENGINES)
def test_an_area_light_lights_the_material(addon, engine, tmp_path):
    _assign(addon, model="oss", preset="skin1")
    key = addon["key"]
    key.hide_render = True
    area = bpy.data.objects.new("Area", bpy.data.lights.new("Area", "AREA"))
    area.data.energy, area.data.size = 800.0, 0.5
    area.location = (1.5, -1.0, 2.5)  # where the key light was, facing down
    addon["scene"].collection.objects.link(area)
    addon["scene"].cycles.samples = 16
    lit = su.read_combined(su.render(addon["scene"], engine, str(tmp_path / "area.exr")))
    assert np.all(np.isfinite(lit)) and np.all(lit[:, :3] >= 0.0)
    assert lit[lit[:, 3] > 0.5, :3].mean() > 0.01  # Blender's own area light, in its light loop


def test_switching_the_mode_keeps_the_values(addon, tmp_path):
    from oss_material import material as materials
    scene = addon["scene"]
    mat = _assign(addon, model="oss", preset="marble")
    node = materials.find_node(mat)
    su.oss_input(node, "rho_d").default_value = 0.7  # the artist's edit, shared by both modes
    fresh = {}
    for mode in ("exact", "scene"):
        other = materials.new_material(__import__("oss"), "oss", "marble", addon["key"], mode=mode, scene=scene)
        su.oss_input(materials.find_node(other), "rho_d").default_value = 0.7
        for o in addon["objects"]:
            o.active_material = other
        fresh[mode] = su.read_combined(su.render(scene, "CYCLES", str(tmp_path / f"fresh_{mode}.exr")))
    for o in addon["objects"]:
        o.active_material = mat
    for mode in ("exact", "scene"):
        assert bpy.ops.oss.set_mode(mode=mode, light="Key") == {"FINISHED"}
        node = materials.find_node(mat)
        from oss_material.nodes import group as groups
        assert groups.group_mode(node.node_tree) == mode
        assert su.oss_input(node, "rho_d").default_value == pytest.approx(0.7)
        switched = su.read_combined(su.render(scene, "CYCLES", str(tmp_path / f"switched_{mode}.exr")))
        np.testing.assert_allclose(switched, fresh[mode], rtol=1e-6, atol=1e-9)
    addon["key"].data.type = "SUN"
    with pytest.raises(RuntimeError, match="POINT light"):
        bpy.ops.oss.set_mode(mode="exact", light="Key")
