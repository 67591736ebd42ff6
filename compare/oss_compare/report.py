"""The comparison report, from the rendered EXRs: display PNGs through
Blender's OCIO config and view, a labelled sheet per frame, difference images
and metrics against the path-traced ground truth (RMSE, PSNR, SSIM, full
frame and over the object's pixels: oss_compare.metrics), timing tables, a
frame-time plot, fidelity against cost per engine (oss_compare.fidelity) and
index.html (oss_compare.page). Every file is written under a temporary name
and renamed (oss_compare.images). bpy-free.

The names other modules and tests read from here stay here: build,
timing_text, missing_timings, _log, load, to_display, write_png, metrics,
BLENDER_OCIO, DISPLAY, ..."""

import json
import os

import numpy as np

from . import crosscheck, fidelity, page, plots
from .images import BLENDER_OCIO, DISPLAY, load, to_display, write_png, write_text  # noqa: F401
from .job import halves_paths
from .metrics import (COVERAGE_ALPHA, METRIC_KEYS, OBJECT_ALPHA, SSIM_WINDOW, coverage_mask,  # noqa: F401
                      mean_metrics, metrics, noise_rmse, object_mask, region_masks, region_means, region_metrics)
from .page import DIFF_GAIN
from .timings import (bake_rows, bake_text, log as _log, missing_timings, setup_record, timing_rows,  # noqa: F401
                      timing_text)


def failure_rows(failures):
    """The images that failed for good as the report lists them (metrics.json 'failed')."""
    keep = ("engine", "model", "frame", "error", "attempts", "workers")
    return [{k: rec[k] for k in keep if k in rec} for rec in failures]


def _truth(job, frame):
    """The frame's ground truth (linear RGBA) and its path, or (None, path)."""
    path = job.image_path("cycles", "groundtruth", frame)
    return (load(path) if "groundtruth" in job.models and os.path.exists(path) else None), path


def _models(job, frame, truth, truth_display, masks, table):
    """Each model image of the frame: its display PNG and, against the truth,
    its difference image and metrics (added to table[(model, engine)]).
    Returns the sheet's tiles."""
    tiles = []
    for engine in job.engines:
        for model in job.rows():
            path = job.image_path(engine, model, frame)
            if model == "groundtruth" or not os.path.exists(path):
                continue
            img = load(path)
            rgb = to_display(img, job.view)
            name = f"{model}_{engine}_{frame:04d}.png"
            write_png(os.path.join(job.out, "png", name), rgb)
            tiles.append((f"{model} ({engine})", rgb))
            if truth is None:
                continue
            table.setdefault((model, engine), []).append(
                dict(metrics(img, truth, truth_display), frame=frame,
                     regions=region_metrics(img, truth, truth_display, masks)))
            diff = np.clip(np.abs(img[:, :, :3] - truth[:, :, :3]) * DIFF_GAIN, 0, 1)
            write_png(os.path.join(job.out, "diff", name), to_display(np.dstack([diff, np.ones(diff.shape[:2])])))
    return tiles


def _halves(frame, truth, truth_path, masks):
    """The truth's residual noise (noise_rmse, full frame and object) and the
    noise floor of every metric (one half against the other; the object's
    pixels are the truth's), or None without the halves."""
    paths = halves_paths(truth_path)
    if not all(os.path.exists(h) for h in paths):
        return None
    a, b = load(paths[0]), load(paths[1])
    obj = object_mask(truth)
    b_display = to_display(b)
    floor = dict(metrics(a, b, b_display, obj=obj), frame=frame,
                 regions=region_metrics(a, b, b_display, masks, obj=obj))
    return noise_rmse(a, b, coverage_mask(truth)), noise_rmse(a, b, obj), floor


def _held_out_frames(job):
    """The held-out frames of --fit, or None (no fit, or every frame trains)."""
    if not job.fit:
        return None
    train = set(job.train_frames())
    return [f for f in job.frames if f not in train] or None


def _summary(job, table):
    """One row per (model, engine): the frames, the mean metrics (with
    'object'), under --fit the 'train' and 'held_out' means, and the regions'
    means (held-out frames under --fit)."""
    summary = []
    train = set(job.train_frames()) if job.fit else set()
    for (model, engine), ms in sorted(table.items()):
        row = {"model": model, "engine": engine, "frames": len(ms), **mean_metrics(ms)}
        if job.fit:
            for split, part in (("train", [m for m in ms if m["frame"] in train]),
                                ("held_out", [m for m in ms if m["frame"] not in train])):
                row[split] = dict(mean_metrics(part), frames=[m["frame"] for m in part]) if part else None
        row["regions"] = region_means([m for m in ms if not job.fit or m["frame"] not in train])
        summary.append(row)
    return summary


def _split(job, frame):
    if not job.fit:
        return None
    return "train" if frame in job.train_frames() else "held_out"


def _per_frame(job, table):
    return [{"model": model, "engine": engine, "split": _split(job, m["frame"]),
             **{k: m[k] for k in ("frame", *METRIC_KEYS, "object", "regions")}}
            for (model, engine), ms in sorted(table.items()) for m in ms]


