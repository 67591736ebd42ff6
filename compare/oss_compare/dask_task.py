"""The worker side of oss-compare's Dask backend (cluster.py is the client):
what runs inside a Dask worker process. render_task renders one chunk of
images through runner.run_chunk, the runner of --jobs, with the same plan,
protocol and atomic files, sending each event to the client as it happens
(TaskEvents on the run's topic) and killing its Blender as soon as the
worker releases the task's key (_watch_cancel: cancelled, the client gone,
the worker closing). worker_info is each worker's preflight answer
(its host, Blender, fingerprint of the project's Python, whether it sees
the shared output folder or can write its --scratch); dask_setup readies a
worker process. See cluster.py for faults, cancellation and determinism.
"""

import dataclasses
import hashlib
import itertools
import os
import shutil
import signal
import socket
import tempfile
import threading
import time
import uuid

from . import runner


class BlenderNotFound(RuntimeError):
    """The worker has no Blender at the path or name it was given."""


def resolve_blender(blender):
    """The Blender this worker runs: --blender (a path or a name on this
    worker's PATH), else $OSS_COMPARE_BLENDER of the worker process, else
    `blender` on its PATH."""
    name = blender or os.environ.get("OSS_COMPARE_BLENDER") or "blender"
    path = shutil.which(name)
    if path is None:
        raise BlenderNotFound(f"Blender '{name}' not found on {socket.gethostname()}")
    return path


def fingerprint():
    """sha256 of the Python files of oss_compare and oss_material (the plan,
    the protocol, the materials): the client and every worker must agree."""
    h = hashlib.sha256()
    for top in (runner.HERE, os.path.join(runner.ADDON_DIR, "oss_material")):
        for folder, dirs, names in os.walk(top):
            dirs[:] = sorted(d for d in dirs if d != "__pycache__")
            for name in sorted(f for f in names if f.endswith(".py")):
                path = os.path.join(folder, name)
                h.update(os.path.relpath(path, os.path.dirname(top)).encode() + b"\0")
                with open(path, "rb") as f:
                    h.update(f.read() + b"\0")
    return h.hexdigest()[:16]


def worker_info(blender, probe, token, scratch):
    """Run on every worker before the tasks (Client.run): its host, the
    Blender it would run, its project's fingerprint, whether it sees the
    shared --out (the client's probe file) or can write under --scratch."""
    info = {"host": socket.gethostname(), "pid": os.getpid(), "fingerprint": fingerprint()}
    try:
        info["blender"] = resolve_blender(blender)
    except BlenderNotFound as exc:
        info["error"] = str(exc)
    if probe:
        try:
            with open(probe) as f:
                seen = f.read() == token
        except OSError:
            seen = False
        if not seen:
            info["error"] = (f"the output folder '{os.path.dirname(probe)}' is not shared with "
                             f"{info['host']} (mount it at the same path, or use --scratch)")
    if scratch:
        try:
            os.makedirs(scratch, exist_ok=True)
            tempfile.TemporaryFile(dir=scratch).close()
        except OSError as exc:
            info["error"] = f"scratch folder '{scratch}' cannot be written on {info['host']}: {exc.strerror or exc}"
    return info


class TaskEvents:
    """runner.run_chunk's events inside a Dask task: kept for the task's result
    and sent to the client as they happen (Worker.log_event on the run's
    topic). Each timings.jsonl record carries an id (this execution and a
    sequence number): the client logs it once, from the event or the result,
    whichever comes first."""

    def __init__(self, worker, topic, attempt):
        self.worker, self.topic, self.attempt = worker, topic, attempt
        self.run = uuid.uuid4().hex[:12]  # one execution of the task (Dask may run a key again elsewhere)
        self.records, self.ok, self.failed, self.crashes = [], [], [], []
        self._seq = itertools.count()

    def send(self, kind, data):
        self.worker.log_event(self.topic, {"kind": kind, "attempt": self.attempt, "run": self.run, "data": data})

    def _record(self, rec):
        rec = rec | {"_id": f"{self.run}:{next(self._seq)}"}
        self.records.append(rec)
        return rec

    def setup(self, rec):
        self.send("setup", self._record({"kind": "setup"} | rec))

    def bake(self, rec):
        rec = {"kind": "thickness_bake"} | rec
        self.send("bake", self._record(rec) if rec["status"] != "failed" else rec)

    def image(self, rec):
        if rec["status"] == "ok":
            self.ok.append([rec["engine"], rec["model"], rec["frame"]])
            rec = self._record(rec)
        else:
            self.failed.append(rec)
        self.send("image", rec)

    def crashed(self, current, code):
        rec = current | {"code": code}
        self.crashes.append(rec)
        self.send("crashed", rec)


