"""The report's index.html: the run, the metrics against the ground truth
(full frame and object pixels, oss_compare.metrics), the held-out frames,
regions and fitted values of --fit, fidelity against cost, timing, thickness
bakes and the sheet of every frame. bpy-free."""

import html
import statistics

from .images import DISPLAY
from .metrics import OBJECT_ALPHA, SSIM_WINDOW, mean_metrics

e = html.escape  # what every section escapes its text with
DIFF_GAIN = 4.0  # |image - truth| x DIFF_GAIN in diff/
FLOOR = "ground truth halves (noise floor)"
METRIC_HEAD = ("<th>RMSE</th><th>RMSE, exposure matched</th><th>scale</th><th>PSNR dB</th><th>SSIM</th>"
               "<th>object RMSE, display</th><th>object SSIM</th>")
OBJECT_NOTE = (f"Object columns: the pixels the ground truth covers fully (alpha &ge; {OBJECT_ALPHA:g}); display "
               f"RMSE (view Standard, [0, 1]) over them, and SSIM averaged over those whose whole "
               f"{SSIM_WINDOW}x{SSIM_WINDOW} window lies on them, so no background pixel counts. The other "
               f"columns are full frame: the pixels it covers more than half, with SSIM windows that reach "
               f"into the background at the outline.")


def _f(value, fmt):
    return "-" if value is None else format(value, fmt)


def _metric_cells(m):
    """The table cells of one metrics dict (metrics.metrics or mean_metrics)."""
    obj = m.get("object") or {}
    return (f"<td>{m['rmse']:.4f}</td><td>{m['rmse_exposure']:.4f}</td><td>{m['exposure_scale']:.3f}</td>"
            f"<td>{m['psnr']:.2f}</td><td>{m['ssim']:.4f}</td>"
            f"<td>{_f(obj.get('rmse_display'), '.4f')}</td><td>{_f(obj.get('ssim'), '.4f')}</td>")


def failures_html(failures):
    """The paragraph of the images that failed for good, or ''."""
    if not failures:
        return ""
    items = "".join(f"<li>{html.escape(f'{r[1]} ({r[0]}) frame {r[2]}: {r[3]}')}</li>" for r in
                    ((f["engine"], f["model"], f["frame"], f.get("error", "")) for f in failures))
    return (f"<h2>Failed images</h2><p>{len(failures)} image(s) failed for good (not in the tables "
            f"below; a rerun renders them again):</p><ul>{items}</ul>\n")


def _held_out_html(job, summary, floor):
    """The held-out table of --fit, with the noise floor of those frames."""
    held = [s for s in summary if s.get("held_out")]
    if not held:
        return []
    parts = [f"<h2>Held-out frames</h2><p>Fitted on frame(s) {', '.join(map(str, job.train_frames()))}; "
             f"these rows are the other frames only.</p><table><tr><th>model</th><th>engine</th>"
             f"<th>frames</th>{METRIC_HEAD}</tr>"]
    for s in held:
        parts.append(f"<tr><td>{e(s['model'])}</td><td>{e(s['engine'])}</td>"
                     f"<td>{', '.join(map(str, s['held_out']['frames']))}</td>{_metric_cells(s['held_out'])}</tr>")
    train = set(job.train_frames())
    held_floor = [f for f in floor if f["frame"] not in train]
    if held_floor:
        parts.append(f"<tr><td>{FLOOR}</td><td>cycles</td><td>{', '.join(str(f['frame']) for f in held_floor)}"
                     f"</td>{_metric_cells(mean_metrics(held_floor))}</tr>")
    parts.append("</table>")
    return parts


