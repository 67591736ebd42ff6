"""oss_compare.crosscheck without a renderer: its region means and ratios on
synthetic seeds of known means, its verdict, its record in the report
(metrics.json's mitsuba_crosscheck and the page's section), the job's keys
mitsuba_frame and mitsuba_samples. The renders themselves:
tests/batch/test_mitsuba_crosscheck.py."""

import json
import os

import numpy as np
import pytest

from oss_compare import crosscheck, page
from oss_compare import job as jobs


def _seeds(value, count, noise, rng, shape=(12, 20)):
    """`count` RGBA images: an object of alpha 1 in columns 5 to 14 of mean
    `value` (+- noise per seed), background alpha 0."""
    out = []
    for _ in range(count):
        px = np.zeros(shape + (4,), np.float32)
        px[2:10, 5:15, :3] = value + noise * rng.standard_normal()
        px[2:10, 5:15, 3] = 1.0
        out.append(px)
    return out


def test_the_ratios_are_the_means_over_the_object_and_its_halves():
    rng = np.random.default_rng(1)
    renders = {"cycles": _seeds(0.04, 8, 1e-4, rng), "mitsuba": _seeds(0.042, 8, 1e-3, rng),
               "plain": _seeds(0.041, 8, 2e-4, rng)}
    regions = crosscheck.compare(renders)
    assert list(regions) == list(crosscheck.REGIONS)
    for name, r in regions.items():
        assert r["cycles"][0] == pytest.approx(0.04, rel=0.01), name
        assert r["ratio"] == pytest.approx(r["mitsuba"][0] / r["cycles"][0], rel=1e-12)
        assert r["ratio"] == pytest.approx(1.05, abs=0.02), name
        assert r["plain/cycles"] == pytest.approx(1.025, abs=0.01)
        assert r["mitsuba/plain"] == pytest.approx(r["mitsuba"][0] / r["plain"][0], rel=1e-12)
        # the error of a ratio: both relative errors of the mean in quadrature
        (mc, ec), (mm, em) = r["cycles"], r["mitsuba"]
        assert r["ratio_error"] == pytest.approx(r["ratio"] * np.hypot(ec / mc, em / mm), rel=1e-9)
        assert 0.0 < r["ratio_error"] < 0.02


def test_the_verdict_is_5_percent_plus_3_sigma_on_the_object():
    def result(ratio, error):
        return {"regions": {"object": {"ratio": ratio, "ratio_error": error}}}
    assert crosscheck.agrees(result(1.049, 0.0))
    assert crosscheck.agrees(result(0.951, 0.0))
    assert not crosscheck.agrees(result(1.06, 0.001))
    assert crosscheck.agrees(result(1.06, 0.004))   # 0.05 + 3 x 0.004 = 0.062
    assert not crosscheck.agrees(result(0.90, 0.01))


def test_a_noisy_or_dark_cross_check_is_inconclusive():
    def result(ratio, error, mitsuba=0.04):
        return {"regions": {"object": {"ratio": ratio, "ratio_error": error, "mitsuba": [mitsuba, 0.0]}}}
    assert crosscheck.verdict(result(1.01, 0.01)) == "agrees"
    assert crosscheck.verdict(result(1.20, 0.01)) == "disagrees"
    assert crosscheck.verdict(result(1.01, 0.08)) == "inconclusive"   # 3 sigma: 24%
    assert crosscheck.verdict(result(0.0, 0.0, mitsuba=0.0)) == "inconclusive"   # no light found
    assert crosscheck.verdict(result(float("nan"), float("nan"))) == "inconclusive"


def test_a_frame_without_an_object_is_an_error():
    rng = np.random.default_rng(2)
    empty = [np.zeros((6, 6, 4), np.float32) for _ in range(3)]
    with pytest.raises(crosscheck.CrossCheckError, match="no object"):
        crosscheck.compare({"cycles": empty, "mitsuba": _seeds(0.1, 3, 0.0, rng, (6, 6))})


def test_the_cross_check_renders_at_most_96_pixels_wide():
    assert crosscheck.size((960, 540)) == (96, 54)
    assert crosscheck.size((64, 36)) == (64, 36)
    assert crosscheck.size((1920, 200)) == (96, 10)


def _result(tmp_path):
    rng = np.random.default_rng(3)
    regions = crosscheck.compare({"cycles": _seeds(0.04, 4, 1e-4, rng), "mitsuba": _seeds(0.0396, 4, 2e-4, rng)})
    result = {"job": {}, "scene": "bunny", "frame": 41, "resolution": [96, 54],
              "lights": [{"name": "Key", "radius": 0.025}], "mitsuba": {"version": "3.9.1", "variant": "scalar_rgb",
                                                                         "integrator": "volpathmis", "samples": 256},
              "cycles_samples": 64, "plain_samples": 0, "seeds": 4, "tolerance": crosscheck.TOLERANCE,
              "regions": regions}
    result["verdict"] = crosscheck.verdict(result)
    result["agrees"] = result["verdict"] == "agrees"
    base = crosscheck.folder(str(tmp_path))
    os.makedirs(base)
    with open(os.path.join(base, "crosscheck.json"), "w") as f:
        json.dump(result, f)
    return result


