"""oss-compare on a Dask cluster: --scheduler tcp://HOST:PORT (a running
`dask scheduler` whose workers have Blender and this project) or local:N (a
distributed.LocalCluster of N worker processes, one thread each).

Each Dask task is one Blender process over a chunk of one engine's images
(some of its frames, every model), run by runner.run_chunk, the per-chunk
runner of --jobs: the same plan, worker protocol (worker.py) and atomic
files. The images go to the shared --out (the same path on every machine),
or, with --scratch, to a fresh folder under SCRATCH on the worker, and come
back with the task's result; this process then writes them into --out,
each under a temporary name renamed when complete. Images already complete
in --out are not submitted (resume), and a task skips those another attempt
finished meanwhile. The report is built here once every task has ended.

Progress: a line per image as the tasks report it (Worker.log_event on the
run's topic, which also carries each image's timings.jsonl line as soon as
the image is in --out) and a line per finished task with the cluster's task
states (as_completed; queued and running counts from the scheduler) and the
time left.

Faults. Retries are counted per image by this process, not by Dask's
`retries=` (which counts only exceptions, would redo a whole chunk and may
pick the same worker): an image whose Blender crashed, or whose task failed
or lost its worker (KilledWorker: a LocalCluster here fails a task on its
first lost worker, distributed.scheduler.allowed-failures 0), goes into a
new task that prefers the workers it has not failed on yet, at most
--retries times; then it fails for good and the report lists it (metrics.json
'failed', index.html). An image Blender itself reports failed (a Python
error in the scene) is not retried, as in a local run.

Cancellation: Ctrl-C or SIGTERM of oss-compare cancels the run's tasks
(Client.cancel) and waits for them to end. Inside each task a watcher
thread kills its Blender as soon as the worker has released the task's key:
cancelled, or its client gone (the scheduler releases a lost client's keys,
so kill -9 of oss-compare stops a remote cluster's Blenders too), or the
worker closing. Blender also dies with the worker process that started it
(runner._die_with_parent: PR_SET_PDEATHSIG and the watchdog pipe), so a killed
Dask worker leaves none; and a LocalCluster's workers exit with oss-compare.

Determinism: every seed comes from the plan's code, not from the process
(Cycles' scene seed of the factory settings, the ground truth's halves
seeds 1 and 2, the thickness bake's seed 1), so the same image is the same
whatever worker renders it, as long as the workers run the same Blender and
project (checked: the client compares a fingerprint of oss_compare and
oss_material with each worker's, and warns if the workers' Blenders differ).
"""

import contextlib
import itertools
import logging
import os
import shutil
import signal
import sys
import tempfile
import threading
import time
import uuid

from . import files
from . import job as jobs
from . import runner
from .cluster_plan import plan_tasks
from .dask_task import fingerprint, render_task, worker_info

import distributed  # noqa: E402  (python3-distributed; cli imports this module only with --scheduler)


class Terminated(BaseException):
    """SIGTERM of oss-compare (handled like Ctrl-C)."""


# ----------------------------------------------------------------------------
# The client side (the worker side is dask_task.py; the options and the chunks
# are cluster_plan.py)

@contextlib.contextmanager
def _connect(args):
    """A Client of the --scheduler cluster (and the LocalCluster of local:N)."""
    import dask
    kind, where = args.cluster
    cluster = None
    workspace = None
    if kind == "local":
        workspace = tempfile.mkdtemp(prefix="oss-compare-dask-")
        # The first lost worker fails its task (KilledWorker): this process counts the retries.
        # The workers' logs: errors only (their environment: they are spawned, not forked).
        os.environ.setdefault("DASK_LOGGING__DISTRIBUTED", "error")
        with dask.config.set({"distributed.scheduler.allowed-failures": 0}):
            cluster = distributed.LocalCluster(n_workers=where, threads_per_worker=1, processes=True,
                                               dashboard_address=None, local_directory=workspace,
                                               silence_logs=logging.ERROR, preload=["oss_compare.dask_task"])
        client = distributed.Client(cluster)
    else:
        try:
            client = distributed.Client(where, timeout="20s")
        except (OSError, TimeoutError) as exc:
            raise jobs.JobError(f"cannot reach the Dask scheduler at {where}: {exc}") from None
    try:
        yield client
    finally:
        with contextlib.suppress(Exception):
            client.close(timeout=20)
        if cluster is not None:
            with contextlib.suppress(Exception):
                cluster.close(timeout=20)
        if workspace:
            shutil.rmtree(workspace, ignore_errors=True)


