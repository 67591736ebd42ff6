"""Timing targets of the batch comparison, as ratios measured in one run: the
character close up (head and shoulders fill the 960x540 frame, so shading
dominates), EEVEE at 16 samples, frames 1-120 every 10, every model
interleaved frame by frame in oss-compare's single EEVEE Blender process (one
process, so every ratio comes from the same session; the thickness bake runs
once, before the first image, and is reported apart). Models: the scene-lit
brdf, bssrdf and oss (Blender's light loop, the thickness bake; in EEVEE the
far-side closures and shadow mode the baked character needs, which the
add-on picks before the material's first render: material.eevee_graph,
follow_before_render), oss-exact (the paper's equations, one key light, emitted), and
Principled without and with subsurface (EEVEE's screen-space SSS). Targets:
the scene-lit OSS at most 1.00x Principled without subsurface (and so below
Principled with it), and no slower than the scene-lit BSSRDF or BRDF. With
--preset-file (a scene-lit OSS preset file, such as make demo's fit,
out/demo-closeup/fit/oss-fitted.json) the oss row renders its values, and the
fit's target applies: the fitted OSS at most 0.70x Principled with
subsurface; with an exact-mode OSS preset file (oss-exact-fitted.json) the
oss-exact row renders it and the target applies to that row.

    /usr/bin/python3 bench/compare_timing.py [--oss-compare build/bin/oss-compare] [--out out/timing]
        [--scene head] [--preset-file FILE]

--steady renders every image twice and times the second (oss-compare's
worker, OSS_COMPARE_STEADY=1): in one process that switches materials
between images, EEVEE Next (Blender 4.2 and later) rebuilds its shadow maps
and caches after each switch, which measured up to 4x a frame's shading
cost on 5.2 (the first model after each frame change and the Principled
rows took 16 to 21 s, the others 4 s); the second render is the steady
frame that a game or an animation renders.

--scene picks another of oss-compare's scenes (head, bunny, dragon: the
classic scenes, each with its own camera and lights; the default, character,
renders its close-up), with the same models, frames and targets.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys

MODELS = ["brdf", "bssrdf", "oss", "oss-exact", "principled", "principled-sss"]
# (numerator, denominator, target: at most this ratio, or None: reported only)
RATIOS = [("oss", "principled", 1.00), ("oss", "principled-sss", 1.00), ("oss", "bssrdf", 1.00),
          ("oss", "brdf", 1.00), ("oss", "oss-exact", None), ("principled-sss", "principled", None)]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--oss-compare", default=os.path.join("build", "bin", "oss-compare"))
    ap.add_argument("--out", default=os.path.join("out", "timing"))
    ap.add_argument("--scene", default="character",
                    help="oss-compare's --scene (default character, its close-up camera)")
    ap.add_argument("--steady", action="store_true",
                    help="time the second of two renders of each image (EEVEE Next: see above)")
    ap.add_argument("--frames", default="1-120:10")
    ap.add_argument("--resolution", default="960x540")
    ap.add_argument("--preset-file", dest="preset_file",
                    help="an OSS preset file: scene-lit for the oss row, exact for the oss-exact row")
    args = ap.parse_args(argv)
    ratios, fitted_row = RATIOS, None
    if args.preset_file:
        with open(args.preset_file) as f:
            preset = json.load(f)  # oss-compare checks it (the core's reader); the mode picks the row
        fitted_row = "oss-exact" if preset.get("mode") == "exact" else "oss"
        ratios = [(n, d, t) for n, d, t in RATIOS if (n, d) != (fitted_row, "principled-sss")] + \
            [(fitted_row, "principled-sss", 0.70)]
    log = os.path.join(args.out, "timings.jsonl")
    if os.path.exists(log):
        os.remove(log)  # one run: every ratio from the same session
    for f in os.listdir(os.path.join(args.out, "exr")) if os.path.isdir(os.path.join(args.out, "exr")) else []:
        os.remove(os.path.join(args.out, "exr", f))
    # One engine and --jobs 1 (the default): oss-compare renders every image
    # in one Blender process.
    camera = ["--camera", "closeup"] if args.scene == "character" else []
    subprocess.run([args.oss_compare, "--scene", args.scene] + camera +
                   ["--engines", "eevee", "--models", ",".join(MODELS), "--frames", args.frames,
                    "--resolution", args.resolution, "--samples", "16", "--out", args.out,
                    "--jobs", "1", "--no-report"] + (["--preset-file", args.preset_file] if args.preset_file else []),
                   check=True, env=dict(os.environ, OSS_COMPARE_STEADY="1" if args.steady else "0"))
    times, compile_s, bakes, blender = {}, {}, [], "Blender (unknown)"
    for line in open(log):
        rec = json.loads(line)
        if rec.get("kind") == "thickness_bake":
            bakes.append(rec)
            continue
        if rec.get("kind") == "setup":  # which Blender rendered (oss-compare's worker)
            blender = rec.get("blender", blender)
            continue
        times.setdefault(rec["model"], []).append(rec["seconds"])
        if rec.get("compile_seconds") is not None:
            compile_s[rec["model"]] = rec["compile_seconds"]
    med = {m: statistics.median(t) for m, t in times.items()}
    view = "close-up" if args.scene == "character" else args.scene
    print(f"{blender}, EEVEE, {view} {args.resolution}, 16 samples, frames {args.frames}, one Blender process: "
          f"median seconds per frame{' (the second of two renders: --steady)' if args.steady else ''}")
    for m in MODELS:
        print(f"  {m:15s} {med[m]:.3f} s  ({len(times[m])} frames; mean {statistics.mean(times[m]):.3f}, "
              f"min {min(times[m]):.3f}, max {max(times[m]):.3f}; first-render compile {compile_s.get(m, 0):.2f} s)")
    for b in bakes:
        print(f"  thickness bake  {b['seconds']:.3f} s once ('{b['object']}', {b['vertices']} vertices x "
              f"{b['rays']} rays, {b['triangles']} triangles)" if b["status"] == "baked"
              else f"  thickness bake  {b['status']} ('{b['object']}')")
    if args.preset_file:
        print(f"  {fitted_row}: the values of {args.preset_file}")
    for num, den, target in ratios:
        ratio = med[num] / med[den]
        verdict = "" if target is None else \
            f" (target <= {target:.2f}x: {'met' if ratio <= target else 'NOT met'})"
        print(f"  {num + ' / ' + den:28s} {ratio:.2f}x{verdict}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
