"""A comparison job: what to render, validated before anything runs. Built
from command-line options or a JSON/TOML job file; unknown keys are errors.
bpy-free."""

import json
import os
import re
from dataclasses import dataclass, field

from oss_material.native import load as _load_native  # the add-on's guarded import, bpy-free

from .capture import capture_path

# The core's models (oss.MODELS: brdf, bssrdf, oss) in the scene-lit mode
# (every light, shadows, the thickness bake); the same with -exact: one key
# light and the paper's equations to the letter; and Blender's references.
CORE_MODELS = tuple(_load_native().MODELS)
EXACT_MODELS = tuple(f"{m}-exact" for m in CORE_MODELS)
MODELS = CORE_MODELS + EXACT_MODELS + ("principled", "principled-sss", "groundtruth")
FITTABLE = CORE_MODELS + EXACT_MODELS  # the rows --fit fits (oss_compare.fitting)
ENGINES = ("eevee", "cycles")
# The scripted scenes: frame count and default preset (the builders' own,
# scenes/character.py and scenes/classic.py; tests/blender/test_classic_scenes.py
# checks that they agree).
SCENES = {"character": 120, "character-white": 120, "bunny": 120, "dragon": 120, "head": 120}
# The character reproduces the paper's Figures 1-3: the paper's values; the
# classic scenes the calibrated presets.
SCENE_PRESETS = {"character": "skin1-paper", "character-white": "white_coated-paper", "bunny": "marble",
                 "dragon": "ketchup", "head": "skin1"}
CLASSIC_SCENES = ("bunny", "dragon", "head")  # scenes/classic.py: one camera each (full)
KEYS = {"scene", "models", "engines", "frames", "resolution", "out", "jobs", "samples", "groundtruth_samples",
        "camera", "preset", "texture", "view", "preset_files", "fit", "fit_frames", "mitsuba_frame",
        "mitsuba_samples", "reference"}
# How the ground truth path traces the medium (oss_compare.worker; docs/reference.md):
# "shadow-rays" (the default), shadow rays through the boundary (next-event
# estimation: every scattering event sees the lights; the straight shadow
# rays ignore the bending at entry: measured 0.86x to 1.0x of plain path
# tracing on the classic scenes' back-lit frame); "plain", the light found
# only by the paths that leave the medium and hit a light (unbiased, but at
# make demo's 128 samples its noise alone was as large as the models' errors:
# the bunny's half-against-half object SSIM 0.41, where shadow rays gave 0.72).
REFERENCES = ("plain", "shadow-rays")
# The method of a scene's ground truth unless the job names one: plain path
# tracing where the Mitsuba cross-check measured the shadow rays' bias above
# 5% (docs/reference.md, frame 41: the dragon's ketchup, Mitsuba / shadow rays
# 1.167 +- 0.043, Mitsuba / plain 0.991 +- 0.029); shadow rays elsewhere
# (bunny 0.980, head 1.043).
SCENE_REFERENCES = {"dragon": "plain"}
# A plain reference's default samples: this many times groundtruth_samples'
# default (256 -> 2048). Measured on the dragon at 192x108, frame 41
# (2026-12-24), half against half over the object: shadow rays at 128
# samples gave a display RMSE of 0.052 (14.8 s); plain path tracing 0.086 at
# 512 samples (14.3 s) and 0.055 at 2048, so plain needs about 16x the
# samples to be as steady, at about a quarter of the cost per sample.
PLAIN_SAMPLES_FACTOR = 8
TEXTURES = ("none", "grey")
CAMERAS = ("full", "closeup")
# What each key expects, for the error of an empty value (an empty string
# never means the default; oss-compare's options of the same names too).
EXPECTED = {
    "scene": "a scene (" + ", ".join(SCENES) + ") or a .blend file",
    "models": "a comma list of " + ", ".join(MODELS),
    "engines": "a comma list of " + ", ".join(ENGINES),
    "frames": "START-END:STEP, a list like 1,31,61, or a frame number",
    "resolution": "WIDTHxHEIGHT (e.g. 960x540)",
    "out": "the path of the output folder",
    "jobs": "a number of Blender processes per engine",
    "samples": "a sample count",
    "groundtruth_samples": "a sample count",
    "camera": "one of " + ", ".join(CAMERAS),
    "preset": "a preset name (leave it out for the scene's)",
    "texture": "one of " + ", ".join(TEXTURES),
    "view": "an OCIO view of Blender's config (e.g. Standard)",
    "preset_files": "the path of a preset file",
    "fit": "true or false",
    "fit_frames": "a list of the job's frames, like 1,61",
    "mitsuba_frame": "one of the job's frames",
    "mitsuba_samples": "a sample count",
    "reference": "one of " + ", ".join(REFERENCES),
}
FITTED = "-fitted"     # the rows of --fit: oss-fitted, ...
CAPTURE = "capture"    # the fit's data of a frame (worker.CAPTURE)


