"""The Cycles reference of a scene's frame against Mitsuba 3 (volpathmis),
the independent renderer (oss_compare.crosscheck, the report's cross-check,
at a bench's sizes): region means over the object (the reference's alpha 1)
and its two halves, each over independent seeds (mean +- the error of the
mean), their ratio, and the difference image.

  .venv/bin/python bench/mitsuba_crosscheck.py --scene bunny --frame 41 \\
      [--resolution 96x54] [--samples 64] [--mitsuba-samples 256] [--seeds 8] \\
      [--light-radius 0] [--plain-samples 0] [--reference shadow-rays] [--out out/mitsuba-bunny]

--light-radius R gives every point light the radius R in both renderers
(0: a tenth of its distance to the meshes' centre, oss_compare.crosscheck;
negative: the scene's own radii, 2% of the key's distance).
--plain-samples N also renders Cycles' plain path tracing of the medium
(the light found only by paths that leave it, as Mitsuba does): the ratio
plain / reference measures the reference's bending bias on the scene, and
Mitsuba / plain sets two plain path tracers of the same physics side by side.

Writes OUT/crosscheck.json and OUT/difference.png (0.5 grey = no
difference). The comparison's figures are in docs/reference.md."""

import argparse
import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path[:0] = [os.path.join(ROOT, d) for d in ("compare", "python-addon", os.path.join("build", "plugin"))]

from oss_compare import cli, crosscheck  # noqa: E402
from oss_compare import job as jobs  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scene", default="bunny")
    ap.add_argument("--frame", type=int, default=41)
    ap.add_argument("--resolution", default="96x54")
    ap.add_argument("--samples", type=int, default=64, help="Cycles reference samples per seed")
    ap.add_argument("--mitsuba-samples", type=int, default=256, help="Mitsuba samples per seed")
    ap.add_argument("--seeds", type=int, default=8)
    ap.add_argument("--light-radius", type=float, default=0.0,
                    help="every point light's radius (0: a tenth of its distance to the meshes' centre; "
                         "negative: the scene's own)")
    ap.add_argument("--plain-samples", type=int, default=0,
                    help="also Cycles' plain path tracing of the medium, these samples per seed (0: none)")
    ap.add_argument("--reference", choices=("plain", "shadow-rays"),
                    help="the Cycles reference's method (default shadow-rays, oss_compare.job.REFERENCES)")
    ap.add_argument("--blender", default="blender")
    ap.add_argument("--out")
    args = ap.parse_args()
    out = os.path.abspath(args.out or os.path.join("out", f"mitsuba-{args.scene}"))
    job = jobs.from_values({"scene": args.scene, "frames": [args.frame]}
                           | ({"reference": args.reference} if args.reference else {}))
    plan = job.to_dict() | {"addon_dir": cli.ADDON_DIR, "scenes_dir": cli.SCENES_DIR}
    t0 = time.perf_counter()
    result = crosscheck.run(plan, args.blender, args.frame, out, args.mitsuba_samples, seeds=args.seeds,
                            cycles_samples=args.samples, plain_samples=args.plain_samples,
                            light_radius=args.light_radius or None,
                            resolution=jobs.parse_resolution(args.resolution), python=sys.executable)
    for line in crosscheck.lines(result):
        print(line)
    print(f"{args.scene} frame {args.frame}: Mitsuba {result['mitsuba']['version']} "
          f"({result['mitsuba']['variant']}, {result['mitsuba']['integrator']}); lights "
          + ", ".join(f"{x['name']} {x['radius']:.4f}" for x in result["lights"])
          + f"; {'agrees' if result['agrees'] else 'DOES NOT agree'} within {crosscheck.TOLERANCE:.0%} + 3 sigma; "
          f"{time.perf_counter() - t0:.0f} s")


if __name__ == "__main__":
    main()
