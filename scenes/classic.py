"""The classic subsurface scenes (README.md), built by script inside Blender
from the npm meshes (classic_meshes): the Stanford bunny, the Stanford
dragon and a life-size head, each with a key point light orbiting it once
over the animation, a rim light, a back light behind its thin parts, a grey
studio world and one camera.

Scale: 1 scene unit = 1 m, so the materials use 1000 mm per scene unit
(character.MM_PER_UNIT). The mesh is scaled into the mesh data (the object
keeps the identity transform) and stands on z = 0, centred on the z axis.

Directions: an azimuth is measured in degrees about +z from +x (atan2(y,
x)); the meshes face -x (bunny, dragon) or -y (head) after their y-up to
z-up turn. The key light starts KEY_START degrees counter-clockwise (seen
from above) from the camera's azimuth, so frame 1 is lit from the front and
the right; back-lit frames are those whose key light lies behind the object
seen from the camera (build()["backlit"]).
"""

import math
from collections import namedtuple

import bpy
import mathutils
import numpy as np

import classic_meshes

MM_PER_UNIT = 1000.0   # scene units are metres (character.MM_PER_UNIT)
FRAMES = 120
KEY_START = 45.0       # degrees from the camera's azimuth at frame 1
FILL = 0.85            # the framed part's larger extent over the frame's
WORLD_GREY = 0.05      # the studio world's radiance; its irradiance pi * 0.05 = 0.16 W/m^2 is a sixth of the key's
KEY_E = 1.0            # W/m^2: the key light's irradiance at its orbit's radius (as the character's)
RIM_E = 0.5            # W/m^2 at the pivot
BACK_E = 1.0           # W/m^2 at the thin parts
RIM_AZIMUTH = -135.0   # degrees from the camera's: behind, on the side opposite the key's start
RIM_ELEVATION = 45.0

# Points are in the package's units after the y-up to z-up turn (x, -z, y).
# `size` is (what, metres): the bounding box's height or length, or the
# chin-to-crown height from `chin_z` (the head's sagittal profile turns under
# the jaw at z = -0.6 units); `subdivision`: Catmull-Clark levels (the
# bunny's 3,674 triangles are faceted). `pivot`: the centre of the key's
# orbit and of the rim light. The camera looks from `camera_azimuth` and
# `camera_elevation` (degrees) about the pivot; the framed part (vertices
# above `frame_z_min`, or all) fills FILL of the frame. The key orbits at
# `key_radius` m, `key_elevation` degrees up. `back`:
# (distance m, turn degrees, rise m) of the back light from `thin`, the
# centre of the thin parts: level, away from the camera (its azimuth + 180
# degrees + turn), raised by rise. `regions` (name, centre, radius) are the
# per-region metrics' spheres, measured on the meshes of classic_meshes.
Spec = namedtuple("Spec", "mesh preset size chin_z subdivision pivot camera_azimuth camera_elevation lens "
                          "frame_z_min key_radius key_elevation thin back regions")
