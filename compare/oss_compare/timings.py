"""The run's log, timings.jsonl: the render time of each image (the latest
run's), the Blender and reference settings of the latest worker, the
thickness bakes, and the images without a timing line; as rows and as the
text table oss-compare prints. bpy-free."""

import json
import os
import statistics

from . import files


def log(job):
    """The records of the run's timings.jsonl, oldest first ([] without one),
    read as other metadata is (files.read_bounded, files.METADATA_LIMIT:
    files.FileTooLarge names the file and the limit)."""
    path = os.path.join(job.out, "timings.jsonl")
    if not os.path.exists(path):
        return []
    text = files.read_bounded(path, files.METADATA_LIMIT, "timings log").decode()
    return [json.loads(line) for line in text.splitlines() if line.strip()]


def setup_record(job):
    """The Blender of the run's latest worker and how it made the reference
    materials (compat.reference_settings), or None."""
    setups = [rec for rec in log(job) if rec.get("kind") == "setup"]
    return setups[-1] if setups else None


def bake_rows(job):
    """The thickness bakes (or kept attributes) of the log: the latest per
    engine and object (each Blender process bakes once, before rendering)."""
    latest = {}
    for rec in log(job):
        if rec.get("kind") == "thickness_bake":
            latest[(rec["engine"], rec["object"])] = rec
    return [latest[k] for k in sorted(latest)]


def bake_text(job):
    """The bakes of bake_rows as lines of text, one per engine and object."""
    lines = []
    for b in bake_rows(job):
        stats = (f"min {b['min']:.4g} / mean {b['mean']:.4g} / max {b['max']:.4g} scene units"
                 if "mean" in b else "no values")
        how = "kept from the scene" if b["status"] == "kept" else \
            f"baked in {b['seconds']:.3f} s ({b['vertices']} vertices x {b['rays']} rays, {b['triangles']} triangles)"
        lines.append(f"thickness_bake  {b['engine']:7s} '{b['object']}': {how}, {stats}")
    return "\n".join(lines)


def missing_timings(job):
    """The (engine, model, frame) images of the job that are in exr/ but have
    no timing line in timings.jsonl: rendered by a run killed between the
    image's rename and its log line (or, before workers died with their
    parent, by an orphaned Blender)."""
    timed = {(r["engine"], r["model"], r["frame"]) for r in log(job) if "kind" not in r}
    return [i for i in job.images() if i not in timed and os.path.isfile(job.image_path(*i))]


def timing_rows(job):
    """Per model row and engine of the job (the ground truth: Cycles) with a
    timing: the frames, the mean, median, min and max seconds per frame,
    the mean of the frames 1, 31, 61, ... (the paper's every-30-frames
    sampling), the shader compile seconds, the peak memory (MB) and the
    series of (frame, seconds)."""
    records = {}
    for rec in log(job):
        if "kind" not in rec:
            records[(rec["model"], rec["engine"], rec["frame"])] = rec  # the latest run wins
    rows = []
    for model in job.rows():
        for engine in job.engines if model != "groundtruth" else ["cycles"]:
            recs = [r for (m, e, f), r in sorted(records.items()) if m == model and e == engine and f in job.frames]
            if not recs:
                continue
            t = [r["seconds"] for r in recs]
            every30 = [r["seconds"] for r in recs if (r["frame"] - 1) % 30 == 0]
            compile_s = [r["compile_seconds"] for r in recs if r.get("compile_seconds") is not None]
            rows.append({"model": model, "engine": engine, "frames": len(t), "mean": statistics.mean(t),
                         "median": statistics.median(t), "min": min(t), "max": max(t),
                         "every30": statistics.mean(every30) if every30 else None,
                         "compile": max(compile_s) if compile_s else None,
                         "peak_mb": max(r.get("peak_mb", 0.0) for r in recs),
                         "series": [(r["frame"], r["seconds"]) for r in recs]})
    return rows


def timing_text(job):
    """The timing table, the missing timings and the bakes, as oss-compare prints them."""
    rows = timing_rows(job)
    w = max([15] + [len(r["model"]) for r in rows])  # bssrdf-exact-fitted is 19
    lines = [f"{'model':{w}s} {'engine':7s} {'frames':>6s} {'mean s':>8s} {'median s':>8s} {'min s':>7s} {'max s':>7s} "
             f"{'every30 s':>9s} {'compile s':>9s} {'peak MB':>8s}"]
    for r in rows:
        fmt = lambda v: f"{v:.3f}" if v is not None else "-"
        lines.append(f"{r['model']:{w}s} {r['engine']:7s} {r['frames']:6d} {r['mean']:8.3f} {r['median']:8.3f} "
                     f"{r['min']:7.3f} {r['max']:7.3f} {fmt(r['every30']):>9s} {fmt(r['compile']):>9s} "
                     f"{r['peak_mb']:8.1f}")
    missing = missing_timings(job)
    if missing:
        lines.append("missing timings (image present, no timing line: rendered by a killed run): "
                     + ", ".join(f"{m} {e} frame {f}" for e, m, f in missing))
    bakes = bake_text(job)
    return "\n".join(lines) + ("\n" + bakes if bakes else "")
