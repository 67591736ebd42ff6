"""Slab calibration of the OSS presets (issue 22, part 1: the slab of the
calibration set): each preset's scene-lit OSS is fitted to its own medium
where that medium has an exact answer, a plane-parallel slab under light at
normal incidence, solved by adding-doubling (iadpython; Prahl, van Gemert
and Welch 1993, "Determining the optical properties of turbid media by using
the adding-doubling method", Appl. Opt. 32(4)). The project's reference,
Cycles' volume path tracing, agrees with the same solution within 2%
(tests/blender/test_groundtruth.py, check (b)).

What is matched, per channel (the preset's sigma_a, reduced sigma_s' with
g = 0, and eta; the slab's faces index-matched outside, n = 1 above and
below):

- front: the diffuse reflectance of a semi-infinite medium (a slab of
  SEMI_INFINITE_MM), iadpython's UR1 less the boundary's specular
  reflection: OSS's Lambert albedo, f_d(d) rho_d (eq. 5 and 6, evaluated by
  the core with rho_s = 0, so Ward's lobe, the boundary's specular, stays
  out as it does from the target);
- back, reported and not fitted: the diffuse transmittance of slabs of
  THICKNESSES_MM, UT1 less the collimated beam, against OSS's far-side
  albedo under a light behind the surface at that thickness,
  f_d 20 rho_ts exp(-sigma_tr t) (the scene-lit form, core radiance_lit).

The unknowns are d and rho_d, the residuals the front's logarithms of the
ratios (a colour is seen by its ratios; scipy's least_squares, the table's
ranges as bounds). rho_ts keeps the paper's value: fitted to the slabs'
transmittance as well (setup 1), it came out 3.9x (Skin1) to 7.6x
(marble) the paper's, and EEVEE's far side, which takes the world's light
without the thickness's attenuation (that rides on the shadow rays), then
made the back-lit bunny 4x worse (object display RMSE 0.214 against the
paper values' 0.053; docs/presets.md). The other parameters keep the
paper's values too (Ward's lobe: the boundary's specular, not the
medium's), and the exact mode's file carries the same values.

  python -m oss_compare.calibrate [--out presets/calibrated] [--presets skin1,marble] [--check]

writes <preset>_oss.json and <preset>_oss_exact.json per preset (the core's
preset-file format; its 'fit' object records the reference, the slab, the
targets and the ratios before and after), or with --check compares the
committed files with a fresh calibration and exits 1 naming any that is not
current. `make presets` runs it. Needs iadpython (.venv, make deps)."""

import argparse
import math
import os
import sys

import numpy as np

# The calibration's version: raise it whenever what the files hold would
# change (targets, weights, unknowns); --check refuses files of another one.
SETUP_VERSION = 2
SEMI_INFINITE_MM = 1000.0
THICKNESSES_MM = (2.0, 4.0, 8.0)
MIN_TRANSMITTANCE = 1e-4
QUAD_POINTS = 32
UNKNOWNS = ("d", "rho_d")
D_MAX_MM = 50.0  # a layer deeper than 5 cm: no slab a preset models
D_GRID = 60
DEFAULT_OUT = os.path.join("presets", "calibrated")
# The core's table of the calibrated values (core/src/presets.cpp includes
# it): what a preset's name means in every layer.
DEFAULT_TABLE = os.path.join("core", "src", "presets_calibrated.inc")
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
# What --check compares. The albedos a committed file gives (front and back,
# every channel and thickness) must be a fresh calibration's to CHECK_RTOL;
# its values d, rho_d and rho_ts within VALUE_RTOL. Where the fit barely
# constrains a value, the optimum moves with the machine's floating point:
# Spectralon's d (8.4e-5 mm) came out 1.3e-5 apart on two machines, with
# albedos 1.6e-9 apart. VALUE_RTOL still tells a changed calibration.
CHECK_RTOL, VALUE_RTOL = 1e-6, 1e-3


def _iad():
    try:
        import iadpython
    except ImportError:
        raise SystemExit("oss_compare.calibrate: iadpython is missing (make deps installs it into .venv; run "
                         "with .venv/bin/python)") from None
    return iadpython


def slab(sigma_a, sigma_s, eta, mm):
    """(diffuse reflectance, diffuse transmittance) of a slab `mm` thick at
    normal incidence, adding-doubling, one channel."""
    iad = _iad()
    mu_t = sigma_a + sigma_s
    sample = iad.Sample(a=sigma_s / mu_t, b=mu_t * mm, g=0.0, d=mm, n=eta, n_above=1.0, n_below=1.0,
                        quad_pts=QUAD_POINTS)
    ur1, ut1, _, _ = sample.rt()
    r0, t0 = sample.unscattered_rt()
    return float(ur1 - r0), float(ut1 - t0)


