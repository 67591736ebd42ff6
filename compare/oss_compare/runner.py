"""The local runner of oss-compare: Blender worker processes over a chunk of
images (Worker, run_chunk), the protocol's events of a local run
(LocalEvents: timings.jsonl, the progress line, the failed images), and the
output folder's completed images (is_complete; the temporaries' rule and
their clean-up are files.py's). cli.py (--jobs) and cluster.py (each Dask task is one chunk)
both run their chunks through run_chunk.

Blender workers die with oss-compare (_die_with_parent and the worker's
watchdog); a rerun removes the temporaries of dead runs (files.clean_stale).
"""

import contextlib
import itertools
import json
import os
import signal
import subprocess

from . import files

HERE = os.path.dirname(os.path.abspath(__file__))
PACKAGES_DIR = os.path.dirname(HERE)  # compare/ in the source tree; <share>/python installed
ROOT = os.path.dirname(PACKAGES_DIR)  # the source tree; <share> (<prefix>/share/oss-material) installed
# The folder holding the add-on package oss_material: beside this package where
# installed, python-addon/ in the source tree.
ADDON_DIR = (PACKAGES_DIR if os.path.isdir(os.path.join(PACKAGES_DIR, "oss_material"))
             else os.path.join(ROOT, "python-addon"))
SCENES_DIR = os.path.join(ROOT, "scenes")
MAX_RESTARTS = 3
DEFAULT_RETRIES = 2  # --retries: attempts on other Dask workers after the first
PR_SET_PDEATHSIG = 1  # linux/prctl.h
_plans = itertools.count()


class SceneFailure(Exception):
    """The scene cannot be rendered at all (no camera, no light, frames outside)."""



def is_complete(path):
    """A finished image (or capture): renamed into place only once complete, and readable."""
    if not os.path.isfile(path):
        return False
    if path.endswith(".npz"):  # a capture of this version (an older one is captured again)
        from . import capture
        return capture.is_current(path)
    import OpenImageIO as oiio
    inp = oiio.ImageInput.open(path)
    if inp is None:
        return False
    inp.close()
    return True


def bake_line(rec):
    """The progress line of one mesh's thickness bake (OSS_BAKE)."""
    head = f"thickness bake ({rec['engine']}) '{rec['object']}'"
    if rec["status"] == "failed":
        return f"{head}: FAILED, rendered without a thickness (opaque to shadow rays): {rec['error']}"
    stats = (f"thickness min {rec['min']:.4g} / mean {rec['mean']:.4g} / max {rec['max']:.4g} scene units, "
             f"mm_per_unit {rec['mm_per_unit']:g}") if "mean" in rec else "no values"
    if rec["status"] == "kept":
        return f"{head}: kept the scene's '{rec['attribute']}' attribute ({stats})"
    return (f"{head}: {rec['vertices']} vertices x {rec['rays']} rays on {rec['triangles']} triangles in "
            f"{rec['seconds']:.3f} s, {stats}")


def _die_with_parent(parent):
    """In the Blender child, between fork and exec (Linux): SIGKILL when
    oss-compare dies, even by kill -9. PR_SET_PDEATHSIG fires when the thread
    that forked the child ends; run_worker keeps that thread alive as long as
    its Blender runs. If oss-compare died before this ran, exit at once. The
    worker's watchdog (worker.py) is the second guard: it exits when the pipe
    from oss-compare closes or its parent pid changes."""
    def preexec():
        import ctypes
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
        if os.getppid() != parent:
            os._exit(1)
    return preexec


class Cancelled(Exception):
    """The run was cancelled (a Dask task's key released): its Blender was killed."""


class LocalEvents:
    """What a chunk's Blender reports, in a local run: a line of timings.jsonl
    per setup, bake and finished image (appended at once, so that a killed run
    keeps the timings of its finished images), a progress line per image and
    the failed images. A Dask task sends the same calls to the client instead
    (dask_task.TaskEvents)."""

    def __init__(self, progress, failures, timing_log):
        self.progress, self.failures, self.timing_log = progress, failures, timing_log

    def setup(self, rec):
        files.append_record(self.timing_log, {"kind": "setup"} | rec)

    def bake(self, rec):
        print(bake_line(rec), flush=True)
        if rec["status"] != "failed":
            files.append_record(self.timing_log, {"kind": "thickness_bake"} | rec)

    def image(self, rec):
        if rec["status"] == "ok":
            files.append_record(self.timing_log, rec)
            self.progress.line(image_line(rec), (rec["engine"], rec["model"]), rec.get("seconds"))
        else:
            self.failures.append(rec)
            self.progress.line(f"FAILED {rec['model']} {rec['engine']} frame {rec['frame']}: {rec['error']}",
                               (rec["engine"], rec["model"]))

    def crashed(self, current, code):
        """Blender died inside this image: reported failed here (the chunk's
        other images go on in a new Blender); a Dask task has it retried on
        another worker instead."""
        error = f"Blender exited with status {code}"
        self.failures.append(current | {"status": "failed", "error": error})
        self.progress.line(f"FAILED {current['model']} {current['engine']} frame {current['frame']}: {error}",
                           (current["engine"], current["model"]))


