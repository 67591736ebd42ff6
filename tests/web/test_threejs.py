"""The three.js target in a real browser: Debian's Chromium, headless, WebGL 2
on ANGLE over SwiftShader, driven by web/run_page.mjs (puppeteer-core).

Each model (brdf, bssrdf, oss) is exported with `oss-glsl --target threejs`
in both modes (scene-lit: three.js's lights; exact: the scene's first
PointLight as the key light), plus an anisotropic OSS with uniforms. The page
(web/page/parity.js) renders each material on a plain three.js scene of
PointLights, a SpotLight and a DirectionalLight into float render targets and
reads them back; this script compares them with the C++ core (the `oss`
module) on the same inputs:

- exact inputs (4096 shading points from float textures at gl_FragCoord):
  within 1e-4 relative (+1e-7 absolute) per channel; points within a cosine of
  0.02 of a light's horizon or the view's, or within 5e-3 of a spot's cone
  edges, are checked for finiteness only;
- rasterised renders (a sphere and the character's head, exported from
  scenes/HUMAN.blend with Blender's glTF exporter): the core at the position
  and normal that the material's own vertex shader interpolates there (a
  G-buffer pass of the same vertex shader), within 1e-4 relative on 99.9% of
  the covered pixels and 1e-3 on all (+1e-7 absolute); and the sphere's
  interpolated normals within 1e-4 of (P - C) / R at the interpolated P (both
  interpolate the same vertices linearly, so this checks three.js's normal
  and view transforms, not the tessellation).

three.js's lights meet the core's as follows (README "Use in three.js"): a
PointLight of intensity I (cd) is the core's point light of power 4 pi I (its
E = I / d^2 is the core's P / (4 pi d^2), for d > 0.1, where three.js clamps
d^2 at 0.01); a DirectionalLight of intensity I (lux) a sun of strength I; a
SpotLight the point light of power 4 pi I with three.js's cone mask
smoothstep(cos(angle), cos(angle (1 - penumbra)), cos) as the visibility.
The scene-lit scenes also hold an AmbientLight, a HemisphereLight and a
LightProbe: the core's radiance_ambient with E_front their irradiance at N and
E_back at -N (three.js's sums, transcribed in ambient_irradiance) is added to
the reference; the exact mode's scenes hold them too and must not read them. And
the BRDF model under those lights alone must equal three.js's
MeshLambertMaterial of its albedo on the sphere within 1e-4 relative (three.js's
ambient irradiance is the model's E_front, no factor pi between them).

Also writes the page's screenshot (--screenshot, the README's docs/threejs.png).
Exit status 77 (CTest's skip) when Chromium or the npm packages are missing,
with the reason printed.
"""

import argparse
import json
import math
import os
import shutil
import subprocess
import sys
import time

import numpy as np

import oss

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
SKIP = 77

TOL_REL, TOL_ABS = 1e-4, 1e-7
RASTER_REL, RASTER_MAX_REL = 1e-4, 1e-3
RASTER_NORMAL = 1e-4  # |dN| of the sphere's interpolated normal against (P - C) / R at its interpolated P
MIN_COS = 0.02
SPOT_EDGE = 5e-3

PRESET = "skin1"
POINTS_W = POINTS_H = 64
RASTER = 160

