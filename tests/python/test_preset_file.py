"""Preset files through the module (oss.save_preset_file, oss.load_preset_file,
oss.PresetFile, oss.Material.from_file) and through oss-glsl --preset-file:
round trips of every built-in preset and of random materials with every
value exact, the one-line ValueError of each kind of bad file, a failed
write that keeps the earlier file, and the shader exported from a file equal
to the one exported from the same values given as --preset and --param."""

import json
import math
import os
import pathlib
import random
import subprocess

import pytest

import oss

MODELS = tuple(oss.MODELS)
TABLE = {row["name"]: row for row in oss.param_table()}
PRESETS = [p["name"] for p in oss.presets()]


def file_params(model):
    """The parameters a preset file of `model` holds (the core's preset_file_params):
    those the model reads in either mode, and those that one of them follows."""
    reads = {name for name, row in TABLE.items() if model in row["read_by"]["exact"] + row["read_by"]["scene"]}
    followed = {TABLE[name]["follows"] for name in reads if TABLE[name]["follows"]}
    return [name for name in TABLE if name in reads | followed]


def same_values(a, b, model):
    for name in file_params(model):
        assert a.get(name) == b.get(name), (model, name, a.get(name), b.get(name))


@pytest.mark.parametrize("model", MODELS)
@pytest.mark.parametrize("mode", ["scene", "exact"])
def test_every_built_in_preset_round_trips(tmp_path, model, mode):
    for preset in PRESETS:
        path = tmp_path / f"{preset}.json"
        material = oss.Material(preset)
        oss.save_preset_file(str(path), material, model, mode=mode, name=f"{preset} fitted", base_preset=preset)
        loaded = oss.load_preset_file(str(path))
        assert (loaded.name, loaded.model, loaded.mode, loaded.base_preset, loaded.fit) == (
            f"{preset} fitted", model, mode, preset, None)
        same_values(loaded.material, material, model)
        same_values(oss.Material.from_file(path), material, model)  # an os.PathLike too
        # The file is plain JSON with the documented keys and the model's parameters.
        doc = json.loads(path.read_text())
        assert list(doc) == ["format", "version", "name", "model", "mode", "base_preset", "values"]
        assert (doc["format"], doc["version"]) == ("oss-preset", 1)
        assert list(doc["values"]) == file_params(model)


def _random_value(row, rng):
    lo = row["min"] if not row["min_exclusive"] else math.nextafter(row["min"], row["max"])
    hi = row["max"]

    def number():
        pick = rng.random()
        if pick < 0.1:
            return lo
        if pick < 0.2:
            return hi
        if pick < 0.4 and lo >= 0:  # log-uniform: small values too
            a = max(lo, hi * 1e-12)
            return min(hi, max(lo, a * (hi / a) ** rng.random()))
        return min(hi, max(lo, lo + (hi - lo) * rng.random()))

    if row["type"] == "float":
        return number()
    if row["type"] == "color":
        return (number(), number(), number())
    if row["type"] == "enum":
        return rng.choice(row["choices"])
    return rng.random() < 0.5


def test_random_materials_round_trip_exactly(tmp_path):
    rng = random.Random(2014)
    path = tmp_path / "random.json"
    done = 0
    for i in range(150):
        model = MODELS[i % len(MODELS)]
        values = {name: _random_value(row, rng) for name, row in TABLE.items()}
        material = oss.Material(**values)
        fit = {"reference": f"random {i}", "train_error": rng.random(), "free": ["rho_d", "f_s"],
               "frames": {"train": [1, 31], "heldout": [61]}, "nested": [{"x": None, "ok": True}]}
        try:
            oss.save_preset_file(path, material, model, mode=rng.choice(["scene", "exact"]), fit=fit)
        except ValueError as exc:  # the dipole's extinction floor (brdf, bssrdf)
            assert "sigma_a' + 'sigma_s'" in str(exc) and model != "oss", exc
            continue
        loaded = oss.load_preset_file(path)
        same_values(loaded.material, material, model)
        assert loaded.fit == fit and list(loaded.fit) == list(fit)  # kept as it was, in its order
        assert loaded.name == "random"  # the file's name without extension
        done += 1
    assert done > 130


