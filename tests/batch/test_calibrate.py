"""The slab calibration of the OSS presets (oss_compare.calibrate, `make
presets`): its adding-doubling targets, its model albedos read from the core,
the fit's outcome on Skin1, and that the committed presets/calibrated files
are what a fresh calibration gives (or a one-line problem naming the file).
Needs iadpython (.venv; skipped with the reason without it); a few seconds a
preset."""

import glob
import json
import math
import os
import shutil
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
for site in glob.glob(os.path.join(os.environ.get("OSS_VENV", os.path.join(ROOT, ".venv")), "lib", "python3*",
                                   "site-packages")):
    if site not in sys.path:
        sys.path.append(site)
pytest.importorskip("iadpython", reason="iadpython is not installed (make deps puts it into .venv)")

import oss  # noqa: E402
from oss_compare import calibrate  # noqa: E402

SKIN1 = {"sigma_a": (0.032, 0.17, 0.48), "sigma_s": (0.74, 0.88, 1.01), "eta": 1.3}
COMMITTED = os.path.join(ROOT, "presets", "calibrated")


def test_the_semi_infinite_reflectance_is_near_the_dipole_s_and_below_it():
    """Adding-doubling against the diffusion dipole's total diffuse
    reflectance (Jensen et al. 2001, the core's R_d_total) on Skin1: the
    dipole is an approximation of the same medium, known to overestimate
    low-albedo channels; measured 0.991, 0.922, 0.866 of it."""
    front = calibrate.targets(SKIN1)["front"]
    dipole = oss.R_d_total(sigma_a=SKIN1["sigma_a"], sigma_s=SKIN1["sigma_s"], eta=SKIN1["eta"])
    ratios = [f / d for f, d in zip(front, dipole)]
    print("adding-doubling / dipole:", [round(r, 4) for r in ratios])
    assert all(0.8 < r < 1.02 for r in ratios)
    assert ratios[0] > ratios[1] > ratios[2]  # the albedo falls from red to blue, and the dipole's error grows


def test_a_thicker_slab_transmits_less_and_none_through_the_semi_infinite_one():
    back = calibrate.targets(SKIN1)["back"]
    thick = calibrate.THICKNESSES_MM
    for c in range(3):
        assert all(back[a][c] > back[b][c] for a, b in zip(thick, thick[1:]))
    assert calibrate.slab(0.032, 0.74, 1.3, calibrate.SEMI_INFINITE_MM)[1] < 1e-12


def test_the_model_albedos_are_the_core_s_eq_5_and_its_far_side_term():
    """Front: f_d(d) rho_d (eq. 5 and 6, rho_s 0); back: the ratio between two
    thicknesses is exp(-sigma_tr dt), sigma_tr the dipole's (the scene-lit
    far-side term exp(-sigma_tr t_mm))."""
    m = oss.Material(**dict(oss.Material("skin1").to_dict(), d=2.0, rho_d=0.7, rho_ts=0.05))
    a = calibrate.model_albedos(oss, m)
    fd = oss.f_d(sigma_a=SKIN1["sigma_a"], sigma_s=SKIN1["sigma_s"], d=2.0)
    for c in range(3):
        assert a["front"][c] == pytest.approx(0.7 * fd[c], rel=1e-9)
    sigma_tr = oss.dipole_constants(sigma_a=SKIN1["sigma_a"], sigma_s=SKIN1["sigma_s"], eta=1.3)["sigma_tr"]
    t0, t1 = calibrate.THICKNESSES_MM[:2]
    for c in range(3):
        assert a["back"][t1][c] / a["back"][t0][c] == pytest.approx(math.exp(-sigma_tr[c] * (t1 - t0)), rel=1e-9)
        assert a["back"][t0][c] == pytest.approx(fd[c] * 20 * 0.05 * math.exp(-sigma_tr[c] * t0), rel=1e-9)


def test_skin1_s_calibration_brings_its_front_albedo_to_the_medium_s():
    """The paper's Skin1 OSS reflects (0.60, 1.10, 1.52) of the medium's
    albedo, red to blue: the grey skin. Calibrated, each channel is within
    20% (measured 0.984, 1.159, 0.877: OSS's f_d cannot take the medium's
    hue exactly), the fit's cost is below half the paper values' own, and
    rho_ts, the medium and Ward's lobe keep the paper's values."""
    fitted, record = calibrate.calibrate(oss, "skin1")
    before, after = record["ratios_before"]["front"], record["ratios_after"]["front"]
    print("front albedo / adding-doubling, paper:", before, "calibrated:", after, "values:", record["values"])
    assert before[0] < 0.7 and before[2] > 1.4
    assert all(0.85 < r < 1.2 for r in after)
    paper = oss.Material("skin1-paper")
    cost_before = 0.5 * sum(r * r for r in calibrate._residuals(calibrate.model_albedos(oss, paper),
                                                                calibrate.targets(SKIN1)))
    assert record["cost"] < 0.5 * cost_before
    assert record["setup_version"] == calibrate.SETUP_VERSION
    assert (fitted.sigma_a, fitted.rho_s, fitted.rho_ts) == (paper.sigma_a, paper.rho_s, paper.rho_ts)