def _regions_html(job, summary, floor):
    """The per-region table (face, hands) where the run has the fit's captures."""
    regional = [(s, name, m) for s in summary for name, m in s["regions"].items()]
    if not regional:
        return []
    parts = [f"<h2>Regions</h2><p>The pixels of the character's face and hands (spheres around them, "
             f"scenes/character.py), {'held-out frames' if job.fit else 'all frames'}; the full-frame SSIM's "
             f"windows see the region's surroundings, the object SSIM's only the object's pixels.</p><table>"
             f"<tr><th>model</th><th>engine</th><th>region</th><th>frames</th>{METRIC_HEAD}</tr>"]
    for s, name, m in regional:
        parts.append(f"<tr><td>{e(s['model'])}</td><td>{e(s['engine'])}</td><td>{e(name)}</td>"
                     f"<td>{m['frames']}</td>{_metric_cells(m)}</tr>")
    for name in dict.fromkeys(n for f in floor for n in f.get("regions", {})):
        ms = [f["regions"][name] for f in floor if name in f.get("regions", {})]
        parts.append(f"<tr><td>{FLOOR}</td><td>cycles</td><td>{e(name)}</td>"
                     f"<td>{len(ms)}</td>{_metric_cells(mean_metrics(ms))}</tr>")
    parts.append("</table>")
    return parts


def _fits_html(job):
    """The fitted values of --fit's rows."""
    fits = [(row, v["fit"]) for row, v in job.preset_file_materials.items() if row.endswith("-fitted") and v.get("fit")]
    if not fits:
        return []
    parts = ["<h2>Fitted values</h2><p>Levenberg-Marquardt (Ceres) on the training frames' pixels "
             "(display-referred, robust residual); errors are the core's evaluation on the captured "
             "inputs (display RMSE).</p><table><tr><th>model</th><th>values (start &rarr; fitted)</th>"
             "<th>unfitted</th><th>train</th><th>held out</th><th>iterations</th><th>seconds</th></tr>"]
    fmt = lambda v: "(" + ", ".join(f"{x:.4g}" for x in v) + ")" if isinstance(v, (list, tuple)) else f"{v:.4g}"
    err = lambda d: f"{d['display']:.4f}" if d else "-"
    for row, f in fits:
        values = "; ".join(f"{e(k)} {fmt(f['start'][k])} &rarr; {fmt(v)}" for k, v in f["values"].items())
        parts.append(f"<tr><td>{e(row)}</td><td style='text-align:left'>{values}</td><td>{err(f['unfitted'])}</td>"
                     f"<td>{err(f['train'])}</td><td>{err(f['held_out'])}</td><td>{f['iterations']}</td>"
                     f"<td>{f['seconds']:.1f}</td></tr>")
    parts.append("</table>")
    return parts


def fidelity_html(fidelity):
    """Fidelity against cost: per engine the plot and its numbers, or why there is none."""
    if not fidelity:
        return []
    parts = ["<h2>Fidelity against cost</h2><p>Object SSIM and object display RMSE (see above) against "
             "each model's mean frame time divided by Principled-SSS's in the same engine and run; the dashed "
             "line is the noise floor (one half of the ground truth's samples against the other).</p>"]
    for engine, entry in fidelity.items():
        if entry["note"]:
            parts.append(f"<p><b>{e(engine)}</b>: no plot: {e(entry['note'])}.</p>")
            continue
        frames = "held-out frames" if entry["frames"] == "held_out" else "all frames"
        parts.append(f"<h3>{e(engine)}</h3><p>{frames}; Principled-SSS: "
                     f"{entry['reference']['mean_seconds']:.3f} s per frame.</p><table><tr><th>model</th>"
                     "<th>mean s</th><th>cost vs Principled-SSS</th><th>object SSIM</th>"
                     "<th>object RMSE, display</th></tr>")
        for p in entry["points"]:
            parts.append(f"<tr><td>{e(p['model'])}</td><td>{p['mean_seconds']:.3f}</td>"
                         f"<td>{p['cost_vs_principled_sss']:.3f}</td><td>{_f(p['object_ssim'], '.4f')}</td>"
                         f"<td>{_f(p['object_rmse_display'], '.4f')}</td></tr>")
        floor = entry["noise_floor"]
        if floor:
            parts.append(f"<tr><td>{FLOOR}</td><td></td><td></td><td>{_f(floor['ssim'], '.4f')}</td>"
                         f"<td>{_f(floor['rmse_display'], '.4f')}</td></tr>")
        parts.append(f"</table><p><img src='{e(entry['plot'])}' alt='fidelity against cost, {e(engine)}'></p>")
    return parts


