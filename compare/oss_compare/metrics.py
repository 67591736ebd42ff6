"""The report's image metrics against the path-traced ground truth: RMSE
(linear and display-referred), PSNR and SSIM (Wang, Bovik, Sheikh and
Simoncelli 2004, "Image quality assessment: from error visibility to
structural similarity", IEEE TIP 13(4), by scikit-image), over two sets of
pixels of the truth's alpha (film_transparent: the alpha is the object's
coverage of each pixel):

- full frame (the keys rmse, rmse_exposure, exposure_scale, psnr, ssim, as
  they always were): the pixels the truth covers more than half (alpha >
  COVERAGE_ALPHA), edge pixels included; SSIM's 7x7 windows centred on them
  reach over the object's outline into the background, whose match sways it;
- object (the key 'object'): the pixels the truth covers fully (alpha >=
  OBJECT_ALPHA); its SSIM averages the map only where the whole window lies
  on such pixels, so no background pixel enters it.

And their means over frames, the fit's regions (face, hands) and the ground
truth's residual noise. bpy-free."""

import os
import statistics

import numpy as np

from .images import to_display

# Full frame: a pixel the truth covers more than half is the object's.
COVERAGE_ALPHA = 0.5
# Object: full coverage. Alpha is the share of a pixel's (filter-weighted)
# samples that hit the object; a fully covered pixel's is 1 up to the float32
# rounding of that weighted sum (a few 1e-7), so "1" needs a tolerance. At
# 0.999 or more at most 0.1% of the pixel's linear colour comes from the
# background, against up to half for the full frame's edge pixels (at 1024
# samples, one background sample of a pixel still counts as covered).
OBJECT_ALPHA = 0.999
# SSIM's window: scikit-image's default, a 7x7 uniform window (Wang et al.
# use an 11x11 Gaussian; scikit-image's default keeps the full-frame figures
# of earlier reports).
SSIM_WINDOW = 7

METRIC_KEYS = ("rmse", "rmse_exposure", "exposure_scale", "psnr", "ssim")
OBJECT_KEYS = ("ssim", "rmse_display")


def coverage_mask(truth):
    """(h, w) bool: the truth's pixels of the full-frame figures (alpha > COVERAGE_ALPHA)."""
    return truth[:, :, 3] > COVERAGE_ALPHA


def object_mask(truth):
    """(h, w) bool: the truth's fully covered pixels (alpha >= OBJECT_ALPHA)."""
    return truth[:, :, 3] >= OBJECT_ALPHA


def window_inside(mask, size=SSIM_WINDOW):
    """(h, w) bool: the pixels whose whole size x size window lies in `mask`
    (the mask eroded by the window's half width). Outside the image the
    window reads the mask mirrored at its edge (scipy's mode 'reflect'), as
    scikit-image's SSIM filters read the image, so a window cut by the
    frame's edge counts as inside when the pixels it mirrors are."""
    from scipy.ndimage import minimum_filter
    return minimum_filter(mask.astype(np.uint8), size=size, mode="reflect").astype(bool)


def ssim_map(a, b):
    """The SSIM map (Wang et al. 2004) of two display-referred RGB images in
    [0, 1]: scikit-image's structural_similarity, SSIM_WINDOW x SSIM_WINDOW
    uniform windows, data range 1, per channel; (h, w, 3)."""
    from skimage.metrics import structural_similarity
    _, full = structural_similarity(a, b, win_size=SSIM_WINDOW, data_range=1.0, channel_axis=2, full=True)
    return full


def _masked_mean(values, mask):
    """The mean of values over the mask's pixels (and channels), None without any."""
    return float(np.mean(values[mask])) if mask.any() else None


