"""The Blender side of oss-compare: builds the scene once and renders a list
of (engine, model, frame) images, each to a temporary file whose bytes go
through the core's writer when complete (oss_compare.files.publish).
Protocol on stdout, one line each: `OSS_BAKE {...}` per mesh when the
thickness is baked (or kept), before the first image; `OSS_START {...}`
before an image and `OSS_IMAGE {...}` after it (seconds, peak memory, status).

  blender -b --factory-startup --python-exit-code 1 --python worker.py -- PLAN.json

It dies with oss-compare: the driver sets PR_SET_PDEATHSIG (SIGKILL) before
exec, and the watchdog below exits when the pipe from the driver closes or
the parent pid changes (a thread, so it acts between Blender's renders; the
signal acts inside one).
"""

import json
import os
import resource
import sys
import threading
import time
import traceback

import bpy

# The folder holding this package (compare/ in the source tree), for the
# imports of oss_compare: Blender runs this file by its path.
PACKAGES_DIR = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))



# oss_material.compat, bound by main() once the add-on is on sys.path.
compat = None


def _emit(tag, **data):
    print(f"{tag} {json.dumps(data)}", flush=True)


def _watchdog():
    """os._exit(137) when oss-compare is gone: EOF on the pipe it holds open
    (OSS_COMPARE_WATCH_FD), or a parent pid other than OSS_COMPARE_PARENT."""
    fd, parent = os.environ.get("OSS_COMPARE_WATCH_FD"), os.environ.get("OSS_COMPARE_PARENT")

    def watch_pipe():
        try:
            while os.read(int(fd), 1):
                pass
        except OSError:
            pass
        os._exit(137)

    def watch_pid():
        while os.getppid() == int(parent):
            time.sleep(0.5)
        os._exit(137)
    if fd:
        threading.Thread(target=watch_pipe, daemon=True, name="oss-watch-pipe").start()
    if parent:
        if os.getppid() != int(parent):
            os._exit(137)
        threading.Thread(target=watch_pid, daemon=True, name="oss-watch-pid").start()


