"""The comparison report, from the rendered EXRs (OpenImageIO): display PNGs
through Blender's OCIO config and view, a labelled sheet per frame,
difference images and metrics (RMSE, PSNR, SSIM over the character's pixels)
against the path-traced ground truth, timing tables, a frame-time plot
(matplotlib) and index.html. Every file is written under a temporary name and
renamed."""

import html
import json
import os
import statistics

import numpy as np

from .job import halves_paths

from oss_material.native import load as _load_native  # the add-on's guarded import, bpy-free

# The OCIO config of Debian's Blender, as the core's GLSL export knows it.
BLENDER_OCIO = _load_native().BLENDER_OCIO_CONFIG
DISPLAY = "sRGB"
DIFF_GAIN = 4.0


def _atomic(path, write):
    """write(tmp), then rename over path. The temporary '.NAME.tmp-PID.EXT'
    keeps the extension (OpenImageIO and matplotlib pick the format by it)
    and is hidden; it is removed if the write fails, and a rerun removes one
    left by a killed run (cli.clean_stale)."""
    folder, name = os.path.split(path)
    ext = os.path.splitext(name)[1]
    tmp = os.path.join(folder, f".{name}.tmp-{os.getpid()}{ext}")
    try:
        write(tmp)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.remove(tmp)
        except OSError:
            pass
        raise


def _write_text(path, text):
    def write(tmp):
        with open(tmp, "w") as f:
            f.write(text)
    _atomic(path, write)


def load(path):
    import OpenImageIO as oiio
    buf = oiio.ImageBuf(path)
    px = buf.get_pixels(oiio.FLOAT)
    if px is None or buf.has_error:
        raise RuntimeError(f"cannot read {path}: {buf.geterror()}")
    return np.asarray(px)


def to_display(linear_rgba, view="Standard"):
    """Linear scene-referred RGBA -> display-referred RGB in [0, 1] (OCIO)."""
    import OpenImageIO as oiio
    spec = oiio.ImageSpec(linear_rgba.shape[1], linear_rgba.shape[0], 4, oiio.FLOAT)
    buf = oiio.ImageBuf(spec)
    buf.set_pixels(oiio.ROI(), np.ascontiguousarray(linear_rgba, dtype=np.float32))
    out = oiio.ImageBufAlgo.ociodisplay(buf, DISPLAY, view, "Linear", colorconfig=BLENDER_OCIO)
    if out.has_error:
        raise RuntimeError(f"OCIO display transform failed: {out.geterror()}")
    return np.clip(np.asarray(out.get_pixels(oiio.FLOAT))[:, :, :3], 0.0, 1.0)


def write_png(path, rgb):
    import OpenImageIO as oiio
    spec = oiio.ImageSpec(rgb.shape[1], rgb.shape[0], 3, oiio.UINT8)
    buf = oiio.ImageBuf(spec)
    buf.set_pixels(oiio.ROI(), np.ascontiguousarray(rgb, dtype=np.float32))

    def write(tmp):
        if not buf.write(tmp):
            raise RuntimeError(f"cannot write {path}: {buf.geterror()}")
    _atomic(path, write)


def _ssim(a, b, mask):
    """SSIM (Wang et al. 2004) of two display-referred RGB images in [0, 1]:
    scikit-image's structural_similarity (7x7 windows, data range 1, per
    channel), its map averaged over the mask's pixels and the channels."""
    from skimage.metrics import structural_similarity
    _, ssim_map = structural_similarity(a, b, data_range=1.0, channel_axis=2, full=True)
    return float(np.mean(ssim_map[mask]))


def region_masks(job, frame, shape):
    """{region: (h, w) bool} of the frame's capture (the fit's data), if any:
    the pixels whose surface lies in each region (the character's face and
    hands, oss_compare.capture)."""
    from . import capture, fitting
    path = fitting.capture_path(job.out, frame)
    if not os.path.isfile(path):
        return {}
    try:
        cap = capture.load(path)
    except ValueError:
        return {}
    h, w = shape
    if (cap["meta"]["width"], cap["meta"]["height"]) != (w, h):
        return {}
    out = {}
    for k, name in enumerate(cap["meta"]["regions"]):
        m = np.zeros(h * w, dtype=bool)
        m[cap["index"][cap["region"] == k + 1]] = True
        if m.any():
            out[name] = m.reshape(h, w)
    return out


