"""oss.fit, oss.fit_errors and oss.fit_parameters (plugin/bind_fit.cpp).

Recovery through the module: known coefficients -> the module's own radiance
on a few thousand points of three spheres -> a fit from a start 20-30% off ->
every free coefficient back within 1%. Then the held-out errors, and bad
arguments: each one a one-line error naming the argument.
"""

import math

import numpy as np
import pytest

import oss

needs_ceres = pytest.mark.skipif(not oss.FIT_AVAILABLE, reason="this build of oss has no Ceres Solver: no fit")

TOLERANCE = 0.01  # relative, per channel: every free coefficient


def _scene(n, seed=1):
    """n points on three spheres, each seen by one of three cameras."""
    rng = np.random.default_rng(seed)
    centres = np.array([[-1.1, 0.0, 0.0], [0.0, 0.2, 0.1], [1.0, -0.1, -0.2]])
    radii = np.array([0.5, 0.6, 0.4])
    cameras = np.array([[0.0, -4.0, 1.0], [3.0, -3.0, 2.0], [-3.0, -2.0, -1.0]])
    P, N, V = [], [], []
    while len(P) < n:
        s, c = rng.integers(3), rng.integers(3)
        nrm = rng.normal(size=3)
        nrm /= np.linalg.norm(nrm)
        p = centres[s] + radii[s] * nrm
        v = cameras[c] - p
        v /= np.linalg.norm(v)
        if nrm @ v >= 0.05:
            P.append(p), N.append(nrm), V.append(v)
    P, N, V = np.array(P), np.array(N), np.array(V)
    T = np.cross([0.2, 0.3, 1.0], N)
    thickness = rng.uniform(0.0003, 0.004, size=n)
    lights = [oss.Light("point", position=(2.0, -3.0, 3.0), power=700.0, color=(1.0, 0.95, 0.9)),
              oss.Light("sun", direction=(1.0, 0.6, -0.4), power=0.6, color=(0.8, 0.9, 1.0)),
              oss.Light("spot", position=(0.0, 3.5, 0.5), direction=(0.0, -3.5, -0.5), power=1500.0, spot_size=1.6)]
    u = rng.uniform(size=(n, len(lights)))
    visibility = np.where(u < 0.8, 1.0, np.where(u < 0.9, 0.0, rng.uniform(size=u.shape)))
    return dict(P=P, N=N, T=T, V=V), lights, visibility, thickness


def _relative(got, want):
    got, want = np.atleast_1d(got), np.atleast_1d(want)
    return float(np.max(np.abs(got - want) / np.abs(want)))


TRUTH = dict(rho_d=0.9, rho_ts=0.04, rho_s=0.3, f_s=(1.0, 0.85, 0.7), d=0.4, alpha_x=0.2, alpha_y=0.35)
# 20-30% off; f_s's largest channel (red) is the one the fit holds (rho_s * f_s).
START = dict(rho_d=0.9 * 1.25, rho_ts=0.04 * 0.75, rho_s=0.3 * 1.3, f_s=(1.0, 0.85 * 0.8, 0.7 * 1.25), d=0.4 * 1.3,
             alpha_x=0.2 * 1.25, alpha_y=0.35 * 0.75)