def object_metrics(display, truth_display, obj, within=None, ssim=None):
    """Display-referred metrics over the object's pixels `obj` (object_mask of
    the truth), or those of them in `within` (a region):
    - rmse_display: RMSE of the display-referred RGB (in [0, 1]) over them;
    - ssim: the SSIM map (ssim_map, or `ssim` if given) of the whole image,
      averaged over the channels and those of the pixels whose whole window
      lies in `obj` (window_inside): no background pixel enters a window;
    - pixels, ssim_pixels: how many pixels each of the two averages.
    A figure without pixels is None."""
    pixels = obj if within is None else obj & within
    inner = pixels & window_inside(obj)
    rmse = float(np.sqrt(np.mean((display[pixels] - truth_display[pixels]) ** 2))) if pixels.any() else None
    if ssim is None and inner.any():
        ssim = ssim_map(display, truth_display)
    return {"ssim": _masked_mean(ssim, inner), "rmse_display": rmse,
            "pixels": int(pixels.sum()), "ssim_pixels": int(inner.sum())}


def metrics(image, truth, truth_display, mask=None, obj=None):
    """An image (linear RGBA) against the truth (linear RGBA; `truth_display`
    its display-referred RGB, to_display). Full frame, over `mask` (default
    coverage_mask of the truth: the pixels it covers more than half):
    - rmse: linear RGB;
    - rmse_exposure, exposure_scale: linear RGB after the single scale
      factor s that fits the image best to the truth (least squares, s =
      <image, truth> / <image, image>): the error of shape apart from that
      of brightness;
    - psnr: display-referred (OCIO view Standard, peak 1), 20 log10(1 / RMSE);
    - ssim: display-referred RGB, the SSIM map (ssim_map, Wang et al. 2004)
      averaged over the mask's pixels and the channels; its windows at the
      object's outline take in background pixels.
    And 'object': object_metrics over the object's pixels `obj` (default
    object_mask of the truth: fully covered) within the mask.
    The display metrics use the view Standard whatever the PNGs' view, so that
    runs compare."""
    mask = coverage_mask(truth) if mask is None else mask
    obj = object_mask(truth) if obj is None else obj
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
    full = ssim_map(display, truth_display)
    return {"rmse": rmse, "rmse_exposure": rmse_exposure, "exposure_scale": scale, "psnr": psnr,
            "ssim": float(np.mean(full[mask])), "object": object_metrics(display, truth_display, obj, mask, full)}


def noise_rmse(a, b, mask):
    """The residual noise of the mean of two independent halves a and b
    (linear RGBA) over mask: the mean has half the variance of one half, so
    its noise is RMSE(a - b) / 2; None without pixels."""
    if not mask.any():
        return None
    return float(np.sqrt(np.mean((a[:, :, :3][mask] - b[:, :, :3][mask]) ** 2))) / 2.0


def region_masks(job, frame, shape):
    """{region: (h, w) bool} of the frame's capture (the fit's data), if any:
    the pixels whose surface lies in each region (the character's face and
    hands, oss_compare.capture)."""
    from . import capture
    path = capture.capture_path(job.out, frame)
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


def region_metrics(image, truth, truth_display, masks, obj=None):
    """metrics() over each region's pixels (also covered by the truth); the
    object figures over its pixels in `obj` (default: the truth's object)."""
    cover = coverage_mask(truth)
    return {name: metrics(image, truth, truth_display, m & cover, obj)
            for name, m in masks.items() if (m & cover).any()}


def object_mean(objects):
    """The mean of each object figure over the frames that have it (None if none)."""
    out = {}
    for k in OBJECT_KEYS:
        values = [o[k] for o in objects if o and o.get(k) is not None]
        out[k] = statistics.mean(values) if values else None
    return out


def mean_metrics(ms):
    """The mean of each metric over the per-frame metrics `ms`, with 'object'
    (object_mean); {} for none."""
    if not ms:
        return {}
    return dict({k: statistics.mean(m[k] for m in ms) for k in METRIC_KEYS},
                object=object_mean([m.get("object") for m in ms]))


def region_means(ms):
    """{region: mean metrics over the frames that have it}."""
    names = list(dict.fromkeys(name for m in ms for name in m["regions"]))
    return {name: dict(mean_metrics([m["regions"][name] for m in ms if name in m["regions"]]),
                       frames=sum(name in m["regions"] for m in ms)) for name in names}
