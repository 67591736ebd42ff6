"""Head-to-head on the classic scenes (issue 23, part 3): OSS against the web
engines' own materials on the bunny and the head, in Debian's Chromium
headless (WebGL 2 on ANGLE over SwiftShader), against the Cycles reference of
oss-compare (out/demo-<scene>/exr/groundtruth_cycles_<frame>.exr).

1. Blender (bench/export_classic_gltf.py) builds each scene (scenes/classic.py)
   and exports it with oss_material.gltf.export_gltf: the thickness bake as
   `_THICKNESS` and a KHR_materials_volume thickness texture over a Smart UV
   Project map; the camera and the point lights of each frame in a JSON.
2. One page run (web/page/head_to_head.js) renders each material into a float
   render target, same mesh, camera and lights: a PointLight of P / (4 pi) cd,
   decay 2, per Blender point light of P W (docs/threejs.md; three.js's lights
   are points, Blender's have a radius of a tenth of their distance), the grey
   world (radiance 0.05) as an AmbientLight of irradiance pi x 0.05:
   - oss: `oss-glsl --target threejs --model oss --preset <preset> --lights 8`,
     the attribute `_thickness`; it reads the ambient light through its
     ambient entry (core radiance_ambient: the Lambert term under E_front and
     the translucency term under E_back, both pi x 0.05 here);
   - oss fitted (where out/demo-<scene>/fit/oss-fitted.json exists: oss-compare's
     fit of the scene-lit OSS to the reference): the core's fit, t = 1, and the
     steps t = 1/2, 1/4 toward it from the preset, each its own module; the row
     is the first step that renders no worse than the preset on every training
     frame in three.js, else the preset (head_to_head_fits.py: the rule of
     oss-compare's render check, compare/oss_compare/render_check.py, which
     checks EEVEE's renders);
   - standard: MeshStandardMaterial, colour the medium's total diffuse
     reflectance R_d (oss.R_d_total, Jensen 2001 eq. 6), roughness
     sqrt(Ward alpha) (GGX's alpha is roughness^2), metalness 0; it reads the
     ambient light as Lambert irradiance;
   - sss: three.js's SubsurfaceScatteringShader (Phong plus the GDC 2011
     translucency term) with the parameters of three.js's own example
     (webgl_materials_subsurface_scattering: shininess 500, distortion 0.1,
     ambient 0.4, attenuation 0.8, power 2, scale 16), diffuse and
     thicknessColor R_d, its thicknessMap the glTF's thickness texture as a
     translucency map exp(-t / l_d,red) (l_d = 1 / sigma_tr: the medium's
     longest mean free path; the map is one channel, the colour is
     thicknessColor's); it reads the ambient light (Phong's diffuse, and
     thicknessAmbient per light);
   - fitted competitors, over the training frames pooled (--train-frames;
     default the fit file's, make demo's 1, 41 and 81) (cheap: least squares
     over the reference's object mask of the display values, sRGB of the clamped linear radiance, from a
     linear least-squares start, scipy's least_squares, coefficients >= 0):
     "standard gain" the colour
     (one RGB gain on MeshStandardMaterial's colour), "sss fit" diffuse and
     thicknessColor (two RGB colours); both renders are affine in those
     colours, so the fitted image is the affine combination of basis renders
     (colour white, black) of the same page run (the check: the documented
     render against the combination at its own colour, printed).
3. Per material: frame time relative to MeshStandardMaterial (median of N
   frames at --time-width x --time-height, interleaved, a 1-pixel readPixels
   ending each frame, as bench/threejs_frame_time.py), and the object display
   RMSE and SSIM against the reference of the same frame (reference alpha >=
   0.999 the mask; both through Blender's OCIO sRGB Standard view,
   oss_compare.images.to_display; SSIM as oss_compare.metrics.object_metrics),
   per frame, and pooled over the held-out back-lit frames (those of
   --frames-list that no fit saw). Writes table.md, results.json and sheet.png
   into --out.

    PYTHONPATH=build/plugin:python-addon:compare /usr/bin/python3 bench/threejs_head_to_head.py \\
        [--scenes bunny,head] [--frames-list 1,21,41,61] [--train-frames 1,41,81] [--width 192 --height 108] \\
        [--out out/head-to-head]
"""