@needs_ceres
def test_oss_scene_lit_recovery():
    pts, lights, vis, thick = _scene(4000)
    truth = oss.Material("skin1", **TRUTH)
    target = oss.OssModel(truth).radiance_lit(**pts, lights=lights, visibility=vis, thickness=thick)
    r = oss.fit("oss", oss.Material("skin1", **START), **pts, target=target, lights=lights, visibility=vis,
                thickness=thick)
    assert r["converged"], r["termination"]
    assert r["free"] == oss.fit_parameters("oss")["default"]
    assert set(r["values"]) == set(r["start"]) == set(TRUTH)
    for name, want in TRUTH.items():
        assert _relative(r["values"][name], want) < TOLERANCE, (name, r["values"][name], want)
        assert _relative(r["material"].get(name), want) < TOLERANCE, name
        assert _relative(r["start"][name], START[name]) == 0.0
    assert isinstance(r["material"], oss.Material)
    assert r["rmse"]["pixels"] == 4000 and r["rmse"]["display"] < 1e-6 and r["rmse"]["linear"] < 1e-6
    assert r["cost"] < 1e-10 * r["initial_cost"]
    assert r["iterations"] >= r["successful_steps"] >= 1 and r["seconds"] > 0 and r["unknowns"] == 8
    assert r["timing"]["jacobian_evaluations"] >= 1 and r["timing"]["residual_blocks"] == 1
    assert r["gain"] == 1.0 and r["model"] == "oss" and r["mode"] == "scene"


@needs_ceres
def test_bssrdf_exact_recovery_with_gain():
    pts, _, _, _ = _scene(3000, seed=2)
    truth = oss.Material("skin1", k=1.5)
    light = dict(light_position=(0.8, -1.2, 1.2), light_color=(1.0, 0.95, 0.9), L=30.0)
    target = 2.0 * oss.BssrdfModel(truth).radiance(**pts, **light)
    r = oss.fit("bssrdf", oss.Material("skin1", k=1.5 * 1.3), **pts, target=target, mode="exact", gain=1.5,
                **light)
    assert r["free"] == ["k", "gain"]
    assert _relative(r["values"]["k"], 1.5) < TOLERANCE
    assert _relative(r["values"]["gain"], 2.0) < TOLERANCE
    assert _relative(r["gain"], 2.0) < TOLERANCE and r["start"]["gain"] == 1.5
    assert r["material"].k == r["values"]["k"]
    # fit_errors applies the gain: the fitted pair reproduces the target.
    e = oss.fit_errors("bssrdf", r["material"], **pts, target=target, mode="exact", gain=r["gain"], **light)
    assert e["linear"] < 1e-8


@needs_ceres
def test_brdf_isotropic_recovery_and_held_out_errors():
    pts, lights, vis, thick = _scene(3000, seed=3)
    truth = oss.Material("skin1", rho_s=0.25, alpha_x=0.28, alpha_y=0.28, texture_color=(0.72, 0.64, 0.56))
    start = oss.Material("skin1", rho_s=0.25 * 0.75, alpha_x=0.28 * 1.3, alpha_y=0.28 * 1.3,
                         texture_color=(0.9, 0.8, 0.7))
    target = oss.BrdfModel(truth).radiance_lit(**pts, lights=lights, visibility=vis)
    r = oss.fit("brdf", start, **pts, target=target, lights=lights, visibility=vis, threads=1, block_size=700)
    assert r["free"] == ["rho_s", "alpha", "texture_scale"]
    assert _relative(r["values"]["rho_s"], 0.25) < TOLERANCE
    assert _relative(r["values"]["alpha"], 0.28) < TOLERANCE
    assert _relative(r["values"]["texture_scale"], 0.8) < TOLERANCE
    assert _relative(r["material"].texture_color, (0.72, 0.64, 0.56)) < TOLERANCE
    assert r["material"].alpha_x == r["material"].alpha_y and r["threads"] == 1
    assert r["timing"]["residual_blocks"] == 5
    # Held out: other points of the same scene.
    held, _, held_vis, _ = _scene(1000, seed=4)
    held_target = oss.BrdfModel(truth).radiance_lit(**held, lights=lights, visibility=held_vis)
    before = oss.fit_errors("brdf", start, **held, target=held_target, lights=lights, visibility=held_vis)
    after = oss.fit_errors("brdf", r["material"], **held, target=held_target, lights=lights, visibility=held_vis)
    assert before["display"] > 0.01 and after["display"] < 1e-6 and after["pixels"] == 1000