def region_metrics(image, truth, truth_display, masks):
    """metrics() over each region's pixels (also covered by the truth)."""
    cover = truth[:, :, 3] > 0.5
    return {name: metrics(image, truth, truth_display, m & cover) for name, m in masks.items() if (m & cover).any()}


def metrics(image, truth, truth_display, mask=None):
    """Over the truth's character pixels:
    - rmse: linear RGB;
    - rmse_exposure, exposure_scale: linear RGB after the single scale
      factor s that fits the image best to the truth (least squares, s =
      <image, truth> / <image, image>): the error of shape apart from that
      of brightness;
    - psnr: display-referred (OCIO view Standard, peak 1), 20 log10(1 / RMSE);
    - ssim: display-referred RGB (scikit-image).
    The display metrics use the view Standard whatever the PNGs' view, so that
    runs compare; `truth_display` is the truth through it (to_display)."""
    mask = truth[:, :, 3] > 0.5 if mask is None else mask
    if not mask.any():
        raise RuntimeError("the ground truth has no character pixels")
    got, want = image[:, :, :3][mask].astype(np.float64), truth[:, :, :3][mask].astype(np.float64)
    rmse = float(np.sqrt(np.mean((got - want) ** 2)))
    energy = float(np.sum(got * got))
    scale = float(np.sum(got * want) / energy) if energy > 0 else 0.0
    rmse_exposure = float(np.sqrt(np.mean((scale * got - want) ** 2)))
    display = to_display(image)
    rmse_display = float(np.sqrt(np.mean((display[mask] - truth_display[mask]) ** 2)))
    psnr = float("inf") if rmse_display == 0 else 20.0 * np.log10(1.0 / rmse_display)
    ssim = _ssim(display, truth_display, mask)
    return {"rmse": rmse, "rmse_exposure": rmse_exposure, "exposure_scale": scale, "psnr": psnr, "ssim": ssim}


METRIC_KEYS = ("rmse", "rmse_exposure", "exposure_scale", "psnr", "ssim")


def _log(job):
    path = os.path.join(job.out, "timings.jsonl")
    if not os.path.exists(path):
        return []
    return [json.loads(line) for line in open(path) if line.strip()]


def setup_record(job):
    """The Blender of the run's latest worker and how it made the reference
    materials (compat.reference_settings), or None."""
    setups = [rec for rec in _log(job) if rec.get("kind") == "setup"]
    return setups[-1] if setups else None


def bake_rows(job):
    """The thickness bakes (or kept attributes) of the log: the latest per
    engine and object (each Blender process bakes once, before rendering)."""
    latest = {}
    for rec in _log(job):
        if rec.get("kind") == "thickness_bake":
            latest[(rec["engine"], rec["object"])] = rec
    return [latest[k] for k in sorted(latest)]


def bake_text(job):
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
    timed = {(r["engine"], r["model"], r["frame"]) for r in _log(job) if "kind" not in r}
    return [i for i in job.images() if i not in timed and os.path.isfile(job.image_path(*i))]


def timing_rows(job):
    records = {}
    for rec in _log(job):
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
                         "peak_mb": max(r.get("peak_mb", 0.0) for r in recs), "series": [(r["frame"], r["seconds"]) for r in recs]})
    return rows


def timing_text(job):
    rows = timing_rows(job)
    w = max([15] + [len(r["model"]) for r in rows])  # bssrdf-exact-fitted is 19
    lines = [f"{'model':{w}s} {'engine':7s} {'frames':>6s} {'mean s':>8s} {'median s':>8s} {'min s':>7s} {'max s':>7s} "
             f"{'every30 s':>9s} {'compile s':>9s} {'peak MB':>8s}"]
    for r in rows:
        fmt = lambda v: f"{v:.3f}" if v is not None else "-"
        lines.append(f"{r['model']:{w}s} {r['engine']:7s} {r['frames']:6d} {r['mean']:8.3f} {r['median']:8.3f} "
                     f"{r['min']:7.3f} {r['max']:7.3f} {fmt(r['every30']):>9s} {fmt(r['compile']):>9s} {r['peak_mb']:8.1f}")
    missing = missing_timings(job)
    if missing:
        lines.append("missing timings (image present, no timing line: rendered by a killed run): "
                     + ", ".join(f"{m} {e} frame {f}" for e, m, f in missing))
    bakes = bake_text(job)
    return "\n".join(lines) + ("\n" + bakes if bakes else "")


