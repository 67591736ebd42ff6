"""Every display and view of Blender's OCIO config, on every target and
precision: the shader validates with glslangValidator (vk450: and spirv-val),
or oss-glsl refuses the combination with one clear line naming the view and
the target (ES 1.00 cannot sample OCIO's 3D lookup textures and has no array
constructors). On the ES targets oss-glsl writes out the implicit int-to-float
conversions that OCIO's code relies on (ACES 2.0 in OCIO 2.4.0 to 2.5.1)
and changes nothing else: the gles300 code equals the glsl330 code (the same
OCIO text, as desktop GLSL compiles it) but for inserted float() constructors."""

import collections
import difflib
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


_TOKEN = re.compile(r"0[xX][0-9a-fA-F]+|(?:\d+\.\d*|\.\d+|\d+)(?:[eE][+-]?\d+)?[fFuU]?|[A-Za-z_]\w*"
                    r"|<<=|>>=|\+\+|--|<<|>>|<=|>=|==|!=|&&|\|\||\^\^|[-+*/%&|^]=|\S")
_CONVERSIONS = re.compile(r"^// oss-glsl: (\d+) implicit int-to-float conversions", re.M)
_CONSTRUCTORS = {"float", "vec2", "vec3", "vec4"}


def ocio_code(text):
    """The OCIO part of a fragment shader (its comment line on, OCIO's text then
    main()), as GLSL tokens without comments."""
    text = text[text.index("// OpenColorIO "):]
    text = re.sub(r"//[^\n]*|/\*.*?\*/", " ", text, flags=re.S)
    return _TOKEN.findall(text)


def has_array_constructor(tokens):
    """`]` right before `(`: only an array constructor (float[9](...)) does that."""
    return any(a == "]" and b == "(" for a, b in zip(tokens, tokens[1:]))


def export(tmp_path, display, view, target, precision="highp"):
    out = tmp_path / target
    out.mkdir()
    frag = out / "view.frag"
    p = subprocess.run([OSS_GLSL, "--model", "oss", "--target", target, "--precision", precision,
                        "--ocio-display", display, "--ocio-view", view, "-o", str(frag)],
                       capture_output=True, text=True)
    return p, frag, out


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
    p, frag, out = export(tmp_path, display, view, target, precision)
    if p.returncode != 0:
        # Refused: one line naming the view and the target, and nothing written;
        # only ES 1.00 refuses, for a cause that the same view's gles300 code shows.
        lines = p.stderr.strip().splitlines()
        assert p.returncode == 2 and len(lines) == 1 and lines[0].startswith("oss-glsl: error:"), p.stderr
        assert f"view '{view}'" in lines[0] and f"--target {target}" in lines[0], lines[0]
        assert target == "gles100" and "use gles300" in lines[0], lines[0]
        assert not list(out.iterdir())
        es3, es3_frag, _ = export(tmp_path, display, view, "gles300")
        assert es3.returncode == 0, es3.stderr
        es3_text = es3_frag.read_text()
        if "3D lookup texture" in lines[0]:
            assert "uniform sampler3D" in es3_text
        else:
            assert "needs array constructors" in lines[0], lines[0]
            assert has_array_constructor(ocio_code(es3_text))
        return
    text = frag.read_text()
    assert "oss_ocio_display(" in text
    if target == "gles100":
        assert "sampler3D" not in text and not has_array_constructor(ocio_code(text))
    if target in ("gles100", "gles300"):
        # oss-glsl's analysis of OCIO's code followed all of it.
        assert "did not check this code" not in text
    validate(frag, target)
    validate(frag.with_suffix(".vert"), target)


@pytest.mark.parametrize("display,view", display_views())
def test_es_code_is_ocios_code_with_its_conversions_written_out(tmp_path, display, view):
    es3, es3_frag, _ = export(tmp_path, display, view, "gles300")
    desk, desk_frag, _ = export(tmp_path, display, view, "glsl330")
    assert es3.returncode == 0 and desk.returncode == 0, es3.stderr + desk.stderr
    es3_text = es3_frag.read_text()
    assert not _CONVERSIONS.search(desk_frag.read_text())
    m = _CONVERSIONS.search(es3_text)
    count = int(m.group(1)) if m else 0
    # OCIO 2.1's GLSL 1.30 samples with texture2D/texture3D where its ES 3.00
    # calls texture: one function (the sampler's type picks it), not a difference.
    same = {"texture2D": "texture", "texture3D": "texture"}
    a = [same.get(t, t) for t in ocio_code(desk_frag.read_text())]
    b = [same.get(t, t) for t in ocio_code(es3_text)]
    inserted = collections.Counter()
    for tag, i1, i2, j1, j2 in difflib.SequenceMatcher(None, a, b, autojunk=False).get_opcodes():
        if tag == "equal":
            continue
        assert tag == "insert", (tag, a[i1:i2], b[j1:j2])
        assert set(b[j1:j2]) <= _CONSTRUCTORS | {"(", ")"}, b[j1:j2]
        inserted.update(b[j1:j2])
    names = sum(inserted[c] for c in _CONSTRUCTORS)
    assert names == inserted["("] == inserted[")"] == count, (inserted, count)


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