class ClusterRun:
    """The client's side of one run: submits the chunks, logs what the tasks
    report, retries, writes the scratch images back, cancels."""

    def __init__(self, client, job, args, progress, failures, timing_log):
        self.client, self.job, self.args = client, job, args
        self.progress, self.failures, self.timing_log = progress, failures, timing_log
        self.scratch, self.retries = args.scratch, args.retries
        self.token = uuid.uuid4().hex[:10]
        self.topic = f"oss-compare-{self.token}"
        self.lock = threading.Lock()
        self.logged, self.shown = set(), set()   # record ids in timings.jsonl; images with a counted line
        self.running = {}      # run id -> worker address, between task-start and task-end
        self.worker_of = {}    # attempt -> the worker address of its latest execution
        self.blenders = set()
        self.attempts, self.tried = {}, {}       # (engine, model, frame) -> failed attempts, workers
        self.tasks = {}        # future -> {"images", "attempt", "engine"}
        self.errors = []       # exceptions of the event handler, raised on the main thread
        self._attempt = itertools.count(1)
        self.ac = distributed.as_completed()
        self.finished_tasks = 0
        self.timeline = []     # (submitted, started, ended, result here, worker) of each finished task

    # -- events (the client's event loop thread) --

    def on_event(self, event):
        try:
            self._event(event[1])
        except Exception as exc:  # an OSError appending to timings.jsonl: raised on the main thread
            self.errors.append(exc)

    def _event(self, msg):
        kind, data = msg["kind"], msg["data"]
        with self.lock:
            if kind == "task-start":
                self.running[msg["run"]] = data["worker"]
                self.worker_of[msg["attempt"]] = data["worker"]
            elif kind == "task-end":
                self.running.pop(msg["run"], None)
            elif kind == "setup":
                self.blenders.add(data["blender"])
                if not self.scratch:
                    self._log(data)
            elif kind == "bake":
                print(runner.bake_line(data), flush=True)
                if not self.scratch and "_id" in data:
                    self._log(data)
            elif kind == "image":
                key = (data["engine"], data["model"], data["frame"])
                if data["status"] == "ok":
                    if not self.scratch:  # the image is in --out: its timing now, as a local run logs it
                        self._log(data)
                    self._count(key, runner.image_line(data), data.get("seconds"))
                else:
                    self._count(key, f"FAILED {data['model']} {data['engine']} frame {data['frame']}: "
                                     f"{data['error']}")
            elif kind == "crashed":
                print(f"oss-compare: Blender died in {data['model']} {data['engine']} frame {data['frame']} "
                      f"(status {data['code']}) on {self.worker_of.get(msg['attempt'], '?')}", flush=True)

    def _log(self, rec):
        """A timings.jsonl record, once (caller holds the lock)."""
        if rec["_id"] in self.logged:
            return
        self.logged.add(rec["_id"])
        files.append_record(self.timing_log, {k: v for k, v in rec.items() if k != "_id"})

    def _count(self, key, text, seconds=None):
        """A progress line counted once per image (caller holds the lock);
        key (engine, model, frame)."""
        if key not in self.shown:
            self.shown.add(key)
            self.progress.line(text, key[:2], seconds)
        elif text.startswith("FAILED"):
            print(f"        {text}", flush=True)

    # -- tasks (the main thread) --

    def submit(self, images, avoid=()):
        attempt = next(self._attempt)
        workers = list(self.client.scheduler_info()["workers"])
        preferred = [w for w in workers if w not in avoid]
        where = {"workers": preferred, "allow_other_workers": True} if avoid and preferred else {}
        fut = self.client.submit(render_task, self.job, self.args.blender, images, self.scratch, attempt,
                                 self.topic, key=f"oss-compare-{images[0][0]}-{self.token}-{attempt}", pure=False,
                                 **where)
        self.tasks[fut] = {"images": images, "attempt": attempt, "engine": images[0][0], "submitted": time.time()}
        self.ac.add(fut)

    def run(self, todo):
        n_workers = len(self.client.scheduler_info()["workers"])
        for images in plan_tasks(todo, n_workers, self.args.task_frames):
            self.submit(images)
        print(f"oss-compare: {len(self.tasks)} task(s) on {n_workers} Dask worker(s)", flush=True)
        for fut in self.ac:
            info = self.tasks.pop(fut)
            if fut.status == "finished":
                result = fut.result()
                self.timeline.append((info["submitted"], result["started"], result["ended"], time.time(),
                                      result["worker"]))
                self._finished(info, result)
            else:
                try:
                    exc = fut.exception()
                except distributed.CancelledError as cancelled:  # cancelled by someone else
                    exc = cancelled
                if isinstance(exc, runner.SceneFailure):
                    raise exc
                self._lost(info, exc)
            fut.release()
            if self.errors:
                raise self.errors[0]
            self._task_line(info)

    def _task_line(self, info):
        """The task states: finished, running (started on a worker, not ended)
        and queued; the time left from the images finished so far."""
        self.finished_tasks += 1
        with self.lock:
            running = min(len(self.running), len(self.tasks))
        queued = len(self.tasks) - running
        p = self.progress
        elapsed = p.clock() - p.start
        eta = p.eta()
        frames = sorted({i[2] for i in info["images"]})
        print(f"[task {self.finished_tasks}/{self.finished_tasks + len(self.tasks)}] {info['engine']} frames "
              f"{','.join(map(str, frames))} ended; {running} running, {queued} queued "
              f"(elapsed {elapsed:.0f} s, {eta})", flush=True)

    def _finished(self, info, result):
        worker = result["worker"]
        if self.scratch:
            self._write_back(result["files"])
        with self.lock:
            for rec in result["records"]:
                if self.scratch and "engine" in rec and "kind" not in rec:
                    rec = rec | {"path": self.job.image_path(rec["engine"], rec["model"], rec["frame"])}
                if rec.get("kind") == "setup":
                    self.blenders.add(rec["blender"])
                self._log(rec)
            for rec in result["records"]:
                if "kind" not in rec:
                    self._count((rec["engine"], rec["model"], rec["frame"]), runner.image_line(rec), rec.get("seconds"))
            for rec in result["failed"]:
                key = (rec["engine"], rec["model"], rec["frame"])
                self.failures.append(rec | {"attempts": self.attempts.get(key, 0) + 1,
                                            "workers": self.tried.get(key, []) + [worker]})
                self._count(key, f"FAILED {rec['model']} {rec['engine']} frame {rec['frame']}: {rec['error']}")
        done = {tuple(i) for i in result["ok"] + result["skipped"]}
        done |= {(r["engine"], r["model"], r["frame"]) for r in result["failed"]}
        crashed = {(r["engine"], r["model"], r["frame"]): r for r in result["crashed"]}
        for key, rec in crashed.items():
            self._retry([list(key)], worker, f"Blender exited with status {rec['code']} on {result['host']}")
        rest = [i for i in info["images"] if tuple(i) not in done and tuple(i) not in crashed]
        if rest:  # not expected: every image of a finished task is accounted for
            self._retry(rest, worker, f"the task on {result['host']} ended without it")

    def _lost(self, info, exc):
        worker = self.worker_of.get(info["attempt"], "?")
        if isinstance(exc, distributed.KilledWorker):
            why = f"its Dask worker {worker} died"
        elif isinstance(exc, (runner.Cancelled, distributed.CancelledError)):
            why = f"its task was cancelled on {worker}"
        else:
            why = f"{type(exc).__name__}: {str(exc).strip().splitlines()[0] if str(exc).strip() else ''}"
        lost = [i for i in info["images"]
                if self.scratch or not runner.is_complete(self.job.image_path(*i))]
        if lost:
            print(f"oss-compare: task {info['attempt']} ({info['engine']}, {len(lost)} image(s) left) failed: {why}",
                  flush=True)
            detail = str(exc).strip().splitlines()[1:]  # Blender's last output, when it could not start
            if detail:
                print("\n".join("    " + line for line in detail[-15:]), flush=True)
            self._retry(lost, worker, why)

    def _retry(self, images, worker, why):
        again = []
        with self.lock:
            for img in images:
                key = tuple(img)
                self.attempts[key] = self.attempts.get(key, 0) + 1
                self.tried.setdefault(key, []).append(worker)
                if self.attempts[key] > self.retries:
                    self.failures.append({"engine": key[0], "model": key[1], "frame": key[2], "status": "failed",
                                          "error": f"{why} (failed {self.attempts[key]} time(s), the retry "
                                                   f"limit is {self.retries})",
                                          "attempts": self.attempts[key], "workers": self.tried[key]})
                    self._count(key, f"FAILED {key[1]} {key[0]} frame {key[2]}: {why} "
                                     f"(after {self.attempts[key]} attempt(s))")
                else:
                    again.append(img)
        if again:
            avoid = set(itertools.chain.from_iterable(self.tried[tuple(i)] for i in again))
            print(f"oss-compare: retrying {len(again)} image(s) on another worker (attempt "
                  f"{max(self.attempts[tuple(i)] for i in again) + 1} of {self.retries + 1})", flush=True)
            self.submit(again, avoid)

    def overhead(self):
        """The scheduling overhead per finished task, from its times on this
        machine's and the workers' clocks (the same clock for local:N):
        dispatch, from its submission or its worker's previous task's end
        (whichever is later) to its start in the worker's thread; return,
        from its end there to its result here. None without tasks."""
        if not self.timeline:
            return None
        dispatch, back = [], []
        for submitted, started, ended, here, worker in self.timeline:
            free = max([e for s, st, e, h, w in self.timeline if w == worker and e <= started] + [submitted])
            dispatch.append(started - free)
            back.append(here - ended)
        n = len(self.timeline)
        return {"tasks": n, "dispatch_s": sum(dispatch) / n, "return_s": sum(back) / n,
                "task_s": sum(e - st for _, st, e, _, _ in self.timeline) / n}

    def _write_back(self, sent):
        """The images of a --scratch task, written into --out through the
        core's writer, all or nothing (halves before their mean: a complete
        mean has its halves)."""
        out = os.path.realpath(self.job.out)
        pairs = []
        for rel, data in sent:
            path = os.path.realpath(os.path.join(out, rel))
            if not path.startswith(out + os.sep):
                raise RuntimeError(f"a worker sent a file outside the output folder: {rel}")
            os.makedirs(os.path.dirname(path), exist_ok=True)
            pairs.append((path, data))
        files.write_set(pairs)

    def cancel(self, timeout=30.0):
        """Cancels every task of the run and waits until each execution that
        started has ended (its Blender killed) or its worker is gone.
        Returns the executions still running at the timeout."""
        self.client.cancel(list(self.tasks), force=True)
        deadline = time.monotonic() + timeout
        while True:
            try:
                alive = set(self.client.scheduler_info()["workers"])
            except Exception:
                alive = set()
            with self.lock:
                live = {r: w for r, w in self.running.items() if w in alive}
            if not live or time.monotonic() > deadline:
                return live
            time.sleep(0.2)