def _intro(job, setup, noise, noise_object):
    parts = ["<!doctype html><meta charset='utf-8'><title>OSS Material comparison</title>",
             "<style>body{font-family:sans-serif;margin:2em}table{border-collapse:collapse}"
             "td,th{border:1px solid #999;padding:3px 8px;text-align:right}img{max-width:100%}</style>",
             f"<h1>OSS Material comparison: {e(job.scene)}</h1>",
             f"<p>{job.resolution[0]}x{job.resolution[1]}, frames {', '.join(map(str, job.frames))}, camera "
             f"{e(job.camera)}; models at {job.samples} samples, ground truth: Cycles path tracing of the exact "
             f"medium at {job.groundtruth_samples} samples. Images: linear EXR in <code>exr/</code>, display PNGs "
             f"({DISPLAY}, {e(job.view)}) in <code>png/</code>, |image - truth| x {DIFF_GAIN:g} in "
             "<code>diff/</code>.</p>"]
    if setup:
        parts.append(f"<p>Rendered by {e(setup['blender'])}; reference materials: " +
                     "; ".join(f"{e(k)}: {e(v)}" for k, v in setup["settings"].items()) + ".</p>")
    if noise:
        values = [v for v in noise_object if v is not None]
        on_object = f" ({statistics.mean(values):.4f} over the object's pixels)" if values else ""
        parts.append(f"<p>Ground truth residual noise (RMSE of the {job.groundtruth_samples}-sample mean, from two "
                     f"independent halves): {statistics.mean(noise):.4f}{on_object} on average over {len(noise)} "
                     "frame(s); model RMSEs below that level are within the truth's own noise.</p>")
    return parts


def _summary_html(summary, floor):
    parts = ["<h2>Against the ground truth (character pixels)</h2><p>RMSE in linear RGB, also after "
             "the best single exposure scale (the scale beside it); PSNR (peak 1) and SSIM "
             "(scikit-image) display-referred, view Standard. " + OBJECT_NOTE + " The last row is the noise "
             "floor: one half of the ground truth's samples against the other.</p><table><tr><th>model</th>"
             f"<th>engine</th><th>frames</th>{METRIC_HEAD}</tr>"]
    rows = [(s["model"], s["engine"], s["frames"], s) for s in summary]
    if floor:
        rows.append((FLOOR, "cycles", len(floor), mean_metrics(floor)))
    for model, engine, frames, m in rows:
        parts.append(f"<tr><td>{e(model)}</td><td>{e(engine)}</td><td>{frames}</td>{_metric_cells(m)}</tr>")
    parts.append("</table>")
    return parts


def _timing_html(rows, missing):
    parts = []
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
    return parts


def _bakes_html(bakes):
    if not bakes:
        return []
    parts = ["<h2>Thickness bake</h2><p>Before its first image, each Blender process that renders a "
             "scene-lit oss or bssrdf bakes the thickness of the meshes that get the OSS materials "
             "(<code>oss_material.thickness.bake_thickness</code>, default cone and rays, render "
             "subdivision); a scene's own <code>OSS Thickness</code> attribute is kept. The -exact models "
             "ignore it (thickness 0, the paper's form).</p><table><tr><th>engine</th><th>object</th>"
             "<th>status</th><th>vertices</th><th>rays</th><th>triangles</th><th>min</th><th>mean</th>"
             "<th>max</th><th>mm per unit</th><th>seconds</th></tr>"]
    g = lambda b, k, fmt: fmt.format(b[k]) if k in b else "-"
    for b in bakes:
        parts.append(f"<tr><td>{e(b['engine'])}</td><td>{e(b['object'])}</td><td>{e(b['status'])}</td>"
                     f"<td>{g(b, 'vertices', '{}')}</td><td>{g(b, 'rays', '{}')}</td>"
                     f"<td>{g(b, 'triangles', '{}')}</td><td>{g(b, 'min', '{:.4g}')}</td>"
                     f"<td>{g(b, 'mean', '{:.4g}')}</td><td>{g(b, 'max', '{:.4g}')}</td>"
                     f"<td>{g(b, 'mm_per_unit', '{:g}')}</td><td>{g(b, 'seconds', '{:.3f}')}</td></tr>")
    parts.append("</table>")
    return parts