def image_line(rec):
    return f"{rec['model']:14s} {rec['engine']:6s} frame {rec['frame']:4d}: {rec['seconds']:.2f} s"


class Worker:
    """One Blender process over a list of images, read line by line. `stop`
    (a threading.Event, or None): when set, Blender is killed and run()
    raises Cancelled. The plan goes to `plan_dir` (default: the output
    folder; a Dask task keeps it on its own machine's disk)."""

    def __init__(self, job, blender, pending, events, stop=None, plan_dir=None):
        self.pending, self.current, self.log = list(pending), None, []
        self.events, self.stop, self.out = events, stop, job.out
        # The plan lies in the output folder (its path is on Blender's command
        # line, which names the run); it is deleted when the worker ends, and
        # by files.clean_stale() after a run that was killed.
        self.plan = os.path.join(plan_dir or job.out, f".plan-{os.getpid()}-{next(_plans)}.json")
        with open(self.plan, "w") as f:
            json.dump(job.to_dict() | {"images": self.pending, "addon_dir": ADDON_DIR, "scenes_dir": SCENES_DIR}, f)
        # --python-use-system-env: Blender 4.x ignores PYTHONPATH (the native module) without it.
        self.cmd = [blender, "-b", "--factory-startup", "--python-use-system-env", "--python-exit-code", "1",
                    "--python", os.path.join(HERE, "worker.py"), "--", self.plan]

    def run(self):
        """Returns Blender's exit status; raises SceneFailure if the scene is
        unusable, Cancelled if `stop` was set."""
        watch_r, watch_w = os.pipe()  # the worker sees EOF on watch_r when oss-compare dies
        try:
            env = dict(os.environ, OSS_COMPARE_WATCH_FD=str(watch_r), OSS_COMPARE_PARENT=str(os.getpid()))
            proc = subprocess.Popen(self.cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                                    env=env, pass_fds=(watch_r,), preexec_fn=_die_with_parent(os.getpid()))
        except BaseException:
            os.close(watch_w)
            with contextlib.suppress(OSError):
                os.remove(self.plan)
            raise
        finally:
            os.close(watch_r)
        self.pid = proc.pid
        if self.stop is not None:
            import threading

            def kill_on_stop():
                while proc.poll() is None:
                    if self.stop.wait(0.2):
                        with contextlib.suppress(OSError):
                            proc.kill()
                        return
            threading.Thread(target=kill_on_stop, daemon=True, name="oss-kill-on-stop").start()
        try:
            for line in proc.stdout:
                self.log.append(line)
                self._line(line)
            code = proc.wait()
        finally:
            if proc.poll() is None:
                proc.kill()
                proc.wait()
            os.close(watch_w)
            with contextlib.suppress(OSError):
                os.remove(self.plan)
            if proc.returncode != 0:
                # A Blender that died (a crash, kill, cancellation) may have left
                # the temporary of the image it was writing: its pid names it.
                for path, pid in files.temporaries(self.out):
                    if pid == proc.pid:
                        with contextlib.suppress(OSError):
                            os.remove(path)
        if self.stop is not None and self.stop.is_set():
            raise Cancelled("cancelled")
        return code

    def _line(self, line):
        if line.startswith("OSS_START "):
            self.current = json.loads(line[10:])
        elif line.startswith("OSS_ERROR "):
            raise SceneFailure(json.loads(line[10:])["error"])
        elif line.startswith("OSS_SETUP "):
            self.events.setup(json.loads(line[10:]))
        elif line.startswith("OSS_BAKE "):
            self.events.bake(json.loads(line[9:]))
        elif line.startswith("OSS_IMAGE "):
            rec = json.loads(line[10:])
            key = [rec["engine"], rec["model"], rec["frame"]]
            self.pending = [p for p in self.pending if p[:3] != key]
            self.current = None
            self.events.image(rec)


def run_chunk(job, blender, images, events, stop=None, plan_dir=None):
    """The per-chunk runner of both backends (--jobs threads and Dask tasks):
    runs Blender over `images` ([engine, model, frame, path] each) with the
    job's plan, restarting it after a crash: the image it died in goes to
    events.crashed() and the others go on. Raises RuntimeError when Blender
    dies outside an image (it cannot start) or more than MAX_RESTARTS times,
    SceneFailure for an unusable scene, Cancelled when `stop` is set."""
    pending = list(images)
    restarts = 0
    while pending:
        if stop is not None and stop.is_set():
            raise Cancelled("cancelled")
        worker = Worker(job, blender, pending, events, stop, plan_dir)
        code = worker.run()
        pending, current = worker.pending, worker.current
        if code == 0 and not pending:
            return
        if current is not None:  # Blender died inside this image
            key = [current["engine"], current["model"], current["frame"]]
            pending = [p for p in pending if p[:3] != key]
            events.crashed(current, code)
        if pending:
            restarts += 1
            if restarts > MAX_RESTARTS or current is None:
                tail = "".join(worker.log[-15:])
                raise RuntimeError(f"Blender exited with status {code} before finishing; its last output:\n{tail}")


def run_worker(job, blender, images, progress, failures, timing_log):
    """Runs Blender over `images` in this process (--jobs): the image it died
    in is reported failed and the others go on."""
    run_chunk(job, blender, images, LocalEvents(progress, failures, timing_log))

