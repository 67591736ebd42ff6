"""The Blender side of oss-compare: builds the scene once and renders a list
of (engine, model, frame) images, each to a temporary file renamed when
complete. Protocol on stdout, one line each: `OSS_START {...}` before an image
and `OSS_IMAGE {...}` after it (seconds, peak memory, status).

  blender -b --factory-startup --python-exit-code 1 --python worker.py -- PLAN.json
"""

import json
import math
import os
import resource
import sys
import time
import traceback

import bpy

EEVEE, CYCLES = "BLENDER_EEVEE", "CYCLES"
ENGINE_IDS = {"eevee": EEVEE, "cycles": CYCLES}


def _emit(tag, **data):
    print(f"{tag} {json.dumps(data)}", flush=True)


def _peak_rss_mb():
    """The Blender process's peak resident memory so far (Linux: ru_maxrss in KiB)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


class Materials:
    """The comparison set for one preset; each material is made once."""

    def __init__(self, native, preset, light, mm_per_unit, light_radius):
        self.native, self.preset, self.light = native, preset, light
        self.mm_per_unit, self.light_radius = mm_per_unit, light_radius
        self.optics = native.Material(preset)
        self.cache = {}

    def get(self, model):
        if model not in self.cache:
            self.cache[model] = getattr(self, "_" + model.replace("-", "_"))() if model in (
                "principled", "principled-sss", "groundtruth") else self._oss(model)
        return self.cache[model]

    def _oss(self, model):
        from oss_material import material as materials
        mat = materials.new_material(self.native, model, self.preset, self.light, name=f"cmp {model}")
        node = materials.find_node(mat)
        # L = light power / (4 pi R^2): the irradiance at the light's orbit, as
        # the physically based materials receive it there.
        node.inputs["L_per_W"].default_value = 1.0 / (4.0 * math.pi * self.light_radius ** 2)
        return mat

    def _albedo(self):
        return self.native.R_d_total(sigma_a=self.optics.sigma_a, sigma_s=self.optics.sigma_s, eta=self.optics.eta)

    def _principled(self, sss=False):
        mat = bpy.data.materials.new("cmp principled" + ("-sss" if sss else ""))
        mat.use_nodes = True
        bsdf = mat.node_tree.nodes["Principled BSDF"]
        albedo = self._albedo()
        bsdf.inputs["Base Color"].default_value = (*albedo, 1.0)
        bsdf.inputs["Roughness"].default_value = self.optics.alpha_x
        bsdf.inputs["IOR"].default_value = self.optics.eta
        if sss:
            c = self.native.dipole_constants(sigma_a=self.optics.sigma_a, sigma_s=self.optics.sigma_s,
                                             eta=self.optics.eta)
            # Mean free path 1/sigma_tr (mm) in scene units.
            radius = [1.0 / max(s, 1e-6) / self.mm_per_unit for s in c["sigma_tr"]]
            bsdf.inputs["Subsurface"].default_value = 1.0
            bsdf.inputs["Subsurface Radius"].default_value = radius
            bsdf.inputs["Subsurface Color"].default_value = (*albedo, 1.0)
            bsdf.subsurface_method = "RANDOM_WALK"
        return mat

    def _principled_sss(self):
        return self._principled(sss=True)

    def _groundtruth(self):
        """The exact medium: a smooth dielectric boundary of index eta around a
        volume with sigma_a and sigma_s (reduced, isotropic), per scene unit."""
        mat = bpy.data.materials.new("cmp groundtruth")
        mat.use_nodes = True
        t = mat.node_tree
        t.nodes.clear()
        out = t.nodes.new("ShaderNodeOutputMaterial")
        glass = t.nodes.new("ShaderNodeBsdfGlass")
        glass.distribution = "SHARP"
        glass.inputs["IOR"].default_value = self.optics.eta
        glass.inputs["Color"].default_value = (1.0, 1.0, 1.0, 1.0)
        t.links.new(glass.outputs[0], out.inputs["Surface"])
        sa = [x * self.mm_per_unit for x in self.optics.sigma_a]
        ss = [x * self.mm_per_unit for x in self.optics.sigma_s]
        add = t.nodes.new("ShaderNodeAddShader")
        # Cycles: Volume Scatter has sigma_s = density * color; Volume
        # Absorption has sigma_a = density * (1 - color).
        scatter = t.nodes.new("ShaderNodeVolumeScatter")
        ds = max(max(ss), 1e-9)
        scatter.inputs["Density"].default_value = ds
        scatter.inputs["Color"].default_value = (*[s / ds for s in ss], 1.0)
        scatter.inputs["Anisotropy"].default_value = 0.0
        absorb = t.nodes.new("ShaderNodeVolumeAbsorption")
        da = max(max(sa), 1e-9)
        absorb.inputs["Density"].default_value = da
        absorb.inputs["Color"].default_value = (*[1.0 - a / da for a in sa], 1.0)
        t.links.new(absorb.outputs[0], add.inputs[0])
        t.links.new(scatter.outputs[0], add.inputs[1])
        t.links.new(add.outputs[0], out.inputs["Volume"])
        return mat


def _configure(scene, engine, model, plan):
    scene.render.engine = engine
    if engine == CYCLES:
        c = scene.cycles
        c.use_denoising = False
        c.device = "CPU"
        if model == "groundtruth":
            c.samples = plan["groundtruth_samples"]
            c.max_bounces = c.volume_bounces = c.transmission_bounces = 1024
            c.transparent_max_bounces, c.glossy_bounces, c.diffuse_bounces = 8, 64, 8
        else:
            c.samples = plan["samples"]
            c.max_bounces, c.diffuse_bounces, c.glossy_bounces = 8, 2, 2
            c.transmission_bounces, c.volume_bounces = 2, 0
    else:
        scene.eevee.taa_render_samples = plan["samples"]


def _render(scene, path):
    tmp = f"{path}.tmp{os.getpid()}.exr"
    scene.render.filepath = tmp
    scene.render.use_file_extension = False
    t0 = time.perf_counter()
    bpy.ops.render.render(write_still=True)
    seconds = time.perf_counter() - t0
    if not os.path.exists(tmp):
        raise RuntimeError(f"Blender wrote no image for {path}")
    os.replace(tmp, path)
    return seconds


def main():
    plan = json.load(open(sys.argv[sys.argv.index("--") + 1]))
    sys.path[:0] = [plan["addon_dir"], plan["scenes_dir"]]
    import character
    import oss_material
    from oss_material.native import load
    native = load()
    oss_material.register()
    variant = "white" if plan["scene"] == "character-white" else "skin"
    objs = character.build(variant=variant, resolution=tuple(plan["resolution"]))
    scene = objs["scene"]
    scene.camera = objs["closeup"] if plan["camera"] == "closeup" else objs["camera"]
    r = scene.render
    r.image_settings.file_format = "OPEN_EXR"
    r.image_settings.color_mode = "RGBA"
    r.image_settings.color_depth = "32"
    r.image_settings.exr_codec = "ZIP"
    mats = Materials(native, plan["preset"] or objs["preset"], objs["light"], character.MM_PER_UNIT,
                     character.LIGHT_RADIUS)
    character_obj = objs["character"]
    character_obj.data.materials.clear()
    character_obj.data.materials.append(None)
    warmed = set()
    for engine_name, model, frame, path in plan["images"]:
        engine = ENGINE_IDS[engine_name]
        _emit("OSS_START", engine=engine_name, model=model, frame=frame)
        try:
            character_obj.material_slots[0].material = mats.get(model)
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
            seconds = _render(scene, path)
            _emit("OSS_IMAGE", engine=engine_name, model=model, frame=frame, status="ok", seconds=seconds,
                  compile_seconds=compile_s, peak_mb=_peak_rss_mb(), path=path)
        except Exception as exc:  # one failed image is reported; the rest go on
            _emit("OSS_IMAGE", engine=engine_name, model=model, frame=frame, status="failed",
                  error=f"{type(exc).__name__}: {str(exc).strip()}", trace=traceback.format_exc(limit=3))
    oss_material.unregister()


if __name__ == "__main__":
    main()