def _watch_cancel(worker, key, stop, done):
    """Sets `stop` (runner.Worker then kills Blender) once the worker has
    released this task's key (cancelled, or its client gone) or is closing."""
    from distributed.core import Status
    closing = {Status.closing, Status.closed, Status.failed, Status.stopping, Status.stopped}
    while not done.wait(0.25):
        ts = worker.state.tasks.get(key)
        if ts is None or ts.state == "cancelled" or worker.status in closing:
            stop.set()
            return


def _scratch_files(folder):
    """(relative path, bytes) of every finished image under folder/exr and
    capture under folder/fit (--fit), the ground truth's halves before their
    mean (temporaries, and the capture's working folders, start with '.')."""
    files = []
    for top in ("exr", "fit"):
        for sub, dirs, names in os.walk(os.path.join(folder, top)):
            dirs[:] = [d for d in dirs if not d.startswith(".")]
            for name in names:
                if not name.startswith("."):
                    path = os.path.join(sub, name)
                    with open(path, "rb") as f:
                        files.append((os.path.relpath(path, folder), f.read()))
    return sorted(files, key=lambda item: (-item[0].count(os.sep), item[0]))


def render_task(job, blender, images, scratch, attempt, topic):
    """One Dask task: Blender over `images` ((engine, model, frame) of one
    engine) through runner.run_chunk. Returns what happened to each image (and,
    with scratch, the files); raises for the client to retry elsewhere."""
    from distributed import get_worker
    from distributed.worker import thread_state
    worker = get_worker()
    events = TaskEvents(worker, topic, attempt)
    where = {"worker": worker.address, "host": socket.gethostname(), "pid": os.getpid()}
    events.send("task-start", where)
    stop, done = threading.Event(), threading.Event()
    threading.Thread(target=_watch_cancel, args=(worker, thread_state.key, stop, done), daemon=True,
                     name="oss-watch-cancel").start()
    t0, started = time.monotonic(), time.time()
    folder = None
    try:
        path = resolve_blender(blender)
        if scratch:
            os.makedirs(scratch, exist_ok=True)
            folder = tempfile.mkdtemp(prefix="oss-compare-", dir=scratch)
            job = dataclasses.replace(job, out=folder)
            os.makedirs(os.path.join(folder, "exr"))
            os.makedirs(os.path.join(folder, "fit"))  # --fit's captures
        else:
            folder = tempfile.mkdtemp(prefix="oss-compare-plan-")  # the plans: this machine's own disk
            if not os.path.isdir(os.path.join(job.out, "exr")):
                raise OSError(f"the output folder '{job.out}' is not shared with {where['host']}")
        todo = [[e, m, f, job.image_path(e, m, f)] for e, m, f in images]
        skipped = []
        if not scratch:  # another execution of this task may have finished some
            skipped = [i[:3] for i in todo if runner.is_complete(i[3])]
            todo = [i for i in todo if i[:3] not in skipped]
        if todo:
            try:
                runner.run_chunk(job, path, todo, events, stop=stop, plan_dir=folder)
            except RuntimeError as exc:
                raise RuntimeError(f"on {where['host']} ({worker.address}): {exc}") from None
        result = where | {"attempt": attempt, "run": events.run, "seconds": time.monotonic() - t0,
                          "started": started, "ended": time.time(),
                          "ok": events.ok, "failed": events.failed, "crashed": events.crashes,
                          "skipped": skipped, "records": events.records}
        if scratch:
            result["files"] = _scratch_files(folder)
        return result
    finally:
        done.set()
        if folder:
            shutil.rmtree(folder, ignore_errors=True)
        events.send("task-end", where)


def dask_setup(worker):
    """The preload of a LocalCluster's workers (local:N): they ignore SIGINT,
    so that Ctrl-C in a terminal (sent to the whole process group) reaches
    oss-compare alone, which cancels the tasks and closes the cluster."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)

