"""The Cycles reference against an independent renderer: Mitsuba 3's
volumetric path tracer with spectral MIS (volpathmis, scalar_rgb) renders
the reference's test sphere (tests/blender/test_groundtruth.py: eta 1.3, a
sphere light of radius 0.3) from the description oss_compare.mitsuba_export
writes in Blender: the evaluated mesh, the camera, a smooth dielectric
around the homogeneous medium, the light as a sphere emitter. The sphere's
Cycles renders and its description are those that test_groundtruth's (c)
reads too, rendered once by CTest's fixture blender.sphere_renders
(tests/blender/mitsuba_sphere.py) into OSS_SPHERE_RENDERS; without that
variable the test renders them itself.

Mitsuba traces the medium plainly (no shadow rays through a dielectric), so
its image is unbiased and noisy. Its region means (the frame, the half
towards the light, the far half) over independent seeds agree with the
Cycles reference's within 5% plus 3 sigma on the frame and the half towards
the light. The far half carries the reference's bending bias (Mitsuba
0.89x of the reference there, as test_groundtruth's (c) measures it against
Cycles' plain path tracing, 0.87x): printed here, bounded there. Cycles'
plain path tracing of the same medium is the same physics as Mitsuba's:
the two agree within 5% plus 3 sigma on every region, the far half too. The
difference image is written into the test's temporary folder
(difference.exr, Mitsuba - Cycles).

Then oss-compare itself on the bunny with --mitsuba-frame: the cross-check
in its report (oss_compare.crosscheck), small."""

import glob
import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
for site in glob.glob(os.path.join(os.environ.get("OSS_VENV", os.path.join(ROOT, ".venv")), "lib", "python3*",
                                   "site-packages")):
    if site not in sys.path:
        sys.path.append(site)
mitsuba = pytest.importorskip("mitsuba", reason="Mitsuba 3 is not installed (make deps puts it into .venv)")

from oss_compare import mitsuba_render  # noqa: E402

BLENDER = os.environ.get("OSS_BLENDER", "blender")
# Mitsuba finds the light only by paths that leave the medium and hit it: 16
# seeds of 1024 samples bring its error of the mean to about 1% (a minute).
MITSUBA_SPP = 1024
# Cycles' plain path tracing of the shared renders: its far half's error of
# the mean below 3% (1024 samples gave 3.05%).
PLAIN_SPP = 1536
REGIONS = ("frame", "lit half", "far half")


def _regions(px):
    rgb = px[..., :3].mean(axis=2)
    half = rgb.shape[1] // 2
    return np.array([rgb.mean(), rgb[:, half:].mean(), rgb[:, :half].mean()])


def _mean_and_error(values):
    values = np.asarray(values, dtype=np.float64)
    return values.mean(axis=0), values.std(axis=0, ddof=1) / math.sqrt(len(values))


def _read(path):
    import OpenImageIO as oiio
    return np.asarray(oiio.ImageBuf(path).get_pixels(oiio.FLOAT))


def _sphere_renders(tmp_path_factory):
    """The folder of the sphere's shared renders (tests/blender/mitsuba_sphere.py):
    OSS_SPHERE_RENDERS's (CTest's fixture blender.sphere_renders), or
    rendered here by Blender where it is not set."""
    folder = os.environ.get("OSS_SPHERE_RENDERS")
    if not folder:
        folder = str(tmp_path_factory.mktemp("mitsuba-sphere"))
        env = dict(os.environ, PYTHONPATH=os.pathsep.join(
            [os.path.join(ROOT, "compare"), os.path.join(ROOT, "python-addon"), os.environ.get("OSS_MODULE_DIR", "")]))
        subprocess.run([BLENDER, "-b", "--factory-startup", "--python-use-system-env", "--python-exit-code", "1",
                        "--python", os.path.join(ROOT, "tests", "blender", "mitsuba_sphere.py"), "--", folder],
                       check=True, env=env, cwd=os.path.join(ROOT, "tests", "blender"), stdout=subprocess.DEVNULL)
    try:
        with open(os.path.join(folder, "renders.json")) as f:
            record = json.load(f)
    except OSError as exc:
        pytest.fail(f"OSS_SPHERE_RENDERS {folder!r}: no renders.json ({exc.strerror}); the fixture "
                    "blender.sphere_renders (tests/blender/mitsuba_sphere.py) writes it")
    if record.get("plain_spp", 0) < PLAIN_SPP:
        pytest.fail(f"OSS_SPHERE_RENDERS {folder!r}: plain path tracing at {record.get('plain_spp')} samples; the "
                    f"cross-check's far half needs {PLAIN_SPP} (CMake's OSS_SPHERE_PLAIN_SPP)")
    return folder, record


@pytest.fixture(scope="module")
def sphere(tmp_path_factory):
    folder, record = _sphere_renders(tmp_path_factory)
    seeds = record["seeds"]
    cycles = [_read(os.path.join(folder, f"reference-{s}.exr")) for s in range(1, seeds + 1)]
    plain = [_read(os.path.join(folder, f"plain-{s}.exr")) for s in range(1, seeds + 1)]
    images = [mitsuba_render.render(folder, MITSUBA_SPP, seed=s) for s in range(seeds)]
    out = str(tmp_path_factory.mktemp("mitsuba-difference"))
    _write(os.path.join(out, "difference.exr"), np.mean(images, axis=0) - np.mean(cycles, axis=0))
    return {"folder": folder, "difference": os.path.join(out, "difference.exr"),
            "cycles": _mean_and_error([_regions(px) for px in cycles]),
            "plain": _mean_and_error([_regions(px) for px in plain]),
            "mitsuba": _mean_and_error([_regions(px) for px in images])}


