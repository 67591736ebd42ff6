"""The generator from Python (plugin/bind_glsl.cpp): oss.generate_glsl(...,
lights=N) gives the text oss-glsl --lights N writes, and oss.shader_inputs(...,
lights=N) the scene-lit mode's inputs with the core's values."""

import os
import subprocess

import pytest

oss = pytest.importorskip("oss", reason="the oss module is not on PYTHONPATH (build the oss_python target)")
OSS_GLSL = os.environ.get("OSS_GLSL", "oss-glsl")


def test_generate_glsl_lights_matches_the_tool(tmp_path):
    m = oss.Material("skin1")
    s = oss.generate_glsl("oss", m, target="vk450", uniforms=True, lights=4)
    frag = tmp_path / "lit.frag"
    subprocess.run([OSS_GLSL, "--model", "oss", "--target", "vk450", "--uniforms", "--lights", "4",
                    "--preset", "skin1", "-o", str(frag)], check=True)
    assert s["fragment"] == frag.read_text() and s["vertex"] == (tmp_path / "lit.vert").read_text()
    assert s["node_function"] == "node_oss_oss_lit" and s["reads_thickness"]
    assert not oss.generate_glsl("brdf", m, lights=2)["reads_thickness"]
    # The exact mode stays the default.
    assert oss.generate_glsl("oss", m)["node_function"] == "node_oss_oss"


@pytest.mark.parametrize("lights", [-1, 17])
def test_generate_glsl_lights_out_of_range(lights):
    with pytest.raises(ValueError, match=f"lights = {lights} is out of range: expected 0 .* or 1..16"):
        oss.generate_glsl("oss", oss.Material("skin1"), lights=lights)


def test_shader_inputs_of_the_scene_lit_mode():
    m = oss.Material("skin1")
    lit = {i["name"]: i for i in oss.shader_inputs("bssrdf", m, lights=4)}
    assert {"Fdr_eta", "R_d_total", "R_d_0", "mm_per_unit"} <= set(lit) and "k" not in lit
    # MODELS.md: Skin1 R_d (eta 1.3) = (0.4360, 0.2273, 0.1310); R_d(0) = (0.0444311, 0.0628239, 0.0892566),
    # and R_d_0 is the profile for alpha' = 1 (the falloff R_d(t)/R_d(0) cancels alpha'): R_d(0) / alpha'.
    assert lit["R_d_total"]["value"] == pytest.approx((0.4360, 0.2273, 0.1310), abs=5e-5)
    alpha = [s / (a + s) for a, s in zip(m.sigma_a, m.sigma_s)]
    assert [v * a for v, a in zip(lit["R_d_0"]["value"], alpha)] == pytest.approx((0.0444311, 0.0628239, 0.0892566),
                                                                                  rel=1e-5)
    assert lit["Fdr_eta"]["value"] == pytest.approx(0.444763, abs=1e-6) and lit["Fdr_eta"]["derived"]
    exact = {i["name"] for i in oss.shader_inputs("oss", m)}
    assert {"sigma_tr", "mm_per_unit", "dL_min"} <= exact
    assert "dL_min" not in {i["name"] for i in oss.shader_inputs("oss", m, lights=1)}


def _twelve():
    """library12.txt's first three and two more, as the binding takes them."""
    return [dict(model="oss", material=oss.Material("skin1"), name="skin-1"),
            dict(model="oss", material=oss.Material("skin1", ward_variant="duer"), name="skin_1"),
            dict(model="brdf", material=oss.Material("marble", alpha_x=0.1, alpha_y=0.4), name="brushed",
                 uniforms=True),
            dict(model="bssrdf", material=oss.Material("skin2", fresnel="schlick"), name="skin 1"),
            dict(model="oss", material=oss.Material("ketchup", alpha_x=0.2, alpha_y=0.2), name="k",
                 uniforms=True, isotropic=True)]


def test_generate_glsl_library_matches_the_tool(tmp_path):
    lib = oss.generate_glsl_library(_twelve(), target="gles100", lights=3)
    listing = tmp_path / "list.txt"
    listing.write_text("--name skin-1 --model oss --preset skin1\n"
                       "--name skin_1 --model oss --preset skin1 --param ward_variant=duer\n"
                       "--name brushed --model brdf --preset marble --param alpha_x=0.1 --param alpha_y=0.4 "
                       "--uniforms\n"
                       "--name \"skin 1\" --model bssrdf --preset skin2 --param fresnel=schlick\n"
                       "--name k --model oss --preset ketchup --param alpha_x=0.2 --param alpha_y=0.2 --uniforms "
                       "--isotropic\n")
    frag = tmp_path / "lib.frag"
    subprocess.run([OSS_GLSL, "--library", str(listing), "--target", "gles100", "--lights", "3", "-o", str(frag)],
                   check=True)
    assert lib["fragment"] == frag.read_text() and lib["vertex"] == (tmp_path / "lib.vert").read_text()
    assert [m["identifier"] for m in lib["materials"]] == ["skin_1", "skin_1_2", "brushed", "skin_1_3", "k"]
    assert lib["materials"][3] == dict(name="skin 1", identifier="skin_1_3", model="bssrdf",
                                       node_function="node_oss_bssrdf_lit_skin_1_3", index=3)
    assert lib["reads_thickness"]


def test_generate_glsl_library_errors():
    with pytest.raises(ValueError, match=r"^material 1 \('skin-1'\) and material 2 \('skin_1'\) both give"):
        oss.generate_glsl_library(_twelve(), refuse_clashes=True)
    with pytest.raises(ValueError, match=r"^materials\[1\]: unknown key 'colour'"):
        oss.generate_glsl_library([_twelve()[0], dict(model="oss", material=oss.Material(), colour=1)])
    with pytest.raises(ValueError, match=r"^materials\[0\]: needs the keys 'model' and 'material'"):
        oss.generate_glsl_library([dict(model="oss")])
    with pytest.raises(TypeError, match=r"^materials\[0\]\['material'\]"):
        oss.generate_glsl_library([dict(model="oss", material="skin1")])
    with pytest.raises(ValueError, match=r"^materials: a shader library needs at least one material"):
        oss.generate_glsl_library([])
    with pytest.raises(TypeError, match=r"^materials: expected a list of dicts"):
        oss.generate_glsl_library("skin1")
