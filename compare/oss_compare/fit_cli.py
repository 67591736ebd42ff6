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

import glob
import os
import re
import sys

from . import capture, files, fitting, options
from . import job as jobs

# What each option expects, for the error of an empty value.
EXPECTED = {"out": "the output folder of an `oss-compare --fit` run",
            "models": "a comma list of " + ", ".join(jobs.FITTABLE),
            "fit_frames": "a list of the run's frames, like 1,61",
            "free": "MODEL=NAME,...",
            "preset": "a preset name (leave the option out for skin1)",
            "out_dir": "a folder for the preset files (leave the option out for OUT/fit)"}


def parse_args(argv):
    ap = options.Parser(prog="oss-fit", description=__doc__.split("\n\n")[0])
    ap.add_argument("out", help="the output folder of an `oss-compare --fit` run")
    ap.add_argument("--models", default=",".join(jobs.CORE_MODELS),
                    help=f"comma list of {', '.join(jobs.FITTABLE)} (default {', '.join(jobs.CORE_MODELS)}; "
                         f"the -exact rows need captures that name the key light)")
    ap.add_argument("--fit-frames", dest="fit_frames",
                    help="training frames (default every other frame of the run from the first); the rest are "
                         "held out; each needs its capture")
    ap.add_argument("--free", action="append", default=[], metavar="MODEL=NAME,...",
                    help="the free parameters of a model (default: the comparison's set, README 'Fitting')")
    ap.add_argument("--preset", default="skin1", help="the starting preset (default skin1)")
    ap.add_argument("--max-points", dest="max_points", type=int, default=fitting.MAX_POINTS,
                    help=f"pixels per frame (default {fitting.MAX_POINTS})")
    ap.add_argument("--out-dir", dest="out_dir", help="where to write the preset files (default OUT/fit)")
    args = ap.parse_args(argv)
    empty = options.empty_option(ap, args, EXPECTED)
    if empty:
        ap.error(empty)
    return args


def _numbers(pattern, regex):
    return {int(m.group(1)) for p in glob.glob(pattern) if (m := re.search(regex, p))}


def _frames(out):
    """(frames, captured): the run's frames (each with a capture or a ground
    truth in OUT/exr) and those with a capture."""
    captured = _numbers(os.path.join(glob.escape(out), "fit", "capture_*.npz"), r"capture_([0-9]+)\.npz$")
    if not captured:
        raise fitting.FitError(f"'{out}' has no captures (fit/capture_FRAME.npz): expected the output folder of "
                               f"an `oss-compare --fit` run")
    truths = _numbers(os.path.join(glob.escape(out), "exr", "groundtruth_cycles_*.exr"),
                      r"groundtruth_cycles_([0-9]+)\.exr$")
    return sorted(captured | truths), captured


def _split(out, frames, captured, given):
    """(train, held-out) of the run's frames: a training frame without its
    capture is refused (the fit would silently run on other frames); a
    held-out one is left out, with a line."""
    train, held = fitting.split_frames(frames, given)
    missing = [f for f in train if f not in captured]
    if missing:
        raise fitting.FitError(
            f"the capture of training frame(s) {', '.join(map(str, missing))} is missing: "
            + ", ".join(f"'{capture.capture_path(out, f)}'" for f in missing)
            + f" (oss-compare --fit renders it again; or give --fit-frames among the captured frames "
              f"{', '.join(map(str, sorted(captured)))})")
    gone = [f for f in held if f not in captured]
    if gone:
        print(f"oss-fit: held-out frame(s) {', '.join(map(str, gone))} have a ground truth but no capture ("
              + ", ".join(f"'{capture.capture_path(out, f)}'" for f in gone) + "): left out of the held-out errors",
              flush=True)
    return train, [f for f in held if f in captured]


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
                raise fitting.FitError(
                    f"--free '{item}': expected MODEL=NAME,... with MODEL one of {', '.join(models)}")
            free[model] = [n.strip() for n in names.split(",") if n.strip()]
        if args.max_points < 1:
            raise fitting.FitError(f"--max-points {args.max_points}: expected a count >= 1")
        from oss_material.native import load
        load().Material(args.preset)  # the core names an unknown preset and lists the known ones
        frames, captured = _frames(args.out)
        try:
            given = list(jobs.parse_frames(args.fit_frames, "")) if args.fit_frames is not None else None
        except jobs.JobError as exc:  # "frames '...': ..." -> "--fit-frames '...': ..."
            raise fitting.FitError(f"--fit-{exc}") from None
        train, held = _split(args.out, frames, captured, given)
        out_dir = args.out_dir or os.path.join(args.out, "fit")
        files.check_folder(out_dir, "--out-dir" if args.out_dir else "the fit folder")
        job = jobs.Job(out=args.out, frames=tuple(frames), preset=args.preset)
        rows = fitting.fit_rows(job, models, train, held,
                                lambda f: job.image_path("cycles", "groundtruth", f), free=free,
                                max_points=args.max_points, out_dir=out_dir,
                                log=lambda line: print(line, flush=True))
    except (fitting.FitError, jobs.JobError, ValueError, RuntimeError) as exc:
        print(f"oss-fit: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:  # a folder removed or a disk full while the files are written
        where = f"'{exc.filename}'" if exc.filename else f"in '{args.out_dir or args.out}'"
        print(f"oss-fit: error: cannot write {where}: {exc.strerror or exc}", file=sys.stderr)
        return 2
    for row, r in rows.items():
        print(f"oss-fit: wrote {r['file']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
