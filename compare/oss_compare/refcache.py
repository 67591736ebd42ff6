"""The cache of ground-truth references (oss-compare --reference-cache DIR):
a path-traced reference is the slowest image of a run and the same for every
run of the same scene, frame, camera, resolution, sample count, material and
Blender, so it is rendered once and kept, with its two halves and its timing
line, under a key that hashes all of these:

  DIR/KEY/reference.exr, halves/a.exr, halves/b.exr, entry.json

entry.json (format FORMAT, version FORMAT_VERSION) holds each file's size and
SHA-256 and the timing line. oss-compare restores a cached reference into
its output folder before it renders (its timing line says "cached": true
and keeps the first render's seconds) and stores each reference it renders.
A restore verifies every byte it copies against entry.json; an entry that
fails (a truncated or changed file, an entry.json that is not JSON, too
large or of the wrong shape, an entry of an earlier version without
checksums) is discarded (BrokenEntry says why) and the reference rendered
again. An entry is written as a folder KEY.tmp-PID (entry.json through the
core's writer, oss_compare.files), renamed when complete; one left by a store
that was killed (its process gone) is removed, with a printed line, by the
next store or restore of the cache. A restore writes the verified files into
place through the core's writer, all or nothing. bpy-free.
"""

import hashlib
import json
import math
import os
import re
import shutil
import subprocess

from . import files

# Bumped when the reference's setup changes (row_materials.Materials._groundtruth,
# _fresnel_shadows; worker._configure's reference settings: 3, no adaptive sampling;
# 4, no Filter Glossy; 5, no clamps).
SETUP_VERSION = 5
# The layout of an entry (not part of its key, so that an entry of an earlier
# layout is found, and discarded with the reason): 2, entry.json with each
# file's size and SHA-256; 1 (timing.json alone) could not be verified.
FORMAT = "oss-reference-cache"
FORMAT_VERSION = 2
META = "entry.json"
# An entry's files; a restore renames them into place in this order, the reference last.
FILES = ("halves/a.exr", "halves/b.exr", "reference.exr")
_SHA256 = re.compile(r"[0-9a-f]{64}")
# The folder of a store in progress: KEY.tmp-PID (KEY: key()'s 32 hex digits).
_STORING = re.compile(r"([0-9a-f]{32})\.tmp-(\d+)")
_blender_versions = {}


class BrokenEntry(Exception):
    """A cache entry that failed verification and was discarded; the message says why."""


def check_cache(path):
    """--reference-cache DIR: created if needed, and writable; else ValueError (one line)."""
    files.check_folder(path, "--reference-cache")


def blender_version(blender):
    """The first line of `blender --version` (cached per executable)."""
    if blender not in _blender_versions:
        try:
            p = subprocess.run([blender, "--version"], capture_output=True, text=True, timeout=120)
            _blender_versions[blender] = next((ln.strip() for ln in p.stdout.splitlines() if ln.strip()), "")
        except (OSError, subprocess.SubprocessError):
            _blender_versions[blender] = ""
    return _blender_versions[blender]


def _file_digest(path):
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _classic_meshes(scenes_dir):
    """scenes_dir/classic_meshes.py (bpy-free), the classic scenes' mesh files."""
    import importlib.util
    spec = importlib.util.spec_from_file_location("classic_meshes", os.path.join(scenes_dir, "classic_meshes.py"))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def scene_digest(scene, scenes_dir):
    """The scene's content: a .blend's bytes, the scripted character's source
    (character.py and HUMAN.blend), or a classic scene's (classic_meshes.files:
    its scripts, its mesh package's data and package.json; a missing file is
    named, and the worker then fails on it)."""
    if scene.endswith(".blend"):
        return _file_digest(scene)
    if scene in ("character", "character-white"):
        files = [os.path.join(scenes_dir, f) for f in ("character.py", "HUMAN.blend")]
    else:
        files = _classic_meshes(scenes_dir).files(scene)
    return scene + ":" + ":".join(_file_digest(f) if os.path.isfile(f) else f"missing {f}" for f in files)


# What the ground truth reads of a material (row_materials' _groundtruth):
# the medium. A calibrated preset and its paper twin ("skin1",
# "skin1-paper") share their references.
MEDIUM = ("sigma_a", "sigma_s", "eta", "mm_per_unit")


