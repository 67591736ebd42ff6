"""oss-compare and oss-fit under hostile input (issue 25, classes 3 to 6),
with no Blender: one line and exit 2, never a traceback, for an --out-dir
onto a file or a read-only folder and a malformed --scheduler; oss-fit
refuses to fit when a training capture is missing; every empty option is
an error naming it; a job file is parsed by its suffix (job.TOML is TOML);
job files, captures and cache metadata have a size limit."""

import json
import os

import pytest

from hardening_util import fake_blender, fake_fit_run, one_line_error, run, shared, unprivileged_user  # noqa: F401 (fixtures)


def fitted_files(folder):
    return sorted(n for n in os.listdir(folder) if n.endswith("-fitted.json")) if os.path.isdir(folder) else []


# ----------------------------------------------------------------------------
# oss-fit: --out-dir and missing captures

@pytest.fixture
def fit_run(tmp_path):
    return fake_fit_run(str(tmp_path / "run"))


@pytest.mark.parametrize("case,message", [("file", "is not a folder"), ("under-file", "cannot be written")])
def test_oss_fit_out_dir_onto_a_file(tmp_path, fit_run, case, message):
    (tmp_path / "file").write_text("the user's file\n")
    out_dir = str(tmp_path / "file") + ("/fits" if case == "under-file" else "")
    p = run("fit_cli", fit_run, "--models", "brdf", "--out-dir", out_dir)
    assert one_line_error(p, "oss-fit", "--out-dir", f"'{out_dir}'", message), (p.returncode, p.stderr)
    assert (tmp_path / "file").read_text() == "the user's file\n"


def test_oss_fit_out_dir_read_only(shared):
    user = unprivileged_user()  # root writes into a read-only folder: run as nobody then
    out = fake_fit_run(os.path.join(shared, "run"))
    ro = os.path.join(shared, "ro")
    os.mkdir(ro)
    os.chmod(ro, 0o555)
    p = run("fit_cli", out, "--models", "brdf", "--out-dir", ro, user=user)
    assert one_line_error(p, "oss-fit", "--out-dir", "cannot be written"), (p.returncode, p.stderr)


def test_oss_fit_refuses_a_missing_training_capture(tmp_path, fit_run):
    os.remove(os.path.join(fit_run, "fit", "capture_0001.npz"))
    p = run("fit_cli", fit_run, "--models", "brdf", "--out-dir", str(tmp_path / "fits"))
    assert one_line_error(p, "oss-fit", "training frame(s) 1", "capture_0001.npz"), (p.returncode, p.stderr)
    assert fitted_files(str(tmp_path / "fits")) == [] and fitted_files(os.path.join(fit_run, "fit")) == []
    # Training frames that have their captures fit; the held-out frame
    # without one is named, not silently dropped.
    p = run("fit_cli", fit_run, "--models", "brdf", "--fit-frames", "61", "--out-dir", str(tmp_path / "fits"))
    assert p.returncode == 0, p.stderr
    assert "held-out frame(s) 1 have a ground truth but no capture" in p.stdout and "capture_0001.npz" in p.stdout
    fit = json.load(open(tmp_path / "fits" / "brdf-fitted.json"))["fit"]
    assert fit["train_frames"] == [61] and fit["held_out_frames"] == []


def test_oss_fit_with_every_capture_fits_and_holds_out(tmp_path, fit_run):
    p = run("fit_cli", fit_run, "--models", "brdf", "--out-dir", str(tmp_path / "fits"))
    assert p.returncode == 0 and "have a ground truth but no capture" not in p.stdout, p.stderr
    fit = json.load(open(tmp_path / "fits" / "brdf-fitted.json"))["fit"]
    assert fit["train_frames"] == [1] and fit["held_out_frames"] == [61]


# ----------------------------------------------------------------------------
# --scheduler

