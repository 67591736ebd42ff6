"""oss-compare --fit and oss-fit end to end, at a tiny resolution: the
captures (the fit's data), the preset files, the fitted rows, the held-out
split and the regions in the report, resuming without refitting, oss-fit on
the run's data, and the errors of bad fit options."""

import json
import os
import subprocess

import numpy as np
import pytest

OSS_COMPARE = os.environ.get("OSS_COMPARE", "oss-compare")
OSS_FIT = os.path.join(os.path.dirname(OSS_COMPARE), "oss-fit")
TINY = ["--scene", "character", "--camera", "closeup", "--engines", "eevee", "--frames", "1,61",
        "--resolution", "64x36", "--samples", "1", "--groundtruth-samples", "8"]
MODELS = "brdf,bssrdf,oss,groundtruth"


def run(cmd, *args, check=True):
    p = subprocess.run([cmd, *args], capture_output=True, text=True, timeout=900)
    if check and p.returncode != 0:
        raise AssertionError(f"{cmd} {' '.join(args)} -> {p.returncode}\n{p.stdout[-3000:]}\n{p.stderr[-3000:]}")
    return p


@pytest.fixture(scope="module")
def fitted(tmp_path_factory):
    out = str(tmp_path_factory.mktemp("fit") / "cmp")
    p = run(OSS_COMPARE, *TINY, "--models", MODELS, "--fit", "--out", out)
    return out, p


def test_captures_hold_the_character(fitted):
    out, _ = fitted
    import sys
    sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "python-addon"))
    from oss_compare import capture
    for frame in (1, 61):
        c = capture.load(os.path.join(out, "fit", f"capture_{frame:04d}.npz"))
        meta = c["meta"]
        assert (meta["width"], meta["height"], meta["frame"], meta["camera"]) == (64, 36, frame, "CloseUp")
        assert meta["regions"] == ["face", "hands"] and meta["light_names"] == ["Key"]
        n = len(c["P"])
        assert 200 < n < 64 * 36  # the close-up's character pixels
        # Unit vectors to the encoding's precision; points on the 1.8 m body.
        for k in ("N", "V"):
            assert np.abs(np.linalg.norm(c[k], axis=1) - 1.0).max() < 1e-3, k
        assert np.all(np.abs(c["P"][:, :2]) < 0.45) and np.all((c["P"][:, 2] > 0.8) & (c["P"][:, 2] < 1.85))
        assert np.all((c["thickness"] > 0.05) & (c["thickness"] < 0.7))  # the bake's range, in m
        assert set(np.unique(c["visibility"])) == {0.0, 1.0}
        # The points face the camera (V . N > 0 up to the pixel's centre).
        assert np.mean(np.sum(c["N"] * c["V"], axis=1) > 0.0) > 0.98
        assert {1, 2} <= set(np.unique(c["region"]))  # both regions in view
    # Frame 1: the key light is on the camera's side (0.62 of the pixels see
    # it at 64x36); frame 61 lights the character's back (0.35).
    lit = [capture.load(os.path.join(out, "fit", f"capture_{f:04d}.npz"))["visibility"].mean() for f in (1, 61)]
    assert lit[0] > 0.5 and lit[1] < lit[0] - 0.15, lit


def test_preset_files_and_report(fitted):
    out, p = fitted
    import oss
    assert "fitting brdf, bssrdf, oss on frame(s) 1; held out 61" in p.stdout
    for model in ("brdf", "bssrdf", "oss"):
        f = oss.load_preset_file(os.path.join(out, "fit", f"{model}-fitted.json"))
        assert (f.model, f.mode, f.base_preset) == (model, "scene", "skin1")
        fit = f.fit
        assert fit["train_frames"] == [1] and fit["held_out_frames"] == [61]
        assert fit["cost"] <= fit["initial_cost"]
        assert fit["free"] == (["sigma_s"] if model == "bssrdf" else oss.fit_parameters(model)["default"])
        for split in ("train", "held_out", "unfitted"):
            assert 0.0 < fit[split]["display"] < 1.0 and fit[split]["pixels"] > 100
    report = json.load(open(os.path.join(out, "metrics.json")))
    rows = {r["model"]: r for r in report["metrics"] if r["engine"] == "eevee"}
    assert {"brdf", "bssrdf", "oss", "brdf-fitted", "bssrdf-fitted", "oss-fitted"} <= set(rows)
    for r in rows.values():
        assert r["train"]["frames"] == [1] and r["held_out"]["frames"] == [61]
        assert set(r["regions"]) == {"face", "hands"}
        for m in (r, r["held_out"], *r["regions"].values()):
            assert np.isfinite(m["rmse"]) and 0.0 < m["ssim"] <= 1.0
    splits = {(m["model"], m["frame"]): m["split"] for m in report["per_frame"]}
    assert splits[("oss-fitted", 1)] == "train" and splits[("oss-fitted", 61)] == "held_out"
    assert set(report["fits"]) == {"brdf-fitted", "bssrdf-fitted", "oss-fitted"}
    html = open(os.path.join(out, "index.html")).read()
    assert "Held-out frames" in html and "Fitted values" in html and "<td>face</td>" in html


