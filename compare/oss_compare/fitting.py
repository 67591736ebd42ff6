"""The fit of oss-compare --fit and of oss-fit: each paper model's free
coefficients fitted to a run's own path-traced ground truth with the core's
Levenberg-Marquardt (oss.fit, core/include/oss/fit.h), on the shading inputs
that Blender rendered for the training frames (oss_compare.capture), then
checked on held-out frames (oss.fit_errors), and written as preset files
(README "Preset files") that the add-on, oss-glsl and oss-compare load.
bpy-free.

The data of a frame: the character's pixels of its capture whose ground-truth
alpha is 1 (no edge pixels, whose colour mixes the background), at most
`max_points` of them (a random subset, fixed seed). Several frames fit
together: in the scene-lit mode each frame's lights are lights of their own,
visible (visibility as traced) only to that frame's pixels; in the exact mode
(the rows oss-exact, ...) the frames share their one key light
(exact_arguments).
"""

import os

import numpy as np

from oss_material.native import load as _load_native

from . import capture as captures
from . import files
from .job import row_model, scene_preset

FITTED = "-fitted"
# The comparison's fit of the models with a Ward lobe (OSS, BRDF): the
# reference is a smooth dielectric boundary of index eta around the medium
# (oss_compare.worker, groundtruth), so its reflection has no colour and the
# strength of that boundary: the start holds rho_s at its normal-incidence
# Fresnel reflectance F0 = ((eta - 1) / (eta + 1))^2 and f_s white
# (boundary_start), and the fit leaves them there. With them free (the
# core's default set), the display-referred residual, which clamps the
# highlights, cannot tell the lobe from a colour term: on make demo's
# close-up the fit made the lobe a broad magenta tint (alpha 1, f_s (1, 0,
# 2.6)) and left the reference's highlights out (held-out linear RMSE 1.28x
# Principled-SSS's; with the boundary's lobe, 1.16x, and SSIM 0.940 against
# 0.929). The colour is then the medium's own, sigma_s (per channel), and
# the lobe's width alpha (tied: the boundary is isotropic) is fitted from
# several starts (ALPHA_STARTS), the lowest cost kept: from the preset's
# alpha 0.3 the fit stopped at the bound 1, from 0.03 at 0.011 with a
# training cost 0.73x as high (measured).
# The free sets of the comparison's fit are oss.fit_parameters' defaults but
# those below. The scaled BSSRDF's scene-lit default (mm_per_unit and an output gain)
# has no place on the add-on's node (mm_per_unit is driven by the scene's unit
# scale and the node has no output gain), so it fits the medium's scattering
# sigma_s (per channel), which sets the albedo and so R_d. sigma_a stays the
# preset's: with it free, the fit on the character drove the red absorption
# to 3e-4 mm^-1 (sigma_tr 0.006 mm^-1), and EEVEE then passed a quarter of the
# light through a 200 mm torso, which the held-out frames' truth does not show
# (measured: its held-out SSIM fell from 0.91 to 0.73).
# The exact BSSRDF's default (k and the gain) has no gain on the node either:
# it fits k and sigma_s.
LOBE_FREE = ("rho_d", "rho_ts", "d", "sigma_s", "alpha")
COMPARE_FREE = {"bssrdf": ("sigma_s",), "bssrdf-exact": ("k", "sigma_s"), "oss": LOBE_FREE, "oss-exact": LOBE_FREE,
                "brdf": ("sigma_s", "alpha"), "brdf-exact": ("sigma_s", "alpha")}
ALPHA_STARTS = (None, 0.1, 0.03)  # None: the start's own alpha (the preset's)
MAX_POINTS = 40000


class FitError(RuntimeError):
    """A fit that cannot run: missing data, a capture of another size."""


def fitted_row(model):
    return model + FITTED


def base_model(row):
    return row[:-len(FITTED)] if row.endswith(FITTED) else row


def preset_path(out, row):
    return os.path.join(out, "fit", f"{row}.json")


def split_frames(frames, train=None):
    """(train, held-out): `train` if given (each must be a frame of the run),
    else every other frame from the first."""
    frames = list(frames)
    if train is None:
        train = frames[::2]
    bad = [f for f in train if f not in frames]
    if bad:
        raise FitError(f"fit_frames: frame {bad[0]} is not a frame of the run (frames {', '.join(map(str, frames))})")
    if not train:
        raise FitError("fit_frames: expected at least one training frame")
    return list(train), [f for f in frames if f not in train]


