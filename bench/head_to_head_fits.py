"""The fits of bench/threejs_head_to_head.py, bpy-free:

- the competitors' cheap colour fits (each render is affine in its colours,
  so a fitted image is a combination of basis renders of the same page run);
- OSS's fit for three.js: oss-compare's fit file holds the core's own fit
  (its "values", the t = 1 end of the render check's path) and the
  values that EEVEE's render check kept (compare/oss_compare/render_check.py).
  The three.js module is a view of the core (web.threejs_parity: within 4e-6),
  so three.js gets the same check in its own renders: the steps t = 1, 1/2,
  1/4 along the path from the preset (t = 0) to the core's fit, and the
  first that renders no worse than the preset on every training frame
  (oss_compare.render_check's rule and path, in three.js's renders).
"""

import numpy as np
from oss_compare.render_check import STEPS as CHECK_STEPS
from oss_compare.render_check import blend  # noqa: F401 (the bench's steps: the same path as EEVEE's check)

STEPS = tuple(t for t in CHECK_STEPS if t > 0.0)  # 1, 1/2, 1/4; t = 0 is the preset


def fit_affine(ref, base, dirs):
    """Per channel, the non-negative coefficients c minimising |base + sum_k
    c_k (dir_k - base) - ref|^2 over the pixels (n, 3 arrays). Returns (k, 3)."""
    out = np.zeros((len(dirs), 3))
    for ch in range(3):
        A = np.stack([d[:, ch] - base[:, ch] for d in dirs], axis=1)
        y = ref[:, ch] - base[:, ch]
        c, *_ = np.linalg.lstsq(A, y, rcond=None)
        if np.any(c < 0):  # the best with the negative ones at 0
            keep = c > 0
            c = np.zeros(len(dirs))
            if keep.any():
                c[keep] = np.linalg.lstsq(A[:, keep], y, rcond=None)[0].clip(0)
        out[:, ch] = c
    return out


def srgb(x):
    """The sRGB transfer function of x clamped to [0, 1] (Blender's Standard view)."""
    x = np.clip(x, 0.0, 1.0)
    return np.where(x <= 0.0031308, 12.92 * x, 1.055 * np.power(x, 1 / 2.4) - 0.055)


def fit_display(ref, base, dirs):
    """The coefficients of fit_affine refined to minimise the display RMSE
    (the sRGB transfer of the clamped value, as the metric's view) over the
    pixels: scipy's least_squares from the linear fit, bounds c >= 0."""
    from scipy.optimize import least_squares
    c0 = fit_affine(ref, base, dirs)
    target = srgb(ref)

    def residual(x):
        return (srgb(affine(base, dirs, x.reshape(c0.shape))) - target).ravel()
    r = least_squares(residual, np.maximum(c0, 1e-6).ravel(), bounds=(0.0, np.inf))
    return r.x.reshape(c0.shape)


def affine(base, dirs, c):
    """base + sum_k c_k (dir_k - base) on the RGB channels (an alpha channel kept as base's)."""
    out = base.copy()
    out[..., :3] += sum(c[k] * (d[..., :3] - base[..., :3]) for k, d in enumerate(dirs))
    return out


def core_fit(native, path):
    """(preset, the core's fit as Material.to_dict() values, EEVEE's kept t
    or None, train frames) of oss-compare's fit file `path`: the preset with
    the fit's held boundary values and its free values ("alpha" ties
    alpha_x and alpha_y, as the comparison's fit does). Where EEVEE's check
    kept t = 1, these equal the file's own values (checked)."""
    f = native.load_preset_file(path)
    fit = f.fit or {}
    if not f.base_preset or "values" not in fit:
        raise SystemExit(f"{path}: not an oss-compare fit file (no base_preset or fit.values)")
    values = native.Material(f.base_preset).to_dict() | dict(fit.get("boundary") or {})
    for name, v in fit["values"].items():
        keys = ("alpha_x", "alpha_y") if name == "alpha" else (name,)
        for k in keys:
            if k not in values:
                raise SystemExit(f"{path}: fit.values names '{name}', which is not a parameter of the material")
            values[k] = tuple(v) if isinstance(v, list) else v
    kept = (fit.get("render_check") or {}).get("kept_t")
    if kept == 1.0:
        mine, theirs = _numbers(native.Material(**values).to_dict()), _numbers(f.material.to_dict())
        worst = max(float(np.max(np.abs(mine[k] - v) / np.maximum(1.0, np.abs(v)))) for k, v in theirs.items())
        if worst > 1e-9:
            raise SystemExit(f"{path}: the fit's values rebuilt differ from the file's by {worst:.3g} (relative)")
    return f.base_preset, values, kept, list(fit.get("train_frames") or [])


def _numbers(values):
    return {k: np.atleast_1d(np.asarray(v, dtype=float)) for k, v in values.items() if not isinstance(v, (bool, str))}


def pick_step(errors, train):
    """The kept step of three.js's check: errors {t: {frame: display RMSE}}
    with t = 0 the preset; the first t of STEPS no worse than t = 0 on every
    training frame, else 0."""
    for t in STEPS:
        if t in errors and all(errors[t][f] <= errors[0.0][f] for f in train):
            return t
    return 0.0
