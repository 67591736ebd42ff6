"""Blender's half of the Mitsuba cross-check (tests/batch/test_mitsuba_crosscheck.py):
the reference's test sphere (test_groundtruth._sphere_scene, eta 1.3), its
Cycles reference and plain path tracing over seeds, and its Mitsuba
description (oss_compare.mitsuba_export).

  blender -b --factory-startup --python-exit-code 1 --python mitsuba_sphere.py -- OUT SEEDS SPP PLAIN_SPP
writes OUT/scene.json, OUT/mesh0.obj, OUT/reference-SEED.exr and (Cycles' plain
path tracing, oss_compare.worker.plain_path_tracing, at PLAIN_SPP) OUT/plain-SEED.exr,
seeds 1 to SEEDS."""

import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import test_groundtruth as tg  # noqa: E402  (the reference's own test scene)
from oss_compare import mitsuba_export, worker  # noqa: E402


def main():
    out, seeds, spp, plain_spp = sys.argv[sys.argv.index("--") + 1:][:4]
    seeds, spp, plain_spp = int(seeds), int(spp), int(plain_spp)
    scene, mat = tg._sphere_scene(world=0.0, eta=1.3)
    sphere = next(o for o in scene.objects if o.type == "MESH")
    mitsuba_export.export(scene, [sphere], tg.sphere_optics(1.3), tg.SPHERE_MM_PER_UNIT, out)
    mitsuba_export.render_references(scene, out, seeds, spp)
    worker.plain_path_tracing(scene, mat)
    mitsuba_export.render_references(scene, out, seeds, plain_spp, prefix="plain")
    sys.stdout.flush()
    os._exit(0)


main()
