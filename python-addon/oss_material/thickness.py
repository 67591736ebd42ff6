"""The thickness bake: a mesh's local thickness (scene units, through the body
against the normal, averaged over a cone of rays; see
core/include/oss/thickness.h) in a FLOAT_COLOR point attribute (t, t, t, 1)
on the surface that renders.

Rays: from the EVALUATED mesh's vertices, along its vertex normals, in world
space (object scale counts: the thickness is in scene units), against its
triangles, with the modifiers as renders evaluate them (render subdivision
levels, modifiers shown in renders). The rays are cast by the core's Embree
bake (oss.bake_thickness).

Where the values go. When the modifiers keep the mesh's topology (no
modifiers, or deforming ones only), evaluated vertex i is mesh vertex i: the
attribute goes on the mesh (obj.data) and the modifiers carry it as any other;
with no modifiers this is the original mesh's vertices and normals, so the
result is that of a bake of the mesh itself. When the modifiers change the
topology (Subdivision Surface, Solidify, Mirror, ...), the values belong to
vertices the mesh does not have, and reach them through a Geometry Nodes
modifier put last in the stack ("the transfer", named as the attribute): it
reads a baked copy of the evaluated vertices (an object outside the scene:
loose vertices with a FLOAT attribute) and stores each value on the
evaluated vertex of the same index. The modifiers evaluate to the same
vertices in the same order whenever they run with the bake's settings (a
render: render levels), and the mesh may deform (an armature) without
changing that. Where the vertex count differs from the copy's (a viewport at
lower levels, a mesh edited since the bake), the transfer passes the
geometry through unchanged: the mesh's own attribute, which holds at each
mesh vertex the value of the nearest evaluated vertex, interpolated by the
modifiers, is the preview there (a nearest-point lookup into the copy would
cost a search structure over all its vertices at every evaluation: 0.9 s
a frame for a 516k-vertex bake, measured on 3.4). The mesh's attribute is
also what another object sharing the mesh shows, and the sign for the UI
and the batch tool that the mesh is baked. All of it is standard Blender
data (a modifier, a node group of Blender's own nodes, a mesh), so a saved
.blend renders the same without the add-on, in Cycles and EEVEE.

Why this and not the alternatives:
- Solving for mesh values whose interpolation best matches the evaluated
  bake (least squares): the map from mesh values to evaluated values is each
  modifier's own (Subdivision Surface interpolates point attributes
  bilinearly over each face, not by the Catmull-Clark stencil of its
  positions: measured on 3.4, a cage vertex keeps its value and the edge and
  face points of one level get 1/2 and 1/4 of it; Solidify copies; Geometry
  Nodes, Remesh and Bevel do what they do), so it would have
  to be probed per stack, and a fit of few values to many stays wrong where
  the mesh is coarser than the variation: the 4 corners of a solidified plane
  cannot carry a slab's thickness whatever their values.
- A per-texel bake into an image over the UVs: needs a UV map without
  overlaps on the evaluated surface, which Solidify, Mirror and Array break
  by copying the UVs, and which many meshes lack; and its resolution is one
  more setting.
- A Data Transfer modifier from the baked copy: the same idea, but its
  colour-attribute layer matching and creation differ between versions; the
  Geometry Nodes used here (Object Info, Domain Size, Compare, Switch, Index,
  Sample Index, Named Attribute, Store Named Attribute) exist from 3.4 to
  5.x (compat.enabled_socket finds their sockets in each).
Limits: a vertex attribute is interpolated linearly between vertices, so a
render shows the bake at the evaluated vertices and blends between them; a
shell's rim, where the vertex normals turn, reads the rim's thickness over
the faces that touch it. A stack whose evaluated topology differs between
viewport and render in ways other than subdivision levels and modifier
visibility (a Geometry Nodes "Is Viewport") is baked as the viewport shows
it."""

import contextlib
import time
from dataclasses import dataclass

import bpy
import numpy as np
from bpy.props import FloatProperty, IntProperty, StringProperty

from .material import OssError
from .native import load
from .operators import reports_errors
from .thickness_transfer import _baked_object, _install_transfer, _nearest_values, _remove_transfer, _transfer_modifier

