"""The README's picture (`make docs-images`): oss-compare renders the character
close up with the scene-lit OSS, the paper's OSS (oss-exact), Principled with
subsurface and the path-traced ground truth, and this writes the labelled
side-by-side sheet of one frame, docs/scene_lit_character.png, from the
report's display PNGs (each tile at its rendered size, no resampling).

    PYTHONPATH=python-addon /usr/bin/python3 -m oss_compare.docs \\
        [--oss-compare build/bin/oss-compare] [--out out/docs] [--png docs/scene_lit_character.png]
"""

import argparse
import os
import subprocess
import sys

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
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    images = [(label, plt.imread(p)) for label, p in tiles]
    h, w = images[0][1].shape[:2]
    dpi, title_px, caption_px, gap = 100, 22, 20, 4
    width, height = len(images) * w + (len(images) - 1) * gap, h + title_px + caption_px
    fig = plt.figure(figsize=(width / dpi, height / dpi), dpi=dpi, facecolor="white")
    for i, (label, img) in enumerate(images):
        ax = fig.add_axes([i * (w + gap) / width, caption_px / height, w / width, h / height])
        ax.imshow(img, interpolation="none")
        ax.set_axis_off()
        fig.text((i * (w + gap) + w / 2) / width, (caption_px + h + 5) / height, label, ha="center",
                 va="bottom", fontsize=9)
    fig.text(0.5, 4 / height, caption, ha="center", va="bottom", fontsize=8, color="#333333")
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    tmp = f"{path}.tmp{os.getpid()}.png"
    fig.savefig(tmp, dpi=dpi, facecolor="white")
    plt.close(fig)
    os.replace(tmp, path)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--oss-compare", default=os.path.join("build", "bin", "oss-compare"))
    ap.add_argument("--out", default=os.path.join("out", "docs"), help="oss-compare's output folder")
    ap.add_argument("--png", default=os.path.join("docs", "scene_lit_character.png"))
    ap.add_argument("--engine", default="eevee", choices=sorted(ENGINE_NAMES), help="the engine of the models")
    ap.add_argument("--frame", type=int, default=61, help="the frame (61: the key light at the character's side)")
    ap.add_argument("--resolution", default="480x270", help="of each tile")
    ap.add_argument("--samples", default="16")
    ap.add_argument("--groundtruth-samples", default="256")
    args = ap.parse_args(argv)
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
