"""--fit's check of what renders: the core's fit minimises the core's own
error on the captures, but a row renders through an engine's graph (EEVEE's
closures, its light through the body and its highlight depart from the core
where the translucency acts), so a fit that lowers the core's error can
raise the rendered one. After the fit, each fitted row is rendered on the
training frames and its error on each of them, the object's
display-referred RMSE against the ground truth pooled over the run's engines
(oss_compare.metrics), is set against its unfitted row's. Where it is
higher on any training frame, the values step back along the path from
the unfitted values to the fitted ones (a backtracking line search on
rendered frames: t = 1, 1/2, 1/4, then 0, the unfitted values themselves;
`blend`: geometric in each value positive at both ends, the models' scales
and coefficients, linear in the others),
each step rendered on the training frames, and the first step that renders
no worse than the unfitted row on every training frame is kept: a fit may
not buy its front-lit frames with its back-lit ones (on the head, one that
did rendered its back-lit training frame 10% worse, and its held-out
back-lit frames 7% worse). Held-out frames take no part in the choice. The preset file
records every step's rendered error (its fit object's "render_check").
bpy-free."""

import math
import os

import numpy as np

from . import images, metrics

STEPS = (1.0, 0.5, 0.25, 0.0)


def _between(base, value, t):
    """base^(1 - t) value^t where both are positive, else base + t (value - base).
    The fit's values are scales and coefficients (rho_d, d, sigma_s, alpha,
    ...) whose effects multiply: on the head a straight segment from the
    preset (rho_d 0.51, sigma_s 0.74 /mm) to the fit (9.98, 0.016) rendered
    its half step 4.7x worse than either end (three.js, 0.43 against 0.092
    and 0.069 on frame 1), the geometric one between them (0.088)."""
    if base > 0.0 and value > 0.0:
        return base ** (1.0 - t) * value ** t
    return base + t * (value - base)


def blend(unfitted, fitted, t):
    """Material.to_dict() values at t along the path from `unfitted` (t =
    0) to `fitted` (t = 1): numbers and RGB triples per value (_between),
    everything else (enums, flags) the fitted row's."""
    out = {}
    for key, value in fitted.items():
        base = unfitted.get(key, value)
        if isinstance(value, bool) or isinstance(value, str):
            out[key] = value
        elif isinstance(value, (int, float)) and isinstance(base, (int, float)) and not isinstance(base, bool):
            out[key] = type(value)(_between(base, value, t)) if isinstance(value, float) else value
        elif isinstance(value, (list, tuple)) and isinstance(base, (list, tuple)) and len(value) == len(base):
            out[key] = [_between(b, v, t) for b, v in zip(base, value)]
        else:
            out[key] = value
    return out


def rendered_errors(job, row, frames):
    """{frame: the object's display-referred RMSE of `row` against the
    ground truth, pooled over the job's engines (root of the pixel-weighted
    mean of squares)} over the frames with object pixels; None when an
    image is missing."""
    out = {}
    for frame in frames:
        truth = images.load(job.image_path("cycles", "groundtruth", frame))
        obj = metrics.object_mask(truth)
        if not obj.any():
            continue
        want = images.to_display(truth)[obj]
        squares = []
        for engine in job.engines:
            try:
                got = images.to_display(images.load(job.image_path(engine, row, frame)))[obj]
            except RuntimeError:
                return None
            squares.append(float(np.mean((got - want) ** 2)))
        out[frame] = math.sqrt(sum(squares) / len(squares))
    return out


def rendered_error(job, row, frames):
    """rendered_errors pooled over the frames (each frame the same pixels for
    every row); None when an image is missing or no frame has object pixels."""
    each = rendered_errors(job, row, frames)
    return _pooled(each) if each else None


def _no_worse(errors, limit):
    """Whether a step renders no worse than the unfitted row on every frame."""
    return errors is not None and all(errors[f] <= limit[f] for f in limit)


def _images(job, rows, frames):
    return [(e, row, f, job.image_path(e, row, f)) for row in rows for e in job.engines for f in frames]


def _save(native, row, entry, values, record):
    """The row's preset file again, with the kept values and the check's record."""
    from .fitting import base_model
    from .job import row_model
    model, mode = row_model(base_model(row))
    fit = dict(entry["fit"] or {}) | {"render_check": record}
    native.save_preset_file(entry["file"], native.Material(**values), model, mode, name=entry["name"],
                            base_preset=record["base_preset"], fit=fit)
    entry["values"], entry["fit"] = values, fit


def check(job, rows, base_preset, render, is_complete, log=print):
    """The check of the fitted rows `rows` ({row: job.preset_file_materials'
    entry}, updated in place with the kept values): renders them on the
    training frames with render(images) (an exit status or None), steps
    back where they render worse than their unfitted rows, and rewrites
    their preset files. Returns an exit status to stop with, or None."""
    from oss_material.native import load
    from .fitting import base_model
    native = load()
    train = list(job.train_frames())
    code = render([i for i in _images(job, rows, train) if not is_complete(i[3])])
    if code is not None:
        return code
    unfitted = native.Material(base_preset).to_dict()
    fitted = {row: dict(entry["values"]) for row, entry in rows.items()}
    limit = {row: rendered_errors(job, base_model(row), train) for row in rows}
    steps = {row: [_step(job, row, train, 1.0)] for row in rows}
    checked = [row for row in rows if limit[row] and steps[row][0]["frames"] is not None]
    pending = [row for row in checked if not _no_worse(steps[row][0]["frames"], limit[row])]
    for row in rows:
        if row not in checked:
            log(f"oss-compare: fit check: {row}: an image of the training frames is missing; kept as fitted")
    for t in STEPS[1:]:
        if not pending:
            break
        for row in pending:
            rows[row]["values"] = blend(unfitted, fitted[row], t)
        again = _images(job, pending, train)
        for *_, path in again:
            if os.path.exists(path):
                os.remove(path)
        code = render(again, True)
        if code is not None:
            return code
        for row in pending:
            steps[row].append(_step(job, row, train, t))
        pending = [row for row in pending if t > 0.0 and not _no_worse(steps[row][-1]["frames"], limit[row])]
    for row in checked:
        entry, kept = rows[row], steps[row][-1]
        unfitted_error = _pooled(limit[row])
        record = {"metric": "object display RMSE per training frame, pooled over engines; kept: the first step "
                            "no worse than unfitted on every training frame", "frames": train,
                  "engines": list(job.engines), "unfitted": unfitted_error,
                  "unfitted_frames": {str(f): e for f, e in limit[row].items()},
                  "steps": [{"t": s["t"], "error": s["error"],
                             "frames": {str(f): e for f, e in (s["frames"] or {}).items()}} for s in steps[row]],
                  "kept_t": kept["t"], "base_preset": base_preset}
        _save(native, row, entry, entry["values"], record)
        kept_error = "an image failed" if kept["error"] is None else f"{kept['error']:.4f}"
        log(f"oss-compare: fit check: {row}: rendered error {steps[row][0]['error']:.4f} fitted, "
            f"{unfitted_error:.4f} unfitted (training frames pooled); kept t = {kept['t']:g} ({kept_error})")
    return None


def _pooled(errors):
    return math.sqrt(sum(e * e for e in errors.values()) / len(errors))


def _step(job, row, frames, t):
    """One step's record: t, its errors per frame and pooled (None: an image missing)."""
    each = rendered_errors(job, row, frames)
    return {"t": t, "frames": each, "error": _pooled(each) if each else None}
