"""oss-compare on a Dask cluster (--scheduler), at a tiny size: a LocalCluster
of 2 workers renders the same images and metrics as one process; a Blender
killed mid-image and a Dask worker killed mid-run are retried on another
worker, leave nothing half-written and no process behind; SIGTERM of
oss-compare cancels the cluster's tasks; a separate `dask scheduler` and
`dask worker` render with --scratch (no shared folder), --fit's captures
and fitted rows too, and kill -9 of oss-compare stops that worker's Blender.

Tolerances: Cycles renders with the plan's seeds, so the same image is the
same on any worker up to the order of Cycles' float sums across its threads
(the closures' images: measured at most 1.2e-7, as between two single-process
runs; allowed: 1e-6 absolute + 1e-5 relative, as in test_compare). The ground
truth's random walk has samples many times its pixel's mean, and a sum's
rounding scales with its largest term: measured up to 5.7e-7 between two
single-process runs and 1.8e-6 (relative 2e-5) between one process and the
cluster, whose two Blenders share the cores; allowed: 1e-5 absolute + 1e-4
relative, the metrics' relative tolerance. EEVEE (llvmpipe) measured
identical, allowed 3e-3 absolute, the EEVEE tolerance of the scene-lit
Blender tests (PLAIN_TOL)."""

import json
import os
import shutil
import signal
import socket
import subprocess
import threading
import time

import numpy as np
import pytest

from proc_util import alive, pid_cmdline, pid_stat, temporaries

pytest.importorskip("distributed", reason="python3-distributed is missing (make deps installs it)")

OSS_COMPARE = os.environ.get("OSS_COMPARE", "oss-compare")
# The tiny comparison of test_compare (scene-lit oss with its bake, the
# paper's oss, Principled with subsurface, the seeded ground truth), frame 1.
TINY = ["--models", "oss,oss-exact,principled-sss,groundtruth", "--engines", "eevee,cycles", "--frames", "1",
        "--resolution", "96x54", "--samples", "2", "--groundtruth-samples", "8"]
# The fault runs: Cycles only (cheap), four frames in two tasks of four images.
FAULT = ["--models", "oss-exact,principled", "--engines", "cycles", "--frames", "1,31,61,91",
         "--resolution", "48x27", "--samples", "1"]
CYCLES_ATOL, CYCLES_RTOL, EEVEE_ATOL = 1e-6, 1e-5, 3e-3
TRUTH_ATOL, TRUTH_RTOL = 1e-5, 1e-4  # the random walk's ground truth (and its halves)


def run(*args, env=None, check=True, timeout=600):
    p = subprocess.run([OSS_COMPARE, *args], capture_output=True, text=True, env=env, timeout=timeout)
    if check and p.returncode != 0:
        raise AssertionError(f"oss-compare {' '.join(args)} -> {p.returncode}\n{p.stdout[-3000:]}\n{p.stderr[-3000:]}")
    return p


def pixels(path):
    import OpenImageIO as oiio
    inp = oiio.ImageInput.open(path)
    assert inp is not None, path
    px = inp.read_image(0, 0, 0, inp.spec().nchannels, "float")
    inp.close()
    assert px is not None, path
    return np.asarray(px)


def images(out):
    """Relative paths of the EXRs (halves too) under out/exr."""
    exr = os.path.join(out, "exr")
    return sorted(os.path.relpath(os.path.join(d, f), exr) for d, _, fs in os.walk(exr) for f in fs)


# -- processes, by pid and start time (a pid may be reused; proc_util) --

def descendants(roots):
    """{(pid, start): (ppid, cmdline)} of the live processes below the roots."""
    table = {}
    for name in os.listdir("/proc"):
        if name.isdigit():
            st = pid_stat(int(name))
            if st and st[0] not in "ZX":
                table[int(name)] = (int(st[1]), st[19])
    found, frontier, known = {}, set(roots), set(roots)
    while frontier:
        frontier = {pid for pid, (ppid, _) in table.items() if ppid in frontier and pid not in known}
        known |= frontier
        for pid in frontier:
            found[(pid, table[pid][1])] = (table[pid][0], pid_cmdline(pid))
    return found


