"""oss-compare under hostile use: kill -9 of the driver (its Blender dies
with it, temporaries are cleaned by the rerun, the report names images
without a timing), bad inputs that used to be tracebacks, a .blend that is
not one, and a full disk (simulated: timings.jsonl is a symlink to /dev/full,
whose writes fail with ENOSPC)."""

import json
import os
import signal
import subprocess
import time

import pytest

from proc_util import alive, pid_cmdline, pid_stat, temporaries

OSS_COMPARE = os.environ.get("OSS_COMPARE", "oss-compare")
SMALL = ["--resolution", "48x27", "--samples", "1", "--groundtruth-samples", "2"]


def run(*args, cwd=None, timeout=600):
    return subprocess.run([OSS_COMPARE, *args], capture_output=True, text=True, cwd=cwd, timeout=timeout)


def one_line_error(p):
    lines = p.stderr.strip().splitlines()
    return p.returncode == 2 and len(lines) == 1 and lines[0].startswith("oss-compare: error:")


def processes_with(marker):
    """Live (not zombie) processes whose command line contains marker."""
    found = []
    for pid in os.listdir("/proc"):
        if not pid.isdigit():
            continue
        cmd, st = pid_cmdline(pid), pid_stat(pid)
        if st is not None and marker in cmd and st[0] != "Z":
            found.append((int(pid), cmd))
    return found


def dead_pid():
    p = subprocess.Popen(["true"])
    p.wait()
    return p.pid


@pytest.mark.parametrize("name,text", [
    ("inf.json", '{"samples": Infinity}'),
    ("neginf.json", '{"jobs": -Infinity}'),
    ("inf.toml", "groundtruth_samples = inf\n"),
    ("empty_res.json", '{"resolution": []}'),
    ("one_res.json", '{"resolution": [960]}'),
    ("list_scene.json", '{"scene": ["character"]}'),
    ("digits.json", '{"frames": [12345678901234567890]}'),
    ("digits_text.toml", 'frames = "12345678901234567890"\n'),
    ("huge_range.json", '{"frames": "1-300000000"}'),
    ("null_out.json", '{"out": null}'),
])
def test_bad_job_values_are_one_line_errors(tmp_path, name, text):
    job = tmp_path / name
    job.write_text(text)
    args = ["--job", str(job)] + ([] if "out" in text else ["--out", str(tmp_path / "cmp")])
    p = run(*args, cwd=str(tmp_path), timeout=120)
    assert one_line_error(p), (p.returncode, p.stderr)
    assert "Traceback" not in p.stderr and not (tmp_path / "None").exists()


def test_a_blend_of_random_bytes_is_one_line_error(tmp_path):
    blend = tmp_path / "noise.blend"
    blend.write_bytes(os.urandom(4096))
    p = run("--scene", str(blend), "--models", "principled", "--engines", "cycles", "--frames", "1",
            "--out", str(tmp_path / "cmp"), *SMALL, timeout=300)
    assert one_line_error(p), (p.returncode, p.stdout[-2000:], p.stderr)
    assert "noise.blend' cannot be opened by Blender" in p.stderr


def test_full_disk_is_one_line_error(tmp_path):
    """Simulated: timings.jsonl is a symlink to /dev/full (writes there fail
    with ENOSPC, as on a full disk); the rendered image itself still fits."""
    out = tmp_path / "cmp"
    (out / "exr").mkdir(parents=True)
    os.symlink("/dev/full", out / "timings.jsonl")
    p = run("--models", "principled", "--engines", "cycles", "--frames", "1", "--out", str(out), *SMALL)
    assert one_line_error(p), (p.returncode, p.stdout[-2000:], p.stderr)
    assert "No space left on device" in p.stderr and "timings.jsonl" in p.stderr
    assert not processes_with(str(out)) and not temporaries(str(out))