def _floor_summary(job, floor):
    """The noise floor's means over every frame and, under --fit, the held-out ones; None without it."""
    if not floor:
        return None
    held = _held_out_frames(job)
    part = [f for f in floor if held and f["frame"] in held]
    return dict(mean_metrics(floor), frames=[f["frame"] for f in floor],
                held_out=dict(mean_metrics(part), frames=[f["frame"] for f in part]) if part else None)


def noise_floor_text(job):
    """The printed line of the ground truth's noise floor (metrics.json's
    noise_floor_summary: one half of its samples against the other, over the
    object, every frame and the held-out ones), or None without it."""
    try:
        with open(os.path.join(job.out, "metrics.json")) as f:
            summary = json.load(f).get("noise_floor_summary")
    except (OSError, ValueError):
        return None
    if not summary:
        return None

    def part(s):
        obj = s.get("object") or {}
        frames = ", ".join(str(f) for f in s["frames"])
        ssim, rmse = obj.get("ssim"), obj.get("rmse_display")
        return (f"frames {frames}: object SSIM {'-' if ssim is None else f'{ssim:.3f}'}, display RMSE "
                f"{'-' if rmse is None else f'{rmse:.4f}'}")

    text = (f"oss-compare: the ground truth's noise floor (one half of its {job.groundtruth_samples} samples "
            f"against the other), {part(summary)}")
    if summary.get("held_out"):
        text += f"; held out, {part(summary['held_out'])}"
    return text


def _fidelity(job, summary, rows, floor):
    """{engine: fidelity.for_engine's entry} of every engine of the run, with its plot written."""
    out = {}
    for engine in job.engines:
        entry = fidelity.for_engine(engine, summary, rows, floor, fidelity.REFERENCE in job.rows(),
                                    _held_out_frames(job))
        if entry["points"]:
            entry["plot"] = fidelity.plot_name(engine)
            plots.fidelity_cost(job, engine, entry, os.path.join(job.out, entry["plot"]))
        out[engine] = entry
    return out


def build(job, failures=()):
    """Writes the report into job.out; returns the path of index.html.
    failures: the images that failed for good (oss-compare's records), listed
    in metrics.json 'failed' (an empty list when none) and, when any, in a
    paragraph of index.html before its first table."""
    out = job.out
    for sub in ("png", "diff", "sheets"):
        os.makedirs(os.path.join(out, sub), exist_ok=True)
    table = {}          # (model, engine) -> [metrics per frame]
    sheets = []
    noise, noise_object = [], []   # the ground truth's residual noise (RMSE) per frame
    floor = []          # the metrics of one half of the truth against the other, per frame
    for frame in job.frames:
        truth, truth_path = _truth(job, frame)
        truth_display = to_display(truth) if truth is not None else None
        masks = region_masks(job, frame, truth.shape[:2]) if truth is not None else {}
        tiles = _models(job, frame, truth, truth_display, masks, table)
        if truth is not None:
            halves = _halves(frame, truth, truth_path, masks)
            if halves:
                noise.append(halves[0])
                noise_object.append(halves[1])
                floor.append(halves[2])
            rgb = to_display(truth, job.view)
            write_png(os.path.join(out, "png", f"groundtruth_cycles_{frame:04d}.png"), rgb)
            tiles.append(("ground truth (Cycles path tracing)", rgb))
        if tiles:
            sheet = os.path.join(out, "sheets", f"frame_{frame:04d}.png")
            plots.sheet(job, frame, tiles, sheet)
            sheets.append((frame, os.path.relpath(sheet, out)))
    rows = timing_rows(job)
    bakes = bake_rows(job)
    if rows:
        plots.frame_time(job, rows, os.path.join(out, "frame_time.png"))
    summary = _summary(job, table)
    fidelity_cost = _fidelity(job, summary, rows, floor)
    fits = {row: v.get("fit") for row, v in job.preset_file_materials.items() if row.endswith("-fitted")}
    missing = missing_timings(job)
    setup = setup_record(job)
    cross = crosscheck.report_record(out) if job.mitsuba_frame else None
    write_text(os.path.join(out, "metrics.json"), json.dumps({
        "blender": setup["blender"] if setup else None,
        "reference_settings": setup["settings"] if setup else None,
        "object_mask": {"full_frame_alpha_above": COVERAGE_ALPHA, "object_alpha_at_least": OBJECT_ALPHA,
                        "ssim_window": SSIM_WINDOW},
        "metrics": summary, "per_frame": _per_frame(job, table), "fits": fits, "groundtruth_noise_rmse": noise,
        "groundtruth_noise_rmse_object": noise_object, "noise_floor": floor,
        "noise_floor_summary": _floor_summary(job, floor), "fidelity_cost": fidelity_cost,
        "failed": failure_rows(failures),
        "timing": [{k: v for k, v in r.items() if k != "series"} for r in rows],
        "missing_timings": [{"engine": e, "model": m, "frame": f} for e, m, f in missing],
        "thickness_bake": [{k: v for k, v in b.items() if k != "kind"} for b in bakes],
        "mitsuba_crosscheck": cross}, indent=2))
    index = os.path.join(out, "index.html")
    write_text(index, page.page(job, summary, rows, sheets, noise, bakes, missing, setup, floor, fidelity_cost,
                                noise_object, failures, cross))
    return index