def frame_data(cap, truth, max_points=MAX_POINTS, seed=1):
    """One frame's points: the capture's pixels where the ground truth
    (h, w, 4) covers the pixel fully. Returns a dict of arrays and lights."""
    meta = cap["meta"]
    h, w = truth.shape[:2]
    if (meta["width"], meta["height"]) != (w, h):
        raise FitError(f"capture of frame {meta['frame']} is {meta['width']}x{meta['height']}, its ground truth "
                       f"{w}x{h}: expected the same resolution (delete the capture to render it again)")
    flat = truth.reshape(-1, truth.shape[2])
    keep = flat[cap["index"], 3] >= 0.999
    picks = np.flatnonzero(keep)
    if len(picks) > max_points:
        picks = np.sort(np.random.default_rng(seed + meta["frame"]).choice(picks, max_points, replace=False))
    out = {k: cap[k][picks] for k in ("P", "N", "T", "V", "thickness", "visibility", "region")}
    out["target"] = flat[cap["index"][picks], :3].astype(np.float64)
    out["lights"] = meta["lights"]
    out["world"] = world_irradiance(meta, len(picks))
    out["key_light"] = meta.get("key_light")
    out["frame"] = meta["frame"]
    return out


def world_irradiance(meta, n):
    """The world's light at a frame's n points, (n, 3): E_front = E_back =
    pi L_w for a world of one radiance L_w (meta "world"), the irradiance of
    either hemisphere of a uniform sky with nothing in the way, which is what
    EEVEE's Diffuse and Translucent BSDFs take from it (no ambient occlusion;
    Cycles' truth has the floor and the body in the way: the fit's error
    there is the renderers' difference). None where the world is not one
    colour: the fit leaves its light out (fit_rows says so)."""
    radiance = meta.get("world")
    if radiance is None:
        return None
    return np.tile(np.pi * np.asarray(radiance, dtype=np.float64), (n, 1))


def stack(frames):
    """The points of several frames as one data set: each frame's lights
    separate, visible to its own points only."""
    n_lights = sum(len(f["lights"]) for f in frames)
    vis = np.zeros((sum(len(f["P"]) for f in frames), n_lights))
    row = col = 0
    for f in frames:
        n, k = len(f["P"]), len(f["lights"])
        vis[row:row + n, col:col + k] = f["visibility"]
        row, col = row + n, col + k
    data = {k: np.concatenate([f[k] for f in frames]) for k in ("P", "N", "T", "V", "thickness", "target")}
    data["visibility"] = vis
    worlds = [f.get("world") for f in frames]
    data["world"] = None if all(w is None for w in worlds) else np.concatenate(
        [w if w is not None else np.zeros((len(f["P"]), 3)) for f, w in zip(frames, worlds)])
    data["lights"] = [light for f in frames for light in f["lights"]]
    return data


def _arguments(native, data):
    world = data.get("world")
    return dict(P=data["P"], N=data["N"], T=data["T"], V=data["V"], target=data["target"],
                lights=[native.Light(**kw) for kw in data["lights"]], visibility=data["visibility"],
                thickness=data["thickness"], E_front=world, E_back=world)


def exact_arguments(frames):
    """oss.fit's arguments in the exact mode for the points of several
    frames: one key light (the exact models' node reads one), so each
    frame's points move by the offset of its key light from the first
    frame's. The exact models read a point's position only through the
    vector to the light, x_light - P (the light's direction, and its
    distance: OSS's d_L, the dipole's r = k |x - x_light|; models.h), which
    the move keeps, so that each frame's radiance is unchanged, exactly.
    The frames must share the light's colour and L (its power times the
    node's L_per_W); thickness 0, as the exact models render it."""
    keys = [f.get("key_light") for f in frames]
    missing = [f["frame"] for f, k in zip(frames, keys) if not k]
    if missing:
        raise FitError(f"the capture of frame {missing[0]} names no key light: the exact models need the point "
                       f"light their node reads (a scene without one cannot fit them)")
    ref = keys[0]
    for f, k in zip(frames[1:], keys[1:]):
        if not (np.allclose(k["color"], ref["color"], rtol=1e-6, atol=0) and
                np.isclose(k["L"], ref["L"], rtol=1e-6, atol=0)):
            raise FitError(f"the key light '{ref['name']}' has colour {tuple(ref['color'])} and L {ref['L']:g} in "
                           f"frame {frames[0]['frame']} but {tuple(k['color'])} and {k['L']:g} in frame "
                           f"{f['frame']}: the exact mode fits frames with one light; choose training frames where "
                           f"it is the same")
    origin = np.asarray(ref["position"], dtype=np.float64)
    moved = [f["P"] + (origin - np.asarray(k["position"], dtype=np.float64)) for f, k in zip(frames, keys)]
    stacked = {k: np.concatenate([f[k] for f in frames]) for k in ("N", "T", "V", "target")}
    return dict(P=np.concatenate(moved), **stacked, mode="exact", light_position=tuple(origin),
                light_color=tuple(ref["color"]), L=ref["L"])