def targets(values):
    """{'front': (3,), 'back': {t_mm: (3,)}} of a preset's medium."""
    sa, ss, eta = values["sigma_a"], values["sigma_s"], values["eta"]
    front = [slab(sa[c], ss[c], eta, SEMI_INFINITE_MM)[0] for c in range(3)]
    back = {t: [slab(sa[c], ss[c], eta, t)[1] for c in range(3)] for t in THICKNESSES_MM}
    return {"front": front, "back": back}


def _albedos(oss, material, t_mm):
    """OSS's (front Lambert albedo, back albedo at t_mm) per channel, from the
    core: pi times the radiance under a sun of irradiance 1 at normal
    incidence in front (rho_s 0) and behind."""
    m = oss.Material(**dict(material.to_dict(), rho_s=0.0))
    model = oss.make_model("oss", m)
    N, T, V = (0.0, 0.0, 1.0), (1.0, 0.0, 0.0), (0.0, 0.0, 1.0)
    lights = [oss.Light(type="sun", direction=(0.0, 0.0, -1.0), power=1.0),
              oss.Light(type="sun", direction=(0.0, 0.0, 1.0), power=1.0)]
    P = np.zeros((1, 3))
    units = t_mm / m.mm_per_unit
    front = model.radiance_lit(P, N, T, V, lights, visibility=np.array([[1.0, 0.0]]), thickness=np.array([units]))
    back = model.radiance_lit(P, N, T, V, lights, visibility=np.array([[0.0, 1.0]]), thickness=np.array([units]))
    return math.pi * front[0], math.pi * back[0]


def model_albedos(oss, material):
    """{'front': (3,), 'back': {t_mm: (3,)}} of OSS with `material`."""
    front = _albedos(oss, material, THICKNESSES_MM[0])[0]
    back = {t: _albedos(oss, material, t)[1] for t in THICKNESSES_MM}
    return {"front": [float(x) for x in front], "back": {t: [float(x) for x in v] for t, v in back.items()}}


def _residuals(model, target):
    """The front's log ratios, per channel."""
    return [math.log(max(m, 1e-30) / t) for m, t in zip(model["front"], target["front"])]


def _ranges(oss):
    rows = {r["name"]: r for r in oss.param_table()}
    return [(rows[n]["min"], rows[n]["max"]) for n in UNKNOWNS]


def paper_twin(oss, preset):
    """The name of the preset with the paper's values of a calibrated preset
    ("skin1" -> "skin1-paper"): the calibration's start."""
    twin = next((p["paper"] for p in oss.presets() if p["name"] == preset), None)
    if not twin:
        raise SystemExit(f"oss_compare.calibrate: '{preset}' is no calibrated preset; expected one of "
                         f"{', '.join(preset_names(oss))}")
    return twin


def calibrate(oss, preset):
    """The calibrated scene-lit OSS material of a calibrated preset's name
    and the record of its fit (the preset file's 'fit' object), starting
    from its paper twin's values."""
    from scipy.optimize import least_squares
    start = oss.Material(paper_twin(oss, preset))
    values = {"sigma_a": tuple(start.sigma_a), "sigma_s": tuple(start.sigma_s), "eta": start.eta}
    target = targets(values)

    def material(x):
        return oss.Material(**dict(start.to_dict(), **{n: float(v) for n, v in zip(UNKNOWNS, x)}))

    lo, hi = zip(*_ranges(oss))
    # rho_d 0 would make the logarithms infinite: the search stays above a
    # floor, and d below D_MAX_MM.
    lo = [max(v, 1e-6) for v in lo]
    hi = [min(v, D_MAX_MM) if n == "d" else v for n, v in zip(UNKNOWNS, hi)]
    x0 = _best_on_grid(oss, material, target, lo, hi)
    result = least_squares(lambda x: _residuals(model_albedos(oss, material(x)), target), x0, bounds=(lo, hi),
                           x_scale="jac", xtol=1e-12, ftol=1e-12, gtol=1e-12, max_nfev=2000)
    fitted = material(result.x)
    before, after = model_albedos(oss, start), model_albedos(oss, fitted)

    def ratios(model):
        return {"front": [round(m / t, 6) for m, t in zip(model["front"], target["front"])],
                "back": {f"{t:g}": [round(m / v, 6) if v > MIN_TRANSMITTANCE else None
                                    for m, v in zip(model["back"][t], target["back"][t])]
                         for t in THICKNESSES_MM}}

    record = {
        "setup_version": SETUP_VERSION,
        "reference": {"method": "adding-doubling", "solver": f"iadpython {_iad().__version__}",
                      "quad_points": QUAD_POINTS, "incidence": "normal, collimated",
                      "front": f"semi-infinite ({SEMI_INFINITE_MM:g} mm), diffuse reflectance UR1 - specular",
                      "back": "diffuse transmittance UT1 - collimated, slabs of " +
                              ", ".join(f"{t:g}" for t in THICKNESSES_MM) + " mm",
                      "medium": {k: list(v) if isinstance(v, tuple) else v for k, v in values.items()}},
        "free": list(UNKNOWNS),
        "start": {n: getattr(start, n) for n in UNKNOWNS},
        "values": {n: float(v) for n, v in zip(UNKNOWNS, result.x)},
        "targets": {"front": [round(v, 6) for v in target["front"]],
                    "back": {f"{t:g}": [float(f"{v:.6g}") for v in target["back"][t]] for t in THICKNESSES_MM}},
        "ratios_before": ratios(before),
        "ratios_after": ratios(after),
        "cost": float(result.cost),
        "fixed": {"rho_ts": start.rho_ts},
    }
    return fitted, record


