"""oss-glsl --library: the twelve mixed materials of library12.txt in one
shader validate with glslangValidator on every target (GLES 1.00 and 3.00,
desktop 3.30, Vulkan 4.50 with spirv-val), both precisions, the exact mode
(point and directional key light) and the scene-lit mode, and as a snippet
inside a host shader; no global variant macro is defined; look-alike names
are numbered, or refused with --refuse-clashes naming both materials; the
list file's errors name the file and line. (test_gles_library.cpp runs the
same library on EGL against the core.)"""

import itertools
import os
import pathlib
import re
import subprocess

import pytest
from glslang import validate

OSS_GLSL = os.environ.get("OSS_GLSL", "oss-glsl")
HERE = pathlib.Path(__file__).parent
TWELVE = HERE / "library12.txt"
TARGETS = ["gles100", "gles300", "glsl330", "vk450"]


def run(*args, check=True):
    p = subprocess.run([OSS_GLSL, *args], capture_output=True, text=True)
    if check and p.returncode != 0:
        raise AssertionError(f"oss-glsl {' '.join(args)} failed: {p.stderr}")
    return p


@pytest.mark.parametrize("target,precision,mode", list(itertools.product(
    TARGETS, ["highp", "mediump"], [["--light", "point"], ["--light", "directional"], ["--lights", "4"],
                                    ["--lights", "2", "--no-thickness"]])))
def test_twelve_materials_validate(tmp_path, target, precision, mode):
    frag = tmp_path / "library.frag"
    run("--library", str(TWELVE), "--target", target, "--precision", precision, *mode, "-o", str(frag))
    text = frag.read_text()
    # Every material's node function is called from main().
    assert len(re.findall(r"if \(oss_material == \d+\) node_oss_", text)) == 12
    for macro in ["OSS_WARD_VARIANT", "OSS_L_ALL", "OSS_FRESNEL", "OSS_WARD_ISOTROPIC"]:
        assert not re.search(r"^\s*#\s*(define|if|ifdef|elif)\b.*\b" + macro + r"\b", text, re.M), macro
    validate(frag, target)
    validate(tmp_path / "library.vert", target)


@pytest.mark.parametrize("target,lights", list(itertools.product(["gles300", "glsl330"], ["0", "3"])))
def test_library_snippet_in_a_host_shader(tmp_path, target, lights):
    args = ["--library", str(TWELVE), "--target", target, "--snippet"]
    if lights != "0":
        args += ["--lights", lights]
    snippet = run(*args).stdout
    names = re.findall(r"//   oss_material \d+: (\w+)", snippet)
    assert len(names) == 12 and len(set(names)) == 12
    version = "#version 300 es\nprecision highp float;\n" if target == "gles300" else "#version 330 core\n"
    calls = "".join(
        f"  {n}(P, vec3(0.0, 0.0, 1.0), vec3(1.0, 0.0, 0.0), vec3(0.0, 0.0, 1.0), " +
        ("0.1, c);\n" if lights != "0" else
         ("0.1, " if "thickness" in n else "") + "vec3(0.0, 1.0, 1.0), vec3(1.0), 1.0, c);\n") +
        "  sum += c;\n" for n in names)
    host = (version + snippet + "out vec4 color;\nvoid main() {\n  vec3 P = vec3(0.0);\n  vec3 c, sum = vec3(0.0);\n"
            + calls + "  color = vec4(sum, 1.0);\n}\n")
    path = tmp_path / "host.frag"
    path.write_text(host)
    validate(path, target)


def test_look_alike_names_are_numbered():
    text = run("--library", str(TWELVE)).stdout
    assert "oss_material 0: node_oss_oss_thickness_skin_1  (skin-1)" in text
    assert "oss_material 1: node_oss_oss_thickness_skin_1_2  (skin_1)" in text
    assert "oss_material 2: node_oss_oss_thickness_skin_1_3  (skin 1)" in text
    assert "oss_material 8: node_oss_bssrdf_apple_2  (apple)" in text
    # Each material's own constants: the two skin1 copies bake f_d twice, under two names.
    assert "const vec3 oss_skin_1_f_d" in text and "const vec3 oss_skin_1_2_f_d" in text


def test_clashes_refused_name_both_materials():
    p = run("--library", str(TWELVE), "--refuse-clashes", check=False)
    assert p.returncode == 2
    err = p.stderr.strip()
    assert err.count("\n") == 0, err
    assert "material 1 ('skin-1') and material 2 ('skin_1')" in err, err
    assert "'skin_1'" in err and "--refuse-clashes" in err, err


@pytest.mark.parametrize("line,message", [
    ("--name a --model oss --lights 3", "library.txt:2: '--lights' is not a material option"),
    ("--name a --model nope", "library.txt:2: unknown model 'nope'"),
    ("--name a --param rho_s=-1", "library.txt:2: "),
    ("--name \"a --preset skin1", "library.txt:2: unterminated"),
])
def test_list_file_errors_name_the_line(tmp_path, line, message):
    path = tmp_path / "library.txt"
    path.write_text("--name ok --preset skin1\n" + line + "\n")
    p = run("--library", str(path), check=False)
    assert p.returncode == 2
    assert message in p.stderr and p.stderr.count("\n") == 1, p.stderr


def test_shared_options_on_the_command_line_only(tmp_path):
    p = run("--library", str(TWELVE), "--preset", "skin1", check=False)
    assert p.returncode == 2 and "--library FILE gives the materials" in p.stderr
    p = run("--preset", "skin1", "--refuse-clashes", check=False)
    assert p.returncode == 2 and "--refuse-clashes applies to --library" in p.stderr


def test_library_with_an_ocio_view_writes_its_textures(tmp_path):
    frag = tmp_path / "library.frag"
    run("--library", str(TWELVE), "--ocio-view", "Standard", "-o", str(frag))
    manifest = (tmp_path / "library.frag.textures.json").read_text()
    assert '"sampler": "oss_ocio_lut1d_0Sampler"' in manifest
    assert (tmp_path / "library.frag.oss_ocio_lut1d_0Sampler.f32").stat().st_size > 0
    assert "vertex shader, a library of 12 materials" in (tmp_path / "library.vert").read_text()
    validate(frag, "gles300")
    p = run("--library", str(TWELVE), "--ocio-view", "Standard", check=False)
    assert p.returncode == 2 and "written beside -o PATH" in p.stderr
