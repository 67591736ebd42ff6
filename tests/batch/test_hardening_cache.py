"""oss-compare --reference-cache that never lies (issue 25, class 2), with a
stand-in Blender (fake_blender.py, no render): each entry records its
files' sizes and SHA-256 and is verified as it is restored; an entry that
fails (a truncated or changed file, metadata that is not JSON, is [] or of
the wrong shape, is too large, or an entry of the earlier format without
checksums) is discarded with one printed line and rendered again, never a
traceback; a cache folder that cannot be used is a one-line error, exit 2,
before any render; the KEY.tmp-PID folder of a store that was killed is
removed, with a printed line, by the next store or restore."""

import json
import os

import pytest

from hardening_util import fake_blender, one_line_error, run, shared, unprivileged_user  # noqa: F401 (fixtures)

BASE = ["--scene", "character", "--models", "groundtruth", "--engines", "cycles", "--frames", "1",
        "--resolution", "16x9", "--groundtruth-samples", "2", "--no-report"]
REFERENCE = os.path.join("exr", "groundtruth_cycles_0001.exr")


def compare(folder, out, cache, *more, user=None):
    log = os.path.join(folder, "renders.log")
    return run("cli", *BASE, "--blender", fake_blender(folder), "--out", os.path.join(folder, out),
               "--reference-cache", cache, *more, user=user, FAKE_BLENDER_LOG=log)


def renders(folder):
    log = os.path.join(folder, "renders.log")
    return open(log).read().splitlines() if os.path.exists(log) else []


def the_entry(cache):
    names = [n for n in os.listdir(cache)]
    assert len(names) == 1, names
    return os.path.join(cache, names[0])


def assert_verified(entry):
    """entry.json lists every file with its size and SHA-256, and they match."""
    import hashlib
    meta = json.load(open(os.path.join(entry, "entry.json")))
    assert (meta["format"], meta["version"]) == ("oss-reference-cache", 2)
    assert set(meta["files"]) == {"reference.exr", "halves/a.exr", "halves/b.exr"}
    for name, rec in meta["files"].items():
        data = open(os.path.join(entry, name), "rb").read()
        assert rec == {"size": len(data), "sha256": hashlib.sha256(data).hexdigest()}, name
    assert meta["timing"]["model"] == "groundtruth" and meta["timing"]["frame"] == 1


@pytest.fixture
def cached(tmp_path):
    """A cache holding the ground truth of frame 1, rendered once."""
    folder, cache = str(tmp_path), str(tmp_path / "cache")
    p = compare(folder, "a", cache)
    assert p.returncode == 0 and renders(folder) == ["cycles groundtruth 1"], p.stdout + p.stderr
    return folder, cache, the_entry(cache)


def test_an_entry_is_verified_and_restored(cached):
    folder, cache, entry = cached
    assert_verified(entry)
    p = compare(folder, "b", cache)
    assert p.returncode == 0 and p.stderr == "", p.stderr
    assert "ground truth of frame 1 from the reference cache" in p.stdout and len(renders(folder)) == 1
    a, b = (open(os.path.join(folder, out, REFERENCE), "rb").read() for out in "ab")
    assert a == b
    timing = [json.loads(ln) for ln in open(os.path.join(folder, "b", "timings.jsonl"))]
    assert timing[-1]["cached"] is True and timing[-1]["model"] == "groundtruth"


