"""The README's picture (`make docs-images`): oss-compare renders the character
close up with the scene-lit OSS, the paper's OSS (oss-exact), Principled with
subsurface and the path-traced ground truth, and this writes the labelled
side-by-side sheet of one frame, docs/scene_lit_character.png, from the
report's display PNGs (each tile at its rendered size, no resampling).

    PYTHONPATH=python-addon:build/plugin /usr/bin/python3 -m oss_compare.docs \\
        [--oss-compare build/bin/oss-compare] [--out out/docs] [--png docs/scene_lit_character.png]
"""

import argparse
import io
import json
import os
import subprocess
import sys

from . import files

MODELS = ("oss", "oss-exact", "principled-sss", "groundtruth")
LABELS = {"oss": "OSS, scene-lit ({engine})", "oss-exact": "OSS exact, the paper's form ({engine})",
          "principled-sss": "Principled BSDF + subsurface ({engine})",
          "groundtruth": "ground truth (Cycles path tracing)"}
ENGINE_NAMES = {"eevee": "EEVEE", "cycles": "Cycles"}
MAX_BYTES = 500 * 1024


def tile_paths(out, engine, frame):
    """The report's display PNGs of the sheet's tiles, in order, with their labels."""
    tiles = []
    for model in MODELS:
        e = "cycles" if model == "groundtruth" else engine
        tiles.append((LABELS[model].format(engine=ENGINE_NAMES[engine]),
                      os.path.join(out, "png", f"{model}_{e}_{frame:04d}.png")))
    return tiles


def write_sheet(tiles, caption, path):
    """One row of labelled tiles at their pixel size, and a caption under it."""
    write_grid([tiles], caption, path)