SCENE_LIGHTS = [
    {"type": "point", "color": [1.0, 0.9, 0.8], "intensity": 4.0, "position": [1.2, 1.0, 0.5]},
    {"type": "point", "color": [0.4, 0.6, 1.0], "intensity": 2.0, "position": [-0.5, 0.3, -4.2]},
    {"type": "spot", "color": [1.0, 1.0, 0.9], "intensity": 6.0, "position": [0.0, 2.5, -1.8],
     "target": [0.2, 0.0, -2.0], "angle": 0.7, "penumbra": 0.4},
    {"type": "directional", "color": [0.9, 0.95, 1.0], "intensity": 0.8, "position": [0.5, 1.0, 1.0],
     "target": [0.0, 0.0, 0.0]},
]
# three.js's ambient lights, which the scene-lit mode reads through RE_IndirectDiffuse
# (the model's ambient entry, core radiance_ambient) and the exact mode does not:
# an AmbientLight, a HemisphereLight (sky toward `position`) and a LightProbe of SH
# irradiance coefficients (9 x RGB, positive over the sphere, as in three.js's order).
AMBIENT_LIGHTS = [
    {"type": "ambient", "color": [0.3, 0.35, 0.4], "intensity": 0.5},
    {"type": "hemisphere", "color": [0.6, 0.7, 1.0], "ground": [0.3, 0.2, 0.1], "intensity": 0.8,
     "position": [0.3, 1.0, 0.2]},
    {"type": "probe", "color": [1.0, 1.0, 1.0], "intensity": 0.7,
     "sh": [[0.5, 0.45, 0.4], [0.06, 0.05, 0.02], [-0.04, 0.03, 0.05], [0.05, -0.02, 0.01], [0.02, 0.01, -0.01],
            [-0.015, 0.02, 0.01], [0.01, 0.015, -0.02], [0.02, -0.01, 0.015], [-0.01, 0.02, 0.01]]},
]
# The exact mode: the first PointLight is the key light; the DirectionalLight is not read.
EXACT_LIGHTS = [SCENE_LIGHTS[0], SCENE_LIGHTS[3]]
# --light directional: the first DirectionalLight is the key light, at light_distance.
EXACT_DIR_LIGHTS = [SCENE_LIGHTS[3], SCENE_LIGHTS[0]]
LIGHT_L = 1.3  # createMaterial({light_L}): the paper's L
LIGHT_DISTANCE = 1.7  # createMaterial({light_distance}), scene units

CASES = [  # id, model, oss-glsl options, mode, createMaterial options, material.oss.set() calls
    ("brdf_scene", "brdf", ["--lights", "8"], "scene", {}, {}),
    ("bssrdf_scene", "bssrdf", ["--lights", "8"], "scene", {}, {}),
    ("oss_scene", "oss", ["--lights", "8"], "scene", {}, {}),
    ("brdf_exact", "brdf", [], "exact", {"light_L": LIGHT_L}, {}),
    ("bssrdf_exact", "bssrdf", [], "exact", {"light_L": LIGHT_L}, {}),
    ("oss_exact", "oss", [], "exact", {"light_L": LIGHT_L}, {}),
    ("oss_exact_dir", "oss", ["--light", "directional"], "exact_dir",
     {"light_L": LIGHT_L, "light_distance": LIGHT_DISTANCE}, {}),
    ("brdf_exact_dir", "brdf", ["--light", "directional"], "exact_dir",
     {"light_L": LIGHT_L, "light_distance": LIGHT_DISTANCE}, {}),
    # Anisotropic Ward (the tangent read), uniforms, and a parameter set at run time.
    ("oss_scene_aniso", "oss", ["--lights", "4", "--uniforms", "--param", "alpha_y=0.45"], "scene", {},
     {"rho_s": 0.35}),
    # --lights 2: three.js's first two direct lights (its PointLights come first), the rest dropped.
    ("bssrdf_scene_2", "bssrdf", ["--lights", "2"], "scene", {}, {}),
    # --precision mediump (material.precision 'mediump'; SwiftShader computes it in fp32).
    ("oss_scene_mediump", "oss", ["--lights", "8", "--precision", "mediump"], "scene", {}, {}),
    ("oss_exact_mediump", "oss", ["--precision", "mediump"], "exact", {"light_L": LIGHT_L}, {}),
    # A material name (identifiers node_oss_oss_thickness_<id>, oss_<id>_f_d) with quotes and a backtick.
    ("oss_exact_named", "oss", ["--name", 'Skin "1" `${x}`', "--uniforms"], "exact", {"light_L": LIGHT_L}, {}),
    ("bssrdf_scene_named", "bssrdf", ["--name", "skin-1\\", "--lights", "4", "--uniforms"], "scene", {}, {}),
]
# Shadows: the DirectionalLight (SCENE_LIGHTS[3]) casts, and a plane 1 m toward it
# from the sphere, 1.4 m wide (the sphere is 1 m across), hides all of the sphere
# from it: there the sphere must be the core's without that light.
_toward = np.array(SCENE_LIGHTS[3]["position"]) - np.array(SCENE_LIGHTS[3]["target"])
_toward /= np.linalg.norm(_toward)
SHADOW_CASES = ("oss_scene", "bssrdf_scene")
MESHES = [
    {"id": "sphere", "kind": "sphere", "radius": 0.5, "segments": [128, 64], "center": [0.0, 0.0, -1.3]},
    {"id": "head", "kind": "gltf", "url": "/work/head.glb", "height": 0.6, "center": [0.0, 0.0, -0.6]},
]


