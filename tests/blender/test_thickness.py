"""The thickness bake inside Blender: world-space thickness of a scaled sphere
and a thin slab against their analytic values, render subdivision levels
(and the user's modifiers restored), the attribute and a render that reads
it, the errors, a failed bake that keeps the existing attribute, and a name
that a UV map, a vertex group or another attribute holds, refused. The bake
at the evaluated surface: a mesh without modifiers baked as itself; a
solidified shell whose renders (Cycles, EEVEE, and a saved .blend rendered
without the add-on) read its thickness; a subdivided low-poly blob against
brute-force ray casts; the transfer modifier kept last and removed when no
longer needed."""

import math
import os
import subprocess

import bmesh
import bpy
import numpy as np
import pytest
from mathutils import Vector
from mathutils.bvhtree import BVHTree

import scene_util as su

ATTR = "OSS Thickness"
E_COS_15 = (1.0 + math.cos(math.radians(15.0))) / 2.0                    # sphere: chord 2R cos over the cone
E_INV_COS_15 = -math.log(math.cos(math.radians(15.0))) / (1.0 - math.cos(math.radians(15.0)))  # slab: h / cos


@pytest.fixture
def th():
    su.empty_scene()
    su.use_addon()
    from oss_material import thickness
    return thickness


def _uv_sphere(name, radius, segments=64, rings=32):
    bpy.ops.mesh.primitive_uv_sphere_add(segments=segments, ring_count=rings, radius=radius)
    obj = bpy.context.object
    obj.name = name
    return obj


def _values(obj, name=ATTR):
    attr = obj.data.attributes[name]
    rgba = np.empty(4 * len(attr.data), dtype=np.float32)
    attr.data.foreach_get("color", rgba)
    return rgba.reshape(-1, 4)


def _evaluated_triangle_count(obj):
    dg = bpy.context.evaluated_depsgraph_get()
    obj_eval = obj.evaluated_get(dg)
    me = obj_eval.to_mesh()
    me.calc_loop_triangles()
    n = len(me.loop_triangles)
    obj_eval.to_mesh_clear()
    return n


def test_scaled_sphere_is_2R_in_scene_units(th):
    # Radius 0.5 in object space, object scale 2: radius 1 in the scene, so
    # the thickness is about 2 scene units (the cone's chord mean is
    # 2R (1 + cos 15 deg) / 2 = 0.983 * 2R).
    sphere = _uv_sphere("Sphere", 0.5)
    sphere.scale = (2.0, 2.0, 2.0)
    r = th.bake_thickness(sphere)
    t = _values(sphere)[:, 0]
    print(f"\nsphere R = 1: {r.summary()}; mean / 2R = {r.mean / 2.0:.5f} (cone mean {E_COS_15:.5f})")
    assert r.vertices == len(sphere.data.vertices) == len(t)
    assert r.mean == pytest.approx(2.0, rel=0.05)
    assert np.all(np.abs(t / 2.0 - 1.0) < 0.05)
    assert r.mean == pytest.approx(2.0 * E_COS_15, rel=0.005)


def test_thin_slab_is_its_thickness(th):
    # A 2 x 2 x 0.01 slab: a cube subdivided into 8 x 8 grids per face, then
    # object-scaled (1, 1, 0.005). Only the top face's INTERIOR vertices are
    # checked: their faces all lie in the top plane, so their normal is the
    # face's +z exactly. The vertices on the cube's edges and corners have
    # normals averaged over the faces meeting there (diagonal, out of the
    # box), so their rays leave through the side faces: they do not measure
    # a slab, and a cube of 8 vertices would have nothing but such corners.
    me = bpy.data.meshes.new("Slab")
    bm = bmesh.new()
    bmesh.ops.create_cube(bm, size=2.0)
    bmesh.ops.subdivide_edges(bm, edges=bm.edges[:], cuts=7, use_grid_fill=True)
    bm.to_mesh(me)
    bm.free()
    slab = bpy.data.objects.new("Slab", me)
    bpy.context.scene.collection.objects.link(slab)
    slab.scale = (1.0, 1.0, 0.005)
    r = th.bake_thickness(slab)
    t = _values(slab)[:, 0]
    co = np.array([v.co for v in me.vertices])
    top = (co[:, 2] > 0.999) & (np.abs(co[:, 0]) < 0.999) & (np.abs(co[:, 1]) < 0.999)
    assert top.sum() == 49
    h = 0.01
    print(f"\nslab h = 0.01: {r.summary()}; top interior mean t / h = {t[top].mean() / h:.5f} "
          f"(cone mean {E_INV_COS_15:.5f}), largest |t/h - 1| = {np.abs(t[top] / h - 1).max():.4f}")
    assert np.all(np.abs(t[top] / h - 1.0) < 0.05)
    assert np.all(np.abs(t[top] / (h * E_INV_COS_15) - 1.0) < 0.005)


