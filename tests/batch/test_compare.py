"""oss-compare end to end, at a small resolution: the report, resuming, a
killed run, a Blender crash inside one image, and scenes it cannot render."""

import json
import os
import signal
import subprocess

import numpy as np
import pytest

OSS_COMPARE = os.environ.get("OSS_COMPARE", "oss-compare")
SMALL = ["--resolution", "96x54", "--samples", "2", "--groundtruth-samples", "8"]


def run(*args, env=None, check=True):
    p = subprocess.run([OSS_COMPARE, *args], capture_output=True, text=True, env=env, timeout=900)
    if check and p.returncode != 0:
        raise AssertionError(f"oss-compare {' '.join(args)} -> {p.returncode}\n{p.stdout[-3000:]}\n{p.stderr[-3000:]}")
    return p


def valid_exr(path, width=96, height=54):
    import OpenImageIO as oiio
    inp = oiio.ImageInput.open(path)
    if inp is None:
        return False
    spec = inp.spec()
    pixels = inp.read_image(0, 0, 0, spec.nchannels, "float")
    inp.close()
    return spec.width == width and spec.height == height and pixels is not None


DEFAULT_MODELS = "brdf,bssrdf,oss,oss-exact,principled,principled-sss,groundtruth"


def test_report_with_every_model(tmp_path):
    out = str(tmp_path / "cmp")
    p = run("--models", DEFAULT_MODELS, "--engines", "eevee,cycles",
            "--frames", "1", "--out", out, "--view", "Filmic", *SMALL)
    assert "[13/13]" in p.stdout and "elapsed" in p.stdout and "left)" in p.stdout
    # Each engine's process bakes the character's thickness once, before its first image.
    for engine in ("eevee", "cycles"):
        assert p.stdout.count(f"thickness bake ({engine}) 'Character': ") == 1
        assert p.stdout.index(f"thickness bake ({engine})") < p.stdout.index(f"{'oss':14s} {engine}")
    assert "mm_per_unit 1000" in p.stdout and "32 rays" in p.stdout
    report = json.load(open(os.path.join(out, "metrics.json")))
    # Which Blender rendered, and how it made the reference materials.
    assert report["blender"].startswith("Blender ") and report["blender"][8].isdigit()
    assert set(report["reference_settings"]) == {"principled-sss", "groundtruth", "eevee"}
    bakes = report["thickness_bake"]
    assert sorted(b["engine"] for b in bakes) == ["cycles", "eevee"]
    for b in bakes:
        assert b["object"] == "Character" and b["status"] == "baked" and b["mm_per_unit"] == 1000
        assert 0 < b["min"] <= b["mean"] <= b["max"] < 1.8 and b["seconds"] > 0  # metres, inside a 1.8 m body
    got = {(m["model"], m["engine"]) for m in report["metrics"]}
    for model in ("brdf", "bssrdf", "oss", "oss-exact", "principled", "principled-sss"):
        assert {(model, "eevee"), (model, "cycles")} <= got
    for m in report["metrics"]:
        assert m["rmse"] > 0 and 0 < m["ssim"] <= 1 and m["psnr"] > 0
    assert len(report["groundtruth_noise_rmse"]) == 1
    timing = {(t["model"], t["engine"]) for t in report["timing"]}
    assert ("groundtruth", "cycles") in timing and ("oss", "eevee") in timing
    html = open(os.path.join(out, "index.html")).read()
    assert "RMSE" in html and "frame_time.png" in html and "sheets/frame_0001.png" in html
    assert "(sRGB, Filmic)" in html and "Thickness bake" in html and f"Rendered by {report['blender']}" in html
    for sub, n in (("exr", 13), ("png", 13), ("diff", 12), ("sheets", 1)):
        assert len([f for f in os.listdir(os.path.join(out, sub)) if not f.startswith(".")]) >= n, sub
    assert "model" in p.stdout and "compile s" in p.stdout  # the timing table is printed
    assert "thickness_bake  eevee" in p.stdout  # and the bakes under it
    # A rerun renders nothing (no Blender, so no bake) and keeps every file.
    again = run("--models", DEFAULT_MODELS, "--engines", "eevee,cycles", "--frames", "1", "--out", out, *SMALL)
    assert "13 images" in again.stdout and "(13 already complete)" in again.stdout
    assert "thickness bake (" not in again.stdout
    # oss-exact is the paper's form (thickness 0): a process without the bake
    # renders the same pixels as the one above, which baked before it.
    alone = str(tmp_path / "alone")
    p = run("--models", "oss-exact", "--engines", "cycles", "--frames", "1", "--out", alone, "--no-report", *SMALL)
    assert "thickness bake" not in p.stdout
    a = _pixels(os.path.join(out, "exr", "oss-exact_cycles_0001.exr"))
    b = _pixels(os.path.join(alone, "exr", "oss-exact_cycles_0001.exr"))
    # (Two identical Cycles runs differ by ~1e-8: float sums across threads.
    # The thickness read would scale OSS's translucency, several per cent of
    # the pixel, by exp(-sigma_tr t) ~ 0.)
    assert a.shape == b.shape and np.allclose(a, b, rtol=1e-5, atol=1e-6)