SPECS = {
    # 10 cm tall; seen from the front-left, so that both ears show their
    # broad sides; the back light sits behind the ears. Marble (Jensen et
    # al. 2001): mean free path 1/sigma_tr 8.5 mm in red, about the ears'
    # thickness (4 to 8 mm, measured along rays through them).
    "bunny": Spec(mesh="bunny", preset="marble", size=("height", 0.10), chin_z=None, subdivision=1,
                  pivot=(-0.5, 0.0, 4.8), camera_azimuth=-120.0, camera_elevation=12.0, lens=85.0,
                  frame_z_min=None, key_radius=0.25, key_elevation=30.0,
                  thin=(-2.0, 1.6, 8.6), back=(0.12, 0.0, 0.0),
                  regions=(("ears", (-0.7, 0.8, 8.6), 1.7), ("ears", (-3.3, 2.5, 8.5), 1.4))),
    # 15 cm long, in profile; the back light behind its head (horns, jaw).
    # Ketchup (Jensen et al. 2001): 4.8 mm in red, 0.6 mm in green: the
    # chromatic, short-range case.
    "dragon": Spec(mesh="dragon", preset="ketchup", size=("length", 0.15), chin_z=None, subdivision=0,
                   pivot=(0.0, 0.0, 0.12), camera_azimuth=-95.0, camera_elevation=10.0, lens=85.0,
                   frame_z_min=None, key_radius=0.35, key_elevation=30.0,
                   thin=(-0.072, 0.005, 0.163), back=(0.15, 0.0, 0.0),
                   regions=(("head", (-0.072, 0.005, 0.163), 0.038), ("tail", (0.085, 0.0, 0.135), 0.022))),
    # A bust, the head 24 cm chin to crown; seen from the front, turned 15
    # degrees to the face's right, head and shoulders framed; the back light
    # 1 m behind the head at ear height, turned 9 degrees to its left, where
    # it reaches both ears past the skull (the head turns a little to its
    # right). Skin1.
    "head": Spec(mesh="head", preset="skin1", size=("chin_crown", 0.24), chin_z=-0.6, subdivision=0,
                 pivot=(-0.09, -0.2, 1.3), camera_azimuth=-105.0, camera_elevation=5.0, lens=85.0,
                 frame_z_min=-2.0, key_radius=1.0, key_elevation=30.0,
                 thin=(-0.09, -0.2, 1.3), back=(1.0, 9.0, 0.03),
                 regions=(("ears", (-1.27, 0.03, 1.28), 0.6), ("ears", (1.26, -0.13, 1.3), 0.6),
                          ("nose", (-0.45, -1.95, 0.55), 0.45))),
}


def _power(irradiance, distance):
    """A point light's power (W) for `irradiance` (W/m^2) at `distance` (m):
    Blender's point light of power P has intensity P / (4 pi) W/sr, so
    E = P / (4 pi d^2) (inverse square law; the character's LIGHT_POWER_W)."""
    return 4.0 * math.pi * distance * distance * irradiance


def _direction(azimuth, elevation):
    a, e = math.radians(azimuth), math.radians(elevation)
    return mathutils.Vector((math.cos(a) * math.cos(e), math.sin(a) * math.cos(e), math.sin(e)))


def _evaluated_vertices(obj):
    depsgraph = bpy.context.evaluated_depsgraph_get()
    ev = obj.evaluated_get(depsgraph)
    mesh = ev.to_mesh()
    try:
        co = np.empty(3 * len(mesh.vertices))
        mesh.vertices.foreach_get("co", co)
    finally:
        ev.to_mesh_clear()
    return co.reshape(-1, 3)


