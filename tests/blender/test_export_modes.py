"""Export GLSL follows the material's mode: a scene-lit material exports the
light loop (lights=N), an exact-mode one the single key light shader; the
unit scale and the OCIO view reach the export; a failed export leaves the
earlier files intact; Export GLSL and Save Preset File write into a FIFO or
a character device and through a symlink, never replacing them. And the exact mode's driven key light: a negative or
NaN power or a NaN colour renders as 0 (never NaN or negative) in EEVEE and
Cycles, and Check names the light."""

import json
import math
import os
import re
import resource
import signal
import stat
import subprocess
import sys

import bpy
import numpy as np
import pytest

import scene_util as su

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir))
from special_files import fifo_with_reader, private_device, symlink_to_file  # noqa: E402  (tests/special_files.py)

MODELS = ["brdf", "bssrdf", "oss"]
TARGETS = ["gles300", "gles100", "vk450"]
ENGINES = su.ENGINES


@pytest.fixture
def addon():
    yield from su.registered_world(32, 24)


_assign = su.assign_world


def _validate(path, target):
    """As tests/glsl/test_generated.py: vk450 through glslangValidator -V and spirv-val."""
    if target == "vk450":
        spv = path + ".spv"
        r = subprocess.run(["glslangValidator", "-V", "-o", spv, path], capture_output=True, text=True)
        assert r.returncode == 0, r.stdout + r.stderr
        v = subprocess.run(["spirv-val", spv], capture_output=True, text=True)
        assert v.returncode == 0, v.stdout + v.stderr
        os.remove(spv)
    else:
        r = subprocess.run(["glslangValidator", path], capture_output=True, text=True)
        assert r.returncode == 0, r.stdout + r.stderr


def _read(path):
    with open(path, "rb") as f:
        return f.read()


def _generated(mat, **kwargs):
    """What the core's generator gives for the material's values."""
    import oss
    from oss_material import export, material as materials
    model, values = export.material_of(oss, materials.find_node(mat))
    return oss.generate_glsl(model, values, name=mat.name, **kwargs)


# -- export follows the mode -------------------------------------------------------

@pytest.mark.parametrize("target", TARGETS)
@pytest.mark.parametrize("model", MODELS)
def test_scene_mode_exports_the_light_loop(addon, tmp_path, model, target):
    mat = _assign(addon, model=model, preset="skin1")  # the default mode: scene lights
    path = str(tmp_path / "lit.frag")
    assert bpy.ops.oss.export_glsl(filepath=path, target=target, lights=6) == {"FINISHED"}
    text = _read(path).decode()
    assert "oss_light_count" in text and "#define OSS_MAX_LIGHTS 6" in text
    assert "oss_light_color[OSS_MAX_LIGHTS]" in text and "oss_light_L" not in text
    assert f"node_oss_{model}_lit" in text
    # The material's values read in its mode, exactly what the generator gives.
    assert text == _generated(mat, target=target, lights=6)["fragment"]
    for p in (path, str(tmp_path / "lit.vert")):
        _validate(p, target)
    assert sorted(os.listdir(tmp_path)) == ["lit.frag", "lit.vert"]


def test_scene_mode_default_is_four_lights(addon, tmp_path):
    import oss
    from oss_material import export, material as materials
    mat = _assign(addon, model="oss", preset="skin1")
    path = str(tmp_path / "lit.frag")
    assert bpy.ops.oss.export_glsl(filepath=path) == {"FINISHED"}
    assert "#define OSS_MAX_LIGHTS 4" in _read(path).decode()
    for n in (0, 17):  # outside the property's 1..16: Blender clamps it
        assert bpy.ops.oss.export_glsl(filepath=path, lights=n) == {"FINISHED"}
        assert f"#define OSS_MAX_LIGHTS {min(max(n, 1), 16)}" in _read(path).decode()
    with pytest.raises(ValueError, match="lights = 0 is out of range for a scene-lit material"):
        export.export(oss, materials.find_node(mat), path, lights=0)  # the Python API names it


@pytest.mark.parametrize("model", MODELS)
def test_exact_mode_exports_the_key_light_shader(addon, tmp_path, model):
    mat = _assign(addon, model=model, preset="skin1", mode="exact", light="Key")
    path = str(tmp_path / "exact.frag")
    assert bpy.ops.oss.export_glsl(filepath=path, target="gles300", lights=6) == {"FINISHED"}
    text = _read(path).decode()
    assert "oss_light_count" not in text and "OSS_MAX_LIGHTS" not in text and "oss_light_L" in text
    assert text == _generated(mat, target="gles300", lights=0)["fragment"]
    for p in (path, str(tmp_path / "exact.vert")):
        _validate(p, "gles300")