def _pixels(path):
    import OpenImageIO as oiio
    return np.asarray(oiio.ImageBuf(path).get_pixels(oiio.FLOAT))


def test_killed_run_resumes_with_every_image_valid(tmp_path):
    out = str(tmp_path / "cmp")
    args = [OSS_COMPARE, "--models", "oss,principled,brdf", "--engines", "eevee", "--frames", "1-120:30",
            "--out", out, "--no-report", *SMALL]
    proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, start_new_session=True)
    done = 0
    for line in proc.stdout:
        if line.startswith("["):
            done += 1
            if done == 2:
                break
    os.killpg(proc.pid, signal.SIGKILL)  # oss-compare and its Blender, mid-image
    proc.wait()
    exr = os.path.join(out, "exr")
    finished = [f for f in os.listdir(exr) if f.endswith(".exr") and ".tmp" not in f]
    assert 2 <= len(finished) < 12
    assert all(valid_exr(os.path.join(exr, f)) for f in finished)
    p = run("--models", "oss,principled,brdf", "--engines", "eevee", "--frames", "1-120:30", "--out", out,
            "--no-report", *SMALL)
    assert f"({len(finished)} already complete)" in p.stdout
    final = sorted(f for f in os.listdir(exr) if f.endswith(".exr") and ".tmp" not in f)
    assert len(final) == 12 and all(valid_exr(os.path.join(exr, f)) for f in final)


def test_blender_crash_in_one_image_is_reported_and_the_rest_complete(tmp_path):
    out = str(tmp_path / "cmp")
    env = dict(os.environ, OSS_COMPARE_CRASH_IN="principled:cycles:31")
    p = run("--models", "oss,principled", "--engines", "cycles", "--frames", "1,31,61", "--out", out,
            "--no-report", *SMALL, env=env, check=False)
    assert p.returncode == 1
    assert "FAILED principled cycles frame 31: Blender exited" in p.stdout
    assert "1 image(s) failed" in p.stderr
    exr = os.path.join(out, "exr")
    names = sorted(f for f in os.listdir(exr) if f.endswith(".exr"))
    assert names == ["oss_cycles_0001.exr", "oss_cycles_0031.exr", "oss_cycles_0061.exr",
                     "principled_cycles_0001.exr", "principled_cycles_0061.exr"]
    # Without the crash, a rerun fills in the missing image only.
    p = run("--models", "oss,principled", "--engines", "cycles", "--frames", "1,31,61", "--out", out, "--no-report",
            *SMALL)
    assert "(5 already complete)" in p.stdout and valid_exr(os.path.join(exr, "principled_cycles_0031.exr"))


def _blend(path, *steps):
    """A .blend made by Blender: a sphere, then `steps` (Python statements)."""
    code = "; ".join(["import bpy", "bpy.ops.wm.read_factory_settings(use_empty=True)",
                      "bpy.ops.mesh.primitive_uv_sphere_add()", *steps,
                      "bpy.context.scene.camera = next((o for o in bpy.context.scene.objects"
                      " if o.type == 'CAMERA'), None)",
                      f"bpy.ops.wm.save_as_mainfile(filepath={path!r})"])
    subprocess.run(["blender", "-b", "--factory-startup", "--python-exit-code", "1", "--python-expr", code],
                   check=True, capture_output=True, timeout=120)
    return path


