"""Frame time of each model in three.js against three.js's own materials, in
Debian's Chromium headless (WebGL 2 on ANGLE over SwiftShader, the CPU), at
1280x720 with a 102,400-triangle sphere covering two thirds of the frame:
each model's `oss-glsl --target threejs` material scene-lit (exported with
`--lights 8`, as the README suggests) with 1, 2, 4 and 8 PointLights, and in
the exact mode (one PointLight, the key light), beside MeshStandardMaterial
and MeshLambertMaterial with the same lights; all cases in one page run,
frames interleaved between the cases; a 1-pixel readPixels ends each frame so
the GPU's (SwiftShader's) work is inside it. Prints the median and the
fastest frame per case, each scene-lit model's ratio to MeshStandardMaterial
at every light count, and the cost of each extra light (the least-squares
slope of the median over the light counts, and the Theil-Sen slope: the
median of the six pairwise slopes, which one slow case does not move; seen:
Standard's 2-light median at 108 ms between 66 and 120, which halved its
least-squares slope against OSS's).

    /usr/bin/python3 bench/threejs_frame_time.py [--oss-glsl build/glsl/oss-glsl] [--frames 30]
"""

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
MODELS = ["brdf", "bssrdf", "oss"]
BUILTINS = ["standard", "lambert"]
COUNTS = [1, 2, 4, 8]
# The sphere (radius 1) is at (0, 0, -2.086); the lights around it, two of them behind it
# (the far side's translucency), in three.js's units (candela).
POINTS = [((1.5, 1.5, 0.5), (1.0, 0.95, 0.9), 4.0), ((-1.0, 0.5, -4.5), (0.4, 0.6, 1.0), 2.0),
          ((-1.8, -0.6, 0.2), (1.0, 0.8, 0.7), 3.0), ((0.3, -1.8, -0.5), (0.8, 0.9, 1.0), 2.0),
          ((0.0, 2.5, -1.5), (1.0, 1.0, 0.9), 3.0), ((2.2, -0.3, -3.0), (0.9, 0.7, 0.6), 2.0),
          ((-2.0, 1.5, -2.5), (0.7, 0.8, 1.0), 2.0), ((0.5, 0.4, 1.0), (1.0, 1.0, 1.0), 1.5)]
LIGHTS = {f"n{n}": [{"type": "point", "color": list(c), "intensity": i, "position": list(p)} for p, c, i in POINTS[:n]]
          for n in COUNTS}


def slope(xs, ys):
    """The least-squares slope of ys over xs: the cost of one more light."""
    mx, my = statistics.mean(xs), statistics.mean(ys)
    return sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sum((x - mx) ** 2 for x in xs)


