"""Where OSS wins: the object's display RMSE and SSIM of every model on the
held-out frames of `oss-compare --fit` reports (metrics.json), pooled over
the frames asked for (the back-lit ones by default), and the questions the
comparison answers:
- does fitted OSS's object display RMSE stay within 0.8x the fitted BRDF's?
- is its object SSIM at least Principled-SSS's?
- does every fitted row render at least as well as its unfitted self?

  python3 bench/where_oss_wins.py out/demo-bunny out/demo-head [--frames 21,61] [--engine eevee] [--markdown]

--markdown prints only one table: a row per model, the object RMSE and
SSIM of each report side by side (docs/where-oss-wins.md).

RMSE pools as the root of the mean of squares over frames (each frame the
same pixel count), SSIM as the mean."""

import argparse
import json
import math
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def pooled(report, engine, frames):
    """{model: (object display RMSE, object SSIM)} over `frames` of a report."""
    rows = {}
    for m in report["per_frame"]:
        if m["engine"] != engine and m["model"] != "groundtruth" or m["frame"] not in frames:
            continue
        obj = m.get("object") or {}
        if obj.get("rmse_display") is None:
            continue
        rows.setdefault(m["model"], []).append((obj["rmse_display"], obj.get("ssim")))
    out = {}
    for model, values in rows.items():
        rmse = math.sqrt(sum(r * r for r, _ in values) / len(values))
        ssims = [s for _, s in values if s is not None]
        out[model] = (rmse, sum(ssims) / len(ssims) if ssims else None)
    return out


def region_light(folder, report, engine, frames, models):
    """{region: {model: mean linear RGB}} over the region's object pixels of
    `frames` (the captures' regions: the ears, the nose...), the ground truth
    among the models: how much light each model puts where the thin parts
    are."""
    sys.path[:0] = [os.path.join(ROOT, d) for d in ("compare", "python-addon", os.path.join("build", "plugin"))]
    import numpy as np
    from oss_compare import images, job as jobs, metrics
    job = jobs.Job(out=folder)
    sums = {}
    for frame in sorted(frames):
        truth = images.load(job.image_path("cycles", "groundtruth", frame))
        obj = metrics.object_mask(truth)
        for region, mask in metrics.region_masks(job, frame, truth.shape[:2]).items():
            m = mask & obj
            if not m.any():
                continue
            for model in models:
                e = "cycles" if model == "groundtruth" else engine
                px = images.load(job.image_path(e, model, frame))[:, :, :3][m]
                acc = sums.setdefault(region, {}).setdefault(model, [np.zeros(3), 0])
                acc[0] += px.sum(axis=0)
                acc[1] += len(px)
    return {r: {m: (v[0] / v[1]).tolist() for m, v in ms.items()} for r, ms in sums.items()}


def verdict(rows):
    """The three questions on one report's pooled rows: [(question, bool or None, detail)]."""
    out = []
    if "oss-fitted" in rows and "brdf-fitted" in rows:
        ratio = rows["oss-fitted"][0] / rows["brdf-fitted"][0]
        out.append(("fitted OSS RMSE <= 0.8x fitted BRDF's", ratio <= 0.8, f"{ratio:.3f}x"))
    if "oss-fitted" in rows and "principled-sss" in rows and rows["oss-fitted"][1] is not None:
        a, b = rows["oss-fitted"][1], rows["principled-sss"][1]
        out.append(("fitted OSS SSIM >= Principled-SSS's", a >= b, f"{a:.3f} against {b:.3f}"))
    for model in sorted(rows):
        if model.endswith("-fitted") and model[:-len("-fitted")] in rows:
            base = model[:-len("-fitted")]
            a, b = rows[model][0], rows[base][0]
            out.append((f"{model} RMSE <= {base}'s", a <= b, f"{a:.4f} against {b:.4f}"))
    return out


def markdown(folders, engine, frames):
    """One Markdown table: a row per model (ordered by the first report's
    RMSE), the object display RMSE and SSIM of each report, the best of each
    column in bold."""
    tables = []
    for folder in folders:
        with open(os.path.join(folder, "metrics.json")) as f:
            tables.append(pooled(json.load(f), engine, frames))
    names = [os.path.basename(os.path.normpath(f)) for f in folders]
    models = sorted(tables[0], key=lambda m: tables[0][m][0])
    best = [(min(t[m][0] for m in t), max(t[m][1] for m in t if t[m][1] is not None)) for t in tables]
    print("| model | " + " | ".join(f"{n} RMSE | {n} SSIM" for n in names) + " |")
    print("|---|" + "---|---|" * len(names))
    for model in models:
        cells = []
        for t, (r_best, s_best) in zip(tables, best):
            rmse, ssim = t.get(model, (None, None))
            cells.append("-" if rmse is None else (f"**{rmse:.4f}**" if rmse == r_best else f"{rmse:.4f}"))
            cells.append("-" if ssim is None else (f"**{ssim:.3f}**" if ssim == s_best else f"{ssim:.3f}"))
        print(f"| {model} | " + " | ".join(cells) + " |")
    return 0


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("reports", nargs="+", help="oss-compare --fit output folders")
    ap.add_argument("--frames", default="21,61", help="held-out frames to pool (default the demo's back-lit 21, 61)")
    ap.add_argument("--engine", default="eevee")
    ap.add_argument("--markdown", action="store_true", help="one table of every report's rows, in Markdown")
    args = ap.parse_args(argv)
    frames = {int(f) for f in args.frames.split(",")}
    if args.markdown:
        return markdown(args.reports, args.engine, frames)
    failed = 0
    for folder in args.reports:
        with open(os.path.join(folder, "metrics.json")) as f:
            report = json.load(f)
        held = {m["frame"] for m in report["per_frame"] if m.get("split") == "held_out"}
        if not frames <= held:
            print(f"{folder}: frames {sorted(frames - held)} are not held out", file=sys.stderr)
            return 2
        rows = pooled(report, args.engine, frames)
        print(f"{folder} ({args.engine}, held-out frames {', '.join(map(str, sorted(frames)))}):")
        print(f"  {'model':18s} {'object RMSE (display)':>22s} {'object SSIM':>12s}")
        for model, (rmse, ssim) in sorted(rows.items(), key=lambda kv: kv[1][0]):
            print(f"  {model:18s} {rmse:22.4f} {'' if ssim is None else f'{ssim:.3f}':>12s}")
        for question, ok, detail in verdict(rows):
            failed += ok is False
            print(f"  {'yes' if ok else 'NO ':3s} {question}: {detail}")
        light = region_light(folder, report, args.engine, frames, ["groundtruth"] + sorted(rows))
        for region, by_model in light.items():
            truth = by_model["groundtruth"]
            print(f"  {region}: mean linear RGB, ground truth ({truth[0]:.4f}, {truth[1]:.4f}, {truth[2]:.4f}); "
                  "each model's / the truth's:")
            for model, rgb in sorted(by_model.items()):
                if model != "groundtruth":
                    print(f"    {model:18s} " + " ".join(f"{c / t:6.3f}" if t else "   -  "
                                                         for c, t in zip(rgb, truth)))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