def test_a_malformed_scheduler_address_is_one_line(tmp_path):
    pytest.importorskip("distributed", reason="--scheduler needs Dask (python3-distributed)")
    for address in ("tcp://[::1", "tcp://[::1]", "tcp://::1:8786", "tcp://[zz]:8786", "tcp://host:99999"):
        p = run("cli", "--scheduler", address, "--out", str(tmp_path / "cmp"))
        assert one_line_error(p, "oss-compare", f"--scheduler '{address}'"), (address, p.returncode, p.stderr)


# ----------------------------------------------------------------------------
# Empty options

COMPARE_OPTIONS = ["--job", "--scene", "--models", "--engines", "--frames", "--resolution", "--out", "--jobs",
                   "--samples", "--groundtruth-samples", "--camera", "--preset", "--texture", "--view",
                   "--preset-file", "--blender", "--scheduler", "--retries", "--scratch", "--task-frames",
                   "--fit-frames", "--reference-cache", "--mitsuba-frame", "--mitsuba-samples", "--reference"]


def exit_code(main, argv):
    try:
        return main(argv)
    except SystemExit as exc:
        return exc.code


def test_the_option_list_is_complete():
    from oss_compare import cli
    taking_values = {s for a in cli.parser()._actions if a.nargs != 0 for s in a.option_strings}
    assert taking_values == set(COMPARE_OPTIONS)


@pytest.mark.parametrize("option", COMPARE_OPTIONS)
@pytest.mark.parametrize("value", ["", " "])
def test_an_empty_oss_compare_option_is_an_error(tmp_path, capsys, monkeypatch, option, value):
    from oss_compare import cli
    monkeypatch.setenv("PATH", str(tmp_path))  # no Blender to fall back on
    argv = ["--out", str(tmp_path / "cmp"), "--models", "groundtruth", "--frames", "1", "--resolution", "8x8",
            "--groundtruth-samples", "1", "--no-report", "--blender", fake_blender(str(tmp_path)), option, value]
    code = exit_code(cli.main, argv)
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and err[0].startswith("oss-compare: error:"), (code, err)
    assert f"{option} '{value}': expected " in err[0], err


@pytest.mark.parametrize("argv,name", [
    (["", "--models", "brdf"], "OUT ''"),
    (["RUN", "--models", ""], "--models ''"),
    (["RUN", "--fit-frames", ""], "--fit-frames ''"),
    (["RUN", "--fit-frames", " "], "--fit-frames ' '"),
    (["RUN", "--free", ""], "--free ''"),
    (["RUN", "--preset", ""], "--preset ''"),
    (["RUN", "--out-dir", ""], "--out-dir ''"),
    (["RUN", "--max-points", ""], "--max-points"),
    (["RUN", "--max-points", "x"], "--max-points"),
    (["RUN", "--fit-frames", "1,"], "--fit-frames '1,'"),
])
def test_an_empty_oss_fit_option_is_an_error(fit_run, capsys, argv, name):
    from oss_compare import fit_cli
    code = exit_code(fit_cli.main, [fit_run if a == "RUN" else a for a in argv])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and err[0].startswith("oss-fit: error:") and name in err[0], (code, err)


def test_an_empty_job_file_value_is_an_error(tmp_path):
    from oss_compare import job as jobs
    for key in ("preset", "view", "frames", "fit_frames", "scene"):
        with pytest.raises(jobs.JobError, match=f"^{key} '': expected "):
            jobs.from_values({key: ""})


# ----------------------------------------------------------------------------
# Job files by their suffix

def test_a_job_file_is_parsed_by_its_suffix(tmp_path):
    from oss_compare import job as jobs
    (tmp_path / "job.TOML").write_text('models = "oss"\nframes = [1, 61]\n')
    assert jobs.load_job_file(str(tmp_path / "job.TOML")) == {"models": "oss", "frames": [1, 61]}
    (tmp_path / "job.Json").write_text('{"models": "oss"}')
    assert jobs.load_job_file(str(tmp_path / "job.Json")) == {"models": "oss"}
    for name in ("job.yaml", "job", "job.toml.bak"):
        (tmp_path / name).write_text('{"models": "oss"}')
        with pytest.raises(jobs.JobError) as err:
            jobs.load_job_file(str(tmp_path / name))
        assert f"job file '{tmp_path / name}'" in str(err.value) and ".json or .toml" in str(err.value)


