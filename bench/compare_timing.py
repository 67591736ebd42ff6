"""Timing targets of the batch comparison, as ratios measured in one run: the
character close up (head and shoulders fill the 960x540 frame, so shading
dominates), EEVEE at 16 samples, frames 1-120 every 10, interleaved by
oss-compare's single Blender process. Targets: OSS at most 1.00x Principled
without subsurface (and so below Principled with EEVEE's subsurface), and no
slower than the scaled BSSRDF or the BRDF model.

    /usr/bin/python3 bench/compare_timing.py [--oss-compare build/bin/oss-compare] [--out out/timing]
"""

import argparse
import json
import os
import statistics
import subprocess
import sys

MODELS = ["brdf", "bssrdf", "oss", "principled", "principled-sss"]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--oss-compare", default=os.path.join("build", "bin", "oss-compare"))
    ap.add_argument("--out", default=os.path.join("out", "timing"))
    ap.add_argument("--frames", default="1-120:10")
    ap.add_argument("--resolution", default="960x540")
    args = ap.parse_args(argv)
    log = os.path.join(args.out, "timings.jsonl")
    if os.path.exists(log):
        os.remove(log)  # one run: every ratio from the same session
    for f in os.listdir(os.path.join(args.out, "exr")) if os.path.isdir(os.path.join(args.out, "exr")) else []:
        os.remove(os.path.join(args.out, "exr", f))
    subprocess.run([args.oss_compare, "--camera", "closeup", "--engines", "eevee", "--models", ",".join(MODELS),
                    "--frames", args.frames, "--resolution", args.resolution, "--samples", "16", "--out", args.out,
                    "--no-report"], check=True)
    times = {}
    for line in open(log):
        rec = json.loads(line)
        times.setdefault(rec["model"], []).append(rec["seconds"])
    med = {m: statistics.median(t) for m, t in times.items()}
    print(f"EEVEE, close-up {args.resolution}, 16 samples, frames {args.frames}: median seconds per frame")
    for m in MODELS:
        print(f"  {m:15s} {med[m]:.3f} s  ({len(times[m])} frames)")
    checks = [("oss / principled", med["oss"] / med["principled"], 1.00),
              ("oss / principled-sss", med["oss"] / med["principled-sss"], 1.00),
              ("oss / bssrdf", med["oss"] / med["bssrdf"], 1.00),
              ("oss / brdf", med["oss"] / med["brdf"], 1.00),
              ("principled-sss / principled", med["principled-sss"] / med["principled"], None)]
    for name, ratio, target in checks:
        verdict = "" if target is None else (" (target <= 1.00x: met)" if ratio <= target else " (target <= 1.00x: NOT met)")
        print(f"  {name:28s} {ratio:.2f}x{verdict}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
