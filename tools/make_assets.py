"""Builds the OSS asset library (`make assets`): one material asset per
measured preset (oss.presets()) and model (oss.MODELS), plus one per fitted
preset file presets/fitted/*.json (read by the module's load_preset_file),
each marked, cataloged (OSS/Skin, OSS/Food, ...: blender_assets.cats.txt),
tagged, with a preview rendered in EEVEE on a shader ball.

    PYTHONPATH=python-addon:BUILD/plugin blender -b --factory-startup --python-use-system-env \\
        --python-exit-code 1 --python tools/make_assets.py -- --out BUILD/assets [--size 128] [--samples 16]

Writes OUT/oss_material_assets.blend and OUT/blender_assets.cats.txt (the
folder is the asset library: Preferences > File Paths > Asset Libraries, or
the panel's Register OSS Asset Library once the add-on carries it). The
library's materials hold no drivers; the add-on binds them where they land
(oss_material/assets.py)."""

import argparse
import glob
import math
import os
import sys
import tempfile
import time

import bpy

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "python-addon"))

import oss_material  # noqa: E402
from oss_material import assets, compat, material as materials, operators, thickness  # noqa: E402
from oss_material.native import load  # noqa: E402
from oss_material.nodes import group as groups  # noqa: E402


def _args():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    ap = argparse.ArgumentParser(prog="make_assets.py", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", required=True, help="the library's folder (created)")
    ap.add_argument("--size", type=int, default=128, help="preview size in pixels (default 128)")
    ap.add_argument("--samples", type=int, default=16, help="EEVEE samples per preview (default 16)")
    ap.add_argument("--fitted", default=os.path.join(ROOT, "presets", "fitted"),
                    help="folder of fitted preset files *.json (default presets/fitted; missing: none)")
    ap.add_argument("--presets", default="",
                    help="comma-separated presets (default: the calibrated ones, not their -paper twins)")
    ap.add_argument("--renders", default="", help="keep the preview renders (PNG) in this folder")
    args = ap.parse_args(argv)
    if not 16 <= args.size <= 512:
        ap.error(f"--size {args.size}: expected 16 <= size <= 512")
    if not 1 <= args.samples <= 256:
        ap.error(f"--samples {args.samples}: expected 1 <= samples <= 256")
    return args


def shader_ball(size, samples):
    """A shader-ball scene: a 5 cm ball (scene unit 1 m, so 1000 mm per unit)
    on a pedestal, lit by a warm key, a cool rim and a grey world; EEVEE."""
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    bpy.ops.mesh.primitive_uv_sphere_add(segments=64, ring_count=32, radius=0.05, location=(0.0, 0.0, 0.06))
    ball = bpy.context.object
    ball.name = "Ball"
    bpy.ops.object.shade_smooth()
    bpy.ops.mesh.primitive_cylinder_add(vertices=48, radius=0.03, depth=0.02, location=(0.0, 0.0, 0.0))
    base = bpy.context.object
    base.name = "Pedestal"
    grey = bpy.data.materials.new("Pedestal")
    grey.diffuse_color = (0.05, 0.05, 0.05, 1.0)
    compat.enable_nodes(grey)
    for node in grey.node_tree.nodes:
        if node.type == "BSDF_PRINCIPLED":
            node.inputs["Base Color"].default_value = (0.05, 0.05, 0.05, 1.0)
    base.data.materials.append(grey)
    for name, kind, energy, color, loc in (("Key", "POINT", 6.0, (1.0, 0.95, 0.9), (0.12, -0.14, 0.2)),
                                           ("Rim", "POINT", 4.0, (0.8, 0.9, 1.0), (-0.1, 0.12, 0.12))):
        data = bpy.data.lights.new(name, kind)
        data.energy, data.color = energy, color
        data.shadow_soft_size = 0.02
        obj = bpy.data.objects.new(name, data)
        obj.location = loc
        scene.collection.objects.link(obj)
    cam = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    cam.location = (0.0, -0.26, 0.11)
    cam.rotation_euler = (math.radians(79), 0.0, 0.0)
    cam.data.lens = 60
    scene.collection.objects.link(cam)
    scene.camera = cam
    scene.world = compat.new_world("World", (0.08, 0.08, 0.08))
    r = scene.render
    r.engine = compat.EEVEE
    r.resolution_x = r.resolution_y = size
    r.resolution_percentage = 100
    r.film_transparent = True
    r.image_settings.file_format = "PNG"
    r.image_settings.color_mode = "RGBA"
    scene.eevee.taa_render_samples = samples
    # A grey world's probe at its smallest: 2 s less a preview in EEVEE 3.x-4.1,
    # 0.9 s in EEVEE Next (a glossy metal within 5e-4 and 1.4% of the default).
    compat.eevee_uniform_world_probe(scene, exact=False)
    scene.unit_settings.scale_length = 1.0
    thickness.bake_thickness(ball, rays=16)
    return scene, ball


def render_preview(scene, path, size):
    """Renders the scene to `path` (PNG) and returns its pixels, RGBA floats in
    display space, bottom row first (as previews take them)."""
    scene.render.filepath = path
    bpy.ops.render.render(write_still=True)
    image = bpy.data.images.load(path)
    try:
        if tuple(image.size) != (size, size):
            raise RuntimeError(f"{path}: rendered {tuple(image.size)}, expected {size}x{size}")
        return list(image.pixels)
    finally:
        bpy.data.images.remove(image)


def set_preview(mat, pixels, size):
    preview = mat.preview_ensure()
    preview.image_size = (size, size)
    preview.image_pixels_float[:] = pixels
    # The small icon (lists, the material slots): every (size/32)th pixel.
    step = max(1, size // 32)
    icon = []
    n = size // step
    for y in range(n):
        for x in range(n):
            i = 4 * (y * step * size + x * step)
            icon.extend(pixels[i:i + 4])
    preview.icon_size = (n, n)
    preview.icon_pixels_float[:] = icon


def mark(mat, catalog, tags, description):
    mat.asset_mark()
    data = mat.asset_data
    data.catalog_id = assets.catalog_id(catalog)
    data.description = description
    data.author = "OSS Material (make assets)"
    for tag in tags:
        data.tags.new(tag, skip_if_exists=True)


def unbind(mat):
    """No drivers in the library (they would append its scene): the unit
    scale's value stays (1000 mm per unit), and the add-on binds the
    material where it lands (assets.UNBOUND)."""
    node = materials.find_node(mat)
    materials.unbind_light(mat, node)
    materials.unbind_units(mat, node)
    if mat.node_tree.animation_data is not None and not mat.node_tree.animation_data.drivers:
        mat.node_tree.animation_data_clear()
    try:
        materials.socket(node, "mm_per_unit").default_value = 1000.0
    except KeyError:
        pass
    mat[assets.UNBOUND] = 1


def main():
    args = _args()
    start = time.perf_counter()
    native = load()
    scene, ball = shader_ball(args.size, args.samples)
    oss_material.register()
    assets.unregister()  # its handlers would bind the library's materials again (they are marked UNBOUND)
    os.makedirs(args.out, exist_ok=True)
    wanted = [p for p in args.presets.split(",") if p]
    # By default the calibrated presets (a paper twin, "skin1-paper", is in
    # the node's menu; --presets names any preset).
    presets = [p for p in native.presets() if (p["name"] in wanted if wanted else p["paper"])]
    unknown = set(wanted) - {p["name"] for p in native.presets()}
    if unknown:
        sys.exit(f"make_assets: unknown presets {', '.join(sorted(unknown))}")
    fitted = sorted(glob.glob(os.path.join(args.fitted, "*.json"))) if os.path.isdir(args.fitted) else []
    made, catalogs = [], set()
    key = bpy.data.objects["Key"]
    with tempfile.TemporaryDirectory(prefix="oss-assets-") as tmp:
        if args.renders:
            os.makedirs(args.renders, exist_ok=True)
            tmp = args.renders
        jobs = []
        for p in presets:
            for model in native.MODELS:
                jobs.append((p, model, None))
        for path in fitted:
            jobs.append((None, None, path))
        for i, (p, model, path) in enumerate(jobs):
            t0 = time.perf_counter()
            if path is None:
                title = f"{p['name'].replace('_', ' ').capitalize()} ({groups.TITLES[model]})"
                mat = materials.new_material(native, model, p["name"], None, name=title, mode="scene", scene=scene)
                catalog = assets.catalog_of(p["name"])
                tags = dict.fromkeys(["OSS", groups.TITLES[model], p["name"], catalog.lower()])
                description = f"{p['description']}; the {groups.TITLES[model]} model " \
                              f"({groups.DESCRIPTIONS[model]}), scene lights"
            else:
                preset = native.load_preset_file(path)
                model, mode = preset.model, preset.mode
                name = preset.name or os.path.splitext(os.path.basename(path))[0]
                title = f"{name} ({groups.TITLES[model]}{', exact' if mode == 'exact' else ''}, fitted)"
                mat = materials.new_material(native, model, preset.base_preset or "", key if mode == "exact" else None,
                                             name=title, mode=mode, scene=scene)
                materials.set_values(materials.find_node(mat),
                                     operators.preset_values(native, model, preset.material, mode))
                mat["oss_preset_file"] = os.path.basename(path)
                catalog = assets.FITTED
                tags = dict.fromkeys(["OSS", groups.TITLES[model], "fitted", mode] +
                                     ([preset.base_preset] if preset.base_preset else []))
                description = f"Fitted preset file {os.path.basename(path)} ({groups.TITLES[model]}, {mode} mode)"
            ball.data.materials.clear()
            ball.data.materials.append(mat)
            pixels = render_preview(scene, os.path.join(tmp, f"{i:02d} {mat.name}.png"), args.size)
            set_preview(mat, pixels, args.size)
            mark(mat, catalog, tags, description)
            unbind(mat)
            made.append(mat)
            catalogs.add(catalog)
            print(f"make_assets: {mat.name}: {catalog}, preview {time.perf_counter() - t0:.1f} s", flush=True)
        ball.data.materials.clear()
    blend = os.path.join(args.out, assets.BLEND_NAME)
    tmp_blend = blend + ".tmp.blend"
    bpy.data.libraries.write(tmp_blend, set(made), fake_user=True, compress=True)
    os.replace(tmp_blend, blend)
    order = list(assets.CATALOGS) + [assets.FITTED, assets.OTHER]
    with open(os.path.join(args.out, assets.CATALOG_FILE), "w", encoding="utf-8") as f:
        f.write(assets.catalog_text([c for c in order if c in catalogs]))
    print(f"make_assets: {len(made)} assets ({len(presets)} presets x {len(native.MODELS)} models, "
          f"{len(fitted)} fitted) in {blend}, {time.perf_counter() - start:.1f} s with {compat.blender_name()}")
    assets.register()  # unregister() removes them
    oss_material.unregister()


if __name__ == "__main__":
    main()
