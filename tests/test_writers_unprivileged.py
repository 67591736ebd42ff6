"""The writer tests, again as an unprivileged user (issue 25, class 1: "as
root and as an unprivileged user"). Root passes every permission check and
owns what it writes; a user's run does not, and only there does a folder
without write permission fail (the EACCES case of test_file_writer.py).

Run as root (as CI runs), this test copies the writer tests, the module
and oss-glsl into a private folder that the user `nobody` owns (so that
the checkout's own location need not be readable by that user), makes the
null and full devices there for the user (tests/special_files.py), and
runs each suite with setpriv as that user. Run by a user, the suites
themselves already run unprivileged, so this test is skipped."""

import glob
import os
import pwd
import shutil
import subprocess
import sys
import tempfile

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, HERE)
from special_files import DEVICES_ENV, MINORS, make_device  # noqa: E402

# Each suite, and a case that must have passed in it (not skipped).
SUITES = {
    "python/test_file_writer.py": "test_a_folder_without_write_permission_keeps_the_file_and_says_eacces",
    "batch/test_writer_compare.py": "test_a_fifo_is_written_into",
    "glsl/test_output_files.py": "test_a_null_device_stays_a_character_device",
}
SUPPORT = ["special_files.py", "python/conftest.py", "batch/conftest.py"]


def _module_dir():
    for p in os.environ.get("PYTHONPATH", "").split(os.pathsep):
        if p and glob.glob(os.path.join(p, "oss.*.so")):
            return p
    pytest.fail("PYTHONPATH names no folder holding the oss module (CTest sets it to the module's build folder)")


@pytest.fixture(scope="module")
def sandbox():
    if os.geteuid() != 0:
        pytest.skip("run as a user already: the writer suites themselves are the unprivileged pass")
    if shutil.which("setpriv") is None:
        pytest.fail("setpriv (util-linux) is needed to drop root for the unprivileged pass")
    user = pwd.getpwnam("nobody")
    glsl = os.environ.get("OSS_GLSL")
    if not glsl or not os.path.isfile(glsl):
        pytest.fail(f"OSS_GLSL = {glsl!r}: expected the oss-glsl binary (CTest sets it)")
    base = tempfile.mkdtemp(prefix="oss-unprivileged-")
    try:
        for rel in list(SUITES) + SUPPORT:
            os.makedirs(os.path.join(base, "tests", os.path.dirname(rel)), exist_ok=True)
            shutil.copy(os.path.join(HERE, rel), os.path.join(base, "tests", rel))
        for tree in ("python-addon", "compare"):
            shutil.copytree(os.path.join(ROOT, tree), os.path.join(base, tree),
                            ignore=shutil.ignore_patterns("__pycache__"))
        module = os.path.join(base, "module")
        os.mkdir(module)
        for so in glob.glob(os.path.join(_module_dir(), "oss.*.so")):
            shutil.copy(so, module)
        shutil.copy(glsl, os.path.join(base, "oss-glsl"))
        devices = os.path.join(base, "devices")
        os.mkdir(devices)
        for kind in MINORS:
            make_device(os.path.join(devices, kind), kind)
        for folder, dirs, names in os.walk(base):
            for p in [folder] + [os.path.join(folder, n) for n in names]:
                os.lchown(p, user.pw_uid, user.pw_gid)
        os.chmod(base, 0o755)
        yield base, user
    finally:
        shutil.rmtree(base, ignore_errors=True)


@pytest.mark.parametrize("suite", sorted(SUITES))
def test_the_writer_suite_passes_as_an_unprivileged_user(sandbox, suite):
    base, user = sandbox
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "OSS_SOURCE_DIR")}
    env.update(PYTHONPATH=os.path.join(base, "module"), OSS_GLSL=os.path.join(base, "oss-glsl"),
               OSS_SOURCE_DIR=base, HOME=base, **{DEVICES_ENV: os.path.join(base, "devices")})
    name = os.path.splitext(os.path.basename(suite))[0]
    cmd = ["setpriv", f"--reuid={user.pw_uid}", f"--regid={user.pw_gid}", "--clear-groups", "--",
           sys.executable, "-m", "pytest", "-q", "-rA", "-p", "no:cacheprovider",
           f"--basetemp={os.path.join(base, 'tmp-' + name)}", os.path.join(base, "tests", suite)]
    r = subprocess.run(cmd, env=env, cwd=base, capture_output=True, text=True, timeout=600)
    out = r.stdout + r.stderr
    assert r.returncode == 0, out[-4000:]
    skipped = [line for line in out.splitlines() if line.startswith("SKIPPED")]
    # As a user only the root-only cases may skip; none here is.
    assert skipped == [], "\n".join(skipped)
    passed = [line for line in out.splitlines() if line.startswith("PASSED")]
    assert any(SUITES[suite] in line for line in passed), out[-4000:]
