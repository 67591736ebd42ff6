"""The pybind11 module `oss`: values, ValueError messages, numpy batch round trip."""

import math

import numpy as np
import pytest

import oss


def test_reference_values():
    # MODELS.md reference values, through the bindings.
    assert oss.P(g=0.3) == pytest.approx(0.286037, abs=5e-7)
    assert oss.Fdr(eta=1.3) == pytest.approx(0.444763, abs=5e-7)
    assert oss.R_d(r=0.0, sigma_a=(0.032, 0.17, 0.48), sigma_s=(0.74, 0.88, 1.01), eta=1.3) == pytest.approx(
        (0.0444311, 0.0628239, 0.0892566), rel=1e-5)
    m = oss.Material("ketchup")
    assert oss.R_d_total(sigma_a=m.sigma_a, sigma_s=m.sigma_s, eta=m.eta) == pytest.approx(
        (0.1638, 0.0063, 0.0018), abs=5e-5)
    assert oss.f_d(d=0.1) == pytest.approx((0.2480, 0.2418, 0.2274), abs=5e-5)
    assert oss.translucency(dL=1.0, rho_ts=0.01) == pytest.approx(0.2)
    L = (math.sin(math.radians(30)), 0.0, math.cos(math.radians(30)))
    V = (-L[0], 0.0, L[2])
    assert oss.f_ward(N=(0, 0, 1), T=(1, 0, 0), L=L, V=V, alpha_x=0.1, alpha_y=0.3, rho_s=1.0) == pytest.approx(
        3.06294, abs=5e-5)
    assert oss.f_ward(N=(0, 0, 1), T=(1, 0, 0), L=L, V=V, alpha_x=0.1, alpha_y=0.3, rho_s=1.0,
                      ward_variant="balanced") == pytest.approx(3.53678, abs=5e-5)


def test_defaults_come_from_the_table():
    table = {p["name"]: p for p in oss.param_table()}
    assert table["eta"]["default"] == 1.3 and table["eta"]["min"] == 0.4
    assert table["sigma_a"]["unit"] == "mm^-1"
    assert table["ward_variant"]["choices"] == ["original", "duer", "balanced"]
    assert table["eta_t"]["follows"] == "eta"
    assert set(table["d"]["models"]) == {"oss"}
    m = oss.Material()
    for name, row in table.items():
        assert m.get(name) == row["default"], name


def test_presets_and_material_properties():
    presets = {p["name"]: p for p in oss.presets()}
    assert "skin1" in presets and "white_coated" in presets and len(presets) == 28
    # "skin1" is calibrated (presets/calibrated/skin1_oss.json), "skin1-paper"
    # the paper's: OSS's d and rho_d differ, the medium does not.
    skin1, paper = presets["skin1"], presets["skin1-paper"]
    assert skin1["paper"] == "skin1-paper" and skin1["calibration"] == "presets/calibrated/skin1_oss.json"
    assert paper["paper"] is None and paper["calibration"] is None
    a, b = oss.Material("skin1"), oss.Material("skin1-paper")
    assert (b.d, b.rho_d) == (0.5, 1.0) and abs(a.d - 4.7248) < 1e-4 and abs(a.rho_d - 0.51118) < 1e-5
    assert a.sigma_a == b.sigma_a and a.sigma_s == b.sigma_s and a.eta == b.eta
    m = oss.Material("white_coated", d=0.2)
    assert m.eta == 1.0936 and m.eta_t == 1.0936 and m.d == 0.2
    m.sigma_a = 0.5
    assert m.sigma_a == (0.5, 0.5, 0.5)
    m.ward_variant = "duer"
    assert m.ward_variant == "duer"
    m.L_all = True
    assert m.to_dict()["L_all"] is True
    assert "oss.Material(" in repr(m)


@pytest.mark.parametrize("call, fragments", [
    (lambda: oss.Material(eta=0.0), ["'eta'", "0.4 <= eta <= 3.5"]),
    (lambda: oss.Material(sigma_a=(0.1, -1.0, 0.1)), ["'sigma_a'", "channel G", "mm^-1"]),
    (lambda: oss.Material(sigma_s=float("nan")), ["'sigma_s'", "nan"]),
    (lambda: oss.Material(alpha_x=0.0), ["'alpha_x'", "0.001 <= alpha_x <= 1"]),
    (lambda: oss.Material(d=-1.0), ["'d'", "0 <= d <= 100", "mm"]),
    (lambda: oss.Material("skin9"), ["unknown preset 'skin9'", "skin1"]),
    (lambda: oss.Material(sigma_x=1.0), ["unknown parameter 'sigma_x'"]),
    (lambda: oss.Material(ward_variant="phong"), ["'ward_variant'", "original, duer, balanced"]),
    (lambda: oss.Material(sigma_a="red"), ["'sigma_a'"]),
    (lambda: oss.Material(sigma_a=(1, 2)), ["'sigma_a'", "3 numbers"]),
    (lambda: oss.P(g=2.0), ["'g'", "-1 <= g <= 1"]),
    (lambda: oss.Fdr(eta=-1.0), ["'eta'", "-1"]),
    (lambda: oss.R_d(r=1.0, sigma_a=0.0, sigma_s=0.0), ["'sigma_a' + 'sigma_s'"]),
    (lambda: oss.make_model("phong", oss.Material()), ["unknown model 'phong'", "brdf, bssrdf, oss"]),
])
def test_value_errors_name_the_parameter(call, fragments):
    with pytest.raises(ValueError) as err:
        call()
    for f in fragments:
        assert f in str(err.value)


