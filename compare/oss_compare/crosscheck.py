"""The cross-check of the Cycles reference with an independent renderer,
Mitsuba 3 (oss_compare.mitsuba_render): one frame of the job's scene,
rendered by both from the same description (oss_compare.mitsuba_export:
the evaluated meshes, the camera, a smooth dielectric around the
homogeneous medium, the point lights as sphere emitters). Region means over
the object (the reference's alpha 1) and its two halves (image columns),
each over independent seeds (mean +- the error of the mean), their ratio,
and the difference image. bpy-free: Blender renders the reference
(crosscheck_blender.py), Mitsuba runs in the Python that has it
(mitsuba_python()).

Mitsuba traces the medium plainly: it finds a light only by paths that
leave the medium and hit it, so the cross-check gives every point light a
radius of LIGHT_FRACTION of its distance to the meshes' centre in both
renderers (a light of 2% takes more samples than a report affords).

  OUT/mitsuba/scene.json, mesh*.obj      the description
  OUT/mitsuba/reference-SEED.exr         Cycles, the reference's material and settings
  OUT/mitsuba/plain-SEED.exr             Cycles' plain path tracing (plain_samples > 0)
  OUT/mitsuba/mitsuba-SEED.exr           Mitsuba
  OUT/mitsuba/crosscheck.json            the settings, versions, region means and ratios
  OUT/mitsuba/difference.png             0.5 + 4 (Mitsuba - Cycles), per channel
"""

import contextlib
import json
import math
import os
import subprocess
import sys

import numpy as np

from . import images, metrics

HERE = os.path.dirname(os.path.abspath(__file__))
# Each point light's radius in the cross-check, relative to its distance to
# the centre of the meshes' bounding box: at 1/10, Blender 3.4's point light
# (a disc facing the shading point) and Mitsuba's sphere subtend solid angles
# within 1.3% of each other; Blender 4.x's point light is a sphere.
LIGHT_FRACTION = 0.1
SEEDS = 4
CYCLES_SAMPLES = 256  # per seed at most (oss-compare: fewer where --mitsuba-samples is fewer)
MAX_WIDTH = 96        # the frame is scaled down to this width at most
TOLERANCE = 0.05      # |ratio - 1| within this, plus 3 sigma, on the object
NOISY = 0.05          # a ratio's error above this makes the verdict "inconclusive"
REGIONS = ("object", "left half", "right half")
BLENDER_ERROR = "oss-crosscheck: error:"  # crosscheck_blender.ERROR
NAMES = {"cycles": "Cycles reference", "mitsuba": "Mitsuba", "plain": "Cycles plain path tracing"}


class CrossCheckError(RuntimeError):
    """The cross-check could not run (no Mitsuba, a Blender failure); the message says why, in one line."""


def folder(out):
    return os.path.join(out, "mitsuba")


def size(resolution):
    """The cross-check's resolution: the job's, scaled to MAX_WIDTH wide at most."""
    w, h = resolution
    if w <= MAX_WIDTH:
        return w, h
    return MAX_WIDTH, max(8, round(h * MAX_WIDTH / w))


def mitsuba_python():
    """The Python that imports mitsuba: $OSS_MITSUBA_PYTHON, else the source
    tree's .venv (make deps), else this one."""
    env = os.environ.get("OSS_MITSUBA_PYTHON")
    if env:
        return env
    venv = os.path.join(os.path.dirname(os.path.dirname(HERE)), ".venv", "bin", "python")
    return venv if os.path.isfile(venv) else sys.executable


def _regions(px, obj):
    """Means over the object, its left half and its right half (image columns)."""
    rgb = px[..., :3].mean(axis=2)
    cols = np.nonzero(obj.any(axis=0))[0]
    middle = (cols.min() + cols.max()) // 2 if cols.size else rgb.shape[1] // 2
    left, right = obj.copy(), obj.copy()
    left[:, middle:] = False
    right[:, :middle] = False
    return np.array([rgb[m].mean() if m.any() else 0.0 for m in (obj, left, right)])


def _stats(values):
    v = np.asarray(values, dtype=np.float64)
    return v.mean(axis=0), v.std(axis=0, ddof=1) / math.sqrt(len(v))


