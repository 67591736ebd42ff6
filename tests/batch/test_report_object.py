"""oss-compare's object metrics and fidelity against cost (oss_compare.metrics,
oss_compare.fidelity, report.build), on synthetic images whose answers are
known: no Blender. The object is the truth's fully covered pixels; its SSIM
averages scikit-image's map where the whole 7x7 window lies on them."""

import json
import os

import numpy as np
import pytest

from oss_compare import fidelity, job as jobs, metrics, report
from oss_compare.images import to_display

H, W = 40, 56
OBJECT = (slice(8, 32), slice(10, 46))   # alpha 1
EDGE = (slice(7, 33), slice(9, 47))      # the ring around it: alpha 0.75 (an anti-aliased outline)


def _srgb_inverse(d):
    """The sRGB transfer function's inverse (IEC 61966-2-1): display -> linear."""
    d = np.asarray(d, dtype=np.float64)
    return np.where(d <= 0.04045, d / 12.92, ((d + 0.055) / 1.055) ** 2.4)


def _texture(seed=0):
    """Display-referred RGB in [0.3, 0.8]: smooth, with a little noise."""
    rng = np.random.default_rng(seed)
    y, x = np.mgrid[0:H, 0:W]
    d = np.stack([0.55 + 0.2 * np.sin(x / 5.0), 0.5 + 0.15 * np.cos(y / 4.0), 0.45 + 0.1 * np.sin((x + y) / 7.0)], -1)
    return np.clip(d + 0.02 * rng.standard_normal(d.shape), 0.3, 0.8)


def _rgba(rgb, alpha):
    return np.dstack([rgb, alpha]).astype(np.float32)


def _alpha():
    a = np.zeros((H, W))
    a[EDGE] = 0.75
    a[OBJECT] = 1.0
    return a


def _truth():
    return _rgba(_srgb_inverse(_texture()), _alpha())


def _with_background(image, rgb):
    """image with every pixel outside the object replaced by rgb's (edge ring and background)."""
    out = image.copy()
    outside = image[:, :, 3] < metrics.OBJECT_ALPHA
    out[outside, :3] = rgb[outside]
    return out


def _metrics(image, truth):
    return metrics.metrics(image, truth, to_display(truth))


def test_an_identical_object_on_another_background_is_perfect_on_the_object_only():
    truth = _truth()
    other = _with_background(truth, np.full((H, W, 3), 0.9))
    m = _metrics(other, truth)
    assert m["object"]["rmse_display"] == 0.0
    assert m["object"]["ssim"] == pytest.approx(1.0, abs=1e-9)
    # Full frame: the edge ring (alpha 0.75) counts, and SSIM's windows reach the background.
    assert m["rmse"] > 0.01 and m["ssim"] < 0.99
    assert m["object"]["pixels"] == 24 * 36 and m["object"]["ssim_pixels"] == (24 - 6) * (36 - 6)


def test_a_constant_display_offset_gives_the_analytic_display_rmse():
    truth = _truth()
    offset = 0.05
    moved = truth.copy()
    moved[:, :, :3] = _srgb_inverse(_texture() + offset)
    m = _metrics(moved, truth)
    # Every object pixel and channel is `offset` brighter on the display: RMSE = offset. Blender's
    # sRGB view is a 65561-entry LUT, within 2e-7 of the analytic curve above 0.2 in display.
    assert m["object"]["rmse_display"] == pytest.approx(offset, abs=1e-6)


