"""What the tests that kill oss-compare and its Blenders share (test_hardening.py,
test_dask.py): a process's /proc entries, read by pid and start time (a pid may
be reused), and the temporaries a run may leave in its output folder."""

import os


def pid_stat(pid):
    """/proc/PID/stat after the command name: [state, ppid, ...]; [19] is the start time. None if gone."""
    try:
        return open(f"/proc/{pid}/stat").read().rsplit(")", 1)[1].split()
    except OSError:
        return None


def pid_cmdline(pid):
    """/proc/PID/cmdline, its arguments joined by spaces; '' if gone."""
    try:
        return open(f"/proc/{pid}/cmdline", "rb").read().replace(b"\0", b" ").decode(errors="replace")
    except OSError:
        return ""


def alive(pid, started):
    """The process pid that started at `started` (pid_stat's [19]) is alive: not gone, reused or a zombie."""
    st = pid_stat(pid)
    return st is not None and st[19] == started and st[0] not in "ZX"


def temporaries(out):
    """Every temporary or plan file left anywhere in the output folder."""
    return [os.path.join(d, f) for d, _, fs in os.walk(out) for f in fs if ".tmp" in f or f.startswith(".plan-")]