def test_preset_file_objects(tmp_path):
    f = oss.PresetFile(oss.Material("marble", rho_s=0.05), "brdf", mode="exact", name="fitted marble",
                       base_preset="marble", fit={"heldout_error": 0.02})
    assert (f.name, f.model, f.mode, f.base_preset, f.fit, f.fit_json) == (
        "fitted marble", "brdf", "exact", "marble", {"heldout_error": 0.02}, '{"heldout_error":0.02}')
    assert oss.load_preset_file(_saved(tmp_path, f)).fit_json == f.fit_json
    assert f.material.rho_s == 0.05
    assert repr(f) == ("<oss.PresetFile 'fitted marble': model 'brdf', mode 'exact', base preset 'marble', "
                       "with fit metadata>")
    # A material the model cannot take is refused before anything is written.
    with pytest.raises(ValueError, match=r"^parameters 'sigma_a' \+ 'sigma_s' = 0 in channel R"):
        oss.PresetFile(oss.Material(sigma_a=0, sigma_s=0), "bssrdf")


def _saved(tmp_path, f):
    path = tmp_path / "saved.json"
    oss.save_preset_file(path, f.material, f.model, f.mode, f.name, f.base_preset, f.fit)
    return path


def _good(**changes):
    doc = {"format": "oss-preset", "version": 1, "name": "n", "model": "oss", "mode": "scene",
           "values": {"rho_d": 0.5}}
    for key, value in changes.items():
        if value is None:
            doc.pop(key)
        else:
            doc[key] = value
    return json.dumps(doc)


OSS_PARAMS = ", ".join(file_params("oss"))
BAD_FILES = [
    ("unknown key", _good(colour=1),
     "unknown key 'colour': expected one of format, version, name, model, mode, base_preset, values, fit"),
    ("unknown parameter", _good(values={"rho_x": 1}),
     f"unknown key 'values.rho_x': expected a parameter of model 'oss': {OSS_PARAMS}"),
    ("out of range", _good(values={"eta_t": 5}),
     "key 'values.eta_t': parameter 'eta_t' = 5 is out of range: expected 0.4 <= eta_t <= 3.5"),
    ("wrong type", _good(values={"sigma_a": "red"}),
     "key 'values.sigma_a': expected a colour [r, g, b] of three numbers, got a string (\"red\")"),
    ("a choice by index", _good(values={"ward_variant": 2}),
     "key 'values.ward_variant': expected one of \"original\", \"duer\", \"balanced\" (a string), got a number (2)"),
    ("wrong model", _good(model="ward"), "key 'model': unknown model 'ward': expected one of: brdf, bssrdf, oss"),
    ("missing model", _good(model=None), "key 'model' is missing: expected one of \"brdf\", \"bssrdf\", \"oss\""),
    ("model and parameter", _good(model="bssrdf"),
     "key 'values.rho_d': parameter 'rho_d' is not read by model 'bssrdf': expected one of its parameters: "
     "sigma_a, sigma_s, eta, k, fresnel, mm_per_unit"),
    ("wrong format", _good(format="oss-job"),
     "key 'format': expected \"oss-preset\" (an OSS preset file), got a string (\"oss-job\")"),
    ("wrong version", _good(version=2),
     "key 'version': expected 1 (this build reads version 1 of the format), got a number (2)"),
    ("truncated", _good()[:40],
     "is not valid JSON: parse error at line 1, column 41: syntax error while parsing object key - invalid string: "
     "missing closing quote; last read: '\"'; expected string literal"),
    ("not JSON", "format = 'oss-preset'\n",
     "is not valid JSON: parse error at line 1, column 2: syntax error while parsing value - invalid literal; "
     "last read: 'fo'"),
]


@pytest.mark.parametrize("what, text, message", BAD_FILES, ids=[c[0] for c in BAD_FILES])
def test_bad_files_are_one_line_naming_the_file_and_the_key(tmp_path, what, text, message):
    path = tmp_path / "bad.json"
    path.write_text(text)
    for load in (oss.load_preset_file, oss.Material.from_file):
        with pytest.raises(ValueError) as err:
            load(str(path))
        assert str(err.value) == f"preset file '{path}': {message}"
        assert len(str(err.value).splitlines()) == 1


def test_a_missing_file(tmp_path):
    with pytest.raises(ValueError, match=r"^preset file '.*none\.json': cannot be read: No such file or directory$"):
        oss.load_preset_file(tmp_path / "none.json")


