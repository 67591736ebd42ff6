"""oss_compare.hue, the hue over the lit part of an object against the truth,
on synthetic images (no renderer; Blender's OCIO config for the display
transform) and a synthetic run folder."""

import os
import subprocess
import sys

import numpy as np
import pytest

from oss_compare import hue

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def _image(rgb, lit=(0, 8), h=8, w=16, shadow=0.01):
    """An object over the whole frame (alpha 1): columns lit[0]..lit[1]-1 of
    colour rgb, the others a dim grey; alpha 0 in the last row."""
    px = np.zeros((h, w, 4), np.float32)
    px[:, :, :3] = shadow
    px[:, lit[0]:lit[1], :3] = rgb
    px[:-1, :, 3] = 1.0
    return px


def test_hues_of_primaries_and_the_circular_difference():
    assert hue.hue_degrees((1, 0, 0)) == 0.0
    assert hue.hue_degrees((0, 1, 0)) == pytest.approx(120.0)
    assert hue.hue_degrees((0, 0, 1)) == pytest.approx(240.0)
    assert hue.hue_degrees((0.5, 0.5, 0.5)) is None
    assert hue.hue_difference(10.0, 350.0) == pytest.approx(20.0)
    assert hue.hue_difference(350.0, 10.0) == pytest.approx(-20.0)
    assert hue.hue_difference(180.0, 0.0) == pytest.approx(180.0)


def test_the_lit_mask_keeps_the_bright_object_pixels_only():
    truth = _image((0.5, 0.2, 0.1))
    mask = hue.lit_mask(truth)
    assert mask[:-1, :8].all() and not mask[:, 8:].any() and not mask[-1].any()


def test_a_model_redder_or_yellower_than_the_truth_is_measured_in_degrees():
    truth = _image((0.5, 0.2, 0.1))
    same = hue.frame_hues(truth.copy(), truth)
    assert same["difference"] == pytest.approx(0.0, abs=1e-9) and same["pixels"] == 7 * 8
    yellower = hue.frame_hues(_image((0.5, 0.35, 0.1)), truth)
    assert yellower["difference"] > 10.0
    # The truth's lit pixels decide: a model lit elsewhere is read where the truth is lit.
    elsewhere = hue.frame_hues(_image((0.5, 0.2, 0.1), lit=(8, 16)), truth)
    assert elsewhere["model"] is None  # there it is the dim grey: no hue
    with pytest.raises(ValueError, match="differ in size"):
        hue.frame_hues(_image((1, 0, 0), w=8), truth)


def _write_exr(path, px):
    import OpenImageIO as oiio
    out = oiio.ImageOutput.create(path)
    out.open(path, oiio.ImageSpec(px.shape[1], px.shape[0], 4, oiio.FLOAT))
    out.write_image(px)
    out.close()


def test_the_command_reads_a_run_folder_and_names_what_is_missing(tmp_path):
    exr = tmp_path / "exr"
    exr.mkdir()
    _write_exr(str(exr / "groundtruth_cycles_0001.exr"), _image((0.5, 0.2, 0.1)))
    _write_exr(str(exr / "oss_eevee_0001.exr"), _image((0.5, 0.35, 0.1)))
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([os.path.join(ROOT, "compare")] + sys.path))
    run = lambda *a: subprocess.run([sys.executable, "-m", "oss_compare.hue", *a], capture_output=True,  # noqa: E731
                                    text=True, env=env, timeout=120)
    p = run(str(tmp_path), "--json", str(tmp_path / "hue.json"))
    assert p.returncode == 0, p.stderr
    assert "oss eevee frame 1:" in p.stdout and "oss: mean |hue difference|" in p.stdout
    assert (tmp_path / "hue.json").exists()
    for args, message in ((["--models", "brdf"], "--models: no image of 'brdf'"),
                          (["--frames", "2"], "--frames: no ground truth of frame(s) [2]"),
                          (["--frames", "x"], "--frames 'x': expected frame numbers")):
        p = run(str(tmp_path), *args)
        assert p.returncode != 0 and message in p.stderr and len(p.stderr.strip().splitlines()) == 1, p.stderr
    p = run(str(tmp_path / "nothing"))
    assert p.returncode != 0 and "cannot read" in p.stderr
