"""The scene-lit mode through the module: oss.Light, Light.sample(), radiance_lit()
with its visibility and thickness, and the thickness argument of radiance().

Tolerances: rel=1e-12 where Python and the core evaluate the same closed form in a
different order (a few ulps); exact equality where the core performs the same
operations on the same numbers (broadcast inputs, skipped lights, clamped values).
"""

import math

import numpy as np
import pytest

import oss

REL = 1e-12


def _points(n, seed=0):
    rng = np.random.default_rng(seed)

    def unit(shape):
        v = rng.normal(size=shape)
        return v / np.linalg.norm(v, axis=-1, keepdims=True)

    return rng.uniform(-1, 1, size=(n, 3)), unit((n, 3)), unit((n, 3)), unit((n, 3))


def _lights():
    return [oss.Light("point", position=(0.5, 0.3, 2.0), color=(1.0, 0.9, 0.8), power=300.0),
            oss.Light("spot", position=(-0.4, 0.2, 1.5), direction=(0.4, -0.2, -1.5), power=500.0,
                      spot_size=math.pi / 2, spot_blend=0.3),
            oss.Light("sun", direction=(0.1, 0.2, 1.0), color=(1.0, 0.95, 0.9), power=4.0)]


def _sigma_tr(m):
    a, s = np.array(m.sigma_a), np.array(m.sigma_s)
    return np.sqrt(3.0 * a * (a + s))


# --- oss.Light ---------------------------------------------------------------

def test_light_defaults_and_properties():
    l = oss.Light()
    assert l.type == "point"
    assert l.position == (0.0, 0.0, 1.0) and l.direction == (0.0, 0.0, -1.0)
    assert l.color == (1.0, 1.0, 1.0) and l.power == 1000.0
    assert l.spot_size == pytest.approx(math.pi / 4, rel=1e-15) and l.spot_blend == 0.15
    s = oss.Light(type="spot", position=[1, 2, 3], direction=np.array([0.0, 1.0, 0.0]), color=0.5 * np.ones(3),
                  power=42.0, spot_size=1.0, spot_blend=0.0)
    assert (s.type, s.position, s.direction, s.color) == ("spot", (1.0, 2.0, 3.0), (0.0, 1.0, 0.0), (0.5, 0.5, 0.5))
    assert (s.power, s.spot_size, s.spot_blend) == (42.0, 1.0, 0.0)
    assert oss.Light("sun").type == "sun"
    assert "oss.Light(type='spot'" in repr(s)
    with pytest.raises(AttributeError):
        s.power = 1.0  # read-only: a light is built whole


@pytest.mark.parametrize("kwargs, fragment", [
    ({"type": "area"}, "light type 'area'"),
    ({"position": (1.0, 2.0)}, "position"),
    ({"direction": "down"}, "direction"),
    ({"color": (1.0, 1.0, 1.0, 1.0)}, "color"),
])
def test_light_construction_errors_name_the_argument(kwargs, fragment):
    with pytest.raises(ValueError, match=fragment):
        oss.Light(**kwargs)


def test_light_problem():
    assert oss.Light().problem() == ""
    assert oss.Light("spot", spot_size=math.pi, spot_blend=1.0).problem("Key") == ""
    p = oss.Light(power=float("nan")).problem("Key")
    assert "light 'Key'" in p and "power" in p
    assert "colour" in oss.Light(color=(1, -1, 1)).problem()
    assert "direction" in oss.Light("sun", direction=(0, 0, 0)).problem()
    assert "spot_size" in oss.Light("spot", spot_size=4.0).problem()
    assert "spot_blend" in oss.Light("spot", spot_blend=-0.5).problem()