def test_the_object_ssim_ignores_the_background_and_counts_whole_windows_only():
    from skimage.metrics import structural_similarity
    truth = _truth()
    image = truth.copy()
    image[:, :, :3] = _srgb_inverse(np.clip(_texture() + 0.03 * np.random.default_rng(5).standard_normal((H, W, 3)),
                                            0.0, 1.0))
    base = _metrics(image, truth)
    # Brute force: the pixels whose 7x7 window (inside the image) lies on the object.
    obj = truth[:, :, 3] >= metrics.OBJECT_ALPHA
    inner = np.zeros_like(obj)
    for y in range(3, H - 3):
        for x in range(3, W - 3):
            inner[y, x] = obj[y - 3:y + 4, x - 3:x + 4].all()
    a, b = to_display(image), to_display(truth)
    _, full = structural_similarity(a, b, win_size=7, data_range=1.0, channel_axis=2, full=True)
    assert base["object"]["ssim"] == pytest.approx(float(full[inner].mean()), rel=1e-12)
    assert base["object"]["ssim_pixels"] == int(inner.sum())
    # Any background leaves it as it is; the full-frame SSIM moves.
    for seed in (1, 2):
        noise = np.random.default_rng(seed).uniform(0.0, 3.0, (H, W, 3))
        m = _metrics(_with_background(image, noise), truth)
        assert m["object"]["ssim"] == base["object"]["ssim"]
        assert m["object"]["rmse_display"] == base["object"]["rmse_display"]
        assert m["ssim"] != base["ssim"]


def test_an_object_cut_by_the_frame_keeps_its_windows_at_the_edge():
    """scikit-image's windows read the image mirrored at its edge: where the
    object reaches the edge, a window there reads object pixels only."""
    truth = _truth()
    truth[:, :, 3] = 0.0
    truth[8:32, 0:30, 3] = 1.0   # the object touches the left edge
    image = truth.copy()
    image[:, :, :3] *= 1.1
    inside = metrics.window_inside(truth[:, :, 3] >= metrics.OBJECT_ALPHA)
    assert inside[11:29, 0:27].all() and inside.sum() == 18 * 27
    base = _metrics(image, truth)["object"]
    other = _metrics(_with_background(image, np.full((H, W, 3), 2.0)), truth)["object"]
    assert other["ssim"] == base["ssim"] and base["ssim_pixels"] == 18 * 27


def test_an_object_too_thin_for_a_window_has_no_ssim_but_an_rmse():
    truth = _truth()
    truth[:, :, 3] = 0.0
    truth[10:30, 20:25, 3] = 1.0  # five pixels wide: no 7x7 window fits
    m = _metrics(truth, truth)["object"]
    assert m["ssim"] is None and m["ssim_pixels"] == 0 and m["rmse_display"] == 0.0 and m["pixels"] == 100
    assert metrics.object_mean([m, {"ssim": 0.5, "rmse_display": 0.25}]) == {"ssim": 0.5, "rmse_display": 0.125}


def test_the_fidelity_cost_points_of_hand_made_rows():
    summary = [{"model": "oss", "engine": "eevee", "object": {"ssim": 0.9, "rmse_display": 0.1},
                "held_out": {"object": {"ssim": 0.8, "rmse_display": 0.2}}},
               {"model": "principled-sss", "engine": "eevee", "object": {"ssim": 0.7, "rmse_display": 0.3},
                "held_out": {"object": {"ssim": 0.6, "rmse_display": 0.4}}},
               {"model": "oss", "engine": "cycles", "object": {"ssim": 0.5, "rmse_display": 0.5}}]
    timing = [{"model": "oss", "engine": "eevee", "mean": 0.3},
              {"model": "principled-sss", "engine": "eevee", "mean": 1.2},
              {"model": "oss", "engine": "cycles", "mean": 9.0}]
    floor = [{"frame": 1, "object": {"ssim": 0.99, "rmse_display": 0.01}},
             {"frame": 2, "object": {"ssim": 0.97, "rmse_display": 0.03}}]
    e = fidelity.for_engine("eevee", summary, timing, floor, True, held_frames=[2])
    assert e["note"] is None and e["frames"] == "held_out" and e["reference"]["mean_seconds"] == 1.2
    assert [(p["model"], p["cost_vs_principled_sss"], p["object_ssim"], p["object_rmse_display"])
            for p in e["points"]] == [("oss", 0.25, 0.8, 0.2), ("principled-sss", 1.0, 0.6, 0.4)]
    assert e["noise_floor"] == {"ssim": 0.97, "rmse_display": 0.03}
    every = fidelity.for_engine("eevee", summary, timing, floor, True)
    assert every["frames"] == "all" and every["points"][0]["object_ssim"] == 0.9
    assert every["noise_floor"]["ssim"] == pytest.approx(0.98)
    assert "no frame time" in fidelity.for_engine("cycles", summary, timing, floor, True)["note"]
    assert "not in the run" in fidelity.for_engine("eevee", summary, timing, floor, False)["note"]


