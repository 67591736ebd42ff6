"""The head-to-head on the classic scenes (issue 23, part 3), small:
bench/threejs_head_to_head.py on the bunny and the head, frame 41 (back-lit),
96 x 54 against Cycles references rendered at 96 x 54 with make demo's 128
shadow-ray samples, 3 timed frames per material at 96 x 54. Checks, per
scene and material (OSS scene-lit and fitted, MeshStandardMaterial and its
fitted RGB gain, SubsurfaceScatteringShader and its fitted colours,
Babylon.js PBR with and without translucency and the fitted one):

- every pixel of the reference's object mask (alpha >= 0.999) is covered
  (alpha > 0.5), finite and non-negative;
- each frame time is measured (finite, > 0) and its ratio to
  MeshStandardMaterial printed (not bounded: 3 frames on a shared machine);
- the object display RMSE and SSIM are finite, and each RMSE is below that of
  a black object (the reference's display RMS over the mask; but for the
  SubsurfaceScatteringShader with its example's parameters, measured no
  better than black on the bunny, 0.2487 against 0.2489: its translucency
  term blows out the ears) and at most 1.25x
  + 0.005 the value measured here on 2026-12-24 (MEASURED), each SSIM at
  least the measured one - 0.05 (a regression in a material, the lights, the
  camera or the export moves them by more);
- each fitted competitor's RMSE is at most its documented mapping's + 0.002
  (the fit minimises the sRGB display error that the metric measures);
- the renders are affine in the fitted colours (the fitted images are built
  from basis renders): the documented render against the combination at its
  own colours within 1e-4 (measured up to 1.9e-6);
- three.js's check of OSS's fit (bench/head_to_head_fits.py): with the test's
  own references, a stand-in fit file (the preset's rho_d and rho_ts times
  FIT_SCALE, as oss-compare writes one, EEVEE's check having kept t = 0)
  stands in fit/; the check renders the steps toward it and keeps one whose
  error on the training frame (41) is no higher than the preset's, and the
  row "OSS fitted" is that step.

The references are rendered by oss-compare (OSS_COMPARE, which CTest sets;
the ground truth's seeds come from the plan) into the work folder, with a
reference cache there, so a rerun renders nothing: about 25 s on 2 cores.
--reference names other references instead (make demo's out/demo-{scene},
192 x 108, box-filtered by 2; the MEASURED values are the test's own).

Skipped (status 77, the reason printed) without Blender, Chromium, node or
web/node_modules (three, puppeteer-core, @babylonjs/core).

    test_head_to_head.py --oss-glsl build/glsl/oss-glsl --work DIR [--blender B] [--reference out/demo-{scene}]
"""

import argparse
import json
import math
import os
import subprocess
import sys

from test_threejs import finish  # tests/web: the tests' end (FAIL lines and status 1, or PASS)

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
SKIP = 77
# (object display RMSE, SSIM) at 96 x 54, frame 41, against the test's own
# references (REFERENCE_ARGS), measured 2026-12-24 (Blender 3.4.1, Chromium 156,
# three.js r187, Babylon.js 9.37.1, SwiftShader). "oss_fitted" is checked only
# with a --reference folder that holds make demo's fit (fit/oss-fitted.json).
# The references' own noise: the bunny's against the demo's 192 x 108 one
# box-filtered by 2, display RMSE 0.0154 over the object; the head's 0.0352,
# most of it on the silhouette (1087 object pixels here, 1114 there).
MEASURED = {
    "bunny": {"oss": (0.0319, 0.912), "oss_fitted": (0.0319, 0.912), "standard": (0.0327, 0.912),
              "standard_gain": (0.0312, 0.912), "sss": (0.2487, 0.391), "sss_fit": (0.0290, 0.910),
              "babylon_pbr": (0.0348, 0.913), "babylon": (0.0616, 0.764), "babylon_fit": (0.0313, 0.904)},
    "head": {"oss": (0.0759, 0.631), "oss_fitted": (0.0759, 0.631), "standard": (0.0842, 0.645),
             "standard_gain": (0.0840, 0.640), "sss": (0.1334, 0.419), "sss_fit": (0.0773, 0.691),
             "babylon_pbr": (0.0729, 0.635), "babylon": (0.0822, 0.599), "babylon_fit": (0.0728, 0.637)},
}
FITTED = {"standard_gain": "standard", "sss_fit": "sss", "babylon_fit": "babylon"}


