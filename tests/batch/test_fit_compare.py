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
MODELS = "brdf,bssrdf,oss,oss-exact,groundtruth"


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
    sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "compare"))
    from oss_compare import capture
    for frame in (1, 61):
        c = capture.load(os.path.join(out, "fit", f"capture_{frame:04d}.npz"))
        meta = c["meta"]
        assert (meta["width"], meta["height"], meta["frame"], meta["camera"]) == (64, 36, frame, "CloseUp")
        assert meta["regions"] == ["face", "hands"] and meta["light_names"] == ["Key"]
        assert meta["world"] == [0.0, 0.0, 0.0]  # scenes/character.py: a black world of one colour
        # The exact models' key light: L = power / (4 pi R^2) with R the
        # 1.5 m orbit, whose power the scene sets to 4 pi R^2 W: L = 1.
        key = meta["key_light"]
        assert key["name"] == "Key" and key["position"] == meta["lights"][0]["position"]
        assert abs(key["L_per_W"] - 1.0 / (4.0 * np.pi * 1.5 ** 2)) < 1e-12 and abs(key["L"] - 1.0) < 1e-6
        n = len(c["P"])
        assert 200 < n < 64 * 36  # the close-up's character pixels
        # Unit vectors to the encoding's precision; points on the 1.8 m body.
        for k in ("N", "V"):
            assert np.abs(np.linalg.norm(c[k], axis=1) - 1.0).max() < 1e-3, k
        assert np.all(np.abs(c["P"][:, :2]) < 0.45) and np.all((c["P"][:, 2] > 0.8) & (c["P"][:, 2] < 1.85))
        # the bake's range, in m, at the rendered vertices: fingers and ears (about 4 cm) to the torso
        assert np.all((c["thickness"] > 0.02) & (c["thickness"] < 0.9))
        assert set(np.unique(c["visibility"])) <= {0.0, 1.0}
        # The points face the camera (V . N > 0 up to the pixel's centre).
        assert np.mean(np.sum(c["N"] * c["V"], axis=1) > 0.0) > 0.98
        assert {1, 2} <= set(np.unique(c["region"]))  # both regions in view
    # Frame 1: the key light is 1.1 m in front of the camera, a little
    # lower, so the light sees what the camera sees: every point that faces
    # it is lit (at 480x270, 99.9%; a BVH on the polygons, not the render
    # triangles, shadowed 38%). Frame 61 lights the character's back.
    caps = [capture.load(os.path.join(out, "fit", f"capture_{f:04d}.npz")) for f in (1, 61)]
    facing = []
    for c in caps:
        to_light = np.asarray(c["meta"]["lights"][0]["position"]) - c["P"]
        facing.append(np.sum(c["N"] * to_light, axis=1) > 0.0)
    assert facing[0].mean() > 0.98 and c["visibility"].shape[1] == 1
    assert caps[0]["visibility"][facing[0], 0].mean() > 0.98, caps[0]["visibility"][facing[0], 0].mean()
    lit = [c["visibility"].mean() for c in caps]
    assert lit[1] < lit[0] - 0.15 and 0.0 in caps[1]["visibility"], lit


def test_preset_files_and_report(fitted):
    out, p = fitted
    import sys
    sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "compare"))
    import oss
    from oss_compare import fitting
    assert "fitting brdf, bssrdf, oss, oss-exact on frame(s) 1; held out 61" in p.stdout
    for row in ("brdf", "bssrdf", "oss", "oss-exact"):
        model, mode = row.removesuffix("-exact"), "exact" if row.endswith("-exact") else "scene"
        f = oss.load_preset_file(os.path.join(out, "fit", f"{row}-fitted.json"))
        assert (f.model, f.mode, f.base_preset) == (model, mode, "skin1-paper")  # the character: the paper's values
        fit = f.fit
        assert fit["train_frames"] == [1] and fit["held_out_frames"] == [61]
        assert fit["cost"] <= fit["initial_cost"]
        assert fit["free"] == list(fitting.COMPARE_FREE[row])
        if model in ("oss", "brdf"):  # the reference boundary's reflection, held; alpha from several starts
            f0 = ((1.3 - 1.0) / (1.3 + 1.0)) ** 2  # Skin1's eta
            assert abs(f.material.rho_s - f0) < 1e-12 and fit["boundary"]["rho_s"] == f.material.rho_s
            assert model == "brdf" or (tuple(f.material.f_s) == (1.0, 1.0, 1.0) and fit["boundary"]["f_s"] == [1, 1, 1])
            assert [s["alpha"] for s in fit["alpha_starts"]] == [0.3, 0.1, 0.03]
            assert min(s["cost"] for s in fit["alpha_starts"]) == fit["cost"]
        for split in ("train", "held_out", "unfitted"):
            assert 0.0 < fit[split]["display"] < 1.0 and fit[split]["pixels"] > 100
    report = json.load(open(os.path.join(out, "metrics.json")))
    rows = {r["model"]: r for r in report["metrics"] if r["engine"] == "eevee"}
    assert {"brdf", "bssrdf", "oss", "oss-exact", "brdf-fitted", "bssrdf-fitted", "oss-fitted",
            "oss-exact-fitted"} <= set(rows)
    for r in rows.values():
        assert r["train"]["frames"] == [1] and r["held_out"]["frames"] == [61]
        assert set(r["regions"]) == {"face", "hands"}
        for m in (r, r["held_out"], *r["regions"].values()):
            assert np.isfinite(m["rmse"]) and 0.0 < m["ssim"] <= 1.0
    splits = {(m["model"], m["frame"]): m["split"] for m in report["per_frame"]}
    assert splits[("oss-fitted", 1)] == "train" and splits[("oss-fitted", 61)] == "held_out"
    assert set(report["fits"]) == {"brdf-fitted", "bssrdf-fitted", "oss-fitted", "oss-exact-fitted"}
    html = open(os.path.join(out, "index.html")).read()
    assert "Held-out frames" in html and "Fitted values" in html and "<td>face</td>" in html