@pytest.mark.parametrize("mode", ["scene", "exact"])
def test_unit_scale_reaches_the_export(addon, tmp_path, mode):
    import oss
    from oss_material import export, material as materials
    mat = _assign(addon, model="oss", preset="skin1", mode=mode, light="Key")
    addon["scene"].unit_settings.scale_length = 0.01  # centimetres: mm_per_unit = 10, through the driver
    bpy.context.view_layer.update()
    node = materials.find_node(mat)
    assert su.oss_input(node, "mm_per_unit").default_value == pytest.approx(10.0)
    path = str(tmp_path / "cm.frag")
    assert bpy.ops.oss.export_glsl(filepath=path, target="gles300") == {"FINISHED"}
    model, values = export.material_of(oss, node)
    assert values.mm_per_unit == pytest.approx(10.0)
    lights = 4 if mode == "scene" else 0
    text = _read(path).decode()
    assert text == oss.generate_glsl(model, values, target="gles300", lights=lights, name=mat.name)["fragment"]
    values.mm_per_unit = 1000.0  # the metre scene's value gives another shader
    assert text != oss.generate_glsl(model, values, target="gles300", lights=lights, name=mat.name)["fragment"]


def _export_view(world, tmp_path, view):
    mat = _assign(world, model="oss", preset="skin1")
    world["scene"].view_settings.view_transform = view
    path = str(tmp_path / f"{view}.frag")
    assert bpy.ops.oss.export_glsl(filepath=path, target="gles300", ocio=True, lights=3) == {"FINISHED"}
    return mat, path


def _check_textures(path, want):
    """The view's lookup textures beside the shader, with their manifest,
    exactly when the view samples any: which views do depends on Blender's
    OCIO config, not on the export (3.4's Standard reads the sRGB curve from
    a 1D LUT file, 4.x's computes it and needs no texture; Filmic has a 3D
    LUT in every supported Blender)."""
    manifest = path + ".textures.json"
    if not want["textures"]:
        assert not os.path.lexists(manifest)
        return
    for t in want["textures"]:
        assert _read(f"{path}.{t['sampler']}.f32") == bytes(t["values"])
    with open(manifest, encoding="utf-8") as f:
        listed = json.load(f)["textures"]
    assert [e["sampler"] for e in listed] == [t["sampler"] for t in want["textures"]]
    for entry, t in zip(listed, want["textures"]):
        assert entry["file"] == os.path.basename(f"{path}.{t['sampler']}.f32")
        for key in ("width", "height", "depth", "channels", "interpolation"):
            assert entry[key] == t[key], key


def test_ocio_view_in_scene_mode(addon, tmp_path):
    texts, textures = {}, {}
    for view in ("Standard", "Filmic"):
        mat, path = _export_view(addon, tmp_path, view)
        text = _read(path).decode()
        want = _generated(mat, target="gles300", lights=3, ocio_view=view)
        assert text == want["fragment"] and "oss_ocio_display(" in text
        assert "oss_light_count" in text and "#define OSS_MAX_LIGHTS 3" in text
        _check_textures(path, want)
        texts[view], textures[view] = text, want["textures"]
    assert texts["Standard"] != texts["Filmic"]  # the scene's view, not a fixed one
    assert any(t["depth"] > 0 for t in textures["Filmic"])  # a view with a texture, so the files were checked
    for p in (str(tmp_path / "Standard.frag"), str(tmp_path / "Standard.vert")):
        _validate(p, "gles300")


def _views():
    """The views of the OCIO config's default display (the generator's error lists them)."""
    import oss
    with pytest.raises(RuntimeError, match="its views: ") as info:
        oss.generate_glsl("oss", oss.Material("skin1"), ocio_view="NoSuchView")
    return str(info.value).split("its views: ", 1)[1].split(", ")