def compare(renders):
    """renders: {"cycles": [RGBA per seed], "mitsuba": [...], optionally
    "plain": [...]}. Region means and ratios: Mitsuba against the reference
    ("ratio"); with "plain", the reference's bending bias ("plain/cycles")
    and the two plain path tracers against each other ("mitsuba/plain")."""
    obj = metrics.object_mask(np.mean(renders["cycles"], axis=0))
    if not obj.any():
        raise CrossCheckError("the reference's frame shows no object (no pixel of alpha 1)")
    stats = {k: _stats([_regions(p, obj) for p in v]) for k, v in renders.items()}
    pairs = [("mitsuba", "cycles")] + ([("plain", "cycles"), ("mitsuba", "plain")] if "plain" in stats else [])
    regions = {}
    for k, name in enumerate(REGIONS):
        region = regions[name] = {r: [float(stats[r][0][k]), float(stats[r][1][k])] for r in stats}
        for a, b in pairs:
            (ma, ea), (mb, eb) = region[a], region[b]
            ratio = ma / mb if mb else float("nan")
            error = ratio * math.hypot(ea / ma if ma else 0.0, eb / mb) if mb else float("nan")
            key = "ratio" if (a, b) == ("mitsuba", "cycles") else f"{a}/{b}"
            region[key], region[key + "_error"] = ratio, error
    return regions


def agrees(result):
    """Mitsuba's object mean within TOLERANCE of the reference's, plus 3 sigma."""
    obj = result["regions"]["object"]
    return abs(obj["ratio"] - 1.0) <= TOLERANCE + 3.0 * obj["ratio_error"]


def verdict(result):
    """"agrees" (agrees()), "disagrees", or "inconclusive" where the ratio's
    error exceeds NOISY (3 sigma could not tell a 20% error: an object the
    lights hardly reach, too few samples) or Mitsuba found no light at all."""
    obj = result["regions"]["object"]
    if not obj["mitsuba"][0] > 0.0 or not obj["ratio_error"] <= NOISY:
        return "inconclusive"
    return "agrees" if agrees(result) else "disagrees"


def lines(result):
    """The printed lines of a result, one per region and pair."""
    out = []
    for name, region in result["regions"].items():
        for key in [k for k in region if k == "ratio" or ("/" in k and not k.endswith("_error"))]:
            a, b = ("mitsuba", "cycles") if key == "ratio" else key.split("/")
            (ma, ea), (mb, eb) = region[a], region[b]
            out.append(f"{result['scene']} frame {result['frame']} {name}: {NAMES[a]} {ma:.6f} +- {ea:.6f}, "
                       f"{NAMES[b]} {mb:.6f} +- {eb:.6f}: ratio {region[key]:.4f} +- {region[key + '_error']:.4f}")
    return out


def _run(cmd, what, env=None):
    proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env)
    if proc.returncode != 0:
        tail = [ln for ln in proc.stdout.splitlines() if ln.strip()]
        said = [ln[len(BLENDER_ERROR):].strip() for ln in tail if ln.startswith(BLENDER_ERROR)]
        why = said[-1] if said else tail[-1] if tail else "no output"
        raise CrossCheckError(f"{what} failed (exit {proc.returncode}): {why}")
    return proc.stdout


def signature(plan, frame, mitsuba_samples):
    """What a cross-check's images depend on in the job: a result whose
    "job" is this one is kept by a rerun."""
    from .refcache import scene_digest
    return {"scene": plan["scene"], "scene_digest": scene_digest(plan["scene"], plan["scenes_dir"]),
            "preset": plan["preset"], "camera": plan["camera"], "frame": frame,
            "resolution": list(size(plan["resolution"])), "mitsuba_samples": mitsuba_samples,
            "reference": plan.get("reference", "shadow-rays")}