def _best_on_grid(oss, material, target, lo, hi):
    """The start of the search: f_d(d) bends and clamps (eq. 5's safeguards),
    so a local search from the paper's d finds the nearest of several minima.
    rho_d scales the front albedo, so on a grid of D_GRID depths (log-spaced
    over the bounds) its least-squares value is the mean log ratio, in
    closed form; the grid's best point starts the search."""
    best = None
    for d in np.geomspace(max(lo[0], 1e-3), hi[0], D_GRID):
        unit = model_albedos(oss, material((d, 1.0)))
        x = [d, min(max(math.exp(-np.mean(_residuals(unit, target))), lo[1]), hi[1])]
        cost = float(np.sum(np.square(_residuals(model_albedos(oss, material(x)), target))))
        if best is None or cost < best[0]:
            best = (cost, x)
    return best[1]


def preset_names(oss, text=None):
    """The calibrated presets' names (each has a paper twin), or those of
    `text` (comma-separated), checked."""
    names = [p["name"] for p in oss.presets() if p["paper"]]
    if not text:
        return names
    wanted = [n.strip() for n in text.split(",") if n.strip()]
    unknown = [n for n in wanted if n not in names]
    if unknown:
        raise SystemExit(f"oss_compare.calibrate: --presets: unknown preset(s) {', '.join(unknown)}; expected some "
                         f"of {', '.join(names)}")
    return wanted


def file_paths(out, preset):
    return {"scene": os.path.join(out, f"{preset}_oss.json"), "exact": os.path.join(out, f"{preset}_oss_exact.json")}


def write(oss, out, preset, fitted, record):
    try:
        os.makedirs(out, exist_ok=True)
    except OSError as exc:
        raise SystemExit(f"oss_compare.calibrate: --out '{out}': cannot make the folder: {exc.strerror}") from None
    paths = file_paths(out, preset)
    twin = paper_twin(oss, preset)
    note = "the exact mode: the scene-lit file's d and rho_d (the front albedo is the same in both modes)"
    try:  # the core's writer: atomic, a failure keeps the file that was there
        oss.save_preset_file(paths["scene"], fitted, "oss", mode="scene", name=f"{preset} oss calibrated",
                             base_preset=twin, fit=record)
        oss.save_preset_file(paths["exact"], fitted, "oss", mode="exact", name=f"{preset} oss-exact calibrated",
                             base_preset=twin, fit=dict(record, note=note))
    except (OSError, RuntimeError) as exc:
        raise SystemExit(f"oss_compare.calibrate: {exc}") from None
    return paths