import argparse
import json
import math
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
sys.path[:0] = [os.path.join(ROOT, "python-addon"), os.path.join(ROOT, "compare"), os.path.join(ROOT, "bench")]

from head_to_head_fits import STEPS, affine, blend, core_fit, fit_display, pick_step  # noqa: E402

# three.js's example webgl_materials_subsurface_scattering.html, r187.
SSS_EXAMPLE = {"shininess": 500.0, "thicknessDistortion": 0.1, "thicknessAmbient": 0.4,
               "thicknessAttenuation": 0.8, "thicknessPower": 2.0, "thicknessScale": 16.0}
TIMED = ["standard", "oss", "oss_t100", "sss"]
LABELS = {"oss": "OSS scene-lit (preset)", "oss_fitted": "OSS scene-lit, fitted (three.js's check)",
          "standard": "MeshStandardMaterial",
          "standard_gain": "MeshStandardMaterial, RGB gain fitted", "sss": "SubsurfaceScatteringShader",
          "sss_fit": "SubsurfaceScatteringShader, colours fitted", "babylon_pbr": "Babylon.js PBRMaterial",
          "babylon": "Babylon.js PBR, translucency", "babylon_fit": "Babylon.js PBR, translucency, colours fitted"}
# The frame-time case of each table row (a fitted competitor costs what its material costs; OSS's
# steps differ in uniforms only).
TIME_OF = {"standard_gain": "standard", "sss_fit": "sss", "babylon_fit": "babylon", "oss_fitted": "oss_t100"}


REPORTED = ("oss", "oss_fitted", "standard", "standard_gain", "sss", "sss_fit", "babylon_pbr", "babylon",
            "babylon_fit")


def summary(res, frames):
    """{material: {"rmse": the object display RMSE pooled over the held-out
    back-lit frames of `frames` (pixel-weighted), "ssim": their mean SSIM,
    "frames"}} of a scene's results (empty without such frames)."""
    held = [f for f in frames if res["frames"][str(f)]["_fit"]["held_out"] and res["frames"][str(f)]["_fit"]["backlit"]]
    out = {}
    for k in REPORTED:
        rows = [res["frames"][str(f)][k] for f in held if k in res["frames"][str(f)]]
        if rows and len(rows) == len(held):
            n = [res["frames"][str(f)]["_fit"]["object_pixels"] for f in held]
            out[k] = {"rmse": math.sqrt(sum(m["rmse_display"] ** 2 * w for m, w in zip(rows, n)) / sum(n)),
                      "ssim": sum(m["ssim"] for m in rows) / len(rows), "frames": held}
    return out


def step_id(t):
    """The page's material id of OSS at step t of three.js's check (t = 0: the preset, "oss")."""
    return "oss" if t == 0.0 else f"oss_t{round(100 * t)}"


def skip(reason, code):
    print(f"threejs_head_to_head: SKIP: {reason}")
    sys.exit(code)


def downsample(img, w, h):
    """The reference at the render's size: a box filter of an integer factor."""
    H, W = img.shape[:2]
    if (W, H) == (w, h):
        return img
    fx, fy = W // w, H // h
    if fx * w != W or fy * h != H or fx != fy:
        raise SystemExit(f"the reference is {W}x{H}: render at it or an integer fraction of it (asked {w}x{h})")
    return img.reshape(h, fy, w, fx, -1).mean(axis=(1, 3))