class Census(threading.Thread):
    """Every process seen below the roots while it runs (polled)."""

    def __init__(self, *roots):
        super().__init__(daemon=True)
        self.roots, self.seen, self.halt = list(roots), {}, threading.Event()

    def run(self):
        while not self.halt.wait(0.1):
            self.seen.update(descendants(self.roots))

    def stop(self):
        self.halt.set()
        self.join()
        self.seen.update(descendants(self.roots))

    def blenders(self):
        return {k: v for k, v in self.seen.items() if "blender" in v[1] and "worker.py" in v[1]}

    def now_blenders(self):
        return {k: v for k, v in descendants(self.roots).items() if "blender" in v[1] and "worker.py" in v[1]}


def survivors(procs, wait=10.0):
    """Those of procs still alive after `wait` seconds (a killed process takes a moment to go)."""
    deadline = time.monotonic() + wait
    while True:
        left = [k for k in procs if alive(*k)]
        if not left or time.monotonic() > deadline:
            for pid, _ in left:  # leave no orphan when the test fails
                os.kill(pid, signal.SIGKILL)
            return left
        time.sleep(0.2)


def plan_frames(cmd):
    """The frames of a Blender worker, from its plan (the last argument)."""
    try:
        with open(cmd.split()[-1]) as f:
            return sorted({i[2] for i in json.load(f)["images"]})
    except (OSError, ValueError):  # the plan of a Blender that has just ended
        return [None]


def start(args, env=None):
    return subprocess.Popen([OSS_COMPARE, *args], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            start_new_session=True, env=env)


def start_fault_run(out, slow):
    """The fault run on a LocalCluster of 2 workers into `out`, the images that
    `slow` names slowed (OSS_COMPARE_SLOW_IN), and a Census of its processes,
    started: (proc, census)."""
    proc = start([*FAULT, "--scheduler", "local:2", "--out", out], env=dict(os.environ, OSS_COMPARE_SLOW_IN=slow))
    census = Census(proc.pid)
    census.start()
    return proc, census


# -- the tests --

def test_local_cluster_renders_the_same_images_and_metrics_as_one_process(tmp_path):
    one, dask = str(tmp_path / "one"), str(tmp_path / "dask")
    run(*TINY, "--out", one)
    p = run(*TINY, "--scheduler", "local:2", "--out", dask)
    assert "Dask workers: 2 on " in p.stdout and "2 task(s) on 2 Dask worker(s)" in p.stdout
    assert "[7/7]" in p.stdout and "[task 2/2]" in p.stdout and "left)" in p.stdout
    assert images(one) == images(dask) and len(images(one)) == 9  # 7 images and the truth's two halves
    identical, worst = 0, 0.0
    for rel in images(one):
        a, b = pixels(os.path.join(one, "exr", rel)), pixels(os.path.join(dask, "exr", rel))
        assert a.shape == b.shape, rel
        if "groundtruth_" in rel:
            assert np.allclose(a, b, rtol=TRUTH_RTOL, atol=TRUTH_ATOL), (rel, float(np.abs(a - b).max()))
        elif "_cycles_" in rel:
            assert np.allclose(a, b, rtol=CYCLES_RTOL, atol=CYCLES_ATOL), (rel, float(np.abs(a - b).max()))
        else:
            assert float(np.abs(a - b).max()) <= EEVEE_ATOL, rel
        identical += np.array_equal(a, b)
        worst = max(worst, float(np.abs(a - b).max()))
    print(f"{identical} of {len(images(one))} images bit-identical, largest difference {worst:.3g}")
    m1, m2 = (json.load(open(os.path.join(d, "metrics.json"))) for d in (one, dask))
    assert m2["failed"] == [] and m2["missing_timings"] == [] and m2["blender"] == m1["blender"]
    rows1 = {(r["model"], r["engine"]): r for r in m1["metrics"]}
    rows2 = {(r["model"], r["engine"]): r for r in m2["metrics"]}
    assert rows1.keys() == rows2.keys() and len(rows1) == 6
    for key, r in rows1.items():
        for name in ("rmse", "psnr", "ssim"):
            assert r[name] == pytest.approx(rows2[key][name], rel=1e-4, abs=1e-6), (key, name)
    assert m2["groundtruth_noise_rmse"] == pytest.approx(m1["groundtruth_noise_rmse"], rel=1e-4)
    assert {(t["model"], t["engine"]) for t in m1["timing"]} == {(t["model"], t["engine"]) for t in m2["timing"]}
    bakes = lambda m: sorted((b["engine"], b["object"], b["mean"]) for b in m["thickness_bake"])
    # The same bake in both: its mean thickness to 1e-9 relative (the bake at the evaluated mesh's
    # vertices measured 1e-10 apart between the one-process run and the cluster's).
    assert [k[:2] for k in bakes(m1)] == [k[:2] for k in bakes(m2)]
    assert [k[2] for k in bakes(m1)] == pytest.approx([k[2] for k in bakes(m2)], rel=1e-9)
    # Resuming on the cluster: nothing left to render, no task submitted.
    again = run(*TINY, "--scheduler", "local:2", "--out", dask, "--no-report")
    assert "(7 already complete)" in again.stdout and "task(s)" not in again.stdout