@needs_ceres
def test_bounds_and_free_names():
    pts, lights, vis, thick = _scene(1500, seed=5)
    # Brighter than the table allows: rho_s and texture_scale stop at their bounds.
    target = 1.6 * oss.BrdfModel(oss.Material("skin1", rho_s=1.0)).radiance_lit(**pts, lights=lights)
    r = oss.fit("brdf", oss.Material("skin1", rho_s=0.5, texture_color=(0.8, 0.5, 0.4)), **pts, target=target,
                lights=lights, free=["rho_s", "alpha_x", "alpha_y", "texture_scale"])
    assert r["material"].rho_s == 1.0 and r["values"]["texture_scale"] == pytest.approx(1 / 0.8, rel=1e-15)
    assert 0.001 <= r["material"].alpha_x <= 1 and max(r["material"].texture_color) <= 1.0
    oss.Material(**r["material"].to_dict())  # valid
    with pytest.raises(ValueError, match=r"^free parameters 'foo' \(unknown\), 'k' \(not read by the oss model in "
                                         r"the scene-lit mode\); the oss model fits in the scene-lit mode: sigma_a"):
        oss.fit("oss", oss.Material(), **pts, target=target, lights=lights, free=["d", "foo", "k"])


def test_fit_parameters():
    assert oss.fit_parameters("oss")["default"] == oss.fit_parameters("oss", "exact")["default"]
    assert oss.fit_parameters("oss")["default"] == ["rho_d", "rho_ts", "rho_s", "f_s", "d", "alpha_x", "alpha_y"]
    assert oss.fit_parameters("brdf", "exact")["default"] == ["rho_s", "alpha", "texture_scale"]
    assert oss.fit_parameters("bssrdf", "exact") == {"default": ["k", "gain"],
                                                     "fittable": ["sigma_a", "sigma_s", "eta", "k", "gain"]}
    assert oss.fit_parameters("bssrdf", "scene")["default"] == ["mm_per_unit", "gain"]
    assert "dL_min" in oss.fit_parameters("oss", "exact")["fittable"]
    assert "dL_min" not in oss.fit_parameters("oss", "scene")["fittable"]


def test_without_ceres_the_fit_says_so():
    if oss.FIT_AVAILABLE:
        pytest.skip("this build has Ceres Solver: the fit is available")
    pts, lights, _, _ = _scene(10)
    with pytest.raises(RuntimeError, match="libceres-dev"):
        oss.fit("oss", oss.Material(), **pts, target=np.zeros((10, 3)), lights=lights)


# --- bad arguments ----------------------------------------------------------------

PTS, LIGHTS, VIS, THICK = _scene(8, seed=6)
TARGET = oss.OssModel(oss.Material()).radiance_lit(**PTS, lights=LIGHTS)
GOOD = dict(model="oss", material=oss.Material(), **PTS, target=TARGET, lights=LIGHTS, visibility=VIS,
            thickness=THICK, max_iterations=1)
EXACT = dict(model="oss", material=oss.Material(), **PTS, target=TARGET, mode="exact", light_position=(0, 0, 2),
             max_iterations=1)


def _with_row(a, row, value):
    a = np.array(a, dtype=float)
    a[row] = value
    return a