def test_exact_rows_share_one_key_light(fitted):
    """The exact mode's frames fit with one light: each frame's points move
    with its key light, which leaves every frame's radiance as it was (the
    errors of the moved, joined frames are those of each frame with its own
    light, pooled); a light whose power changes between them is refused."""
    import sys
    sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "compare"))
    import oss
    from oss_compare import fitting
    out, _ = fitted
    data = fitting.load_frames(out, [1, 61], lambda f: os.path.join(out, "exr", f"groundtruth_cycles_{f:04d}.exr"))
    frames = [data[1], data[61]]
    moved = np.subtract(frames[1]["key_light"]["position"], frames[0]["key_light"]["position"])
    assert np.linalg.norm(moved) > 1.0  # the key light orbits: frame 61's is elsewhere
    material = oss.Material("skin1")
    joint = oss.fit_errors("oss", material, **fitting.exact_arguments(frames))
    pooled = fitting.errors(oss, "oss-exact", material, frames)
    alone = [oss.fit_errors("oss", material, **fitting.exact_arguments([f])) for f in frames]
    assert joint["pixels"] == pooled["pixels"] == sum(a["pixels"] for a in alone)
    for k in ("linear", "display"):
        assert abs(joint[k] - pooled[k]) <= 1e-9 * pooled[k], (k, joint, pooled)
    assert abs(alone[0]["display"] - alone[1]["display"]) > 1e-3  # the frames differ, so pooling is tested
    brighter = dict(frames[1], key_light=dict(frames[1]["key_light"], L=2.0))
    with pytest.raises(fitting.FitError, match="frame 61: the exact mode fits frames with one light"):
        fitting.exact_arguments([frames[0], brighter])
    with pytest.raises(fitting.FitError, match="frame 61 names no key light"):
        fitting.exact_arguments([frames[0], dict(frames[1], key_light=None)])


def test_rerun_keeps_the_fit(fitted):
    out, _ = fitted
    before = open(os.path.join(out, "fit", "oss-fitted.json")).read()
    p = run(OSS_COMPARE, *TINY, "--models", MODELS, "--fit", "--out", out)
    assert "already complete" in p.stdout and "fitting" not in p.stdout
    assert open(os.path.join(out, "fit", "oss-fitted.json")).read() == before
    # A capture rendered again (deleted here; an older version's is redone
    # alike) is new data: the fit runs again.
    os.remove(os.path.join(out, "fit", "capture_0061.npz"))
    p = run(OSS_COMPARE, *TINY, "--models", MODELS, "--fit", "--out", out)
    assert "capture        cycles frame   61" in p.stdout and "fitting brdf, bssrdf, oss, oss-exact" in p.stdout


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


def test_a_capture_of_another_version_is_refused_and_captured_again(tmp_path):
    """A capture written by an earlier oss-compare (its visibility or meta
    differ) is not complete: the run captures that frame again, and reading
    it names the file and both versions."""
    import sys
    sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "compare"))
    from oss_compare import capture, cli
    path = str(tmp_path / "capture_0001.npz")
    meta = {"format": capture.FORMAT, "version": capture.VERSION - 1, "frame": 1}
    np.savez_compressed(path, P=np.zeros((1, 3)), meta=np.array(json.dumps(meta)))
    assert not cli.is_complete(path) and not capture.is_current(path)
    with pytest.raises(ValueError, match=f"capture file '{path}': expected format 'oss-capture' version "
                                         f"{capture.VERSION}, got 'oss-capture' version {capture.VERSION - 1}"):
        capture.load(path)
    broken = str(tmp_path / "broken.npz")  # a truncated file: the same one-line error, not a traceback
    with open(path, "rb") as src, open(broken, "wb") as dst:
        dst.write(src.read()[:40])
    assert not cli.is_complete(broken)
    with pytest.raises(ValueError, match=f"capture file '{broken}' cannot be read"):
        capture.load(broken)


def test_the_world_enters_the_fit_as_ambient_light():
    """A capture's world radiance L_w (meta "world") becomes E_front = E_back
    = pi L_w at each of its points; a frame whose world is not one colour
    (None) gets none, beside frames that have one."""
    import sys
    sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "compare"))
    from oss_compare import fitting
    E = fitting.world_irradiance({"world": [0.05, 0.04, 0.03]}, 4)
    assert E.shape == (4, 3) and np.allclose(E, np.pi * np.array([0.05, 0.04, 0.03]), rtol=0, atol=1e-15)
    assert fitting.world_irradiance({"world": None}, 4) is None

    def frame(n, world):
        return {"P": np.zeros((n, 3)), "N": np.tile((0, 0, 1.0), (n, 1)), "T": np.tile((1.0, 0, 0), (n, 1)),
                "V": np.tile((0, 0, 1.0), (n, 1)), "thickness": np.zeros(n), "target": np.zeros((n, 3)),
                "visibility": np.ones((n, 1)), "lights": [{"type": "sun"}], "world": world}
    data = fitting.stack([frame(2, fitting.world_irradiance({"world": [0.1, 0.1, 0.1]}, 2)), frame(3, None)])
    assert data["world"].shape == (5, 3)
    assert np.allclose(data["world"][:2], np.pi * 0.1) and np.all(data["world"][2:] == 0.0)
    assert fitting.stack([frame(2, None)])["world"] is None