def key(job, frame, blender, scenes_dir, optics):
    """The cache key of the reference of `frame`: a SHA-256 of everything it
    depends on (optics: the material's parameters, a dict, of which the
    MEDIUM counts)."""
    record = {"setup": SETUP_VERSION, "scene": scene_digest(job.scene, scenes_dir), "frame": frame,
              "camera": job.camera, "resolution": list(job.resolution), "samples": job.groundtruth_samples,
              "material": {k: optics[k] for k in MEDIUM}, "blender": blender_version(blender)}
    if job.reference != "shadow-rays":  # (the keys of shadow-ray references stay those of setup 5)
        record["reference"] = job.reference
    if not record["blender"]:
        return None  # an unknown Blender: no cache
    return hashlib.sha256(json.dumps(record, sort_keys=True).encode()).hexdigest()[:32]


def _short(value):
    text = json.dumps(value, default=str)
    return text if len(text) <= 40 else text[:37] + "..."


def _check_timing(timing, frame):
    """The timing line of an entry: the ground truth of `frame`, as timings.jsonl holds it."""
    if not isinstance(timing, dict):
        return f"its timing is {_short(timing)}: expected an object"
    for name, kind in (("engine", str), ("model", str), ("frame", int), ("seconds", (int, float))):
        v = timing.get(name)
        if not isinstance(v, kind) or isinstance(v, bool):
            return f"its timing's {name} is {_short(v)}: expected a {'text' if kind is str else 'number'}"
    if timing["model"] != "groundtruth" or timing["frame"] != frame:
        return f"its timing is of {timing['model']} frame {timing['frame']}: expected groundtruth frame {frame}"
    if not (math.isfinite(timing["seconds"]) and timing["seconds"] >= 0):
        return f"its timing's seconds are {timing['seconds']}: expected a time >= 0"
    return None


def _read_meta(entry, frame):
    """entry.json of an entry, checked: {"files": {name: {"size", "sha256"}}, "timing": {...}}.
    Raises BrokenEntry (the entry is not yet discarded)."""
    path = os.path.join(entry, META)
    if not os.path.isfile(path):
        if os.path.lexists(os.path.join(entry, "timing.json")):
            raise BrokenEntry("it was written by an earlier oss-compare (cache format 1, without checksums), "
                              "so it cannot be verified")
        raise BrokenEntry(f"it has no {META} (an incomplete entry)")
    try:
        meta = json.loads(files.read_bounded(path, files.METADATA_LIMIT, "cache metadata"))
    except files.FileTooLarge as exc:
        raise BrokenEntry(str(exc)) from None
    except OSError as exc:
        raise BrokenEntry(f"'{path}' cannot be read: {exc.strerror or exc}") from None
    except (ValueError, RecursionError) as exc:  # UnicodeDecodeError is a ValueError
        raise BrokenEntry(f"'{path}' is not valid JSON: {str(exc).splitlines()[0] if str(exc) else exc}") from None
    if not isinstance(meta, dict):
        raise BrokenEntry(f"'{path}' holds {_short(meta)}: expected an object with format, version, files "
                          f"and timing")
    if (meta.get("format"), meta.get("version")) != (FORMAT, FORMAT_VERSION):
        raise BrokenEntry(f"'{path}' is format {_short(meta.get('format'))} version {_short(meta.get('version'))}: "
                          f"expected '{FORMAT}' version {FORMAT_VERSION}")
    sums = meta.get("files")
    if not isinstance(sums, dict) or set(sums) != set(FILES):
        raise BrokenEntry(f"'{path}' lists the files {_short(sums)}: expected {', '.join(FILES)}")
    for name, s in sums.items():
        if not (isinstance(s, dict) and isinstance(s.get("size"), int) and not isinstance(s["size"], bool)
                and s["size"] >= 0 and isinstance(s.get("sha256"), str) and _SHA256.fullmatch(s["sha256"])):
            raise BrokenEntry(f"'{path}' records {_short(s)} for {name}: expected its size and SHA-256")
    problem = _check_timing(meta.get("timing"), frame)
    if problem:
        raise BrokenEntry(f"'{path}': {problem}")
    return meta


def _copy(src, dst):
    """Copies src to dst (a new file in a store's own KEY.tmp-PID folder);
    returns the size and SHA-256 of the bytes copied."""
    h, n = hashlib.sha256(), 0
    with open(src, "rb") as fin, open(dst, "wb") as fout:
        while True:
            block = fin.read(1 << 20)
            if not block:
                break
            h.update(block)
            fout.write(block)
            n += len(block)
    return n, h.hexdigest()


