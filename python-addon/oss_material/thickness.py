"""The thickness bake: a mesh's local thickness (scene units, through the body
against the normal, averaged over a cone of rays; see
core/include/oss/thickness.h) in a FLOAT_COLOR point attribute (t, t, t, 1).

Targets: the evaluated mesh's triangles in world space (object scale counts:
the thickness is in scene units), at render subdivision levels. Origins: the
ORIGINAL mesh's vertices and vertex normals in world space, so the attribute
lives on the original mesh and the modifiers interpolate it like any other.
A control-cage vertex lies outside the subdivided surface where the surface
is convex; the core skips the hit where its rays enter the body, so it
measures the body behind the vertex (plus the gap). The rays are cast by the
core's Embree bake (oss.bake_thickness)."""

import contextlib
import time
from dataclasses import dataclass

import bpy
import numpy as np
from bpy.props import FloatProperty, IntProperty, StringProperty

from .material import OssError
from .native import load
from .operators import reports_errors

DEFAULT_ATTRIBUTE = "OSS Thickness"
MAX_NAME_BYTES = 63  # Blender's attribute names: MAX_CUSTOMDATA_LAYER_NAME (64) less the terminator
# Blender's built-in mesh attributes (3.4 to 5.x) and the names geometry nodes
# reserves: 3.4 accepts a colour attribute renamed to one of them (checked:
# a FLOAT_COLOR "material_index" on the points), which breaks the mesh.
BUILTIN_NAMES = frozenset(("position", "normal", "id", "material_index", "sharp_face", "sharp_edge",
                           "shade_smooth", "crease", "crease_vert", "crease_edge", "bevel_weight_vert",
                           "bevel_weight_edge", "radius"))


@dataclass(frozen=True)
class ThicknessResult:
    object: str       # the object's name
    attribute: str    # the attribute written
    vertices: int     # origins: the original mesh's vertices
    triangles: int    # targets: the evaluated mesh's triangles
    rays: int
    min: float        # scene units
    mean: float
    max: float
    seconds: float    # the whole bake: evaluation, ray casting, writing

    def summary(self):
        return (f"'{self.object}': {self.vertices} vertices x {self.rays} rays on {self.triangles} triangles, "
                f"thickness min {self.min:.4g} / mean {self.mean:.4g} / max {self.max:.4g} in {self.seconds:.2f} s")


def _check_options(native, cone_angle, rays, attribute, seed):
    if isinstance(rays, bool) or not isinstance(rays, int):
        raise OssError(f"rays = {rays!r} is not an integer: expected 1 <= rays <= 4096")
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < 2 ** 64:
        raise OssError(f"seed = {seed!r} is out of range: expected an integer 0 <= seed < 2**64")
    try:
        native.validate_thickness_options(cone_angle=float(cone_angle), rays=rays)
    except (TypeError, ValueError) as exc:
        raise OssError(str(exc).splitlines()[0]) from None
    if not isinstance(attribute, str) or not attribute:
        raise OssError("attribute: expected a non-empty name")
    if attribute.startswith("."):
        raise OssError(f"attribute '{attribute}': names starting with '.' are Blender's internal attributes")
    if attribute in BUILTIN_NAMES:
        raise OssError(f"attribute '{attribute}' is one of Blender's built-in attributes: pick another name")
    if len(attribute.encode("utf-8")) > MAX_NAME_BYTES:
        raise OssError(f"attribute '{attribute}' is too long: expected at most {MAX_NAME_BYTES} bytes")


def _check_object(obj):
    if obj is None:
        raise OssError("no object: select a mesh to bake its thickness")
    if obj.type != "MESH":
        raise OssError(f"'{obj.name}' is a {obj.type.lower()} object; the thickness bake needs a mesh")
    if obj.mode == "EDIT":
        raise OssError(f"'{obj.name}' is in Edit Mode: leave it (Tab) before baking its thickness")
    mesh = obj.data
    if mesh.library is not None:
        raise OssError(f"'{obj.name}': its mesh '{mesh.name}' is linked from a library and cannot be written")
    if len(mesh.vertices) == 0 or len(mesh.polygons) == 0:
        raise OssError(f"'{obj.name}' has no faces: the thickness bake needs a mesh with faces")


