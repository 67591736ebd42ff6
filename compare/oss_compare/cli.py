"""oss-compare: renders the character with every model and engine, headless,
against a path-traced ground truth, and writes the report.

  oss-compare --scene character --models brdf,bssrdf,oss,oss-exact,principled,principled-sss,groundtruth \
      --engines eevee,cycles --frames 1-120:30 --resolution 960x540 --out out/compare
  oss-compare --job job.toml

Models: brdf, bssrdf, oss are the scene-lit mode (Blender's light loop: every
light, shadows, the world, light through the body from the thickness bake);
brdf-exact, bssrdf-exact, oss-exact the paper's equations for the one key
light, emitted (thickness 0); principled, principled-sss Blender's Principled
BSDF; groundtruth Cycles path tracing of the exact medium.

One Blender process per engine renders all its models and frames (--jobs N
splits the frames over N processes). A process that renders a scene-lit oss
or bssrdf first bakes the thickness of the meshes that get the OSS materials
(a .blend's existing "OSS Thickness" attribute is kept) and prints it.
Completed images are skipped on rerun; every file is written under a
temporary name and renamed, so a killed run leaves no truncated image; a
failed image is reported and the rest go on.

The Blender workers and their protocol are runner.py's; a rerun removes the
temporaries of dead runs (files.clean_stale).

--scheduler tcp://HOST:PORT or local:N renders on a Dask cluster instead
(cluster.py): each task is one chunk through runner.run_chunk, the runner
of --jobs, with the same plan, protocol and atomic files; --retries,
--scratch and --task-frames tune it.
"""

import argparse
import os
import shutil
import sys

from . import files
from . import job as jobs
from . import options
from .progress import Progress
from .runner import (ADDON_DIR, DEFAULT_RETRIES, SCENES_DIR, SceneFailure, is_complete,
                     run_worker)

