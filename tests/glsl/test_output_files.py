"""oss-glsl -o writes its file set (.frag, .vert, lookup textures, manifest)
all or nothing, without replacing what stands at the path: devices and FIFOs
are written into, symlinks written through, regular files replaced
atomically; a failure part-way leaves the earlier set byte-identical;
concurrent runs on one output leave a matching pair; a failed write to stdout
is an error with its errno."""

import os
import re
import stat
import subprocess
import sys
import threading
from concurrent.futures import ThreadPoolExecutor

import pytest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir))
from special_files import private_device  # noqa: E402  (tests/special_files.py)

OSS_GLSL = os.environ.get("OSS_GLSL", "oss-glsl")


def run(*args, **kw):
    return subprocess.run([OSS_GLSL, *args], capture_output=True, text=True, **kw)


def snapshot(folder):
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir()) if p.is_file()}


def version(path):
    return re.match(r"#version (\d+)", path.read_text()).group(1)


def test_a_null_device_stays_a_character_device(tmp_path):
    # --snippet: one file, so nothing is written beside the device.
    null = private_device(tmp_path, "null", 3)
    p = run("--model", "oss", "--snippet", "-o", str(null))
    assert p.returncode == 0, p.stderr
    assert stat.S_ISCHR(os.lstat(null).st_mode)
    assert sorted(x.name for x in tmp_path.iterdir()) == ["null"]


def test_a_symlink_stays_a_link_and_its_target_gets_the_shader(tmp_path):
    (tmp_path / "real").mkdir()
    target = tmp_path / "real" / "shader.frag"
    target.write_text("old")
    link = tmp_path / "link.frag"
    link.symlink_to("real/shader.frag")
    p = run("--model", "oss", "-o", str(link))
    assert p.returncode == 0, p.stderr
    assert link.is_symlink() and os.readlink(link) == "real/shader.frag"
    assert "node_oss_oss(" in target.read_text()
    # The .vert follows the requested name (link.vert), beside the link.
    assert (tmp_path / "link.vert").is_file()
    assert sorted(x.name for x in (tmp_path / "real").iterdir()) == ["shader.frag"]


def test_a_dangling_symlink_creates_its_target(tmp_path):
    link = tmp_path / "s.frag"
    link.symlink_to(tmp_path / "made.frag")
    assert run("--model", "brdf", "--snippet", "-o", str(link)).returncode == 0
    assert link.is_symlink() and "node_oss_brdf(" in (tmp_path / "made.frag").read_text()


def test_a_fifo_is_written_into(tmp_path):
    fifo = tmp_path / "pipe.frag"
    os.mkfifo(fifo)
    got = {}

    def reader():
        with open(fifo, "rb") as f:
            got["bytes"] = f.read()

    t = threading.Thread(target=reader)
    t.start()
    p = run("--model", "oss", "-o", str(fifo), timeout=60)
    t.join(timeout=60)
    assert p.returncode == 0, p.stderr
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)
    assert b"void main()" in got["bytes"] and b"#version 300 es" in got["bytes"]
    assert "void main()" in (tmp_path / "pipe.vert").read_text()


def test_a_failure_mid_set_leaves_the_earlier_set_intact(tmp_path):
    # The .frag is renamed first; the .vert's rename then fails (a folder
    # stands there), so the earlier .frag must come back.
    frag = tmp_path / "set.frag"
    assert run("--model", "oss", "--target", "vk450", "-o", str(frag)).returncode == 0
    (tmp_path / "set.vert").unlink()
    (tmp_path / "set.vert").mkdir()
    before = snapshot(tmp_path)
    p = run("--model", "brdf", "--target", "gles100", "-o", str(frag))
    assert p.returncode == 1
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("oss-glsl: error: cannot write") and "Is a directory" in lines[0]
    assert snapshot(tmp_path) == before
    assert sorted(x.name for x in tmp_path.iterdir()) == ["set.frag", "set.vert"]


def test_a_failure_in_the_textures_leaves_the_earlier_ocio_set_intact(tmp_path):
    config = re.search(r"Blender's OCIO config: (\S+)", run("--help").stdout).group(1)
    if not os.path.exists(config):
        pytest.skip(f"Blender's OCIO config {config} is not installed")
    frag = tmp_path / "v.frag"
    assert run("--target", "gles300", "--ocio-view", "Filmic", "-o", str(frag)).returncode == 0
    names = sorted(x.name for x in tmp_path.iterdir())
    assert "v.frag.textures.json" in names and any(n.endswith(".f32") for n in names)
    before = snapshot(tmp_path)
    # The manifest comes last: make its rename fail after all the others.
    (tmp_path / "v.frag.textures.json").unlink()
    (tmp_path / "v.frag.textures.json").mkdir()
    (tmp_path / "v.frag.textures.json" / "x").write_text("keeps the folder non-empty")
    del before["v.frag.textures.json"]
    p = run("--target", "vk450", "--ocio-view", "Filmic", "-o", str(frag))
    assert p.returncode == 1 and "v.frag.textures.json" in p.stderr
    assert snapshot(tmp_path) == before
    assert sorted(x.name for x in tmp_path.iterdir()) == names


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into a read-only folder; the folder test above covers root")
def test_a_read_only_folder_leaves_the_earlier_set_intact(tmp_path):
    frag = tmp_path / "ro.frag"
    assert run("--model", "oss", "-o", str(frag)).returncode == 0
    before = snapshot(tmp_path)
    tmp_path.chmod(0o555)
    try:
        p = run("--model", "brdf", "-o", str(frag))
    finally:
        tmp_path.chmod(0o755)
    assert p.returncode == 1 and "Permission denied" in p.stderr
    assert snapshot(tmp_path) == before


def test_concurrent_runs_on_one_output_leave_a_matching_pair(tmp_path):
    frag = tmp_path / "race.frag"
    targets = ["gles100", "gles300", "glsl330", "vk450", "gles100", "vk450"]
    for trial in range(10):  # the unlocked renames mismatched in about one trial of two
        with ThreadPoolExecutor(len(targets)) as pool:
            results = list(pool.map(lambda t: run("--model", "oss", "--target", t, "-o", str(frag)), targets))
        assert all(r.returncode == 0 for r in results), [r.stderr for r in results]
        assert version(frag) == version(tmp_path / "race.vert"), f"trial {trial}"
        assert sorted(x.name for x in tmp_path.iterdir()) == ["race.frag", "race.vert"]


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="no /dev/full on this system")
@pytest.mark.parametrize("args", [["--model", "oss"], ["--model", "oss", "--snippet"], ["--list-presets"],
                                  ["--list-uniforms"], ["--help"]])
def test_a_failed_write_to_stdout_is_an_error_with_its_errno(args):
    with open("/dev/full", "w") as full:
        p = subprocess.run([OSS_GLSL, *args], stdout=full, stderr=subprocess.PIPE, text=True)
    assert p.returncode == 1
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("oss-glsl: error: cannot write to stdout")
    assert os.strerror(28) in lines[0]  # ENOSPC: No space left on device


def test_writing_into_a_full_device_fails_with_its_errno(tmp_path):
    full = private_device(tmp_path, "full", 7)
    p = run("--model", "oss", "--snippet", "-o", str(full))
    assert p.returncode == 1 and os.strerror(28) in p.stderr, p.stderr
    assert stat.S_ISCHR(os.lstat(full).st_mode)