DEFAULT_ATTRIBUTE = "OSS Thickness"
MAX_NAME_BYTES = 63  # Blender's attribute names: MAX_CUSTOMDATA_LAYER_NAME (64) less the terminator
# Blender's built-in mesh attributes (3.4 to 5.x) and the names geometry nodes
# reserves: 3.4 accepts a colour attribute renamed to one of them (checked:
# a FLOAT_COLOR "material_index" on the points), which breaks the mesh.
BUILTIN_NAMES = frozenset(("position", "normal", "id", "material_index", "sharp_face", "sharp_edge",
                           "shade_smooth", "crease", "crease_vert", "crease_edge", "bevel_weight_vert",
                           "bevel_weight_edge", "radius"))
# The mesh's record of the attributes bakes wrote (an ID property group of
# their names), by which a later bake knows an attribute of that name is its
# own to replace (check_attribute).
BAKED_TAG = "oss_thickness_attributes"


@dataclass(frozen=True)
class ThicknessResult:
    object: str       # the object's name
    attribute: str    # the attribute written
    vertices: int     # origins: the evaluated mesh's vertices
    triangles: int    # targets: the evaluated mesh's triangles
    rays: int
    min: float        # scene units
    mean: float
    max: float
    seconds: float    # the whole bake: evaluation, ray casting, writing
    transfer: str = ""  # the Geometry Nodes modifier that carries the values; "": on the mesh itself

    def summary(self):
        where = f", carried by modifier '{self.transfer}'" if self.transfer else ""
        return (f"'{self.object}': {self.vertices} vertices x {self.rays} rays on {self.triangles} triangles, "
                f"thickness min {self.min:.4g} / mean {self.mean:.4g} / max {self.max:.4g} in {self.seconds:.2f} s"
                f"{where}")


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


def _bake_wrote(mesh, attr):
    """Whether the attribute `attr` is one a bake wrote: a FLOAT_COLOR point
    attribute in the mesh's record (BAKED_TAG), or a float attribute of the
    default name (bakes before the record)."""
    if attr.name in mesh.get(BAKED_TAG, {}):
        return (attr.data_type, attr.domain) == ("FLOAT_COLOR", "POINT")
    return attr.name == DEFAULT_ATTRIBUTE and attr.data_type in ("FLOAT", "FLOAT_COLOR")


def check_attribute(obj, attribute):
    """Raises OssError (one line) when something a bake must not replace
    holds the name `attribute` on mesh object `obj`: a UV map, a vertex
    group, or an attribute no bake wrote (Blender would name the new
    attribute 'NAME.001', or the bake would replace the user's data). An
    attribute a bake wrote is replaced."""
    mesh = obj.data
    holder = None
    if mesh.uv_layers.get(attribute) is not None:
        holder = f"a UV map of mesh '{mesh.name}'"
    elif obj.vertex_groups.get(attribute) is not None:
        holder = f"a vertex group of '{obj.name}'"
    else:
        attr = mesh.attributes.get(attribute)
        if attr is not None and not _bake_wrote(mesh, attr):
            holder = f"a {attr.data_type} {attr.domain.lower()} attribute of mesh '{mesh.name}' that no bake wrote"
    if holder is not None:
        raise OssError(f"attribute '{attribute}' is the name of {holder}: pick another name (the bake replaces "
                       f"only attributes it wrote)")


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


@dataclass(frozen=True)
class _Surface:
    """The evaluated mesh in object space."""
    co: np.ndarray         # (n, 3) float64 vertex positions
    normals: np.ndarray    # (n, 3) float64 vertex normals (unit, as Blender computes them)
    triangles: np.ndarray  # (m, 3) int32, counter-clockwise seen from outside
    matrix: np.ndarray     # (4, 4) the object's world matrix
    same_topology: bool    # vertex i is the mesh's vertex i (the modifiers only deform)


def _vertex_normals(mesh, n):
    normals = np.empty(3 * n, dtype=np.float64)
    if hasattr(mesh, "vertex_normals"):  # 3.4+, the only one in newer Blenders
        mesh.vertex_normals.foreach_get("vector", normals)
    else:
        mesh.vertices.foreach_get("normal", normals)
    return normals.reshape(-1, 3)


def _loop_vertices(mesh):
    out = np.empty(len(mesh.loops), dtype=np.int64)
    mesh.loops.foreach_get("vertex_index", out)
    return out


def _same_topology(cage, mesh):
    """Whether `mesh` (evaluated) has `cage`'s vertices and faces, in order."""
    if (len(mesh.vertices), len(mesh.polygons), len(mesh.loops)) != \
            (len(cage.vertices), len(cage.polygons), len(cage.loops)):
        return False
    starts = [np.empty(len(m.polygons), dtype=np.int64) for m in (cage, mesh)]
    cage.polygons.foreach_get("loop_start", starts[0])
    mesh.polygons.foreach_get("loop_start", starts[1])
    return np.array_equal(starts[0], starts[1]) and np.array_equal(_loop_vertices(cage), _loop_vertices(mesh))