def test_a_failed_write_keeps_the_earlier_file(tmp_path):
    path = tmp_path / "kept.json"
    oss.save_preset_file(path, oss.Material("skin1"), "oss", name="old")
    before = path.read_bytes()
    # Refused values: nothing is written.
    with pytest.raises(ValueError, match="^fit: Out of range float values are not JSON compliant"):
        oss.save_preset_file(path, oss.Material("skin1"), "oss", fit={"train_error": math.nan})
    # A write the file system refuses (the path is a folder): RuntimeError, no temporary left.
    folder = tmp_path / "folder.json"
    folder.mkdir()
    with pytest.raises(RuntimeError, match=r"cannot be written \(renaming the temporary file over it\): Is a "
                                           r"directory"):
        oss.save_preset_file(folder, oss.Material("skin1"), "oss")
    assert path.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["folder.json", "kept.json"]


# --- oss-glsl --preset-file -------------------------------------------------

def _oss_glsl():
    """oss-glsl of this build: $OSS_GLSL, or build/glsl beside the module's build/plugin."""
    path = os.environ.get("OSS_GLSL") or str(pathlib.Path(oss.__file__).resolve().parent.parent / "glsl" / "oss-glsl")
    assert os.access(path, os.X_OK), f"oss-glsl not found at {path} (build the target oss-glsl, or set OSS_GLSL)"
    return path


def _glsl(*args, check=True):
    p = subprocess.run([_oss_glsl(), *args], capture_output=True, text=True)
    if check:
        assert p.returncode == 0, p.stderr
    return p


def _param_args(material, model):
    """--param NAME=VALUE for every value a preset file of `model` holds (repr: the shortest exact text)."""
    out = []
    for name in file_params(model):
        v = material.get(name)
        if isinstance(v, bool):
            text = "true" if v else "false"
        elif isinstance(v, tuple):
            text = ",".join(repr(float(x)) for x in v)
        elif isinstance(v, str):
            text = v
        else:
            text = repr(float(v))
        out += ["--param", f"{name}={text}"]
    return out


@pytest.mark.parametrize("model", MODELS)
@pytest.mark.parametrize("flags", [[], ["--uniforms"], ["--lights", "4"], ["--target", "gles100", "--snippet"]],
                         ids=["baked", "uniforms", "lights", "gles100-snippet"])
def test_oss_glsl_exports_the_file_as_the_same_values_given_by_hand(tmp_path, model, flags):
    # A fitted-looking material: the preset's optics and other values of every parameter.
    rng = random.Random(MODELS.index(model))
    values = {name: _random_value(TABLE[name], rng) for name in file_params(model)
              if name not in ("sigma_a", "sigma_s", "eta", "mm_per_unit")}
    material = oss.Material("skin2", **values)
    path = tmp_path / "fitted.json"
    oss.save_preset_file(path, material, model, base_preset="skin2", fit={"train_error": 0.1})
    by_hand = ["--model", model, "--preset", "skin2", *_param_args(material, model)]
    for listing in ([], ["--list-uniforms"]):  # the shader, and its inputs with their values
        from_file = _glsl("--preset-file", str(path), *flags, *listing).stdout
        assert from_file == _glsl(*by_hand, *flags, *listing).stdout
        # --model may repeat the file's model.
        assert _glsl("--model", model, "--preset-file", str(path), *flags, *listing).stdout == from_file
    # A --param on top of the file sets its value.
    changed = _glsl("--preset-file", str(path), "--param", "sigma_a=0.5,0.5,0.5", *flags, "--list-uniforms").stdout
    assert changed == _glsl(*by_hand, "--param", "sigma_a=0.5,0.5,0.5", *flags, "--list-uniforms").stdout
    assert changed != from_file


