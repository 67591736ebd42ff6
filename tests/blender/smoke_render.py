"""Smoke test for one Blender (the host's 3.4 or a chroot's 4.3 / 5.2): imports
the native module `oss` and the add-on, registers it, assigns the OSS material
(model oss, preset skin1) to a sphere and renders 32x24 with Cycles (1 sample)
and EEVEE (1 sample), printing pixel statistics. Exits non-zero on any failure.

  PYTHONPATH=<repo>/python-addon:<build>/plugin \\
  blender -b --factory-startup --python-use-system-env --python-exit-code 1 \\
          --python tests/blender/smoke_render.py [-- --engines cycles,eevee --out DIR --plain]
"""

import argparse
import math
import os
import sys
import tempfile
import traceback

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))  # scene_util (Blender's --python adds no folder)
WIDTH, HEIGHT = 32, 24


def eevee_engine():
    """EEVEE's engine id in this Blender (oss_material.compat: every version
    difference lives there), checked against the engines Blender lists."""
    from oss_material import compat
    known = {e.identifier for e in bpy.types.RenderSettings.bl_rna.properties["engine"].enum_items}
    if compat.EEVEE not in known:
        raise RuntimeError(f"{compat.blender_name()} has no engine {compat.EEVEE}; engines: {sorted(known)}")
    return compat.EEVEE


def build_scene():
    import scene_util as su  # the Blender tests' scene helpers, beside this file
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    sphere = su.smooth_sphere("Sphere", segments=32, ring_count=16, radius=1.0, location=(0.0, 0.0, 0.0))
    su.key_light(scene, (2.0, -2.0, 3.0))
    su.camera(scene, (0.0, -5.0, 0.0), (math.pi / 2, 0.0, 0.0))
    from oss_material import compat
    scene.world = compat.new_world("World", (0.0, 0.0, 0.0))
    r = scene.render
    r.resolution_x, r.resolution_y, r.resolution_percentage = WIDTH, HEIGHT, 100
    compat.set_exr(r.image_settings)
    scene.view_settings.view_transform = "Standard"
    return scene, sphere


def assign(sphere):
    bpy.ops.object.select_all(action="DESELECT")
    sphere.select_set(True)
    bpy.context.view_layer.objects.active = sphere
    result = bpy.ops.oss.assign_material(model="oss", preset="skin1")
    if result != {"FINISHED"}:
        raise RuntimeError(f"bpy.ops.oss.assign_material(model='oss', preset='skin1') returned {result}")
    from oss_material import material
    mat = sphere.active_material
    if mat is None or material.find_node(mat) is None:
        raise RuntimeError("the sphere's active material has no OSS group node after assign_material")
    return mat


def plain_material(sphere):
    from oss_material import compat
    mat = bpy.data.materials.new("Plain")
    compat.enable_nodes(mat)
    sphere.data.materials.append(mat)
    return mat


def render(scene, engine, path):
    scene.render.engine = engine
    if engine == "CYCLES":
        scene.cycles.device = "CPU"
        scene.cycles.samples = 1
        scene.cycles.use_denoising = False
    else:
        scene.eevee.taa_render_samples = 1
        from oss_material import compat
        compat.eevee_uniform_world_probe(scene)
    scene.render.filepath = path
    bpy.ops.render.render(write_still=True)
    if not os.path.isfile(path):
        raise RuntimeError(f"{engine}: no image written to {path}")
    img = bpy.data.images.load(path)
    try:
        w, h = img.size
        if (w, h) != (WIDTH, HEIGHT):
            raise RuntimeError(f"{engine}: image is {w}x{h}, expected {WIDTH}x{HEIGHT}")
        px = [0.0] * (w * h * 4)
        img.pixels.foreach_get(px)
    finally:
        bpy.data.images.remove(img)
    return w, h, px


