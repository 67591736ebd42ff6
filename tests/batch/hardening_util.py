"""Helpers of the hardening tests that need no Blender (test_hardening_cache.py,
test_hardening_inputs.py): oss-compare and oss-fit run from this source tree
(python -m, the native module from PYTHONPATH), a stand-in Blender
(fake_blender.py), a synthetic `oss-compare --fit` run folder, and running
a command as an unprivileged user (a read-only folder is writable for root)."""

import json
import os
import resource
import shutil
import subprocess
import sys
import tempfile

import numpy as np
import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
ADDON = os.path.join(os.path.dirname(os.path.dirname(HERE)), "python-addon")
COMPARE = os.path.join(os.path.dirname(os.path.dirname(HERE)), "compare")  # oss_compare
for _path in (ADDON, COMPARE):
    if _path not in sys.path:
        sys.path.insert(0, _path)
NOBODY = 65534
MEMORY_LIMIT = 4 << 30  # the address space of each command: a reader that does not stop fails, not the machine


def env(**extra):
    path = os.pathsep.join(p for p in (COMPARE, ADDON, os.environ.get("PYTHONPATH")) if p)
    return dict(os.environ, PYTHONPATH=path, **extra)


def _limit_memory():
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY_LIMIT, MEMORY_LIMIT))


def run(tool, *args, user=None, timeout=300, **extra_env):
    """`python -m oss_compare.TOOL ARGS` (cli: oss-compare, fit_cli: oss-fit);
    user: a uid to run it as (setpriv), for the read-only cases."""
    cmd = [sys.executable, "-m", f"oss_compare.{tool}", *args]
    if user is not None:
        cmd = ["setpriv", f"--reuid={user}", f"--regid={user}", "--clear-groups", "--"] + cmd
    return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=env(**extra_env),
                          preexec_fn=_limit_memory)


def one_line_error(p, prog, *names):
    """Exit 2 and one line on stderr, 'PROG: error: ...', naming each of `names`."""
    lines = p.stderr.strip().splitlines()
    return (p.returncode == 2 and len(lines) == 1 and lines[0].startswith(f"{prog}: error:")
            and all(n in lines[0] for n in names))


def unprivileged_user():
    """The uid to run a read-only case as: None (this one) when not root;
    nobody when root and setpriv is there; else the test is skipped."""
    if os.geteuid() != 0:
        return None
    if shutil.which("setpriv") is None:
        pytest.skip("running as root, which writes into read-only folders, and setpriv (util-linux) is missing "
                    "to run the case as nobody")
    probe = subprocess.run(["setpriv", f"--reuid={NOBODY}", f"--regid={NOBODY}", "--clear-groups", "--",
                            sys.executable, "-c", "import oss_compare.job"], capture_output=True, text=True,
                           env=env(), timeout=120)
    if probe.returncode != 0:
        pytest.skip(f"running as root, which writes into read-only folders, and nobody cannot import the project "
                    f"to run the case as nobody: {(probe.stderr.strip().splitlines() or ['?'])[-1]}")
    return NOBODY


@pytest.fixture
def shared():
    """A folder that nobody can enter and write (pytest's own are root's,
    mode 0700), removed afterwards (read-only folders in it included)."""
    base = tempfile.mkdtemp(prefix="oss-hardening-")
    os.chmod(base, 0o777)
    yield base
    for folder, dirs, _ in os.walk(base):
        for d in dirs:
            os.chmod(os.path.join(folder, d), 0o755)
    shutil.rmtree(base, ignore_errors=True)


def fake_blender(folder):
    """An executable stand-in for Blender in `folder` (fake_blender.py, run by this Python)."""
    path = os.path.join(folder, "fake-blender")
    with open(path, "w") as f:
        f.write(f"#!/bin/sh\nexec {sys.executable} {os.path.join(HERE, 'fake_blender.py')} \"$@\"\n")
    os.chmod(path, 0o755)
    return path


def write_exr(path, pixels):
    import OpenImageIO as oiio
    h, w, c = pixels.shape
    out = oiio.ImageOutput.create("exr")
    out.open(path, oiio.ImageSpec(w, h, c, oiio.FLOAT))
    out.write_image(pixels.astype(np.float32))
    out.close()


def fake_fit_run(out, frames=(1, 61), width=8, height=6):
    """The folder of an `oss-compare --fit` run, made up: per frame a capture
    (fit/capture_FRAME.npz, this version's format, one point light) and a
    ground truth (exr/groundtruth_cycles_FRAME.exr) of random colours."""
    from oss_compare import capture
    os.makedirs(os.path.join(out, "fit"), exist_ok=True)
    os.makedirs(os.path.join(out, "exr"), exist_ok=True)
    rng = np.random.default_rng(0)
    n = width * height
    light = {"type": "point", "position": (0.0, -2.0, 1.5), "direction": (0.0, 1.0, 0.0),
             "color": (1.0, 1.0, 1.0), "power": 100.0}
    for frame in frames:
        P = rng.uniform(-0.2, 0.2, (n, 3)) + (0.0, 0.0, 1.0)
        N = np.tile([0.0, -1.0, 0.0], (n, 1))
        meta = {"format": capture.FORMAT, "version": capture.VERSION, "frame": frame, "width": width,
                "height": height, "camera": "Camera", "lights": [light], "light_names": ["Key"],
                "regions": ["face", "hands"], "ranges": {}, "blender": "none",
                "key_light": {"name": "Key", "position": light["position"], "color": light["color"],
                              "power": 100.0, "L_per_W": 0.01, "L": 1.0}}
        np.savez_compressed(os.path.join(out, "fit", f"capture_{frame:04d}.npz"), P=P, N=N, V=N,
                            T=np.tile([1.0, 0.0, 0.0], (n, 1)), thickness=np.full(n, 0.1),
                            visibility=np.ones((n, 1)), index=np.arange(n), region=np.ones(n, dtype=np.int32),
                            meta=np.array(json.dumps(meta)))
        truth = np.concatenate([rng.uniform(0.1, 0.5, (height, width, 3)), np.ones((height, width, 1))], axis=2)
        write_exr(os.path.join(out, "exr", f"groundtruth_cycles_{frame:04d}.exr"), truth)
    return out
