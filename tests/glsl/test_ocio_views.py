"""Every display and view of Blender's OCIO config, on every target and
precision: the shader validates with glslangValidator (vk450: and spirv-val),
or oss-glsl refuses the combination with one clear line naming the view and
the target (ES 1.00 cannot sample OCIO's 3D lookup textures)."""

import itertools
import os
import re
import subprocess

import pytest
from glslang import validate


OSS_GLSL = os.environ.get("OSS_GLSL", "oss-glsl")
TARGETS = ["gles100", "gles300", "glsl330", "vk450"]
PRECISIONS = ["highp", "mediump"]


def blender_config():
    """The config path oss-glsl uses by default, from its --help (one source)."""
    out = subprocess.run([OSS_GLSL, "--help"], capture_output=True, text=True, check=True).stdout
    return re.search(r"Blender's OCIO config: (\S+)", out).group(1)


CONFIG = blender_config()
pytestmark = pytest.mark.skipif(not os.path.exists(CONFIG), reason=f"Blender's OCIO config {CONFIG} is not installed")


def listed(args, what):
    """The names oss-glsl's error lists ("its displays: a, b" / "its views: a, b")."""
    p = subprocess.run([OSS_GLSL, *args], capture_output=True, text=True)
    assert p.returncode == 2, p.stderr
    return p.stderr.strip().split(f"its {what}: ")[1].split(", ")


def display_views():
    if not os.path.exists(CONFIG):
        return []
    pairs = []
    for d in listed(["--ocio-display", "NoSuchDisplay", "--ocio-view", "Standard"], "displays"):
        for v in listed(["--ocio-display", d, "--ocio-view", "NoSuchView"], "views"):
            pairs.append((d, v))
    return pairs


def test_the_walk_covers_blenders_views():
    views = {v for _, v in display_views()}
    assert {"Standard", "Filmic", "Filmic Log", "Raw", "False Color"} <= views


@pytest.mark.parametrize("display,view,target,precision",
                         [(d, v, t, p) for (d, v), t, p in itertools.product(display_views(), TARGETS, PRECISIONS)])
def test_every_view_validates_or_is_refused(tmp_path, display, view, target, precision):
    frag = tmp_path / "view.frag"
    p = subprocess.run([OSS_GLSL, "--model", "oss", "--target", target, "--precision", precision,
                        "--ocio-display", display, "--ocio-view", view, "-o", str(frag)],
                       capture_output=True, text=True)
    if p.returncode != 0:
        # Refused: one line naming the view and the target, and nothing written.
        lines = p.stderr.strip().splitlines()
        assert p.returncode == 2 and len(lines) == 1 and lines[0].startswith("oss-glsl: error:"), p.stderr
        assert f"view '{view}'" in lines[0] and f"--target {target}" in lines[0], lines[0]
        assert target == "gles100" and "3D lookup texture" in lines[0], lines[0]
        assert not list(tmp_path.iterdir())
        return
    text = frag.read_text()
    assert "oss_ocio_display(" in text
    if target == "gles100":
        assert "sampler3D" not in text
    validate(frag, target)
    validate(tmp_path / "view.vert", target)


@pytest.mark.parametrize("target", ["gles100", "gles300"])
@pytest.mark.parametrize("precision", PRECISIONS)
def test_es_lut_samplers_get_the_shaders_precision(tmp_path, target, precision):
    # ES gives sampler2D a lowp default and sampler3D none; a LUT needs more.
    frag = tmp_path / "v.frag"
    view = "Filmic" if target == "gles300" else "Standard"
    subprocess.run([OSS_GLSL, "--target", target, "--precision", precision, "--ocio-view", view, "-o", str(frag)],
                   check=True, capture_output=True)
    text = frag.read_text()
    for sampler in ("sampler2D", "sampler3D"):
        if f"uniform {sampler}" in text:
            assert f"precision {precision} {sampler};" in text
