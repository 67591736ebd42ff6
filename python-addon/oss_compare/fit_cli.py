"""oss-fit: fits the paper's models again to the data of an oss-compare run
made with --fit (its captures in OUT/fit/ and its ground truth in OUT/exr/),
with other training frames, free parameters or point counts, and writes the
preset files (README "Preset files"):

  oss-fit OUT [--models oss,brdf,bssrdf,oss-exact] [--fit-frames 1,61] [--free oss=rho_d,rho_s]
          [--preset skin1] [--max-points 40000] [--out-dir DIR]

Without --out-dir the files go to OUT/fit/<model>-fitted.json, which the
next `oss-compare --fit` run with the same OUT renders (it keeps the fit
files while every fitted image is there; delete the images to render the
new fit). The fit itself is oss.fit (core/include/oss/fit.h). bpy-free."""

import argparse
import glob
import os
import re
import sys

from . import fitting
from . import job as jobs


def parse_args(argv):
    ap = argparse.ArgumentParser(prog="oss-fit", description=__doc__.split("\n\n")[0])
    ap.add_argument("out", help="the output folder of an `oss-compare --fit` run")
    ap.add_argument("--models", default=",".join(jobs.CORE_MODELS),
                    help=f"comma list of {', '.join(jobs.FITTABLE)} (default {', '.join(jobs.CORE_MODELS)}; "
                         f"the -exact rows need captures that name the key light)")
    ap.add_argument("--fit-frames", dest="fit_frames",
                    help="training frames (default every other captured frame from the first); the rest are held out")
    ap.add_argument("--free", action="append", default=[], metavar="MODEL=NAME,...",
                    help="the free parameters of a model (default: the comparison's set, README 'Fitting')")
    ap.add_argument("--preset", default="skin1", help="the starting preset (default skin1)")
    ap.add_argument("--max-points", dest="max_points", type=int, default=fitting.MAX_POINTS,
                    help=f"pixels per frame (default {fitting.MAX_POINTS})")
    ap.add_argument("--out-dir", dest="out_dir", help="where to write the preset files (default OUT/fit)")
    return ap.parse_args(argv)


def _frames(out):
    found = sorted(int(m.group(1)) for p in glob.glob(os.path.join(out, "fit", "capture_*.npz"))
                   if (m := re.search(r"capture_([0-9]+)\.npz$", p)))
    if not found:
        raise fitting.FitError(f"'{out}' has no captures (fit/capture_FRAME.npz): expected the output folder of "
                               f"an `oss-compare --fit` run")
    return found


def main(argv=None):
    args = parse_args(sys.argv[1:] if argv is None else argv)
    try:
        models = [m.strip() for m in args.models.split(",") if m.strip()]
        bad = [m for m in models if m not in jobs.FITTABLE]
        if bad or not models:
            raise fitting.FitError(f"--models: unknown model '{bad[0] if bad else ''}': expected "
                                   f"{', '.join(jobs.FITTABLE)}")
        free = {}
        for item in args.free:
            model, _, names = item.partition("=")
            if model not in models or not names:
                raise fitting.FitError(f"--free '{item}': expected MODEL=NAME,... with MODEL one of {', '.join(models)}")
            free[model] = [n.strip() for n in names.split(",") if n.strip()]
        if args.max_points < 1:
            raise fitting.FitError(f"--max-points {args.max_points}: expected a count >= 1")
        frames = _frames(args.out)
        train = jobs.parse_frames(args.fit_frames, "") if args.fit_frames else None
        train, held = fitting.split_frames(frames, list(train) if train else None)
        job = jobs.Job(out=args.out, frames=tuple(frames), preset=args.preset)
        rows = fitting.fit_rows(job, models, train, held,
                                lambda f: job.image_path("cycles", "groundtruth", f), free=free,
                                max_points=args.max_points, out_dir=args.out_dir,
                                log=lambda line: print(line, flush=True))
    except (fitting.FitError, jobs.JobError, ValueError, RuntimeError) as exc:
        print(f"oss-fit: error: {exc}", file=sys.stderr)
        return 2
    for row, r in rows.items():
        print(f"oss-fit: wrote {r['file']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
