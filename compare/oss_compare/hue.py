"""The hue of a material over the lit part of an object, against the
path-traced ground truth of the same frame: the question "does the dropped
preset look like the medium?" (issue 22: Skin1 within 10 degrees of the
reference's hue over the lit skin).

The lit pixels are the truth's fully covered object pixels (metrics.object_mask)
whose linear luminance (Rec. 709 weights, Blender's linear space) is at least
LIT_FRACTION of the object's 99th percentile: the shadowed side, whose colour
is mostly the world's, stays out. Over them each image's display-referred
colour (images.to_display, the report's view) is averaged, and the hue is
that mean colour's HSV hue in degrees (Smith 1978, "Color gamut transform
pairs", SIGGRAPH; Python's colorsys). The difference is circular, in
(-180, 180]: positive where the model's hue is further along red -> yellow
-> green than the truth's.

  python -m oss_compare.hue OUT [--models oss,brdf] [--frames 21,61]

reads OUT/exr (an oss-compare run with groundtruth) and prints a line per
model and frame, and each model's mean absolute difference. bpy-free."""

import argparse
import colorsys
import json
import os
import re
import sys

import numpy as np

LIT_FRACTION = 0.25
LUMINANCE = np.array([0.2126, 0.7152, 0.0722])  # Rec. 709 / sRGB primaries (Blender's linear)


def lit_mask(truth):
    """(h, w) bool: the truth's lit object pixels (the module's rule)."""
    from .metrics import object_mask
    obj = object_mask(truth)
    if not obj.any():
        return obj
    lum = truth[:, :, :3] @ LUMINANCE
    return obj & (lum >= LIT_FRACTION * np.percentile(lum[obj], 99.0))


def hue_degrees(rgb):
    """The HSV hue of one RGB colour in [0, 360); None for a grey (no hue)."""
    r, g, b = (float(c) for c in rgb)
    h, s, _ = colorsys.rgb_to_hsv(r, g, b)
    return None if s <= 1e-6 else 360.0 * h


def hue_difference(model, truth):
    """model - truth in degrees, wrapped into (-180, 180]."""
    d = (model - truth) % 360.0
    return d - 360.0 if d > 180.0 else d


def mean_colour(display, mask):
    """The mean display-referred RGB over the mask."""
    return display[mask].mean(axis=0)


def frame_hues(image, truth, view="Standard"):
    """{'truth', 'model': hue or None, 'difference': degrees or None,
    'pixels': count, 'truth_rgb', 'model_rgb'} of one model image against its truth
    (linear RGBA arrays of the same size) over the truth's lit pixels."""
    from .images import to_display
    if image.shape[:2] != truth.shape[:2]:
        raise ValueError(f"image {image.shape[1]}x{image.shape[0]} and truth {truth.shape[1]}x{truth.shape[0]} "
                         f"differ in size")
    mask = lit_mask(truth)
    out = {"pixels": int(mask.sum()), "truth": None, "model": None, "difference": None}
    if not mask.any():
        return out
    t_rgb, m_rgb = mean_colour(to_display(truth, view), mask), mean_colour(to_display(image, view), mask)
    out.update(truth_rgb=[round(float(c), 4) for c in t_rgb], model_rgb=[round(float(c), 4) for c in m_rgb],
               truth=hue_degrees(t_rgb), model=hue_degrees(m_rgb))
    if out["truth"] is not None and out["model"] is not None:
        out["difference"] = hue_difference(out["model"], out["truth"])
    return out


_IMAGE = re.compile(r"^(?P<model>.+)_(?P<engine>eevee|cycles)_(?P<frame>\d{4})\.exr$")


def run_images(out):
    """{(model, engine, frame): path} of OUT/exr's model images and the
    ground truth's {frame: path}."""
    folder = os.path.join(out, "exr")
    try:
        names = sorted(os.listdir(folder))
    except OSError as exc:
        raise SystemExit(f"oss_compare.hue: cannot read {folder}: {exc.strerror} (expected an oss-compare --out "
                         f"folder)") from None
    images, truths = {}, {}
    for name in names:
        m = _IMAGE.match(name)
        if not m:
            continue
        key = (m["model"], m["engine"], int(m["frame"]))
        (truths.__setitem__(key[2], os.path.join(folder, name)) if m["model"] == "groundtruth"
         else images.__setitem__(key, os.path.join(folder, name)))
    if not truths:
        raise SystemExit(f"oss_compare.hue: {folder} holds no groundtruth image (run oss-compare with groundtruth)")
    return images, truths


def _int_list(text, option):
    try:
        return [int(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise SystemExit(f"oss_compare.hue: {option} '{text}': expected frame numbers separated by commas") from None


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m oss_compare.hue", description=__doc__.splitlines()[0])
    ap.add_argument("out", help="an oss-compare --out folder with groundtruth")
    ap.add_argument("--models", help="models to read, comma-separated (default: every model image in OUT/exr)")
    ap.add_argument("--frames", help="frames, comma-separated (default: every frame with a ground truth)")
    ap.add_argument("--json", help="also write the lines as JSON to this file")
    args = ap.parse_args(argv)
    from .images import load
    images, truths = run_images(args.out)
    frames = _int_list(args.frames, "--frames") if args.frames else sorted(truths)
    missing = [f for f in frames if f not in truths]
    if missing:
        raise SystemExit(f"oss_compare.hue: --frames: no ground truth of frame(s) {missing} in {args.out}")
    models = [m for m in args.models.split(",") if m] if args.models else sorted({k[0] for k in images})
    rows = []
    for model in models:
        keys = sorted(k for k in images if k[0] == model and k[2] in frames)
        if not keys:
            raise SystemExit(f"oss_compare.hue: --models: no image of '{model}' on frames {frames} in {args.out}")
        diffs = []
        for key in keys:
            h = frame_hues(load(images[key]), load(truths[key[2]]))
            rows.append({"model": model, "engine": key[1], "frame": key[2], **h})
            d = h["difference"]
            diffs.append(abs(d) if d is not None else None)
            print(f"{model} {key[1]} frame {key[2]}: hue {_deg(h['model'])} against the truth's {_deg(h['truth'])} "
                  f"({'no hue' if d is None else f'{d:+.1f} deg'}) over {h['pixels']} lit pixels")
        known = [d for d in diffs if d is not None]
        if known:
            print(f"{model}: mean |hue difference| {np.mean(known):.1f} deg over {len(known)} frame(s)")
    if args.json:
        from .files import write
        write(args.json, json.dumps(rows, indent=1) + "\n")
    return 0


def _deg(h):
    return "none" if h is None else f"{h:.1f}"


if __name__ == "__main__":
    sys.exit(main())