def test_a_killed_blender_and_a_killed_dask_worker_are_retried_elsewhere(tmp_path):
    out = str(tmp_path / "cmp")
    # Each principled image sleeps 3 s inside the image (after OSS_START, before
    # its render): the moments to kill a Blender mid-image and a worker mid-run.
    proc, census = start_fault_run(out, "principled:cycles:*:3")
    log, killed_blender, killed_worker = [], None, None
    for line in proc.stdout:
        log.append(line)
        if killed_blender is None and "oss-exact      cycles frame    1:" in line:
            # The worker of frames 1 and 61 now sleeps in principled frame 1: kill its Blender.
            time.sleep(0.2)
            for (pid, st), (ppid, cmd) in census.now_blenders().items():
                if plan_frames(cmd)[0] == 1:
                    killed_blender = (pid, st)
                    os.kill(pid, signal.SIGKILL)
        elif killed_worker is None and "oss-exact      cycles frame   31:" in line:
            # The worker of frames 31 and 91 sleeps in principled 31: kill the Dask worker itself.
            time.sleep(0.2)
            for (pid, st), (ppid, cmd) in census.now_blenders().items():
                if plan_frames(cmd)[0] == 31:
                    killed_worker = next(k for k in census.seen if k[0] == ppid)
                    os.kill(ppid, signal.SIGKILL)
    proc.wait(timeout=300)
    census.stop()
    text = "".join(log)
    assert proc.returncode == 0, text[-4000:]
    assert killed_blender and killed_worker, text[-4000:]
    assert "Blender died in principled cycles frame 1 (status -9)" in text
    assert "failed: its Dask worker tcp://" in text and "died" in text
    assert "retrying 1 image(s) on another worker (attempt 2 of 3)" in text
    assert "[8/8]" in text
    exr = os.path.join(out, "exr")
    assert images(out) == sorted(f"{m}_cycles_{f:04d}.exr" for m in ("oss-exact", "principled")
                                 for f in (1, 31, 61, 91))
    assert all(pixels(os.path.join(exr, f)).shape == (27, 48, 4) for f in images(out))
    assert not temporaries(out), temporaries(out)
    metrics = json.load(open(os.path.join(out, "metrics.json")))
    assert metrics["failed"] == [] and metrics["missing_timings"] == []
    # The killed worker's Blender died with it; every Blender and Dask worker of the run is gone.
    assert len(census.blenders()) >= 4, census.blenders()
    assert not survivors(census.seen), [census.seen[k] for k in census.seen if alive(*k)]
    assert not alive(*killed_worker) and not alive(*killed_blender)