# A synthetic run folder: the EXRs, the ground truth's halves and timings.jsonl that report.build reads.

def _write_exr(path, rgba):
    import OpenImageIO as oiio
    os.makedirs(os.path.dirname(path), exist_ok=True)
    buf = oiio.ImageBuf(oiio.ImageSpec(rgba.shape[1], rgba.shape[0], 4, oiio.FLOAT))
    buf.set_pixels(oiio.ROI(), np.ascontiguousarray(rgba, dtype=np.float32))
    assert buf.write(path), buf.geterror()


SECONDS = {"oss": 0.5, "oss-fitted": 0.6, "principled-sss": 2.0, "groundtruth": 30.0}


def _run(tmp_path, models, frames=(1,), fit=False):
    job = jobs.Job(scene="character", camera="closeup", models=models, engines=("eevee",), frames=frames,
                   resolution=(W, H), out=str(tmp_path / "cmp"), samples=1, groundtruth_samples=4, fit=fit)
    truth = _truth()
    rng = np.random.default_rng(3)
    records = []
    for frame in frames:
        noise = 0.01 * rng.standard_normal((H, W, 3))
        halves = [truth.copy(), truth.copy()]
        halves[0][:, :, :3] += noise
        halves[1][:, :, :3] -= noise
        gt = job.image_path("cycles", "groundtruth", frame)
        _write_exr(gt, truth)
        for path, half in zip(jobs.halves_paths(gt), halves):
            _write_exr(path, half)
        records.append({"model": "groundtruth", "engine": "cycles", "frame": frame, "seconds": SECONDS["groundtruth"]})
        for k, model in enumerate(m for m in job.rows() if m != "groundtruth"):
            image = truth.copy()
            image[:, :, :3] *= 0.7 + 0.1 * k + 0.05 * frame   # each model and frame its own error
            _write_exr(job.image_path("eevee", model, frame), image)
            records.append({"model": model, "engine": "eevee", "frame": frame, "seconds": SECONDS[model],
                            "compile_seconds": None, "peak_mb": 100.0})
    with open(os.path.join(job.out, "timings.jsonl"), "w") as f:
        f.writelines(json.dumps(r) + "\n" for r in records)
    index = report.build(job)
    return job, json.load(open(os.path.join(job.out, "metrics.json"))), open(index).read()