SHADOW = {"mesh": "sphere", "light": 3, "occluder": {
    "center": list(np.array(MESHES[0]["center"]) + 1.0 * _toward), "normal": list(_toward), "size": 1.4}}


def skip(reason):
    print(f"SKIP: {reason}")
    sys.exit(SKIP)


def finish(failures):
    """The tests' end: each failure on a line and status 1, or PASS."""
    if failures:
        print("FAIL:\n  " + "\n  ".join(failures))
        sys.exit(1)
    print("PASS")


def run_page(node, work, chromium, width, height, screenshot=None, page=None):
    """web/run_page.mjs over `work` (its config.json; page: web/page/index.html?module=parity,
    unless given) in headless Chromium: its report.json, or a skip (Chromium
    could not start) or a failure."""
    cmd = [node, os.path.join(ROOT, "web", "run_page.mjs"), "--work", work, "--chromium", chromium,
           *(["--page", page] if page else []), "--width", str(width), "--height", str(height)]
    if screenshot:
        cmd += ["--screenshot", os.path.abspath(screenshot)]
    r = subprocess.run(cmd)
    if r.returncode == SKIP:
        skip("Chromium could not start (reason above)")
    if r.returncode != 0:
        raise SystemExit(f"FAIL: web/run_page.mjs exited with {r.returncode}")
    with open(os.path.join(work, "out", "report.json")) as f:
        return json.load(f)


def browser_prerequisites(chromium):
    """node's path, or a skip that names what is missing: Chromium, node,
    the npm packages of web/ (the page tests' shared checks)."""
    if not os.path.exists(chromium):
        skip(f"no Chromium at {chromium} (make deps installs Debian's chromium)")
    node = shutil.which("node")
    if not node:
        skip("no node on PATH (Node.js runs web/run_page.mjs)")
    for pkg in ("three", "puppeteer-core"):
        if not os.path.isdir(os.path.join(ROOT, "web", "node_modules", pkg)):
            skip(f"web/node_modules/{pkg} is missing: make deps runs 'npm ci' in web/")
    return node


def unit(v):
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def make_points(rng):
    n = POINTS_W * POINTS_H
    z = rng.uniform(-2.6, -1.2, n)
    P = np.stack([rng.uniform(-0.7, 0.7, n) * -z, rng.uniform(-0.7, 0.7, n) * -z, z], axis=1)
    N = unit(rng.normal(size=(n, 3)))
    T = unit(rng.normal(size=(n, 3)))
    t = rng.uniform(0.0, 0.004, n)  # scene units (m): 0-4 mm
    t[::16] = 0.0
    return P, N, T, t


def smoothstep(e0, e1, x):
    u = np.clip((x - e0) / (e1 - e0), 0.0, 1.0)
    return u * u * (3.0 - 2.0 * u)


def core_lights(lights, P):
    """The core's lights for three.js's, and the visibility (n, lights) that
    carries three.js's spot mask; also a mask of points to check for
    finiteness only (near a spot's cone edges)."""
    out, vis, edge = [], [], np.zeros(len(P), bool)
    for l in lights:
        c, I, pos = l["color"], l["intensity"], np.array(l["position"])
        if l["type"] == "point":
            out.append(oss.Light(type="point", position=tuple(pos), color=tuple(c), power=4.0 * math.pi * I))
            vis.append(np.ones(len(P)))
        elif l["type"] == "spot":
            axis = unit(pos - np.array(l["target"]))
            cos = unit(pos - P) @ axis
            cone, pen = math.cos(l["angle"]), math.cos(l["angle"] * (1.0 - l["penumbra"]))
            out.append(oss.Light(type="point", position=tuple(pos), color=tuple(c), power=4.0 * math.pi * I))
            vis.append(smoothstep(cone, pen, cos))
            edge |= (np.abs(cos - cone) < SPOT_EDGE) | (np.abs(cos - pen) < SPOT_EDGE)
        else:
            toward = unit(pos - np.array(l["target"]))
            out.append(oss.Light(type="sun", direction=tuple(-toward), color=tuple(c), power=I))
            vis.append(np.ones(len(P)))
    return out, np.stack(vis, axis=1), edge