def _mesh_object(scene, name, spec):
    """The mesh in metres, standing on z = 0 and centred on the z axis, and
    (scale m per package unit, offset m): scene point = scale * point + offset."""
    v, t = classic_meshes.read(spec.mesh)
    v = np.stack([v[:, 0], -v[:, 2], v[:, 1]], axis=1)  # y up -> z up: a turn of +90 degrees about x
    mesh = bpy.data.meshes.new(name)
    mesh.vertices.add(len(v))
    mesh.vertices.foreach_set("co", v.astype(np.float32).ravel())
    mesh.loops.add(3 * len(t))
    mesh.loops.foreach_set("vertex_index", t.astype(np.int32).ravel())
    mesh.polygons.add(len(t))
    mesh.polygons.foreach_set("loop_start", np.arange(0, 3 * len(t), 3, dtype=np.int32))
    mesh.polygons.foreach_set("loop_total", np.full(len(t), 3, dtype=np.int32))
    mesh.polygons.foreach_set("use_smooth", np.ones(len(t), dtype=bool))
    mesh.update(calc_edges=True)
    mesh.validate(clean_customdata=False)  # a no-op on the reader's clean arrays; Blender's invariants kept
    obj = bpy.data.objects.new(name, mesh)
    scene.collection.objects.link(obj)
    if spec.subdivision:
        # Applied once, here: each render (bpy.ops.render.render) evaluates
        # the modifier stack again from scratch in its own depsgraph, and the
        # comparison renders every model and the capture ten input images a
        # frame (0.9 s a render on the bunny with the bake's transfer after
        # the subdivision, against 0.04 s for a viewport depsgraph update;
        # measured with Blender 3.4.1).
        mod = obj.modifiers.new("Subdivision", "SUBSURF")
        mod.levels = mod.render_levels = spec.subdivision
        subdivided = bpy.data.meshes.new_from_object(obj.evaluated_get(bpy.context.evaluated_depsgraph_get()))
        obj.modifiers.remove(mod)
        obj.data = subdivided
        bpy.data.meshes.remove(mesh)
        subdivided.name = name
        mesh = subdivided
    # Scaled and placed on the evaluated mesh (subdivision shrinks a mesh a
    # little; scaling commutes with it, so one pass is exact).
    ev = _evaluated_vertices(obj)
    lo, hi = ev.min(axis=0), ev.max(axis=0)
    what, metres = spec.size
    extent = {"height": hi[2] - lo[2], "length": hi[0] - lo[0]}.get(what)
    if what == "chin_crown":
        extent = hi[2] - spec.chin_z
    scale = metres / extent
    offset = np.array([-0.5 * (lo[0] + hi[0]), -0.5 * (lo[1] + hi[1]), -lo[2]]) * scale
    m = mathutils.Matrix.Translation(offset) @ mathutils.Matrix.Scale(scale, 4)
    mesh.transform(m)
    mesh.update()
    return obj, scale, offset


def _backlit_frames(spec, pivot, camera, frames):
    """The frames whose key light is behind the object seen from the camera:
    the angle at the pivot between the key light and the camera exceeds 90
    degrees (their directions' dot product is negative)."""
    to_camera = camera - pivot
    return [f for f in range(1, frames + 1)
            if _direction(spec.camera_azimuth + _key_angle(f, frames), spec.key_elevation).dot(to_camera) < 0.0]


def _key_angle(frame, frames):
    """The key light's azimuth from the camera's (degrees) at `frame`: one
    turn over the frames, linear (frame frames + 1 would repeat frame 1)."""
    return KEY_START + 360.0 * (frame - 1) / frames


# Every light's radius (Blender's soft size), relative to its distance from
# what it lights: a tenth, so that the plain path-traced reference
# (--reference plain, docs/reference.md) and Mitsuba find the lights by the paths
# that leave the medium (at 2%, 25 times fewer of them hit a light: the
# bunny's reference mean wandered by 5% over 4 seeds of 64 samples, where
# at a tenth it held 0.9%), while shadows stay soft-edged, not washed out.
LIGHT_SIZE = 0.1


def _point_light(scene, name, power, distance, location):
    light = bpy.data.objects.new(name, bpy.data.lights.new(name, "POINT"))
    light.data.energy = power
    light.data.shadow_soft_size = LIGHT_SIZE * distance
    light.location = location
    scene.collection.objects.link(light)
    return light


def _camera(scene, spec, obj, pivot, scale, offset, resolution):
    """The camera at the spec's azimuth and elevation about the pivot, at the
    distance where the framed part fills FILL of the frame (Blender's AUTO
    sensor fit: the 36 mm sensor spans the frame's larger side)."""
    cam = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    cam.data.lens = spec.lens
    scene.collection.objects.link(cam)
    v = _evaluated_vertices(obj)
    if spec.frame_z_min is not None:
        v = v[v[:, 2] >= scale * spec.frame_z_min + offset[2]]
    back = _direction(spec.camera_azimuth, spec.camera_elevation)  # from the target towards the camera
    right = mathutils.Vector((0.0, 0.0, 1.0)).cross(back).normalized()  # the view's right and up
    up = back.cross(right).normalized()
    right_c, up_c = v @ np.array(right), v @ np.array(up)
    centre = (0.5 * (right_c.min() + right_c.max()) * right + 0.5 * (up_c.min() + up_c.max()) * up
              + (mathutils.Vector(pivot).dot(back)) * back)
    w, h = right_c.max() - right_c.min(), up_c.max() - up_c.min()
    rx, ry = resolution
    half_w = 18.0 if rx >= ry else 18.0 * rx / ry   # mm on the sensor
    half_h = half_w * ry / rx
    # The distance at which the extents fill FILL of the frame, plus the
    # object's depth in front of the target (the near side is what fills it).
    depth = float((v @ np.array(back)).max() - mathutils.Vector(pivot).dot(back))
    distance = max(0.5 * w * spec.lens / (FILL * half_w), 0.5 * h * spec.lens / (FILL * half_h)) + depth
    cam.location = centre + distance * back
    cam.rotation_euler = (-back).to_track_quat("-Z", "Y").to_euler()
    scene.camera = cam
    return cam, centre