def test_the_report_shows_the_table_the_version_and_the_difference_image(tmp_path):
    result = _result(tmp_path)
    record = crosscheck.report_record(str(tmp_path))
    assert record["difference"] == os.path.join("mitsuba", "difference.png")
    assert record["regions"]["object"]["ratio"] == pytest.approx(result["regions"]["object"]["ratio"])
    text = "\n".join(page.crosscheck_html(record))
    assert "Mitsuba 3.9.1 (scalar_rgb, volpathmis" in text and "<b>Agrees</b>" in text
    assert "mitsuba/difference.png" in text
    ratio = result["regions"]["object"]["ratio"]
    assert f"{ratio:.4f}" in text and 0.98 < ratio < 1.0
    noisy = record | {"verdict": "inconclusive"}
    assert "<b>Inconclusive</b>: too noisy to tell (the ratio's error is" in "\n".join(page.crosscheck_html(noisy))
    dark = json.loads(json.dumps(noisy))
    dark["regions"]["object"]["mitsuba"] = [0.0, 0.0]
    assert "<b>Inconclusive</b>: Mitsuba found no light on the object" in "\n".join(page.crosscheck_html(dark))


def test_a_failed_cross_check_is_said_in_the_report(tmp_path):
    assert crosscheck.report_record(str(tmp_path))["failed"].startswith("no result in ")
    base = crosscheck.folder(str(tmp_path))
    os.makedirs(base)
    with open(os.path.join(base, "failed.txt"), "w") as f:
        f.write("Mitsuba (/usr/bin/python3) failed (exit 2): Mitsuba 3 is not installed\n")
    text = "\n".join(page.crosscheck_html(crosscheck.report_record(str(tmp_path))))
    assert "did not run: Mitsuba (/usr/bin/python3) failed (exit 2): Mitsuba 3 is not installed" in text
    # a broken result is not a result
    with open(os.path.join(base, "crosscheck.json"), "w") as f:
        f.write("{not json")
    assert "failed" in crosscheck.report_record(str(tmp_path))


def test_the_job_keys():
    job = jobs.from_values({"scene": "bunny", "frames": "1-81:40", "mitsuba_frame": 41, "mitsuba_samples": 64})
    assert (job.mitsuba_frame, job.mitsuba_samples) == (41, 64)
    assert job.to_dict()["mitsuba_frame"] == 41
    assert jobs.from_values({"scene": "bunny"}).mitsuba_frame == 0
    with pytest.raises(jobs.JobError, match=r"^mitsuba_frame: frame 42 is not one of the job's frames \(1, 41, 81\)"):
        jobs.from_values({"scene": "bunny", "frames": "1-81:40", "mitsuba_frame": 42})
    with pytest.raises(jobs.JobError, match="^mitsuba_frame: the cross-check checks the ground truth"):
        jobs.from_values({"scene": "bunny", "frames": [41], "models": "oss", "mitsuba_frame": 41})
    with pytest.raises(jobs.JobError, match="^mitsuba_samples"):
        jobs.from_values({"scene": "bunny", "mitsuba_samples": 0})
    with pytest.raises(jobs.JobError, match="^mitsuba_frame '': expected one of the job's frames"):
        jobs.from_values({"scene": "bunny", "mitsuba_frame": ""})


def test_a_failing_blender_is_one_line_and_leaves_no_plan(tmp_path):
    from oss_compare import cli
    plan = jobs.from_values({"scene": "bunny", "frames": [41]}).to_dict() | {"addon_dir": cli.ADDON_DIR,
                                                                            "scenes_dir": cli.SCENES_DIR}
    out = str(tmp_path / "mitsuba")
    with pytest.raises(crosscheck.CrossCheckError, match=r"^Blender's half failed \(exit 1\): no output$"):
        crosscheck.run(plan, "false", 41, out, 16)
    assert os.listdir(out) == []


def test_the_signature_follows_the_scene_and_the_settings():
    from oss_compare import cli
    plan = jobs.from_values({"scene": "bunny", "frames": [41]}).to_dict() | {"addon_dir": cli.ADDON_DIR,
                                                                            "scenes_dir": cli.SCENES_DIR}
    a = crosscheck.signature(plan, 41, 256)
    assert a == crosscheck.signature(dict(plan), 41, 256)
    assert a["scene_digest"].startswith("bunny:")
    assert a != crosscheck.signature(plan, 41, 512) and a != crosscheck.signature(plan | {"preset": "skin1"}, 41, 256)
    assert a != crosscheck.signature(plan | {"reference": "plain"}, 41, 256)
