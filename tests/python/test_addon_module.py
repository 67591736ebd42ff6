"""The module the add-on's packages carry (<build>/plugin/addon, target
oss_addon_python): the full module's bindings without the fit's solver, so
that it needs no shared library beyond what Blender's Debian package pulls in
(Debian's static libceres.a brings libglog, SuiteSparse, LAPACK and BLAS)."""

import glob
import os
import re
import subprocess
import sys

import pytest

import oss

ADDON_DIR = os.path.join(os.path.dirname(oss.__file__), "addon")
SOLVER_LIBS = re.compile(r"ceres|glog|gflags|cholmod|cxsparse|suitesparse|spqr|lapack|blas|metis|camd|colamd|amd\.so")


def _needed(path):
    out = subprocess.run(["readelf", "-d", path], check=True, capture_output=True, text=True).stdout
    return re.findall(r"\(NEEDED\)\s+Shared library: \[([^\]]+)\]", out)


def _addon_module():
    found = glob.glob(os.path.join(ADDON_DIR, "oss.*.so"))
    if not found:
        pytest.skip(f"no add-on module in {ADDON_DIR} (build the target oss_addon_python)")
    return found[0]


def test_the_addon_module_links_no_solver_library():
    needed = _needed(_addon_module())
    assert needed and not [n for n in needed if SOLVER_LIBS.search(n)], needed
    # What it does need, the full module needs too: only the solver's are gone.
    assert set(needed) <= set(_needed(oss.__file__))


def test_the_addon_module_has_every_binding_and_says_why_it_cannot_fit():
    code = ("import oss, sys; assert not oss.FIT_AVAILABLE\n"
            "try:\n    oss.fit_parameters(model='oss', mode='scene')\n"
            "    oss.fit(model='bssrdf', material=oss.Material('skin1'), P=[[0,0,0]], N=[[0,0,1]], T=[[1,0,0]],"
            " V=[[0,0,1]], target=[[0.1,0.1,0.1]], lights=[oss.Light()], mode='scene')\n"
            "except RuntimeError as e:\n    print('ERR', e)\n"
            "print('NAMES', ' '.join(sorted(n for n in dir(oss) if not n.startswith('_'))))\n")
    env = dict(os.environ, PYTHONPATH=os.path.dirname(_addon_module()))
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True, env=env).stdout
    assert "ERR fit: the Blender add-on's module has no solver" in out, out
    names = next(line for line in out.splitlines() if line.startswith("NAMES ")).split()[1:]
    assert names == sorted(n for n in dir(oss) if not n.startswith("_"))
