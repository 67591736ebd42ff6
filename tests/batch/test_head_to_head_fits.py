"""The head-to-head's fits (bench/head_to_head_fits.py), no browser: the
core's fit rebuilt from an oss-compare fit file, three.js's check of the
steps toward it, and the competitors' colour fits on synthetic pixels."""

import json
import os
import sys

import numpy as np
import pytest

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
sys.path[:0] = [os.path.join(ROOT, "bench"), os.path.join(ROOT, "compare"), os.path.join(ROOT, "python-addon")]

import head_to_head_fits as h  # noqa: E402
from oss_material.native import load  # noqa: E402

FREE = {"rho_d": 2.5, "rho_ts": 0.05, "d": 3.0, "sigma_s": [0.5, 0.6, 0.7], "alpha": 0.12}
BOUNDARY = {"rho_s": 0.017, "f_s": [1.0, 1.0, 1.0]}


def _fit_file(tmp_path, kept_t, values=None):
    """An oss-compare fit file of the marble preset: the core's fit FREE, the
    file's own values those of EEVEE's kept step (`values`: else the fit's)."""
    oss = load()
    fitted = oss.Material("marble").to_dict() | BOUNDARY | {k: v for k, v in FREE.items() if k != "alpha"} | \
        {"alpha_x": FREE["alpha"], "alpha_y": FREE["alpha"]}
    path = str(tmp_path / "oss-fitted.json")
    fit = {"free": list(FREE), "values": FREE, "boundary": BOUNDARY, "train_frames": [1, 41, 81],
           "render_check": {"kept_t": kept_t}}
    oss.save_preset_file(path, oss.Material(**(values or fitted)), "oss", "scene", name="marble oss fitted",
                         base_preset="marble", fit=fit)
    return path, fitted


def test_core_fit_rebuilds_the_fit_and_checks_it_against_a_kept_t_of_1(tmp_path):
    oss = load()
    path, fitted = _fit_file(tmp_path, 1.0)
    base, values, kept, train = h.core_fit(oss, path)
    assert (base, kept, train) == ("marble", 1.0, [1, 41, 81])
    assert values["alpha_x"] == values["alpha_y"] == pytest.approx(0.12, rel=1e-12)
    assert values["rho_s"] == pytest.approx(0.017, rel=1e-12)
    assert values["sigma_s"] == pytest.approx((0.5, 0.6, 0.7), rel=1e-12)
    # A file whose values are not its fit's, though it says EEVEE kept t = 1: refused in one line.
    wrong = oss.Material(**(fitted | {"rho_d": 2.6})).to_dict()
    path, _ = _fit_file(tmp_path, 1.0, values=wrong)
    with pytest.raises(SystemExit, match=r"oss-fitted.json: the fit's values rebuilt differ .* by 0.038"):
        h.core_fit(oss, path)


def test_core_fit_with_eevee_keeping_the_preset_still_gives_the_core_fit(tmp_path):
    oss = load()
    path, _ = _fit_file(tmp_path, 0.0, values=oss.Material("marble").to_dict())
    _, values, kept, _ = h.core_fit(oss, path)
    assert kept == 0.0 and values["rho_d"] == pytest.approx(2.5, rel=1e-12)
    # The half step lies between the preset and the fit as render_check's path puts it (geometric).
    half = h.blend(oss.Material("marble").to_dict(), values, 0.5)
    assert half["rho_d"] == pytest.approx((oss.Material("marble").rho_d * 2.5) ** 0.5, rel=1e-12)
    assert half["ward_variant"] == "original"


def test_core_fit_refuses_files_it_cannot_read(tmp_path):
    oss = load()
    path = str(tmp_path / "plain.json")
    oss.save_preset_file(path, oss.Material("marble"), "oss", "scene", name="plain", base_preset="marble")
    with pytest.raises(SystemExit, match=r"plain.json: not an oss-compare fit file"):
        h.core_fit(oss, path)
    bad = str(tmp_path / "bad.json")
    oss.save_preset_file(bad, oss.Material("marble"), "oss", "scene", name="bad", base_preset="marble",
                         fit={"values": {"rho_q": 1.0}})
    with pytest.raises(SystemExit, match=r"bad.json: fit.values names 'rho_q', which is not a parameter"):
        h.core_fit(oss, bad)
    assert json.load(open(bad))["fit"]["values"] == {"rho_q": 1.0}  # nothing written back


@pytest.mark.parametrize("errors, kept", [
    ({0.0: {1: 0.05, 41: 0.05}, 1.0: {1: 0.04, 41: 0.05}, 0.5: {1: 0.01, 41: 0.01}}, 1.0),  # ties count
    ({0.0: {1: 0.05, 41: 0.05}, 1.0: {1: 0.01, 41: 0.0501}, 0.5: {1: 0.04, 41: 0.049}}, 0.5),
    ({0.0: {1: 0.05, 41: 0.05}, 1.0: {1: 0.06, 41: 0.01}, 0.5: {1: 0.06, 41: 0.01},
      0.25: {1: 0.051, 41: 0.01}}, 0.0),
])
def test_pick_step_keeps_the_first_step_no_worse_on_every_training_frame(errors, kept):
    assert h.pick_step(errors, [1, 41]) == kept


def test_display_fit_recovers_a_colour_and_stays_non_negative():
    rng = np.random.default_rng(3)
    base = rng.uniform(0.0, 0.05, (500, 3))
    white = base + rng.uniform(0.1, 0.6, (500, 3))
    truth = np.array([0.8, 0.4, 0.2])
    ref = h.affine(base, [white], np.array([truth]))
    c = h.fit_display(ref, base, [white])
    assert c[0] == pytest.approx(truth, abs=1e-6)
    # A reference darker than the base: the coefficient stops at 0.
    assert h.fit_display(base * 0.5, base, [white])[0] == pytest.approx(0.0, abs=1e-9)
