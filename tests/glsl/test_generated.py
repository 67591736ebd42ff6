"""oss-glsl: every (model x target x baked/uniform x light) combination, both
precisions and the snippets, validated by glslangValidator (and spirv-val for
vk450); determinism; hostile material names; the command-line errors."""

import itertools
import os
import shutil
import subprocess

import pytest

OSS_GLSL = os.environ.get("OSS_GLSL", "oss-glsl")
MODELS = ["brdf", "bssrdf", "oss"]
TARGETS = ["gles100", "gles300", "glsl330", "vk450"]
BLENDER_OCIO = "/usr/share/blender/datafiles/colormanagement/config.ocio"


def run(*args, check=True):
    p = subprocess.run([OSS_GLSL, *args], capture_output=True, text=True)
    if check and p.returncode != 0:
        raise AssertionError(f"oss-glsl {' '.join(args)} failed: {p.stderr}")
    return p


def validate(path, target):
    """glslangValidator on one file (stage from the extension); vk450 to SPIR-V + spirv-val."""
    if target == "vk450":
        spv = str(path) + ".spv"
        p = subprocess.run(["glslangValidator", "-V", "-o", spv, str(path)], capture_output=True, text=True)
        assert p.returncode == 0, p.stdout + p.stderr
        v = subprocess.run(["spirv-val", spv], capture_output=True, text=True)
        assert v.returncode == 0, v.stdout + v.stderr
    else:
        p = subprocess.run(["glslangValidator", str(path)], capture_output=True, text=True)
        assert p.returncode == 0, p.stdout + p.stderr


@pytest.mark.parametrize("model,target,uniforms,light,precision", [
    c for c in itertools.product(MODELS, TARGETS, [False, True], ["point", "directional"], ["highp", "mediump"])
])
def test_every_combination_validates(tmp_path, model, target, uniforms, light, precision):
    frag = tmp_path / "shader.frag"
    args = ["--model", model, "--target", target, "--light", light, "--precision", precision,
            "--preset", "skin1", "-o", str(frag)]
    if uniforms:
        args.append("--uniforms")
    run(*args)
    validate(frag, target)
    validate(tmp_path / "shader.vert", target)


@pytest.mark.parametrize("model,target", [c for c in itertools.product(["brdf", "oss"], TARGETS)])
def test_isotropic_uniforms_validate(tmp_path, model, target):
    frag = tmp_path / "iso.frag"
    run("--model", model, "--target", target, "--uniforms", "--isotropic", "--name", "m", "-o", str(frag))
    text = frag.read_text()
    assert "#define OSS_WARD_ISOTROPIC 1" in text and "uniform float oss_m_alpha_y" not in text
    validate(frag, target)
    listed = run("--model", model, "--uniforms", "--isotropic", "--list-uniforms").stdout
    assert "oss_alpha_x" in listed and "oss_alpha_y" not in listed


SNIPPET_MAIN = {
    "gles100": ("#version 100\nprecision highp float;\n", "gl_FragColor"),
    "gles300": ("#version 300 es\nprecision highp float;\nout vec4 c;\n", "c"),
    "glsl330": ("#version 330 core\nout vec4 c;\n", "c"),
    "vk450": ("#version 450\nlayout(location = 0) out vec4 c;\n", "c"),
}


@pytest.mark.parametrize("model,target,uniforms,light", [
    c for c in itertools.product(MODELS, TARGETS, [False, True], ["point", "directional"])
])
def test_snippets_compile_inside_a_host_shader(tmp_path, model, target, uniforms, light):
    # The snippet is a library: a host shader includes it and calls the node.
    args = ["--model", model, "--target", target, "--light", light, "--snippet", "--name", "Skin 1"]
    if uniforms:
        args.append("--uniforms")
    snippet = run(*args).stdout
    assert "#version" not in snippet and "void main" not in snippet
    head, out = SNIPPET_MAIN[target]
    light_args = "vec3(0.0, 1.0, 0.0), 2.0" if light == "directional" else "vec3(0.0, 1.0, 1.0)"
    host = (head + snippet + "void main() {\n  vec3 r;\n"
            f"  node_oss_{model}_Skin_1(vec3(0.0), vec3(0.0, 0.0, 1.0), vec3(1.0, 0.0, 0.0), vec3(0.0, 0.0, 1.0), "
            f"{light_args}, vec3(1.0), 1.0, r);\n  {out} = vec4(r, 1.0);\n}}\n")
    path = tmp_path / "host.frag"
    path.write_text(host)
    validate(path, target)


def test_output_is_deterministic(tmp_path):
    a = run("--model", "oss", "--target", "gles300", "--preset", "marble", "--param", "d=0.25").stdout
    b = run("--model", "oss", "--target", "gles300", "--preset", "marble", "--param", "d=0.25").stdout
    assert a == b
    run("--model", "bssrdf", "--target", "vk450", "--uniforms", "-o", str(tmp_path / "x.frag"))
    first = (tmp_path / "x.frag").read_bytes()
    run("--model", "bssrdf", "--target", "vk450", "--uniforms", "-o", str(tmp_path / "x.frag"))
    assert (tmp_path / "x.frag").read_bytes() == first