def test_an_image_that_always_crashes_fails_for_good_and_the_report_lists_it(tmp_path):
    out = str(tmp_path / "cmp")
    env = dict(os.environ, OSS_COMPARE_CRASH_IN="principled:cycles:31")
    p = run(*FAULT, "--frames", "1,31", "--scheduler", "local:2", "--retries", "1", "--out", out, env=env,
            check=False)
    assert p.returncode == 1, p.stdout[-3000:] + p.stderr[-3000:]
    assert "attempt 2 of 2" in p.stdout and "1 image(s) failed" in p.stderr
    failed = json.load(open(os.path.join(out, "metrics.json")))["failed"]
    assert [(f["model"], f["frame"], f["attempts"]) for f in failed] == [("principled", 31, 2)]
    assert "Blender exited with status" in failed[0]["error"] and len(failed[0]["workers"]) == 2
    assert "<h2>Failed images</h2>" in open(os.path.join(out, "index.html")).read()
    assert images(out) == ["oss-exact_cycles_0001.exr", "oss-exact_cycles_0031.exr", "principled_cycles_0001.exr"]
    assert not temporaries(out)


def test_sigterm_of_oss_compare_cancels_the_cluster_and_its_blenders(tmp_path):
    out = str(tmp_path / "cmp")
    proc, census = start_fault_run(out, "principled:cycles:*:30")
    log = []
    for line in proc.stdout:
        log.append(line)
        if line.startswith("[2/8]"):  # both workers are inside a 30 s principled image
            time.sleep(0.5)
            assert len(census.now_blenders()) == 2, "".join(log)
            proc.send_signal(signal.SIGTERM)
    proc.wait(timeout=60)
    census.stop()
    text = "".join(log)
    assert proc.returncode == 143, text[-3000:]
    assert "SIGTERM: cancelled the cluster's tasks; every Blender of the run has stopped" in text
    assert census.blenders() and not survivors(census.seen, wait=5)
    assert not temporaries(out) and len(images(out)) == 2
    p = run(*FAULT, "--scheduler", "local:2", "--out", out, "--no-report")
    assert "(2 already complete)" in p.stdout and len(images(out)) == 8


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def dask_cluster(tmp_path):
    """A `dask scheduler` and one `dask worker` (one process, one thread), as
    on two machines; PYTHONPATH (the project) comes from the test's environment.
    Yields the scheduler's address and the worker's process."""
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    logs = open(tmp_path / "dask.log", "w")
    dask = shutil.which("dask")
    if dask is None:
        pytest.skip("the dask command is missing (python3-distributed; make deps installs it)")
    scheduler = subprocess.Popen([dask, "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"],
                                 stdout=logs, stderr=logs, start_new_session=True, cwd=str(tmp_path))
    # The worker's Blenders see the worker's environment, not oss-compare's: each
    # principled image sleeps 30 s there (the other test's first run has none).
    worker = subprocess.Popen([dask, "worker", address, "--nworkers", "1", "--nthreads", "1", "--no-dashboard",
                               "--local-directory", str(tmp_path / "dw")],
                              stdout=logs, stderr=logs, start_new_session=True, cwd=str(tmp_path),
                              env=dict(os.environ, OSS_COMPARE_SLOW_IN="principled:cycles:*:30"))
    try:
        yield address, worker
    finally:
        for p in (worker, scheduler):
            if p.poll() is None:
                os.killpg(p.pid, signal.SIGTERM)
        for p in (worker, scheduler):
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait()
        logs.close()