def _preflight(client, job, args, token):
    """Every worker: its Blender, the same project, the shared --out (or a
    writable --scratch). Raises JobError naming what is wrong."""
    probe = None
    if not args.scratch:
        probe = os.path.join(job.out, f".plan-{os.getpid()}-{next(runner._plans)}.json")  # clean_stale's pattern
        with open(probe, "w") as f:
            f.write(token)
    try:
        infos = client.run(worker_info, args.blender, probe, token, args.scratch)
    finally:
        if probe:
            with contextlib.suppress(OSError):
                os.remove(probe)
    mine = fingerprint()
    problems = [f"{addr}: {info['error']}" for addr, info in infos.items() if "error" in info]
    problems += [f"{addr} ({info['host']}): its oss_compare/oss_material differ from this machine's "
                 f"(fingerprint {info['fingerprint']}, here {mine}): install the same version"
                 for addr, info in infos.items() if info["fingerprint"] != mine]
    if problems:
        raise jobs.JobError("the Dask workers cannot render this job: " + "; ".join(problems))
    by_host = {}
    for info in infos.values():
        by_host.setdefault((info["host"], info["blender"]), 0)
        by_host[(info["host"], info["blender"])] += 1
    print("oss-compare: Dask workers: " + ", ".join(f"{n} on {host} ({blender})"
                                                   for (host, blender), n in sorted(by_host.items())), flush=True)