def test_render_subdivision_level_and_modifiers_restored(th):
    sphere = _uv_sphere("Subdivided", 1.0, segments=16, rings=8)
    mod = sphere.modifiers.new("Subdivision", "SUBSURF")
    mod.levels, mod.render_levels = 0, 2
    viewport = _evaluated_triangle_count(sphere)
    mod.levels = 2
    render = _evaluated_triangle_count(sphere)
    mod.levels = 0
    assert render > viewport
    r = th.bake_thickness(sphere)
    assert r.triangles == render
    assert (mod.levels, mod.render_levels, mod.show_viewport) == (0, 2, True)
    assert _evaluated_triangle_count(sphere) == viewport
    # The cage vertices lie outside the subdivided surface: their rays enter
    # it (skipped) before crossing the body, so the thickness is about the
    # diameter, not the gap.
    print(f"\nsubdivided sphere R = 1: {r.summary()}")
    assert 1.8 < r.min <= r.max < 2.2
    # A modifier hidden in the viewport but rendered is part of the bake, and
    # stays hidden afterwards.
    mod.show_viewport = False
    assert th.bake_thickness(sphere).triangles == render
    assert (mod.levels, mod.show_viewport) == (0, False)
    # Without render levels: what the viewport shows.
    mod.show_viewport = True
    assert th.bake_thickness(sphere, use_render_levels=False).triangles == viewport


def test_attribute_domain_type_and_render(th):
    scene, sphere, plane, light = su.build(16, 12)
    plane.hide_render = True
    sphere.data.attributes.new(ATTR, "FLOAT", "FACE")  # an older attribute of the name: replaced
    r = th.bake_thickness(sphere, rays=16)
    attr = sphere.data.attributes[ATTR]
    assert (attr.domain, attr.data_type) == ("POINT", "FLOAT_COLOR")
    rgba = _values(sphere)
    assert np.all(rgba[:, 0] == rgba[:, 1]) and np.all(rgba[:, 0] == rgba[:, 2]) and np.all(rgba[:, 3] == 1.0)
    assert rgba[:, 0].min() == pytest.approx(r.min) and rgba[:, 0].max() == pytest.approx(r.max)
    assert not any(a.name.startswith("OSS thickness (baking)") for a in sphere.data.attributes)

    sphere.data.materials.append(_attribute_emission(ATTR))
    folder = os.path.join(bpy.app.tempdir or "/tmp", "oss_thickness_test")
    os.makedirs(folder, exist_ok=True)
    px = su.read_combined(su.render(scene, "CYCLES", os.path.join(folder, "thickness.exr")))
    hit = px[:, 3] > 0.5
    assert np.all(np.isfinite(px)) and hit.sum() > 10
    # One sample per pixel: each is the attribute interpolated at one point,
    # inside the range of the vertex values.
    assert np.all(px[hit, 0] >= r.min * (1 - 1e-4)) and np.all(px[hit, 0] <= r.max * (1 + 1e-4))