class JobError(ValueError):
    """A job that cannot run; the message names the option or key."""


@dataclass
class Job:
    scene: str = "character"
    # The scene-lit models, the paper's OSS to the letter, Principled with and
    # without subsurface, and the path-traced truth.
    models: tuple = ("brdf", "bssrdf", "oss", "oss-exact", "principled", "principled-sss", "groundtruth")
    engines: tuple = ENGINES
    frames: tuple = (1, 31, 61, 91)
    resolution: tuple = (960, 540)
    out: str = "out/compare"
    jobs: int = 1
    samples: int = 16                 # Cycles samples of the models (EEVEE: TAA samples)
    groundtruth_samples: int = 256    # Cycles path tracing of the exact medium
    camera: str = "full"
    preset: str = ""                  # default: the scene's (scene_preset)
    texture: str = "none"             # "grey": the paper's grey-level texture on the models
    view: str = "Standard"            # the OCIO view of the display PNGs (Blender's config)
    # Fitted preset files (README "Preset files"), absolute paths, and what
    # they hold per model row ("oss" for a scene-mode OSS file, "oss-exact"
    # for an exact one): {row: {"file", "name", "values": Material.to_dict()}}.
    # The values travel in the job, so that workers without the files render them.
    preset_files: tuple = ()
    preset_file_materials: dict = field(default_factory=dict)
    # --fit: each paper model of `models` (FITTABLE) is fitted to the ground
    # truth of the training frames (fit_frames; default every other frame
    # from the first) and rendered again as the row '<model>-fitted' on every
    # frame (oss_compare.fitting); the other frames are held out.
    fit: bool = False
    fit_frames: tuple = ()
    # The cross-check of the reference with Mitsuba 3 on one of the frames
    # (oss_compare.crosscheck; 0: none), at these samples per seed.
    mitsuba_frame: int = 0
    mitsuba_samples: int = 256
    reference: str = "shadow-rays"    # the ground truth's method (REFERENCES; default: scene_reference)
    extra: dict = field(default_factory=dict)

    def fitted_models(self):
        """The rows that --fit fits: the paper models the job renders, scene-lit and exact."""
        return [m for m in FITTABLE if m in self.models] if self.fit else []

    def rows(self):
        """The model rows of the report: the job's models, then the fitted ones."""
        return list(self.models) + [f"{m}{FITTED}" for m in self.fitted_models()]

    def train_frames(self):
        return list(self.fit_frames) if self.fit_frames else list(self.frames[::2])

    def images(self):
        """Every (engine, model, frame) to render; the ground truth once, in
        Cycles; with --fit, each frame's capture (the fit's data, an .npz,
        in Cycles) and the fitted rows."""
        out = []
        for frame in self.frames:
            for engine in self.engines:
                for model in self.rows():
                    if model != "groundtruth":
                        out.append((engine, model, frame))
            if "groundtruth" in self.models:
                out.append(("cycles", "groundtruth", frame))
            if self.fit:
                out.append(("cycles", CAPTURE, frame))
        return out

    def image_path(self, engine, model, frame):
        if model == CAPTURE:
            return capture_path(self.out, frame)
        return os.path.join(self.out, "exr", f"{model}_{engine}_{frame:04d}.exr")

    def to_dict(self):
        return {"scene": self.scene, "models": list(self.models), "engines": list(self.engines),
                "frames": list(self.frames), "resolution": list(self.resolution), "out": self.out,
                "jobs": self.jobs, "samples": self.samples, "groundtruth_samples": self.groundtruth_samples,
                "camera": self.camera, "preset": self.preset, "texture": self.texture,
                "view": self.view, "preset_files": list(self.preset_files),
                "preset_file_materials": self.preset_file_materials, "fit": self.fit,
                "fit_frames": list(self.fit_frames), "mitsuba_frame": self.mitsuba_frame,
                "mitsuba_samples": self.mitsuba_samples, "reference": self.reference}


def halves_paths(path):
    """The two independent half-sample renders behind a ground-truth image."""
    folder, name = os.path.split(path)
    return [os.path.join(folder, "halves", name.replace(".exr", f"_{h}.exr")) for h in "ab"]


MAX_DIGITS = 9  # a frame number longer than this is refused before it is turned into a range


