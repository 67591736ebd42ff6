"""The thickness bake inside Blender: world-space thickness of a scaled sphere
and a thin slab against their analytic values, render subdivision levels
(and the user's modifiers restored), the attribute and a render that reads
it, the errors, and a failed bake that keeps the existing attribute."""

import math
import os

import bmesh
import bpy
import numpy as np
import pytest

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

    mat = bpy.data.materials.new("Thickness")
    su.compat.enable_nodes(mat)
    t = mat.node_tree
    t.nodes.clear()
    node = t.nodes.new("ShaderNodeAttribute")
    node.attribute_type, node.attribute_name = "GEOMETRY", ATTR
    emission = t.nodes.new("ShaderNodeEmission")
    out = t.nodes.new("ShaderNodeOutputMaterial")
    t.links.new(node.outputs["Color"], emission.inputs["Color"])
    t.links.new(emission.outputs[0], out.inputs["Surface"])
    sphere.data.materials.append(mat)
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