def test_setter_validates():
    m = oss.Material()
    with pytest.raises(ValueError, match="'rho_s'"):
        m.rho_s = 2.0
    assert m.rho_s == 0.2  # unchanged after the rejected value


def _points(n, seed=0):
    rng = np.random.default_rng(seed)
    def unit(shape):
        v = rng.normal(size=shape)
        return v / np.linalg.norm(v, axis=-1, keepdims=True)
    P = rng.uniform(-1, 1, size=(n, 3))
    N = unit((n, 3))
    V = unit((n, 3))
    T = unit((n, 3))
    return P, N, T, V


@pytest.mark.parametrize("model", oss.MODELS)
def test_batch_round_trip_and_numpy_parity(model):
    import numpy_models
    m = oss.Material("skin1", k=3.0)
    P, N, T, V = _points(20000)
    light = np.array([0.3, 1.5, 2.0])
    out = oss.make_model(model, m).radiance(P=P, N=N, T=T, V=V, light_position=light,
                                             light_color=(1.0, 0.9, 0.8), L=2.0)
    assert out.shape == (20000, 3) and out.dtype == np.float64
    assert np.all(np.isfinite(out)) and np.all(out >= 0)
    ref = numpy_models.MODELS[model](m, P, N, T, V, light, (1.0, 0.9, 0.8), 2.0)
    # The same formulas in two languages: 1e-12 relative plus a tiny floor.
    np.testing.assert_allclose(out, ref, rtol=1e-12, atol=1e-300)
    # A single point and broadcasting (3,) inputs.
    one = oss.make_model(model, m).radiance(P[0], N[0], T[0], V[0], light, (1.0, 0.9, 0.8), 2.0)
    assert one.shape == (3,)
    np.testing.assert_array_equal(one, out[0])
    bcast = oss.make_model(model, m).radiance(P, N, T[0], V, light, (1.0, 0.9, 0.8), 2.0)
    assert bcast.shape == (20000, 3)
    # Non-contiguous and float32 inputs are converted, not misread.
    strided = oss.make_model(model, m).radiance(np.asfortranarray(P), N.astype(np.float32), T, V, light,
                                                (1.0, 0.9, 0.8), 2.0)
    np.testing.assert_allclose(strided, oss.make_model(model, m).radiance(
        P, N.astype(np.float32).astype(np.float64), T, V, light, (1.0, 0.9, 0.8), 2.0), rtol=0, atol=0)


@pytest.mark.parametrize("variant", ["duer", "balanced"])
@pytest.mark.parametrize("model", ["brdf", "oss"])
def test_numpy_parity_other_variants(model, variant):
    import numpy_models
    m = oss.Material("marble", ward_variant=variant, L_all=True, fresnel="schlick")
    P, N, T, V = _points(5000, seed=1)
    light = np.array([0.0, 0.5, 1.0])
    out = oss.make_model(model, m).radiance(P, N, T, V, light)
    ref = numpy_models.MODELS[model](m, P, N, T, V, light, (1.0, 1.0, 1.0), 1.0)
    np.testing.assert_allclose(out, ref, rtol=1e-12, atol=1e-300)


@pytest.mark.parametrize("model", ["brdf", "oss"])
def test_the_grazing_cut_is_the_cores_in_numpy(model):
    # The parity tests above skip nothing, but their random views seldom come
    # within 1e-7 of the horizon: here the view straddles kWardMinCos (read by
    # numpy_models, nodes/models.py and the GLSL prelude from the core), just
    # above and just below it, where Ward switches off.
    import numpy_models
    m = oss.Material("marble", rho_s=1.0, ward_variant="balanced")
    cut = oss.WARD_MIN_COS
    cosines = np.array([0.5 * cut, 0.999 * cut, 1.001 * cut, 2.0 * cut])
    V = np.stack([np.sqrt(1.0 - cosines ** 2), np.zeros(4), cosines], axis=1)
    N, T, P = np.tile([0.0, 0.0, 1.0], (4, 1)), np.tile([1.0, 0.0, 0.0], (4, 1)), np.zeros((4, 3))
    light = np.array([-1.0, 0.0, 1e-3])  # the mirror side, where the lobe peaks
    out = oss.make_model(model, m).radiance(P, N, T, V, light)
    ref = numpy_models.MODELS[model](m, P, N, T, V, light, (1.0, 1.0, 1.0), 1.0)
    np.testing.assert_allclose(out, ref, rtol=1e-12, atol=1e-300)
    without_ward = oss.make_model(model, oss.Material("marble", rho_s=0.0)).radiance(P, N, T, V, light)
    np.testing.assert_array_equal(out[:2], without_ward[:2])  # below the cut: no Ward term
    assert np.all(out[2:] > without_ward[2:])  # above it: Ward is on