def test_sample_point_sun_spot():
    # Point: E = color * P / (4 pi d^2), L toward the light, dist in scene units.
    s = oss.Light("point", position=(1.0, 2.0, 3.0), color=(1.0, 0.5, 0.25), power=500.0).sample((1.0, 2.0, 1.0))
    assert s["dist"] == pytest.approx(2.0, rel=REL)
    assert s["L"] == pytest.approx((0.0, 0.0, 1.0), abs=1e-15)
    assert s["E"] == pytest.approx(tuple(c * 500.0 / (4 * math.pi * 4.0) for c in (1.0, 0.5, 0.25)), rel=REL)
    # Sun: E = color * strength, L = -direction normalised, no distance.
    s = oss.Light("sun", direction=(0.0, 3.0, -4.0), color=(0.9, 0.8, 0.7), power=2.0).sample((5.0, 6.0, 7.0))
    assert s["E"] == pytest.approx((1.8, 1.6, 1.4), rel=REL)
    assert s["L"] == pytest.approx((0.0, -0.6, 0.8), abs=1e-15) and s["dist"] == 0.0
    # Spot: on its axis the point light's E, outside its cone 0.
    spot = oss.Light("spot", position=(0.0, 0.0, 2.0), direction=(0.0, 0.0, -1.0), power=500.0)
    point = oss.Light("point", position=(0.0, 0.0, 2.0), power=500.0)
    assert spot.sample((0.0, 0.0, 0.0))["E"] == pytest.approx(point.sample((0.0, 0.0, 0.0))["E"], rel=REL)
    assert spot.sample((2.0, 0.0, 0.0))["E"] == (0.0, 0.0, 0.0)  # 45 deg off a 22.5 deg half-cone
    # A point at the light: finite, L is the given normal.
    at = point.sample((0.0, 0.0, 2.0), N=(0.0, 1.0, 0.0))
    assert at["L"] == (0.0, 1.0, 0.0) and all(math.isfinite(e) for e in at["E"])


# --- radiance_lit ------------------------------------------------------------

@pytest.mark.parametrize("model", oss.MODELS)
def test_radiance_lit_shapes_and_broadcast(model):
    mdl = oss.make_model(model, oss.Material("skin1"))
    P, N, T, V = _points(200)
    lights = _lights()
    out = mdl.radiance_lit(P, N, T, V, lights, thickness=1e-3)
    assert out.shape == (200, 3) and out.dtype == np.float64
    assert np.all(np.isfinite(out)) and np.all(out >= 0) and np.any(out > 0)
    one = mdl.radiance_lit(P[3], N[3], T[3], V[3], lights, thickness=1e-3)
    assert one.shape == (3,)
    np.testing.assert_array_equal(one, out[3])
    bcast = mdl.radiance_lit(P, N[0], T, V, lights)
    assert bcast.shape == (200, 3)
    np.testing.assert_array_equal(mdl.radiance_lit(P[5], N[0], T[5], V[5], lights), bcast[5])
    # No lights: black.
    np.testing.assert_array_equal(mdl.radiance_lit(P, N, T, V, []), np.zeros((200, 3)))


@pytest.mark.parametrize("model", oss.MODELS)
def test_radiance_lit_is_the_sum_over_lights(model):
    mdl = oss.make_model(model, oss.Material("marble"))
    P, N, T, V = _points(500, seed=1)
    lights = _lights()
    total = mdl.radiance_lit(P, N, T, V, lights, thickness=2e-4)
    parts = sum(mdl.radiance_lit(P, N, T, V, [l], thickness=2e-4) for l in lights)
    np.testing.assert_allclose(total, parts, rtol=REL, atol=1e-300)


def test_oss_front_closed_form():
    # OSS, rho_s = 0, a point light on the normal at distance d: f_d rho_d / pi * E.
    m = oss.Material("skin1", rho_s=0.0, rho_d=0.8)
    mdl = oss.OssModel(m)
    d, power, color = 1.5, 200.0, np.array([1.0, 0.7, 0.4])
    light = oss.Light("point", position=(0.0, 0.0, d), color=color, power=power)
    got = mdl.radiance_lit((0, 0, 0), (0, 0, 1), (1, 0, 0), (0.6, 0, 0.8), [light])
    E = color * power / (4 * math.pi * d * d)
    np.testing.assert_allclose(got, np.array(mdl.f_d) * 0.8 / math.pi * E, rtol=REL)