def arguments(native, mode, frames):
    """oss.fit's and oss.fit_errors' data arguments of a list of frame_data."""
    return _arguments(native, stack(frames)) if mode == "scene" else exact_arguments(frames)


def load_frames(out, frames, truth_path, max_points=MAX_POINTS):
    """{frame: frame_data} of the captures and ground truths in `out`."""
    from . import images
    result = {}
    for frame in frames:
        path, truth = captures.capture_path(out, frame), truth_path(frame)
        for p, what in ((path, "capture"), (truth, "ground truth")):
            if not os.path.isfile(p):
                raise FitError(f"the {what} of frame {frame} is missing: expected '{p}' (oss-compare --fit renders it)")
        try:
            files.check_size(path, files.CAPTURE_LIMIT, "capture file")  # numpy reads it whole
            cap = captures.load(path)
        except ValueError as exc:  # files.FileTooLarge included
            raise FitError(str(exc)) from None
        except OSError as exc:
            raise FitError(f"capture file '{path}' cannot be read: {exc.strerror or exc}") from None
        result[frame] = frame_data(cap, images.load(truth), max_points)
    return result


def fit_model(native, row, start, train, free=None, log=print, **options):
    """oss.fit of the row `row` ('oss', 'oss-exact', ...) from the
    oss.Material `start` on the frames `train` (a list of frame_data)."""
    model, mode = row_model(row)
    args = arguments(native, mode, train)
    names = free or native.fit_parameters(model, mode)["default"]
    log(f"oss-fit: {row}: {len(args['P'])} points, free {', '.join(names)}")
    return native.fit(model, start, **args, free=list(free) if free else None, **options)


def boundary_start(native, base, row):
    """The start of the comparison's fit: the preset `base`, with the
    reflection of the reference's boundary where the model has a Ward lobe
    (rho_s = F0 of eta; OSS: f_s white). Returns (material, {held name: value})."""
    start = native.Material(base)
    model, _ = row_model(row)
    if model not in ("oss", "brdf"):
        return start, {}
    held = {"rho_s": ((start.eta - 1.0) / (start.eta + 1.0)) ** 2}
    if model == "oss":
        held["f_s"] = (1.0, 1.0, 1.0)
    return native.Material(**(start.to_dict() | held)), held


def fit_starts(native, row, start, train, free=None, log=print, starts=ALPHA_STARTS):
    """fit_model from each alpha of `starts` (None: start's own) where the
    lobe's width is free (alpha, alpha_x or alpha_y), else once; returns the
    result of the lowest cost, with "starts": [(alpha, cost)] of each."""
    names = set(free or ())
    if not names & {"alpha", "alpha_x", "alpha_y"}:
        return fit_model(native, row, start, train, free, log) | {"starts": []}
    best, tried, seconds = None, [], 0.0
    for a in starts:
        s = start if a is None else native.Material(**(start.to_dict() | {"alpha_x": a, "alpha_y": a}))
        r = fit_model(native, row, s, train, free, log)
        tried.append((s.alpha_x, r["cost"]))
        seconds += r["seconds"]
        log(f"oss-fit: {row}: from alpha {s.alpha_x:g}: cost {r['cost']:.6g} after {r['iterations']} iterations "
            f"(alpha {r['material'].alpha_x:.4g})")
        if best is None or r["cost"] < best["cost"]:
            best = r
    return best | {"starts": tried, "seconds": seconds}  # seconds: every start's