def test_a_job_file_of_another_suffix_is_one_line(tmp_path):
    (tmp_path / "job.yml").write_text("models: oss\n")
    p = run("cli", "--job", str(tmp_path / "job.yml"), "--out", str(tmp_path / "cmp"))
    assert one_line_error(p, "oss-compare", "job.yml", ".json or .toml"), p.stderr


# ----------------------------------------------------------------------------
# Bounded input

def test_a_job_file_over_the_limit_is_refused(tmp_path):
    from oss_compare import job as jobs
    big = tmp_path / "big.json"
    with open(big, "wb") as f:
        f.truncate(65 << 20)  # sparse
    with pytest.raises(jobs.JobError, match=f"job file '{big}' is larger than 64 MiB"):
        jobs.load_job_file(str(big))


def test_an_endless_job_file_is_refused(tmp_path):
    """/dev/zero under a .json name: read up to the limit, then refused (it
    used to be read until memory ran out)."""
    zero = tmp_path / "zero.json"
    os.symlink("/dev/zero", zero)
    p = run("cli", "--job", str(zero), "--out", str(tmp_path / "cmp"), timeout=120)
    assert one_line_error(p, "oss-compare", f"job file '{zero}' is larger than 64 MiB"), (p.returncode, p.stderr)


def test_a_capture_over_the_limit_is_refused(tmp_path, fit_run):
    path = os.path.join(fit_run, "fit", "capture_0001.npz")
    with open(path, "r+b") as f:
        f.truncate((4 << 30) + 1)  # sparse: one byte over 4 GiB
    p = run("fit_cli", fit_run, "--models", "brdf", "--out-dir", str(tmp_path / "fits"))
    assert one_line_error(p, "oss-fit", f"capture file '{path}' is larger than 4 GiB"), (p.returncode, p.stderr)


def test_a_preset_file_over_the_limit_is_one_line(tmp_path):
    """Fit and preset files are read by the core, which stops at 64 MiB (a
    guard: this held before issue 25)."""
    big = tmp_path / "big.json"
    with open(big, "wb") as f:
        f.truncate(65 << 20)
    p = run("cli", "--models", "oss", "--preset-file", str(big), "--out", str(tmp_path / "cmp"))
    assert one_line_error(p, "oss-compare", str(big)), (p.returncode, p.stderr)


def _big_timings_log(out):
    os.makedirs(out, exist_ok=True)
    path = os.path.join(out, "timings.jsonl")
    with open(path, "wb") as f:
        f.truncate(65 << 20)  # sparse: 65 MiB of NUL bytes
    return path


def test_a_timings_log_over_the_limit_is_refused(tmp_path):
    """timings.jsonl is read as other metadata is (files.read_bounded, 64 MiB);
    it used to be read whole (here: one line of NUL bytes, a JSON traceback)."""
    import types
    from oss_compare import files, timings
    path = _big_timings_log(str(tmp_path / "cmp"))
    with pytest.raises(files.FileTooLarge, match=f"^timings log '{path}' is larger than 64 MiB: expected at most "
                                                 f"64 MiB$"):
        timings.log(types.SimpleNamespace(out=str(tmp_path / "cmp")))


def test_a_timings_log_over_the_limit_is_one_line(tmp_path):
    """oss-compare renders (a stand-in Blender), then reads its log: one line, exit 2."""
    out = str(tmp_path / "cmp")
    path = _big_timings_log(out)
    p = run("cli", "--scene", "character", "--models", "groundtruth", "--engines", "cycles", "--frames", "1",
            "--resolution", "16x9", "--groundtruth-samples", "2", "--no-report", "--blender",
            fake_blender(str(tmp_path)), "--out", out)
    assert one_line_error(p, "oss-compare", f"timings log '{path}' is larger than 64 MiB"), (p.returncode, p.stderr)
