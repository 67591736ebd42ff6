"""A stand-in for Blender in oss-compare's tests that need no render: it
answers `--version` and, given a worker plan (the last argument, as
runner.Worker passes it), writes each planned image (a constant RGBA EXR of
the job's resolution; a ground truth's two halves too) and reports it with
the worker protocol's OSS_START and OSS_IMAGE lines (worker.py). Each image
it renders is appended to $FAKE_BLENDER_LOG as 'ENGINE MODEL FRAME'."""

import json
import os
import sys

import numpy as np
import OpenImageIO as oiio

VERSION = "Blender 3.4.1 (fake: tests/batch/fake_blender.py)"


def write_exr(path, width, height, value):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    tmp = os.path.join(os.path.dirname(path), f".{os.path.basename(path)}.tmp-{os.getpid()}")
    pixels = np.full((height, width, 4), value, dtype=np.float32)
    pixels[..., 3] = 1.0
    out = oiio.ImageOutput.create("exr")
    out.open(tmp, oiio.ImageSpec(width, height, 4, oiio.FLOAT))
    out.write_image(pixels)
    out.close()
    os.replace(tmp, path)


def halves(path):  # oss_compare.job.halves_paths
    folder, name = os.path.split(path)
    return [os.path.join(folder, "halves", name.replace(".exr", f"_{h}.exr")) for h in "ab"]


def main(argv):
    if "--version" in argv:
        print(VERSION)
        return 0
    with open(argv[-1]) as f:
        plan = json.load(f)
    width, height = plan["resolution"]
    for engine, model, frame, path in plan["images"]:
        print("OSS_START " + json.dumps({"engine": engine, "model": model, "frame": frame}), flush=True)
        write_exr(path, width, height, 0.25 + 0.001 * frame)
        if model == "groundtruth":
            for i, half in enumerate(halves(path)):
                write_exr(half, width, height, 0.2 + 0.1 * i)
        if os.environ.get("FAKE_BLENDER_LOG"):
            with open(os.environ["FAKE_BLENDER_LOG"], "a") as f:
                f.write(f"{engine} {model} {frame}\n")
        print("OSS_IMAGE " + json.dumps({"engine": engine, "model": model, "frame": frame, "status": "ok",
                                         "seconds": 0.5, "compile_seconds": 0.0, "peak_mb": 1.0, "path": path}),
              flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