@pytest.mark.parametrize("target", ["gles300", "glsl330", "vk450"])
def test_every_view_samples_what_its_manifest_describes(addon, tmp_path, target):
    """Each lookup texture the shader declares is in the manifest, as the kind
    it samples: a 3D LUT (depth > 0) a sampler3D, every other one a sampler2D
    of width x height, never a sampler1D (OCIO 2.3 and later would write
    Blender 5.x's ACES 2.0 tables as 1D textures, which the manifest cannot
    describe and GLSL ES lacks)."""
    mat = _assign(addon, model="oss", preset="skin1")
    views = _views()
    assert {"Standard", "Filmic"} <= set(views)
    for i, view in enumerate(views):
        addon["scene"].view_settings.view_transform = view
        path = str(tmp_path / f"view{i}.frag")
        assert bpy.ops.oss.export_glsl(filepath=path, target=target, ocio=True, lights=2) == {"FINISHED"}
        text = _read(path).decode()
        declared = dict((name, kind) for kind, name in re.findall(r"\buniform\s+(sampler\w+)\s+(\w+)\s*;", text))
        want = _generated(mat, target=target, lights=2, ocio_view=view)
        _check_textures(path, want)
        samplers = {t["sampler"]: "sampler3D" if t["depth"] > 0 else "sampler2D" for t in want["textures"]}
        assert declared == samplers, view


def test_ocio_view_with_a_3d_lut_validates(addon, tmp_path):
    _, path = _export_view(addon, tmp_path, "Filmic")
    _validate(path, "gles300")


def _fill_disk(tmp_path):
    """Writes past 4 KiB fail as on a full disk (EFBIG): RLIMIT_FSIZE, with
    SIGXFSZ ignored. The shader is larger; pytest's capture file of one test
    is not."""
    soft, hard = resource.getrlimit(resource.RLIMIT_FSIZE)
    handler = signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    resource.setrlimit(resource.RLIMIT_FSIZE, (4096, hard))

    def undo():
        resource.setrlimit(resource.RLIMIT_FSIZE, (soft, hard))
        signal.signal(signal.SIGXFSZ, handler)
    return undo


def _lock_folder(tmp_path):
    if os.geteuid() == 0:
        pytest.skip("root writes into a read-only folder; the 'full disk' and 'file in the way' cases "
                    "fail the same export as root")
    os.chmod(tmp_path, 0o555)
    return lambda: os.chmod(tmp_path, 0o755)


def _block_texture(tmp_path):
    """The OCIO lookup textures' file names are taken by folders: their
    rename fails after the new .frag and .vert were renamed into place."""
    mat = bpy.context.object.active_material
    view = bpy.context.scene.view_settings.view_transform
    textures = _generated(mat, target="gles300", lights=8, ocio_view=view)["textures"]
    assert textures, f"view {view!r} has no lookup texture to block"
    for t in textures:
        folder = tmp_path / f"skin.frag.{t['sampler']}.f32"
        folder.mkdir()
        (folder / "keep").write_text("not empty")
    return lambda: None


@pytest.mark.parametrize("failure", ["unwritable folder", "full disk", "file in the way"])
def test_failed_export_leaves_earlier_files_intact(addon, tmp_path, failure):
    _assign(addon, model="oss", preset="skin1")
    path = str(tmp_path / "skin.frag")
    assert bpy.ops.oss.export_glsl(filepath=path, target="gles300", lights=4) == {"FINISHED"}
    before = {name: _read(str(tmp_path / name)) for name in os.listdir(tmp_path)}
    assert sorted(before) == ["skin.frag", "skin.vert"] and len(before["skin.frag"]) > 4096
    # The failing export appends the view transform: Filmic, which samples
    # lookup textures in every supported Blender (4.x's Standard has none).
    addon["scene"].view_settings.view_transform = "Filmic"
    undo = {"unwritable folder": _lock_folder, "full disk": _fill_disk, "file in the way": _block_texture}[failure](
        tmp_path)
    try:
        # A different shader (more lights, the view transform, its textures): it would change every file.
        with pytest.raises(RuntimeError, match="Export GLSL"):
            bpy.ops.oss.export_glsl(filepath=path, target="gles300", lights=8, ocio=True)
    finally:
        undo()
    after = {name: _read(str(tmp_path / name)) for name in os.listdir(tmp_path) if (tmp_path / name).is_file()}
    assert after == before  # the earlier files, byte for byte, and no temporary or new file


# -- the operators' files go through the core's writer (issue 25, class 1) ----------