def write_grid(rows, caption, path, min_tile=0):
    """Rows of labelled tiles (each a list of (label, PNG path)) at their
    pixel size, or at the smallest whole multiple of it at least `min_tile`
    wide, top row first, and a caption under them."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import math
    import textwrap
    grid = [[(label, plt.imread(p)) for label, p in tiles] for tiles in rows]
    h, w = grid[0][0][1].shape[:2]
    # Small renders are shown at a whole multiple of their size (each pixel a
    # block: no resampling), so that the tiles and their labels stay legible.
    scale = max(1, math.ceil(min_tile / w))
    h, w = h * scale, w * scale
    lines = max(label.count("\n") + 1 for tiles in rows for label, _ in tiles)
    cols = max(len(r) for r in grid)
    dpi, title_px, gap = 100, 6 + 14 * lines, 4
    width = cols * w + (cols - 1) * gap
    caption = "\n".join(textwrap.wrap(caption, max(40, width // 6)))
    caption_px = 8 + 12 * (caption.count("\n") + 1)
    height = len(grid) * (h + title_px) + caption_px
    fig = plt.figure(figsize=(width / dpi, height / dpi), dpi=dpi, facecolor="white")
    for r, images in enumerate(grid):
        bottom = caption_px + (len(grid) - 1 - r) * (h + title_px)
        for i, (label, img) in enumerate(images):
            ax = fig.add_axes([i * (w + gap) / width, bottom / height, w / width, h / height])
            ax.imshow(img, interpolation="none")
            ax.set_axis_off()
            fig.text((i * (w + gap) + w / 2) / width, (bottom + h + 5) / height, label, ha="center",
                     va="bottom", fontsize=9)
    fig.text(0.5, 4 / height, caption, ha="center", va="bottom", fontsize=8, color="#333333", linespacing=1.2)
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    png = io.BytesIO()
    fig.savefig(png, format="png", dpi=dpi, facecolor="white")
    plt.close(fig)
    files.write(path, png.getvalue())


FIT_LABELS = {"oss": "OSS, unfitted", "oss-fitted": "OSS, fitted", "oss-exact-fitted": "OSS exact, fitted",
              "brdf-fitted": "BRDF, fitted", "principled-sss": "Principled + subsurface",
              "groundtruth": "ground truth"}
FIT_MODELS = ("oss", "oss-fitted", "oss-exact-fitted", "brdf-fitted", "principled-sss", "groundtruth")
MIN_TILE_PX = 300  # tiles narrower than this are shown at a whole multiple of their size


def fit_sheet(out, frames, models, engine, png):
    """The fit's picture from an `oss-compare --fit` report in `out`: a row
    per frame, a column per model (its display PNGs), with each tile's
    held-out or training role in its label."""
    import json
    data = json.load(open(os.path.join(out, "metrics.json")))
    split = {(m["model"], m["frame"]): m for m in data["per_frame"] if m["engine"] == engine}
    rows = []
    for frame in frames:
        tiles = []
        for model in models:
            e = "cycles" if model == "groundtruth" else engine
            path = os.path.join(out, "png", f"{model}_{e}_{frame:04d}.png")
            if not os.path.isfile(path):
                raise FileNotFoundError(f"'{path}' is missing: expected a report of oss-compare --fit with "
                                        f"{model} at frame {frame}")
            m = split.get((model, frame))
            obj = (m or {}).get("object") or {}
            note = (f"\nSSIM {m['ssim']:.3f}" + (f", object {obj['ssim']:.3f}" if obj.get("ssim") is not None
                                                 else "")) if m else ""
            tiles.append((f"{FIT_LABELS.get(model, model)}{note}", path))
        rows.append(tiles)
    roles = {m["frame"]: m["split"] for m in data["per_frame"]}
    floor = {f["frame"]: f["ssim"] for f in data.get("noise_floor", [])}
    caption = ("Frames " + ", ".join(f"{f} ({'held out' if roles.get(f) == 'held_out' else 'training'}; "
                                     f"noise floor SSIM {floor[f]:.3f})" if f in floor else
                                     f"{f} ({'held out' if roles.get(f) == 'held_out' else 'training'})"
                                     for f in frames) +
               f"; {ENGINE_NAMES[engine]}; SSIM against the ground truth (display, scikit-image; object: the "
               f"windows inside the object). Made by make demo.")
    write_grid(rows, caption, png, MIN_TILE_PX)
    return png


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--fit-sheet", dest="fit_sheet", metavar="OUT",
                    help="only write the fit's picture (--png) from the `oss-compare --fit` report in OUT")
    ap.add_argument("--frames", default="91,120", help="with --fit-sheet: the frames, a row each")
    ap.add_argument("--oss-compare", default=os.path.join("build", "bin", "oss-compare"))
    ap.add_argument("--out", default=os.path.join("out", "docs"), help="oss-compare's output folder")
    ap.add_argument("--png", default=os.path.join("docs", "scene_lit_character.png"))
    ap.add_argument("--engine", default="eevee", choices=sorted(ENGINE_NAMES), help="the engine of the models")
    ap.add_argument("--frame", type=int, default=61, help="the frame (61: the key light at the character's side)")
    ap.add_argument("--resolution", default="480x270", help="of each tile")
    ap.add_argument("--samples", default="16")
    ap.add_argument("--groundtruth-samples", default="256")
    args = ap.parse_args(argv)
    if args.fit_sheet:
        frames = [int(f) for f in args.frames.split(",")]
        data = json.load(open(os.path.join(args.fit_sheet, "metrics.json")))
        present = {m["model"] for m in data["per_frame"]}
        fit_sheet(args.fit_sheet, frames, [m for m in FIT_MODELS if m in present or m == "groundtruth"], args.engine,
                  args.png)
        print(f"docs-images: {args.png} ({os.path.getsize(args.png) / 1024:.0f} KB)")
        return 0
    subprocess.run([args.oss_compare, "--scene", "character", "--camera", "closeup", "--models", ",".join(MODELS),
                    "--engines", args.engine, "--frames", str(args.frame), "--resolution", args.resolution,
                    "--samples", args.samples, "--groundtruth-samples", args.groundtruth_samples,
                    "--out", args.out], check=True)
    caption = (f"The character (Skin1), close-up camera, frame {args.frame}, {args.resolution}; models: "
               f"{ENGINE_NAMES[args.engine]}, {args.samples} samples; ground truth: {args.groundtruth_samples} "
               f"samples. Made by make docs-images (oss-compare, report in {args.out}).")
    write_sheet(tile_paths(args.out, args.engine, args.frame), caption, args.png)
    size = os.path.getsize(args.png)
    print(f"docs-images: {args.png} ({size / 1024:.0f} KB)")
    if size > MAX_BYTES:
        print(f"docs-images: {args.png} is over {MAX_BYTES // 1024} KB: use a smaller --resolution", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
