"""--fit's check of what renders (oss_compare.render_check), with a stand-in
renderer whose image of a row is the truth plus an error set by the row's
values: no Blender. A fit whose values render worse than unfitted steps back
towards the unfitted values until it renders no worse; one that renders
better is kept as fitted; the preset file records every step."""

import json
import os

import numpy as np
import pytest

from oss_compare import job as jobs
from oss_compare import render_check
from oss_material.native import load

H, W = 24, 32
TRUTH = 0.18  # linear grey of the truth's object


def _write(path, rgba):
    import OpenImageIO as oiio
    os.makedirs(os.path.dirname(path), exist_ok=True)
    buf = oiio.ImageBuf(oiio.ImageSpec(W, H, 4, oiio.FLOAT))
    buf.set_pixels(oiio.ROI(), rgba.astype(np.float32))
    assert buf.write(path), buf.geterror()


def _image(offset):
    """The object (rows 4-20, columns 6-26) at TRUTH + offset, alpha 1; the rest transparent."""
    px = np.zeros((H, W, 4))
    px[4:20, 6:26, :3] = TRUTH + offset
    px[4:20, 6:26, 3] = 1.0
    return px


def _job(tmp_path):
    job = jobs.Job(scene="bunny", models=("oss", "groundtruth"), engines=("eevee",), frames=(1, 2, 3),
                   out=str(tmp_path), fit=True, fit_frames=(1, 3))
    for f in job.frames:
        _write(job.image_path("cycles", "groundtruth", f), _image(0.0))
    return job


def _entry(job, row, values):
    native = load()
    path = os.path.join(job.out, "fit", f"{row}.json")
    os.makedirs(os.path.dirname(path), exist_ok=True)
    native.save_preset_file(path, native.Material(**values), "oss", "scene", name="n", base_preset="marble",
                            fit={"train_frames": [1, 3]})
    return {"file": path, "name": "n", "values": values, "fit": {"train_frames": [1, 3]}}


def _renderer(job, error_of, calls):
    """render(images): each image's error is error_of(the row's values at
    the time it renders): the unfitted row's, or the entry's."""
    def render(todo, again=False):
        calls.append((len(todo), again))
        for engine, row, frame, path in todo:
            _write(path, _image(error_of(row, frame)))
        return None
    return render


def test_blend_interpolates_numbers_and_colours_and_keeps_the_rest():
    a = {"sigma_s": (1.0, 2.0, 3.0), "alpha_x": 0.3, "ward_variant": "original", "L_all": False, "d": 0.0,
         "g": -0.5}
    b = {"sigma_s": (3.0, 2.0, 1.0), "alpha_x": 0.1, "ward_variant": "duer", "L_all": True, "d": 4.0, "g": 0.5}
    m = render_check.blend(a, b, 0.25)
    # Positive at both ends: geometric (a^0.75 b^0.25); else linear.
    assert m["sigma_s"] == pytest.approx([3.0 ** 0.25, 2.0, 3.0 ** 0.75]) and m["alpha_x"] == pytest.approx(
        0.3 ** 0.75 * 0.1 ** 0.25)
    assert m["d"] == pytest.approx(1.0) and m["g"] == pytest.approx(-0.25)
    assert m["ward_variant"] == "duer" and m["L_all"] is True
    assert render_check.blend(a, b, 0.0)["sigma_s"] == pytest.approx(a["sigma_s"])
    assert render_check.blend(a, b, 1.0)["sigma_s"] == pytest.approx(b["sigma_s"])


def test_the_rendered_error_is_the_objects_display_rmse(tmp_path):
    job = _job(tmp_path)
    for f in job.frames:
        _write(job.image_path("eevee", "oss", f), _image(0.1))
    from oss_compare.images import to_display
    want = float(to_display(_image(0.1))[5, 7, 0] - to_display(_image(0.0))[5, 7, 0])
    assert render_check.rendered_error(job, "oss", [1, 3]) == pytest.approx(want, rel=1e-5)
    assert render_check.rendered_error(job, "oss-fitted", [1, 3]) is None  # not rendered