def _evaluated_surface(obj, depsgraph):
    obj_eval = obj.evaluated_get(depsgraph)
    mesh = obj_eval.to_mesh()
    try:
        mesh.calc_loop_triangles()
        n = len(mesh.vertices)
        co = np.empty(3 * n, dtype=np.float64)
        mesh.vertices.foreach_get("co", co)
        tris = np.empty(3 * len(mesh.loop_triangles), dtype=np.int32)
        mesh.loop_triangles.foreach_get("vertices", tris)
        return _Surface(co.reshape(-1, 3), _vertex_normals(mesh, n), tris.reshape(-1, 3),
                        np.array(obj_eval.matrix_world, dtype=np.float64), _same_topology(obj.data, mesh))
    finally:
        obj_eval.to_mesh_clear()


def _world(obj, surface):
    """World-space (vertices (n, 3), unit vertex normals (n, 3), triangles
    (m, 3) int32, counter-clockwise seen from outside) of `surface`."""
    rot, loc = surface.matrix[:3, :3], surface.matrix[:3, 3]
    vertices = surface.co @ rot.T + loc
    # Normals transform by the inverse transpose (non-uniform scale).
    try:
        inv = np.linalg.inv(rot)
    except np.linalg.LinAlgError:
        raise OssError(f"'{obj.name}' has a zero scale: its thickness is not defined") from None
    normals = surface.normals @ inv
    lengths = np.linalg.norm(normals, axis=1)
    bad = np.flatnonzero(~(lengths > 0.0))
    if bad.size:
        raise OssError(f"'{obj.name}': vertex {int(bad[0])} of the evaluated mesh has no normal (a loose vertex?); "
                       "the thickness bake needs every vertex on a face")
    tris = surface.triangles
    if np.linalg.det(rot) < 0.0:
        # A mirroring transform turns counter-clockwise into clockwise: swap
        # two corners so the winding is outward again, as the core expects.
        tris = tris[:, [0, 2, 1]]
    return vertices, normals / lengths[:, None], np.ascontiguousarray(tris)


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
    others = {a.name for a in attributes} - {temp}
    attributes[temp].name = name
    got = next((a.name for a in attributes if a.name not in others), name)
    if got != name:  # Blender made the name unique: something check_attribute does not know holds it
        attributes.remove(attributes[got])
        raise OssError(f"attribute '{name}' is taken on mesh '{mesh.name}' (Blender named the new attribute "
                       f"'{got}'): pick another name")
    if was_active:  # the replaced attribute was the active colour: the new one is
        colors.active_color = attributes[name]
    if BAKED_TAG not in mesh:
        mesh[BAKED_TAG] = {}
    mesh[BAKED_TAG][name] = 1
    mesh.update()


def _attribute_values(attr):
    """The values the material's Attribute node reads from `attr` (its Fac:
    the mean of a colour's r, g, b or of a vector's components), or None for
    a type it does not read as a number."""
    n = len(attr.data)
    if attr.data_type in ("FLOAT_COLOR", "BYTE_COLOR"):
        v = np.empty(4 * n, dtype=np.float64)
        attr.data.foreach_get("color", v)
        return v.reshape(n, 4)[:, :3].mean(axis=1)
    if attr.data_type == "FLOAT_VECTOR":
        v = np.empty(3 * n, dtype=np.float64)
        attr.data.foreach_get("vector", v)
        return v.reshape(n, 3).mean(axis=1)
    if attr.data_type == "FLOAT":
        v = np.empty(n, dtype=np.float64)
        attr.data.foreach_get("value", v)
        return v
    return None


