"""The files and folders oss-compare and oss-fit read and write: bounded
reads (a size limit, with a one-line message naming the file and the limit,
so that an endless file such as /dev/zero or a huge one is refused instead of
read), folders checked to be writable, and every file written through the
core's one writer (oss.write_file_atomic, core/include/oss/output_files.h):
a regular file replaced atomically, a symlink written through, a character
device or FIFO written into, a socket or block device refused, a new file's
mode from the umask, and a failed write an OSError with the real errno that
keeps the earlier file. And the run's temporaries: their names (staged_name,
STALE) and the clean-up of a killed run's (clean_stale); timings.jsonl's
lines are appended (append_record). bpy-free."""

import contextlib
import json
import os
import re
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


def write(path, data):
    """data (bytes, or str as UTF-8) at path, through the core's writer;
    OSError (errno and filename set) keeps the earlier file."""
    from oss_material.native import load  # the add-on's guarded import of the native module
    load().write_file_atomic(path, data)


def write_set(pairs):
    """[(path, data), ...] all or nothing (oss.write_file_set: renamed in
    this order; a failure leaves every earlier file as it was)."""
    from oss_material.native import load
    load().write_file_set(list(pairs))


def staged_name(path):
    """'.NAME.tmp-PID' beside path: hidden, never ending in an image's
    extension, and removed by a rerun after a killed run (STALE)."""
    folder, name = os.path.split(path)
    return os.path.join(folder, f".{name}.tmp-{os.getpid()}")


def publish(path, make):
    """A file that another library writes to a path of its own (OpenImageIO,
    Blender's render): make(tmp) writes it at staged_name(path), whose bytes
    then go through write(). The temporary is removed whatever happens; a
    make() that writes nothing is a RuntimeError naming path."""
    tmp = staged_name(path)
    try:
        make(tmp)
        try:
            with open(tmp, "rb") as f:
                data = f.read()
        except FileNotFoundError:
            raise RuntimeError(f"nothing was written for '{path}'") from None
        write(path, data)
    finally:
        try:
            os.remove(tmp)
        except OSError:
            pass


def pid_alive(pid):
    """Whether the process pid runs (someone else's counts)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # someone else's process
        return True
    return True


# Temporaries: '.NAME.tmp-PID' (files.staged_name), never ending in '.exr', so
# that nothing that lists exr/*.exr can take one for an image; '.NAME.tmp-PIDEXT'
# and 'NAME.tmpPID.EXT' are the forms of earlier versions. The plan of a
# Blender worker: '.plan-PID-N.json' in the output folder.
STALE = (re.compile(r"^\..+\.tmp-(\d+)(\.\w+)?$"), re.compile(r"^.+\.tmp(\d+)\.\w+$"),
         re.compile(r"^\.plan-(\d+)-\d+\.json$"))


def temporaries(out):
    """(path, pid) of every temporary and plan in the output folder (STALE)."""
    for folder in (out, *(os.path.join(out, sub) for sub in ("exr", os.path.join("exr", "halves"), "png", "diff",
                                                              "sheets"))):
        try:
            names = os.listdir(folder)
        except OSError:
            continue
        for name in names:
            m = next((m for m in (r.match(name) for r in STALE) if m), None)
            if m:
                yield os.path.join(folder, name), int(m.group(1))


def clean_stale(out):
    """Removes the temporaries and plans that runs killed before they could
    rename or delete them left in the output folder; those of a live process
    (a concurrent run) are kept. Returns the paths removed."""
    removed = []
    for path, pid in list(temporaries(out)):
        if pid != os.getpid() and not pid_alive(pid):
            with contextlib.suppress(FileNotFoundError):
                os.remove(path)
                removed.append(path)
    return removed


def append_record(path, rec):
    """One line of timings.jsonl, appended (earlier lines are never rewritten);
    an OSError (a full disk) reaches main(), which reports it in one line."""
    try:
        with open(path, "a") as log_file:
            log_file.write(json.dumps(rec) + "\n")
    except OSError as exc:  # the error of a failed flush on close names no file
        raise OSError(exc.errno, exc.strerror, path) from None