def check(oss, out, preset, fitted):
    """Problems (one line each) of the committed files of `preset` against a
    fresh calibration `fitted`."""
    problems = []
    for mode, path in file_paths(out, preset).items():
        try:
            f = oss.load_preset_file(path)
        except Exception as exc:  # a missing or unreadable file: its one-line message
            problems.append(f"{path}: {exc}")
            continue
        version = (f.fit or {}).get("setup_version")
        if version != SETUP_VERSION:
            problems.append(f"{path}: setup_version {version}, expected {SETUP_VERSION} (run make presets)")
            continue
        for name in ("d", "rho_d", "rho_ts"):
            have, want = getattr(f.material, name), getattr(fitted, name)
            if not math.isclose(have, want, rel_tol=VALUE_RTOL, abs_tol=1e-12):
                problems.append(f"{path}: {name} {have!r}, a fresh calibration gives {want!r} (run make presets)")
        have, want = _albedo_list(model_albedos(oss, f.material)), _albedo_list(model_albedos(oss, fitted))
        worst = max(abs(h - w) / max(abs(w), 1e-12) for h, w in zip(have, want))
        if worst > CHECK_RTOL:
            problems.append(f"{path}: its albedos are up to {worst:.2e} (relative) from a fresh calibration's, "
                            f"more than {CHECK_RTOL:g} (run make presets)")
    return problems


def _albedo_list(albedos):
    return list(albedos["front"]) + [v for t in sorted(albedos["back"]) for v in albedos["back"][t]]


def table_text(oss, out):
    """The core's table (presets_calibrated.inc) of the scene-lit files in
    `out`, one row per calibrated preset: name, d, rho_d (Python's shortest
    round-trip decimal, read back by the C++ compiler to the same double) and
    the file, relative to the repository."""
    rows = []
    for preset in preset_names(oss):
        path = file_paths(out, preset)["scene"]
        try:
            m = oss.load_preset_file(path).material
        except Exception as exc:
            raise SystemExit(f"oss_compare.calibrate: {path}: {exc} (run make presets)") from None
        record = os.path.relpath(os.path.abspath(path), ROOT).replace(os.sep, "/")
        rows.append(f'    {{"{preset}", {float(m.d)!r}, {float(m.rho_d)!r}, "{record}"}},')
    return ("// Written by oss_compare.calibrate (make presets) from its preset files; do not edit.\n"
            f"// Setup version {SETUP_VERSION}: name, d (mm), rho_d, the file with the fit's record.\n"
            "const Calibration kCalibrated[] = {\n" + "\n".join(rows) + "\n};\n")


def check_table(oss, out, table):
    """A problem line when `table` is not what the files in `out` give."""
    try:
        want = table_text(oss, out)
    except SystemExit as exc:
        return [str(exc)]
    try:
        with open(table, encoding="utf-8") as f:
            have = f.read()
    except OSError as exc:
        return [f"{table}: {exc.strerror} (run make presets)"]
    return [] if have == want else [f"{table}: not the values of {out}'s files (run make presets)"]


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m oss_compare.calibrate", description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=DEFAULT_OUT, help=f"the presets' folder (default {DEFAULT_OUT})")
    ap.add_argument("--presets", help="preset names, comma-separated (default: every preset of the core's table)")
    ap.add_argument("--table",
                    help=f"the core's table of calibrated values, rewritten (or with --check, compared) from "
                         f"--out's files (default {DEFAULT_TABLE} when --out is the default, else none)")
    ap.add_argument("--check", action="store_true",
                    help="compare the files in --out, and --table, with a fresh calibration")
    args = ap.parse_args(argv)
    if args.table is None and os.path.abspath(args.out) == os.path.join(ROOT, DEFAULT_OUT):
        args.table = os.path.join(ROOT, DEFAULT_TABLE)
    import oss
    problems = []
    for preset in preset_names(oss, args.presets):
        fitted, record = calibrate(oss, preset)
        if args.check:
            problems += check(oss, args.out, preset, fitted)
            continue
        paths = write(oss, args.out, preset, fitted, record)
        before, after = record["ratios_before"]["front"], record["ratios_after"]["front"]
        v = record["values"]
        print(f"{preset}: d {v['d']:.4g} mm, rho_d {v['rho_d']:.4g}; front albedo / "
              f"adding-doubling {_triple(before)} -> {_triple(after)}; {paths['scene']}")
    if args.table and args.check:
        problems += check_table(oss, args.out, args.table)
    elif args.table:
        from .files import write as write_atomic
        try:
            write_atomic(args.table, table_text(oss, args.out).encode())
        except OSError as exc:
            raise SystemExit(f"oss_compare.calibrate: --table '{args.table}': {exc.strerror}") from None
        print(f"the core's table: {args.table} (rebuild the module to use it)")
    for p in problems:
        print(p, file=sys.stderr)
    return 1 if problems else 0


def _triple(v):
    return "(" + ", ".join(f"{x:.3f}" for x in v) + ")"


if __name__ == "__main__":
    sys.exit(main())
