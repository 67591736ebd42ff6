"""Wall time of oss-compare's ways of splitting the demo job over processes,
measured in one run: one Blender process per engine (--jobs 1), two per
engine (--jobs 2: threads of oss-compare, the engines one after the other),
and a Dask LocalCluster of two workers (--scheduler local:2: one Blender per
task, each engine's frames split over the workers, the tasks of both
engines queued together). Each renders the whole job into a fresh folder
(nothing resumed) without the report (the same for all three), one after the
other on this machine. Prints the wall times and their ratios, and the Dask
run's overhead: the cluster's start-up, and per task its own account of
dispatch (submission, or its worker's previous task's end, to its start on
the worker) and return (its end to its result in oss-compare), beside the
Dask run's extra wall time over --jobs 2 per task.

    /usr/bin/python3 bench/compare_dask.py [--oss-compare build/bin/oss-compare] [--out out/bench-dask]
        [--frames 1-120:30] [--resolution 960x540] [--samples 16] [--groundtruth-samples 256]

The defaults are `make demo`'s job (about 7 minutes per run on the 2-core
machine, so about 20 minutes in all); smaller --frames, --resolution and
samples give a quick run.
"""

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import time

MODELS = "brdf,bssrdf,oss,oss-exact,principled,principled-sss,groundtruth"
RUNS = [("one process (--jobs 1)", ["--jobs", "1"]),
        ("--jobs 2", ["--jobs", "2"]),
        ("--scheduler local:2", ["--scheduler", "local:2"])]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--oss-compare", default=os.path.join("build", "bin", "oss-compare"))
    ap.add_argument("--out", default=os.path.join("out", "bench-dask"))
    ap.add_argument("--models", default=MODELS)
    ap.add_argument("--engines", default="eevee,cycles")
    ap.add_argument("--frames", default="1-120:30")
    ap.add_argument("--resolution", default="960x540")
    ap.add_argument("--samples", default="16")
    ap.add_argument("--groundtruth-samples", dest="groundtruth_samples", default="256")
    args = ap.parse_args(argv)
    job = ["--scene", "character", "--models", args.models, "--engines", args.engines, "--frames", args.frames,
           "--resolution", args.resolution, "--samples", args.samples,
           "--groundtruth-samples", args.groundtruth_samples, "--no-report"]
    walls, outputs = [], []
    for k, (label, extra) in enumerate(RUNS):
        out = os.path.join(args.out, f"run{k}")
        shutil.rmtree(out, ignore_errors=True)  # nothing resumed
        print(f"compare_dask: {label} ...", flush=True)
        t0 = time.perf_counter()
        p = subprocess.run([args.oss_compare, *job, "--out", out, *extra], capture_output=True, text=True)
        wall = time.perf_counter() - t0
        if p.returncode != 0:
            sys.exit(f"compare_dask: {label} failed ({p.returncode}):\n{p.stdout[-3000:]}\n{p.stderr[-3000:]}")
        images = int(re.search(r"oss-compare: (\d+) images in", p.stdout).group(1))
        walls.append(wall)
        outputs.append(p.stdout)
    blender = next((json.loads(line)["blender"] for line in open(os.path.join(args.out, "run0", "timings.jsonl"))
                    if '"kind": "setup"' in line), "Blender (unknown)")
    print(f"\n{blender}, the demo job on {os.cpu_count()} cores: models {args.models}, engines {args.engines}, "
          f"frames {args.frames}, {args.resolution}, {args.samples} samples, ground truth "
          f"{args.groundtruth_samples}: {images} images per run")
    one, jobs2, dask = walls
    print(f"{RUNS[0][0]:26s} {one:8.1f} s")
    print(f"{RUNS[1][0]:26s} {jobs2:8.1f} s   one process / --jobs 2 = {one / jobs2:.2f}x")
    print(f"{RUNS[2][0]:26s} {dask:8.1f} s   one process / local:2 = {one / dask:.2f}x, "
          f"--jobs 2 / local:2 = {jobs2 / dask:.2f}x")
    d = outputs[2]
    ready = re.search(r"Dask cluster \S+ ready in ([\d.]+) s", d)
    tasks = re.search(r"overhead per task \((\d+) tasks of ([\d.]+) s on average\): ([\d.]+) ms dispatch \+ "
                      r"([\d.]+) ms return", d)
    if ready and tasks:
        n, task_s, dispatch, back = int(tasks.group(1)), float(tasks.group(2)), float(tasks.group(3)), \
            float(tasks.group(4))
        print(f"Dask: cluster (2 worker processes) ready in {float(ready.group(1)):.2f} s; {n} tasks of "
              f"{task_s:.1f} s on average (one Blender each); scheduling overhead per task {dispatch:.1f} ms "
              f"dispatch + {back:.1f} ms return = {dispatch + back:.1f} ms; the Dask run minus --jobs 2: "
              f"{dask - jobs2:+.1f} s in all, {(dask - jobs2) / n:+.2f} s per task")


if __name__ == "__main__":
    main()
