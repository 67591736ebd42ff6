"""oss-compare's image metrics (compare/oss_compare/report.py metrics):
linear RMSE, the exposure-matched RMSE and its scale, display-referred PSNR
(peak 1) and SSIM by scikit-image, over the truth's character pixels, on
synthetic images whose answers are known."""

import os
import sys

import numpy as np
import pytest

ROOT = os.environ.get("OSS_SOURCE_DIR") or os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path[:0] = [os.path.join(ROOT, "compare"), os.path.join(ROOT, "python-addon")]

report = pytest.importorskip("oss_compare.report")


def _image(h=40, w=56, seed=0, cover=(slice(6, 34), slice(8, 48))):
    """RGBA: a smooth, textured patch of 'character' (alpha 1) on background."""
    rng = np.random.default_rng(seed)
    y, x = np.mgrid[0:h, 0:w]
    rgb = np.stack([0.3 + 0.2 * np.sin(x / 5.0), 0.2 + 0.1 * np.cos(y / 4.0), 0.1 + 0.05 * (x + y) / (w + h)], -1)
    rgb = rgb + 0.02 * rng.standard_normal(rgb.shape)
    alpha = np.zeros((h, w))
    alpha[cover] = 1.0
    return np.dstack([np.clip(rgb, 0.0, None), alpha]).astype(np.float32)


def _metrics(image, truth):
    return report.metrics(image, truth, report.to_display(truth))


def test_an_image_against_itself_is_perfect():
    truth = _image()
    m = _metrics(truth, truth)
    assert m["rmse"] == 0.0 and m["rmse_exposure"] == 0.0
    assert m["exposure_scale"] == pytest.approx(1.0, abs=1e-12)
    assert m["psnr"] == float("inf")
    assert m["ssim"] == pytest.approx(1.0, abs=1e-9)


def test_a_brightness_error_is_taken_out_by_the_exposure_match():
    truth = _image()
    half = truth.copy()
    half[:, :, :3] *= 0.5
    m = _metrics(half, truth)
    mask = truth[:, :, 3] > 0.5
    want = float(np.sqrt(np.mean((0.5 * truth[:, :, :3][mask].astype(np.float64)) ** 2)))
    assert m["rmse"] == pytest.approx(want, rel=1e-6)
    assert m["exposure_scale"] == pytest.approx(2.0, rel=1e-6)
    assert m["rmse_exposure"] < 1e-7
    assert m["ssim"] < 0.999  # SSIM sees the brightness


def test_psnr_is_display_referred_with_peak_one():
    truth = _image()
    other = _image(seed=1)
    other[:, :, 3] = truth[:, :, 3]
    m = _metrics(other, truth)
    mask = truth[:, :, 3] > 0.5
    d = report.to_display(other)[mask] - report.to_display(truth)[mask]
    # The display images are float32: the mean's summation order moves the 7th digit.
    assert m["psnr"] == pytest.approx(20.0 * np.log10(1.0 / np.sqrt(np.mean(d ** 2))), rel=1e-6)
    # Display values are in [0, 1]: a PSNR of peak 1 is never above that of the HDR peak when it exceeds 1.
    assert 10.0 < m["psnr"] < 60.0


def test_ssim_is_scikit_images_averaged_over_the_character():
    from skimage.metrics import structural_similarity
    truth, other = _image(), _image(seed=2)
    a, b = report.to_display(other), report.to_display(truth)
    _, full = structural_similarity(a, b, data_range=1.0, channel_axis=2, full=True)
    mask = truth[:, :, 3] > 0.5
    assert _metrics(other, truth)["ssim"] == pytest.approx(float(full[mask].mean()), rel=1e-12)
    # Background pixels do not count: changing them changes nothing.
    moved = other.copy()
    moved[~mask, :3] = 5.0
    b_only = _metrics(other, truth)["rmse"]
    assert _metrics(moved, truth)["rmse"] == b_only


def test_a_truth_without_character_pixels_is_an_error():
    truth = _image()
    truth[:, :, 3] = 0.0
    with pytest.raises(RuntimeError, match="no character pixels"):
        _metrics(truth, truth)