def test_rerun_keeps_the_fit(fitted):
    out, _ = fitted
    before = open(os.path.join(out, "fit", "oss-fitted.json")).read()
    p = run(OSS_COMPARE, *TINY, "--models", MODELS, "--fit", "--out", out)
    assert "already complete" in p.stdout and "fitting" not in p.stdout
    assert open(os.path.join(out, "fit", "oss-fitted.json")).read() == before


def test_oss_fit_on_the_runs_data(fitted, tmp_path):
    import oss
    out, _ = fitted
    p = run(OSS_FIT, out, "--models", "oss", "--fit-frames", "61", "--free", "oss=rho_d,rho_ts",
            "--out-dir", str(tmp_path))
    f = oss.load_preset_file(str(tmp_path / "oss-fitted.json"))
    assert f.fit["free"] == ["rho_d", "rho_ts"] and f.fit["train_frames"] == [61]
    assert f.fit["held_out_frames"] == [1] and "wrote" in p.stdout
    bad = run(OSS_FIT, out, "--models", "oss", "--free", "oss=rho_d,nope", "--out-dir", str(tmp_path), check=False)
    assert bad.returncode == 2 and "nope" in bad.stderr and bad.stderr.count("\n") == 1
    empty = run(OSS_FIT, str(tmp_path), check=False)
    assert empty.returncode == 2 and "has no captures" in empty.stderr


@pytest.mark.parametrize("args, message", [
    (["--models", "oss", "--fit"], "the fit needs the ground truth"),
    (["--models", "principled,groundtruth", "--fit"], "no model to fit"),
    (["--models", MODELS, "--fit", "--fit-frames", "5"], "fit_frames: frame 5 is not one of the job's frames"),
    (["--models", MODELS, "--fit-frames", "1"], "fit_frames: only with fit"),
])
def test_bad_fit_options(tmp_path, args, message):
    p = run(OSS_COMPARE, *TINY, *args, "--out", str(tmp_path / "bad"), check=False)
    assert p.returncode == 2 and message in p.stderr, p.stderr
    assert not os.path.exists(tmp_path / "bad" / "exr")


def test_reference_cache(tmp_path):
    """A ground truth rendered once is restored, bit for bit, into another
    run's folder; another sample count is another key."""
    cache = str(tmp_path / "cache")
    base = ["--scene", "character", "--models", "groundtruth", "--frames", "1", "--resolution", "32x18",
            "--groundtruth-samples", "4", "--reference-cache", cache]
    first = run(OSS_COMPARE, *base, "--out", str(tmp_path / "a"))
    assert "reference cache" not in first.stdout and len(os.listdir(cache)) == 1
    second = run(OSS_COMPARE, *base, "--out", str(tmp_path / "b"))
    assert "ground truth of frame 1 from the reference cache" in second.stdout and "[1/1]" not in second.stdout
    for rel in ("exr/groundtruth_cycles_0001.exr", "exr/halves/groundtruth_cycles_0001_a.exr"):
        assert open(tmp_path / "a" / rel, "rb").read() == open(tmp_path / "b" / rel, "rb").read()
    timing = [json.loads(ln) for ln in open(tmp_path / "b" / "timings.jsonl") if '"model"' in ln]
    assert timing[0]["cached"] is True and timing[0]["seconds"] > 0
    third = run(OSS_COMPARE, *base[:-3], "8", "--reference-cache", cache, "--out", str(tmp_path / "c"))
    assert "reference cache" not in third.stdout and len(os.listdir(cache)) == 2