BAD = [  # (changes to GOOD or EXACT, the argument the message must name, a fragment of it)
    (dict(model="phong"), "model", "unknown model 'phong'"),
    (dict(model=3), "model", "expected a str"),
    (dict(material="skin1"), "material", "expected an oss.Material"),
    (dict(P=np.zeros((8, 2))), "P", "expected shape (n, 3) or (3,)"),
    (dict(N=_with_row(PTS["N"], 5, 0.0)), "N[5]", "expected a direction"),
    (dict(T=_with_row(PTS["T"], 2, math.nan)), "T[2]", "expected finite numbers"),
    (dict(V=np.ones((9, 3))), "V", "V has 9 points, but target has 8"),
    (dict(target=np.zeros((8, 4))), "target", "expected shape (n, 3)"),
    (dict(target=np.zeros((0, 3))), "target", "n >= 1"),
    (dict(target=_with_row(TARGET, 3, (0, math.inf, 0))), "target[3]", "expected finite numbers"),
    (dict(target=np.array([["a", "b", "c"]] * 8)), "target", "dtype"),
    (dict(lights=None), "lights", "missing"),
    (dict(lights=[]), "lights", "empty"),
    (dict(lights=[oss.Light(power=-1.0)]), "lights[0]", "power"),
    (dict(lights="sun"), "lights", "a list of oss.Light"),
    (dict(visibility=np.ones((8, 2))), "visibility", "expected shape (8, 3) or (3,)"),
    (dict(visibility=_with_row(np.ones((8, 3)), 4, (1, 1.5, 1))), "visibility[4, 1]", "0 <= visibility <= 1"),
    (dict(thickness=-1.0), "thickness", "expected a finite thickness >= 0"),
    (dict(thickness=np.ones(7)), "thickness", "expected a number or an array of shape (8,)"),
    (dict(free="rho_d"), "free", "a list of parameter names"),
    (dict(free=[]), "free", "empty"),
    (dict(free=["rho_d", 3]), "free[1]", "expected a str"),
    (dict(free=["rho_x"]), "'rho_x'", "(unknown)"),
    (dict(mode="lit"), "mode", "expected 'scene' or 'exact'"),
    (dict(light_position=(0, 0, 1)), "light_position", "not read in the scene-lit mode"),
    (dict(light_color=(1, 0, 0)), "light_color", "not read in the scene-lit mode"),
    (dict(L=2.0), "L", "not read in the scene-lit mode"),
    (dict(loss="l1"), "loss", "expected one of: huber, cauchy, none"),
    (dict(loss_scale=0.0), "loss_scale", "expected a finite loss_scale > 0"),
    (dict(loss_scale="1"), "loss_scale", "a real number"),
    (dict(exposure=math.nan), "exposure", "expected a finite exposure > 0"),
    (dict(gain=-1.0), "gain", "expected a finite gain > 0"),
    (dict(model="brdf", gain=2.0), "gain", "only the bssrdf model has a gain"),
    (dict(max_iterations=-1), "max_iterations", "expected max_iterations >= 0"),
    (dict(max_iterations=1.5), "max_iterations", "an integer"),
    (dict(threads=True), "threads", "an integer"),
    (dict(block_size=0), "block_size", "expected block_size >= 1"),
    (dict(function_tolerance=-1.0), "function_tolerance", ">= 0"),
    (dict(verbose=1), "verbose", "True or False"),
    (dict(E_front=(0.1, 0.1, 0.1)), "E_back", "missing: the world's light takes E_front and E_back together"),
    (dict(E_front=(0.1, -0.1, 0.1), E_back=(0, 0, 0)), "E_front", "expected finite numbers >= 0"),
    (dict(E_front=np.ones((7, 3)), E_back=(0, 0, 0)), "E_front", "E_front has 7 rows, but target has 8"),
    (dict(E_front=(0, 0, 0), E_back=_with_row(np.ones((8, 3)), 6, (0, math.nan, 0))), "E_back[6]", ">= 0"),
    # The exact mode.
    (dict(EXACT, E_front=(0.1, 0.1, 0.1), E_back=(0, 0, 0)), "E_front, E_back", "not read in the exact mode"),
    (dict(EXACT, light_position=None), "light_position", "missing"),
    (dict(EXACT, light_position=(0, 0, math.nan)), "light_position", "light_position"),
    (dict(EXACT, L=-1.0), "L", "L (light intensity)"),
    (dict(EXACT, lights=LIGHTS), "lights", "not read in the exact mode"),
    (dict(EXACT, visibility=VIS), "visibility", "not read in the exact mode"),
]


