"""The ambient entry through the module: radiance_ambient(P, N, T, V, E_front,
E_back, thickness) of every model (core radiance_ambient, oss/models.h), the
scene-lit form's diffuse terms under hemisphere irradiance.

- against radiance_lit: a sun along N gives radiance_ambient(E_front = its E),
  a sun along -N radiance_ambient(E_back = its E), for rho_s = 0 (the entry
  has no Ward lobe), thicknesses 0 to 4 mm;
- closed forms: OSS f_d rho_d / pi E_front + f_d 20 rho_ts / pi exp(-sigma_tr
  t_mm) E_back; the BRDF albedo / pi E_front; a uniform radiance of 1 (E = pi)
  gives the BRDF's albedo (a white furnace);
- shapes and broadcasting, and the ValueErrors naming E_front / E_back.

Tolerances: rel=1e-12 where Python and the core evaluate the same products in
a different order, or with NoL a rounding off 1 (a few ulps); exact equality
where the core performs the same operations on the same numbers.
"""

import math

import numpy as np
import pytest

import oss

REL = 1e-12


def _points(n, seed=0):
    rng = np.random.default_rng(seed)

    def unit(v):
        return v / np.linalg.norm(v, axis=-1, keepdims=True)

    P, N, T = rng.uniform(-1, 1, size=(n, 3)), unit(rng.normal(size=(n, 3))), unit(rng.normal(size=(n, 3)))
    V = unit(N + 0.9 * unit(rng.normal(size=(n, 3))))
    t = rng.uniform(0.0, 4e-3, n)
    t[::5] = 0.0
    return P, N, T, V, t


@pytest.mark.parametrize("model", oss.MODELS)
def test_equals_radiance_lit_for_a_sun_along_n_and_along_minus_n(model):
    mdl = oss.make_model(model, oss.Material("skin1", rho_s=0.0, rho_ts=0.05, mm_per_unit=1000.0))
    P, N, T, V, t = _points(64, seed=3)
    color, strength = np.array([1.0, 0.8, 0.6]), 2.5
    E = color * strength
    zero = np.zeros(3)
    for i in range(len(P)):
        front = oss.Light("sun", direction=tuple(-N[i]), color=tuple(color), power=strength)
        back = oss.Light("sun", direction=tuple(N[i]), color=tuple(color), power=strength)
        np.testing.assert_allclose(mdl.radiance_ambient(P[i], N[i], T[i], V[i], E, zero, thickness=t[i]),
                                   mdl.radiance_lit(P[i], N[i], T[i], V[i], [front], thickness=t[i]), rtol=REL)
        np.testing.assert_allclose(mdl.radiance_ambient(P[i], N[i], T[i], V[i], zero, E, thickness=t[i]),
                                   mdl.radiance_lit(P[i], N[i], T[i], V[i], [back], thickness=t[i]), rtol=REL)


@pytest.mark.parametrize("mm_per_unit", [1000.0, 10.0])
def test_oss_closed_form(mm_per_unit):
    m = oss.Material("skin1", rho_d=0.8, rho_ts=0.03, rho_s=0.4, mm_per_unit=mm_per_unit)
    mdl = oss.OssModel(m)
    a, s = np.array(m.sigma_a), np.array(m.sigma_s)
    sigma_tr = np.sqrt(3.0 * a * (a + s))
    fd = np.array(mdl.f_d)
    P, N, T, V, t = _points(50, seed=4)
    Ef, Eb = np.array([0.4, 0.7, 1.1]), np.array([0.9, 0.3, 0.2])
    got = mdl.radiance_ambient(P, N, T, V, Ef, Eb, thickness=t)
    want = (fd * 0.8 / math.pi * Ef
            + fd * 20.0 * 0.03 / math.pi * np.exp(-sigma_tr * (t[:, None] * mm_per_unit)) * Eb)
    np.testing.assert_allclose(got, want, rtol=REL)


def test_brdf_white_furnace_is_its_albedo():
    mdl = oss.BrdfModel(oss.Material("skin1", texture_color=(0.9, 0.8, 0.7)))
    # A uniform ambient radiance of 1: E = pi from both hemispheres; the far side is not read.
    got = mdl.radiance_ambient((0, 0, 0), (0, 0, 1), (1, 0, 0), (0.6, 0, 0.8), (math.pi,) * 3, (math.pi,) * 3)
    np.testing.assert_allclose(got, mdl.albedo, rtol=REL)
    # MODELS.md: skin1's total diffuse reflectance (0.4360, 0.2273, 0.1310), times texture_color.
    np.testing.assert_allclose(got, np.array([0.4360, 0.2273, 0.1310]) * (0.9, 0.8, 0.7), atol=5e-5)
    assert np.all(mdl.radiance_ambient((0, 0, 0), (0, 0, 1), (1, 0, 0), (0, 0, 1), (0, 0, 0), (5, 5, 5)) == 0.0)


@pytest.mark.parametrize("model", oss.MODELS)
def test_shapes_and_broadcast(model):
    mdl = oss.make_model(model, oss.Material("skin1", rho_ts=0.02))
    P, N, T, V, t = _points(30, seed=5)
    Ef = np.linspace(0.1, 2.0, 90).reshape(30, 3)
    Eb = Ef[::-1].copy()
    out = mdl.radiance_ambient(P, N, T, V, Ef, Eb, thickness=t)
    assert out.shape == (30, 3) and np.all(np.isfinite(out)) and np.all(out >= 0.0)
    for i in (0, 7, 29):
        np.testing.assert_array_equal(mdl.radiance_ambient(P[i], N[i], T[i], V[i], Ef[i], Eb[i], thickness=t[i]),
                                      out[i])
    # (3,) irradiance: the same at every point.
    same = mdl.radiance_ambient(P, N, T, V, Ef[3], Eb[3], thickness=t)
    np.testing.assert_array_equal(same, mdl.radiance_ambient(P, N, T, V, np.tile(Ef[3], (30, 1)),
                                                             np.tile(Eb[3], (30, 1)), thickness=t))


@pytest.mark.parametrize("arg, value, fragment", [
    ("E_front", (1.0, -0.1, 0.0), "E_front = "),
    ("E_back", (math.nan, 0.0, 0.0), "E_back = "),
    ("E_back", (0.0, math.inf, 0.0), "E_back = "),
    ("E_front", np.ones((3, 3)), "E_front has 3 rows for 4 points"),
    ("E_back", np.array([[0.0, 0.0, 0.0]] * 3 + [[0.0, -1.0, 0.0]]), "E_back[3] = "),
])
def test_bad_irradiance_names_the_argument(arg, value, fragment):
    mdl = oss.OssModel(oss.Material())
    P, N, T, V, _t = _points(4)
    kwargs = {"E_front": (1.0, 1.0, 1.0), "E_back": (1.0, 1.0, 1.0), arg: value}
    with pytest.raises(ValueError, match=fragment.replace("[", r"\[").replace("]", r"\]")):
        mdl.radiance_ambient(P, N, T, V, **kwargs)
