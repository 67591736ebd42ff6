"""oss-glsl: every (model x target x baked/uniform x light) combination, both
precisions and the snippets, validated by glslangValidator (and spirv-val for
vk450), in the exact mode and the scene-lit mode (--lights); the std140 layout
of the light block; determinism; hostile material names; the command-line
errors."""

import itertools
import os
import re
import subprocess

import pytest
from glslang import validate


OSS_GLSL = os.environ.get("OSS_GLSL", "oss-glsl")
# The models, targets and Blender's OCIO config as oss-glsl --help states them.
_HELP = subprocess.run([OSS_GLSL, "--help"], capture_output=True, text=True).stdout
MODELS = re.search(r"--model M\s+([\w |]+?) \(", _HELP).group(1).split(" | ")
TARGETS = re.search(r"--target T\s+([\w |]+?) \(", _HELP).group(1).split(" | ")
BLENDER_OCIO = re.search(r"Blender's OCIO config: (\S+)", _HELP).group(1)


def run(*args, check=True):
    p = subprocess.run([OSS_GLSL, *args], capture_output=True, text=True)
    if check and p.returncode != 0:
        raise AssertionError(f"oss-glsl {' '.join(args)} failed: {p.stderr}")
    return p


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


@pytest.mark.parametrize("model,target,uniforms,precision", [
    c for c in itertools.product(MODELS, TARGETS, [False, True], ["highp", "mediump"])
])
def test_every_scene_lit_combination_validates(tmp_path, model, target, uniforms, precision):
    frag = tmp_path / "lit.frag"
    args = ["--model", model, "--target", target, "--lights", "4", "--precision", precision,
            "--preset", "skin1", "-o", str(frag)]
    if uniforms:
        args.append("--uniforms")
    run(*args)
    text = frag.read_text()
    assert "#define OSS_MAX_LIGHTS 4" in text and f"node_oss_{model}_lit(" in text
    assert "oss_light_L" not in text and "oss_dL_min" not in text and "#define OSS_L_ALL" not in text
    vert = (tmp_path / "lit.vert").read_text()
    # The thickness attribute where the model reads it (OSS, the scaled BSSRDF).
    assert ("a_thickness" in vert) == (model != "brdf") and ("v_thickness" in text) == (model != "brdf")
    validate(frag, target)
    validate(tmp_path / "lit.vert", target)


@pytest.mark.parametrize("n", [1, 3, 16])
def test_vk450_light_block_is_std140_with_16_byte_elements(tmp_path, n):
    # The documented layout: count at 0, array k at 16 + 16 n k, every element 16 bytes.
    frag = tmp_path / "lit.frag"
    run("--model", "oss", "--target", "vk450", "--lights", str(n), "-o", str(frag))
    spv = tmp_path / "lit.spv"
    subprocess.run(["glslangValidator", "-V", "-o", str(spv), str(frag)], check=True, capture_output=True)
    dis = subprocess.run(["spirv-dis", str(spv)], check=True, capture_output=True, text=True).stdout
    names = dict(re.findall(r'OpMemberName %OssLights (\d+) "(\w+)"', dis))
    offsets = {names[i]: int(o) for i, o in re.findall(r"OpMemberDecorate %OssLights (\d+) Offset (\d+)", dis)}
    order = ["oss_light_type", "oss_light_position", "oss_light_direction", "oss_light_color",
             "oss_light_power", "oss_light_spot", "oss_light_shadow"]
    assert offsets == {"oss_light_count": 0, **{a: 16 + 16 * n * k for k, a in enumerate(order)}}
    if n > 1:
        assert set(re.findall(r"ArrayStride (\d+)", dis)) == {"16"}
    assert re.search(r"OpDecorate %\w+ Binding 2", dis)


def test_exact_oss_reads_mm_per_unit_and_thickness(tmp_path):
    # The exact OSS: dL in metres (mm_per_unit) and the thickness transmittance;
    # the other exact models do not read a_thickness.
    frag = tmp_path / "x.frag"
    run("--model", "oss", "--target", "gles300", "--uniforms", "-o", str(frag))
    text, vert = frag.read_text(), (tmp_path / "x.vert").read_text()
    assert "uniform float oss_mm_per_unit;" in text and "uniform vec3 oss_sigma_tr;" in text
    assert "in float a_thickness;" in vert and "node_oss_oss_thickness(v_position" in text
    for model in ["brdf", "bssrdf"]:
        run("--model", model, "--target", "gles300", "-o", str(frag))
        assert "a_thickness" not in (tmp_path / "x.vert").read_text() and "v_thickness" not in frag.read_text()


