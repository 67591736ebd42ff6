"""oss-glsl refuses what a new user may give by mistake, each with one line
naming the option and what it expects (issue 25, classes 4, 5 and 7): an
endless or huge --library file (the preset files' 64 MiB limit), an empty
option value, a colour with a trailing comma, --ocio-display without
--ocio-view; --snippet --ocio-view names --ocio-view; a preset file's bytes
that are not UTF-8 are shown escaped. And two --snippet outputs
concatenated share one shader, or stop its compile with an #error that says
what to do. A three.js module is written only to a .js or .mjs name (issue
23)."""

import os
import subprocess

import pytest

from glslang import validate

OSS_GLSL = os.environ.get("OSS_GLSL", "oss-glsl")
LIMIT = "at most 67108864 bytes (64 MiB)"


def run(*args, **kw):
    return subprocess.run([OSS_GLSL, *args], capture_output=True, timeout=120, **kw)


def one_line_error(p):
    """The one stderr line of a refused run (exit 2), as text; valid UTF-8."""
    err = p.stderr.decode("utf-8")  # raises on bytes that are not UTF-8
    assert p.returncode == 2, (p.returncode, err)
    assert err.startswith("oss-glsl: error: ") and err.count("\n") == 1, err
    return err.strip()


# ---- class 4: bounded input ----

@pytest.mark.skipif(not os.path.exists("/dev/zero"), reason="no /dev/zero")
def test_an_endless_library_file_is_refused_at_the_limit():
    err = one_line_error(run("--library", "/dev/zero"))
    assert "--library '/dev/zero'" in err and LIMIT in err, err


def test_a_huge_library_file_is_refused_before_it_is_read(tmp_path):
    big = tmp_path / "big.txt"
    with open(big, "wb") as f:
        f.truncate((64 << 20) + 1)  # sparse: nothing is written to disk
    err = one_line_error(run("--library", str(big)))
    assert f"--library '{big}': is {(64 << 20) + 1} bytes" in err and LIMIT in err, err


def test_library_and_preset_files_share_the_limit_and_wording(tmp_path):
    big = tmp_path / "big.json"
    with open(big, "wb") as f:
        f.truncate((64 << 20) + 1)
    library = one_line_error(run("--library", str(big)))
    preset = one_line_error(run("--preset-file", str(big)))
    assert library.endswith(LIMIT) and preset.endswith(LIMIT), (library, preset)


# ---- class 7: leniency ----

@pytest.mark.parametrize("option", ["--preset", "--preset-file", "--model", "--target", "--param", "--light",
                                    "--lights", "--precision", "--ocio-view", "--ocio-config", "--ocio-display",
                                    "-o", "--library"])
def test_an_empty_value_is_an_error_naming_the_option(option):
    err = one_line_error(run(option, ""))
    assert err.startswith(f"oss-glsl: error: {option} '': expected "), err


def test_an_empty_name_is_no_name():
    assert run("--name", "", "--snippet").returncode == 0


@pytest.mark.parametrize("value", ["1,2,3,", "1,,3", ",1,2,3", "1,2", "1,2,3,4"])
def test_a_colour_is_exactly_three_numbers(tmp_path, value):
    err = one_line_error(run("--param", f"sigma_a={value}"))
    assert f"--param sigma_a={value}: expected r,g,b (three numbers)" in err, err
    listing = tmp_path / "list.txt"
    listing.write_text(f"--name a --param sigma_a={value}\n")
    err = one_line_error(run("--library", str(listing)))
    assert "list.txt:1: --param" in err and "expected r,g,b (three numbers)" in err, err


def test_an_empty_value_in_a_library_line_is_an_error(tmp_path):
    listing = tmp_path / "list.txt"
    listing.write_text('--name a --preset ""\n')
    err = one_line_error(run("--library", str(listing)))
    assert "list.txt:1: --preset '': expected a value" in err, err


def test_ocio_display_needs_ocio_view():
    err = one_line_error(run("--ocio-display", "sRGB"))
    assert "--ocio-display needs --ocio-view" in err, err


def test_a_snippet_with_an_ocio_view_names_ocio_view():
    err = one_line_error(run("--snippet", "--ocio-view", "Standard"))
    assert "--ocio-view applies to a full shader" in err and "--ocio-config" not in err, err


# ---- class 5: messages that survive ----