@contextlib.contextmanager
def _render_stack(obj, depsgraph, enabled):
    """Within: `obj`'s modifier stack as the render evaluates it (each
    modifier shown in the viewport as it is in renders; subdivision `levels`
    = `render_levels`). Restored on the way out, whatever happens."""
    saved = []
    try:
        if enabled:
            for m in obj.modifiers:
                if m.show_viewport != m.show_render:
                    saved.append((m, "show_viewport", m.show_viewport))
                    m.show_viewport = m.show_render
                if hasattr(m, "levels") and hasattr(m, "render_levels") and m.levels != m.render_levels:
                    saved.append((m, "levels", m.levels))
                    m.levels = m.render_levels
            if saved:
                depsgraph.update()
        yield
    finally:
        for m, name, value in reversed(saved):
            setattr(m, name, value)
        if saved:
            depsgraph.update()


def _world(matrix):
    m = np.array(matrix, dtype=np.float64)
    return m[:3, :3], m[:3, 3]


def _evaluated_triangles(obj, depsgraph):
    """World-space (vertices (n, 3), triangles (m, 3) int32) of the evaluated mesh."""
    obj_eval = obj.evaluated_get(depsgraph)
    mesh = obj_eval.to_mesh()
    try:
        mesh.calc_loop_triangles()
        co = np.empty(3 * len(mesh.vertices), dtype=np.float64)
        mesh.vertices.foreach_get("co", co)
        tris = np.empty(3 * len(mesh.loop_triangles), dtype=np.int32)
        mesh.loop_triangles.foreach_get("vertices", tris)
    finally:
        obj_eval.to_mesh_clear()
    rot, loc = _world(obj_eval.matrix_world)
    vertices = co.reshape(-1, 3) @ rot.T + loc
    tris = tris.reshape(-1, 3)
    if np.linalg.det(rot) < 0.0:
        # A mirroring transform turns counter-clockwise into clockwise: swap
        # two corners so the winding is outward again, as the core expects.
        tris = tris[:, [0, 2, 1]]
    return vertices, np.ascontiguousarray(tris)


def _origins(obj):
    """World-space (positions (n, 3), unit vertex normals (n, 3)) of the original mesh."""
    mesh = obj.data
    n = len(mesh.vertices)
    co = np.empty(3 * n, dtype=np.float64)
    mesh.vertices.foreach_get("co", co)
    normals = np.empty(3 * n, dtype=np.float64)
    if hasattr(mesh, "vertex_normals"):  # 3.4+, the only one in newer Blenders
        mesh.vertex_normals.foreach_get("vector", normals)
    else:
        mesh.vertices.foreach_get("normal", normals)
    rot, loc = _world(obj.matrix_world)
    origins = co.reshape(-1, 3) @ rot.T + loc
    # Normals transform by the inverse transpose (non-uniform scale).
    try:
        inv = np.linalg.inv(rot)
    except np.linalg.LinAlgError:
        raise OssError(f"'{obj.name}' has a zero scale: its thickness is not defined") from None
    world_normals = normals.reshape(-1, 3) @ inv
    lengths = np.linalg.norm(world_normals, axis=1)
    bad = np.flatnonzero(~(lengths > 0.0))
    if bad.size:
        raise OssError(f"'{obj.name}': vertex {int(bad[0])} has no normal (a loose vertex?); "
                       "the thickness bake needs every vertex on a face")
    return origins, world_normals / lengths[:, None]