def errors(native, row, material, frames, gain=1.0):
    """oss.fit_errors of `row` over frames (a list of frame_data), each frame
    with its own lights, pooled over their pixels."""
    model, mode = row_model(row)
    each = [native.fit_errors(model, material, **arguments(native, mode, [f]), gain=gain) for f in frames]
    n = sum(e["pixels"] for e in each)
    return {k: float(np.sqrt(sum(e[k] ** 2 * e["pixels"] for e in each) / n)) for k in ("linear", "display")} | \
        {"pixels": n}


def fit_rows(job, models, train_frames, held_out, truth_path, free=None, log=print, max_points=MAX_POINTS,
             out_dir=None):
    """Fits each row of `models` (scene-lit or -exact) to the run in job.out, writes
    out/fit/<model>-fitted.json, and returns {row: {"file", "name", "values",
    "fit"}} as job.preset_file_materials holds them."""
    native = _load_native()
    if not native.FIT_AVAILABLE:
        raise FitError("this build of the oss module has no solver (Ceres): oss.fit cannot run")
    data = load_frames(job.out, sorted(set(train_frames) | set(held_out)), truth_path, max_points)
    train = [data[f] for f in train_frames]
    test = [data[f] for f in held_out]
    base = job.preset or scene_preset(job.scene)
    worlds = {f["frame"]: None if f["world"] is None else [round(float(c) / np.pi, 6) for c in f["world"][0]]
              for f in data.values() if len(f["P"])}
    unknown = sorted(frame for frame, w in worlds.items() if w is None)
    known = sorted({tuple(w) for w in worlds.values() if w is not None})
    if known:
        log("oss-fit: the world's light, as the models' ambient term: radiance "
            + ", ".join(map(str, known)) + (f"; left out on frames {', '.join(map(str, unknown))}, whose world is "
                                            f"not one colour" if unknown else ""))
    elif unknown:
        log(f"oss-fit: the world's light is left out (frames {', '.join(map(str, unknown))}: a world that is not "
            f"one colour)")
    rows = {}
    for model in models:
        core_model, mode = row_model(model)
        start, kept = boundary_start(native, base, model)
        chosen = (free or {}).get(model) or COMPARE_FREE.get(model)
        r = fit_starts(native, model, start, train, chosen, log)
        fitted = r["material"]
        held = errors(native, model, fitted, test, r["gain"]) if test else None
        before = errors(native, model, native.Material(base), test or train)  # the unfitted row: the preset
        summary = {"reference": {"scene": job.scene, "camera": job.camera, "resolution": list(job.resolution),
                                 "groundtruth_samples": job.groundtruth_samples, "out": job.out},
                   "free": r["free"], "start": r["start"], "values": r["values"],
                   "boundary": {k: v for k, v in kept.items() if k not in r["free"]},
                   "alpha_starts": [{"alpha": a, "cost": c} for a, c in r["starts"]],
                   "train_frames": list(train_frames), "held_out_frames": list(held_out),
                   "world": {str(f): w for f, w in sorted(worlds.items())},
                   "train": r["rmse"], "held_out": held, "unfitted": before,
                   "initial_cost": r["initial_cost"], "cost": r["cost"],
                   "iterations": r["iterations"], "converged": r["converged"], "seconds": r["seconds"],
                   "termination": r["termination"]}
        row = fitted_row(model)
        path = os.path.join(out_dir, f"{row}.json") if out_dir else preset_path(job.out, row)
        os.makedirs(os.path.dirname(path), exist_ok=True)
        name = f"{base} {model} fitted"
        native.save_preset_file(path, fitted, core_model, mode, name=name, base_preset=base, fit=summary)
        log(f"oss-fit: {model}: {r['iterations']} iterations"
            + (f" (the best of {len(r['starts'])} starts)" if r["starts"] else "")
            + f" in {r['seconds']:.1f} s, display RMSE train "
            f"{r['rmse']['display']:.4f}" + (f", held-out {held['display']:.4f} (unfitted {before['display']:.4f})"
                                             if held else "") + f" -> {path}")
        rows[row] = {"file": path, "name": name, "values": fitted.to_dict(), "fit": summary}
    return rows


def load_rows(job, models):
    """The fit files of an earlier run, or None when any is missing."""
    native = _load_native()
    rows = {}
    for model in models:
        path = preset_path(job.out, fitted_row(model))
        if not os.path.isfile(path):
            return None
        f = native.load_preset_file(path)
        rows[fitted_row(model)] = {"file": path, "name": f.name, "values": f.material.to_dict(), "fit": f.fit}
    return rows