CAMERA = "bpy.ops.object.camera_add(location=(0, -6, 0), rotation=(1.5708, 0, 0))"
LIGHT = "bpy.ops.object.light_add(type='POINT', location=(2, -2, 2))"


def _blend_without(tmp_path, what):
    """A .blend made by Blender, lacking a camera or a light."""
    return _blend(str(tmp_path / f"no_{what}.blend"), CAMERA if what == "light" else LIGHT)


def test_a_scene_s_own_thickness_is_kept(tmp_path):
    """A .blend whose mesh already has an OSS Thickness attribute (0.25
    everywhere, nothing like the unit sphere's own thickness) is not rebaked."""
    blend = _blend(str(tmp_path / "baked.blend"), CAMERA, LIGHT,
                   "m = bpy.data.objects['Sphere'].data",
                   "a = m.attributes.new('OSS Thickness', 'FLOAT_COLOR', 'POINT')",
                   "a.data.foreach_set('color', [0.25, 0.25, 0.25, 1.0] * len(m.vertices))")
    out = str(tmp_path / "cmp")
    p = run("--scene", blend, "--models", "oss", "--engines", "cycles", "--frames", "1", "--out", out, *SMALL)
    assert ("thickness bake (cycles) 'Sphere': kept the scene's 'OSS Thickness' attribute "
            "(thickness min 0.25 / mean 0.25 / max 0.25 scene units") in p.stdout
    bakes = json.load(open(os.path.join(out, "metrics.json")))["thickness_bake"]
    assert [(b["object"], b["status"], b["mean"]) for b in bakes] == [("Sphere", "kept", 0.25)]
    assert valid_exr(os.path.join(out, "exr", "oss_cycles_0001.exr"))


@pytest.mark.parametrize("what,message", [("camera", "has no camera"), ("light", "has no point light")])
def test_scene_without_camera_or_light_is_an_error(tmp_path, what, message):
    blend = _blend_without(tmp_path, what)
    out = str(tmp_path / "cmp")
    p = run("--scene", blend, "--models", "oss", "--engines", "cycles", "--frames", "1", "--out", out, *SMALL,
            check=False)
    assert p.returncode == 2 and message in p.stderr
    assert not [f for f in os.listdir(os.path.join(out, "exr"))]


@pytest.mark.parametrize("args,message", [
    (["--scene", "castle"], "unknown scene 'castle'"),
    (["--models", "phong"], "unknown model 'phong'"),
    (["--engines", "workbench"], "unknown engine 'workbench'"),
    (["--frames", "1-500"], "outside the scene"),
    (["--preset", "skin9"], "unknown preset 'skin9'"),
    (["--view", "Cinematic"], "unknown view 'Cinematic' of display 'sRGB': expected one of Standard, Filmic"),
])
def test_bad_input_is_a_clear_error(tmp_path, args, message):
    p = run(*args, "--out", str(tmp_path / "cmp"), check=False)
    assert p.returncode == 2 and message in p.stderr and p.stderr.startswith("oss-compare: error:")


def test_unwritable_output_folder(tmp_path):
    (tmp_path / "file").write_text("x")
    p = run("--out", str(tmp_path / "file" / "cmp"), check=False)
    assert p.returncode == 2 and "cannot be written" in p.stderr


def test_jobs_split_frames_over_processes(tmp_path):
    out = str(tmp_path / "cmp")
    p = run("--models", "oss", "--engines", "cycles", "--frames", "1,31,61,91", "--jobs", "2", "--out", out,
            "--no-report", *SMALL)
    assert "[4/4]" in p.stdout
    exr = os.path.join(out, "exr")
    assert sorted(os.listdir(exr)) == [f"oss_cycles_{f:04d}.exr" for f in (1, 31, 61, 91)]
    assert all(valid_exr(os.path.join(exr, f)) for f in os.listdir(exr))