def build(name, resolution=(960, 540), frames=FRAMES):
    """Builds the scene `name` (bunny, dragon, head) into a new empty file.
    Returns {scene, meshes, light (the key), camera, preset, light_radius,
    regions, rim, back, pivot, backlit}."""
    if name not in SPECS:
        raise ValueError(f"unknown classic scene '{name}': expected one of {', '.join(SPECS)}")
    spec = SPECS[name]
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.frame_start, scene.frame_end = 1, frames
    obj, scale, offset = _mesh_object(scene, name.capitalize(), spec)

    def to_scene(p):
        return mathutils.Vector(np.asarray(p) * scale + offset)

    pivot = to_scene(spec.pivot)
    cam, _ = _camera(scene, spec, obj, pivot, scale, offset, resolution)

    # The key light: a child of a rig at the pivot turning once about z.
    rig = bpy.data.objects.new("KeyRig", None)
    rig.location = pivot
    scene.collection.objects.link(rig)
    start = _direction(spec.camera_azimuth, spec.key_elevation) * spec.key_radius
    key = _point_light(scene, "Key", _power(KEY_E, spec.key_radius), spec.key_radius, start)
    key.parent = rig
    rig.rotation_euler[2] = math.radians(KEY_START)
    rig.keyframe_insert("rotation_euler", index=2, frame=1)
    rig.rotation_euler[2] = math.radians(KEY_START + 360.0)
    rig.keyframe_insert("rotation_euler", index=2, frame=frames + 1)
    from oss_material import compat  # the worker (and the tests) put the add-on on sys.path first
    for fc in compat.action_fcurves(rig):
        for k in fc.keyframe_points:
            k.interpolation = "LINEAR"

    # The rim light, fixed, high behind the object (RIM_AZIMUTH); the back
    # light behind the thin parts.
    rim_distance = spec.key_radius
    rim = _point_light(scene, "Rim", _power(RIM_E, rim_distance), rim_distance,
                       pivot + _direction(spec.camera_azimuth + RIM_AZIMUTH, RIM_ELEVATION) * rim_distance)
    thin = to_scene(spec.thin)
    distance, turn, rise = spec.back
    back_location = thin + _direction(spec.camera_azimuth + 180.0 + turn, 0.0) * distance
    back_location.z += rise
    back_distance = (back_location - thin).length
    back = _point_light(scene, "Back", _power(BACK_E, back_distance), back_distance, back_location)

    scene.world = compat.new_world("Studio", (WORLD_GREY,) * 3)
    r = scene.render
    r.resolution_x, r.resolution_y, r.resolution_percentage = resolution[0], resolution[1], 100
    r.film_transparent = True  # the reference's alpha is the object mask of the metrics
    scene.view_settings.view_transform = "Standard"
    scene.view_settings.look = "None"
    scene.frame_set(1)
    regions = tuple((n, tuple(to_scene(c)), r_ * scale) for n, c, r_ in spec.regions)
    return {"scene": scene, "meshes": [obj], "light": key, "camera": cam, "preset": spec.preset,
            "light_radius": spec.key_radius, "regions": regions, "rim": rim, "back": back,
            "pivot": tuple(pivot), "backlit": _backlit_frames(spec, pivot, cam.location, frames)}