SCENES, FRAME = ("bunny", "head"), 41
# The test's own references: make demo's reference settings (GNUmakefile
# DEMO_SMALL: 128 shadow-ray samples) at the test's 96 x 54, a quarter of the
# demo's pixels. Kept in the work folder's reference cache, so that a rerun
# renders nothing.
REFERENCE_ARGS = ["--models", "groundtruth", "--engines", "eevee", "--resolution", "96x54",
                  "--groundtruth-samples", "128", "--reference", "shadow-rays"]


def references(pattern, work):
    """The folder pattern ({scene}) of the Cycles references: `pattern`'s
    (--reference) where given and every scene has its frame there, else
    rendered into `work` by oss-compare with REFERENCE_ARGS."""
    name = f"groundtruth_cycles_{FRAME:04d}.exr"
    if pattern and all(os.path.isfile(os.path.join(pattern.format(scene=s), "exr", name)) for s in SCENES):
        return pattern
    compare = os.environ.get("OSS_COMPARE")
    if not compare or not os.access(compare, os.X_OK):
        print(f"SKIP: no Cycles reference in {pattern} and OSS_COMPARE = {compare!r} is not oss-compare "
              f"(CTest sets it) to render one")
        sys.exit(SKIP)
    rendered = os.path.join(work, "reference-{scene}")
    for s in SCENES:
        print(f"test_head_to_head: the {s}'s reference, frame {FRAME} (oss-compare, {work}/reference-cache)",
              flush=True)
        r = subprocess.run([compare, "--scene", s, "--frames", str(FRAME), *REFERENCE_ARGS, "--no-report",
                            "--reference-cache", os.path.join(work, "reference-cache"),
                            "--out", rendered.format(scene=s)])
        if r.returncode != 0:
            raise SystemExit(f"FAIL: oss-compare exited with {r.returncode} rendering the {s}'s reference")
    return rendered


FIT_SCALE = {"rho_d": 1.15, "rho_ts": 3.0}