def sh_irradiance(sh, n):
    """three.js's shGetIrradianceAt (lights_pars_begin): the SH irradiance at unit normals n."""
    sh = np.asarray(sh)
    x, y, z = n[:, 0:1], n[:, 1:2], n[:, 2:3]
    return (sh[0] * 0.886227 + sh[1] * 2.0 * 0.511664 * y + sh[2] * 2.0 * 0.511664 * z
            + sh[3] * 2.0 * 0.511664 * x + sh[4] * 2.0 * 0.429043 * x * y + sh[5] * 2.0 * 0.429043 * y * z
            + sh[6] * (0.743125 * z * z - 0.247708) + sh[7] * 2.0 * 0.429043 * x * z
            + sh[8] * 0.429043 * (x * x - y * y))


def ambient_irradiance(lights, N):
    """The irradiance of three.js's ambient lights at unit normals N (view space = world
    space here: the camera sits at the origin looking down -Z), as lights_fragment_begin
    sums it: AmbientLight colour x intensity; HemisphereLight mix(ground, sky, 0.5 N.d +
    0.5) x intensity, d the unit vector toward its position; LightProbe sh x intensity."""
    E = np.zeros_like(N)
    for l in lights:
        c, I = np.array(l["color"]), l["intensity"]
        if l["type"] == "ambient":
            E = E + c * I
        elif l["type"] == "hemisphere":
            w = 0.5 * (N @ unit(np.array(l["position"])))[:, None] + 0.5
            g = np.array(l["ground"])
            E = E + (g + (c - g) * w) * I
        elif l["type"] == "probe":
            E = E + sh_irradiance(np.array(l["sh"]) * I, N)
    return E


def ambient_reference(model, P, N, T, t):
    """The model's ambient entry (core radiance_ambient) under AMBIENT_LIGHTS: E_front
    three.js's irradiance at N, E_back at -N."""
    N = unit(N)
    return np.asarray(model.radiance_ambient(P, N, T, -P, ambient_irradiance(AMBIENT_LIGHTS, N),
                                             ambient_irradiance(AMBIENT_LIGHTS, -N), thickness=t))


def light_dirs(lights, P):
    dirs = []
    for l in lights:
        pos = np.array(l["position"])
        if l["type"] == "directional":
            dirs.append(np.broadcast_to(unit(pos - np.array(l["target"])), P.shape))
        else:
            dirs.append(unit(pos - P))
    return dirs


def reference(model, mode, P, N, T, t, max_lights=None):
    V = -P
    if mode == "scene":
        used = SCENE_LIGHTS[:max_lights]
        lights, vis, edge = core_lights(used, P)
        ref = np.asarray(model.radiance_lit(P, N, T, V, lights, visibility=vis, thickness=t))
        ref = ref + ambient_reference(model, P, N, T, t)
    elif mode == "exact":
        l = EXACT_LIGHTS[0]
        color = tuple(np.array(l["color"]) * l["intensity"])
        ref = model.radiance(P, N, T, V, tuple(l["position"]), light_color=color, L=LIGHT_L, thickness=t)
        edge = np.zeros(len(P), bool)
        used = [l]
    else:  # exact_dir: the core's point light at P + distance x (toward the light), per point
        l = EXACT_DIR_LIGHTS[0]
        color = tuple(np.array(l["color"]) * l["intensity"])
        toward = unit(np.array(l["position"]) - np.array(l["target"]))
        ref = np.array([model.radiance(P[i], N[i], T[i], V[i], tuple(P[i] + LIGHT_DISTANCE * toward),
                                       light_color=color, L=LIGHT_L, thickness=t[i:i + 1])
                        for i in range(len(P))])
        edge = np.zeros(len(P), bool)
        used = [l]
    grazing = np.abs(np.sum(N * unit(V), axis=1)) < MIN_COS
    for d in light_dirs(used, P):
        grazing |= np.abs(np.sum(N * d, axis=1)) < MIN_COS
    return np.asarray(ref), grazing | edge


def compare(name, got, ref, check_only, rel=TOL_REL, quantile=None):
    """Largest relative error per point (channel-wise, over max(|ref|)) of the
    checked points; all points finite."""
    if not np.all(np.isfinite(got)):
        raise AssertionError(f"{name}: {np.sum(~np.isfinite(got))} non-finite values")
    keep = ~check_only
    scale = np.max(np.abs(ref[keep]), axis=1)
    err = np.max(np.abs(got[keep] - ref[keep]), axis=1)
    rel_err = err / np.maximum(scale, TOL_ABS / TOL_REL)
    bad = err > rel * scale + TOL_ABS
    return rel_err, bad, int(keep.sum())


