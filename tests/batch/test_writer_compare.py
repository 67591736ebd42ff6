"""Every file oss-compare writes goes through the core's one writer (issue 25,
class 1), through oss_compare.files.write (oss.write_file_atomic) and
files.publish (a file OpenImageIO or Blender writes, staged beside it as
'.NAME.tmp-PID' and handed to the core): a report's text and PNGs (encoded
in memory, images.encode_png) written
through a symlink, into a FIFO or a character device, never replacing them;
a new file's mode from the umask; a failed write keeps the earlier file and
leaves no temporary. The core's own behaviour: tests/python/test_file_writer.py.

Devices are private nodes made in the test's folder (the kernel's null and
full devices, as root), never the system's /dev/null."""

import ast
import errno
import os
import stat
import subprocess
import sys

import numpy as np
import pytest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir))
from special_files import fifo_with_reader, private_device, symlink_to_file  # noqa: E402  (tests/special_files.py)

from oss_compare import files, images

HERE = os.path.dirname(os.path.abspath(__file__))
ADDON = os.path.join(os.path.dirname(os.path.dirname(HERE)), "python-addon")
COMPARE = os.path.join(os.path.dirname(os.path.dirname(HERE)), "compare")  # oss_compare
PNG = b"\x89PNG\r\n\x1a\n"


def text(path):
    images.write_text(str(path), "the report\n")


def png(path):
    images.write_png(str(path), np.full((3, 4, 3), 0.5))


WRITERS = {"write_text": text, "write_png": png}
writers = pytest.mark.parametrize("writer", sorted(WRITERS))


def expected(writer, data):
    return data == b"the report\n" if writer == "write_text" else data.startswith(PNG)


def names(folder):
    return sorted(p.name for p in folder.iterdir())


@writers
def test_a_symlink_stays_a_link_and_its_target_is_written(tmp_path, writer):
    link, target = symlink_to_file(tmp_path, "index.html")
    WRITERS[writer](link)
    assert link.is_symlink() and os.readlink(link) == os.path.join("real", "index.html")
    assert expected(writer, target.read_bytes())
    assert names(tmp_path) == ["index.html", "real"] and names(tmp_path / "real") == ["index.html"]


@writers
def test_a_fifo_is_written_into(tmp_path, writer):
    fifo = tmp_path / "pipe"
    received = fifo_with_reader(fifo)
    WRITERS[writer](fifo)
    got = received()
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode) and expected(writer, got)
    assert names(tmp_path) == ["pipe"]  # no temporary left


@writers
def test_a_null_device_stays_a_character_device(tmp_path, writer):
    null = private_device(tmp_path, "null", 3)
    WRITERS[writer](null)
    assert stat.S_ISCHR(os.lstat(null).st_mode) and names(tmp_path) == ["null"]


@writers
def test_a_full_device_fails_with_its_errno_and_stays(tmp_path, writer):
    full = private_device(tmp_path, "full", 7)
    with pytest.raises(OSError) as info:
        WRITERS[writer](full)
    assert info.value.errno == errno.ENOSPC and info.value.filename == str(full), info.value
    assert stat.S_ISCHR(os.lstat(full).st_mode) and names(tmp_path) == ["full"]


@writers
def test_a_new_file_gets_its_mode_from_the_umask(tmp_path, writer):
    old = os.umask(0o027)
    try:
        WRITERS[writer](tmp_path / "new")
    finally:
        os.umask(old)
    assert stat.S_IMODE(os.stat(tmp_path / "new").st_mode) == 0o640


FAIL = """
import resource, signal, sys
sys.path[:0] = sys.argv[1].split(":")
import numpy as np
from oss_compare import images
signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
resource.setrlimit(resource.RLIMIT_FSIZE, (64, 64))
try:
    if sys.argv[3] == "write_text":
        images.write_text(sys.argv[2], "x" * 100000)
    else:
        images.write_png(sys.argv[2], np.random.default_rng(0).uniform(size=(64, 64, 3)))
except OSError as exc:
    print("OSError", exc.errno, exc.filename)
except RuntimeError as exc:
    print("RuntimeError", exc)
"""


