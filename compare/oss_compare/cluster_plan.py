"""oss-compare's Dask options and its chunks (cluster.py runs them): the
--scheduler address, the options that tune the Dask backend, and the plan of
tasks, each one Blender process over some frames of one engine. Plain Python:
it imports neither Dask nor Blender."""

import ipaddress
import os
import re

from . import job as jobs
from . import runner
from .dask_task import BlenderNotFound, resolve_blender

_HOST = re.compile(r"[A-Za-z0-9_](?:[A-Za-z0-9_.\-]*[A-Za-z0-9_])?")  # a host name or an IPv4 address


def parse_scheduler(text):
    """'local:N' -> ('local', N); 'tcp://HOST:PORT' -> ('tcp', text), HOST a
    name, an IPv4 address or a bracketed IPv6 address ([::1]), PORT 1 to
    65535. Anything else is a one-line error naming --scheduler."""
    expected = (f"--scheduler '{text}': expected tcp://HOST:PORT (a running `dask scheduler`) or local:N (a "
                f"LocalCluster of N workers on this machine); an IPv6 HOST in brackets: tcp://[::1]:8786")
    m = re.fullmatch(r"local:(\d{1,3})", text.strip())
    if m:
        n = int(m.group(1))
        if not 1 <= n <= 64:
            raise jobs.JobError(f"--scheduler '{text}': local:N takes 1 to 64 workers")
        return "local", n
    m = re.fullmatch(r"tcp://(?:\[([0-9A-Fa-f:.]+)\]|([^\[\]:/]+)):(\d{1,5})", text.strip())
    if not m:
        raise jobs.JobError(expected)
    v6, host, port = m.groups()
    if v6:
        try:
            ipaddress.IPv6Address(v6)
        except ValueError:
            raise jobs.JobError(expected) from None
    elif not _HOST.fullmatch(host):
        raise jobs.JobError(expected)
    if not 1 <= int(port) <= 65535:
        raise jobs.JobError(f"--scheduler '{text}': port {port} is outside 1 to 65535")
    return "tcp", text.strip()


def check_args(args, job):
    """Parses --scheduler, --retries, --task-frames and --scratch into args
    (args.cluster, ints); the output folder becomes absolute: the shared
    folder must have the same path on every machine."""
    args.cluster = parse_scheduler(args.scheduler)
    args.retries = (runner.DEFAULT_RETRIES if args.retries is None
                    else jobs._positive_int(args.retries, "--retries", 0, 100))
    if args.task_frames is not None:
        args.task_frames = jobs._positive_int(args.task_frames, "--task-frames", 1, 1 << 20)
    if job.jobs != 1:
        raise jobs.JobError("jobs splits the frames over local Blender processes; with --scheduler the cluster's "
                            "workers do (--task-frames sets the frames per task): give one of them")
    if args.scratch is not None:
        if not args.scratch.strip():
            raise jobs.JobError(f"--scratch '{args.scratch}': expected a folder on each worker")
        if args.cluster[0] == "local":
            args.scratch = os.path.abspath(args.scratch)
    job.out = os.path.abspath(job.out)
    if args.cluster[0] == "local":  # the workers are this machine: its Blender is theirs
        try:
            resolve_blender(args.blender)
        except BlenderNotFound as exc:
            raise jobs.JobError(f"{exc} (make deps installs it)") from None


def plan_tasks(todo, n_workers, task_frames=None):
    """The chunks: per engine, its frames split evenly over the workers
    (round robin, as --jobs does) or in runs of task_frames; a chunk is every
    model of its frames, [[engine, model, frame], ...]."""
    tasks = []
    for engine in jobs.ENGINES:
        mine = [list(i[:3]) for i in todo if i[0] == engine]
        frames = sorted({i[2] for i in mine})
        if not frames:
            continue
        if task_frames:
            groups = [frames[k:k + task_frames] for k in range(0, len(frames), task_frames)]
        else:
            n = max(1, min(len(frames), n_workers))
            groups = [frames[k::n] for k in range(n)]
        for group in groups:
            tasks.append([i for i in mine if i[2] in group])
    return tasks