def label(rgb, text):
    """The 8-bit image with a caption bar (PIL) above it."""
    from PIL import Image, ImageDraw
    im = Image.fromarray((np.clip(rgb, 0, 1) * 255 + 0.5).astype(np.uint8))
    bar = 14
    out = Image.new("RGB", (im.width, im.height + bar), (32, 32, 32))
    out.paste(im, (0, bar))
    ImageDraw.Draw(out).text((2, 1), text, fill=(230, 230, 230))
    return np.asarray(out)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--oss-glsl", default=os.path.join(ROOT, "build", "glsl", "oss-glsl"))
    ap.add_argument("--blender", default=shutil.which("blender") or "blender")
    ap.add_argument("--chromium", default="/usr/bin/chromium")
    ap.add_argument("--scenes", default="bunny,head")
    ap.add_argument("--frames-list", default="1,21,41,61",
                    help="frames reported (1: front-lit; 21, 41, 61: back-lit)")
    ap.add_argument("--train-frames", default=None,
                    help="frames the fits see (the competitors' colours, three.js's check of OSS's fit); "
                         "default: the fit file's training frames (make demo: 1, 41, 81), else --frames-list")
    ap.add_argument("--width", type=int, default=192)
    ap.add_argument("--height", type=int, default=108)
    ap.add_argument("--reference", default=os.path.join(ROOT, "out", "demo-{scene}"),
                    help="oss-compare's run folder per scene ({scene}): exr/groundtruth_cycles_NNNN.exr, fit/")
    ap.add_argument("--time-frames", type=int, default=30, help="frames per material for the frame time")
    ap.add_argument("--time-width", type=int, default=960)
    ap.add_argument("--time-height", type=int, default=540)
    ap.add_argument("--out", default=os.path.join(ROOT, "out", "head-to-head"))
    ap.add_argument("--work", help="keep the work folder here (default: a temporary one)")
    ap.add_argument("--no-babylon", action="store_true", help="leave Babylon.js out")
    ap.add_argument("--skip-status", type=int, default=0, help="exit status when a tool is missing (the test: 77)")
    args = ap.parse_args()
    web = os.path.join(ROOT, "web")
    scenes = [s for s in args.scenes.split(",") if s]
    def frame_list(text, option):
        try:
            out = [int(f) for f in text.split(",") if f.strip()]
        except ValueError:
            ap.error(f"{option} {text!r}: expected frame numbers separated by commas, such as 1,21,41")
        if not out or min(out) < 1:
            ap.error(f"{option} {text!r}: expected frame numbers of 1 or more")
        return out
    frames = frame_list(args.frames_list, "--frames-list")
    given = frame_list(args.train_frames, "--train-frames") if args.train_frames is not None else None
    if not shutil.which(args.blender):
        skip(f"no Blender ({args.blender})", args.skip_status)
    if not os.path.exists(args.chromium):
        skip(f"no Chromium at {args.chromium} (make deps installs Debian's chromium)", args.skip_status)
    node = shutil.which("node")
    if not node:
        skip("no node on PATH (Node.js runs web/run_page.mjs)", args.skip_status)
    for pkg in ("three", "puppeteer-core"):
        if not os.path.isdir(os.path.join(web, "node_modules", pkg)):
            skip(f"web/node_modules/{pkg} is missing: make deps runs 'npm ci' in web/", args.skip_status)
    babylon = not args.no_babylon and os.path.isdir(os.path.join(web, "node_modules", "@babylonjs", "core"))
    if not babylon and not args.no_babylon:
        print("threejs_head_to_head: Babylon.js left out: web/node_modules/@babylonjs/core is missing (make deps)")
    import oss

    train_of, core = {}, {}
    for s in scenes:
        fitted = os.path.join(args.reference.format(scene=s), "fit", "oss-fitted.json")
        core[s] = core_fit(oss, fitted) if os.path.exists(fitted) else None
        train_of[s] = given or (core[s][3] if core[s] and core[s][3] else list(frames))
    refs = {}
    for s in scenes:
        for f in sorted(set(frames) | set(train_of[s])):
            p = os.path.join(args.reference.format(scene=s), "exr", f"groundtruth_cycles_{f:04d}.exr")
            if not os.path.exists(p):
                skip(f"no Cycles reference {p} (oss-compare's run of the scene: docs/compare.md)", args.skip_status)
            refs[s, f] = p
    from oss_compare import images, metrics

    work = os.path.abspath(args.work) if args.work else tempfile.mkdtemp(prefix="oss-h2h-")
    os.makedirs(work, exist_ok=True)
    load = os.getloadavg()[0]
    t0 = time.time()
    config = {"width": args.width, "height": args.height, "scenes": [], "babylon": babylon,
              "time": {"width": args.time_width, "height": args.time_height, "frames": args.time_frames,
                       "warmup": 2, "materials": TIMED}}
    params = {}

    def rendered(s):
        return sorted(set(frames) | set(train_of[s]))
    for s in scenes:
        glb, js = os.path.join(work, f"{s}.glb"), os.path.join(work, f"{s}.json")
        subprocess.run([args.blender, "-b", "--factory-startup", "--python-use-system-env", "--python-exit-code", "1",
                        "--python", os.path.join(ROOT, "bench", "export_classic_gltf.py"), "--", s, glb, js,
                        str(args.width), str(args.height), *map(str, rendered(s))], check=True,
                       stdout=subprocess.DEVNULL)
        with open(js) as f:
            exp = json.load(f)
        preset = exp["preset"]
        m = oss.Material(preset)
        rd = list(oss.R_d_total(sigma_a=m.sigma_a, sigma_s=m.sigma_s, eta=m.eta))
        ld = oss.mean_free_path(sigma_a=m.sigma_a, sigma_s=m.sigma_s)  # mm
        sigma = exp["mm_per_unit"] / max(ld)  # per scene unit
        modules = {"oss": f"{s}_oss.js"}
        subprocess.run([args.oss_glsl, "--target", "threejs", "--model", "oss", "--preset", preset, "--lights", "8",
                        "-o", os.path.join(work, modules["oss"])], check=True)
        if core[s]:  # OSS's steps toward the core's fit, for three.js's own check
            base, fitted_values, _, _ = core[s]
            for t in STEPS:
                sid = step_id(t)
                pf = os.path.join(work, f"{s}_{sid}.json")
                oss.save_preset_file(pf, oss.Material(**blend(oss.Material(base).to_dict(), fitted_values, t)), "oss",
                                     "scene", name=f"{base} oss fitted, t = {t:g}", base_preset=base)
                modules[sid] = f"{s}_{sid}.js"
                subprocess.run([args.oss_glsl, "--target", "threejs", "--model", "oss", "--preset-file", pf,
                                "--lights", "8", "-o", os.path.join(work, modules[sid])], check=True)
        standard = {"color": rd, "roughness": math.sqrt(m.alpha_x)}
        sss = dict(SSS_EXAMPLE, diffuse=rd, thicknessColor=rd, sigma=sigma)
        bab = {"albedo": rd, "tint": [1.0, 1.0, 1.0], "roughness": math.sqrt(m.alpha_x),
               "diffusionDistance": [x / exp["mm_per_unit"] for x in ld]}
        params[s] = {"preset": preset, "R_d": rd, "l_d_mm": list(ld), "standard": standard, "sss": sss, "babylon": bab,
                     "oss_fitted": core[s] and os.path.join(args.reference.format(scene=s), "fit",
                                                            "oss-fitted.json"),
                     "train_frames": train_of[s]}
        config["scenes"].append({"name": s, "glb": f"{s}.glb", "oss": modules, "standard": standard, "sss": sss,
                                 "babylon": bab, "world_grey": exp["world_grey"],
                                 "views": {str(f): exp["frames"][str(f)] for f in rendered(s)},
                                 "time_frame": next((f for f in frames if exp["frames"][str(f)]["backlit"]),
                                                    frames[0])})
        params[s]["lights"] = {str(f): exp["frames"][str(f)]["lights"] for f in rendered(s)}
    t_export = time.time() - t0
    with open(os.path.join(work, "config.json"), "w") as f:
        json.dump(config, f, indent=1)
    r = subprocess.run([node, os.path.join(web, "run_page.mjs"), "--work", work, "--chromium", args.chromium,
                        "--page", "page/index.html?module=head_to_head", "--width", str(args.width),
                        "--height", str(args.height), "--timeout", "900"])
    if r.returncode == 77:
        skip("Chromium could not start (reason above)", args.skip_status)
    if r.returncode != 0:
        print(f"threejs_head_to_head: web/run_page.mjs exited with {r.returncode}")
        return 1
    with open(os.path.join(work, "out", "report.json")) as f:
        report = json.load(f)
    W, H = args.width, args.height

    def read(name):
        a = np.fromfile(os.path.join(work, "out", f"{name}.f32"), dtype=np.float32).reshape(H, W, 4)
        return a[::-1].astype(np.float64)  # GL's rows bottom up

    results = {"date": time.strftime("%Y-%m-%d"), "load_before": load, "width": W, "height": H,
               "browser": report["browser"], "three": report["three"], "babylon": report.get("babylon"),
               "renderer": report.get("unmasked_renderer"),
               "scenes": {}, "params": params}
    sheet_rows = []
    kinds = ("oss", *(step_id(t) for t in STEPS), "standard", "standard_1", "standard_0", "sss", "sss_d", "sss_t",
             "sss_0", "babylon", "babylon_pbr", "babylon_a", "babylon_t", "babylon_0", "babylon_d", "babylon_s")
    for s in scenes:
        T = report["times"][s]
        med = {k: statistics.median(v) for k, v in T["frames"].items()}
        res = {"mesh": report["scenes"][s], "time": {"frame": T["frame"], "width": T["width"], "height": T["height"],
                                                     "frames": len(T["frames"]["standard"]), "median_ms": med,
                                                     "ratio": {k: v / med["standard"] for k, v in med.items()}},
               "train_frames": train_of[s], "frames": {}}
        seen = {}
        for f in rendered(s):
            ref = downsample(images.load(refs[s, f]), W, H)
            mask = metrics.object_mask(ref)
            img = {k: read(f"{s}_{f}_{k}") for k in kinds
                   if os.path.exists(os.path.join(work, "out", f"{s}_{f}_{k}.f32"))}
            seen[f] = {"ref": ref, "mask": mask, "ref_disp": images.to_display(ref.astype(np.float32)), "img": img}
        train = train_of[s]

        def pooled(key, seen=seen, train=train):
            """The object pixels of `key` over the training frames (the reference: key None)."""
            return np.concatenate([(seen[f]["ref"] if key is None else seen[f]["img"][key])[seen[f]["mask"]][:, :3]
                                   for f in train])
        # The competitors' colours, fitted once over the training frames.
        target = pooled(None)
        g = fit_display(target, pooled("standard_0"), [pooled("standard_1")])
        c = fit_display(target, pooled("sss_0"), [pooled("sss_d"), pooled("sss_t")])
        fits = {"standard_gain": g[0].tolist(), "sss_diffuse": c[0].tolist(), "sss_thicknessColor": c[1].tolist()}
        if babylon:
            # RGB weights of Babylon's diffuse reflection (translucency off, albedo white) and of its
            # transmitted light (translucency on, tint white, albedo black) over the specular alone
            # (albedo black): the span of albedo x (1 - translucencyIntensity) and the tint.
            bb = fit_display(target, pooled("babylon_s"), [pooled("babylon_d"), pooled("babylon_t")])
            fits.update(babylon_albedo=bb[0].tolist(), babylon_tint=bb[1].tolist())
        # OSS: three.js's own check of the steps toward the core's fit.
        if core[s]:
            def rmse(t, f, seen=seen):  # the table's own figure (metrics.object_metrics)
                im = images.to_display(seen[f]["img"][step_id(t)].astype(np.float32))
                return metrics.object_metrics(im, seen[f]["ref_disp"], seen[f]["mask"])["rmse_display"]
            errs = {t: {f: rmse(t, f) for f in train} for t in (0.0, *STEPS)}
            kept = pick_step(errs, train)
            fits["oss_check"] = {"kept_t": kept, "eevee_kept_t": core[s][2],
                                 "train_errors": {str(t): {str(f): e for f, e in v.items()} for t, v in errs.items()}}
        res["fits"] = fits
        for f in rendered(s):
            img, mask, ref_disp = seen[f]["img"], seen[f]["mask"], seen[f]["ref_disp"]
            rd = np.array(params[s]["R_d"])
            # Linearity of the basis (the documented render against the combination at its own colour).
            lin_std = affine(img["standard_0"], [img["standard_1"]], np.array([rd]))
            lin_sss = affine(img["sss_0"], [img["sss_d"], img["sss_t"]], np.array([rd, rd]))
            lin_err = max(np.abs(lin_std - img["standard"])[mask].max(), np.abs(lin_sss - img["sss"])[mask].max())
            img["standard_gain"] = affine(img["standard_0"], [img["standard_1"]], g)
            img["sss_fit"] = affine(img["sss_0"], [img["sss_d"], img["sss_t"]], c)
            if core[s]:
                img["oss_fitted"] = img[step_id(fits["oss_check"]["kept_t"])]
            if "babylon" in img:
                img["babylon_fit"] = affine(img["babylon_s"], [img["babylon_d"], img["babylon_t"]], bb)
                lin_bab = affine(img["babylon_0"], [img["babylon_a"], img["babylon_t"]], np.array([rd, np.ones(3)]))
                lin_err = max(lin_err, np.abs(lin_bab - img["babylon"])[mask].max(),
                              np.abs(img["babylon_0"] - img["babylon_s"])[mask].max())
            row, out = [label(ref_disp, f"Cycles {s} {f}")], {}
            for k in REPORTED:
                if k not in img:
                    continue
                rgba = img[k].astype(np.float32)
                obj = rgba[mask][:, :3]
                disp = images.to_display(rgba)
                mm = metrics.object_metrics(disp, ref_disp, mask)
                mm.update(finite=bool(np.isfinite(obj).all()), min=float(obj.min()),
                          mean_linear=obj.mean(axis=0).tolist(), coverage=float((rgba[..., 3] > 0.5)[mask].mean()))
                out[k] = mm
                row.append(label(disp, k))
            black = float(np.sqrt(np.mean(ref_disp[mask] ** 2)))  # a black object's display RMSE
            out["_fit"] = {**fits, "linearity_max_abs": float(lin_err), "black_rmse": black,
                           "object_pixels": int(mask.sum()),
                           "reference_mean_linear": seen[f]["ref"][mask][:, :3].mean(axis=0).tolist(),
                           "backlit": config["scenes"][scenes.index(s)]["views"][str(f)]["backlit"],
                           "held_out": f not in train}
            res["frames"][str(f)] = out
            if f in frames:
                sheet_rows.append(np.concatenate(row, axis=1))
        res["held_out_backlit"] = summary(res, frames)
        results["scenes"][s] = res
    results["seconds"] = {"export": t_export, "total": time.time() - t0}

    lines = [f"three.js r{results['three']}, {results['browser']}, {results['renderer']}; {W}x{H} renders; frame times "
             f"at {args.time_width}x{args.time_height}, median of {args.time_frames} interleaved frames; load average "
             f"before {load:.1f}", "",
             "| scene, frame | material | frame time / Standard | object display RMSE | object SSIM |",
             "|---|---|---|---|---|"]
    for s in scenes:
        res = results["scenes"][s]
        for f in frames:
            fr = res["frames"][str(f)]
            lit = "back-lit" if fr["_fit"]["backlit"] else "front-lit"
            lit += ", held out" if fr["_fit"]["held_out"] else ""
            for k, mm in fr.items():
                if k.startswith("_"):
                    continue
                ratio = res["time"]["ratio"][TIME_OF.get(k, k)]
                lines.append(f"| {s} {f} ({lit}) | {LABELS[k]} | {ratio:.2f}x | {mm['rmse_display']:.4f} | "
                             f"{mm['ssim']:.3f} |")
    held = {s: results["scenes"][s]["held_out_backlit"] for s in scenes}
    if any(held.values()):
        lines += ["", "Held-out back-lit frames (" + "; ".join(
            f"{s} {', '.join(map(str, next(iter(h.values()))['frames']))}" for s, h in held.items() if h)
            + "), object display RMSE pooled over them / mean object SSIM:", "",
            "| material | " + " | ".join(s for s in scenes if held[s]) + " | frame time / Standard |",
            "|---|" + "---|" * (sum(1 for s in scenes if held[s]) + 1)]
        for k in REPORTED:
            if not all(k in held[s] for s in scenes if held[s]):
                continue
            cells = [f"{held[s][k]['rmse']:.4f} / {held[s][k]['ssim']:.3f}" for s in scenes if held[s]]
            times = "; ".join(f"{results['scenes'][s]['time']['ratio'][TIME_OF.get(k, k)]:.2f}x" for s in scenes
                              if held[s])
            lines.append(f"| {LABELS[k]} | " + " | ".join(cells) + f" | {times} |")
    lines.append("")
    for s in scenes:
        res = results["scenes"][s]
        med, fit = res["time"]["median_ms"], res["fits"]
        lines.append(f"{s}: median frame ms " + ", ".join(f"{k} {v:.1f}" for k, v in med.items()))
        lines.append(f"{s}, fitted over frames {', '.join(map(str, res['train_frames']))}: Standard gain "
                     f"{np.round(fit['standard_gain'], 3).tolist()}, SSS diffuse "
                     f"{np.round(fit['sss_diffuse'], 3).tolist()}, thicknessColor "
                     f"{np.round(fit['sss_thicknessColor'], 3).tolist()}"
                     + (f", Babylon albedo {np.round(fit['babylon_albedo'], 3).tolist()}, tint "
                        f"{np.round(fit['babylon_tint'], 3).tolist()}" if "babylon_albedo" in fit else ""))
        if "oss_check" in fit:
            chk = fit["oss_check"]
            lines.append(f"{s}: OSS fitted, three.js's check kept t = {chk['kept_t']:g} (EEVEE's check in "
                         f"oss-compare: t = {chk['eevee_kept_t']}); display RMSE on the training frames per t: "
                         + "; ".join(f"t {t}: " + ", ".join(f"{e:.4f}" for e in v.values())
                                     for t, v in chk["train_errors"].items()))
        for f in frames:
            fr = res["frames"][str(f)]["_fit"]
            lines.append(f"{s} {f}: {fr['object_pixels']} object pixels; basis linearity largest |error| "
                         f"{fr['linearity_max_abs']:.1e}")
    table = "\n".join(lines)
    print(table)
    os.makedirs(args.out, exist_ok=True)
    width = max(r.shape[1] for r in sheet_rows)
    sheet = np.concatenate([np.pad(r, ((0, 0), (0, width - r.shape[1]), (0, 0))) for r in sheet_rows], axis=0)
    images.write_png(os.path.join(args.out, "sheet.png"), sheet / 255.0)
    images.write_text(os.path.join(args.out, "table.md"), table + "\n")
    images.write_text(os.path.join(args.out, "results.json"), json.dumps(results, indent=1))
    print(f"threejs_head_to_head: wrote {args.out}/sheet.png, table.md, results.json "
          f"({results['seconds']['total']:.0f} s, export {t_export:.0f} s)")
    if not args.work:
        shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
