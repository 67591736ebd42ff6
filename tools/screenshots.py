"""The README's screenshots (`make screenshots`): Blender with a window (under
Xvfb), the add-on enabled, a ball with the skin preset, then
bpy.ops.screen.screenshot_area of
  docs/ui_panel.png          the OSS Material panel (Properties > Material)
  docs/ui_node.png           the OSS group node in the Shader Editor
  docs/ui_asset_browser.png  the OSS asset library in the Asset Browser
each scaled to at most --width pixels (small PNGs).

    PYTHONPATH=python-addon:BUILD/plugin xvfb-run -a -s "-screen 0 1600x1000x24" blender --factory-startup \\
        --python-use-system-env -p 0 0 1600 1000 --python tools/screenshots.py -- --assets BUILD/assets --out docs
"""

import argparse
import os
import sys
import traceback

import bpy

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "python-addon"))

import oss_material  # noqa: E402
from oss_material import assets, compat, material as materials  # noqa: E402


def _args():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    ap = argparse.ArgumentParser(prog="screenshots.py", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--assets", required=True, help="the asset library folder (make assets)")
    ap.add_argument("--out", required=True, help="where the PNGs go (docs/)")
    ap.add_argument("--width", type=int, default=900, help="largest width of a PNG (default 900)")
    return ap.parse_args(argv)


ARGS = _args()


def _finish(code):
    sys.stdout.flush()
    os._exit(code)  # a windowed 4.x does not quit from wm.quit_blender in a startup script


def _scene():
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj)
    bpy.ops.mesh.primitive_uv_sphere_add(segments=48, ring_count=24, radius=1.0, location=(0.0, 0.0, 1.0))
    ball = bpy.context.object
    ball.name = "Ball"
    bpy.ops.object.shade_smooth()
    light = bpy.data.objects.new("Key", bpy.data.lights.new("Key", "POINT"))
    light.data.energy = 800.0
    light.location = (2.0, -2.0, 3.0)
    bpy.context.scene.collection.objects.link(light)
    bpy.context.scene.unit_settings.length_unit = "MILLIMETERS"  # the mean free path in mm
    bpy.context.view_layer.objects.active = ball
    ball.select_set(True)
    assert bpy.ops.oss.assign_material(model="oss", preset="skin1", mode="scene") == {"FINISHED"}
    return ball


def _areas():
    screen = bpy.context.window.screen
    return bpy.context.window, sorted(screen.areas, key=lambda a: -a.width * a.height)


def _shoot(window, area, name):
    path = os.path.join(ARGS.out, name)
    with bpy.context.temp_override(window=window, area=area, region=area.regions[-1]):
        bpy.ops.screen.screenshot_area(filepath=path)
    _shrink(path)
    print(f"screenshots: {path} ({os.path.getsize(path) // 1024} KiB)", flush=True)


def _show(area, editor, ui_type):
    """Turns `area` into another editor (`editor` an Area.type, `ui_type` its Area.ui_type)."""
    area.type = editor
    area.ui_type = ui_type


def _shrink(path):
    """Scales the PNG down to ARGS.width (OpenImageIO, Debian's python3-openimageio)."""
    import OpenImageIO as oiio
    buf = oiio.ImageBuf(path)
    spec = buf.spec()
    if spec.width > ARGS.width:
        h = round(spec.height * ARGS.width / spec.width)
        small = oiio.ImageBufAlgo.resize(buf, roi=oiio.ROI(0, ARGS.width, 0, h, 0, 1, 0, spec.nchannels))
        small.write(path, "uint8")


STEPS = []


def step(func):
    STEPS.append(func)
    return func


STATE = {}


def shot(name, then=None, delay=None):
    """Adds the step that writes the screenshot `name` of the big area, then
    turns that area into the editor `then` ((Area.type, Area.ui_type)) where
    given, and waits `delay` seconds."""
    def shoot():
        _shoot(STATE["window"], STATE["big"], name)
        if then is not None:
            _show(STATE["big"], *then)
        return delay
    return step(shoot)


@step
def fresh():
    # Reading the startup file again closes the splash screen.
    bpy.context.preferences.view.show_splash = False
    bpy.ops.wm.read_homefile()
    return 1.0


def _hide_other_material_panels():
    """Only the material slots and the OSS panel in the material tab (the
    screenshot's subject): Blender's other material panels are unregistered
    in this session."""
    for cls in list(bpy.types.Panel.__subclasses__()):
        if getattr(cls, "bl_context", "") == "material" and cls.__name__ != "OSS_PT_material" \
                and not cls.__name__.endswith("_PT_context_material"):
            try:
                bpy.utils.unregister_class(cls)
            except RuntimeError:
                pass


@step
def prepare():
    oss_material.register()
    assets.register_library(ARGS.assets)
    STATE["ball"] = _scene()
    window, areas = _areas()
    big = areas[0]  # the 3D viewport of the default layout
    with bpy.context.temp_override(window=window, area=big):
        bpy.ops.screen.area_split(direction="VERTICAL", factor=0.42)
    left = min((a for a in window.screen.areas if a.type == big.type), key=lambda a: a.x)
    STATE["window"], STATE["big"] = window, left
    left.type = "PROPERTIES"
    _hide_other_material_panels()
    return 1.0


@step
def panel():
    big = STATE["big"]
    big.spaces.active.context = "MATERIAL"
    big.tag_redraw()
    return 2.0


shot("ui_panel.png", then=("NODE_EDITOR", "ShaderNodeTree"), delay=1.5)


@step
def node():
    big = STATE["big"]
    mat = STATE["ball"].active_material
    node = materials.find_node(mat)
    for n in mat.node_tree.nodes:
        n.select = n == node
    mat.node_tree.nodes.active = node
    big.spaces.active.show_region_ui = False
    big.tag_redraw()
    return 1.0


def _in_editor():
    """An override for operators of the big area's editor (its main region)."""
    big = STATE["big"]
    region = next(r for r in big.regions if r.type == "WINDOW")
    return bpy.context.temp_override(window=STATE["window"], area=big, region=region)


@step
def node_frame():
    with _in_editor():
        bpy.ops.node.view_selected()
    STATE["big"].tag_redraw()
    return 1.0


@step
def node_zoom():
    with _in_editor():
        for _ in range(3):
            bpy.ops.view2d.zoom_in()
    STATE["big"].tag_redraw()
    return 1.5


shot("ui_node.png", then=("FILE_BROWSER", "ASSETS"), delay=1.0)


@step
def browser():
    compat.show_asset_library(STATE["big"].spaces.active, assets.LIBRARY_NAME)
    STATE["big"].tag_redraw()
    return 4.0  # previews load in a job


shot("ui_asset_browser.png")


def _run():
    try:
        delay = STEPS.pop(0)()
    except Exception:
        traceback.print_exc()
        _finish(1)
    if not STEPS:
        _finish(0)
    return delay if delay is not None else 0.5


os.makedirs(ARGS.out, exist_ok=True)
bpy.app.timers.register(_run, first_interval=2.0, persistent=True)  # survives read_homefile