@pytest.mark.parametrize("jobs", ["1", "2"])  # 2: Blender processes started from threads
def test_kill_9_of_oss_compare_kills_its_blender_and_the_rerun_cleans_up(tmp_path, jobs):
    out = str(tmp_path / "cmp")
    exr = os.path.join(out, "exr")
    os.makedirs(os.path.join(exr, "halves"))
    # Temporaries of an earlier killed run (a dead pid), in the new and the old form, and its plan.
    gone = dead_pid()
    stale = [os.path.join(exr, f".principled_cycles_0031.exr.tmp-{gone}"),
             os.path.join(exr, f"principled_cycles_0031.exr.tmp{gone}.exr"),
             os.path.join(exr, "halves", f".groundtruth_cycles_0001_a.exr.tmp-{gone}"),
             os.path.join(out, f".plan-{gone}-0.json")]
    for path in stale:
        open(path, "w").close()
    args = ["--models", "principled,oss-exact", "--engines", "cycles", "--frames", "1,31,61", "--out", out, *SMALL]
    # Each oss-exact image sleeps 30 s before it renders (each worker renders a
    # principled image first): a Blender that oss-compare left behind would be
    # alive all that time, and then write that image.
    env = dict(os.environ, OSS_COMPARE_SLOW_IN="oss-exact:cycles:*:30")
    proc = subprocess.Popen([OSS_COMPARE, *args, "--no-report", "--jobs", jobs],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True, start_new_session=True, env=env)
    blender = []
    for line in proc.stdout:
        if line.startswith("["):  # the first image is logged; Blender is at work on the next
            blender = [(pid, pid_stat(pid)[19]) for pid, cmd in processes_with(out)
                       if "blender" in cmd and pid != proc.pid and pid_stat(pid)]
            break
    assert blender, "no Blender process of the run was found"
    os.kill(proc.pid, signal.SIGKILL)  # oss-compare alone, not its process group
    proc.wait()
    # A killed Blender takes a moment to free its memory (its cmdline is empty by then).
    deadline = time.monotonic() + 5
    while (processes_with(out) or any(alive(*b) for b in blender)) and time.monotonic() < deadline:
        time.sleep(0.2)
    survivors = processes_with(out) + [b for b in blender if alive(*b)]
    for pid, _ in survivors:  # leave no orphan behind when the test fails
        os.kill(pid, signal.SIGKILL)
    assert not survivors, survivors
    images = sorted(f for f in os.listdir(exr) if f.endswith(".exr"))
    time.sleep(2)  # an orphan would go on and write more images
    assert sorted(f for f in os.listdir(exr) if f.endswith(".exr")) == images
    assert all(not f.startswith(".") for f in images)  # no temporary ends in .exr
    # A run killed between an image's rename and its log line leaves an image
    # without a timing (simulated here by dropping the first image's line).
    log = os.path.join(out, "timings.jsonl")
    recs = [json.loads(line) for line in open(log)]
    images_recs = [r for r in recs if "kind" not in r]
    assert images_recs
    dropped = images_recs[0]
    with open(log, "w") as f:
        f.writelines(json.dumps(r) + "\n" for r in recs if r is not dropped)
    p = run(*args)
    assert p.returncode == 0, p.stderr
    assert "removed" in p.stdout and "temporary file(s) of an earlier, killed run" in p.stdout
    assert not temporaries(out), temporaries(out)
    assert not any(os.path.exists(s) for s in stale)
    label = f"{dropped['model']} {dropped['engine']} frame {dropped['frame']}"
    assert "missing timings" in p.stdout and label in p.stdout
    metrics = json.load(open(os.path.join(out, "metrics.json")))
    assert {"engine": dropped["engine"], "model": dropped["model"], "frame": dropped["frame"]} in \
        metrics["missing_timings"]
    assert "Missing timings" in open(os.path.join(out, "index.html")).read()
    assert len([f for f in os.listdir(exr) if f.endswith(".exr")]) == 6