def test_the_report_has_object_metrics_and_fidelity_against_cost(tmp_path):
    job, data, html = _run(tmp_path, ("oss", "principled-sss", "groundtruth"))
    rows = {r["model"]: r for r in data["metrics"]}
    assert set(rows) == {"oss", "principled-sss"}
    for r in rows.values():
        assert 0.0 < r["object"]["ssim"] < 1.0 and r["object"]["rmse_display"] > 0.0
        assert set(r) >= {"rmse", "rmse_exposure", "exposure_scale", "psnr", "ssim"}  # the full frame's, as before
    for m in data["per_frame"] + data["noise_floor"]:
        assert set(m["object"]) == {"ssim", "rmse_display", "pixels", "ssim_pixels"}
    assert data["noise_floor_summary"]["object"]["ssim"] == data["noise_floor"][0]["object"]["ssim"]
    # oss-compare prints the floor after the report: the object's SSIM and display RMSE, every frame.
    floor = data["noise_floor_summary"]["object"]
    assert report.noise_floor_text(job) == (
        f"oss-compare: the ground truth's noise floor (one half of its {job.groundtruth_samples} samples against "
        f"the other), frames {', '.join(str(f['frame']) for f in data['noise_floor'])}: object SSIM "
        f"{floor['ssim']:.3f}, display RMSE {floor['rmse_display']:.4f}")
    assert data["object_mask"] == {"full_frame_alpha_above": 0.5, "object_alpha_at_least": 0.999, "ssim_window": 7}
    # The truth's noise: the halves differ by 2 x 0.01 N(0, 1) per channel, so the mean's RMSE is about 0.01.
    assert data["groundtruth_noise_rmse_object"][0] == pytest.approx(0.01, rel=0.1)
    entry = data["fidelity_cost"]["eevee"]
    assert entry["note"] is None and entry["frames"] == "all" and entry["plot"] == "fidelity_cost_eevee.png"
    points = {p["model"]: p for p in entry["points"]}
    assert points["oss"]["cost_vs_principled_sss"] == pytest.approx(0.25)
    assert points["principled-sss"]["cost_vs_principled_sss"] == pytest.approx(1.0)
    for model, p in points.items():
        assert p["object_ssim"] == rows[model]["object"]["ssim"]
        assert p["object_rmse_display"] == rows[model]["object"]["rmse_display"]
    assert entry["noise_floor"] == data["noise_floor_summary"]["object"]
    plot = os.path.join(job.out, entry["plot"])
    with open(plot, "rb") as f:
        assert f.read(8) == b"\x89PNG\r\n\x1a\n"
    assert os.path.getsize(plot) > 10000
    assert "<h2>Fidelity against cost</h2>" in html and "src='fidelity_cost_eevee.png'" in html
    assert "object SSIM" in html and not [f for f in os.listdir(job.out) if ".tmp" in f]


def test_held_out_frames_carry_the_object_metrics_into_the_fidelity_plot(tmp_path):
    job, data, html = _run(tmp_path, ("oss", "principled-sss", "groundtruth"), frames=(1, 2), fit=True)
    rows = {r["model"]: r for r in data["metrics"]}
    assert set(rows) == {"oss", "principled-sss", "oss-fitted"}
    for r in rows.values():
        assert r["held_out"]["frames"] == [2] and r["train"]["frames"] == [1]
        assert r["held_out"]["object"]["ssim"] != r["object"]["ssim"]  # frame 2's error differs from frame 1's
    entry = data["fidelity_cost"]["eevee"]
    assert entry["frames"] == "held_out"
    for p in entry["points"]:
        assert p["object_ssim"] == rows[p["model"]]["held_out"]["object"]["ssim"]
    assert {p["model"]: p["cost_vs_principled_sss"] for p in entry["points"]} == pytest.approx(
        {"oss": 0.25, "oss-fitted": 0.3, "principled-sss": 1.0})
    held_floor = [f for f in data["noise_floor"] if f["frame"] == 2][0]["object"]
    assert entry["noise_floor"] == {"ssim": held_floor["ssim"], "rmse_display": held_floor["rmse_display"]}
    assert data["noise_floor_summary"]["held_out"]["frames"] == [2]
    assert "Held-out frames" in html and os.path.isfile(os.path.join(job.out, entry["plot"]))


def test_without_principled_sss_the_plot_is_skipped_with_a_note(tmp_path):
    job, data, html = _run(tmp_path, ("oss", "groundtruth"))
    entry = data["fidelity_cost"]["eevee"]
    assert entry["plot"] is None and entry["points"] == [] and "principled-sss is not in the run" in entry["note"]
    assert not os.path.exists(os.path.join(job.out, fidelity.plot_name("eevee")))
    assert "no plot: principled-sss is not in the run" in html
    assert data["metrics"][0]["object"]["rmse_display"] > 0.0