def _check(tmp_path, fitted_sigma, error):
    """The check of one fitted row whose rendered error is error(sigma_s[0])
    (or error(sigma_s[0], frame) where it takes two arguments)."""
    native = load()
    job = _job(tmp_path)
    unfitted = native.Material("marble").to_dict()
    fitted = dict(unfitted, sigma_s=(fitted_sigma,) * 3)
    rows = {"oss-fitted": _entry(job, "oss-fitted", fitted)}
    calls = []

    def error_of(row, frame):
        values = unfitted if row == "oss" else rows[row]["values"]
        return error(values["sigma_s"][0], frame) if error.__code__.co_argcount == 2 else error(values["sigma_s"][0])
    for f in job.frames:  # the first pass: the unfitted row
        _write(job.image_path("eevee", "oss", f), _image(error_of("oss", f)))
    code = render_check.check(job, rows, "marble", _renderer(job, error_of, calls), os.path.isfile,
                              log=lambda line: None)
    assert code is None
    with open(rows["oss-fitted"]["file"]) as f:
        record = json.load(f)["fit"]["render_check"]
    return rows["oss-fitted"], record, calls, unfitted


def test_a_fit_that_renders_better_is_kept(tmp_path):
    entry, record, calls, unfitted = _check(tmp_path, 3.0, lambda s: 0.1 / s)  # larger sigma_s: closer
    assert record["kept_t"] == 1.0 and len(record["steps"]) == 1
    assert entry["values"]["sigma_s"][0] == pytest.approx(3.0)
    assert calls == [(2, False)]  # the training frames 1 and 3, once
    assert record["steps"][0]["error"] < record["unfitted"]


def test_a_fit_that_renders_worse_steps_back_until_no_worse(tmp_path):
    # The unfitted marble's sigma_s is 2.19; the error grows past 2.7.
    entry, record, calls, unfitted = _check(tmp_path, 4.0, lambda s: 0.02 + 0.2 * max(0.0, s - 2.7))
    ts = [s["t"] for s in record["steps"]]
    assert ts == [1.0, 0.5, 0.25]  # 4.0 worse, 2.96 worse, 2.546 no worse than unfitted
    assert record["kept_t"] == 0.25
    assert entry["values"]["sigma_s"][0] == pytest.approx(unfitted["sigma_s"][0] ** 0.75 * 4.0 ** 0.25)
    assert record["steps"][-1]["error"] <= record["unfitted"] + 1e-12
    assert calls == [(2, False), (2, True), (2, True)]
    native = load()
    kept = native.load_preset_file(entry["file"]).material
    assert kept.sigma_s[0] == pytest.approx(entry["values"]["sigma_s"][0])


def test_a_fit_that_never_renders_as_well_falls_back_to_the_unfitted_values(tmp_path):
    entry, record, calls, unfitted = _check(tmp_path, 4.0, lambda s: 0.02 + 0.2 * abs(s - 2.0))
    assert [s["t"] for s in record["steps"]] == [1.0, 0.5, 0.25, 0.0]
    assert record["kept_t"] == 0.0
    assert entry["values"]["sigma_s"] == pytest.approx(list(unfitted["sigma_s"]))


def test_a_fit_may_not_buy_one_training_frame_with_another(tmp_path):
    # Pooled, the fit renders better (frame 1 gains 0.01 per unit of sigma_s,
    # frame 3 loses 0.004), but frame 3 renders worse at every t > 0.
    entry, record, calls, unfitted = _check(
        tmp_path, 4.0, lambda s, f: 0.03 + (s - 2.19) * (-0.01 if f == 1 else 0.004))
    first = record["steps"][0]
    assert first["error"] < record["unfitted"]  # better pooled
    assert first["frames"]["3"] > record["unfitted_frames"]["3"]  # worse on frame 3
    assert [s["t"] for s in record["steps"]] == [1.0, 0.5, 0.25, 0.0] and record["kept_t"] == 0.0