@pytest.mark.parametrize("name", [
    "*/ #error injected\n void main() {}", "../../etc/passwd", "gl_Position", "a__b___c", "123abc",
    "\u00e9\u00e8\u4e2d\u6587", "", "x" * 500, "name\\\n#define X", "__reserved__", "\x01\x02\x7f",
])
def test_hostile_material_names_are_sanitised(tmp_path, name):
    frag = tmp_path / "m.frag"
    run("--model", "oss", "--target", "gles300", "--snippet", "--name", name, "-o", str(frag))
    text = frag.read_text()
    for line in text.splitlines():
        # User text may appear only inside a // comment, on one line.
        if "#error" in line or "#define X" in line:
            assert line.startswith("// Material: "), line
        assert "\\" not in line
    # It still compiles inside a host shader, and the node name is one identifier.
    node = [l for l in text.splitlines() if l.startswith("void node_oss_oss")][0].split("(")[0].split()[1]
    assert node.replace("_", "").isalnum() and "__" not in node and len(node) <= 64
    host = tmp_path / "host.frag"
    host.write_text("#version 300 es\nprecision highp float;\nout vec4 c;\n" + text +
                    f"void main() {{ vec3 r; {node}(vec3(0.0), vec3(0.0, 0.0, 1.0), vec3(1.0, 0.0, 0.0), "
                    "vec3(0.0, 0.0, 1.0), vec3(0.0, 1.0, 1.0), vec3(1.0), 1.0, r); c = vec4(r, 1.0); }\n")
    validate(host, "gles300")


def test_material_name_makes_two_materials_coexist(tmp_path):
    a = run("--model", "oss", "--target", "gles300", "--snippet", "--preset", "skin1", "--name", "skin").stdout
    b = run("--model", "oss", "--target", "gles300", "--snippet", "--preset", "marble", "--name", "marble").stdout
    host = tmp_path / "two.frag"
    call = "(vec3(0.0), vec3(0.0, 0.0, 1.0), vec3(1.0, 0.0, 0.0), vec3(0.0, 0.0, 1.0), vec3(0.0, 1.0, 1.0), vec3(1.0), 1.0, r)"
    host.write_text("#version 300 es\nprecision highp float;\nout vec4 c;\n" + a + b +
                    f"void main() {{ vec3 r; node_oss_oss_skin{call}; vec3 s = r; node_oss_oss_marble{call}; "
                    "c = vec4(r + s, 1.0); }\n")
    validate(host, "gles300")


def test_list_uniforms_matches_the_core():
    out = run("--model", "oss", "--preset", "skin1", "--param", "d=0.1", "--list-uniforms").stdout
    row = [l for l in out.splitlines() if l.startswith("oss_f_d ")][0].split()
    # MODELS.md: OSS f_d, Skin1, d = 0.1 mm -> (0.2480, 0.2418, 0.2274).
    assert [round(float(v), 4) for v in row[2:5]] == [0.2480, 0.2418, 0.2274]
    assert "oss_alpha_x" in out and "oss_dL_min" in out


@pytest.mark.skipif(not os.path.exists(BLENDER_OCIO), reason="Blender's OCIO config is not installed")
@pytest.mark.parametrize("target", TARGETS)
def test_ocio_view_transform_validates(tmp_path, target):
    frag = tmp_path / "view.frag"
    run("--model", "oss", "--target", target, "--ocio-view", "Standard", "-o", str(frag))
    text = frag.read_text()
    assert "oss_ocio_display(" in text and "OpenColorIO" in text
    validate(frag, target)
    manifest = tmp_path / "view.frag.textures.json"
    if manifest.exists():
        import json
        for tex in json.loads(manifest.read_text())["textures"]:
            size = tex["width"] * tex["height"] * max(tex["depth"], 1) * tex["channels"] * 4
            assert (tmp_path / tex["file"]).stat().st_size == size


@pytest.mark.parametrize("args,fragment", [
    (["--model", "phong"], "unknown model 'phong'"),
    (["--target", "gles200"], "unknown target 'gles200'"),
    (["--preset", "skin9"], "unknown preset 'skin9'"),
    (["--param", "sigma_x=1"], "unknown parameter 'sigma_x'"),
    (["--param", "eta=0"], "'eta' = 0 is out of range"),
    (["--param", "sigma_a=1,2"], "expected r,g,b"),
    (["--param", "rho_s"], "expected NAME=VALUE"),
    (["--light", "spot"], "unknown light type 'spot'"),
    (["--precision", "lowp"], "unknown precision 'lowp'"),
    (["--frobnicate"], "unknown option '--frobnicate'"),
    (["--ocio-config", "/nonexistent/config.ocio", "--ocio-view", "Standard"], "'/nonexistent/config.ocio' cannot be read"),
    (["--ocio-view", "NoSuchView"], "has no view 'NoSuchView'"),
    (["--model"], "--model needs a value"),
    (["--uniforms", "--isotropic", "--param", "alpha_y=0.5"], "--isotropic needs alpha_x == alpha_y"),
])
def test_bad_input_is_one_line_error(tmp_path, args, fragment):
    out = tmp_path / "never.frag"
    p = run(*args, "-o", str(out), check=False) if args[-1] != "--model" else run(*args, check=False)
    assert p.returncode != 0
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("oss-glsl: error:"), p.stderr
    assert fragment in lines[0]
    assert not out.exists() and not list(tmp_path.iterdir())


def test_unwritable_output_leaves_no_partial_files(tmp_path):
    # A path under a regular file cannot be created, even by root.
    (tmp_path / "file").write_text("not a folder")
    p = run("--model", "oss", "-o", str(tmp_path / "file" / "x.frag"), check=False)
    assert p.returncode != 0 and "cannot write" in p.stderr and str(tmp_path / "file" / "x.frag") in p.stderr
    assert sorted(x.name for x in tmp_path.iterdir()) == ["file"]


def test_existing_output_survives_a_failed_run(tmp_path):
    frag = tmp_path / "keep.frag"
    run("--model", "oss", "-o", str(frag))
    before = frag.read_bytes()
    p = run("--model", "oss", "--param", "eta=-1", "-o", str(frag), check=False)
    assert p.returncode != 0
    assert frag.read_bytes() == before
    assert sorted(x.name for x in tmp_path.iterdir()) == ["keep.frag", "keep.vert"]