def test_operator_bakes_the_selection_and_reports(th):
    a = _uv_sphere("A", 0.5, 32, 16)
    b = _uv_sphere("B", 1.0, 32, 16)
    curve_data = bpy.data.curves.new("Path", "CURVE")
    curve = bpy.data.objects.new("Path", curve_data)
    bpy.context.scene.collection.objects.link(curve)
    bpy.utils.register_class(th.OSS_OT_bake_thickness)
    try:
        bpy.ops.object.select_all(action="DESELECT")
        for o in (a, b, curve):
            o.select_set(True)
        bpy.context.view_layer.objects.active = a
        assert bpy.ops.oss.bake_thickness(rays=8, attribute="T") == {"FINISHED"}
        assert _values(a, "T")[:, 0].mean() == pytest.approx(2 * 0.5 * E_COS_15, rel=0.01)
        assert _values(b, "T")[:, 0].mean() == pytest.approx(2 * 1.0 * E_COS_15, rel=0.01)
        bpy.ops.object.select_all(action="DESELECT")
        bpy.context.view_layer.objects.active = curve
        with pytest.raises(RuntimeError, match="Bake OSS Thickness: 'Path' is a curve object"):
            bpy.ops.oss.bake_thickness()
    finally:
        bpy.utils.unregister_class(th.OSS_OT_bake_thickness)


def _one_line_error(th, *args, **kwargs):
    from oss_material.material import OssError
    with pytest.raises(OssError) as info:
        th.bake_thickness(*args, **kwargs)
    message = str(info.value)
    assert "\n" not in message
    return message


def test_errors_are_one_line(th):
    bpy.ops.curve.primitive_bezier_curve_add()
    curve = bpy.context.object
    curve.name = "Curvy"
    assert _one_line_error(th, curve) == "'Curvy' is a curve object; the thickness bake needs a mesh"
    empty = bpy.data.objects.new("Nothing", bpy.data.meshes.new("Nothing"))
    bpy.context.scene.collection.objects.link(empty)
    assert "'Nothing' has no faces" in _one_line_error(th, empty)
    sphere = _uv_sphere("Sphere", 1.0, 16, 8)
    assert _one_line_error(th, sphere, cone_angle=90.0).startswith("cone_angle = 90 is out of range")
    assert _one_line_error(th, sphere, rays=0).startswith("rays = 0 is out of range: expected 1 <= rays <= 4096")
    assert _one_line_error(th, sphere, rays=2.5).startswith("rays = 2.5 is not an integer")
    assert "internal" in _one_line_error(th, sphere, attribute=".hidden")
    assert _one_line_error(th, sphere, seed=-1).startswith("seed = -1 is out of range")
    assert ATTR not in sphere.data.attributes


def test_failed_bake_keeps_the_existing_attribute(th):
    sphere = _uv_sphere("Sphere", 1.0, 16, 8)
    mod = sphere.modifiers.new("Subdivision", "SUBSURF")
    mod.levels, mod.render_levels = 0, 1
    th.bake_thickness(sphere, rays=8)
    before = _values(sphere).copy()
    names = sorted(a.name for a in sphere.data.attributes)
    # Options out of range: refused before anything is touched.
    _one_line_error(th, sphere, rays=5000)
    # A failure after the modifiers were switched to render levels: an empty
    # geometry-nodes tree leaves nothing for the rays to hit.
    tree = bpy.data.node_groups.new("Nothing", "GeometryNodeTree")
    su.compat.new_socket(tree, "Geometry", "OUTPUT", "NodeSocketGeometry")
    tree.nodes.new("NodeGroupOutput")
    nodes = sphere.modifiers.new("Empty", "NODES")
    nodes.node_group = tree
    assert "no faces after its modifiers" in _one_line_error(th, sphere)
    assert (mod.levels, mod.render_levels) == (0, 1)
    sphere.modifiers.remove(nodes)
    # A built-in attribute name cannot be replaced: refused, nothing left behind.
    for name in ("position", "material_index"):
        assert "built-in" in _one_line_error(th, sphere, attribute=name)
    assert sorted(a.name for a in sphere.data.attributes) == names
    assert np.array_equal(_values(sphere), before)