def _write_attribute(mesh, name, thickness):
    """Writes (t, t, t, 1) into the FLOAT_COLOR point attribute `name`. The
    values go into a new attribute first; an existing one of that name is
    removed only then, so a failure leaves it as it was."""
    rgba = np.ones((len(thickness), 4), dtype=np.float32)
    rgba[:, :3] = np.asarray(thickness, dtype=np.float32)[:, None]
    attributes = mesh.attributes
    temp = "OSS thickness (baking)"
    while temp in attributes:
        temp += "+"
    attr = attributes.new(temp, "FLOAT_COLOR", "POINT")
    attr.data.foreach_set("color", rgba.ravel())
    colors = getattr(mesh, "color_attributes", None)
    was_active = colors is not None and colors.active_color is not None and colors.active_color.name == name
    old = attributes.get(name)
    if old is not None:
        try:
            attributes.remove(old)
        except RuntimeError:
            attributes.remove(attributes[temp])
            raise OssError(f"attribute '{name}' is one of Blender's built-in attributes: pick another name") from None
    # Removing a layer may move the others: look the new one up again.
    attributes[temp].name = name
    if was_active:  # the replaced attribute was the active colour: the new one is
        colors.active_color = attributes[name]
    mesh.update()


def bake_thickness(obj, depsgraph=None, cone_angle=15.0, rays=32, attribute=DEFAULT_ATTRIBUTE,
                   use_render_levels=True, seed=1):
    """Bakes the local thickness of mesh object `obj` into its FLOAT_COLOR
    point attribute `attribute` (t, t, t, 1), t in scene units. Returns a
    ThicknessResult. Raises OssError (one line) for a non-mesh, a mesh without
    faces, or options out of range; the user's modifiers are always restored
    and an existing attribute is replaced only after the bake succeeded."""
    start = time.perf_counter()
    native = load()
    _check_object(obj)
    _check_options(native, cone_angle, rays, attribute, seed)
    if depsgraph is None:
        depsgraph = bpy.context.evaluated_depsgraph_get()
    with _render_stack(obj, depsgraph, use_render_levels):
        vertices, triangles = _evaluated_triangles(obj, depsgraph)
    if len(triangles) == 0:
        raise OssError(f"'{obj.name}' has no faces after its modifiers: nothing for the rays to hit")
    origins, normals = _origins(obj)
    try:
        thickness = native.bake_thickness(vertices, triangles, origins, normals, cone_angle=float(cone_angle),
                                          rays=rays, seed=seed)
    except ValueError as exc:
        raise OssError(f"'{obj.name}': {exc}") from None
    _write_attribute(obj.data, attribute, thickness)
    return ThicknessResult(obj.name, attribute, len(origins), len(triangles), rays, float(thickness.min()),
                           float(thickness.mean()), float(thickness.max()), time.perf_counter() - start)


class OSS_OT_bake_thickness(bpy.types.Operator):
    """Bake the local thickness (scene units, through the body against the normal) of the selected meshes into a colour attribute, for the translucency of the OSS models"""
    bl_idname = "oss.bake_thickness"
    bl_label = "Bake OSS Thickness"
    bl_options = {"REGISTER", "UNDO"}

    cone_angle: FloatProperty(
        name="Cone Angle", default=15.0, min=0.0, max=89.0,
        description="Half angle of the cone of rays around the inward normal, in degrees")
    rays: IntProperty(name="Rays", default=32, min=1, max=4096, description="Rays per vertex")
    attribute: StringProperty(
        name="Attribute", default=DEFAULT_ATTRIBUTE, maxlen=MAX_NAME_BYTES + 1,
        description="The colour attribute (point domain) that receives (t, t, t, 1)")

    @reports_errors
    def execute(self, context):
        objects = [o for o in context.selected_objects if o.type == "MESH"]
        if not objects and context.active_object is not None:
            objects = [context.active_object]  # a non-mesh active object gets its clear error
        if not objects:
            raise OssError("no mesh selected: select the meshes to bake (or make one active)")
        depsgraph = context.evaluated_depsgraph_get()
        results = [bake_thickness(o, depsgraph, cone_angle=self.cone_angle, rays=self.rays,
                                  attribute=self.attribute) for o in objects]
        for r in results:
            self.report({"INFO"}, f"{self.bl_label}: {r.summary()}")
        return {"FINISHED"}


CLASSES = (OSS_OT_bake_thickness,)
