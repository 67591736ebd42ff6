"""Prints the three models side by side for one preset: the per-material
constants and the outgoing radiance at a few light angles.

    PYTHONPATH=build/plugin /usr/bin/python3 plugin/oss_table.py [--preset NAME] [--distance D]
"""

import argparse
import math
import sys

try:
    import oss
except ImportError as exc:  # the module is built by `make`
    sys.exit(f"oss_table: cannot import the 'oss' module ({exc}); run 'make' and set PYTHONPATH=build/plugin")

ANGLES = (0, 30, 60, 85, 120, 180)  # light angle from the normal, degrees


def main(argv=None):
    presets = [p["name"] for p in oss.presets()]
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--preset", default="paper_skin-paper", choices=presets, metavar="NAME",
                    help="material preset (default paper_skin-paper, the paper's): " + ", ".join(presets))
    ap.add_argument("--distance", type=float, default=1.0, help="light distance, scene units (default 1)")
    args = ap.parse_args(argv)
    if not args.distance > 0:
        ap.error("--distance must be > 0")

    material = oss.Material(args.preset)
    models = {name: oss.make_model(name, material) for name in oss.MODELS}
    desc = next(p["description"] for p in oss.presets() if p["name"] == args.preset)
    print(f"preset {args.preset}: {desc}")
    print(f"  sigma_a = {material.sigma_a} mm^-1, sigma_s' = {material.sigma_s} mm^-1, eta = {material.eta}")
    print(f"  OSS f_d (eq. 5, d = {material.d} mm) = ({', '.join(f'{v:.4f}' for v in models['oss'].f_d)})")
    print(f"  BRDF albedo R_d(alpha') = ({', '.join(f'{v:.4f}' for v in models['brdf'].albedo)})")
    print(f"light at distance {args.distance}, viewer on the normal, light intensity L = 1; radiance R, G, B:")
    print(f"{'angle':>6s}  " + "  ".join(f"{name:^26s}" for name in oss.MODELS))
    for deg in ANGLES:
        a = math.radians(deg)
        light = (args.distance * math.sin(a), 0.0, args.distance * math.cos(a))
        cells = []
        for name in oss.MODELS:
            r = models[name].radiance(P=(0, 0, 0), N=(0, 0, 1), T=(1, 0, 0), V=(0, 0, 1), light_position=light)
            cells.append(" ".join(f"{v:8.5f}" for v in r))
        print(f"{deg:5d}\u00b0  " + "  ".join(cells))
    return 0


if __name__ == "__main__":
    sys.exit(main())
