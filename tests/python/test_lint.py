"""The project's Python passes its lint: ruff with the rules of pyproject.toml
(pycodestyle's errors and warnings and pyflakes, lines of 120), over every
Python file of the tree. ruff comes from the project's .venv (`make deps`,
tools/venv-requirements.txt). And its C++ is formatted as .clang-format says
(Google's style at 120 columns), checked with Debian's clang-format."""

import os
import shutil
import subprocess

import pytest

from conftest import ROOT


def _ruff():
    venv = os.path.join(ROOT, ".venv", "bin", "ruff")
    return venv if os.access(venv, os.X_OK) else shutil.which("ruff")


def test_the_python_passes_ruff():
    ruff = _ruff()
    if ruff is None:
        pytest.skip("ruff is not installed: `make deps` installs it into .venv (tools/venv-requirements.txt)")
    r = subprocess.run([ruff, "check", "--no-cache", "--output-format", "concise", "."], cwd=ROOT,
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr


# The C++ of the tree and the .clang-format that formats it. Other
# clang-format releases break some lines differently, so the check runs with
# the one `make deps` installs (Debian 12's clang-format 14).
CPP_DIRS = ("core", "plugin", "glsl", "bench", "tests")
CLANG_FORMAT_MAJOR = 14


def _cpp_files():
    for top in CPP_DIRS:
        for folder, dirs, files in os.walk(os.path.join(ROOT, top)):
            dirs[:] = [d for d in dirs if not d.startswith((".", "build")) and d != "node_modules"]
            yield from (os.path.join(folder, f) for f in sorted(files) if f.endswith((".cpp", ".h")))


def test_the_cpp_is_clang_formatted():
    exe = shutil.which("clang-format")
    if exe is None:
        pytest.skip("clang-format is not installed: `make deps` installs Debian's clang-format")
    version = subprocess.run([exe, "--version"], capture_output=True, text=True, timeout=60).stdout
    if f"version {CLANG_FORMAT_MAJOR}." not in version:
        pytest.skip(f"the formatting is checked with clang-format {CLANG_FORMAT_MAJOR} (Debian 12's), found: "
                    f"{version.strip()}")
    files = list(_cpp_files())
    assert len(files) > 50, files  # the tree's C++ was found
    r = subprocess.run([exe, "--dry-run", "-Werror", "--style=file", *files], cwd=ROOT, capture_output=True,
                       text=True, timeout=300)
    assert r.returncode == 0, "not formatted as .clang-format says (run clang-format -i on them):\n" + r.stderr[-4000:]