def test_visibility_shapes():
    mdl = oss.OssModel(oss.Material("skin1"))
    n = 50
    P, N, T, V = _points(n, seed=2)
    lights = _lights()
    full = mdl.radiance_lit(P, N, T, V, lights)
    # (lights,) applies to every point; (n, lights) per point.
    per_light = np.array([1.0, 0.0, 0.5])
    row = mdl.radiance_lit(P, N, T, V, lights, visibility=per_light)
    grid = mdl.radiance_lit(P, N, T, V, lights, visibility=np.tile(per_light, (n, 1)))
    np.testing.assert_array_equal(row, grid)
    want = (mdl.radiance_lit(P, N, T, V, lights[:1]) + 0.5 * mdl.radiance_lit(P, N, T, V, lights[2:]))
    np.testing.assert_allclose(row, want, rtol=REL, atol=1e-300)
    np.testing.assert_array_equal(mdl.radiance_lit(P, N, T, V, lights, visibility=np.ones((n, 3))), full)
    np.testing.assert_array_equal(mdl.radiance_lit(P, N, T, V, lights, visibility=np.zeros(3)), np.zeros((n, 3)))
    # Per point: point i sees only light i % 3.
    vis = np.zeros((n, 3))
    vis[np.arange(n), np.arange(n) % 3] = 1.0
    got = mdl.radiance_lit(P, N, T, V, lights, visibility=vis)
    for i in range(n):
        np.testing.assert_array_equal(got[i], mdl.radiance_lit(P[i], N[i], T[i], V[i], [lights[i % 3]]))
    # Out of [0, 1] and NaN are refused, naming the value (the core clamps them for C++ callers).
    for bad, where in (([2.0, 1.0, 1.0], r"visibility\[0\] = 2:"), ([1.0, -1.0, 1.0], r"visibility\[1\] = -1:"),
                       ([1.0, 1.0, float("nan")], r"visibility\[2\] = nan:")):
        with pytest.raises(ValueError, match=where):
            mdl.radiance_lit(P, N, T, V, lights, visibility=bad)
    # A single point takes (lights,) or (1, lights).
    one = mdl.radiance_lit(P[0], N[0], T[0], V[0], lights, visibility=[[1.0, 0.0, 0.5]])
    np.testing.assert_array_equal(one, row[0])


@pytest.mark.parametrize("visibility", [
    np.ones((50, 4)), np.ones((49, 3)), np.ones(4), np.ones(50), np.ones((50, 3, 1)), "abc",
])
def test_bad_visibility_names_the_argument(visibility):
    mdl = oss.OssModel(oss.Material())
    P, N, T, V = _points(50)
    with pytest.raises(ValueError, match="visibility"):
        mdl.radiance_lit(P, N, T, V, _lights(), visibility=visibility)


def test_bad_points_and_thickness_name_the_argument():
    mdl = oss.BssrdfModel(oss.Material())
    P, N, T, V = _points(10)
    with pytest.raises(ValueError, match=r"N: expected shape \(n, 3\) or \(3,\)"):
        mdl.radiance_lit(P, N[:, :2], T, V, _lights())
    with pytest.raises(ValueError, match="V has 9 points"):
        mdl.radiance_lit(P, N, T, V[:9], _lights())
    for bad in (np.zeros(9), np.zeros((10, 1)), "thick"):
        with pytest.raises(ValueError, match="thickness"):
            mdl.radiance_lit(P, N, T, V, _lights(), thickness=bad)
        with pytest.raises(ValueError, match="thickness"):
            mdl.radiance(P, N, T, V, (0, 0, 1), thickness=bad)


@pytest.mark.parametrize("bad, field", [
    (oss.Light(power=float("nan")), "power"),
    (oss.Light(power=-1.0), "power"),
    (oss.Light(color=(1.0, float("nan"), 1.0)), "colour"),
    (oss.Light(color=(1.0, 1.0, -2.0)), "colour"),
    (oss.Light("sun", color=(float("inf"), 1.0, 1.0)), "colour"),
])
@pytest.mark.parametrize("model", oss.MODELS)
def test_invalid_light_raises_or_is_skipped(model, bad, field):
    mdl = oss.make_model(model, oss.Material("skin1"))
    P, N, T, V = _points(30, seed=3)
    good = _lights()
    with pytest.raises(ValueError) as err:
        mdl.radiance_lit(P, N, T, V, [good[0], bad, good[2]])
    assert "lights[1]" in str(err.value) and field in str(err.value)
    # skip_invalid: the bad light is left out, exactly.
    np.testing.assert_array_equal(mdl.radiance_lit(P, N, T, V, [good[0], bad, good[2]], skip_invalid=True),
                                  mdl.radiance_lit(P, N, T, V, [good[0], good[2]]))


