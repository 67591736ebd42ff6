"""The add-on inside Blender: registration, the operators' errors, material
slots, presets, light binding and GLSL export. The render-farm case (a saved
.blend rendered by a Blender without the add-on) is in test_scene_edits.py,
for both modes."""

import os
import subprocess

import bpy
import numpy as np
import pytest

import scene_util as su


@pytest.fixture
def addon():
    yield from su.registered_addon(32, 24)


_select = su.select


def test_register_unregister_twenty_times():
    su.build(32, 24)
    mod = su.use_addon()
    for _ in range(20):
        mod.register()
        assert hasattr(bpy.ops.oss, "assign_material") and hasattr(bpy.types.Scene, "oss_light")
        assert "OSS_PT_material" in dir(bpy.types)
        mod.unregister()
        assert not hasattr(bpy.types.Scene, "oss_light")
        assert "OSS_PT_material" not in dir(bpy.types)


def test_the_add_on_knows_exactly_the_cores_models(addon):
    # The menu, the titles and the node builders cover oss.MODELS, no more, no
    # less: each model's module (nodes/<name>.py) builds both modes' graphs.
    import oss
    from oss_material import operators
    from oss_material.nodes import group, registry
    core = set(oss.MODELS)
    assert set(group.TITLES) == set(group.DESCRIPTIONS) == set(registry.MODULES) == core
    for name, module in registry.MODULES.items():
        assert module.__name__.endswith(f".nodes.{name}")
        assert all(callable(registry.builder(name, mode)) for mode in group.MODES)
    assert {item[0] for item in operators.MODEL_ITEMS} == core
    # The menu is the registry's (oss.MODEL_INFO): its titles in its menu order,
    # OSS first (the stored enum index of a saved file keeps its meaning).
    rows = sorted(oss.MODEL_INFO, key=lambda row: row["menu_position"])
    assert operators.MODEL_ITEMS == [(row["name"], row["title"], row["description"]) for row in rows]
    assert [item[0] for item in operators.MODEL_ITEMS] == ["oss", "bssrdf", "brdf"]


def test_the_world_probe_is_made_small_only_for_a_uniform_world():
    # compat.eevee_uniform_world_probe: EEVEE bakes the world's probe in every
    # render; 3.x-4.1 take 64 px for any uniform world, EEVEE Next 128 px for
    # a black one only. A textured world keeps its size, and so does EEVEE
    # Next without a world.
    from oss_material import compat
    smallest = 128 if compat.EEVEE_NEXT else 64
    scene = bpy.data.scenes.new("probe")
    try:
        scene.world = compat.new_world("probe grey", (0.2, 0.3, 0.4))
        before = compat.eevee_world_probe_size(scene)
        assert before > smallest
        assert compat.eevee_uniform_world_probe(scene) == (not compat.EEVEE_NEXT)
        assert compat.eevee_world_probe_size(scene) == (before if compat.EEVEE_NEXT else smallest)
        assert compat.eevee_uniform_world_probe(scene, exact=False)  # a preview's: any uniform world
        assert compat.eevee_world_probe_size(scene) == smallest
        scene.eevee.gi_cubemap_resolution = "512"  # 3.x-4.1's default
        scene.world = compat.new_world("probe black", (0.0, 0.0, 0.0))
        assert compat.eevee_uniform_world_probe(scene)
        assert compat.eevee_world_probe_size(scene) == smallest
        scene.eevee.gi_cubemap_resolution = "512"
        sky = compat.new_world("probe sky", (0.0, 0.0, 0.0))
        compat.enable_nodes(sky)
        background = next(n for n in sky.node_tree.nodes if n.type == "BACKGROUND")
        texture = sky.node_tree.nodes.new("ShaderNodeTexSky")
        sky.node_tree.links.new(texture.outputs["Color"], background.inputs["Color"])
        scene.world = sky
        sky_before = compat.eevee_world_probe_size(scene)
        assert not compat.eevee_uniform_world_probe(scene)
        assert compat.eevee_world_probe_size(scene) == sky_before
        scene.world = None
        assert compat.eevee_uniform_world_probe(scene) == (not compat.EEVEE_NEXT)
    finally:
        bpy.data.scenes.remove(scene)