def _truncate(entry):
    path = os.path.join(entry, "reference.exr")
    size = os.path.getsize(path)
    os.truncate(path, size // 2)


def _change(entry):
    path = os.path.join(entry, "halves", "a.exr")
    data = bytearray(open(path, "rb").read())
    data[-1] ^= 0xFF  # the same size, one byte else
    open(path, "wb").write(bytes(data))


def _meta(text):
    def write(entry):
        open(os.path.join(entry, "entry.json"), "w").write(text)
    return write


def _meta_edit(change):
    def write(entry):
        path = os.path.join(entry, "entry.json")
        meta = json.load(open(path))
        change(meta)
        json.dump(meta, open(path, "w"))
    return write


def _too_large(entry):
    with open(os.path.join(entry, "entry.json"), "r+b") as f:
        f.truncate(65 << 20)  # sparse: 65 MiB, over the 64 MiB limit of metadata


def _old_format(timing_text=None):
    """The entry as oss-compare wrote it before it had checksums: timing.json (the timing line) alone."""
    def write(entry):
        path = os.path.join(entry, "entry.json")
        timing = json.load(open(path))["timing"] if os.path.exists(path) else {"model": "groundtruth", "frame": 1}
        if os.path.exists(path):
            os.remove(path)
        open(os.path.join(entry, "timing.json"), "w").write(timing_text or json.dumps(timing))
    return write


@pytest.mark.parametrize("damage,reason", [
    (_truncate, "reference.exr is "),
    (_change, "halves/a.exr does not match its SHA-256"),
    (_meta("{not json"), "is not valid JSON"),
    (_meta("[]"), "holds []: expected an object"),
    (_meta('{"format": "oss-reference-cache"}'), "version null"),
    (_meta_edit(lambda m: m.update(timing=[])), "its timing is []: expected an object"),
    (_meta_edit(lambda m: m["timing"].pop("seconds")), "its timing's seconds is null"),
    (_meta_edit(lambda m: m["timing"].update(frame=61)), "expected groundtruth frame 1"),
    (_meta_edit(lambda m: m.update(files=[])), "lists the files []"),
    (_meta_edit(lambda m: m["files"]["reference.exr"].update(sha256="x")), "expected its size and SHA-256"),
    (_too_large, "is larger than 64 MiB"),
    (_old_format(), "cache format 1, without checksums"),
    (_old_format("{not json"), "cache format 1, without checksums"),
    (_old_format("[]"), "cache format 1, without checksums"),
], ids=["truncated", "changed", "not-json", "list", "no-version", "timing-list", "timing-no-seconds",
        "timing-other-frame", "files-list", "bad-sha", "too-large", "old-format", "old-not-json", "old-list"])
def test_a_broken_entry_is_discarded_and_rendered_again(cached, damage, reason):
    folder, cache, entry = cached
    damage(entry)
    p = compare(folder, "b", cache)
    assert p.returncode == 0 and p.stderr == "", p.stdout + p.stderr
    lines = [ln for ln in p.stdout.splitlines() if "discarded" in ln]
    assert len(lines) == 1 and lines[0].startswith("oss-compare: reference cache entry ") and reason in lines[0], \
        p.stdout
    assert "from the reference cache" not in p.stdout
    assert renders(folder) == ["cycles groundtruth 1"] * 2  # rendered again
    assert_verified(the_entry(cache))  # and kept again, verified
    timing = [json.loads(ln) for ln in open(os.path.join(folder, "b", "timings.jsonl"))]
    assert [t.get("cached") for t in timing] == [None]


def test_a_rerun_after_a_discard_restores_the_new_entry(cached):
    folder, cache, entry = cached
    _truncate(entry)
    assert compare(folder, "b", cache).returncode == 0
    p = compare(folder, "c", cache)
    assert p.returncode == 0 and "ground truth of frame 1 from the reference cache" in p.stdout
    assert len(renders(folder)) == 2


@pytest.mark.parametrize("case", ["file", "under-file", "empty", "blank"])
def test_an_unusable_cache_is_a_one_line_error_before_any_render(tmp_path, case):
    folder = str(tmp_path)
    (tmp_path / "file").write_text("the user's file\n")
    cache = {"file": str(tmp_path / "file"), "under-file": str(tmp_path / "file" / "cache"), "empty": "",
             "blank": " "}[case]
    p = compare(folder, "a", cache)
    assert one_line_error(p, "oss-compare", "--reference-cache", f"'{cache}'"), (p.returncode, p.stderr)
    assert renders(folder) == [] and (tmp_path / "file").read_text() == "the user's file\n"


def test_a_read_only_cache_is_a_one_line_error_before_any_render(shared):
    user = unprivileged_user()  # root writes into a read-only folder: run as nobody then
    cache = os.path.join(shared, "cache")
    os.mkdir(cache)
    os.chmod(cache, 0o555)
    p = compare(shared, "a", cache, user=user)
    assert one_line_error(p, "oss-compare", "--reference-cache", "cannot be written"), (p.returncode, p.stderr)
    assert renders(shared) == []


def test_a_cache_without_groundtruth_says_so(tmp_path):
    p = run("cli", *BASE[:2], "--models", "principled", "--engines", "eevee", "--frames", "1", "--resolution",
            "16x9", "--no-report", "--blender", fake_blender(str(tmp_path)), "--out", str(tmp_path / "a"),
            "--reference-cache", str(tmp_path / "cache"))
    assert p.returncode == 0 and "the job renders no groundtruth, so nothing is cached" in p.stdout, p.stderr


# ----------------------------------------------------------------------------
# The folder of a store that was killed: KEY.tmp-PID

def _dead_pid():
    """The pid of a process that has ended (and been reaped)."""
    import subprocess
    import sys
    p = subprocess.Popen([sys.executable, "-c", "pass"])
    p.wait()
    return p.pid


def _unfinished(cache, key, pid):
    folder = os.path.join(cache, f"{key}.tmp-{pid}")
    os.makedirs(os.path.join(folder, "halves"))
    open(os.path.join(folder, "halves", "a.exr"), "wb").write(b"half of a copy")
    return folder


@pytest.mark.parametrize("step", ["store", "restore"])
def test_a_killed_stores_folder_is_removed_by_the_next_store_or_restore(tmp_path, capsys, step):
    from oss_compare import refcache
    cache, dead = str(tmp_path / "cache"), _dead_pid()
    os.mkdir(cache)
    stale = _unfinished(cache, "a" * 32, dead)
    live = _unfinished(cache, "b" * 32, os.getppid())  # a concurrent run's store: its process lives
    other = _unfinished(cache, "c" * 31, dead)  # not the name of a key: not the cache's
    images = [str(tmp_path / n) for n in ("reference.exr", "a.exr", "b.exr")]
    for path in images:
        open(path, "wb").write(b"pixels")
    timing = {"engine": "cycles", "model": "groundtruth", "frame": 1, "seconds": 0.5}
    if step == "store":
        assert refcache.store(cache, "d" * 32, images[0], images[1:], timing)
    else:
        assert not refcache.restore(cache, "d" * 32, 1, images[0], images[1:], str(tmp_path / "timings.jsonl"))
    assert not os.path.lexists(stale) and os.path.isdir(live) and os.path.isdir(other)
    assert capsys.readouterr().out == (f"oss-compare: reference cache: removed '{stale}', the unfinished entry of "
                                       f"a store that was killed (pid {dead})\n")


def test_a_run_removes_a_killed_stores_folder(tmp_path):
    folder, cache = str(tmp_path), str(tmp_path / "cache")
    os.mkdir(cache)
    dead = _dead_pid()
    stale = _unfinished(cache, "e" * 32, dead)
    p = compare(folder, "a", cache)
    assert p.returncode == 0 and f"removed '{stale}', the unfinished entry of a store that was killed (pid {dead})" \
        in p.stdout, p.stdout + p.stderr
    assert not os.path.lexists(stale)
    assert_verified(the_entry(cache))


def test_a_preset_and_its_paper_twin_share_their_reference_and_another_medium_does_not(cached):
    """The key holds the medium alone (refcache.MEDIUM): "skin1" differs from
    the character's "skin1-paper" in OSS's d and rho_d only, which the
    ground truth never reads, so it restores the entry; marble renders its
    own."""
    folder, cache, _ = cached
    p = compare(folder, "calibrated", cache, "--preset", "skin1")
    assert p.returncode == 0 and renders(folder) == ["cycles groundtruth 1"], p.stdout + p.stderr
    p = compare(folder, "marble", cache, "--preset", "marble")
    assert p.returncode == 0 and renders(folder) == ["cycles groundtruth 1"] * 2, p.stdout + p.stderr
    assert len(os.listdir(cache)) == 2