def stats(engine, w, h, px):
    """Prints the statistics and returns the problems found."""
    problems = []
    nonfinite = sum(1 for v in px if not math.isfinite(v))
    rgb = [[px[4 * i + c] for i in range(w * h)] for c in range(3)]
    finite = [[v for v in ch if math.isfinite(v)] for ch in rgb]
    mean = [sum(ch) / max(len(ch), 1) for ch in finite]
    lo = [min(ch, default=float("nan")) for ch in finite]
    hi = [max(ch, default=float("nan")) for ch in finite]
    ci = 4 * ((h // 2) * w + w // 2)  # the sphere's middle
    center = px[ci:ci + 3]
    lit = sum(1 for i in range(w * h) if max(px[4 * i:4 * i + 3]) > 1e-3)
    fmt = lambda v: "(" + ", ".join(f"{x:.4f}" for x in v) + ")"  # noqa: E731
    print(f"smoke: {engine:<18} {w}x{h} mean={fmt(mean)} min={fmt(lo)} max={fmt(hi)} "
          f"center={fmt(center)} lit_pixels={lit}/{w * h} nonfinite={nonfinite}", flush=True)
    if nonfinite:
        problems.append(f"{engine}: {nonfinite} non-finite values")
    if lit == 0 or max(center) <= 1e-3:
        problems.append(f"{engine}: the sphere is black (center {fmt(center)})")
    # Blender's pink: a shader that failed to compile or a missing texture.
    if center[0] > 0.9 and center[1] < 0.1 and center[2] > 0.9:
        problems.append(f"{engine}: the sphere is magenta (a shader error)")
    return problems


def main():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    ap = argparse.ArgumentParser(prog="smoke_render.py")
    ap.add_argument("--engines", default="cycles,eevee", help="comma-separated: cycles, eevee")
    ap.add_argument("--out", help="directory for the EXRs (default: a temporary one)")
    ap.add_argument("--plain", action="store_true",
                    help="render a Principled BSDF sphere instead of the OSS material (checks the "
                         "engines apart from the add-on; the add-on is still imported and registered)")
    args = ap.parse_args(argv)

    print(f"smoke: Blender {bpy.app.version_string}, Python {sys.version.split()[0]}, "
          f"background={bpy.app.background}", flush=True)
    import oss
    print(f"smoke: oss from {oss.__file__}; models {', '.join(oss.MODELS)}", flush=True)
    import oss_material
    print(f"smoke: oss_material from {oss_material.__file__}", flush=True)

    scene, sphere = build_scene()
    oss_material.register()
    try:
        mat = plain_material(sphere) if args.plain else assign(sphere)
        print(f"smoke: assigned material '{mat.name}' to '{sphere.name}'", flush=True)
        out = args.out or tempfile.mkdtemp(prefix="oss-smoke-")
        os.makedirs(out, exist_ok=True)
        problems = []
        for name in [e.strip() for e in args.engines.split(",") if e.strip()]:
            engine = {"cycles": "CYCLES", "eevee": None}.get(name, "?")
            if engine == "?":
                raise SystemExit(f"smoke: unknown engine '{name}' (cycles, eevee)")
            engine = engine or eevee_engine()
            problems += stats(engine, *render(scene, engine, os.path.join(out, f"smoke_{name}.exr")))
    finally:
        oss_material.unregister()
    for p in problems:
        print(f"smoke: FAIL {p}", flush=True)
    if problems:
        raise RuntimeError(f"{len(problems)} problem(s)")
    print("smoke: OK", flush=True)


if __name__ == "__main__":
    try:
        main()
        code = 0
    except SystemExit as exc:
        print(exc, flush=True)
        code = 2
    except BaseException:  # noqa: BLE001 -- any failure must give a non-zero exit
        traceback.print_exc()
        print("smoke: FAILED", flush=True)
        code = 1
    sys.stdout.flush()
    sys.stderr.flush()
    # Blender ignores SystemExit from --python and exits 0 on errors without
    # --python-exit-code; os._exit keeps the status either way.
    os._exit(code)