def _peak_rss_mb():
    """The Blender process's peak resident memory so far (Linux: ru_maxrss in KiB)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def lights_after_transmission(model, plan):
    """Whether the lights are visible to rays after a transmission: for the
    models, and for a plain reference; the shadow-ray reference's lights
    enter the medium by its shadow rays only (row_materials.Materials._fresnel_shadows)."""
    return model != "groundtruth" or plan.get("reference", "shadow-rays") == "plain"


def plain_path_tracing(scene, mat):
    """Turns the ground truth `mat` into plain path tracing of the same
    medium: the boundary is the Glass for every ray (no shadow rays through
    it), and the lights are visible after a transmission, so that light
    enters the medium only by paths that leave it through the boundary and
    hit a light. Unbiased, with the bending at entry, but it finds a light
    only by chance: it needs lights of some size and many samples
    (docs/reference.md, (c))."""
    from oss_compare.row_materials import plain_boundary
    plain_boundary(mat)
    compat.set_lights_visible_to_transmission(scene, True)


def _configure(scene, engine, model, plan):
    scene.render.engine = engine
    compat.set_lights_visible_to_transmission(scene, lights_after_transmission(model, plan))
    if engine == compat.CYCLES:
        c = scene.cycles
        c.use_denoising = False
        c.device = "CPU"
        if model == "groundtruth":
            c.samples = plan["groundtruth_samples"]
            # Every sample in every pixel: adaptive sampling (on in the factory
            # settings, threshold 0.01) stops a pixel once its estimated noise
            # is below 1%, which left the reference's halves apart by that much
            # however many samples were asked for (measured: their SSIM 0.910
            # at 3072 samples and 0.912 at 16384).
            c.use_adaptive_sampling = False
            # Filter Glossy (1 in the factory settings) makes the smooth boundary
            # rough after the first scatter: a rough dielectric loses energy (an
            # albedo-1 medium in a white furnace returned 0.66 of it), and from
            # 4.x on Cycles counts a rough refraction as glossy, so the light
            # hidden from transmission (above) lit the medium twice, by the
            # shadow rays and by the refracted paths (2.7x brighter than 3.4).
            c.blur_glossy = 0.0
            # No clamp: Clamp Indirect (10 in the factory settings) cut every
            # path through the medium whose sample exceeds 10, so the
            # reference was biased dark exactly where the medium is brightest
            # (plain path tracing of a test sphere gave 0.24x the unclamped
            # mean); Clamp Direct is 0 in the factory settings and stays so.
            c.sample_clamp_direct = c.sample_clamp_indirect = 0.0
            c.max_bounces = c.volume_bounces = c.transmission_bounces = 1024
            c.transparent_max_bounces, c.glossy_bounces, c.diffuse_bounces = 8, 64, 8
        else:
            c.samples = plan["samples"]
            c.max_bounces, c.diffuse_bounces, c.glossy_bounces = 8, 2, 2
            c.transmission_bounces, c.volume_bounces = 2, 0
    else:
        scene.eevee.taa_render_samples = plan["samples"]
        # The same image (a uniform world's cubemap is uniform), without
        # EEVEE 3.x-4.1's 2 s world bake in every frame's time.
        compat.eevee_uniform_world_probe(scene)


def reference_problems(scene):
    """What keeps Cycles' settings from rendering the reference unbiased, one
    line each (empty when none): a clamp, adaptive sampling or Filter Glossy
    (_configure's reasons)."""
    c = scene.cycles
    problems = [f"{name} is {getattr(c, name)}, expected 0 (a clamp biases the reference dark)"
                for name in ("sample_clamp_direct", "sample_clamp_indirect") if getattr(c, name) != 0.0]
    if c.use_adaptive_sampling:
        problems.append("use_adaptive_sampling is on, expected off (it stops pixels at 1% noise)")
    if c.blur_glossy != 0.0:
        problems.append(f"blur_glossy is {c.blur_glossy}, expected 0 (it roughens the smooth boundary)")
    return problems


def _render(scene, path):
    """Renders the image at path: Blender writes it to the staged temporary
    '.NAME.tmp-PID' (use_file_extension off: the file format of
    image_settings; never ending in .exr, and removed by files.clean_stale
    after a killed run), whose bytes go through the core's writer."""
    from oss_compare import files
    seconds = []

    def render(tmp):
        scene.render.filepath = tmp
        scene.render.use_file_extension = False
        t0 = time.perf_counter()
        bpy.ops.render.render(write_still=True)
        seconds.append(time.perf_counter() - t0)
        if not os.path.exists(tmp):
            raise RuntimeError(f"Blender wrote no image for {path}")
    files.publish(path, render)
    return seconds[0]


def _render_groundtruth(scene, path, samples):
    """Two renders of samples/2 with different seeds, averaged; the halves stay
    beside it so that the report can measure the residual noise."""
    import numpy as np
    import OpenImageIO as oiio
    from oss_compare import files
    from oss_compare.job import halves_paths
    problems = reference_problems(scene)
    if problems:
        raise RuntimeError("the reference's Cycles settings: " + "; ".join(problems))
    halves = halves_paths(path)
    os.makedirs(os.path.dirname(halves[0]), exist_ok=True)
    scene.cycles.samples = max(1, samples // 2)
    seconds = 0.0
    pixels = []
    for seed, half in zip((1, 2), halves):
        scene.cycles.seed = seed
        seconds += _render(scene, half)
        pixels.append(np.asarray(oiio.ImageBuf(half).get_pixels(oiio.FLOAT)))
    mean = 0.5 * (pixels[0] + pixels[1])
    spec = oiio.ImageSpec(mean.shape[1], mean.shape[0], mean.shape[2], oiio.FLOAT)
    spec.attribute("compression", "zip")
    buf = oiio.ImageBuf(spec)
    buf.set_pixels(oiio.ROI(), mean.astype(np.float32))

    def write(tmp):
        if not buf.write(tmp, fileformat="openexr"):
            raise RuntimeError(f"cannot write {path}: {buf.geterror()}")
    files.publish(path, write)
    return seconds


class SceneError(Exception):
    pass


def _load_scene(plan, character):
    """The scripted character, a classic scene (scenes/classic.py: bunny,
    dragon, head), or a user's .blend (its meshes, camera and first point
    light; frames must lie in its range)."""
    if plan["scene"].endswith(".blend"):
        name = os.path.basename(plan["scene"])
        try:
            bpy.ops.wm.open_mainfile(filepath=plan["scene"])
        except RuntimeError as exc:  # not a .blend, truncated, or from a newer Blender
            first = next((ln.strip() for ln in str(exc).splitlines() if ln.strip()), "")
            raise SceneError(f"scene '{name}' cannot be opened by Blender: {first}") from None
        scene = bpy.context.scene
        if scene.camera is None:
            raise SceneError(f"scene '{name}' has no camera")
        lights = [o for o in scene.objects if o.type == "LIGHT" and o.data.type == "POINT"]
        if not lights:
            raise SceneError(f"scene '{name}' has no point light")
        meshes = [o for o in scene.objects if o.type == "MESH"]
        if not meshes:
            raise SceneError(f"scene '{name}' has no mesh")
        outside = [f for f in plan["frames"] if not scene.frame_start <= f <= scene.frame_end]
        if outside:
            raise SceneError(f"frame {outside[0]} is outside the scene '{name}' "
                             f"(frames {scene.frame_start}-{scene.frame_end})")
        light = lights[0]
        radius = (light.matrix_world.translation - meshes[0].matrix_world.translation).length or 1.0
        scene.render.resolution_x, scene.render.resolution_y = plan["resolution"]
        scene.render.resolution_percentage = 100
        scene.render.film_transparent = True
        return {"scene": scene, "meshes": meshes, "light": light, "preset": "skin1", "light_radius": radius}
    from oss_compare.job import CLASSIC_SCENES
    if plan["scene"] in CLASSIC_SCENES:
        try:
            import classic  # scenes/, on sys.path (main)
        except ImportError as exc:  # an installation without the classic scenes' scripts
            raise SceneError(f"scene '{plan['scene']}': {exc} (expected scenes/classic.py in "
                             f"{plan.get('scenes_dir', 'the scenes folder')})") from None
        from classic_meshes import MeshError
        try:
            objs = classic.build(plan["scene"], resolution=tuple(plan["resolution"]))
        except MeshError as exc:  # a mesh package that `make deps` did not install
            raise SceneError(f"scene '{plan['scene']}': {exc}") from None
        # Built in metres, as the character (below).
        units = objs["scene"].unit_settings
        units.system, units.scale_length = "METRIC", classic.MM_PER_UNIT / 1000.0
        return objs
    variant = "white" if plan["scene"] == "character-white" else "skin"
    objs = character.build(variant=variant, resolution=tuple(plan["resolution"]))
    objs["scene"].camera = objs["closeup"] if plan["camera"] == "closeup" else objs["camera"]
    # Built in metres: unit scale 1 m, so the materials' driven mm_per_unit
    # (1000 x scale_length, material.bind_units) is character.MM_PER_UNIT.
    units = objs["scene"].unit_settings
    units.system, units.scale_length = "METRIC", character.MM_PER_UNIT / 1000.0
    return objs | {"meshes": [objs["character"]], "light_radius": character.LIGHT_RADIUS}


def _attribute_stats(mesh, name):
    """(min, mean, max) of the first channel of an existing attribute, or None."""
    import numpy as np
    attr = mesh.attributes[name]
    if attr.data_type in ("FLOAT_COLOR", "BYTE_COLOR"):
        values = np.empty(4 * len(attr.data), dtype=np.float32)
        attr.data.foreach_get("color", values)
        values = values[0::4]
    elif attr.data_type == "FLOAT":
        values = np.empty(len(attr.data), dtype=np.float32)
        attr.data.foreach_get("value", values)
    else:
        return None
    return (float(values.min()), float(values.mean()), float(values.max())) if values.size else None


def bake_thickness(meshes, engine, mm_per_unit):
    """The thickness bake of every mesh that gets an OSS material, once per
    process, before the first image: oss_material.thickness.bake_thickness
    with its defaults (cone, rays, seed) at render subdivision. A mesh that
    already has the attribute (a user's .blend) keeps it. One OSS_BAKE line
    per mesh; a bake that fails is reported and the mesh renders without it
    (opaque to shadow rays)."""
    from oss_material import thickness
    from oss_material.material import OssError
    done = set()
    for obj in meshes:
        if obj.data.name in done:  # a mesh shared by several objects: once
            continue
        done.add(obj.data.name)
        rec = {"engine": engine, "object": obj.name, "attribute": thickness.DEFAULT_ATTRIBUTE,
               "mm_per_unit": mm_per_unit}
        if thickness.DEFAULT_ATTRIBUTE in obj.data.attributes:
            stats = _attribute_stats(obj.data, thickness.DEFAULT_ATTRIBUTE)
            rec |= {"status": "kept", "seconds": 0.0, "vertices": len(obj.data.vertices)}
            if stats:
                rec |= dict(zip(("min", "mean", "max"), stats))
        else:
            try:
                r = thickness.bake_thickness(obj)
            except OssError as exc:
                _emit("OSS_BAKE", **rec, status="failed", error=str(exc))
                continue
            rec |= {"status": "baked", "seconds": r.seconds, "vertices": r.vertices, "triangles": r.triangles,
                    "rays": r.rays, "min": r.min, "mean": r.mean, "max": r.max}
        _emit("OSS_BAKE", **rec)


CAPTURE = "capture"  # the fit's data of a frame (oss_compare.capture), not an image


def _reads_thickness(native, model):
    """Whether rendering `model` (or capturing the fit's data) reads the bake."""
    base = model.removesuffix("-fitted")
    return model == CAPTURE or (base in native.MODELS and native.reads_thickness(base, "scene"))


def _regions(scene, objs, character):
    """(spheres, object, its matrix at the first frame) of the per-region
    metrics: the character's face and hands, a classic scene's regions (its
    ears, nose, the dragon's head and tail); none for a user's .blend."""
    if "character" in objs:
        spheres, obj = character.REGIONS, objs["character"]
    elif objs.get("regions"):
        spheres, obj = objs["regions"], objs["meshes"][0]
    else:
        return ((), None, None)
    frame = scene.frame_current
    scene.frame_set(scene.frame_start)
    rest = obj.matrix_world.copy()
    scene.frame_set(frame)
    return (spheres, obj, rest)


def _capture(scene, targets, path, frame, regions, engine_name, key_light):
    from oss_material import lights
    from oss_compare import capture
    _emit("OSS_START", engine=engine_name, model=CAPTURE, frame=frame)
    t0 = time.perf_counter()
    try:
        folder = os.path.join(os.path.dirname(path), f".inputs-{frame:04d}-{os.getpid()}")
        os.makedirs(folder, exist_ok=True)
        try:
            spheres, obj, rest = regions
            info = capture.capture(scene, targets, lights.scene_lights(scene), path, folder, frame, spheres, obj,
                                   rest, key_light)
        finally:
            import shutil
            shutil.rmtree(folder, ignore_errors=True)
        _emit("OSS_IMAGE", engine=engine_name, model=CAPTURE, frame=frame, status="ok",
              seconds=time.perf_counter() - t0, compile_seconds=None, peak_mb=_peak_rss_mb(), path=path, **info)
    except Exception as exc:  # reported like a failed image; the rest go on
        _emit("OSS_IMAGE", engine=engine_name, model=CAPTURE, frame=frame, status="failed",
              error=f"{type(exc).__name__}: {str(exc).strip()}", trace=traceback.format_exc(limit=3))


def _choose_eevee_graph(native, mat):
    """An add-on material picks its EEVEE graph for the meshes it is now on
    and their bake, as the add-on's assign operator does
    (oss_material.eevee_graph; its render_pre handler would too, but only
    where it sees the change)."""
    from oss_material import eevee_graph
    from oss_material.material import find_node
    if find_node(mat) is not None:
        eevee_graph.refresh_eevee_graph(native, mat)


def main():
    _watchdog()
    plan = json.load(open(sys.argv[sys.argv.index("--") + 1]))
    sys.path[:0] = [PACKAGES_DIR, plan["addon_dir"], plan["scenes_dir"]]
    import character
    import oss_material
    from oss_material.native import load
    global compat
    from oss_material import compat
    native = load()
    _emit("OSS_SETUP", blender=compat.blender_name(), settings=compat.reference_settings())
    oss_material.register()
    try:
        objs = _load_scene(plan, character)
    except SceneError as exc:
        _emit("OSS_ERROR", error=str(exc))
        sys.stdout.flush()
        os._exit(3)
    scene = objs["scene"]
    r = scene.render
    compat.set_exr(r.image_settings)
    r.image_settings.color_mode = "RGBA"
    from oss_compare.row_materials import Materials
    mats = Materials(native, plan["preset"] or objs["preset"], objs["light"], character.MM_PER_UNIT,
                     objs["light_radius"], plan["texture"], plan.get("preset_file_materials"),
                     plan.get("reference", "shadow-rays"))
    targets = objs["meshes"]
    for obj in targets:
        obj.data.materials.clear()
        obj.data.materials.append(None)
    # The bake, where a scene-lit model of the plan reads it (the core says
    # which: OSS and the scaled BSSRDF); the -exact models render thickness 0.
    if any(_reads_thickness(native, model) for _, model, _, _ in plan["images"]):
        bake_thickness(targets, plan["images"][0][0], 1000.0 * scene.unit_settings.scale_length)
    regions = _regions(scene, objs, character)
    warmed, graphs_chosen = set(), set()
    for engine_name, model, frame, path in plan["images"]:
        engine = compat.ENGINES[engine_name]
        _emit("OSS_START", engine=engine_name, model=model, frame=frame)
        # Fault injection for the tests: Blender dies inside this image.
        if os.environ.get("OSS_COMPARE_CRASH_IN") == f"{model}:{engine_name}:{frame}":
            os.abort()
        # And for the kill test: slow images, MODEL:ENGINE:FRAME:SECONDS (FRAME * for
        # every frame), that sleep before they render.
        slow = os.environ.get("OSS_COMPARE_SLOW_IN", "").split(":")
        if len(slow) == 4 and slow[:2] == [model, engine_name] and slow[2] in ("*", str(frame)):
            time.sleep(float(slow[3]))
        if model == CAPTURE:
            _capture(scene, targets, path, frame, regions, engine_name, (objs["light"], mats.exact_L_per_W()))
            continue
        try:
            mat = mats.get(model)
            for obj in targets:
                obj.material_slots[0].material = mat
            if mat.name not in graphs_chosen:
                _choose_eevee_graph(native, mat)
                graphs_chosen.add(mat.name)
            _configure(scene, engine, model, plan)
            compile_s = None
            if (engine, model) not in warmed:
                # Shader compilation (EEVEE) and scene sync happen on the first
                # render of a material: time them on a tiny render, apart.
                size = (r.resolution_x, r.resolution_y, r.resolution_percentage)
                r.resolution_x, r.resolution_y, r.resolution_percentage = 32, 18, 100
                scene.frame_set(frame)
                t0 = time.perf_counter()
                bpy.ops.render.render(write_still=False)
                compile_s = time.perf_counter() - t0
                r.resolution_x, r.resolution_y, r.resolution_percentage = size
                warmed.add((engine, model))
            scene.frame_set(frame)
            if model == "groundtruth":
                seconds = _render_groundtruth(scene, path, plan["groundtruth_samples"])
            else:
                if os.environ.get("OSS_COMPARE_STEADY") == "1":
                    # bench/compare_timing.py --steady: one untimed render of
                    # the same frame first, so the timed one finds what the
                    # engine keeps between frames (EEVEE Next's shadow maps
                    # and caches, invalidated by the material change) as a
                    # game's next frame would.
                    bpy.ops.render.render(write_still=False)
                seconds = _render(scene, path)

            _emit("OSS_IMAGE", engine=engine_name, model=model, frame=frame, status="ok", seconds=seconds,
                  compile_seconds=compile_s, peak_mb=_peak_rss_mb(), path=path)
        except Exception as exc:  # one failed image is reported; the rest go on
            _emit("OSS_IMAGE", engine=engine_name, model=model, frame=frame, status="failed",
                  error=f"{type(exc).__name__}: {str(exc).strip()}", trace=traceback.format_exc(limit=3))
    oss_material.unregister()


if __name__ == "__main__":
    main()
