"""oss-compare's job: options and job files, validated before anything runs."""

import json
import os

import pytest

from oss_compare import job as jobs


def test_defaults_and_image_list():
    job = jobs.from_values({"models": "oss,groundtruth", "engines": "eevee,cycles", "frames": "1-120:60"})
    assert job.frames == (1, 61)
    assert job.images() == [("eevee", "oss", 1), ("cycles", "oss", 1), ("cycles", "groundtruth", 1),
                            ("eevee", "oss", 61), ("cycles", "oss", 61), ("cycles", "groundtruth", 61)]
    assert job.image_path("cycles", "oss", 61).endswith(os.path.join("exr", "oss_cycles_0061.exr"))


def test_default_models_compare_scene_lit_exact_oss_principled_and_truth():
    job = jobs.from_values({})
    assert job.models == ("brdf", "bssrdf", "oss", "oss-exact", "principled", "principled-sss", "groundtruth")
    assert set(job.models) <= set(jobs.MODELS) and set(jobs.EXACT_MODELS) <= set(jobs.MODELS)


@pytest.mark.parametrize("models,refused",
                         [("oss", "oss"), ("bssrdf,brdf", "bssrdf"), ("brdf,oss,bssrdf", "oss, bssrdf")])
def test_grey_texture_is_refused_for_the_scene_lit_oss_and_bssrdf(models, refused):
    with pytest.raises(jobs.JobError) as err:
        jobs.from_values({"models": models, "texture": "grey"})
    msg = str(err.value)
    assert msg.startswith("texture 'grey'") and f"the scene-lit {refused} have no colour input" in msg
    assert "-exact" in msg


def test_grey_texture_is_accepted_for_brdf_exact_models_and_principled():
    job = jobs.from_values({"models": "brdf,brdf-exact,bssrdf-exact,oss-exact,principled,principled-sss,groundtruth",
                            "texture": "grey"})
    assert job.texture == "grey"
    with pytest.raises(jobs.JobError, match="texture 'grey'"):  # the default models include oss and bssrdf
        jobs.from_values({"texture": "grey"})


@pytest.mark.parametrize("text,frames", [("1-120:30", (1, 31, 61, 91)), ("5", (5,)), ("1,31,31,7", (1, 7, 31)),
                                         ("120", (120,))])
def test_frames(text, frames):
    assert jobs.parse_frames(text, "character") == frames


@pytest.mark.parametrize("values,message", [
    ({"scene": "castle"}, "unknown scene 'castle'"),
    ({"scene": "/nonexistent/x.blend"}, "no such .blend file"),
    ({"models": "oss,phong"}, "unknown model 'phong'"),
    ({"engines": "eevee,workbench"}, "unknown engine 'workbench'"),
    ({"frames": "1-200:30"}, "frame 121 is outside the scene 'character' (frames 1-120)"),
    ({"frames": "0"}, "frame 0 is outside"),
    ({"frames": "10-5"}, "START <= END"),
    ({"frames": "a-b"}, "expected START-END:STEP"),
    ({"resolution": "960"}, "resolution '960'"),
    ({"resolution": "4x4"}, "each 8 to 8192"),
    ({"jobs": 0}, "jobs '0'"),
    ({"samples": "many"}, "samples 'many': expected an integer"),
    ({"camera": "drone"}, "unknown camera 'drone'"),
    ({"texture": "plaid"}, "unknown texture 'plaid'"),
    ({"resolutoin": "960x540"}, "unknown key 'resolutoin'"),
])
def test_bad_values_name_the_problem(values, message):
    with pytest.raises(jobs.JobError) as err:
        jobs.from_values(values)
    assert message in str(err.value)


def test_job_files(tmp_path):
    j = tmp_path / "job.json"
    j.write_text(json.dumps({"models": ["oss", "brdf"], "frames": [1, 61], "resolution": [320, 180]}))
    job = jobs.from_values(jobs.load_job_file(str(j)))
    assert job.models == ("oss", "brdf") and job.frames == (1, 61) and job.resolution == (320, 180)
    t = tmp_path / "job.toml"
    t.write_text('models = "oss"\nframes = "1-120:60"\nengines = ["cycles"]\n')
    job = jobs.from_values(jobs.load_job_file(str(t)))
    assert job.engines == ("cycles",) and job.frames == (1, 61)
    bad = tmp_path / "bad.toml"
    bad.write_text('models = "oss"\nframez = 3\n')
    with pytest.raises(jobs.JobError, match="unknown key 'framez'"):
        jobs.from_values(jobs.load_job_file(str(bad)))
    broken = tmp_path / "broken.json"
    broken.write_text("{models: oss")
    with pytest.raises(jobs.JobError, match="not valid JSON"):
        jobs.load_job_file(str(broken))
    with pytest.raises(jobs.JobError, match="cannot be read"):
        jobs.load_job_file(str(tmp_path / "missing.json"))


