"""Blender's half of oss_compare.crosscheck: the job's scene at one frame
with its ground truth (oss_compare.worker's material and settings, by the
job's reference method), every
point light given the cross-check's radius, the Mitsuba description
(oss_compare.mitsuba_export) and the Cycles reference over seeds; with
plain_samples, also Cycles' plain path tracing of the same medium
(worker.plain_path_tracing).

  blender -b --factory-startup --python-use-system-env --python-exit-code 1 \\
    --python crosscheck_blender.py -- SPEC.json

SPEC.json: {plan (the worker's plan without images), frame, out, samples,
seeds, plain_samples, light_fraction, light_radius (or null)}."""

import json
import os
import sys

ERROR = "oss-crosscheck: error:"  # the line oss_compare.crosscheck reports when this script fails


def _light_radii(scene, meshes, fraction, radius):
    """Every point light's radius: `radius` (negative: the scene's own), or
    `fraction` of its distance to the centre of the meshes' bounding box
    (world space)."""
    if radius is not None and radius < 0.0:
        return
    from mathutils import Vector
    corners = [obj.matrix_world @ Vector(c) for obj in meshes for c in obj.bound_box]
    centre = sum(corners, Vector()) / len(corners)
    for obj in scene.objects:
        if obj.type == "LIGHT" and obj.data.type == "POINT":
            distance = (obj.matrix_world.translation - centre).length
            obj.data.shadow_soft_size = radius if radius else fraction * distance


def main():
    with open(sys.argv[sys.argv.index("--") + 1]) as f:
        spec = json.load(f)
    plan = spec["plan"]
    # This package's folder (Blender runs this file by its path), the add-on's and the scenes'.
    sys.path[:0] = [os.path.dirname(os.path.dirname(os.path.abspath(__file__))), plan["addon_dir"],
                    plan["scenes_dir"]]
    import character
    from oss_compare import mitsuba_export, row_materials, worker
    from oss_material import compat
    from oss_material.native import load
    worker.compat = compat
    native = load()
    objs = worker._load_scene(plan, character)
    scene = objs["scene"]
    scene.frame_set(spec["frame"])
    _light_radii(scene, objs["meshes"], spec["light_fraction"], spec["light_radius"])
    compat.set_exr(scene.render.image_settings)
    scene.render.image_settings.color_mode = "RGBA"
    mm_per_unit = character.MM_PER_UNIT  # as the worker's (row_materials.Materials)
    reference = plan.get("reference", "shadow-rays")  # the job's method (job.REFERENCES)
    mats = row_materials.Materials(native, plan["preset"] or objs["preset"], objs["light"], mm_per_unit,
                            objs["light_radius"], None, reference=reference)
    truth = mats.get("groundtruth")
    for obj in objs["meshes"]:
        obj.data.materials.clear()
        obj.data.materials.append(truth)
    worker._configure(scene, compat.CYCLES, "groundtruth",
                      {"groundtruth_samples": spec["samples"], "samples": 1, "reference": reference})
    mitsuba_export.export(scene, objs["meshes"], mats.optics, mm_per_unit, spec["out"])
    mitsuba_export.render_references(scene, spec["out"], spec["seeds"], spec["samples"])
    if spec["plain_samples"] > 0:
        worker.plain_path_tracing(scene, truth)
        mitsuba_export.render_references(scene, spec["out"], spec["seeds"], spec["plain_samples"], prefix="plain")


try:
    main()
except Exception as exc:  # one line for oss_compare.crosscheck (a light it cannot export, a scene error)
    print(f"{ERROR} {type(exc).__name__}: {str(exc).strip().splitlines()[0] if str(exc).strip() else ''}")
    sys.stdout.flush()
    os._exit(3)
sys.stdout.flush()
os._exit(0)
