"""Fidelity against cost, per engine: each model row's object metrics (SSIM
and display RMSE over the object's pixels, oss_compare.metrics) against its
mean frame time relative to Principled-SSS's in the same engine and run,
with the ground truth's noise floor. The numbers of metrics.json
'fidelity_cost' and of the report's plots (plots.fidelity_cost). bpy-free."""

from .metrics import object_mean

REFERENCE = "principled-sss"  # the model every cost is measured against


def plot_name(engine):
    """The plot's file name in the run's folder."""
    return f"fidelity_cost_{engine}.png"


def _reference_seconds(timing, engine):
    """The reference model's mean seconds per frame in the engine, or None."""
    for r in timing:
        if r["model"] == REFERENCE and r["engine"] == engine and r["mean"] > 0:
            return r["mean"]
    return None


def _skipped(why, frames):
    return {"frames": frames, "reference": None, "noise_floor": None, "points": [], "plot": None, "note": why}


def _points(summary, timing, engine, held_out, reference):
    """One point per summary row of the engine that has a timing."""
    seconds = {r["model"]: r["mean"] for r in timing if r["engine"] == engine}
    points = []
    for row in summary:
        if row["engine"] != engine or row["model"] not in seconds:
            continue
        part = row.get("held_out") if held_out else row
        obj = (part or {}).get("object") or {}
        points.append({"model": row["model"], "mean_seconds": seconds[row["model"]],
                       "cost_vs_principled_sss": seconds[row["model"]] / reference,
                       "object_ssim": obj.get("ssim"), "object_rmse_display": obj.get("rmse_display")})
    return points


def for_engine(engine, summary, timing, floor, in_run, held_frames=None):
    """The fidelity-cost entry of one engine: {frames, reference, noise_floor,
    points, plot, note}.
    - summary: the report's metric rows (each with 'object', and with
      'held_out' under --fit); timing: timings.timing_rows; floor: the noise
      floor per frame (metrics of one ground-truth half against the other);
    - in_run: whether the run renders the reference model (Principled-SSS);
    - held_frames: the held-out frames of --fit, else None (every frame).
    Each point: the model, its mean seconds per frame, cost_vs_principled_sss
    = that / Principled-SSS's mean seconds in the engine, object_ssim and
    object_rmse_display (the held-out frames' means under --fit, else all
    frames'). plot stays None for the caller to fill; note says why there
    are no points."""
    frames = "held_out" if held_frames else "all"
    if not in_run:
        return _skipped(f"{REFERENCE} is not in the run: no frame time to measure the cost against", frames)
    reference = _reference_seconds(timing, engine)
    if reference is None:
        return _skipped(f"{REFERENCE} has no frame time in {engine} (timings.jsonl)", frames)
    points = _points(summary, timing, engine, bool(held_frames), reference)
    if not points:
        return _skipped(f"no model has both metrics and a frame time in {engine} (no ground truth?)", frames)
    used = [f for f in floor if not held_frames or f["frame"] in held_frames]
    noise = object_mean([f.get("object") for f in used]) if used else None
    return {"frames": frames, "reference": {"model": REFERENCE, "mean_seconds": reference},
            "noise_floor": noise, "points": points, "plot": None, "note": None}