def _run(*args):
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([os.path.join(ROOT, "compare")] + sys.path))
    return subprocess.run([sys.executable, "-m", "oss_compare.calibrate", *args], capture_output=True, text=True,
                          env=env, timeout=600)


def test_the_committed_calibrated_presets_are_current():
    """`make presets` was run after the last change to the calibration: a
    fresh one reproduces every committed file (its albedos to CHECK_RTOL,
    its values to VALUE_RTOL)."""
    p = _run("--check", "--out", COMMITTED)
    assert p.returncode == 0, p.stderr
    names = {q["name"] for q in oss.presets() if q["paper"]}
    assert len(names) == 14
    assert {f"{n}_oss.json" for n in names} | {f"{n}_oss_exact.json" for n in names} <= set(os.listdir(COMMITTED))


def test_the_core_s_table_holds_the_committed_files_values():
    """core/src/presets_calibrated.inc, what oss.presets() and every layer
    read, is the table the committed files give (checked by --check with
    the default --out), and each calibrated preset renders their d and
    rho_d: oss.Material("skin1") is the file's material."""
    table = os.path.join(ROOT, calibrate.DEFAULT_TABLE)
    assert calibrate.check_table(oss, COMMITTED, table) == []
    for q in oss.presets():
        if not q["paper"]:
            continue
        f = oss.load_preset_file(os.path.join(COMMITTED, f"{q['name']}_oss.json"))
        m = oss.Material(q["name"])
        assert (m.d, m.rho_d) == (f.material.d, f.material.rho_d), q["name"]
        assert f.base_preset == q["paper"]


def test_a_stale_table_is_named_in_one_line(tmp_path):
    table = tmp_path / "presets_calibrated.inc"
    text = open(os.path.join(ROOT, calibrate.DEFAULT_TABLE)).read()
    table.write_text(text.replace("4.724756919096207", "4.7"))
    p = _run("--check", "--out", COMMITTED, "--presets", "skin1", "--table", str(table))
    assert p.returncode == 1
    assert p.stderr.strip() == f"{table}: not the values of {COMMITTED}'s files (run make presets)", p.stderr


def test_a_stale_or_missing_file_is_named_in_one_line(tmp_path):
    for name in ("skin1_oss.json", "skin1_oss_exact.json"):
        shutil.copy(os.path.join(COMMITTED, name), tmp_path / name)
    data = json.loads((tmp_path / "skin1_oss.json").read_text())
    data["values"]["d"] = data["values"]["d"] * 1.01
    (tmp_path / "skin1_oss.json").write_text(json.dumps(data))
    p = _run("--check", "--out", str(tmp_path), "--presets", "skin1,marble")
    lines = p.stderr.strip().splitlines()
    assert p.returncode == 1
    assert any("skin1_oss.json: d " in line and "make presets" in line for line in lines), p.stderr
    assert sum("marble_oss" in line for line in lines) == 2, p.stderr  # both of marble's files are missing
    assert not any("skin1_oss_exact" in line for line in lines)


def test_the_check_weighs_what_a_value_changes(tmp_path):
    """Spectralon's d (8.4e-5 mm) is barely held by its fit: 2e-5 of it
    moves no albedo by 1e-6 and passes, as the optimum's drift between
    machines does. 1e-5 of rho_d scales the albedos by as much and fails,
    named by the albedos' line."""
    def check_with(name, factor):
        for mode in ("", "_exact"):
            shutil.copy(os.path.join(COMMITTED, f"spectralon_oss{mode}.json"), tmp_path / f"spectralon_oss{mode}.json")
        for mode in ("", "_exact"):
            path = tmp_path / f"spectralon_oss{mode}.json"
            data = json.loads(path.read_text())
            data["values"][name] = data["values"][name] * factor
            path.write_text(json.dumps(data))
        return _run("--check", "--out", str(tmp_path), "--presets", "spectralon")
    p = check_with("d", 1.0 + 2e-5)
    assert p.returncode == 0, p.stderr
    p = check_with("rho_d", 1.0 + 1e-5)
    lines = p.stderr.strip().splitlines()
    assert p.returncode == 1 and len(lines) == 2, p.stderr
    assert all("its albedos are up to 1.00e-05" in line and "make presets" in line for line in lines), p.stderr


def test_an_unknown_preset_is_a_one_line_error():
    p = _run("--presets", "skin1,skin9", "--out", "/nonexistent")
    assert p.returncode != 0 and "--presets: unknown preset(s) skin9" in p.stderr
    assert len(p.stderr.strip().splitlines()) == 1


def test_an_unwritable_out_is_a_one_line_error(tmp_path):
    (tmp_path / "skin1_oss.json" / "sub").mkdir(parents=True)  # a folder where the file goes: the rename fails
    for out, message in ((str(tmp_path), "skin1_oss.json"), ("/proc/oss-x", "--out '/proc/oss-x'")):
        p = _run("--presets", "skin1", "--out", out)
        assert p.returncode != 0 and message in p.stderr and len(p.stderr.strip().splitlines()) == 1, p.stderr