def theil_sen(xs, ys):
    """The median of the slopes between every pair of points (Theil 1950, Sen 1968)."""
    return statistics.median((ys[j] - ys[i]) / (xs[j] - xs[i]) for i in range(len(xs)) for j in range(i + 1, len(xs)))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--oss-glsl", default=os.path.join(ROOT, "build", "glsl", "oss-glsl"))
    ap.add_argument("--frames", type=int, default=30)
    ap.add_argument("--width", type=int, default=1280)
    ap.add_argument("--height", type=int, default=720)
    ap.add_argument("--models", default=",".join(MODELS), help="comma-separated models (default: all three)")
    ap.add_argument("--chromium", default="/usr/bin/chromium")
    ap.add_argument("--json", help="also write the medians to this file")
    args = ap.parse_args()
    models = [m for m in args.models.split(",") if m]
    web = os.path.join(ROOT, "web")
    load = os.getloadavg()[0]
    missing = [p for p in ("three", "puppeteer-core") if not os.path.isdir(os.path.join(web, "node_modules", p))]
    if not os.path.exists(args.chromium) or missing or not shutil.which("node"):
        print(f"threejs_frame_time: skipped: needs {args.chromium}, node and web/node_modules ({', '.join(missing)}"
              " missing; make deps)")
        return 0
    with tempfile.TemporaryDirectory() as work:
        os.makedirs(os.path.join(work, "modules"))
        cases = []
        for model in models:
            for mode, opts in (("exact", []), ("scene", ["--lights", "8"])):
                cid = f"{model}_{mode}"
                subprocess.run([args.oss_glsl, "--target", "threejs", "--model", model, "--preset", "skin1", *opts,
                                "-o", os.path.join(work, "modules", f"{cid}.js")], check=True)
                for n in ([1] if mode == "exact" else COUNTS):
                    cases.append({"id": f"{cid}_{n}", "module": f"/work/modules/{cid}.js", "mode": f"n{n}",
                                  "kind": model, "lighting": mode, "lights": n})
        # three.js's own MeshStandardMaterial (GGX) and MeshLambertMaterial, for comparison.
        for builtin in BUILTINS:
            for n in COUNTS:
                cases.append({"id": f"{builtin}_{n}", "builtin": builtin, "mode": f"n{n}", "kind": builtin,
                              "lighting": "scene", "lights": n})
        # Vertical field of view 45 degrees; a unit sphere 2.086 away, cut by the frame's top and
        # bottom, covers 66% of a 16:9 frame (the page counts it).
        config = {"cases": cases, "meshes": [], "lights": LIGHTS,
                  "bench": {"width": args.width, "height": args.height, "fov": 45, "distance": 2.086,
                            "segments": [320, 161], "frames": args.frames, "warmup": 2}}
        with open(os.path.join(work, "config.json"), "w") as f:
            json.dump(config, f)
        r = subprocess.run(["node", os.path.join(web, "run_page.mjs"), "--work", work, "--chromium", args.chromium,
                            "--width", str(args.width), "--height", str(args.height), "--timeout", "900"])
        if r.returncode == 77:
            print("threejs_frame_time: skipped: Chromium could not start (reason above)")
            return 0
        if r.returncode != 0:
            print(f"threejs_frame_time: web/run_page.mjs exited with {r.returncode}")
            return 1
        with open(os.path.join(work, "out", "report.json")) as f:
            report = json.load(f)
    b = report["bench"]
    print(f"three.js r{report['three']} in {report['browser']}, {report['unmasked_renderer']}")
    print(f"load average before the run {load:.1f}; {b['width']}x{b['height']}, sphere of {b['triangles']:.0f} "
          f"triangles covering {100 * b['coverage']:.0f}% of the frame, {args.frames} frames per case interleaved")
    med = {c["id"]: statistics.median(b["frames"][c["id"]]) for c in cases}
    fast = {c["id"]: min(b["frames"][c["id"]]) for c in cases}
    for c in cases:
        if c["lighting"] == "exact":
            print(f"{c['kind']:8s} exact mode, 1 PointLight: median {med[c['id']]:.1f} ms, "
                  f"fastest {fast[c['id']]:.1f} ms")
    head = "".join(f" {n} light{'s' if n > 1 else ' '}".rjust(18) for n in COUNTS)
    print(f"\nscene-lit, median ms (ratio to MeshStandardMaterial){'':4s}")
    print(f"{'material':10s}{head} {'per extra light: least squares; Theil-Sen':>44s}")
    rows = [*(m for m in models), *BUILTINS]
    ids_of = {kind: [f"{kind}_scene_{n}" if kind in MODELS else f"{kind}_{n}" for n in COUNTS] for kind in rows}
    per = {kind: slope(COUNTS, [med[i] for i in ids_of[kind]]) for kind in rows}
    robust = {kind: theil_sen(COUNTS, [med[i] for i in ids_of[kind]]) for kind in rows}
    for kind in rows:
        ids = ids_of[kind]
        cells = ""
        for n, i in zip(COUNTS, ids):
            ratio = med[i] / med[f"standard_{n}"]
            cells += f"{med[i]:9.1f} ({ratio:4.2f}x)".rjust(18)
        print(f"{kind:10s}{cells} {per[kind]:9.1f} ms" +
              (f" ({per[kind] / per['standard']:.2f}x)" if kind != "standard" else " ".rjust(8))
              + f"; {robust[kind]:.1f} ms"
              + (f" ({robust[kind] / robust['standard']:.2f}x)" if kind != "standard" else ""))
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"median_ms": med, "fastest_ms": fast, "per_extra_light_ms": per,
                       "per_extra_light_theil_sen_ms": robust, "load": load,
                       "width": b["width"], "height": b["height"], "coverage": b["coverage"],
                       "browser": report["browser"], "three": report["three"]}, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