def test_a_name_that_a_bake_did_not_write_is_refused(th):
    """Where a UV map holds the name, Blender names the new attribute
    'UVMap.001' (and the bake reported success): a name held by a UV map, a
    vertex group or an attribute no bake wrote is refused in one line,
    nothing touched; an attribute a bake wrote is replaced. The operator
    checks every selected mesh before it bakes any."""
    sphere = _uv_sphere("Sphere", 1.0, 16, 8)
    mesh = sphere.data
    mesh.name = "Ball"
    sphere.vertex_groups.new(name="Group")
    mesh.attributes.new("Paint", "FLOAT_COLOR", "POINT")
    mesh.attributes.new("Weights", "FLOAT", "POINT")
    names, uvs = sorted(a.name for a in mesh.attributes), [u.name for u in mesh.uv_layers]
    assert uvs == ["UVMap"]
    assert _one_line_error(th, sphere, attribute="UVMap") == (
        "attribute 'UVMap' is the name of a UV map of mesh 'Ball': pick another name (the bake replaces only "
        "attributes it wrote)")
    assert "is the name of a vertex group of 'Sphere': " in _one_line_error(th, sphere, attribute="Group")
    for name, kind in (("Paint", "FLOAT_COLOR"), ("Weights", "FLOAT")):
        message = _one_line_error(th, sphere, attribute=name)
        assert f"'{name}' is the name of a {kind} point attribute of mesh 'Ball' that no bake wrote" in message
    assert sorted(a.name for a in mesh.attributes) == names and [u.name for u in mesh.uv_layers] == uvs
    # A bake's own attribute: baked again, replaced.
    th.bake_thickness(sphere, rays=4, attribute="T", seed=1)
    r = th.bake_thickness(sphere, rays=8, attribute="T", seed=2)
    assert sorted(a.name for a in mesh.attributes) == sorted(names + ["T"])
    assert _values(sphere, "T")[:, 0].max() == pytest.approx(r.max)

    other = _uv_sphere("Other", 0.5, 16, 8)
    before = sorted(a.name for a in other.data.attributes)
    bpy.utils.register_class(th.OSS_OT_bake_thickness)
    try:
        for first in (sphere, other):  # whichever the selection lists first
            bpy.ops.object.select_all(action="DESELECT")
            sphere.select_set(True)
            other.select_set(True)
            bpy.context.view_layer.objects.active = first
            with pytest.raises(RuntimeError, match="Bake OSS Thickness: attribute 'Group' is the name of a vertex "
                                                   "group of 'Sphere'"):
                bpy.ops.oss.bake_thickness(rays=4, attribute="Group")
            assert sorted(a.name for a in other.data.attributes) == before
    finally:
        bpy.utils.unregister_class(th.OSS_OT_bake_thickness)


# ------------------------------------------------- the bake at the evaluated surface

CONE = 15.0
H = 0.002       # the shell's thickness: 2 mm
SIDE = 0.05     # the shell's side: 5 cm
# Float rounding of a ray's length through the 2 mm shell: Embree works in
# single precision on coordinates centred on the 5 cm mesh (|x| < 0.036, an
# ulp 3.7e-9), about 2e-6 of H; 1e-4 leaves fifty times that.
RAY_ROUNDING = 1e-4


def _evaluated_values(obj, dg, name=ATTR):
    """(attribute `name`'s first channel (n,), object-space positions (n, 3))
    at the vertices of the mesh as `dg` evaluates it."""
    obj_eval = obj.evaluated_get(dg)
    me = obj_eval.to_mesh()
    try:
        attr = me.attributes[name]
        rgba = np.empty(4 * len(attr.data), dtype=np.float32)
        attr.data.foreach_get("color", rgba)
        co = np.empty(3 * len(me.vertices), dtype=np.float64)
        me.vertices.foreach_get("co", co)
    finally:
        obj_eval.to_mesh_clear()
    return rgba[0::4].astype(np.float64), co.reshape(-1, 3)


