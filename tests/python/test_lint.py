"""The project's Python passes its lint: ruff with the rules of pyproject.toml
(pycodestyle's errors and warnings and pyflakes, lines of 120), over every
Python file of the tree. ruff comes from the project's .venv (`make deps`,
tools/venv-requirements.txt)."""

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