def _write(path, pixels):
    import OpenImageIO as oiio
    buf = oiio.ImageBuf(oiio.ImageSpec(pixels.shape[1], pixels.shape[0], pixels.shape[2], oiio.FLOAT))
    buf.set_pixels(oiio.ROI(), pixels.astype(np.float32))
    assert buf.write(path), buf.geterror()


def _print(name, a, b):
    (ma, ea), (mb, eb) = a, b
    for k, region in enumerate(REGIONS):
        sigma = math.hypot(ea[k], eb[k])
        print(f"{name} {region}: Mitsuba {ma[k]:.6f} +- {ea[k]:.6f}, Cycles {mb[k]:.6f} +- {eb[k]:.6f}: "
              f"ratio {ma[k] / mb[k]:.4f} +- {sigma / mb[k]:.4f}")


def test_the_description_is_the_scene(sphere):
    with open(os.path.join(sphere["folder"], "scene.json")) as f:
        d = json.load(f)
    assert d["medium"]["eta"] == pytest.approx(1.3)
    assert d["medium"]["sigma_s"] == pytest.approx([4.0] * 3) and d["medium"]["sigma_a"] == pytest.approx([1.0] * 3)
    (light,) = d["lights"]
    assert light["radius"] == pytest.approx(0.3) and light["center"] == pytest.approx([2.0, -2.0, 1.5])
    # intensity pi r^2 L = P / (4 pi): 100 W
    assert math.pi * light["radius"] ** 2 * light["radiance"][0] == pytest.approx(100.0 / (4.0 * math.pi), rel=1e-6)
    assert d["meshes"][0]["triangles"] == 2208  # the UV sphere of 48 segments and 24 rings, triangulated
    assert mitsuba_render.version()[0] == mitsuba.__version__


def test_mitsuba_agrees_with_the_cycles_reference_within_5_percent(sphere):
    _print("reference", sphere["mitsuba"], sphere["cycles"])
    (mm, em), (mc, ec) = sphere["mitsuba"], sphere["cycles"]
    sigma = np.hypot(em, ec)
    assert np.all(sigma < 0.03 * mc), "too noisy to tell a 10% error"
    for k in (0, 1):  # the frame and the lit half; the far half: test_groundtruth's bending bias
        assert abs(mm[k] / mc[k] - 1.0) <= 0.05 + 3.0 * sigma[k] / mc[k], REGIONS[k]
    assert os.path.isfile(sphere["difference"])


def test_mitsuba_agrees_with_cycles_plain_path_tracing_everywhere(sphere):
    _print("plain", sphere["mitsuba"], sphere["plain"])
    (mm, em), (mp, ep) = sphere["mitsuba"], sphere["plain"]
    sigma = np.hypot(em, ep)
    assert np.all(sigma < 0.03 * mp), "too noisy to tell a 10% error"
    for k in range(3):
        assert abs(mm[k] / mp[k] - 1.0) <= 0.05 + 3.0 * sigma[k] / mp[k], REGIONS[k]


def test_oss_compare_reports_the_cross_check(tmp_path):
    """--mitsuba-frame on the bunny at 48x27: the report's section, its
    record in metrics.json, and a verdict that Mitsuba agrees."""
    out = str(tmp_path / "cmp")
    venv = os.environ.get("OSS_VENV", os.path.join(ROOT, ".venv"))
    env = dict(os.environ, OSS_MITSUBA_PYTHON=os.path.join(venv, "bin", "python"))
    cmd = [os.path.join(os.environ["OSS_BUILD_DIR"], "bin", "oss-compare"), "--scene", "bunny", "--models",
           "groundtruth", "--engines", "cycles", "--frames", "41", "--resolution", "48x27",
           "--groundtruth-samples", "8", "--mitsuba-frame", "41", "--mitsuba-samples", "256", "--out", out,
           "--blender", BLENDER]
    p = subprocess.run(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    print(p.stdout)
    assert p.returncode == 0, p.stdout
    with open(os.path.join(out, "metrics.json")) as f:
        record = json.load(f)["mitsuba_crosscheck"]
    assert record["frame"] == 41 and record["resolution"] == [48, 27] and record["seeds"] == 4
    assert record["mitsuba"]["version"] == mitsuba.__version__ and record["mitsuba"]["integrator"] == "volpathmis"
    obj = record["regions"]["object"]
    assert obj["ratio_error"] < 0.03, "too noisy to tell a 10% error"
    assert record["agrees"], obj
    assert os.path.isfile(os.path.join(out, record["difference"]))
    with open(os.path.join(out, "index.html")) as f:
        page = f.read()
    assert "The reference against Mitsuba 3" in page and "<b>Agrees</b>" in page
    # a rerun keeps the cross-check of the same settings
    p = subprocess.run(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    assert p.returncode == 0 and "the Mitsuba cross-check of frame" not in p.stdout, p.stdout