@pytest.mark.parametrize("content,shown", [
    ('{"format": "oss-preset", "version": 1, "name": "caf\xe9"}'.encode("latin-1"), "\\xe9"),
    (b'{"format": "oss-preset", "name": "ab\xff\xfe\xc3"}', "\\xff"),
    ('{"format": "oss-preset"}'.encode("utf-16"), "UTF-16"),
])
def test_a_preset_file_that_is_not_utf8_gives_an_escaped_message(tmp_path, content, shown):
    path = tmp_path / "p.json"
    path.write_bytes(content)
    err = one_line_error(run("--preset-file", str(path)))
    assert f"preset file '{path}'" in err and shown in err, err


# ---- class 7: two snippets in one shader ----

def host(tmp_path, target, *snippets):
    version = {"gles300": "#version 300 es\nprecision highp float;\n", "glsl330": "#version 330 core\n"}[target]
    path = tmp_path / "host.frag"
    path.write_text(version + "".join(snippets) + "out vec4 c;\nvoid main() { c = vec4(1.0); }\n")
    return path


def snippet(*args):
    p = run("--snippet", *args)
    assert p.returncode == 0, p.stderr
    return p.stdout.decode()


@pytest.mark.parametrize("target", ["gles300", "glsl330"])
@pytest.mark.parametrize("lights", ["0", "3"])
def test_named_snippets_with_different_switches_share_a_shader(tmp_path, target, lights):
    # Isotropic and anisotropic Ward, two Ward variants, L_all on and off, three models.
    mode = [] if lights == "0" else ["--lights", lights]
    a = snippet("--target", target, *mode, "--name", "skin", "--preset", "skin1")
    b = snippet("--target", target, *mode, "--name", "marble", "--preset", "marble", "--param", "alpha_x=0.1",
                "--param", "ward_variant=duer", *(["--param", "L_all=1"] if lights == "0" else []))
    c = snippet("--target", target, *mode, "--name", "brushed", "--model", "brdf", "--param", "ward_variant=balanced")
    d = snippet("--target", target, *mode, "--name", "wax", "--model", "bssrdf")
    validate(host(tmp_path, target, a, b, c, d), target)
    for name, node in [("skin", "node_oss_oss"), ("marble", "node_oss_oss"), ("brushed", "node_oss_brdf"),
                       ("wax", "node_oss_bssrdf")]:
        text = {"skin": a, "marble": b, "brushed": c, "wax": d}[name]
        assert f"{node}{'_lit' if lights != '0' else ''}_{name}(" in text


def compile_error(path):
    p = subprocess.run(["glslangValidator", str(path)], capture_output=True, text=True)
    assert p.returncode != 0, "compiled"
    return p.stdout + p.stderr


@pytest.mark.parametrize("first,second,says", [
    (["--name", "my skin"], ["--name", "my_skin"], "give each material its own"),  # look-alike names
    (["--name", "skin"], ["--name", "skin", "--model", "brdf"], "give each material its own"),
    ([], ["--model", "brdf"], "give each material its own"),  # two unnamed snippets
    (["--name", "a"], ["--name", "b", "--precision", "mediump"], "precisions or lights"),
    (["--name", "a", "--lights", "2"], ["--name", "b", "--lights", "3"], "precisions or lights"),
    (["--name", "a"], ["--name", "b", "--light", "directional"], "precisions or lights"),
])
def test_snippets_that_cannot_share_a_shader_stop_with_a_clear_error(tmp_path, first, second, says):
    err = compile_error(host(tmp_path, "gles300", snippet(*first), snippet(*second)))
    assert "#error" in err and says in err and "library" in err, err


# ---- issue 23: a three.js module under a shader's name ----

@pytest.mark.parametrize("name", ["skin.frag", "skin.glsl", "skin", "skin.js.frag"])
def test_a_threejs_module_needs_a_js_name(tmp_path, name):
    out = tmp_path / name
    err = one_line_error(run("--target", "threejs", "-o", str(out)))
    assert f"-o '{out}': --target threejs writes one ES module" in err and "ending in .js or .mjs" in err, err
    assert list(tmp_path.iterdir()) == []  # nothing written


@pytest.mark.parametrize("name", ["skin.js", "skin.mjs"])
def test_a_threejs_module_is_written_to_a_js_name(tmp_path, name):
    out = tmp_path / name
    p = run("--target", "threejs", "-o", str(out))
    assert p.returncode == 0 and p.stderr == b"", p.stderr
    assert out.read_text().startswith("// Generated by oss-glsl") and sorted(tmp_path.iterdir()) == [out]