def stand_in_fit(folder, scene):
    """fit/oss-fitted.json in the test's own reference folder: the scene's
    preset with FIT_SCALE as the core's fit, EEVEE's check at t = 0."""
    sys.path[:0] = [os.path.join(ROOT, "compare"), os.path.join(ROOT, "python-addon")]
    from oss_compare.job import scene_preset
    from oss_material.native import load
    oss = load()
    base = scene_preset(scene)
    m = oss.Material(base)
    values = {k: getattr(m, k) * f for k, f in FIT_SCALE.items()}
    os.makedirs(os.path.join(folder, "fit"), exist_ok=True)
    oss.save_preset_file(os.path.join(folder, "fit", "oss-fitted.json"), m, "oss", "scene",
                         name=f"{base} oss fitted", base_preset=base,
                         fit={"free": list(values), "values": values, "train_frames": [FRAME],
                              "render_check": {"kept_t": 0.0}})


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--oss-glsl", required=True)
    ap.add_argument("--work", required=True)
    ap.add_argument("--blender", default="blender")
    ap.add_argument("--chromium", default="/usr/bin/chromium")
    ap.add_argument("--reference", default=None,
                    help="a folder pattern ({scene}) of oss-compare outputs with frame 41's reference, such as "
                         "out/demo-{scene} (the MEASURED values are those of the test's own references)")
    args = ap.parse_args()
    if not os.path.isdir(os.path.join(ROOT, "web", "node_modules", "@babylonjs", "core")):
        print("SKIP: web/node_modules/@babylonjs/core is missing: make deps runs 'npm ci' in web/")
        sys.exit(SKIP)
    work = os.path.abspath(args.work)
    out = os.path.join(work, "out-sheet")
    given = args.reference
    args.reference = references(args.reference, work)
    if args.reference != given:  # the test's own references: never a user's folder
        for scene in SCENES:
            stand_in_fit(args.reference.format(scene=scene), scene)
    cmd = [sys.executable, os.path.join(ROOT, "bench", "threejs_head_to_head.py"), "--oss-glsl", args.oss_glsl,
           "--blender", args.blender, "--chromium", args.chromium, "--reference", args.reference,
           "--scenes", "bunny,head", "--frames-list", "41", "--width", "96", "--height", "54",
           "--time-frames", "3", "--time-width", "96", "--time-height", "54", "--work", work, "--out", out,
           "--skip-status", str(SKIP)]
    r = subprocess.run(cmd)
    if r.returncode == SKIP:
        sys.exit(SKIP)  # the bench printed the reason
    if r.returncode != 0:
        raise SystemExit(f"FAIL: bench/threejs_head_to_head.py exited with {r.returncode}")
    with open(os.path.join(out, "results.json")) as f:
        res = json.load(f)
    failures = []
    for scene, want in MEASURED.items():
        sc = res["scenes"][scene]
        ratio, med = sc["time"]["ratio"], sc["time"]["median_ms"]
        print(f"{scene}: frame time / MeshStandardMaterial ({med['standard']:.1f} ms): "
              + ", ".join(f"{k} {v:.2f}x" for k, v in ratio.items()))
        for k, v in med.items():
            if not (math.isfinite(v) and v > 0):
                failures.append(f"{scene} {k}: frame time {v}")
        fr = sc["frames"]["41"]
        fit = fr["_fit"]
        print(f"{scene} 41: {fit['object_pixels']} object pixels, a black object's display RMSE "
              f"{fit.get('black_rmse', float('nan')):.4f}; basis linearity {fit['linearity_max_abs']:.1e}")
        if not fit["linearity_max_abs"] <= 1e-4:
            failures.append(f"{scene}: the renders are not affine in the fitted colours "
                            f"({fit['linearity_max_abs']:.2e})")
        chk = sc["fits"].get("oss_check")
        if chk:
            train = chk["train_errors"]
            print(f"{scene}: three.js's check of OSS's fit kept t = {chk['kept_t']:g}; training-frame errors "
                  + ", ".join(f"t {t}: {e[str(FRAME)]:.4f}" for t, e in train.items()))
            if chk["kept_t"] not in (0.0, 0.25, 0.5, 1.0):
                failures.append(f"{scene}: the check kept t = {chk['kept_t']}")
            elif not fr["oss_fitted"]["rmse_display"] <= fr["oss"]["rmse_display"] + 1e-9:
                failures.append(f"{scene}: OSS fitted ({fr['oss_fitted']['rmse_display']:.4f}) renders worse than "
                                f"the preset ({fr['oss']['rmse_display']:.4f}) on its training frame")
            elif abs(fr["oss_fitted"]["rmse_display"] - train[str(chk["kept_t"])][str(FRAME)]) > 1e-6:
                failures.append(f"{scene}: the row OSS fitted is not the kept step")
        elif res["params"][scene]["oss_fitted"] is None and given is None:
            failures.append(f"{scene}: the stand-in fit was not checked")
        for k, (rmse0, ssim0) in want.items():
            m = fr.get(k)
            if m is None and k == "oss_fitted" and not res["params"][scene]["oss_fitted"]:
                print(f"  {k:14s} not rendered: the references' folder holds no fit/oss-fitted.json")
                continue
            if m is None:
                failures.append(f"{scene} {k}: not rendered")
                continue
            rmse, ssim = m["rmse_display"], m["ssim"]
            print(f"  {k:14s} RMSE {rmse:.4f} (limit {1.25 * rmse0 + 0.005:.4f}), SSIM {ssim:.3f} "
                  f"(limit {ssim0 - 0.05:.3f}), coverage {m['coverage']:.3f}, min {m['min']:.2e}")
            if not (m["finite"] and m["min"] >= 0.0 and m["coverage"] == 1.0):
                failures.append(f"{scene} {k}: finite {m['finite']}, min {m['min']}, coverage {m['coverage']}")
            if not (math.isfinite(rmse) and math.isfinite(ssim) and m["ssim_pixels"] > 0):
                failures.append(f"{scene} {k}: RMSE {rmse}, SSIM {ssim} over {m['ssim_pixels']} pixels")
                continue
            if k != "sss" and not rmse < fit["black_rmse"]:
                failures.append(f"{scene} {k}: RMSE {rmse:.4f} is no better than a black object's "
                                f"{fit['black_rmse']:.4f}")
            if not (rmse <= 1.25 * rmse0 + 0.005 and ssim >= ssim0 - 0.05):
                failures.append(f"{scene} {k}: RMSE {rmse:.4f} (measured {rmse0}), SSIM {ssim:.3f} "
                                f"(measured {ssim0})")
            if k in FITTED and not rmse <= fr[FITTED[k]]["rmse_display"] + 0.002:
                failures.append(f"{scene} {k}: the fit's RMSE {rmse:.4f} is over the documented mapping's "
                                f"{fr[FITTED[k]]['rmse_display']:.4f} + 0.002")
    finish(failures)


if __name__ == "__main__":
    main()