def _evaluated(th, obj, name=ATTR):
    """(thickness (n,), object-space positions (n, 3)) at the vertices of the
    mesh as renders evaluate it (render levels): what the renderers read."""
    dg = bpy.context.evaluated_depsgraph_get()
    with th._render_stack(obj, dg, True):
        return _evaluated_values(obj, dg, name)


def _cage_bake(th, obj, cone_angle=CONE, rays=32):
    """The bake from the mesh's own vertices and normals against the
    evaluated triangles (rays from the control cage), in world space."""
    import oss
    dg = bpy.context.evaluated_depsgraph_get()
    with th._render_stack(obj, dg, True):
        vertices, _, triangles = th._world(obj, th._evaluated_surface(obj, dg))
    me = obj.data
    cage = th._Surface(np.array([v.co for v in me.vertices], dtype=np.float64),
                       th._vertex_normals(me, len(me.vertices)), triangles, np.array(obj.matrix_world), True)
    origins, normals, _ = th._world(obj, cage)
    return np.asarray(oss.bake_thickness(vertices, triangles, origins, normals, cone_angle=cone_angle, rays=rays,
                                         seed=1))


def _cage_bake_rendered(th, obj, **options):
    """What the renderers read after a bake from the control cage: its values
    on the mesh, interpolated by the modifiers (at the evaluated vertices)."""
    th._write_attribute(obj.data, "cage bake", _cage_bake(th, obj, **options))
    try:
        return _evaluated(th, obj, "cage bake")[0]
    finally:
        obj.data.attributes.remove(obj.data.attributes["cage bake"])


def _grid(name, side, cells):
    """A square of `side` in the z = 0 plane, cells x cells quads facing +z."""
    k = np.linspace(-side / 2, side / 2, cells + 1)
    x, y = np.meshgrid(k, k)
    co = np.column_stack([x.ravel(), y.ravel(), np.zeros(x.size)])
    i = (np.arange(cells)[:, None] * (cells + 1) + np.arange(cells)[None, :]).ravel()
    faces = np.column_stack([i, i + 1, i + cells + 2, i + cells + 1])  # counter-clockwise seen from +z
    me = bpy.data.meshes.new(name)
    me.from_pydata(co.tolist(), [], faces.tolist())
    obj = bpy.data.objects.new(name, me)
    bpy.context.scene.collection.objects.link(obj)
    return obj


def _shell(kind):
    """A 5 cm plane with a Solidify of 2 mm (even thickness): 'corners', the
    4-vertex plane with a Simple subdivision before it (renders at 16 x 16
    quads), its shell below the plane (offset -1); or 'mid-plane', a 17 x 17
    vertex grid with the shell centred on it (offset 0)."""
    if kind == "corners":
        bpy.ops.mesh.primitive_plane_add(size=SIDE)
        obj = bpy.context.object
        sub = obj.modifiers.new("Subdivision", "SUBSURF")
        sub.subdivision_type, sub.levels, sub.render_levels = "SIMPLE", 1, 4
    else:
        obj = _grid("Grid", SIDE, 16)
    solid = obj.modifiers.new("Solidify", "SOLIDIFY")
    solid.thickness, solid.use_even_offset = H, True
    solid.offset = -1.0 if kind == "corners" else 0.0
    return obj


def _attribute_emission(name):
    """A material that emits the attribute's Fac (t) with strength 1."""
    mat = bpy.data.materials.new("Thickness emission")
    su.compat.enable_nodes(mat)
    t = mat.node_tree
    t.nodes.clear()
    node = t.nodes.new("ShaderNodeAttribute")
    node.attribute_type, node.attribute_name = "GEOMETRY", name
    emission = t.nodes.new("ShaderNodeEmission")
    t.links.new(node.outputs["Fac"], emission.inputs["Color"])
    t.links.new(emission.outputs[0], t.nodes.new("ShaderNodeOutputMaterial").inputs["Surface"])
    return mat