def scene_reference(scene):
    """The ground truth's method for a scene unless the job names one (SCENE_REFERENCES)."""
    return SCENE_REFERENCES.get(scene, "shadow-rays")


def scene_preset(scene):
    """The default preset of a scene (a .blend's is Skin1, as the worker's)."""
    return SCENE_PRESETS.get(scene, "skin1")


def parse_frames(text, scene):
    """'1-120:30' (start-end:step), '1,31,61' or '5' -> frames, inside the scene
    (a .blend scene's range is checked by the worker, which reads it). The
    bounds are checked before any range is built, so '1-300000000' is an
    error, not a MemoryError."""
    last = SCENES.get(scene, 1 << 20)
    frames = set()
    for part in str(text).split(","):
        part = part.strip()
        m = re.fullmatch(r"([0-9]+)(?:-([0-9]+)(?::([0-9]+))?)?", part)
        if not m:
            raise JobError(f"frames '{text}': expected START-END:STEP, a list like 1,31,61, or a frame number")
        for g in m.groups():
            if g is not None and len(g.lstrip("0")) > MAX_DIGITS:
                raise JobError(f"frames '{text}': frame {g} is outside the scene '{scene}' (frames 1-{last})")
        start = int(m.group(1))
        end = int(m.group(2) or start)
        step = int(m.group(3) or 1)
        if step < 1 or end < start:
            raise JobError(f"frames '{text}': expected START <= END and STEP >= 1")
        # The first frame of the range outside the scene, found without building it.
        outside = start if not 1 <= start <= last else start + ((last - start) // step + 1) * step
        if outside <= end:
            raise JobError(f"frames '{text}': frame {outside} is outside the scene '{scene}' (frames 1-{last})")
        frames.update(range(start, end + 1, step))
    return tuple(sorted(frames))


def parse_resolution(text):
    m = re.fullmatch(r"(\d+)x(\d+)", str(text).strip())
    if not m or not (8 <= int(m.group(1)) <= 8192 and 8 <= int(m.group(2)) <= 8192):
        raise JobError(f"resolution '{text}': expected WIDTHxHEIGHT, each 8 to 8192 (e.g. 960x540)")
    return int(m.group(1)), int(m.group(2))


def _names(value, allowed, what):
    items = value if isinstance(value, (list, tuple)) else [s.strip() for s in str(value).split(",") if s.strip()]
    if not items:
        raise JobError(f"{what}: expected at least one of {', '.join(allowed)}")
    for item in items:
        if item not in allowed:
            raise JobError(f"unknown {what[:-1]} '{item}': expected one of {', '.join(allowed)}")
    return tuple(dict.fromkeys(items))


def _positive_int(value, what, lo=1, hi=1 << 20):
    if isinstance(value, bool):
        raise JobError(f"{what} '{value}': expected an integer")
    try:
        n = int(value)  # OverflowError: JSON's Infinity, TOML's inf
    except (TypeError, ValueError, OverflowError):
        raise JobError(f"{what} '{value}': expected an integer") from None
    if not lo <= n <= hi or n != float(value):
        raise JobError(f"{what} '{value}': expected an integer from {lo} to {hi}")
    return n


def check_view(view, config, display="sRGB"):
    """The view must be one of the display's in the OCIO config (OpenImageIO reads it)."""
    import OpenImageIO as oiio
    views = list(oiio.ColorConfig(config).getViewNames(display))
    if view not in views:
        raise JobError(f"unknown view '{view}' of display '{display}': expected one of {', '.join(views)}")


def check_output_folder(path):
    """Creates the folder if needed and checks it can be written."""
    try:
        os.makedirs(os.path.join(path, "exr"), exist_ok=True)
        probe = os.path.join(path, ".oss-write-test")
        with open(probe, "w") as f:
            f.write("ok")
        os.remove(probe)
    except OSError as exc:
        raise JobError(f"output folder '{path}' cannot be written: {exc.strerror or exc}") from None


def from_values(values):
    """A Job from a dict of option values (command line or job file)."""
    try:
        return _from_values(values)
    except JobError:
        raise
    except (TypeError, ValueError, OverflowError, MemoryError) as exc:
        # A value of a type no check above foresaw: still one line, not a traceback.
        raise JobError(f"job: a value of an unexpected type or size ({type(exc).__name__}: {exc})") from None


def row_model(row):
    """(core model, mode) of a paper model's row, preset_file_row's inverse:
    'oss' -> ('oss', 'scene'), 'oss-exact' -> ('oss', 'exact')."""
    return (row.removesuffix("-exact"), "exact") if row.endswith("-exact") else (row, "scene")


def preset_file_row(model, mode):
    """The model row a preset file of `model` in `mode` replaces: 'oss', or 'oss-exact'."""
    return model if mode == "scene" else f"{model}-exact"


def load_preset_files(paths, models):
    """{row: {"file", "name", "values"}} of the preset files (the core reads and
    checks each: a bad file is its one-line error); one file per row, and
    only rows the job renders."""
    native = _load_native()
    rows = {}
    for path in paths:
        try:
            f = native.load_preset_file(path)
        except ValueError as exc:
            raise JobError(str(exc)) from None
        row = preset_file_row(f.model, f.mode)
        if row not in models:
            raise JobError(f"preset file '{path}' is for the model '{row}' ({f.model}, {f.mode} mode), which the "
                           f"job does not render: expected one of the models {', '.join(models)}")
        if row in rows:
            raise JobError(f"preset files '{rows[row]['file']}' and '{path}' are both for the model '{row}': "
                           f"expected one file per model")
        rows[row] = {"file": path, "name": f.name, "values": f.material.to_dict()}
    return rows


def _from_values(values):
    unknown = set(values) - KEYS
    if unknown:
        raise JobError(f"unknown key '{sorted(unknown)[0]}': expected {', '.join(sorted(KEYS))}")
    for key in sorted(values):
        if isinstance(values[key], str) and not values[key].strip():
            raise JobError(f"{key} '{values[key]}': expected {EXPECTED[key]}")
    job = Job()
    scene = values.get("scene", job.scene)
    if not isinstance(scene, str):
        raise JobError(f"scene {json.dumps(scene, default=str)}: expected a name ({', '.join(SCENES)}) "
                       f"or the path of a .blend file")
    if scene not in SCENES and not str(scene).endswith(".blend"):
        raise JobError(f"unknown scene '{scene}': expected one of {', '.join(SCENES)}, or a .blend file")
    if str(scene).endswith(".blend"):
        if not os.path.isfile(scene):
            raise JobError(f"unknown scene '{scene}': no such .blend file")
        scene = os.path.abspath(scene)
    job.scene = scene
    if "reference" in values:
        if values["reference"] not in REFERENCES:
            raise JobError(f"unknown reference '{values['reference']}': expected one of {', '.join(REFERENCES)}")
        job.reference = values["reference"]
    else:
        job.reference = scene_reference(scene)
    if job.reference == "plain":
        job.groundtruth_samples *= PLAIN_SAMPLES_FACTOR  # the default; an explicit count replaces it below
    if "models" in values:
        job.models = _names(values["models"], MODELS, "models")
    if "engines" in values:
        job.engines = _names(values["engines"], ENGINES, "engines")
    if "frames" in values:
        f = values["frames"]
        if isinstance(f, list):
            if not f or not all(isinstance(v, int) and not isinstance(v, bool) for v in f):
                raise JobError(f"frames {json.dumps(f, default=str)}: expected a list of frame numbers")
            f = ",".join(map(str, f))
        elif not isinstance(f, (str, int)) or isinstance(f, bool):
            raise JobError(f"frames {json.dumps(f, default=str)}: expected START-END:STEP, a list like 1,31,61, "
                           f"or a frame number")
        job.frames = parse_frames(f, scene)
    if "resolution" in values:
        r = values["resolution"]
        if isinstance(r, (list, tuple)):
            if len(r) != 2 or not all(isinstance(v, int) and not isinstance(v, bool) for v in r):
                raise JobError(f"resolution {json.dumps(r, default=str)}: expected [WIDTH, HEIGHT], two integers "
                               f"from 8 to 8192 (e.g. [960, 540])")
            r = f"{r[0]}x{r[1]}"
        job.resolution = parse_resolution(r)
    if "out" in values:
        if not isinstance(values["out"], str) or not values["out"].strip():
            raise JobError(f"out {json.dumps(values['out'], default=str)}: expected the path of the output folder")
        job.out = values["out"]
    if "jobs" in values:
        job.jobs = _positive_int(values["jobs"], "jobs", 1, 64)
    if "samples" in values:
        job.samples = _positive_int(values["samples"], "samples", 1, 65536)
    if "groundtruth_samples" in values:
        job.groundtruth_samples = _positive_int(values["groundtruth_samples"], "groundtruth_samples", 1, 1 << 20)
    if "camera" in values:
        if values["camera"] not in CAMERAS:
            raise JobError(f"unknown camera '{values['camera']}': expected one of {', '.join(CAMERAS)}")
        if values["camera"] != "full" and scene in CLASSIC_SCENES:
            raise JobError(f"camera '{values['camera']}': the scene '{scene}' has one camera, expected full")
        job.camera = values["camera"]
    if "preset" in values:
        job.preset = str(values["preset"])
    if "view" in values:
        job.view = str(values["view"])  # checked against the OCIO config by check_view()
    if "texture" in values:
        if values["texture"] not in TEXTURES:
            raise JobError(f"unknown texture '{values['texture']}': expected one of {', '.join(TEXTURES)}")
        job.texture = values["texture"]
    if "preset_files" in values:
        files = values["preset_files"]
        files = [files] if isinstance(files, str) else files
        if not isinstance(files, (list, tuple)) or not files or not all(isinstance(p, str) and p for p in files):
            raise JobError(f"preset_files {json.dumps(values['preset_files'], default=str)}: expected a list of "
                           f"preset file paths")
        job.preset_files = tuple(os.path.abspath(p) for p in files)
        job.preset_file_materials = load_preset_files(job.preset_files, job.models)
    if "fit" in values:
        if not isinstance(values["fit"], bool):
            raise JobError(f"fit {json.dumps(values['fit'], default=str)}: expected true or false")
        job.fit = values["fit"]
    if "fit_frames" in values:
        f = values["fit_frames"]
        f = ",".join(map(str, f)) if isinstance(f, list) and all(isinstance(v, int) and not isinstance(v, bool)
                                                                 for v in f) else f
        if not isinstance(f, (str, int)) or isinstance(f, bool):
            raise JobError(f"fit_frames {json.dumps(values['fit_frames'], default=str)}: expected a list of the "
                           f"job's frames, like 1,61")
        try:
            job.fit_frames = parse_frames(str(f), scene)
        except JobError as exc:  # "frames '...': ..." -> "fit_frames '...': ..."
            raise JobError(f"fit_{exc}") from None
        outside = [x for x in job.fit_frames if x not in job.frames]
        if outside:
            raise JobError(f"fit_frames: frame {outside[0]} is not one of the job's frames "
                           f"({', '.join(map(str, job.frames))})")
    if "mitsuba_frame" in values:
        job.mitsuba_frame = _positive_int(values["mitsuba_frame"], "mitsuba_frame", 1, 1 << 20)
        if job.mitsuba_frame not in job.frames:
            raise JobError(f"mitsuba_frame: frame {job.mitsuba_frame} is not one of the job's frames "
                           f"({', '.join(map(str, job.frames))})")
        if "groundtruth" not in job.models:
            raise JobError("mitsuba_frame: the cross-check checks the ground truth: add groundtruth to the models")
    if "mitsuba_samples" in values:
        job.mitsuba_samples = _positive_int(values["mitsuba_samples"], "mitsuba_samples", 1, 1 << 20)
    if job.fit:
        if "groundtruth" not in job.models:
            raise JobError("fit: the fit needs the ground truth: add groundtruth to the models")
        if not job.fitted_models():
            raise JobError(f"fit: no model to fit: expected one of {', '.join(FITTABLE)} (the paper's models) "
                           f"in the models")
    elif job.fit_frames:
        raise JobError("fit_frames: only with fit (--fit)")
    untextured = [m for m in job.models if m in ("bssrdf", "oss")]
    if job.texture == "grey" and untextured:
        raise JobError(f"texture 'grey' multiplies the radiance of the exact models and the base colour of brdf "
                       f"and Principled; the scene-lit {', '.join(untextured)} have no colour input for it: "
                       f"use {', '.join(m + '-exact' for m in untextured)}")
    return job


JOB_SUFFIXES = {".json": "JSON", ".toml": "TOML"}  # by the file's suffix, in any case (job.TOML is TOML)


def load_job_file(path):
    """Values from a .json or .toml job file (at most files.METADATA_LIMIT bytes)."""
    from . import files
    kind = JOB_SUFFIXES.get(os.path.splitext(path)[1].lower())
    if kind is None:
        raise JobError(f"job file '{path}': expected a name ending in {' or '.join(JOB_SUFFIXES)} "
                       f"(its suffix says how it is parsed)")
    try:
        data = files.read_bounded(path, files.METADATA_LIMIT, "job file")
    except files.FileTooLarge as exc:
        raise JobError(str(exc)) from None
    except OSError as exc:
        raise JobError(f"job file '{path}' cannot be read: {exc.strerror or exc}") from None
    try:
        if kind == "TOML":
            import tomllib
            values = tomllib.loads(data.decode())
        else:
            values = json.loads(data)
    except (ValueError, UnicodeDecodeError, RecursionError) as exc:
        detail = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise JobError(f"job file '{path}' is not valid {kind}: {detail}") from None
    if not isinstance(values, dict):
        raise JobError(f"job file '{path}': expected a table of keys")
    return values