def test_batch_input_errors():
    model = oss.OssModel(oss.Material())
    P, N, T, V = _points(10)
    with pytest.raises(ValueError, match=r"N: expected shape \(n, 3\) or \(3,\), got \(10, 2\)"):
        model.radiance(P, N[:, :2], T, V, (0, 0, 1))
    with pytest.raises(ValueError, match="V has 9 points"):
        model.radiance(P, N, T, V[:9], (0, 0, 1))
    with pytest.raises(ValueError, match="light_color"):
        model.radiance(P, N, T, V, (0, 0, 1), light_color=(1, -1, 1))
    with pytest.raises(ValueError, match="light intensity"):
        model.radiance(P, N, T, V, (0, 0, 1), L=float("nan"))


def test_model_constants():
    m = oss.Material("skin1", d=1.0)
    assert oss.OssModel(m).f_d == pytest.approx((0.2872, 0.2427, 0.1674), abs=5e-5)
    assert oss.BrdfModel(m).albedo == pytest.approx((0.4360, 0.2273, 0.1310), abs=5e-5)
    c = oss.dipole_constants()
    assert c["A"] == pytest.approx(2.60206, abs=5e-6)


def test_generate_glsl_matches_the_tool_options():
    m = oss.Material("skin1")
    s = oss.generate_glsl("oss", m, target="gles300")
    assert s["fragment"].startswith("#version 300 es") and "void main()" in s["vertex"]
    assert s["node_function"] == "node_oss_oss" and s["textures"] == []
    snip = oss.generate_glsl("bssrdf", m, target="glsl330", snippet=True, name="My Skin!")
    assert snip["vertex"] == "" and snip["node_function"] == "node_oss_bssrdf_My_Skin"
    inputs = {i["name"]: i for i in oss.shader_inputs("oss", m)}
    assert inputs["f_d"]["derived"] and inputs["f_d"]["value"] == pytest.approx(oss.OssModel(m).f_d)
    assert inputs["rho_ts"]["glsl_name"] == "oss_rho_ts" and not inputs["rho_ts"]["derived"]
    with pytest.raises(ValueError, match="unknown target 'gles200'"):
        oss.generate_glsl("oss", m, target="gles200")


def test_model_info_is_the_registry_and_models_its_names():
    """oss.MODEL_INFO: one dict per model (core/include/oss/model_info.h),
    in the order of oss.MODELS; its default free sets are the fit's and its
    GLSL files are the generator's library."""
    assert tuple(row["name"] for row in oss.MODEL_INFO) == oss.MODELS == ("brdf", "bssrdf", "oss")
    for row in oss.MODEL_INFO:
        assert set(row) == {"name", "title", "description", "reads_thickness", "texture_input", "menu_position",
                            "default_free", "glsl_files"}
        assert row["title"] and row["description"]
        for mode in ("scene", "exact"):
            assert row["glsl_files"][mode][0] == "common.glsl"
            node_file = f"node_{row['name']}{'_lit' if mode == 'scene' else ''}.glsl"
            assert node_file in row["glsl_files"][mode], (node_file, row["glsl_files"][mode])
            assert all(isinstance(name, str) for name in row["default_free"][mode])
        # The scene-lit mode ends with the one light loop of every model.
        assert list(row["glsl_files"]["scene"][-2:]) == [f"node_{row['name']}_lit.glsl", "node_lit_loop.glsl"]
    assert sorted(row["menu_position"] for row in oss.MODEL_INFO) == [0, 1, 2]
    by_name = {row["name"]: row for row in oss.MODEL_INFO}
    assert by_name["oss"]["menu_position"] == 0 and by_name["oss"]["title"] == "OSS"
    assert by_name["brdf"]["texture_input"] and by_name["brdf"]["reads_thickness"] == {"scene": False, "exact": False}
    for row in oss.MODEL_INFO:  # the registry's thickness is the generator's
        assert row["reads_thickness"] == {mode: oss.reads_thickness(row["name"], mode) for mode in ("scene", "exact")}
    assert by_name["bssrdf"]["default_free"]["exact"] == ("k", "gain")
