"""Frame time of each model in three.js, in Debian's Chromium headless (WebGL 2
on ANGLE over SwiftShader, the CPU), at 1920x1080 with a 102,400-triangle
sphere covering two thirds of the frame (as bench/gles_frame_time.cpp on EGL):
each model's `oss-glsl --target threejs` material in the exact mode (one
PointLight, the key light) and scene-lit with one PointLight and with four
lights (two PointLights, a SpotLight, a DirectionalLight), all in one run,
frames interleaved between the cases; a 1-pixel readPixels ends each frame so
the GPU's (SwiftShader's) work is inside it. Prints the median and the
fastest frame per case.

    /usr/bin/python3 bench/threejs_frame_time.py [--oss-glsl build/glsl/oss-glsl] [--frames 10]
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
KEY = {"type": "point", "color": [1.0, 0.95, 0.9], "intensity": 4.0, "position": [1.5, 1.5, 0.5]}
FOUR = [KEY,
        {"type": "point", "color": [0.4, 0.6, 1.0], "intensity": 2.0, "position": [-1.0, 0.5, -4.5]},
        {"type": "spot", "color": [1.0, 1.0, 0.9], "intensity": 6.0, "position": [0.0, 2.5, -1.0],
         "target": [0.0, 0.0, -2.2], "angle": 0.7, "penumbra": 0.4},
        {"type": "directional", "color": [0.9, 0.95, 1.0], "intensity": 0.8, "position": [0.5, 1.0, 1.0]}]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--oss-glsl", default=os.path.join(ROOT, "build", "glsl", "oss-glsl"))
    ap.add_argument("--frames", type=int, default=10)
    ap.add_argument("--chromium", default="/usr/bin/chromium")
    args = ap.parse_args()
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
        for model in MODELS:
            for mode, opts, lights in (("exact", [], "key"), ("scene", ["--lights", "1"], "key"),
                                       ("scene", ["--lights", "4"], "four")):
                cid = f"{model}_{mode}_{lights}"
                subprocess.run([args.oss_glsl, "--target", "threejs", "--model", model, "--preset", "skin1", *opts,
                                "-o", os.path.join(work, "modules", f"{cid}.js")], check=True)
                cases.append({"id": cid, "module": f"/work/modules/{cid}.js", "mode": lights})
        # three.js's own MeshStandardMaterial (GGX) and MeshLambertMaterial, for comparison.
        for builtin in ("standard", "lambert"):
            for mode, lights in (("scene", "key"), ("scene", "four")):
                cases.append({"id": f"{builtin}_{mode}_{lights}", "builtin": builtin, "mode": lights})
        # Vertical field of view 45 degrees; a unit sphere 2.086 away, cut by the frame's top and
        # bottom, covers 66% of a 16:9 frame (the page counts it).
        config = {"cases": cases, "meshes": [], "lights": {"key": [KEY], "four": FOUR},
                  "bench": {"width": 1920, "height": 1080, "fov": 45, "distance": 2.086, "segments": [320, 161],
                            "frames": args.frames, "warmup": 2}}
        with open(os.path.join(work, "config.json"), "w") as f:
            json.dump(config, f)
        r = subprocess.run(["node", os.path.join(web, "run_page.mjs"), "--work", work, "--chromium", args.chromium,
                            "--width", "1920", "--height", "1080", "--timeout", "900"])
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
    print(f"load average before the run {load:.1f}; {b['width']}x{b['height']}, sphere of {b['triangles']:.0f} triangles covering {100 * b['coverage']:.0f}% "
          f"of the frame, {args.frames} frames per case interleaved")
    base = {}
    print(f"{'model':8s} {'mode':36s} {'median ms':>10s} {'fastest ms':>10s} {'/ BRDF':>7s}")
    for c in cases:
        t = b["frames"][c["id"]]
        model, mode, lights = c["id"].split("_")
        med = statistics.median(t)
        if model == "brdf":
            base[(mode, lights)] = med
        label = {"exact": "exact (1 PointLight)", "scene": "scene-lit"}[mode] + \
                ("" if mode == "exact" else " (1 PointLight)" if lights == "key" else " (4 lights)")
        if "builtin" in c:
            model, label = f"three.js {model}", label.replace("scene-lit", "Mesh" + model.capitalize() + "Material")
        print(f"{model:8s} {label:36s} {med:10.1f} {min(t):10.1f} {med / base[(mode, lights)]:6.2f}x")
    return 0


if __name__ == "__main__":
    sys.exit(main())
