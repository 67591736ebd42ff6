"""The files and folders oss-compare and oss-fit read and write, checked
before use: bounded reads (a size limit, with a one-line message naming the
file and the limit, so that an endless file such as /dev/zero or a huge one
is refused instead of read) and folders that must be writable. bpy-free."""

import os
import tempfile

MiB = 1 << 20
GiB = 1 << 30
# Job files and cache metadata (oss_compare.refcache's entry.json): a few
# kilobytes each; 64 MiB is the core's limit for preset files too
# (core/src/preset_file.cpp), so every metadata file has the same bound.
METADATA_LIMIT = 64 * MiB
# A capture (oss_compare.capture, an .npz) holds about 130 bytes per pixel of
# the meshes (P, N, T, V, the thickness, the index and region, and a few
# lights' visibility, as 8-byte values), compressed: 4 GiB holds about 33
# million pixels (every pixel of an 8192x4096 frame) uncompressed.
CAPTURE_LIMIT = 4 * GiB


class FileTooLarge(ValueError):
    """A file over its limit; the message names the file and the limit."""


def size_text(n):
    return f"{n // GiB} GiB" if n % GiB == 0 else f"{n // MiB} MiB" if n % MiB == 0 else f"{n} bytes"


def _too_large(path, limit, what):
    return FileTooLarge(f"{what} '{path}' is larger than {size_text(limit)}: expected at most {size_text(limit)}")


def check_size(path, limit, what):
    """Raises FileTooLarge when the regular file at path is over limit (for
    files another reader opens: numpy's .npz reader); OSError as os.stat."""
    if os.stat(path).st_size > limit:
        raise _too_large(path, limit, what)


def read_bounded(path, limit, what):
    """The bytes of the file at path, at most `limit` of them: FileTooLarge
    when there are more (a regular file by its size, before reading; a
    device or pipe after limit + 1 bytes). OSError as open and read."""
    with open(path, "rb") as f:
        if os.fstat(f.fileno()).st_size > limit:
            raise _too_large(path, limit, what)
        data = f.read(limit + 1)
    if len(data) > limit:
        raise _too_large(path, limit, what)
    return data


def check_folder(path, what):
    """Creates the folder `path` if needed and checks that a file can be
    made in it (a temporary, removed). Raises ValueError with one line
    naming `what` (an option, or a description) and the path."""
    if not path.strip():
        raise ValueError(f"{what} '{path}': expected the path of a folder")
    if os.path.exists(path) and not os.path.isdir(path):
        raise ValueError(f"{what} '{path}' is not a folder (a file is there): expected a folder")
    try:
        os.makedirs(path, exist_ok=True)
        fd, probe = tempfile.mkstemp(prefix=".oss-write-test-", dir=path)
        os.close(fd)
        os.remove(probe)
    except OSError as exc:
        raise ValueError(f"{what} '{path}' cannot be written: {exc.strerror or exc}") from None
