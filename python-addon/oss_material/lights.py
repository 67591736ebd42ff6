"""The scene's lights as the core sees them (oss.Light, with Blender's
falloff), their problems, and the skipping of unusable lights at render time.

Blender renders a light of negative power as negative light in both engines,
and EEVEE turns a NaN colour into NaN pixels (measured with 3.4). The core
skips such lights (core/include/oss/lights.h); while the add-on is enabled,
renders skip them too: a render_pre handler excludes them from the render
(hide_render) and render_post / render_cancel restore them, so the user's
scene is unchanged afterwards. The panel's Check names them."""

import bpy
from bpy.app.handlers import persistent

from . import compat

# Blender light type -> the core's; an area light counts as a point light at
# its centre (in Blender's own light loop, the scene-lit mode gets the real
# area light).
CORE_TYPES = {"POINT": "point", "SPOT": "spot", "SUN": "sun", "AREA": "point"}
HANDLERS = ("render_pre", "render_post", "render_cancel")


def _direction(obj):
    """The way a light shines: its object's -Z axis in world space."""
    z = obj.matrix_world.to_3x3().col[2]
    return (-z[0], -z[1], -z[2])


def core_light(native, obj):
    """The oss.Light of a Blender light object (world space), with this
    Blender's Cycles spot cone."""
    return native.Light(**light_kwargs(obj))


def light_kwargs(obj):
    """core_light's keyword arguments of oss.Light: plain numbers and tuples,
    so that they can be stored (oss_compare.capture) and the light rebuilt."""
    data = obj.data
    kwargs = dict(type=CORE_TYPES[data.type], position=tuple(obj.matrix_world.translation),
                  direction=_direction(obj), color=tuple(data.color), power=float(data.energy))
    if data.type == "SPOT":
        kwargs.update(spot_size=float(data.spot_size), spot_blend=float(data.spot_blend),
                      spot_cosine=compat.CYCLES_SPOT_COSINE)
    return kwargs


def scene_lights(scene):
    """The light objects a render of `scene` uses."""
    return [o for o in scene.objects if o.type == "LIGHT" and not o.hide_render]


def light_problems(native, scene):
    """[(light object, why it cannot be used)] for the scene's unusable lights."""
    out = []
    for obj in scene_lights(scene):
        problem = core_light(native, obj).problem(obj.name)
        if problem:
            out.append((obj, problem))
    return out


_hidden = []  # names of the lights the running render skips


@persistent
def _skip_unusable(scene, *_):
    from .native import load
    _restore(scene)
    for obj, problem in light_problems(load(), scene):
        print(f"OSS Material: skipping {problem}")
        obj.hide_render = True
        _hidden.append(obj.name)


@persistent
def _restore(scene, *_):
    while _hidden:
        obj = bpy.data.objects.get(_hidden.pop())
        if obj is not None:
            obj.hide_render = False


_FUNCS = {"render_pre": _skip_unusable, "render_post": _restore, "render_cancel": _restore}


def register():
    for name in HANDLERS:
        handlers = getattr(bpy.app.handlers, name)
        if _FUNCS[name] not in handlers:
            handlers.append(_FUNCS[name])


def unregister():
    for name in reversed(HANDLERS):
        handlers = getattr(bpy.app.handlers, name)
        if _FUNCS[name] in handlers:
            handlers.remove(_FUNCS[name])
