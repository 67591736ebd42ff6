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
   - oss fitted: the same with `--preset-file out/demo-<scene>/fit/oss-fitted.json`
     (where it exists: oss-compare's fit of the scene-lit OSS to the reference);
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
   - fitted competitors (cheap: least squares over the reference's object
     mask of the display values, sRGB of the clamped linear radiance, from a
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
   oss_compare.images.to_display; SSIM as oss_compare.metrics.object_metrics).
   Writes table.md, results.json and sheet.png into --out.

    PYTHONPATH=build/plugin:python-addon:compare /usr/bin/python3 bench/threejs_head_to_head.py \\
        [--scenes bunny,head] [--frames-list 1,41] [--width 192 --height 108] [--out out/head-to-head]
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
sys.path[:0] = [os.path.join(ROOT, "python-addon"), os.path.join(ROOT, "compare")]

# three.js's example webgl_materials_subsurface_scattering.html, r187.
SSS_EXAMPLE = {"shininess": 500.0, "thicknessDistortion": 0.1, "thicknessAmbient": 0.4,
               "thicknessAttenuation": 0.8, "thicknessPower": 2.0, "thicknessScale": 16.0}
TIMED = ["standard", "oss", "oss_fitted", "sss"]
LABELS = {"oss": "OSS scene-lit (preset)", "oss_fitted": "OSS scene-lit, fitted", "standard": "MeshStandardMaterial",
          "standard_gain": "MeshStandardMaterial, RGB gain fitted", "sss": "SubsurfaceScatteringShader",
          "sss_fit": "SubsurfaceScatteringShader, colours fitted", "babylon_pbr": "Babylon.js PBRMaterial",
          "babylon": "Babylon.js PBR, translucency", "babylon_fit": "Babylon.js PBR, translucency, colours fitted"}
# The frame-time case of each table row (a fitted competitor costs what its material costs).
TIME_OF = {"standard_gain": "standard", "sss_fit": "sss", "babylon_fit": "babylon"}


def skip(reason, code):
    print(f"threejs_head_to_head: SKIP: {reason}")
    sys.exit(code)


def fit_affine(ref, base, dirs):
    """Per channel, the non-negative coefficients c minimising |base + sum_k
    c_k (dir_k - base) - ref|^2 over the pixels (n, 3 arrays). Returns (k, 3)."""
    out = np.zeros((len(dirs), 3))
    for ch in range(3):
        A = np.stack([d[:, ch] - base[:, ch] for d in dirs], axis=1)
        y = ref[:, ch] - base[:, ch]
        c, *_ = np.linalg.lstsq(A, y, rcond=None)
        if np.any(c < 0):  # the best with the negative ones at 0
            keep = c > 0
            c = np.zeros(len(dirs))
            if keep.any():
                c[keep] = np.linalg.lstsq(A[:, keep], y, rcond=None)[0].clip(0)
        out[:, ch] = c
    return out


def srgb(x):
    """The sRGB transfer function of x clamped to [0, 1] (Blender's Standard view)."""
    x = np.clip(x, 0.0, 1.0)
    return np.where(x <= 0.0031308, 12.92 * x, 1.055 * np.power(x, 1 / 2.4) - 0.055)


def fit_display(ref, base, dirs):
    """The coefficients of fit_affine refined to minimise the display RMSE
    (the sRGB transfer of the clamped value, as the metric's view) over the
    pixels: scipy's least_squares from the linear fit, bounds c >= 0."""
    from scipy.optimize import least_squares
    c0 = fit_affine(ref, base, dirs)
    target = srgb(ref)

    def residual(x):
        return (srgb(affine(base, dirs, x.reshape(c0.shape))) - target).ravel()
    r = least_squares(residual, np.maximum(c0, 1e-6).ravel(), bounds=(0.0, np.inf))
    return r.x.reshape(c0.shape)


def affine(base, dirs, c):
    """base + sum_k c_k (dir_k - base) on the RGB channels (an alpha channel kept as base's)."""
    out = base.copy()
    out[..., :3] += sum(c[k] * (d[..., :3] - base[..., :3]) for k, d in enumerate(dirs))
    return out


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
    ap.add_argument("--frames-list", default="1,41", help="frames (1: front-lit, 41: back-lit)")
    ap.add_argument("--width", type=int, default=192)
    ap.add_argument("--height", type=int, default=108)
    ap.add_argument("--reference", default=os.path.join(ROOT, "out", "demo-{scene}"),
                    help="oss-compare's run folder per scene ({scene}): exr/groundtruth_cycles_NNNN.exr, fit/")
    ap.add_argument("--time-frames", type=int, default=10, help="frames per material for the frame time")
    ap.add_argument("--time-width", type=int, default=960)
    ap.add_argument("--time-height", type=int, default=540)
    ap.add_argument("--out", default=os.path.join(ROOT, "out", "head-to-head"))
    ap.add_argument("--work", help="keep the work folder here (default: a temporary one)")
    ap.add_argument("--no-babylon", action="store_true", help="leave Babylon.js out")
    ap.add_argument("--skip-status", type=int, default=0, help="exit status when a tool is missing (the test: 77)")
    args = ap.parse_args()
    web = os.path.join(ROOT, "web")
    scenes = [s for s in args.scenes.split(",") if s]
    frames = [int(f) for f in args.frames_list.split(",") if f]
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
    refs = {}
    for s in scenes:
        for f in frames:
            p = os.path.join(args.reference.format(scene=s), "exr", f"groundtruth_cycles_{f:04d}.exr")
            if not os.path.exists(p):
                skip(f"no Cycles reference {p} (oss-compare's run of the scene: docs/compare.md)", args.skip_status)
            refs[s, f] = p
    import oss
    from oss_compare import images, metrics

    work = os.path.abspath(args.work) if args.work else tempfile.mkdtemp(prefix="oss-h2h-")
    os.makedirs(work, exist_ok=True)
    load = os.getloadavg()[0]
    t0 = time.time()
    config = {"width": args.width, "height": args.height, "scenes": [], "babylon": babylon,
              "time": {"width": args.time_width, "height": args.time_height, "frames": args.time_frames,
                       "warmup": 2, "materials": TIMED}}
    params = {}
    for s in scenes:
        glb, js = os.path.join(work, f"{s}.glb"), os.path.join(work, f"{s}.json")
        subprocess.run([args.blender, "-b", "--factory-startup", "--python-use-system-env", "--python-exit-code", "1",
                        "--python", os.path.join(ROOT, "bench", "export_classic_gltf.py"), "--", s, glb, js,
                        str(args.width), str(args.height), *map(str, frames)], check=True, stdout=subprocess.DEVNULL)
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
        fitted = os.path.join(args.reference.format(scene=s), "fit", "oss-fitted.json")
        if os.path.exists(fitted):
            modules["oss_fitted"] = f"{s}_oss_fitted.js"
            subprocess.run([args.oss_glsl, "--target", "threejs", "--model", "oss", "--preset-file", fitted,
                            "--lights", "8", "-o", os.path.join(work, modules["oss_fitted"])], check=True)
        standard = {"color": rd, "roughness": math.sqrt(m.alpha_x)}
        sss = dict(SSS_EXAMPLE, diffuse=rd, thicknessColor=rd, sigma=sigma)
        bab = {"albedo": rd, "tint": [1.0, 1.0, 1.0], "roughness": math.sqrt(m.alpha_x),
               "diffusionDistance": [x / exp["mm_per_unit"] for x in ld]}
        params[s] = {"preset": preset, "R_d": rd, "l_d_mm": list(ld), "standard": standard, "sss": sss, "babylon": bab,
                     "oss_fitted": fitted if "oss_fitted" in modules else None}
        config["scenes"].append({"name": s, "glb": f"{s}.glb", "oss": modules, "standard": standard, "sss": sss,
                                 "babylon": bab, "world_grey": exp["world_grey"],
                                 "views": {str(f): exp["frames"][str(f)] for f in frames},
                                 "time_frame": next((f for f in frames if exp["frames"][str(f)]["backlit"]),
                                                    frames[0])})
        params[s]["lights"] = {str(f): exp["frames"][str(f)]["lights"] for f in frames}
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
    for s in scenes:
        T = report["times"][s]
        med = {k: statistics.median(v) for k, v in T["frames"].items()}
        res = {"mesh": report["scenes"][s], "time": {"frame": T["frame"], "width": T["width"], "height": T["height"],
                                                     "frames": len(T["frames"]["standard"]), "median_ms": med,
                                                     "ratio": {k: v / med["standard"] for k, v in med.items()}},
               "frames": {}}
        for f in frames:
            ref = downsample(images.load(refs[s, f]), W, H)
            mask = metrics.object_mask(ref)
            ref_disp = images.to_display(ref.astype(np.float32))
            img = {k: read(f"{s}_{f}_{k}") for k in ("oss", "oss_fitted", "standard", "standard_1", "standard_0",
                                                     "sss", "sss_d", "sss_t", "sss_0",
                                                     "babylon", "babylon_pbr", "babylon_a", "babylon_t", "babylon_0",
                                                     "babylon_d", "babylon_s")
                   if os.path.exists(os.path.join(work, "out", f"{s}_{f}_{k}.f32"))}
            px = {k: v[mask][:, :3] for k, v in img.items()}
            target = ref[mask][:, :3]
            # Linearity of the basis (the documented render against the combination at its own colour).
            rd = np.array(params[s]["R_d"])
            lin_std = affine(img["standard_0"], [img["standard_1"]], np.array([rd]))
            lin_sss = affine(img["sss_0"], [img["sss_d"], img["sss_t"]], np.array([rd, rd]))
            lin_err = max(np.abs(lin_std - img["standard"])[mask].max(), np.abs(lin_sss - img["sss"])[mask].max())
            g = fit_display(target, px["standard_0"], [px["standard_1"]])
            c = fit_display(target, px["sss_0"], [px["sss_d"], px["sss_t"]])
            img["standard_gain"] = affine(img["standard_0"], [img["standard_1"]], g)
            img["sss_fit"] = affine(img["sss_0"], [img["sss_d"], img["sss_t"]], c)
            fits = {"standard_gain": g[0].tolist(), "sss_diffuse": c[0].tolist(), "sss_thicknessColor": c[1].tolist()}
            if "babylon" in img:
                # Fitted: RGB weights of Babylon's diffuse reflection (translucency off, albedo white) and
                # of its transmitted light (translucency on, tint white, albedo black) over the specular
                # alone (albedo black): the span of albedo x (1 - translucencyIntensity) and the tint.
                bb = fit_display(target, px["babylon_s"], [px["babylon_d"], px["babylon_t"]])
                img["babylon_fit"] = affine(img["babylon_s"], [img["babylon_d"], img["babylon_t"]], bb)
                lin_bab = affine(img["babylon_0"], [img["babylon_a"], img["babylon_t"]], np.array([rd, np.ones(3)]))
                lin_err = max(lin_err, np.abs(lin_bab - img["babylon"])[mask].max(),
                              np.abs(img["babylon_0"] - img["babylon_s"])[mask].max())
                fits.update(babylon_albedo=bb[0].tolist(), babylon_tint=bb[1].tolist())
            row, out = [label(ref_disp, f"Cycles {s} {f}")], {}
            for k in ("oss", "oss_fitted", "standard", "standard_gain", "sss", "sss_fit", "babylon_pbr", "babylon",
                      "babylon_fit"):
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
                           "object_pixels": int(mask.sum()), "reference_mean_linear": target.mean(axis=0).tolist(),
                           "backlit": config["scenes"][scenes.index(s)]["views"][str(f)]["backlit"]}
            res["frames"][str(f)] = out
            sheet_rows.append(np.concatenate(row, axis=1))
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
            for k, mm in fr.items():
                if k.startswith("_"):
                    continue
                ratio = res["time"]["ratio"][TIME_OF.get(k, k)]
                lines.append(f"| {s} {f} ({lit}) | {LABELS[k]} | {ratio:.2f}x | {mm['rmse_display']:.4f} | "
                             f"{mm['ssim']:.3f} |")
    lines.append("")
    for s in scenes:
        med = results["scenes"][s]["time"]["median_ms"]
        lines.append(f"{s}: median frame ms " + ", ".join(f"{k} {v:.1f}" for k, v in med.items()))
        for f in frames:
            fit = results["scenes"][s]["frames"][str(f)]["_fit"]
            lines.append(f"{s} {f}: fitted Standard gain {np.round(fit['standard_gain'], 3).tolist()}, SSS diffuse "
                         f"{np.round(fit['sss_diffuse'], 3).tolist()}, thicknessColor "
                         f"{np.round(fit['sss_thicknessColor'], 3).tolist()}"
                         + (f", Babylon albedo {np.round(fit['babylon_albedo'], 3).tolist()}, tint "
                            f"{np.round(fit['babylon_tint'], 3).tolist()}" if "babylon_albedo" in fit else "")
                         + f"; {fit['object_pixels']} object pixels; "
                         f"basis linearity largest |error| {fit['linearity_max_abs']:.1e}")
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
