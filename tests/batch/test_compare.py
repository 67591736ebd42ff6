"""oss-compare end to end, at a small resolution: the report, resuming, a
killed run, a Blender crash inside one image, and scenes it cannot render."""

import json
import os
import signal
import subprocess
import sys
import time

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


def test_report_with_every_model(tmp_path):
    out = str(tmp_path / "cmp")
    p = run("--models", "brdf,bssrdf,oss,principled,principled-sss,groundtruth", "--engines", "eevee,cycles",
            "--frames", "1", "--out", out, "--view", "Filmic", *SMALL)
    assert "[11/11]" in p.stdout and "elapsed" in p.stdout and "left)" in p.stdout
    report = json.load(open(os.path.join(out, "metrics.json")))
    got = {(m["model"], m["engine"]) for m in report["metrics"]}
    for model in ("brdf", "bssrdf", "oss", "principled", "principled-sss"):
        assert {(model, "eevee"), (model, "cycles")} <= got
    for m in report["metrics"]:
        assert m["rmse"] > 0 and 0 < m["ssim"] <= 1 and m["psnr"] > 0
    assert len(report["groundtruth_noise_rmse"]) == 1
    timing = {(t["model"], t["engine"]) for t in report["timing"]}
    assert ("groundtruth", "cycles") in timing and ("oss", "eevee") in timing
    html = open(os.path.join(out, "index.html")).read()
    assert "RMSE" in html and "frame_time.png" in html and "sheets/frame_0001.png" in html
    assert "(sRGB, Filmic)" in html
    for sub, n in (("exr", 11), ("png", 11), ("diff", 10), ("sheets", 1)):
        assert len([f for f in os.listdir(os.path.join(out, sub)) if not f.startswith(".")]) >= n, sub
    assert "model" in p.stdout and "compile s" in p.stdout  # the timing table is printed
    # A rerun renders nothing and keeps every file.
    again = run("--models", "brdf,bssrdf,oss,principled,principled-sss,groundtruth", "--engines", "eevee,cycles",
                "--frames", "1", "--out", out, *SMALL)
    assert "11 images" in again.stdout and "(11 already complete)" in again.stdout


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


def _blend_without(tmp_path, what):
    """A .blend made by Blender, lacking a camera or a light."""
    path = str(tmp_path / f"no_{what}.blend")
    keep = "bpy.ops.object.camera_add()" if what == "light" else \
        "bpy.ops.object.light_add(type='POINT', location=(2, -2, 2))"
    code = (f"import bpy; bpy.ops.wm.read_factory_settings(use_empty=True); bpy.ops.mesh.primitive_uv_sphere_add(); "
            f"{keep}; bpy.context.scene.camera = next((o for o in bpy.context.scene.objects if o.type == 'CAMERA'), None); "
            f"bpy.ops.wm.save_as_mainfile(filepath={path!r})")
    subprocess.run(["blender", "-b", "--factory-startup", "--python-exit-code", "1", "--python-expr", code],
                   check=True, capture_output=True, timeout=120)
    return path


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
