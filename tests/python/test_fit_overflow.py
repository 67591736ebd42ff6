"""The fit's RMSE of a finite target is finite (issue 25, class 7): with
targets near 1e300 the squared errors overflow a double, and the linear
RMSE was reported as inf; it is now summed scaled (as LAPACK's dnrm2)."""

import math

import numpy as np
import pytest

import oss

N = 6
GEOMETRY = dict(P=np.zeros((N, 3)), N=np.tile([0.0, 0.0, 1.0], (N, 1)), T=np.tile([1.0, 0.0, 0.0], (N, 1)),
                V=np.tile([0.0, 0.6, 0.8], (N, 1)))
EXACT = dict(mode="exact", light_position=(0.0, 0.0, 1.0))


@pytest.mark.parametrize("value", [1e300, -1e300, 1.7e308, 1e160])
def test_fit_errors_of_a_huge_finite_target_are_finite(value):
    target = np.full((N, 3), value)
    e = oss.fit_errors("brdf", oss.Material("skin1"), target=target, **GEOMETRY, **EXACT)
    assert math.isfinite(e["linear"]) and math.isfinite(e["display"]), e
    assert e["linear"] == pytest.approx(abs(value), rel=1e-12)


def test_a_huge_value_among_small_ones_weighs_its_share():
    target = np.zeros((N, 3))
    target[0, 0] = 1e300  # one of 3 N values: RMSE = 1e300 / sqrt(3 N)
    e = oss.fit_errors("brdf", oss.Material("skin1"), target=target, **GEOMETRY, **EXACT)
    assert e["linear"] == pytest.approx(1e300 / math.sqrt(3 * N), rel=1e-9)


def test_ordinary_errors_are_unchanged():
    # The plain sum where it does not overflow: sqrt(mean(e^2)) to the last bit.
    rng = np.random.default_rng(3)
    target = rng.uniform(0.0, 2.0, size=(N, 3))
    material = oss.Material("skin1")
    e = oss.fit_errors("brdf", material, target=target, **GEOMETRY, **EXACT)
    model = oss.BrdfModel(material).radiance(**GEOMETRY, light_position=EXACT["light_position"])
    assert e["linear"] == pytest.approx(math.sqrt(np.mean((np.asarray(model) - target) ** 2)), rel=1e-12)


@pytest.mark.skipif(not oss.FIT_AVAILABLE, reason="this build of oss has no Ceres Solver: no fit")
def test_a_fit_to_a_huge_target_reports_a_finite_rmse():
    target = np.full((N, 3), 1e300)
    r = oss.fit("brdf", oss.Material("skin1"), target=target, max_iterations=3, **GEOMETRY, **EXACT)
    assert math.isfinite(r["rmse"]["linear"]) and math.isfinite(r["rmse"]["display"]), r["rmse"]
