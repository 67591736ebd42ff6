"""Runs pytest inside Blender (Debian's python3-pytest is importable there):
  blender -b --factory-startup --python-exit-code 1 --python run_pytest.py -- <pytest args>
Blender exits with pytest's status."""

import os
import sys

import pytest

args = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
code = pytest.main(["-p", "no:cacheprovider", *args])
sys.stdout.flush()
# Blender ignores SystemExit from --python; os._exit keeps the status.
os._exit(int(code))
