"""oss-compare installed as a command: `cmake --install BUILD --component
oss-compare --prefix P` gives P/bin/oss-compare and, under
P/share/oss-material, the packages it runs (python/oss_compare, and the add-on
python/oss_material with the native module) and the scenes; moved to another
prefix, it still validates a job and renders with the add-on from there."""

import os
import shutil
import subprocess
import sys

import pytest

BUILD = os.environ.get("OSS_BUILD_DIR")
pytestmark = pytest.mark.skipif(not BUILD, reason="OSS_BUILD_DIR (the CMake build folder) is not set")


def _env():
    # Nothing from the source tree or the build: what the prefix holds only.
    return {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}


@pytest.fixture(scope="module")
def prefix(tmp_path_factory):
    first = tmp_path_factory.mktemp("install") / "prefix"
    p = subprocess.run(["cmake", "--install", BUILD, "--component", "oss-compare", "--prefix", str(first)],
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stdout + p.stderr
    moved = first.parent / "moved"
    shutil.move(str(first), str(moved))  # the script finds its files from its own location
    return moved


def test_the_tree(prefix):
    share = prefix / "share" / "oss-material"
    assert os.access(prefix / "bin" / "oss-compare", os.X_OK)
    for rel in ("python/oss_compare/cli.py", "python/oss_compare/worker.py", "python/oss_material/__init__.py",
                "python/oss_material/native.py", "scenes/character.py", "scenes/HUMAN.blend"):
        assert (share / rel).is_file(), rel
    assert list((share / "python" / "oss_material").glob("oss.cpython-*.so")), "no native module"
    assert not list(prefix.rglob("__pycache__")) and not (share / "python" / "oss_material" / "batch").exists()


def test_runs_from_the_prefix(prefix):
    share = prefix / "share" / "oss-material"
    code = ("import oss_compare.cli as c, oss_material.native as n; "
            "print(c.ADDON_DIR); print(c.SCENES_DIR); print(n.load().__file__)")
    p = subprocess.run([sys.executable, "-c", code], env=_env() | {"PYTHONPATH": str(share / "python")},
                       capture_output=True, text=True, timeout=60, cwd="/")
    assert p.returncode == 0, p.stderr
    addon_dir, scenes_dir, native = p.stdout.split()
    assert addon_dir == str(share / "python") and scenes_dir == str(share / "scenes")
    assert native.startswith(str(share / "python" / "oss_material"))
    h = subprocess.run([str(prefix / "bin" / "oss-compare"), "--help"], env=_env(), capture_output=True,
                       text=True, timeout=60, cwd="/")
    assert h.returncode == 0 and "usage: oss-compare" in h.stdout, h.stderr
    bad = subprocess.run([str(prefix / "bin" / "oss-compare"), "--models", "nope", "--out", str(prefix / "o")],
                         env=_env(), capture_output=True, text=True, timeout=60, cwd="/")
    assert bad.returncode == 2 and bad.stderr.startswith("oss-compare: error: unknown model 'nope'"), bad.stderr


@pytest.mark.skipif(not shutil.which("blender"), reason="blender not found (run make deps)")
def test_renders_from_the_prefix(prefix, tmp_path):
    # The worker builds the character from the installed scenes and renders the
    # scene-lit OSS (the add-on and its native module, installed) and Principled.
    out = tmp_path / "cmp"
    p = subprocess.run([str(prefix / "bin" / "oss-compare"), "--scene", "character", "--models", "oss,principled",
                        "--engines", "cycles", "--frames", "1", "--resolution", "32x18", "--samples", "1",
                        "--out", str(out), "--no-report"],
                       env=_env(), capture_output=True, text=True, timeout=600, cwd="/")
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    assert "thickness bake (cycles) 'Character'" in p.stdout
    assert sorted(os.listdir(out / "exr")) == ["oss_cycles_0001.exr", "principled_cycles_0001.exr"]