def render(job, args, todo, progress, failures, timing_log):
    """Renders `todo` on the cluster. Returns an exit status to stop with
    (2: the scene or cluster cannot render; 130/143: Ctrl-C/SIGTERM), or
    None when every task has ended (failures listed in `failures`)."""
    if not todo:  # everything is complete already: no cluster needed
        return None

    def on_term(signum, frame):
        raise Terminated()
    old_term = signal.signal(signal.SIGTERM, on_term)
    old_int = signal.getsignal(signal.SIGINT)
    try:
        t0 = time.monotonic()
        with _connect(args) as client:
            run = ClusterRun(client, job, args, progress, failures, timing_log)
            try:
                if args.cluster[0] == "tcp":
                    client.wait_for_workers(1, timeout=60)
                _preflight(client, job, args, run.token)
                print(f"oss-compare: Dask cluster {args.scheduler} ready in {time.monotonic() - t0:.2f} s "
                      f"(workers checked)", flush=True)
                client.subscribe_topic(run.topic, run.on_event)
                run.run(todo)
                o = run.overhead()
                if o:
                    print(f"oss-compare: Dask scheduling overhead per task ({o['tasks']} tasks of "
                          f"{o['task_s']:.2f} s on average): {1000 * o['dispatch_s']:.1f} ms dispatch + "
                          f"{1000 * o['return_s']:.1f} ms return", flush=True)
            except (KeyboardInterrupt, Terminated) as exc:
                signal.signal(signal.SIGINT, signal.SIG_IGN)  # the cancellation is not interrupted
                signal.signal(signal.SIGTERM, signal.SIG_IGN)
                live = run.cancel()
                print(f"oss-compare: {'SIGTERM' if isinstance(exc, Terminated) else 'interrupted'}: cancelled the "
                      f"cluster's tasks; " + (f"{len(live)} still running on {', '.join(sorted(set(live.values())))}"
                                             if live else "every Blender of the run has stopped")
                      + "; a rerun resumes", file=sys.stderr, flush=True)
                return 143 if isinstance(exc, Terminated) else 130
            except runner.SceneFailure as exc:
                run.cancel()
                print(f"oss-compare: error: {exc}", file=sys.stderr)
                return 2
            except TimeoutError:
                print(f"oss-compare: error: no Dask worker joined the scheduler at {args.cluster[1]} in 60 s",
                      file=sys.stderr)
                return 2
            except jobs.JobError as exc:
                print(f"oss-compare: error: {exc}", file=sys.stderr)
                return 2
    except jobs.JobError as exc:  # the scheduler cannot be reached
        print(f"oss-compare: error: {exc}", file=sys.stderr)
        return 2
    except (KeyboardInterrupt, Terminated) as exc:  # before any task (starting the cluster, checking it)
        print(f"oss-compare: {'SIGTERM' if isinstance(exc, Terminated) else 'interrupted'} before any task ran",
              file=sys.stderr)
        return 143 if isinstance(exc, Terminated) else 130
    finally:
        signal.signal(signal.SIGTERM, old_term)
        signal.signal(signal.SIGINT, old_int)
    # The temporaries of Blenders killed on this machine (with a Dask worker killed mid-image).
    removed = files.clean_stale(job.out)
    if removed:
        print(f"oss-compare: removed {len(removed)} temporary file(s) of killed Blender processes", flush=True)
    if len(run.blenders) > 1:
        print(f"oss-compare: warning: the workers ran different Blenders ({', '.join(sorted(run.blenders))}): "
              f"their images are not comparable pixel for pixel", file=sys.stderr)
    return None