def read(work, name, w, h):
    a = np.fromfile(os.path.join(work, "out", f"{name}.f32"), dtype=np.float32)
    if a.size != w * h * 4:
        raise AssertionError(f"{name}: {a.size} floats, expected {w * h * 4}")
    return a.reshape(h * w, 4).astype(np.float64)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--oss-glsl", required=True)
    ap.add_argument("--work", required=True, help="a folder for the modules, inputs and read-backs")
    ap.add_argument("--screenshot", help="write the page's picture here (PNG)")
    ap.add_argument("--chromium", default="/usr/bin/chromium")
    ap.add_argument("--blender", default=shutil.which("blender") or "blender")
    args = ap.parse_args()

    web = os.path.join(ROOT, "web")
    node = browser_prerequisites(args.chromium)

    work = os.path.abspath(args.work)
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(os.path.join(work, "modules"))
    t0 = time.time()
    # The head, from the character's source mesh, with Blender's glTF exporter.
    subprocess.run([args.blender, "-b", "--factory-startup", "--python-exit-code", "1", "--python",
                    os.path.join(HERE, "export_head.py"), "--", os.path.join(work, "head.glb")],
                   check=True, stdout=subprocess.DEVNULL)
    t_head = time.time() - t0

    for cid, model, opts, _mode, _o, _st in CASES:
        subprocess.run([args.oss_glsl, "--target", "threejs", "--model", model, "--preset", PRESET, *opts,
                        "-o", os.path.join(work, "modules", f"{cid}.js")], check=True)

    # Scene-lit: three.js's RE_Direct calls the model's per-light entry
    # node_oss_<model>_light (issue 23: three.js evaluates each light once), and
    # the library's own light loop node_oss_<model>_lit (the arrays) is not called.
    for cid, model, _opts, mode, _o, _st in CASES:
        if mode != "scene":
            continue
        with open(os.path.join(work, "modules", f"{cid}.js")) as f:
            text = f.read()
        at = text.index("#define RE_Direct(")
        direct = text[at:text.index("void main()", at)]
        body = text[text.index("void main()", at):]
        if f"node_oss_{model}_light" not in direct or f"node_oss_{model}_lit(" in body or \
                f"node_oss_{model}_lit_" not in body:
            raise SystemExit(f"FAIL: {cid}: RE_Direct does not call node_oss_{model}_light, or main() calls the "
                             "library's light loop")
        at = text.index("#define RE_IndirectDiffuse(")
        if f"node_oss_{model}_ambient" not in text[at:text.index("\n", at)] or "<lights_fragment_end>" not in body:
            raise SystemExit(f"FAIL: {cid}: RE_IndirectDiffuse does not call node_oss_{model}_ambient")

    # What the three.js target refuses: one line on stderr, status 2.
    lib = os.path.join(work, "library.txt")
    with open(lib, "w") as f:
        f.write("--name a --model oss\n")
    for bad in (["--snippet"], ["--ocio-view", "Standard"], ["--library", lib], ["--list-uniforms"]):
        r = subprocess.run([args.oss_glsl, "--target", "threejs", *bad], capture_output=True, text=True)
        if r.returncode != 2 or not r.stderr.startswith("oss-glsl: error: "):
            raise SystemExit(f"FAIL: oss-glsl --target threejs {' '.join(bad)}: status {r.returncode}, {r.stderr!r}")

    rng = np.random.default_rng(11)
    P, N, T, t = make_points(rng)
    n = len(P)
    four = lambda xyz, w: np.concatenate([xyz, w[:, None]], axis=1).astype(np.float32)
    four(P, t).tofile(os.path.join(work, "points_position.f32"))
    four(N, np.zeros(n)).tofile(os.path.join(work, "points_normal.f32"))
    four(T, np.zeros(n)).tofile(os.path.join(work, "points_tangent.f32"))
    # The reference sees the inputs as the GPU does: rounded to float32.
    P32, N32, T32, t32 = (a.astype(np.float32).astype(np.float64) for a in (P, N, T, t))

    config = {
        "points": {"width": POINTS_W, "height": POINTS_H, "position": "points_position.f32",
                   "normal": "points_normal.f32", "tangent": "points_tangent.f32"},
        "raster": {"width": RASTER, "height": RASTER},
        "lights": {"scene": SCENE_LIGHTS + AMBIENT_LIGHTS, "exact": EXACT_LIGHTS + AMBIENT_LIGHTS,
                   "exact_dir": EXACT_DIR_LIGHTS},
        "lambert": {"case": "brdf_scene", "mesh": "sphere", "lights": AMBIENT_LIGHTS,
                    "color": list(oss.BrdfModel(oss.Material(PRESET)).albedo)},
        "meshes": MESHES,
        "cases": [{"id": cid, "module": f"/work/modules/{cid}.js", "mode": mode, "options": o, "set": st,
                   **({"shadow": SHADOW} if cid in SHADOW_CASES else {})}
                  for cid, _m, _opts, mode, o, st in CASES],
        "display": {"cases": ["brdf_scene", "bssrdf_scene", "oss_scene"], "cell": 320, "fov": 40,
                    "centers": {"head": [0.0, 0.0, -1.0], "sphere": [0.0, 0.0, -1.6]},
                    "labels": ["Ward BRDF", "scaled dipole BSSRDF", "OSS"]},
    }
    with open(os.path.join(work, "config.json"), "w") as f:
        json.dump(config, f, indent=1)

    t1 = time.time()
    report = run_page(node, work, args.chromium, 960, 640, args.screenshot)
    t_page = time.time() - t1
    print(f"browser {report['browser']}, three r{report['three']}, {report['unmasked_renderer']}; "
          f"Chromium start {report['chromium_start_s']:.2f} s, page {report['total_ms'] / 1000:.2f} s; "
          f"head {report['meshes']['head']['triangles']:.0f} triangles (export {t_head:.1f} s)")
    assert report["float_targets"], "EXT_color_buffer_float is missing"
    assert not report["errors"], report["errors"]

    failures = []
    gbuf = {m["id"]: (read(work, f"gbuf_{m['id']}_position", RASTER, RASTER),
                      read(work, f"gbuf_{m['id']}_normal", RASTER, RASTER)) for m in MESHES}
    # The sphere's interpolated normals against the analytic sphere's.
    sp, sn = gbuf["sphere"]
    cov = sp[:, 3] > 0.5
    analytic = unit(sp[cov, :3] - np.array(MESHES[0]["center"]))
    nerr = np.max(np.linalg.norm(sn[cov, :3] - analytic, axis=1))
    print(f"sphere: {cov.sum()} pixels, interpolated normal vs analytic: largest |dN| {nerr:.2e} "
          f"(limit {RASTER_NORMAL:g})")
    if not nerr <= RASTER_NORMAL:
        failures.append(f"sphere normals: {nerr:.2e} > {RASTER_NORMAL:g}")

    print(f"{'case':<16} {'points (max rel)':>17} {'sphere p99.9/max':>20} {'head p99.9/max':>20}")
    for cid, model_name, opts, mode, _o, st in CASES:
        rc = report["cases"][cid]
        assert rc["model"] == model_name and rc["mode"] == mode.split("_")[0], rc
        params = {k: v for k, v in rc["parameters"].items() if k in ("alpha_x", "alpha_y", "rho_s")}
        mat = oss.Material(PRESET, **{**params, **st})
        model = oss.make_model(model_name, mat)
        max_lights = int(opts[opts.index("--lights") + 1]) if "--lights" in opts else None
        got = read(work, f"{cid}_points", POINTS_W, POINTS_H)[:, :3]
        ref, check_only = reference(model, mode, P32, N32, T32, t32, max_lights)
        rel_err, bad, checked = compare(cid, got, ref, check_only)
        if bad.any() or checked < 0.8 * n:
            failures.append(f"{cid} points: {bad.sum()} of {checked} beyond {TOL_REL:g} relative "
                            f"(largest {rel_err.max():.2e})")
        row = [f"{rel_err.max():.2e} ({checked})"]
        for m in MESHES:
            gp, gn = gbuf[m["id"]]
            img = read(work, f"{cid}_{m['id']}", RASTER, RASTER)
            cov = gp[:, 3] > 0.5
            if cov.sum() < 1000:
                failures.append(f"{cid} {m['id']}: only {cov.sum()} pixels covered")
                continue
            Pm, Nm = gp[cov, :3], unit(gn[cov, :3])
            zero = np.zeros_like(Pm)
            refm, co = reference(model, mode, Pm, Nm, zero, np.zeros(len(Pm)), max_lights)
            rel_m, bad_m, checked_m = compare(f"{cid} {m['id']}", img[cov, :3], refm, co, rel=RASTER_REL)
            q = np.quantile(rel_m, 0.999)
            row.append(f"{q:.1e}/{rel_m.max():.1e}")
            if not (q <= RASTER_REL and rel_m.max() <= RASTER_MAX_REL):
                failures.append(f"{cid} {m['id']}: 99.9% quantile {q:.2e} (limit {RASTER_REL:g}), "
                                f"largest {rel_m.max():.2e} (limit {RASTER_MAX_REL:g}) over {checked_m} pixels")
            if np.abs(img[~cov, :3]).max() != 0.0:
                failures.append(f"{cid} {m['id']}: light outside the mesh")
            if cid in SHADOW_CASES and m["id"] == SHADOW["mesh"]:
                shadowed = read(work, f"{cid}_{m['id']}_shadowed", RASTER, RASTER)
                lights, vis, edge = core_lights(SCENE_LIGHTS, Pm)
                vis[:, SHADOW["light"]] = 0.0
                refs = np.asarray(model.radiance_lit(Pm, Nm, zero, -Pm, lights, visibility=vis,
                                                     thickness=np.zeros(len(Pm))))
                refs = refs + ambient_reference(model, Pm, Nm, zero, np.zeros(len(Pm)))
                rel_s, bad_s, checked_s = compare(f"{cid} shadowed", shadowed[cov, :3], refs, co, rel=RASTER_REL)
                qs = np.quantile(rel_s, 0.999)
                dimmer = np.mean(shadowed[cov, :3]) / np.mean(img[cov, :3])
                row[-1] += f"; shadowed {qs:.1e}/{rel_s.max():.1e} ({dimmer:.2f}x)"
                if not (qs <= RASTER_REL and rel_s.max() <= RASTER_MAX_REL):
                    failures.append(f"{cid} shadowed sphere: 99.9% quantile {qs:.2e}, largest {rel_s.max():.2e}")
        print(f"{cid:<16} {row[0]:>17} {row[1]:>20} {row[2]:>20}")

    # The units of three.js's ambient irradiance: the BRDF model (albedo / pi E_front under
    # ambient lights) against MeshLambertMaterial of the same colour (irradiance x colour / pi).
    sp, _sn = gbuf["sphere"]
    cov = sp[:, 3] > 0.5
    lam = read(work, "lambert_lambert", RASTER, RASTER)[cov, :3]
    mine = read(work, "lambert_oss", RASTER, RASTER)[cov, :3]
    rel_l, bad_l, checked_l = compare("lambert", mine, lam, np.zeros(len(lam), bool))
    print(f"BRDF under the ambient lights vs MeshLambertMaterial: largest relative difference {rel_l.max():.2e} "
          f"over {checked_l} pixels (limit {TOL_REL:g}); mean {lam.mean():.4f}")
    if bad_l.any() or not lam.mean() > 0.01:
        failures.append(f"BRDF vs MeshLambertMaterial under ambient lights: {bad_l.sum()} pixels beyond "
                        f"{TOL_REL:g} (largest {rel_l.max():.2e}), mean {lam.mean():.4f}")

    # The README's example (web/example/main.js), as written, with its ./skin.js.
    ex = os.path.join(work, "example")
    os.makedirs(ex)
    subprocess.run([args.oss_glsl, "--target", "threejs", "--model", "oss", "--preset", PRESET, "--lights", "8",
                    "-o", os.path.join(ex, "skin.js")], check=True)
    r = subprocess.run([node, os.path.join(web, "run_page.mjs"), "--work", ex, "--chromium", args.chromium,
                        "--page", "example/index.html", "--width", "640", "--height", "480"])
    if r.returncode != 0:
        failures.append(f"the README's example: web/run_page.mjs exited with {r.returncode}")
    else:
        with open(os.path.join(ex, "out", "report.json")) as f:
            lit = json.load(f)["lit"]
        print(f"README example: {100 * lit:.1f}% of its canvas lit (the sphere; at least 10% expected)")
        if not lit >= 0.10:
            failures.append(f"the README's example lit {100 * lit:.1f}% of its canvas")
    print(f"total {time.time() - t0:.1f} s (page and Chromium {t_page:.1f} s)")
    finish(failures)


if __name__ == "__main__":
    main()