def _plot(job, rows, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for r in rows:
        frames, secs = zip(*r["series"])
        ax.plot(frames, secs, marker="o", label=f"{r['model']} ({r['engine']})")
    ax.set_xlabel("frame")
    ax.set_ylabel("render time (s)")
    ax.set_title(f"Frame time per model, {job.resolution[0]}x{job.resolution[1]}")
    ax.legend(fontsize=7)
    fig.tight_layout()
    _atomic(path, lambda tmp: fig.savefig(tmp, format="png", dpi=100))
    plt.close(fig)


def _sheet(job, frame, tiles, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    cols = min(4, len(tiles))
    rows = (len(tiles) + cols - 1) // cols
    w, h = job.resolution
    fig, axes = plt.subplots(rows, cols, figsize=(cols * 3.2, rows * 3.2 * h / w + 0.3 * rows), squeeze=False)
    for ax in axes.flat:
        ax.axis("off")
    for ax, (label, rgb) in zip(axes.flat, tiles):
        ax.imshow(rgb)
        ax.set_title(label, fontsize=8)
    fig.suptitle(f"frame {frame}", fontsize=9)
    fig.tight_layout()
    _atomic(path, lambda tmp: fig.savefig(tmp, format="png", dpi=110))
    plt.close(fig)


def failure_rows(failures):
    """The images that failed for good as the report lists them (metrics.json 'failed')."""
    keep = ("engine", "model", "frame", "error", "attempts", "workers")
    return [{k: rec[k] for k in keep if k in rec} for rec in failures]


def _failures_html(failures):
    """The paragraph of the images that failed for good, or ''."""
    if not failures:
        return ""
    items = "".join(f"<li>{html.escape(f'{r[1]} ({r[0]}) frame {r[2]}: {r[3]}')}</li>" for r in
                    ((f["engine"], f["model"], f["frame"], f.get("error", "")) for f in failures))
    return (f"<h2>Failed images</h2><p>{len(failures)} image(s) failed for good (not in the tables "
            f"below; a rerun renders them again):</p><ul>{items}</ul>\n")


def build(job, failures=()):
    """Writes the report into job.out; returns the path of index.html.
    failures: the images that failed for good (oss-compare's records), listed
    in metrics.json 'failed' (an empty list when none) and, when any, in a
    paragraph of index.html before its first table."""
    out = job.out
    for sub in ("png", "diff", "sheets"):
        os.makedirs(os.path.join(out, sub), exist_ok=True)
    table = {}   # (model, engine) -> [metrics per frame]
    sheets = []
    noise = []   # the ground truth's residual noise (RMSE) per frame
    floor = []   # the metrics of one half of the truth against the other, per frame
    for frame in job.frames:
        truth_path = job.image_path("cycles", "groundtruth", frame)
        truth = load(truth_path) if "groundtruth" in job.models and os.path.exists(truth_path) else None
        truth_display = to_display(truth) if truth is not None else None
        tiles = []
        masks = region_masks(job, frame, truth.shape[:2]) if truth is not None else {}
        for engine in job.engines:
            for model in job.rows():
                if model == "groundtruth":
                    continue
                path = job.image_path(engine, model, frame)
                if not os.path.exists(path):
                    continue
                img = load(path)
                rgb = to_display(img, job.view)
                name = f"{model}_{engine}_{frame:04d}.png"
                write_png(os.path.join(out, "png", name), rgb)
                tiles.append((f"{model} ({engine})", rgb))
                if truth is not None:
                    table.setdefault((model, engine), []).append(
                        dict(metrics(img, truth, truth_display), frame=frame,
                             regions=region_metrics(img, truth, truth_display, masks)))
                    diff = np.clip(np.abs(img[:, :, :3] - truth[:, :, :3]) * DIFF_GAIN, 0, 1)
                    write_png(os.path.join(out, "diff", name), to_display(np.dstack([diff, np.ones(diff.shape[:2])])))
        if truth is not None:
            halves = halves_paths(truth_path)
            if all(os.path.exists(h) for h in halves):
                a, b = load(halves[0]), load(halves[1])
                mask = truth[:, :, 3] > 0.5
                # The mean of two independent halves has half the variance of
                # one: its noise is RMSE(a - b) / 2.
                noise.append(float(np.sqrt(np.mean((a[:, :, :3][mask] - b[:, :, :3][mask]) ** 2))) / 2.0)
                # The noise floor of every metric: one half against the other.
                b_display = to_display(b)
                floor.append(dict(metrics(a, b, b_display), frame=frame,
                                  regions=region_metrics(a, b, b_display, masks)))
            rgb = to_display(truth, job.view)
            write_png(os.path.join(out, "png", f"groundtruth_cycles_{frame:04d}.png"), rgb)
            tiles.append(("ground truth (Cycles path tracing)", rgb))
        if tiles:
            sheet = os.path.join(out, "sheets", f"frame_{frame:04d}.png")
            _sheet(job, frame, tiles, sheet)
            sheets.append((frame, os.path.relpath(sheet, out)))
    rows = timing_rows(job)
    bakes = bake_rows(job)
    if rows:
        _plot(job, rows, os.path.join(out, "frame_time.png"))
    summary = []
    train = set(job.train_frames()) if job.fit else set()
    for (model, engine), ms in sorted(table.items()):
        row = {"model": model, "engine": engine, "frames": len(ms), **_mean(ms)}
        if job.fit:
            for split, part in (("train", [m for m in ms if m["frame"] in train]),
                                ("held_out", [m for m in ms if m["frame"] not in train])):
                row[split] = dict(_mean(part), frames=[m["frame"] for m in part]) if part else None
        row["regions"] = _region_means([m for m in ms if not job.fit or m["frame"] not in train])
        summary.append(row)
    per_frame = [{"model": model, "engine": engine, "split": _split(job, m["frame"]),
                  **{k: m[k] for k in ("frame", *METRIC_KEYS, "regions")}}
                 for (model, engine), ms in sorted(table.items()) for m in ms]
    fits = {row: v.get("fit") for row, v in job.preset_file_materials.items() if row.endswith("-fitted")}
    missing = missing_timings(job)
    setup = setup_record(job)
    _write_text(os.path.join(out, "metrics.json"), json.dumps({
        "blender": setup["blender"] if setup else None,
        "reference_settings": setup["settings"] if setup else None,
        "metrics": summary, "per_frame": per_frame, "fits": fits, "groundtruth_noise_rmse": noise,
        "noise_floor": floor, "failed": failure_rows(failures),
        "timing": [{k: v for k, v in r.items() if k != "series"} for r in rows],
        "missing_timings": [{"engine": e, "model": m, "frame": f} for e, m, f in missing],
        "thickness_bake": [{k: v for k, v in b.items() if k != "kind"} for b in bakes]}, indent=2))
    index = os.path.join(out, "index.html")
    text = _html(job, summary, rows, sheets, noise, bakes, missing, setup, floor)
    cut = text.find("<h2>")
    section = _failures_html(failures)
    _write_text(index, text[:cut] + section + text[cut:] if cut >= 0 else text + section)
    return index


def _mean(ms):
    return {k: statistics.mean(m[k] for m in ms) for k in METRIC_KEYS} if ms else {}


def _region_means(ms):
    """{region: mean metrics over the frames that have it}."""
    names = list(dict.fromkeys(name for m in ms for name in m["regions"]))
    return {name: dict(_mean([m["regions"][name] for m in ms if name in m["regions"]]),
                       frames=sum(name in m["regions"] for m in ms)) for name in names}


def _split(job, frame):
    if not job.fit:
        return None
    return "train" if frame in job.train_frames() else "held_out"


def _metric_cells(m):
    return (f"<td>{m['rmse']:.4f}</td><td>{m['rmse_exposure']:.4f}</td><td>{m['exposure_scale']:.3f}</td>"
            f"<td>{m['psnr']:.2f}</td><td>{m['ssim']:.4f}</td>")


def _fit_html(job, summary, floor):
    """The held-out table and the fitted values (--fit), and the per-region
    table (face, hands) where the run has the fit's captures."""
    e = html.escape
    head = "<th>RMSE</th><th>RMSE, exp. matched</th><th>scale</th><th>PSNR dB</th><th>SSIM</th>"
    parts = []
    held = [s for s in summary if s.get("held_out")]
    if held:
        parts.append(f"<h2>Held-out frames</h2><p>Fitted on frame(s) {', '.join(map(str, job.train_frames()))}; "
                     f"these rows are the other frames only.</p><table><tr><th>model</th><th>engine</th>"
                     f"<th>frames</th>{head}</tr>")
        for s in held:
            parts.append(f"<tr><td>{e(s['model'])}</td><td>{e(s['engine'])}</td>"
                         f"<td>{', '.join(map(str, s['held_out']['frames']))}</td>{_metric_cells(s['held_out'])}</tr>")
        train = set(job.train_frames())
        held_floor = [f for f in floor if f["frame"] not in train]
        if held_floor:
            parts.append(f"<tr><td>ground truth halves (noise floor)</td><td>cycles</td>"
                         f"<td>{', '.join(str(f['frame']) for f in held_floor)}</td>{_metric_cells(_mean(held_floor))}</tr>")
        parts.append("</table>")
    regional = [(s, name, m) for s in summary for name, m in s["regions"].items()]
    if regional:
        parts.append(f"<h2>Regions</h2><p>The pixels of the character's face and hands (spheres around them, "
                     f"scenes/character.py), {'held-out frames' if job.fit else 'all frames'}; SSIM's windows "
                     f"see the region's surroundings.</p><table><tr><th>model</th><th>engine</th><th>region</th>"
                     f"<th>frames</th>{head}</tr>")
        for s, name, m in regional:
            parts.append(f"<tr><td>{e(s['model'])}</td><td>{e(s['engine'])}</td><td>{e(name)}</td>"
                         f"<td>{m['frames']}</td>{_metric_cells(m)}</tr>")
        for name in dict.fromkeys(n for f in floor for n in f.get("regions", {})):
            ms = [f["regions"][name] for f in floor if name in f.get("regions", {})]
            parts.append(f"<tr><td>ground truth halves (noise floor)</td><td>cycles</td><td>{e(name)}</td>"
                         f"<td>{len(ms)}</td>{_metric_cells(_mean(ms))}</tr>")
        parts.append("</table>")
    fits = [(row, v["fit"]) for row, v in job.preset_file_materials.items() if row.endswith("-fitted") and v.get("fit")]
    if fits:
        parts.append("<h2>Fitted values</h2><p>Levenberg-Marquardt (Ceres) on the training frames' pixels "
                     "(display-referred, robust residual); errors are the core's evaluation on the captured "
                     "inputs (display RMSE).</p><table><tr><th>model</th><th>values (start &rarr; fitted)</th>"
                     "<th>unfitted</th><th>train</th><th>held out</th><th>iterations</th><th>seconds</th></tr>")
        fmt = lambda v: "(" + ", ".join(f"{x:.4g}" for x in v) + ")" if isinstance(v, (list, tuple)) else f"{v:.4g}"
        err = lambda d: f"{d['display']:.4f}" if d else "-"
        for row, f in fits:
            values = "; ".join(f"{e(k)} {fmt(f['start'][k])} &rarr; {fmt(v)}" for k, v in f["values"].items())
            parts.append(f"<tr><td>{e(row)}</td><td style='text-align:left'>{values}</td><td>{err(f['unfitted'])}</td>"
                         f"<td>{err(f['train'])}</td><td>{err(f['held_out'])}</td><td>{f['iterations']}</td>"
                         f"<td>{f['seconds']:.1f}</td></tr>")
        parts.append("</table>")
    return parts


def _html(job, summary, rows, sheets, noise, bakes=(), missing=(), setup=None, floor=()):
    e = html.escape
    parts = ["<!doctype html><meta charset='utf-8'><title>OSS Material comparison</title>",
             "<style>body{font-family:sans-serif;margin:2em}table{border-collapse:collapse}"
             "td,th{border:1px solid #999;padding:3px 8px;text-align:right}img{max-width:100%}</style>",
             f"<h1>OSS Material comparison: {e(job.scene)}</h1>",
             f"<p>{job.resolution[0]}x{job.resolution[1]}, frames {', '.join(map(str, job.frames))}, camera "
             f"{e(job.camera)}; models at {job.samples} samples, ground truth: Cycles path tracing of the exact "
             f"medium at {job.groundtruth_samples} samples. Images: linear EXR in <code>exr/</code>, display PNGs "
             f"({DISPLAY}, {e(job.view)}) in <code>png/</code>, |image - truth| x {DIFF_GAIN:g} in <code>diff/</code>.</p>"]
    if setup:
        parts.append(f"<p>Rendered by {e(setup['blender'])}; reference materials: " +
                     "; ".join(f"{e(k)}: {e(v)}" for k, v in setup["settings"].items()) + ".</p>")
    if noise:
        parts.append(f"<p>Ground truth residual noise (RMSE of the {job.groundtruth_samples}-sample mean, from two "
                     f"independent halves): {statistics.mean(noise):.4f} on average over {len(noise)} frame(s); "
                     "model RMSEs below that level are within the truth's own noise.</p>")
    if summary:
        parts.append("<h2>Against the ground truth (character pixels)</h2><p>RMSE in linear RGB, also after "
                     "the best single exposure scale (the scale beside it); PSNR (peak 1) and SSIM "
                     "(scikit-image) display-referred, view Standard. The last row is the noise floor: one "
                     "half of the ground truth's samples against the other.</p><table><tr><th>model</th>"
                     "<th>engine</th><th>frames</th><th>RMSE</th><th>RMSE, exposure matched</th><th>scale</th>"
                     "<th>PSNR dB</th><th>SSIM</th></tr>")
        rows_html = [(s["model"], s["engine"], s["frames"], s) for s in summary]
        if floor:
            mean_floor = {k: statistics.mean(f[k] for f in floor) for k in METRIC_KEYS}
            rows_html.append(("ground truth halves (noise floor)", "cycles", len(floor), mean_floor))
        for model, engine, frames, m in rows_html:
            parts.append(f"<tr><td>{e(model)}</td><td>{e(engine)}</td><td>{frames}</td>"
                         f"<td>{m['rmse']:.4f}</td><td>{m['rmse_exposure']:.4f}</td><td>{m['exposure_scale']:.3f}</td>"
                         f"<td>{m['psnr']:.2f}</td><td>{m['ssim']:.4f}</td></tr>")
        parts.append("</table>")
        parts.extend(_fit_html(job, summary, floor))
    if rows:
        parts.append("<h2>Timing (seconds per frame)</h2><table><tr><th>model</th><th>engine</th><th>frames</th>"
                     "<th>mean</th><th>median</th><th>min</th><th>max</th><th>every 30 frames</th>"
                     "<th>compile</th><th>peak MB</th></tr>")
        f = lambda v: f"{v:.3f}" if v is not None else "-"
        for r in rows:
            parts.append(f"<tr><td>{e(r['model'])}</td><td>{e(r['engine'])}</td><td>{r['frames']}</td>"
                         f"<td>{r['mean']:.3f}</td><td>{r['median']:.3f}</td><td>{r['min']:.3f}</td>"
                         f"<td>{r['max']:.3f}</td><td>{f(r['every30'])}</td><td>{f(r['compile'])}</td>"
                         f"<td>{r['peak_mb']:.1f}</td></tr>")
        parts.append("</table><p><img src='frame_time.png' alt='frame time per model'></p>")
    if missing:
        parts.append("<p><b>Missing timings</b>: these images are present but have no timing line in "
                     "<code>timings.jsonl</code> (rendered by a run killed before it logged them; delete an image "
                     "to render and time it again): "
                     + ", ".join(e(f"{m} ({en}) frame {f}") for en, m, f in missing) + "</p>")
    if bakes:
        parts.append("<h2>Thickness bake</h2><p>Before its first image, each Blender process that renders a "
                     "scene-lit oss or bssrdf bakes the thickness of the meshes that get the OSS materials "
                     "(<code>oss_material.thickness.bake_thickness</code>, default cone and rays, render "
                     "subdivision); a scene's own <code>OSS Thickness</code> attribute is kept. The -exact models "
                     "ignore it (thickness 0, the paper's form).</p><table><tr><th>engine</th><th>object</th>"
                     "<th>status</th><th>vertices</th><th>rays</th><th>triangles</th><th>min</th><th>mean</th>"
                     "<th>max</th><th>mm per unit</th><th>seconds</th></tr>")
        g = lambda b, k, fmt: fmt.format(b[k]) if k in b else "-"
        for b in bakes:
            parts.append(f"<tr><td>{e(b['engine'])}</td><td>{e(b['object'])}</td><td>{e(b['status'])}</td>"
                         f"<td>{g(b, 'vertices', '{}')}</td><td>{g(b, 'rays', '{}')}</td>"
                         f"<td>{g(b, 'triangles', '{}')}</td><td>{g(b, 'min', '{:.4g}')}</td>"
                         f"<td>{g(b, 'mean', '{:.4g}')}</td><td>{g(b, 'max', '{:.4g}')}</td>"
                         f"<td>{g(b, 'mm_per_unit', '{:g}')}</td><td>{g(b, 'seconds', '{:.3f}')}</td></tr>")
        parts.append("</table>")
    for frame, sheet in sheets:
        parts.append(f"<h2>Frame {frame}</h2><p><img src='{e(sheet)}' alt='frame {frame}'></p>")
    return "\n".join(parts) + "\n"