def test_output_folder_must_be_writable(tmp_path):
    (tmp_path / "file").write_text("x")
    with pytest.raises(jobs.JobError, match="cannot be written"):
        jobs.check_output_folder(str(tmp_path / "file" / "out"))
    jobs.check_output_folder(str(tmp_path / "ok"))
    assert (tmp_path / "ok" / "exr").is_dir() and os.listdir(tmp_path / "ok") == ["exr"]


@pytest.mark.parametrize("values,message", [
    ({"samples": float("inf")}, "samples 'inf': expected an integer"),
    ({"jobs": float("-inf")}, "jobs '-inf': expected an integer"),
    ({"groundtruth_samples": float("nan")}, "expected an integer"),
    ({"resolution": []}, "resolution []: expected [WIDTH, HEIGHT]"),
    ({"resolution": [960]}, "resolution [960]: expected [WIDTH, HEIGHT]"),
    ({"resolution": [float("inf"), 540]}, "expected [WIDTH, HEIGHT]"),
    ({"scene": ["character"]}, "scene [\"character\"]: expected a name"),
    ({"frames": "12345678901234567890"}, "frame 12345678901234567890 is outside"),
    ({"frames": [12345678901234567890]}, "frame 12345678901234567890 is outside"),
    ({"frames": "1-300000000"}, "frame 121 is outside the scene 'character'"),
    ({"frames": []}, "expected a list of frame numbers"),
    ({"frames": float("inf")}, "expected START-END:STEP"),
    ({"out": None}, "out null: expected the path of the output folder"),
    ({"out": ""}, "expected the path of the output folder"),
    ({"out": ["a"]}, "expected the path of the output folder"),
])
def test_hostile_values_are_one_line_errors(values, message):
    """Values that raised OverflowError, IndexError, TypeError or MemoryError
    (or made a folder './None') before they were checked."""
    with pytest.raises(jobs.JobError) as err:
        jobs.from_values(values)
    assert message in str(err.value) and "\n" not in str(err.value)


def test_a_huge_range_of_a_blend_scene_is_refused_before_it_is_built(tmp_path):
    blend = tmp_path / "x.blend"
    blend.write_bytes(b"BLENDER")
    with pytest.raises(jobs.JobError, match="frame 1048577 is outside"):
        jobs.from_values({"scene": str(blend), "frames": "1-300000000"})


@pytest.mark.parametrize("text", ['samples = inf\n', 'jobs = -inf\n', 'resolution = []\n', 'scene = ["a"]\n'])
def test_toml_inf_and_wrong_types(tmp_path, text):
    t = tmp_path / "job.toml"
    t.write_text(text)
    with pytest.raises(jobs.JobError):
        jobs.from_values(jobs.load_job_file(str(t)))


def test_json_infinity(tmp_path):
    j = tmp_path / "job.json"
    j.write_text('{"samples": Infinity, "jobs": 1}')
    with pytest.raises(jobs.JobError, match="samples 'inf'"):
        jobs.from_values(jobs.load_job_file(str(j)))


def test_the_reference_method_is_the_scenes_unless_given():
    """Shadow rays by default, plain path tracing on the dragon (where the
    cross-check measured the shadow rays' bias), at PLAIN_SAMPLES_FACTOR
    times the default samples unless the job gives a count; either on
    request; anything else is a one-line error."""
    assert [jobs.from_values({"scene": s}).reference for s in ("bunny", "head", "character")] == ["shadow-rays"] * 3
    default = jobs.Job().groundtruth_samples
    assert jobs.from_values({"scene": "bunny"}).groundtruth_samples == default
    dragon = jobs.from_values({"scene": "dragon"})
    assert dragon.reference == "plain" and dragon.groundtruth_samples == default * jobs.PLAIN_SAMPLES_FACTOR
    assert jobs.from_values({"scene": "dragon", "groundtruth_samples": 300}).groundtruth_samples == 300
    shadow = jobs.from_values({"scene": "dragon", "reference": "shadow-rays"})
    assert shadow.reference == "shadow-rays" and shadow.groundtruth_samples == default
    job = jobs.from_values({"scene": "bunny", "reference": "plain"})
    assert job.reference == "plain" and job.to_dict()["reference"] == "plain"
    assert job.groundtruth_samples == default * jobs.PLAIN_SAMPLES_FACTOR
    with pytest.raises(jobs.JobError, match=r"^unknown reference 'nee': expected one of plain, shadow-rays$"):
        jobs.from_values({"scene": "bunny", "reference": "nee"})