FIT_ONLY = {"free", "loss", "loss_scale", "max_iterations", "block_size", "verbose", "function_tolerance"}


@pytest.mark.parametrize("change, name, fragment", BAD, ids=[f"{n}-{i}" for i, (_, n, _) in enumerate(BAD)])
def test_bad_arguments_give_one_line_naming_them(change, name, fragment):
    kwargs = dict(EXACT if change.get("mode") == "exact" else GOOD)
    kwargs.update(change)
    calls = [oss.fit] if oss.FIT_AVAILABLE else []
    # fit_errors takes the data arguments of fit, and any gain >= 0 for any model.
    if not FIT_ONLY & set(change) and "gain" not in change:
        calls.append(oss.fit_errors)
    for func in calls:
        args = {k: v for k, v in kwargs.items() if func is oss.fit or k != "max_iterations"}
        with pytest.raises((ValueError, TypeError)) as err:
            func(**args)
        msg = str(err.value)
        assert len(msg.splitlines()) == 1, msg
        assert name in msg and fragment in msg, f"{func.__name__}: {msg}"


def test_bad_argument_lists():
    for call in (lambda: oss.fit(), lambda: oss.fit(**GOOD, colour=1), lambda: oss.fit_errors(**EXACT, free=None),
                 lambda: oss.fit_parameters(), lambda: oss.fit_parameters("oss", "scene", 3)):
        with pytest.raises(TypeError) as err:
            call()
        assert len(str(err.value).splitlines()) == 1, str(err.value)
    with pytest.raises(ValueError, match="^mode = 'lit': expected 'scene' or 'exact'$"):
        oss.fit_parameters("oss", "lit")


@needs_ceres
def test_fit_errors_gain_of_zero_and_threads():
    e0 = oss.fit_errors(**{k: v for k, v in GOOD.items() if k != "max_iterations"}, gain=0.0)
    assert e0["linear"] == pytest.approx(float(np.sqrt(np.mean(TARGET ** 2))), rel=1e-12)
    one = oss.fit_errors(**{k: v for k, v in GOOD.items() if k != "max_iterations"}, threads=1)
    two = oss.fit_errors(**{k: v for k, v in GOOD.items() if k != "max_iterations"}, threads=2)
    assert one == two


@needs_ceres
def test_world_light_is_each_models_ambient_term():
    """E_front and E_back add the model's radiance_ambient to its lights'
    radiance (core/include/oss/fit.h, FitData): a target rendered with a
    world fits back to its coefficient, and one value (3,) is that value at
    every point."""
    kw = {k: v for k, v in GOOD.items() if k not in ("max_iterations", "material")}
    truth = oss.Material("marble")
    model = oss.make_model("oss", truth)
    E_f, E_b = np.tile((0.4, 0.42, 0.5), (8, 1)), (0.05, 0.05, 0.06)
    lit = np.asarray(model.radiance_lit(PTS["P"], PTS["N"], PTS["T"], PTS["V"], LIGHTS, visibility=VIS,
                                        thickness=THICK))
    world = np.asarray(model.radiance_ambient(PTS["P"], PTS["N"], PTS["T"], PTS["V"], E_f, E_b, thickness=THICK))
    kw["target"] = lit + world
    assert oss.fit_errors(material=truth, **kw, E_front=E_f, E_back=E_b)["linear"] == 0.0
    assert oss.fit_errors(material=truth, **kw, E_front=E_f[0], E_back=E_b)["linear"] == 0.0
    assert oss.fit_errors(material=truth, **kw)["linear"] == pytest.approx(
        float(np.sqrt(np.mean(world ** 2))), rel=1e-9)
    r = oss.fit(material=oss.Material("marble", rho_d=1.5), **kw, E_front=E_f, E_back=E_b, free=["rho_d"])
    assert r["values"]["rho_d"] == pytest.approx(truth.rho_d, rel=1e-6)