def _discard(entry):
    """Removes a broken entry; returns '' or why it could not be removed."""
    try:
        if os.path.isdir(entry) and not os.path.islink(entry):
            shutil.rmtree(entry)
        else:
            os.remove(entry)
    except OSError as exc:
        return f" (it could not be removed: {exc.strerror or exc})"
    return ""


def _restore_files(entry, meta, targets):
    """Reads the entry's files, each verified against its size and SHA-256,
    and writes them into place through the core's writer, all or nothing
    (halves first, the reference last). BrokenEntry if one fails, OSError
    if a target cannot be written; no target is touched then."""
    verified = []
    for name, dst in zip(FILES, targets):
        src, want = os.path.join(entry, name), meta["files"][name]
        try:
            size = os.stat(src).st_size
            if size != want["size"]:
                raise BrokenEntry(f"{name} is {size} bytes, expected {want['size']} (truncated or changed)")
            data = files.read_bounded(src, want["size"], "cached file")
        except files.FileTooLarge:
            raise BrokenEntry(f"{name} is over {want['size']} bytes, expected {want['size']} (changed)") from None
        except OSError as exc:
            raise BrokenEntry(f"{name} cannot be read: {exc.strerror or exc}") from None
        if len(data) != want["size"] or hashlib.sha256(data).hexdigest() != want["sha256"]:
            raise BrokenEntry(f"{name} does not match its SHA-256 (changed)")
        verified.append((dst, data))
    for dst, _ in verified:
        os.makedirs(os.path.dirname(dst), exist_ok=True)
    files.write_set(verified)


def clean_stale(base):
    """Removes the KEY.tmp-PID folders that stores killed before their
    rename left in the cache (their process gone; those of a live process,
    a concurrent run's store, are kept), each with a printed line. Returns
    the paths removed."""
    removed = []
    try:
        names = sorted(os.listdir(base))
    except OSError:
        return removed
    for name in names:
        m = _STORING.fullmatch(name)
        pid = int(m.group(2)) if m else None
        if pid is None or pid == os.getpid() or files.pid_alive(pid):
            continue
        path = os.path.join(base, name)
        problem = _discard(path)
        print("oss-compare: reference cache: " + (f"'{path}' remains{problem}" if problem else f"removed '{path}'")
              + f", the unfinished entry of a store that was killed (pid {pid})", flush=True)
        if not problem:
            removed.append(path)
    return removed


def restore(base, k, frame, path, halves, log_path):
    """Copies the cached reference of `frame` (key k) into place, verified
    (_restore_files), and appends its timing line to log_path. True if it
    was restored, False if the cache has no entry for k; BrokenEntry, with
    the entry discarded, if it fails verification."""
    if k is None or base is None:
        return False
    clean_stale(base)
    entry = os.path.join(base, k)
    if not os.path.lexists(entry):
        return False
    try:
        meta = _read_meta(entry, frame)
        _restore_files(entry, meta, (halves[0], halves[1], path))
    except BrokenEntry as exc:
        raise BrokenEntry(f"{exc}{_discard(entry)}") from None
    with open(log_path, "a") as f:
        f.write(json.dumps(meta["timing"] | {"cached": True}) + "\n")
    return True


def store(base, k, path, halves, rec):
    """Keeps a rendered reference (and its timing record) under key k, with
    each file's size and SHA-256 in entry.json. True if stored (or another
    run stored it meanwhile); OSError, leaving no entry, if the cache cannot
    be written (a full disk): that is not an error of the run."""
    if k is None or base is None or not all(os.path.isfile(p) for p in (path, *halves)):
        return False
    clean_stale(base)
    entry = os.path.join(base, k)
    if os.path.isfile(os.path.join(entry, META)):
        return True
    tmp = f"{entry}.tmp-{os.getpid()}"
    try:
        os.makedirs(os.path.join(tmp, "halves"), exist_ok=True)
        sums = {}
        for name, src in zip(FILES, (halves[0], halves[1], path)):
            size, digest = _copy(src, os.path.join(tmp, name))
            sums[name] = {"size": size, "sha256": digest}
        meta = {"format": FORMAT, "version": FORMAT_VERSION, "files": sums,
                "timing": {k2: v for k2, v in rec.items() if k2 != "cached"}}
        files.write(os.path.join(tmp, META), json.dumps(meta, indent=1))
        if os.path.lexists(entry):
            _discard(entry)  # an entry of an earlier format, or a broken one
        os.replace(tmp, entry)
        return True
    except OSError:
        shutil.rmtree(tmp, ignore_errors=True)
        if os.path.isfile(os.path.join(entry, META)):  # a concurrent run stored it first
            return True
        raise