@writers
def test_a_failed_write_keeps_the_earlier_file(tmp_path, writer):
    """A file size limit (RLIMIT_FSIZE, 64 bytes) makes the write fail with
    EFBIG, as a full disk would with ENOSPC, as root too (OpenImageIO's PNG
    writer, which wrote the report's PNGs before, reported success then)."""
    path = tmp_path / "metrics.json"
    path.write_bytes(b"earlier")
    p = subprocess.run([sys.executable, "-c", FAIL, COMPARE + ":" + ADDON, str(path), writer], capture_output=True,
                       text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    assert p.stdout.split() == ["OSError", str(errno.EFBIG), str(path)], p.stdout
    assert path.read_bytes() == b"earlier" and names(tmp_path) == ["metrics.json"]


def test_a_png_holds_the_pixels_as_openimageio_quantises_them(tmp_path):
    """images.encode_png (OpenImageIO's own PNG writer reported success on a
    short write and left a truncated file): floor(255 x + 0.5) of x clamped
    to [0, 1], NaN as 0, as OpenImageIO converts floats to 8 bits."""
    import OpenImageIO as oiio
    rgb = np.random.default_rng(1).uniform(-0.1, 1.1, (37, 53, 3)).astype(np.float32)
    rgb[0, :6, 0] = [0.5 / 255, 1.5 / 255, 2.5 / 255, np.nan, np.inf, -np.inf]
    buf = oiio.ImageBuf(oiio.ImageSpec(53, 37, 3, oiio.UINT8))
    buf.set_pixels(oiio.ROI(), rgb)
    images.write_png(str(tmp_path / "a.png"), rgb)
    got = np.round(images.load(str(tmp_path / "a.png")) * 255).astype(np.uint8)
    assert got.shape == (37, 53, 3) and (got == buf.get_pixels(oiio.UINT8)).all()


def test_a_failed_publish_keeps_the_earlier_file_and_no_temporary(tmp_path):
    path = tmp_path / "reference.exr"
    path.write_bytes(b"earlier")

    def make(tmp):
        assert os.path.basename(tmp) == f".reference.exr.tmp-{os.getpid()}"  # files.STALE's first form
        open(tmp, "wb").write(b"half")
        raise RuntimeError("the renderer failed")
    with pytest.raises(RuntimeError, match="the renderer failed"):
        files.publish(str(path), make)
    assert path.read_bytes() == b"earlier" and names(tmp_path) == ["reference.exr"]


def test_a_publish_that_writes_nothing_is_an_error(tmp_path):
    with pytest.raises(RuntimeError, match=f"nothing was written for '{tmp_path / 'a.exr'}'"):
        files.publish(str(tmp_path / "a.exr"), lambda tmp: None)
    assert names(tmp_path) == []


def test_the_staged_temporary_is_one_the_clean_up_knows():
    assert files.STALE[0].match(f".reference.exr.tmp-{os.getpid()}")


# Where oss_compare still writes a file itself (os.replace, open for writing),
# and why each is not a file of the run's results: timings.jsonl is appended
# to, never rewritten (files.append_record, refcache.restore's timing line); a worker's
# plan and the Dask preflight's probe are private scratch files, deleted after
# use (clean_stale's '.plan-PID-N.json'); refcache.store copies an entry's
# files into its own fresh KEY.tmp-PID folder, renamed as a whole; the
# Mitsuba cross-check's scene (mitsuba_export: meshes, scene.json) and its
# renders (mitsuba_render, run by Mitsuba's Python, which may lack the native
# module) are the cross-check's working files; crosscheck-plan.json is its
# plan, deleted after use.
ALLOWED = {
    "cluster.py": 1,         # the preflight's probe
    "crosscheck.py": 1,      # crosscheck-plan.json
    "files.py": 1,           # timings.jsonl (open "a", append_record)
    "job.py": 1,             # the probe of a writable output folder, removed at once
    "mitsuba_export.py": 2,  # meshes, scene.json
    "mitsuba_render.py": 1,  # os.replace of Mitsuba's render
    "refcache.py": 3,        # _copy (open "wb"), the folder's os.replace, restore's timing line (open "a")
    "runner.py": 1,          # the plan (open "w")
}


def writes(source):
    """The calls of os.replace, os.rename and open(..., MODE) with a mode that writes."""
    n = 0
    for node in ast.walk(ast.parse(source)):
        if not isinstance(node, ast.Call):
            continue
        f = node.func
        if isinstance(f, ast.Attribute) and f.attr in ("replace", "rename") and \
                isinstance(f.value, ast.Name) and f.value.id == "os":
            n += 1
        elif isinstance(f, ast.Name) and f.id == "open":
            mode = node.args[1] if len(node.args) > 1 else next((k.value for k in node.keywords if k.arg == "mode"),
                                                                None)
            if isinstance(mode, ast.Constant) and set(str(mode.value)) & set("wax+"):
                n += 1
    return n


def test_every_other_file_goes_through_the_one_writer():
    folder = os.path.join(COMPARE, "oss_compare")
    found = {}
    for name in sorted(os.listdir(folder)):
        if name.endswith(".py"):
            n = writes(open(os.path.join(folder, name)).read())
            if n:
                found[name] = n
    assert found == ALLOWED