def _top_view(scene, size, pixels):
    """An orthographic camera looking down -z over the square [-size/2, size/2]^2,
    and the exact-comparison render settings (scene_util.build's)."""
    cam = bpy.data.objects.new("Top", bpy.data.cameras.new("Top"))
    cam.data.type, cam.data.ortho_scale = "ORTHO", size
    cam.location = (0.0, 0.0, 1.0)
    scene.collection.objects.link(cam)
    scene.camera = cam
    r = scene.render
    r.resolution_x = r.resolution_y = pixels
    r.resolution_percentage, r.filter_size, r.film_transparent = 100, 0.01, True
    su.compat.set_exr(r.image_settings, multilayer=False)
    scene.view_settings.view_transform = "Standard"
    scene.cycles.samples, scene.cycles.use_denoising, scene.cycles.pixel_filter_type = 1, False, "BOX"
    scene.eevee.taa_render_samples = 1
    centres = (np.arange(pixels) + 0.5) / pixels * size - size / 2
    x, y = np.meshgrid(centres, -centres)  # top row first, as read_combined
    return x.ravel(), y.ravel()


def _folder():
    folder = os.path.join(bpy.app.tempdir or "/tmp", "oss_thickness_test")
    os.makedirs(folder, exist_ok=True)
    return folder


def _render_without_addon(blend, out):
    """Renders `blend` with Cycles in a new Blender that has no add-on and
    no PYTHONPATH (the project's modules cannot load there)."""
    script = ("import sys, bpy\n"
              "assert 'oss_material' not in sys.modules\n"
              "s = bpy.context.scene\n"
              f"s.render.engine, s.render.filepath = 'CYCLES', {out!r}\n"
              "bpy.ops.render.render(write_still=True)\n")
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    done = subprocess.run([bpy.app.binary_path, "-b", "--factory-startup", blend, "--python-exit-code", "1",
                           "--python-expr", script], env=env, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]
    return su.read_combined(out)


@pytest.mark.parametrize("kind", ["corners", "mid-plane"])
def test_solidified_shell_renders_its_thickness(th, kind):
    # Through a slab of thickness H a ray at angle theta to the normal runs
    # H / cos(theta), so every ray of the cone, and so their mean, lies in
    # [H, H / cos(15 deg)] = [1, 1.0353] H (and the mean is near
    # E[1/cos] = 1.0173 H). That holds at the vertices whose rays exit
    # through the opposite face: all but the rim's, where the normals turn
    # outward (the rim ring reads 1.8 H). A face renders its corners' values
    # blended, so the faces off the rim (|x|, |y| <= 25 - 3.125 mm, one
    # quad from the rim) render inside the same bounds, up to the film's
    # rounding.
    scene = bpy.context.scene
    obj = _shell(kind)
    obj.data.materials.append(_attribute_emission(ATTR))
    x, y = _top_view(scene, SIDE, 20)
    r = th.bake_thickness(obj)
    t, co = _evaluated(th, obj)
    print(f"\nshell ({kind}) H = 2 mm: {r.summary()}")
    assert r.transfer == ATTR and obj.modifiers[-1].name == ATTR
    assert r.vertices == len(t) == 2 * 17 * 17
    lo, hi = H * (1.0 - RAY_ROUNDING), H / math.cos(math.radians(CONE)) * (1.0 + RAY_ROUNDING)
    inner = (np.abs(co[:, 0]) < SIDE / 2 - 1e-4) & (np.abs(co[:, 1]) < SIDE / 2 - 1e-4)
    assert inner.sum() == 2 * 15 * 15
    assert np.all((t[inner] >= lo) & (t[inner] <= hi))
    assert t[inner].mean() == pytest.approx(H * E_INV_COS_15, rel=0.005)
    # The bake from the control cage (the mesh's own vertices) reads 0.26-0.28 H
    # (corners: rays from the plane's 4 corners leave through the rim) or
    # 0.51 H (mid-plane: rays start inside the shell): both fail.
    old = _cage_bake_rendered(th, obj)
    print(f"  rendered interior t / H: evaluated-vertex bake {t[inner].min() / H:.4f}..{t[inner].max() / H:.4f}, "
          f"cage bake {old[inner].min() / H:.4f}..{old[inner].max() / H:.4f}")
    assert old[inner].max() < 0.6 * H

    folder = _folder()
    off_rim = (np.abs(x) < SIDE / 2 - SIDE / 16) & (np.abs(y) < SIDE / 2 - SIDE / 16)
    renders = {}
    for engine in su.ENGINES:
        px = su.read_combined(su.render(scene, engine, os.path.join(folder, f"shell_{kind}_{engine}.exr")))
        renders[engine] = px
        film = su.compat.film_rounding(engine)
        values = px[off_rim, 0]
        print(f"  {engine}: {off_rim.sum()} pixels off the rim, t / H {values.min() / H:.4f}..{values.max() / H:.4f}")
        assert np.all(px[off_rim, 3] > 0.999)
        assert np.all((values >= lo * (1 - film)) & (values <= hi * (1 + film)))
    # Saved and rendered by a Blender without the add-on: the same image.
    blend = os.path.join(folder, f"shell_{kind}.blend")
    bpy.ops.wm.save_as_mainfile(filepath=blend, copy=True)
    alone = _render_without_addon(blend, os.path.join(folder, f"shell_{kind}_alone.exr"))
    assert np.array_equal(alone, renders[su.CYCLES])