@pytest.mark.parametrize("model,lights", [("oss", []), ("oss", ["--lights", "2"]), ("bssrdf", ["--lights", "2"])])
def test_no_thickness_drops_the_attribute(tmp_path, model, lights):
    frag = tmp_path / "n.frag"
    run("--model", model, "--target", "vk450", *lights, "--no-thickness", "-o", str(frag))
    assert "a_thickness" not in (tmp_path / "n.vert").read_text() and "v_thickness" not in frag.read_text()
    validate(frag, "vk450")
    validate(tmp_path / "n.vert", "vk450")


def test_list_uniforms_of_the_scene_lit_mode():
    oss = run("--model", "oss", "--lights", "4", "--list-uniforms").stdout
    names = [l.split()[0] for l in oss.splitlines()]
    assert "oss_sigma_tr" in names and "oss_mm_per_unit" in names and "oss_dL_min" not in names
    bssrdf = [l.split()[0] for l in run("--model", "bssrdf", "--lights", "2", "--list-uniforms").stdout.splitlines()]
    assert {"oss_Fdr_eta", "oss_R_d_total", "oss_R_d_0", "oss_mm_per_unit"} <= set(bssrdf)
    assert "oss_k" not in bssrdf


LIT_CALL = "(vec3(0.0), vec3(0.0, 0.0, 1.0), vec3(1.0, 0.0, 0.0), vec3(0.0, 0.0, 1.0), 0.1, r)"


@pytest.mark.parametrize("model,target,uniforms", [
    c for c in itertools.product(MODELS, TARGETS, [False, True])
])
def test_scene_lit_snippets_compile_inside_a_host_shader(tmp_path, model, target, uniforms):
    # Two materials share one declaration of the light arrays; the host's own
    # per-fragment shadow lookup replaces oss_light_shadow (OSS_LIGHT_SHADOW).
    args = ["--model", model, "--target", target, "--lights", "3", "--snippet"]
    if uniforms:
        args.append("--uniforms")
    a = run(*args, "--name", "skin", "--preset", "skin1").stdout
    b = run(*args, "--name", "marble", "--preset", "marble").stdout
    assert "#version" not in a and "void main" not in a
    head, out = SNIPPET_MAIN[target]
    shadow = "float host_shadow(int j) { return j == 0 ? 0.5 : 1.0; }\n#define OSS_LIGHT_SHADOW(j, P) host_shadow(j)\n"
    host = (head + shadow + a + b + "void main() {\n  vec3 r;\n"
            f"  node_oss_{model}_lit_skin{LIT_CALL};\n  vec3 s = r;\n  node_oss_{model}_lit_marble{LIT_CALL};\n"
            f"  {out} = vec4(r + s, 1.0);\n}}\n")
    path = tmp_path / "host.frag"
    path.write_text(host)
    validate(path, target)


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
        # User text may appear only inside a // comment, on one line. (The
        # snippet's own guards hold #error lines: "injected" is the user's.)
        if "#error injected" in line or "#define X" in line:
            assert line.startswith("// Material: "), line
        assert "\\" not in line
    # It still compiles inside a host shader, and the node name is one identifier.
    # The node function is the last one (node_oss_oss_thickness_<name> precedes it).
    node = [l for l in text.splitlines() if l.startswith("void node_oss_oss")][-1].split("(")[0].split()[1]
    assert "_thickness" not in node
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
    call = ("(vec3(0.0), vec3(0.0, 0.0, 1.0), vec3(1.0, 0.0, 0.0), vec3(0.0, 0.0, 1.0), vec3(0.0, 1.0, 1.0), "
            "vec3(1.0), 1.0, r)")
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
    (["--ocio-config", "/nonexistent/config.ocio", "--ocio-view", "Standard"],
     "'/nonexistent/config.ocio' cannot be read"),
    (["--ocio-view", "NoSuchView"], "has no view 'NoSuchView'"),
    (["--model"], "--model needs a value"),
    (["--uniforms", "--isotropic", "--param", "alpha_y=0.5"], "--isotropic needs alpha_x == alpha_y"),
    (["--lights", "0"], "--lights 0: expected a whole number of lights, 1..16"),
    (["--lights", "17"], "--lights 17: expected a whole number of lights, 1..16"),
    (["--lights", "abc"], "--lights abc: expected a whole number of lights, 1..16"),
    (["--lights", "2.5"], "--lights 2.5: expected"),
    (["--lights", "-1"], "--lights -1: expected"),
    (["--light", "directional", "--lights", "4"], "--light chooses the exact mode's one key light"),
])
def test_bad_input_is_one_line_error(tmp_path, args, fragment):
    out = tmp_path / "never.frag"
    p = run(*args, "-o", str(out), check=False) if args[-1] != "--model" else run(*args, check=False)
    assert p.returncode == 2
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
