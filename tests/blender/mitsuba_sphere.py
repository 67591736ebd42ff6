"""The eta 1.3 test sphere's renders that the reference's test (c)
(tests/blender/test_groundtruth.py) and the Mitsuba cross-check
(tests/batch/test_mitsuba_crosscheck.py) both read, rendered once
(test_groundtruth.write_sphere_renders): its Cycles reference and plain path
tracing over seeds, and its Mitsuba description (oss_compare.mitsuba_export).
CTest runs it as the fixture blender.sphere_renders.

  blender -b --factory-startup --python-exit-code 1 --python mitsuba_sphere.py -- OUT [--plain-spp N]
writes OUT/scene.json, OUT/mesh0.obj, OUT/reference-SEED.exr, OUT/plain-SEED.exr
(Cycles' plain path tracing, oss_compare.worker.plain_path_tracing, at N
samples: 1536 by default, what the Mitsuba cross-check needs; at least 512,
what (c) needs) and, last, OUT/renders.json (the seeds, samples and Blender
version)."""

import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import test_groundtruth as tg  # noqa: E402  (the reference's own test scene)


def main():
    import argparse
    ap = argparse.ArgumentParser(prog="mitsuba_sphere.py")
    ap.add_argument("out")
    ap.add_argument("--plain-spp", type=int, default=tg.SHARED_PLAIN_SPP)
    args = ap.parse_args(sys.argv[sys.argv.index("--") + 1:])
    if args.plain_spp < tg.SHARED_PLAIN_SPP_MIN:
        ap.error(f"--plain-spp {args.plain_spp}: expected an integer >= {tg.SHARED_PLAIN_SPP_MIN}")
    out = args.out
    os.makedirs(out, exist_ok=True)
    for name in os.listdir(out):  # nothing of an earlier run is read as this one's
        if name == "renders.json" or name.endswith(".exr"):
            os.remove(os.path.join(out, name))
    record = tg.write_sphere_renders(out, args.plain_spp)
    print(f"mitsuba_sphere: {record['seeds']} seeds of the reference at {record['reference_spp']} samples and of "
          f"plain path tracing at {record['plain_spp']} into {out}")
    sys.stdout.flush()
    os._exit(0)


main()