@pytest.mark.parametrize("bad", [
    oss.Light("spot", position=(0.0, 0.0, 1.0), direction=(0.0, 0.0, 1.0), spot_size=float("nan")),
    oss.Light("spot", position=(0.0, 0.0, 1.0), direction=(math.sin(1.745), 0.0, -math.cos(1.745)), spot_size=4.0),
])
def test_skip_invalid_skips_every_light_that_problem_rejects(bad):
    assert bad.problem() != ""
    mdl = oss.OssModel(oss.Material("skin1"))
    got = mdl.radiance_lit((0, 0, 0), (0, 0, 1), (1, 0, 0), (0, 0, 1), [bad], skip_invalid=True)
    np.testing.assert_array_equal(got, np.zeros(3))


# --- thickness ---------------------------------------------------------------

@pytest.mark.parametrize("mm_per_unit", [1000.0, 10.0])
def test_thickness_in_radiance_lit(mm_per_unit):
    # OSS, lit from behind: translucency times exp(-sigma_tr t_mm), t_mm = thickness * mm_per_unit.
    m = oss.Material("skin1", mm_per_unit=mm_per_unit)
    mdl = oss.OssModel(m)
    n = 4
    P = np.zeros((n, 3))
    behind = [oss.Light("sun", direction=(0.0, 0.0, 1.0), power=3.0)]
    t = np.array([0.0, 1e-4, 1e-3, 2e-2])
    got = mdl.radiance_lit(P, (0, 0, 1), (1, 0, 0), (0, 0, 1), behind, thickness=t)
    base = np.array(mdl.f_d) * 20.0 * m.rho_ts / math.pi * 3.0
    want = base[None, :] * np.exp(-_sigma_tr(m)[None, :] * (t[:, None] * mm_per_unit))
    np.testing.assert_allclose(got, want, rtol=REL, atol=1e-300)
    # A scalar, a (1,) array and a full (n,) array of one value agree exactly.
    full = mdl.radiance_lit(P, (0, 0, 1), (1, 0, 0), (0, 0, 1), behind, thickness=np.full(n, 1e-3))
    np.testing.assert_array_equal(mdl.radiance_lit(P, (0, 0, 1), (1, 0, 0), (0, 0, 1), behind, thickness=1e-3), full)
    np.testing.assert_array_equal(mdl.radiance_lit(P, (0, 0, 1), (1, 0, 0), (0, 0, 1), behind, thickness=[1e-3]), full)
    # None is thickness 0.
    np.testing.assert_array_equal(mdl.radiance_lit(P, (0, 0, 1), (1, 0, 0), (0, 0, 1), behind),
                                  mdl.radiance_lit(P, (0, 0, 1), (1, 0, 0), (0, 0, 1), behind, thickness=0.0))


def test_thickness_in_exact_radiance():
    # The exact mode: thickness attenuates only the translucency term of eq. (6).
    m = oss.Material("skin1", mm_per_unit=10.0)
    mdl = oss.OssModel(m)
    P, N, T, V = _points(300, seed=4)
    light = (0.2, 0.4, 1.5)
    t = np.linspace(0.0, 0.05, 300)
    plain = mdl.radiance(P, N, T, V, light)
    thick = mdl.radiance(P, N, T, V, light, thickness=t)
    dL = np.linalg.norm(np.array(light)[None, :] - P, axis=1) * 10.0 / 1000.0
    translucency = np.array(mdl.f_d)[None, :] * (20.0 * m.rho_ts / np.maximum(dL, m.dL_min) ** 2.5)[:, None]
    want = plain - translucency * (1.0 - np.exp(-_sigma_tr(m)[None, :] * (t[:, None] * 10.0)))
    np.testing.assert_allclose(thick, want, rtol=0, atol=REL * np.max(plain))
    # Scalar thickness == (n,) of that value; None == 0.
    np.testing.assert_array_equal(mdl.radiance(P, N, T, V, light, thickness=0.01),
                                  mdl.radiance(P, N, T, V, light, thickness=np.full(300, 0.01)))
    np.testing.assert_array_equal(mdl.radiance(P, N, T, V, light, thickness=0.0), plain)
    # The BRDF model has no far side: thickness changes nothing.
    brdf = oss.BrdfModel(m)
    np.testing.assert_array_equal(brdf.radiance(P, N, T, V, light, thickness=t), brdf.radiance(P, N, T, V, light))