def test_a_separate_scheduler_and_worker_with_scratch_and_kill_9_of_oss_compare(tmp_path, dask_cluster):
    address, worker = dask_cluster
    out, scratch = str(tmp_path / "cmp"), str(tmp_path / "scratch")
    # No shared folder: the worker renders under --scratch and the images come back.
    p = run("--models", "oss-exact,groundtruth", "--engines", "cycles", "--frames", "1", "--resolution", "48x27",
            "--samples", "1", "--groundtruth-samples", "2", "--scheduler", address, "--scratch", scratch,
            "--out", out, "--no-report")
    assert "Dask workers: 1 on " in p.stdout and "[2/2]" in p.stdout
    assert images(out) == ["groundtruth_cycles_0001.exr", "halves/groundtruth_cycles_0001_a.exr",
                           "halves/groundtruth_cycles_0001_b.exr", "oss-exact_cycles_0001.exr"]
    assert os.listdir(scratch) == [] and not temporaries(out)
    timed = [json.loads(line) for line in open(os.path.join(out, "timings.jsonl"))]
    assert sorted(r["path"] for r in timed if "kind" not in r) == [
        os.path.join(out, "exr", "groundtruth_cycles_0001.exr"), os.path.join(out, "exr", "oss-exact_cycles_0001.exr")]
    # --fit on the cluster: the captures render there and come back, the fit
    # runs here between the two passes, the fitted rows render there.
    fit_out = str(tmp_path / "fit")
    p = run("--models", "oss,oss-exact,groundtruth", "--engines", "eevee", "--frames", "1,61", "--camera", "closeup",
            "--resolution", "48x27", "--samples", "1", "--groundtruth-samples", "2", "--scheduler", address,
            "--scratch", scratch, "--fit", "--out", fit_out, "--no-report")
    assert "fitting oss, oss-exact on frame(s) 1; held out 61" in p.stdout, p.stdout
    assert sorted(os.listdir(os.path.join(fit_out, "fit"))) == [
        "capture_0001.npz", "capture_0061.npz", "oss-exact-fitted.json", "oss-fitted.json"]
    assert {"oss-fitted_eevee_0001.exr", "oss-fitted_eevee_0061.exr", "oss-exact-fitted_eevee_0061.exr"} <= \
        set(images(fit_out))
    assert os.listdir(scratch) == [] and not temporaries(fit_out)
    # kill -9 of oss-compare mid-image: the scheduler releases its tasks and the
    # worker's watcher kills the Blender (which is not oss-compare's child).
    proc = start([*FAULT, "--scheduler", address, "--out", str(tmp_path / "shared")])
    census = Census(worker.pid)
    census.start()
    for line in proc.stdout:
        if line.startswith("[1/8]"):
            time.sleep(0.5)
            break
    blenders = census.now_blenders()
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    census.stop()
    assert blenders, "no Blender of the run was found under the Dask worker"
    assert not survivors(list(blenders), wait=10)
    assert worker.poll() is None  # the worker itself lives on


@pytest.mark.parametrize("args,message", [
    (["--retries", "2"], "--retries needs --scheduler"),
    (["--scratch", "/tmp"], "--scratch needs --scheduler"),
    (["--scheduler", "local"], "expected tcp://HOST:PORT (a running `dask scheduler`) or local:N"),
    (["--scheduler", "local:0"], "local:N takes 1 to 64 workers"),
    (["--scheduler", "local:2", "--jobs", "2"], "with --scheduler the cluster's workers do"),
    (["--scheduler", "local:2", "--retries", "-1"], "retries '-1': expected an integer from 0 to 100"),
    (["--scheduler", "local:2", "--blender", "/nonexistent/blender"], "Blender '/nonexistent/blender' not found"),
])
def test_bad_cluster_options_are_one_line_errors(tmp_path, args, message):
    p = run(*args, "--out", str(tmp_path / "cmp"), check=False, timeout=120)
    assert p.returncode == 2 and message in p.stderr and p.stderr.startswith("oss-compare: error:"), p.stderr
    assert len(p.stderr.strip().splitlines()) == 1


def test_chunks_split_each_engine_s_frames_over_the_workers():
    from oss_compare import cluster_plan
    todo = [(e, m, f, "") for f in (1, 31, 61, 91) for e in ("eevee", "cycles") for m in ("oss", "principled")]
    tasks = cluster_plan.plan_tasks(todo, 2)
    assert [sorted({i[2] for i in t}) for t in tasks] == [[1, 61], [31, 91], [1, 61], [31, 91]]
    assert [t[0][0] for t in tasks] == ["eevee", "eevee", "cycles", "cycles"]
    assert sorted(tuple(i) for t in tasks for i in t) == sorted(i[:3] for i in todo)
    assert [len(t) for t in cluster_plan.plan_tasks(todo, 2, task_frames=3)] == [6, 2, 6, 2]
    assert len(cluster_plan.plan_tasks(todo, 16)) == 8  # never more tasks than frames