# The layout in the source tree: <root>/compare/oss_compare,
# <root>/python-addon/oss_material and <root>/scenes; installed (cmake
# --install): <prefix>/share/oss-material/python/{oss_compare,oss_material}
# and <prefix>/share/oss-material/scenes (runner.py). The Blender workers put
# this package's folder, ADDON_DIR (the folder holding the add-on package
# oss_material) and SCENES_DIR on sys.path.
def parser():
    ap = options.Parser(prog="oss-compare", description=__doc__,
                        formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--job", help="a JSON or TOML job file (its keys: " + ", ".join(sorted(jobs.KEYS)) + ")")
    ap.add_argument("--scene", help="character (Skin1), character-white (the paper's Figure 1), bunny (marble), "
                                    "dragon (ketchup), head (Skin1), or a .blend (its meshes, camera and first "
                                    "point light)")
    ap.add_argument("--models", help="comma list of " + ", ".join(jobs.MODELS) + " (default "
                    + ",".join(jobs.Job.models) + ")")
    ap.add_argument("--engines", help="comma list of " + ", ".join(jobs.ENGINES))
    ap.add_argument("--frames", help="START-END:STEP, a list 1,31,61 or one frame (default 1-120:30)")
    ap.add_argument("--resolution", help="WIDTHxHEIGHT (default 960x540)")
    ap.add_argument("--out", help="output folder (default out/compare)")
    ap.add_argument("--jobs", help="Blender processes per engine (default 1)")
    ap.add_argument("--samples", help="Cycles samples (EEVEE: TAA samples) of the models (default 16)")
    ap.add_argument("--groundtruth-samples", dest="groundtruth_samples",
                    help="path-tracing samples (default 256; a plain reference's 2048)")
    ap.add_argument("--camera", help="full (default) or closeup")
    ap.add_argument("--preset", help="material preset (default: the scene's)")
    ap.add_argument("--texture", help="none (default) or grey: the paper's grey-level texture on the models")
    ap.add_argument("--view", help="OCIO view of the display PNGs, from Blender's config (default Standard)")
    ap.add_argument("--preset-file", dest="preset_files", action="append", metavar="FILE",
                    help="a fitted preset file (repeatable, one per model): its values on the model row of its "
                         "model and mode (oss for a scene-mode OSS file, oss-exact for an exact one)")
    ap.add_argument("--blender", help="the Blender to run (default: blender on PATH; with --scheduler, resolved on "
                                      "each worker: this option, else the worker's $OSS_COMPARE_BLENDER, else "
                                      "blender on the worker's PATH)")
    ap.add_argument("--scheduler", help="render on a Dask cluster instead of local processes: tcp://HOST:PORT (a "
                                        "running `dask scheduler`) or local:N (a LocalCluster of N worker "
                                        "processes on this machine, one thread each)")
    ap.add_argument("--retries", help="with --scheduler: how many times an image whose Blender crashed or whose "
                                      "worker died is retried on another worker before it fails for good "
                                      f"(default {DEFAULT_RETRIES})")
    ap.add_argument("--scratch", help="with --scheduler, for workers without a shared file system: each task "
                                      "renders into a folder under SCRATCH on its worker and sends the images "
                                      "back; this process writes them into --out")
    ap.add_argument("--task-frames", dest="task_frames",
                    help="with --scheduler: frames per task (default: each engine's frames split evenly over "
                         "the cluster's workers)")
    ap.add_argument("--fit", action="store_const", const=True, default=None,
                    help="fit each paper model among --models (brdf, bssrdf, oss and their -exact forms) to the "
                         "ground truth of the training frames with Levenberg-Marquardt and render it again as "
                         "'<model>-fitted' (preset files in OUT/fit/); needs groundtruth")
    ap.add_argument("--fit-frames", dest="fit_frames",
                    help="with --fit: the training frames (default every other frame from the first); the "
                         "others are held out")
    ap.add_argument("--reference-cache", dest="reference_cache", metavar="DIR",
                    help="keep each rendered ground truth in DIR under a hash of its scene, frame, camera, "
                         "resolution, samples, material and Blender, with its files' sizes and SHA-256, and "
                         "reuse it in later runs once verified (an entry that fails is discarded and rendered "
                         "again); DIR must be a writable folder (created if missing)")
    ap.add_argument("--reference", help="how the ground truth traces the medium: shadow-rays (next-event "
                                        "estimation through the boundary, biased by the bending at entry) or "
                                        "plain (plain path tracing: unbiased, needs lights of some size and "
                                        "many samples); default: plain for the dragon, where the shadow rays' "
                                        "bias was measured, shadow-rays elsewhere; docs/reference.md")
    ap.add_argument("--mitsuba-frame", dest="mitsuba_frame", metavar="FRAME",
                    help="cross-check the ground truth of this frame (one of --frames) with Mitsuba 3, an "
                         "independent path tracer (make deps installs it into .venv; $OSS_MITSUBA_PYTHON names "
                         "another Python that has it): region means, their ratio and the difference image in the "
                         "report (oss_compare.crosscheck)")
    ap.add_argument("--mitsuba-samples", dest="mitsuba_samples",
                    help="with --mitsuba-frame: Mitsuba's samples per seed (default 256)")
    ap.add_argument("--no-report", action="store_true", help="render only")
    return ap


def parse_args(argv):
    """The options; an empty value is an error naming the option."""
    ap = parser()
    args = ap.parse_args(argv)
    empty = options.empty_option(ap, args, EXPECTED)
    if empty:
        ap.error(empty)
    return args


# What each option that takes a value expects, for the error of an empty value
# (the job's keys: job.EXPECTED).
EXPECTED = jobs.EXPECTED | {
    "job": "a job file (.json or .toml)",
    "blender": "the path or name of a Blender (leave the option out for blender on PATH)",
    "scheduler": "tcp://HOST:PORT or local:N",
    "retries": "a number of retries",
    "scratch": "a folder on each worker",
    "task_frames": "a number of frames per task",
    "reference_cache": "the path of a cache folder",
}


def build_job(args):
    values = jobs.load_job_file(args.job) if args.job is not None else {}
    for key in jobs.KEYS:
        v = getattr(args, key, None)
        if v is not None:
            values[key] = v
    job = jobs.from_values(values)
    if job.preset:
        from oss_material.native import load
        try:
            load().Material(job.preset)  # the core names an unknown preset and lists the known ones
        except ValueError as exc:
            raise jobs.JobError(str(exc)) from None
    from .report import BLENDER_OCIO, DISPLAY
    jobs.check_view(job.view, BLENDER_OCIO, DISPLAY)
    jobs.check_output_folder(job.out)
    return job


def check_cluster_args(args, job):
    """--scheduler and its options: parsed and checked here, one line on error."""
    if args.scheduler is None:
        for opt, value in (("--retries", args.retries), ("--scratch", args.scratch),
                           ("--task-frames", args.task_frames)):
            if value is not None:
                raise jobs.JobError(f"{opt} needs --scheduler (it tunes the Dask backend)")
        return
    if args.reference_cache is not None:
        raise jobs.JobError("--reference-cache needs the local Blender (its version is in the key): run it "
                            "without --scheduler")
    try:
        from . import cluster  # noqa: F401  (Dask's import, checked before the run)
    except ImportError as exc:
        raise jobs.JobError(f"--scheduler needs Dask ({exc.name} is missing: python3-distributed, "
                            f"make deps installs it)") from None
    from . import cluster_plan
    cluster_plan.check_args(args, job)


def main(argv=None):
    args = parse_args(sys.argv[1:] if argv is None else argv)
    try:
        job = build_job(args)
        check_cluster_args(args, job)
        if args.scheduler is None:
            args.blender = args.blender or shutil.which("blender") or "blender"
            if not shutil.which(args.blender) and not os.path.isfile(args.blender):
                raise jobs.JobError(f"Blender '{args.blender}' not found (make deps installs it)")
        check_reference_cache(args, job)
    except jobs.JobError as exc:
        print(f"oss-compare: error: {exc}", file=sys.stderr)
        return 2
    try:
        return _run(job, args)
    except files.FileTooLarge as exc:  # timings.jsonl over the metadata limit
        print(f"oss-compare: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:  # a full disk, a folder removed under the run: one line; timings.jsonl is only appended to
        where = f"'{exc.filename}'" if exc.filename else f"in '{job.out}'"
        print(f"oss-compare: error: cannot write {where}: {exc.strerror or exc}", file=sys.stderr)
        return 2


def _render_local(job, args, todo, progress, failures, timing_log):
    """--jobs N: each engine's frames over N Blender processes (threads of
    this one). Returns an exit status to stop with, or None."""
    try:
        for engine in jobs.ENGINES:
            mine = [list(i) for i in todo if i[0] == engine]
            if not mine:
                continue
            frames = sorted({i[2] for i in mine})
            chunks = [frames[k::job.jobs] for k in range(job.jobs)]
            procs = []
            for chunk in chunks:
                part = [i for i in mine if i[2] in chunk]
                if part:
                    procs.append(part)
            # --jobs N: the chunks run one after another when N is 1, else in threads.
            if len(procs) == 1:
                run_worker(job, args.blender, procs[0], progress, failures, timing_log)
            else:
                import threading
                errors = []

                def run(part):
                    try:
                        run_worker(job, args.blender, part, progress, failures, timing_log)
                    except (RuntimeError, SceneFailure, OSError) as exc:
                        errors.append(exc)
                threads = [threading.Thread(target=run, args=(p,)) for p in procs]
                for t in threads:
                    t.start()
                for t in threads:
                    t.join()
                if errors:
                    raise errors[0]
    except SceneFailure as exc:
        print(f"oss-compare: error: {exc}", file=sys.stderr)
        return 2
    except RuntimeError as exc:
        print(f"oss-compare: error: {exc}", file=sys.stderr)
        return 1
    return None


def check_reference_cache(args, job):
    """--reference-cache DIR: a folder this run can write (created if
    needed), checked before any render; a note when the job renders no
    ground truth (nothing to cache)."""
    if args.reference_cache is None:
        return
    from . import refcache
    try:
        refcache.check_cache(args.reference_cache)
    except ValueError as exc:
        raise jobs.JobError(str(exc)) from None
    if "groundtruth" not in job.models:
        print("oss-compare: --reference-cache: the job renders no groundtruth, so nothing is cached", flush=True)


def _cached_references(job, args, images):
    """--reference-cache: {frame: key} of the run's ground truths, each
    restored from the cache when it is there and missing here (an entry
    that fails verification is discarded, with a line, and rendered again)."""
    if args.reference_cache is None or args.scheduler is not None or "groundtruth" not in job.models:
        return {}
    from . import refcache
    from oss_material.native import load
    preset = job.preset or jobs.scene_preset(job.scene)
    optics = load().Material(preset).to_dict()
    keys = {}
    for e, m, f, path in images:
        if m != "groundtruth":
            continue
        keys[f] = refcache.key(job, f, args.blender, SCENES_DIR, optics)
        if keys[f] is None:
            print(f"oss-compare: --reference-cache not used: '{args.blender} --version' printed no version "
                  f"(the cache keys on it)", flush=True)
            return {}
        if is_complete(path):
            continue
        try:
            restored = refcache.restore(args.reference_cache, keys[f], f, path, jobs.halves_paths(path),
                                        os.path.join(job.out, "timings.jsonl"))
        except refcache.BrokenEntry as exc:
            print(f"oss-compare: reference cache entry {keys[f]} (ground truth of frame {f}) discarded, "
                  f"rendering it again: {exc}", flush=True)
            continue
        if restored:
            print(f"oss-compare: ground truth of frame {f} from the reference cache ({keys[f]})", flush=True)
    return keys


def _store_references(cache, job, keys, rendered):
    """--reference-cache: keeps each ground truth this run rendered."""
    from . import refcache, report
    timings = {(r["model"], r["frame"]): r for r in report._log(job) if "kind" not in r}
    for e, m, f, path in rendered:
        if m == "groundtruth" and f in keys and is_complete(path) and (m, f) in timings:
            try:
                refcache.store(cache, keys[f], path, jobs.halves_paths(path), timings[(m, f)])
            except OSError as exc:  # not an error of the run: its images are in place
                print(f"oss-compare: ground truth of frame {f} not kept in the reference cache "
                      f"'{cache}': {exc.strerror or exc}", flush=True)


def _render(job, args, todo, progress, failures, timing_log):
    if not todo:
        return None
    if args.scheduler is None:
        return _render_local(job, args, todo, progress, failures, timing_log)
    from . import cluster
    return cluster.render(job, args, todo, progress, failures, timing_log)


def _fit(job, images, refit, failures):
    """--fit between the two render passes: the fit files of an earlier run
    unless `refit` (a fitted image is missing, or the fit's data were
    rendered again), else a new fit (its rows' images from an earlier fit
    are removed, to be rendered again). Returns an exit status to stop
    with, or None."""
    from . import fitting
    models = job.fitted_models()
    rows = fitting.load_rows(job, models) if not refit else None
    if rows is None:
        missing = [f"{m} frame {f}" for e, m, f, p in images if m in ("groundtruth", jobs.CAPTURE)
                   and not is_complete(p)]
        if missing:
            print(f"oss-compare: error: --fit: the fit's data are incomplete ({', '.join(missing)} failed)",
                  file=sys.stderr)
            return 1
        train, held = fitting.split_frames(job.frames, job.train_frames())
        print(f"oss-compare: fitting {', '.join(models)} on frame(s) {', '.join(map(str, train))}"
              + (f"; held out {', '.join(map(str, held))}" if held else ""), flush=True)
        try:
            rows = fitting.fit_rows(job, models, train, held,
                                    lambda f: job.image_path("cycles", "groundtruth", f),
                                    log=lambda line: print(line, flush=True))
        except (fitting.FitError, ValueError, RuntimeError) as exc:
            print(f"oss-compare: error: --fit: {exc}", file=sys.stderr)
            return 1
        for e, m, f, p in images:
            if m.endswith(jobs.FITTED) and os.path.exists(p):
                os.remove(p)
    job.preset_file_materials.update(rows)
    return None


def _check_fit(job, args, images, progress, failures, timing_log):
    """A new fit's rows rendered on the training frames first, and stepped
    back where they render worse than unfitted (oss_compare.render_check)."""
    from . import render_check

    from .fitting import fitted_row

    def render(todo, again=False):
        if again:  # a step back renders images a second time: count them
            progress.add((e, m) for e, m, f, p in todo)
        return _render(job, args, todo, progress, failures, timing_log)
    rows = {row: job.preset_file_materials[row] for row in map(fitted_row, job.fitted_models())}
    return render_check.check(job, rows, job.preset or jobs.scene_preset(job.scene), render, is_complete,
                              log=lambda line: print(line, flush=True))


def _run(job, args):
    removed = files.clean_stale(job.out)
    if removed:
        print(f"oss-compare: removed {len(removed)} temporary file(s) of an earlier, killed run", flush=True)
    images = [(e, m, f, job.image_path(e, m, f)) for e, m, f in job.images()]
    references = _cached_references(job, args, images)
    todo = [i for i in images if not is_complete(i[3])]
    print(f"oss-compare: {len(images)} images in {job.out} ({len(images) - len(todo)} already complete)", flush=True)
    progress = Progress(len(images), len(images) - len(todo), [(e, m) for e, m, f, p in todo])
    failures = []
    timing_log = os.path.join(job.out, "timings.jsonl")
    fitted = [i for i in todo if i[1].endswith(jobs.FITTED)]
    code = _render(job, args, [i for i in todo if i not in fitted], progress, failures, timing_log)
    _store_references(args.reference_cache, job, references, todo)
    if code is None and job.fit:
        # A fit of an earlier run is kept only while its data are those of
        # this one: no capture or ground truth rendered again.
        fresh_data = any(i[1] in (jobs.CAPTURE, "groundtruth") for i in todo)
        refit = bool(fitted or fresh_data)
        code = _fit(job, images, refit, failures)
        if code is None and refit:
            code = _check_fit(job, args, images, progress, failures, timing_log)
        if code is None:
            fitted = [i for i in images if i[1].endswith(jobs.FITTED) and not is_complete(i[3])]
            # A new fit removed the fitted images of an earlier one: count them again
            # (the failed images of the first pass stay counted).
            progress.expect((e, m) for e, m, f, p in fitted)
            code = _render(job, args, fitted, progress, failures, timing_log)
    if code is not None:
        return code
    if job.mitsuba_frame:
        from . import crosscheck
        crosscheck.for_job(job, args.blender or "blender", ADDON_DIR, SCENES_DIR)
    if failures:
        print(f"oss-compare: {len(failures)} image(s) failed:", file=sys.stderr)
        for rec in failures:
            print(f"  {rec['model']} {rec['engine']} frame {rec['frame']}: {rec.get('error')}", file=sys.stderr)
    from . import report
    missing = report.missing_timings(job)
    if missing:
        print(f"oss-compare: {len(missing)} image(s) without a timing in timings.jsonl (rendered by a run that was "
              f"killed before it logged them; delete an image to render and time it again): "
              + ", ".join(f"{m} {e} frame {f}" for e, m, f in missing), flush=True)
    if not args.no_report:
        try:
            index = report.build(job, failures)
        except RuntimeError as exc:  # OpenImageIO cannot write a PNG (a full disk)
            print(f"oss-compare: error: {str(exc).strip().splitlines()[0]}", file=sys.stderr)
            return 2
        print(f"oss-compare: report {index}")
        floor = report.noise_floor_text(job)
        if floor:
            print(floor)
        print(report.timing_text(job))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