def test_oss_glsl_preset_file_errors(tmp_path):
    path = tmp_path / "brdf.json"
    oss.save_preset_file(path, oss.Material("skin1"), "brdf")
    p = _glsl("--preset-file", str(path), "--model", "oss", check=False)
    assert (p.returncode, p.stdout) == (2, "")
    assert p.stderr == ("oss-glsl: error: --model oss disagrees with the preset file's model 'brdf': leave --model "
                        "out or give the file's model\n")
    p = _glsl("--preset-file", str(path), "--preset", "skin1", check=False)
    assert p.returncode == 2 and "--preset and --preset-file both give the material" in p.stderr
    bad = tmp_path / "bad.json"
    bad.write_text(_good(values={"rho_d": 11}))
    p = _glsl("--preset-file", str(bad), check=False)
    assert (p.returncode, p.stdout) == (2, "")
    assert p.stderr == (f"oss-glsl: error: preset file '{bad}': key 'values.rho_d': parameter 'rho_d' = 11 is out "
                        "of range: expected 0 <= rho_d <= 10\n")
    p = _glsl("--preset-file", check=False)
    assert p.returncode == 2 and p.stderr == "oss-glsl: error: --preset-file needs a value\n"


# --- oss-compare --preset-file ---------------------------------------------

def _compare():
    """oss_compare's job and driver, from the source tree (bpy-free)."""
    root = os.environ.get("OSS_SOURCE_DIR") or str(pathlib.Path(__file__).resolve().parents[2])
    import sys
    for tree in ("python-addon", "compare"):
        if os.path.join(root, tree) not in sys.path:
            sys.path.insert(0, os.path.join(root, tree))
    from oss_compare import cli, job
    return cli, job


def test_oss_compare_takes_preset_files_per_model_row(tmp_path, monkeypatch):
    cli, jobs = _compare()
    scene_file, exact_file = tmp_path / "oss.json", tmp_path / "oss-exact.json"
    oss.save_preset_file(scene_file, oss.Material("skin1", rho_d=0.7), "oss", name="fitted")
    oss.save_preset_file(exact_file, oss.Material("skin1", rho_ts=0.05), "oss", mode="exact")
    args = cli.parse_args(["--models", "oss,oss-exact,groundtruth", "--preset-file", str(scene_file),
                           "--preset-file", str(exact_file), "--out", str(tmp_path / "out")])
    job = cli.build_job(args)
    assert job.preset_files == (str(scene_file), str(exact_file))
    assert set(job.preset_file_materials) == {"oss", "oss-exact"}
    assert job.preset_file_materials["oss"]["values"]["rho_d"] == 0.7
    assert job.preset_file_materials["oss-exact"]["values"]["rho_ts"] == 0.05
    assert job.preset_file_materials["oss"]["name"] == "fitted"
    # The worker's plan carries the values (a Dask worker may not see the files).
    plan = json.loads(json.dumps(job.to_dict()))
    assert plan["preset_files"] == [str(scene_file), str(exact_file)]
    assert oss.Material(**plan["preset_file_materials"]["oss"]["values"]).rho_d == 0.7
    # A job file takes the key too, a relative path made absolute.
    monkeypatch.chdir(tmp_path)
    assert jobs.from_values({"models": "oss", "preset_files": ["oss.json"]}).preset_files == (str(scene_file),)
    assert jobs.from_values({"models": "oss", "preset_files": "oss.json"}).preset_files == (str(scene_file),)


def test_oss_compare_preset_file_errors(tmp_path):
    _, jobs = _compare()
    path = tmp_path / "brdf.json"
    oss.save_preset_file(path, oss.Material("skin1"), "brdf")
    bad = tmp_path / "bad.json"
    bad.write_text(_good(values={"rho_d": 11}))
    cases = [
        ({"models": "oss", "preset_files": [str(path)]},
         f"preset file '{path}' is for the model 'brdf' (brdf, scene mode), which the job does not render: expected "
         f"one of the models oss"),
        ({"models": "brdf", "preset_files": [str(path), str(path)]},
         f"preset files '{path}' and '{path}' are both for the model 'brdf': expected one file per model"),
        ({"models": "oss", "preset_files": [str(bad)]},
         f"preset file '{bad}': key 'values.rho_d': parameter 'rho_d' = 11 is out of range: expected 0 <= rho_d <= 10"),
        ({"models": "oss", "preset_files": [3]}, "preset_files [3]: expected a list of preset file paths"),
        ({"models": "oss", "preset_files": []}, "preset_files []: expected a list of preset file paths"),
    ]
    for values, message in cases:
        with pytest.raises(jobs.JobError) as err:
            jobs.from_values(values)
        assert str(err.value) == message