def test_the_small_probe_and_shadow_pool_render_the_same_pixels(addon, tmp_path):
    # What makes them safe in the tests' scenes: the parity scene (a black
    # world) with OSS under its key light renders the same pixels, bit for
    # bit, with the world probe and EEVEE Next's shadow pool at their defaults
    # and at the sizes the tests use (the smallest probe; 64 MB, set by
    # scene_util.build).
    from oss_material import compat
    scene = bpy.context.scene
    su.assign([bpy.data.objects["Sphere"], bpy.data.objects["Plane"]], model="oss", preset="skin1", mode="scene")

    def render(tag):
        scene.render.engine = su.EEVEE
        scene.render.filepath = str(tmp_path / f"{tag}.exr")
        bpy.ops.render.render(write_still=True)  # not su.render, which sizes the probe itself
        return su.read_combined(scene.render.filepath)

    compat.eevee_shadow_pool(scene, 512)  # EEVEE Next's default
    default = render("default")
    assert compat.eevee_uniform_world_probe(scene)
    compat.eevee_shadow_pool(scene, 64)
    small = render("small")
    hit = small[:, 3] > 0.5
    assert hit.sum() > 200 and small[hit, :3].max() > 0.05  # lit
    np.testing.assert_array_equal(small, default)


def test_enabling_twice_is_a_clear_error(addon):
    with pytest.raises(RuntimeError, match="already registered"):
        addon.register()


def test_assign_skin1_and_its_sockets(addon):
    import oss
    sphere, plane = bpy.data.objects["Sphere"], bpy.data.objects["Plane"]
    _select(sphere, plane)
    assert bpy.ops.oss.assign_material(model="oss", preset="skin1", mode="exact", light="Key") == {"FINISHED"}
    mat = sphere.active_material
    assert mat is plane.active_material
    from oss_material import material as materials
    node = materials.find_node(mat)
    # Names, defaults, ranges and tooltips come from the core's table.
    table = {r["name"]: r for r in oss.param_table()}
    by_identifier = {i.identifier: i for i in su.compat.group_inputs(node.node_tree).values()}
    from oss_material.nodes import group
    group_inputs = {name: by_identifier[i] for name, i in group.group_sockets(node.node_tree).items()}
    assert tuple(su.oss_input(node, "sigma_a").default_value) == pytest.approx((0.032, 0.17, 0.48))
    assert group_inputs["rho_ts"].min_value == table["rho_ts"]["min"]
    assert group_inputs["rho_ts"].max_value == table["rho_ts"]["max"]
    assert table["rho_ts"]["doc"] in group_inputs["rho_ts"].description
    assert "sigma_x" not in group_inputs
    assert materials.bound_light(mat, node).name == "Key"


@pytest.mark.parametrize("kwargs,message", [
    (dict(preset="skin9"), "unknown preset 'skin9'"),
    (dict(mode="exact", light="NoSuchLight"), "'NoSuchLight' does not exist"),
])
def test_assign_errors_are_reports(addon, kwargs, message):
    _select(bpy.data.objects["Sphere"])
    with pytest.raises(RuntimeError, match=message):
        bpy.ops.oss.assign_material(**kwargs)
    assert bpy.data.objects["Sphere"].active_material is None


def test_non_mesh_and_unsupported_light_are_reports(addon):
    _select(bpy.data.objects["Camera"])
    with pytest.raises(RuntimeError, match="meshes only"):
        bpy.ops.oss.assign_material()
    sun = bpy.data.objects.new("Sun", bpy.data.lights.new("Sun", "SUN"))
    bpy.context.scene.collection.objects.link(sun)
    _select(bpy.data.objects["Sphere"])
    with pytest.raises(RuntimeError, match="SUN light"):
        bpy.ops.oss.assign_material(mode="exact", light="Sun")


def test_deleted_light_is_reported(addon):
    _select(bpy.data.objects["Sphere"])
    bpy.ops.oss.assign_material(mode="exact", light="Key")
    bpy.data.objects.remove(bpy.data.objects["Key"])
    with pytest.raises(RuntimeError, match="not driven by a light|does not exist|not a light"):
        bpy.ops.oss.check_material()
    with pytest.raises(RuntimeError, match="no point light"):
        bpy.ops.oss.assign_material(mode="exact")


def test_existing_material_slots_are_kept(addon):
    sphere = bpy.data.objects["Sphere"]
    mine = bpy.data.materials.new("Mine")
    sphere.data.materials.append(mine)
    _select(sphere)
    bpy.ops.oss.assign_material(mode="exact", light="Key")
    assert sphere.material_slots[0].material is mine
    assert sphere.material_slots[1].material.name.startswith("OSS")
    assert all(p.material_index == 1 for p in sphere.data.polygons)
    sphere.active_material_index = 0
    bpy.ops.oss.assign_material(mode="exact", light="Key", replace=True)
    assert len(sphere.material_slots) == 2 and sphere.material_slots[0].material.name.startswith("OSS")
    assert "Mine" in bpy.data.materials