def _brute_force_chords(vertices, normals, triangles):
    """Per vertex, the distance along -n to the first surface hit, by
    mathutils' BVH tree (independent of the core's Embree): on a convex body
    that hit is where the ray exits, the bake's one ray at cone angle 0."""
    bvh = BVHTree.FromPolygons(vertices.tolist(), triangles.tolist(), all_triangles=True)
    eps = 1e-7  # ~100 float ulps of the blob's coordinates (9e-10 at 1.5 cm): the ray starts off the triangles at p
    out = np.empty(len(vertices))
    for i, (p, n) in enumerate(zip(vertices, normals)):
        hit = bvh.ray_cast(Vector(p - eps * n), Vector(-n))[0]
        assert hit is not None, f"vertex {i}: the ray along -n leaves the blob nowhere"
        out[i] = np.linalg.norm(np.array(hit) - p)
    return out


def test_subdivided_blob_is_its_chords(th):
    # A 2 cm cube, stretched to 3 cm in z, with Subdivision Surface (render
    # levels 3): a rounded blob whose chord along the normal varies (16.6
    # to 25.2 mm). One ray along -n (cone 0): the bake is the chord, which
    # a brute-force cast on the evaluated mesh gives independently; both
    # round in single precision (about 1e-7 of 2 cm), so 1e-5.
    bpy.ops.mesh.primitive_cube_add(size=0.02)
    blob = bpy.context.object
    blob.scale = (1.0, 1.0, 1.5)
    sub = blob.modifiers.new("Subdivision", "SUBSURF")
    sub.levels, sub.render_levels = 1, 3
    r = th.bake_thickness(blob, cone_angle=0.0, rays=1)
    t, _ = _evaluated(th, blob)
    dg = bpy.context.evaluated_depsgraph_get()
    with th._render_stack(blob, dg, True):
        vertices, normals, triangles = th._world(blob, th._evaluated_surface(blob, dg))
    chords = _brute_force_chords(vertices, normals, triangles)
    print(f"\nblob: {r.summary()}; chords {chords.min():.5f}..{chords.max():.5f}, "
          f"largest |t / chord - 1| = {np.abs(t / chords - 1).max():.2e}")
    assert r.vertices == len(t) == 386 and r.transfer == ATTR
    assert np.all(np.abs(t / chords - 1.0) < 1e-5)
    # From the cage (8 corners outside the blob, all reading about the long
    # diagonal), interpolated by the subdivision: 30-40% off.
    old = np.abs(_cage_bake_rendered(th, blob, cone_angle=0.0, rays=1) / chords - 1.0)
    print(f"  cage bake: |t / chord - 1| median {np.median(old):.3f}, largest {old.max():.3f}")
    assert np.median(old) > 0.3
    # The viewport (level 1: other vertices than the bake's): the transfer
    # passes the mesh's own attribute through, interpolated by the modifier,
    # within the bake's range.
    viewport = _viewport_values(blob)
    assert 0 < len(viewport) < r.vertices
    assert np.all((viewport >= r.min * (1 - 1e-6)) & (viewport <= r.max * (1 + 1e-6)))


