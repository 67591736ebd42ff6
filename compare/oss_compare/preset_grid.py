"""Every calibrated preset on a scene its calibration never saw (issue 22,
parts 1 and 3; `make docs-images`): for each calibrated preset, oss-compare
renders one classic scene (default the bunny, frames 1, front-lit, and 41,
back-lit) with that preset's medium: the path-traced ground truth, the
scene-lit OSS with the calibrated values, the same OSS with the paper's
values (the preset's "-paper" twin) and Principled-SSS with the same medium,
all in EEVEE. A preset and its twin share their reference (the reference
cache keys on the medium alone). Writes the grid of the first frame and the
table of object display RMSE and SSIM against the reference.

    PYTHONPATH=compare:python-addon:build/plugin /usr/bin/python3 -m oss_compare.preset_grid \\
        [--oss-compare build/bin/oss-compare] [--out out/presets] [--png docs/preset_grid.png] \\
        [--presets skin1,marble] [--scene bunny] [--frames 1,41] [--resolution 128x72]

The table (markdown) goes to stdout and to OUT/preset_grid.md, the numbers to
OUT/preset_grid.json. A preset whose renders fail is reported and the rest
go on (exit 1 at the end)."""

import argparse
import json
import os
import subprocess
import sys

from . import files
from .docs import write_grid

COLUMNS = (("groundtruth", "calibrated", "path traced"), ("oss", "paper", "OSS, paper's values"),
           ("oss", "calibrated", "OSS, calibrated"), ("principled-sss", "calibrated", "Principled-SSS"))
MIN_TILE_PX = 192


def run_compare(args, preset, out, models):
    """oss-compare for one preset; its metrics.json (None when it failed)."""
    cmd = [args.oss_compare, "--scene", args.scene, "--preset", preset, "--models", models, "--engines", "eevee",
           "--frames", args.frames, "--resolution", args.resolution, "--samples", str(args.samples),
           "--groundtruth-samples", str(args.groundtruth_samples), "--out", out,
           "--reference-cache", os.path.join(args.out, "references")]
    print(f"preset_grid: {preset}: {' '.join(cmd)}", flush=True)
    r = subprocess.run(cmd)
    path = os.path.join(out, "metrics.json")
    if r.returncode != 0 or not os.path.isfile(path):
        print(f"preset_grid: {preset}: oss-compare failed (exit {r.returncode}); see {out}", file=sys.stderr)
        return None
    with open(path) as f:
        return json.load(f)


def object_metrics(metrics, model, frame):
    """(object display RMSE, object SSIM) of a model's frame in a report."""
    for m in metrics["per_frame"]:
        if m["model"] == model and m["frame"] == frame and m["engine"] == "eevee":
            obj = m.get("object") or {}
            return obj.get("rmse_display"), obj.get("ssim")
    return None, None


def table(rows, frames):
    head = "| preset | frame | OSS, paper's values | OSS, calibrated | Principled-SSS |\n|---|---|---|---|---|\n"
    lines = []
    for r in rows:
        for f in frames:
            cells = []
            for key in ("paper", "calibrated", "principled-sss"):
                rmse, ssim = r["frames"][str(f)][key]
                cells.append("failed" if rmse is None else f"{rmse:.4f} / {ssim:.3f}")
            lines.append(f"| {r['preset']} | {f} | " + " | ".join(cells) + " |")
    return head + "\n".join(lines) + "\n"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--oss-compare", default=os.path.join("build", "bin", "oss-compare"))
    ap.add_argument("--out", default=os.path.join("out", "presets"))
    ap.add_argument("--png", default=os.path.join("docs", "preset_grid.png"))
    ap.add_argument("--presets", help="calibrated presets, comma-separated (default: all of them)")
    ap.add_argument("--scene", default="bunny", help="a classic scene (default bunny)")
    ap.add_argument("--frames", default="1,41", help="frames, comma-separated; the grid shows the first")
    ap.add_argument("--resolution", default="128x72")
    ap.add_argument("--samples", type=int, default=16, help="EEVEE samples")
    ap.add_argument("--groundtruth-samples", type=int, default=64)
    args = ap.parse_args(argv)
    from oss_material.native import load
    presets = {p["name"]: p for p in load().presets() if p["paper"]}
    names = [n.strip() for n in args.presets.split(",") if n.strip()] if args.presets else list(presets)
    unknown = [n for n in names if n not in presets]
    if unknown:
        raise SystemExit(f"preset_grid: --presets: not calibrated presets: {', '.join(unknown)}; expected some of "
                         f"{', '.join(presets)}")
    try:
        frames = [int(f) for f in args.frames.split(",")]
    except ValueError:
        raise SystemExit(f"preset_grid: --frames '{args.frames}': expected frame numbers, comma-separated") from None
    rows, grid, failed = [], [], []
    for name in names:
        out = {"calibrated": os.path.join(args.out, name), "paper": os.path.join(args.out, presets[name]["paper"])}
        reports = {"calibrated": run_compare(args, name, out["calibrated"], "oss,principled-sss,groundtruth"),
                   "paper": run_compare(args, presets[name]["paper"], out["paper"], "oss,groundtruth")}
        if None in reports.values():
            failed.append(name)
            continue
        row = {"preset": name, "paper": presets[name]["paper"], "frames": {}}
        for f in frames:
            row["frames"][str(f)] = {"paper": object_metrics(reports["paper"], "oss", f),
                                     "calibrated": object_metrics(reports["calibrated"], "oss", f),
                                     "principled-sss": object_metrics(reports["calibrated"], "principled-sss", f)}
        rows.append(row)
        tiles = []
        for model, which, label in COLUMNS:
            engine = "cycles" if model == "groundtruth" else "eevee"
            rmse, _ = object_metrics(reports[which], model, frames[0]) if model != "groundtruth" else (None, None)
            note = f"\n{name}" if model == "groundtruth" else f"\nRMSE {rmse:.3f}" if rmse is not None else ""
            tiles.append((label + note, os.path.join(out[which], "png", f"{model}_{engine}_{frames[0]:04d}.png")))
        grid.append(tiles)
    text = table(rows, frames)
    print(text)
    os.makedirs(args.out, exist_ok=True)
    files.write(os.path.join(args.out, "preset_grid.md"), text)
    files.write(os.path.join(args.out, "preset_grid.json"), json.dumps(rows, indent=1) + "\n")
    if grid:
        caption = (f"Each calibrated preset on the {args.scene}, frame {frames[0]} ({args.resolution}; EEVEE at "
                   f"{args.samples} samples, the path-traced reference at {args.groundtruth_samples}). RMSE: the "
                   f"object's display RMSE against the reference. Made by make docs-images (oss_compare.preset_grid).")
        write_grid(grid, caption, args.png, MIN_TILE_PX)
        print(f"preset_grid: {args.png}")
    for name in failed:
        print(f"preset_grid: {name}: not in the table (its renders failed)", file=sys.stderr)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