def run(plan, blender, frame, out, mitsuba_samples, seeds=SEEDS, cycles_samples=CYCLES_SAMPLES, plain_samples=0,
        light_fraction=LIGHT_FRACTION, light_radius=None, resolution=None, python=None):
    """Renders the cross-check of `frame` into `out` and returns its result
    (also written to out/crosscheck.json). plan: the job's dict with
    addon_dir and scenes_dir (the worker's plan, without images);
    light_radius, when given, replaces light_fraction by one radius for
    every point light; resolution (WIDTH, HEIGHT), when given, replaces
    the job's scaled down (size()). Raises CrossCheckError."""
    os.makedirs(out, exist_ok=True)
    resolution = tuple(resolution) if resolution else size(plan["resolution"])
    spec = {"plan": plan | {"resolution": list(resolution), "frames": [frame]}, "frame": frame, "out": out,
            "samples": cycles_samples, "seeds": seeds, "plain_samples": plain_samples,
            "light_fraction": light_fraction, "light_radius": light_radius}
    spec_path = os.path.join(out, "crosscheck-plan.json")
    with open(spec_path, "w") as f:
        json.dump(spec, f)
    # Blender's and Mitsuba's Pythons find this package, the add-on and the
    # native module where this one found them (as oss-compare's workers do).
    from oss_material.native import load as native
    from .runner import ADDON_DIR
    path = os.pathsep.join(dict.fromkeys(filter(None, [os.path.dirname(HERE), ADDON_DIR,
                                                       os.path.dirname(os.path.abspath(native().__file__)),
                                                       os.environ.get("PYTHONPATH")])))
    env = dict(os.environ, PYTHONPATH=path)
    try:
        _run([blender, "-b", "--factory-startup", "--python-use-system-env", "--python-exit-code", "1",
              "--python", os.path.join(HERE, "crosscheck_blender.py"), "--", spec_path], "Blender's half", env)
    finally:
        os.remove(spec_path)
    python = python or mitsuba_python()
    version = _run([python, "-m", "oss_compare.mitsuba_render", out, str(mitsuba_samples), str(seeds)],
                   f"Mitsuba ({python})", env).strip().splitlines()[-1].split()
    renders = {"cycles": [images.load(os.path.join(out, f"reference-{s}.exr")) for s in range(1, seeds + 1)],
               "mitsuba": [images.load(os.path.join(out, f"mitsuba-{s}.exr")) for s in range(1, seeds + 1)]}
    if plain_samples > 0:
        renders["plain"] = [images.load(os.path.join(out, f"plain-{s}.exr")) for s in range(1, seeds + 1)]
    with open(os.path.join(out, "scene.json")) as f:
        lights = [{"name": x["name"], "radius": x["radius"]} for x in json.load(f)["lights"]]
    result = {"job": signature(plan, frame, mitsuba_samples), "scene": os.path.basename(plan["scene"]),
              "frame": frame, "resolution": list(resolution), "reference": plan.get("reference", "shadow-rays"),
              "lights": lights, "mitsuba": {"version": version[0], "variant": version[1],
                                            "integrator": "volpathmis", "samples": mitsuba_samples},
              "cycles_samples": cycles_samples, "plain_samples": plain_samples, "seeds": seeds,
              "tolerance": TOLERANCE, "regions": compare(renders)}
    result["verdict"] = verdict(result)
    result["agrees"] = result["verdict"] == "agrees"
    diff = np.mean(renders["mitsuba"], axis=0) - np.mean(renders["cycles"], axis=0)
    images.write_png(os.path.join(out, "difference.png"), np.clip(0.5 + 4.0 * diff[..., :3], 0.0, 1.0))
    images.write_text(os.path.join(out, "crosscheck.json"), json.dumps(result, indent=1))
    return result


def load(out):
    """The cross-check's result in out (the report's folder()), or None."""
    try:
        with open(os.path.join(out, "crosscheck.json")) as f:
            result = json.load(f)
    except (OSError, ValueError):
        return None
    return result if isinstance(result, dict) and "regions" in result else None


def report_record(out):
    """The report's record of the cross-check in the run folder `out`: the
    result with its difference image's path relative to `out`, or
    {"failed": why} when it failed or did not run."""
    base = folder(out)
    result = load(base)
    if result is not None:
        return result | {"difference": os.path.relpath(os.path.join(base, "difference.png"), out)}
    try:
        with open(os.path.join(base, "failed.txt")) as f:
            return {"failed": f.read(4096).strip() or "no reason recorded"}
    except OSError:
        return {"failed": "no result in " + base}


def for_job(job, blender, addon_dir, scenes_dir):
    """oss-compare's cross-check of job.mitsuba_frame into OUT/mitsuba, kept
    while its signature is the job's; prints its lines and verdict. A
    failure is one printed line, written to OUT/mitsuba/failed.txt for the
    report (report_record); the run goes on."""
    base = folder(job.out)
    plan = job.to_dict() | {"addon_dir": addon_dir, "scenes_dir": scenes_dir}
    done = load(base)
    if done and done.get("job") == signature(plan, job.mitsuba_frame, job.mitsuba_samples):
        return done
    # Cycles' reference takes the Mitsuba samples up to CYCLES_SAMPLES: its
    # shadow rays reach the lights from every scattering event, so at equal
    # samples its error is the smaller (make demo's bunny, frame 41, 256
    # samples: +- 0.28% of its mean against Mitsuba's +- 0.61%).
    cycles_samples = min(CYCLES_SAMPLES, job.mitsuba_samples)
    print(f"oss-compare: the Mitsuba cross-check of frame {job.mitsuba_frame} ({SEEDS} seeds of "
          f"{job.mitsuba_samples} samples, the Cycles reference's of {cycles_samples})", flush=True)
    failed = os.path.join(base, "failed.txt")
    try:
        result = run(plan, blender, job.mitsuba_frame, base, job.mitsuba_samples, cycles_samples=cycles_samples)
    except (CrossCheckError, OSError, RuntimeError, ValueError) as exc:
        why = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        print(f"oss-compare: the Mitsuba cross-check failed: {why}", file=sys.stderr, flush=True)
        with contextlib.suppress(OSError):  # a result of other settings is no longer this run's
            os.remove(os.path.join(base, "crosscheck.json"))
        images.write_text(failed, f"{why}\n")
        return None
    with contextlib.suppress(FileNotFoundError):
        os.remove(failed)
    for line in lines(result):
        print(f"oss-compare: {line}")
    print(f"oss-compare: the Mitsuba cross-check: {result['verdict']}", flush=True)
    return result