def _viewport_values(obj, name=ATTR):
    return _evaluated_values(obj, bpy.context.evaluated_depsgraph_get(), name)[0]


def test_no_modifiers_bakes_the_mesh_itself(th):
    # No modifiers: the origins are the mesh's own vertices and normals, the
    # attribute is on the mesh, bit for bit the bake from the mesh itself.
    sphere = _uv_sphere("Sphere", 1.0, 32, 16)
    groups, objects = len(bpy.data.node_groups), len(bpy.data.objects)
    r = th.bake_thickness(sphere)
    assert r.transfer == "" and len(sphere.modifiers) == 0
    assert (len(bpy.data.node_groups), len(bpy.data.objects)) == (groups, objects)
    assert r.vertices == len(sphere.data.vertices)
    assert np.array_equal(_values(sphere)[:, 0], _cage_bake(th, sphere).astype(np.float32))
    # A deforming modifier keeps the vertices: still on the mesh, from the
    # deformed positions (a Displace without texture moves every vertex
    # (1 - midlevel) * strength = 0.25 along its normal: radius 1.25).
    displace = sphere.modifiers.new("Inflate", "DISPLACE")
    displace.strength, displace.mid_level = 0.5, 0.5
    r = th.bake_thickness(sphere)
    print(f"\ninflated sphere R = 1.25: {r.summary()}")
    assert r.transfer == "" and [m.name for m in sphere.modifiers] == ["Inflate"]
    assert r.mean == pytest.approx(2.5 * E_COS_15, rel=0.005)


def test_transfer_stays_last_and_goes_when_not_needed(th):
    sphere = _uv_sphere("Sphere", 1.0, 16, 8)
    sub = sphere.modifiers.new("Subdivision", "SUBSURF")
    sub.levels, sub.render_levels = 1, 2
    groups, objects = len(bpy.data.node_groups), len(bpy.data.objects)
    th.bake_thickness(sphere, rays=8)
    assert [m.name for m in sphere.modifiers] == ["Subdivision", ATTR]
    assert (len(bpy.data.node_groups), len(bpy.data.objects)) == (groups + 1, objects + 1)
    later = sphere.modifiers.new("Later", "DISPLACE")
    later.strength = 0.0
    r = th.bake_thickness(sphere, rays=8)
    assert [m.name for m in sphere.modifiers] == ["Subdivision", "Later", ATTR]
    assert (len(bpy.data.node_groups), len(bpy.data.objects)) == (groups + 1, objects + 1)
    t, _ = _evaluated(th, sphere)
    assert len(t) == r.vertices and t.min() == pytest.approx(r.min) and t.max() == pytest.approx(r.max)
    # Another attribute gets its own transfer.
    th.bake_thickness(sphere, rays=8, attribute="T")
    assert [m.name for m in sphere.modifiers] == ["Subdivision", "Later", ATTR, "T"]
    # At render level 0 the vertices are the mesh's again: the values go on
    # the mesh, the transfers of those attributes and their data go.
    sub.render_levels = 0
    sub.levels = 0
    th.bake_thickness(sphere, rays=8)
    th.bake_thickness(sphere, rays=8, attribute="T")
    assert [m.name for m in sphere.modifiers] == ["Subdivision", "Later"]
    assert (len(bpy.data.node_groups), len(bpy.data.objects)) == (groups, objects)