def test_out_of_range_socket_is_reported(addon):
    _select(bpy.data.objects["Sphere"])
    bpy.ops.oss.assign_material(mode="exact", light="Key")
    from oss_material import material as materials
    node = materials.find_node(bpy.data.objects["Sphere"].active_material)
    su.oss_input(node, "ward_variant").default_value = 1.5  # inside the socket's [0, 2], not a choice
    with pytest.raises(RuntimeError, match="'ward_variant' = 1.5"):
        bpy.ops.oss.check_material()
    su.oss_input(node, "ward_variant").default_value = 0.0
    su.oss_input(node, "alpha_x").default_value = 5.0  # typed past the socket's maximum
    value = su.oss_input(node, "alpha_x").default_value
    if value > 1.0:  # not clamped by Blender: the check names it
        with pytest.raises(RuntimeError, match="'alpha_x'"):
            bpy.ops.oss.check_material()
    else:
        assert value == 1.0
        assert bpy.ops.oss.check_material() == {"FINISHED"}


def test_apply_preset_and_set_light(addon):
    _select(bpy.data.objects["Sphere"])
    bpy.ops.oss.assign_material(mode="exact", light="Key", preset="skin1")
    bpy.ops.oss.apply_preset(preset="marble")
    from oss_material import material as materials
    node = materials.find_node(bpy.data.objects["Sphere"].active_material)
    assert tuple(su.oss_input(node, "sigma_s").default_value) == pytest.approx((2.19, 2.62, 3.00))
    with pytest.raises(RuntimeError, match="unknown preset"):
        bpy.ops.oss.apply_preset(preset="nope")
    key2 = bpy.data.objects.new("Key2", bpy.data.lights.new("Key2", "POINT"))
    bpy.context.scene.collection.objects.link(key2)
    bpy.ops.oss.set_light(light="Key2")
    assert materials.bound_light(node.id_data and bpy.data.objects["Sphere"].active_material, node).name == "Key2"


def test_undo_restores_the_scene(addon):
    if bpy.app.background:
        pytest.skip("undo needs a window: this test runs in the Xvfb session (blender.addon_undo)")
    _select(bpy.data.objects["Sphere"])
    bpy.ops.ed.undo_push(message="scene built")
    materials_before = len(bpy.data.materials)
    # The third positional argument pushes an undo step, as a click in the UI does.
    assert bpy.ops.oss.assign_material("EXEC_DEFAULT", True, mode="exact", light="Key") == {"FINISHED"}
    assert bpy.data.objects["Sphere"].active_material is not None
    bpy.ops.ed.undo()
    assert bpy.data.objects["Sphere"].active_material is None
    assert len(bpy.data.materials) == materials_before


def test_export_glsl_validates(addon, tmp_path):
    _select(bpy.data.objects["Sphere"])
    bpy.ops.oss.assign_material(mode="exact", light="Key", preset="skin1")
    path = str(tmp_path / "skin.frag")
    assert bpy.ops.oss.export_glsl(filepath=path, target="gles300") == {"FINISHED"}
    for p in (path, str(tmp_path / "skin.vert")):
        r = subprocess.run(["glslangValidator", p], capture_output=True, text=True)
        assert r.returncode == 0, r.stdout
    text = open(path).read()
    assert "oss_OSS_skin1_oss_exact_f_d" in text  # the material name "OSS skin1 (oss, exact)", sanitised
    with pytest.raises(RuntimeError, match="Export GLSL"):
        bpy.ops.oss.export_glsl(filepath=str(tmp_path / "no" / "such" / "dir" / "x.frag"))
    assert sorted(os.listdir(tmp_path)) == ["skin.frag", "skin.vert"]


def test_missing_native_module_is_one_clear_message(tmp_path):
    # A Blender that has the add-on's sources but not its native module.
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    code = (f"import sys; sys.path.insert(0, {su.ADDON_DIR!r}); import oss_material; "
            "oss_material.register()")
    r = subprocess.run([bpy.app.binary_path, "-b", "--factory-startup", "--python-exit-code", "1",
                        "--python-expr", code], capture_output=True, text=True, env=env, timeout=120)
    assert r.returncode != 0
    out = r.stdout + r.stderr
    assert "ImportError: OSS Material needs its native module 'oss' built for this Blender's Python 3." in out
    assert "make addon" in out


def test_panel_draws_in_the_material_properties(addon):
    if bpy.app.background:
        pytest.skip("drawing needs a window: this test runs in the Xvfb session (blender.addon_undo)")
    _select(bpy.data.objects["Sphere"])
    bpy.ops.oss.assign_material(mode="exact", light="Key")
    drawn = []
    panel = bpy.types.OSS_PT_material
    original = panel.draw

    def spy(self, context):
        original(self, context)
        drawn.append(context.material.name if context.material else None)
    panel.draw = spy
    try:
        window = bpy.context.window_manager.windows[0]
        area = next(a for a in window.screen.areas if a.type == "PROPERTIES")
        area.spaces[0].context = "MATERIAL"
        area.tag_redraw()
        bpy.ops.wm.redraw_timer(type="DRAW_WIN_SWAP", iterations=1)
    finally:
        panel.draw = original
    assert drawn and drawn[-1].startswith("OSS")