# Each operator writing one file at path: Export GLSL's snippet is one file.
OPERATORS = {
    "export_glsl": (lambda path: bpy.ops.oss.export_glsl(filepath=path, snippet=True), b"node_oss"),
    "save_preset_file": (lambda path: bpy.ops.oss.save_preset_file(filepath=path), b'"format": "oss-preset"'),
}


@pytest.mark.parametrize("operator", sorted(OPERATORS))
@pytest.mark.parametrize("kind", ["fifo", "null device", "symlink"])
def test_the_operators_write_into_what_stands_at_the_path(addon, tmp_path, operator, kind):
    _assign(addon, model="oss", preset="skin1")
    run, content = OPERATORS[operator]
    if kind == "fifo":
        path = tmp_path / "pipe"
        received = fifo_with_reader(path)
    elif kind == "null device":
        path = private_device(tmp_path, "null", 3)
    else:
        path, target = symlink_to_file(tmp_path, "link")
    assert run(str(path)) == {"FINISHED"}
    if kind == "fifo":
        assert content in received() and stat.S_ISFIFO(os.lstat(path).st_mode)
    elif kind == "null device":
        assert stat.S_ISCHR(os.lstat(path).st_mode)
    else:
        assert path.is_symlink() and os.readlink(path) == os.path.join("real", "link")
        assert content in target.read_bytes()
        assert sorted(p.name for p in (tmp_path / "real").iterdir()) == ["link"]
    assert sorted(p.name for p in tmp_path.iterdir()) == {"fifo": ["pipe"], "null device": ["null"],
                                                          "symlink": ["link", "real"]}[kind]


# -- the exact mode's key light: bad values render as 0 ------------------------------

def _render(world, engine, path):
    return su.read_combined(su.render(world["scene"], engine, path))


@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("model", MODELS)
def test_bad_key_light_renders_finite_and_non_negative(addon, tmp_path, model, engine):
    key = addon["key"]
    _assign(addon, model=model, preset="skin1", mode="exact", light="Key")
    power, colour = key.data.energy, tuple(key.data.color)
    good = _render(addon, engine, str(tmp_path / "good.exr"))
    hit = good[:, 3] > 0.5
    assert hit.sum() > 200 and good[hit, :3].max() > 1e-3  # lit (the scaled BSSRDF of skin1 is dim)

    def render_with(tag, energy, color):
        key.data.energy, key.data.color = energy, color
        px = _render(addon, engine, str(tmp_path / f"{tag}.exr"))
        key.data.energy, key.data.color = power, colour
        return px[:, :3]

    zero_power = render_with("zero_power", 0.0, colour)
    zero_red = render_with("zero_red", power, (0.0, *colour[1:]))
    for tag, energy, color, clamped in (("negative_power", -500.0, colour, zero_power),
                                        ("nan_power", math.nan, colour, zero_power),
                                        ("nan_colour", power, (math.nan, *colour[1:]), zero_red)):
        px = render_with(tag, energy, color)
        assert np.all(np.isfinite(px)) and np.all(px >= 0.0), f"{tag}: non-finite or negative pixels"
        # Clamped to 0, not dropped: the same pixels as the light with the value 0.
        np.testing.assert_allclose(px, clamped, rtol=1e-6, atol=1e-7, err_msg=tag)
    assert np.abs(zero_red - good[:, :3]).max() > 0.1 * good[:, :3].max()  # the red channel was lit


@pytest.mark.parametrize("energy,color,message", [
    (-500.0, (1.0, 0.9, 0.8), "light 'Key' has power -500: expected a finite value >= 0"),
    (math.nan, (1.0, 0.9, 0.8), "light 'Key' has power nan: expected a finite value >= 0"),
    (1000.0, (math.nan, 0.9, 0.8), r"light 'Key' has colour \(nan, [0-9.]+, [0-9.]+\): expected finite values >= 0"),
])
def test_check_names_a_bad_key_light(addon, energy, color, message):
    _assign(addon, model="oss", preset="skin1", mode="exact", light="Key")
    assert bpy.ops.oss.check_material() == {"FINISHED"}
    key = addon["key"]
    key.data.energy, key.data.color = energy, color
    with pytest.raises(RuntimeError, match=message):
        bpy.ops.oss.check_material()
    with pytest.raises(RuntimeError, match=message):  # and a bad light is not bound
        bpy.ops.oss.set_light(light="Key")
    key.data.energy, key.data.color = 1000.0, (1.0, 0.9, 0.8)
    assert bpy.ops.oss.check_material() == {"FINISHED"}
