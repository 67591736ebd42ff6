"""The project's one file writer (core/include/oss/output_files.h) through
the module (issue 25, class 1): oss.write_file_atomic, oss.write_file_set
(the add-on's Export GLSL) and oss.save_preset_file never replace what
stands at the path: a regular file is replaced atomically, a symlink
written through, a character device or FIFO written into, a socket or
block device refused; a new file's mode comes from the umask; a failed
write keeps the earlier file and raises OSError with the real errno.

Devices are private nodes made in the test's folder (the kernel's null and
full devices, as root), never the system's /dev/null."""

import errno
import os
import socket
import stat
import sys

import pytest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir))
from special_files import fifo_with_reader, private_device, symlink_to_file  # noqa: E402  (tests/special_files.py)

import oss


def save(path, data):
    oss.write_file_atomic(str(path), data)


def save_set(path, data):
    oss.write_file_set([(str(path), data)])


def save_preset(path, data):
    oss.save_preset_file(str(path), oss.Material("skin1"), "oss", name="skin")


WRITERS = {"write_file_atomic": save, "write_file_set": save_set, "save_preset_file": save_preset}
# What a failed write raises: OSError with its errno; save_preset_file's
# RuntimeError names the preset file (plugin/bind_preset_file.cpp).
FAILURE = {"write_file_atomic": OSError, "write_file_set": OSError, "save_preset_file": RuntimeError}
writers = pytest.mark.parametrize("writer", sorted(WRITERS))


def names(folder):
    return sorted(p.name for p in folder.iterdir())


@writers
def test_a_null_device_stays_a_character_device(tmp_path, writer):
    null = private_device(tmp_path, "null", 3)
    WRITERS[writer](null, b"shader\n")
    assert stat.S_ISCHR(os.lstat(null).st_mode)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["null"]  # no temporary left


@writers
def test_a_full_device_fails_with_its_errno_and_stays(tmp_path, writer):
    full = private_device(tmp_path, "full", 7)
    with pytest.raises(FAILURE[writer]) as info:
        WRITERS[writer](full, b"x" * 100000)
    if writer != "save_preset_file":
        assert info.value.errno == errno.ENOSPC and info.value.filename == str(full), info.value
    assert os.strerror(errno.ENOSPC) in str(info.value)
    assert stat.S_ISCHR(os.lstat(full).st_mode)


@writers
def test_a_fifo_is_written_into(tmp_path, writer):
    fifo = tmp_path / "pipe"
    received = fifo_with_reader(fifo)
    WRITERS[writer](fifo, b"through the pipe\n")
    got = received()
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)
    if writer == "save_preset_file":
        assert got.startswith(b'{\n  "format": "oss-preset"')
    else:
        assert got == b"through the pipe\n"


@writers
def test_a_symlink_stays_a_link_and_its_target_is_written(tmp_path, writer):
    link, target = symlink_to_file(tmp_path, "file")
    WRITERS[writer](link, b"new")
    assert link.is_symlink() and os.readlink(link) == os.path.join("real", "file")
    assert target.read_bytes() != b"old"
    assert names(tmp_path / "real") == ["file"]


@writers
def test_a_socket_is_refused(tmp_path, writer):
    path = tmp_path / "sock"
    with socket.socket(socket.AF_UNIX) as s:
        s.bind(str(path))
        refused = "it is a socket: expected a regular file, a character device or a FIFO"
        with pytest.raises(FAILURE[writer], match=refused):
            WRITERS[writer](path, b"x")
    assert stat.S_ISSOCK(os.lstat(path).st_mode)


@writers
def test_a_new_file_gets_its_mode_from_the_umask(tmp_path, writer):
    old = os.umask(0o027)
    try:
        WRITERS[writer](tmp_path / "new", b"x")
    finally:
        os.umask(old)
    assert stat.S_IMODE(os.stat(tmp_path / "new").st_mode) == 0o640


@writers
def test_an_earlier_file_keeps_its_mode(tmp_path, writer):
    path = tmp_path / "kept"
    path.write_bytes(b"old")
    os.chmod(path, 0o604)
    WRITERS[writer](path, b"new")
    assert stat.S_IMODE(os.stat(path).st_mode) == 0o604 and path.read_bytes() != b"old"


def test_a_failed_set_keeps_every_earlier_file(tmp_path):
    a, b = tmp_path / "a.frag", tmp_path / "folder"
    a.write_bytes(b"earlier a")
    b.mkdir()  # a folder where the second file goes: its rename fails
    with pytest.raises(IsADirectoryError) as info:
        oss.write_file_set([(str(a), "new a"), (str(b), b"new b")])
    assert info.value.errno == errno.EISDIR and info.value.filename == str(b)
    assert a.read_bytes() == b"earlier a"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.frag", "folder"]


def test_a_missing_folder_is_file_not_found(tmp_path):
    with pytest.raises(FileNotFoundError) as info:
        oss.write_file_atomic(str(tmp_path / "none" / "x"), b"x")
    assert info.value.filename == str(tmp_path / "none" / "x")


@pytest.mark.parametrize("args,error,message", [
    (("", b"x"), ValueError, "path = '': expected the path of a file, not a folder"),
    (("dir/", b"x"), ValueError, "path = 'dir/': expected the path of a file, not a folder"),
    (("x", 3), TypeError, "data: expected bytes, bytearray or str, got int"),
    ((3, b"x"), TypeError, "path: expected a str or os.PathLike, got int"),
])
def test_bad_arguments_name_the_argument(args, error, message):
    with pytest.raises(error, match="^" + message.replace("(", r"\(").replace(")", r"\)") + "$"):
        oss.write_file_atomic(*args)


def test_a_set_checks_its_items(tmp_path):
    with pytest.raises(TypeError, match=r"^files\[1\]: expected a \(path, data\) pair, got list$"):
        oss.write_file_set([(str(tmp_path / "a"), b"a"), [str(tmp_path / "b"), b"b"]])
    assert list(tmp_path.iterdir()) == []


def test_str_is_written_as_utf8(tmp_path):
    oss.write_file_atomic(tmp_path / "t", "caf\u00e9")  # an os.PathLike path too
    assert (tmp_path / "t").read_bytes() == "caf\u00e9".encode()


@writers
def test_a_folder_without_write_permission_keeps_the_file_and_says_eacces(tmp_path, writer):
    # Root passes every permission check, so this case runs in the
    # unprivileged pass (test_writers_unprivileged.py).
    if os.geteuid() == 0:
        pytest.skip("root passes permission checks: this case runs in the unprivileged pass")
    path = tmp_path / "kept"
    path.write_bytes(b"earlier")
    os.chmod(tmp_path, 0o555)
    try:
        with pytest.raises(FAILURE[writer]) as info:
            WRITERS[writer](path, b"new")
    finally:
        os.chmod(tmp_path, 0o755)
    if writer != "save_preset_file":
        assert info.value.errno == errno.EACCES, info.value
    assert os.strerror(errno.EACCES) in str(info.value)
    assert path.read_bytes() == b"earlier" and names(tmp_path) == ["kept"]