def thinnest(obj, attribute=DEFAULT_ATTRIBUTE, depsgraph=None):
    """The smallest thickness (scene units) that mesh object `obj` can show
    through the attribute `attribute`, or None where it has no such
    attribute (no bake: the material reads 0). A lower bound over every
    place the values live: the mesh's own attribute, the transfer's baked
    copy, and the mesh its modifiers evaluate to (`depsgraph`, the current
    context's by default); a vertex attribute interpolates between vertices,
    so no pixel reads less. -inf where a value cannot be read (a type the
    Attribute node reads otherwise, a NaN)."""
    found = []
    attr = obj.data.attributes.get(attribute)
    if attr is not None:
        found.append(_attribute_values(attr))
    mod = _transfer_modifier(obj, attribute)
    baked = _baked_object(mod.node_group) if mod is not None else None
    if baked is not None and baked.data is not None and baked.data.attributes.get(attribute) is not None:
        found.append(_attribute_values(baked.data.attributes[attribute]))
    if len(obj.modifiers):
        evaluated = obj.evaluated_get(depsgraph or bpy.context.evaluated_depsgraph_get())
        mesh = evaluated.to_mesh()
        try:
            attr = mesh.attributes.get(attribute)
            if attr is not None:
                found.append(_attribute_values(attr))
        finally:
            evaluated.to_mesh_clear()
    if not found:
        return None
    if any(v is None for v in found):
        return float("-inf")
    values = np.concatenate(found)
    if values.size == 0:
        return None
    return float(values.min()) if np.all(np.isfinite(values)) else float("-inf")


def bake_thickness(obj, depsgraph=None, cone_angle=15.0, rays=32, attribute=DEFAULT_ATTRIBUTE,
                   use_render_levels=True, seed=1, refresh=True):
    """Bakes the local thickness of mesh object `obj` at its evaluated
    vertices into the FLOAT_COLOR point attribute `attribute` (t, t, t, 1),
    t in scene units, of the surface that renders (see the module's
    docstring for where the values go). Returns a ThicknessResult. Raises
    OssError (one line) for a non-mesh, a mesh without faces, options out
    of range, or a name that something other than a bake holds
    (check_attribute); the user's modifiers are always restored and an
    attribute a bake wrote is replaced only after the bake succeeded. With
    `refresh`, the OSS materials on `obj` then pick their EEVEE graph again
    (eevee_graph.refresh_eevee_graph: the bake decides which far-side closures
    they need)."""
    start = time.perf_counter()
    native = load()
    _check_object(obj)
    _check_options(native, cone_angle, rays, attribute, seed)
    check_attribute(obj, attribute)
    if depsgraph is None:
        depsgraph = bpy.context.evaluated_depsgraph_get()
    with _render_stack(obj, depsgraph, use_render_levels):
        surface = _evaluated_surface(obj, depsgraph)
    if len(surface.triangles) == 0:
        raise OssError(f"'{obj.name}' has no faces after its modifiers: nothing for the rays to hit")
    vertices, normals, triangles = _world(obj, surface)
    try:
        thickness = native.bake_thickness(vertices, triangles, vertices, normals, cone_angle=float(cone_angle),
                                          rays=rays, seed=seed)
    except ValueError as exc:
        raise OssError(f"'{obj.name}': {exc}") from None
    transfer = ""
    if surface.same_topology:
        _write_attribute(obj.data, attribute, thickness)
        _remove_transfer(obj, attribute)
    else:
        _write_attribute(obj.data, attribute, _nearest_values(obj.data, surface.co, thickness))
        transfer = _install_transfer(obj, attribute, surface.co, thickness)
    if refresh:
        refresh_materials([obj])
    return ThicknessResult(obj.name, attribute, len(vertices), len(triangles), rays, float(thickness.min()),
                           float(thickness.mean()), float(thickness.max()), time.perf_counter() - start, transfer)


def refresh_materials(objects):
    """The OSS materials on `objects` pick their EEVEE graph again
    (eevee_graph.refresh_eevee_graph), each once."""
    from . import eevee_graph, material as materials
    native = load()
    seen = set()
    for obj in objects:
        for slot in obj.material_slots:
            mat = slot.material
            if mat is not None and mat.name not in seen and materials.find_node(mat) is not None:
                seen.add(mat.name)
                eevee_graph.refresh_eevee_graph(native, mat)


class OSS_OT_bake_thickness(bpy.types.Operator):
    """Bake the local thickness (scene units, through the body against the normal) of the selected meshes into a colour attribute, for the translucency of the OSS models"""  # noqa: E501 (the tooltip: one line)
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
        for o in objects:  # every name checked before any mesh is written
            if o.type == "MESH":
                check_attribute(o, self.attribute)
        depsgraph = context.evaluated_depsgraph_get()
        results = [bake_thickness(o, depsgraph, cone_angle=self.cone_angle, rays=self.rays,
                                  attribute=self.attribute, refresh=False) for o in objects]
        refresh_materials(objects)  # once, after every bake: a material may be on several of them
        for r in results:
            self.report({"INFO"}, f"{self.bl_label}: {r.summary()}")
        return {"FINISHED"}


CLASSES = (OSS_OT_bake_thickness,)
