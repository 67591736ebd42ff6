"""oss_compare.preset_grid, every calibrated preset against its paper twin
on a classic scene, driven through a stand-in oss-compare (a script that
writes the report's metrics.json and display PNGs; no renderer): the runs
it asks for, the table and the JSON it writes from the reports, the grid
PNG, and that a preset whose run fails is named and the rest go on."""

import json
import os
import subprocess
import sys

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

FAKE = r'''
import argparse, json, os, sys
import numpy as np
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
ap = argparse.ArgumentParser()
for a in ("--scene", "--preset", "--models", "--engines", "--frames", "--resolution", "--samples",
          "--groundtruth-samples", "--out", "--reference-cache"):
    ap.add_argument(a)
args = ap.parse_args()
with open(os.environ["FAKE_LOG"], "a") as log:
    log.write(json.dumps(vars(args)) + "\n")
if args.preset == os.environ.get("FAKE_FAIL"):
    sys.exit(1)
# object display RMSE: 0.1 for the paper's values, 0.05 calibrated, 0.02 Principled-SSS; SSIM 1 - RMSE
base = 0.1 if args.preset.endswith("-paper") else 0.05
per_frame = []
os.makedirs(os.path.join(args.out, "png"), exist_ok=True)
for model in args.models.split(","):
    engine = "cycles" if model == "groundtruth" else "eevee"
    for f in (int(x) for x in args.frames.split(",")):
        plt.imsave(os.path.join(args.out, "png", f"{model}_{engine}_{f:04d}.png"), np.full((9, 16, 3), 0.5))
        if model == "groundtruth":
            continue
        rmse = 0.02 if model == "principled-sss" else base * f
        per_frame.append({"model": model, "engine": engine, "frame": f,
                          "object": {"rmse_display": rmse, "ssim": 1.0 - rmse}})
json.dump({"per_frame": per_frame}, open(os.path.join(args.out, "metrics.json"), "w"))
'''


def run(tmp_path, *more, fail=None):
    fake = tmp_path / "oss-compare"
    fake.write_text(f"#!{sys.executable}\n" + FAKE)
    fake.chmod(0o755)
    env = dict(os.environ, FAKE_LOG=str(tmp_path / "log"), PYTHONPATH=os.pathsep.join(
        [os.path.join(ROOT, "compare"), os.path.join(ROOT, "python-addon")] + sys.path))
    if fail:
        env["FAKE_FAIL"] = fail
    p = subprocess.run([sys.executable, "-m", "oss_compare.preset_grid", "--oss-compare", str(fake),
                        "--out", str(tmp_path / "out"), "--png", str(tmp_path / "grid.png"), *more],
                       capture_output=True, text=True, env=env, timeout=300)
    calls = [json.loads(line) for line in open(tmp_path / "log")] if (tmp_path / "log").exists() else []
    return p, calls


def test_each_preset_and_its_paper_twin_render_and_make_the_table_and_the_grid(tmp_path):
    p, calls = run(tmp_path, "--presets", "skin1,marble", "--frames", "1,2")
    assert p.returncode == 0, p.stderr
    assert [(c["preset"], c["models"]) for c in calls] == [
        ("skin1", "oss,principled-sss,groundtruth"), ("skin1-paper", "oss,groundtruth"),
        ("marble", "oss,principled-sss,groundtruth"), ("marble-paper", "oss,groundtruth")]
    cache = {c["reference_cache"] for c in calls}
    assert cache == {str(tmp_path / "out" / "references")}  # one cache: a twin restores its preset's reference
    assert all(c["scene"] == "bunny" and c["engines"] == "eevee" for c in calls)
    rows = json.load(open(tmp_path / "out" / "preset_grid.json"))
    assert [r["preset"] for r in rows] == ["skin1", "marble"]
    assert rows[0]["frames"]["2"]["paper"] == [0.2, 0.8]
    assert rows[0]["frames"]["2"]["calibrated"] == [0.1, 0.9]
    assert rows[0]["frames"]["1"]["principled-sss"] == [0.02, 0.98]
    table = open(tmp_path / "out" / "preset_grid.md").read()
    assert "| skin1 | 2 | 0.2000 / 0.800 | 0.1000 / 0.900 | 0.0200 / 0.980 |" in table, table
    assert table in p.stdout
    import matplotlib.pyplot as plt
    grid = plt.imread(tmp_path / "grid.png")
    assert grid.shape[0] > grid.shape[1] / 4 and np.isfinite(grid).all()  # two rows of four tiles


def test_a_failed_preset_is_named_and_the_others_stay_in_the_table(tmp_path):
    p, calls = run(tmp_path, "--presets", "skin1,ketchup", "--frames", "1", fail="ketchup")
    assert p.returncode == 1
    assert "preset_grid: ketchup: not in the table (its renders failed)" in p.stderr
    rows = json.load(open(tmp_path / "out" / "preset_grid.json"))
    assert [r["preset"] for r in rows] == ["skin1"]


def test_unknown_presets_and_bad_frames_are_one_line_errors(tmp_path):
    p, calls = run(tmp_path, "--presets", "skin1,skin1-paper")
    assert p.returncode != 0 and calls == []
    assert p.stderr.strip().splitlines()[-1].startswith(
        "preset_grid: --presets: not calibrated presets: skin1-paper; expected some of apple, "), p.stderr
    p, calls = run(tmp_path, "--frames", "1,x")
    assert p.returncode != 0 and calls == []
    assert p.stderr.strip().splitlines()[-1] == "preset_grid: --frames '1,x': expected frame numbers, comma-separated"