def _verdict_html(record):
    verdict = record.get("verdict", "agrees" if record["agrees"] else "disagrees")
    if verdict == "inconclusive":
        obj = record["regions"]["object"]
        why = ("Mitsuba found no light on the object" if not obj["mitsuba"][0] > 0.0
               else f"too noisy to tell (the ratio's error is {obj['ratio_error']:.3f})")
        return f"<b>Inconclusive</b>: {why}; raise --mitsuba-samples, or light the object."
    return (f"<b>{'Agrees' if verdict == 'agrees' else 'Does not agree'}</b> within {record['tolerance']:.0%} "
            f"plus 3 sigma on the object.")


def crosscheck_html(record):
    """The Mitsuba cross-check (oss_compare.crosscheck.report_record): its
    table, verdict and difference image, or why it is missing."""
    if record is None:
        return []
    head = "<h2>The reference against Mitsuba 3</h2>"
    if "failed" in record:
        return [head, f"<p class='failed'>The cross-check did not run: {html.escape(record['failed'])}</p>"]
    m = record["mitsuba"]
    lights = ", ".join(f"{html.escape(x['name'])} {x['radius']:.3g}" for x in record["lights"])
    parts = [head, f"<p>Frame {record['frame']} at {record['resolution'][0]}x{record['resolution'][1]}, "
                   f"rendered by Mitsuba {html.escape(m['version'])} ({html.escape(m['variant'])}, "
                   f"{html.escape(m['integrator'])}, {record['seeds']} seeds of {m['samples']} samples) and by "
                   f"the Cycles reference ({html.escape(record.get('reference', 'shadow-rays'))}, "
                   f"{record['seeds']} seeds of {record['cycles_samples']}) from the same "
                   f"description, the point lights as spheres of radius {lights} in both. Region means over "
                   f"the object (the reference's alpha 1) and its halves, mean &plusmn; the error of the mean "
                   f"over the seeds. {_verdict_html(record)}</p>",
             "<table><tr><th>region</th><th>Cycles reference</th><th>Mitsuba</th><th>Mitsuba / Cycles</th></tr>"]
    for name, r in record["regions"].items():
        (mc, ec), (mm, em) = r["cycles"], r["mitsuba"]
        parts.append(f"<tr><td>{html.escape(name)}</td><td>{mc:.5f} &plusmn; {ec:.5f}</td><td>{mm:.5f} &plusmn; "
                     f"{em:.5f}</td><td>{r['ratio']:.4f} &plusmn; {r['ratio_error']:.4f}</td></tr>")
    parts.append("</table>")
    parts.append(f"<p><img src='{html.escape(record['difference'])}' alt='Mitsuba minus Cycles' width='384'><br>"
                 f"0.5 + 4 (Mitsuba &minus; Cycles), per channel: grey is no difference.</p>")
    return parts


def page(job, summary, rows, sheets, noise, bakes=(), missing=(), setup=None, floor=(), fidelity=None,
         noise_object=(), failures=(), crosscheck=None):
    """index.html's text. The paragraph of failed images (failures_html), if
    any, comes before the first table."""
    parts = _intro(job, setup, noise, noise_object)
    parts.append(failures_html(failures))
    if summary:
        parts.extend(_summary_html(summary, floor))
        parts.extend(_held_out_html(job, summary, floor))
        parts.extend(_regions_html(job, summary, floor))
        parts.extend(_fits_html(job))
    parts.extend(fidelity_html(fidelity))
    parts.extend(crosscheck_html(crosscheck))
    parts.extend(_timing_html(rows, missing))
    parts.extend(_bakes_html(bakes))
    for frame, path in sheets:
        parts.append(f"<h2>Frame {frame}</h2><p><img src='{html.escape(path)}' alt='frame {frame}'></p>")
    return "\n".join(p for p in parts if p) + "\n"
